// The plant builder as a user meets it: `wheatdem plant`, `wheatdem varieties`, and
// [[plants]] in a scenario file (with the organ tables in the results).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/scenario.hpp"
#include "io/variety_file.hpp"
#include "scratch_dir.hpp"
#include "wheat/plant.hpp"
#include "cli_util.hpp"

using wheatdem::testing_support::CliRun;
using wheatdem::testing_support::slurp;

namespace fs = std::filesystem;
using wheatdem::testing_support::ScratchDir;

namespace {

CliRun wheatdem_cli(const std::string& args, const fs::path& cwd) { return wheatdem::testing_support::run_wheatdem(args, cwd, "OMP_NUM_THREADS=1"); }

// The number after "key": that follows the first "section": (or from the start).
double json_number(const std::string& json, const std::string& section, const std::string& key) {
  const std::size_t from = section.empty() ? 0 : json.find("\"" + section + "\"");
  const std::size_t at = json.find("\"" + key + "\"", from == std::string::npos ? 0 : from);
  if (at == std::string::npos || from == std::string::npos) return -1e300;
  return std::stod(json.substr(json.find(':', at) + 1));
}

std::size_t lines(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

}  // namespace

TEST(PlantCli, PlantWritesJsonVtkAndOrganTables) {
  ScratchDir dir("wheatdem_plant_");
  const CliRun r = wheatdem_cli("plant --variety LM35 --out out", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = slurp(dir / "out/plant.json");
  EXPECT_EQ(json_number(json, "counts", "spikelets"), 13);
  EXPECT_EQ(json_number(json, "counts", "grains"), 39);
  const wheatdem::wheat::Variety v = wheatdem::io::builtin_variety("LM35");
  const double a = 0.5 * v.grain_length, b = 0.25 * (v.grain_width + v.grain_thickness);
  const double grain = v.grain_density * 4.0 / 3.0 * 3.141592653589793 * a * b * b;
  EXPECT_NEAR(json_number(json, "mass_kg", "grains"), 39 * grain, 1e-12);
  EXPECT_NEAR(json_number(json, "", "thousand_grain_mass_g"), 1e6 * grain, 1e-9);
  const double total = json_number(json, "mass_kg", "total");
  EXPECT_NEAR(json_number(json, "mass_kg", "grains") + json_number(json, "mass_kg", "stalk") +
                  json_number(json, "mass_kg", "spike_axis") + json_number(json, "mass_kg", "connectors"),
              total, 1e-15);
  // The organ tables: one row per bond and per element, with organ names.
  const std::string bonds = slurp(dir / "out/plant_bonds.csv");
  EXPECT_EQ(lines(bonds), 1 + static_cast<std::size_t>(json_number(json, "counts", "bonds")));
  EXPECT_NE(bonds.find("internode 1 joint 4"), std::string::npos);
  EXPECT_NE(bonds.find("spikelet 13 grain 3 connector-grain"), std::string::npos);
  const std::string elements = slurp(dir / "out/plant_elements.csv");
  EXPECT_NE(elements.find("spike axis segment 13"), std::string::npos);
  // VTK: spheres with the organ group to colour by, bonds as lines.
  const std::string vtp = slurp(dir / "out/plant_spheres.vtp");
  EXPECT_NE(vtp.find("Name=\"group\""), std::string::npos);
  EXPECT_NE(vtp.find("NumberOfPoints=\"760\""), std::string::npos);
  EXPECT_NE(slurp(dir / "out/plant_bonds.vtp").find("NumberOfLines=\"106\""), std::string::npos);

  // Sampled plants differ from the mean one, and a seed gives the same plant again.
  ASSERT_EQ(wheatdem_cli("plant --variety XKH9 --variation sampled --seed 3 --out s1 --no-vtk", dir.path()).exit_code, 0);
  ASSERT_EQ(wheatdem_cli("plant --variety XKH9 --variation sampled --seed 3 --out s2 --no-vtk", dir.path()).exit_code, 0);
  const std::string s1 = slurp(dir / "s1/plant.json"), s2 = slurp(dir / "s2/plant.json");
  EXPECT_EQ(json_number(s1, "mass_kg", "total"), json_number(s2, "mass_kg", "total"));
  EXPECT_FALSE(fs::exists(dir / "s1/plant_spheres.vtp"));
}

TEST(PlantCli, CountBuildsARowAndReportsTheTime) {
  ScratchDir dir("wheatdem_plant_");
  const CliRun r = wheatdem_cli("plant --variety LC2 --count 20 --no-vtk --out out", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("built 20 plants"), std::string::npos) << r.output;
  const std::string json = slurp(dir / "out/plant.json");
  EXPECT_EQ(json_number(json, "build", "spheres"), 20 * json_number(json, "counts", "spheres"));
  EXPECT_GT(json_number(json, "build", "seconds"), 0.0);
}

TEST(PlantCli, VarietiesAreListedWithTheirSources) {
  ScratchDir dir("wheatdem_plant_");
  const CliRun r = wheatdem_cli("varieties", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* s : {"LC2", "Longchun No.2", "LM35", "XKH9", "Xinkehan No.9", "source: Fan et al."})
    EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
}

TEST(PlantCli, BadInputExitsTwoWithAMessage) {
  ScratchDir dir("wheatdem_plant_");
  CliRun r = wheatdem_cli("plant --variety LM53", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("known varieties: 'LC2', 'LM35', 'XKH9'"), std::string::npos) << r.output;
  r = wheatdem_cli("plant --variety-file nothere.toml", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("nothere.toml"), std::string::npos) << r.output;
  std::string text = wheatdem::io::builtin_variety_text("LC2");
  text.replace(text.find("value = 200.0"), 13, "value = -200.0");
  std::ofstream(dir / "bad.toml") << text;
  r = wheatdem_cli("plant --variety-file bad.toml", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("bad.toml:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("internode.1.length_mm"), std::string::npos) << r.output;
  r = wheatdem_cli("plant --variation wild", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  r = wheatdem_cli("plant --joint-height 3.0", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

namespace {

const char* kPlantsScenario = R"(
[simulation]
duration = 1e-5
[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.0e11
poisson_ratio = 0.3
[[plane]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
[[plants]]
variety = "LM35"
position = [0.0, 0.0, 0.001]
count = 3
rows = 2
spacing = 0.05
row_spacing = 0.1
fixed_base = true
[[plants]]
variety_file = "my_variety.toml"
position = [0.5, 0.0, 0.001]
direction = [1.0, 0.0, 0.0]
variation = "sampled"
seed = 5
rows = 2
row_spacing = 0.05
)";

}  // namespace

TEST(PlantScenario, PlantsSectionPlacesRowsAndTagsOrgans) {
  ScratchDir dir("wheatdem_plant_");
  std::ofstream(dir / "my_variety.toml") << wheatdem::io::builtin_variety_text("XKH9");
  std::ofstream(dir / "plants.toml") << kPlantsScenario;
  const wheatdem::io::Scenario sc = wheatdem::io::load_scenario_file(dir / "plants.toml");
  const wheatdem::wheat::Variety lm = wheatdem::io::builtin_variety("LM35");
  const wheatdem::wheat::Plant p = wheatdem::wheat::build_plant(lm, wheatdem::wheat::mean_plant(lm), {});
  const std::size_t per = 760;
  EXPECT_GT(sc.state.sphere_count(), 6 * per);
  EXPECT_EQ(sc.state.bodies.count() >= 6 * 68, true);
  // The organ groups are the scenario's groups, by name.
  for (const char* g : {"stalk", "spike_axis", "connector", "grain"})
    EXPECT_NE(std::find(sc.group_names.begin(), sc.group_names.end(), g), sc.group_names.end()) << g;
  // The clamped plants' lowest segments are held; the lying ones are free.
  int fixed = 0;
  for (std::size_t b = 0; b < sc.state.bodies.count(); ++b) fixed += sc.state.bodies.inv_mass[b] == 0.0;
  EXPECT_EQ(fixed, 6);
  ASSERT_EQ(sc.result_files.size(), 2u);
  EXPECT_EQ(lines(sc.result_files[1].second), 1 + sc.state.bonds.count());
  // The plant materials joined the scenario's "steel" rather than adding another.
  int steels = 0;
  for (const auto& m : sc.model.materials) steels += m.name == "steel";
  EXPECT_EQ(steels, 1);
  EXPECT_EQ(sc.model.pairs.size(), sc.model.materials.size() * sc.model.materials.size());
  (void)p;

  // Errors name the file, line and key.
  auto error_of = [&](const std::string& text) {
    std::ofstream(dir / "bad.toml") << text;
    try {
      wheatdem::io::load_scenario_file(dir / "bad.toml");
    } catch (const wheatdem::io::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string bad = kPlantsScenario;
  bad.replace(bad.find("\"LM35\""), 6, "\"LM36\"");
  const std::string m1 = error_of(bad);
  EXPECT_NE(m1.find("plants.0.variety"), std::string::npos) << m1;
  EXPECT_NE(m1.find("known varieties"), std::string::npos) << m1;
  bad = kPlantsScenario;
  bad.replace(bad.find("spacing = 0.05"), 14, "spacing = 0.001");
  const std::string m2 = error_of(bad);
  EXPECT_NE(m2.find("overlap"), std::string::npos) << m2;
  EXPECT_NE(m2.find("bad.toml:"), std::string::npos) << m2;
  bad = kPlantsScenario;
  bad.replace(bad.find("fixed_base = true"), 17, "fixed_bsae = true");
  EXPECT_NE(error_of(bad).find("did you mean 'fixed_base'"), std::string::npos) << error_of(bad);
}

TEST(PlantScenario, ARowOfPlantsRunsAndWritesItsOrganTables) {
  ScratchDir dir("wheatdem_plant_");
  const CliRun r = wheatdem_cli("run " WHEATDEM_SOURCE_DIR "/examples/plants_row.toml --quiet --out out --set simulation.duration=2e-4",
                                dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string summary = slurp(dir / "out/summary.json");
  EXPECT_EQ(json_number(summary, "", "spheres"), 8 * 760);
  const std::string bonds = slurp(dir / "out/plant_bonds.csv");
  EXPECT_EQ(lines(bonds), 1 + 8 * 106u);
  EXPECT_TRUE(fs::exists(dir / "out/plant_elements.csv"));
  EXPECT_NE(slurp(dir / "out/frames/spheres_00000.vtp").find("Name=\"group\""), std::string::npos);
}

// Plants laid on a running belt by a plant factory (examples/plants_on_belt.toml): the laid
// mass is the feed mass within half a plant (the factory lays a plant while the mass so far
// plus half of it is at most the feed), every plant is whole (39 grains each, one connector
// per grain), and the region on the belt weighs exactly what was laid.
TEST(PlantCli, PlantFactoryLaysTheFeedMassOnTheBelt) {
  ScratchDir dir("wheatdem_plant_belt_");
  const double feed = 0.005;  // kg: about two LM35 plants of 2.405 g
  const CliRun r = wheatdem_cli("run '" WHEATDEM_SOURCE_DIR "/examples/plants_on_belt.toml' --quiet --out out "
                                "--set factory.0.feed_mass=0.005 --set simulation.duration=0.006",
                                dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = slurp(dir / "out/summary.json");
  const double placed = json_number(json, "feed", "placed");
  const double laid = json_number(json, "feed", "placed_mass_kg");
  const double plant = laid / placed;
  EXPECT_EQ(placed, 2);
  EXPECT_LE(std::abs(laid - feed), 0.5 * plant) << "laid " << laid << " kg of a " << feed << " kg feed";
  EXPECT_EQ(json_number(json, "feed", "failed"), 0);
  const std::string csv = slurp(dir / "out/region_on_belt.csv");
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  std::stringstream row(last);
  std::vector<double> v;
  for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
  ASSERT_EQ(v.size(), 9u);
  // The CSV prints 10 significant digits: four values each rounded by up to 5e-11 relative.
  EXPECT_NEAR(v[1] + v[2] + v[3] + v[4], laid, 1e-9 * laid) << "the region holds every laid element";
  EXPECT_EQ(v[5], 2 * 39) << "grains";
  EXPECT_EQ(v[8], 2 * 39) << "connectors";
}
