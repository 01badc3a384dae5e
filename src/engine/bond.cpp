#include "engine/bond.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <omp.h>

#include "engine/model.hpp"
#include "engine/parallel.hpp"
#include "engine/state.hpp"
#include "math/quat.hpp"

namespace wheatdem {

double BondParameters::area() const { return std::numbers::pi * radius * radius; }
double BondParameters::bending_inertia() const { return 0.25 * std::numbers::pi * radius * radius * radius * radius; }
double BondParameters::polar_inertia() const { return 0.5 * std::numbers::pi * radius * radius * radius * radius; }

void validate_bond_parameters(const BondParameters& p) {
  const std::string what = "bond type '" + p.name + "'";
  auto positive = [&](double v, const char* field, const char* unit) {
    if (!(v > 0.0))
      throw std::invalid_argument(what + ": " + field + " is " + std::to_string(v) + " " + unit + "; it must be > 0");
  };
  positive(p.radius, "radius", "m");
  positive(p.normal_stiffness, "normal_stiffness", "N/m^3");
  positive(p.shear_stiffness, "shear_stiffness", "N/m^3");
  positive(p.tensile_strength, "tensile_strength", "Pa");
  positive(p.shear_strength, "shear_strength", "Pa");
  if (!(p.damping >= 0.0)) throw std::invalid_argument(what + ": damping must be >= 0 (fraction of critical)");
}

std::int64_t add_bond(const Model& model, State& s, std::int64_t a, std::int64_t b, int type) {
  const std::string what = "bond between spheres " + std::to_string(a) + " and " + std::to_string(b);
  if (type < 0 || type >= static_cast<int>(model.bond_types.size()))
    throw std::invalid_argument(what + ": no bond type " + std::to_string(type) + " (the model has " +
                                std::to_string(model.bond_types.size()) + ")");
  validate_bond_parameters(model.bond_types[static_cast<std::size_t>(type)]);
  for (const std::int64_t id : {a, b})
    if (id < 0 || id >= s.next_sphere_id || s.slot_of_id[static_cast<std::size_t>(id)] < 0)
      throw std::invalid_argument(what + ": there is no sphere " + std::to_string(id) + " (ids run 0.." +
                                  std::to_string(s.next_sphere_id - 1) + ")");
  if (a == b) throw std::invalid_argument(what + ": a sphere cannot be bonded to itself");
  const std::size_t ka = static_cast<std::size_t>(s.slot_of_id[static_cast<std::size_t>(a)]);
  const std::size_t kb = static_cast<std::size_t>(s.slot_of_id[static_cast<std::size_t>(b)]);
  if (s.sphere_body[ka] >= 0 && s.sphere_body[ka] == s.sphere_body[kb])
    throw std::invalid_argument(what + ": both belong to body " + std::to_string(s.sphere_body[ka]) +
                                "; a bond joins spheres of different bodies (a body is rigid already)");
  const Vec3 d = s.position[ka] - s.position[kb];
  if (!(norm2(d) > 0.0)) throw std::invalid_argument(what + ": the two spheres have the same centre");
  BondState& bs = s.bonds;
  bs.sphere_a.push_back(a);
  bs.sphere_b.push_back(b);
  bs.type.push_back(type);
  bs.force_n.push_back(0.0);
  bs.force_t.push_back({});
  bs.moment_n.push_back(0.0);
  bs.moment_t.push_back({});
  bs.axis.push_back(normalized(d));
  bs.utilisation.push_back(0.0);
  bs.broken.push_back(0);
  bs.born_overlap.push_back(0.0);
  // The pair must leave the neighbour list (bonded spheres do not touch while bonded).
  s.neighbours.build_position.clear();
  return static_cast<std::int64_t>(bs.count()) - 1;
}

std::int64_t form_bonds(const Model& model, State& s, int g1, int g2, double gap, int type) {
  // Set-up only, so a plain cell search over the spheres of the two groups is enough.
  std::vector<std::int64_t> ids;
  for (std::int64_t id = 0; id < s.next_sphere_id; ++id) {
    const int g = s.group_of_id[static_cast<std::size_t>(id)];
    if (s.slot_of_id[static_cast<std::size_t>(id)] >= 0 && (g == g1 || g == g2)) ids.push_back(id);
  }
  double rmax = 0.0;
  for (const std::int64_t id : ids) rmax = std::max(rmax, s.radius[static_cast<std::size_t>(s.slot_of_id[id])]);
  const double cell = std::max(2.0 * rmax + std::max(gap, 0.0), 1e-12);
  std::vector<std::pair<std::int64_t, std::int64_t>> found;
  {
    std::vector<std::pair<std::array<std::int64_t, 3>, std::int64_t>> keyed;
    for (const std::int64_t id : ids) {
      const Vec3 p = s.position[static_cast<std::size_t>(s.slot_of_id[id])];
      keyed.push_back({{static_cast<std::int64_t>(std::floor(p.x / cell)), static_cast<std::int64_t>(std::floor(p.y / cell)),
                        static_cast<std::int64_t>(std::floor(p.z / cell))},
                       id});
    }
    std::sort(keyed.begin(), keyed.end());
    for (const auto& [key, id] : keyed) {
      const std::size_t ka = static_cast<std::size_t>(s.slot_of_id[id]);
      for (std::int64_t dx = -1; dx <= 1; ++dx)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dz = -1; dz <= 1; ++dz) {
            const std::array<std::int64_t, 3> k2{key[0] + dx, key[1] + dy, key[2] + dz};
            auto it = std::lower_bound(keyed.begin(), keyed.end(), std::make_pair(k2, std::int64_t{-1}));
            for (; it != keyed.end() && it->first == k2; ++it) {
              const std::int64_t other = it->second;
              if (other <= id) continue;
              const int ga = s.group_of_id[id], gb = s.group_of_id[other];
              if (!((ga == g1 && gb == g2) || (ga == g2 && gb == g1))) continue;
              const std::size_t kb = static_cast<std::size_t>(s.slot_of_id[other]);
              if (s.sphere_body[ka] >= 0 && s.sphere_body[ka] == s.sphere_body[kb]) continue;
              const double surface = norm(s.position[ka] - s.position[kb]) - s.radius[ka] - s.radius[kb];
              if (surface < gap) found.push_back({id, other});
            }
          }
    }
  }
  std::sort(found.begin(), found.end());
  // Pairs bonded already are skipped.
  std::vector<std::pair<std::int64_t, std::int64_t>> existing;
  for (std::size_t k = 0; k < s.bonds.count(); ++k)
    existing.push_back({std::min(s.bonds.sphere_a[k], s.bonds.sphere_b[k]), std::max(s.bonds.sphere_a[k], s.bonds.sphere_b[k])});
  std::sort(existing.begin(), existing.end());
  std::int64_t made = 0;
  for (const auto& pr : found) {
    if (std::binary_search(existing.begin(), existing.end(), pr)) continue;
    add_bond(model, s, pr.first, pr.second, type);
    ++made;
  }
  return made;
}

