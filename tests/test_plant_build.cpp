// The plant builder (SPEC 2.1-2.3) against the paper's data: the repaired Table 3 fits
// against Table 2, the built geometry (counts, diameters, spacing, connection points, angles
// measured back from coordinates), overlaps, the grain bodies and the masses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "engine/body.hpp"
#include "engine/state.hpp"
#include "io/variety_file.hpp"
#include "wheat/plant.hpp"

using namespace wheatdem;
using namespace wheatdem::wheat;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
const std::vector<std::string> kVarieties = {"LC2", "LM35", "XKH9"};

Plant mean(const Variety& v, const PlantOptions& o = {}) { return build_plant(v, mean_plant(v), o); }

// The spheres of element e, in the plant frame.
std::vector<Vec3> element_spheres(const AssemblySpheres& s, std::size_t e) {
  std::vector<Vec3> out;
  for (std::int32_t k = s.first[e]; k < s.first[e + 1]; ++k) out.push_back(s.position[static_cast<std::size_t>(k)]);
  return out;
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(dot(normalized(a), normalized(b)), -1.0, 1.0)) * kDeg;
}

}  // namespace

// SPEC 2.1: each Table 3 fit, as repaired, reproduces Table 2 at the mean ear length within
// 10 %, or the file says it does not (and the builder then uses Table 2's value).
TEST(PlantData, Table3FitsReproduceTable2OrSayTheyDoNot) {
  for (const std::string& name : kVarieties) {
    const Variety v = io::builtin_variety(name);
    const double lr = v.ear_length * 1e3;  // mm
    const double dr = v.axis_diameter_fit(lr), nr = v.spikelet_count_fit(lr);
    const double dr_err = dr / (v.axis_diameter * 1e3) - 1.0, nr_err = nr / v.spikelet_count - 1.0;
    std::printf("[table3] %-5s D_r(%.2f) = %.3f mm vs Table 2 %.2f (%+.1f %%, %s); N_r = %.2f vs %.2f (%+.1f %%, %s)\n",
                name.c_str(), lr, dr, v.axis_diameter * 1e3, 100 * dr_err,
                v.axis_diameter_fit.reproduces_table2 ? "used" : "not used", nr, v.spikelet_count, 100 * nr_err,
                v.spikelet_count_fit.reproduces_table2 ? "used" : "not used");
    for (const auto& [fit, err] : {std::pair{&v.axis_diameter_fit, dr_err}, std::pair{&v.spikelet_count_fit, nr_err}}) {
      // The flag must tell the truth either way.
      EXPECT_EQ(fit->reproduces_table2, std::abs(err) <= 0.10) << name;
      if (!fit->reproduces_table2) {
        EXPECT_FALSE(fit->note.empty()) << name;
      }
    }
    // Table 2 has no stalk diameter: the D_s fit is held to what the paper says of Fig. 2c,
    // diameters of 2-4 mm, thicker in the middle internodes than at the ends.
    std::vector<double> d;
    for (const InternodeData& in : v.internodes) d.push_back(v.stalk_diameter(in.length * 1e3));
    for (double x : d) {
      EXPECT_GT(x, 2.0) << name;
      EXPECT_LT(x, 4.0) << name;
    }
    const auto widest = std::max_element(d.begin(), d.end()) - d.begin();
    EXPECT_GT(widest, 0) << name;
    EXPECT_LT(widest, static_cast<long>(d.size()) - 1) << name;
  }
  // The values SPEC 2.1 names: XKH9's D_r only reproduces 2.05 mm with -8.20e-3 L^2.
  const Variety x = io::builtin_variety("XKH9");
  EXPECT_DOUBLE_EQ(x.axis_diameter_fit.c2, -8.20e-3);
  EXPECT_NEAR(x.axis_diameter_fit(90.7), 2.14, 0.005);
}

