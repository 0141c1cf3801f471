#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands.hpp"
#include "app/montecarlo_output.hpp"
#include "app/outputs.hpp"
#include "app/sweep.hpp"
#include "io/atomic_file.hpp"

namespace slamlab {
namespace {

struct Part {
  std::string path;
  nlohmann::json j;
};

Part read_part(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError(path + ": cannot read the part file");
  std::ostringstream text;
  text << in.rdbuf();
  Part p{path, {}};
  try {
    p.j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception&) {
    throw UsageError(path + ": not a slamlab part file (not JSON)");
  }
  auto has = [&](const char* key, bool (nlohmann::json::*is)() const noexcept) {
    return p.j.is_object() && p.j.contains(key) && (p.j[key].*is)();
  };
  if (!has("format", &nlohmann::json::is_string) || p.j["format"] != "slamlab part" ||
      !has("kind", &nlohmann::json::is_string) || !has("version", &nlohmann::json::is_string) ||
      !has("identity", &nlohmann::json::is_string) ||
      !has("shard", &nlohmann::json::is_number_unsigned) ||
      !has("shards", &nlohmann::json::is_number_unsigned) ||
      !has("items", &nlohmann::json::is_number_unsigned) ||
      !has("setup", &nlohmann::json::is_object) || !has("records", &nlohmann::json::is_array)) {
    throw UsageError(path + ": not a slamlab part file (written by montecarlo or sweep --shard)");
  }
  return p;
}

}  // namespace

int merge_command(const std::vector<std::string>& paths, const std::string& out_dir) {
  std::vector<Part> parts;
  for (const std::string& path : paths) parts.push_back(read_part(path));
  const Part& first = parts.front();
  const std::string kind = first.j["kind"];
  const int shards = first.j["shards"];
  const long items = first.j["items"];
  if (shards < 1 || items < 1 || items > 100000000) {
    throw UsageError(first.path + ": malformed part (shards " + std::to_string(shards) + ", runs " +
                     std::to_string(items) + ")");
  }
  for (const Part& p : parts) {
    if (p.j["version"] != SLAMLAB_VERSION) {
      throw UsageError(p.path + ": written by slamlab " + p.j["version"].get<std::string>() +
                       ", this is " SLAMLAB_VERSION "; run every shard with one version");
    }
    if (p.j["kind"] != kind || p.j["identity"] != first.j["identity"]) {
      throw UsageError(p.path + ": a part of other work than " + first.path +
                       " (another scenario, other overrides, runs or --vary)");
    }
    if (p.j["items"] != items) {
      throw UsageError(p.path + ": a part of other work than " + first.path +
                       " (another count of runs)");
    }
    if (p.j["shards"] != shards) {
      throw UsageError(p.path + ": one of " + std::to_string(p.j["shards"].get<int>()) +
                       " shards, " + first.path + " one of " + std::to_string(shards));
    }
  }
  std::map<int, const Part*> by_shard;
  for (const Part& p : parts) {
    const int k = p.j["shard"];
    if (k < 1 || k > shards)
      throw UsageError(p.path + ": shard " + std::to_string(k) + " out of range");
    if (by_shard.count(k)) {
      throw UsageError(p.path + ": shard " + std::to_string(k) + " of " + std::to_string(shards) +
                       " is given twice (also " + by_shard[k]->path + ")");
    }
    by_shard[k] = &p;
  }
  std::string missing;
  int missing_count = 0;
  for (int k = 1; k <= shards; ++k) {
    if (!by_shard.count(k)) {
      missing += (missing.empty() ? "" : ", ") + std::to_string(k);
      ++missing_count;
    }
  }
  if (!missing.empty()) {
    throw UsageError(std::string("merge: missing shard") + (missing_count > 1 ? "s " : " ") +
                     missing + " of " + std::to_string(shards));
  }
  std::vector<std::vector<FilterMetrics>> samples(static_cast<std::size_t>(items));
  std::vector<bool> seen(static_cast<std::size_t>(items), false);
  for (const auto& [k, p] : by_shard) {
    for (const nlohmann::json& r : p->j["records"]) {
      const std::string where = p->path + ": record";
      if (!r.is_object() || !r.contains("item") || !r["item"].is_number_unsigned()) {
        throw UsageError(where + " without an item number");
      }
      const long item = r["item"];
      if (item >= items || item % shards != k - 1 || seen[static_cast<std::size_t>(item)]) {
        throw UsageError(where + " " + std::to_string(item) + " does not belong to shard " +
                         std::to_string(k) + " of " + std::to_string(shards));
      }
      seen[static_cast<std::size_t>(item)] = true;
      samples[static_cast<std::size_t>(item)] =
          sample_from_json(r, where + " " + std::to_string(item));
    }
  }
  for (long i = 0; i < items; ++i) {
    if (!seen[static_cast<std::size_t>(i)]) {
      throw UsageError(by_shard[static_cast<int>(i % shards) + 1]->path + ": run " +
                       std::to_string(i) + " is missing");
    }
  }
  // Every run has the same estimators in the same order (the summaries pair them by index).
  for (long i = 1; i < items; ++i) {
    const auto& a = samples[0];
    const auto& b = samples[static_cast<std::size_t>(i)];
    bool same = a.size() == b.size();
    for (std::size_t f = 0; same && f < a.size(); ++f) same = a[f].name == b[f].name;
    if (!same) {
      throw UsageError(by_shard[static_cast<int>(i % shards) + 1]->path + ": run " +
                       std::to_string(i) + " has other estimators than run 0");
    }
  }
  const nlohmann::json& setup_json = by_shard.begin()->second->j["setup"];

  const std::string dir = out_dir;
  OutputFolder folder(dir);
  if (kind == "montecarlo") {
    const MonteCarloSetup setup = monte_carlo_setup_from_json(setup_json, first.path);
    if (setup.runs != items) throw UsageError(first.path + ": malformed setup");
    folder.keep([](const std::filesystem::path& relative) {
      return !is_monte_carlo_output(relative.generic_string());
    });
    write_monte_carlo_outputs(setup, samples, folder.staging());
    folder.commit();
    print_monte_carlo_summary(samples);
    std::printf("results in %s\n", (std::filesystem::path(dir) / "montecarlo.json").c_str());
    return 0;
  }
  if (kind != "sweep") throw UsageError(first.path + ": unknown kind of part '" + kind + "'");
  SweepResult result;
  result.setup = sweep_setup_from_json(setup_json);
  const long runs = result.setup.base.runs;
  if (static_cast<long>(result.setup.cell_count()) * runs != items) {
    throw UsageError(first.path + ": malformed setup");
  }
  result.runs.resize(static_cast<std::size_t>(result.setup.cell_count()));
  for (long i = 0; i < items; ++i) {
    result.runs[static_cast<std::size_t>(i / runs)].push_back(
        std::move(samples[static_cast<std::size_t>(i)]));
  }
  folder.keep(
      [](const std::filesystem::path& relative) { return !is_sweep_output(relative.string()); });
  write_sweep_outputs(result, folder.staging());
  folder.commit();
  print_sweep_summary(result);
  std::printf("results in %s\n", (std::filesystem::path(dir) / "sweep.json").c_str());
  return 0;
}

}  // namespace slamlab
