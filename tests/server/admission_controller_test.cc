#include "server/admission_controller.h"

#include <gtest/gtest.h>

namespace rbplan::server {
namespace {

const absl::Time kStart = absl::FromUnixSeconds(1000);
constexpr absl::Time kNever = absl::InfiniteFuture();

absl::Duration Ms(int64_t ms) { return absl::Milliseconds(ms); }

// A bounded queue: past max_outstanding admitted-and-unfinished tasks a call
// is refused whatever its deadline, and a finished task makes room.
TEST(AdmissionControllerTest, AFullQueueRefusesAtOnceAndAFinishedTaskMakesRoom) {
  AdmissionController admission(1, /*max_outstanding=*/3);
  std::vector<AdmissionController::Ticket> tickets;
  for (int i = 0; i < 3; ++i) {
    absl::StatusOr<AdmissionController::Ticket> ticket = admission.Admit(Ms(1), {}, kNever, kStart);
    ASSERT_TRUE(ticket.ok()) << ticket.status();
    tickets.push_back(*ticket);
  }
  absl::StatusOr<AdmissionController::Ticket> full = admission.Admit(Ms(1), {}, kNever, kStart);
  EXPECT_EQ(full.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(full.status().message().find("--max-queued-calls"), absl::string_view::npos)
      << full.status().message();
  admission.Finished(tickets.front());
  EXPECT_TRUE(admission.Admit(Ms(1), {}, kNever, kStart).ok());
}

TEST(AdmissionControllerTest, IdleWorkersMeanNoWait) {
  AdmissionController admission(2);
  EXPECT_EQ(admission.EstimatedWait(kStart), absl::ZeroDuration());
  absl::StatusOr<AdmissionController::Ticket> a = admission.Admit(Ms(100), {}, kNever, kStart);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->estimated_wait, absl::ZeroDuration());
  admission.Started(*a, kStart);
  // One worker is still free.
  EXPECT_EQ(admission.EstimatedWait(kStart), absl::ZeroDuration());
}

TEST(AdmissionControllerTest, QueuedWorkIsScheduledOnTheFirstFreeWorker) {
  AdmissionController admission(2);
  auto a = admission.Admit(Ms(100), {}, kNever, kStart);
  auto b = admission.Admit(Ms(300), {}, kNever, kStart);
  admission.Started(*a, kStart);
  admission.Started(*b, kStart);
  // Both workers busy: the next task starts when the 100 ms one ends.
  EXPECT_EQ(admission.EstimatedWait(kStart), Ms(100));
  auto c = admission.Admit(Ms(50), {}, kNever, kStart);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->estimated_wait, Ms(100));
  // c runs 100..150 on the first worker; the next one then waits 150 ms.
  EXPECT_EQ(admission.EstimatedWait(kStart), Ms(150));
  // Time passes: the remaining costs shrink.
  EXPECT_EQ(admission.EstimatedWait(kStart + Ms(40)), Ms(110));
}

TEST(AdmissionControllerTest, RefusesWorkThatCannotStartInTime) {
  AdmissionController admission(1);
  auto running = admission.Admit(Ms(500), {}, kNever, kStart);
  admission.Started(*running, kStart);
  absl::StatusOr<AdmissionController::Ticket> late =
      admission.Admit(Ms(10), {}, kStart + Ms(200), kStart);
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(admission.outstanding(), 1);  // a refusal reserves nothing
  EXPECT_TRUE(admission.Admit(Ms(10), {}, kStart + Ms(600), kStart).ok());
}

TEST(AdmissionControllerTest, SessionBacklogDelaysEvenWithIdleWorkers) {
  AdmissionController admission(4);
  absl::StatusOr<AdmissionController::Ticket> ticket =
      admission.Admit(Ms(10), /*session_backlog=*/Ms(250), kStart + Ms(100), kStart);
  ASSERT_FALSE(ticket.ok());
  EXPECT_EQ(ticket.status().code(), absl::StatusCode::kResourceExhausted);
  ticket = admission.Admit(Ms(10), Ms(250), kStart + Ms(300), kStart);
  ASSERT_TRUE(ticket.ok());
  EXPECT_EQ(ticket->estimated_wait, Ms(250));
}

TEST(AdmissionControllerTest, FinishedTasksFreeTheirWorker) {
  AdmissionController admission(1);
  auto a = admission.Admit(Ms(1000), {}, kNever, kStart);
  admission.Started(*a, kStart);
  EXPECT_EQ(admission.EstimatedWait(kStart), Ms(1000));
  admission.Finished(*a);  // stopped early (iteration cap)
  EXPECT_EQ(admission.EstimatedWait(kStart), absl::ZeroDuration());
  EXPECT_EQ(admission.outstanding(), 0);
}

TEST(AdmissionControllerTest, OverrunningTasksCountAsFreeingNow) {
  AdmissionController admission(1);
  auto a = admission.Admit(Ms(100), {}, kNever, kStart);
  admission.Started(*a, kStart);
  EXPECT_EQ(admission.EstimatedWait(kStart + Ms(250)), absl::ZeroDuration());
}

}  // namespace
}  // namespace rbplan::server
