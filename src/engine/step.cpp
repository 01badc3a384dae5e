#include "engine/step.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "engine/contact_law.hpp"
#include "engine/geometry.hpp"
#include "engine/neighbour.hpp"
#include "engine/parallel.hpp"

namespace wheatdem {
namespace {

void pair_stage(const Model& model, State& s) {
  NeighbourList& nl = s.neighbours;
  const std::int64_t n = static_cast<std::int64_t>(s.sphere_count());
  const Vec3* x = s.position.data();
  const Vec3* v = s.velocity.data();
  const Vec3* w = s.omega.data();
  const double* r = s.radius.data();
  const double* inv_m = s.inv_mass.data();
  const std::int32_t* mat = s.material.data();
  const std::int32_t* row = nl.row_start.data();
  const std::int32_t* partner = nl.partner.data();
  ContactHistory* hist = nl.history.data();
  std::uint8_t* touching = nl.touching.data();
  PairOutput* out = nl.output.data();
  const double dt = model.dt;
  const ContactOptions options = model.contact;
  const int nmat = model.material_count();
  const PairCoefficients* pairs = model.pairs.data();
  double max_ratio = 0.0;

#pragma omp parallel for schedule(static) reduction(max : max_ratio) if (n > kParallelMinSpheres)
  for (std::int64_t i = 0; i < n; ++i) {
    const Vec3 xi = x[i], vi = v[i], wi = w[i];
    const double ri = r[i], inv_mi = inv_m[i];
    const PairCoefficients* pair_row = pairs + static_cast<std::ptrdiff_t>(mat[i]) * nmat;
    for (std::int32_t k = row[i]; k < row[i + 1]; ++k) {
      const std::int32_t j = partner[k];
      const Vec3 d = xi - x[j];
      const double rsum = ri + r[j];
      const double dist2 = norm2(d);
      if (dist2 >= rsum * rsum) {
        if (touching[k]) {
          touching[k] = 0;
          hist[k] = ContactHistory{};
        }
        continue;
      }
      const double dist = std::sqrt(dist2);
      ContactKinematics kin;
      kin.normal = d / dist;
      kin.overlap = rsum - dist;
      kin.arm_i = ri - 0.5 * kin.overlap;
      kin.arm_j = r[j] - 0.5 * kin.overlap;
      kin.omega_i = wi;
      kin.omega_j = w[j];
      kin.omega_rel = wi - w[j];
      // Contact points: c_i - arm_i n and c_j + arm_j n.
      kin.v_rel = vi - v[j] - cross(kin.arm_i * wi + kin.arm_j * w[j], kin.normal);
      kin.r_eff = ri * r[j] / rsum;
      kin.m_eff = 1.0 / (inv_mi + inv_m[j]);
      const ContactForces f = hertz_mindlin(kin, pair_row[mat[j]], options, dt, hist[k]);
      out[k] = PairOutput{f.force_on_i, f.torque_i, f.torque_j};
      touching[k] = 1;
      max_ratio = std::max(max_ratio, kin.overlap / std::min(ri, r[j]));
    }
  }
  s.status.max_overlap_ratio = std::max(s.status.max_overlap_ratio, max_ratio);
}

// One candidate wall contact of a sphere, before the double-push filter.
struct WallCandidate {
  std::int32_t wall;
  std::int32_t triangle;
  double distance;  // centre to contact point, m
  Vec3 point;       // contact point on the wall, m
  Vec3 normal;      // unit, wall to sphere centre
};

inline constexpr int kMaxCandidates = 24;

// Keeps, per wall, only contacts that are not shadowed by a nearer one: a contact whose
// point lies on or behind the tangent plane of an accepted nearer contact of the same wall is
// the same push seen through a neighbouring triangle (shared edge or vertex, or a coplanar
// neighbour) and is dropped; one in front of it is a genuine second contact (a concave corner).
int filter_wall_candidates(WallCandidate* c, int count, double tolerance) {
  std::sort(c, c + count, [](const WallCandidate& a, const WallCandidate& b) {
    if (a.wall != b.wall) return a.wall < b.wall;
    if (a.distance != b.distance) return a.distance < b.distance;
    return a.triangle < b.triangle;
  });
  int kept = 0;
  for (int q = 0; q < count; ++q) {
    bool shadowed = false;
    for (int p = 0; p < kept && !shadowed; ++p)
      if (c[p].wall == c[q].wall && dot(c[q].point - c[p].point, c[p].normal) <= tolerance) shadowed = true;
    if (!shadowed) c[kept++] = c[q];
  }
  return kept;
}

void gather_stage(const Model& model, State& s) {
  const NeighbourList& nl = s.neighbours;
  const std::int64_t n = static_cast<std::int64_t>(s.sphere_count());
  const std::int32_t* row = nl.row_start.data();
  const std::int32_t* col = nl.col_start.data();
  const std::int32_t* col_pair = nl.col_pair.data();
  const std::uint8_t* touching = nl.touching.data();
  const PairOutput* out = nl.output.data();
  const Vec3 g = model.gravity;
  const double dt = model.dt;
  const ContactOptions options = model.contact;
  const int nplane = static_cast<int>(model.planes.size());
  const bool have_walls = nplane > 0 || !model.meshes.empty();
  const TriangleCandidates& tc = s.triangle_candidates;
  const bool have_candidates = tc.row_start.size() == static_cast<std::size_t>(n) + 1;
  std::int64_t overflow = 0;

#pragma omp parallel for schedule(static) reduction(+ : overflow) if (n > kParallelMinSpheres)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3 f = s.mass[i] * g;
    Vec3 t{};
    for (std::int32_t k = row[i]; k < row[i + 1]; ++k) {
      if (!touching[k]) continue;
      f += out[k].force_on_i;
      t += out[k].torque_i;
    }
    for (std::int32_t q = col[i]; q < col[i + 1]; ++q) {
      const std::int32_t k = col_pair[q];
      if (!touching[k]) continue;
      f -= out[k].force_on_i;
      t += out[k].torque_j;
    }

    if (have_walls) {
      const Vec3 xi = s.position[i];
      const double ri = s.radius[i];
      WallCandidate cand[kMaxCandidates];
      int nc = 0;
      for (int p = 0; p < nplane; ++p) {
        const Plane& pl = model.planes[static_cast<std::size_t>(p)];
        const double d = dot(xi - pl.point, pl.normal);
        // One-sided: a sphere more than a radius behind the plane is not its business.
        if (d >= ri || d <= -ri) continue;
        if (nc < kMaxCandidates) cand[nc++] = {p, -1, d, xi - d * pl.normal, pl.normal};
      }
      if (have_candidates) {
        for (std::int32_t q = tc.row_start[i]; q < tc.row_start[i + 1]; ++q) {
          const TriangleMesh& mesh = model.meshes[static_cast<std::size_t>(tc.mesh[q])];
          const auto& tri = mesh.triangles[static_cast<std::size_t>(tc.triangle[q])];
          const ClosestPoint cp =
              closest_point_on_triangle(xi, mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
          const Vec3 d = xi - cp.point;
          const double d2 = norm2(d);
          if (d2 >= ri * ri || d2 == 0.0) continue;
          const double dist = std::sqrt(d2);
          if (nc < kMaxCandidates) cand[nc++] = {nplane + tc.mesh[q], tc.triangle[q], dist, cp.point, d / dist};
        }
      }
      WallContact* slots = &s.wall_contacts[static_cast<std::size_t>(i) * kMaxWallContacts];
      const int old_count = s.wall_count[i];
      WallContact fresh[kMaxWallContacts];
      int nfresh = 0;
      if (nc > 0) {
        nc = filter_wall_candidates(cand, nc, 1e-9 * ri);
        const Vec3 vi = s.velocity[i], wi = s.omega[i];
        for (int q = 0; q < nc; ++q) {
          if (nfresh == kMaxWallContacts) {
            ++overflow;
            break;
          }
          const WallCandidate& c = cand[q];
          // History: the same triangle (or plane) as last step, else a contact of the same wall
          // whose normal has hardly turned (the sphere slid onto a neighbouring triangle).
          WallContact wc;
          wc.wall = c.wall;
          wc.triangle = c.triangle;
          wc.normal = c.normal;
          int match = -1;
          for (int o = 0; o < old_count; ++o)
            if (slots[o].wall == c.wall && slots[o].triangle == c.triangle) { match = o; break; }
          if (match < 0)
            for (int o = 0; o < old_count; ++o)
              if (slots[o].wall == c.wall && dot(slots[o].normal, c.normal) > 0.95) { match = o; break; }
          if (match >= 0) wc.history = slots[match].history;

          const int material = c.wall < nplane ? model.planes[static_cast<std::size_t>(c.wall)].material
                                               : model.meshes[static_cast<std::size_t>(c.wall - nplane)].material;
          ContactKinematics kin;
          kin.normal = c.normal;
          kin.overlap = ri - c.distance;
          kin.arm_i = c.distance;
          kin.arm_j = 0.0;
          kin.omega_i = wi;
          kin.omega_j = Vec3{};
          kin.omega_rel = wi;
          kin.v_rel = vi - cross(kin.arm_i * wi, kin.normal);
          kin.r_eff = ri;
          kin.m_eff = s.mass[i];
          const ContactForces cf = hertz_mindlin(kin, model.pair(s.material[i], material), options, dt, wc.history);
          f += cf.force_on_i;
          t += cf.torque_i;
          fresh[nfresh++] = wc;
        }
      }
      for (int q = 0; q < nfresh; ++q) slots[q] = fresh[q];
      s.wall_count[i] = static_cast<std::uint8_t>(nfresh);
    }
    s.force[i] = f;
    s.torque[i] = t;
  }
  s.status.wall_slots_overflow += overflow;
}

void kick(const Model& model, State& s) {
  const std::int64_t n = static_cast<std::int64_t>(s.sphere_count());
  const double h = 0.5 * model.dt;
#pragma omp parallel for schedule(static) if (n > kParallelMinSpheres)
  for (std::int64_t i = 0; i < n; ++i) {
    s.velocity[i] += (h * s.inv_mass[i]) * s.force[i];
    s.omega[i] += (h * s.inv_inertia[i]) * s.torque[i];
  }
}

void kick_drift(const Model& model, State& s) {
  const std::int64_t n = static_cast<std::int64_t>(s.sphere_count());
  const double h = 0.5 * model.dt, dt = model.dt;
  std::int64_t bad = 0;
#pragma omp parallel for schedule(static) reduction(+ : bad) if (n > kParallelMinSpheres)
  for (std::int64_t i = 0; i < n; ++i) {
    s.velocity[i] += (h * s.inv_mass[i]) * s.force[i];
    s.omega[i] += (h * s.inv_inertia[i]) * s.torque[i];
    s.position[i] += dt * s.velocity[i];
    const Vec3& p = s.position[i];
    if (!std::isfinite(p.x + p.y + p.z)) ++bad;
  }
  s.status.nan_spheres = bad;
}

}  // namespace

void compute_forces(const Model& model, State& s) {
  if (s.force.size() != s.sphere_count()) s.force.assign(s.sphere_count(), Vec3{});
  if (s.torque.size() != s.sphere_count()) s.torque.assign(s.sphere_count(), Vec3{});
  if (s.wall_count.size() != s.sphere_count()) {
    s.wall_count.assign(s.sphere_count(), 0);
    s.wall_contacts.assign(s.sphere_count() * kMaxWallContacts, WallContact{});
  }
  if (neighbour_list_stale(s)) build_neighbours(model, s);
  pair_stage(model, s);
  gather_stage(model, s);
  s.forces_ready = true;
}

void step(const Model& model, State& s) {
  if (!s.forces_ready) compute_forces(model, s);
  kick_drift(model, s);
  if (neighbour_list_stale(s)) build_neighbours(model, s);
  pair_stage(model, s);
  gather_stage(model, s);
  kick(model, s);
  s.time += model.dt;
  ++s.step;
}

void run_steps(const Model& model, State& state, std::int64_t steps) {
  for (std::int64_t k = 0; k < steps; ++k) step(model, state);
}

double translational_kinetic_energy(const State& s) {
  double e = 0.0;
  for (std::size_t i = 0; i < s.sphere_count(); ++i) e += 0.5 * s.mass[i] * norm2(s.velocity[i]);
  return e;
}

double rotational_kinetic_energy(const State& s) {
  double e = 0.0;
  for (std::size_t i = 0; i < s.sphere_count(); ++i) e += 0.5 * norm2(s.omega[i]) / s.inv_inertia[i];
  return e;
}

double gravitational_potential_energy(const Model& model, const State& s) {
  double e = 0.0;
  for (std::size_t i = 0; i < s.sphere_count(); ++i) e -= s.mass[i] * dot(model.gravity, s.position[i]);
  return e;
}

std::int64_t sphere_contact_count(const State& s) {
  std::int64_t c = 0;
  for (std::uint8_t t : s.neighbours.touching) c += t;
  return c;
}

std::int64_t wall_contact_count(const State& s) {
  std::int64_t c = 0;
  for (std::uint8_t t : s.wall_count) c += t;
  return c;
}

std::uint64_t state_hash(const State& s) {
  std::vector<std::size_t> by_id(s.sphere_count());
  std::iota(by_id.begin(), by_id.end(), std::size_t{0});
  std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return s.sphere_id[a] < s.sphere_id[b]; });
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, std::size_t bytes) {
    const unsigned char* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < bytes; ++k) {
      h ^= c[k];
      h *= 1099511628211ull;
    }
  };
  for (std::size_t i : by_id) {
    mix(&s.sphere_id[i], sizeof(std::int64_t));
    mix(&s.position[i], sizeof(Vec3));
    mix(&s.velocity[i], sizeof(Vec3));
    mix(&s.omega[i], sizeof(Vec3));
  }
  mix(&s.time, sizeof(double));
  return h;
}

}  // namespace wheatdem
