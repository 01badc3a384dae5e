#include "engine/region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "engine/model.hpp"

namespace wheatdem {

RegionShape box_region(const Vec3& lo, const Vec3& hi) {
  RegionShape r;
  r.lo = lo;
  r.hi = hi;
  return r;
}

RegionShape mesh_region(const TriangleMesh& mesh) {
  RegionShape r;
  const double big = std::numeric_limits<double>::max();
  r.lo = {big, big, big};
  r.hi = {-big, -big, -big};
  for (const auto& t : mesh.triangles) {
    std::array<Vec3, 3> c{};
    for (int k = 0; k < 3; ++k) {
      c[static_cast<std::size_t>(k)] = mesh.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
      const Vec3& v = c[static_cast<std::size_t>(k)];
      r.lo = {std::min(r.lo.x, v.x), std::min(r.lo.y, v.y), std::min(r.lo.z, v.z)};
      r.hi = {std::max(r.hi.x, v.x), std::max(r.hi.y, v.y), std::max(r.hi.z, v.z)};
    }
    r.triangles.push_back(c);
  }
  return r;
}

double winding_number(const std::vector<std::array<Vec3, 3>>& triangles, const Vec3& p) {
  // Solid angle of one triangle seen from p (Van Oosterom & Strackee 1983):
  // tan(Omega / 2) = a . (b x c) / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|).
  double sum = 0.0;
  for (const auto& t : triangles) {
    const Vec3 a = t[0] - p, b = t[1] - p, c = t[2] - p;
    const double la = norm(a), lb = norm(b), lc = norm(c);
    const double num = dot(a, cross(b, c));
    const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    sum += 2.0 * std::atan2(num, den);
  }
  return sum / (4.0 * std::numbers::pi);
}

}  // namespace wheatdem
