// The search-and-rescue planners: RB-POMCPOW's expected step against Monte
// Carlo over the states its particle stands for, plans that scan where a
// victim is likely and head for the rooms otherwise, closed-loop returns
// against the greedy searcher, and the agent behind the model seam
// (observations, snapshots, refusals).

#include "core/models/search_rescue/search_rescue_planner.h"

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/agent/planning_agent.h"
#include "core/models/search_rescue/search_rescue_particles.h"
#include "core/models/search_rescue/search_rescue_scenario.h"
#include "core/models/search_rescue/search_rescue_steppers.h"

namespace rbplan {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SearchRescueOptions TwoRooms() {
  SearchRescueOptions options;
  options.landmarks = {{Eigen::Vector2d(0.8, 0.3), 0.05 * Eigen::Matrix2d::Identity(), 0.6},
                       {Eigen::Vector2d(6.0, -2.0), 0.5 * Eigen::Matrix2d::Identity(), 0.3}};
  options.max_steps = 40;
  return options;
}

SarRbParticle ParticleAtStart(const SearchRescueOptions& options) {
  SarRbParticle particle;
  particle.pose = Eigen::Vector3d(0.0, 0.0, 0.0);
  particle.num_landmarks = static_cast<int>(options.landmarks.size());
  for (int n = 0; n < particle.num_landmarks; ++n) {
    particle.landmarks[n] = {options.landmarks[n].mean, options.landmarks[n].covariance};
    particle.victim_probabilities[n] = options.landmarks[n].victim_probability;
  }
  return particle;
}

TEST(SearchRescueStepperTest, ExpectedScanMatchesMonteCarloOverTheParticlesStates) {
  // A scan does not move the robot: r̂ of the RB step must be the average of
  // the sampled step over states drawn from the particle (landmarks from
  // their Gaussians, victims from their probabilities), a world whose
  // victims are all found (none left) counting nothing — its episode has
  // ended. The RB step integrates with a Monte Carlo rule of 400,000
  // points here, so both sides are unbiased and the tolerance is their
  // standard errors.
  const SearchRescueOptions options = TwoRooms();
  const SearchRescueModel model = *SearchRescueModel::Create(options);
  SarRbParticle particle = ParticleAtStart(options);
  particle.landmarks[0].covariance = 0.5 * Eigen::Matrix2d::Identity();  // P(in radius) ≈ 0.9
  QuadratureRuleCache cache;
  sar_internal::SarRbStepper stepper(
      &model, *QuadratureSource<2>::Create({QuadratureKind::kMonteCarlo, 400000}, cache),
      sar_internal::SarLeafSettings());
  Rng rng(3);
  const auto generated = stepper.Generate(particle, SearchRescueModel::kScan, rng);
  EXPECT_EQ(generated.entry.continuation, 1.0);

  constexpr int kSamples = 400000;
  double reward_sum = 0.0;
  double reward_sq = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    SarStateParticle state = SampleSarState(particle, rng);
    bool running = false;
    for (int n = 0; n < state.num_landmarks; ++n) running |= state.victims[n] && !state.visited[n];
    const SarStateStep step = StepSarState(model, SearchRescueModel::kScan, rng, &state);
    const double reward = running ? step.reward : 0.0;
    reward_sum += reward;
    reward_sq += reward * reward;
  }
  const double mean = reward_sum / kSamples;
  const double se = std::sqrt((reward_sq / kSamples - mean * mean) / kSamples);
  // The RB side's error: R0 × p × the in-radius share's s.e., about as large.
  EXPECT_NEAR(generated.entry.reward, mean, 6.0 * se);
}

