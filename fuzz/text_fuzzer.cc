// Fuzz target: the text parsers a caller or an operator feeds: the
// quadrature-rule spec (FilterConfig / PlannerConfig quadrature text), the
// --store spec, and the programs' flag parsers (the dash-to-underscore
// rewriting of every program's argv, and the enum and warm-up flags of
// rbplan-load, rbplan-sim and the session-config flags). The first byte picks
// the parser. Each must answer with a value or a status, never crash.

#include <cstddef>
#include <cstdint>
#include <string>

#include <vector>

#include "client/load/load_options.h"
#include "client/session_config.h"
#include "core/quadrature/quadrature_rule.h"
#include "core/util/command_line.h"
#include "server/store/session_store_factory.h"
#include "sim/sim_options.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rbplan;  // NOLINT: the fuzzer's entry point only
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 5) {
    case 0:
      ParseQuadratureSpec(text).IgnoreError();
      break;
    case 1: {
      server::StoreOptions options;
      options.store = text;
      server::ParseStoreSpec(options, absl::Minutes(1)).IgnoreError();
      break;
    }
    case 2: {
      // argv: the text split at NUL bytes, the program name first.
      std::vector<std::string> words = {"rbplan"};
      std::string word;
      for (char c : text) {
        if (c == '\0') {
          words.push_back(word);
          word.clear();
        } else {
          word += c;
        }
      }
      words.push_back(word);
      std::vector<const char*> argv;
      for (const std::string& w : words) argv.push_back(w.c_str());
      const std::vector<std::string> rewritten =
          WithUnderscoreFlagNames(static_cast<int>(argv.size()), argv.data());
      if (rewritten.size() != words.size()) __builtin_trap();
      break;
    }
    case 3:
      load::ParseLoadMode(text).IgnoreError();
      load::ParseReportFormat(text).IgnoreError();
      load::ParseWarmup(text).IgnoreError();
      sim::ParseSimMode(text).IgnoreError();
      break;
    default:
      client::ParseFilterKind(text).IgnoreError();
      client::ParsePlannerAlgorithm(text).IgnoreError();
      client::ParseRolloutPolicy(text).IgnoreError();
      client::ParseLeafValue(text).IgnoreError();
      break;
  }
  return 0;
}
