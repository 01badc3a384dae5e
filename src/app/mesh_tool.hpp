// `wheatdem mesh`: writes a generated machine part (geometry/generators.hpp) to STL so that a
// user can look at it, edit it, or give it to a scenario as a file; `--list` prints the
// generators and their dimensions.
#pragma once

#include <string>
#include <vector>

namespace wheatdem::app {

struct MeshToolOptions {
  std::string generator;                // "drum"; may be empty with `list`
  std::vector<std::string> dimensions;  // "tip_radius=0.15", ...
  std::string out;                      // STL path
  bool binary = false;                  // binary STL instead of ASCII
  bool list = false;                    // print the catalogue instead
};

// Returns the text to print: the catalogue, or a summary of the part written (triangles,
// pieces, closed or not, enclosed volume, bounding box). Throws io::ScenarioError for bad
// dimensions and std::invalid_argument for missing options.
std::string run_mesh_tool(const MeshToolOptions& options);

}  // namespace wheatdem::app
