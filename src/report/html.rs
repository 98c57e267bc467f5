//! A self-contained animated view of a run: one HTML file, no network, no external scripts.
//!
//! The page draws the threats, the arrival circle and the flown path on a canvas that fills
//! the window (redrawn when it is resized), with km axes, a scale bar and readable labels,
//! and animates the UAV and the moving threats along a time slider, with the plan of the
//! horizon in force at each moment drawn dashed as it changes. Each moving threat leaves its
//! trail, and once the UAV has passed it, its position at the closest approach stays drawn
//! (dashed, with the time and the clearance), so that at the end the flown path is not seen
//! cutting through a threat that was elsewhere when the UAV flew there.
//!
//! # Embedded data
//! The run's data is one JSON document in a `<script type="application/json">` element,
//! read with `JSON.parse`. Every `<`, `>` and `&` in it is written as a `\u00XX` escape, so
//! no string (a scenario named `<!--<script>`, say) can end the element or switch the HTML
//! parser into a script-escape state; the page's title is HTML-escaped text. The template
//! is filled in one pass, so a name holding a placeholder is written as it is.
//!
//! After loading, the page renders a few frames as a self-check and records the outcome in
//! `<body data-viewer="ok">` (or `"error: …"`), with what it drew (`data-frames`,
//! `data-canvas`, `data-scale-km`, `data-trails`, `data-scenario-codes`), which tests read
//! back from headless Chromium.

use crate::report::result::PlanResult;
use crate::scenario::{Scenario, ThreatSpec};
use serde_json::json;

fn r3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// JSON text that is safe inside any HTML element: `<`, `>` and `&` become `\u003c`,
/// `\u003e` and `\u0026` (the same string to `JSON.parse`).
fn script_safe_json(value: &serde_json::Value) -> String {
    let text = value.to_string();
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            c => out.push(c),
        }
    }
    out
}

