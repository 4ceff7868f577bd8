#ifndef RBPLAN_CLIENT_LOAD_LOAD_REPORT_H_
#define RBPLAN_CLIENT_LOAD_LOAD_REPORT_H_

// The load report, in the manner of ghz's summary: count, total time,
// slowest/fastest/average, requests/s, latency percentiles and an ASCII
// histogram of the accepted calls, refusals apart with their own latency,
// status codes and example errors, then per-RPC, server-side and setup
// figures. As text for people and JSON for scripts (the same numbers).

#include <optional>
#include <string>

#include "client/load/load_driver.h"

namespace rbplan::load {

// The --max-p99 verdict on the accepted calls' p99. With no accepted call at
// all the SLO cannot have been met.
struct SloVerdict {
  bool checked = false;  // --max-p99 given
  bool met = true;
  double limit_ms = 0.0;
  std::optional<double> p99_ms;  // unset: no accepted call
};
SloVerdict CheckSlo(const LoadResult& result);

std::string FormatTextReport(const LoadResult& result);
std::string FormatJsonReport(const LoadResult& result);

// The ghz-style histogram: `bins` equal-width bins from the fastest to the
// slowest value, each labelled by its upper bound in ms, with a bar of at most
// `width` characters scaled to the fullest bin.
std::string FormatAsciiHistogram(const LatencyHistogram& histogram, int bins = 10, int width = 40);

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_LOAD_REPORT_H_
