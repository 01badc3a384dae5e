// Variety files (data/varieties/*.toml): read and checked into wheat::Variety, in SI units.
// The three varieties of the paper are compiled into the program (CMake embeds the files'
// text), so the binary needs no data folder; a user can read a file of their own.
//
// Errors throw ScenarioError naming the file, line and key: a missing required value, a
// negative or zero length, no internodes, an unknown variety (listing the known ones).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "io/stl.hpp"  // ScenarioError
#include "wheat/variety.hpp"

namespace wheatdem::io {

// Names of the built-in varieties, in file-name order: LC2, LM35, XKH9.
std::vector<std::string> builtin_variety_names();

// The text of a built-in variety file; throws ScenarioError for an unknown name.
std::string builtin_variety_text(const std::string& name);

// A built-in variety by name (e.g. "LM35"); `where` is what an error for an unknown name is
// reported against (e.g. "--variety" or a scenario key's source).
wheat::Variety builtin_variety(const std::string& name, const std::string& where = "--variety");

wheat::Variety load_variety_file(const std::filesystem::path& file);

// The same from text; `source_name` is what errors call it.
wheat::Variety load_variety_string(std::string_view text, const std::string& source_name);

}  // namespace wheatdem::io