TEST(SearchRescueStepperTest, LogWeightIsTheReadingsMarginalDensity) {
  // With the landmark's Gaussian integrated out, a reading's weight is
  // N(o; h(μ), H Σ Hᵀ + R); Monte Carlo over the landmark's positions gives
  // E[N(o; h(l), R)], the same to first order: for a narrow landmark prior
  // they agree to 2 %. Both landmarks are read, well inside the sensing
  // range: a landmark in range but not read would be an observation of
  // (nearly) zero probability (the model test's ReportLikelihoodSeesWhatWasNotReported).
  SearchRescueOptions options = TwoRooms();
  options.landmarks[0].covariance = 0.01 * Eigen::Matrix2d::Identity();
  options.landmarks[1].mean = Eigen::Vector2d(4.0, -2.0);
  options.landmarks[1].covariance = 0.01 * Eigen::Matrix2d::Identity();
  const SearchRescueModel model = *SearchRescueModel::Create(options);
  SarRbParticle particle = ParticleAtStart(options);
  QuadratureRuleCache cache;
  sar_internal::SarRbStepper stepper(
      &model, *QuadratureSource<2>::Create({QuadratureKind::kGaussHermite, 3}, cache),
      sar_internal::SarLeafSettings());
  sar_internal::SarRbStepper::Entry entry;
  entry.predicted = particle;
  ObservationVector o = ObservationVector::Constant(6, kNaN);
  const Eigen::Vector2d h0 = SearchRescueModel::Measure(particle.pose, particle.landmarks[0].mean);
  o(0) = h0(0) - 0.05;
  o(1) = h0(1) + 0.02;
  const Eigen::Vector2d h = SearchRescueModel::Measure(particle.pose, particle.landmarks[1].mean);
  o(3) = h(0) + 0.15;
  o(4) = h(1) - 0.03;
  const double weight = std::exp(stepper.LogWeight(o, entry));
  Rng rng(5);
  double sum = 0.0;
  constexpr int kSamples = 400000;
  for (int i = 0; i < kSamples; ++i) {
    SarStateParticle state = SampleSarState(particle, rng);
    sum += std::exp(
        SarStateObservationLogLikelihood(model, SearchRescueModel::kForward, o, state));
  }
  EXPECT_NEAR(weight, sum / kSamples, 0.02 * weight);
}

AgentConfig SearchRescueConfig(const SearchRescueOptions& options, PlannerAlgorithm algorithm,
                               FilterKind filter, uint64_t seed) {
  AgentConfig config;
  config.scenario = MakeSearchRescueScenario(options);
  config.filter = filter;
  config.rbpf.num_particles = 50;
  config.sirpf.num_particles = 2000;
  config.planner.algorithm = algorithm;
  config.seed = seed;
  return config;
}

PlannerBudget Iterations(int64_t n) {
  PlannerBudget budget;
  budget.max_iterations = n;
  return budget;
}

TEST(SearchRescuePlannerTest, ScansAtALikelyVictimAndHeadsForTheRoomsOtherwise) {
  const auto cache = std::make_shared<QuadratureRuleCache>();
  for (PlannerAlgorithm algorithm : {PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kRbPomcp,
                                     PlannerAlgorithm::kPomcpowRbSampled}) {
    // Landmark 0 is 0.85 m off, known to 0.22 m, p = 0.6: a scan now covers
    // it (worth 60 in expectation); anything else delays it. (Known to
    // 0.55 m at 1.6 m, a step closer first is worth more: the scan would
    // cover it w.p. 0.77, after the step w.p. 0.97.)
    std::unique_ptr<PlanningAgent> agent = *PlanningAgent::Create(
        SearchRescueConfig(TwoRooms(), algorithm, FilterKind::kRbpf, 1), cache);
    const absl::StatusOr<PlanResult> plan = agent->Plan(Iterations(2000));
    ASSERT_TRUE(plan.ok()) << plan.status();
    // (POMCPOW over full states drawn from the belief knows, in each, whether
    // the room holds a victim; with the heuristic leaf it may head on for
    // the other room from the states where it does not.)
    if (algorithm != PlannerAlgorithm::kPomcpowRbSampled) {
      EXPECT_EQ(plan->best_action, SearchRescueModel::kScan) << PlannerAlgorithmName(algorithm);
    }
    // Far from both rooms, facing away from them: turning toward them (or
    // backing up) beats scanning nothing.
    SearchRescueOptions far = TwoRooms();
    far.initial_pose_mean = Eigen::Vector3d(-6.0, 0.0, 0.0);
    agent = *PlanningAgent::Create(SearchRescueConfig(far, algorithm, FilterKind::kRbpf, 1), cache);
    const absl::StatusOr<PlanResult> far_plan = agent->Plan(Iterations(2000));
    ASSERT_TRUE(far_plan.ok());
    EXPECT_NE(far_plan->best_action, SearchRescueModel::kScan) << PlannerAlgorithmName(algorithm);
  }
}

TEST(SearchRescuePlannerTest, FullStatePlannersOnTheSirBeliefHeadForTheRooms) {
  // POMCPOW and POMCP over the joint SIR filter's states, far from both
  // rooms: a scan there finds nothing in any state of the belief. Victims
  // are near certain: in a state with none a scan ends the episode, which a
  // full-state planner rightly counts as worth a step when that state is
  // likely (at TwoRooms' priors, 0.28).
  const auto cache = std::make_shared<QuadratureRuleCache>();
  SearchRescueOptions far = TwoRooms();
  far.initial_pose_mean = Eigen::Vector3d(-6.0, 0.0, 0.0);
  for (LandmarkPrior& landmark : far.landmarks) landmark.victim_probability = 0.9;
  for (PlannerAlgorithm algorithm : {PlannerAlgorithm::kPomcpow, PlannerAlgorithm::kPomcp}) {
    auto agent =
        *PlanningAgent::Create(SearchRescueConfig(far, algorithm, FilterKind::kSirpf, 1), cache);
    const absl::StatusOr<PlanResult> plan = agent->Plan(Iterations(2000));
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_EQ(plan->iterations, 2000);
    EXPECT_NE(plan->best_action, SearchRescueModel::kScan) << PlannerAlgorithmName(algorithm);
  }
}

