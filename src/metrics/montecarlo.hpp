#pragma once

#include <optional>
#include <string>
#include <vector>

#include "metrics/chi_square.hpp"
#include "metrics/metrics.hpp"

namespace slamlab {

struct Spread {
  double mean = 0.0;
  double std = 0.0;  // sample standard deviation across runs (0 for one run)
  double min = 0.0;
  double max = 0.0;
};

// One filter over N Monte-Carlo runs.
struct MonteCarloFilterSummary {
  std::string name;
  int runs = 0;
  int diverged = 0;
  Spread position_rmse_m;
  Spread heading_rmse_rad;
  Spread final_position_error_m;
  std::optional<Spread> landmark_rmse_m;
  // Average pose NEES over runs and steps, and per step over the runs that defined it.
  std::optional<double> anees;
  ChiSquareBand band;                   // 95% interval of the N-run average of a 3-dof NEES
  std::optional<double> steps_in_band;  // fraction of steps whose N-run average lies in it
  std::vector<double> nees_by_step;     // NaN where no run defined it
  std::vector<int> runs_by_step;
  long nees_undefined_steps = 0;  // over the runs summarized (FilterMetrics)
  NisSummary nis;                 // over every update step of the runs summarized
};

// Runs are given in seed order; each inner vector has one FilterMetrics per filter, in the
// same order in every run. Diverged runs count in `diverged` and are left out of the rest.
std::vector<MonteCarloFilterSummary> summarize_monte_carlo(
    const std::vector<std::vector<FilterMetrics>>& runs);

}  // namespace slamlab
