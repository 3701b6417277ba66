#pragma once

// The last line of defence between a localization stream and the map: a pose that is not a
// rigid transform, lies impossibly far out, jumps further than the robot can move, or comes
// with a time stamp before the previous one is refused with a reason, and its cloud is not
// integrated, so a bad estimate cannot write a smear of wrong cells into an hour's map.
//
// Outcomes (docs/reliability.md lists every bad-input case):
//   non-finite entries, scaled / sheared / reflected rotation   -> reject, kInvalidPose
//   non-finite time stamp                                       -> reject, kInvalidTime
//   time before the last accepted pose's                        -> reject, kTimeWentBack
//   translation farther than max_distance_m from the origin     -> reject, kTooFar
//   moved farther than max_speed_mps * dt + jump_slack_m        -> reject, kJump
// A rejected pose does not become the reference: the next pose is compared with the last
// accepted one (so one outlier is refused alone and the stream recovers when it comes back).

#include <cstdint>
#include <optional>
#include <string>

#include "burrow/sensor/point_cloud.h"

namespace burrow::sensor {

struct PoseGuardConfig {
  /// Fastest the sensor can really move, m/s (a wheeled robot 1-2 m/s; margin for estimate
  /// corrections is in jump_slack_m).
  double max_speed_mps = 5.0;
  /// Always allowed on top of the speed limit: localization corrections, loop closures.
  double jump_slack_m = 2.0;
  /// Farthest a pose may be from the map origin, m (a mine is kilometres, not thousands).
  double max_distance_m = 100'000.0;
  /// Tolerance of the rotation's orthonormality (see pose_error).
  double rotation_tolerance = kPoseTolerance;

  /// Why the values are unusable, or nothing.
  std::optional<std::string> validation_error() const;
};

enum class PoseVerdict { kAccepted, kInvalidPose, kInvalidTime, kTimeWentBack, kTooFar, kJump };
const char* verdict_name(PoseVerdict v);

struct PoseCheck {
  PoseVerdict verdict = PoseVerdict::kAccepted;
  std::string reason;  ///< empty when accepted
  bool accepted() const { return verdict == PoseVerdict::kAccepted; }
};

/// Counts of what the guard decided, by verdict.
struct PoseGuardStats {
  std::int64_t accepted = 0;
  std::int64_t invalid_pose = 0;
  std::int64_t invalid_time = 0;
  std::int64_t time_went_back = 0;
  std::int64_t too_far = 0;
  std::int64_t jump = 0;
  std::int64_t rejected() const {
    return invalid_pose + invalid_time + time_went_back + too_far + jump;
  }
  friend bool operator==(const PoseGuardStats&, const PoseGuardStats&) = default;
};

class PoseGuard {
 public:
  /// Throws std::invalid_argument for an unusable config.
  explicit PoseGuard(PoseGuardConfig config = {});

  /// Judges the pose at `time_s`; an accepted pose becomes the reference for the next check.
  PoseCheck check(const Pose& pose, double time_s);

  /// Forgets the reference (after a deliberate relocalisation: the next pose is only checked on
  /// its own).
  void reset() { last_.reset(); }
  /// Makes `pose` at `time_s` the reference without judging it (a resumed mission's last pose).
  void set_reference(const Pose& pose, double time_s) { last_ = Reference{pose, time_s}; }

  const PoseGuardStats& stats() const { return stats_; }
  const PoseGuardConfig& config() const { return config_; }

 private:
  struct Reference {
    Pose pose;
    double time_s = 0.0;
  };
  PoseCheck reject(PoseVerdict v, std::string reason);

  PoseGuardConfig config_;
  std::optional<Reference> last_;
  PoseGuardStats stats_;
};

}  // namespace burrow::sensor
