#include "sim/rover.h"

#include <algorithm>
#include <cmath>

namespace roverloop::sim {

double RoverState::yaw() const {
  const Eigen::Vector3d x = X_WB.rotation().col(0);
  return std::atan2(x.y(), x.x());
}

namespace {
Eigen::Vector3d eig(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// the closest hit that is not the rover itself
struct NotSelf : btCollisionWorld::ClosestRayResultCallback {
  NotSelf(const btVector3& a, const btVector3& b, const btCollisionObject* self)
      : ClosestRayResultCallback(a, b), self_(self) {}
  btScalar addSingleResult(btCollisionWorld::LocalRayResult& r, bool normal_in_world) override {
    if (r.m_collisionObject == self_) return 1.0;
    return ClosestRayResultCallback::addSingleResult(r, normal_in_world);
  }
  const btCollisionObject* self_;
};
}  // namespace

Rover::Rover(const RoverParams& p, btDiscreteDynamicsWorld* world, const btTransform& start)
    : p_(p), world_(world) {
  const double half_w = 0.5 * (p.gauge_m + p.track_width_m);
  shape_ = std::make_unique<btBoxShape>(btVector3(0.5 * p.length_m, half_w, 0.5 * p.body_height_m));
  shape_->setMargin(0.005);
  btVector3 inertia;
  shape_->calculateLocalInertia(p.mass_kg, inertia);
  motion_ = std::make_unique<btDefaultMotionState>(start);
  btRigidBody::btRigidBodyConstructionInfo info(p.mass_kg, motion_.get(), shape_.get(), inertia);
  info.m_friction = 0.5;
  body_ = std::make_unique<btRigidBody>(info);
  body_->setActivationState(DISABLE_DEACTIVATION);
  body_->setUserIndex(-1);
  world_->addRigidBody(body_.get());

  // contact springs: natural frequency and damping of the whole rover on all contacts
  const int n = 2 * p.contacts_per_track;
  const double w = 2 * M_PI * p.suspension_hz;
  k_ = p.mass_kg * w * w / n;
  c_ = 2 * p.suspension_damping * std::sqrt(k_ * n * p.mass_kg) / n;
  const double g = -world_->getGravity().z();
  origin_z_ = -0.5 * p.body_height_m + 0.02;  // ray origins just above the belly
  d_rest_ = 0.02 + p.clearance_m + p.mass_kg * g / (k_ * n);
  ray_len_ = d_rest_ + 0.03;  // 3 cm of droop
}

Rover::~Rover() { world_->removeRigidBody(body_.get()); }

void Rover::command(double left_mps, double right_mps) {
  cmd_l_ = std::clamp(left_mps, -p_.max_speed_mps, p_.max_speed_mps);
  cmd_r_ = std::clamp(right_mps, -p_.max_speed_mps, p_.max_speed_mps);
}

void Rover::apply_forces(double dt) {
  // motors: belt speeds follow the set-points within the acceleration limit
  const double dv = p_.max_accel_mps2 * dt;
  s_.belt_left_mps += std::clamp(cmd_l_ - s_.belt_left_mps, -dv, dv);
  s_.belt_right_mps += std::clamp(cmd_r_ - s_.belt_right_mps, -dv, dv);

  const btTransform X = body_->getWorldTransform();
  const btMatrix3x3& R = X.getBasis();
  const btVector3 x_b = R.getColumn(0), z_b = R.getColumn(2);
  const btVector3 v_cm = body_->getLinearVelocity(), w = body_->getAngularVelocity();
  const TractionParams& t = p_.traction;
  const int per = p_.contacts_per_track;
  const double patch_area = p_.length_m * p_.track_width_m / per;
  const double K = t.shear_modulus_m, L = p_.length_m;
  int touching = 0;
  for (int side = 0; side < 2; ++side) {  // 0 left (+y), 1 right (-y)
    const double y = (side == 0 ? 0.5 : -0.5) * p_.gauge_m;
    const double belt = side == 0 ? s_.belt_left_mps : s_.belt_right_mps;
    for (int c = 0; c < per; ++c) {
      const double x = -0.5 * L + L * (c + 0.5) / per;
      const btVector3 from = X * btVector3(x, y, origin_z_);
      const btVector3 to = from - z_b * ray_len_;
      NotSelf hit(from, to, body_.get());
      world_->rayTest(from, to, hit);
      if (!hit.hasHit()) continue;
      const double d = hit.m_closestHitFraction * ray_len_;
      const btVector3 rel = hit.m_hitPointWorld - X.getOrigin();
      const btVector3 v = v_cm + w.cross(rel);
      const double d_dot = v.dot(z_b);
      const double normal = std::max(0.0, k_ * (d_rest_ - d) - c_ * d_dot);
      if (normal <= 0) continue;
      ++touching;
      const btVector3 n = hit.m_hitNormalWorld.normalized();
      btVector3 fwd = x_b - n * x_b.dot(n);
      if (fwd.length2() < 1e-9) continue;
      fwd.normalize();
      const btVector3 lat = n.cross(fwd);
      // thrust from the slip of the belt over the ground (Wong's form; ~ i L / 2K for small i)
      const double j = belt - v.dot(fwd);
      const double i = std::fabs(j) / std::max(std::fabs(belt), t.slip_ref_mps);
      const double fmax = patch_area * t.cohesion_pa + normal * t.friction;
      const double il = std::max(i * L / K, 1e-9);
      const double thrust = std::copysign(fmax * (1 - (1 - std::exp(-il)) / il), j);
      const double lateral =
          -t.lateral_friction * normal * std::clamp(v.dot(lat) / t.lateral_ref_mps, -1.0, 1.0);
      body_->applyForce(n * normal + fwd * thrust + lat * lateral, rel);
    }
  }
  s_.ground_contacts = touching;
}

void Rover::update_state(double dt, double time_s) {
  const btTransform X = body_->getWorldTransform();
  const btQuaternion q = X.getRotation();
  s_.X_WB =
      Eigen::Translation3d(eig(X.getOrigin())) * Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
  s_.v_W = eig(body_->getLinearVelocity());
  s_.omega_W = eig(body_->getAngularVelocity());
  const Eigen::Vector3d z_b = s_.X_WB.rotation().col(2);
  s_.yaw_rate_radps = s_.omega_W.dot(z_b);
  s_.odo_left_m += s_.belt_left_mps * dt;
  s_.odo_right_m += s_.belt_right_mps * dt;
  s_.tilt_deg = std::acos(std::clamp(z_b.z(), -1.0, 1.0)) * 180.0 / M_PI;
  s_.tipped = s_.tipped || s_.tilt_deg > p_.tip_limit_deg;

  // stuck: motion commanded for the whole window, less than stuck_progress_m travelled
  const bool commanded = std::fabs(cmd_l_) + std::fabs(cmd_r_) > 1e-3;
  const Eigen::Vector2d pos = s_.X_WB.translation().head<2>();
  if (!commanded) history_.clear();
  history_.emplace_back(time_s, pos);
  while (history_.size() > 2 && history_[1].first <= time_s - p_.stuck_time_s) history_.pop_front();
  s_.stuck = commanded && history_.front().first <= time_s - p_.stuck_time_s + 1e-9 &&
             (pos - history_.front().second).norm() < p_.stuck_progress_m &&
             std::fabs(s_.omega_W.z()) < p_.stuck_turn_radps;
}

}  // namespace roverloop::sim

namespace roverloop::sim {
void Rover::restart_clock() {
  history_.clear();
  s_.odo_left_m = s_.odo_right_m = 0;
}
}  // namespace roverloop::sim
