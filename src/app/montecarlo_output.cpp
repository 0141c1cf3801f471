#include "app/montecarlo_output.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <thread>

#include "app/commands.hpp"
#include "io/atomic_file.hpp"
#include "render/montecarlo_report.hpp"
#include "results/results.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace slamlab {

std::vector<FilterMetrics> monte_carlo_run(const Scenario& scenario, std::uint64_t seed) {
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

void for_each_item(const std::vector<long>& items, int jobs, ProgressMode progress_mode,
                   const std::string& label, const std::function<void(long item)>& work) {
  const long total = static_cast<long>(items.size());
  std::atomic<long> next{0};
  std::atomic<int> done{0};
  Progress progress(progress_mode, label);
  auto worker = [&] {
    for (long i = next++; i < total; i = next++) {
      work(items[static_cast<std::size_t>(i)]);
      progress.update(++done, static_cast<int>(total));
    }
  };
  std::vector<std::thread> pool;
  for (long j = 1; j < std::min<long>(jobs, total); ++j) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  progress.finish();
}

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  auto whole = [](const std::string& s, int* out) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
      return false;
    *out = std::stoi(s);
    return true;
  };
  Shard shard;
  if (slash == std::string::npos || !whole(text.substr(0, slash), &shard.index) ||
      !whole(text.substr(slash + 1), &shard.count) || shard.count < 1 || shard.index < 1 ||
      shard.index > shard.count) {
    throw UsageError("--shard: expected K/N with 1 <= K <= N (e.g. 2/8), found '" + text + "'");
  }
  return shard;
}

std::vector<long> shard_items(long count, const Shard& shard) {
  std::vector<long> items;
  for (long i = shard.index - 1; i < count; i += shard.count) items.push_back(i);
  return items;
}

nlohmann::ordered_json monte_carlo_filter_json(const MonteCarloFilterSummary& s) {
  auto spread_json = [](const Spread& v) {
    return nlohmann::ordered_json{{"mean", v.mean}, {"std", v.std}, {"min", v.min}, {"max", v.max}};
  };
  auto number = [](const std::optional<double>& v) {
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
  };
  nlohmann::ordered_json f;
  f["runs"] = s.runs;
  f["diverged"] = s.diverged;
  f["position_rmse_m"] = spread_json(s.position_rmse_m);
  f["heading_rmse_rad"] = spread_json(s.heading_rmse_rad);
  f["final_position_error_m"] = spread_json(s.final_position_error_m);
  f["landmark_rmse_m"] = s.landmark_rmse_m ? spread_json(*s.landmark_rmse_m) : nullptr;
  f["anees"] = number(s.anees);
  f["anees_band_95"] = {s.band.lower, s.band.upper};
  f["anees_in_band"] = s.anees ? nlohmann::ordered_json(s.band.contains(*s.anees)) : nullptr;
  f["steps_in_band"] = number(s.steps_in_band);
  f["nees_undefined_steps"] = s.nees_undefined_steps;
  f["anis"] = number(s.nis.anis());
  f["anis_expected"] = number(s.nis.anis_expected());
  const std::optional<ChiSquareBand> anis_band = s.nis.anis_band();
  f["anis_band_95"] = anis_band ? nlohmann::ordered_json{anis_band->lower, anis_band->upper}
                                : nlohmann::ordered_json(nullptr);
  f["nis_in_95_band"] = number(s.nis.in_95_band());
  f["nis_steps"] = s.nis.steps;
  return f;
}

