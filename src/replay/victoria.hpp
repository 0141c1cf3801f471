#pragma once

#include <string>

#include "core/motion_model.hpp"
#include "replay/replay_input.hpp"

namespace slamlab {

// Which detections the Victoria Park reader keeps.
struct VictoriaReadOptions {
  double min_range_m = 5.0;  // the published filters use detections from 5 to 70 m
  double max_range_m = 70.0;
};

// What the reader read and dropped, for the report and the tests.
struct VictoriaReadStats {
  int control_lines = 0;
  int scans = 0;
  int detections = 0;
  int detections_out_of_range = 0;  // outside [min_range_m, max_range_m]: dropped
  int gps_fixes = 0;
  int manager_lines = 0;
  int manager_scans = 0;  // laser scans the manager lists, the empty ones included
};

// Reads the raw Victoria Park files of a folder (shared/datasets/victoria-park/README.md):
//  - DRS.txt: the controls, (time, encoder speed [m/s], steering angle [rad]) at 40 Hz, as
//    CarModel reads them. DRS.txt rather than inputs.dat: it is the file Sensors_manager.txt
//    indexes (sensor 2), the encoders as recorded; inputs.dat's steering is a recalibration
//    of undocumented origin;
//  - measurements.dat: one trunk per line (time, range, bearing, diameter), the lines of one
//    time forming one laser scan; the bearing converted to the vehicle frame (minus pi/2:
//    the file's pi/2 is straight ahead); detections outside the range window dropped; no
//    identities (landmark_id -1);
//  - GPS.txt: sparse reference positions in GPS's own frame (position_fixes; no true pose),
//    read as (column 3, column 2): the file's (x, y) is the mirror image of the car's frame;
//  - Sensors_manager.txt: the order of events (time, sensor 1 GPS / 2 DRS / 3 laser, record
//    index): checked against GPS.txt and DRS.txt (each record listed once, in order, at its
//    own time) and for the laser the order of its scan numbers (it also counts the empty
//    scans, which measurements.dat has no line for), so the time-ordered replay is the
//    recorded order of events.
// The pose is the laser's, the first pose the origin of the map. CRLF line endings and tab
// or blank separators are read. Throws ReplayInputError naming the file and line of the first
// malformed line, or the missing file.
ReplayInput read_victoria(const std::string& dataset_dir, const VictoriaReadOptions& options = {},
                          VictoriaReadStats* stats = nullptr);

// The Victoria Park car (README's vehicle model).
CarGeometry victoria_car();

// SLAM on Victoria Park as the published filters set it up (README, noise settings): EKF
// SLAM, no identities (JCBB), noise variances speed 0.2 (m/s)^2, steering 0.025 rad^2, range
// 0.025 m^2, bearing 2.5e-5 rad^2, and for the laser's view (the pruning's in-view test) its
// half field of view pi/2, the reader's minimum range and kVictoriaPruneRangeM (or the reader's
// maximum if nearer): 92 % of the detections are nearer than 40 m, trees farther away are
// mostly hidden or missed, so a miss there is no evidence against a tree.
// Beyond the README's settings: a small additive process noise per step, tentative
// landmarks confirmed by a second sighting, and landmark pruning (README.md of this folder).
inline constexpr double kVictoriaProcessStdM = 0.0;
inline constexpr double kVictoriaProcessStdRad = 0.0;
inline constexpr int kVictoriaConfirmSightings = 2;
inline constexpr int kVictoriaPruneMisses = 10;
inline constexpr double kVictoriaPruneRangeM = 40.0;
struct ReplayOptions;
ReplayOptions victoria_replay_options(const VictoriaReadOptions& read);

}  // namespace slamlab
