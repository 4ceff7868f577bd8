// Fair shares between callers over the wire (issue 12): a client driving
// 200 Run streams on one connection keeps the two workers busy, and another
// client's unary plans on its own connection are still served, not refused
// for want of a worker. The checks are outcome counts with a generous
// latency bound, not a benchmark (docs/PERFORMANCE.md has the figures).

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/time/clock.h"
#include "tests/integration/service_test_util.h"
#include "tests/integration/test_world.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

using RunStream = grpc::ClientReaderWriter<v1::RunRequest, v1::RunResponse>;

constexpr int kStreams = 200;
constexpr absl::Duration kStepBudget = absl::Milliseconds(20);

// A channel on a connection of its own: gRPC shares one connection between
// channels of equal arguments, and the server's fair shares are per
// connection.
std::shared_ptr<grpc::Channel> ConnectionOfItsOwn(const std::string& address, int id) {
  grpc::ChannelArguments arguments;
  arguments.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  arguments.SetInt("rbplan.test.connection", id);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), arguments);
}

void SetBudget(absl::Duration budget, google::protobuf::Duration* proto) {
  proto->set_seconds(absl::ToInt64Seconds(budget));
  proto->set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(budget % absl::Seconds(1))));
}

// A session whose plans use their whole budget (no iteration cap).
v1::SessionConfig UncappedConfig(uint64_t seed) {
  v1::SessionConfig config = SmallConfig(seed);
  config.mutable_planner()->set_max_iterations(0);
  return config;
}

TEST(FairShareTest, UnaryPlansAreServedBeside200RunStreamsOfAnotherClient) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server =
      ServerProcess::Start({"--workers=2", "--metrics-port=-1"});
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string address = (*server)->address();

  // The stream client: 200 streams on one connection, each stepping its own
  // session as fast as it is answered.
  std::shared_ptr<grpc::Channel> streams_channel = ConnectionOfItsOwn(address, 1);
  std::atomic<bool> stop{false};
  std::atomic<int> streams_started{0};
  std::atomic<int64_t> steps{0};
  std::atomic<int> stream_failures{0};
  std::vector<std::thread> streams;
  for (int i = 0; i < kStreams; ++i) {
    streams.emplace_back([&, i] {
      auto stub = v1::PlanningService::NewStub(streams_channel);
      grpc::ClientContext context;
      SetTimeout(&context, absl::Minutes(2));
      std::unique_ptr<RunStream> stream = stub->Run(&context);
      v1::RunRequest start;
      *start.mutable_start()->mutable_create()->mutable_session_config() = UncappedConfig(i + 1);
      start.mutable_start()->set_delete_on_close(true);
      SetBudget(kStepBudget, start.mutable_start()->mutable_budget());
      v1::RunResponse response;
      if (!stream->Write(start) || !stream->Read(&response)) {
        stream_failures.fetch_add(1);
        stream->Finish();
        return;
      }
      streams_started.fetch_add(1);
      TestWorld world(i + 1);
      int action = response.plan().action();
      while (!stop.load()) {
        v1::RunRequest step;
        step.mutable_step()->set_action(action);
        for (const double value : world.Step(action)) step.mutable_step()->add_observation(value);
        SetBudget(kStepBudget, step.mutable_step()->mutable_budget());
        if (!stream->Write(step) || !stream->Read(&response)) {
          stream_failures.fetch_add(1);
          break;
        }
        steps.fetch_add(1);
        action = response.plan().action();
      }
      stream->WritesDone();
      stream->Finish();
    });
  }
  // Every stream running and a round of steps made: the workers are
  // saturated (200 × 20 ms is 2 s of work per round on 2 workers).
  const absl::Time ready_by = absl::Now() + absl::Minutes(1);
  while ((streams_started.load() + stream_failures.load() < kStreams || steps.load() < kStreams) &&
         absl::Now() < ready_by) {
    absl::SleepFor(absl::Milliseconds(50));
  }
  ASSERT_EQ(streams_started.load(), kStreams);
  ASSERT_GE(steps.load(), kStreams);

  // The unary client: plans of 20 ms with a 1 s deadline, one after another.
  // In one queue shared by arrival order (or round robin over the 201
  // sessions), each would wait about 2 s behind the streams' steps and be
  // refused; with fair shares it waits for one worker to free up.
  PlanningClient unary(ConnectionOfItsOwn(address, 2));
  const std::string name = unary.MustCreate(UncappedConfig(1000));
  constexpr int kPlans = 40;
  int served = 0;
  std::vector<absl::Duration> latencies;
  const int64_t steps_before = steps.load();
  for (int i = 0; i < kPlans; ++i) {
    v1::PlanRequest request;
    request.set_name(name);
    SetBudget(kStepBudget, request.mutable_budget());
    v1::PlanResponse response;
    const absl::Time sent = absl::Now();
    const grpc::Status status = unary.Plan(request, &response, absl::Seconds(1));
    if (status.ok()) {
      ++served;
      latencies.push_back(absl::Now() - sent);
    } else {
      EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
          << status.error_message();
    }
  }
  const int64_t steps_beside = steps.load() - steps_before;
  stop.store(true);
  for (std::thread& stream : streams) stream.join();

  EXPECT_GE(served, kPlans * 9 / 10) << "unary plans refused beside the streams";
  ASSERT_FALSE(latencies.empty());
  std::sort(latencies.begin(), latencies.end());
  std::cout << "unary plans served " << served << "/" << kPlans << ", latency p50 "
            << absl::FormatDuration(latencies[latencies.size() / 2]) << " max "
            << absl::FormatDuration(latencies.back()) << "; stream steps meanwhile "
            << steps_beside << "\n";
  // One worker's share: a plan waits about one stream step (20 ms) and runs
  // 20 ms; 500 ms leaves room for a loaded machine, and is a quarter of what
  // a wait behind the streams' round would be.
  EXPECT_LT(latencies[latencies.size() / 2], absl::Milliseconds(500));
  // And the streams were served meanwhile too: the other worker's share.
  EXPECT_GT(steps_beside, kPlans / 2);
  EXPECT_EQ(stream_failures.load(), 0);
  EXPECT_EQ((*server)->Stop(), 0);
}

}  // namespace
}  // namespace rbplan::testing
