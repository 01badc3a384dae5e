// Machine keys of [[mesh]] in scenario files (io/scenario_motion.cpp), and the program's results
// for moving meshes: mesh_forces.csv, the peaks in summary.json, moving meshes in the VTK frames,
// and `wheatdem bench drum`.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "io/scenario.hpp"
#include "scratch_dir.hpp"
#include "cli_util.hpp"

using wheatdem::testing_support::CliRun;
using wheatdem::testing_support::slurp;
using wheatdem::testing_support::spit;

using namespace wheatdem;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;

const char* kHead = R"(
[simulation]
duration = 0.1
[output]
interval = 0.05
[[material]]
name = "steel"
density = 7800.0
youngs_modulus = 2e11
poisson_ratio = 0.3
[[mesh]]
name = "part"
vertices = [[-0.05, -0.05, 0.0], [0.05, -0.05, 0.0], [0.05, 0.05, 0.0], [-0.05, 0.05, 0.0]]
triangles = [[0, 1, 2], [0, 2, 3]]
)";

const char* kSpheres = R"(
[[spheres]]
kind = "list"
radius = 0.002
positions = [[0.0, 0.0, 0.01]]
)";

// The ScenarioError message of loading `mesh_keys` (appended to the [[mesh]]), or "" if it loads.
std::string error_of(const std::string& mesh_keys, const fs::path& dir) {
  spit(dir / "s.toml", std::string(kHead) + mesh_keys + kSpheres);
  try {
    io::load_scenario_file(dir / "s.toml");
  } catch (const io::ScenarioError& e) {
    return e.what();
  }
  return "";
}

CliRun run_cli(const std::string& args, const fs::path& cwd) { return wheatdem::testing_support::run_wheatdem(args, cwd); }

}  // namespace

TEST(MachineScenario, EveryMotionKindIsRead) {
  testing_support::ScratchDir dir("machines_");
  spit(dir / "stroke.csv", "time_s, x_m, y_m, z_m, angle_deg\n0, 0, 0, 0, 0\n# a comment\n0.5, 0.01, 0, 0, 30\n1.0, 0.02, 0, 0.01, 45\n");
  const std::string keys = R"(
surface_velocity = [0.4, 0.0, 0.0]
record_force = true
force_interval = 0.001
force_peaks = 3
force_peak_separation = 0.05
[[mesh.motion]]
kind = "rotate"
axis = [0.0, 2.0, 0.0]
point = [0.1, 0.0, 0.2]
rpm = 666
start = 0.01
[[mesh.motion]]
kind = "reciprocate"
axis = [1.0, 0.0, 0.0]
amplitude = 0.04
frequency = 4.0
phase_deg = 90
end = 0.5
[[mesh.motion]]
kind = "translate"
velocity = [0.0, 0.0, 0.1]
[[mesh.motion]]
kind = "table"
file = "stroke.csv"
axis = [0.0, 0.0, 1.0]
)";
  spit(dir / "s.toml", std::string(kHead) + keys + kSpheres);
  const io::Scenario sc = io::load_scenario_file(dir / "s.toml");
  const TriangleMesh& m = sc.model.meshes.at(0);
  ASSERT_EQ(m.kinematics.motions.size(), 4u);
  const MeshMotion& rot = m.kinematics.motions[0];
  EXPECT_EQ(rot.kind, MotionKind::kRotate);
  EXPECT_EQ(rot.axis, (Vec3{0, 1, 0}));  // normalised
  EXPECT_DOUBLE_EQ(rot.omega, 666.0 * 2.0 * kPi / 60.0);
  EXPECT_DOUBLE_EQ(rot.start, 0.01);
  EXPECT_EQ(m.kinematics.reference_point, (Vec3{0.1, 0.0, 0.2}));  // the rotation's point
  const MeshMotion& rec = m.kinematics.motions[1];
  EXPECT_EQ(rec.kind, MotionKind::kReciprocate);
  EXPECT_DOUBLE_EQ(rec.phase, kPi / 2);
  EXPECT_DOUBLE_EQ(rec.end, 0.5);
  EXPECT_EQ(m.kinematics.motions[2].velocity, (Vec3{0, 0, 0.1}));
  const MeshMotion& tab = m.kinematics.motions[3];
  ASSERT_EQ(tab.table_time.size(), 3u);
  EXPECT_EQ(tab.table_displacement[2], (Vec3{0.02, 0, 0.01}));
  EXPECT_DOUBLE_EQ(tab.table_angle[1], 30.0 * kPi / 180.0);
  EXPECT_EQ(m.kinematics.surface_velocity, (Vec3{0.4, 0, 0}));
  EXPECT_TRUE(m.record_force);
  EXPECT_DOUBLE_EQ(m.force_interval, 0.001);
  EXPECT_EQ(m.force_peak_count, 3);
  // A wall this fast shortens the time step: the estimate's impact speed counts it.
  EXPECT_GT(sc.dt_estimate.impact_speed, 1.0 + 0.4);
}

