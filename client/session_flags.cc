#include "client/session_flags.h"

#include <cstdint>
#include <optional>
#include <string>

#include "absl/flags/flag.h"
#include "absl/status/statusor.h"
#include "rbplan/v1/config.pb.h"

namespace {

// The program's texts, set before the command line is parsed. A help text
// that is not a constant is read by absl each time the help is printed, so
// the flags below show whatever the program set.
rbplan::client::SessionFlagHelp session_flag_help;

}  // namespace

ABSL_FLAG(std::string, filter, "", session_flag_help.filter);
ABSL_FLAG(std::optional<int32_t>, particles, std::nullopt, session_flag_help.particles);
ABSL_FLAG(std::string, planner, "", session_flag_help.planner);
ABSL_FLAG(std::string, rollout_policy, "", session_flag_help.rollout_policy);
ABSL_FLAG(std::string, leaf_value, "", session_flag_help.leaf_value);
ABSL_FLAG(std::optional<bool>, condition_on_survival, std::nullopt,
          session_flag_help.condition_on_survival);
ABSL_FLAG(std::string, planner_preset, "", session_flag_help.planner_preset);

namespace rbplan::client {

void SetSessionFlagHelp(const SessionFlagHelp& help) { session_flag_help = help; }

SessionFlags SessionFlagsFromCommandLine() {
  SessionFlags flags;
  flags.filter = absl::GetFlag(FLAGS_filter);
  flags.particles = absl::GetFlag(FLAGS_particles);
  flags.planner = absl::GetFlag(FLAGS_planner);
  flags.planner_flags.rollout_policy = absl::GetFlag(FLAGS_rollout_policy);
  flags.planner_flags.leaf_value = absl::GetFlag(FLAGS_leaf_value);
  flags.planner_flags.condition_on_survival = absl::GetFlag(FLAGS_condition_on_survival);
  flags.planner_flags.preset = absl::GetFlag(FLAGS_planner_preset);
  return flags;
}

absl::Status ApplySessionFlags(SessionSettings* settings) {
  return ApplySessionFlagValues(SessionFlagsFromCommandLine(), settings);
}

}  // namespace rbplan::client
