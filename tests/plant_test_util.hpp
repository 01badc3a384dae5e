// Shared set-up of the plant tests (tests/test_plant_*.cpp): a built-in variety's plant
// registered in a fresh Model and placed in a State.
#pragma once

#include <cstdint>
#include <string>

#include "engine/model.hpp"
#include "engine/state.hpp"
#include "engine/timestep.hpp"
#include "io/variety_file.hpp"
#include "wheat/plant.hpp"

namespace wheatdem::plant_test {

struct PlantScene {
  wheat::Variety variety;
  wheat::Plant plant;
  Model model;
  State state;
  wheat::PartsIndex index;
  Assembly assembly;  // Model indices
  PlacedAssembly placed;
};

// The mean plant of `variety`, its base at the origin, standing along +z.
inline PlantScene plant_scene(const std::string& variety, bool fixed_base, const Vec3& gravity = {0.0, 0.0, -9.81}) {
  PlantScene s;
  s.variety = io::builtin_variety(variety);
  s.plant = wheat::build_plant(s.variety, wheat::mean_plant(s.variety), {});
  s.model.gravity = gravity;
  s.index = wheat::register_plant_parts(s.model, s.plant.parts, PairProperties{});
  s.assembly = wheat::model_assembly(s.plant, s.index);
  wheat::PlantPlacement where;
  where.fixed_base = fixed_base;
  s.placed = wheat::place_plant(s.model, s.state, s.assembly, where);
  return s;
}

// Total energy, J: kinetic (translational and rotational), gravitational, and the bonds'.
inline double total_energy(const Model& m, const State& s) {
  return translational_kinetic_energy(s) + rotational_kinetic_energy(s) + gravitational_potential_energy(m, s) +
         bond_elastic_energy(m, s);
}

}  // namespace wheatdem::plant_test
