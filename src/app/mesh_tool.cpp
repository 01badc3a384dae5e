#include "app/mesh_tool.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "geometry/mesh_builder.hpp"
#include "io/scenario_generators.hpp"
#include "io/stl.hpp"

namespace wheatdem::app {

std::string run_mesh_tool(const MeshToolOptions& o) {
  if (o.list) return io::generator_list_text(o.generator);
  if (o.generator.empty())
    throw std::invalid_argument("wheatdem mesh: name a generator (wheatdem mesh --list shows them)");
  if (o.out.empty()) throw std::invalid_argument("wheatdem mesh: give --out FILE.stl");
  const TriangleMesh mesh = io::generate_from_assignments(o.generator, o.dimensions);
  if (o.binary) io::write_stl_binary(o.out, mesh);
  else io::write_stl_ascii(o.out, mesh);

  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec3 hi = -lo;
  for (const Vec3& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  int pieces = 0;
  geometry::piece_of_triangle(mesh, &pieces);
  const geometry::EdgeCensus edges = geometry::edge_census(mesh);
  std::string text = fmt::format("wrote {} ({} STL): {} triangles, {} vertices, {} piece{}\n", o.out,
                                 o.binary ? "binary" : "ASCII", mesh.triangles.size(), mesh.vertices.size(), pieces,
                                 pieces == 1 ? "" : "s");
  if (edges.watertight())
    text += fmt::format("closed (every edge shared by two triangles), enclosed volume {:.6g} m^3\n",
                        geometry::signed_volume(mesh));
  else
    text += fmt::format("open surface: {} boundary edges\n", edges.open);
  text += fmt::format("surface area {:.6g} m^2, bounding box [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] m\n",
                      geometry::surface_area(mesh), lo.x, hi.x, lo.y, hi.y, lo.z, hi.z);
  return text;
}

}  // namespace wheatdem::app