// SPEC 2.1: Table 4's columns are internodes, each holding LC2, LM35, XKH9.
TEST(PlantData, Table4IsReadByInternodeAndVariety) {
  const double e1[3] = {1337.66, 1605.05, 2340.91};
  for (int k = 0; k < 3; ++k) {
    const Variety v = io::builtin_variety(kVarieties[static_cast<std::size_t>(k)]);
    EXPECT_DOUBLE_EQ(v.internodes[0].youngs_modulus, e1[k] * 1e6);
    // l_e = E / K_unit^n is 80 mm for internodes 1 and 2 (paper 3.3.2), less below.
    EXPECT_NEAR(v.internodes[0].effective_length(), 0.080, 0.0005);
    EXPECT_NEAR(v.internodes[1].effective_length(), 0.080, 0.0005);
    EXPECT_LT(v.internodes.back().effective_length(), 0.05);
  }
  EXPECT_EQ(io::builtin_variety("LC2").internodes.size(), 4u);  // No.5 is empty for LC2
  EXPECT_DOUBLE_EQ(io::builtin_variety("LM35").internodes[4].youngs_modulus, 438.20e6);
  EXPECT_DOUBLE_EQ(io::builtin_variety("XKH9").internodes[4].youngs_modulus, 431.32e6);
  EXPECT_DOUBLE_EQ(io::builtin_variety("XKH9").internodes[4].shear_strength, 0.33e6);
  // Every assumed value carries a note; SPEC 2.1's list is among them.
  const Variety lm = io::builtin_variety("LM35");
  std::set<std::string> keys;
  for (const AssumedValue& a : lm.assumed) {
    EXPECT_FALSE(a.note.empty()) << a.key;
    keys.insert(a.key);
  }
  for (const char* k : {"internode.0.length_mm", "internode.4.linear_density_g_per_m", "grain.density_g_per_cm3",
                        "grain.youngs_modulus_MPa", "stalk.poisson_ratio", "grain.poisson_ratio",
                        "ear.axis_radius_coefficients", "pair.0.rolling_friction"})
    EXPECT_TRUE(keys.count(k)) << k;
}

// SPEC 2.2, 2.3: counts, diameters, spacing and connection points of the built plant.
TEST(PlantGeometry, CountsDiametersSpacingAndConnectionPoints) {
  for (const std::string& name : kVarieties) {
    const Variety v = io::builtin_variety(name);
    const Plant p = mean(v);
    const PlantSummary& s = p.summary;
    const int spikelets = static_cast<int>(std::lround(v.spikelet_count));
    EXPECT_EQ(s.spikelets, spikelets) << name;
    EXPECT_EQ(s.grains, 3 * spikelets) << name;
    EXPECT_EQ(s.connector.spheres, s.grains) << name;
    EXPECT_EQ(s.grain.bodies, s.grains) << name;
    EXPECT_EQ(s.spike_axis.bodies, spikelets) << name;
    EXPECT_EQ(s.spike_axis.spheres, 5 * spikelets) << name;
    EXPECT_EQ(static_cast<int>(s.internodes.size()), static_cast<int>(std::lround(v.internode_count_mean))) << name;

    const AssemblySpheres sp = assembly_spheres(p.assembly, p.parts.templates);
    double worst_d = 0.0, worst_gap = 0.0;
    for (std::size_t k = 0; k < s.internodes.size(); ++k) {
      const PlantSummary::Internode& in = s.internodes[k];
      const double want_d = v.stalk_diameter(v.internodes[k].length * 1e3) * 1e-3;
      const InternodeData& data = v.internodes[k];
      const int nc = std::clamp(static_cast<int>(std::lround(data.length / data.effective_length())), 3, 6);
      EXPECT_EQ(in.segments, nc) << name << " internode " << in.number;
      EXPECT_GE(in.segments, 3);
      EXPECT_LE(in.segments, 6);
      // Every sphere of the internode's segments: diameter D_s, and 0.9 D_s from the next.
      std::vector<double> z;
      int segments = 0;
      for (std::size_t e = 0; e < p.element_organs.size(); ++e) {
        const OrganRecord& r = p.element_organs[e];
        if (r.kind != OrganKind::kStalkSegment || r.internode != in.number) continue;
        ++segments;
        for (std::int32_t q = sp.first[e]; q < sp.first[e + 1]; ++q) {
          worst_d = std::max(worst_d, std::abs(2.0 * sp.radius[static_cast<std::size_t>(q)] / want_d - 1.0));
          EXPECT_NEAR(sp.position[static_cast<std::size_t>(q)].x, 0.0, 1e-12);
          z.push_back(sp.position[static_cast<std::size_t>(q)].z);
        }
      }
      EXPECT_EQ(segments, nc);
      std::sort(z.begin(), z.end());
      ASSERT_EQ(static_cast<int>(z.size()), in.spheres);
      for (std::size_t q = 1; q < z.size(); ++q) worst_gap = std::max(worst_gap, std::abs((z[q] - z[q - 1]) / (0.9 * want_d) - 1.0));
      // The built internode is a whole number of 0.9 D_s steps: within half a step of L_s.
      EXPECT_LE(std::abs(in.length - data.length), 0.45 * want_d + 1e-12);
      std::printf("[stalk] %-5s internode %d: L_s %.1f mm (built %.2f), D_s %.3f mm, %d spheres, l_e %.0f mm, n_c %d\n",
                  name.c_str(), in.number, data.length * 1e3, in.length * 1e3, want_d * 1e3, in.spheres,
                  data.effective_length() * 1e3, in.segments);
    }
    // Rounding only: the diameters are D_s(L_s) and the spacing 0.9 D_s.
    EXPECT_LT(worst_d, 1e-12) << name;
    EXPECT_LT(worst_gap, 1e-9) << name;
  }
}