TEST(MachineScenario, BadMachineKeysNameTheKey) {
  testing_support::ScratchDir dir("machines_");
  auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos;
  };
  std::string e = error_of("[[mesh.motion]]\nkind = \"spin\"\n", dir.path());
  EXPECT_TRUE(has(e, "mesh.0.motion.0.kind") && has(e, "rotate")) << e;
  e = error_of("[[mesh.motion]]\nkind = \"translate\"\nvelocity = [1.0, 0.0, 0.0]\nrpm = 60\n", dir.path());
  EXPECT_TRUE(has(e, "rpm") && has(e, "belongs to motion kind rotate")) << e;
  e = error_of("[[mesh.motion]]\nkind = \"rotate\"\naxis = [0.0, 0.0, 0.0]\nrpm = 60\n", dir.path());
  EXPECT_TRUE(has(e, "axis") && has(e, "zero")) << e;
  e = error_of("[[mesh.motion]]\nkind = \"reciprocate\"\naxis = [1.0, 0.0, 0.0]\namplitude = 0.01\nfrequency = 4\n"
               "start = 0.2\nend = 0.1\n",
               dir.path());
  EXPECT_TRUE(has(e, "mesh.0.motion.0.end") && has(e, "after start")) << e;
  spit(dir / "bad.csv", "0 0 0 0\n0.5 0.01 0 0\n0.4 0.02 0 0\n");
  e = error_of("[[mesh.motion]]\nkind = \"table\"\nfile = \"bad.csv\"\n", dir.path());
  EXPECT_TRUE(has(e, "bad.csv:3") && has(e, "increase")) << e;
  e = error_of("[[mesh.motion]]\nkind = \"table\"\nfile = \"missing.csv\"\n", dir.path());
  EXPECT_TRUE(has(e, "missing.csv") && has(e, "mesh.0.motion.0.file")) << e;
  e = error_of("force_interval = 0.01\n", dir.path());
  EXPECT_TRUE(has(e, "record_force")) << e;
  e = error_of("surface_velocity = [1.0, 0.0]\n", dir.path());
  EXPECT_TRUE(has(e, "mesh.0.surface_velocity")) << e;
  // The line of the bad value is named.
  e = error_of("[[mesh.motion]]\nkind = \"rotate\"\naxis = [0.0, 1.0, 0.0]\nrpm = \"fast\"\n", dir.path());
  EXPECT_TRUE(has(e, "s.toml:") && has(e, "mesh.0.motion.0.rpm")) << e;
}

