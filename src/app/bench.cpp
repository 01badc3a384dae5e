#include "app/bench.hpp"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <fmt/core.h>

#include "engine/model.hpp"
#include "engine/state.hpp"
#include "engine/step.hpp"

namespace wheatdem::app {
namespace {

// The settle benchmark's material and walls: density 1300 kg/m^3, E = 1.7e8 Pa, nu = 0.4,
// e = 0.5, mu = 0.5, mu_r = 0.02 with LIGGGHTS' epsd2 rolling model, as the peers ran it.
Model settle_model(double dt) {
  Model m;
  m.materials = {{"bench", 1300.0, 1.7e8, 0.4}};
  set_pair_table(m, {PairProperties{0.5, 0.02, 0.5}});
  m.contact.rolling = RollingModel::kEpsd2;
  m.gravity = {0.0, 0.0, -9.81};
  m.dt = dt;
  m.skin = 0.3e-3;  // the peers' neighbour skin
  m.planes = {{"x0", {0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0}, {"x1", {0.1, 0.0, 0.0}, {-1.0, 0.0, 0.0}, 0},
              {"y0", {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, 0}, {"y1", {0.0, 0.1, 0.0}, {0.0, -1.0, 0.0}, 0},
              {"floor", {0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 0}};
  return m;
}

// 20,000 spheres on a cubic lattice of spacing 3.3 mm, 30 x 30 per layer, first layer at
// z = 1.65 mm, with +-0.1 mm of jitter in x and y from a fixed seed.
State settle_lattice() {
  State s;
  std::mt19937_64 rng(20240601);
  auto jitter = [&] { return (static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0) * 0.1e-3; };
  const double spacing = 3.3e-3, radius = 1.5e-3;
  for (int k = 0; s.sphere_count() < 20000; ++k)
    for (int j = 0; j < 30 && s.sphere_count() < 20000; ++j)
      for (int i = 0; i < 30 && s.sphere_count() < 20000; ++i) {
        const double x = 0.5 * spacing + i * spacing + jitter();
        const double y = 0.5 * spacing + j * spacing + jitter();
        add_sphere(s, 1300.0, 0, radius, {x, y, 0.5 * spacing + k * spacing});
      }
  return s;
}

State read_spheres(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open", path));
  State s;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double x, y, z, r;
    if (!(ls >> x >> y >> z >> r) || r <= 0.0)
      throw std::runtime_error(fmt::format("{}:{}: expected 'x y z radius' in metres with radius > 0", path, line_no));
    add_sphere(s, 1300.0, 0, r, {x, y, z});
  }
  if (s.sphere_count() == 0) throw std::runtime_error(fmt::format("{}: no spheres", path));
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

BenchResult run_bench(const BenchOptions& o) {
  if (o.problem != "settle") throw std::runtime_error(fmt::format("unknown benchmark '{}' (known: settle)", o.problem));
  if (o.threads > 0) omp_set_num_threads(o.threads);
  BenchResult r;
  r.threads = omp_get_max_threads();
  const double dt = 2e-6;  // s, the peers' step
  State s;
  if (o.from_file.empty()) {
    // Settle at a 4x larger step (0.34 of the Rayleigh time, still stable) to save time,
    // then time at the peers' step.
    s = settle_lattice();
    const Model coarse = settle_model(8e-6);
    const std::int64_t settle_steps = static_cast<std::int64_t>(o.settle_time / coarse.dt + 0.5);
    fmt::print("settle: {} spheres, settling {} s at dt = {} s ({} steps, untimed)\n", s.sphere_count(),
               o.settle_time, coarse.dt, settle_steps);
    std::fflush(stdout);
    run_steps(coarse, s, settle_steps);
    s.time = 0.0;
    s.step = 0;
    s.forces_ready = false;
  } else {
    s = read_spheres(o.from_file);
    fmt::print("settle: {} spheres read from {}\n", s.sphere_count(), o.from_file);
  }
  const Model model = settle_model(dt);
  run_steps(model, s, o.warm_steps);
  const std::int64_t builds0 = s.neighbours.builds;
  const auto t0 = std::chrono::steady_clock::now();
  run_steps(model, s, o.timed_steps);
  r.wall_seconds = seconds_since(t0);
  r.spheres = static_cast<std::int64_t>(s.sphere_count());
  r.timed_steps = o.timed_steps;
  r.sphere_steps_per_s = static_cast<double>(r.spheres) * static_cast<double>(r.timed_steps) / r.wall_seconds;
  r.contacts = sphere_contact_count(s) + wall_contact_count(s);
  r.neighbour_builds = s.neighbours.builds - builds0;
  fmt::print("settle: threads={} steps={} wall={:.3f} s contacts={} (sphere {} + wall {}) list_builds={} ke={:.3e} J\n",
             r.threads, r.timed_steps, r.wall_seconds, r.contacts, sphere_contact_count(s), wall_contact_count(s),
             r.neighbour_builds, translational_kinetic_energy(s));
  fmt::print("sphere_steps_per_s={:.6g}\n", r.sphere_steps_per_s);
  return r;
}

}  // namespace wheatdem::app
