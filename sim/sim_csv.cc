#include "sim/sim_csv.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "sim/sim_report.h"

namespace rbplan::sim {
namespace {

// %.17g round-trips a double: a CSV read back gives the very numbers the run
// saw, so two runs can be compared exactly.
std::string Number(double value) { return absl::StrFormat("%.17g", value); }

std::string Text(const std::string& value) {
  if (value.find_first_of(",\"\r\n") == std::string::npos) return value;
  std::string quoted = "\"";
  for (char c : value) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

}  // namespace

std::vector<std::string> StepCsvColumns() {
  return {"episode",    "step",        "true_x",      "true_y",      "true_theta",
          "action",     "action_name", "reward",      "mean_x",      "mean_y",
          "mean_theta", "cov_x_x",     "cov_x_y",     "cov_x_theta", "cov_y_x",
          "cov_y_y",    "cov_y_theta", "cov_theta_x", "cov_theta_y", "cov_theta_theta",
          "ess",        "resampled",   "plan_q",      "plan_visits", "plan_iterations",
          "plan_ms",    "call_ms",     "update"};
}

std::vector<std::string> EpisodeCsvColumns(bool landmarks) {
  std::vector<std::string> columns = {"episode", "world_seed", "session_seed",      "outcome",
                                      "steps",   "return",     "discounted_return", "upper_bound",
                                      "start_x", "start_y",    "start_theta",       "mean_plan_ms",
                                      "wall_s",  "session",    "retries",           "error"};
  // At the end, so that a script reading a localization file by position
  // reads a search-and-rescue one too.
  if (landmarks) columns.insert(columns.end(), {"victims_total", "victims_found", "scans"});
  return columns;
}

int VictimsTotal(const EpisodeRecord& episode) {
  int total = 0;
  for (const TrueLandmark& landmark : episode.final_landmarks) total += landmark.victim ? 1 : 0;
  return total;
}

int VictimsFound(const EpisodeRecord& episode) {
  int found = 0;
  for (const TrueLandmark& landmark : episode.final_landmarks) {
    found += landmark.victim && landmark.visited ? 1 : 0;
  }
  return found;
}

int Scans(const EpisodeRecord& episode) {
  int scans = 0;
  for (const StepRecord& step : episode.steps_log) scans += step.action_name == "scan" ? 1 : 0;
  return scans;
}

std::vector<std::string> LandmarkCsvColumns() {
  return {"episode",       "step",    "landmark", "true_x",  "true_y",
          "victim",        "visited", "distance", "mean_x",  "mean_y",
          "cov_x_x",       "cov_x_y", "cov_y_x",  "cov_y_y", "victim_probability",
          "belief_visited"};
}

std::vector<std::string> LandmarkCsvRows(const StepRecord& s) {
  std::vector<std::string> rows;
  rows.reserve(s.true_landmarks.size());
  // An unconfirmed step has no belief: its belief columns are NaN (and
  // belief_visited empty), as in the steps file.
  const bool known = s.belief_landmarks.size() == s.true_landmarks.size();
  constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  for (size_t n = 0; n < s.true_landmarks.size(); ++n) {
    const TrueLandmark& truth = s.true_landmarks[n];
    std::vector<std::string> fields = {absl::StrCat(s.episode),  absl::StrCat(s.step),
                                       absl::StrCat(n),          Number(truth.x),
                                       Number(truth.y),          truth.victim ? "1" : "0",
                                       truth.visited ? "1" : "0"};
    // From the true pose: what the sensing range and the scan radius apply to.
    fields.push_back(Number(std::hypot(truth.x - s.true_state[0], truth.y - s.true_state[1])));
    if (known) {
      const LandmarkBelief& belief = s.belief_landmarks[n];
      fields.push_back(Number(belief.x));
      fields.push_back(Number(belief.y));
      for (double v : belief.covariance) fields.push_back(Number(v));
      fields.push_back(Number(belief.victim_probability));
      fields.push_back(belief.visited ? "1" : "0");
    } else {
      for (int i = 0; i < 7; ++i) fields.push_back(Number(kUnknown));
      fields.push_back("");
    }
    rows.push_back(absl::StrJoin(fields, ","));
  }
  return rows;
}

std::string StepCsvRow(const StepRecord& s) {
  std::vector<std::string> fields = {absl::StrCat(s.episode), absl::StrCat(s.step)};
  for (double v : s.true_state) fields.push_back(Number(v));
  fields.push_back(absl::StrCat(s.action));
  fields.push_back(Text(s.action_name));
  fields.push_back(Number(s.reward));
  for (double v : s.belief_mean) fields.push_back(Number(v));
  for (double v : s.belief_covariance) fields.push_back(Number(v));
  fields.push_back(Number(s.ess));
  fields.push_back(s.resampled ? "1" : "0");
  fields.push_back(Number(s.plan_q));
  fields.push_back(absl::StrCat(s.plan_visits));
  fields.push_back(absl::StrCat(s.plan_iterations));
  fields.push_back(Number(s.plan_ms));
  fields.push_back(Number(s.call_ms));
  fields.push_back(StepUpdateName(s.update));
  return absl::StrJoin(fields, ",");
}

std::string EpisodeCsvRow(const EpisodeRecord& e, bool landmarks) {
  std::vector<std::string> fields = {absl::StrCat(e.episode),      absl::StrCat(e.world_seed),
                                     absl::StrCat(e.session_seed), EpisodeOutcomeText(e),
                                     absl::StrCat(e.steps),        Number(e.undiscounted_return),
                                     Number(e.discounted_return),  Number(e.upper_bound)};
  for (double v : e.start_state) fields.push_back(Number(v));
  fields.push_back(Number(e.steps > 0 ? e.total_plan_ms / e.steps : 0.0));
  fields.push_back(Number(e.wall_seconds));
  fields.push_back(Text(e.session));
  fields.push_back(absl::StrCat(e.retries));
  fields.push_back(Text(e.failed() ? e.status.ToString() : ""));
  if (landmarks) {
    fields.push_back(absl::StrCat(VictimsTotal(e)));
    fields.push_back(absl::StrCat(VictimsFound(e)));
    fields.push_back(absl::StrCat(Scans(e)));
  }
  return absl::StrJoin(fields, ",");
}

absl::StatusOr<std::unique_ptr<CsvFile>> CsvFile::Create(const std::string& path,
                                                         const std::vector<std::string>& columns) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) {
    return absl::NotFoundError(absl::StrCat("cannot write ", path, ": ", std::strerror(errno)));
  }
  std::unique_ptr<CsvFile> csv(new CsvFile(path, file));
  if (absl::Status s = csv->WriteRow(absl::StrJoin(columns, ",")); !s.ok()) return s;
  return csv;
}

CsvFile::~CsvFile() {
  if (file_ != nullptr) std::fclose(file_);
}

absl::Status CsvFile::WriteRow(const std::string& row) {
  if (file_ == nullptr) return absl::FailedPreconditionError(absl::StrCat(path_, " is closed"));
  // Flushed row by row: what was written survives the process being killed.
  if (std::fputs(row.c_str(), file_) < 0 || std::fputc('\n', file_) == EOF ||
      std::fflush(file_) != 0) {
    return absl::DataLossError(absl::StrCat("writing ", path_, ": ", std::strerror(errno)));
  }
  return absl::OkStatus();
}

absl::Status CsvFile::Close() {
  if (file_ == nullptr) return absl::OkStatus();
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed)
    return absl::DataLossError(absl::StrCat("writing ", path_, " failed"));
  return absl::OkStatus();
}

}  // namespace rbplan::sim
