// The compiled-in twins of the light-dark plug-in — LightDarkModel<4> at
// fixed sizes (tests/support/light_dark_model/light_dark_model.h) and
// BoundedLightDarkModel<2, 4> at d = 4, sized at run time
// (dynamic_light_dark_model.h) — are the same model as the plug-in loaded
// from its shared library and seen through BoundedPluginRbModel<2, 4>
// (d = 4): the same seed gives the same numbers from every function of the
// model, the plug-in's own full-state views and the host's composition of
// them from its parts alike, and an RBPF of each over 3 steps gives the same
// particles, and the RB planners the same trees, bit for bit. This is what
// makes bench/plugin_model.cc (the plug-in's cost against each twin) a
// comparison of the same work. And the full-state views' shortcut for a
// diagonal covariance (plugin_rb_model.h) gives Eigen's LDLT and LLT numbers
// to the bit.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <vector>

#include "core/filters/rb_particle_filter.h"
#include "core/math/rng.h"
#include "core/models/plugin/plugin_rb_model.h"
#include "core/planners/planner.h"
#include "core/quadrature/rule_cache.h"
#include "plugins/model_plugin_library.h"
#include "tests/core/plan_comparison.h"
#include "tests/support/light_dark_model/dynamic_light_dark_model.h"
#include "tests/support/light_dark_model/light_dark_model.h"
#include "tests/support/plugin_directory.h"

namespace rbplan {
namespace {

constexpr int kD = 4;
using Plugin = BoundedPluginRbModel<2, 4>;

// The two twins, each with the way to make it.
struct FixedTwin {
  using Model = testing::LightDarkModel<kD>;
  static std::shared_ptr<const Model> Make(const testing::LightDarkOptions& options) {
    return std::make_shared<const Model>(options);
  }
};
struct RuntimeTwin {
  using Model = testing::BoundedLightDarkModel<2, 4>;
  static std::shared_ptr<const Model> Make(const testing::LightDarkOptions& options) {
    return std::make_shared<const Model>(options, kD);
  }
};

// The largest ULP distance between two Eigen objects of the same shape
// (a shape mismatch fails; UlpDistance: tests/core/plan_comparison.h).
template <typename A, typename B>
int64_t MaxUlps(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  EXPECT_EQ(a.rows(), b.rows());
  EXPECT_EQ(a.cols(), b.cols());
  if (a.rows() != b.rows() || a.cols() != b.cols()) return INT64_MAX;
  int64_t worst = 0;
  for (int j = 0; j < a.cols(); ++j) {
    for (int i = 0; i < a.rows(); ++i) worst = std::max(worst, UlpDistance(a(i, j), b(i, j)));
  }
  return worst;
}

template <typename V>
Plugin::PiState PluginPi(const V& v) {
  Plugin::PiState p(1);
  p(0) = v(0);
  return p;
}
template <typename V>
Plugin::AlphaState PluginAlpha(const V& v) {
  Plugin::AlphaState a(v.size());
  for (int i = 0; i < v.size(); ++i) a(i) = v(i);
  return a;
}
template <typename V>
Plugin::State PluginState(const V& s) {
  Plugin::State p(kD);
  for (int i = 0; i < kD; ++i) p(i) = s(i);
  return p;
}

template <typename Kind>
class LightDarkTwinTest : public ::testing::Test {
 protected:
  using Twin = typename Kind::Model;

