// Fuzz target: the text parsers a caller or an operator feeds: the
// quadrature-rule spec (FilterConfig / PlannerConfig quadrature text) and
// the --store spec. The first byte picks the parser. Each must answer with a
// value or a status, never crash.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/quadrature/quadrature_rule.h"
#include "server/store/session_store_factory.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rbplan;  // NOLINT: the fuzzer's entry point only
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0) {
    ParseQuadratureSpec(text).IgnoreError();
  } else {
    server::StoreOptions options;
    options.store = text;
    server::ParseStoreSpec(options, absl::Minutes(1)).IgnoreError();
  }
  return 0;
}