/// The page for `result` over `scenario`.
#[must_use]
pub fn html(scenario: &Scenario, result: &PlanResult) -> String {
    let statics: Vec<serde_json::Value> = scenario
        .threats
        .iter()
        .enumerate()
        .filter_map(|(id, t)| match t {
            ThreatSpec::Static { shape, .. } => Some(json!({
                "id": id,
                "ring": shape.outline().iter().map(|p| [r3(p.x / 1000.0), r3(p.y / 1000.0)]).collect::<Vec<_>>(),
            })),
            // a radar's range: where it may see the UAV
            ThreatSpec::Radar { radar, .. } => Some(json!({
                "id": id,
                "ring": crate::threat::Circle::new(radar.center_m(), radar.range_m())
                    .outline(180)
                    .iter()
                    .map(|p| [r3(p.x / 1000.0), r3(p.y / 1000.0)])
                    .collect::<Vec<_>>(),
            })),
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
    let title = html_escape(&format!("{} — {}", result.scenario, result.method));
    let payload = script_safe_json(&data);
    // one pass over the template: a name holding a placeholder stays as written
    let mut out = String::with_capacity(TEMPLATE.len() + payload.len() + 2 * title.len());
    let mut rest = TEMPLATE;
    while let Some(at) = rest.find("__") {
        out.push_str(&rest[..at]);
        let tail = &rest[at..];
        if let Some(t) = tail.strip_prefix("__DATA__") {
            out.push_str(&payload);
            rest = t;
        } else if let Some(t) = tail.strip_prefix("__TITLE__") {
            out.push_str(&title);
            rest = t;
        } else {
            out.push_str("__");
            rest = &tail[2..];
        }
    }
    out.push_str(rest);
    out
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

const TEMPLATE: &str = r##"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>__TITLE__</title>
<style>
  html, body { height: 100%; }
  body { font: 15px/1.35 sans-serif; margin: 0; padding: 10px 12px; box-sizing: border-box; color: #222;
         display: flex; flex-direction: column; }
  h3 { margin: 0 0 4px 0; font-size: 18px; }
  #controls { display: flex; gap: 12px; align-items: center; margin: 6px 0; font-size: 15px; }
  #controls button, #controls select { font-size: 15px; }
  #slider { flex: 1; }
  #wrap { flex: 1; min-height: 320px; position: relative; }
  canvas { position: absolute; left: 0; top: 0; border: 1px solid #bbb; background: #fff; }
  .legend { margin-top: 6px; font-size: 14px; }
  .legend span { margin-right: 16px; white-space: nowrap; }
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
<div id="wrap"><canvas id="view"></canvas></div>
<div class="legend"><span style="color:#b41e1e">■ threat areas</span><span style="color:#2ca02c">◯ arrival circle</span><span>━ flown</span><span>╌ planned (horizon in force)</span><span style="color:#d62728">◯ moving threat now, ┄ its trail, ◌ where it was when the UAV passed</span><span style="color:#1f77b4">▲ UAV</span></div>
<script id="data" type="application/json">__DATA__</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const wrap = document.getElementById("wrap");
const cv = document.getElementById("view"), g = cv.getContext("2d");
const slider = document.getElementById("slider"), clock = document.getElementById("clock");
const T_END = D.samples.length ? D.samples[D.samples.length - 1][0] : 0;
const FONT = "14px sans-serif", SMALL = "13px sans-serif";
const M = { left: 64, right: 14, top: 12, bottom: 46 };
// the scene's extent, km
let lo = [D.area[0], D.area[1]], hi = [D.area[2], D.area[3]];
function grow(x, y) { lo = [Math.min(lo[0], x), Math.min(lo[1], y)]; hi = [Math.max(hi[0], x), Math.max(hi[1], y)]; }
grow(D.goal.c[0] - D.goal.r, D.goal.c[1] - D.goal.r); grow(D.goal.c[0] + D.goal.r, D.goal.c[1] + D.goal.r);
for (const s of D.samples) grow(s[1], s[2]);
for (const t of D.statics) for (const p of t.ring) grow(p[0], p[1]);
const pad = 0.04 * Math.max(hi[0] - lo[0], hi[1] - lo[1], 1e-6);
lo = [lo[0] - pad, lo[1] - pad]; hi = [hi[0] + pad, hi[1] + pad];
// view: km -> css pixels, equal scale on both axes, fitted to the canvas
let W = 0, H = 0, scale = 1, ox = 0, oy = 0;
function fit() {
  const dpr = window.devicePixelRatio || 1;
  W = Math.max(320, Math.floor(wrap.clientWidth)); H = Math.max(320, Math.floor(wrap.clientHeight));
  cv.style.width = W + "px"; cv.style.height = H + "px";
  cv.width = Math.round(W * dpr); cv.height = Math.round(H * dpr);
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  const pw = W - M.left - M.right, ph = H - M.top - M.bottom;
  scale = Math.min(pw / (hi[0] - lo[0]), ph / (hi[1] - lo[1]));
  // centre the scene in the plotting area
  ox = M.left + 0.5 * (pw - scale * (hi[0] - lo[0])); oy = M.top + 0.5 * (ph - scale * (hi[1] - lo[1]));
}
function X(x) { return ox + (x - lo[0]) * scale; }
function Y(y) { return oy + (hi[1] - y) * scale; }
function niceStep(span, count) {
  const raw = span / count, p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}
function fmt(v, step) { const d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9)); return v.toFixed(d); }
function lerpTrack(s, t) {
  if (!s.length) return null;
  if (t <= s[0][0]) return s[0];
  for (let i = 1; i < s.length; i++) if (t <= s[i][0]) {
    const f = (t - s[i-1][0]) / Math.max(s[i][0] - s[i-1][0], 1e-9);
    return [t, s[i-1][1] + f * (s[i][1] - s[i-1][1]), s[i-1][2] + f * (s[i][2] - s[i-1][2])];
  }
  return s[s.length - 1];
}
// each moving threat's closest approach to the UAV: when, where, and how clear
const closest = D.tracks.map(tr => {
  let best = null;
  for (const s of D.samples) {
    const p = lerpTrack(tr.s, s[0]); if (!p) continue;
    const d = Math.hypot(p[1] - s[1], p[2] - s[2]) - tr.r;
    if (!best || d < best.d) best = { t: s[0], x: p[1], y: p[2], d: d };
  }
  return best;
});
// where each static threat's id goes: the point inside it farthest from every outline
// (its own, the other threats', the arrival circle's), so that no line runs through it
function segDist(p, a, b) {
  const dx = b[0] - a[0], dy = b[1] - a[1], l2 = dx * dx + dy * dy;
  const u = l2 > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2)) : 0;
  return Math.hypot(p[0] - a[0] - u * dx, p[1] - a[1] - u * dy);
}
function ringDist(p, ring) { let d = Infinity; for (let i = 1; i < ring.length; i++) d = Math.min(d, segDist(p, ring[i - 1], ring[i])); return d; }
function inRing(p, ring) {
  let c = false;
  for (let i = 0, j = ring.length - 1; i < ring.length; j = i++) {
    const a = ring[i], b = ring[j];
    if ((a[1] > p[1]) !== (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])) c = !c;
  }
  return c;
}
const labelAt = D.statics.map((th, k) => {
  const xs = th.ring.map(p => p[0]), ys = th.ring.map(p => p[1]);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  let best = null;
  for (let i = 1; i < 12; i++) for (let j = 1; j < 12; j++) {
    const p = [x0 + (x1 - x0) * i / 12, y0 + (y1 - y0) * j / 12];
    if (!inRing(p, th.ring)) continue;
    let d = Math.min(ringDist(p, th.ring), Math.abs(Math.hypot(p[0] - D.goal.c[0], p[1] - D.goal.c[1]) - D.goal.r));
    D.statics.forEach((o, m) => { if (m !== k) d = Math.min(d, ringDist(p, o.ring)); });
    if (!best || d > best.d) best = { p: p, d: d };
  }
  return best ? best.p : th.ring[0];
});
function circle(c, r) { g.beginPath(); g.arc(X(c[0]), Y(c[1]), r * scale, 0, 2 * Math.PI); }
function label(text, x, y, color, align) {
  g.font = FONT; g.textAlign = align || "left"; g.textBaseline = "middle";
  g.lineWidth = 4; g.strokeStyle = "rgba(255,255,255,0.9)"; g.lineJoin = "round"; g.strokeText(text, x, y);
  g.fillStyle = color; g.fillText(text, x, y);
}
let scaleKm = 0;
function axes() {
  const step = niceStep(Math.max((W - M.left - M.right) / scale, (H - M.top - M.bottom) / scale), 8);
  const x0 = lo[0] + (M.left - ox) / scale, x1 = lo[0] + (W - M.right - ox) / scale;
  const y1 = hi[1] - (M.top - oy) / scale, y0 = hi[1] - (H - M.bottom - oy) / scale;
  g.strokeStyle = "#eee"; g.lineWidth = 1; g.font = SMALL; g.fillStyle = "#333";
  g.textAlign = "center"; g.textBaseline = "top";
  for (let v = Math.ceil(x0 / step) * step; v <= x1; v += step) {
    g.beginPath(); g.moveTo(X(v), M.top); g.lineTo(X(v), H - M.bottom); g.stroke();
    g.fillText(fmt(v, step), X(v), H - M.bottom + 5);
  }
  g.textAlign = "right"; g.textBaseline = "middle";
  for (let v = Math.ceil(y0 / step) * step; v <= y1; v += step) {
    g.beginPath(); g.moveTo(M.left, Y(v)); g.lineTo(W - M.right, Y(v)); g.stroke();
    g.fillText(fmt(v, step), M.left - 6, Y(v));
  }
  g.strokeStyle = "#666"; g.strokeRect(M.left, M.top, W - M.left - M.right, H - M.top - M.bottom);
  g.font = FONT; g.fillStyle = "#222"; g.textAlign = "center"; g.textBaseline = "bottom";
  g.fillText("east (km)", M.left + 0.5 * (W - M.left - M.right), H - 4);
  g.save(); g.translate(14, M.top + 0.5 * (H - M.top - M.bottom)); g.rotate(-Math.PI / 2);
  g.textBaseline = "middle"; g.fillText("north (km)", 0, 0); g.restore();
}
function scaleBar() {
  // a round length near a fifth of the plotting width, bottom left inside the frame
  const km = niceStep((W - M.left - M.right) / scale / 5, 1), len = km * scale;
  // in the corner of the frame with the fewest path samples and threat vertices under it
  const corners = [[M.left + 16, H - M.bottom - 18], [W - M.right - 16 - len, H - M.bottom - 18],
                   [M.left + 16, M.top + 34], [W - M.right - 16 - len, M.top + 34]];
  const under = ([x, y]) => {
    const hit = (p) => { const px = X(p[0]), py = Y(p[1]); return px > x - 12 && px < x + len + 12 && py > y - 28 && py < y + 14; };
    return D.samples.filter(s => hit([s[1], s[2]])).length + D.statics.reduce((n, th) => n + th.ring.filter(hit).length, 0);
  };
  const [x, y] = corners.reduce((a, b) => (under(b) < under(a) ? b : a));
  g.fillStyle = "rgba(255,255,255,0.85)"; g.fillRect(x - 8, y - 24, len + 16, 34);
  g.strokeStyle = "#000"; g.lineWidth = 2; g.beginPath();
  g.moveTo(x, y - 6); g.lineTo(x, y); g.lineTo(x + len, y); g.lineTo(x + len, y - 6); g.stroke();
  label(`${km < 1 ? km.toFixed(km < 0.1 ? 2 : 1) : km} km`, x + len / 2, y - 13, "#000", "center");
  scaleKm = km;
}
function draw(t) {
  g.clearRect(0, 0, W, H);
  axes();
  g.save(); g.beginPath(); g.rect(M.left, M.top, W - M.left - M.right, H - M.top - M.bottom); g.clip();
  g.setLineDash([6, 4]); g.strokeStyle = "#999"; g.lineWidth = 1;
  g.strokeRect(X(D.area[0]), Y(D.area[3]), (D.area[2] - D.area[0]) * scale, (D.area[3] - D.area[1]) * scale);
  g.setLineDash([]);
  for (const th of D.statics) {
    g.beginPath(); th.ring.forEach((p, i) => i ? g.lineTo(X(p[0]), Y(p[1])) : g.moveTo(X(p[0]), Y(p[1])));
    g.closePath(); g.fillStyle = "rgba(214,39,40,0.18)"; g.fill(); g.strokeStyle = "#b41e1e"; g.lineWidth = 1; g.stroke();
  }
  circle(D.goal.c, D.goal.r); g.fillStyle = "rgba(44,160,44,0.12)"; g.fill();
  g.setLineDash([5, 3]); g.strokeStyle = "#2ca02c"; g.lineWidth = 2; g.stroke(); g.setLineDash([]);
  // moving threats: the whole trail faint, the part flown so far stronger, where each was
  // when the UAV passed (once it has), and where it is now
  let trails = 0;
  const placed = [];
  D.tracks.forEach((tr, k) => {
    if (!tr.s.length) return;
    trails++;
    g.setLineDash([3, 4]); g.strokeStyle = "rgba(214,39,40,0.35)"; g.lineWidth = 1; g.beginPath();
    tr.s.forEach((p, i) => i ? g.lineTo(X(p[1]), Y(p[2])) : g.moveTo(X(p[1]), Y(p[2]))); g.stroke(); g.setLineDash([]);
    g.strokeStyle = "rgba(214,39,40,0.7)"; g.lineWidth = 2; g.beginPath();
    let first = true;
    for (const p of tr.s) { if (p[0] > t) break; first ? g.moveTo(X(p[1]), Y(p[2])) : g.lineTo(X(p[1]), Y(p[2])); first = false; }
    g.stroke();
    const c = closest[k];
    if (c && t >= c.t) {
      circle([c.x, c.y], tr.r); g.setLineDash([4, 4]); g.strokeStyle = "#8c1a1a"; g.lineWidth = 1.5; g.stroke(); g.setLineDash([]);
      const text = `${tr.id} at t = ${c.t.toFixed(0)} s (${c.d.toFixed(2)} km clear)`;
      let lx = X(c.x) + tr.r * scale + 4, ly = Y(c.y);
      g.font = FONT; const w = g.measureText(text).width;
      // below any label already placed that it would overlap
      while (placed.some(b => lx < b[0] + b[2] && b[0] < lx + w && Math.abs(ly - b[1]) < 18)) ly += 18;
      placed.push([lx, ly, w]);
      label(text, lx, ly, "#8c1a1a");
    }
    const p = lerpTrack(tr.s, t);
    circle([p[1], p[2]], tr.r); g.fillStyle = "rgba(214,39,40,0.15)"; g.fill(); g.strokeStyle = "#d62728"; g.lineWidth = 2; g.stroke();
    label(String(tr.id), X(p[1]), Y(p[2]), "#d62728", "center");
  });
  D.statics.forEach((th, k) => label(String(th.id), X(labelAt[k][0]), Y(labelAt[k][1]), "#8c1a1a", "center"));
  // flown path so far
  g.beginPath(); g.strokeStyle = "#000"; g.lineWidth = 2.5;
  let last = null;
  for (const s of D.samples) { if (s[0] > t) break; last ? g.lineTo(X(s[1]), Y(s[2])) : g.moveTo(X(s[1]), Y(s[2])); last = s; }
  g.stroke();
  // plan in force
  let h = null; for (const k of D.horizons) { if (k.t <= t + 1e-9) h = k; else break; }
  if (h) {
    g.setLineDash([6, 4]); g.lineWidth = 1.5; g.strokeStyle = "#444"; g.beginPath();
    for (const s of h.segs) {
      for (let i = 0; i <= 20; i++) {
        const u = i / 20, v = 1 - u;
        const x = v * v * s[0] + 2 * u * v * s[2] + u * u * s[4], y = v * v * s[1] + 2 * u * v * s[3] + u * u * s[5];
        i ? g.lineTo(X(x), Y(y)) : g.moveTo(X(x), Y(y));
      }
    }
    g.stroke(); g.setLineDash([]);
  }
  // the UAV
  const u = last || D.samples[0];
  if (u) {
    const a = u[3] * Math.PI / 180, x = X(u[1]), y = Y(u[2]), k = 11;
    g.beginPath(); g.moveTo(x + k * Math.cos(a), y - k * Math.sin(a));
    g.lineTo(x + k * Math.cos(a + 2.5), y - k * Math.sin(a + 2.5)); g.lineTo(x + k * Math.cos(a - 2.5), y - k * Math.sin(a - 2.5));
    g.closePath(); g.fillStyle = "#1f77b4"; g.fill(); g.strokeStyle = "#fff"; g.lineWidth = 1; g.stroke();
    clock.textContent = `t = ${t.toFixed(0)} s, ${u[4].toFixed(0)} km/h`;
  }
  g.restore();
  scaleBar();
  document.body.dataset.trails = String(trails);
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
window.addEventListener("resize", () => { fit(); draw(t); document.body.dataset.canvas = `${W}x${H}`; });
try {
  fit();
  for (const f of [0, 0.5, 1]) draw(f * T_END);
  const end = new URLSearchParams(location.search).has("end");
  setT(end ? T_END : 0);
  document.body.dataset.viewer = "ok";
  document.body.dataset.frames = String(D.samples.length);
  document.body.dataset.canvas = `${W}x${H}`;
  document.body.dataset.scaleKm = String(scaleKm);
  document.body.dataset.scenarioCodes = Array.from(D.scenario).map(c => c.codePointAt(0).toString(16)).join(" ");
} catch (err) {
  document.body.dataset.viewer = "error: " + err;
}
</script>
</body>
</html>
"##;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_json_has_no_character_that_html_parsing_acts_on_and_reads_back_the_same() {
        let v = json!({"name": "<!--<script></script>&amp;\u{2028}", "n": 1});
        let text = script_safe_json(&v);
        assert!(!text.contains('<') && !text.contains('>') && !text.contains('&'), "{text}");
        assert_eq!(serde_json::from_str::<serde_json::Value>(&text).expect("JSON"), v);
    }
}
