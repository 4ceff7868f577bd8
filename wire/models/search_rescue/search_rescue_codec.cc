#include "wire/models/search_rescue/search_rescue_codec.h"

#include <string>
#include <utility>

#include "absl/strings/str_cat.h"

namespace rbplan::server {
namespace {

v1::Point PointOf(const Eigen::Vector2d& point) {
  v1::Point proto;
  proto.set_x(point.x());
  proto.set_y(point.y());
  return proto;
}

v1::SymmetricMatrix2 MatrixOf(const Eigen::Matrix2d& m) {
  v1::SymmetricMatrix2 proto;
  proto.set_xx(m(0, 0));
  proto.set_xy(m(0, 1));
  proto.set_yy(m(1, 1));
  return proto;
}

absl::Status ReadLandmarks(const v1::SearchRescueScenario& in, const FieldPath& path,
                           SearchRescueOptions* out) {
  if (in.landmarks_size() == 0) return absl::OkStatus();
  if (in.landmarks_size() > SearchRescueOptions::kMaxLandmarks) {
    return (path / "landmarks")
        .Invalid(absl::StrCat("at most ", SearchRescueOptions::kMaxLandmarks,
                              " landmarks are supported, got ", in.landmarks_size()));
  }
  out->landmarks.clear();
  for (int i = 0; i < in.landmarks_size(); ++i) {
    const v1::SearchRescueLandmark& landmark = in.landmarks(i);
    const FieldPath at = path / absl::StrCat("landmarks[", i, "]");
    if (!landmark.has_mean()) return (at / "mean").Invalid("required (the prior mean, m)");
    LandmarkPrior prior;
    for (const auto& [value, field] : {std::pair{landmark.mean().x(), "mean.x"},
                                       std::pair{landmark.mean().y(), "mean.y"}}) {
      if (absl::Status s = RequireFinite(value, at / field); !s.ok()) return s;
    }
    prior.mean = Eigen::Vector2d(landmark.mean().x(), landmark.mean().y());
    if (landmark.has_covariance()) {
      const v1::SymmetricMatrix2& c = landmark.covariance();
      prior.covariance << c.xx(), c.xy(), c.xy(), c.yy();
    }
    if (landmark.has_victim_probability()) prior.victim_probability = landmark.victim_probability();
    out->landmarks.push_back(prior);
  }
  return absl::OkStatus();
}

absl::Status ReadSearchRescue(const v1::SearchRescueScenario& in, const FieldPath& path,
                              SearchRescueOptions* out, SearchRescueBeliefOptions* belief) {
  if (absl::Status s = ReadLandmarks(in, path, out); !s.ok()) return s;
  if (in.has_dt()) out->dt = in.dt();
  if (in.has_speed()) out->speed = in.speed();
  if (in.has_turn_rate()) out->turn_rate = in.turn_rate();
  if (in.has_speed_noise_stddev()) out->speed_noise_stddev = in.speed_noise_stddev();
  if (in.has_turn_rate_noise_stddev()) out->turn_rate_noise_stddev = in.turn_rate_noise_stddev();
  if (in.has_process_noise_floor()) out->process_noise_floor = in.process_noise_floor();
  if (in.has_sensing_range()) out->sensing_range = in.sensing_range();
  if (in.has_range_noise_stddev()) out->range_noise_stddev = in.range_noise_stddev();
  if (in.has_bearing_noise_stddev()) out->bearing_noise_stddev = in.bearing_noise_stddev();
  if (in.has_scan_radius()) out->scan_radius = in.scan_radius();
  if (in.has_detection()) {
    const v1::DetectionModel& d = in.detection();
    if (d.has_victim_intercept()) out->detection.victim_intercept = d.victim_intercept();
    if (d.has_victim_slope()) out->detection.victim_slope = d.victim_slope();
    if (d.has_empty_intercept()) out->detection.empty_intercept = d.empty_intercept();
    if (d.has_empty_slope()) out->detection.empty_slope = d.empty_slope();
  }
  if (in.has_victim_reward()) out->victim_reward = in.victim_reward();
  if (in.has_step_cost()) out->step_cost = in.step_cost();
  if (in.has_motion_cost()) out->motion_cost = in.motion_cost();
  if (in.has_shaping_weight()) out->shaping_weight = in.shaping_weight();
  if (in.has_discount()) out->discount = in.discount();
  if (in.has_max_steps()) out->max_steps = in.max_steps();
  if (in.has_initial_x()) out->initial_pose_mean(0) = in.initial_x();
  if (in.has_initial_y()) out->initial_pose_mean(1) = in.initial_y();
  if (in.has_initial_heading()) out->initial_pose_mean(2) = in.initial_heading();
  if (in.has_initial_x_variance()) out->initial_pose_covariance(0, 0) = in.initial_x_variance();
  if (in.has_initial_y_variance()) out->initial_pose_covariance(1, 1) = in.initial_y_variance();
  if (in.has_initial_heading_variance()) {
    out->initial_pose_covariance(2, 2) = in.initial_heading_variance();
  }
  if (!in.proposal().empty()) {
    absl::StatusOr<PoseProposal> proposal = ParsePoseProposal(in.proposal());
    if (!proposal.ok()) return (path / "proposal").Invalid(proposal.status().message());
    belief->proposal = *proposal;
  }
  if (!in.landmark_filter().empty()) {
    absl::StatusOr<LandmarkFilter> filter = ParseLandmarkFilter(in.landmark_filter());
    if (!filter.ok()) return (path / "landmark_filter").Invalid(filter.status().message());
    belief->landmark_filter = *filter;
  }
  return absl::OkStatus();
}

}  // namespace

const std::string& SearchRescueCodec::model_name() const {
  return SearchRescueScenario::kModelName();
}

const std::string& SearchRescueCodec::description() const {
  static const std::string* const description = new std::string(
      "Indoor search and rescue: map landmarks of uncertain position and scan them for victims");
  return *description;
}

absl::StatusOr<std::shared_ptr<const Scenario>> SearchRescueCodec::FromProto(
    const v1::SessionConfig& config, const FieldPath& path) const {
  SearchRescueOptions options;
  SearchRescueBeliefOptions belief;
  if (absl::Status s = ReadSearchRescue(config.search_rescue(), path, &options, &belief);
      !s.ok()) {
    return s;
  }
  return MakeSearchRescueScenario(std::move(options), belief);
}

v1::SearchRescueScenario SearchRescueToProto(const SearchRescueScenario& scenario) {
  const SearchRescueOptions& in = scenario.options();
  v1::SearchRescueScenario out;
  for (const LandmarkPrior& prior : in.landmarks) {
    v1::SearchRescueLandmark* landmark = out.add_landmarks();
    *landmark->mutable_mean() = PointOf(prior.mean);
    *landmark->mutable_covariance() = MatrixOf(prior.covariance);
    landmark->set_victim_probability(prior.victim_probability);
  }
  out.set_dt(in.dt);
  out.set_speed(in.speed);
  out.set_turn_rate(in.turn_rate);
  out.set_speed_noise_stddev(in.speed_noise_stddev);
  out.set_turn_rate_noise_stddev(in.turn_rate_noise_stddev);
  out.set_process_noise_floor(in.process_noise_floor);
  out.set_sensing_range(in.sensing_range);
  out.set_range_noise_stddev(in.range_noise_stddev);
  out.set_bearing_noise_stddev(in.bearing_noise_stddev);
  out.set_scan_radius(in.scan_radius);
  v1::DetectionModel* detection = out.mutable_detection();
  detection->set_victim_intercept(in.detection.victim_intercept);
  detection->set_victim_slope(in.detection.victim_slope);
  detection->set_empty_intercept(in.detection.empty_intercept);
  detection->set_empty_slope(in.detection.empty_slope);
  out.set_victim_reward(in.victim_reward);
  out.set_step_cost(in.step_cost);
  out.set_motion_cost(in.motion_cost);
  out.set_shaping_weight(in.shaping_weight);
  out.set_discount(in.discount);
  out.set_max_steps(in.max_steps);
  out.set_initial_x(in.initial_pose_mean(0));
  out.set_initial_y(in.initial_pose_mean(1));
  out.set_initial_heading(in.initial_pose_mean(2));
  out.set_initial_x_variance(in.initial_pose_covariance(0, 0));
  out.set_initial_y_variance(in.initial_pose_covariance(1, 1));
  out.set_initial_heading_variance(in.initial_pose_covariance(2, 2));
  out.set_proposal(PoseProposalName(scenario.belief().proposal));
  out.set_landmark_filter(LandmarkFilterName(scenario.belief().landmark_filter));
  return out;
}

void SearchRescueCodec::ToProto(const Scenario& scenario, v1::SessionConfig* out) const {
  const SearchRescueScenario* search_rescue = SearchRescueScenarioOf(scenario);
  *out->mutable_search_rescue() =
      SearchRescueToProto(search_rescue != nullptr ? *search_rescue : SearchRescueScenario({}));
}

SearchRescueObservation LandmarkObservationFromProto(const v1::LandmarkObservation& in) {
  SearchRescueObservation out;
  for (const v1::LandmarkObservation::Reading& reading : in.readings()) {
    out.readings.push_back({reading.landmark(), reading.range(), reading.bearing()});
  }
  for (const v1::LandmarkObservation::Detection& detection : in.detections()) {
    out.detections.push_back({detection.landmark(), detection.detected()});
  }
  return out;
}

absl::StatusOr<std::vector<double>> FlattenCheckedObservation(
    const SearchRescueScenario& scenario, int action, const SearchRescueObservation& observation,
    const FieldPath& path) {
  absl::StatusOr<SearchRescueModel> model = SearchRescueModel::Create(scenario.options());
  if (!model.ok()) return model.status();
  if (absl::Status status = model->CheckObservation(action, observation); !status.ok()) {
    // The model names readings[i] / detections[j] in the client's order.
    return absl::InvalidArgumentError(absl::StrCat(path.str(), ".", status.message()));
  }
  return FlattenObservation(observation, model->num_landmarks());
}

}  // namespace rbplan::server
