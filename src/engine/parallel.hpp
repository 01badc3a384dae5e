// Threading policy of the hot loops.
#pragma once

#include <cstdint>

namespace wheatdem {

// Below this many spheres a loop runs on one thread: waking the OpenMP team costs more than
// the loop (a single-sphere verification test would otherwise spend 90 % of its time there).
// Results do not depend on it: every parallel loop writes per-sphere or per-pair slots only.
inline constexpr std::int64_t kParallelMinSpheres = 2048;

}  // namespace wheatdem
