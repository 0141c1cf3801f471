#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/commands.hpp"
#include "app/outputs.hpp"
#include "app/scenario_setup.hpp"
#include "core/estimator_registry.hpp"
#include "metrics/montecarlo.hpp"
#include "results/results.hpp"
#include "sim/run_filters.hpp"

namespace slamlab {
namespace {

nlohmann::ordered_json spread_json(const Spread& s) {
  return {{"mean", s.mean}, {"std", s.std}, {"min", s.min}, {"max", s.max}};
}

// One run of the series: the same as `slamlab run --no-frames`, without writing.
std::vector<FilterMetrics> one_run(const Scenario& scenario, std::uint64_t seed) {
  SimulationOptions sim = scenario.sim;
  sim.seed = seed;
  const SimulatedRun run = simulate(sim);
  FilterRunOptions options;
  options.problem = scenario.problem;
  options.filters = scenario.filters;
  options.unscented = scenario.unscented;
  options.snapshot_every = std::max<int>(1, static_cast<int>(run.steps.size()));
  const RunRecord record = run_filters(sim, run, options);
  std::vector<FilterMetrics> metrics;
  for (const FilterTrack& t : record.filters) {
    FilterMetrics m = compute_metrics(record, t);
    m.landmarks.clear();  // not summarized; keeps N runs' memory small
    metrics.push_back(std::move(m));
  }
  return metrics;
}

}  // namespace

int montecarlo_command(const MonteCarloArgs& args) {
  const Scenario scenario = load_with_overrides(args.scenario_path, args.filters, args.seed);
  const std::string out_dir = output_dir_for(scenario, args.out_dir);
  OutputFolder folder(out_dir);
  // The folder may hold a run's results too (the same default folder): they stay.
  folder.keep([](const std::filesystem::path& relative) {
    return relative != "montecarlo.json" && relative != "montecarlo_nees.csv";
  });
  const std::uint64_t first_seed = scenario.sim.seed;

  // Each run depends on its seed only and lands in its own slot, so the summary is the same
  // for any number of jobs.
  std::vector<std::vector<FilterMetrics>> runs(static_cast<std::size_t>(args.runs));
  std::atomic<int> next{0}, done{0};
  Progress progress(args.progress, "montecarlo");
  auto worker = [&] {
    for (int i = next++; i < args.runs; i = next++) {
      runs[static_cast<std::size_t>(i)] = one_run(scenario, first_seed + static_cast<unsigned>(i));
      progress.update(++done, args.runs);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < std::min(args.jobs, args.runs); ++j) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  progress.finish();

  const std::vector<MonteCarloFilterSummary> summary = summarize_monte_carlo(runs);
  nlohmann::ordered_json j;
  j["scenario"] = scenario.name;
  j["mode"] = problem_name(scenario.problem);
  j["runs"] = args.runs;
  j["first_seed"] = first_seed;
  j["command_line"] = args.command_line;
  nlohmann::ordered_json filters = nlohmann::ordered_json::object();
  std::string nees_csv = "filter,step,runs,average_nees,band_lower,band_upper\n";
  for (const MonteCarloFilterSummary& s : summary) {
    nlohmann::ordered_json f;
    f["runs"] = s.runs;
    f["diverged"] = s.diverged;
    f["position_rmse_m"] = spread_json(s.position_rmse_m);
    f["heading_rmse_rad"] = spread_json(s.heading_rmse_rad);
    f["final_position_error_m"] = spread_json(s.final_position_error_m);
    f["landmark_rmse_m"] = s.landmark_rmse_m ? spread_json(*s.landmark_rmse_m) : nullptr;
    f["anees"] = s.anees ? nlohmann::ordered_json(*s.anees) : nullptr;
    f["anees_band_95"] = {s.band.lower, s.band.upper};
    f["anees_in_band"] = s.anees ? nlohmann::ordered_json(s.band.contains(*s.anees)) : nullptr;
    f["steps_in_band"] = s.steps_in_band ? nlohmann::ordered_json(*s.steps_in_band) : nullptr;
    f["nees_undefined_steps"] = s.nees_undefined_steps;
    auto number = [](const std::optional<double>& v) {
      return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    };
    f["anis"] = number(s.nis.anis());
    f["anis_expected"] = number(s.nis.anis_expected());
    const std::optional<ChiSquareBand> anis_band = s.nis.anis_band();
    f["anis_band_95"] = anis_band ? nlohmann::ordered_json{anis_band->lower, anis_band->upper}
                                  : nlohmann::ordered_json(nullptr);
    f["nis_in_95_band"] = number(s.nis.in_95_band());
    f["nis_steps"] = s.nis.steps;
    filters[s.name] = f;
    for (std::size_t k = 0; k < s.nees_by_step.size(); ++k) {
      if (s.runs_by_step[k] == 0) continue;
      const ChiSquareBand band = chi_square_band(3, s.runs_by_step[k]);
      nees_csv += s.name + "," + std::to_string(k) + "," + std::to_string(s.runs_by_step[k]) + "," +
                  format_double(s.nees_by_step[k]) + "," + format_double(band.lower) + "," +
                  format_double(band.upper) + "\n";
    }
  }
  j["filters"] = filters;
  nlohmann::ordered_json per_run = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    nlohmann::ordered_json r;
    r["seed"] = first_seed + i;
    for (const FilterMetrics& m : runs[i]) {
      r[m.name] = {{"status", track_status_name(m.status)},
                   {"position_rmse_m", m.position_rmse_m},
                   {"landmark_rmse_m",
                    m.landmark_rmse_m ? nlohmann::ordered_json(*m.landmark_rmse_m) : nullptr},
                   {"anees", m.anees ? nlohmann::ordered_json(*m.anees) : nullptr},
                   {"nees_undefined_steps", m.nees_undefined_steps},
                   {"anis", m.nis.anis() ? nlohmann::ordered_json(*m.nis.anis()) : nullptr}};
    }
    per_run.push_back(r);
  }
  j["per_run"] = per_run;

  const std::filesystem::path staging(folder.staging());
  write_file_atomically((staging / "montecarlo.json").string(), j.dump(2) + "\n");
  write_file_atomically((staging / "montecarlo_nees.csv").string(), nees_csv);
  folder.commit();
  const std::filesystem::path dir(out_dir);
  for (const MonteCarloFilterSummary& s : summary) {
    std::printf("%s: position RMSE %.4f +- %.4f m, ANEES %s (95%% band %.3f..%.3f)%s\n",
                s.name.c_str(), s.position_rmse_m.mean, s.position_rmse_m.std,
                s.anees ? format_double(std::round(*s.anees * 1000) / 1000).c_str() : "n/a",
                s.band.lower, s.band.upper,
                s.diverged ? (", " + std::to_string(s.diverged) + " diverged").c_str() : "");
  }
  std::printf("results in %s\n", (dir / "montecarlo.json").c_str());
  return 0;
}

}  // namespace slamlab
