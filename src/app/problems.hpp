// The benchmark problems as one scenario library shared by `wheatdem bench`, the tests and
// the micro-benchmarks (STYLE: one scenario library).
#pragma once

#include "engine/model.hpp"
#include "engine/state.hpp"

namespace wheatdem::app {

// The settle benchmark's material and walls: density 1300 kg/m^3, E = 1.7e8 Pa, nu = 0.4,
// e = 0.5, mu = 0.5, mu_r = 0.02 with LIGGGHTS' epsd2 rolling model, as the peers ran it;
// the box 0 <= x, y <= 0.1 m over the floor z = 0; skin 0.3 mm.
Model settle_model(double dt);

// 20,000 spheres of radius 1.5 mm on a cubic lattice of spacing 3.3 mm, 30 x 30 per layer,
// first layer at z = 1.65 mm, with +-0.1 mm of jitter in x and y from a fixed seed.
State settle_lattice();

}  // namespace wheatdem::app
