// Neighbour search: linked cells with a Verlet skin (SPEC 1.6). The list is rebuilt when any
// sphere has moved more than half the skin since the last build, so between builds no contact
// can be missed. At every build the sphere storage is re-ordered by cell (spatial sort), which
// keeps neighbours close in memory; contact history is carried over through the permutation.
#pragma once

#include "engine/model.hpp"
#include "engine/state.hpp"

namespace wheatdem {

// True when some sphere has moved more than skin/2 since the last build, or when a sphere's
// displacement plus the largest mesh displacement (State::mesh_drift) exceeds the skin, or when
// none was built.
bool neighbour_list_stale(const State& state);

// The squared displacement since the last build (m^2) past which a sphere makes the list stale,
// or a negative number when it is stale whatever the spheres did (never built, sphere count
// changed, meshes moved a skin). neighbour_list_stale is "some sphere moved further than this";
// the integrator uses it to check the spheres in the pass that moves them.
double rebuild_displacement2(const State& state);

// Rebuilds the sphere-pair list and the triangle candidates, re-ordering sphere storage.
void build_neighbours(const Model& model, State& state);

// Cuts the sphere slots into `team` ranges of equal estimated pair-stage work, from the list
// and its touching flags as they are now: NeighbourList::thread_start. build_neighbours calls
// it with the team the pair stage will use; the pair stage calls it only when the team has
// changed since (a resume on another thread count).
void balance_pair_threads(NeighbourList& nl, std::int64_t spheres, int team);

// NeighbourList::entry_row from the rows (parallel over the spheres).
void fill_entry_rows(NeighbourList& nl, std::int64_t spheres);

// The skin used when Model::skin is 0: 10 % of the largest sphere diameter (0.3 mm for the
// 1.5 mm spheres of the settle benchmark, the value LIGGGHTS and LAMMPS were timed with).
double default_skin(const State& state);

}  // namespace wheatdem
