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
// `landmarks`: the run's model maps landmarks (search and rescue,
// RunMapsLandmarks): the columns victims_total, victims_found and scans
// follow the others. Without, the file is what it was before models with
// landmarks existed, byte for byte.
std::vector<std::string> EpisodeCsvColumns(bool landmarks = false);
// One row each, without the line end.
std::string StepCsvRow(const StepRecord& step);
std::string EpisodeCsvRow(const EpisodeRecord& episode, bool landmarks = false);

// The episode's victims: landmarks that hold one, and those of them a scan
// has reported on (the model's reward is paid for those), after the last
// step played; and the steps whose action was the scan (action name
// "scan").
int VictimsTotal(const EpisodeRecord& episode);
int VictimsFound(const EpisodeRecord& episode);
int Scans(const EpisodeRecord& episode);

// --landmark_csv: one row per step per landmark (docs/SIMULATOR.md), the
// step's truth after it and its belief after the update.
std::vector<std::string> LandmarkCsvColumns();
// The step's rows (as many as it has landmarks), without line ends.
std::vector<std::string> LandmarkCsvRows(const StepRecord& step);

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
