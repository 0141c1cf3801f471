// The report in headless Chromium: it loads with no console error and no network request,
// every image decodes, the video can play, and the landmark tables hold the metrics' values.
// A script injected into a copy of the page writes its findings into the DOM, which
// --dump-dom prints.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "render/fake_run.hpp"
#include "render/render.hpp"

namespace slamlab::render {
namespace {

namespace fs = std::filesystem;

const char* kChromium = "/usr/bin/chromium";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

const char* kHeadProbe = R"JS(<script>
window.__probe = {errors: [], csp: []};
window.addEventListener('error', function (e) {
  __probe.errors.push(String(e.message || (e.target && e.target.tagName + ' failed to load') || 'error'));
}, true);
window.addEventListener('unhandledrejection', function (e) { __probe.errors.push('unhandled rejection: ' + e.reason); });
document.addEventListener('securitypolicyviolation', function (e) { __probe.csp.push(e.blockedURI + ' ' + e.violatedDirective); });
(function () { var original = console.error; console.error = function () {
  __probe.errors.push(Array.prototype.join.call(arguments, ' ')); original.apply(console, arguments); }; })();
</script>)JS";

const char* kEndProbe = R"JS(<script>
// The player's frames sit in <template>s, which load nothing: copy them into hidden
// images now, so that the load event waits for every one of them to decode.
var __hidden = document.createElement('div'); __hidden.style.display = 'none';
document.querySelectorAll('template').forEach(function (t) {
  t.content.querySelectorAll('img').forEach(function (i) {
    var copy = document.createElement('img'); copy.src = i.getAttribute('src'); __hidden.appendChild(copy); });
});
document.body.appendChild(__hidden);
window.addEventListener('load', function () {
  var images = Array.from(document.images).filter(function (i) { return i.hasAttribute('src'); });
  var bad = images.filter(function (i) { return !(i.complete && i.naturalWidth > 0); }).length;
  var videos = Array.from(document.querySelectorAll('video')).map(function (v) {
    return new Promise(function (resolve) {
      if (v.readyState >= 3) return resolve(true);
      v.addEventListener('canplay', function () { resolve(true); });
      v.addEventListener('error', function () { resolve(false); });
      setTimeout(function () { resolve(v.readyState >= 2); }, 15000);
    });
  });
  Promise.all(videos).then(function (playable) {
    var tables = Array.from(document.querySelectorAll('table.landmarks')).map(function (t) {
      return {filter: t.getAttribute('data-filter'), rows: Array.from(t.tBodies[0].rows).map(function (row) {
        return Array.from(row.cells).map(function (c) {
          return c.hasAttribute('data-value') ? Number(c.getAttribute('data-value')) : null; }); })};
    });
    var external = performance.getEntriesByType('resource').map(function (e) { return e.name; })
        .filter(function (n) { return n.indexOf('data:') !== 0; });
    var label = document.querySelector('.player .label');
    var out = {images: images.length, bad_images: bad,
               videos: playable.length, playable: playable.filter(function (x) { return x; }).length,
               mp4_support: document.createElement('video').canPlayType('video/mp4; codecs="avc1.64001f"'),
               errors: __probe.errors, csp: __probe.csp, external: external, tables: tables,
               player_label: label ? label.textContent : ''};
    var pre = document.createElement('pre'); pre.id = 'probe-result';
    pre.textContent = 'PROBE' + JSON.stringify(out) + 'EBORP';
    document.body.appendChild(pre);
  });
});
</script>)JS";

std::string unescape_html(std::string s) {
  const std::pair<const char*, const char*> entities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + 1))
      s.replace(at, std::strlen(from), to);
  }
  return s;
}

