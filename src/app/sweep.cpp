#include "app/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/commands.hpp"
#include "io/atomic_file.hpp"
#include "metrics/montecarlo.hpp"
#include "record/number_text.hpp"
#include "render/cairo_util.hpp"
#include "render/pdf_document.hpp"
#include "render/plot.hpp"
#include "render/plots.hpp"
#include "render/report.hpp"
#include "render/report_assets.hpp"
#include "render/style.hpp"
#include "render/surfaces.hpp"

namespace slamlab {
namespace {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

// A number of a list: an integer where written as one, else a double; anything else is
// kept as text (the scenario loader then says what the key expects).
json list_value(const std::string& token) {
  if (token.empty()) return json(token);
  try {
    std::size_t used = 0;
    if (token.find_first_not_of("+-0123456789") == std::string::npos) {
      const long long v = std::stoll(token, &used);
      if (used == token.size()) return json(v);
    }
    const double v = std::stod(token, &used);
    if (used == token.size() && std::isfinite(v)) return json(v);
  } catch (const std::exception&) {
  }
  if (token == "true" || token == "false") return json(token == "true");
  return json(token);
}

bool parse_number(const std::string& text, double* out) {
  try {
    std::size_t used = 0;
    *out = std::stod(text, &used);
    return used == text.size() && std::isfinite(*out);
  } catch (const std::exception&) {
    return false;
  }
}

bool integer_literal(const std::string& text) {
  return !text.empty() && text.find_first_not_of("+-0123456789") == std::string::npos;
}

// Range values are rounded (linear: 12 significant digits, so that 0.005:0.05:10 gives 0.015,
// not 0.015000000000000001; log: 6, 0.00316228) so that tables and labels read well; the
// rounded value is the one run. The ends are kept as written.
double tidy(double v, int digits) {
  char text[40];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return std::strtod(text, nullptr);
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(text);
  while (std::getline(in, cell, sep)) out.push_back(cell);
  if (!text.empty() && text.back() == sep) out.emplace_back();
  return out;
}

bool positive_geometric(const std::vector<json>& values) {
  if (values.size() < 3) return false;
  for (const json& v : values)
    if (!v.is_number() || v.get<double>() <= 0) return false;
  const double r = values[1].get<double>() / values[0].get<double>();
  if (std::abs(r - 1.0) < 1e-9) return false;
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (std::abs(values[i].get<double>() / values[i - 1].get<double>() / r - 1.0) > 1e-6)
      return false;
  }
  // Evenly spaced values are plotted on a linear axis even when their ratios are constant.
  const double step = values[1].get<double>() - values[0].get<double>();
  return std::abs((values[2].get<double>() - values[1].get<double>()) / step - 1.0) > 1e-6;
}

}  // namespace

VaryKey parse_vary(const std::string& argument) {
  const std::string where = "--vary " + argument;
  const std::size_t eq = argument.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UsageError(where + ": expected KEY=VALUES (e.g. sensor.max_range=0.3,0.5,0.7)");
  }
  VaryKey vary;
  vary.key = argument.substr(0, eq);
  const std::string text = argument.substr(eq + 1);
  if (text.empty()) throw UsageError(where + ": the list of values is empty");
  const bool log = text.rfind("log:", 0) == 0;
  const std::vector<std::string> range = split(log ? text.substr(4) : text, ':');
  if (log || range.size() > 1) {
    double start = 0, stop = 0, count = 0;
    if (range.size() != 3 || !parse_number(range[0], &start) || !parse_number(range[1], &stop) ||
        !integer_literal(range[2]) || !parse_number(range[2], &count) || count < 2 ||
        count > 100000) {
      throw UsageError(where + ": expected a range " + (log ? "log:" : "") +
                       "start:stop:count (numbers, count an integer >= 2)");
    }
    if (log && !(start > 0 && stop > 0)) {
      throw UsageError(where + ": a log range needs start and stop > 0");
    }
    const int n = static_cast<int>(count);
    const bool integers = !log && integer_literal(range[0]) && integer_literal(range[1]);
    for (int i = 0; i < n; ++i) {
      const double f = static_cast<double>(i) / (n - 1);
      double v = log ? std::exp(std::log(start) + (std::log(stop) - std::log(start)) * f)
                     : start + (stop - start) * f;
      if (i == 0) v = start;
      if (i == n - 1) v = stop;
      if (integers) {
        const long long r = std::llround(v);
        if (!vary.values.empty() && vary.values.back() == json(r)) {
          throw UsageError(where + ": " + std::to_string(n) + " integers between " + range[0] +
                           " and " + range[1] + " repeat a value");
        }
        vary.values.emplace_back(r);
      } else {
        vary.values.emplace_back(i == 0 || i == n - 1 ? v : tidy(v, log ? 6 : 12));
      }
    }
    vary.log_spaced = log;
  } else {
    for (const std::string& token : split(text, ',')) {
      if (token.empty()) throw UsageError(where + ": empty value in the list");
      vary.values.push_back(list_value(token));
    }
    vary.log_spaced = positive_geometric(vary.values);
  }
  for (std::size_t i = 0; i < vary.values.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (vary.values[i] == vary.values[k]) {
        throw UsageError(where + ": the value " + vary.values[i].dump() + " is listed twice");
      }
    }
  }
  return vary;
}

