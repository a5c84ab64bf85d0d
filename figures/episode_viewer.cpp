#include "figures/episode_viewer.h"

#include <cmath>
#include <string_view>

#include "core/text.h"

namespace amm {

namespace {

// Numbers as JSON: fixed decimals (coordinates to the millimetre, angles to 1e-4 rad).
void put(std::string& out, double v, int decimals) {
  out += std::isfinite(v) ? format_fixed(v, decimals) : std::string("null");
}

void put_points(std::string& out, const std::vector<Vec2>& points, int decimals) {
  out += '[';
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i) out += ',';
    put(out, points[i].x, decimals);
    out += ',';
    put(out, points[i].y, decimals);
  }
  out += ']';
}

// A pose as three array elements: x, y (mm) and heading (rad, wrapped).
void put_pose(std::string& out, const Pose2& p) {
  put(out, p.p.x, 3);
  out += ',';
  put(out, p.p.y, 3);
  out += ',';
  put(out, wrap_angle(p.theta), 5);
}

void put_string(std::string& out, std::string_view key, std::string_view value) {
  out += '"';
  out += key;
  out += "\":\"";
  out += json_escape(value);
  out += '"';
}

// The page: {{TITLE}} and {{DATA}} are replaced. Drawn on a 2D canvas by the script below.
constexpr std::string_view kPage = R"AMMHTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:">
<title>amm episode: {{TITLE}}</title>
<style>
  body { font: 14px/1.35 system-ui, sans-serif; margin: 12px; color: #222; background: #fafafa; }
  h1 { font-size: 17px; height: 24px; line-height: 24px; margin: 0 0 8px; overflow: hidden; }
  #main { display: flex; gap: 16px; align-items: flex-start; }
  #view { background: #fff; outline: 1px solid #ccc; display: block; }
  #side { min-width: 300px; max-width: 380px; }
  .row { margin: 6px 0; display: flex; gap: 6px; align-items: center; flex-wrap: wrap; }
  #step { width: 720px; }
  button { font: inherit; padding: 2px 10px; }
  table { border-collapse: collapse; margin: 4px 0; }
  td, th { padding: 1px 8px 1px 0; text-align: left; }
  td.n { text-align: right; font-variant-numeric: tabular-nums; }
  .counters td:first-child { color: #555; }
  .yes { color: #1a7f37; font-weight: 600; } .no { color: #b42318; }
  .legend span.sw { display: inline-block; width: 14px; height: 14px; vertical-align: -2px; margin-right: 6px; }
  .legend div { margin: 2px 0; }
  fieldset { border: 1px solid #ddd; margin: 8px 0; padding: 4px 8px; }
  legend { color: #555; }
</style>
</head>
<body>
<h1 id="title">{{TITLE}}</h1>
<div id="main">
<div>
  <canvas id="view" width="720" height="720" aria-label="episode view"></canvas>
  <div class="row">
    <button id="prev" title="previous step">&#9664;</button>
    <button id="play">play</button>
    <button id="next" title="next step">&#9654;</button>
    <label>speed <select id="speed"><option value="2">2 steps/s</option><option value="5" selected>5 steps/s</option><option value="10">10 steps/s</option><option value="25">25 steps/s</option></select></label>
  </div>
  <div class="row"><input id="step" type="range" min="0" max="0" value="0" step="1" aria-label="step"></div>
</div>
<div id="side">
  <table class="counters">
    <tr><td>step</td><td class="n" id="c-step"></td></tr>
    <tr><td>poles detected so far</td><td class="n" id="c-detected"></td></tr>
    <tr><td>detected for the first time at this step</td><td class="n" id="c-new"></td></tr>
    <tr><td>localized at this step</td><td id="c-localized"></td></tr>
    <tr><td>steps localized so far</td><td class="n" id="c-localized-steps"></td></tr>
    <tr><td>reported pose</td><td id="c-estimate"></td></tr>
    <tr><td>local map landmarks</td><td class="n" id="c-local"></td></tr>
  </table>
  <fieldset><legend>hypotheses on the a-priori map (this step, best first)</legend>
    <table id="hyps"><thead><tr><th>#</th><th>score</th><th>x [m]</th><th>y [m]</th><th>error [m]</th></tr></thead><tbody></tbody></table>
    <div id="hyps-none" style="color:#777">none</div>
  </fieldset>
  <fieldset><legend>view</legend>
    <label><input type="radio" name="view" id="view-fit" value="fit" checked> whole episode</label>
    <label><input type="radio" name="view" id="view-follow" value="follow"> follow the robot (&#177;40 m)</label>
  </fieldset>
  <fieldset class="legend"><legend>layers</legend>
    <div><span class="sw" style="background:#8c8c8c;border-radius:7px"></span>pole, not detected yet</div>
    <div><span class="sw" style="background:#1f77b4;border-radius:7px"></span>pole detected at some step &le; t</div>
    <div><span class="sw" style="border:2px solid #ff7f0e;border-radius:7px;width:10px;height:10px"></span>pole hit by a ray at step t</div>
    <div><label><input type="checkbox" id="layer-rays" checked><span class="sw" style="background:rgba(255,127,14,0.25)"></span>rays of step t</label></div>
    <div><label><input type="checkbox" id="layer-trajectory" checked><span class="sw" style="border-top:2px solid #7a7a7a;height:0;vertical-align:4px"></span>true trajectory, steps 0..t</label></div>
    <div><label><input type="checkbox" id="layer-local" checked><span class="sw" style="color:#2ca02c;font-weight:700;text-align:center;line-height:14px">+</span>local map (the robot's own landmarks, placed by its start pose)</label></div>
    <div><label><input type="checkbox" id="layer-hyps" checked><span class="sw" style="border-top:3px solid #d62728;height:0;vertical-align:4px"></span>hypotheses (opacity = score)</label></div>
    <div><label><input type="checkbox" id="layer-estimate" checked><span class="sw" style="border:2px solid #9467bd;transform:rotate(45deg);width:8px;height:8px"></span>reported pose (filled: a-priori map)</label></div>
    <div><span class="sw" style="background:#111;border-radius:7px"></span>robot at step t, heading line; circle: success radius</div>
  </fieldset>
  <div id="about" style="color:#666"></div>
</div>
</div>
<script id="amm-data" type="application/json">{{DATA}}</script>
<script>
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("amm-data").textContent);
  const steps = D.steps, T = steps.length - 1, poleCount = D.poles.length / 2;
  const canvas = document.getElementById("view"), ctx = canvas.getContext("2d");
  const W = canvas.width, H = canvas.height, PAD = 46;
  const $ = (id) => document.getElementById(id);
  const slider = $("step");
  slider.max = String(Math.max(0, T));
  // The first step each pole was hit (-1: never).
  const firstHit = new Int32Array(poleCount).fill(-1);
  steps.forEach((s, t) => s.hit.forEach((id) => { if (id >= 0 && id < poleCount && firstHit[id] < 0) firstHit[id] = t; }));
  const localizedSoFar = [];
  steps.reduce((acc, s) => { acc += s.localized === 1 ? 1 : 0; localizedSoFar.push(acc); return acc; }, 0);

  // The whole-episode window: every pose and local landmark, grown by the ORF range.
  function episodeBox() {
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    const add = (x, y) => { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); };
    steps.forEach((s) => { add(s.x, s.y); for (let i = 0; i < s.local.length; i += 2) add(s.local[i], s.local[i + 1]); });
    if (!isFinite(x0)) { x0 = y0 = -10; x1 = y1 = 10; }
    const m = D.orf_range + 5;
    return { x0: x0 - m, y0: y0 - m, x1: x1 + m, y1: y1 + m };
  }
  const fitBox = episodeBox();
  let view = null;
  function setView(box) {
    const size = Math.max(box.x1 - box.x0, box.y1 - box.y0, 1);
    const plot = Math.min(W, H) - 2 * PAD;
    view = { cx: (box.x0 + box.x1) / 2, cy: (box.y0 + box.y1) / 2, s: plot / size, plot: plot };
  }
  // World (m) to canvas pixels (y up in the world, down on the canvas).
  function toPixel(x, y) {
    return [PAD + view.plot / 2 + (x - view.cx) * view.s, PAD + view.plot / 2 - (y - view.cy) * view.s];
  }
  function niceStep(span) {
    const raw = span / 6, p = Math.pow(10, Math.floor(Math.log10(raw)));
    for (const k of [1, 2, 5, 10]) if (k * p >= raw) return k * p;
    return 10 * p;
  }
  function drawAxes() {
    const half = view.plot / 2 / view.s;
    const x0 = view.cx - half, x1 = view.cx + half, y0 = view.cy - half, y1 = view.cy + half;
    const step = niceStep(x1 - x0);
    ctx.save();
    ctx.strokeStyle = "#eee"; ctx.fillStyle = "#555"; ctx.lineWidth = 1; ctx.font = "11px sans-serif";
    ctx.textAlign = "center"; ctx.textBaseline = "top";
    for (let v = Math.ceil(x0 / step) * step; v <= x1; v += step) {
      const [px] = toPixel(v, 0);
      ctx.beginPath(); ctx.moveTo(px, PAD); ctx.lineTo(px, PAD + view.plot); ctx.stroke();
      ctx.fillText(String(Math.round(v)), px, PAD + view.plot + 4);
    }
    ctx.textAlign = "right"; ctx.textBaseline = "middle";
    for (let v = Math.ceil(y0 / step) * step; v <= y1; v += step) {
      const [, py] = toPixel(0, v);
      ctx.beginPath(); ctx.moveTo(PAD, py); ctx.lineTo(PAD + view.plot, py); ctx.stroke();
      ctx.fillText(String(Math.round(v)), PAD - 4, py);
    }
    ctx.strokeStyle = "#999"; ctx.strokeRect(PAD, PAD, view.plot, view.plot);
    ctx.textAlign = "center"; ctx.textBaseline = "bottom"; ctx.fillStyle = "#333"; ctx.font = "12px sans-serif";
    ctx.fillText("x [m]", PAD + view.plot / 2, H - 2);
    ctx.translate(12, PAD + view.plot / 2); ctx.rotate(-Math.PI / 2); ctx.textBaseline = "middle";
    ctx.fillText("y [m]", 0, 0);
    ctx.restore();
  }
  function disc(x, y, r, fill) { ctx.beginPath(); ctx.arc(x, y, r, 0, 2 * Math.PI); ctx.fillStyle = fill; ctx.fill(); }
  function ring(x, y, r, stroke, width) {
    ctx.beginPath(); ctx.arc(x, y, r, 0, 2 * Math.PI); ctx.strokeStyle = stroke; ctx.lineWidth = width; ctx.stroke();
  }
  function on(id) { return $(id).checked; }

  let current = 0;
  function draw(t) {
    const s = steps[t];
    setView($("view-follow").checked
      ? { x0: s.x - 40, y0: s.y - 40, x1: s.x + 40, y1: s.y + 40 } : fitBox);
    ctx.clearRect(0, 0, W, H);
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
    drawAxes();
    ctx.save();
    ctx.beginPath(); ctx.rect(PAD, PAD, view.plot, view.plot); ctx.clip();
    // Rays: the area the scan swept.
    if (on("layer-rays") && s.rays.length >= 4) {
      const [rx, ry] = toPixel(s.x, s.y);
      ctx.beginPath(); ctx.moveTo(rx, ry);
      for (let i = 0; i < s.rays.length; i += 2) { const [px, py] = toPixel(s.rays[i], s.rays[i + 1]); ctx.lineTo(px, py); }
      ctx.closePath(); ctx.fillStyle = "rgba(255,127,14,0.10)"; ctx.fill();
      ctx.strokeStyle = "rgba(255,127,14,0.45)"; ctx.lineWidth = 1; ctx.stroke();
    }
    if (on("layer-trajectory")) {
      ctx.beginPath();
      for (let k = 0; k <= t; ++k) { const [px, py] = toPixel(steps[k].x, steps[k].y); k ? ctx.lineTo(px, py) : ctx.moveTo(px, py); }
      ctx.strokeStyle = "#7a7a7a"; ctx.lineWidth = 1.5; ctx.stroke();
      for (let k = 0; k < t; ++k) { const [px, py] = toPixel(steps[k].x, steps[k].y); disc(px, py, 2, "#7a7a7a"); }
    }
    if (on("layer-local")) {
      ctx.strokeStyle = "#2ca02c"; ctx.lineWidth = 1.5;
      for (let i = 0; i < s.local.length; i += 2) {
        const [px, py] = toPixel(s.local[i], s.local[i + 1]);
        ctx.beginPath(); ctx.moveTo(px - 6, py); ctx.lineTo(px + 6, py); ctx.moveTo(px, py - 6); ctx.lineTo(px, py + 6); ctx.stroke();
      }
    }
    // Poles: rings first (detected: blue; hit at this step: orange), then the dots, the
    // undetected before the detected: a dot's centre shows its own colour unless another
    // pole's dot lies on it (poles closer than a diameter).
    const hitNow = new Set(s.hit);
    const seen = (i) => firstHit[i] >= 0 && firstHit[i] <= t;
    const polePixel = (i) => toPixel(D.poles[2 * i], D.poles[2 * i + 1]);
    const inside = ([px, py]) => px > -10 && py > -10 && px < W + 10 && py < H + 10;
    for (let i = 0; i < poleCount; ++i) {
      const p = polePixel(i);
      if (!inside(p)) continue;
      if (seen(i)) ring(p[0], p[1], 6.5, "#1f77b4", 1.2);
      if (hitNow.has(i)) ring(p[0], p[1], 9, "#ff7f0e", 2);
    }
    for (const pass of [false, true]) {
      for (let i = 0; i < poleCount; ++i) {
        if (seen(i) !== pass) continue;
        const p = polePixel(i);
        if (inside(p)) disc(p[0], p[1], 3.5, pass ? "#1f77b4" : "#8c8c8c");
      }
    }
    const [rx, ry] = toPixel(s.x, s.y);
    // Hypotheses under the robot, so its heading line stays visible.
    if (on("layer-hyps")) {
      for (let i = 0; i < s.hyp.length; i += 4) {
        const [px, py] = toPixel(s.hyp[i], s.hyp[i + 1]), th = s.hyp[i + 2], score = s.hyp[i + 3];
        ctx.globalAlpha = 0.25 + 0.75 * Math.max(0, Math.min(1, score));
        ctx.beginPath(); ctx.moveTo(px, py); ctx.lineTo(px + 18 * Math.cos(th), py - 18 * Math.sin(th));
        ctx.strokeStyle = "#d62728"; ctx.lineWidth = 3; ctx.stroke();
        disc(px, py, 3, "#d62728");
        ctx.globalAlpha = 1;
      }
    }
    if (on("layer-estimate") && s.est) {
      const [px, py] = toPixel(s.est[0], s.est[1]);
      ctx.beginPath(); ctx.moveTo(px, py - 7); ctx.lineTo(px + 7, py); ctx.lineTo(px, py + 7); ctx.lineTo(px - 7, py); ctx.closePath();
      ctx.strokeStyle = "#9467bd"; ctx.lineWidth = 2; ctx.stroke();
      if (s.map === 0) { ctx.fillStyle = "rgba(148,103,189,0.35)"; ctx.fill(); }
    }
    ring(rx, ry, Math.max(2, D.success_radius * view.s), "rgba(17,17,17,0.35)", 1);
    disc(rx, ry, 7, "#fff");
    disc(rx, ry, 5.5, "#111");
    ctx.beginPath(); ctx.moveTo(rx, ry); ctx.lineTo(rx + 20 * Math.cos(s.th), ry - 20 * Math.sin(s.th));
    ctx.strokeStyle = "#111"; ctx.lineWidth = 2.5; ctx.stroke();
    ctx.restore();
    ctx.fillStyle = "#222"; ctx.font = "bold 14px sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "top";
    ctx.fillText("t=" + t, PAD, 14);
  }

  function fmt(v, d) { return v.toFixed(d); }
  function counters(t) {
    const s = steps[t];
    $("c-step").textContent = t + " / " + T;
    $("c-detected").textContent = s.detected + " / " + poleCount + " (" + fmt(poleCount ? 100 * s.detected / poleCount : 0, 1) + " %)";
    $("c-new").textContent = String(s.new_poles);
    const loc = $("c-localized");
    loc.textContent = s.localized === 1 ? "yes" : s.localized === 0 ? "no" : "-";
    loc.className = s.localized === 1 ? "yes" : "no";
    $("c-localized-steps").textContent = localizedSoFar[t] + " / " + (t + 1);
    $("c-estimate").textContent = s.est
      ? (s.map === 0 ? "a-priori map" : "dummy map " + s.map) + " at (" + fmt(s.est[0], 1) + ", " + fmt(s.est[1], 1) + "), error " +
        fmt(Math.hypot(s.est[0] - s.x, s.est[1] - s.y), 2) + " m"
      : "none";
    $("c-local").textContent = String(s.local.length / 2);
    const body = $("hyps").tBodies[0];
    body.textContent = "";
    const order = [];
    for (let i = 0; i < s.hyp.length; i += 4) order.push(i);
    order.sort((a, b) => s.hyp[b + 3] - s.hyp[a + 3]);
    order.slice(0, 8).forEach((i, k) => {
      const tr = body.insertRow();
      const cells = [String(k + 1), fmt(s.hyp[i + 3], 3), fmt(s.hyp[i], 1), fmt(s.hyp[i + 1], 1),
                     fmt(Math.hypot(s.hyp[i] - s.x, s.hyp[i + 1] - s.y), 2)];
      cells.forEach((c, j) => { const td = tr.insertCell(); td.textContent = c; if (j) td.className = "n"; });
    });
    $("hyps-none").style.display = order.length ? "none" : "";
  }
  function show(t) {
    current = Math.max(0, Math.min(T, t | 0));
    if (String(current) !== slider.value) slider.value = String(current);
    draw(current);
    counters(current);
    document.body.dataset.step = String(current);
  }

  let timer = null;
  function stop() { if (timer) { clearInterval(timer); timer = null; } $("play").textContent = "play"; }
  function play() {
    if (current >= T) show(0);
    $("play").textContent = "pause";
    timer = setInterval(() => { if (current >= T) { stop(); return; } show(current + 1); }, 1000 / Number($("speed").value));
  }
  $("play").addEventListener("click", () => (timer ? stop() : play()));
  $("speed").addEventListener("change", () => { if (timer) { stop(); play(); } });
  $("prev").addEventListener("click", () => { stop(); show(current - 1); });
  $("next").addEventListener("click", () => { stop(); show(current + 1); });
  slider.addEventListener("input", () => { stop(); show(Number(slider.value)); });
  for (const id of ["layer-rays", "layer-trajectory", "layer-local", "layer-hyps", "layer-estimate", "view-fit", "view-follow"])
    $(id).addEventListener("change", () => show(current));
  $("about").textContent = D.method_label + " on " + D.layout + ", test episode " + D.test + ": " + (T + 1) +
    " steps, " + poleCount + " poles. Written by amm render --html from the replay --trace writes.";
  // For tests and the console: the state shown and the world-to-pixel mapping.
  window.ammViewer = { data: D, step: () => current, show: show, toPixel: (x, y) => toPixel(x, y), playing: () => timer !== null };
  show(0);
})();
</script>
</body>
</html>
)AMMHTML";

}  // namespace

std::string episode_viewer_json(const EpisodeRecord& r, const EpisodeViewerDef& def) {
  const EpisodeHistory& h = r.history;
  std::string out = "{";
  put_string(out, "layout", r.layout);
  out += ',';
  put_string(out, "method", r.method);
  out += ',';
  put_string(out, "method_label", def.method_label.empty() ? r.method : def.method_label);
  out += ",\"test\":" + std::to_string(r.test_index) + ",\"orf_range\":";
  put(out, def.orf_range, 3);
  out += ",\"success_radius\":";
  put(out, def.success_radius, 3);
  out += ",\"poles\":";
  put_points(out, h.poles, 3);
  out += ",\"steps\":[";
  for (std::size_t t = 0; t < h.poses.size(); ++t) {
    const Pose2& p = h.poses[t];
    out += t ? ",\n{" : "\n{";
    out += "\"x\":";
    put(out, p.p.x, 3);
    out += ",\"y\":";
    put(out, p.p.y, 3);
    out += ",\"th\":";
    put(out, wrap_angle(p.theta), 5);
    out += ",\"detected\":" + std::to_string(t < r.steps.size() ? r.steps[t].detected : 0);
    out += ",\"new_poles\":" + std::to_string(t < r.steps.size() ? r.steps[t].reward : 0);
    out += ",\"localized\":" + (t < r.localized.size() ? std::to_string(r.localized[t]) : std::string("null"));
    out += ",\"hit\":[";
    if (t < h.detected.size()) {
      for (std::size_t i = 0; i < h.detected[t].size(); ++i) {
        if (i) out += ',';
        out += std::to_string(h.detected[t][i]);
      }
    }
    out += "],\"rays\":";
    put_points(out, t < h.rays.size() ? h.rays[t] : std::vector<Vec2>{}, 2);
    out += ",\"local\":";
    put_points(out, t < r.local_map.size() ? r.local_map[t] : std::vector<Vec2>{}, 3);
    out += ",\"hyp\":[";
    if (t < h.hypotheses.size()) {
      for (std::size_t i = 0; i < h.hypotheses[t].size(); ++i) {
        const ScoredPose& q = h.hypotheses[t][i];
        if (i) out += ',';
        put_pose(out, q.pose);
        out += ',';
        put(out, q.score, 5);
      }
    }
    out += ']';
    const int map = t < r.estimate_maps.size() ? r.estimate_maps[t] : -1;
    out += ",\"map\":" + std::to_string(map) + ",\"est\":";
    if (map >= 0 && t < r.estimates.size()) {
      out += '[';
      put_pose(out, r.estimates[t]);
      out += ']';
    } else {
      out += "null";
    }
    out += '}';
  }
  out += "]}";
  return out;
}

std::string episode_viewer_html(const EpisodeRecord& r, const EpisodeViewerDef& def) {
  std::string title =
      def.title.empty() ? r.layout + " / " + r.method + " / test " + std::to_string(r.test_index) : def.title;
  // HTML text: the title is escaped; in the data a '<' (only inside a string) becomes
  // \u003c, so no "</script>" can end the data early.
  std::string html_title;
  for (const char c : title) {
    switch (c) {
      case '<': html_title += "&lt;"; break;
      case '>': html_title += "&gt;"; break;
      case '&': html_title += "&amp;"; break;
      case '"': html_title += "&quot;"; break;
      default: html_title += c;
    }
  }
  std::string data;
  for (const char c : episode_viewer_json(r, def)) {
    if (c == '<') {
      data += "\\u003c";
    } else {
      data += c;
    }
  }
  // The template's own placeholders only (a title may contain "{{DATA}}").
  std::string out;
  std::size_t from = 0;
  for (std::size_t at; (at = kPage.find("{{", from)) != std::string_view::npos;) {
    out += kPage.substr(from, at - from);
    if (kPage.substr(at, 9) == "{{TITLE}}") {
      out += html_title;
      from = at + 9;
    } else if (kPage.substr(at, 8) == "{{DATA}}") {
      out += data;
      from = at + 8;
    } else {
      out += "{{";
      from = at + 2;
    }
  }
  out += kPage.substr(from);
  return out;
}

}  // namespace amm
