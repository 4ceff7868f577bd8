#include "core/models/search_rescue/search_rescue_steppers.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/math/angles.h"
#include "core/planners/expected_transition.h"

namespace rbplan {
namespace sar_internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Landmarks whose mean lies beyond the scan radius by more than this many
// standard deviations (of the covariance's largest axis) are out of reach
// of this scan: P(in radius) < 1e-4.
constexpr double kReachSigmas = 4.0;

int RandomAction(const SearchRescueModel& model, Rng& rng) {
  return static_cast<int>(rng.UniformInt(static_cast<uint64_t>(model.num_actions())));
}

double LargestStddev(const Eigen::Matrix2d& covariance) {
  const double half_trace = 0.5 * (covariance(0, 0) + covariance(1, 1));
  const double det = covariance(0, 0) * covariance(1, 1) - covariance(0, 1) * covariance(1, 0);
  return std::sqrt(std::max(half_trace + std::sqrt(std::max(half_trace * half_trace - det, 0.0)),
                            0.0));
}

// A reading of `landmark` from `pose` drawn from its predictive
// distribution N(h(pose, μ), H Σ Hᵀ + R), into o's slots for landmark n.
// Not the certainty-equivalent ẑ = h(pose, μ): a reading at ẑ always
// confirms the mean, so the planner would expect every reading to put a
// landmark where its mean is — inside the scan radius when the mean is —
// and delay scans for the certainty a reading seems to bring (the
// expected P(in radius) after a real reading is the one before it).
void SampleReading(const SearchRescueModel& model, const Eigen::Vector3d& pose,
                   const LandmarkGaussian& landmark, Rng& rng, int n, ObservationVector* o) {
  const Eigen::Vector2d predicted = SearchRescueModel::Measure(pose, landmark.mean);
  const Eigen::Matrix2d h = SearchRescueModel::MeasurementJacobianLandmark(pose, landmark.mean);
  const Eigen::Matrix2d s =
      h * landmark.covariance * h.transpose() + model.reading_noise_covariance();
  const double z0 = rng.Normal();
  const double z1 = rng.Normal();
  const Eigen::Vector2d reading = predicted + SarCholesky2(0.5 * (s + s.transpose())) *
                                                  Eigen::Vector2d(z0, z1);
  (*o)(3 * n) = reading(0);
  (*o)(3 * n + 1) = WrapAngle(reading(1));
}

}  // namespace

double SarStateRollout(const SearchRescueModel& model, SarStateParticle state, int depth,
                       const SarLeafSettings& settings, Rng& rng) {
  double value = 0.0;
  double weight = 1.0;
  double discount_at_depth = std::pow(settings.discount, depth);
  for (int step = 0; step < settings.max_steps; ++step) {
    if (discount_at_depth < settings.epsilon) break;  // lines 13–14
    const int action = settings.policy == RolloutPolicyKind::kRandom
                           ? RandomAction(model, rng)
                           : SarGreedyAction(model, state);
    const SarStateStep outcome = StepSarState(model, action, rng, &state);
    value += weight * outcome.reward;
    if (outcome.terminal) break;
    weight *= settings.discount;
    discount_at_depth *= settings.discount;
  }
  return value;
}

