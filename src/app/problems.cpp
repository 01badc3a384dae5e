#include "app/problems.hpp"

#include <random>

namespace wheatdem::app {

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

}  // namespace wheatdem::app