TEST(ReportInChromium, LoadsOfflineWithTablesImagesAndVideo) {
  if (access(kChromium, X_OK) != 0) GTEST_SKIP() << kChromium << " is missing";
  const fs::path dir =
      fs::temp_directory_path() / ("slamlab_report_chromium_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const RunRecord record =
      fake::fake_run(fake::FakeRunOptions{121, Problem::kSlam, {"ekf", "ukf"}, 4.0});
  const std::vector<FilterMetrics> metrics = fake::fake_metrics(record);
  RenderOptions options;
  options.width_px = 640;
  options.height_px = 360;
  options.every_steps = 6;
  options.jobs = 2;
  options.report_player_width_px = 320;
  options.date_text = "2024-01-01 00:00 UTC";
  const RenderResult result = render_run(record, metrics, options, (dir / "out").string());
  ASSERT_TRUE(result.ok) << result.error;
  const bool have_ffmpeg = fs::exists(dir / "out" / "animation_ekf.mp4");

  std::string html = slurp(dir / "out" / "report.html");
  const std::size_t head = html.find("<head>");
  ASSERT_NE(head, std::string::npos);
  html.insert(head + 6, kHeadProbe);
  const std::size_t body_end = html.rfind("</body>");
  ASSERT_NE(body_end, std::string::npos);
  html.insert(body_end, kEndProbe);
  // The copy lies in a folder of its own: a relative link to a file beside the report
  // would fail to load and show up.
  fs::create_directories(dir / "probe");
  std::ofstream(dir / "probe" / "report.html", std::ios::binary) << html;

  const std::string command =
      std::string(kChromium) +
      " --headless --no-sandbox --disable-gpu --disable-background-networking "
      "--disable-component-update"
      " --disable-sync --no-first-run --disable-quic --mute-audio "
      "--autoplay-policy=no-user-gesture-required"
      " --enable-logging=stderr --v=0 --virtual-time-budget=30000 --user-data-dir=" +
      (dir / "profile").string() + " --dump-dom file://" +
      (dir / "probe" / "report.html").string() + " > " + (dir / "dom.html").string() + " 2> " +
      (dir / "stderr.txt").string();
  // On a busy machine the page may not be done when Chromium dumps it: try once more.
  std::string dom;
  for (int attempt = 0; attempt < 2 && dom.find("}EBORP") == std::string::npos; ++attempt) {
    ASSERT_EQ(std::system(command.c_str()), 0) << slurp(dir / "stderr.txt");
    dom = slurp(dir / "dom.html");
  }
  const std::size_t begin = dom.find("PROBE{"), end = dom.find("}EBORP") + 1;
  ASSERT_TRUE(begin != std::string::npos && end != std::string::npos)
      << "no probe result; stderr:\n"
      << slurp(dir / "stderr.txt");
  const nlohmann::json probe =
      nlohmann::json::parse(unescape_html(dom.substr(begin + 5, end - begin - 5)));

  std::cout << "probe: images " << probe["images"] << ", videos " << probe["videos"]
            << " (playable " << probe["playable"] << ", mp4 support " << probe["mp4_support"]
            << "), ffmpeg " << have_ffmpeg << "\n";
  EXPECT_TRUE(probe["errors"].empty()) << probe["errors"].dump();
  EXPECT_TRUE(probe["csp"].empty()) << "blocked requests: " << probe["csp"].dump();
  EXPECT_TRUE(probe["external"].empty()) << "network requests: " << probe["external"].dump();
  // Console errors also reach Chromium's log.
  const std::string log = slurp(dir / "stderr.txt");
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;

  // Every image decodes: figures, plots and the player's frames.
  EXPECT_GT(probe["images"].get<int>(), 20);
  EXPECT_EQ(probe["bad_images"].get<int>(), 0);
  EXPECT_NE(probe["player_label"].get<std::string>().find("frame 21 / 21"), std::string::npos)
      << probe["player_label"];
  if (have_ffmpeg) {
    EXPECT_EQ(probe["videos"].get<int>(), 2);
    EXPECT_EQ(probe["playable"].get<int>(), 2) << "mp4 support: " << probe["mp4_support"];
  }

  // One landmark table per filter, one row per landmark, the values of FilterMetrics.
  const nlohmann::json& tables = probe["tables"];
  ASSERT_EQ(tables.size(), metrics.size());
  for (std::size_t f = 0; f < metrics.size(); ++f) {
    EXPECT_EQ(tables[f]["filter"], metrics[f].name);
    const nlohmann::json& rows = tables[f]["rows"];
    ASSERT_EQ(rows.size(), metrics[f].landmarks.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const LandmarkError& l = metrics[f].landmarks[i];
      const nlohmann::json& row = rows[i];
      ASSERT_EQ(row.size(), 9u);
      EXPECT_EQ(row[0].get<int>(), l.id);
      EXPECT_DOUBLE_EQ(row[1].get<double>(), l.true_x_m);
      EXPECT_DOUBLE_EQ(row[2].get<double>(), l.true_y_m);
      if (l.mapped) {
        EXPECT_DOUBLE_EQ(row[3].get<double>(), l.est_x_m);
        EXPECT_DOUBLE_EQ(row[4].get<double>(), l.est_y_m);
        EXPECT_DOUBLE_EQ(row[5].get<double>(), l.error_m);
        EXPECT_DOUBLE_EQ(row[6].get<double>(), l.std_x_m);
        EXPECT_DOUBLE_EQ(row[7].get<double>(), l.std_y_m);
      } else {
        EXPECT_TRUE(row[3].is_null());
      }
      EXPECT_EQ(row[8].get<int>(), l.observations);
    }
  }
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace slamlab::render
