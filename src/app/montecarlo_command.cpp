#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/montecarlo_output.hpp"
#include "app/outputs.hpp"
#include "app/scenario_setup.hpp"
#include "io/atomic_file.hpp"

namespace slamlab {

int montecarlo_command(const MonteCarloArgs& args) {
  const Scenario scenario = load_with_overrides(args.scenario_path, args.filters, args.seed);
  const std::string out_dir = output_dir_for(scenario, args.out_dir);
  const std::optional<Shard> shard =
      args.shard.empty() ? std::nullopt : std::optional<Shard>(parse_shard(args.shard));
  MonteCarloSetup setup;
  setup.scenario = scenario.name;
  setup.mode = problem_name(scenario.problem);
  setup.runs = args.runs;
  setup.first_seed = scenario.sim.seed;
  setup.command_line = args.command_line;
  setup.description = scenario.description;
  setup.dt_s = scenario.sim.dt_s;

  const std::vector<long> items = shard_items(args.runs, shard.value_or(Shard{}));
  std::vector<std::vector<FilterMetrics>> runs(static_cast<std::size_t>(args.runs));
  auto run_all = [&] {
    for_each_item(items, args.jobs, args.progress, "montecarlo", [&](long i) {
      runs[static_cast<std::size_t>(i)] =
          monte_carlo_run(scenario, setup.first_seed + static_cast<std::uint64_t>(i));
    });
  };

  if (shard) {
    const std::string path = part_path(out_dir, "montecarlo", *shard);
    run_all();
    std::vector<std::pair<long, nlohmann::json>> records;
    for (long i : items) records.emplace_back(i, sample_json(runs[static_cast<std::size_t>(i)]));
    const nlohmann::json setup_json = monte_carlo_setup_json(setup);
    const std::string identity = identity_hash("montecarlo\n" + scenario_identity_text(scenario) +
                                               "runs " + std::to_string(args.runs));
    write_file_atomically(
        path,
        make_part("montecarlo", identity, *shard, args.runs, setup_json, records).dump() + "\n");
    std::printf("shard %d of %d (%zu of %d runs) in %s\n", shard->index, shard->count, items.size(),
                args.runs, path.c_str());
    return 0;
  }

  OutputFolder folder(out_dir);
  // The folder may hold a run's results too (the same default folder): they stay.
  folder.keep([](const std::filesystem::path& relative) {
    return !is_monte_carlo_output(relative.generic_string());
  });
  run_all();
  const std::filesystem::path staging(folder.staging());
  write_monte_carlo_outputs(setup, runs, staging.string());
  folder.commit();
  print_monte_carlo_summary(runs);
  std::printf("results in %s\n", (std::filesystem::path(out_dir) / "montecarlo.json").c_str());
  return 0;
}

}  // namespace slamlab