namespace {

// The rotation that turns unit a onto unit b by the shortest way, followed by a turn of `phi`
// (rad, small: one step's spin) about b, as a unit quaternion. The twist uses the rational
// (Cayley) form cos = (1 - t^2)/(1 + t^2), sin = 2t/(1 + t^2) with t = phi/2: an exact rotation
// by 2 atan(phi/2) = phi - phi^3/12, so no sine or cosine is taken and lengths are kept.
inline Quat turn_with_axis(const Vec3& a, const Vec3& b, double phi) {
  // Half-angle form of the shortest rotation a -> b: (1 + a.b, a x b), normalised.
  const Vec3 k = cross(a, b);
  const double w = 1.0 + dot(a, b);
  const double inv = 1.0 / std::sqrt(w * w + norm2(k));
  const Quat axis{w * inv, k.x * inv, k.y * inv, k.z * inv};
  // Twist about b by phi: (cos(phi/2), sin(phi/2) b), here (1, phi/2 b) normalised, which turns
  // by 2 atan(phi/2).
  const double t = 0.5 * phi, it = 1.0 / std::sqrt(1.0 + t * t);
  const Quat twist{it, t * it * b.x, t * it * b.y, t * it * b.z};
  return twist * axis;
}

}  // namespace

void bond_stage(const Model& model, State& s) {
  BondState& bs = s.bonds;
  const std::int64_t nb = static_cast<std::int64_t>(bs.count());
  if (nb == 0) return;
  const double dt = model.dt;
  bs.out_force_a.resize(static_cast<std::size_t>(nb));
  bs.out_torque_a.resize(static_cast<std::size_t>(nb));
  bs.out_torque_b.resize(static_cast<std::size_t>(nb));
  const int team = nb > kParallelMinSpheres ? omp_get_max_threads() : 1;
  if (static_cast<int>(bs.thread_breaks.size()) < team) bs.thread_breaks.resize(static_cast<std::size_t>(team));
  const std::int32_t* slot_of = s.slot_of_id.data();
  const Vec3* x = s.position.data();
  const Vec3* v = s.velocity.data();
  const Vec3* w = s.omega.data();
  const double* r = s.radius.data();
  // What the loop needs of each bond type, without divisions in the loop.
  struct Coefficients {
    double kn_a, kt_a, kt_j, kn_i;         // N/m, N/m, N m/rad, N m/rad
    double inv_area, r_over_i, r_over_j;   // 1/m^2, 1/m^3, 1/m^3
    double inv_sigma_c, inv_tau_c;         // 1/Pa
  };
  std::vector<Coefficients> coef;
  coef.reserve(model.bond_types.size());
  for (const BondParameters& p : model.bond_types)
    coef.push_back({p.normal_stiffness * p.area(), p.shear_stiffness * p.area(), p.shear_stiffness * p.polar_inertia(),
                    p.normal_stiffness * p.bending_inertia(), 1.0 / p.area(), p.radius / p.bending_inertia(),
                    p.radius / p.polar_inertia(), 1.0 / p.tensile_strength, 1.0 / p.shear_strength});

#pragma omp parallel num_threads(team)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    std::vector<BondBreak>& breaks = bs.thread_breaks[static_cast<std::size_t>(t)];
    breaks.clear();
    const std::int64_t lo = nb * t / nt, hi = nb * (t + 1) / nt;
    for (std::int64_t k = lo; k < hi; ++k) {
      if (bs.broken[k]) {
        bs.out_force_a[k] = bs.out_torque_a[k] = bs.out_torque_b[k] = Vec3{};
        continue;
      }
      const BondParameters& p = model.bond_types[static_cast<std::size_t>(bs.type[k])];
      const std::int32_t ia = slot_of[bs.sphere_a[k]], ib = slot_of[bs.sphere_b[k]];
      const Vec3 d = x[ia] - x[ib];
      const double dist = std::sqrt(norm2(d));
      const Vec3 n = d * (1.0 / dist);
      // The bond's centre: halfway across the gap (or the overlap) between the two surfaces.
      const Vec3 xc = x[ib] + (r[ib] + 0.5 * (dist - r[ia] - r[ib])) * n;
      const Vec3 arm_a = xc - x[ia], arm_b = xc - x[ib];
      // The increment is the motion over the step, so it is measured in the geometry of the
      // middle of the step (centres moved back by half a step at the half-step velocities the
      // step moved them with). With the end-of-step geometry instead, the work of the stored
      // force and the change of its energy differ at second order each step, and a swinging
      // chain gains energy steadily (+3 % over 40,000 steps; tests/test_bonds.cpp).
      const Vec3 xa_mid = x[ia] - (0.5 * dt) * v[ia], xb_mid = x[ib] - (0.5 * dt) * v[ib];
      const Vec3 d_mid = xa_mid - xb_mid;
      const double dist_mid = std::sqrt(norm2(d_mid));
      const Vec3 n_mid = d_mid * (1.0 / dist_mid);
      const Vec3 xc_mid = xb_mid + (r[ib] + 0.5 * (dist_mid - r[ia] - r[ib])) * n_mid;
      const Vec3 v_rel = (v[ia] + cross(w[ia], xc_mid - xa_mid)) - (v[ib] + cross(w[ib], xc_mid - xb_mid));
      const Vec3 w_rel = w[ia] - w[ib];

      // Stored shear force and bending moment follow the bond: the turn of the axis, then the
      // mean spin of the two spheres about it (SPEC 1.3). Left in the old plane they would
      // grow a normal component as the bond turns, and a far-bent stalk would gain energy.
      // The increment is added in the frame of the middle of the step (half the turn before,
      // half after): the work the stored force does over the step then matches the change of
      // its elastic energy to third order, where turning it all at once before the increment
      // leaves a second-order mismatch per step that accumulates (+3 % of the energy of a
      // swinging chain over 40,000 steps; tests/test_bonds.cpp).
      const Vec3 n_old = bs.axis[k];
      const double half_twist = 0.25 * dot(w[ia] + w[ib], n_mid) * dt;
      const Quat first = turn_with_axis(n_old, n_mid, half_twist);
      Vec3 ft = rotate(first, bs.force_t[k]);
      Vec3 mt = rotate(first, bs.moment_t[k]);

      const Coefficients& c = coef[static_cast<std::size_t>(bs.type[k])];
      const double du_n = dot(v_rel, n_mid) * dt;
      const Vec3 du_t = dt * v_rel - du_n * n_mid;
      const double dth_n = dot(w_rel, n_mid) * dt;
      const Vec3 dth_t = dt * w_rel - dth_n * n_mid;
      double fn = bs.force_n[k] - c.kn_a * du_n;
      ft -= c.kt_a * du_t;
      double mn = bs.moment_n[k] - c.kt_j * dth_n;
      mt -= c.kn_i * dth_t;
      const Quat second = turn_with_axis(n_mid, n, half_twist);
      ft = rotate(second, ft);
      mt = rotate(second, mt);
      ft -= dot(ft, n) * n;  // rounding only
      mt -= dot(mt, n) * n;

      const double sigma = -fn * c.inv_area + std::sqrt(norm2(mt)) * c.r_over_i;
      const double tau = std::sqrt(norm2(ft)) * c.inv_area + std::fabs(mn) * c.r_over_j;
      const double ratio_n = sigma * c.inv_sigma_c, ratio_t = tau * c.inv_tau_c;
      bs.utilisation[k] = std::max(ratio_n, ratio_t);
      if (ratio_n > 1.0 || ratio_t > 1.0) {
        bs.broken[k] = 1;
        bs.force_n[k] = bs.moment_n[k] = 0.0;
        bs.force_t[k] = bs.moment_t[k] = Vec3{};
        bs.axis[k] = n;
        bs.born_overlap[k] = std::max(0.0, r[ia] + r[ib] - dist);
        bs.out_force_a[k] = bs.out_torque_a[k] = bs.out_torque_b[k] = Vec3{};
        BondBreak e;
        e.time = s.time + dt;
        e.position = xc;
        e.bond = k;
        e.sphere_a = bs.sphere_a[k];
        e.sphere_b = bs.sphere_b[k];
        e.body_a = s.sphere_body[ia];
        e.body_b = s.sphere_body[ib];
        e.group_a = s.group_of_id[bs.sphere_a[k]];
        e.group_b = s.group_of_id[bs.sphere_b[k]];
        e.criterion = ratio_n >= ratio_t ? BreakCriterion::kTension : BreakCriterion::kShear;
        e.sigma = sigma;
        e.tau = tau;
        breaks.push_back(e);
        continue;
      }
      bs.force_n[k] = fn;
      bs.force_t[k] = ft;
      bs.moment_n[k] = mn;
      bs.moment_t[k] = mt;
      bs.axis[k] = n;

      Vec3 f = fn * n + ft;
      Vec3 m = mn * n + mt;
      if (p.damping > 0.0) {
        // Dashpots on the four components, each a fraction of the critical damping of its
        // spring against the pair's reduced mass (or reduced sphere inertia). Not stored:
        // they act on this step's rates only.
        const double inv_ma = s.inv_mass[ia], inv_mb = s.inv_mass[ib];
        const double m_eff = 1.0 / std::max(inv_ma + inv_mb, 1e-300);
        const double r_mean = 0.5 * (r[ia] + r[ib]);
        const double i_eff = 0.4 * m_eff * r_mean * r_mean;
        const double vn = dot(v_rel, n), wn = dot(w_rel, n);
        const double z2 = 2.0 * p.damping;
        f -= (z2 * std::sqrt(c.kn_a * m_eff) * vn) * n;
        f -= (z2 * std::sqrt(c.kt_a * m_eff)) * (v_rel - vn * n);
        m -= (z2 * std::sqrt(c.kt_j * i_eff) * wn) * n;
        m -= (z2 * std::sqrt(c.kn_i * i_eff)) * (w_rel - wn * n);
      }
      bs.out_force_a[k] = f;
      bs.out_torque_a[k] = m + cross(arm_a, f);
      bs.out_torque_b[k] = -m - cross(arm_b, f);
    }
  }
  // Scatter per sphere over its bonds in bond order (the same sums whatever the thread count),
  // each thread writing only its own spheres. The per-sphere bond lists follow the slots, so
  // they are remade after a neighbour build (which permutes slots) or when bonds were added.
  const std::int64_t n = static_cast<std::int64_t>(s.sphere_count());
  if (bs.by_slot_builds != s.neighbours.builds || bs.by_slot_bonds != nb ||
      bs.by_slot_start.size() != static_cast<std::size_t>(n) + 1) {
    bs.by_slot_start.assign(static_cast<std::size_t>(n) + 1, 0);
    // A bond taken out with a removed sphere (removal.hpp, broken = 2) has no slot to go to.
    for (std::int64_t k = 0; k < nb; ++k) {
      if (bs.broken[k] == 2) continue;
      ++bs.by_slot_start[static_cast<std::size_t>(slot_of[bs.sphere_a[k]]) + 1];
      ++bs.by_slot_start[static_cast<std::size_t>(slot_of[bs.sphere_b[k]]) + 1];
    }
    for (std::int64_t i = 0; i < n; ++i) bs.by_slot_start[i + 1] += bs.by_slot_start[i];
    bs.by_slot_entry.resize(static_cast<std::size_t>(bs.by_slot_start[static_cast<std::size_t>(n)]));
    std::vector<std::int32_t> fill(bs.by_slot_start.begin(), bs.by_slot_start.end() - 1);
    for (std::int64_t k = 0; k < nb; ++k) {
      if (bs.broken[k] == 2) continue;
      bs.by_slot_entry[static_cast<std::size_t>(fill[slot_of[bs.sphere_a[k]]]++)] = 2 * k;
      bs.by_slot_entry[static_cast<std::size_t>(fill[slot_of[bs.sphere_b[k]]]++)] = 2 * k + 1;
    }
    bs.by_slot_builds = s.neighbours.builds;
    bs.by_slot_bonds = nb;
  }
  Vec3* force = s.force.data();
  Vec3* torque = s.torque.data();
  const std::int32_t* start = bs.by_slot_start.data();
  const std::int64_t* entry = bs.by_slot_entry.data();
  const Vec3* fa = bs.out_force_a.data();
  const Vec3* ta = bs.out_torque_a.data();
  const Vec3* tb = bs.out_torque_b.data();
