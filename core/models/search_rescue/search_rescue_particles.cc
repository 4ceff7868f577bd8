#include "core/models/search_rescue/search_rescue_particles.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/math/angles.h"
#include "core/math/gaussian.h"

namespace rbplan {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

Eigen::Matrix2d SarCholesky2(const Eigen::Matrix2d& covariance) {
  const double a = std::sqrt(std::max(covariance(0, 0), 1e-300));
  const double b = covariance(1, 0) / a;
  const double c = std::sqrt(std::max(covariance(1, 1) - b * b, 0.0));
  Eigen::Matrix2d factor;
  factor << a, 0.0, b, c;
  return factor;
}

SarStateParticle SampleSarState(const SarRbParticle& particle, Rng& rng) {
  SarStateParticle state;
  state.pose = particle.pose;
  state.num_landmarks = particle.num_landmarks;
  for (int n = 0; n < particle.num_landmarks; ++n) {
    const LandmarkGaussian& landmark = particle.landmarks[n];
    const double z0 = rng.Normal();
    const double z1 = rng.Normal();
    state.landmarks[n] = landmark.mean + SarCholesky2(landmark.covariance) * Eigen::Vector2d(z0, z1);
    state.victims[n] = rng.Uniform() < particle.victim_probabilities[n] ? 1 : 0;
    state.visited[n] = particle.visited[n];
  }
  return state;
}

ObservationVector SarObservationVector(const SearchRescueObservation& observation,
                                       int num_landmarks) {
  ObservationVector o = ObservationVector::Constant(3 * num_landmarks, kNaN);
  for (const LandmarkReading& reading : observation.readings) {
    o(3 * reading.landmark) = reading.range;
    o(3 * reading.landmark + 1) = reading.bearing;
  }
  for (const ScanDetection& detection : observation.detections) {
    o(3 * detection.landmark + 2) = detection.detected ? 1.0 : 0.0;
  }
  return o;
}

SarStateStep StepSarState(const SearchRescueModel& model, int action, Rng& rng,
                          SarStateParticle* state) {
  const SearchRescueOptions& options = model.options();
  state->pose = model.SampleMotion(state->pose, action, rng);
  SarStateStep step;
  step.reward = -options.step_cost - (action == SearchRescueModel::kScan ? 0.0 : options.motion_cost);
  double nearest = std::numeric_limits<double>::infinity();
  bool victims_left = false;
  for (int n = 0; n < state->num_landmarks; ++n) {
    if (action == SearchRescueModel::kScan && !state->visited[n] &&
        model.InScanRadius(state->pose, state->landmarks[n])) {
      state->visited[n] = 1;
      if (state->victims[n]) step.reward += options.victim_reward;
    }
    if (!state->visited[n]) {
      nearest = std::min(nearest, (state->landmarks[n] - state->pose.head<2>()).norm());
      if (state->victims[n]) victims_left = true;
    }
  }
  if (std::isfinite(nearest)) step.reward -= options.shaping_weight * nearest;
  step.terminal = action == SearchRescueModel::kScan && !victims_left;
  return step;
}

ObservationVector SampleSarObservation(const SearchRescueModel& model,
                                       const SarStateParticle& next, int action, Rng& rng) {
  const SearchRescueOptions& options = model.options();
  ObservationVector o = ObservationVector::Constant(3 * next.num_landmarks, kNaN);
  for (int n = 0; n < next.num_landmarks; ++n) {
    if (!model.InSensingRange(next.pose, next.landmarks[n])) continue;
    const Eigen::Vector2d h = SearchRescueModel::Measure(next.pose, next.landmarks[n]);
    o(3 * n) = h(0) + options.range_noise_stddev * rng.Normal();
    o(3 * n + 1) = WrapAngle(h(1) + options.bearing_noise_stddev * rng.Normal());
  }
  if (action == SearchRescueModel::kScan) {
    for (int n = 0; n < next.num_landmarks; ++n) {
      if (!model.InScanRadius(next.pose, next.landmarks[n])) continue;
      const double distance = (next.landmarks[n] - next.pose.head<2>()).norm();
      o(3 * n + 2) = rng.Uniform() < model.DetectionProbability(next.victims[n] != 0, distance)
                         ? 1.0
                         : 0.0;
    }
  }
  return o;
}

double SarStateObservationLogLikelihood(const SearchRescueModel& model, int action,
                                        const ObservationVector& o, const SarStateParticle& next) {
  double log_likelihood = 0.0;
  for (int n = 0; n < next.num_landmarks; ++n) {
    log_likelihood += model.LandmarkReportLogLikelihood(next.pose, next.landmarks[n],
                                                        next.victims[n] != 0, action,
                                                        o.data() + 3 * n);
  }
  return log_likelihood;
}

int SarGreedyAction(const SearchRescueModel& model, const SarRbParticle& particle) {
  std::array<Eigen::Vector2d, kSarCapacity> means;
  for (int n = 0; n < particle.num_landmarks; ++n) means[n] = particle.landmarks[n].mean;
  return model.GreedyAction(particle.pose,
                            absl::MakeConstSpan(means.data(), particle.num_landmarks),
                            absl::MakeConstSpan(particle.visited.data(), particle.num_landmarks));
}

int SarGreedyAction(const SearchRescueModel& model, const SarStateParticle& state) {
  return model.GreedyAction(state.pose,
                            absl::MakeConstSpan(state.landmarks.data(), state.num_landmarks),
                            absl::MakeConstSpan(state.visited.data(), state.num_landmarks));
}

double SarHeuristicValue(const SearchRescueModel& model, const Eigen::Vector3d& pose,
                         absl::Span<const Eigen::Vector2d> landmarks,
                         absl::Span<const Eigen::Matrix2d> covariances,
                         absl::Span<const double> victim_probabilities,
                         absl::Span<const char> visited, double epsilon) {
  const SearchRescueOptions& options = model.options();
  const double gamma = options.discount;
  // Σ_{τ=t0}^{t1−1} γ^τ.
  const auto discounted_steps = [gamma](double t0, double t1) {
    if (gamma >= 1.0) return t1 - t0;
    return (std::pow(gamma, t0) - std::pow(gamma, t1)) / (1.0 - gamma);
  };
  const double step_length = options.speed * options.dt;
  const double turn_step = options.turn_rate * options.dt;
  const double radius = options.scan_radius;
  const double greedy_reach = SearchRescueModel::kGreedyScanShare * radius;
  constexpr double kCoverageSigmas = 1.645;  // Φ(1.645) = 0.95
  std::array<char, kSarCapacity> done{};
  for (size_t n = 0; n < visited.size(); ++n) done[n] = visited[n];
  Eigen::Vector2d at = pose.head<2>();
  double heading = pose(2);
  double t = 0.0;
  double value = 0.0;
  for (size_t visits = 0; visits < landmarks.size(); ++visits) {
    int next = -1;
    double best = std::numeric_limits<double>::infinity();
    for (size_t n = 0; n < landmarks.size(); ++n) {
      if (done[n]) continue;
      const double d = (landmarks[n] - at).norm();
      if (d < best) {
        best = d;
        next = static_cast<int>(n);
      }
    }
    if (next < 0) break;
    const Eigen::Vector2d offset = landmarks[next] - at;
    double reach = greedy_reach;
    double covered = 1.0;
    if (!covariances.empty() && best > 1e-9) {
      const Eigen::Vector2d direction = offset / best;
      const double sigma = std::sqrt(std::max(direction.dot(covariances[next] * direction), 0.0));
      if (sigma > 0.0) {
        reach = std::clamp(radius - kCoverageSigmas * sigma, 0.0, greedy_reach);
        covered = StandardNormalCdf((radius - std::min(reach, best)) / sigma);
      }
    }
    const double turn = std::abs(WrapAngle(std::atan2(offset(1), offset(0)) - heading));
    const double travel = std::max(0.0, best - reach);
    const double turns = travel > 0.0 ? std::ceil(turn / turn_step - 0.5) : 0.0;
    const double drives = std::ceil(travel / step_length);
    const double moves = turns + drives;
    // Costs only while a victim is left unvisited (the episode runs).
    double none_left = 1.0;
    for (size_t n = 0; n < landmarks.size(); ++n) {
      if (!done[n]) none_left *= 1.0 - victim_probabilities[n];
    }
    const double running = 1.0 - none_left;
    value -= running * (options.step_cost + options.motion_cost) * discounted_steps(t, t + moves);
    t += moves;
    // The scan.
    value -= running * options.step_cost * discounted_steps(t, t + 1.0);
    t += 1.0;
    value += std::pow(gamma, t - 1.0) * victim_probabilities[next] * covered *
             options.victim_reward;
    done[next] = 1;
    if (travel > 0.0) {
      at += offset * (travel / best);
      heading = std::atan2(offset(1), offset(0));
    }
    if (std::pow(gamma, t) < epsilon) break;
  }
  return value;
}

double SarHeuristicValue(const SearchRescueModel& model, const SarRbParticle& particle,
                         double epsilon) {
  std::array<Eigen::Vector2d, kSarCapacity> means;
  std::array<Eigen::Matrix2d, kSarCapacity> covariances;
  for (int n = 0; n < particle.num_landmarks; ++n) {
    means[n] = particle.landmarks[n].mean;
    covariances[n] = particle.landmarks[n].covariance;
  }
  const int count = particle.num_landmarks;
  return SarHeuristicValue(model, particle.pose, absl::MakeConstSpan(means.data(), count),
                           absl::MakeConstSpan(covariances.data(), count),
                           absl::MakeConstSpan(particle.victim_probabilities.data(), count),
                           absl::MakeConstSpan(particle.visited.data(), count), epsilon);
}

double SarHeuristicValue(const SearchRescueModel& model, const SarStateParticle& state,
                         double epsilon) {
  std::array<double, kSarCapacity> victims;
  for (int n = 0; n < state.num_landmarks; ++n) victims[n] = state.victims[n] ? 1.0 : 0.0;
  const int count = state.num_landmarks;
  return SarHeuristicValue(model, state.pose, absl::MakeConstSpan(state.landmarks.data(), count),
                           {}, absl::MakeConstSpan(victims.data(), count),
                           absl::MakeConstSpan(state.visited.data(), count), epsilon);
}

}  // namespace rbplan
