#include "app/problems.hpp"

#include <cmath>
#include <random>

#include "engine/bond.hpp"
#include "engine/body.hpp"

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

Model chains_model(double dt) {
  Model m = settle_model(dt);
  m.planes = {{"floor", {0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 0}};
  const Material& mat = m.materials[0];
  const double radius = 1.5e-3;
  const double kn = mat.youngs_modulus / (2.0 * radius);  // N/m^3
  m.bond_types = {{"chain", radius, kn, kn / (2.0 * (1.0 + mat.poisson_ratio)), 1e6, 1e6, 0.0}};
  return m;
}

State chains_state(const Model& model) {
  State s;
  const double radius = 1.5e-3, spacing = 3e-3, pitch = 3.5e-3, z0 = radius + 0.25e-3;
  for (int iy = 0; iy < 10; ++iy)
    for (int iz = 0; iz < 10; ++iz) {
      std::int64_t prev = -1;
      for (int k = 0; k < 200; ++k) {
        add_sphere(s, model.materials[0].density, 0, radius, {radius + k * spacing, radius + iy * pitch, z0 + iz * pitch},
                   {0.0, 0.0, -0.5});
        const std::int64_t id = s.sphere_id.back();
        if (prev >= 0) add_bond(model, s, prev, id, 0);
        prev = id;
      }
    }
  return s;
}

Model grains_model(double dt) {
  Model m = settle_model(dt);
  m.planes = {{"x0", {0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0}, {"x1", {0.15, 0.0, 0.0}, {-1.0, 0.0, 0.0}, 0},
              {"y0", {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, 0}, {"y1", {0.0, 0.14, 0.0}, {0.0, -1.0, 0.0}, 0},
              {"floor", {0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 0}};
  // Nine spheres along x, radii following an ellipsoid of semi-axes 3.5 mm and 1.5 mm.
  std::vector<TemplateSphere> grain;
  for (int k = -4; k <= 4; ++k) {
    const double x = 0.6e-3 * k;
    grain.push_back({{x, 0.0, 0.0}, 1.5e-3 * std::sqrt(1.0 - (x / 3.5e-3) * (x / 3.5e-3)), 0});
  }
  m.body_templates = {make_body_template("grain", grain, m.materials)};
  return m;
}

State grains_bed(const Model& model) {
  State s;
  std::mt19937_64 rng(20261214);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0; };
  const double px = 7.4e-3, py = 3.5e-3, pz = 3.5e-3;
  for (int k = 0; static_cast<int>(s.bodies.count()) < 20000; ++k)
    for (int j = 0; j < 40 && static_cast<int>(s.bodies.count()) < 20000; ++j)
      for (int i = 0; i < 20 && static_cast<int>(s.bodies.count()) < 20000; ++i) {
        const Quat q = normalized(Quat{1.0, 0.05 * u(), 0.05 * u(), 0.05 * u()});
        // Stirred (+-0.25 m/s in each axis) and falling at 0.5 m/s, so that neighbours meet
        // from the first ~0.5 ms and the timed window is a bed of colliding grains, not a
        // lattice in free fall.
        const Vec3 vel{0.25 * u(), 0.25 * u(), -0.5 + 0.25 * u()};
        add_body(model, s, 0, {0.5 * px + i * px, 0.5 * py + j * py, 0.5 * pz + k * pz}, q, vel);
      }
  return s;
}

}  // namespace wheatdem::app
