// Hertz-Mindlin (no slip) contact with viscous damping, history-based tangential spring and
// rolling resistance (SPEC 1.2). Pure functions of the contact's kinematics, the pair's
// coefficients and the contact's history slot; the same code serves sphere-sphere and
// sphere-wall contacts.
#pragma once

#include <cmath>

#include "engine/model.hpp"
#include "engine/state.hpp"
#include "math/vec3.hpp"

namespace wheatdem {

// Geometry and motion of one contact, seen from sphere i (j is the other sphere or a wall).
struct ContactKinematics {
  Vec3 normal;          // unit, from j to i
  double overlap;       // delta > 0, m
  Vec3 v_rel;           // velocity of i's contact point minus j's (omega x r included), m/s
  Vec3 omega_rel;       // omega_i - omega_j (epsd2), rad/s
  Vec3 omega_i;         // rad/s (constant-torque rolling acts on each sphere's own spin)
  Vec3 omega_j;         // rad/s (zero for a wall)
  double arm_i;         // distance from i's centre to the contact point, m
  double arm_j;         // same for j (0 for a wall)
  double r_eff;         // R*, m
  double m_eff;         // m*, kg
};

struct ContactForces {
  Vec3 force_on_i;  // N
  Vec3 torque_i;    // N m about i's centre
  Vec3 torque_j;    // N m about j's centre (ignored for walls)
  double normal_force;  // signed F_n, N (positive pushes apart)
};

namespace detail {
inline constexpr double kSqrt5over6 = 0.91287092917527685576;  // sqrt(5/6)
}

// Advances the contact history by dt and returns the forces. `history` must be zeroed by the
// caller when a new contact starts.
inline ContactForces hertz_mindlin(const ContactKinematics& k, const PairCoefficients& c, const ContactOptions& options,
                                   double dt, ContactHistory& history) {
  const Vec3& n = k.normal;
  const double sqrt_rd = std::sqrt(k.r_eff * k.overlap);
  const double s_n = 2.0 * c.e_star * sqrt_rd;  // normal stiffness dF/d(delta), N/m
  const double s_t = 8.0 * c.g_star * sqrt_rd;  // tangential stiffness, N/m
  const double gamma_n = -2.0 * detail::kSqrt5over6 * c.beta * std::sqrt(s_n * k.m_eff);
  const double gamma_t = -2.0 * detail::kSqrt5over6 * c.beta * std::sqrt(s_t * k.m_eff);

  // Normal: (4/3) E* sqrt(R*) delta^(3/2) = (2/3) S_n delta.
  const double v_n = dot(k.v_rel, n);
  double f_n = (2.0 / 3.0) * s_n * k.overlap - gamma_n * v_n;
  if (options.clamp_normal_force && f_n < 0.0) f_n = 0.0;
  const double abs_fn = std::fabs(f_n);

  // Tangential: rotate the stored spring into the current tangent plane, keeping its length,
  // then add this step's slip.
  const Vec3 v_t = k.v_rel - v_n * n;
  Vec3 s = history.shear;
  const double s_len2 = norm2(s);
  if (s_len2 > 0.0) {
    s -= dot(s, n) * n;
    const double new_len2 = norm2(s);
    if (new_len2 > 0.0) s *= std::sqrt(s_len2 / new_len2);
  }
  s += dt * v_t;
  Vec3 f_t = -s_t * s;
  const double f_t_max = c.friction * abs_fn;
  const double f_el2 = norm2(f_t);
  if (f_el2 > f_t_max * f_t_max) {
    // Gross sliding: cap the spring at the Coulomb limit and drop the dashpot.
    const double ratio = f_t_max / std::sqrt(f_el2);
    f_t *= ratio;
    s *= ratio;
  } else {
    f_t -= gamma_t * v_t;
  }
  history.shear = s;

  ContactForces out;
  out.normal_force = f_n;
  out.force_on_i = f_n * n + f_t;
  // Contact point sits at c_i - arm_i n and at c_j + arm_j n.
  const Vec3 n_cross_ft = cross(n, f_t);
  out.torque_i = -k.arm_i * n_cross_ft;
  out.torque_j = -k.arm_j * n_cross_ft;

  switch (options.rolling) {
    case RollingModel::kNone:
      break;
    case RollingModel::kConstantTorque: {
      // tau = -mu_r |F_n| r w_hat on each sphere (EDEM); r is the arm to the contact point.
      const double m = c.rolling_friction * abs_fn;
      const double wi = norm(k.omega_i);
      if (wi > 0.0) out.torque_i -= (m * k.arm_i / wi) * k.omega_i;
      const double wj = norm(k.omega_j);
      if (wj > 0.0) out.torque_j -= (m * k.arm_j / wj) * k.omega_j;
      break;
    }
    case RollingModel::kEpsd2: {
      // Elastic rolling spring of stiffness k_r = S_t R*^2 on the relative rolling rate,
      // capped at mu_r R* |F_n| (LIGGGHTS epsd2). The stored torque is kept in the tangent
      // plane so that a rolling contact does not pick up a twisting torque.
      const Vec3 w_t = k.omega_rel - dot(k.omega_rel, n) * n;
      Vec3 m = history.roll_torque - dot(history.roll_torque, n) * n;
      m += (dt * s_t * k.r_eff * k.r_eff) * w_t;
      const double m_max = c.rolling_friction * k.r_eff * abs_fn;
      const double m_len2 = norm2(m);
      if (m_len2 > m_max * m_max) m *= m_max / std::sqrt(m_len2);
      history.roll_torque = m;
      out.torque_i -= m;
      out.torque_j += m;
      break;
    }
  }
  return out;
}

}  // namespace wheatdem
