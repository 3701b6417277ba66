#pragma once

// The pose the mapping sees: the true pose with an error that drifts like a real tracker's (a
// visual-inertial odometry such as the paper's T265, or ICP with wheel odometry). The error is a
// random walk in x, y, z and yaw whose variance grows with the distance travelled and the angle
// turned, plus a heading scale error on the net turn (see LocalizationDrift), so a robot that
// stands still does not drift.

#include <cstdint>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "burrow/robot/robot_profile.h"
#include "burrow/sensor/point_cloud.h"

namespace burrow::sim {

class DriftingLocalization {
 public:
  /// `perfect` turns the drift off: the estimate is the true pose. Deterministic from the seed.
  /// Throws std::invalid_argument when a drift coefficient is negative or not finite.
  DriftingLocalization(const robot::LocalizationDrift& drift, std::uint64_t seed,
                       bool perfect = false);

  /// Feeds the next true body pose and returns the estimate of it. The first call starts the
  /// track (the estimate is the true pose there); each later call adds the drift of the increment
  /// since the previous one: distance = the translation's length, turn = |change of yaw|. The
  /// error is applied about the robot: the estimate's position is the true one plus the position
  /// error, its orientation the true one turned about the vertical by the yaw error, so it is
  /// always a proper rigid transform.
  sensor::Pose update(const sensor::Pose& true_pose);

  /// The last estimate (identity before the first update).
  const sensor::Pose& estimate() const { return estimate_; }
  /// The current error: estimate translation - true translation, and estimate yaw - true yaw.
  const Eigen::Vector3d& position_error() const { return position_error_; }
  double yaw_error() const { return yaw_error_; }
  double distance_travelled() const { return distance_; }
  double angle_turned() const { return turned_; }
  /// The signed turn since the start (unwrapped) and the track's heading scale error.
  double net_turn() const { return net_turn_; }
  double yaw_scale_error() const { return yaw_scale_; }
  bool perfect() const { return perfect_; }
  /// Whether the last update was on ground driven over before (registration against the map:
  /// the error went towards an anchor's; see LocalizationDrift::revisit_radius_m).
  bool registered() const { return registered_; }
  /// Places along the track where the error was recorded (true position, the error there).
  struct Anchor {
    double x = 0.0, y = 0.0;  ///< true position
    double stamp = 0.0;       ///< distance_travelled() when it was laid
    Eigen::Vector3d position_error = Eigen::Vector3d::Zero();
    double yaw_error = 0.0;
  };
  const std::vector<Anchor>& anchors() const { return anchors_; }

  /// The whole internal state (random generator included) as text, and back: a resumed mission
  /// continues the same drift as if it had not stopped. restore() throws std::invalid_argument
  /// for text that save_state() did not write.
  std::string save_state() const;
  void restore_state(const std::string& state);

 private:
  double gaussian();
  std::int64_t bucket_of(double v) const;
  static std::int64_t key_of(std::int64_t bx, std::int64_t by);
  void add_anchor(const Anchor& a);
  /// The nearest anchor within `radius` of (x, y) laid before `stamp_before`; -1 if none.
  int nearest_anchor(double x, double y, double radius, double stamp_before) const;

  robot::LocalizationDrift drift_;
  bool perfect_;
  std::mt19937_64 rng_;
  bool started_ = false;
  sensor::Pose last_true_ = sensor::Pose::Identity();
  sensor::Pose estimate_ = sensor::Pose::Identity();
  Eigen::Vector3d position_error_ = Eigen::Vector3d::Zero();
  double yaw_error_ = 0.0;
  double distance_ = 0.0;
  double turned_ = 0.0;
  double net_turn_ = 0.0;
  double yaw_scale_ = 0.0;
  bool registered_ = false;
  std::vector<Anchor> anchors_;
  double bucket_m_ = 1.0;
  std::unordered_map<std::int64_t, std::vector<int>> buckets_;  ///< anchor ids by bucket
};

}  // namespace burrow::sim
