#pragma once

#include <string>

#include "core/estimator.hpp"
#include "record/run_record.hpp"
#include "replay/replay_input.hpp"

namespace slamlab {

// The slamlab log: a plain text file of time-stamped control and sighting events (and,
// optionally, true poses), with the map and noise model a robot knows. The format is
// documented in src/replay/README.md ("The slamlab log format").
//
// Reads a log (versions 1 and 2). Throws ReplayInputError naming the file and the line of
// the first line that is malformed (unknown keyword, wrong column count, not a number, no
// header) or refused as the scenario refuses it (settings whose is_valid fails, a landmark
// id twice, a negative range, a name that is not one folder name), or for a log without
// its `end` record ("truncated after line N").
ReplayInput read_slamlab_log(const std::string& path);

// The text of a log; every number in the shortest form that reads back to the same double
// (format_double), so a replay sees the recorded values bit for bit. The caller writes it
// (`run --save-log`: src/app/replay_command.cpp).
std::string slamlab_log_text(const ReplayInput& log);

// The log of a finished run: step k's command as a control event at t_{k-1} (it is held
// from k-1 to k), step k's scan as sighting events at t_k (with where each came from), the
// true poses at every step, the end time t_N, the run's seed, estimators (the record's
// tracks, each with its association method), sensor reach and time step, and the
// estimators' setup (mode, initial estimate, noise, unscented parameters, gate, association
// and particle settings, the map in localization or the true map in SLAM). Replaying it
// with log_replay_options gives the run's record bit for bit.
ReplayInput log_from_record(const RunRecord& record, const EstimatorSetup& setup);

}  // namespace slamlab
