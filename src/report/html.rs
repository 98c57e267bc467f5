//! A self-contained animated view of a run: one HTML file, no network, no external scripts.
//!
//! The page draws the threats, the arrival circle and the flown path, and animates the UAV
//! and the moving threats along a time slider, with the plan of the horizon in force at each
//! moment drawn dashed as it changes. After loading it renders a few frames as a self-check
//! and records the outcome in `<body data-viewer="ok">` (or `"error: …"`), which tests read
//! back from headless Chromium.

use crate::report::result::PlanResult;
use crate::scenario::{Scenario, ThreatSpec};
use serde_json::json;

fn r3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// The page for `result` over `scenario`.
#[must_use]
pub fn html(scenario: &Scenario, result: &PlanResult) -> String {
    let statics: Vec<Vec<[f64; 2]>> = scenario
        .threats
        .iter()
        .filter_map(|t| match t {
            ThreatSpec::Static { shape, .. } => {
                Some(shape.outline().iter().map(|p| [r3(p.x / 1000.0), r3(p.y / 1000.0)]).collect())
            }
            ThreatSpec::Moving { .. } => None,
        })
        .collect();
    let a = scenario.area;
    let data = json!({
        "scenario": result.scenario,
        "method": result.method,
        "reached": result.reached_goal,
        "area": [a.min.x / 1000.0, a.min.y / 1000.0, a.max.x / 1000.0, a.max.y / 1000.0],
        "goal": {"c": [scenario.goal.center_m.x / 1000.0, scenario.goal.center_m.y / 1000.0], "r": scenario.goal.radius_m / 1000.0},
        "statics": statics,
        "samples": result.samples.iter().map(|s| [r3(s.t_s), r3(s.x_km), r3(s.y_km), r3(s.heading_deg), r3(s.speed_kmh)]).collect::<Vec<_>>(),
        "tracks": result.threat_tracks.iter().map(|t| json!({
            "id": t.id, "r": t.radius_km,
            "s": t.samples.iter().map(|s| [r3(s.t_s), r3(s.x_km), r3(s.y_km)]).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "horizons": result.horizons.iter().map(|h| json!({
            "t": r3(h.t_s),
            "segs": h.segments.iter().map(|s| [s.p0_km[0], s.p0_km[1], s.p1_km[0], s.p1_km[1], s.p2_km[0], s.p2_km[1]].map(r3)).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "metrics": {"L": result.metrics.length_km, "E": result.metrics.exposure_km, "C": result.metrics.cost, "T": result.metrics.flight_time_s},
    });
    // `</` cannot appear inside a script element; JSON never needs it unescaped.
    let payload = data.to_string().replace("</", "<\\/");
    TEMPLATE
        .replace("__DATA__", &payload)
        .replace("__TITLE__", &html_escape(&format!("{} — {}", result.scenario, result.method)))
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

const TEMPLATE: &str = r##"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>__TITLE__</title>
<style>
  body { font-family: sans-serif; margin: 12px; color: #222; }
  #controls { display: flex; gap: 10px; align-items: center; margin: 8px 0; }
  #slider { flex: 1; }
  canvas { border: 1px solid #bbb; background: #fff; }
  .legend span { margin-right: 14px; }
</style>
</head>
<body data-viewer="loading">
<h3 id="title">__TITLE__</h3>
<div id="summary"></div>
<div id="controls">
  <button id="play">play</button>
  <label>speed <select id="rate"><option>30</option><option selected>120</option><option>600</option></select>×</label>
  <input id="slider" type="range" min="0" max="1000" value="0">
  <span id="clock">t = 0 s</span>
</div>
<canvas id="view" width="900" height="760"></canvas>
<div class="legend"><span style="color:#d62728">■ threats</span><span style="color:#2ca02c">◯ arrival circle</span><span>— flown</span><span>- - planned</span><span style="color:#1f77b4">▲ UAV</span></div>
<script id="data" type="application/json">__DATA__</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const cv = document.getElementById("view"), g = cv.getContext("2d");
const slider = document.getElementById("slider"), clock = document.getElementById("clock");
const T_END = D.samples.length ? D.samples[D.samples.length - 1][0] : 0;
let lo = [D.area[0], D.area[1]], hi = [D.area[2], D.area[3]];
function grow(x, y) { lo = [Math.min(lo[0], x), Math.min(lo[1], y)]; hi = [Math.max(hi[0], x), Math.max(hi[1], y)]; }
grow(D.goal.c[0] - D.goal.r, D.goal.c[1] - D.goal.r); grow(D.goal.c[0] + D.goal.r, D.goal.c[1] + D.goal.r);
for (const s of D.samples) grow(s[1], s[2]);
for (const ring of D.statics) for (const p of ring) grow(p[0], p[1]);
const pad = 0.04 * Math.max(hi[0] - lo[0], hi[1] - lo[1]);
lo = [lo[0] - pad, lo[1] - pad]; hi = [hi[0] + pad, hi[1] + pad];
const scale = Math.min(cv.width / (hi[0] - lo[0]), cv.height / (hi[1] - lo[1]));
function X(x) { return (x - lo[0]) * scale; }
function Y(y) { return cv.height - (y - lo[1]) * scale; }
function lerpTrack(s, t) {
  if (!s.length) return null;
  if (t <= s[0][0]) return s[0];
  for (let i = 1; i < s.length; i++) if (t <= s[i][0]) {
    const f = (t - s[i-1][0]) / Math.max(s[i][0] - s[i-1][0], 1e-9);
    return [t, s[i-1][1] + f * (s[i][1] - s[i-1][1]), s[i-1][2] + f * (s[i][2] - s[i-1][2])];
  }
  return s[s.length - 1];
}
function circle(c, r) { g.beginPath(); g.arc(X(c[0]), Y(c[1]), r * scale, 0, 2 * Math.PI); }
function draw(t) {
  g.clearRect(0, 0, cv.width, cv.height);
  g.setLineDash([6, 4]); g.strokeStyle = "#999"; g.lineWidth = 1;
  g.strokeRect(X(D.area[0]), Y(D.area[3]), (D.area[2] - D.area[0]) * scale, (D.area[3] - D.area[1]) * scale);
  g.setLineDash([]);
  for (const ring of D.statics) {
    g.beginPath(); ring.forEach((p, i) => i ? g.lineTo(X(p[0]), Y(p[1])) : g.moveTo(X(p[0]), Y(p[1])));
    g.closePath(); g.fillStyle = "rgba(214,39,40,0.18)"; g.fill(); g.strokeStyle = "#b41e1e"; g.stroke();
  }
  circle(D.goal.c, D.goal.r); g.fillStyle = "rgba(44,160,44,0.12)"; g.fill();
  g.setLineDash([5, 3]); g.strokeStyle = "#2ca02c"; g.lineWidth = 2; g.stroke(); g.setLineDash([]);
  // flown path so far
  g.beginPath(); g.strokeStyle = "#000"; g.lineWidth = 2;
  let last = null;
  for (const s of D.samples) { if (s[0] > t) break; last ? g.lineTo(X(s[1]), Y(s[2])) : g.moveTo(X(s[1]), Y(s[2])); last = s; }
  g.stroke();
  // plan in force
  let h = null; for (const k of D.horizons) { if (k.t <= t + 1e-9) h = k; else break; }
  if (h) {
    g.setLineDash([5, 4]); g.lineWidth = 1; g.strokeStyle = "#444"; g.beginPath();
    for (const s of h.segs) {
      for (let i = 0; i <= 20; i++) {
        const u = i / 20, v = 1 - u;
        const x = v * v * s[0] + 2 * u * v * s[2] + u * u * s[4], y = v * v * s[1] + 2 * u * v * s[3] + u * u * s[5];
        i ? g.lineTo(X(x), Y(y)) : g.moveTo(X(x), Y(y));
      }
    }
    g.stroke(); g.setLineDash([]);
  }
  // moving threats now
  for (const tr of D.tracks) {
    const p = lerpTrack(tr.s, t); if (!p) continue;
    circle([p[1], p[2]], tr.r); g.fillStyle = "rgba(214,39,40,0.15)"; g.fill(); g.strokeStyle = "#d62728"; g.lineWidth = 2; g.stroke();
    g.fillStyle = "#d62728"; g.fillText(String(tr.id), X(p[1]) + 3, Y(p[2]) - 3);
  }
  // the UAV
  const u = last || D.samples[0];
  if (u) {
    const a = u[3] * Math.PI / 180, x = X(u[1]), y = Y(u[2]), k = 9;
    g.beginPath(); g.moveTo(x + k * Math.cos(a), y - k * Math.sin(a));
    g.lineTo(x + k * Math.cos(a + 2.5), y - k * Math.sin(a + 2.5)); g.lineTo(x + k * Math.cos(a - 2.5), y - k * Math.sin(a - 2.5));
    g.closePath(); g.fillStyle = "#1f77b4"; g.fill();
    clock.textContent = `t = ${t.toFixed(0)} s, ${u[4].toFixed(0)} km/h`;
  }
}
document.getElementById("summary").textContent =
  `${D.reached ? "reached" : "did not reach"} the arrival circle; L = ${D.metrics.L.toFixed(1)} km, ` +
  `E = ${D.metrics.E.toFixed(2)} km, C = ${D.metrics.C.toFixed(1)}, flight ${D.metrics.T.toFixed(0)} s; ` +
  `${D.horizons.length} horizons, ${D.tracks.length} moving threats`;
let playing = false, t = 0, wall = null;
function setT(v) { t = Math.max(0, Math.min(T_END, v)); slider.value = String(T_END ? Math.round(1000 * t / T_END) : 0); draw(t); }
slider.addEventListener("input", () => { setT(T_END * Number(slider.value) / 1000); });
document.getElementById("play").addEventListener("click", (e) => {
  playing = !playing; e.target.textContent = playing ? "pause" : "play"; wall = null;
  if (playing && t >= T_END) setT(0);
  if (playing) requestAnimationFrame(tick);
});
function tick(now) {
  if (!playing) return;
  if (wall !== null) setT(t + (now - wall) / 1000 * Number(document.getElementById("rate").value));
  wall = now;
  if (t >= T_END) { playing = false; document.getElementById("play").textContent = "play"; return; }
  requestAnimationFrame(tick);
}
try {
  for (const f of [0, 0.5, 1]) draw(f * T_END);
  setT(0);
  document.body.dataset.viewer = "ok";
  document.body.dataset.frames = String(D.samples.length);
} catch (err) {
  document.body.dataset.viewer = "error: " + err;
}
</script>
</body>
</html>
"##;
