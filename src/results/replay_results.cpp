#include "results/replay_results.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "results/results.hpp"

namespace slamlab {

std::string replay_metrics_json(const RunRecord& record, const std::vector<ReplayScores>& scores) {
  std::vector<FilterMetrics> metrics;
  for (const ReplayScores& s : scores) metrics.push_back(s.metrics);
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(metrics_json(record, metrics));
  j["source"] = record.description;
  j["has_truth"] = record.has_truth;
  for (const ReplayScores& s : scores) {
    nlohmann::ordered_json& f = j["filters"][s.metrics.name];
    f.erase("association");
    auto number = [](const std::optional<double>& v) {
      return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    };
    f["landmark_rmse_aligned_m"] = number(s.landmark_rmse_aligned_m);
    f["position_rmse_aligned_m"] = number(s.position_rmse_aligned_m);
    if (s.reference) {
      const ReferenceScores& r = *s.reference;
      nlohmann::ordered_json g;
      g["scored_against"] =
          "reference fixes (GPS), estimate interpolated to each fix time, after the best rigid "
          "alignment of the estimated positions onto the fixes";
      g["fixes_scored"] = r.fixes_scored;
      g["position_rmse_m"] = number(r.reference_rmse_m);
      g["position_max_error_m"] = number(r.reference_max_error_m);
      if (r.alignment) {
        g["alignment"] = {
            {"rotation_rad", r.alignment->rotation_rad},
            {"translation_m", {r.alignment->translation_m.x(), r.alignment->translation_m.y()}}};
      }
      g["landmarks_mapped"] = r.landmarks_mapped;
      g["landmarks_spurious"] = r.landmarks_spurious;
      g["spurious_definition"] =
          "mapped with fewer than " + std::to_string(kSpuriousBelowSightings) + " sightings";
      f["reference"] = g;
    }
    if (s.alignment) {
      f["alignment"] = {
          {"rotation_rad", s.alignment->rotation_rad},
          {"translation_m", {s.alignment->translation_m.x(), s.alignment->translation_m.y()}}};
    }
  }
  return j.dump(2) + "\n";
}

void write_replay_results(const RunRecord& record, const std::vector<ReplayScores>& scores,
                          const std::string& out_dir) {
  std::vector<FilterMetrics> metrics;
  for (const ReplayScores& s : scores) metrics.push_back(s.metrics);
  const std::filesystem::path dir(out_dir);
  write_file_atomically((dir / "metrics.json").string(), replay_metrics_json(record, scores));
  write_file_atomically((dir / "landmarks.csv").string(), landmarks_csv(metrics));
  write_file_atomically_with((dir / "trajectory.csv").string(), [&](std::ostream& out) {
    write_trajectory_csv(out, record, metrics);
  });
}

}  // namespace slamlab