#pragma omp parallel for schedule(static) num_threads(team)
  for (std::int64_t i = 0; i < n; ++i) {
    if (start[i] == start[i + 1]) continue;
    Vec3 f{}, t{};
    for (std::int32_t q = start[i]; q < start[i + 1]; ++q) {
      const std::int64_t e = entry[q], k = e >> 1;
      if (e & 1) {
        f -= fa[k];
        t += tb[k];
      } else {
        f += fa[k];
        t += ta[k];
      }
    }
    force[i] += f;
    torque[i] += t;
  }
  bool any = false;
  for (int t = 0; t < team; ++t)
    for (const BondBreak& e : bs.thread_breaks[static_cast<std::size_t>(t)]) {
      bs.log.push_back(e);
      ++bs.broken_count;
      if (bs.born_overlap[e.bond] > 0.0) bs.relaxing.push_back(e.bond);
      any = true;
    }
  // The pair now meets by contact: it must enter the neighbour list at the next step.
  if (any) s.neighbours.build_position.clear();
}

void born_overlap_stage(State& s) {
  BondState& bs = s.bonds;
  if (bs.relaxing.empty()) return;
  NeighbourList& nl = s.neighbours;
  std::size_t kept = 0;
  for (const std::int64_t k : bs.relaxing) {
    const std::int32_t ia = s.slot_of_id[bs.sphere_a[k]], ib = s.slot_of_id[bs.sphere_b[k]];
    const double overlap = s.radius[ia] + s.radius[ib] - norm(s.position[ia] - s.position[ib]);
    // Never grows again: only the overlap beyond the least seen since the break pushes.
    bs.born_overlap[k] = std::max(0.0, std::min(bs.born_overlap[k], overlap));
    const std::int32_t lo = std::min(ia, ib), hi = std::max(ia, ib);
    if (!nl.overlap_offset.empty() && static_cast<std::size_t>(lo) + 1 < nl.row_start.size())
      for (std::int32_t q = nl.row_start[lo]; q < nl.row_start[lo + 1]; ++q)
        if (nl.partner[q] == hi) {
          nl.overlap_offset[q] = bs.born_overlap[k];
          break;
        }
    if (bs.born_overlap[k] > 0.0) bs.relaxing[kept++] = k;
  }
  bs.relaxing.resize(kept);
}

double bond_elastic_energy(const Model& model, const State& s) {
  const BondState& bs = s.bonds;
  double e = 0.0;
  for (std::size_t k = 0; k < bs.count(); ++k) {
    if (bs.broken[k]) continue;
    const BondParameters& p = model.bond_types[static_cast<std::size_t>(bs.type[k])];
    const double a = p.area(), i = p.bending_inertia(), j = p.polar_inertia();
    e += 0.5 * bs.force_n[k] * bs.force_n[k] / (p.normal_stiffness * a) +
         0.5 * norm2(bs.force_t[k]) / (p.shear_stiffness * a) +
         0.5 * bs.moment_n[k] * bs.moment_n[k] / (p.shear_stiffness * j) +
         0.5 * norm2(bs.moment_t[k]) / (p.normal_stiffness * i);
  }
  return e;
}

}  // namespace wheatdem
