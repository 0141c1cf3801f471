#include "results/results.hpp"
#include "core/estimator_registry.hpp"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace slamlab {

namespace fs = std::filesystem;

namespace {

nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json optional_band(const std::optional<ChiSquareBand>& b) {
  return b ? nlohmann::json::array({b->lower, b->upper}) : nlohmann::json(nullptr);
}

}  // namespace

std::string metrics_json(const RunRecord& record, const std::vector<FilterMetrics>& metrics) {
  nlohmann::ordered_json j;
  j["scenario"] = record.scenario_name;
  j["mode"] = problem_name(record.problem);
  j["seed"] = record.seed;
  j["steps"] = record.step_count();
  j["dt_s"] = record.dt_s;
  j["duration_s"] = record.t_s.empty() ? 0.0 : record.t_s.back();
  nlohmann::ordered_json filters = nlohmann::ordered_json::object();
  for (const FilterMetrics& m : metrics) {
    nlohmann::ordered_json f;
    f["status"] = track_status_name(m.status);
    if (m.status != TrackStatus::kOk) {
      f["reason"] = m.reason;
      f["step"] = m.diverged_step;
    }
    f["position_rmse_m"] = m.position_rmse_m;
    f["heading_rmse_rad"] = m.heading_rmse_rad;
    f["final_position_error_m"] = m.final_position_error_m;
    f["landmark_rmse_m"] = optional_number(m.landmark_rmse_m);
    f["landmarks_mapped"] = m.landmarks_mapped;
    f["anees"] = optional_number(m.anees);
    f["nees_in_95_band"] = optional_number(m.nees_in_95_band);
    f["nees_undefined_steps"] = m.nees_undefined_steps;
    f["anees_band_95"] = optional_band(m.anees_band);
    f["anis"] = optional_number(m.nis.anis());
    f["anis_expected"] = optional_number(m.nis.anis_expected());
    f["anis_band_95"] = optional_band(m.nis.anis_band());
    f["nis_in_95_band"] = optional_number(m.nis.in_95_band());
    f["nis_steps"] = m.nis.steps;
    f["runtime_us_per_step"] = m.runtime_us_per_step;
    // The association method and, with the sightings' truth, what became of them.
    if (!m.association_method.empty() || m.association) {
      nlohmann::ordered_json a;
      a["method"] = m.association_method.empty() ? nlohmann::ordered_json(nullptr)
                                                 : nlohmann::ordered_json(m.association_method);
      // JCBB keeps the best hypothesis found when its budget runs out: how often it did.
      if (m.association_method == association_method_name(AssociationMethod::kJcbb)) {
        const auto track = std::find_if(record.filters.begin(), record.filters.end(),
                                        [&m](const FilterTrack& t) { return t.name == m.name; });
        a["jcbb_budget_exhausted_steps"] =
            track == record.filters.end() ? 0 : track->jcbb_budget_exhausted_steps;
      }
      if (const auto& o = m.association) {
        a["sightings"] = o->sightings;
        a["correct"] = o->correct;
        a["wrong"] = o->wrong;
        a["missed"] = o->missed;
        a["new_landmarks"] = o->new_landmarks;
        a["false_new_landmarks"] = o->false_new_landmarks();
        a["duplicate_landmarks"] = o->duplicate_landmarks;
        a["clutter_rejected"] = o->clutter_rejected;
        a["clutter_accepted"] = o->clutter_accepted();
        a["clutter_matched"] = o->clutter_matched;
        a["clutter_landmarks"] = o->clutter_landmarks;
        if (o->slam) {  // pruning: what the final map holds and what was removed
          a["spurious_landmarks"] = o->spurious_landmarks;
          a["landmarks_pruned"] = o->landmarks_pruned;
          a["pruned_clutter"] = o->pruned_clutter;
          a["pruned_real"] = o->pruned_real();
        }
        if (const auto& h = o->provisional) {  // tentative landmarks before the state
          a["tentative"] = o->tentative;
          a["clutter_tentative"] = o->clutter_tentative;
          nlohmann::ordered_json pj;
          pj["started"] = h->started;
          pj["started_clutter"] = h->started_clutter;
          pj["confirmed"] = h->confirmed;
          pj["confirmed_clutter"] = h->confirmed_clutter;
          pj["expired"] = h->expired;
          pj["expired_clutter"] = h->expired_clutter;
          pj["pending"] = h->pending;
          pj["entry_delay_steps_mean"] = h->entry_delay_steps_mean;
          pj["entry_delay_steps_max"] = h->entry_delay_steps_max;
          a["provisional"] = pj;
        }
      }
      f["association"] = a;
    }
    filters[m.name] = f;
  }
  j["filters"] = filters;
  return j.dump(2) + "\n";
}

std::string landmarks_csv(const std::vector<FilterMetrics>& metrics) {
  std::string out = "filter,id,true_x,true_y,est_x,est_y,error_m,std_x,std_y,observations\n";
  for (const FilterMetrics& m : metrics) {
    for (const LandmarkError& l : m.landmarks) {
      out += m.name + "," + std::to_string(l.id) + "," + format_double(l.true_x_m) + "," +
             format_double(l.true_y_m) + ",";
      if (l.mapped) {
        out += format_double(l.est_x_m) + "," + format_double(l.est_y_m) + "," +
               format_double(l.error_m) + "," + format_double(l.std_x_m) + "," +
               format_double(l.std_y_m);
      } else {
        out += ",,,,";
      }
      out += "," + std::to_string(l.observations) + "\n";
    }
  }
  return out;
}

void write_trajectory_csv(std::ostream& out, const RunRecord& record,
                          const std::vector<FilterMetrics>& metrics) {
  out << "filter,step,t,true_x,true_y,true_theta,est_x,est_y,est_theta,std_x,std_y,std_theta,"
         "nees\n";
  std::string row;
  for (std::size_t f = 0; f < record.filters.size(); ++f) {
    const FilterTrack& track = record.filters[f];
    const FilterMetrics* m = f < metrics.size() ? &metrics[f] : nullptr;
    for (std::size_t k = 0; k < track.mean.size(); ++k) {
      const Pose2& truth = record.true_pose[k];
      const Pose2& est = track.mean[k];
      const Eigen::Matrix3d& P = track.pose_cov[k];
      row = track.name + "," + std::to_string(k) + "," + format_double(record.t_s[k]);
      for (int i = 0; i < 3; ++i) row += "," + format_double(truth(i));
      for (int i = 0; i < 3; ++i) row += "," + format_double(est(i));
      for (int i = 0; i < 3; ++i) row += "," + format_double(std::sqrt(std::max(0.0, P(i, i))));
      row += ",";
      if (m && k < m->nees.size() && !std::isnan(m->nees[k])) row += format_double(m->nees[k]);
      row += "\n";
      out << row;
    }
  }
}

std::string trajectory_csv(const RunRecord& record, const std::vector<FilterMetrics>& metrics) {
  std::ostringstream out;
  write_trajectory_csv(out, record, metrics);
  return out.str();
}

void write_results(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                   const std::string& out_dir) {
  const fs::path dir(out_dir);
  write_file_atomically((dir / "metrics.json").string(), metrics_json(record, metrics));
  write_file_atomically((dir / "landmarks.csv").string(), landmarks_csv(metrics));
  write_file_atomically_with((dir / "trajectory.csv").string(), [&](std::ostream& out) {
    write_trajectory_csv(out, record, metrics);
  });
}

}  // namespace slamlab
