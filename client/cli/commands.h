#ifndef RBPLAN_CLIENT_CLI_COMMANDS_H_
#define RBPLAN_CLIENT_CLI_COMMANDS_H_

// The rbplan CLI's subcommands, one function of the client library each.
// main.cc turns flags into CommandOptions; nothing here reads a flag, so the
// commands can be called (and tested) without a command line.

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "client/cli/output.h"
#include "client/planning_client.h"
#include "client/session_config.h"

namespace rbplan::client::cli {

struct CommandOptions {
  OutputFormat output = OutputFormat::kText;
  CallOptions call;

  // create. Flags override the matching fields of config_json.
  std::string config_json;  // a SessionConfig as JSON, or "@path" to read it from a file
  std::string session_id;
  std::string filter;   // "rbpf", "sirpf"
  std::string planner;  // "rb-pomcpow", "pomcpow", "pomcpow-rb-sampled", "rb-pomcp", "pomcp"
  std::optional<int32_t> particles;
  std::optional<int32_t> threads;
  std::optional<uint64_t> seed;
  // --rollout-policy, --leaf-value, --condition-on-survival, --planner-preset.
  PlannerFlags planner_flags;

  // create: the session's defaults; plan: this plan's budget and cap.
  std::optional<absl::Duration> budget;
  std::optional<int64_t> iterations;

  // update
  std::optional<int32_t> action;
  // The model's numbers in its order, "r1,b1,r2,b2,..."; "nan" marks a value
  // not read (search_rescue's flat form: range, bearing, detection per
  // landmark).
  std::string observation;
  // search_rescue's structured observation (landmark_observation), instead
  // of `observation`: "LANDMARK:RANGE:BEARING,..." and "LANDMARK:0|1,...";
  // "none" for no reading (or no detection), "" when the flag is not given.
  std::string readings;
  std::string detections;
  // Unset: the session's current step, read with GetSession first.
  std::optional<int64_t> expected_step;

  // plan
  std::optional<int32_t> tree_depth;
  // Non-empty: also write the plan (its trees, the belief it was made from
  // and the session's map) to this file as the episode viewer's page
  // (docs/VIEWER.md).
  std::string html;

  // list
  int32_t page_size = 0;
  std::string page_token;
  bool all_pages = false;
};

// The names of the subcommands, for the usage text.
std::vector<std::string> CommandNames();

// Runs `command` with its positional `arguments` (after the command name) and
// writes the result to `out`. Errors come back as the server's status, or
// INVALID_ARGUMENT for a bad command line.
absl::Status RunCommand(absl::string_view command, const std::vector<std::string>& arguments,
                        const CommandOptions& options, PlanningClient& client, std::ostream& out);

// "1.5, -0.2,3" -> {1.5, -0.2, 3}; every value must be a finite number or
// "nan" (what a search_rescue observation's flat form sends for a value not
// read; whether NaN is allowed is the session's model's to say, so the
// server judges it).
absl::StatusOr<std::vector<double>> ParseObservation(absl::string_view text);

// --readings and --detections into one LandmarkObservation. `readings` is
// comma-separated LANDMARK:RANGE:BEARING pieces (a landmark index, an
// integer; range in m and bearing in rad, finite numbers), `detections`
// LANDMARK:0 or LANDMARK:1 pieces; either may be "none" (nothing) or ""
// (not given, also nothing). The syntax alone is checked here: a malformed
// piece is INVALID_ARGUMENT naming the flag, the piece and its position;
// whether a reading is plausible (a landmark the map has, a range within
// the sensing range, a detection after a scan) is the server's to judge.
absl::StatusOr<rbplan::v1::LandmarkObservation> ParseLandmarkObservation(
    absl::string_view readings, absl::string_view detections);

}  // namespace rbplan::client::cli

#endif  // RBPLAN_CLIENT_CLI_COMMANDS_H_
