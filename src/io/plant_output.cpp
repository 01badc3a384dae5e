#include "io/plant_output.hpp"

#include <fmt/format.h>

#include <numbers>

namespace wheatdem::io {

namespace {

Json count_json(const wheat::PlantSummary::Count& c) {
  Json j = Json::object();
  j["spheres"] = c.spheres;
  j["bodies"] = c.bodies;
  j["bonds"] = c.bonds;
  return j;
}

constexpr double kDeg = 180.0 / std::numbers::pi;

}  // namespace

Json plant_json(const wheat::Plant& plant, const wheat::Variety& v, const wheat::PlantOptions& options) {
  const wheat::PlantSummary& s = plant.summary;
  Json j = Json::object();
  j["variety"] = plant.variety;
  j["variety_file"] = v.file;
  j["variation"] = options.variation == wheat::Variation::kSampled ? "sampled" : "off";
  j["seed"] = static_cast<std::int64_t>(options.seed);

  Json& c = j["counts"];
  c["spikelets"] = s.spikelets;
  c["grains"] = s.grains;
  c["internodes"] = static_cast<std::int64_t>(s.internodes.size());
  c["spheres"] = s.stalk.spheres + s.spike_axis.spheres + s.connector.spheres + s.grain.spheres;
  c["bodies"] = s.stalk.bodies + s.spike_axis.bodies + s.grain.bodies;
  c["lone_spheres"] = s.connector.spheres;
  c["bonds"] = static_cast<std::int64_t>(plant.assembly.bonds.size());
  c["stalk"] = count_json(s.stalk);
  c["spike_axis"] = count_json(s.spike_axis);
  c["connector"] = count_json(s.connector);
  c["grain"] = count_json(s.grain);

  Json& m = j["mass_kg"];
  m["grains"] = s.mass_grains;
  m["stalk"] = s.mass_stalk;
  m["spike_axis"] = s.mass_spike_axis;
  m["connectors"] = s.mass_connectors;
  m["total"] = s.total_mass;
  m["one_grain"] = s.grain_mass;
  j["thousand_grain_mass_g"] = 1000.0 * s.grain_mass * 1000.0;

  j["height_m"] = s.height;
  // Below 1 the upright plant, clamped at its base, buckles under its own weight.
  j["buckling_gravity_factor"] = wheat::buckling_gravity_factor(plant);
  j["stalk_length_m"] = s.stalk_length;
  j["joint_height_m"] = s.joint_height >= 0.0 ? Json(s.joint_height) : Json(nullptr);
  Json& ins = j["internodes"];
  ins = Json::array();
  for (std::size_t k = 0; k < s.internodes.size(); ++k) {
    const wheat::PlantSummary::Internode& i = s.internodes[k];
    Json x = Json::object();
    x["number"] = i.number;
    x["length_m"] = i.length;
    x["length_asked_m"] = i.length_asked;
    x["diameter_m"] = i.diameter;
    x["spheres"] = i.spheres;
    x["connection_points"] = i.segments;
    x["linear_density_kg_per_m"] = plant.dims.internodes[k].linear_density;
    x["mass_kg"] = i.mass;
    x["base_height_m"] = i.base_height;
    ins.push_back(std::move(x));
  }
  Json& ear = j["ear"];
  ear["length_m"] = s.ear_length;
  ear["length_drawn_m"] = plant.dims.ear_length;
  ear["length_table2_m"] = v.ear_length;
  ear["spikelets"] = s.spikelets;
  ear["spikelet_spacing_m"] = plant.dims.spikelet_spacing;
  ear["axis_diameter_m"] = plant.dims.axis_diameter;
  ear["growth_angle_deg"] = plant.dims.growth_angle * kDeg;
  ear["offset_angle_deg"] = plant.dims.offset_angle * kDeg;
  Json& g = j["grain"];
  g["length_m"] = plant.dims.grain_length;
  g["equivalent_width_m"] = 0.5 * (plant.dims.grain_width + plant.dims.grain_thickness);
  g["spheres"] = 9;
  g["union_volume_m3"] = s.grain_union_volume;
  g["spheroid_volume_m3"] = s.grain_spheroid_volume;
  g["mass_kg"] = s.grain_mass;
  Json& o = j["overlap_resolution"];
  o["grains_shifted"] = s.grains_shifted;
  o["max_shift_m"] = s.grain_shift_max;
  o["mean_shift_m"] = s.grain_shift_mean;
  j["assumed_values"] = static_cast<std::int64_t>(v.assumed.size());
  return j;
}

std::string plant_elements_csv(const std::vector<PlacedPlant>& plants) {
  std::string out = "plant,element,kind,internode,segment,spikelet,grain,organ,body,first_sphere_id,spheres\n";
  for (const PlacedPlant& p : plants) {
    const wheat::Plant& b = *p.built;
    for (std::size_t e = 0; e < b.element_organs.size(); ++e) {
      const wheat::OrganRecord& r = b.element_organs[e];
      const std::int64_t first = p.placed.first_id.empty() ? -1 : p.placed.first_id[e];
      const std::int32_t t = b.assembly.elements[e].template_index;
      const std::size_t spheres = t < 0 ? 1 : b.parts.templates[static_cast<std::size_t>(t)].sphere_offset.size();
      const std::int32_t body = p.placed.body.empty() ? -1 : p.placed.body[e];
      out += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", p.plant, e, wheat::organ_kind_name(r.kind), r.internode,
                         r.segment, r.spikelet, r.grain, r.name(), body, first, spheres);
    }
  }
  return out;
}

std::string plant_bonds_csv(const std::vector<PlacedPlant>& plants) {
  std::string out = "plant,bond,kind,internode,segment,spikelet,grain,organ,bond_type\n";
  for (const PlacedPlant& p : plants) {
    const wheat::Plant& b = *p.built;
    for (std::size_t k = 0; k < b.bond_organs.size(); ++k) {
      const wheat::OrganRecord& r = b.bond_organs[k];
      out += fmt::format("{},{},{},{},{},{},{},{},{}\n", p.plant, p.placed.first_bond + static_cast<std::int64_t>(k),
                         wheat::organ_kind_name(r.kind), r.internode, r.segment, r.spikelet, r.grain, r.name(),
                         b.parts.bond_types[static_cast<std::size_t>(b.assembly.bonds[k].type)].name);
    }
  }
  return out;
}

}  // namespace wheatdem::io