std::vector<std::pair<std::string, std::string>> monte_carlo_files(
    const MonteCarloSetup& setup, const std::vector<std::vector<FilterMetrics>>& runs) {
  const std::vector<MonteCarloFilterSummary> summary = summarize_monte_carlo(runs);
  nlohmann::ordered_json j;
  j["scenario"] = setup.scenario;
  j["mode"] = setup.mode;
  j["runs"] = setup.runs;
  j["first_seed"] = setup.first_seed;
  j["command_line"] = setup.command_line;
  nlohmann::ordered_json filters = nlohmann::ordered_json::object();
  std::string nees_csv = "filter,step,runs,average_nees,band_lower,band_upper\n";
  for (const MonteCarloFilterSummary& s : summary) {
    filters[s.name] = monte_carlo_filter_json(s);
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
    r["seed"] = setup.first_seed + i;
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
  return {{"montecarlo.json", j.dump(2) + "\n"}, {"montecarlo_nees.csv", nees_csv}};
}

void write_monte_carlo_outputs(const MonteCarloSetup& setup,
                               const std::vector<std::vector<FilterMetrics>>& runs,
                               const std::string& dir) {
  for (const auto& [name, bytes] : monte_carlo_files(setup, runs)) {
    write_file_atomically((std::filesystem::path(dir) / name).string(), bytes);
  }
  const render::MonteCarloReportInput report{
      setup.scenario,     setup.mode,       setup.description,
      setup.runs,         setup.first_seed, setup.dt_s,
      setup.command_line, SLAMLAB_VERSION,  summarize_monte_carlo(runs)};
  std::string error;
  if (!render::write_montecarlo_report(report, dir, &error)) throw std::runtime_error(error);
}

bool is_monte_carlo_output(const std::string& relative) {
  return relative == "montecarlo.json" || relative == "montecarlo_nees.csv" ||
         relative.rfind("montecarlo_report.", 0) == 0 ||
         relative.rfind("figures/montecarlo_nees.", 0) == 0;
}

nlohmann::json monte_carlo_setup_json(const MonteCarloSetup& setup) {
  return {{"scenario", setup.scenario},
          {"mode", setup.mode},
          {"runs", setup.runs},
          {"first_seed", setup.first_seed},
          {"command_line", setup.command_line},
          {"description", setup.description},
          {"dt_s", setup.dt_s}};
}

MonteCarloSetup monte_carlo_setup_from_json(const nlohmann::json& j, const std::string& where) {
  MonteCarloSetup setup;
  try {
    setup.scenario = j.at("scenario").get<std::string>();
    setup.mode = j.at("mode").get<std::string>();
    setup.runs = j.at("runs").get<int>();
    setup.first_seed = j.at("first_seed").get<std::uint64_t>();
    setup.command_line = j.at("command_line").get<std::string>();
    setup.description = j.at("description").get<std::string>();
    setup.dt_s = j.at("dt_s").get<double>();
  } catch (const nlohmann::json::exception&) {
    throw UsageError(where + ": malformed setup");
  }
  return setup;
}

void print_monte_carlo_summary(const std::vector<std::vector<FilterMetrics>>& runs) {
  for (const MonteCarloFilterSummary& s : summarize_monte_carlo(runs)) {
    std::printf("%s: position RMSE %.4f +- %.4f m, ANEES %s (95%% band %.3f..%.3f)%s\n",
                s.name.c_str(), s.position_rmse_m.mean, s.position_rmse_m.std,
                s.anees ? format_double(std::round(*s.anees * 1000) / 1000).c_str() : "n/a",
                s.band.lower, s.band.upper,
                s.diverged ? (", " + std::to_string(s.diverged) + " diverged").c_str() : "");
  }
}

namespace {

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json sample_json(const std::vector<FilterMetrics>& run) {
  nlohmann::json out = nlohmann::json::array();
  for (const FilterMetrics& m : run) {
    nlohmann::json nees = nlohmann::json::array();
    for (double v : m.nees)
      nees.push_back(std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v));
    out.push_back({{"name", m.name},
                   {"status", static_cast<int>(m.status)},
                   {"position_rmse_m", m.position_rmse_m},
                   {"heading_rmse_rad", m.heading_rmse_rad},
                   {"final_position_error_m", m.final_position_error_m},
                   {"landmark_rmse_m", optional_json(m.landmark_rmse_m)},
                   {"anees", optional_json(m.anees)},
                   {"nees_undefined_steps", m.nees_undefined_steps},
                   {"nis", {m.nis.steps, m.nis.sum, m.nis.dof_sum, m.nis.inside}},
                   {"runtime_us_per_step", m.runtime_us_per_step},
                   {"nees", nees}});
  }
  return out;
}

std::vector<FilterMetrics> sample_from_json(const nlohmann::json& j, const std::string& where) {
  std::vector<FilterMetrics> out;
  try {
    for (const nlohmann::json& f : j.at("filters")) {
      FilterMetrics m;
      m.name = f.at("name").get<std::string>();
      const int status = f.at("status").get<int>();
      if (status != static_cast<int>(TrackStatus::kOk) &&
          status != static_cast<int>(TrackStatus::kDiverged)) {
        throw UsageError(where + ": unknown status " + std::to_string(status));
      }
      m.status = static_cast<TrackStatus>(status);
      m.position_rmse_m = f.at("position_rmse_m").get<double>();
      m.heading_rmse_rad = f.at("heading_rmse_rad").get<double>();
      m.final_position_error_m = f.at("final_position_error_m").get<double>();
      if (!f.at("landmark_rmse_m").is_null())
        m.landmark_rmse_m = f["landmark_rmse_m"].get<double>();
      if (!f.at("anees").is_null()) m.anees = f["anees"].get<double>();
      m.nees_undefined_steps = f.at("nees_undefined_steps").get<int>();
      const nlohmann::json& nis = f.at("nis");
      m.nis.steps = nis.at(0).get<long>();
      m.nis.sum = nis.at(1).get<double>();
      m.nis.dof_sum = nis.at(2).get<long>();
      m.nis.inside = nis.at(3).get<long>();
      m.runtime_us_per_step = f.at("runtime_us_per_step").get<double>();
      for (const nlohmann::json& v : f.at("nees")) {
        m.nees.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>());
      }
      out.push_back(std::move(m));
    }
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(where + ": malformed record (" + e.what() + ")");
  }
  return out;
}

std::string identity_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string scenario_identity_text(const Scenario& scenario) {
  std::string text = nlohmann::json::parse(scenario.source_text).dump();
  text += "\nfilters";
  for (const std::string& f : scenario.filters) text += " " + f;
  text += "\nseed " + std::to_string(scenario.sim.seed) + "\n";
  return text;
}

nlohmann::json make_part(const std::string& kind, const std::string& identity, const Shard& shard,
                         long items, const nlohmann::json& setup,
                         const std::vector<std::pair<long, nlohmann::json>>& records) {
  nlohmann::json part;
  part["format"] = "slamlab part";
  part["kind"] = kind;
  part["version"] = SLAMLAB_VERSION;
  part["identity"] = identity;
  part["shard"] = shard.index;
  part["shards"] = shard.count;
  part["items"] = items;
  part["setup"] = setup;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [item, filters] : records)
    list.push_back({{"item", item}, {"filters", filters}});
  part["records"] = list;
  return part;
}

std::string part_file_name(const std::string& kind, const Shard& shard) {
  return kind + "_part_" + std::to_string(shard.index) + "_of_" + std::to_string(shard.count) +
         ".json";
}

std::string part_path(const std::string& out_dir, const std::string& kind, const Shard& shard) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir)) {
    throw UsageError("--out: cannot create the folder " + out_dir);
  }
  return (std::filesystem::path(out_dir) / part_file_name(kind, shard)).string();
}

}  // namespace slamlab