  static void SetUpTestSuite() {
    directory_ = new testing::PluginDirectory();
    absl::StatusOr<std::shared_ptr<const PluginModelFamily>> family =
        plugins::LoadModelPlugin(directory_->Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so"));
    ASSERT_TRUE(family.ok()) << family.status();
    family_ = new std::shared_ptr<const PluginModelFamily>(*family);
  }
  static void TearDownTestSuite() {
    delete family_;
    delete directory_;
  }

  // Options other than the defaults in every number, so that a parameter
  // mixed up between the two would show.
  static testing::LightDarkOptions Options() {
    testing::LightDarkOptions o;
    o.light = 4.5;
    o.noise_floor = 0.07;
    o.noise_slope = 0.4;
    o.start = 1.8;
    o.start_stddev = 1.2;
    o.process_stddev = 0.11;
    o.goal_radius = 1.3;
    o.goal_reward = 90.0;
    o.miss_penalty = 70.0;
    o.step_cost = 1.5;
    o.discount = 0.93;
    o.max_steps = 45;
    return o;
  }

  static std::shared_ptr<const Twin> MakeTwin() { return Kind::Make(Options()); }
  static std::shared_ptr<const Plugin> MakePlugin() {
    absl::StatusOr<std::vector<double>> values =
        (*family_)->ResolveParameters(Options().PluginParameters(kD), "parameters");
    EXPECT_TRUE(values.ok()) << values.status();
    absl::StatusOr<std::shared_ptr<const PluginModel>> model =
        (*family_)->Create(*values, "parameters");
    EXPECT_TRUE(model.ok()) << model.status();
    EXPECT_TRUE(Plugin::Fits((*model)->shape()));
    return std::make_shared<const Plugin>(*model);
  }

  // An RBPF of the twin and one of the plug-in, from the same seed, after
  // the same steps of a true trajectory drawn from the twin.
  struct Filters {
    RbParticleFilter<Twin> twin;
    RbParticleFilter<Plugin> plugin;
  };
  static Filters MakeFilters(const RbpfOptions& options, uint64_t seed) {
    absl::StatusOr<RbParticleFilter<Twin>> twin_filter =
        RbParticleFilter<Twin>::Create(twin_, options, seed);
    absl::StatusOr<RbParticleFilter<Plugin>> plugin_filter =
        RbParticleFilter<Plugin>::Create(plugin_, options, seed);
    EXPECT_TRUE(twin_filter.ok()) << twin_filter.status();
    EXPECT_TRUE(plugin_filter.ok()) << plugin_filter.status();
    return {*std::move(twin_filter), *std::move(plugin_filter)};
  }

  void SetUp() override {
    twin_ = MakeTwin();
    plugin_ = MakePlugin();
  }

  static testing::PluginDirectory* directory_;
  static std::shared_ptr<const PluginModelFamily>* family_;
  static inline std::shared_ptr<const Twin> twin_;
  static inline std::shared_ptr<const Plugin> plugin_;
};

template <typename Kind>
testing::PluginDirectory* LightDarkTwinTest<Kind>::directory_ = nullptr;
template <typename Kind>
std::shared_ptr<const PluginModelFamily>* LightDarkTwinTest<Kind>::family_ = nullptr;

using TwinKinds = ::testing::Types<FixedTwin, RuntimeTwin>;
class TwinKindNames {
 public:
  template <typename Kind>
  static std::string GetName(int) {
    return std::is_same_v<Kind, FixedTwin> ? "FixedSizes" : "RuntimeSizes";
  }
};
TYPED_TEST_SUITE(LightDarkTwinTest, TwinKinds, TwinKindNames);

TYPED_TEST(LightDarkTwinTest, ShapesAndInitialBeliefAgree) {
  const auto& twin = *this->twin_;
  const Plugin& plugin = *this->plugin_;
  EXPECT_EQ(plugin.pi_dim(), PiDim(twin));
  EXPECT_EQ(plugin.alpha_dim(), AlphaDim(twin));
  EXPECT_EQ(plugin.state_dim(), PiDim(twin) + AlphaDim(twin));
  EXPECT_EQ(plugin.alpha_dim(), kD - 1);
  EXPECT_EQ(plugin.num_actions(), twin.num_actions());
  EXPECT_EQ(plugin.observation_dim(), twin.observation_dim());
  EXPECT_EQ(plugin.discount(), twin.discount());
  EXPECT_EQ(plugin.max_steps(), twin.max_steps());
  EXPECT_EQ(plugin.num_terminal_events(), twin.num_terminal_events());
  for (int e = 0; e < twin.num_terminal_events(); ++e) {
    EXPECT_EQ(plugin.terminal_event_reward(e), twin.terminal_event_reward(e));
  }
  EXPECT_TRUE(plugin.angle_state_components().empty());
  EXPECT_TRUE(plugin.angle_pi_components().empty());
  EXPECT_TRUE(plugin.plugin().family().has_full_state_views());
  EXPECT_EQ(MaxUlps(plugin.initial_alpha_mean(), twin.initial_alpha_mean()), 0);
  EXPECT_EQ(MaxUlps(plugin.initial_alpha_covariance(), twin.initial_alpha_covariance()), 0);
  EXPECT_EQ(MaxUlps(plugin.observation_noise_covariance(), twin.observation_noise_covariance()), 0);
  Rng a(11), b(11);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(MaxUlps(plugin.SampleInitialPi(a), twin.SampleInitialPi(b)), 0);
  }
}

// Random walks through every function, from the same seeds: the same bits.
// The full-state views three ways: the twin's, the plug-in's own
// (sample_transition & co.) and the host's composition from the plug-in's
// parts (what a plug-in without them gets), each on its own stream of the
// same seed.
TYPED_TEST(LightDarkTwinTest, EveryFunctionGivesTheSameNumbersForTheSameSeed) {
  const auto& twin = *this->twin_;
  const Plugin& plugin = *this->plugin_;
  using TwinModel = typename TestFixture::Twin;
  Rng world(3);
  Rng twin_rng(17), plugin_rng(17), composed_rng(17);
  int64_t worst_full = 0;
  int64_t worst_composed = 0;
  for (int walk = 0; walk < 20; ++walk) {
    typename TwinModel::State state = twin.SampleInitialState(world);
    for (int step = 0; step < 40; ++step) {
      const int action = static_cast<int>(world.Uniform() * twin.num_actions());
      const typename TwinModel::PiState pi = twin.PiPart(state);
      const typename TwinModel::AlphaState alpha = twin.AlphaPart(state);
      const typename TwinModel::PiState twin_pi_next = twin.SamplePiTransition(pi, action, twin_rng);
      const Plugin::PiState plugin_pi_next =
          plugin.SamplePiTransition(PluginPi(pi), action, plugin_rng);
      composed_rng = plugin_rng;
      ASSERT_EQ(MaxUlps(plugin_pi_next, twin_pi_next), 0) << "walk " << walk << " step " << step;

      const auto t = twin.TractableTransition(pi, twin_pi_next, action);
      const auto p = plugin.TractableTransition(PluginPi(pi), plugin_pi_next, action);
      EXPECT_EQ(MaxUlps(p.F, t.F), 0);
      EXPECT_EQ(MaxUlps(p.b, t.b), 0);
      EXPECT_EQ(MaxUlps(p.Q, t.Q), 0);

      EXPECT_EQ(MaxUlps(plugin.Measure(PluginPi(pi), PluginAlpha(alpha)), twin.Measure(pi, alpha)),
                0);
      ObservationVector into(kD);
      plugin.MeasureInto(PluginPi(pi), PluginAlpha(alpha), into);
      EXPECT_EQ(MaxUlps(into, twin.Measure(pi, alpha)), 0);
      EXPECT_EQ(MaxUlps(plugin.ObservationNoiseCovariance(PluginPi(pi)),
                        twin.ObservationNoiseCovariance(pi)),
                0);
      for (int a = 0; a < twin.num_actions(); ++a) {
        const StepOutcome x = twin.EvaluateStep(pi, alpha, a);
        const StepOutcome y = plugin.EvaluateStep(PluginPi(pi), PluginAlpha(alpha), a);
        EXPECT_EQ(UlpDistance(y.reward, x.reward), 0);
        EXPECT_EQ(y.terminal, x.terminal);
        EXPECT_EQ(UlpDistance(y.running_reward, x.running_reward), 0);
        EXPECT_EQ(y.terminal_event, x.terminal_event);
      }
      EXPECT_EQ(plugin.HeuristicAction(PluginPi(pi), PluginAlpha(alpha)),
                twin.HeuristicAction(pi, alpha));
      EXPECT_EQ(plugin.GuidedAction(PluginPi(pi), PluginAlpha(alpha)),
                twin.GuidedAction(pi, alpha));
      EXPECT_EQ(UlpDistance(plugin.HeuristicValue(PluginPi(pi), PluginAlpha(alpha)),
                            twin.HeuristicValue(pi, alpha)),
                0);

      // The full-state views (SIR filter, POMCPOW).
      const typename TwinModel::State twin_next = twin.SampleTransition(state, action, twin_rng);
      const Plugin::State plugin_next =
          plugin.SampleTransition(PluginState(state), action, plugin_rng);
      const Plugin::State composed_next =
          plugin.ComposedSampleTransition(PluginState(state), action, composed_rng);
      worst_full = std::max(worst_full, MaxUlps(plugin_next, twin_next));
      worst_composed = std::max(worst_composed, MaxUlps(composed_next, twin_next));
      const ObservationVector twin_z = twin.SampleObservation(twin_next, twin_rng);
      const ObservationVector plugin_z = plugin.SampleObservation(plugin_next, plugin_rng);
      const ObservationVector composed_z =
          plugin.ComposedSampleObservation(composed_next, composed_rng);
      worst_full = std::max(worst_full, MaxUlps(plugin_z, twin_z));
      worst_composed = std::max(worst_composed, MaxUlps(composed_z, twin_z));
      const double twin_likelihood = twin.ObservationLogLikelihood(twin_z, twin_next);
      worst_full = std::max(worst_full, UlpDistance(plugin.ObservationLogLikelihood(
                                                        twin_z, plugin_next),
                                                    twin_likelihood));
      worst_composed = std::max(
          worst_composed, UlpDistance(plugin.ComposedObservationLogLikelihood(twin_z, plugin_next),
                                      twin_likelihood));
      ASSERT_EQ(twin_rng.state().words, plugin_rng.state().words);
      ASSERT_EQ(twin_rng.state().words, composed_rng.state().words);
      state = twin_next;
      if (action == 0) break;  // declared: the episode is over
    }
  }
  EXPECT_EQ(worst_full, 0) << "the plug-in's full-state views differ by up to " << worst_full
                           << " ULP";
  EXPECT_EQ(worst_composed, 0) << "the composed full-state views differ by up to "
                               << worst_composed << " ULP";
}

// Three RBPF steps of each from the same seed: the same particles and
// weights, bit for bit.
TYPED_TEST(LightDarkTwinTest, RbpfOfEachGivesTheSameParticles) {
  RbpfOptions options;
  options.num_particles = 500;
  auto filters = this->MakeFilters(options, 29);
  const auto& twin = *this->twin_;
  Rng world(8);
  auto truth = twin.SampleInitialState(world);
  bool resampled = false;
  for (const int action : {1, 4, 5}) {  // +x1, -x2, +x3
    truth = twin.SampleTransition(truth, action, world);
    const ObservationVector z = twin.SampleObservation(truth, world);
    absl::StatusOr<FilterStepReport> x = filters.twin.Update(action, z);
    absl::StatusOr<FilterStepReport> y = filters.plugin.Update(action, z);
    ASSERT_TRUE(x.ok()) << x.status();
    ASSERT_TRUE(y.ok()) << y.status();
    EXPECT_EQ(UlpDistance(y->log_marginal_likelihood, x->log_marginal_likelihood), 0);
    EXPECT_EQ(y->resampled, x->resampled);
    resampled = resampled || x->resampled;
    int64_t worst = 0;
    for (int i = 0; i < options.num_particles; ++i) {
      const auto& t = filters.twin.particles()[i];
      const auto& p = filters.plugin.particles()[i];
      worst = std::max({worst, MaxUlps(p.pi, t.pi), MaxUlps(p.mean, t.mean),
                        MaxUlps(p.covariance, t.covariance),
                        UlpDistance(filters.plugin.weights()[i], filters.twin.weights()[i])});
    }
    EXPECT_EQ(worst, 0) << "action " << action << ": particles differ by up to " << worst
                        << " ULP";
  }
  EXPECT_TRUE(resampled) << "the steps should exercise resampling too";
}

// The RB planners on the plug-in (an analytic part of run-time size 3,
// which the expected transition and the heuristic leaf hand to their
// fixed-size kernels: expected_transition.h, rollout.h) search as on the
// twin, bit for bit: every node's visits, Q values, beliefs and
// observations. A kernel that mixed up a size, a point or a weight would
// move the Q values at once.
TYPED_TEST(LightDarkTwinTest, RbPlannersOnEachSearchTheSameTree) {
  using TwinModel = typename TestFixture::Twin;
  RbpfOptions filter_options;
  filter_options.num_particles = 80;
  auto filters = this->MakeFilters(filter_options, 41);
  const auto& twin = *this->twin_;
  Rng world(12);
  auto truth = twin.SampleInitialState(world);
  for (const int action : {1, 1, 3}) {
    truth = twin.SampleTransition(truth, action, world);
    const ObservationVector z = twin.SampleObservation(truth, world);
    ASSERT_TRUE(filters.twin.Update(action, z).ok());
    ASSERT_TRUE(filters.plugin.Update(action, z).ok());
  }
  const auto rules = std::make_shared<QuadratureRuleCache>();
  struct Variant {
    const char* label;
    PlannerOptions options;
  };
  std::vector<Variant> variants;
  for (const PlannerAlgorithm algorithm :
       {PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kRbPomcp}) {
    PlannerOptions options;  // auto rules: Gauss–Hermite 3 and 2 at n = 3, heuristic leaves
    options.algorithm = algorithm;
    options.max_iterations = 300;
    variants.push_back({algorithm == PlannerAlgorithm::kRbPomcpow ? "rb-pomcpow/default"
                                                                   : "rb-pomcp/default",
                        options});
    options.leaf_value = LeafValueKind::kRollout;
    options.max_rollout_depth = 8;
    options.simulate_quadrature = {QuadratureKind::kCubature, 1};
    options.rollout_quadrature = {QuadratureKind::kSmolyak, 2};
    variants.push_back({algorithm == PlannerAlgorithm::kRbPomcpow ? "rb-pomcpow/rollout"
                                                                   : "rb-pomcp/rollout",
                        options});
  }
  for (const Variant& variant : variants) {
    SCOPED_TRACE(variant.label);
    absl::StatusOr<Planner<TwinModel>> twin_planner =
        Planner<TwinModel>::Create(this->twin_, variant.options, rules);
    absl::StatusOr<Planner<Plugin>> plugin_planner =
        Planner<Plugin>::Create(this->plugin_, variant.options, rules);
    ASSERT_TRUE(twin_planner.ok()) << twin_planner.status();
    ASSERT_TRUE(plugin_planner.ok()) << plugin_planner.status();
    const absl::StatusOr<PlanResult> a =
        twin_planner->PlanFromRb(filters.twin.particles(), filters.twin.weights(),
                                 filter_options.ukf, PlannerBudget(), 77, 2);
    const absl::StatusOr<PlanResult> b =
        plugin_planner->PlanFromRb(filters.plugin.particles(), filters.plugin.weights(),
                                   filter_options.ukf, PlannerBudget(), 77, 2);
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(b.ok()) << b.status();
    EXPECT_EQ(a->iterations, 300);
    EXPECT_GT(a->tree_nodes, 50);
    ExpectIdentical(*a, *b);
  }
}

// The shortcuts of BoundedPluginRbModel's full-state views for a diagonal
// covariance (plugin_rb_model.h, IsNonNegativeDiagonal) give Eigen's LDLT
// and LLT numbers to the bit, signs of zeros included: diagonals with ties,
// zeros, −0 and entries in every order, at every observation length
// (SameBits: tests/core/plan_comparison.h).

template <typename Vector, typename Matrix>
void ExpectDiagonalDrawIsLdlts(const Matrix& c, Rng& rng) {
  namespace internal = plugin_rb_model_internal;
  ASSERT_TRUE(internal::IsNonNegativeDiagonal(c));
  const int n = static_cast<int>(c.rows());
  Vector z(n);
  for (int i = 0; i < n; ++i) z(i) = rng.Normal();
  if (n > 0 && rng.Uniform() < 0.2) z(0) = -0.0;
  const Vector fast = internal::GaussianDrawDiagonal<Vector>(c, z);
  const Vector eigen = internal::GaussianDrawLdlt<Vector>(c, z);
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(SameBits(fast(i), eigen(i)))
        << "n " << n << " component " << i << ": " << fast(i) << " against " << eigen(i)
        << "\ndiagonal " << c.diagonal().transpose();
  }
}

TEST(PluginGaussianShortcutTest, DiagonalDrawsAndDensitiesAreEigensToTheBit) {
  namespace internal = plugin_rb_model_internal;
  Rng rng(41);
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 1 + static_cast<int>(rng.Uniform() * RBPLAN_MODEL_MAX_OBSERVATION_DIM);
    const int kind = trial % 5;
    ObservationMatrix c = ObservationMatrix::Zero(n, n);
    const double shared = 0.01 + rng.Uniform();
    for (int i = 0; i < n; ++i) {
      switch (kind) {
        case 0: c(i, i) = shared; break;                                    // σ² I: all ties
        case 1: c(i, i) = 0.01 + rng.Uniform(); break;                      // any order
        case 2: c(i, i) = rng.Uniform() < 0.3 ? 0.0 : 0.01 + rng.Uniform(); break;  // zeros
        case 3: c(i, i) = std::floor(1 + 3 * rng.Uniform()); break;         // a few values, ties
        default: c(i, i) = rng.Uniform() < 0.5 ? -0.0 : shared; break;      // −0 and ties
      }
    }
    if (rng.Uniform() < 0.3 && n > 1) c(0, n - 1) = 0.5;  // above the diagonal: not read
    ExpectDiagonalDrawIsLdlts<ObservationVector>(c, rng);
    if (n <= 16) {
      using Alpha = VectorOf<Eigen::Dynamic, 16>;
      using AlphaMatrix = SquareMatrixOf<Eigen::Dynamic, 16>;
      const AlphaMatrix q = c.topLeftCorner(n, n);
      ExpectDiagonalDrawIsLdlts<Alpha>(q, rng);
    }
    // The density, for a positive diagonal.
    for (int i = 0; i < n; ++i) {
      if (!(c(i, i) > 0.0)) c(i, i) = shared;
    }
    ObservationVector residual(n);
    for (int i = 0; i < n; ++i) residual(i) = (rng.Uniform() < 0.1 ? 0.0 : 3.0 * rng.Normal());
    const double fast = internal::GaussianLogDensity(residual, c);
    const double eigen = internal::GaussianLogDensityLlt(residual, c);
    ASSERT_TRUE(SameBits(fast, eigen)) << "n " << n << ": " << fast << " against " << eigen;
  }
  // Not diagonal below the diagonal, or not finite: Eigen's path.
  ObservationMatrix c = ObservationMatrix::Identity(3, 3);
  c(2, 0) = 0.1;
  EXPECT_FALSE(internal::IsNonNegativeDiagonal(c));
  c(2, 0) = 0.0;
  EXPECT_TRUE(internal::IsNonNegativeDiagonal(c));
  c(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(internal::IsNonNegativeDiagonal(c));
  c(1, 1) = -1.0;
  EXPECT_FALSE(internal::IsNonNegativeDiagonal(c));
}

}  // namespace
}  // namespace rbplan