// SPEC 2.3 / Eqs. 3-7: the growth angle alpha (middle grain against the ear axis) and the
// offset angle beta (lateral against middle grain), measured back from the built coordinates,
// are Table 2's within 0.5 degrees, and spikelets alternate sides.
TEST(PlantGeometry, GrowthAndOffsetAnglesMeasuredBackMatchTable2) {
  for (const std::string& name : kVarieties) {
    const Variety v = io::builtin_variety(name);
    const Plant p = mean(v);
    const AssemblySpheres sp = assembly_spheres(p.assembly, p.parts.templates);
    // Each grain's axis, from its first (node end) to its last sphere.
    std::vector<Vec3> middle_axis(static_cast<std::size_t>(p.summary.spikelets + 1));
    double worst_alpha = 0.0, worst_beta = 0.0;
    int grains = 0;
    for (std::size_t e = 0; e < p.element_organs.size(); ++e)
      if (p.element_organs[e].kind == OrganKind::kGrain && p.element_organs[e].grain == 1) {
        const std::vector<Vec3> g = element_spheres(sp, e);
        middle_axis[static_cast<std::size_t>(p.element_organs[e].spikelet)] = g.back() - g.front();
      }
    for (std::size_t e = 0; e < p.element_organs.size(); ++e) {
      const OrganRecord& r = p.element_organs[e];
      if (r.kind != OrganKind::kGrain) continue;
      ++grains;
      const std::vector<Vec3> g = element_spheres(sp, e);
      const Vec3 axis = g.back() - g.front();
      const Vec3 mid = middle_axis[static_cast<std::size_t>(r.spikelet)];
      if (r.grain == 1) {
        worst_alpha = std::max(worst_alpha, std::abs(angle_deg(axis, {0, 0, 1}) - v.growth_angle * kDeg));
        // Alternating sides: odd spikelets lean to +y, even ones to -y.
        EXPECT_GT(axis.y * (r.spikelet % 2 == 1 ? 1.0 : -1.0), 0.0) << name << " spikelet " << r.spikelet;
      } else {
        worst_beta = std::max(worst_beta, std::abs(angle_deg(axis, mid) - v.offset_angle * kDeg));
      }
    }
    std::printf("[angles] %-5s alpha %.2f deg, beta %.2f deg: worst error %.2e and %.2e deg over %d grains\n",
                name.c_str(), v.growth_angle * kDeg, v.offset_angle * kDeg, worst_alpha, worst_beta, grains);
    EXPECT_LT(worst_alpha, 0.5) << name;
    EXPECT_LT(worst_beta, 0.5) << name;
    EXPECT_EQ(grains, 3 * p.summary.spikelets);
  }
}