// One episode of `agent` in a world drawn from `world_seed`, its return.
double PlayEpisode(const SearchRescueModel& model, PlanningAgent* agent, uint64_t world_seed,
                   int iterations, bool greedy_on_belief_only) {
  Rng rng(world_seed);
  SearchRescueState state = model.SampleInitialState(rng);
  double total = 0.0;
  double discount = 1.0;
  for (int t = 0; t < model.max_steps(); ++t) {
    int action;
    if (greedy_on_belief_only) {
      const BeliefSummary belief = agent->Summary();
      std::vector<Eigen::Vector2d> means;
      std::vector<char> visited;
      for (const LandmarkBelief& landmark : belief.landmarks) {
        means.push_back(landmark.mean);
        visited.push_back(landmark.visited ? 1 : 0);
      }
      action = model.GreedyAction(belief.mean.head<3>(), means, visited);
    } else {
      action = agent->Plan(Iterations(iterations))->best_action;
    }
    const SearchRescueState next = model.SampleTransition(state, action, rng);
    const SearchRescueModel::Outcome outcome = model.EvaluateStep(state, action, next);
    total += discount * outcome.reward;
    discount *= model.discount();
    const SearchRescueObservation observation = model.SampleObservation(next, action, rng);
    EXPECT_TRUE(agent->UpdateBelief(action, FlattenObservation(observation, model.num_landmarks()))
                    .ok());
    state = next;
    if (outcome.terminal) break;
  }
  return total;
}

TEST(SearchRescuePlannerTest, RbPomcpowBeatsTheGreedySearcherOnPairedWorlds) {
  // Paired worlds: RB-POMCPOW at 300 iterations against the greedy searcher
  // driven by the same belief's means. The greedy searcher visits every
  // room nearest first whatever its victim probability and never scans
  // twice; the planner weighs the detour by p and R0. Its mean paired
  // difference must be positive by two standard errors over 20 worlds.
  const SearchRescueOptions options = TwoRooms();
  const SearchRescueModel model = *SearchRescueModel::Create(options);
  const auto cache = std::make_shared<QuadratureRuleCache>();
  std::vector<double> differences;
  for (uint64_t world = 1; world <= 20; ++world) {
    auto planned = *PlanningAgent::Create(
        SearchRescueConfig(options, PlannerAlgorithm::kRbPomcpow, FilterKind::kRbpf, world), cache);
    auto greedy = *PlanningAgent::Create(
        SearchRescueConfig(options, PlannerAlgorithm::kRbPomcpow, FilterKind::kRbpf, world), cache);
    differences.push_back(PlayEpisode(model, planned.get(), 1000 + world, 300, false) -
                          PlayEpisode(model, greedy.get(), 1000 + world, 0, true));
  }
  double mean = 0.0;
  for (double d : differences) mean += d;
  mean /= differences.size();
  double variance = 0.0;
  for (double d : differences) variance += (d - mean) * (d - mean);
  variance /= differences.size() - 1;
  const double se = std::sqrt(variance / differences.size());
  EXPECT_GT(mean, 2.0 * se) << "mean " << mean << " se " << se;
}