// A sphere on a belt plate with a force sensor, and a paddle spinning above it: the results have
// the sensor's rows at its cadence reading the sphere's weight, its peaks in summary.json, the
// spinning paddle as a new mesh file in each frame and the still belt as one file.
TEST(MachineCli, BeltSensorAndSpinningPaddleInTheResults) {
  testing_support::ScratchDir dir("machines_cli_");
  const std::string scenario = R"(
[simulation]
duration = 0.1
[output]
interval = 0.05
[contact]
rolling_model = "none"
[[material]]
name = "grain"
density = 1300.0
youngs_modulus = 1e8
poisson_ratio = 0.3
[pair_default]
friction = 0.3
rolling_friction = 0.0
restitution = 0.5
[[mesh]]
name = "belt"
vertices = [[-0.1, -0.05, 0.0], [0.1, -0.05, 0.0], [0.1, 0.05, 0.0], [-0.1, 0.05, 0.0]]
triangles = [[0, 1, 2], [0, 2, 3]]
surface_velocity = [0.2, 0.0, 0.0]
record_force = true
force_interval = 0.001
[[mesh]]
name = "paddle"
vertices = [[-0.02, -0.005, 0.05], [0.02, -0.005, 0.05], [0.02, 0.005, 0.05], [-0.02, 0.005, 0.05]]
triangles = [[0, 1, 2], [0, 2, 3]]
[[mesh.motion]]
kind = "rotate"
axis = [0.0, 0.0, 1.0]
rpm = 120
[[spheres]]
kind = "list"
radius = 0.002
positions = [[0.0, 0.0, 0.002]]
)";
  spit(dir / "belt.toml", scenario);
  const CliRun r = run_cli("run belt.toml --out res --quiet", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path res = dir.path() / "res";
  std::ifstream csv(res / "mesh_forces.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "time_s,mesh,fx_N,fy_N,fz_N,tx_Nm,ty_Nm,tz_Nm");
  int rows = 0;
  double last_fz = 0.0, last_fx = 0.0;
  while (std::getline(csv, line)) {
    ++rows;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    double t, mesh, fx, fy, fz;
    ls >> t >> mesh >> fx >> fy >> fz;
    EXPECT_EQ(mesh, 0.0);
    last_fz = fz;
    last_fx = fx;
  }
  // One row at t = 0 and one every millisecond: 101 (the last step can add one more).
  EXPECT_GE(rows, 101);
  EXPECT_LE(rows, 102);
  const double m = 1300.0 * 4.0 / 3.0 * kPi * 0.002 * 0.002 * 0.002;  // kg
  // Settled in z by 0.1 s (e = 0.5); still sliding (it sticks at 2/7 of 0.2 m/s after 19 ms, then
  // rolls), so fx is ~0 by the end too.
  EXPECT_NEAR(last_fz / (-m * 9.81), 1.0, 1e-3);
  EXPECT_LT(std::fabs(last_fx), 1e-3 * m * 9.81);
  const std::string summary = slurp(res / "summary.json");
  EXPECT_NE(summary.find("\"mesh_forces\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"fx_peaks\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"belt\""), std::string::npos) << summary;
  // Frames: the belt once, the paddle in each frame, where it is then (120 rpm: a quarter turn
  // in 0.125 s, so frame 2 at 0.1 s differs from frame 0).
  EXPECT_TRUE(fs::exists(res / "frames" / "mesh_0.vtp"));
  ASSERT_TRUE(fs::exists(res / "frames" / "mesh_1_00000.vtp"));
  ASSERT_TRUE(fs::exists(res / "frames" / "mesh_1_00002.vtp"));
  EXPECT_NE(slurp(res / "frames" / "mesh_1_00000.vtp"), slurp(res / "frames" / "mesh_1_00002.vtp"));
  const std::string pvd = slurp(res / "frames.pvd");
  EXPECT_NE(pvd.find("mesh_1_00002.vtp"), std::string::npos);
}

// `bench drum` at a tiny size: builds its drum, fills and settles it, spins it, and reports.
TEST(MachineCli, BenchDrumRunsAtATinySize) {
  testing_support::ScratchDir dir("machines_cli_");
  const CliRun r = run_cli("bench drum --spheres 300 --settle-time 0.004 --warm 20 --steps 40 --threads 1", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("drum: 300 spheres"), std::string::npos) << r.output;
  const auto at = r.output.rfind("sphere_steps_per_s=");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_GT(std::stod(r.output.substr(at + 19)), 0.0);
  // A missing mesh file is bad input.
  EXPECT_EQ(run_cli("bench drum --mesh nosuch.stl --steps 1", dir.path()).exit_code, 2);
}
