#include "geometry/mesh_builder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <stdexcept>
#include <utility>

#include "geometry/generators.hpp"  // GeometryError

namespace wheatdem::geometry {

std::int32_t MeshBuilder::vertex(const Vec3& p) {
  if (vertices_.size() >= kMaxTriangles)
    throw GeometryError("", fmt::format("the part would have more than {} vertices: lower its resolution "
                                        "(segments) or its counts",
                                        kMaxTriangles));
  vertices_.push_back(p);
  return static_cast<std::int32_t>(vertices_.size()) - 1;
}

void MeshBuilder::triangle(std::int32_t a, std::int32_t b, std::int32_t c) {
  if (triangles_.size() >= kMaxTriangles)
    throw GeometryError("", fmt::format("the part would have more than {} triangles: lower its resolution "
                                        "(segments) or its counts",
                                        kMaxTriangles));
  triangles_.push_back({a, b, c});
}

void MeshBuilder::quad(std::int32_t a, std::int32_t b, std::int32_t c, std::int32_t d) {
  triangle(a, b, c);
  triangle(a, c, d);
}

void MeshBuilder::begin_piece() { piece_start_ = triangles_.size(); }

namespace {

Vec3 corner(const std::vector<Vec3>& v, const std::array<std::int32_t, 3>& t, int k) {
  return v[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
}

}  // namespace

void MeshBuilder::end_closed_piece() {
  double six_volume = 0.0;  // m^3 x 6
  for (std::size_t t = piece_start_; t < triangles_.size(); ++t) {
    const auto& tri = triangles_[t];
    six_volume += dot(corner(vertices_, tri, 0), cross(corner(vertices_, tri, 1), corner(vertices_, tri, 2)));
  }
  if (six_volume < 0.0)
    for (std::size_t t = piece_start_; t < triangles_.size(); ++t) std::swap(triangles_[t][1], triangles_[t][2]);
  piece_start_ = triangles_.size();
}

void MeshBuilder::end_open_piece(const std::function<Vec3(const Vec3&)>& preferred) {
  double agreement = 0.0;  // sum of (2 x area) x n . preferred, m^2
  for (std::size_t t = piece_start_; t < triangles_.size(); ++t) {
    const auto& tri = triangles_[t];
    const Vec3 a = corner(vertices_, tri, 0), b = corner(vertices_, tri, 1), c = corner(vertices_, tri, 2);
    agreement += dot(cross(b - a, c - a), preferred((a + b + c) / 3.0));
  }
  if (agreement < 0.0)
    for (std::size_t t = piece_start_; t < triangles_.size(); ++t) std::swap(triangles_[t][1], triangles_[t][2]);
  piece_start_ = triangles_.size();
}

TriangleMesh MeshBuilder::finish(std::string name) {
  TriangleMesh mesh;
  mesh.name = std::move(name);
  mesh.vertices = std::move(vertices_);
  mesh.triangles = std::move(triangles_);
  vertices_.clear();
  triangles_.clear();
  piece_start_ = 0;
  return mesh;
}

void add_loft(MeshBuilder& mb, const std::vector<std::vector<Vec3>>& loops, bool ring, bool caps) {
  if (loops.size() < 2) throw std::logic_error("add_loft: needs at least two loops");
  std::size_t m = 0;
  for (const auto& loop : loops) m = std::max(m, loop.size());
  for (std::size_t k = 0; k < loops.size(); ++k) {
    const bool end = k == 0 || k + 1 == loops.size();
    if (loops[k].size() != m && !(end && !ring && loops[k].size() == 1))
      throw std::logic_error("add_loft: loops of different sizes");
  }
  if (m < 3) throw std::logic_error("add_loft: loops need at least 3 points");

  std::vector<std::vector<std::int32_t>> ids(loops.size());
  for (std::size_t k = 0; k < loops.size(); ++k)
    for (const Vec3& p : loops[k]) ids[k].push_back(mb.vertex(p));
  auto at = [&](std::size_t k, std::size_t i) { return ids[k].size() == 1 ? ids[k][0] : ids[k][i % m]; };

  const std::size_t bands = ring ? loops.size() : loops.size() - 1;
  for (std::size_t k = 0; k < bands; ++k) {
    const std::size_t k1 = (k + 1) % loops.size();
    for (std::size_t i = 0; i < m; ++i) {
      const std::int32_t a = at(k, i), b = at(k, i + 1), c = at(k1, i + 1), d = at(k1, i);
      if (ids[k].size() == 1) {
        mb.triangle(a, c, d);  // apex first
      } else if (ids[k1].size() == 1) {
        mb.triangle(a, b, c);  // apex last
      } else {
        mb.quad(a, b, c, d);
      }
    }
  }
  if (ring || !caps) return;
  // Caps use each end loop's edges in the direction opposite to the bands, so that every edge
  // of the closed piece is used once each way.
  auto cap = [&](std::size_t k, bool first) {
    if (ids[k].size() == 1) return;  // an apex closes itself
    if (m > 4) {
      Vec3 c{};
      for (const Vec3& p : loops[k]) c += p;
      const std::int32_t centre = mb.vertex(c / static_cast<double>(m));
      for (std::size_t i = 0; i < m; ++i) {
        if (first) mb.triangle(centre, at(k, i + 1), at(k, i));
        else mb.triangle(centre, at(k, i), at(k, i + 1));
      }
    } else {
      for (std::size_t i = 1; i + 1 < m; ++i) {
        if (first) mb.triangle(at(k, 0), at(k, i + 1), at(k, i));
        else mb.triangle(at(k, 0), at(k, i), at(k, i + 1));
      }
    }
  };
  cap(0, true);
  cap(loops.size() - 1, false);
}

void add_extrusion(MeshBuilder& mb, const FlatRegion& region, double z0, double z1) {
  if (!(z1 > z0)) throw std::logic_error("add_extrusion: z1 must exceed z0");
  std::vector<std::int32_t> bottom, top;
  for (const auto& p : region.points) {
    bottom.push_back(mb.vertex({p[0], p[1], z0}));
    top.push_back(mb.vertex({p[0], p[1], z1}));
  }
  std::set<std::pair<std::int32_t, std::int32_t>> directed;
  for (const auto& t : region.triangles)
    for (int k = 0; k < 3; ++k) directed.insert({t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]});
  for (const auto& t : region.triangles) {
    const auto i = static_cast<std::size_t>(t[0]), j = static_cast<std::size_t>(t[1]), k = static_cast<std::size_t>(t[2]);
    mb.triangle(top[i], top[j], top[k]);
    mb.triangle(bottom[i], bottom[k], bottom[j]);
  }
  // A boundary edge a -> b (interior on its left, seen from +z) gets the wall quad
  // (a0, b0, b1, a1), whose normal points to the right of a -> b: out of the region.
  for (const auto& [a, b] : directed) {
    if (directed.count({b, a}) != 0) continue;
    const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
    mb.quad(bottom[ia], bottom[ib], top[ib], top[ia]);
  }
}

std::vector<Vec3> circle_loop(const Vec3& c, const Vec3& u, const Vec3& v, double r, int sides, double phase) {
  std::vector<Vec3> loop;
  loop.reserve(static_cast<std::size_t>(sides));
  for (int k = 0; k < sides; ++k) {
    const double a = phase + 2.0 * std::numbers::pi * k / sides;
    loop.push_back(c + r * std::cos(a) * u + r * std::sin(a) * v);
  }
  return loop;
}

// ------------------------------------------------------------------------------------------

namespace {

std::array<Vec3, 3> corners(const TriangleMesh& mesh, std::size_t t) {
  const auto& tri = mesh.triangles[t];
  return {mesh.vertices[static_cast<std::size_t>(tri[0])], mesh.vertices[static_cast<std::size_t>(tri[1])],
          mesh.vertices[static_cast<std::size_t>(tri[2])]};
}

}  // namespace

double triangle_area(const TriangleMesh& mesh, std::size_t t) {
  const auto [a, b, c] = corners(mesh, t);
  return 0.5 * norm(cross(b - a, c - a));
}

double surface_area(const TriangleMesh& mesh) {
  double area = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) area += triangle_area(mesh, t);
  return area;
}

