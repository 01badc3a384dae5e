#include "engine/timestep.hpp"

#include "engine/bond.hpp"
#include "engine/body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <utility>

namespace wheatdem {

TimeStepEstimate estimate_time_step(const Model& model, const State& state, double impact_speed) {
  TimeStepEstimate est;
  est.impact_speed = impact_speed;
  const double inf = std::numeric_limits<double>::infinity();
  est.rayleigh = est.hertz_contact = est.spring_period = est.bond_period = inf;

  // Distinct (material, radius, mass) combinations: the bounds only depend on those.
  std::set<std::pair<int, double>> kinds;
  for (std::size_t i = 0; i < state.sphere_count(); ++i) kinds.insert({state.material[i], state.radius[i]});
  const double v = std::max(impact_speed, 1e-6);
  for (const auto& [mat, radius] : kinds) {
    const Material& m = model.materials[static_cast<std::size_t>(mat)];
    const double shear_modulus = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
    const double t_r = std::numbers::pi * radius * std::sqrt(m.density / shear_modulus) /
                       (0.1631 * m.poisson_ratio + 0.8766);
    est.rayleigh = std::min(est.rayleigh, t_r);
    const double mass = m.density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
    // Against a like sphere (m* = m/2, R* = R/2) and against every wall material (m* = m, R* = R).
    auto hertz = [&](double e_star, double r_eff, double m_eff) {
      const double t_c = 2.87 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v), 0.2);
      est.hertz_contact = std::min(est.hertz_contact, t_c);
      const double delta_max = std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
      const double s_n = 2.0 * e_star * std::sqrt(r_eff * delta_max);
      est.spring_period = std::min(est.spring_period, 2.0 * std::numbers::pi * std::sqrt(m_eff / s_n));
    };
    hertz(model.pair(mat, mat).e_star, 0.5 * radius, 0.5 * mass);
    std::set<int> wall_materials;
    for (const Plane& p : model.planes) wall_materials.insert(p.material);
    for (const TriangleMesh& t : model.meshes) wall_materials.insert(t.material);
    for (int w : wall_materials) hertz(model.pair(mat, w).e_star, radius, mass);
  }
  // Bonds: the axial and shear springs k A against the lighter of the two bodies they join,
  // and the bending and twisting springs k I (k J) against the smaller rotational inertia.
  // Against a quarter of it: in a chain the highest mode moves neighbours in opposition and
  // sees each sphere held by two springs, omega^2 = 4 k / m, so that 0.2 of this period keeps
  // velocity Verlet (omega dt < 2) stable with a margin of three.
  for (std::size_t b = 0; b < state.bonds.count(); ++b) {
    if (state.bonds.broken[b]) continue;
    const BondParameters& p = model.bond_types[static_cast<std::size_t>(state.bonds.type[b])];
    double m = inf, inertia = inf;
    for (const std::int64_t id : {state.bonds.sphere_a[b], state.bonds.sphere_b[b]}) {
      const std::size_t slot = static_cast<std::size_t>(state.slot_of_id[static_cast<std::size_t>(id)]);
      const std::int32_t body = state.sphere_body.empty() ? -1 : state.sphere_body[slot];
      if (body >= 0) {
        const std::size_t k = static_cast<std::size_t>(body);
        if (state.bodies.inv_mass[k] > 0.0) m = std::min(m, state.bodies.mass[k]);
        const Vec3& ii = state.bodies.inv_inertia[k];
        const double i_max = std::max({ii.x, ii.y, ii.z});
        if (i_max > 0.0) inertia = std::min(inertia, 1.0 / i_max);
      } else {
        m = std::min(m, state.mass[slot]);
        inertia = std::min(inertia, 1.0 / state.inv_inertia[slot]);
      }
    }
    const double k_lin = std::max(p.normal_stiffness, p.shear_stiffness) * p.area();            // N/m
    const double k_rot = std::max(p.normal_stiffness * p.bending_inertia(), p.shear_stiffness * p.polar_inertia());  // N m/rad
    if (std::isfinite(m)) est.bond_period = std::min(est.bond_period, 2.0 * std::numbers::pi * std::sqrt(0.25 * m / k_lin));
    if (std::isfinite(inertia))
      est.bond_period = std::min(est.bond_period, 2.0 * std::numbers::pi * std::sqrt(0.25 * inertia / k_rot));
  }

  est.limit = est.rayleigh;
  est.binding = "Rayleigh";
  if (est.hertz_contact < est.limit) {
    est.limit = est.hertz_contact;
    est.binding = "Hertz contact time";
  }
  if (est.spring_period < est.limit) {
    est.limit = est.spring_period;
    est.binding = "contact spring period";
  }
  if (est.bond_period < est.limit) {
    est.limit = est.bond_period;
    est.binding = "bond spring period";
  }
  return est;
}

}  // namespace wheatdem