SarRbStepper::Generated SarRbStepper::Generate(const Particle& particle, int action, Rng& rng) {
  const SearchRescueModel& model = *model_;
  const SearchRescueOptions& options = model.options();
  Generated generated;
  Entry& entry = generated.entry;
  entry.predicted = particle;
  SarRbParticle& next = entry.predicted;
  // s'^π ~ p(· | s^π, a) (Algorithm 1, line 2); the map is static.
  next.pose = model.SampleMotion(particle.pose, action, rng);
  const Eigen::Vector2d position = next.pose.head<2>();
  const int count = particle.num_landmarks;
  ObservationVector& o = generated.observation;
  o = ObservationVector::Constant(3 * count, kNaN);
  // The episode runs while a victim is left unvisited: P(running) =
  // 1 − Π_unvisited (1 − p_n). The step's costs and shaping are paid only
  // then; a victim's reward needs no such factor (a victim found means the
  // episode was running). So the end of the episode is integrated exactly
  // without a terminal probability on the step: a continuation < 1 would
  // discount the future's victims by the chance the episode ends, though
  // they can only be found if it does not — what conditioning on survival
  // would have to repair, and independent Bernoullis cannot represent.
  double none_left = 1.0;
  for (int n = 0; n < count; ++n) {
    if (!particle.visited[n]) none_left *= 1.0 - particle.victim_probabilities[n];
  }
  const double running = 1.0 - none_left;
  double reward =
      -running * (options.step_cost + (action == SearchRescueModel::kScan ? 0.0 : options.motion_cost));
  const FixedQuadratureRule<2>* rule = nullptr;
  // The landmarks this branch's scan reports on; ŝ' keeps the visited flags
  // from before the step, and Update sets them from the node's observation
  // (whose bits say which landmarks its scan reported on).
  std::array<char, kSarCapacity> scanned{};
  for (int n = 0; n < count; ++n) {
    const LandmarkGaussian& landmark = particle.landmarks[n];
    const double mean_distance = (landmark.mean - position).norm();
    if (mean_distance <= options.sensing_range) SampleReading(model, next.pose, landmark, rng, n, &o);
    if (action != SearchRescueModel::kScan || particle.visited[n]) continue;
    double in_radius = 0.0;
    if (mean_distance <= options.scan_radius + kReachSigmas * LargestStddev(landmark.covariance)) {
      if (rule == nullptr) rule = &simulate_rule_.Draw(rng);
      const Eigen::Matrix2d factor = SarCholesky2(landmark.covariance);
      const double radius_squared = options.scan_radius * options.scan_radius;
      for (int k = 0; k < rule->size(); ++k) {
        const Eigen::Vector2d point = landmark.mean + factor * rule->points.col(k);
        if ((point - position).squaredNorm() <= radius_squared) in_radius += rule->weights(k);
      }
      // A rule with negative weights may leave [0, 1]: a probability must not.
      in_radius = std::clamp(in_radius, 0.0, 1.0);
    }
    const double p = particle.victim_probabilities[n];
    reward += options.victim_reward * p * in_radius;
    // Which landmarks this branch scanned: drawn with their probability.
    if (in_radius > 0.0 && rng.Uniform() < in_radius) {
      scanned[n] = 1;
      const DistanceMoments distance = LandmarkDistance(next.pose, landmark);
      const double seen = p * model.ExpectedDetectionProbability(true, distance.mean,
                                                                 distance.variance) +
                          (1.0 - p) * model.ExpectedDetectionProbability(false, distance.mean,
                                                                         distance.variance);
      o(3 * n + 2) = rng.Uniform() < seen ? 1.0 : 0.0;
      // A scanned landmark is read in the same step (the scan radius is
      // within the sensing range).
      if (std::isnan(o(3 * n))) SampleReading(model, next.pose, landmark, rng, n, &o);
    }
  }
  // The shaping toward the nearest unvisited landmark (by its mean), with
  // E|l − p| over its Gaussian.
  int nearest = -1;
  double nearest_distance = std::numeric_limits<double>::infinity();
  for (int n = 0; n < count; ++n) {
    if (particle.visited[n] || scanned[n]) continue;
    const double d = (particle.landmarks[n].mean - position).norm();
    if (d < nearest_distance) {
      nearest_distance = d;
      nearest = n;
    }
  }
  if (nearest >= 0 && options.shaping_weight > 0.0) {
    if (rule == nullptr) rule = &simulate_rule_.Draw(rng);
    const LandmarkGaussian& landmark = particle.landmarks[nearest];
    const Eigen::Matrix2d factor = SarCholesky2(landmark.covariance);
    double expected_distance = 0.0;
    for (int k = 0; k < rule->size(); ++k) {
      expected_distance +=
          rule->weights(k) * (landmark.mean + factor * rule->points.col(k) - position).norm();
    }
    reward -= running * options.shaping_weight * std::max(expected_distance, 0.0);
  }
  entry.reward = reward;
  entry.continuation = 1.0;
  entry.action = action;
  return generated;
}

