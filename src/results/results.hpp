#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"  // write_file_atomically, for the writers and their callers
#include "metrics/metrics.hpp"
#include "record/number_text.hpp"  // format_double, for the writers and their callers
#include "record/run_record.hpp"

namespace slamlab {

// The machine-readable results of one run (shared/spec/cli.md).
std::string metrics_json(const RunRecord& record, const std::vector<FilterMetrics>& metrics);
std::string landmarks_csv(const std::vector<FilterMetrics>& metrics);
std::string trajectory_csv(const RunRecord& record, const std::vector<FilterMetrics>& metrics);
// The same bytes as trajectory_csv, a row at a time.
void write_trajectory_csv(std::ostream& out, const RunRecord& record,
                          const std::vector<FilterMetrics>& metrics);

// metrics.json, landmarks.csv and trajectory.csv into out_dir (created if missing).
void write_results(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                   const std::string& out_dir);

}  // namespace slamlab