// SPEC 2.3: no two spheres of different bodies overlap, except bonded pairs, for every
// variety, with a joint placed, and for sampled plants; the shift that takes is reported.
TEST(PlantGeometry, NoOverlapBetweenBodiesExceptBondedPairs) {
  std::mt19937_64 rng(11);
  for (const std::string& name : kVarieties) {
    const Variety v = io::builtin_variety(name);
    std::vector<Plant> plants = {mean(v), mean(v, PlantOptions{Variation::kOff, 1, 0.2})};
    for (int k = 0; k < 20; ++k) plants.push_back(build_plant(v, sample_plant(v, rng), {Variation::kSampled, 11, -1.0}));
    double worst = 0.0, shift_max = 0.0;
    for (const Plant& p : plants) {
      const OverlapReport r = unbonded_overlap(p.assembly, p.parts.templates);
      worst = std::max(worst, r.max_overlap);
      shift_max = std::max(shift_max, p.summary.grain_shift_max);
      EXPECT_GT(r.pairs_checked, 0);
    }
    const PlantSummary& s = plants.front().summary;
    std::printf("[overlap] %-5s largest unbonded overlap %.2e m over %zu plants; mean plant: %lld of %lld grains "
                "shifted, mean %.3f mm, max %.3f mm (max over sampled %.3f mm)\n",
                name.c_str(), worst, plants.size(), static_cast<long long>(s.grains_shifted),
                static_cast<long long>(s.grains), 1e3 * s.grain_shift_mean, 1e3 * s.grain_shift_max, 1e3 * shift_max);
    // 1e-9 m: rounding of positions built from trigonometry (the clearance kept is 1e-7 m).
    EXPECT_LT(worst, 1e-9) << name;
    // The check can fail: without the shift the grains of a spikelet do overlap at the node.
    EXPECT_GT(s.grain_shift_max, 0.0);
  }
  // And the checker sees an overlap when there is one: move a grain onto its neighbour.
  const Variety v = io::builtin_variety("LM35");
  Plant p = mean(v);
  std::size_t g1 = 0, g2 = 0;
  for (std::size_t e = 0; e < p.element_organs.size(); ++e)
    if (p.element_organs[e].kind == OrganKind::kGrain) (g1 == 0 ? g1 : g2) = e;
  p.assembly.elements[g1].position = p.assembly.elements[g2].position + Vec3{5e-4, 0, 0};
  EXPECT_GT(unbonded_overlap(p.assembly, p.parts.templates).max_overlap, 1e-3);
}

// SPEC 2.3: the 9-sphere grain has the spheroid's length and equivalent width within 2 %, its
// union volume within 5 %, and the mass density x spheroid volume.
TEST(PlantGeometry, GrainBodyFitsTheSpheroid) {
  for (const std::string& name : kVarieties) {
    const Variety v = io::builtin_variety(name);
    std::vector<double> c, r;
    const double width = 0.5 * (v.grain_width + v.grain_thickness);
    grain_spheres(v.grain_length, width, 9, c, r);
    ASSERT_EQ(c.size(), 9u);
    double lo = 1e9, hi = -1e9, rmax = 0.0;
    for (std::size_t k = 0; k < c.size(); ++k) {
      lo = std::min(lo, c[k] - r[k]);
      hi = std::max(hi, c[k] + r[k]);
      rmax = std::max(rmax, r[k]);
    }
    const double a = 0.5 * v.grain_length, b = 0.5 * width;
    const double spheroid = 4.0 / 3.0 * std::numbers::pi * a * b * b;
    const Plant p = mean(v);
    const BodyTemplate* grain = nullptr;
    for (const BodyTemplate& t : p.parts.templates)
      if (t.name == v.name + ".grain") grain = &t;
    ASSERT_NE(grain, nullptr);
    // The union volume by the engine's own integration (union_mass_properties), independent of
    // the builder's exact collinear formula.
    std::vector<TemplateSphere> spheres;
    for (std::size_t k = 0; k < c.size(); ++k) spheres.push_back({{0, 0, c[k]}, r[k], 0});
    const MassProperties mp = union_mass_properties(spheres, 1.0);
    std::printf("[grain] %-5s L %.4f mm (%.4f), width %.4f mm (%.4f), union %.5e m^3 (engine %.5e) vs spheroid %.5e "
                "(%+.2e), mass %.4g mg, 1000-grain %.2f g\n",
                name.c_str(), (hi - lo) * 1e3, v.grain_length * 1e3, 2e3 * rmax, width * 1e3, grain->volume, mp.volume,
                spheroid, grain->volume / spheroid - 1.0, grain->mass * 1e6, grain->mass * 1e6);
    EXPECT_NEAR((hi - lo) / v.grain_length, 1.0, 0.02);
    EXPECT_NEAR(2.0 * rmax / width, 1.0, 0.02);
    EXPECT_NEAR(grain->volume / spheroid, 1.0, 0.05);
    EXPECT_NEAR(mp.volume / spheroid, 1.0, 0.05);
    // The exact collinear union and the engine's quadrature agree (the quadrature's own error
    // is below 1e-4 in the lens regions).
    EXPECT_NEAR(grain->volume / mp.volume, 1.0, 1e-4);
    EXPECT_NEAR(grain->mass / (v.grain_density * spheroid), 1.0, 1e-12);
    // Thousand-grain mass in the range wheat has.
    EXPECT_GT(grain->mass * 1e6, 30.0);
    EXPECT_LT(grain->mass * 1e6, 50.0);
  }
}

