// Shared set-up and closed forms for the physics verification tests (tests/test_physics_*.cpp).
// The closed forms here are written out independently of the engine (no call into
// make_pair_coefficients), so that a wrong E* or R* in the engine shows up as a failed check.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "engine/model.hpp"
#include "engine/state.hpp"
#include "engine/step.hpp"

namespace wheatdem::physics_test {

// Steel-like: stiff enough that overlaps stay near 0.1 % of the radius at 1 m/s.
inline Material steel() { return {"steel", 7800.0, 2.0e11, 0.3}; }
// Stiffer still, for the checks whose closed form assumes a rigid sphere (torque arm R).
inline Material very_stiff() { return {"very_stiff", 7800.0, 2.0e12, 0.3}; }
// A soft polymer, to check that nothing depends on the material.
inline Material polymer() { return {"polymer", 1200.0, 5.0e7, 0.4}; }

inline double sphere_mass(double density, double radius) {
  return density * (4.0 / 3.0) * std::numbers::pi * radius * radius * radius;
}

// 1/E* = (1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b (SPEC 1.2).
inline double effective_modulus(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
}

// 1/G* = 2(2 - nu_a)(1 + nu_a)/E_a + 2(2 - nu_b)(1 + nu_b)/E_b (SPEC 1.2).
inline double effective_shear_modulus(const Material& a, const Material& b) {
  return 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
                2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
}

// Elastic Hertz impact at normal speed v: the largest overlap, from energy conservation
// (1/2 m* v^2 = (8/15) E* sqrt(R*) delta_max^(5/2)).
inline double hertz_max_overlap(double m_eff, double r_eff, double e_star, double v) {
  return std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
}
inline double hertz_force(double r_eff, double e_star, double overlap) {
  return (4.0 / 3.0) * e_star * std::sqrt(r_eff) * std::pow(overlap, 1.5);
}
// Duration of an elastic Hertz contact: 2 delta_max / v times the integral
// int_0^1 dx / sqrt(1 - x^(5/2)) = 1.4716376 (a Beta function).
inline double hertz_contact_time(double m_eff, double r_eff, double e_star, double v) {
  return 2.9432752 * hertz_max_overlap(m_eff, r_eff, e_star, v) / v;
}

// A model with the given materials, every pair given the same properties, gravity off.
inline Model make_model(const std::vector<Material>& materials, const PairProperties& pair, RollingModel rolling,
                        double dt) {
  Model m;
  m.materials = materials;
  set_pair_table(m, std::vector<PairProperties>(materials.size() * materials.size(), pair));
  m.gravity = {0.0, 0.0, 0.0};
  m.dt = dt;
  m.contact.rolling = rolling;
  return m;
}

// The storage slot of the sphere with stable id `id` (neighbour builds permute the slots).
inline std::size_t slot_of(const State& s, std::int64_t id) {
  for (std::size_t k = 0; k < s.sphere_count(); ++k)
    if (s.sphere_id[k] == id) return k;
  return s.sphere_count();
}

inline double inertia(const State& s, std::size_t k) { return 1.0 / s.inv_inertia[k]; }

}  // namespace wheatdem::physics_test
