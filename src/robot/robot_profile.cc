#include "burrow/robot/robot_profile.h"

#include <stdexcept>

namespace burrow::robot {

RobotProfile hexapod_profile() {
  RobotProfile p;
  p.name = "hexapod";
  // A six-legged walker of the PhantomX class: about 0.55 m across the legs when standing, so a
  // 0.3 m circumscribed radius (exactly 4 cells at 7.5 cm, the terrain default).
  p.radius_m = 0.3;
  // A leg lifts about 10 cm at the paper's resolution: a height difference of more than that
  // between neighbouring 7.5 cm cells is a step the gait cannot take.
  p.g_max_m = 0.1;
  // The body stands about 0.3 m tall; anything more than 1.2 m above its feet cannot touch it,
  // and the lowest mine drifts are still well above that, so ceiling points are dropped.
  p.clearance_m = 1.2;
  // A tripod gait walks at 0.1-0.2 m/s; 0.15 m/s keeps the simulated missions to a sensible sim
  // time (the paper's robot averaged far less, 46 m in 44 min, because it paused to think).
  p.max_speed_mps = 0.15;
  p.max_angular_radps = 0.5;  // turning on the spot takes several gait cycles
  p.max_accel_mps2 = 0.3;     // reaches full speed within one step cycle (0.5 s)
  p.max_angular_accel_radps2 = 1.0;
  // The physical limit of a single step: a little above g_max so that every move between cells
  // the traversability calls passable is also one the body can make (g_max <= max_step), while a
  // wall or a ledge is not.
  p.max_step_m = 0.12;
  // The D435 sits on the front of the body, 25 cm above the feet, pitched down 20 degrees so the
  // 58 degree vertical field of view sees the floor from 0.22 m ahead up to the horizon.
  p.sensor_forward_m = 0.15;
  p.sensor_height_m = 0.25;
  p.sensor_pitch_deg = 20.0;
  // The D435 at 320 x 192 (61 440 rays, the paper's "more than 60 000 points"), 5 Hz, with
  // Intel's RMS depth error (see sensor::RgbdNoiseModel for the derivation of k).
  p.sensor = RgbdCameraSpec{};
  // The T265 visual-inertial tracker: Intel quotes a drift below 1 % of the distance travelled.
  // A random walk whose standard deviation is 1 % of the distance at 25 m (a typical stretch
  // between revisits of the paper's 46 m run) has 0.01 * sqrt(25) = 5 cm per sqrt(metre).
  // Heading: a slow visual yaw drift of about 0.6 degrees over 25 m as new ground comes into
  // view. Turning on the spot the cameras keep seeing the features mapped a moment before, and
  // the filter estimates the gyro's bias and scale from them: what remains is a scale error of
  // 0.2 % of the net turn (0.7 degrees per net full turn) and a residual random walk of
  // 0.002 rad per sqrt(radian). The walk is kept this small because it grows with every swing,
  // whichever way: a walker turning to and fro in one place adds hundreds of radians an hour
  // with no net turn, and a larger walk would smear its map of that place; the scale error
  // cancels when it turns back (RobotProfile.TurningToAndFroKeepsTheHeadingWithinADegreeAndAHalf,
  // tests/robot/robot_profile_test.cc;
  // DriftingLocalization.ScaleErrorFollowsTheNetTurnAndCancelsWhenTurningBack,
  // tests/sim/localization_test.cc). Height drifts a little less than x and y (gravity is
  // observed).
  p.drift.position_per_m = 0.05;
  p.drift.yaw_per_rad = 0.002;
  p.drift.yaw_per_m = 0.002;
  p.drift.height_per_m = 0.01;
  p.drift.yaw_scale_sd = 0.002;
  return p;
}

RobotProfile wheeled_profile() {
  RobotProfile p;
  p.name = "wheeled";
  // A Clearpath Husky: 0.99 m x 0.67 m. The planner plans for the centre and grows obstacles by
  // 0.5 m (half the length); the cost map keeps it further off walls when it turns.
  p.radius_m = 0.5;
  // 33 cm wheels roll over about 8 cm between neighbouring 7.5 cm cells without bottoming out.
  p.g_max_m = 0.08;
  // The robot with its lidar mast is about 0.9 m tall; 1.5 m leaves margin for noise and stays
  // below the ceilings of mine drifts.
  p.clearance_m = 1.5;
  p.max_speed_mps = 1.0;      // the Husky's top speed
  p.max_angular_radps = 1.0;  // skid steering, about half its top yaw rate for a smooth ride
  p.max_accel_mps2 = 1.0;
  p.max_angular_accel_radps2 = 2.0;
  // A wheel climbs a curb of about a third of its diameter; 10 cm stays above g_max.
  p.max_step_m = 0.1;
  // A 16-beam lidar (VLP-16 class: +-15 degrees, 2 degrees apart) on a mast 0.6 m above the
  // ground, level; the lowest beam meets a flat floor 2.2 m away.
  p.sensor_forward_m = 0.0;
  p.sensor_height_m = 0.6;
  p.sensor_pitch_deg = 0.0;
  p.sensor = LidarSpec{};
  // ICP against the map plus wheel odometry drifts a few tenths of a percent of the distance:
  // 0.2 % at 100 m for a random walk is 0.002 * sqrt(100) = 2 cm per sqrt(metre); the floor in
  // every scan keeps the height within a few centimetres.
  // Heading: each 360 degree scan is registered against the map built from the scans before, so
  // turning on the spot in a place already mapped adds only the registration residual, not the
  // wheel odometry's error (skid steering slips most when turning: that is exactly what ICP
  // corrects). The heading drifts as new ground is mapped: 0.001 rad per sqrt(metre) is 0.6
  // degrees after 100 m, in line with the rotation error of lidar odometry on the KITTI odometry
  // benchmark (LOAM class: a few thousandths of a degree per metre, turns included). Turning adds
  // a residual random walk of 0.001 rad per sqrt(radian) (0.7 degrees after 80 turns on the spot)
  // and a scale error of 0.05 % of the net turn (0.2 degrees per net full turn). The walk is kept
  // this small because turning to and fro adds to it with no net turn, and a scan matcher
  // working against its own map does not let the heading wander by degrees (6 degrees is a metre
  // sideways at 10 m range) (RobotProfile.TurningToAndFroKeepsTheHeadingWithinADegreeAndAHalf,
  // tests/robot/robot_profile_test.cc).
  p.drift.position_per_m = 0.02;
  p.drift.yaw_per_rad = 0.001;
  p.drift.yaw_per_m = 0.001;
  p.drift.height_per_m = 0.005;
  p.drift.yaw_scale_sd = 0.0005;
  // Back on ground it drove before, the scan matcher aligns each scan with the map built there,
  // so the pose returns to that map's frame (within 4 m of the old track, over 2 m of travel).
  // Without it the error would go on random-walking on known ground too (0.02 x sqrt(500) =
  // 0.45 m after 500 m), and the robot would drive off the map it drew of a passage earlier,
  // blocked by walls the map shows elsewhere
  // (DriftingLocalization.BackOnItsOwnTrackTheErrorReturnsToTheOneItHadThere and
  // DriftingLocalization.RealignsOverTheConfiguredDistance, tests/sim/localization_test.cc).
  p.drift.revisit_radius_m = 4.0;
  p.drift.anchor_spacing_m = 1.0;
  p.drift.realign_m = 2.0;
  // With this drift the estimate's heading is typically 0.01-0.05 rad off the map already drawn,
  // so the map weighs a return at range r as if it could lie 0.02 r to the side: 0.6 m at the
  // lidar's 30 m, 6 cm at 3 m. Without the term, a wall smeared into a narrow passage by the
  // many scans that see it from afar outweighs the near scans that would open it
  // (MappingNoiseModel.NearScansOfAPassageOutweighManyFarOnes, tests/robot/sensor_models_test.cc;
  // see docs/exploration.md, section 'The rules').
  p.mapping_heading_sigma_rad = 0.02;
  return p;
}

RobotProfile robot_profile(const std::string& name) {
  if (name == "hexapod") return hexapod_profile();
  if (name == "wheeled") return wheeled_profile();
  throw std::invalid_argument("unknown robot '" + name + "': choose hexapod or wheeled");
}

}  // namespace burrow::robot
