#include "replay/victoria.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/angles.hpp"
#include "io/input_checks.hpp"
#include "record/number_text.hpp"
#include "replay/input_error.hpp"
#include "replay/replay.hpp"
#include "replay/text_lines.hpp"

namespace slamlab {

namespace {

using replay_detail::expect_columns;
using replay_detail::parse_coordinate;
using replay_detail::parse_distance;
using replay_detail::parse_double;
using replay_detail::parse_double_in;
using replay_detail::parse_int;
using replay_detail::read_text_file;
using replay_detail::split_lines;
using replay_detail::TextLine;

using Lines = replay_detail::DataFile;

// Every Victoria Park file has data: an empty one is a broken copy.
Lines load(const std::filesystem::path& dir, const std::string& file) {
  Lines l = replay_detail::load_data_file(dir.string(), file);
  if (l.lines.empty()) throw ReplayInputError(l.path, 0, "no data lines");
  return l;
}

bool time_in_range(double t) { return std::isfinite(t) && t >= 0.0 && t <= 1e7; }
bool speed_in_range(double v) { return std::abs(v) <= 100.0; }
bool steering_in_range(double a) { return std::abs(a) < 1.2; }
bool bearing_in_range(double b) { return b >= -0.5 * kPi && b <= 1.5 * kPi; }

double parse_time(const Lines& f, const TextLine& line) {
  return parse_double_in(f.path, line, 0, time_in_range, "a time from 0 to 1e7 s");
}

// Times of a sensor's records must not go backwards (the replay orders events by time).
void check_order(const Lines& f, const TextLine& line, double t, double previous) {
  if (t < previous) {
    throw ReplayInputError(f.path, line.number,
                           "time " + format_double(t) + " is before the line before (" +
                               format_double(previous) + ")");
  }
}

}  // namespace

CarGeometry victoria_car() {
  CarGeometry g;
  g.wheelbase_m = 2.83;
  g.encoder_offset_m = 0.76;
  g.laser_forward_m = 3.78;
  g.laser_left_m = 0.50;
  return g;
}

ReplayInput read_victoria(const std::string& dataset_dir, const VictoriaReadOptions& options,
                          VictoriaReadStats* stats_out) {
  namespace fs = std::filesystem;
  const fs::path dir(dataset_dir);
  if (!fs::is_directory(dir)) throw ReplayInputError(dataset_dir, 0, "not a dataset folder");
  if (!(options.min_range_m >= 0.0 && options.max_range_m > options.min_range_m)) {
    throw ReplayInputError(dataset_dir, 0, "the detection range window must have 0 <= min < max");
  }
  VictoriaReadStats stats;
  ReplayInput in;
  in.name = "victoria-park";
  in.title = "Victoria Park";
  in.source_path = dataset_dir;
  in.motion = std::make_shared<CarModel>(victoria_car());
  in.initial_pose = Pose2::Zero();

  const Lines drs = load(dir, "DRS.txt");
  std::vector<double> drs_times;
  for (const TextLine& line : drs.lines) {
    expect_columns(drs.path, line, 3);
    const double t = parse_time(drs, line);
    if (!drs_times.empty()) check_order(drs, line, t, drs_times.back());
    ControlEvent e;
    e.t_s = t;
    e.u.v_mps = parse_double_in(drs.path, line, 1, speed_in_range, "a speed within 100 m/s");
    e.u.omega_radps =
        parse_double_in(drs.path, line, 2, steering_in_range, "a steering angle within 1.2 rad");
    in.controls.push_back(e);
    drs_times.push_back(t);
  }
  stats.control_lines = static_cast<int>(in.controls.size());

  const Lines laser = load(dir, "measurements.dat");
  std::vector<double> scan_times;
  for (const TextLine& line : laser.lines) {
    expect_columns(laser.path, line, 4);
    const double t = parse_time(laser, line);
    if (!scan_times.empty()) check_order(laser, line, t, scan_times.back());
    if (scan_times.empty() || t != scan_times.back()) scan_times.push_back(t);
    const double range = parse_distance(laser.path, line, 1);
    const double bearing = parse_double_in(laser.path, line, 2, bearing_in_range,
                                           "a bearing from -pi/2 to 3 pi/2 rad (pi/2 ahead)");
    parse_distance(laser.path, line, 3);  // the trunk's diameter: checked, not used
    ++stats.detections;
    if (range < options.min_range_m || range > options.max_range_m) {
      ++stats.detections_out_of_range;
      continue;
    }
    SightingEvent e;
    e.t_s = t;
    e.z.landmark_id = -1;
    e.z.range_m = range;
    e.z.bearing_rad = wrap_angle(bearing - 0.5 * kPi);
    in.sightings.push_back(e);
  }
  stats.scans = static_cast<int>(scan_times.size());

  const Lines gps = load(dir, "GPS.txt");
  for (const TextLine& line : gps.lines) {
    expect_columns(gps.path, line, 3);
    const double t = parse_time(gps, line);
    if (!in.position_fixes.empty()) check_order(gps, line, t, in.position_fixes.back().t_s);
    // The file's (x, y) is the mirror image of the car model's frame: where the steering turns
    // the car left (alpha +0.6 rad at 156 to 160 s), its fixes turn clockwise. Read as
    // (column 3, column 2), the fixes are in a frame of the car's handedness, so a rigid
    // alignment can score the estimate against them.
    in.position_fixes.push_back(PositionFix{
        t,
        Eigen::Vector2d(parse_coordinate(gps.path, line, 2), parse_coordinate(gps.path, line, 1))});
  }
  stats.gps_fixes = static_cast<int>(in.position_fixes.size());

  // The order of events: every record of each sensor, in its file's order, at its own time.
  const Lines manager = load(dir, "Sensors_manager.txt");
  std::size_t next[4] = {0, 0, 0, 0};
  double previous = 0.0;
  for (const TextLine& line : manager.lines) {
    expect_columns(manager.path, line, 3);
    const double t = parse_time(manager, line);
    check_order(manager, line, t, previous);
    previous = t;
    const int sensor = parse_int(manager.path, line, 1);
    if (sensor < 1 || sensor > 3) {
      throw ReplayInputError(
          manager.path, line.number,
          "column 2: expected a sensor 1 (GPS), 2 (DRS) or 3 (laser), found " + line.fields[1]);
    }
    const int index = parse_int(manager.path, line, 2);
    const std::size_t s = static_cast<std::size_t>(sensor);
    ++next[s];
    // Laser: the manager counts every scan, also the empty ones measurements.dat has no line
    // for (19 of its 7,230), so only the order of its indices is checked; the scans are the
    // times of measurements.dat.
    if (sensor == 3) {
      if (index != static_cast<int>(next[s])) {
        throw ReplayInputError(manager.path, line.number,
                               "column 3: expected laser scan " + std::to_string(next[s]) +
                                   ", found " + line.fields[2]);
      }
      continue;
    }
    --next[s];
    const std::size_t count = sensor == 1 ? in.position_fixes.size() : drs_times.size();
    if (index != static_cast<int>(next[s]) + 1 || next[s] >= count) {
      throw ReplayInputError(manager.path, line.number,
                             "column 3: expected record " + std::to_string(next[s] + 1) +
                                 " of sensor " + std::to_string(sensor) + " (of " +
                                 std::to_string(count) + "), found " + line.fields[2]);
    }
    const double recorded = sensor == 1 ? in.position_fixes[next[s]].t_s : drs_times[next[s]];
    if (std::abs(recorded - t) > 5e-4) {
      throw ReplayInputError(manager.path, line.number,
                             "column 1: expected the time of that record, " +
                                 format_double(recorded) + ", found " + line.fields[0]);
    }
    ++next[s];
  }
  if (next[1] != in.position_fixes.size() || next[2] != drs_times.size()) {
    throw ReplayInputError(manager.path, 0,
                           "expected every record of GPS.txt and DRS.txt listed, found " +
                               std::to_string(next[1]) + " and " + std::to_string(next[2]) +
                               " of " + std::to_string(in.position_fixes.size()) + " and " +
                               std::to_string(drs_times.size()));
  }
  stats.manager_scans = static_cast<int>(next[3]);
  stats.manager_lines = static_cast<int>(manager.lines.size());

  in.sensor_max_range_m = options.max_range_m;
  in.notes.emplace_back("controls", "DRS.txt (encoder speed, steering angle), " +
                                        std::to_string(stats.control_lines) + " lines");
  in.notes.emplace_back("motion model", "car: L 2.83 m, H 0.76 m, laser a 3.78 m, b 0.50 m");
  in.notes.emplace_back("laser scans, detections",
                        std::to_string(stats.scans) + ", " + std::to_string(stats.detections));
  in.notes.emplace_back("detections outside " + format_double(options.min_range_m) + " to " +
                            format_double(options.max_range_m) + " m (dropped)",
                        std::to_string(stats.detections_out_of_range));
  in.notes.emplace_back("GPS fixes (GPS.txt, own frame)", std::to_string(stats.gps_fixes));
  if (stats_out) *stats_out = stats;
  return in;
}

ReplayOptions victoria_replay_options(const VictoriaReadOptions& read) {
  ReplayOptions o;
  o.problem = Problem::kSlam;
  o.filters = {"ekf"};
  o.noise.control_cov = Eigen::Vector2d(0.2, 0.025).asDiagonal();
  o.noise.sensor_cov = Eigen::Vector2d(0.025, 2.5e-5).asDiagonal();
  o.noise.process_cov = Eigen::Vector3d(kVictoriaProcessStdM * kVictoriaProcessStdM,
                                        kVictoriaProcessStdM * kVictoriaProcessStdM,
                                        kVictoriaProcessStdRad * kVictoriaProcessStdRad)
                            .asDiagonal();
  o.association.method = AssociationMethod::kJcbb;
  o.association.prune_misses = kVictoriaPruneMisses;
  o.association.sensor_half_fov_rad = 0.5 * kPi;
  o.association.sensor_min_range_m = read.min_range_m;
  o.association.sensor_range_m = std::min(kVictoriaPruneRangeM, read.max_range_m);
  o.provisional.confirm_sightings = kVictoriaConfirmSightings;
  o.provisional.confirm_window_s = 3.0;
  o.particles.count = 50;
  return o;
}

}  // namespace slamlab
