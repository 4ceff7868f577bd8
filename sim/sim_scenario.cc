#include "sim/sim_scenario.h"

#include <cmath>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace rbplan::sim {
namespace {

absl::Status ReadPoint(const rbplan::v1::Point& point, const std::string& field,
                       Eigen::Vector2d* out) {
  if (!std::isfinite(point.x()) || !std::isfinite(point.y())) {
    return absl::InvalidArgumentError(absl::StrCat("localization.", field, ": must be finite"));
  }
  *out = Eigen::Vector2d(point.x(), point.y());
  return absl::OkStatus();
}

// Unset fields keep *out's values.
absl::Status ReadDisc(const rbplan::v1::Disc& disc, const std::string& field, Disc* out) {
  if (disc.has_center()) {
    if (absl::Status s = ReadPoint(disc.center(), field + ".center", &out->center); !s.ok()) {
      return s;
    }
  }
  if (disc.has_radius()) {
    if (!(disc.radius() >= 0.0) || !std::isfinite(disc.radius())) {
      return absl::InvalidArgumentError(
          absl::StrCat("localization.", field, ".radius: must be a finite number >= 0"));
    }
    out->radius = disc.radius();
  }
  return absl::OkStatus();
}

// `obstacles`, the deprecated single `obstacle` and `no_obstacles`, as the
// server reads them (scenario.proto): each disc's unset fields take the
// canonical obstacle's values; contradicting fields are refused.
absl::Status ReadObstacles(const rbplan::v1::LocalizationScenario& in, LocalizationOptions* out) {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  const bool has_deprecated = in.has_obstacle();
  const rbplan::v1::Disc& deprecated = in.obstacle();
#pragma GCC diagnostic pop
  const int count = in.obstacles_size();
  if (has_deprecated && count > 0) {
    return absl::InvalidArgumentError(
        "localization.obstacle: deprecated, and obstacles is set too: set only obstacles");
  }
  if (in.no_obstacles() && (count > 0 || has_deprecated)) {
    return absl::InvalidArgumentError(
        "localization.no_obstacles: is true, but obstacles (or obstacle) is set");
  }
  if (count > LocalizationOptions::kMaxObstacles) {
    return absl::InvalidArgumentError(
        absl::StrCat("localization.obstacles: at most ", LocalizationOptions::kMaxObstacles,
                     " obstacles are supported, got ", count));
  }
  const Disc canonical = LocalizationOptions::DefaultObstacles().front();
  if (in.no_obstacles()) {
    out->obstacles.clear();
  } else if (has_deprecated) {
    Disc disc = canonical;
    if (absl::Status s = ReadDisc(deprecated, "obstacle", &disc); !s.ok()) return s;
    out->obstacles = {disc};
  } else if (count > 0) {
    out->obstacles.clear();
    for (int i = 0; i < count; ++i) {
      Disc disc = canonical;
      if (absl::Status s = ReadDisc(in.obstacles(i), absl::StrCat("obstacles[", i, "]"), &disc);
          !s.ok()) {
        return s;
      }
      out->obstacles.push_back(disc);
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<LocalizationOptions> ScenarioFromSessionConfig(
    const rbplan::v1::SessionConfig& config) {
  switch (config.scenario_case()) {
    case rbplan::v1::SessionConfig::kLocalization:
      return ScenarioFromProto(config.localization());
    case rbplan::v1::SessionConfig::SCENARIO_NOT_SET:
      return LocalizationOptions{};  // the canonical scenario
  }
  return absl::InvalidArgumentError("scenario: rbplan-sim only has the localization world");
}

// Field by field as the server reads it (server/config_conversion.cc): set
// fields replace the default, unset ones keep it.
absl::StatusOr<LocalizationOptions> ScenarioFromProto(const rbplan::v1::LocalizationScenario& in) {
  LocalizationOptions out;
  if (in.has_dt()) out.dt = in.dt();
  if (in.actions_size() > 0) {
    out.actions.clear();
    for (const rbplan::v1::LocalizationAction& action : in.actions()) {
      out.actions.push_back({action.name(), action.speed(), action.turn_rate()});
    }
  }
  if (in.landmarks_size() > 0) {
    out.landmarks.clear();
    for (int i = 0; i < in.landmarks_size(); ++i) {
      Eigen::Vector2d landmark;
      if (absl::Status s =
              ReadPoint(in.landmarks(i), absl::StrCat("landmarks[", i, "]"), &landmark);
          !s.ok()) {
        return s;
      }
      out.landmarks.push_back(landmark);
    }
  }
  if (in.has_range_noise_variance()) out.range_noise_variance = in.range_noise_variance();
  if (in.has_bearing_noise_variance()) out.bearing_noise_variance = in.bearing_noise_variance();
  if (in.has_control_noise_speed_mean()) out.control_noise_mean(0) = in.control_noise_speed_mean();
  if (in.has_control_noise_turn_rate_mean()) {
    out.control_noise_mean(1) = in.control_noise_turn_rate_mean();
  }
  if (in.has_control_noise_variance()) out.control_noise_variance = in.control_noise_variance();
  if (in.has_process_noise_floor()) out.process_noise_floor = in.process_noise_floor();
  if (in.has_goal()) {
    if (absl::Status s = ReadDisc(in.goal(), "goal", &out.goal); !s.ok()) return s;
  }
  if (in.has_goal_reward()) out.goal_reward = in.goal_reward();
  if (absl::Status s = ReadObstacles(in, &out); !s.ok()) return s;
  if (in.has_obstacle_reward()) out.obstacle_reward = in.obstacle_reward();
  if (in.has_guidance_clearance()) out.guidance_clearance = in.guidance_clearance();
  if (in.has_state_cost()) {
    const rbplan::v1::StateCost& cost = in.state_cost();
    if (cost.has_xi()) out.state_cost(0) = cost.xi();
    if (cost.has_eta()) out.state_cost(1) = cost.eta();
    if (cost.has_theta()) out.state_cost(2) = cost.theta();
  }
  if (in.has_action_cost()) {
    const rbplan::v1::ActionCost& cost = in.action_cost();
    if (cost.has_speed()) out.action_cost(0) = cost.speed();
    if (cost.has_turn_rate()) out.action_cost(1) = cost.turn_rate();
  }
  if (in.has_discount()) out.discount = in.discount();
  if (in.has_initial_heading_mean()) out.initial_heading_mean = in.initial_heading_mean();
  if (in.has_initial_heading_stddev()) out.initial_heading_stddev = in.initial_heading_stddev();
  if (in.has_initial_position_mean()) {
    if (absl::Status s = ReadPoint(in.initial_position_mean(), "initial_position_mean",
                                   &out.initial_position_mean);
        !s.ok()) {
      return s;
    }
  }
  if (in.has_initial_position_covariance()) {
    const rbplan::v1::SymmetricMatrix2& c = in.initial_position_covariance();
    out.initial_position_covariance << c.xx(), c.xy(), c.xy(), c.yy();
  }
  if (in.has_max_steps()) out.max_steps = in.max_steps();
  if (absl::Status s = out.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("localization: ", s.message()));
  }
  return out;
}

}  // namespace rbplan::sim
