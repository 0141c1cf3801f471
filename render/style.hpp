#pragma once

// Colours and sizes shared by every picture, so a filter has one colour everywhere
// (frames, figures, plots, report).

#include <string>
#include <vector>

namespace slamlab::render {

struct Rgba {
  double r = 0.0, g = 0.0, b = 0.0, a = 1.0;
  static Rgba hex(unsigned rgb, double alpha = 1.0) {
    return {((rgb >> 16) & 0xff) / 255.0, ((rgb >> 8) & 0xff) / 255.0, (rgb & 0xff) / 255.0, alpha};
  }
  std::string css() const;  // "#rrggbb"
};

namespace colours {
inline const Rgba kBackground = Rgba::hex(0xffffff);
inline const Rgba kInk = Rgba::hex(0x222222);  // text, axes
inline const Rgba kGrid = Rgba::hex(0xe4e4e4);
inline const Rgba kTruth = Rgba::hex(0x222222);     // true trajectory and robot
inline const Rgba kPlanned = Rgba::hex(0x8c8c8c);   // planned path and waypoints
inline const Rgba kLandmark = Rgba::hex(0x2e7d32);  // true landmarks (green squares)
inline const Rgba kSensor = Rgba::hex(0x5b8cc4);    // sensor range circle
inline const Rgba kRay = Rgba::hex(0xe0a100);       // rays to observed landmarks
inline const Rgba kBand = Rgba::hex(0x9e9e9e);      // chi-square band
inline const Rgba kDiverged = Rgba::hex(0xc62828);
}  // namespace colours

// Okabe-Ito colours (safe for colour-blind readers); an estimator with a colour in the
// registry (ekf blue, ukf vermillion) keeps it whatever order it runs in, others take the
// next free colour by position.
Rgba filter_colour(const std::string& filter_name, int index);

// Where several estimators share a plot, they differ by more than colour, so that the plot
// reads in black and white: a dash pattern (the first solid; lengths in device units) and a
// point shape, by position among the estimators shown.
enum class PointShape { kCircle, kSquare, kTriangle, kDiamond };
std::vector<double> series_dash(int position);
PointShape series_point_shape(int position);

}  // namespace slamlab::render
