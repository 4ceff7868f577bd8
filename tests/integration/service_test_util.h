#ifndef RBPLAN_TESTS_INTEGRATION_SERVICE_TEST_UTIL_H_
#define RBPLAN_TESTS_INTEGRATION_SERVICE_TEST_UTIL_H_

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/time/time.h"
#include "rbplan/v1/planning_service.grpc.pb.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {

// Every call of the tests has a deadline, so that a hung server fails the
// test instead of hanging it. Generous: never a timing check.
inline constexpr absl::Duration kCallTimeout = absl::Seconds(30);

// Thin blocking wrappers over the stub for the tests' common calls.
class PlanningClient {
 public:
  explicit PlanningClient(std::shared_ptr<grpc::Channel> channel)
      : stub_(v1::PlanningService::NewStub(std::move(channel))) {}

  v1::PlanningService::Stub& stub() { return *stub_; }

  grpc::Status Create(const v1::SessionConfig& config, v1::Session* session,
                      const std::string& id = "") {
    grpc::ClientContext context;
    SetTimeout(&context, kCallTimeout);
    v1::CreateSessionRequest request;
    *request.mutable_session_config() = config;
    request.set_session_id(id);
    return stub_->CreateSession(&context, request, session);
  }

  // The name of a new session; fails the test when it cannot be made.
  std::string MustCreate(const v1::SessionConfig& config = {}) {
    v1::Session session;
    const grpc::Status status = Create(config, &session);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return session.name();
  }

  grpc::Status Get(const std::string& name, v1::Session* session) {
    grpc::ClientContext context;
    SetTimeout(&context, kCallTimeout);
    v1::GetSessionRequest request;
    request.set_name(name);
    return stub_->GetSession(&context, request, session);
  }

  grpc::Status Update(const v1::UpdateBeliefRequest& request, v1::UpdateBeliefResponse* response) {
    grpc::ClientContext context;
    SetTimeout(&context, kCallTimeout);
    return stub_->UpdateBelief(&context, request, response);
  }

  grpc::Status Update(const std::string& name, int action, const std::vector<double>& observation,
                      int64_t expected_step, v1::UpdateBeliefResponse* response) {
    v1::UpdateBeliefRequest request;
    request.set_name(name);
    request.set_action(action);
    for (const double value : observation) request.add_observation(value);
    request.set_expected_step(expected_step);
    return Update(request, response);
  }

  grpc::Status Plan(const v1::PlanRequest& request, v1::PlanResponse* response,
                    absl::Duration timeout = kCallTimeout) {
    grpc::ClientContext context;
    SetTimeout(&context, timeout);
    return stub_->Plan(&context, request, response);
  }

  // A plan capped by iterations only (the time budget far away), which is
  // deterministic for a seed.
  grpc::Status PlanIterations(const std::string& name, int64_t iterations,
                              v1::PlanResponse* response) {
    v1::PlanRequest request;
    request.set_name(name);
    request.set_max_iterations(iterations);
    request.mutable_budget()->set_seconds(10);
    return Plan(request, response);
  }

  grpc::Status Belief(const std::string& name, v1::Belief* belief) {
    grpc::ClientContext context;
    SetTimeout(&context, kCallTimeout);
    v1::GetBeliefRequest request;
    request.set_name(name + "/belief");
    return stub_->GetBelief(&context, request, belief);
  }

  v1::Belief MustBelief(const std::string& name) {
    v1::Belief belief;
    const grpc::Status status = Belief(name, &belief);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return belief;
  }

  grpc::Status Delete(const std::string& name) {
    grpc::ClientContext context;
    SetTimeout(&context, kCallTimeout);
    v1::DeleteSessionRequest request;
    request.set_name(name);
    google::protobuf::Empty empty;
    return stub_->DeleteSession(&context, request, &empty);
  }

 private:
  std::unique_ptr<v1::PlanningService::Stub> stub_;
};

// A small, quick session configuration for tests.
inline v1::SessionConfig SmallConfig(uint64_t seed) {
  v1::SessionConfig config;
  config.set_seed(seed);
  config.mutable_filter()->set_particles(64);
  config.mutable_planner()->set_max_iterations(20);
  return config;
}

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_INTEGRATION_SERVICE_TEST_UTIL_H_
