#ifndef RBPLAN_SIM_EXPERIMENTS_EXPERIMENT_COMMON_H_
#define RBPLAN_SIM_EXPERIMENTS_EXPERIMENT_COMMON_H_

// What every experiment of rbplan-experiments shares: its settings, the seed
// scheme, the worker pool over episodes, CSV output and the sanity check that
// reads a CSV back.

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"

namespace rbplan::sim::experiments {

// Settings shared by every experiment; each experiment derives its grid from
// `quick` (CI: few episodes, a reduced grid) or the full Section IV grid.
struct ExperimentSettings {
  std::string out_dir = "docs/results";
  int threads = 2;
  int episodes = 100;
  uint64_t base_seed = 1;
  bool quick = false;
  // Episodes of the expensive points of an experiment that has them
  // (sar_planning's largest budgets); 0: `episodes`. Their seeds are the
  // first of the same seeds, so that they stay paired with the rest.
  int heavy_episodes = 0;
  // The plug-ins an experiment on a plug-in model loads (light_dark_sweep);
  // empty: none.
  std::string model_plugin_dir;
};

// Episode i plays the world seeded base + i for every configuration (common
// random numbers: two points of a grid differ by the planner, not by the
// worlds). The agent's seed is derived from the world seed so that the
// belief's randomness is not the world's.
inline uint64_t WorldSeed(const ExperimentSettings& settings, int episode) {
  return settings.base_seed + static_cast<uint64_t>(episode);
}
uint64_t AgentSeed(uint64_t world_seed);

// Runs task(i) for i in [0, n) on `threads` worker threads. Tasks write their
// results into slot i of a caller-owned vector, so the results do not depend
// on the scheduling. Returns the first error a task returned (by index).
absl::Status ParallelFor(int n, int threads, const std::function<absl::Status(int)>& task);

// Summary statistics of a sample.
double Mean(absl::Span<const double> values);
// Standard error of the mean (sample standard deviation / √n); 0 for n < 2.
double StandardError(absl::Span<const double> values);
double Median(std::vector<double> values);

// A CSV table kept in memory and written at once: numbers print with enough
// digits to round-trip the quantities we report (%.6g).
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header) : header_(std::move(header)) {}
  // A row of already formatted cells; must match the header's width.
  void AddRow(std::vector<std::string> cells);
  int rows() const { return static_cast<int>(rows_.size()); }
  absl::Status Write(const std::string& path) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};
std::string Cell(double value);
std::string Cell(int64_t value);
inline std::string Cell(int value) { return Cell(static_cast<int64_t>(value)); }
inline std::string Cell(const std::string& value) { return value; }
inline std::string Cell(const char* value) { return value; }

// A CSV read back: the header and the rows as strings.
struct CsvData {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // Index of a column, or -1.
  int Column(const std::string& name) const;
};
absl::StatusOr<CsvData> ReadCsv(const std::string& path);

// The sanity check of an experiment's output: the file exists, has
// `expected_rows` rows (or at least `-expected_rows` when negative, for
// tables whose length depends on the episodes), every row has the header's
// width, and every column named in `numeric_columns` holds finite numbers.
// No timing is asserted: the machine may be loaded.
absl::Status CheckCsv(const std::string& path, int expected_rows,
                      const std::vector<std::string>& numeric_columns);

std::string OutputPath(const ExperimentSettings& settings, const std::string& file);

// A point of a reward-against-planning-time curve of one planner.
struct CurvePoint {
  double ms = 0.0;
  double reward = 0.0;
  std::string source;
};

// The smallest planning time at which the curve (points sorted by time,
// joined by straight lines) reaches `target`. Returns the time and how it
// was found: "interpolated", "below-first-point" (the cheapest point already
// reaches it: the time is an upper bound) or "never".
std::pair<double, std::string> TimeToReach(std::vector<CurvePoint> curve, double target);

}  // namespace rbplan::sim::experiments

#endif  // RBPLAN_SIM_EXPERIMENTS_EXPERIMENT_COMMON_H_
