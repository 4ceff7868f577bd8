#ifndef RBPLAN_SIM_SIM_CSV_H_
#define RBPLAN_SIM_SIM_CSV_H_

// The CSV files of rbplan-sim: one row per step (--steps_csv) and one row per
// episode (--episodes_csv), a header first, RFC 4180 quoting, numbers with
// enough digits to compare runs. Columns are documented in docs/SIMULATOR.md;
// a new column is added at the end so that scripts reading by position keep
// working.

#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/sim_records.h"

namespace rbplan::sim {

std::vector<std::string> StepCsvColumns();
std::vector<std::string> EpisodeCsvColumns();
// One row each, without the line end.
std::string StepCsvRow(const StepRecord& step);
std::string EpisodeCsvRow(const EpisodeRecord& episode);

// A CSV file open for writing; the header goes out on Create. Not
// thread-safe: the runner writes from one place, in episode order.
class CsvFile {
 public:
  static absl::StatusOr<std::unique_ptr<CsvFile>> Create(const std::string& path,
                                                         const std::vector<std::string>& columns);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;

  absl::Status WriteRow(const std::string& row);
  // Flushes and closes; reports a write error (a full disk) the rows hid.
  absl::Status Close();

 private:
  CsvFile(std::string path, std::FILE* file) : path_(std::move(path)), file_(file) {}
  std::string path_;
  std::FILE* file_;
};

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_SIM_CSV_H_
