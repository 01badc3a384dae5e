// Threading policy of the hot loops.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <omp.h>

namespace wheatdem {

// Below this many spheres a loop runs on one thread: waking the OpenMP team costs more than
// the loop (a single-sphere verification test would otherwise spend 90 % of its time there).
// Results do not depend on it: every parallel loop writes per-sphere or per-pair slots only.
inline constexpr std::int64_t kParallelMinSpheres = 2048;

// The team a hot loop over `items` spheres (or bonds) runs with. The pair stage and the list
// build's thread cut (NeighbourList::thread_start) must agree on it.
inline int thread_team(std::int64_t items) { return items > kParallelMinSpheres ? omp_get_max_threads() : 1; }

// Per-thread lane batches of type T, each starting on a 64-byte line, carved from `storage`:
// reserve_batches grows it when the team or T has grown (set-up, not every step), and
// thread_batch is thread t's batch.
template <class T>
void reserve_batches(std::vector<unsigned char>& storage, int team) {
  const std::size_t need = static_cast<std::size_t>(team) * (sizeof(T) + 64);
  if (storage.size() < need) storage.resize(need);
}
template <class T>
T& thread_batch(std::vector<unsigned char>& storage, int t) {
  unsigned char* raw = storage.data() + static_cast<std::size_t>(t) * (sizeof(T) + 64);
  return *reinterpret_cast<T*>(raw + (64 - reinterpret_cast<std::uintptr_t>(raw) % 64) % 64);
}

}  // namespace wheatdem
