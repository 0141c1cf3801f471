#pragma once

#include <string>

#include "replay/replay_input.hpp"

namespace slamlab {

// What the MRCLAM reader dropped or repaired, for the report and the tests.
struct MrclamReadStats {
  int odometry_lines = 0;
  int odometry_repeated_times = 0;  // commands sharing a timestamp: the last one is held
  int measurement_lines = 0;
  int robot_sightings = 0;   // barcode of another robot (subjects 1-5): dropped
  int unknown_barcodes = 0;  // barcode of no subject (misread): dropped
  int truth_lines = 0;
  int truth_repeated_times = 0;  // Vicon samples sharing a timestamp: the last one kept
  int out_of_order_lines = 0;    // lines earlier than the line before, over all files
};

// Reads robot `robot` (1-5) of an MRCLAM dataset folder (Leung, Halpern, Barfoot, Liu,
// "The UTIAS Multi-Robot Cooperative Localization and Mapping Dataset", IJRR 30(8), 2011):
// Barcodes.dat, Landmark_Groundtruth.dat and RobotN_{Odometry,Measurement,Groundtruth}.dat.
// The pitfalls of shared/datasets/mrclam/README.md:
//  - the measurement column holds barcodes: mapped to subjects through Barcodes.dat; other
//    robots' barcodes and barcodes of no subject are dropped; landmark ids are subjects;
//  - CRLF line endings, tab and blank separated columns, '#' header lines;
//  - out-of-order lines are sorted (stably) by time; a repeated odometry timestamp keeps
//    the last command (the one in force afterwards); repeated Vicon times keep the last;
//  - t = 0 is the later of the first command and the first Vicon sample, so the run starts
//    with a known command and a true pose to start from.
// Throws ReplayInputError naming the file and line of the first malformed line, or the
// missing file.
ReplayInput read_mrclam(const std::string& dataset_dir, int robot,
                        MrclamReadStats* stats = nullptr);

}  // namespace slamlab
