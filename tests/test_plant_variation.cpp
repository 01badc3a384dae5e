// Plant-to-plant variation (SPEC 2.4): 200 sampled plants reproduce the configured means and
// spreads within sampling error, the same seed gives the same plants, and bad variety input
// is refused with a message that says what and where.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "io/variety_file.hpp"
#include "wheat/plant.hpp"

using namespace wheatdem;
using namespace wheatdem::wheat;

namespace {

// Two-sided 99.9 % bounds for one check: the mean within z sigma / sqrt(n), and (n - 1) s^2 /
// sigma^2 between the chi-square quantiles (Wilson-Hilferty), z = 3.29. The seed is fixed, so
// the test is deterministic; the level says how unlikely a failure is if the sampler is right.
constexpr double kZ = 3.2905;

double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

struct Check {
  std::string what;
  std::vector<double> x;
  double mean, sd;
};

void expect_distribution(const std::string& variety, const Check& c) {
  const double n = static_cast<double>(c.x.size());
  double m = 0.0;
  for (double v : c.x) m += v;
  m /= n;
  double ss = 0.0;
  for (double v : c.x) ss += (v - m) * (v - m);
  const double s = std::sqrt(ss / (n - 1.0));
  const double mean_bound = kZ * c.sd / std::sqrt(n);
  const double q = (n - 1.0) * s * s / (c.sd * c.sd);
  const double lo = chi2_quantile(n - 1.0, -kZ), hi = chi2_quantile(n - 1.0, kZ);
  std::printf("[variation] %-5s %-28s mean %.5g (want %.5g +- %.2g), sd %.4g (want %.4g, ratio %.3f in [%.3f, %.3f])\n",
              variety.c_str(), c.what.c_str(), m, c.mean, mean_bound, s, c.sd, s / c.sd, std::sqrt(lo / (n - 1.0)),
              std::sqrt(hi / (n - 1.0)));
  EXPECT_LE(std::abs(m - c.mean), mean_bound) << variety << " " << c.what;
  EXPECT_GE(q, lo) << variety << " " << c.what;
  EXPECT_LE(q, hi) << variety << " " << c.what;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string error_of(const std::string& text) {
  try {
    io::load_variety_string(text, "my.toml");
  } catch (const io::ScenarioError& e) {
    return e.what();
  }
  return "";
}

int line_of(const std::string& text, const std::string& needle, int nth = 1) {
  std::size_t at = 0;
  for (int k = 0; k < nth; ++k) at = text.find(needle, k == 0 ? 0 : at + 1);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

}  // namespace

TEST(PlantVariation, TwoHundredSampledPlantsReproduceTheConfiguredSpreads) {
  constexpr int kPlants = 200;
  for (const char* name : {"LC2", "LM35", "XKH9"}) {
    const Variety v = io::builtin_variety(name);
    const VariationData& s = v.variation;
    std::mt19937_64 rng(20241214);
    Check count{"internode count (drawn)", {}, v.internode_count_mean, s.internode_count_sd};
    Check length{"internode 1 length (m)", {}, v.internodes[0].length, s.internode_length_cv * v.internodes[0].length};
    Check residual{"internode 1 D_s / fit(L_s)", {}, 1.0, s.internode_diameter_cv};
    Check ear{"ear length (m)", {}, v.ear_length, s.ear_length_cv * v.ear_length};
    // The Table 3 fits that reproduce Table 2 carry the ear length's spread into N_r and D_r
    // through their slope at the mean: sd^2 = (N_r slope/fit sigma_L)^2 + sd_N^2, and for D_r
    // the product of two independent factors.
    const double lr = v.ear_length * 1e3, sl = s.ear_length_cv * lr;
    auto rel_slope = [&](const CubicFit& f) {
      return f.reproduces_table2 ? ((3.0 * f.c3 * lr + 2.0 * f.c2) * lr + f.c1) / f(lr) : 0.0;
    };
    const double a_n = rel_slope(v.spikelet_count_fit) * sl, a_d = rel_slope(v.axis_diameter_fit) * sl;
    Check spikelets{"spikelet count (drawn)", {}, v.spikelet_count,
                    std::sqrt(std::pow(v.spikelet_count * a_n, 2) + s.spikelet_count_sd * s.spikelet_count_sd)};
    Check axis{"axis diameter (m)", {}, v.axis_diameter,
               v.axis_diameter * std::sqrt(a_d * a_d + s.axis_diameter_cv * s.axis_diameter_cv +
                                           a_d * a_d * s.axis_diameter_cv * s.axis_diameter_cv)};
    Check grain_l{"grain length (m)", {}, v.grain_length, s.grain_size_cv * v.grain_length};
    Check grain_w{"grain width (m)", {}, v.grain_width, s.grain_size_cv * v.grain_width};
    Check grain_t{"grain thickness (m)", {}, v.grain_thickness, s.grain_size_cv * v.grain_thickness};
    Check sigma{"internode 1 sigma_max (Pa)", {}, v.internodes[0].tensile_strength,
                s.bond_strength_cv * v.internodes[0].tensile_strength};
    Check joint{"joint sigma_max (Pa)", {}, v.joint.tensile_strength, s.bond_strength_cv * v.joint.tensile_strength};
    int full = 0, clamped_axis = 0;
    double worst_overlap = 0.0;
    for (int k = 0; k < kPlants; ++k) {
      const PlantDimensions d = sample_plant(v, rng);
      count.x.push_back(d.draws.internode_count);
      length.x.push_back(d.internodes[0].length);
      residual.x.push_back(d.draws.diameter_residual[0]);
      ear.x.push_back(d.ear_length);
      spikelets.x.push_back(d.draws.spikelet_count);
      axis.x.push_back(d.axis_diameter);
      grain_l.x.push_back(d.grain_length);
      grain_w.x.push_back(d.grain_width);
      grain_t.x.push_back(d.grain_thickness);
      sigma.x.push_back(d.internodes[0].tensile_strength);
      joint.x.push_back(d.joint_tensile_strength);
      if (d.internodes.size() == v.internodes.size()) ++full;
      if (d.axis_diameter >= largest_axis_diameter(v, d.spikelet_spacing) * (1.0 - 1e-12)) ++clamped_axis;
      // Every sampled plant builds, without overlaps.
      const Plant p = build_plant(v, d, {Variation::kSampled, 1, -1.0});
      worst_overlap = std::max(worst_overlap, unbonded_overlap(p.assembly, p.parts.templates).max_overlap);
      EXPECT_EQ(p.summary.spikelets, d.spikelets);
    }
    for (const Check* c : {&count, &length, &residual, &ear, &spikelets, &axis, &grain_l, &grain_w, &grain_t, &sigma, &joint})
      expect_distribution(name, *c);
    // The rounded internode count: all of the file's internodes where the draw rounds up to
    // at least that many (the count is capped at the file's internodes).
    const double cut = static_cast<double>(v.internodes.size()) - 0.5;
    const double p_full = 0.5 * std::erfc((cut - v.internode_count_mean) / (s.internode_count_sd * std::sqrt(2.0)));
    const double frac = static_cast<double>(full) / kPlants;
    std::printf("[variation] %-5s plants with all %zu internodes %.3f (want %.3f +- %.3f); axis diameter capped by the "
                "spacing in %d of %d; largest overlap %.1e m\n",
                name, v.internodes.size(), frac, p_full, kZ * std::sqrt(p_full * (1 - p_full) / kPlants), clamped_axis,
                kPlants, worst_overlap);
    EXPECT_LE(std::abs(frac - p_full), kZ * std::sqrt(p_full * (1 - p_full) / kPlants));
    EXPECT_LT(worst_overlap, 1e-9);
  }
}

TEST(PlantVariation, TheSameSeedGivesTheSamePlants) {
  const Variety v = io::builtin_variety("LM35");
  auto plants = [&](std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<Plant> out;
    for (int k = 0; k < 5; ++k) out.push_back(build_plant(v, sample_plant(v, rng), {Variation::kSampled, seed, -1.0}));
    return out;
  };
  const std::vector<Plant> a = plants(7), b = plants(7), c = plants(8);
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].assembly.elements.size(), b[k].assembly.elements.size());
    for (std::size_t e = 0; e < a[k].assembly.elements.size(); ++e) {
      EXPECT_EQ(a[k].assembly.elements[e].position.x, b[k].assembly.elements[e].position.x);
      EXPECT_EQ(a[k].assembly.elements[e].position.z, b[k].assembly.elements[e].position.z);
    }
    EXPECT_EQ(a[k].summary.total_mass, b[k].summary.total_mass);
  }
  EXPECT_NE(a[0].summary.total_mass, c[0].summary.total_mass);
  // Off: every plant is the mean plant.
  EXPECT_EQ(mean_plant(v).spikelets, 13);
  EXPECT_EQ(build_plant(v, mean_plant(v), {}).summary.total_mass, build_plant(v, mean_plant(v), {}).summary.total_mass);
}

