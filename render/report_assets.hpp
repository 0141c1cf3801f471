#pragma once

// The report's style sheet and player script, inlined into every report (no request may
// leave the page). Included by report.cpp only.

namespace slamlab::render::report_assets {

const char* const kStyle = R"CSS(
:root { --ink:#222; --muted:#666; --rule:#d0d0d0; --bad:#c62828; }
* { box-sizing: border-box; }
body { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; color: var(--ink); margin: 0 auto;
       max-width: 1180px; padding: 24px 28px 60px; line-height: 1.45; font-size: 15px; }
h1 { font-size: 26px; margin: 0 0 4px; } h2 { font-size: 21px; margin: 36px 0 8px; border-bottom: 2px solid var(--rule); padding-bottom: 4px; }
h3 { font-size: 16px; margin: 22px 0 6px; }
.muted { color: var(--muted); }
table { border-collapse: collapse; margin: 8px 0 14px; font-size: 14px; }
th, td { padding: 3px 10px; border-bottom: 1px solid #e6e6e6; text-align: left; vertical-align: top; }
th { background: #f4f4f4; font-weight: 600; }
td.n, th.n { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.kv th { background: none; font-weight: 600; white-space: nowrap; }
/* Up to 18 columns of counts: headers wrap, and the table scrolls in its own box, not the page. */
table.association { font-size: 13px; display: block; max-width: 100%; overflow-x: auto; }
table.association th.n { white-space: normal; }
table.association tbody th { white-space: nowrap; }
table.association th, table.association td { padding: 3px 6px; }
code { font-family: "DejaVu Sans Mono", monospace; font-size: 13px; word-break: break-all; }
.swatch { display: inline-block; width: 14px; height: 14px; border-radius: 3px; vertical-align: -1px; margin-right: 6px; }
.alert { border: 2px solid var(--bad); background: #fdecea; color: var(--bad); padding: 10px 14px; margin: 12px 0;
         font-weight: 600; border-radius: 4px; }
.ok { color: #2e7d32; font-weight: 600; } .bad { color: var(--bad); font-weight: 700; }
figure { margin: 10px 0 18px; } figure img { width: 100%; height: auto; border: 1px solid #e0e0e0; }
figcaption { font-size: 13px; color: var(--muted); margin-top: 3px; }
.player { border: 1px solid #e0e0e0; padding: 8px; margin: 10px 0; }
.player img { width: 100%; max-width: 960px; display: block; }
.controls { display: flex; gap: 8px; align-items: center; margin-top: 6px; flex-wrap: wrap; }
.controls button { font: inherit; padding: 2px 10px; }
.controls input[type=range] { flex: 1; min-width: 200px; }
video { width: 100%; max-width: 960px; }
@media print {
  body { max-width: none; padding: 0; font-size: 11pt; }
  .player .controls, video { display: none; }
  h2 { break-before: page; } h2.first { break-before: avoid; }
  figure, table { break-inside: avoid; }
  th { background: #eee !important; -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  .swatch, .alert { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
}
)CSS";

// The player: frames are <img> data URIs inside a <template> (parsed, not shown), so no
// eval and no fetch; plain DOM.
const char* const kPlayerScript = R"JS(
(function () {
  document.querySelectorAll('.player').forEach(function (player) {
    var template = player.querySelector('template.frames');
    var frames = template ? template.content.querySelectorAll('img') : [];
    var view = player.querySelector('img.view');
    var slider = player.querySelector('input[type=range]');
    var label = player.querySelector('.label');
    var steps = (player.getAttribute('data-steps') || '').split(' ');
    var times = (player.getAttribute('data-times') || '').split(' ');
    var index = 0, timer = null, fps = parseFloat(player.getAttribute('data-fps')) || 10;
    if (!frames.length) return;
    function show(i) {
      index = (i + frames.length) % frames.length;
      view.src = frames[index].getAttribute('src');
      slider.value = index;
      label.textContent = 'frame ' + (index + 1) + ' / ' + frames.length + ', step ' + steps[index] + ', t = ' + times[index] + ' s';
    }
    function stop() { if (timer) { clearInterval(timer); timer = null; } }
    player.querySelector('.play').onclick = function () { stop(); timer = setInterval(function () { show(index + 1); }, 1000 / fps); };
    player.querySelector('.pause').onclick = stop;
    player.querySelector('.prev').onclick = function () { stop(); show(index - 1); };
    player.querySelector('.next').onclick = function () { stop(); show(index + 1); };
    slider.max = frames.length - 1;
    slider.oninput = function () { stop(); show(parseInt(slider.value, 10)); };
    show(frames.length - 1);
  });
})();
)JS";

}  // namespace slamlab::render::report_assets
