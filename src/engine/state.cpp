#include "engine/state.hpp"

#include <numbers>
#include <stdexcept>
#include <string>

namespace wheatdem {

std::size_t add_sphere(State& s, double density, int material, double radius, const Vec3& position,
                       const Vec3& velocity, const Vec3& omega, int group) {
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
  s.sphere_body.push_back(-1);
  s.slot_of_id.resize(static_cast<std::size_t>(s.next_sphere_id), -1);
  s.group_of_id.resize(static_cast<std::size_t>(s.next_sphere_id), 0);
  s.slot_of_id.back() = static_cast<std::int32_t>(slot);
  s.group_of_id.back() = group;
  s.wall_count.push_back(0);
  s.wall_contacts.resize(s.wall_contacts.size() + kMaxWallContacts);
  s.forces_ready = false;
  return slot;
}

void reserve_spheres(State& s, std::size_t spheres) {
  const std::size_t n = s.position.size() + spheres, ids = static_cast<std::size_t>(s.next_sphere_id) + spheres;
  for (auto* v : {&s.position, &s.velocity, &s.omega, &s.force, &s.torque}) v->reserve(n);
  for (auto* v : {&s.radius, &s.mass, &s.inv_mass, &s.inv_inertia}) v->reserve(n);
  s.material.reserve(n);
  s.sphere_id.reserve(n);
  s.sphere_body.reserve(n);
  s.slot_of_id.reserve(ids);
  s.group_of_id.reserve(ids);
  s.wall_count.reserve(n);
  s.wall_contacts.reserve(n * kMaxWallContacts);
}

void fix_sphere(State& s, std::int64_t id) {
  if (id < 0 || id >= s.next_sphere_id) throw std::invalid_argument("fix_sphere: no sphere with id " + std::to_string(id));
  const std::size_t k = static_cast<std::size_t>(s.slot_of_id[static_cast<std::size_t>(id)]);
  if (s.sphere_body[k] >= 0)
    throw std::invalid_argument("fix_sphere: sphere " + std::to_string(id) + " belongs to body " +
                                std::to_string(s.sphere_body[k]) + "; fix the body instead");
  s.inv_mass[k] = 0.0;
  s.inv_inertia[k] = 0.0;
  s.velocity[k] = Vec3{};
  s.omega[k] = Vec3{};
}

}  // namespace wheatdem
