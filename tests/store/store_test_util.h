#ifndef RBPLAN_TESTS_STORE_STORE_TEST_UTIL_H_
#define RBPLAN_TESTS_STORE_STORE_TEST_UTIL_H_

// What the store tests share: sessions of every filter and planner with real
// agents, a true world that gives them observations, and bit comparisons.

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "rbplan/v1/config.pb.h"
#include "wire/config_conversion.h"
#include "server/admission/session_limits.h"
#include "core/models/localization/localization_scenario.h"

namespace rbplan::server::testing {

// Bit equality (and −0 ≠ +0): "the same number" is not enough.
inline bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

struct FilterAndPlanner {
  v1::FilterKind filter;
  v1::PlannerAlgorithm planner;
};

// Both filters and every planner that fits them (as tests/core/agent_snapshot_test.cc).
inline std::vector<FilterAndPlanner> EveryFilterAndPlanner() {
  return {{v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_RB_POMCPOW},
          {v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_POMCPOW},
          {v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_POMCPOW_RB_SAMPLED},
          {v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_RB_POMCP},
          {v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_POMCP},
          {v1::FILTER_KIND_SIRPF, v1::PLANNER_ALGORITHM_POMCPOW},
          {v1::FILTER_KIND_SIRPF, v1::PLANNER_ALGORITHM_POMCP}};
}

inline std::string CaseName(const FilterAndPlanner& c) {
  return v1::FilterKind_Name(c.filter) + "/" + v1::PlannerAlgorithm_Name(c.planner);
}

// The name of a parameterized test of `param_info.param`.
inline std::string CaseTestName(const ::testing::TestParamInfo<FilterAndPlanner>& param_info) {
  std::string name = CaseName(param_info.param);
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  return name;
}

// A small session of `c` with a fixed seed and an iteration cap, so that its
// plans repeat.
inline v1::SessionConfig SmallConfig(const FilterAndPlanner& c) {
  v1::SessionConfig config;
  config.mutable_filter()->set_kind(c.filter);
  config.mutable_filter()->set_particles(c.filter == v1::FILTER_KIND_RBPF ? 40 : 200);
  config.mutable_planner()->set_algorithm(c.planner);
  config.mutable_planner()->set_max_iterations(120);
  config.set_seed(2024);
  return config;
}

// The canonical world, from its own seed: the truth the observations come
// from.
class TrueWorld {
 public:
  explicit TrueWorld(const AgentConfig& config, uint64_t seed = 5)
      : model_(*LocalizationModel::Create(*LocalizationOptionsOf(config))), rng_(seed) {
    truth_ = model_.SampleInitialState(rng_);
  }
  // Moves with `action` and returns what the sensors then see.
  std::vector<double> Step(int action) {
    truth_ = model_.SampleTransition(truth_, action, rng_);
    const ObservationVector z = model_.SampleObservation(truth_, rng_);
    return std::vector<double>(z.data(), z.data() + z.size());
  }

 private:
  LocalizationModel model_;
  Rng rng_;
  LocalizationModel::State truth_;
};

}  // namespace rbplan::server::testing

#endif  // RBPLAN_TESTS_STORE_STORE_TEST_UTIL_H_
