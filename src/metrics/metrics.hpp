#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "metrics/chi_square.hpp"
#include "record/run_record.hpp"

namespace slamlab {

// Normalized estimation error squared of a pose, e^T P^-1 e with the heading error wrapped
// (Bar-Shalom et al. 2001, section 5.4.2). Undefined (empty) when P is singular or nearly
// so: an eigenvalue not positive, or the condition number of the correlation matrix of P
// (P scaled to unit variances, so that the units of x, y and theta do not matter) above
// kMaxNeesConditionNumber. There the value would measure rounding in a direction the filter
// claims to know exactly, not the filter (see the README, "Metric definitions").
inline constexpr double kMaxNeesConditionNumber = 1e10;
std::optional<double> pose_nees(const Pose2& truth, const Pose2& mean, const Eigen::Matrix3d& cov);
// The condition number of the correlation matrix of cov, infinity when a variance or an
// eigenvalue is not positive.
double correlation_condition_number(const Eigen::Matrix3d& cov);

// One landmark of the true map against a filter's final map.
struct LandmarkError {
  int id = 0;
  double true_x_m = 0.0, true_y_m = 0.0;
  bool mapped = false;  // SLAM: entered the filter's map; localization: false
  double est_x_m = 0.0, est_y_m = 0.0;
  double error_m = 0.0;
  double std_x_m = 0.0, std_y_m = 0.0;
  int observations = 0;      // sightings of this landmark fed to the filter
  int first_seen_step = -1;  // -1: never seen
};

// What a filter made of the sightings of a simulated run, against their truth.
// Every sighting of the steps the filter ran falls in exactly one count.
struct AssociationOutcomes {
  int sightings = 0;
  int correct = 0;              // a real sighting used as its own landmark
  int wrong = 0;                // a real sighting used as another landmark (or a clutter one)
  int missed = 0;               // a real sighting the filter left out
  int new_landmarks = 0;        // a real sighting starting the first estimate of its landmark
  int duplicate_landmarks = 0;  // a real sighting starting another estimate of a mapped one
  int clutter_rejected = 0;     // a false sighting left out
  int clutter_matched = 0;      // a false sighting used as a landmark
  int clutter_landmarks = 0;    // a false sighting starting a landmark
  // SLAM only (pruning): the final map against the truth of the founding sightings.
  bool slam = false;
  int spurious_landmarks = 0;  // final estimates standing for no true landmark (clutter, duplicate)
  int landmarks_pruned = 0;    // estimates the filter removed ...
  int pruned_clutter = 0;      // ... of them started from a false sighting
  // Tentative landmarks (sensor.confirm_sightings > 1): the sightings that started or were
  // paired with a tentative landmark ...
  int tentative = 0;          // ... real ones
  int clutter_tentative = 0;  // ... false ones
  // ... and what became of the tentative landmarks, by the truth of their founding sighting;
  // present when the filter held any.
  struct Provisional {
    int started = 0, started_clutter = 0;
    int confirmed = 0, confirmed_clutter = 0;  // entered the map
    int expired = 0, expired_clutter = 0;      // window closed unconfirmed
    int pending = 0;                           // still tentative at the end
    // Steps from the first sighting of a real landmark to its entry, over the confirmed ones.
    double entry_delay_steps_mean = 0.0;
    int entry_delay_steps_max = 0;
  };
  std::optional<Provisional> provisional;
  int pruned_real() const { return landmarks_pruned - pruned_clutter; }
  int false_new_landmarks() const { return duplicate_landmarks + clutter_landmarks; }
  int clutter_accepted() const { return clutter_matched + clutter_landmarks; }
};

// The outcomes, or empty when they cannot be counted: no truth of the sightings (replays)
// or no association reported by the filter for every scan (dead reckoning).
std::optional<AssociationOutcomes> association_outcomes(const RunRecord& record,
                                                        const FilterTrack& track);

// Normalized innovation squared (Innovation::nis) over update steps, those whose
// correction applied at least one sighting. Counts and sums, so that the summaries of
// several runs add up exactly.
struct NisSummary {
  long steps = 0;
  double sum = 0.0;  // of the NIS
  long dof_sum = 0;  // 2 per sighting applied
  long inside = 0;   // steps whose NIS lies in the two-sided 95% band of its dof

  void add(double nis, int dof);  // skips a step without an innovation (dof 0 or NaN)
  void add(const NisSummary& other);
  std::optional<double> anis() const;           // mean NIS per update step
  std::optional<double> anis_expected() const;  // its expected value: the mean dof
  // 95% band of anis, chi2(dof_sum) / steps: exact for a consistent filter, whose
  // innovations are white (Bar-Shalom et al. 2001, section 5.4.2).
  std::optional<ChiSquareBand> anis_band() const;
  std::optional<double> in_95_band() const;  // share of update steps inside their band
};
NisSummary summarize_nis(const std::vector<double>& nis, const std::vector<int>& dof);

struct FilterMetrics {
  std::string name;
  TrackStatus status = TrackStatus::kOk;
  std::string reason;
  int diverged_step = -1;
  double position_rmse_m = 0.0;
  double heading_rmse_rad = 0.0;
  double final_position_error_m = 0.0;
  std::optional<double> landmark_rmse_m;  // SLAM with at least one mapped landmark
  int landmarks_mapped = 0;
  std::optional<double> anees;            // mean of the defined per-step pose NEES
  std::optional<double> nees_in_95_band;  // fraction of those inside the 3-dof 95% band
  int nees_undefined_steps = 0;           // steps that ran with an undefined NEES (pose_nees)
  // The 95% band of anees were the K defined steps' NEES independent, chi2(3K) / K. They are
  // not (the error of a step carries into the next), so a consistent filter falls outside
  // it more often than 5% of the time: a scale for the reader, not a test.
  std::optional<ChiSquareBand> anees_band;
  NisSummary nis;  // over the update steps; none for estimators without an innovation
  double runtime_us_per_step = 0.0;

  std::string association_method;                  // "known", "nearest", "jcbb"; "" unknown
  std::optional<AssociationOutcomes> association;  // see association_outcomes

  std::vector<double> nees;  // per step; NaN where undefined
  std::vector<LandmarkError> landmarks;
};

// Scores a filter against the record's truth. Requires record.has_truth. In SLAM an
// estimated landmark stands for the true landmark of the sighting that started it when the
// sightings' truth and the filter's association are known (estimators that associate by
// themselves choose their own ids), and for the true landmark of its id otherwise; a true
// landmark with several estimates is scored with the first one mapped.
FilterMetrics compute_metrics(const RunRecord& record, const FilterTrack& track);

}  // namespace slamlab
