#include "replay/mrclam.hpp"

#include <algorithm>
#include <filesystem>
#include <unordered_map>

#include "core/angles.hpp"
#include "io/input_checks.hpp"
#include "replay/input_error.hpp"
#include "replay/text_lines.hpp"

namespace slamlab {

namespace {

using replay_detail::expect_columns;
using replay_detail::parse_coordinate;
using replay_detail::parse_distance;
using replay_detail::parse_double;
using replay_detail::parse_int;
using replay_detail::read_text_file;
using replay_detail::split_lines;
using replay_detail::TextLine;

constexpr int kFirstLandmarkSubject = 6;  // subjects 1-5 are the robots

using Lines = replay_detail::DataFile;

Lines load(const std::filesystem::path& dir, const std::string& file) {
  return replay_detail::load_data_file(dir.string(), file);
}

// Sorts by time keeping the file order of equal times; counts lines that went backwards.
template <typename Event>
void sort_by_time(std::vector<Event>* events, int* out_of_order) {
  for (std::size_t i = 1; i < events->size(); ++i) {
    if ((*events)[i].t_s < (*events)[i - 1].t_s) ++*out_of_order;
  }
  std::stable_sort(events->begin(), events->end(),
                   [](const Event& a, const Event& b) { return a.t_s < b.t_s; });
}

// Of events sharing a time, keeps the last (in file order); returns how many were dropped.
template <typename Event>
int keep_last_of_equal_times(std::vector<Event>* events) {
  std::vector<Event> kept;
  kept.reserve(events->size());
  for (const Event& e : *events) {
    if (!kept.empty() && kept.back().t_s == e.t_s) {
      kept.back() = e;
    } else {
      kept.push_back(e);
    }
  }
  const int dropped = static_cast<int>(events->size() - kept.size());
  events->swap(kept);
  return dropped;
}

}  // namespace

ReplayInput read_mrclam(const std::string& dataset_dir, int robot, MrclamReadStats* stats_out) {
  namespace fs = std::filesystem;
  const fs::path dir(dataset_dir);
  if (!fs::is_directory(dir)) throw ReplayInputError(dataset_dir, 0, "not a dataset folder");
  if (robot < 1 || robot > 5) {
    throw ReplayInputError(dataset_dir, 0, "robot " + std::to_string(robot) + " is not 1-5");
  }
  MrclamReadStats stats;
  const std::string prefix = "Robot" + std::to_string(robot) + "_";

  // Barcode -> subject.
  std::unordered_map<int, int> subject_of_barcode;
  {
    const Lines f = load(dir, "Barcodes.dat");
    std::unordered_map<int, int> line_of_barcode;
    for (const TextLine& l : f.lines) {
      expect_columns(f.path, l, 2);
      const int barcode = parse_int(f.path, l, 1);
      if (const auto [it, inserted] = line_of_barcode.emplace(barcode, l.number); !inserted) {
        throw ReplayInputError(f.path, l.number,
                               "column 2: expected a barcode not used before, found " +
                                   std::to_string(barcode) + ", the barcode of line " +
                                   std::to_string(it->second) + " as well");
      }
      subject_of_barcode[barcode] = parse_int(f.path, l, 0);
    }
    if (subject_of_barcode.empty()) throw ReplayInputError(f.path, 0, "no barcodes");
  }

  ReplayInput in;
  in.name = "mrclam-" + dir.filename().string() + "-robot" + std::to_string(robot);
  if (dir.filename().empty()) in.name = "mrclam-robot" + std::to_string(robot);
  // "MRCLAM_Dataset6" is dataset 6; a folder named otherwise is named as it is.
  const std::string folder = (dir.filename().empty() ? dir.parent_path() : dir).filename().string();
  const std::string stem = "MRCLAM_Dataset";
  const std::string dataset = folder.rfind(stem, 0) == 0 && folder.size() > stem.size()
                                  ? folder.substr(stem.size())
                                  : folder;
  in.title = "MRCLAM dataset " + (dataset.empty() ? dir.string() : dataset) + ", robot " +
             std::to_string(robot);
  in.source_path = dataset_dir;
  {
    const Lines f = load(dir, "Landmark_Groundtruth.dat");
    if (f.lines.size() > input_checks::kMaxLandmarks) {
      throw ReplayInputError(f.path, 0,
                             "expected at most " + std::to_string(input_checks::kMaxLandmarks) +
                                 " landmarks, found " + std::to_string(f.lines.size()));
    }
    std::unordered_map<int, int> line_of_id;
    for (const TextLine& l : f.lines) {
      expect_columns(f.path, l, 5);
      Landmark m;
      m.id = parse_int(f.path, l, 0);
      if (const auto [it, inserted] = line_of_id.emplace(m.id, l.number); !inserted) {
        throw ReplayInputError(f.path, l.number,
                               "column 1: expected a subject not used before, found " +
                                   std::to_string(m.id) + ", the subject of line " +
                                   std::to_string(it->second) + " as well");
      }
      m.x_m = parse_coordinate(f.path, l, 1);
      m.y_m = parse_coordinate(f.path, l, 2);
      in.landmarks.push_back(m);
    }
  }

  // Times are kept in Unix seconds until the origin is known.
  {
    const Lines f = load(dir, prefix + "Odometry.dat");
    for (const TextLine& l : f.lines) {
      expect_columns(f.path, l, 3);
      in.controls.push_back({parse_double(f.path, l, 0),
                             Control{parse_double(f.path, l, 1), parse_double(f.path, l, 2)}});
    }
    if (in.controls.empty()) throw ReplayInputError(f.path, 0, "no odometry");
    stats.odometry_lines = static_cast<int>(in.controls.size());
    sort_by_time(&in.controls, &stats.out_of_order_lines);
    stats.odometry_repeated_times = keep_last_of_equal_times(&in.controls);
  }
  {
    const Lines f = load(dir, prefix + "Measurement.dat");
    for (const TextLine& l : f.lines) {
      expect_columns(f.path, l, 4);
      ++stats.measurement_lines;
      const double t = parse_double(f.path, l, 0);
      const int barcode = parse_int(f.path, l, 1);
      const double range = parse_distance(f.path, l, 2);
      const double bearing = parse_double(f.path, l, 3);
      auto it = subject_of_barcode.find(barcode);
      if (it == subject_of_barcode.end()) {
        ++stats.unknown_barcodes;
        continue;
      }
      if (it->second < kFirstLandmarkSubject) {
        ++stats.robot_sightings;
        continue;
      }
      Sighting z;
      z.landmark_id = it->second;
      z.range_m = range;
      z.bearing_rad = bearing;
      in.sightings.push_back({t, z, std::nullopt});
    }
    sort_by_time(&in.sightings, &stats.out_of_order_lines);
  }
  {
    const Lines f = load(dir, prefix + "Groundtruth.dat");
    for (const TextLine& l : f.lines) {
      expect_columns(f.path, l, 4);
      in.truth.push_back({parse_double(f.path, l, 0),
                          Pose2(parse_coordinate(f.path, l, 1), parse_coordinate(f.path, l, 2),
                                wrap_angle(parse_double(f.path, l, 3)))});
    }
    if (in.truth.empty()) throw ReplayInputError(f.path, 0, "no ground truth");
    stats.truth_lines = static_cast<int>(in.truth.size());
    sort_by_time(&in.truth, &stats.out_of_order_lines);
    stats.truth_repeated_times = keep_last_of_equal_times(&in.truth);
  }

  // t = 0 where both a command and a true pose exist. The subtraction of two close Unix
  // times is exact (Sterbenz), so equal timestamps stay equal.
  in.time_origin_s = std::max(in.controls.front().t_s, in.truth.front().t_s);
  for (ControlEvent& e : in.controls) e.t_s -= in.time_origin_s;
  for (SightingEvent& e : in.sightings) e.t_s -= in.time_origin_s;
  for (TruthSample& e : in.truth) e.t_s -= in.time_origin_s;

  in.notes = {
      {"dataset", dataset_dir},
      {"robot", std::to_string(robot)},
      {"time origin (Unix s)", std::to_string(in.time_origin_s)},
      {"odometry lines", std::to_string(stats.odometry_lines)},
      {"odometry repeated timestamps (last command held)",
       std::to_string(stats.odometry_repeated_times)},
      {"measurement lines", std::to_string(stats.measurement_lines)},
      {"sightings of other robots (dropped)", std::to_string(stats.robot_sightings)},
      {"unknown barcodes (dropped)", std::to_string(stats.unknown_barcodes)},
      {"ground-truth lines", std::to_string(stats.truth_lines)},
      {"out-of-order lines (sorted)", std::to_string(stats.out_of_order_lines)},
  };
  if (stats_out) *stats_out = stats;
  return in;
}

}  // namespace slamlab
