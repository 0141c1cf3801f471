#include "record/run_loop.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "core/association.hpp"
#include "core/estimator_registry.hpp"
#include "core/gaussian_filter.hpp"
#include "core/particle_support.hpp"

namespace slamlab {

EstimatorSetup estimator_setup_for(const std::string& estimator_name, const RunInputs& inputs) {
  const AssociationMethod method = association_method_for(
      inputs.association_by_estimator, estimator_name, inputs.setup.association.method);
  EstimatorSetup own =
      setup_for_estimator(estimator_name, inputs.setup, method, inputs.record.seed);
  const double reach_m = inputs.record.sensor_max_range_m;
  if (own.association.candidate_range_m <= 0.0) own.association.candidate_range_m = 1.5 * reach_m;
  if (own.association.sensor_range_m <= 0.0) own.association.sensor_range_m = reach_m;
  return own;
}

RunRecord run_estimators(RunInputs inputs, const RunLoopOptions& options) {
  RunRecord& record = inputs.record;
  const bool slam = inputs.setup.problem == Problem::kSlam;
  record.problem = slam ? Problem::kSlam : Problem::kLocalization;
  record.snapshot_every = std::max(1, options.snapshot_every);
  record.filters.clear();
  const int total = static_cast<int>(options.estimators.size());
  for (int f = 0; f < total; ++f) {
    const std::string& name = options.estimators[static_cast<std::size_t>(f)];
    const EstimatorSetup own = estimator_setup_for(name, inputs);
    std::string why;
    std::unique_ptr<Estimator> estimator = make_estimator(name, own, &why);
    if (!estimator) throw std::invalid_argument(why);
    FilterTrack track;
    track.name = name;
    track.association_method = association_method_name(own.association.method);
    track.landmark_ids_are_sighting_ordinals = estimator->landmark_ids_are_sighting_ordinals();
    feed_estimator(estimator.get(), record, slam, record.snapshot_every, &track);
    if (const auto* g = dynamic_cast<const GaussianFilter*>(estimator.get());
        g && own.innovation_gate.probability > 0.0) {
      record.parameters.emplace_back(name + ": sightings gated out",
                                     std::to_string(g->gated_out_count()));
    }
    for (auto& note : track.smoother_notes) record.parameters.push_back(std::move(note));
    track.smoother_notes.clear();
    record.filters.push_back(std::move(track));
    if (options.progress) options.progress(f + 1, total);
  }
  return std::move(inputs.record);
}

void feed_estimator(Estimator* estimator, const RunRecord& record, bool slam, int snapshot_every,
                    FilterTrack* track) {
  using Clock = std::chrono::steady_clock;
  const int steps = record.step_count();
  track->mean.reserve(static_cast<std::size_t>(steps));
  track->pose_cov.reserve(static_cast<std::size_t>(steps));
  track->association.reserve(static_cast<std::size_t>(steps));
  track->nis.reserve(static_cast<std::size_t>(steps));
  track->nis_dof.reserve(static_cast<std::size_t>(steps));
  const int every = std::max(1, snapshot_every);
  Clock::duration busy{};
  int mapped = 0;
  // With pruning the map also shrinks: first sightings by id, and the map is read whenever
  // the count of removals changes.
  std::size_t removed = 0;
  std::unordered_map<int, int> first_seen_by_id;
  for (int k = 0; k < steps; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const auto start = Clock::now();
    Status status = Status::ok();
    const long exhausted_before = jcbb_budget_exhaustions_on_this_thread();
    if (k > 0) status = estimator->predict(record.command[uk], record.t_s[uk] - record.t_s[uk - 1]);
    if (status) status = estimator->update(record.scan[uk]);
    busy += Clock::now() - start;
    if (jcbb_budget_exhaustions_on_this_thread() != exhausted_before) {
      ++track->jcbb_budget_exhausted_steps;
    }
    if (!status) {
      track->status = TrackStatus::kDiverged;
      track->reason = status.reason();
      track->diverged_step = k;
      break;
    }
    track->mean.push_back(estimator->pose_mean());
    track->pose_cov.push_back(estimator->pose_covariance());
    track->association.push_back(estimator->last_association());
    const Innovation innovation = estimator->last_innovation();
    const std::optional<double> nis = innovation.nis();
    track->nis.push_back(nis.value_or(std::numeric_limits<double>::quiet_NaN()));
    track->nis_dof.push_back(nis ? innovation.dof() : 0);
    const bool last = k + 1 == steps;
    if (k % every == 0 || last) {
      std::vector<PoseSample> samples = estimator->pose_samples();  // empty: not sample-based
      if (!samples.empty()) {
        track->samples.push_back(SampleSnapshot{k, subsample(samples, kMaxRecordedSamples)});
      }
    }
    if (!slam) continue;
    const int count = estimator->landmark_count();
    const std::size_t removed_now = estimator->removed_landmarks().size();
    if (count > mapped || removed_now != removed || k % every == 0 || last) {
      std::vector<LandmarkEstimate> map = estimator->landmarks();
      for (int i = mapped; i < count; ++i) track->first_seen_step.push_back(k);
      for (const LandmarkEstimate& e : map) first_seen_by_id.try_emplace(e.id, k);
      mapped = count;
      removed = removed_now;
      if (k % every == 0 || last) {
        track->snapshots.push_back(
            LandmarkSnapshot{k, std::move(map), estimator->provisional_landmarks()});
      }
    }
  }
  if (estimator->smooths() && track->status == TrackStatus::kOk && !track->mean.empty()) {
    // The smoother's final solve replaces the estimate it made as the run went: metrics,
    // figures and the report then use the smoothed trajectory, its marginal covariances and
    // the smoothed map. Its time is counted with the steps'.
    const auto start = Clock::now();
    Status status = Status::ok();
    std::optional<SmoothedEstimate> smoothed = estimator->finish(&status);
    busy += Clock::now() - start;
    const int last = static_cast<int>(track->mean.size()) - 1;
    if (!status || !smoothed || smoothed->mean.size() != track->mean.size()) {
      track->status = TrackStatus::kDiverged;
      track->reason = status ? "the smoother gave no estimate of every step" : status.reason();
      track->diverged_step = last;
    } else {
      track->mean = std::move(smoothed->mean);
      track->pose_cov = std::move(smoothed->pose_cov);
      track->smoother_notes = std::move(smoothed->notes);
      if (slam && !track->snapshots.empty() && track->snapshots.back().step == last) {
        track->snapshots.back().landmarks = std::move(smoothed->landmarks);
      }
    }
  }
  if (slam && track->status != TrackStatus::kOk && !track->mean.empty()) {
    const int last_good = static_cast<int>(track->mean.size()) - 1;
    if (track->snapshots.empty() || track->snapshots.back().step != last_good) {
      track->snapshots.push_back(
          LandmarkSnapshot{last_good, estimator->landmarks(), estimator->provisional_landmarks()});
      track->first_seen_step.resize(track->snapshots.back().landmarks.size(), last_good);
    }
  }
  if (std::all_of(track->nis_dof.begin(), track->nis_dof.end(), [](int d) { return d == 0; })) {
    track->nis.clear();
    track->nis_dof.clear();
  }
  if (slam) track->removed_landmarks = estimator->removed_landmarks();
  if (slam && !track->snapshots.empty()) {
    // Parallel to the final map, whatever removals (or a sample-based estimator's change of
    // best particle) did to the count on the way; the same as counting for a map that only
    // grows.
    const LandmarkSnapshot& final_map = track->snapshots.back();
    track->first_seen_step.clear();
    for (const LandmarkEstimate& e : final_map.landmarks) {
      const auto it = first_seen_by_id.find(e.id);
      track->first_seen_step.push_back(it == first_seen_by_id.end() ? final_map.step : it->second);
    }
  }
  const double ran = static_cast<double>(std::max<std::size_t>(1, track->mean.size()));
  track->runtime_us_per_step = std::chrono::duration<double, std::micro>(busy).count() / ran;
}

}  // namespace slamlab