void set_json_path(ojson* document, const std::string& key, const json& value) {
  const std::string where = "--vary " + key;
  ojson* node = document;
  std::string walked;
  std::size_t i = 0;
  if (key.empty()) throw UsageError("--vary: empty key");
  while (i < key.size()) {
    if (key[i] == '[') {
      const std::size_t close = key.find(']', i);
      const std::string digits = key.substr(i + 1, close == std::string::npos ? 0 : close - i - 1);
      if (close == std::string::npos || !integer_literal(digits) || digits[0] == '-' ||
          digits[0] == '+') {
        throw UsageError(where + ": malformed index after '" + walked + "'");
      }
      const std::size_t index = std::stoul(digits);
      if (!node->is_array()) {
        throw UsageError(where + ": " + walked + " is " +
                         (node->is_null() ? "not in the scenario" : "not a list") +
                         "; write the whole list in the scenario to vary one element");
      }
      if (index >= node->size()) {
        throw UsageError(where + ": " + walked + " has " + std::to_string(node->size()) +
                         " elements, no [" + digits + "]");
      }
      walked += "[" + digits + "]";
      node = &(*node)[index];
      i = close + 1;
      continue;
    }
    if (key[i] == '.') {
      if (walked.empty() || i + 1 >= key.size()) throw UsageError(where + ": malformed key");
      ++i;
    }
    const std::size_t end = key.find_first_of(".[", i);
    const std::string name = key.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (name.empty()) throw UsageError(where + ": malformed key");
    if (node->is_null()) *node = ojson::object();
    if (!node->is_object()) {
      throw UsageError(where + ": " + walked + " is not an object, it has no key '" + name + "'");
    }
    walked += (walked.empty() ? "" : ".") + name;
    node = &(*node)[name];
    i = end == std::string::npos ? key.size() : end;
  }
  *node = value;
}

int SweepSetup::cell_count() const {
  int n = 1;
  for (const VaryKey& k : keys) n *= static_cast<int>(k.values.size());
  return n;
}

std::vector<json> SweepSetup::cell_values(int cell) const {
  std::vector<json> out(keys.size());
  for (std::size_t k = keys.size(); k-- > 0;) {
    const int n = static_cast<int>(keys[k].values.size());
    out[k] = keys[k].values[static_cast<std::size_t>(cell % n)];
    cell /= n;
  }
  return out;
}

json sweep_setup_json(const SweepSetup& s) {
  json keys = json::array();
  for (const VaryKey& k : s.keys) {
    keys.push_back({{"key", k.key}, {"values", k.values}, {"log_spaced", k.log_spaced}});
  }
  json j = monte_carlo_setup_json(s.base);
  j["vary"] = keys;
  return j;
}

SweepSetup sweep_setup_from_json(const json& j) {
  SweepSetup s;
  s.base = monte_carlo_setup_from_json(j, "sweep part");
  try {
    for (const json& k : j.at("vary")) {
      VaryKey v;
      v.key = k.at("key").get<std::string>();
      v.values = k.at("values").get<std::vector<json>>();
      v.log_spaced = k.at("log_spaced").get<bool>();
      if (v.values.empty()) throw UsageError("a key without values");
      s.keys.push_back(std::move(v));
    }
  } catch (const json::exception& e) {
    throw UsageError(std::string("malformed sweep setup (") + e.what() + ")");
  }
  if (s.keys.empty() || s.keys.size() > 2 || s.base.runs < 1) {
    throw UsageError("malformed sweep setup (1 or 2 keys and runs >= 1 expected)");
  }
  return s;
}