double signed_volume(const TriangleMesh& mesh) {
  double six_volume = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto [a, b, c] = corners(mesh, t);
    six_volume += dot(a, cross(b, c));
  }
  return six_volume / 6.0;
}

EdgeCensus edge_census(const TriangleMesh& mesh) {
  // Per undirected edge: uses in the direction low -> high index and high -> low.
  std::map<std::pair<std::int32_t, std::int32_t>, std::pair<int, int>> uses;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      auto& u = uses[{std::min(a, b), std::max(a, b)}];
      (a < b ? u.first : u.second) += 1;
    }
  EdgeCensus census;
  census.edges = uses.size();
  for (const auto& [edge, u] : uses) {
    const int total = u.first + u.second;
    if (total == 1) ++census.open;
    else if (total > 2) ++census.non_manifold;
    else if (u.first != 1) ++census.misoriented;
  }
  return census;
}

std::size_t duplicate_triangle_count(const TriangleMesh& mesh) {
  std::set<std::array<std::array<double, 3>, 3>> seen;
  std::size_t duplicates = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto c = corners(mesh, t);
    std::array<std::array<double, 3>, 3> key;
    for (std::size_t k = 0; k < 3; ++k) key[k] = {c[k].x, c[k].y, c[k].z};
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) ++duplicates;
  }
  return duplicates;
}

double smallest_relative_height(const TriangleMesh& mesh) {
  double smallest = std::sqrt(3.0) / 2.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto [a, b, c] = corners(mesh, t);
    const double longest2 = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
    const double rel = longest2 > 0.0 ? norm(cross(b - a, c - a)) / longest2 : 0.0;
    smallest = std::min(smallest, rel);
  }
  return smallest;
}

std::vector<int> piece_of_triangle(const TriangleMesh& mesh, int* piece_count) {
  // Union-find over vertices joined by triangles.
  std::vector<std::int32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::int32_t x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
      x = parent[static_cast<std::size_t>(x)];
    }
    return x;
  };
  for (const auto& t : mesh.triangles) {
    const std::int32_t r0 = find(t[0]);
    for (int k = 1; k < 3; ++k) {
      const std::int32_t r = find(t[static_cast<std::size_t>(k)]);
      if (r != r0) parent[static_cast<std::size_t>(r)] = r0;
    }
  }
  std::map<std::int32_t, int> id_of_root;
  std::vector<int> piece(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto [it, inserted] = id_of_root.try_emplace(find(mesh.triangles[t][0]), static_cast<int>(id_of_root.size()));
    piece[t] = it->second;
  }
  if (piece_count != nullptr) *piece_count = static_cast<int>(id_of_root.size());
  return piece;
}

}  // namespace wheatdem::geometry
