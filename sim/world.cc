#include "sim/world.h"

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "sim/random.h"

namespace roverloop::sim {

void check(const WorldScenario& s) {
  config::check_ranges(s, "");
  auto fail = [](const std::string& m) { throw std::invalid_argument(m); };
  const RockParams& r = s.world.rocks;
  if (r.d_min_m >= r.d_max_m) fail("world.rocks.d_min_m must be smaller than world.rocks.d_max_m");
  if (r.height_ratio_min > r.height_ratio_max)
    fail("world.rocks.height_ratio_min must not exceed world.rocks.height_ratio_max");
  if (s.camera.texture_fade_end_px >= s.camera.texture_fade_start_px)
    fail("camera.texture_fade_end_px must be smaller than camera.texture_fade_start_px");
  const CraterParams& c = s.world.terrain.craters;
  if (c.density_per_m2 > 0 && c.d_min_m >= c.d_max_m)
    fail("world.terrain.craters.d_min_m must be smaller than d_max_m");
  // the name becomes an output folder (runs/<name>-<seed>): one plain path component
  for (const char ch : s.name)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '_' && ch != '-')
      fail("name = '" + s.name +
           "' cannot name an output folder: use letters, digits, '.', '_' and '-' only");
  if (!s.name.empty() && s.name.front() == '.')
    fail("name = '" + s.name + "' must not start with '.' (it names an output folder)");
  // The contact springs are integrated explicitly at the physics rate (semi-implicit Euler):
  // a damped spring of natural frequency w and damping ratio z is stable with the step h only
  // while (w h)^2 + 4 z (w h) < 4, i.e. w h < 2 (sqrt(z^2 + 1) - z). Past that the rover is
  // flung off the ground at its first contact, which would read as a tipped rover.
  const double z = s.rover.suspension_damping;
  const double max_wh = 2 * (std::sqrt(z * z + 1) - z);
  const double wh = 2 * M_PI * s.rover.suspension_hz / s.physics.rate_hz;
  if (wh >= max_wh) {
    std::ostringstream os;
    os.precision(3);
    os << "rover.suspension_hz = " << s.rover.suspension_hz
       << " is too stiff for physics.rate_hz = " << s.physics.rate_hz << " (damping " << z
       << "): the contact springs would be unstable; give suspension_hz below "
       << max_wh * s.physics.rate_hz / (2 * M_PI) << " or physics.rate_hz above "
       << 2 * M_PI * s.rover.suspension_hz / max_wh;
    fail(os.str());
  }
  const double half = 0.5 * s.world.terrain.size_m;
  if (std::fabs(s.rover.start.x_m) > half - 1 || std::fabs(s.rover.start.y_m) > half - 1)
    fail("rover.start must lie at least 1 m inside the terrain (world.terrain.size_m / 2 = " +
         std::to_string(half) + " m)");
}

std::string resolve_asset(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;  // a name the system refuses is a missing file to the reader that follows
  if (fs::exists(path, ec)) return path;
  const fs::path in_tree = fs::path(ROVERLOOP_SOURCE_DIR) / path;
  if (fs::path(path).is_relative() && fs::exists(in_tree, ec)) return in_tree.string();
  return path;
}

void preload_meshes(const WorldScenario& sc) {
  std::vector<std::string> files{resolve_asset(sc.rover.model)};
  std::error_code ec;
  if (!sc.world.rocks.mesh_library.empty())
    for (const auto& e :
         std::filesystem::directory_iterator(resolve_asset(sc.world.rocks.mesh_library), ec))
      if (e.is_regular_file() && e.path().extension() != ".mtl") files.push_back(e.path().string());
  for (const std::string& f : files) {
    try {
      load_mesh(f);
    } catch (const std::exception&) {  // the world says what is wrong with it
    }
  }
}

static RockParams library_resolved(RockParams p) {
  if (!p.mesh_library.empty()) p.mesh_library = resolve_asset(p.mesh_library);
  return p;
}

