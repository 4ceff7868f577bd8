// Belief snapshots (issue 13): an agent restored from a snapshot goes on bit
// for bit as the one it was taken from — the same next beliefs and the same
// plans for the same iteration cap — for both filters and every planner that
// fits them; a snapshot that does not fit is refused and changes nothing.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "core/agent/planning_agent.h"
#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "core/models/localization/localization_scenario.h"

namespace rbplan {
namespace {

// Bit equality (NaN-safe, and −0 ≠ +0): "the same number" is not enough.
bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void ExpectSameBelief(const PlanningAgent& a, const PlanningAgent& b) {
  const FilterSnapshot x = a.Snapshot();
  const FilterSnapshot y = b.Snapshot();
  EXPECT_EQ(x.step, y.step);
  EXPECT_EQ(x.rng.words, y.rng.words);
  EXPECT_EQ(x.rng.has_spare_normal, y.rng.has_spare_normal);
  EXPECT_TRUE(SameBits({x.rng.spare_normal}, {y.rng.spare_normal}));
  EXPECT_TRUE(SameBits(x.sampled, y.sampled));
  EXPECT_TRUE(SameBits(x.means, y.means));
  EXPECT_TRUE(SameBits(x.covariances, y.covariances));
  EXPECT_TRUE(SameBits(x.weights, y.weights));
  EXPECT_TRUE(SameBits(x.log_weights, y.log_weights));
}

void ExpectSamePlan(const PlanningAgent& a, const PlanningAgent& b) {
  PlannerBudget budget;
  budget.max_iterations = 150;
  const absl::StatusOr<PlanResult> x = a.Plan(budget);
  const absl::StatusOr<PlanResult> y = b.Plan(budget);
  ASSERT_TRUE(x.ok()) << x.status();
  ASSERT_TRUE(y.ok()) << y.status();
  EXPECT_EQ(x->best_action, y->best_action);
  EXPECT_TRUE(SameBits({x->best_q}, {y->best_q}));
  EXPECT_EQ(x->iterations, y->iterations);
  EXPECT_EQ(x->tree_nodes, y->tree_nodes);
  ASSERT_EQ(x->actions.size(), y->actions.size());
  for (size_t i = 0; i < x->actions.size(); ++i) {
    EXPECT_EQ(x->actions[i].visits, y->actions[i].visits);
    EXPECT_TRUE(SameBits({x->actions[i].q}, {y->actions[i].q}));
  }
}

struct Case {
  FilterKind filter;
  PlannerAlgorithm planner;
};

class AgentSnapshotTest : public ::testing::TestWithParam<Case> {
 protected:
  AgentConfig Config() const {
    AgentConfig config;
    config.filter = GetParam().filter;
    config.planner.algorithm = GetParam().planner;
    config.rbpf.num_particles = 60;
    config.sirpf.num_particles = 300;
    config.seed = 77;
    return config;
  }
};

// A true world drives the original for 6 steps (some with resampling, with
// the SIRPF's regularization jitter drawing from the generator); then a copy
// is restored from its snapshot and both take the same 6 more steps, planning
// at every step: beliefs and plans agree to the bit all along.
TEST_P(AgentSnapshotTest, ARestoredAgentGoesOnBitForBit) {
  const AgentConfig config = Config();
  auto rules = std::make_shared<QuadratureRuleCache>();
  absl::StatusOr<std::unique_ptr<PlanningAgent>> original = PlanningAgent::Create(config, rules);
  ASSERT_TRUE(original.ok()) << original.status();
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(*LocalizationOptionsOf(config));
  ASSERT_TRUE(model.ok());
  Rng world(5);
  LocalizationModel::State truth = model->SampleInitialState(world);
  auto step = [&](int action) {
    truth = model->SampleTransition(truth, action, world);
    const ObservationVector z = model->SampleObservation(truth, world);
    return std::vector<double>(z.data(), z.data() + z.size());
  };
  bool resampled = false;
  for (int t = 0; t < 6; ++t) {
    absl::StatusOr<FilterStepReport> report = (*original)->UpdateBelief(t % 3, step(t % 3));
    ASSERT_TRUE(report.ok()) << report.status();
    resampled |= report->resampled;
  }

  absl::StatusOr<std::unique_ptr<PlanningAgent>> restored =
      PlanningAgent::Restore(config, rules, (*original)->Snapshot());
  ASSERT_TRUE(restored.ok()) << restored.status();
  ExpectSameBelief(**original, **restored);
  ExpectSamePlan(**original, **restored);
  for (int t = 0; t < 6; ++t) {
    const int action = (t + 1) % 3;
    const std::vector<double> observation = step(action);
    absl::StatusOr<FilterStepReport> a = (*original)->UpdateBelief(action, observation);
    absl::StatusOr<FilterStepReport> b = (*restored)->UpdateBelief(action, observation);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->resampled, b->resampled);
    EXPECT_TRUE(SameBits({a->log_marginal_likelihood}, {b->log_marginal_likelihood}));
    resampled |= a->resampled;
    ExpectSameBelief(**original, **restored);
    ExpectSamePlan(**original, **restored);
  }
  // The steps exercised the generator's use in resampling.
  EXPECT_TRUE(resampled);
  // And a fresh agent of the same config is not the same: the comparison
  // can tell beliefs apart.
  absl::StatusOr<std::unique_ptr<PlanningAgent>> fresh = PlanningAgent::Create(config, rules);
  ASSERT_TRUE(fresh.ok());
  EXPECT_FALSE(SameBits((*fresh)->Snapshot().sampled, (*original)->Snapshot().sampled));
}

INSTANTIATE_TEST_SUITE_P(
    EveryFilterAndPlanner, AgentSnapshotTest,
    ::testing::Values(Case{FilterKind::kRbpf, PlannerAlgorithm::kRbPomcpow},
                      Case{FilterKind::kRbpf, PlannerAlgorithm::kPomcpow},
                      Case{FilterKind::kRbpf, PlannerAlgorithm::kPomcpowRbSampled},
                      Case{FilterKind::kRbpf, PlannerAlgorithm::kRbPomcp},
                      Case{FilterKind::kRbpf, PlannerAlgorithm::kPomcp},
                      Case{FilterKind::kSirpf, PlannerAlgorithm::kPomcpow},
                      Case{FilterKind::kSirpf, PlannerAlgorithm::kPomcp}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
      std::string name = FilterKindName(param_info.param.filter) + "_" +
                         PlannerAlgorithmName(param_info.param.planner);
      for (char& c : name) {
        if (c == '-') c = '_';
      }
      return name;
    });

// A snapshot that does not fit the config is refused with the field named.
TEST(AgentSnapshotRefusalTest, SnapshotsThatDoNotFitAreRefused) {
  for (FilterKind kind : {FilterKind::kRbpf, FilterKind::kSirpf}) {
    SCOPED_TRACE(FilterKindName(kind));
    AgentConfig config;
    config.filter = kind;
    config.planner.algorithm = PlannerAlgorithm::kPomcpow;
    config.rbpf.num_particles = 20;
    config.sirpf.num_particles = 20;
    auto rules = std::make_shared<QuadratureRuleCache>();
    absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = PlanningAgent::Create(config, rules);
    ASSERT_TRUE(agent.ok());
    const FilterSnapshot good = (*agent)->Snapshot();
    ASSERT_TRUE(PlanningAgent::Restore(config, rules, good).ok());

    auto expect_refused = [&](FilterSnapshot bad, const std::string& field) {
      absl::StatusOr<std::unique_ptr<PlanningAgent>> restored =
          PlanningAgent::Restore(config, rules, bad);
      ASSERT_FALSE(restored.ok()) << field;
      EXPECT_EQ(restored.status().code(), absl::StatusCode::kInvalidArgument);
      EXPECT_NE(restored.status().message().find(field), std::string::npos)
          << restored.status().message();
    };
    FilterSnapshot bad = good;
    bad.sampled.pop_back();  // truncated
    expect_refused(bad, "snapshot.filter.sampled");
    bad = good;
    bad.weights.push_back(0.0);
    expect_refused(bad, "snapshot.filter.weights");
    bad = good;
    bad.sampled[3] = std::numeric_limits<double>::quiet_NaN();
    expect_refused(bad, "snapshot.filter.sampled[3]");
    bad = good;
    bad.weights[0] += 0.5;
    expect_refused(bad, "snapshot.filter.weights");
    bad = good;
    bad.log_weights[1] = std::numeric_limits<double>::quiet_NaN();
    expect_refused(bad, "snapshot.filter.log_weights[1]");
    bad = good;
    bad.rng.words = {0, 0, 0, 0};
    expect_refused(bad, "snapshot.filter.rng");
    bad = good;
    bad.step = -1;
    expect_refused(bad, "snapshot.filter.step");
    if (kind == FilterKind::kRbpf) {
      bad = good;
      bad.covariances.resize(bad.covariances.size() + 4, 0.0);
      expect_refused(bad, "snapshot.filter.covariances");
    } else {
      bad = good;
      bad.means = {1.0};  // a SIRPF particle has no Gaussian part
      expect_refused(bad, "snapshot.filter.means");
    }
    // Another particle count than the config's.
    AgentConfig bigger = config;
    bigger.rbpf.num_particles = 21;
    bigger.sirpf.num_particles = 21;
    absl::StatusOr<std::unique_ptr<PlanningAgent>> mismatch =
        PlanningAgent::Restore(bigger, rules, good);
    EXPECT_EQ(mismatch.status().code(), absl::StatusCode::kInvalidArgument);
  }
}

}  // namespace
}  // namespace rbplan
