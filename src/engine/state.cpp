#include "engine/state.hpp"

#include <numbers>

namespace wheatdem {

std::size_t add_sphere(State& s, double density, int material, double radius, const Vec3& position,
                       const Vec3& velocity, const Vec3& omega) {
  const double mass = density * (4.0 / 3.0) * std::numbers::pi * radius * radius * radius;
  const std::size_t slot = s.position.size();
  s.position.push_back(position);
  s.velocity.push_back(velocity);
  s.omega.push_back(omega);
  s.force.push_back({});
  s.torque.push_back({});
  s.radius.push_back(radius);
  s.mass.push_back(mass);
  s.inv_mass.push_back(1.0 / mass);
  s.inv_inertia.push_back(1.0 / (0.4 * mass * radius * radius));
  s.material.push_back(material);
  s.sphere_id.push_back(s.next_sphere_id++);
  s.wall_count.push_back(0);
  s.wall_contacts.resize(s.wall_contacts.size() + kMaxWallContacts);
  s.forces_ready = false;
  return slot;
}

}  // namespace wheatdem
