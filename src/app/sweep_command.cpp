#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/montecarlo_output.hpp"
#include "app/outputs.hpp"
#include "app/scenario_setup.hpp"
#include "app/sweep.hpp"
#include "io/atomic_file.hpp"

namespace slamlab {

int sweep_command(const SweepArgs& args) {
  Scenario base = load_scenario(args.scenario_path);
  apply_overrides(&base, args.filters, args.seed);
  const std::optional<Shard> shard =
      args.shard.empty() ? std::nullopt : std::optional<Shard>(parse_shard(args.shard));
  if (args.vary.empty() || args.vary.size() > 2) {
    throw UsageError("--vary: give one key, or two for a grid");
  }
  SweepSetup setup;
  for (const std::string& v : args.vary) setup.keys.push_back(parse_vary(v));
  if (setup.keys.size() == 2 && setup.keys[0].key == setup.keys[1].key) {
    throw UsageError("--vary " + setup.keys[0].key + ": the key is given twice");
  }
  setup.base.scenario = base.name;
  setup.base.mode = problem_name(base.problem);
  setup.base.runs = args.runs;
  setup.base.first_seed = base.sim.seed;
  setup.base.command_line = args.command_line;
  setup.base.description = base.description;
  setup.base.dt_s = base.sim.dt_s;

  // Every cell is the scenario file with its values written in, read by the loader with all
  // its checks: a value the key refuses gets the loader's message, before any work.
  const nlohmann::ordered_json document = nlohmann::ordered_json::parse(base.source_text);
  const int cell_count = setup.cell_count();
  std::vector<Scenario> cells;
  for (int c = 0; c < cell_count; ++c) {
    const std::vector<nlohmann::json> values = setup.cell_values(c);
    nlohmann::ordered_json edited = document;
    std::string label;
    for (std::size_t k = 0; k < values.size(); ++k) {
      set_json_path(&edited, setup.keys[k].key, values[k]);
      label += (label.empty() ? "" : " ") + setup.keys[k].key + "=" +
               (values[k].is_string() ? values[k].get<std::string>() : values[k].dump());
    }
    const std::string where = "--vary " + label + " (cell " + std::to_string(c + 1) + " of " +
                              std::to_string(cell_count) + "): ";
    Scenario s;
    try {
      s = parse_scenario(edited.dump(2) + "\n", args.scenario_path);
      apply_overrides(&s, args.filters, args.seed);
    } catch (const ScenarioError& e) {
      throw UsageError(where + e.what());
    } catch (const UsageError& e) {
      throw UsageError(where + e.what());
    }
    if (s.filters != base.filters || s.problem != base.problem || s.sim.seed != base.sim.seed) {
      throw UsageError(where +
                       "changes the mode, the estimators or the seed; a sweep compares "
                       "the same estimators on the same seeds");
    }
    cells.push_back(std::move(s));
  }

  const std::string out_dir = args.out_dir.empty() ? "out/" + base.name + "-sweep" : args.out_dir;
  const long items = static_cast<long>(cell_count) * args.runs;
  const std::vector<long> mine = shard_items(items, shard.value_or(Shard{}));
  SweepResult result;
  result.setup = setup;
  result.runs.assign(static_cast<std::size_t>(cell_count),
                     std::vector<std::vector<FilterMetrics>>(static_cast<std::size_t>(args.runs)));
  auto run_all = [&] {
    for_each_item(mine, args.jobs, args.progress, "sweep", [&](long item) {
      const long c = item / args.runs, i = item % args.runs;
      result.runs[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)] =
          monte_carlo_run(cells[static_cast<std::size_t>(c)],
                          setup.base.first_seed + static_cast<std::uint64_t>(i));
    });
  };

  if (shard) {
    const std::string path = part_path(out_dir, "sweep", *shard);
    run_all();
    std::vector<std::pair<long, nlohmann::json>> records;
    for (long item : mine) {
      records.emplace_back(item,
                           sample_json(result.runs[static_cast<std::size_t>(item / args.runs)]
                                                  [static_cast<std::size_t>(item % args.runs)]));
    }
    nlohmann::json keys = nlohmann::json::array();
    for (const VaryKey& k : setup.keys) keys.push_back({{"key", k.key}, {"values", k.values}});
    const std::string identity = identity_hash("sweep\n" + scenario_identity_text(base) + "runs " +
                                               std::to_string(args.runs) + "\nvary " + keys.dump());
    write_file_atomically(
        path, make_part("sweep", identity, *shard, items, sweep_setup_json(setup), records).dump() +
                  "\n");
    std::printf("shard %d of %d (%zu of %ld runs) in %s\n", shard->index, shard->count, mine.size(),
                items, path.c_str());
    return 0;
  }

  OutputFolder folder(out_dir);
  folder.keep(
      [](const std::filesystem::path& relative) { return !is_sweep_output(relative.string()); });
  run_all();
  write_sweep_outputs(result, folder.staging());
  folder.commit();
  print_sweep_summary(result);
  std::printf("results in %s\n", (std::filesystem::path(out_dir) / "sweep.json").c_str());
  return 0;
}

}  // namespace slamlab