TEST(SearchRescueAgentTest, ObservationsAreCheckedAgainstTheActionAndBadOnesChangeNothing) {
  const auto cache = std::make_shared<QuadratureRuleCache>();
  auto agent = *PlanningAgent::Create(
      SearchRescueConfig(TwoRooms(), PlannerAlgorithm::kRbPomcpow, FilterKind::kRbpf, 2), cache);
  EXPECT_EQ(agent->observation_dim(), 6);
  EXPECT_EQ(agent->state_dim(), 9);
  EXPECT_EQ(agent->action(SearchRescueModel::kScan).name, "scan");
  // A detection bit after a forward move.
  const std::vector<double> bit_after_move = {1.6, 0.3, 1.0, kNaN, kNaN, kNaN};
  const FilterSnapshot before = agent->Snapshot();
  EXPECT_EQ(agent->CheckObservation(SearchRescueModel::kForward, bit_after_move).code(),
            absl::StatusCode::kInvalidArgument);
  const absl::StatusOr<FilterStepReport> refused =
      agent->UpdateBelief(SearchRescueModel::kForward, bit_after_move);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("detections[0]"), std::string::npos)
      << refused.status();
  EXPECT_EQ(agent->Snapshot().sampled, before.sampled);
  EXPECT_EQ(agent->step(), 0);
  // The same after a scan is an observation.
  ASSERT_TRUE(agent->CheckObservation(SearchRescueModel::kScan, bit_after_move).ok());
  ASSERT_TRUE(agent->UpdateBelief(SearchRescueModel::kScan, bit_after_move).ok());
  const BeliefSummary summary = agent->Summary();
  ASSERT_EQ(summary.landmarks.size(), 2u);
  EXPECT_TRUE(summary.landmarks[0].visited);
  EXPECT_FALSE(summary.landmarks[1].visited);
  EXPECT_GT(summary.landmarks[0].victim_probability, 0.6);  // detected
  EXPECT_EQ(summary.mean.size(), 9);
  EXPECT_DOUBLE_EQ(summary.mean(7), summary.landmarks[0].victim_probability);
  const std::vector<ParticleView> particles = agent->Particles();
  ASSERT_EQ(particles.size(), 50u);
  EXPECT_EQ(particles[0].sampled.size(), 3u);
  EXPECT_EQ(particles[0].mean.size(), 6u);
  EXPECT_EQ(particles[0].covariance.size(), 8u);
}

TEST(SearchRescueAgentTest, RestoredAgentGoesOnBitForBitAndPlansTheSame) {
  const SearchRescueOptions options = TwoRooms();
  const SearchRescueModel model = *SearchRescueModel::Create(options);
  const auto cache = std::make_shared<QuadratureRuleCache>();
  for (FilterKind filter : {FilterKind::kRbpf, FilterKind::kSirpf}) {
    const PlannerAlgorithm algorithm =
        filter == FilterKind::kRbpf ? PlannerAlgorithm::kRbPomcpow : PlannerAlgorithm::kPomcpow;
    const AgentConfig config = SearchRescueConfig(options, algorithm, filter, 4);
    auto agent = *PlanningAgent::Create(config, cache);
    Rng rng(8);
    SearchRescueState state = model.SampleInitialState(rng);
    const auto step = [&](PlanningAgent* a, int action, const SearchRescueObservation& o) {
      ASSERT_TRUE(a->UpdateBelief(action, FlattenObservation(o, 2)).ok());
    };
    std::vector<int> actions = {SearchRescueModel::kForward, SearchRescueModel::kScan,
                                SearchRescueModel::kTurnRight, SearchRescueModel::kForward};
    std::vector<SearchRescueObservation> observations;
    for (int action : actions) {
      state = model.SampleTransition(state, action, rng);
      observations.push_back(model.SampleObservation(state, action, rng));
    }
    step(agent.get(), actions[0], observations[0]);
    step(agent.get(), actions[1], observations[1]);
    auto restored = *PlanningAgent::Restore(config, cache, agent->Snapshot());
    for (size_t t = 2; t < actions.size(); ++t) {
      step(agent.get(), actions[t], observations[t]);
      step(restored.get(), actions[t], observations[t]);
    }
    EXPECT_EQ(agent->Snapshot().sampled, restored->Snapshot().sampled);
    EXPECT_EQ(agent->Snapshot().means, restored->Snapshot().means);
    EXPECT_EQ(agent->Snapshot().weights, restored->Snapshot().weights);
    EXPECT_EQ(agent->Plan(Iterations(200))->best_action, restored->Plan(Iterations(200))->best_action);
    EXPECT_EQ(agent->Plan(Iterations(200))->best_q,
              restored->Plan(Iterations(200))->best_q);
  }
}

TEST(SearchRescueAgentTest, PlannersThatDoNotFitAreRefused) {
  const auto cache = std::make_shared<QuadratureRuleCache>();
  for (const auto& [algorithm, filter] :
       {std::pair{PlannerAlgorithm::kRbPomcp, FilterKind::kSirpf},
        std::pair{PlannerAlgorithm::kPomcp, FilterKind::kRbpf},
        std::pair{PlannerAlgorithm::kPomcpow, FilterKind::kRbpf}}) {
    const absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
        PlanningAgent::Create(SearchRescueConfig(TwoRooms(), algorithm, filter, 1), cache);
    ASSERT_FALSE(agent.ok()) << PlannerAlgorithmName(algorithm);
    EXPECT_EQ(agent.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(agent.status().message().find("planner.algorithm"), std::string::npos);
  }
}

}  // namespace
}  // namespace rbplan
