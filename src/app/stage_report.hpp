// The timing breakdown of a run (engine/stage_times.hpp) as a user reads it: a table for the
// console and an object for summary.json.
#pragma once

#include <string>

#include "engine/stage_times.hpp"
#include "io/json.hpp"

namespace wheatdem::app {

// Each stage's seconds and share of total_s (s, the wall time of the steps timed), with the
// threads' busy seconds where a stage ran on more than one and did any work, then what the
// stages leave over ("other": mesh poses, loads, the step's own bookkeeping). Lines end in '\n'.
std::string stage_table(const StageTimes& times, double total_s);

// {"drift": {"seconds": s, "threads_busy_s": [...]}, ..., "other": {"seconds": s}}.
io::Json stage_json(const StageTimes& times, double total_s);

}  // namespace wheatdem::app
