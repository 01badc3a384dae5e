// Where a run's wall-clock time goes, stage by stage, and how evenly each threaded stage's work
// fell on the threads: the timing breakdown that `bench` prints and summary.json holds (as
// LAMMPS prints its task timing breakdown). A measurement, not physics: it is not checkpointed
// nor hashed, and nothing the step computes reads it.
#pragma once

#include <array>
#include <cstddef>

#include <omp.h>

namespace wheatdem {

enum class Stage : int {
  kDrift = 0,   // half-kicks and drift of lone spheres (the closing kick included)
  kNeighbours,  // neighbour-list builds (spatial sort, pairs, triangle candidates)
  kPairs,       // sphere-sphere contacts
  kWalls,       // plane and mesh contacts
  kBonds,       // parallel bonds
  kBodies,      // rigid bodies: force sums, their kick and drift, placing their spheres
  kCount
};
inline constexpr int kStageCount = static_cast<int>(Stage::kCount);
inline constexpr const char* kStageNames[kStageCount] = {"drift", "neighbours", "pairs", "walls", "bonds", "bodies"};

// Threads beyond this many are not timed one by one (their stages still count in `wall`).
inline constexpr int kTimedThreads = 64;

struct StageTimes {
  // One thread's busy seconds per stage, on a cache line of its own: each thread adds to its
  // own at the end of every threaded stage, and two threads writing one line would bounce it
  // between the cores (about 200 ns a transfer on the benchmark machine).
  struct alignas(64) ThreadBusy {
    std::array<double, kStageCount> seconds{};
  };
  std::array<double, kStageCount> wall{};  // s, the whole stage, waits at its barriers included
  // s, each thread's own work, without the waits. Where two stages share one parallel region
  // (the walls and the next drift in run_steps), one thread may still work on the first while
  // another has gone on to the second: the region's time is split as the walls' slowest
  // thread and the rest, and a thread's busy time in one of them can exceed that stage's wall.
  std::array<ThreadBusy, kTimedThreads> busy{};
  int threads = 1;                               // the largest team that ran a timed stage

  void reset() { *this = StageTimes{}; }
  void add_wall(Stage s, double seconds) { wall[static_cast<std::size_t>(s)] += seconds; }
  // Thread t of a team of nt spent `seconds` working in stage s.
  void add_busy(Stage s, int t, int nt, double seconds) {
    if (t < kTimedThreads) busy[static_cast<std::size_t>(t)].seconds[static_cast<std::size_t>(s)] += seconds;
    if (t == 0 && nt > threads) threads = nt;
  }
  double busy_of(Stage s, int t) const { return busy[static_cast<std::size_t>(t)].seconds[static_cast<std::size_t>(s)]; }
};

// Seconds on a monotonic clock, for the stage timers.
inline double stage_clock() { return omp_get_wtime(); }

}  // namespace wheatdem
