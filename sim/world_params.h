// Parameters of the simulated world and rover: plain structs with documented defaults (units in
// the names), each with one field list (visit_fields) for the scenario loader, --set overrides,
// --dump-config and validation. Sources of the defaults: docs/domain.md (sections cited).
#pragma once

#include <string>
#include <vector>

#include "config/fields.h"
#include "sim/camera_params.h"

namespace roverloop::sim {

struct CraterParams {
  // n1 of N(>D) = n1 D^-2 (docs/domain.md section 2: 0.002-0.008); 0 = none
  double density_per_m2 = 0.0;
  double d_min_m = 1.0;
  double d_max_m = 6.0;
  double depth_ratio = 0.1;  // depth / D (fresh 0.2, degraded 0.05)
  double rim_ratio = 0.04;   // rim height / D
};
template <class V>
void visit_fields(CraterParams& p, V& v) {
  v.field({"density_per_m2", 0, 0.1, "1/m^2", "n1 of N(>D) = n1 D^-2; 0 for no craters"},
          p.density_per_m2);
  v.field({"d_min_m", 0.2, 100, "m", "smallest crater diameter"}, p.d_min_m);
  v.field({"d_max_m", 0.2, 100, "m", "largest crater diameter"}, p.d_max_m);
  v.field({"depth_ratio", 0, 0.5, "", "depth over diameter"}, p.depth_ratio);
  v.field({"rim_ratio", 0, 0.2, "", "rim height over diameter"}, p.rim_ratio);
}

struct TerrainParams {
  double size_m = 30.0;            // square side, centred on the origin
  double spacing_m = 0.1;          // heightfield grid spacing
  double hurst = 0.7;              // fBm Hurst exponent (docs/domain.md section 2: 0.5-0.8)
  double rms_slope_deg = 5.0;      // RMS slope at a 1 m baseline (docs/domain.md section 2: ~5 deg)
  double slope_deg = 0.0;          // constant incline, rising along slope_azimuth_deg
  double slope_azimuth_deg = 0.0;  // 0 = rising along +x (ahead of the default start)
  CraterParams craters;
};
template <class V>
void visit_fields(TerrainParams& p, V& v) {
  v.field({"size_m", 2, 500, "m", "side of the square terrain"}, p.size_m);
  v.field({"spacing_m", 0.02, 0.1, "m", "heightfield spacing (no coarser than 0.1 m)"},
          p.spacing_m);
  v.field({"hurst", 0.1, 1.0, "", "Hurst exponent of the fBm relief"}, p.hurst);
  v.field({"rms_slope_deg", 0, 30, "deg", "RMS slope at a 1 m baseline"}, p.rms_slope_deg);
  v.field({"slope_deg", -45, 45, "deg", "constant incline"}, p.slope_deg);
  v.field({"slope_azimuth_deg", -360, 360, "deg", "direction of the incline (0 = +x)"},
          p.slope_azimuth_deg);
  v.group("craters", p.craters);
}

struct ExplicitRock {
  double x_m = 0.0, y_m = 0.0;  // centre on the ground
  double diameter_m = 0.3;
  double height_m = 0.15;
  bool angular = false;
};
template <class V>
void visit_fields(ExplicitRock& p, V& v) {
  v.field({"x_m", -1000, 1000, "m", "centre x"}, p.x_m);
  v.field({"y_m", -1000, 1000, "m", "centre y"}, p.y_m);
  v.field({"diameter_m", 0.02, 10, "m", "diameter"}, p.diameter_m);
  v.field({"height_m", 0.01, 10, "m", "height above the ground"}, p.height_m);
  v.field({"angular", 0, 1, "", "angular (true) or rounded (false)"}, p.angular);
}

struct RockParams {
  bool random = true;    // draw a Golombek–Rapp field (false: explicit rocks only)
  double k = 0.05;       // total rock cover (docs/domain.md section 1; Spirit/Gusev ~0.05)
  double d_min_m = 0.1;  // smallest diameter drawn
  double d_max_m = 1.5;  // largest diameter drawn
  // height / diameter, uniform in [min, max] (docs/domain.md section 1)
  double height_ratio_min = 0.3;
  double height_ratio_max = 0.6;
  double burial_max = 0.2;         // buried fraction of the height, uniform in [0, max]
  double angular_fraction = 0.33;  // share of angular rocks (DiMaggio et al.)
  double min_spacing_m = 0.0;      // hard-core distance between rock edges; 0 = Poisson
  double clear_radius_m = 1.0;     // no random rock within this of the rover's start
  std::string mesh_library;        // folder of rock meshes (OBJ, glTF, PLY) to draw shapes from,
                                   // scaled to each rock; "" = procedural shapes
  std::vector<ExplicitRock> explicit_rocks;
};
template <class V>
void visit_fields(RockParams& p, V& v) {
  v.field({"random", 0, 1, "", "draw a Golombek-Rapp rock field"}, p.random);
  v.field({"k", 0.001, 0.6, "", "total rock cover of the size-frequency model"}, p.k);
  v.field({"d_min_m", 0.02, 5, "m", "smallest rock diameter drawn"}, p.d_min_m);
  v.field({"d_max_m", 0.02, 10, "m", "largest rock diameter drawn"}, p.d_max_m);
  v.field({"height_ratio_min", 0.05, 1, "", "smallest height/diameter"}, p.height_ratio_min);
  v.field({"height_ratio_max", 0.05, 1, "", "largest height/diameter"}, p.height_ratio_max);
  v.field({"burial_max", 0, 0.9, "", "largest buried fraction of the height"}, p.burial_max);
  v.field({"angular_fraction", 0, 1, "", "share of angular rocks"}, p.angular_fraction);
  v.field({"min_spacing_m", 0, 10, "m", "minimum gap between rock edges"}, p.min_spacing_m);
  v.field({"clear_radius_m", 0, 100, "m", "rock-free radius around the start"}, p.clear_radius_m);
  v.field(
      {"mesh_library", 0, 0, "", "folder of rock meshes (e.g. assets/rocks); empty: procedural"},
      p.mesh_library);
  v.list("explicit", p.explicit_rocks);
}

struct WorldParams {
  double gravity_mps2 = 3.71;  // Mars (docs/domain.md section 2)
  TerrainParams terrain;
  RockParams rocks;
};
template <class V>
void visit_fields(WorldParams& p, V& v) {
  v.field({"gravity_mps2", 0.1, 30, "m/s^2", "gravity (Mars 3.71)"}, p.gravity_mps2);
  v.group("terrain", p.terrain);
  v.group("rocks", p.rocks);
}

// Track–soil interaction: Janosi–Hanamoto shear, Wong's closed form per contact (docs/domain.md
// section 5).
struct TractionParams {
  double friction = 0.70;          // tan(phi) of the soil, phi ~35 deg (docs/domain.md section 2)
  double cohesion_pa = 0.0;        // c; regolith 0-2 kPa
  double shear_modulus_m = 0.025;  // K of Janosi-Hanamoto (docs/domain.md section 5: 0.5-2.5 cm)
  double lateral_friction = 0.6;   // Coulomb coefficient across the track (turning resistance)
  double slip_ref_mps = 0.2;       // slip is (v_belt - v_ground) / max(|v_belt|, slip_ref)
  double lateral_ref_mps = 0.05;   // lateral friction is regularised below this sliding speed
};
template <class V>
void visit_fields(TractionParams& p, V& v) {
  v.field({"friction", 0.05, 2, "", "tan of the soil friction angle"}, p.friction);
  v.field({"cohesion_pa", 0, 10000, "Pa", "soil cohesion"}, p.cohesion_pa);
  v.field({"shear_modulus_m", 0.001, 0.2, "m", "Janosi-Hanamoto shear deformation modulus K"},
          p.shear_modulus_m);
  v.field({"lateral_friction", 0, 2, "", "Coulomb friction across the track"}, p.lateral_friction);
  v.field({"slip_ref_mps", 0.05, 5, "m/s", "speed floor of the slip ratio"}, p.slip_ref_mps);
  v.field({"lateral_ref_mps", 0.005, 1, "m/s", "regularisation of lateral friction"},
          p.lateral_ref_mps);
}

struct StartPose {
  double x_m = 0.0, y_m = 0.0, yaw_deg = 0.0;  // yaw 0 = facing +x
};
template <class V>
void visit_fields(StartPose& p, V& v) {
  v.field({"x_m", -1000, 1000, "m", "start x"}, p.x_m);
  v.field({"y_m", -1000, 1000, "m", "start y"}, p.y_m);
  v.field({"yaw_deg", -360, 360, "deg", "start heading, 0 = +x, counter-clockwise"}, p.yaw_deg);
}

// The attitude sensors the navigator reads (docs/domain.md section 7): a consumer MEMS rate gyro,
// integrated over each frame interval, and a heading sensor. The defaults are of that class; all
// zero gives the noise-free readings.
struct SensorParams {
  // white noise (angle random walk): 0.01 deg/s/sqrt(Hz), between the MPU-6050's 0.005 and the
  // BMI088's 0.014 (their data sheets)
  double gyro_noise_density_radps_rthz = 1.75e-4;
  double gyro_bias_radps = 1e-3;  // turn-on bias left after a calibration at rest (std dev)
  double gyro_bias_walk_radps_rts = 2e-5;  // the bias's random walk: 2e-4 rad/s after 100 s
  double heading_noise_deg = 1.0;          // a sun sensor's heading: white noise (std dev)
};
template <class V>
void visit_fields(SensorParams& p, V& v) {
  v.field({"gyro_noise_density_radps_rthz", 0, 0.1, "rad/s/sqrt(Hz)",
           "the gyro's white noise density (angle random walk)"},
          p.gyro_noise_density_radps_rthz);
  v.field({"gyro_bias_radps", 0, 1, "rad/s", "the gyro's turn-on bias per axis (std dev)"},
          p.gyro_bias_radps);
  v.field({"gyro_bias_walk_radps_rts", 0, 0.1, "rad/s/sqrt(s)",
           "the random walk of the gyro's bias per axis"},
          p.gyro_bias_walk_radps_rts);
  v.field({"heading_noise_deg", 0, 90, "deg", "the heading sensor's white noise (std dev)"},
          p.heading_noise_deg);
}

struct RoverParams {
  double mass_kg = 5.0;    // docs/domain.md section 5: small lab rover
  double length_m = 0.40;  // track contact length
  double gauge_m = 0.28;   // track centre distance B
  double track_width_m = 0.05;
  double body_height_m = 0.10;
  double clearance_m = 0.08;        // belly above the ground at rest (tracks ~0.1 m tall)
  double max_speed_mps = 0.2;       // belt speed limit (docs/domain.md section 5: 0.1-0.3 m/s)
  double max_accel_mps2 = 0.5;      // belt acceleration limit
  int contacts_per_track = 5;       // ray contacts along each track
  double suspension_hz = 12.0;      // natural frequency of the contact springs
  double suspension_damping = 0.7;  // damping ratio
  double tip_limit_deg = 40.0;      // roll or pitch past this: tipped
  double stuck_time_s = 6.0;        // motion commanded for stuck_time_s, less than stuck_progress_m
  double stuck_progress_m = 0.03;   // travelled and not turning (|yaw rate| < stuck_turn_radps)
  double stuck_turn_radps = 0.05;
  std::string model = "assets/rover.obj";  // visual model (assimp), relative to the repository
  TractionParams traction;
  SensorParams sensors;
  StartPose start;
};
template <class V>
void visit_fields(RoverParams& p, V& v) {
  v.field({"mass_kg", 0.1, 1000, "kg", "rover mass"}, p.mass_kg);
  v.field({"length_m", 0.05, 5, "m", "track contact length"}, p.length_m);
  v.field({"gauge_m", 0.05, 5, "m", "track centre distance"}, p.gauge_m);
  v.field({"track_width_m", 0.01, 1, "m", "track width"}, p.track_width_m);
  v.field({"body_height_m", 0.02, 2, "m", "chassis height"}, p.body_height_m);
  v.field({"clearance_m", 0.005, 1, "m", "belly height above the ground"}, p.clearance_m);
  v.field({"max_speed_mps", 0.01, 10, "m/s", "belt speed limit"}, p.max_speed_mps);
  v.field({"max_accel_mps2", 0.01, 100, "m/s^2", "belt acceleration limit"}, p.max_accel_mps2);
  v.field({"contacts_per_track", 2, 50, "", "ray contacts per track"}, p.contacts_per_track);
  v.field({"suspension_hz", 1, 100, "Hz", "natural frequency of the contact springs"},
          p.suspension_hz);
  v.field({"suspension_damping", 0, 5, "", "damping ratio of the contact springs"},
          p.suspension_damping);
  v.field({"tip_limit_deg", 5, 90, "deg", "roll or pitch at which the rover has tipped"},
          p.tip_limit_deg);
  v.field({"stuck_time_s", 0.5, 600, "s", "window of the stuck test"}, p.stuck_time_s);
  v.field({"stuck_progress_m", 0, 10, "m", "least travel in the window"}, p.stuck_progress_m);
  v.field({"stuck_turn_radps", 0, 10, "rad/s", "a rover turning faster than this is not stuck"},
          p.stuck_turn_radps);
  v.field({"model", 0, 0, "", "visual model file (OBJ, glTF, PLY) loaded with assimp"}, p.model);
  v.group("traction", p.traction);
  v.group("sensors", p.sensors);
  v.group("start", p.start);
}

struct PhysicsParams {
  int rate_hz = 240;  // fixed physics timestep 1/rate_hz; never wall-clock
  int solver_iterations = 10;
  double settle_s = 0.5;  // simulated before t = 0 with the tracks still, so the start is at rest
};
template <class V>
void visit_fields(PhysicsParams& p, V& v) {
  v.field({"rate_hz", 60, 2000, "Hz", "physics rate (fixed step)"}, p.rate_hz);
  v.field({"solver_iterations", 1, 100, "", "Bullet constraint solver iterations"},
          p.solver_iterations);
  v.field({"settle_s", 0, 10, "s", "settling time before the clock starts"}, p.settle_s);
}

// The part of a scenario file that builds a World (and its camera): the world, the rover, the
// physics and the camera, with the one seed.
struct WorldScenario {
  std::string name;
  int seed = 0;  // the one seed: every generator of the world and rover derives from it
  WorldParams world;
  RoverParams rover;
  PhysicsParams physics;
  CameraParams camera;
};
template <class V>
void visit_fields(WorldScenario& p, V& v) {
  v.field({"name", 0, 0, "", "scenario name"}, p.name);
  v.field({"seed", 0, 2147483647, "", "the scenario's seed"}, p.seed);
  v.group("world", p.world);
  v.group("rover", p.rover);
  v.group("physics", p.physics);
  v.group("camera", p.camera);
}

// Cross-field rules (d_min < d_max, ...); throws ScenarioError-compatible std::invalid_argument.
void check(const WorldScenario& s);

}  // namespace roverloop::sim
