#include "app/export_files.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "core/graph_slam.hpp"
#include "io/atomic_file.hpp"

namespace slamlab {

const std::vector<std::string>& export_formats() {
  static const std::vector<std::string> formats = {"tum", "g2o"};
  return formats;
}

std::string tum_line(double t_s, const Pose2& pose) {
  const double half = 0.5 * pose(2);
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, "%.9f %.9g %.9g 0 0 0 %.9g %.9g", t_s, pose(0), pose(1),
                std::sin(half), std::cos(half));
  return buffer;
}

void write_exports(const RunRecord& record, const EstimatorSetup& setup,
                   const std::vector<std::string>& formats, const std::string& out_dir) {
  if (formats.empty()) return;
  const std::filesystem::path dir = std::filesystem::path(out_dir) / "export";
  std::filesystem::create_directories(dir);
  for (const std::string& format : formats) {
    if (format == "tum") {
      for (const FilterTrack& track : record.filters) {
        std::string text;
        for (std::size_t k = 0; k < track.mean.size() && k < record.t_s.size(); ++k) {
          text += tum_line(record.t_s[k], track.mean[k]) + '\n';
        }
        write_file_atomically((dir / (track.name + ".tum")).string(), text);
      }
    } else if (format == "g2o") {
      // The graph as the smoother builds it, fed the run's commands and scans but not solved.
      EstimatorSetup own = setup;
      own.association.method = AssociationMethod::kKnown;
      own.graph.resolve_every = 0;
      GraphSlam graph(own);
      for (int k = 0; k < record.step_count(); ++k) {
        const auto uk = static_cast<std::size_t>(k);
        Status status = Status::ok();
        if (k > 0) status = graph.predict(record.command[uk], record.t_s[uk] - record.t_s[uk - 1]);
        if (status) status = graph.update(record.scan[uk]);
        if (!status)
          throw std::runtime_error("--export g2o: step " + std::to_string(k) + ": " +
                                   status.reason());
      }
      write_file_atomically((dir / "run.g2o").string(), graph.g2o_text());
    }
  }
}

}  // namespace slamlab