World::World(const WorldScenario& sc)
    : sc_(sc),
      dt_(1.0 / sc.physics.rate_hz),
      terrain_((check(sc), sc.world.terrain), static_cast<uint64_t>(sc.seed)),
      rocks_(generate_rocks(library_resolved(sc.world.rocks), terrain_, sc.rover.start,
                            static_cast<uint64_t>(sc.seed))) {
  const std::string model = resolve_asset(sc.rover.model);
  try {
    rover_mesh_ = load_mesh(model);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("rover.model: ") + e.what() +
                                "; give an OBJ, glTF or PLY file (default assets/rover.obj)");
  }

  config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  solver_->setRandSeed(0);  // the solver's own generator starts the same in every episode
  world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                     solver_.get(), config_.get());
  world_->setGravity(btVector3(0, 0, -sc.world.gravity_mps2));
  world_->getSolverInfo().m_numIterations = sc.physics.solver_iterations;
  // static bodies never move: do not recompute their bounding boxes every step
  world_->setForceUpdateAllAabbs(false);

  // ground: Bullet centres a heightfield on the middle of its height range
  const int n = terrain_.samples();
  ground_shape_ = std::make_unique<btHeightfieldTerrainShape>(
      n, n, terrain_.heights().data(), 1.0f, terrain_.min_height(), terrain_.max_height(), 2,
      PHY_FLOAT, false);
  ground_shape_->setLocalScaling(btVector3(terrain_.spacing(), terrain_.spacing(), 1));
  btTransform gt;
  gt.setIdentity();
  gt.setOrigin(btVector3(0, 0, 0.5 * (terrain_.min_height() + terrain_.max_height())));
  ground_ = std::make_unique<btRigidBody>(
      btRigidBody::btRigidBodyConstructionInfo(0, nullptr, ground_shape_.get()));
  ground_->setWorldTransform(gt);
  ground_->setFriction(0.8);
  ground_->setUserIndex(0);
  ground_->setActivationState(ISLAND_SLEEPING);
  world_->addRigidBody(ground_.get());

  for (const Rock& r : rocks_) {
    auto shape = std::make_unique<btConvexHullShape>();
    for (const Eigen::Vector3f& p : r.hull) shape->addPoint(btVector3(p.x(), p.y(), p.z()), false);
    shape->recalcLocalAabb();
    shape->setMargin(0.004);
    const Eigen::Isometry3d X = rock_pose(r);
    btTransform t;
    t.setIdentity();
    t.setOrigin(btVector3(X.translation().x(), X.translation().y(), X.translation().z()));
    t.setRotation(btQuaternion(btVector3(0, 0, 1), r.yaw_rad));
    auto body = std::make_unique<btRigidBody>(
        btRigidBody::btRigidBodyConstructionInfo(0, nullptr, shape.get()));
    body->setWorldTransform(t);
    body->setFriction(0.8);
    body->setUserIndex(r.id);
    body->setActivationState(ISLAND_SLEEPING);
    world_->addRigidBody(body.get());
    rock_shapes_.push_back(std::move(shape));
    rock_bodies_.push_back(std::move(body));
  }

  // the rover: aligned with the ground at the start, its belly clearance_m above it
  const StartPose& s = sc.rover.start;
  const Eigen::Vector3d up = terrain_.normal(s.x_m, s.y_m, 0.5 * sc.rover.length_m);  // footprint
  const double yaw = s.yaw_deg * M_PI / 180.0;
  Eigen::Vector3d fwd(std::cos(yaw), std::sin(yaw), 0);
  fwd = (fwd - up * fwd.dot(up)).normalized();
  Eigen::Matrix3d R;
  R << fwd, up.cross(fwd), up;
  const Eigen::Quaterniond q(R);
  Eigen::Vector3d centre = Eigen::Vector3d(s.x_m, s.y_m, terrain_.height(s.x_m, s.y_m)) +
                           up * (sc.rover.clearance_m + 0.5 * sc.rover.body_height_m);
  // on rough ground a bump under the footprint would start inside the chassis (and Bullet
  // would launch it): lift the rover until the whole belly clears the ground by clearance_m
  const RoverParams& rp = sc.rover;
  const double half_w = 0.5 * (rp.gauge_m + rp.track_width_m);
  double lift = 0;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j) {
      const Eigen::Vector3d b =
          centre + R * Eigen::Vector3d(rp.length_m * (i / 8.0 - 0.5), 2 * half_w * (j / 8.0 - 0.5),
                                       -0.5 * rp.body_height_m);
      lift = std::max(lift, terrain_.height(b.x(), b.y()) + rp.clearance_m - b.z());
    }
  centre.z() += lift;
  btTransform start;
  start.setIdentity();
  start.setOrigin(btVector3(centre.x(), centre.y(), centre.z()));
  start.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
  rover_ = std::make_unique<Rover>(sc.rover, world_.get(), start);
  rover_->update_state(0.0, 0.0);
  // let the suspension settle with the tracks still, then start the clock: t = 0 is at rest
  const int settle = static_cast<int>(std::lround(sc.physics.settle_s * sc.physics.rate_hz));
  for (int i = 0; i < settle; ++i) step();
  tick_ = 0;
  rover_->restart_clock();
  contacts_.clear();
}

World::~World() {
  rover_.reset();
  for (auto& b : rock_bodies_) world_->removeRigidBody(b.get());
  world_->removeRigidBody(ground_.get());
}

Eigen::Isometry3d World::rock_pose(const Rock& r) const {
  return Eigen::Translation3d(r.base) * Eigen::AngleAxisd(r.yaw_rad, Eigen::Vector3d::UnitZ());
}

void World::step() {
  rover_->apply_forces(dt_);
  world_->stepSimulation(static_cast<btScalar>(dt_), 1, static_cast<btScalar>(dt_));
  ++tick_;
  rover_->update_state(dt_, time_s());
  contacts_.clear();
  for (int m = 0; m < dispatcher_->getNumManifolds(); ++m) {
    const btPersistentManifold* man = dispatcher_->getManifoldByIndexInternal(m);
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* b = man->getBody1();
    const btCollisionObject* rock = a == rover_->body() ? b : b == rover_->body() ? a : nullptr;
    if (!rock || rock->getUserIndex() <= 0) continue;
    for (int i = 0; i < man->getNumContacts(); ++i) {
      const btManifoldPoint& pt = man->getContactPoint(i);
      if (pt.getDistance() > 0.002f) continue;
      const btVector3 p = pt.getPositionWorldOnA();
      const Rock& r = rocks_[rock->getUserIndex() - 1];
      contacts_.push_back({r.id, Eigen::Vector3d(p.x(), p.y(), p.z()), r.height_m});
    }
  }
}

}  // namespace roverloop::sim
