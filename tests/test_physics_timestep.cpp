// Time-step estimate (SPEC 1.4): the Rayleigh bound against its closed form, and the name of
// the bound that binds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "engine/bond.hpp"
#include "engine/timestep.hpp"
#include "test_physics_util.hpp"

using namespace wheatdem;
using namespace wheatdem::physics_test;

namespace {

// Rayleigh-wave time of a sphere: pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)).
double rayleigh_time(const Material& m, double radius) {
  const double shear_modulus = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return std::numbers::pi * radius * std::sqrt(m.density / shear_modulus) / (0.1631 * m.poisson_ratio + 0.8766);
}

}  // namespace

// Steel and polymer spheres of two sizes at 1 m/s: the Rayleigh time of the smallest steel
// sphere is the smallest bound (the Hertz contact times are several microseconds). By hand:
// G = 2e11 / 2.6 = 7.6923e10 Pa, sqrt(7800 / G) = 3.1843e-4 s/m, 0.1631*0.3 + 0.8766 = 0.92553,
// t_R = pi * 1e-3 * 3.1843e-4 / 0.92553 = 1.0809e-6 s.
TEST(PhysicsTimeStep, RayleighBoundBinds) {
  Model model = make_model({steel(), polymer()}, PairProperties{}, RollingModel::kNone, 1e-6);
  model.planes.push_back({"floor", {0, 0, 0}, {0, 0, 1}, 0});
  State state;
  add_sphere(state, steel().density, 0, 2e-3, {0, 0, 0.01});
  add_sphere(state, steel().density, 0, 1e-3, {0.01, 0, 0.01});
  add_sphere(state, polymer().density, 1, 0.5e-3, {0.02, 0, 0.01});
  const TimeStepEstimate est = estimate_time_step(model, state, 1.0);
  const double expected = std::min(rayleigh_time(steel(), 1e-3), rayleigh_time(polymer(), 0.5e-3));
  std::printf("[timestep] Rayleigh %.9e s (closed %.9e), Hertz %.3e s, spring %.3e s, binding \"%s\"\n", est.rayleigh,
              expected, est.hertz_contact, est.spring_period, est.binding.c_str());
  EXPECT_NEAR(est.rayleigh / expected, 1.0, 1e-12);
  EXPECT_NEAR(est.rayleigh, 1.0809e-6, 0.0001e-6);  // the hand value above
  EXPECT_EQ(est.binding, "Rayleigh");
  EXPECT_EQ(est.limit, est.rayleigh);
}

// A very soft sphere at 100 m/s: the Hertz contact time, which falls as v^(-1/5), drops
// below the Rayleigh time (which does not depend on v). The estimate's constant 2.87 is
// 2.9432752 (15/16)^(2/5) = 2.8683 rounded, so it matches the closed form of
// tests/test_physics_hertz.cpp to 0.06 %. (The contact spring period, 2 pi sqrt(m*/S_n) at
// delta_max = 4.59 delta_max / v, always exceeds the contact time 2.94 delta_max / v, so with
// no bonds it never binds.)
TEST(PhysicsTimeStep, HertzContactTimeBindsAtHighSpeed) {
  const Material soft{"soft", 1000.0, 1.0e6, 0.45};
  const double radius = 1e-3, v = 100.0;
  Model model = make_model({soft}, PairProperties{}, RollingModel::kNone, 1e-6);
  State state;
  add_sphere(state, soft.density, 0, radius, {0, 0, 0});
  const TimeStepEstimate est = estimate_time_step(model, state, v);
  // Against a like sphere: m* = m/2, R* = R/2.
  const double t_c = hertz_contact_time(0.5 * sphere_mass(soft.density, radius), 0.5 * radius,
                                        effective_modulus(soft, soft), v);
  std::printf("[timestep] Rayleigh %.6e s (closed %.6e), Hertz %.6e s (closed %.6e), binding \"%s\"\n", est.rayleigh,
              rayleigh_time(soft, radius), est.hertz_contact, t_c, est.binding.c_str());
  EXPECT_NEAR(est.rayleigh / rayleigh_time(soft, radius), 1.0, 1e-12);
  EXPECT_NEAR(est.hertz_contact / t_c, 1.0, 1e-3);
  EXPECT_LT(est.hertz_contact, est.rayleigh);
  EXPECT_GT(est.spring_period, est.hertz_contact);
  EXPECT_EQ(est.binding, "Hertz contact time");
  EXPECT_EQ(est.limit, est.hertz_contact);
}

// Two lone steel spheres joined by a stiff bond: the bond's spring binds. Axial spring
// k_n A = 1e15 N/m^3 * pi (1 mm)^2 = 3.1416e9 N/m against a quarter of the sphere's mass
// (m = 7800 * 4/3 pi (1 mm)^3 = 3.2673e-5 kg): 2 pi sqrt(m / (4 k)) = 3.204e-7 s, below the
// Rayleigh time of 1.08e-6 s. (The bending spring k_n pi R_b^4/4 = 785 N m against
// I = 2/5 m r^2 = 1.307e-11 kg m^2 gives 2 pi sqrt(I / (4 k_rot)) = 4.05e-7 s, larger.)
TEST(PhysicsTimeStep, StiffBondBinds) {
  Model model = make_model({steel()}, PairProperties{}, RollingModel::kNone, 1e-7);
  model.bond_types.push_back({"stiff", 1e-3, 1e15, 1e14, 1e9, 1e9, 0.0});
  State state;
  add_sphere(state, steel().density, 0, 1e-3, {0, 0, 0});
  add_sphere(state, steel().density, 0, 1e-3, {2e-3, 0, 0});
  add_bond(model, state, state.sphere_id[0], state.sphere_id[1], 0);
  const TimeStepEstimate est = estimate_time_step(model, state, 1.0);
  const double m = steel().density * 4.0 / 3.0 * std::numbers::pi * 1e-9;
  const double expected = 2.0 * std::numbers::pi * std::sqrt(0.25 * m / (1e15 * std::numbers::pi * 1e-6));
  EXPECT_NEAR(est.bond_period / expected, 1.0, 1e-12);
  EXPECT_EQ(est.binding, "bond spring period");
  EXPECT_EQ(est.limit, est.bond_period);
}