// The builder's exact mass properties of collinear spheres against make_body_template's
// (the engine's union integration): mass, principal moments and where the spheres are.
TEST(PlantGeometry, CollinearTemplateMatchesTheEnginesUnionIntegration) {
  const std::vector<Material> mats = {{"m", 1300.0, 1e8, 0.3}};
  const std::vector<double> c = {0.0, 1.36e-3, 2.72e-3, 4.08e-3, 5.44e-3};
  const std::vector<double> r = {0.78e-3, 0.88e-3, 0.975e-3, 1.07e-3, 1.17e-3};
  const BodyTemplate mine = collinear_body_template("axis", c, r, 0, mats);
  std::vector<TemplateSphere> s;
  for (std::size_t k = 0; k < c.size(); ++k) s.push_back({{0, 0, c[k]}, r[k], 0});
  const BodyTemplate engine = make_body_template("axis", s, mats);
  EXPECT_NEAR(mine.mass / engine.mass, 1.0, 2e-4);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mine.inertia[k] / engine.inertia[k], 1.0, 2e-4) << k;
  EXPECT_NEAR(mine.centre_of_mass.z, engine.centre_of_mass.z, 1e-7);
  // The spheres land at the same places (both frames rebuild the template frame).
  for (std::size_t k = 0; k < c.size(); ++k) {
    const Vec3 a = mine.centre_of_mass + rotate(mine.principal, mine.sphere_offset[k]);
    EXPECT_NEAR(a.z, c[k], 1e-12);
    EXPECT_NEAR(norm(Vec3{a.x, a.y, 0.0}), 0.0, 1e-12);
  }
}

// Plant mass: grains, stalk (linear density x length) and the ear's parts add up to the
// total; the stalk's mass is its linear density times the built length.
TEST(PlantMass, OrgansAddUpAndTheStalkFollowsItsLinearDensity) {
  for (const std::string& name : kVarieties) {
    const Variety v = io::builtin_variety(name);
    const Plant p = mean(v);
    const PlantSummary& s = p.summary;
    double total = 0.0, stalk = 0.0, grains = 0.0;
    for (std::size_t e = 0; e < p.assembly.elements.size(); ++e) {
      const AssemblyElement& el = p.assembly.elements[e];
      const double m = el.template_index >= 0
                           ? p.parts.templates[static_cast<std::size_t>(el.template_index)].mass
                           : p.parts.materials[static_cast<std::size_t>(el.material)].density * 4.0 / 3.0 *
                                 std::numbers::pi * el.radius * el.radius * el.radius;
      total += m;
      if (p.element_organs[e].kind == OrganKind::kStalkSegment) stalk += m;
      if (p.element_organs[e].kind == OrganKind::kGrain) grains += m;
    }
    double stalk_expected = 0.0;
    for (std::size_t k = 0; k < s.internodes.size(); ++k) stalk_expected += v.internodes[k].linear_density * s.internodes[k].length;
    std::printf("[mass] %-5s grains %.4f g (%lld x %.2f mg), stalk %.4f g (linear density x length %.4f g), axis %.4f g, "
                "connectors %.4f g, total %.4f g\n",
                name.c_str(), 1e3 * s.mass_grains, static_cast<long long>(s.grains), 1e6 * s.grain_mass, 1e3 * s.mass_stalk,
                1e3 * stalk_expected, 1e3 * s.mass_spike_axis, 1e3 * s.mass_connectors, 1e3 * s.total_mass);
    EXPECT_NEAR(s.mass_stalk + s.mass_spike_axis + s.mass_connectors + s.mass_grains, s.total_mass, 1e-15);
    EXPECT_NEAR(total / s.total_mass, 1.0, 1e-12);
    EXPECT_NEAR(stalk / stalk_expected, 1.0, 1e-12);
    EXPECT_NEAR(grains / (s.grains * s.grain_mass), 1.0, 1e-12);
    EXPECT_NEAR(s.mass_grains, grains, 1e-15);
  }
}

