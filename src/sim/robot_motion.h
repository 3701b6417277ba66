#pragma once

// How the simulated robot moves: unicycle kinematics with the profile's speed and acceleration
// limits, the body standing on the terrain, and moves into untraversable cells or up steps it
// cannot climb refused. The terrain comes through a small interface so that the motion model
// does not depend on how the ground truth is built.

#include <optional>

#include "burrow/map/cell_index.h"
#include "burrow/map/geometry.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/sensor/point_cloud.h"

namespace burrow::sim {

/// What the robot's body can stand on, per map cell. The mission adapts the world's ground truth to
/// it; tests use hand-made rasters.
class TerrainOracle {
 public:
  virtual ~TerrainOracle() = default;
  /// The raster the two queries below are asked about.
  virtual map::MapGeometry geometry() const = 0;
  /// Height of the floor in the cell (map frame, metres), or nothing where there is no floor
  /// (rock, outside the world).
  virtual std::optional<float> floor_height(map::CellIndex c) const = 0;
  /// Whether the robot's centre may be in the cell: traversable by the robot's g_max and not
  /// within its radius of an untraversable cell (growing already applied).
  virtual bool is_traversable(map::CellIndex c) const = 0;
};

/// The body's pose on the terrain and its velocities. (x, y, z) is the point on the floor under
/// the body's centre; yaw is the heading (0 along +x, counter-clockwise). pitch and roll follow
/// the terrain under the footprint (positive pitch is nose down, positive roll is left side up).
struct RobotState {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double yaw = 0.0;
  double v = 0.0;  ///< forward speed, m/s
  double w = 0.0;  ///< yaw rate, rad/s
  double pitch = 0.0;
  double roll = 0.0;
};

/// The body frame in the map frame: origin on the floor under the centre, x forward, y left, z up
/// (rotation yaw about z, then pitch about y, then roll about x).
sensor::Pose body_pose(const RobotState& s);
/// The sensor in the body frame, from the profile's mount: sensor_forward_m ahead of the centre,
/// sensor_height_m above the floor, pitched down by sensor_pitch_deg.
sensor::Pose sensor_mount(const robot::RobotProfile& profile);
/// The sensor in the map frame: body_pose(s) * sensor_mount(profile).
sensor::Pose sensor_pose(const RobotState& s, const robot::RobotProfile& profile);

struct StepResult {
  bool blocked = false;   ///< a move was refused during the step; the robot stopped (v = 0)
  double distance = 0.0;  ///< metres travelled in the plane during the step
};

class RobotMotion {
 public:
  /// Starts at rest at (x, y) with heading yaw, standing on the terrain. Throws
  /// std::invalid_argument when the profile's limits are not positive and finite or the start
  /// cell has no floor. The terrain must outlive the motion.
  RobotMotion(const robot::RobotProfile& profile, const TerrainOracle& terrain, double x, double y,
              double yaw);

  /// Advances by dt seconds under the commanded speed and yaw rate: each velocity moves toward its
  /// command (clamped to the maximum) no faster than the acceleration limit, and the pose follows
  /// the unicycle arc. Large steps are cut into sub-steps shorter than half a cell, so the robot
  /// never jumps over a thin wall. A sub-step whose centre would enter a cell that is not
  /// traversable, has no floor, or lies more than max_step above or below the current one is
  /// refused. When the sub-step's part along x alone or along y alone is at least 0.7 of it and
  /// that part is allowed, the body slides along the wall by that part (the robot grazed the
  /// wall). Otherwise the robot stops at the last valid position, just short of the refused
  /// cell, with v = 0 (it may still turn on the spot), and the result reports `blocked`. dt <= 0
  /// or NaN does nothing; a NaN command is 0.
  StepResult step(double cmd_v, double cmd_w, double dt);

  const RobotState& state() const { return state_; }
  const robot::RobotProfile& profile() const { return profile_; }
  sensor::Pose body_pose() const { return sim::body_pose(state_); }
  sensor::Pose sensor_pose() const { return sim::sensor_pose(state_, profile_); }

  /// Seconds spent blocked since the last step that moved freely (0 after such a step).
  double blocked_time_s() const { return blocked_run_s_; }
  /// Seconds spent blocked in total.
  double total_blocked_time_s() const { return blocked_total_s_; }
  /// Seconds, while a forward or backward speed was commanded, since the robot last got
  /// kProgressDistance away from where it was then: grows when it is blocked, pushes against
  /// something, or dithers on the spot. A mission calls a robot stuck when this exceeds a few
  /// seconds.
  double stalled_time_s() const { return stalled_s_; }
  /// Metres travelled in the plane since the start.
  double distance_travelled() const { return distance_; }

  static constexpr double kProgressDistance = 0.05;  ///< metres

 private:
  /// Whether the centre may move from (x0, y0) in cell `from` to (x1, y1) in `to`, the same
  /// cell or a 4- or 8-neighbour.
  bool can_enter(map::CellIndex from, map::CellIndex to, double x0, double y0, double x1,
                 double y1) const;
  bool can_step(map::CellIndex from, map::CellIndex to) const;
  /// Where a refused move (dx, dy) from the current position slides to: its x part alone or its
  /// y part alone, whichever is allowed and larger, when that is at least 0.7 of the move;
  /// nothing otherwise.
  struct Slide {
    double x;
    double y;
    map::CellIndex cell;
  };
  std::optional<Slide> slide(double dx, double dy) const;
  /// The floor height at (x, y), bilinear between cell centres where the four cells around have
  /// a floor within max_step of each other, the cell's own height otherwise.
  std::optional<double> height_at(double x, double y) const;
  void settle_on_terrain();

  robot::RobotProfile profile_;
  const TerrainOracle* terrain_;  ///< not owned; outlives the motion
  map::MapGeometry geometry_;
  RobotState state_;
  map::CellIndex cell_;
  double blocked_run_s_ = 0.0;
  double blocked_total_s_ = 0.0;
  double stalled_s_ = 0.0;
  double anchor_x_ = 0.0;
  double anchor_y_ = 0.0;
  double distance_ = 0.0;
};

}  // namespace burrow::sim
