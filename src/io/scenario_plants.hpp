// The [[plants]] section of a scenario file: wheat plants built from variety data (a built-in
// variety by name, or a variety file) and placed in rows. Read by io/scenario.cpp after
// [[bodies]] and before [[bond_type]], so that bond types and bond formation can name the
// plant groups ("stalk", "spike_axis", "connector", "grain"). Keys: docs/scenario-reference.md.
#pragma once

#include <filesystem>

#include <toml++/toml.h>

#include "engine/model.hpp"
#include "io/scenario.hpp"
#include "io/toml_reader.hpp"

namespace wheatdem::io::detail {

// Builds, registers and places every [[plants]] entry into sc.model and sc.state, and adds the
// organ tables (plant_elements.csv, plant_bonds.csv) to sc.result_files. `fallback` is the
// scenario's [pair_default], given to pairs of plant materials with materials the variety
// does not name. Throws ScenarioError.
void read_plants(const Context& ctx, const toml::table& root, const std::filesystem::path& base_dir,
                 const PairProperties& fallback, GroupIndex& groups, Scenario& sc);

}  // namespace wheatdem::io::detail
