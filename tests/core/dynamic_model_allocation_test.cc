// Run-time sizes cost no heap allocation (core/models/rb_model.h): a
// run-time-sized model's parts are bounded-dynamic Eigen types, whose storage
// is a fixed-capacity array, so an RBPF step and a plan on DynamicBeaconModel
// make exactly the allocations BeaconModel's do (the filters' and the tree's
// own vectors), for any number of beacons — none in the Gaussian algebra.
// This binary replaces the global operator new with one that counts, as
// filter_allocation_test does.

#include <memory>

#include <gtest/gtest.h>

#include "core/filters/rb_particle_filter.h"
#include "core/planners/planner.h"
#include "tests/core/counting_operator_new.h"
#include "tests/support/beacon_model/beacon_model.h"
#include "tests/support/beacon_model/dynamic_beacon_model.h"

namespace rbplan::testing {
namespace {

BeaconOptions Options() { return NoisyBeaconOptions(); }

std::shared_ptr<const DynamicBeaconModel> Dynamic(int beacons) {
  return std::make_shared<const DynamicBeaconModel>(DynamicBeaconOptionsOf(Options(), beacons));
}

// Allocations of `steps` warm RBPF updates (three warm-up steps first).
template <typename Model>
long RbpfAllocations(std::shared_ptr<const Model> model, int steps) {
  RbpfOptions options;
  options.num_particles = 200;
  options.resample_threshold = 0.0;  // never resample: only the update itself
  auto filter = *RbParticleFilter<Model>::Create(model, options, 3);
  Rng world(4);
  typename Model::State truth = model->SampleInitialState(world);
  long during = 0;
  for (int k = 0; k < 3 + steps; ++k) {
    truth = model->SampleTransition(truth, 2, world);
    const ObservationVector observation = model->SampleObservation(truth, world);
    const long before = rbplan::testing::Allocations();
    EXPECT_TRUE(filter.Update(2, observation).ok());
    if (k >= 3) during += rbplan::testing::Allocations() - before;
  }
  return during;
}

TEST(DynamicModelAllocationTest, AWarmRbpfStepAllocatesNothingAtRunTimeSizes) {
  EXPECT_EQ(RbpfAllocations(std::make_shared<const BeaconModel>(Options()), 10), 0);
  EXPECT_EQ(RbpfAllocations(Dynamic(1), 10), 0);
  EXPECT_EQ(RbpfAllocations(Dynamic(3), 10), 0);
  EXPECT_EQ(RbpfAllocations(Dynamic(12), 10), 0);  // the run-time 12 × 12 algebra too
}

template <typename Model>
long PlanAllocations(std::shared_ptr<const Model> model, PlannerAlgorithm algorithm) {
  PlannerOptions options;
  options.algorithm = algorithm;
  options.max_iterations = 200;
  options.simulate_quadrature = {QuadratureKind::kSmolyak, 2};
  const auto planner = *Planner<Model>::Create(model, options, nullptr);
  RbpfOptions rb_options;
  rb_options.num_particles = 50;
  const auto filter = *RbParticleFilter<Model>::Create(model, rb_options, 1);
  const long before = rbplan::testing::Allocations();
  const absl::StatusOr<PlanResult> plan =
      planner.PlanFromRb(filter.particles(), filter.weights(), rb_options.ukf, PlannerBudget(), 7,
                         -1);
  const long during = rbplan::testing::Allocations() - before;
  EXPECT_TRUE(plan.ok());
  return during;
}

// A plan allocates its tree (nodes and entries in growing vectors), the same
// number of times for the fixed model and its twin, which search the same
// tree (dynamic_model_test.cc).
TEST(DynamicModelAllocationTest, APlanAtRunTimeSizesAllocatesAsAtFixedSizes) {
  for (const PlannerAlgorithm algorithm :
       {PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kRbPomcp,
        PlannerAlgorithm::kPomcpowRbSampled, PlannerAlgorithm::kPomcp}) {
    const long fixed = PlanAllocations(std::make_shared<const BeaconModel>(Options()), algorithm);
    EXPECT_GT(fixed, 0);
    EXPECT_EQ(PlanAllocations(Dynamic(1), algorithm), fixed) << PlannerAlgorithmName(algorithm);
  }
}

}  // namespace
}  // namespace rbplan::testing
