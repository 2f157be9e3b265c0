// The simulated world: terrain, rock field and rover in one Bullet dynamics world, stepped at a
// fixed rate from an integer tick (never from the wall clock). Built from (scenario, seed)
// alone, so two worlds of the same scenario step bit-identically.
#pragma once

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <btBulletDynamicsCommon.h>

#include <memory>
#include <string>
#include <vector>

#include "sim/mesh.h"
#include "sim/rock_field.h"
#include "sim/rover.h"
#include "sim/terrain.h"
#include "sim/world_params.h"

namespace roverloop::sim {

struct ContactEvent {
  int rock_id = 0;
  Eigen::Vector3d position;  // world
  double rock_height_m = 0.0;
};

// Resolves a path of the scenario (an asset): as given, else relative to the source tree.
std::string resolve_asset(const std::string& path);

// Reads the meshes a world of this scenario reads (the rover's model, the rock library), so that
// the worlds built later in this process, or in its forks, find them read (load_mesh). A mesh
// that cannot be read is left for the world to report.
void preload_meshes(const WorldScenario& scenario);

class World {
 public:
  explicit World(const WorldScenario& scenario);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  void set_tracks(double left_mps, double right_mps) { rover_->command(left_mps, right_mps); }
  void step();  // one physics tick of 1 / rate_hz

  double dt() const { return dt_; }
  double time_s() const { return static_cast<double>(tick_) * dt_; }
  const RoverState& rover() const { return rover_->state(); }
  const std::vector<ContactEvent>& contacts() const { return contacts_; }  // this tick
  const Terrain& terrain() const { return terrain_; }
  const std::vector<Rock>& rocks() const { return rocks_; }
  const Mesh& rover_mesh() const { return rover_mesh_; }  // body frame
  Eigen::Isometry3d rock_pose(const Rock& r) const;       // rock frame in world
  const WorldScenario& scenario() const { return sc_; }

 private:
  WorldScenario sc_;
  double dt_;
  int64_t tick_ = 0;
  Terrain terrain_;
  std::vector<Rock> rocks_;
  Mesh rover_mesh_;
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::unique_ptr<btHeightfieldTerrainShape> ground_shape_;
  std::unique_ptr<btRigidBody> ground_;
  std::vector<std::unique_ptr<btConvexHullShape>> rock_shapes_;
  std::vector<std::unique_ptr<btRigidBody>> rock_bodies_;
  std::unique_ptr<Rover> rover_;
  std::vector<ContactEvent> contacts_;
};

}  // namespace roverloop::sim