TEST(PlantInput, UnknownVarietyListsTheKnownOnes) {
  try {
    io::builtin_variety("LM53");
    FAIL() << "no error";
  } catch (const io::ScenarioError& e) {
    const std::string m = e.what();
    std::printf("[input] %s\n", m.c_str());
    for (const char* n : {"'LM53'", "LC2", "LM35", "XKH9"}) EXPECT_NE(m.find(n), std::string::npos) << m;
  }
}

TEST(PlantInput, AVarietyFileMissingAValueNamesItWithFileAndLine) {
  const std::string text = io::builtin_variety_text("LM35");
  // Internode 2 without its tensile strength: the error names the key and the line of its
  // [[internode]] table.
  std::string cut = text;
  const std::string victim = "tensile_strength_MPa = 1.63\n";
  ASSERT_NE(cut.find(victim), std::string::npos);
  cut.erase(cut.find(victim), victim.size());
  const std::string m = error_of(cut);
  std::printf("[input] %s\n", m.c_str());
  EXPECT_NE(m.find("internode.1.tensile_strength_MPa"), std::string::npos) << m;
  EXPECT_NE(m.find("my.toml:" + std::to_string(line_of(cut, "[[internode]]", 2)) + ":"), std::string::npos) << m;

  // A whole table missing.
  std::string no_grain = text;
  no_grain.replace(no_grain.find("[grain]"), 7, "[grian]");
  const std::string g = error_of(no_grain);
  std::printf("[input] %s\n", g.c_str());
  EXPECT_NE(g.find("grian"), std::string::npos) << g;
}

