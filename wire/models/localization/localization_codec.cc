#include "wire/models/localization/localization_codec.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/models/localization/localization_scenario.h"

namespace rbplan::server {
namespace {

absl::Status ReadPoint(const v1::Point& point, const FieldPath& path, Eigen::Vector2d* out) {
  if (absl::Status s = RequireFinite(point.x(), path / "x"); !s.ok()) return s;
  if (absl::Status s = RequireFinite(point.y(), path / "y"); !s.ok()) return s;
  *out = Eigen::Vector2d(point.x(), point.y());
  return absl::OkStatus();
}

// Unset fields keep *out's values.
absl::Status ReadDisc(const v1::Disc& disc, const FieldPath& path, Disc* out) {
  if (disc.has_center()) {
    if (absl::Status s = ReadPoint(disc.center(), path / "center", &out->center); !s.ok()) {
      return s;
    }
  }
  if (disc.has_radius()) {
    if (!(disc.radius() >= 0.0) || !std::isfinite(disc.radius())) {
      return (path / "radius")
          .Invalid(absl::StrCat("must be a finite number >= 0, got ", disc.radius()));
    }
    out->radius = disc.radius();
  }
  return absl::OkStatus();
}

// `obstacles`, the deprecated single `obstacle` and `no_obstacles` → the
// obstacle list (scenario.proto says which combinations mean what). Each
// disc's unset fields take the canonical obstacle's values.
absl::Status ReadObstacles(const v1::LocalizationScenario& in, const FieldPath& path,
                           LocalizationOptions* out) {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  const bool has_deprecated = in.has_obstacle();
  const v1::Disc& deprecated = in.obstacle();
#pragma GCC diagnostic pop
  const int count = in.obstacles_size();
  if (has_deprecated && count > 0) {
    return (path / "obstacle").Invalid("deprecated, and obstacles is set too: set only obstacles");
  }
  if (in.no_obstacles() && (count > 0 || has_deprecated)) {
    return (path / "no_obstacles")
        .Invalid(count > 0 ? absl::StrCat("is true, but obstacles lists ", count, " discs")
                           : std::string("is true, but the deprecated obstacle is set"));
  }
  if (count > LocalizationOptions::kMaxObstacles) {
    return (path / "obstacles")
        .Invalid(absl::StrCat("at most ", LocalizationOptions::kMaxObstacles,
                              " obstacles are supported, got ", count));
  }
  const Disc canonical = LocalizationOptions::DefaultObstacles().front();
  if (in.no_obstacles()) {
    out->obstacles.clear();
  } else if (has_deprecated) {
    Disc disc = canonical;
    if (absl::Status s = ReadDisc(deprecated, path / "obstacle", &disc); !s.ok()) return s;
    out->obstacles = {disc};
  } else if (count > 0) {
    out->obstacles.clear();
    for (int i = 0; i < count; ++i) {
      Disc disc = canonical;
      if (absl::Status s =
              ReadDisc(in.obstacles(i), path / absl::StrCat("obstacles[", i, "]"), &disc);
          !s.ok()) {
        return s;
      }
      out->obstacles.push_back(disc);
    }
  }
  return absl::OkStatus();
}

v1::Point PointToProto(const Eigen::Vector2d& point) {
  v1::Point proto;
  proto.set_x(point.x());
  proto.set_y(point.y());
  return proto;
}

v1::Disc DiscToProto(const Disc& disc) {
  v1::Disc proto;
  *proto.mutable_center() = PointToProto(disc.center);
  proto.set_radius(disc.radius);
  return proto;
}

}  // namespace

absl::Status ReadLocalization(const v1::LocalizationScenario& in, const FieldPath& path,
                              LocalizationOptions* out) {
  if (in.has_dt()) out->dt = in.dt();
  if (in.actions_size() > 0) {
    out->actions.clear();
    for (int i = 0; i < in.actions_size(); ++i) {
      const v1::LocalizationAction& action = in.actions(i);
      out->actions.push_back({action.name(), action.speed(), action.turn_rate()});
    }
  }
  if (in.landmarks_size() > 0) {
    out->landmarks.clear();
    for (int i = 0; i < in.landmarks_size(); ++i) {
      Eigen::Vector2d landmark;
      if (absl::Status s =
              ReadPoint(in.landmarks(i), path / absl::StrCat("landmarks[", i, "]"), &landmark);
          !s.ok()) {
        return s;
      }
      out->landmarks.push_back(landmark);
    }
  }
  if (in.has_range_noise_variance()) out->range_noise_variance = in.range_noise_variance();
  if (in.has_bearing_noise_variance()) out->bearing_noise_variance = in.bearing_noise_variance();
  // The core checks the noise mean as one vector; check each half here so that
  // the message names the proto field.
  if (in.has_control_noise_speed_mean()) {
    if (absl::Status s =
            RequireFinite(in.control_noise_speed_mean(), path / "control_noise_speed_mean");
        !s.ok()) {
      return s;
    }
    out->control_noise_mean(0) = in.control_noise_speed_mean();
  }
  if (in.has_control_noise_turn_rate_mean()) {
    if (absl::Status s =
            RequireFinite(in.control_noise_turn_rate_mean(), path / "control_noise_turn_rate_mean");
        !s.ok()) {
      return s;
    }
    out->control_noise_mean(1) = in.control_noise_turn_rate_mean();
  }
  if (in.has_control_noise_variance()) out->control_noise_variance = in.control_noise_variance();
  if (in.has_process_noise_floor()) out->process_noise_floor = in.process_noise_floor();
  if (in.has_goal()) {
    if (absl::Status s = ReadDisc(in.goal(), path / "goal", &out->goal); !s.ok()) return s;
  }
  if (in.has_goal_reward()) out->goal_reward = in.goal_reward();
  if (absl::Status s = ReadObstacles(in, path, out); !s.ok()) return s;
  if (in.has_obstacle_reward()) out->obstacle_reward = in.obstacle_reward();
  if (in.has_guidance_clearance()) out->guidance_clearance = in.guidance_clearance();
  if (in.has_state_cost()) {
    const v1::StateCost& cost = in.state_cost();
    if (cost.has_xi()) out->state_cost(0) = cost.xi();
    if (cost.has_eta()) out->state_cost(1) = cost.eta();
    if (cost.has_theta()) out->state_cost(2) = cost.theta();
  }
  if (in.has_action_cost()) {
    const v1::ActionCost& cost = in.action_cost();
    if (cost.has_speed()) out->action_cost(0) = cost.speed();
    if (cost.has_turn_rate()) out->action_cost(1) = cost.turn_rate();
  }
  if (in.has_discount()) out->discount = in.discount();
  if (in.has_initial_heading_mean()) out->initial_heading_mean = in.initial_heading_mean();
  if (in.has_initial_heading_stddev()) out->initial_heading_stddev = in.initial_heading_stddev();
  if (in.has_initial_position_mean()) {
    if (absl::Status s = ReadPoint(in.initial_position_mean(), path / "initial_position_mean",
                                   &out->initial_position_mean);
        !s.ok()) {
      return s;
    }
  }
  if (in.has_initial_position_covariance()) {
    const v1::SymmetricMatrix2& c = in.initial_position_covariance();
    out->initial_position_covariance << c.xx(), c.xy(), c.xy(), c.yy();
  }
  if (in.has_max_steps()) out->max_steps = in.max_steps();
  return absl::OkStatus();
}

v1::LocalizationScenario LocalizationToProto(const LocalizationOptions& in) {
  v1::LocalizationScenario out;
  out.set_dt(in.dt);
  for (const LocalizationAction& action : in.actions) {
    v1::LocalizationAction* proto = out.add_actions();
    proto->set_name(action.name);
    proto->set_speed(action.speed);
    proto->set_turn_rate(action.turn_rate);
  }
  for (const Eigen::Vector2d& landmark : in.landmarks)
    *out.add_landmarks() = PointToProto(landmark);
  out.set_range_noise_variance(in.range_noise_variance);
  out.set_bearing_noise_variance(in.bearing_noise_variance);
  out.set_control_noise_speed_mean(in.control_noise_mean(0));
  out.set_control_noise_turn_rate_mean(in.control_noise_mean(1));
  out.set_control_noise_variance(in.control_noise_variance);
  out.set_process_noise_floor(in.process_noise_floor);
  *out.mutable_goal() = DiscToProto(in.goal);
  out.set_goal_reward(in.goal_reward);
  // Always the list, never the deprecated single `obstacle`; an empty list
  // must say so, as an unset one means the canonical obstacle.
  for (const Disc& obstacle : in.obstacles) *out.add_obstacles() = DiscToProto(obstacle);
  out.set_no_obstacles(in.obstacles.empty());
  out.set_obstacle_reward(in.obstacle_reward);
  out.set_guidance_clearance(in.guidance_clearance);
  out.mutable_state_cost()->set_xi(in.state_cost(0));
  out.mutable_state_cost()->set_eta(in.state_cost(1));
  out.mutable_state_cost()->set_theta(in.state_cost(2));
  out.mutable_action_cost()->set_speed(in.action_cost(0));
  out.mutable_action_cost()->set_turn_rate(in.action_cost(1));
  out.set_discount(in.discount);
  out.set_initial_heading_mean(in.initial_heading_mean);
  out.set_initial_heading_stddev(in.initial_heading_stddev);
  *out.mutable_initial_position_mean() = PointToProto(in.initial_position_mean);
  v1::SymmetricMatrix2* covariance = out.mutable_initial_position_covariance();
  covariance->set_xx(in.initial_position_covariance(0, 0));
  covariance->set_xy(in.initial_position_covariance(0, 1));
  covariance->set_yy(in.initial_position_covariance(1, 1));
  out.set_max_steps(in.max_steps);
  return out;
}

const std::string& LocalizationCodec::model_name() const {
  return LocalizationScenario::kModelName();
}

const std::string& LocalizationCodec::description() const {
  static const std::string* const description = new std::string(
      "GPS-denied localization: reach a goal disc past obstacles by the ranges and bearings to "
      "known landmarks");
  return *description;
}

absl::StatusOr<std::shared_ptr<const Scenario>> LocalizationCodec::FromProto(
    const v1::SessionConfig& config, const FieldPath& path) const {
  LocalizationOptions options;
  if (absl::Status s = ReadLocalization(config.localization(), path, &options); !s.ok()) return s;
  return MakeLocalizationScenario(std::move(options));
}

void LocalizationCodec::ToProto(const Scenario& scenario, v1::SessionConfig* out) const {
  const LocalizationOptions* options = LocalizationOptionsOf(scenario);
  *out->mutable_localization() =
      LocalizationToProto(options != nullptr ? *options : LocalizationOptions{});
}

}  // namespace rbplan::server
