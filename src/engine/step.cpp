#include "engine/step.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include <omp.h>

#include "engine/contact_law.hpp"
#include "engine/geometry.hpp"
#include "engine/neighbour.hpp"
#include "engine/parallel.hpp"

namespace wheatdem {
namespace {

// Sphere-sphere contacts go through the contact law in batches of touching pairs: a scalar
// pass gathers each pair's inputs into lane arrays, one vectorised loop applies the law to the
// whole batch, and a scalar pass scatters forces and history back. Gathering once and running
// the law lane-parallel is what makes the pair stage several times cheaper than calling the
// law pair by pair (docs/performance.md).
constexpr int kBatch = 128;

struct alignas(64) PairBatch {
  std::int32_t pair[kBatch], i[kBatch], j[kBatch];
  double dx[kBatch], dy[kBatch], dz[kBatch];   // x_i - x_j, m
  double ri[kBatch], rj[kBatch];               // m
  double vx[kBatch], vy[kBatch], vz[kBatch];   // v_i - v_j, m/s
  double wix[kBatch], wiy[kBatch], wiz[kBatch], wjx[kBatch], wjy[kBatch], wjz[kBatch];  // rad/s
  double inv_mi[kBatch], inv_mj[kBatch];       // 1/kg
  double e_star[kBatch], g_star[kBatch], beta[kBatch], mu[kBatch], mu_r[kBatch];
  double sx[kBatch], sy[kBatch], sz[kBatch];   // shear spring in, then out, m
  double mx[kBatch], my[kBatch], mz[kBatch];   // rolling torque in, then out, N m
  double fx[kBatch], fy[kBatch], fz[kBatch];   // force on i, N
  double tix[kBatch], tiy[kBatch], tiz[kBatch], tjx[kBatch], tjy[kBatch], tjz[kBatch];  // N m
  double overlap_ratio[kBatch];
};

template <RollingModel kRolling>
void contact_batch(PairBatch& b, int count, double fn_floor, double dt) {
#pragma GCC ivdep
  for (int l = 0; l < count; ++l) {
    const Vec3 d{b.dx[l], b.dy[l], b.dz[l]};
    const double rsum = b.ri[l] + b.rj[l];
    const double dist = std::sqrt(norm2(d));
    ContactKinematics kin;
    kin.normal = d * (1.0 / dist);
    kin.overlap = rsum - dist;
    kin.arm_i = b.ri[l] - 0.5 * kin.overlap;
    kin.arm_j = b.rj[l] - 0.5 * kin.overlap;
    kin.omega_i = {b.wix[l], b.wiy[l], b.wiz[l]};
    kin.omega_j = {b.wjx[l], b.wjy[l], b.wjz[l]};
    kin.omega_rel = kin.omega_i - kin.omega_j;
    // Contact points: c_i - arm_i n and c_j + arm_j n.
    kin.v_rel = Vec3{b.vx[l], b.vy[l], b.vz[l]} - cross(kin.arm_i * kin.omega_i + kin.arm_j * kin.omega_j, kin.normal);
    kin.r_eff = b.ri[l] * b.rj[l] / rsum;
    kin.m_eff = 1.0 / (b.inv_mi[l] + b.inv_mj[l]);
    PairCoefficients c;
    c.e_star = b.e_star[l];
    c.g_star = b.g_star[l];
    c.beta = b.beta[l];
    c.friction = b.mu[l];
    c.rolling_friction = b.mu_r[l];
    ContactHistory h0;
    h0.shear = {b.sx[l], b.sy[l], b.sz[l]};
    h0.roll_torque = {b.mx[l], b.my[l], b.mz[l]};
    const ContactUpdate u = hertz_mindlin_t<kRolling>(kin, c, h0, dt, fn_floor);
    const ContactForces& f = u.forces;
    const ContactHistory& h = u.history;
    b.sx[l] = h.shear.x;
    b.sy[l] = h.shear.y;
    b.sz[l] = h.shear.z;
    b.mx[l] = h.roll_torque.x;
    b.my[l] = h.roll_torque.y;
    b.mz[l] = h.roll_torque.z;
    b.fx[l] = f.force_on_i.x;
    b.fy[l] = f.force_on_i.y;
    b.fz[l] = f.force_on_i.z;
    b.tix[l] = f.torque_i.x;
    b.tiy[l] = f.torque_i.y;
    b.tiz[l] = f.torque_i.z;
    b.tjx[l] = f.torque_j.x;
    b.tjy[l] = f.torque_j.y;
    b.tjz[l] = f.torque_j.z;
    b.overlap_ratio[l] = kin.overlap / (b.ri[l] < b.rj[l] ? b.ri[l] : b.rj[l]);
  }
}

// Sphere-sphere contacts, Newton's third law applied at once. Thread t owns the sphere slots
// [lo_t, hi_t) and is the only one to write their force and torque; since the list holds each
// pair once with j > i, a pair whose j falls beyond hi_t is queued and applied after the
// parallel loop, in thread order. The result is bit-identical run to run for a given thread
// count (and with one thread nothing is queued). Gravity seeds the force.
template <RollingModel kRolling>
void pair_stage_t(const Model& model, State& s) {
  NeighbourList& nl = s.neighbours;
  const std::int64_t n = static_cast<std::int64_t>(s.sphere_count());
  const Vec3* x = s.position.data();
  const Vec3* v = s.velocity.data();
  const Vec3* w = s.omega.data();
  const double* r = s.radius.data();
  const double* m = s.mass.data();
  const double* inv_m = s.inv_mass.data();
  const std::int32_t* mat = s.material.data();
  const std::int32_t* row = nl.row_start.data();
  const std::int32_t* partner = nl.partner.data();
  ContactHistory* hist = nl.history.data();
  std::uint8_t* touching = nl.touching.data();
  Vec3* force = s.force.data();
  Vec3* torque = s.torque.data();
  const Vec3 g = model.gravity;
  const double dt = model.dt;
  const double fn_floor = normal_force_floor(model.contact);
  const int nmat = model.material_count();
  const PairCoefficients* pairs = model.pairs.data();
  const int team = n > kParallelMinSpheres ? omp_get_max_threads() : 1;
  if (static_cast<int>(nl.deferred.size()) < team) nl.deferred.resize(static_cast<std::size_t>(team));
  if (static_cast<int>(nl.batch_storage.size()) < team * static_cast<int>(sizeof(PairBatch) + 64))
    nl.batch_storage.resize(static_cast<std::size_t>(team) * (sizeof(PairBatch) + 64));
  double max_ratio = 0.0;

#pragma omp parallel num_threads(team) reduction(max : max_ratio)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::int64_t lo = n * t / nt, hi = n * (t + 1) / nt;
    std::vector<DeferredPairForce>& deferred = nl.deferred[static_cast<std::size_t>(t)];
    deferred.clear();
    unsigned char* raw = nl.batch_storage.data() + static_cast<std::size_t>(t) * (sizeof(PairBatch) + 64);
    PairBatch& b = *reinterpret_cast<PairBatch*>(raw + (64 - reinterpret_cast<std::uintptr_t>(raw) % 64) % 64);
    int nb = 0;
    auto flush = [&] {
      contact_batch<kRolling>(b, nb, fn_floor, dt);
      for (int l = 0; l < nb; ++l) {
        const std::int32_t i = b.i[l], j = b.j[l], k = b.pair[l];
        hist[k].shear = {b.sx[l], b.sy[l], b.sz[l]};
        hist[k].roll_torque = {b.mx[l], b.my[l], b.mz[l]};
        const Vec3 f{b.fx[l], b.fy[l], b.fz[l]};
        const Vec3 tj{b.tjx[l], b.tjy[l], b.tjz[l]};
        force[i] += f;
        torque[i] += Vec3{b.tix[l], b.tiy[l], b.tiz[l]};
        if (j < hi) {
          force[j] -= f;
          torque[j] += tj;
        } else {
          deferred.push_back({j, f, tj});
        }
        max_ratio = std::max(max_ratio, b.overlap_ratio[l]);
      }
      nb = 0;
    };
    for (std::int64_t i = lo; i < hi; ++i) {
      force[i] = m[i] * g;
      torque[i] = Vec3{};
    }
    for (std::int64_t i = lo; i < hi; ++i) {
      const Vec3 xi = x[i], vi = v[i], wi = w[i];
      const double ri = r[i], inv_mi = inv_m[i];
      const PairCoefficients* pair_row = pairs + static_cast<std::ptrdiff_t>(mat[i]) * nmat;
      for (std::int32_t k = row[i]; k < row[i + 1]; ++k) {
        const std::int32_t j = partner[k];
        const Vec3 d = xi - x[j];
        const double rsum = ri + r[j];
        if (norm2(d) >= rsum * rsum) {
          if (touching[k]) {
            touching[k] = 0;
            hist[k] = ContactHistory{};
          }
          continue;
        }
        touching[k] = 1;
        b.pair[nb] = k;
        b.i[nb] = static_cast<std::int32_t>(i);
        b.j[nb] = j;
        b.dx[nb] = d.x;
        b.dy[nb] = d.y;
        b.dz[nb] = d.z;
        b.ri[nb] = ri;
        b.rj[nb] = r[j];
        const Vec3 dv = vi - v[j];
        b.vx[nb] = dv.x;
        b.vy[nb] = dv.y;
        b.vz[nb] = dv.z;
        b.wix[nb] = wi.x;
        b.wiy[nb] = wi.y;
        b.wiz[nb] = wi.z;
        b.wjx[nb] = w[j].x;
        b.wjy[nb] = w[j].y;
        b.wjz[nb] = w[j].z;
        b.inv_mi[nb] = inv_mi;
        b.inv_mj[nb] = inv_m[j];
        const PairCoefficients& c = pair_row[mat[j]];
        b.e_star[nb] = c.e_star;
        b.g_star[nb] = c.g_star;
        b.beta[nb] = c.beta;
        b.mu[nb] = c.friction;
        b.mu_r[nb] = c.rolling_friction;
        b.sx[nb] = hist[k].shear.x;
        b.sy[nb] = hist[k].shear.y;
        b.sz[nb] = hist[k].shear.z;
        b.mx[nb] = hist[k].roll_torque.x;
        b.my[nb] = hist[k].roll_torque.y;
        b.mz[nb] = hist[k].roll_torque.z;
        if (++nb == kBatch) flush();
      }
    }
    if (nb > 0) flush();
  }
  for (int t = 0; t < team; ++t)
    for (const DeferredPairForce& d : nl.deferred[static_cast<std::size_t>(t)]) {
      force[d.j] -= d.force_on_i;
      torque[d.j] += d.torque_j;
    }
  s.status.max_overlap_ratio = std::max(s.status.max_overlap_ratio, max_ratio);
}

void pair_stage(const Model& model, State& s) {
  switch (model.contact.rolling) {
    case RollingModel::kConstantTorque: return pair_stage_t<RollingModel::kConstantTorque>(model, s);
    case RollingModel::kEpsd2: return pair_stage_t<RollingModel::kEpsd2>(model, s);
    case RollingModel::kNone: return pair_stage_t<RollingModel::kNone>(model, s);
  }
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

// The wall contacts of one sphere in one step: matches each new contact with last step's
// history and applies the contact law. New contacts are collected apart from the old slots,
// which are still read for history matching, and copied back at the end.
struct WallSweep {
  const Model& model;
  const State& s;
  std::size_t i;
  const WallContact* old;
  int old_count;
  double dt;
  ContactOptions options;
  Vec3 xi;
  double ri;
  int nfresh = 0;
  std::int64_t overflow = 0;
  alignas(WallContact) unsigned char storage[sizeof(WallContact) * kMaxWallContacts];  // left uninitialised
  WallContact* fresh = reinterpret_cast<WallContact*>(storage);

  WallSweep(const Model& m, const State& st, std::size_t slot, const WallContact* old_slots, int n_old, double step,
            ContactOptions opt)
      : model(m), s(st), i(slot), old(old_slots), old_count(n_old), dt(step), options(opt),
        xi(st.position[slot]), ri(st.radius[slot]) {}

  void add(const WallCandidate& c, int wall_material, Vec3& f, Vec3& t) {
    if (nfresh == kMaxWallContacts) {
      ++overflow;
      return;
    }
    // History: the same triangle (or plane) as last step, else a contact of the same wall
    // whose normal has hardly turned (the sphere slid onto a neighbouring triangle).
    int match = -1;
    for (int o = 0; o < old_count; ++o)
      if (old[o].wall == c.wall && old[o].triangle == c.triangle) {
        match = o;
        break;
      }
    if (match < 0)
      for (int o = 0; o < old_count; ++o)
        if (old[o].wall == c.wall && dot(old[o].normal, c.normal) > 0.95) {
          match = o;
          break;
        }
    WallContact& wc = *new (&fresh[nfresh++]) WallContact;
    wc.wall = c.wall;
    wc.triangle = c.triangle;
    wc.normal = c.normal;
    if (match >= 0) wc.history = old[match].history;

    const Vec3 wi = s.omega[i];
    ContactKinematics kin;
    kin.normal = c.normal;
    kin.overlap = ri - c.distance;
    kin.arm_i = c.distance;
    kin.arm_j = 0.0;
    kin.omega_i = wi;
    kin.omega_j = Vec3{};
    kin.omega_rel = wi;
    kin.v_rel = s.velocity[i] - cross(kin.arm_i * wi, kin.normal);
    kin.r_eff = ri;
    kin.m_eff = s.mass[i];
    const ContactForces cf = hertz_mindlin(kin, model.pair(s.material[i], wall_material), options, dt, wc.history);
    f += cf.force_on_i;
    t += cf.torque_i;
  }
};

// Plane and mesh contacts, per sphere (each thread writes only its own spheres).
void wall_stage(const Model& model, State& s) {
  const std::int64_t n = static_cast<std::int64_t>(s.sphere_count());
  const double dt = model.dt;
  const ContactOptions options = model.contact;
  const int nplane = static_cast<int>(model.planes.size());
  const bool have_walls = nplane > 0 || !model.meshes.empty();
  if (!have_walls) return;
  const TriangleCandidates& tc = s.triangle_candidates;
  const bool have_candidates = tc.row_start.size() == static_cast<std::size_t>(n) + 1;
  std::int64_t overflow = 0;
  Vec3 plane_point[64], plane_normal[64];
  const int nquick = std::min(nplane, 64);
  for (int p = 0; p < nquick; ++p) {
    plane_point[p] = model.planes[static_cast<std::size_t>(p)].point;
    plane_normal[p] = model.planes[static_cast<std::size_t>(p)].normal;
  }

#pragma omp parallel for schedule(static) reduction(+ : overflow) if (n > kParallelMinSpheres)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3 f{}, t{};
    // Fast exit for the many spheres that touch no wall and held no wall contact last step.
    if (s.wall_count[i] == 0 && !(have_candidates && tc.row_start[i] != tc.row_start[i + 1])) {
      const Vec3 xi = s.position[i];
      const double ri = s.radius[i];
      bool near = false;
      for (int p = 0; p < nquick; ++p) {
        const double d = dot(xi - plane_point[p], plane_normal[p]);
        near |= (d < ri) & (d > -ri);
      }
      if (!near && nquick == nplane) continue;
    }
    if (have_walls) {
      WallContact* slots = &s.wall_contacts[static_cast<std::size_t>(i) * kMaxWallContacts];
      WallSweep sweep{model, s, static_cast<std::size_t>(i), slots, s.wall_count[i], dt, options};
      for (int p = 0; p < nplane; ++p) {
        const Plane& pl = model.planes[static_cast<std::size_t>(p)];
        const double d = dot(sweep.xi - pl.point, pl.normal);
        // One-sided: a sphere more than a radius behind the plane is not its business.
        if (d >= sweep.ri || d <= -sweep.ri) continue;
        sweep.add({p, -1, d, sweep.xi - d * pl.normal, pl.normal}, pl.material, f, t);
      }
      if (have_candidates && tc.row_start[i] != tc.row_start[i + 1]) {
        // Mesh contacts go through the double-push filter, so collect them first.
        alignas(WallCandidate) unsigned char storage[sizeof(WallCandidate) * kMaxCandidates];
        WallCandidate* cand = reinterpret_cast<WallCandidate*>(storage);
        int nc = 0;
        for (std::int32_t q = tc.row_start[i]; q < tc.row_start[i + 1]; ++q) {
          const TriangleMesh& mesh = model.meshes[static_cast<std::size_t>(tc.mesh[q])];
          const auto& tri = mesh.triangles[static_cast<std::size_t>(tc.triangle[q])];
          const ClosestPoint cp = closest_point_on_triangle(sweep.xi, mesh.vertices[tri[0]], mesh.vertices[tri[1]],
                                                            mesh.vertices[tri[2]]);
          const Vec3 d = sweep.xi - cp.point;
          const double d2 = norm2(d);
          if (d2 >= sweep.ri * sweep.ri || d2 == 0.0) continue;
          const double dist = std::sqrt(d2);
          if (nc == kMaxCandidates) {
            ++overflow;
            break;
          }
          new (&cand[nc++]) WallCandidate{nplane + tc.mesh[q], tc.triangle[q], dist, cp.point, d / dist};
        }
        nc = filter_wall_candidates(cand, nc, 1e-9 * sweep.ri);
        for (int q = 0; q < nc; ++q)
          sweep.add(cand[q], model.meshes[static_cast<std::size_t>(cand[q].wall - nplane)].material, f, t);
      }
      overflow += sweep.overflow;
      for (int q = 0; q < sweep.nfresh; ++q) slots[q] = sweep.fresh[q];
      s.wall_count[i] = static_cast<std::uint8_t>(sweep.nfresh);
    }
    s.force[i] += f;
    s.torque[i] += t;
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
  wall_stage(model, s);
  s.forces_ready = true;
}

void step(const Model& model, State& s) {
  if (!s.forces_ready) compute_forces(model, s);
  kick_drift(model, s);
  if (neighbour_list_stale(s)) build_neighbours(model, s);
  pair_stage(model, s);
  wall_stage(model, s);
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