// The optional joint lands on a stalk connection point within half a sphere step of the
// height asked for (the paper cuts at 200 mm, on a joint); off by default.
TEST(PlantGeometry, JointAtAGivenHeight) {
  const Variety v = io::builtin_variety("LM35");
  EXPECT_LT(mean(v).summary.joint_height, 0.0);
  for (const double h : {0.2, 0.1234, 0.6}) {
    const Plant p = mean(v, PlantOptions{Variation::kOff, 1, h});
    const AssemblySpheres sp = assembly_spheres(p.assembly, p.parts.templates);
    double nearest = 1e9, step = 0.0;
    for (const AssemblyBond& b : p.assembly.bonds) {
      if (p.element_organs[static_cast<std::size_t>(b.element_b)].kind != OrganKind::kStalkSegment) continue;
      const double za = sp.position[static_cast<std::size_t>(sp.first[static_cast<std::size_t>(b.element_a)] + b.sphere_a)].z;
      const double zb = sp.position[static_cast<std::size_t>(sp.first[static_cast<std::size_t>(b.element_b)] + b.sphere_b)].z;
      if (std::abs(0.5 * (za + zb) - h) < nearest) {
        nearest = std::abs(0.5 * (za + zb) - h);
        step = zb - za;
      }
    }
    std::printf("[joint] asked %.4f m: joint at %.4f m (%.2f mm off, sphere step %.2f mm)\n", h, p.summary.joint_height,
                1e3 * nearest, 1e3 * step);
    EXPECT_LE(nearest, 0.5 * step + 1e-12);
    EXPECT_NEAR(p.summary.joint_height, h, 0.5 * step + 1e-12);
    // Still 3-6 connection points per internode.
    for (const PlantSummary::Internode& in : p.summary.internodes) {
      EXPECT_GE(in.segments, 3);
      EXPECT_LE(in.segments, 6);
    }
  }
  EXPECT_THROW(mean(v, PlantOptions{Variation::kOff, 1, 5.0}), std::invalid_argument);
}

// Rows and groups: plants at the grid's bases, each a copy of the one built.
TEST(PlantGeometry, RowsOfPlantsAtTheirSpacing) {
  const std::vector<Vec3> bases = plant_grid({1.0, 2.0, 0.0}, 4, 2, 0.05, 0.2);
  ASSERT_EQ(bases.size(), 8u);
  EXPECT_NEAR(bases[3].x, 1.15, 1e-12);
  EXPECT_NEAR(bases[5].y, 2.2, 1e-12);
  const Variety v = io::builtin_variety("LC2");
  const Plant p = mean(v);
  Model model;
  State state;
  const PartsIndex index = register_plant_parts(model, p.parts, PairProperties{});
  const Assembly a = model_assembly(p, index);
  for (const Vec3& b : bases) {
    PlantPlacement where;
    where.base = b;
    place_plant(model, state, a, where);
  }
  const std::size_t per = static_cast<std::size_t>(p.summary.stalk.spheres + p.summary.spike_axis.spheres +
                                                   p.summary.connector.spheres + p.summary.grain.spheres);
  EXPECT_EQ(state.sphere_count(), 8 * per);
  EXPECT_EQ(state.bonds.count(), 8 * p.assembly.bonds.size());
  // The first sphere of plant k is the plant's first sphere moved to its base.
  for (std::size_t k = 0; k < bases.size(); ++k) {
    const Vec3 x = state.position[static_cast<std::size_t>(state.slot_of_id[k * per])];
    EXPECT_NEAR(x.x, bases[k].x, 1e-12);
    EXPECT_NEAR(x.y, bases[k].y, 1e-12);
  }
  // Registering a second variety's parts keeps the first's pair coefficients.
  const PairCoefficients before = model.pair(index.material[0], index.material[1]);
  const Plant q = mean(io::builtin_variety("XKH9"));
  register_plant_parts(model, q.parts, PairProperties{});
  EXPECT_EQ(model.pair(index.material[0], index.material[1]).friction, before.friction);
  EXPECT_EQ(model.pair(index.material[0], index.material[1]).e_star, before.e_star);
  // A lying plant: direction x, its tip far along +x.
  Model m2;
  State s2;
  const Assembly a2 = model_assembly(p, register_plant_parts(m2, p.parts, PairProperties{}));
  PlantPlacement lying;
  lying.direction = {1, 0, 0};
  place_plant(m2, s2, a2, lying);
  double xmax = 0.0, zmax = 0.0;
  for (std::size_t i = 0; i < s2.sphere_count(); ++i) {
    xmax = std::max(xmax, s2.position[i].x);
    zmax = std::max(zmax, std::abs(s2.position[i].z));
  }
  EXPECT_NEAR(xmax, p.summary.stalk_length, 0.15);
  EXPECT_LT(zmax, 0.03);
}