TEST(PlantInput, NoInternodesAndNegativeLengthsAreRefused) {
  const std::string text = io::builtin_variety_text("LM35");
  // No [[internode]] at all: internode count 0.
  std::string none = text;
  const std::size_t a = none.find("[[internode]]"), b = none.find("[ear]");
  none.erase(a, b - a);
  const std::string m0 = error_of(none);
  std::printf("[input] %s\n", m0.c_str());
  EXPECT_NE(m0.find("internode count 0"), std::string::npos) << m0;
  // A mean internode count of 0.
  std::string zero = text;
  zero.replace(zero.find("internode_count_mean = 4.92"), 27, "internode_count_mean = 0.0");
  EXPECT_NE(error_of(zero).find("stalk.internode_count_mean"), std::string::npos) << error_of(zero);
  // A negative length, in an assumed value and in a plain one.
  std::string neg = text;
  neg.replace(neg.find("value = 350.0"), 13, "value = -350.0");
  const std::string m1 = error_of(neg);
  std::printf("[input] %s\n", m1.c_str());
  EXPECT_NE(m1.find("internode.0.length_mm"), std::string::npos) << m1;
  EXPECT_NE(m1.find("> 0 (mm)"), std::string::npos) << m1;
  EXPECT_NE(m1.find("my.toml:" + std::to_string(line_of(neg, "-350.0")) + ":"), std::string::npos) << m1;
  std::string neg_grain = text;
  neg_grain.replace(neg_grain.find("length_mm = 6.07"), 16, "length_mm = -6.07");
  EXPECT_NE(error_of(neg_grain).find("grain.length_mm"), std::string::npos);
  // An assumed value without its note.
  std::string bare = text;
  bare.replace(bare.find("{ value = 0.45, assumed"), 23, "{ value = 0.45, asumed");
  EXPECT_NE(error_of(bare).find("asumed"), std::string::npos) << error_of(bare);
  // The builder refuses dimensions that do not make a plant.
  const Variety v = io::builtin_variety("LM35");
  PlantDimensions d = mean_plant(v);
  d.internodes.clear();
  EXPECT_THROW(build_plant(v, d, {}), std::invalid_argument);
  d = mean_plant(v);
  d.internodes[1].length = -0.1;
  EXPECT_THROW(build_plant(v, d, {}), std::invalid_argument);
  // The shipped files are the ones compiled in.
  EXPECT_EQ(slurp(WHEATDEM_SOURCE_DIR "/data/varieties/LM35.toml"), text);
}
