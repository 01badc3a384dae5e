// Building blocks of the parametric parts (generators.hpp): a triangle accumulator that keeps
// each closed piece outward-facing, lofts of cross-section loops (bars, rods, ribs, tubes),
// extrusion of a triangulated flat outline (knife sections, ledger), and the measures the
// tests and the `wheatdem mesh` summary use (area, signed volume, open edges). Lengths in m.
//
// Geometry layer: depends on math and on the engine's TriangleMesh type only; the engine does
// not depend on it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "math/vec3.hpp"

namespace wheatdem::geometry {

// Accumulates vertices and triangles. Pieces are added between begin_piece() and one of the
// end_* calls; a closed piece is turned outward as a whole (its triangles reversed if its
// signed volume comes out negative), so that the winding of every closed part is right by
// construction, whatever the order its faces were written in. Throws GeometryError past
// kMaxTriangles triangles or vertices.
class MeshBuilder {
 public:
  // A guard against dimensions that would fill memory (a pitch in m where mm was meant): far
  // above any machine part (the default drum has 1,792), far below trouble.
  static constexpr std::size_t kMaxTriangles = 5'000'000;

  std::int32_t vertex(const Vec3& p);
  void triangle(std::int32_t a, std::int32_t b, std::int32_t c);
  // (a, b, c), (a, c, d): counter-clockwise seen from the side the normal points to.
  void quad(std::int32_t a, std::int32_t b, std::int32_t c, std::int32_t d);

  void begin_piece();
  // The piece is a closed surface: orient it so that its normals point out of it.
  void end_closed_piece();
  // The piece is an open surface (a sheet has no inside): orient it so that its normals agree,
  // area-weighted over the piece, with preferred(centroid of each triangle), e.g. a shell's
  // normals away from its axis. The piece's own winding must be consistent.
  void end_open_piece(const std::function<Vec3(const Vec3&)>& preferred);

  TriangleMesh finish(std::string name);

 private:
  std::vector<Vec3> vertices_;
  std::vector<std::array<std::int32_t, 3>> triangles_;
  std::size_t piece_start_ = 0;
};

// Joins consecutive loops with quads: loops[k][i] -> loops[k+1][i]. All loops have the same
// number of points (>= 3), except that the first and the last may be a single point (an apex:
// a cone's tip). `ring` joins the last loop back to the first (a full revolution; then there
// are no caps). Otherwise, with `caps`, the end loops are closed by a fan: from the loop's
// centroid when it has more than 4 points (well-shaped triangles for circles), from its first
// point otherwise (2 triangles for a rectangle). Loop points must run the same way round in
// every loop; the orientation is fixed by end_closed_piece().
void add_loft(MeshBuilder& mb, const std::vector<std::vector<Vec3>>& loops, bool ring, bool caps);

// A flat region: 2D points (x, y) in m and triangles counter-clockwise seen from +z.
struct FlatRegion {
  std::vector<std::array<double, 2>> points;
  std::vector<std::array<std::int32_t, 3>> triangles;
};

// The closed prism z0 <= z <= z1 over the region: the region at both ends and a wall along
// every boundary edge (an edge used by one triangle of the region). z1 > z0.
void add_extrusion(MeshBuilder& mb, const FlatRegion& region, double z0, double z1);

// A regular polygon loop of `sides` points, radius (circumradius) r, centred at c, in the plane
// spanned by the unit vectors u and v; point k at angle phase + 2 pi k / sides from u towards v.
std::vector<Vec3> circle_loop(const Vec3& c, const Vec3& u, const Vec3& v, double r, int sides, double phase = 0.0);

// ------------------------------------------------------------------------------------------
// Measures

double triangle_area(const TriangleMesh& mesh, std::size_t t);
double surface_area(const TriangleMesh& mesh);
// Sum over triangles of a . (b x c) / 6: the enclosed volume (m^3) of a closed, outward
// surface; of several closed pieces, the sum of their volumes (overlaps counted twice).
double signed_volume(const TriangleMesh& mesh);

struct EdgeCensus {
  std::size_t edges = 0;       // distinct undirected edges (by vertex index)
  std::size_t open = 0;        // used by one triangle: a boundary
  std::size_t non_manifold = 0;  // used by three or more
  std::size_t misoriented = 0;   // used twice in the same direction (inconsistent winding)
  bool watertight() const { return open == 0 && non_manifold == 0 && misoriented == 0; }
};
// Edges by vertex index, so merge coincident vertices first (read_stl and make_mesh do).
EdgeCensus edge_census(const TriangleMesh& mesh);

// Triangles that are the same vertex set as an earlier one (in any order), by position.
std::size_t duplicate_triangle_count(const TriangleMesh& mesh);

// Smallest over triangles of (2 x area) / (longest edge)^2, i.e. the smallest height relative
// to the longest edge: 0 for a degenerate triangle, sqrt(3)/2 for an equilateral one. read_stl
// drops triangles below 1e-9.
double smallest_relative_height(const TriangleMesh& mesh);

// Connected pieces (by shared vertex index): piece id per triangle, and the number of pieces.
std::vector<int> piece_of_triangle(const TriangleMesh& mesh, int* piece_count);

}  // namespace wheatdem::geometry