namespace {

std::string csv_cell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string value_text(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

std::string opt(const std::optional<double>& v) { return v ? format_double(*v) : ""; }

// Numbers for the reader: 4 significant digits.
std::string sig(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

using render::base64;
using render::html_escape;

struct CellSummary {
  std::vector<json> values;
  std::vector<MonteCarloFilterSummary> filters;
  std::vector<double> runtime_us_per_step;  // mean over the cell's runs, per filter
};

std::vector<CellSummary> summarize(const SweepResult& r) {
  std::vector<CellSummary> out;
  for (int c = 0; c < r.setup.cell_count(); ++c) {
    CellSummary cell;
    cell.values = r.setup.cell_values(c);
    const auto& runs = r.runs[static_cast<std::size_t>(c)];
    cell.filters = summarize_monte_carlo(runs);
    for (std::size_t f = 0; f < cell.filters.size(); ++f) {
      double sum = 0;
      for (const auto& run : runs) sum += run[f].runtime_us_per_step;
      cell.runtime_us_per_step.push_back(runs.empty() ? 0.0 : sum / runs.size());
    }
    out.push_back(std::move(cell));
  }
  return out;
}

std::string metric_label(const std::string& metric) {
  if (metric == "position_rmse_m") return "position RMSE [m]";
  if (metric == "heading_rmse_rad") return "heading RMSE [rad]";
  if (metric == "landmark_rmse_m") return "landmark RMSE [m]";
  return "ANEES (3 dof)";
}

std::optional<Spread> metric_of(const MonteCarloFilterSummary& s, const std::string& metric) {
  if (metric == "position_rmse_m") return s.position_rmse_m;
  if (metric == "heading_rmse_rad") return s.heading_rmse_rad;
  if (metric == "landmark_rmse_m") return s.landmark_rmse_m;
  if (s.anees) return Spread{*s.anees, 0.0, *s.anees, *s.anees};
  return std::nullopt;
}

struct Figure {
  std::string name;  // file stem under plots/
  std::string caption;
  render::DrawFunction draw;
  int width_px = 900, height_px = 440;
};

double x_of(const VaryKey& key, std::size_t i) {
  return key.values[i].is_number() ? key.values[i].get<double>() : static_cast<double>(i);
}

// Metric against the one key: per filter the mean over runs, a band of +-1 standard
// deviation, and for ANEES the 95% band of a consistent filter.
Figure line_figure(const SweepResult& r, const std::vector<CellSummary>& cells,
                   const std::string& metric) {
  const VaryKey& key = r.setup.keys[0];
  render::PlotSpec spec;
  spec.title = metric_label(metric) + " against " + key.key;
  spec.x_label = key.key;
  spec.y_label = metric_label(metric);
  spec.log_x = key.log_spaced;
  spec.decimate = false;
  const std::size_t filters = cells.front().filters.size();
  std::vector<render::Series> bands, lines;
  for (std::size_t f = 0; f < filters; ++f) {
    render::Series band, line, points;
    const std::string& name = cells.front().filters[f].name;
    const render::Rgba colour = render::filter_colour(name, static_cast<int>(f));
    band.kind = render::Series::Kind::kBand;
    band.colour = {colour.r, colour.g, colour.b, 0.18};
    line.label = name + (metric == "anees" ? "" : " (mean, band: +-1 std over runs)");
    line.colour = colour;
    line.dashed = f % 2 == 1;  // readable without colour
    points.kind = render::Series::Kind::kPoints;
    points.colour = colour;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::optional<Spread> s = metric_of(cells[i].filters[f], metric);
      const double x = x_of(key, i);
      if (!s) continue;
      line.x.push_back(x);
      line.y.push_back(s->mean);
      band.x.push_back(x);
      band.y.push_back(s->mean);
      band.y_lo.push_back(s->mean - s->std);
      band.y_hi.push_back(s->mean + s->std);
    }
    points.x = line.x;
    points.y = line.y;
    if (metric != "anees") bands.push_back(band);
    lines.push_back(line);
    lines.push_back(points);
    if (metric == "anees") {
      render::Series lo, hi;
      lo.colour = hi.colour = {colour.r, colour.g, colour.b, 0.6};
      lo.dashed = hi.dashed = true;
      lo.line_width_px = hi.line_width_px = 1.0;
      if (f == 0) lo.label = "95% band of a consistent filter";
      for (std::size_t i = 0; i < cells.size(); ++i) {
        lo.x.push_back(x_of(key, i));
        hi.x.push_back(x_of(key, i));
        lo.y.push_back(cells[i].filters[f].band.lower);
        hi.y.push_back(cells[i].filters[f].band.upper);
      }
      bands.push_back(lo);
      bands.push_back(hi);
    }
  }
  for (render::Series& s : bands) spec.series.push_back(std::move(s));
  for (render::Series& s : lines) spec.series.push_back(std::move(s));
  spec.note = std::to_string(r.setup.base.runs) + " runs per value";
  // A little room beside the first and the last value, so their points are not cut.
  double lo = x_of(key, 0), hi = lo;
  for (std::size_t i = 0; i < key.values.size(); ++i) {
    lo = std::min(lo, x_of(key, i));
    hi = std::max(hi, x_of(key, i));
  }
  if (hi > lo) {
    if (spec.log_x && lo > 0) {
      const double pad = std::pow(hi / lo, 0.03);
      spec.x_min = lo / pad;
      spec.x_max = hi * pad;
    } else {
      spec.x_min = lo - 0.03 * (hi - lo);
      spec.x_max = hi + 0.03 * (hi - lo);
    }
  }
  Figure fig;
  fig.name = "sweep_" + metric;
  fig.caption = metric_label(metric) + " against " + key.key + ", " +
                std::to_string(r.setup.base.runs) + " runs per value" +
                (metric == "anees" ? "; dashed: the 95% band of a consistent filter"
                                   : "; band: +-1 standard deviation over the runs");
  fig.draw = [spec](cairo_t* cr, double w, double h) {
    render::PlotPage page;
    page.panels.push_back(spec);
    render::draw_page(cr, page, w, h);
  };
  return fig;
}

// A colour from light yellow (low) to dark blue (high), readable in grey as light to dark.
render::Rgba ramp(double t) {
  static const double stops[][3] = {{1.00, 0.98, 0.80},
                                    {0.63, 0.85, 0.71},
                                    {0.25, 0.71, 0.77},
                                    {0.17, 0.40, 0.66},
                                    {0.05, 0.13, 0.35}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double u = t - i;
  return {stops[i][0] + (stops[i + 1][0] - stops[i][0]) * u,
          stops[i][1] + (stops[i + 1][1] - stops[i][1]) * u,
          stops[i][2] + (stops[i + 1][2] - stops[i][2]) * u, 1.0};
}

// Two keys: the metric's mean per cell of one filter, the first key down, the second across.
Figure heat_figure(const SweepResult& r, const std::vector<CellSummary>& cells, std::size_t f,
                   const std::string& metric) {
  const VaryKey& a = r.setup.keys[0];
  const VaryKey& b = r.setup.keys[1];
  const std::string name = cells.front().filters[f].name;
  std::vector<std::optional<double>> v;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const CellSummary& c : cells) {
    const std::optional<Spread> s = metric_of(c.filters[f], metric);
    v.push_back(s ? std::optional<double>(s->mean) : std::nullopt);
    if (s) {
      lo = std::min(lo, s->mean);
      hi = std::max(hi, s->mean);
    }
  }
  Figure fig;
  fig.name = "heatmap_" + name + "_" + metric;
  fig.caption = name + ": " + metric_label(metric) + " (mean over " +
                std::to_string(r.setup.base.runs) + " runs) for every " + a.key + " (rows) and " +
                b.key + " (columns)";
  fig.width_px = 900;
  fig.height_px = 160 + 44 * static_cast<int>(a.values.size());
  fig.draw = [=](cairo_t* cr, double w, double h) {
    using render::Align;
    using render::VAlign;
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    const double font = 14.0;
    const double left = 150, top = 70, right = 120, bottom = 60;
    const double cw = (w - left - right) / b.values.size();
    const double ch = (h - top - bottom) / a.values.size();
    render::set_colour(cr, render::colours::kInk);
    render::draw_text(cr, name + ": " + metric_label(metric), w / 2, 24, font * 1.15,
                      Align::kCenter, VAlign::kMiddle);
    render::draw_text(cr, b.key, left + (w - left - right) / 2, h - 18, font, Align::kCenter,
                      VAlign::kMiddle);
    render::draw_text(cr, a.key, 12, top - 18, font, Align::kLeft, VAlign::kMiddle);
    for (std::size_t i = 0; i < a.values.size(); ++i) {
      render::set_colour(cr, render::colours::kInk);
      render::draw_text(cr, value_text(a.values[i]), left - 8, top + ch * (i + 0.5), font * 0.9,
                        Align::kRight, VAlign::kMiddle);
      for (std::size_t j = 0; j < b.values.size(); ++j) {
        const std::optional<double>& x = v[i * b.values.size() + j];
        const double t = x && hi > lo ? (*x - lo) / (hi - lo) : 0.0;
        const render::Rgba c = x ? ramp(t) : render::Rgba{0.85, 0.85, 0.85, 1.0};
        render::set_colour(cr, c);
        cairo_rectangle(cr, left + cw * j, top + ch * i, cw, ch);
        cairo_fill(cr);
        render::set_colour(cr, t > 0.55 ? render::Rgba{1, 1, 1, 1} : render::colours::kInk);
        render::draw_text(cr, x ? sig(*x) : "n/a", left + cw * (j + 0.5), top + ch * (i + 0.5),
                          font * 0.85, Align::kCenter, VAlign::kMiddle);
      }
    }
    render::set_colour(cr, render::colours::kInk);
    for (std::size_t j = 0; j < b.values.size(); ++j) {
      render::draw_text(cr, value_text(b.values[j]), left + cw * (j + 0.5), h - bottom + 14,
                        font * 0.9, Align::kCenter, VAlign::kMiddle);
    }
    // Colour bar.
    const double bx = w - right + 30, by = top, bh = h - top - bottom;
    for (int k = 0; k < 64; ++k) {
      render::set_colour(cr, ramp(1.0 - k / 63.0));
      cairo_rectangle(cr, bx, by + bh * k / 64.0, 18, bh / 64.0 + 0.5);
      cairo_fill(cr);
    }
    render::set_colour(cr, render::colours::kInk);
    if (std::isfinite(lo)) {
      render::draw_text(cr, sig(hi), bx + 22, by, font * 0.8, Align::kLeft, VAlign::kMiddle);
      render::draw_text(cr, sig(lo), bx + 22, by + bh, font * 0.8, Align::kLeft, VAlign::kMiddle);
    }
  };
  return fig;
}

std::vector<std::string> plotted_metrics(const SweepResult& r) {
  std::vector<std::string> m{"position_rmse_m", "heading_rmse_rad"};
  if (r.setup.base.mode == "slam") m.push_back("landmark_rmse_m");
  m.push_back("anees");
  return m;
}

}  // namespace

bool is_sweep_output(const std::string& relative) {
  return relative == "sweep.json" || relative == "sweep.csv" || relative == "sweep_runtime.csv" ||
         relative == "sweep_report.html" || relative == "sweep_report.pdf" ||
         relative.rfind("plots", 0) == 0;
}

void write_sweep_outputs(const SweepResult& r, const std::string& dir_text) {
  const std::filesystem::path dir(dir_text);
  const std::vector<CellSummary> cells = summarize(r);
  const SweepSetup& s = r.setup;

  ojson j;
  j["scenario"] = s.base.scenario;
  j["mode"] = s.base.mode;
  j["runs"] = s.base.runs;
  j["first_seed"] = s.base.first_seed;
  j["command_line"] = s.base.command_line;
  ojson vary = ojson::array();
  for (const VaryKey& k : s.keys) {
    vary.push_back({{"key", k.key}, {"values", k.values}, {"log_spaced", k.log_spaced}});
  }
  j["vary"] = vary;
  ojson cell_list = ojson::array();
  std::string header = "cell";
  for (const VaryKey& k : s.keys) header += "," + csv_cell(k.key);
  std::string csv = header +
                    ",filter,runs,diverged,position_rmse_mean_m,position_rmse_std_m,"
                    "heading_rmse_mean_rad,heading_rmse_std_rad,final_position_error_mean_m,"
                    "landmark_rmse_mean_m,landmark_rmse_std_m,anees,anees_band_lower,"
                    "anees_band_upper,anees_in_band,steps_in_band,nees_undefined_steps\n";
  std::string runtime_csv = header + ",filter,runs,runtime_us_per_step_mean\n";
  for (std::size_t c = 0; c < cells.size(); ++c) {
    ojson cell;
    cell["cell"] = c;
    ojson values = ojson::object();
    std::string prefix = std::to_string(c);
    for (std::size_t k = 0; k < s.keys.size(); ++k) {
      values[s.keys[k].key] = cells[c].values[k];
      prefix += "," + csv_cell(value_text(cells[c].values[k]));
    }
    cell["values"] = values;
    ojson filters = ojson::object();
    for (std::size_t f = 0; f < cells[c].filters.size(); ++f) {
      const MonteCarloFilterSummary& m = cells[c].filters[f];
      filters[m.name] = monte_carlo_filter_json(m);
      csv += prefix + "," + m.name + "," + std::to_string(m.runs) + "," +
             std::to_string(m.diverged) + "," + format_double(m.position_rmse_m.mean) + "," +
             format_double(m.position_rmse_m.std) + "," + format_double(m.heading_rmse_rad.mean) +
             "," + format_double(m.heading_rmse_rad.std) + "," +
             format_double(m.final_position_error_m.mean) + "," +
             (m.landmark_rmse_m ? format_double(m.landmark_rmse_m->mean) : "") + "," +
             (m.landmark_rmse_m ? format_double(m.landmark_rmse_m->std) : "") + "," + opt(m.anees) +
             "," + format_double(m.band.lower) + "," + format_double(m.band.upper) + "," +
             (m.anees ? (m.band.contains(*m.anees) ? "true" : "false") : "") + "," +
             opt(m.steps_in_band) + "," + std::to_string(m.nees_undefined_steps) + "\n";
      runtime_csv += prefix + "," + m.name + "," + std::to_string(m.runs) + "," +
                     format_double(cells[c].runtime_us_per_step[f]) + "\n";
    }
    cell["filters"] = filters;
    cell_list.push_back(cell);
  }
  j["cells"] = cell_list;
  write_file_atomically((dir / "sweep.json").string(), j.dump(2) + "\n");
  write_file_atomically((dir / "sweep.csv").string(), csv);
  write_file_atomically((dir / "sweep_runtime.csv").string(), runtime_csv);

  std::vector<Figure> figures;
  if (s.keys.size() == 1) {
    for (const std::string& m : plotted_metrics(r)) figures.push_back(line_figure(r, cells, m));
  } else {
    for (std::size_t f = 0; f < cells.front().filters.size(); ++f) {
      for (const std::string& m : plotted_metrics(r)) {
        if (m == "heading_rmse_rad") continue;
        figures.push_back(heat_figure(r, cells, f, m));
      }
    }
  }
  std::string error;
  for (const Figure& fig : figures) {
    const std::string stem = (dir / "plots" / fig.name).string();
    std::filesystem::create_directories(dir / "plots");
    // Points at 72 per inch: the vector files have the PNG's size.
    if (!render::save_png(fig.draw, fig.width_px, fig.height_px, stem + ".png", &error) ||
        !render::save_svg(fig.draw, fig.width_px, fig.height_px, stem + ".svg", &error) ||
        !render::save_pdf(fig.draw, fig.width_px, fig.height_px, stem + ".pdf", &error)) {
      throw std::runtime_error(error);
    }
  }

  // The report: one self-contained page, the plots inlined as SVG images.
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      << "<title>slamlab sweep: " << html_escape(s.base.scenario) << "</title>\n<style>"
      << render::report_assets::kStyle << "</style></head><body>\n";
  std::string keys_text;
  for (const VaryKey& k : s.keys) keys_text += (keys_text.empty() ? "" : " \u00d7 ") + k.key;
  out << "<h1>" << html_escape(s.base.scenario) << ": sweep of " << html_escape(keys_text)
      << " <span class=\"muted\" style=\"font-weight:normal\">(" << html_escape(s.base.mode)
      << ")</span></h1>\n";
  out << "<h2 class=\"first\">What was run</h2>\n<table class=\"kv run\">\n";
  auto kv = [&](const std::string& k, const std::string& v) {
    out << "<tr><th>" << html_escape(k) << "</th><td>" << html_escape(v) << "</td></tr>\n";
  };
  kv("scenario", s.base.scenario);
  kv("problem", s.base.mode);
  kv("slamlab version", SLAMLAB_VERSION);
  for (const VaryKey& k : s.keys) {
    std::string values;
    for (const json& v : k.values) values += (values.empty() ? "" : ", ") + value_text(v);
    kv(k.key, values + (k.log_spaced ? " (log spaced)" : ""));
  }
  kv("runs per cell", std::to_string(s.base.runs) + " (seeds " + std::to_string(s.base.first_seed) +
                          " to " + std::to_string(s.base.first_seed + s.base.runs - 1) +
                          ", the same in every cell)");
  kv("command line", s.base.command_line);
  out << "</table>\n";
  out << "<h2>Results</h2>\n<p class=\"muted\">Mean and standard deviation over the runs that "
         "did not diverge; ANEES is the average pose NEES over runs and steps, with the 95% "
         "chi-square band of a consistent filter; \u201csteps in band\u201d is the share of "
         "steps whose average NEES over the runs lies in it. Runtimes are in "
         "sweep_runtime.csv (measured, so they differ between runs).</p>\n";
  out << "<table class=\"results\"><thead><tr>";
  for (const VaryKey& k : s.keys) out << "<th>" << html_escape(k.key) << "</th>";
  out << "<th>filter</th><th class=\"n\">diverged</th><th class=\"n\">position RMSE [m]</th>"
         "<th class=\"n\">heading RMSE [rad]</th>";
  if (s.base.mode == "slam") out << "<th class=\"n\">landmark RMSE [m]</th>";
  out << "<th class=\"n\">ANEES</th><th class=\"n\">95% band</th><th class=\"n\">steps in "
         "band</th></tr></thead><tbody>\n";
  auto pm = [](const Spread& v) { return sig(v.mean) + " \u00b1 " + sig(v.std); };
  for (const CellSummary& c : cells) {
    for (const MonteCarloFilterSummary& m : c.filters) {
      out << "<tr>";
      for (const json& v : c.values)
        out << "<td class=\"n\">" << html_escape(value_text(v)) << "</td>";
      const render::Rgba col = render::filter_colour(m.name, 0);
      char swatch[96];
      std::snprintf(swatch, sizeof swatch,
                    "<span class=\"swatch\" style=\"background:rgb(%d,%d,%d)\"></span>",
                    static_cast<int>(col.r * 255), static_cast<int>(col.g * 255),
                    static_cast<int>(col.b * 255));
      out << "<td>" << swatch << html_escape(m.name) << "</td><td class=\"n\">" << m.diverged
          << " of " << m.runs << "</td><td class=\"n\">" << pm(m.position_rmse_m)
          << "</td><td class=\"n\">" << pm(m.heading_rmse_rad) << "</td>";
      if (s.base.mode == "slam") {
        out << "<td class=\"n\">" << (m.landmark_rmse_m ? pm(*m.landmark_rmse_m) : "\u2014")
            << "</td>";
      }
      const bool in = m.anees && m.band.contains(*m.anees);
      out << "<td class=\"n\"><span class=\"" << (m.anees ? (in ? "ok" : "bad") : "") << "\">"
          << (m.anees ? sig(*m.anees) : "\u2014") << "</span></td><td class=\"n\">"
          << sig(m.band.lower) << " \u2013 " << sig(m.band.upper) << "</td><td class=\"n\">"
          << (m.steps_in_band ? sig(100 * *m.steps_in_band) + " %" : "\u2014") << "</td></tr>\n";
    }
  }
  out << "</tbody></table>\n<h2>Plots</h2>\n";
  for (const Figure& fig : figures) {
    out << "<figure><img alt=\"" << html_escape(fig.caption)
        << "\" src=\"data:image/svg+xml;base64,"
        << base64(render::svg_string(fig.draw, fig.width_px, fig.height_px)) << "\"><figcaption>"
        << html_escape(fig.caption) << " (plots/" << fig.name
        << ".png, .svg, .pdf)</figcaption></figure>\n";
  }
  out << "</body></html>\n";
  write_file_atomically((dir / "sweep_report.html").string(), out.str());

  // The same report on A4 pages: the table of the page, then the plots as vectors.
  render::PdfDocument pdf("slamlab " SLAMLAB_VERSION " \u00b7 sweep of " + s.base.scenario);
  pdf.heading(s.base.scenario + ": sweep of " + keys_text + " (" + s.base.mode + ")", 1);
  render::PdfTable run_table;
  run_table.header = {"what", "value"};
  run_table.first_column_bold = true;
  run_table.rows = {{"scenario", s.base.scenario}, {"problem", s.base.mode}};
  for (const VaryKey& k : s.keys) {
    std::string values;
    for (const json& v : k.values) values += (values.empty() ? "" : ", ") + value_text(v);
    run_table.rows.push_back({k.key, values + (k.log_spaced ? " (log spaced)" : "")});
  }
  run_table.rows.push_back(
      {"runs per cell",
       std::to_string(s.base.runs) + " (seeds " + std::to_string(s.base.first_seed) + " to " +
           std::to_string(s.base.first_seed + s.base.runs - 1) + ", the same in every cell)"});
  run_table.rows.push_back({"command line", s.base.command_line});
  pdf.heading("What was run", 2);
  pdf.table(run_table);
  pdf.heading("Results", 2);
  pdf.paragraph(
      "Mean \u00b1 standard deviation over the runs that did not diverge; ANEES is the average "
      "pose NEES over runs and steps, against the 95% chi-square band of a consistent filter.",
      true);
  render::PdfTable results;
  for (const VaryKey& k : s.keys) results.header.push_back(k.key);
  const std::size_t key_columns = results.header.size();
  for (const char* h : {"filter", "diverged", "position RMSE [m]", "heading RMSE [rad]"}) {
    results.header.push_back(h);
  }
  if (s.base.mode == "slam") results.header.push_back("landmark RMSE [m]");
  for (const char* h : {"ANEES", "95% band", "steps in band"}) results.header.push_back(h);
  results.align.assign(results.header.size(), render::PdfTable::Align::kRight);
  results.align[key_columns] = render::PdfTable::Align::kLeft;
  for (const CellSummary& c : cells) {
    for (const MonteCarloFilterSummary& m : c.filters) {
      std::vector<std::string> row;
      for (const json& v : c.values) row.push_back(value_text(v));
      row.push_back(m.name);
      row.push_back(std::to_string(m.diverged) + " of " + std::to_string(m.runs));
      row.push_back(pm(m.position_rmse_m));
      row.push_back(pm(m.heading_rmse_rad));
      if (s.base.mode == "slam") {
        row.push_back(m.landmark_rmse_m ? pm(*m.landmark_rmse_m) : "\u2014");
      }
      row.push_back(m.anees ? sig(*m.anees) : "\u2014");
      row.push_back(sig(m.band.lower) + " \u2013 " + sig(m.band.upper));
      row.push_back(m.steps_in_band ? sig(100 * *m.steps_in_band) + " %" : "\u2014");
      results.rows.push_back(std::move(row));
    }
  }
  pdf.table(results);
  pdf.new_page();
  pdf.heading("Plots", 2);
  for (const Figure& fig : figures) {
    pdf.figure(fig.draw, fig.width_px, fig.height_px,
               fig.caption + " (plots/" + fig.name + ".png, .svg, .pdf)", 0.4);
  }
  if (!pdf.save((dir / "sweep_report.pdf").string(), &error)) throw std::runtime_error(error);
}

void print_sweep_summary(const SweepResult& r) {
  const std::vector<CellSummary> cells = summarize(r);
  for (const CellSummary& c : cells) {
    std::string label;
    for (std::size_t k = 0; k < c.values.size(); ++k) {
      label += (label.empty() ? "" : ", ") + r.setup.keys[k].key + "=" + value_text(c.values[k]);
    }
    for (const MonteCarloFilterSummary& m : c.filters) {
      std::printf("%s %s: position RMSE %.4g +- %.4g m, ANEES %s%s\n", label.c_str(),
                  m.name.c_str(), m.position_rmse_m.mean, m.position_rmse_m.std,
                  m.anees ? sig(*m.anees).c_str() : "n/a",
                  m.diverged ? (", " + std::to_string(m.diverged) + " diverged").c_str() : "");
    }
  }
}

}  // namespace slamlab
