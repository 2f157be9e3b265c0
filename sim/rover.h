// The tracked rover: one chassis rigid body and two tracks, each a row of ray-cast contacts.
//
// Why this model: full shoe-by-shoe tracks cost ~100 bodies per track (docs/domain.md section 5),
// too slow for sweeps. Each contact instead carries a spring-damper normal force, a longitudinal
// thrust from Wong's closed form of the Janosi–Hanamoto shear law at the contact's slip,
//   F(i) = (A c + W tan phi) [1 - K / (i L) (1 - exp(-i L / K))],
// and Coulomb lateral friction (regularised at low sliding speed). Skid steering then emerges:
// turning in place drags the front and rear contacts sideways, the lateral friction resists,
// the tracks slip, and the yaw rate falls short of the no-slip (v_R - v_L) / B by a factor chi
// (docs/domain.md section 5: chi ~1.2-2 on firm soil), which the tests measure.
#pragma once

#include <btBulletDynamicsCommon.h>

#include <Eigen/Geometry>
#include <deque>
#include <memory>

#include "sim/world_params.h"

namespace roverloop::sim {

struct RoverState {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // chassis (centre of mass) in world
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_W = Eigen::Vector3d::Zero();
  double yaw_rate_radps = 0.0;                       // the body's rate about its z axis
  double belt_left_mps = 0.0, belt_right_mps = 0.0;  // after the motor limits
  double odo_left_m = 0.0, odo_right_m = 0.0;        // integrated belt travel
  int ground_contacts = 0;                           // contacts touching the ground this tick
  double tilt_deg = 0.0;                             // angle between body z and world z
  bool tipped = false;
  bool stuck = false;
  double yaw() const;  // heading of body x in the world xy plane, rad
};

class Rover {
 public:
  // Builds the chassis at `start` (the belly `clearance_m` above the ground at rest).
  Rover(const RoverParams& p, btDiscreteDynamicsWorld* world, const btTransform& start);
  ~Rover();
  Rover(const Rover&) = delete;
  Rover& operator=(const Rover&) = delete;

  void command(double left_mps, double right_mps);  // belt speed set-points, clamped to the limit
  void apply_forces(double dt);                     // before the physics step
  void update_state(double dt, double time_s);      // after it
  void restart_clock();  // after settling: odometry and stuck history start again at t = 0
  const RoverState& state() const { return s_; }
  const btRigidBody* body() const { return body_.get(); }
  const RoverParams& params() const { return p_; }

 private:
  RoverParams p_;
  btDiscreteDynamicsWorld* world_;
  std::unique_ptr<btBoxShape> shape_;
  std::unique_ptr<btDefaultMotionState> motion_;
  std::unique_ptr<btRigidBody> body_;
  double cmd_l_ = 0, cmd_r_ = 0;  // belt speed set-points, m/s
  // the contact springs, each of the 2 x contacts_per_track
  double k_;         // stiffness, N/m
  double c_;         // damping, N s/m
  double d_rest_;    // m: free length along the ray; the force is k_ (d_rest_ - hit distance)
  double ray_len_;   // m: length cast (d_rest_ plus the droop); no contact beyond it
  double origin_z_;  // m: height of the ray origins in the body frame (just above the belly)
  RoverState s_;
  std::deque<std::pair<double, Eigen::Vector2d>> history_;  // (time, position) for stuck
};

}  // namespace roverloop::sim
