// insert_assembly: a body, a lone sphere and a bond between them land where the assembly
// frame, rotation and translation say, with the bond joining the spheres it names.
#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>

#include "engine/assembly.hpp"
#include "engine/body.hpp"
#include "engine/bond.hpp"
#include "test_physics_util.hpp"

using namespace wheatdem;
using namespace wheatdem::physics_test;

namespace {

Model two_sphere_body_model() {
  Model m = make_model({Material{"grain", 1000.0, 1e8, 0.3}}, PairProperties{0.5, 0.0, 0.5}, RollingModel::kNone, 1e-6);
  m.body_templates.push_back(make_body_template("dumbbell", {{{0, 0, 0}, 1e-3, 0}, {{2e-3, 0, 0}, 1e-3, 0}}, m.materials));
  m.bond_types.push_back({"joint", 5e-4, 1e10, 4e9, 1e6, 1e6, 0.0});
  return m;
}

TEST(Assembly, PlacesBodiesSpheresAndBondsInTheTurnedFrame) {
  const Model model = two_sphere_body_model();
  State state;
  Assembly a;
  a.elements.push_back({0, {0, 0, 0}, {}, 0.0, 0, 3});   // body: spheres at x = 0 and 2 mm
  a.elements.push_back({-1, {3.5e-3, 0, 0}, {}, 5e-4, 0, 4});  // lone sphere touching the second
  a.bonds.push_back({0, 1, 1, 0, 0});
  // Turned 90 degrees about z, then moved up 1 cm: x becomes y.
  const PlacedAssembly p = insert_assembly(model, state, a, {0, 0, 0.01},
                                           quat_from_axis_angle({0, 0, 1}, std::numbers::pi / 2));
  ASSERT_EQ(state.sphere_count(), 3u);
  ASSERT_EQ(state.bodies.count(), 1u);
  EXPECT_EQ(p.body[0], 0);
  EXPECT_EQ(p.body[1], -1);
  const Vec3 second = state.position[static_cast<std::size_t>(state.slot_of_id[p.first_id[0] + 1])];
  const Vec3 lone = state.position[static_cast<std::size_t>(state.slot_of_id[p.first_id[1]])];
  EXPECT_NEAR(second.x, 0.0, 1e-15);
  EXPECT_NEAR(second.y, 2e-3, 1e-15);
  EXPECT_NEAR(second.z, 0.01, 1e-15);
  EXPECT_NEAR(lone.y, 3.5e-3, 1e-15);
  EXPECT_EQ(state.group_of_id[static_cast<std::size_t>(p.first_id[1])], 4);
  EXPECT_EQ(state.bodies.group[0], 3);
  ASSERT_EQ(state.bonds.count(), 1u);
  EXPECT_EQ(state.bonds.sphere_a[0], p.first_id[0] + 1);
  EXPECT_EQ(state.bonds.sphere_b[0], p.first_id[1]);
}

TEST(Assembly, BadIndicesLeaveTheStateUntouched) {
  const Model model = two_sphere_body_model();
  State state;
  Assembly a;
  a.elements.push_back({0, {0, 0, 0}, {}, 0.0, 0, 0});
  a.bonds.push_back({0, 0, 0, 2, 0});  // the template has spheres 0 and 1 only
  EXPECT_THROW(insert_assembly(model, state, a), std::invalid_argument);
  a.bonds.clear();
  a.elements.push_back({7, {0, 0, 0}, {}, 0.0, 0, 0});  // no template 7
  EXPECT_THROW(insert_assembly(model, state, a), std::invalid_argument);
  EXPECT_EQ(state.sphere_count(), 0u);
  EXPECT_EQ(state.bodies.count(), 0u);
}

}  // namespace
