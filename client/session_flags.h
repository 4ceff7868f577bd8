#ifndef RBPLAN_CLIENT_SESSION_FLAGS_H_
#define RBPLAN_CLIENT_SESSION_FLAGS_H_

// The session flags rbplan, rbplan-sim and rbplan-load all take: --filter,
// --particles, --planner, --rollout-policy, --leaf-value,
// --condition-on-survival and --planner-preset. They are defined once, here,
// so that their names, types, defaults and parsing cannot drift apart
// between the programs.
//
// Their help texts stay each program's own: each applies the flags to
// something else (the CLI to its create command, rbplan-sim to every
// episode's session, rbplan-load to the sessions it loads), and says so.
// A program hands its texts to SetSessionFlagHelp.
//
// The flags that the programs spell differently or give other defaults or
// meanings (--threads, rbplan-load's --planner-threads, --seed,
// --iterations, --config-json) stay in the programs.

#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "client/session_config.h"

namespace rbplan::client {

// What --help says of each session flag.
struct SessionFlagHelp {
  const char* filter = "";
  const char* particles = "";
  const char* planner = "";
  const char* rollout_policy = "";
  const char* leaf_value = "";
  const char* condition_on_survival = "";
  const char* planner_preset = "";
};

// Makes --help (and --helpfull) show `help` for the session flags. Call it
// before absl::ParseCommandLine, which prints the help; the strings must
// outlive the program (string literals).
void SetSessionFlagHelp(const SessionFlagHelp& help);

SessionFlags SessionFlagsFromCommandLine();

// The command line's session flags over `settings`
// (ApplySessionFlagValues of SessionFlagsFromCommandLine()).
absl::Status ApplySessionFlags(SessionSettings* settings);

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_SESSION_FLAGS_H_
