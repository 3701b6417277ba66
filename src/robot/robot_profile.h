#pragma once

// The simulated robots: size, terrain limits, speeds, sensor and localization quality. A profile
// sets everything a mission needs to know about the robot; options on the CLI override parts.

#include <string>
#include <variant>

namespace burrow::robot {

/// A depth camera ray-cast against the world (the paper's Intel RealSense D435).
struct RgbdCameraSpec {
  double horizontal_fov_deg = 87.0;
  double vertical_fov_deg = 58.0;
  int columns = 320;  // 320 x 192 = 61 440 rays, "at least 60 000 points"
  int rows = 192;
  double min_range_m = 0.2;
  double max_range_m = 10.0;
  double rate_hz = 5.0;
  /// Structured-light depth noise: sigma(r) = sigma0 + k r^2.
  double sigma0_m = 0.001;
  double k_per_m = 0.0024;
};

/// A spinning 3-D lidar (16-32 beams, 360 degrees).
struct LidarSpec {
  int beams = 16;
  double vertical_fov_deg = 30.0;  ///< symmetric about the horizon
  int azimuth_steps = 1024;
  double min_range_m = 0.5;
  double max_range_m = 30.0;
  double rate_hz = 10.0;
  double sigma_m = 0.015;
  /// A beam with no return within max_range (or whose noisy range falls beyond it) is delivered as
  /// a point 1000 km out along the beam (sim::kNoReturnRangeM), as drivers that keep
  /// every beam can: the measurement builder takes a point beyond the maximum range as a ray free
  /// up to it (test (d) of sensor::SurfaceFilterConfig), and no map, whatever range it is given,
  /// takes one 1000 km out for a hit. false: such beams are left out of the cloud.
  bool report_no_returns = true;
};

using SensorSpec = std::variant<RgbdCameraSpec, LidarSpec>;

/// Drift of the pose the mapping sees, as a random walk growing with distance travelled and turn,
/// plus a heading scale error: after D metres, A radians turned (|turn| summed) and a net signed
/// turn N (radians, unwrapped), each of the x, y errors has standard deviation
/// position_per_m * sqrt(D), the height error height_per_m * sqrt(D), and the heading error is
/// s N plus a random walk of standard deviation sqrt(yaw_per_rad^2 A + yaw_per_m^2 D), where the
/// scale error s is drawn once per track with standard deviation yaw_scale_sd. So each random-walk
/// coefficient is the standard deviation after one metre (or radian); a random walk grows like the
/// square root of the distance. A scale error (a gyro's or an odometry's) gives back what it took
/// when the robot turns back, so turning to and fro on the spot adds nothing from it.
struct LocalizationDrift {
  double position_per_m = 0.01;  ///< metres per sqrt(metre travelled), each of x and y
  double yaw_per_rad = 0.005;    ///< radians per sqrt(radian turned)
  double yaw_per_m = 0.0005;     ///< radians per sqrt(metre travelled)
  double height_per_m = 0.002;   ///< metres per sqrt(metre travelled)
  double yaw_scale_sd = 0.0;     ///< standard deviation of the heading scale error (1 = 100 %)
  /// Registration against the tracker's own map (ICP against the map built so far): 0 turns it
  /// off. The tracker keeps the error it had at places along its track (an anchor every
  /// anchor_spacing_m of new ground). Within revisit_radius_m of an anchor laid more than
  /// 2 x revisit_radius_m of travel ago, the scan is matched to the map built there, so the error
  /// goes back to that anchor's, by the share step / realign_m of each step's distance (all of it
  /// after realign_m metres), and neither random walk nor scale error adds to it. So a place seen
  /// again is drawn where the map already has it, as a scan matcher working against its map
  /// keeps it, while the map as a whole is still distorted by the drift laid down on new ground.
  double revisit_radius_m = 0.0;
  double anchor_spacing_m = 1.0;
  double realign_m = 2.0;
};

struct RobotProfile {
  std::string name;
  double radius_m = 0.3;     ///< radius of the body's circumference (growing)
  double g_max_m = 0.1;      ///< equation (3) threshold between neighbouring cells
  double clearance_m = 1.5;  ///< points higher than this above the base are ceiling
  double max_speed_mps = 0.2;
  double max_angular_radps = 0.6;
  double max_accel_mps2 = 0.5;
  double max_angular_accel_radps2 = 2.0;
  double max_step_m = 0.1;  ///< a floor step up the body can climb between cells
  /// Sensor mount on the body: ahead of the centre, above the base, pitched down.
  double sensor_forward_m = 0.1;
  double sensor_height_m = 0.3;
  double sensor_pitch_deg = 20.0;
  SensorSpec sensor = RgbdCameraSpec{};
  LocalizationDrift drift;
  /// How far the mapping takes the heading of the pose it is given to be off the map already drawn
  /// (radians, one standard deviation). A point at range r then lies about r times this to the
  /// side of where it is drawn, and beside a wall that is a wall's height on the floor, so its
  /// height measurement gets (r x this)^2 more variance (mapping_noise_model in
  /// robot/sensor_models.h): the returns of a passage seen from close by outweigh the smeared ones
  /// drawn into it from afar. The drift is a slowly varying bias, not noise, so without this the
  /// many far scans of a passage fuse into a variance no near scan can move
  /// (MappingNoiseModel.NearScansOfAPassageOutweighManyFarOnes, tests/robot/sensor_models_test.cc).
  /// Lidar only: a camera's own depth noise, k r^2, already grows faster with the range, and a
  /// camera profile with this term is refused
  /// (MappingNoiseModel.RefusesAHeadingTermItCannotApply, same file).
  double mapping_heading_sigma_rad = 0.0;
};

/// The paper's small walking robot with the RGB-D camera.
RobotProfile hexapod_profile();
/// A Husky-class wheeled robot with a 16-beam lidar.
RobotProfile wheeled_profile();
/// By name ("hexapod", "wheeled"); throws std::invalid_argument naming the choices.
RobotProfile robot_profile(const std::string& name);

}  // namespace burrow::robot