double SarRbStepper::LogWeight(const ObservationVector& observation, const Entry& entry) const {
  const SearchRescueModel& model = *model_;
  const SarRbParticle& next = entry.predicted;
  const SearchRescueOptions& options = model.options();
  double log_weight = 0.0;
  for (int n = 0; n < next.num_landmarks; ++n) {
    const LandmarkGaussian& landmark = next.landmarks[n];
    const DistanceMoments reach = LandmarkDistance(next.pose, landmark);
    log_weight += model.LogReportProbability(options.sensing_range, SarHasReading(observation, n),
                                             reach.mean, reach.variance);
    if (entry.action == SearchRescueModel::kScan && !next.visited[n]) {
      log_weight += model.LogReportProbability(
          options.scan_radius, SarHasDetection(observation, n), reach.mean, reach.variance);
    }
    if (SarHasReading(observation, n)) {
      const Eigen::Vector2d predicted = SearchRescueModel::Measure(next.pose, landmark.mean);
      const Eigen::Matrix2d h = SearchRescueModel::MeasurementJacobianLandmark(next.pose, landmark.mean);
      Eigen::Matrix2d s = h * landmark.covariance * h.transpose() + model.reading_noise_covariance();
      s = 0.5 * (s + s.transpose()).eval();
      const Eigen::Vector2d innovation(observation(3 * n) - predicted(0),
                                       WrapAngle(observation(3 * n + 1) - predicted(1)));
      log_weight += GaussianLogDensity2(innovation, s);
    }
    if (SarHasDetection(observation, n)) {
      const double p = next.victim_probabilities[n];
      const double seen =
          p * model.ExpectedDetectionProbability(true, reach.mean, reach.variance) +
          (1.0 - p) * model.ExpectedDetectionProbability(false, reach.mean, reach.variance);
      log_weight += std::log(observation(3 * n + 2) == 1.0 ? seen : 1.0 - seen);
    }
  }
  return log_weight;
}

SarRbStepper::Particle SarRbStepper::Update(const Entry& entry,
                                            const ObservationVector& observation, bool) const {
  const SearchRescueModel& model = *model_;
  SarRbParticle next = entry.predicted;
  for (int n = 0; n < next.num_landmarks; ++n) {
    if (SarHasReading(observation, n)) {
      EkfLandmarkUpdate(model, next.pose,
                        Eigen::Vector2d(observation(3 * n), observation(3 * n + 1)),
                        &next.landmarks[n]);
    }
    // The node's observation says which landmarks its scan reported on.
    if (SarHasDetection(observation, n)) {
      BernoulliDetectionUpdate(model, next.pose, next.landmarks[n], observation(3 * n + 2) == 1.0,
                               &next.victim_probabilities[n]);
      next.visited[n] = 1;
    }
  }
  return next;
}

double SarRbStepper::LeafValue(const Entry& entry, const ObservationVector& observation, int depth,
                               Rng& rng) {
  if (leaf_.leaf == LeafValueKind::kZero) return 0.0;
  return ParticleLeafValue(Update(entry, observation, true), depth, rng);
}

double SarRbStepper::ParticleLeafValue(const Particle& particle, int depth, Rng& rng) {
  switch (leaf_.leaf) {
    case LeafValueKind::kZero:
      return 0.0;
    case LeafValueKind::kHeuristic:
      return SarHeuristicValue(*model_, particle, leaf_.epsilon);
    case LeafValueKind::kRollout:
      break;
  }
  // A rollout on a full state drawn from the particle.
  return SarStateRollout(*model_, SampleSarState(particle, rng), depth, leaf_, rng);
}

SarStateStepper::Generated SarStateStepper::Generate(const Particle& state, int action,
                                                     Rng& rng) const {
  Generated generated;
  generated.entry.next = state;
  const SarStateStep step = StepSarState(*model_, action, rng, &generated.entry.next);
  generated.entry.reward = step.reward;
  generated.entry.continuation = step.terminal ? 0.0 : 1.0;
  generated.entry.action = action;
  generated.observation = SampleSarObservation(*model_, generated.entry.next, action, rng);
  return generated;
}

double SarStateStepper::LeafValue(const Entry& entry, const ObservationVector&, int depth,
                                  Rng& rng) {
  return ParticleLeafValue(entry.next, depth, rng);
}

double SarStateStepper::ParticleLeafValue(const Particle& state, int depth, Rng& rng) {
  switch (leaf_.leaf) {
    case LeafValueKind::kZero:
      return 0.0;
    case LeafValueKind::kHeuristic:
      return SarHeuristicValue(*model_, state, leaf_.epsilon);
    case LeafValueKind::kRollout:
      break;
  }
  return SarStateRollout(*model_, state, depth, leaf_, rng);
}

}  // namespace sar_internal
}  // namespace rbplan
