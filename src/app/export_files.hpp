#pragma once

// `--export tum,g2o` of `run` and `replay`: every estimator's trajectory in the TUM format
// and the run's odometry and sightings as a g2o graph, in OUT/export/.

#include <string>
#include <vector>

#include "core/estimator.hpp"
#include "record/run_record.hpp"

namespace CLI {
class Option;
}

namespace slamlab {

// The formats --export accepts.
const std::vector<std::string>& export_formats();

// OUT/export/<estimator>.tum for each track ("tum"): one line per step it ran,
// `timestamp tx ty tz qx qy qz qw` (s, m, unit quaternion of the heading about z; tz, qx,
// qy are 0), eight fields separated by one blank, no trailing blank. OUT/export/run.g2o
// ("g2o"): the smoother's graph of the run (one VERTEX_SE2 per scan with sightings at the
// dead-reckoned pose, EDGE_SE2 odometry with the information of the motion model's noise,
// EDGE_SE2_XY per sighting with the sensor's identity), unsolved. Throws std::runtime_error
// when a file cannot be written.
void write_exports(const RunRecord& record, const EstimatorSetup& setup,
                   const std::vector<std::string>& formats, const std::string& out_dir);

// One TUM line (no newline) of a pose at time t_s.
std::string tum_line(double t_s, const Pose2& pose);

}  // namespace slamlab
