#include "burrow/sensor/pose_guard.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace burrow::sensor {

std::optional<std::string> PoseGuardConfig::validation_error() const {
  std::ostringstream s;
  if (!(max_speed_mps >= 0.0)) {
    s << "pose guard: max_speed_mps must be >= 0 (or +inf), got " << max_speed_mps;
  } else if (!(jump_slack_m >= 0.0)) {
    s << "pose guard: jump_slack_m must be >= 0 (or +inf), got " << jump_slack_m;
  } else if (!(max_distance_m > 0.0)) {
    s << "pose guard: max_distance_m must be > 0 (or +inf), got " << max_distance_m;
  } else if (!(rotation_tolerance > 0.0 && std::isfinite(rotation_tolerance))) {
    s << "pose guard: rotation_tolerance must be finite and > 0, got " << rotation_tolerance;
  } else {
    return std::nullopt;
  }
  return s.str();
}

const char* verdict_name(PoseVerdict v) {
  switch (v) {
    case PoseVerdict::kAccepted:
      return "accepted";
    case PoseVerdict::kInvalidPose:
      return "invalid_pose";
    case PoseVerdict::kInvalidTime:
      return "invalid_time";
    case PoseVerdict::kTimeWentBack:
      return "time_went_back";
    case PoseVerdict::kTooFar:
      return "too_far";
    case PoseVerdict::kJump:
      return "jump";
  }
  return "?";
}

PoseGuard::PoseGuard(PoseGuardConfig config) : config_(config) {
  if (auto e = config_.validation_error()) throw std::invalid_argument(*e);
}

PoseCheck PoseGuard::reject(PoseVerdict v, std::string reason) {
  switch (v) {
    case PoseVerdict::kInvalidPose:
      ++stats_.invalid_pose;
      break;
    case PoseVerdict::kInvalidTime:
      ++stats_.invalid_time;
      break;
    case PoseVerdict::kTimeWentBack:
      ++stats_.time_went_back;
      break;
    case PoseVerdict::kTooFar:
      ++stats_.too_far;
      break;
    case PoseVerdict::kJump:
      ++stats_.jump;
      break;
    case PoseVerdict::kAccepted:
      break;
  }
  return {v, std::move(reason)};
}

PoseCheck PoseGuard::check(const Pose& pose, double time_s) {
  if (auto e = pose_error(pose, config_.rotation_tolerance)) {
    return reject(PoseVerdict::kInvalidPose, *e);
  }
  std::ostringstream s;
  if (!std::isfinite(time_s)) {
    s << "time stamp " << time_s << " is not finite";
    return reject(PoseVerdict::kInvalidTime, s.str());
  }
  const Eigen::Vector3d t = pose.translation();
  if (!(t.norm() <= config_.max_distance_m)) {
    s << "position (" << t.x() << ", " << t.y() << ", " << t.z() << ") is " << t.norm()
      << " m from the map origin, more than the " << config_.max_distance_m << " m allowed";
    return reject(PoseVerdict::kTooFar, s.str());
  }
  if (last_) {
    const double dt = time_s - last_->time_s;
    if (dt < 0.0) {
      s << "time stamp " << time_s << " s is " << -dt << " s before the previous pose's";
      return reject(PoseVerdict::kTimeWentBack, s.str());
    }
    const double moved = (t - last_->pose.translation()).norm();
    const double allowed = config_.max_speed_mps * dt + config_.jump_slack_m;
    if (!(moved <= allowed)) {
      s << "moved " << moved << " m in " << dt << " s, more than the " << allowed << " m allowed ("
        << config_.max_speed_mps << " m/s + " << config_.jump_slack_m << " m)";
      return reject(PoseVerdict::kJump, s.str());
    }
  }
  last_ = Reference{pose, time_s};
  ++stats_.accepted;
  return {};
}

}  // namespace burrow::sensor
