#pragma once

// The Monte Carlo report: montecarlo_report.html, montecarlo_report.pdf and
// figures/montecarlo_nees.png|svg|pdf, drawn from the summary alone (no run record), so a
// summary merged from partial results gives the same files. Same input, same bytes: no date,
// the PDF's dates fixed. Named apart from report.html because `montecarlo` and `run` share
// their default folder.

#include <cstdint>
#include <string>
#include <vector>

#include "metrics/montecarlo.hpp"

namespace slamlab::render {

struct MonteCarloReportInput {
  std::string scenario;
  std::string mode;  // "localization" or "slam"
  std::string description;
  int runs = 0;
  std::uint64_t first_seed = 0;
  double dt_s = 0.0;  // NEES is plotted against time step * dt_s; 0: against the step
  std::string command_line;
  std::string version;
  std::vector<MonteCarloFilterSummary> filters;
};

// The files above into out_dir (which exists), each written atomically. Fails with the reason.
bool write_montecarlo_report(const MonteCarloReportInput& input, const std::string& out_dir,
                             std::string* error);

}  // namespace slamlab::render
