#include "metrics/montecarlo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slamlab {
namespace {

Spread spread_of(const std::vector<double>& values) {
  Spread s;
  if (values.empty()) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  double sq = 0.0;
  for (double v : values) sq += (v - s.mean) * (v - s.mean);
  s.std = values.size() > 1 ? std::sqrt(sq / static_cast<double>(values.size() - 1)) : 0.0;
  auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo;
  s.max = *hi;
  return s;
}

}  // namespace

std::vector<MonteCarloFilterSummary> summarize_monte_carlo(
    const std::vector<std::vector<FilterMetrics>>& runs) {
  std::vector<MonteCarloFilterSummary> out;
  if (runs.empty()) return out;
  const std::size_t filters = runs.front().size();
  for (std::size_t f = 0; f < filters; ++f) {
    MonteCarloFilterSummary s;
    s.name = runs.front()[f].name;
    s.runs = static_cast<int>(runs.size());
    std::vector<double> position, heading, final_error, landmark;
    std::vector<double> nees_sum;
    std::vector<int> nees_count;
    double total_nees = 0.0;
    long total_count = 0;
    int good = 0;
    for (const std::vector<FilterMetrics>& run : runs) {
      const FilterMetrics& m = run[f];
      if (m.status != TrackStatus::kOk) {
        ++s.diverged;
        continue;
      }
      ++good;
      position.push_back(m.position_rmse_m);
      heading.push_back(m.heading_rmse_rad);
      final_error.push_back(m.final_position_error_m);
      if (m.landmark_rmse_m) landmark.push_back(*m.landmark_rmse_m);
      s.nees_undefined_steps += m.nees_undefined_steps;
      s.nis.add(m.nis);
      if (nees_sum.size() < m.nees.size()) {
        nees_sum.resize(m.nees.size(), 0.0);
        nees_count.resize(m.nees.size(), 0);
      }
      for (std::size_t k = 0; k < m.nees.size(); ++k) {
        if (std::isnan(m.nees[k])) continue;
        nees_sum[k] += m.nees[k];
        ++nees_count[k];
        total_nees += m.nees[k];
        ++total_count;
      }
    }
    s.position_rmse_m = spread_of(position);
    s.heading_rmse_rad = spread_of(heading);
    s.final_position_error_m = spread_of(final_error);
    if (!landmark.empty()) s.landmark_rmse_m = spread_of(landmark);
    s.band = chi_square_band(3, std::max(1, good));
    if (total_count > 0) s.anees = total_nees / static_cast<double>(total_count);

    // Steps reached by every run: paths end at slightly different steps with noise, and an
    // average over fewer runs would need another band.
    int inside = 0, judged = 0;
    s.nees_by_step.assign(nees_sum.size(), std::numeric_limits<double>::quiet_NaN());
    s.runs_by_step = nees_count;
    for (std::size_t k = 0; k < nees_sum.size(); ++k) {
      if (nees_count[k] == 0) continue;
      s.nees_by_step[k] = nees_sum[k] / nees_count[k];
      if (nees_count[k] != good) continue;
      ++judged;
      if (s.band.contains(s.nees_by_step[k])) ++inside;
    }
    if (judged > 0) s.steps_in_band = static_cast<double>(inside) / judged;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace slamlab
