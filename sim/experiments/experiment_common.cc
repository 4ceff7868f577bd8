#include "sim/experiments/experiment_common.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace rbplan::sim::experiments {

uint64_t AgentSeed(uint64_t world_seed) {
  // splitmix64 of a salted world seed: neighbouring world seeds give
  // unrelated agent seeds, and no agent seed equals a world seed by design.
  uint64_t z = world_seed ^ 0xA6E47C5EEDULL;
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

absl::Status ParallelFor(int n, int threads, const std::function<absl::Status(int)>& task) {
  std::atomic<int> next{0};
  std::mutex mutex;
  int first_error_index = n;
  absl::Status first_error;
  const auto worker = [&]() {
    for (int i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      absl::Status status = task(i);
      if (!status.ok()) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (i < first_error_index) {
          first_error_index = i;
          first_error = std::move(status);
        }
      }
    }
  };
  const int workers = std::max(1, std::min(threads, n));
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(workers - 1));
  for (int t = 1; t < workers; ++t) pool.emplace_back(worker);
  worker();  // the calling thread is one of the workers
  for (std::thread& thread : pool) thread.join();
  return first_error;
}

double Mean(absl::Span<const double> values) {
  if (values.empty()) return 0.0;
  double sum = 0.0;
  for (const double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double StandardError(absl::Span<const double> values) {
  const size_t n = values.size();
  if (n < 2) return 0.0;
  const double mean = Mean(values);
  double squares = 0.0;
  for (const double v : values) squares += (v - mean) * (v - mean);
  return std::sqrt(squares / static_cast<double>(n - 1) / static_cast<double>(n));
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t mid = values.size() / 2;
  return values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

void CsvTable::AddRow(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }

absl::Status CsvTable::Write(const std::string& path) const {
  std::ofstream out(path, std::ios::trunc);
  if (!out) return absl::UnavailableError(absl::StrCat("cannot write ", path));
  out << absl::StrJoin(header_, ",") << "\n";
  for (const auto& row : rows_) {
    if (row.size() != header_.size()) {
      return absl::InternalError(absl::StrCat(path, ": a row has ", row.size(), " cells, the header ",
                                              header_.size()));
    }
    out << absl::StrJoin(row, ",") << "\n";
  }
  out.close();
  if (!out) return absl::UnavailableError(absl::StrCat("error writing ", path));
  return absl::OkStatus();
}

std::string Cell(double value) { return absl::StrFormat("%.6g", value); }
std::string Cell(int64_t value) { return absl::StrCat(value); }

int CsvData::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

absl::StatusOr<CsvData> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": missing"));
  CsvData data;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    // Our cells never contain commas (labels use ':' and ' '), so a plain
    // split is the whole CSV grammar we write.
    std::vector<std::string> cells = absl::StrSplit(line, ',');
    if (first) {
      data.header = std::move(cells);
      first = false;
    } else {
      data.rows.push_back(std::move(cells));
    }
  }
  if (first) return absl::DataLossError(absl::StrCat(path, ": empty"));
  return data;
}

absl::Status CheckCsv(const std::string& path, int expected_rows,
                      const std::vector<std::string>& numeric_columns) {
  absl::StatusOr<CsvData> data = ReadCsv(path);
  if (!data.ok()) return data.status();
  const int rows = static_cast<int>(data->rows.size());
  if (expected_rows >= 0 ? rows != expected_rows : rows < -expected_rows) {
    return absl::DataLossError(absl::StrCat(path, ": ", rows, " rows, expected ",
                                            expected_rows >= 0 ? "" : "at least ",
                                            std::abs(expected_rows)));
  }
  std::vector<int> columns;
  for (const std::string& name : numeric_columns) {
    const int column = data->Column(name);
    if (column < 0) return absl::DataLossError(absl::StrCat(path, ": no column ", name));
    columns.push_back(column);
  }
  for (int r = 0; r < rows; ++r) {
    const auto& row = data->rows[static_cast<size_t>(r)];
    if (row.size() != data->header.size()) {
      return absl::DataLossError(absl::StrCat(path, ": row ", r + 1, " has ", row.size(),
                                              " cells, the header ", data->header.size()));
    }
    for (size_t c = 0; c < columns.size(); ++c) {
      double value = 0.0;
      const std::string& cell = row[static_cast<size_t>(columns[c])];
      if (!absl::SimpleAtod(cell, &value) || !std::isfinite(value)) {
        return absl::DataLossError(absl::StrCat(path, ": row ", r + 1, " column ",
                                                numeric_columns[c], " is not a finite number: '",
                                                cell, "'"));
      }
    }
  }
  return absl::OkStatus();
}

std::string OutputPath(const ExperimentSettings& settings, const std::string& file) {
  return absl::StrCat(settings.out_dir, "/", file);
}

std::pair<double, std::string> TimeToReach(std::vector<CurvePoint> curve, double target) {
  std::sort(curve.begin(), curve.end(),
            [](const CurvePoint& a, const CurvePoint& b) { return a.ms < b.ms; });
  if (curve.empty()) return {0.0, "never"};
  if (curve.front().reward >= target) return {curve.front().ms, "below-first-point"};
  for (size_t i = 1; i < curve.size(); ++i) {
    const CurvePoint& a = curve[i - 1];
    const CurvePoint& b = curve[i];
    if (a.reward < target && b.reward >= target) {
      const double t = (target - a.reward) / (b.reward - a.reward);
      return {a.ms + t * (b.ms - a.ms), "interpolated"};
    }
  }
  return {0.0, "never"};
}

}  // namespace rbplan::sim::experiments
