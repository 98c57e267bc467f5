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
//! `data-canvas`, `data-scale-km`, `data-trails`, `data-scenario-codes`, and for a 3-D run
//! `data-profile`, `data-profile-marker-km`, `data-terrain`), which tests read back from
//! headless Chromium.
//!
//! # In three dimensions
//! Where altitude is planned the page also draws the terrain under the map (the DEM on a
//! coarse grid, in height tints), radars as their site and range, a threat's floor and
//! ceiling beside its id, and a vertical profile under the map ([`Profile`]): altitude and
//! ground along the distance flown, the clearance and the ceiling, the threats' floors and
//! ceilings where the path passes their footprints and the stretches a radar sees, with the
//! UAV's position at the slider's time marked (distance, altitude, height above the ground).
//! A run planned in the plane draws as before; its profile panel stays hidden.

use crate::geometry::{Aabb, Vec2};
use crate::report::profile::Profile;
use crate::report::result::PlanResult;
use crate::scenario::{Scenario, ThreatSpec};
use serde_json::json;

/// Most points of the profile the page embeds.
const PROFILE_POINTS_MAX: usize = 1_500;
/// Most nodes of the terrain grid the page embeds, along its longer side.
const TERRAIN_NODES_MAX: f64 = 200.0;

/// A finite value, or null.
fn finite(v: f64) -> serde_json::Value {
    if v.is_finite() { json!(v) } else { serde_json::Value::Null }
}

/// The profile of a 3-D run as the page draws it (`None` for a run planned in the plane).
fn profile_json(scenario: &Scenario, result: &PlanResult) -> Option<serde_json::Value> {
    let p = Profile::new(scenario, result)?;
    let n = p.along_km.len();
    let every = n.div_ceil(PROFILE_POINTS_MAX).max(1);
    let mut idx: Vec<usize> = (0..n).step_by(every).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    let r1 = |v: f64| (v * 10.0).round() / 10.0;
    let (lo, hi) = p.view_m();
    Some(json!({
        "s": idx.iter().map(|&k| r3(p.along_km[k])).collect::<Vec<_>>(),
        "t": idx.iter().map(|&k| r3(p.t_s[k])).collect::<Vec<_>>(),
        "z": idx.iter().map(|&k| r1(p.altitude_m[k])).collect::<Vec<_>>(),
        "g": idx.iter().map(|&k| finite(r1(p.ground_m[k]))).collect::<Vec<_>>(),
        "clear": p.clearance_m,
        "ceil": p.ceiling_m,
        "view": [lo, hi],
        "passes": p.passes.iter().map(|q| json!([q.threat, r3(q.from_km), r3(q.to_km), finite(q.floor_m), finite(q.ceiling_m)])).collect::<Vec<_>>(),
        "exposed": p.exposed.iter().map(|e| json!([e.threat, r3(e.from_km), r3(e.to_km)])).collect::<Vec<_>>(),
    }))
}

/// The DEM on a coarse grid over `region` (m) for the map's tints: the first node, the step
/// (km), the size and the heights (m, null where unknown), south row first.
fn terrain_json(scenario: &Scenario, region: &Aabb) -> Option<serde_json::Value> {
    let t = scenario.terrain.as_ref().filter(|_| scenario.plans_altitude())?;
    let step_m = region.size().max_element() / TERRAIN_NODES_MAX;
    let grid = t.ground_grid(region, step_m);
    let (nx, ny) = grid.dimensions();
    let o = grid.node_m(0, 0);
    let h: Vec<serde_json::Value> =
        (0..ny).flat_map(|j| (0..nx).map(move |i| (i, j))).map(|(i, j)| finite(grid.at(i, j).round())).collect();
    Some(json!({"x0": o.x / 1000.0, "y0": o.y / 1000.0, "step": step_m / 1000.0, "nx": nx, "ny": ny, "h": h}))
}

/// A threat's floor and ceiling as the labels show them (`None` for the whole column).
fn band(floor_m: f64, ceiling_m: f64) -> Option<String> {
    match (floor_m > f64::NEG_INFINITY, ceiling_m < f64::INFINITY) {
        (false, false) => None,
        (false, true) => Some(format!("≤ {ceiling_m:.0} m")),
        (true, false) => Some(format!("≥ {floor_m:.0} m")),
        (true, true) => Some(format!("{floor_m:.0}–{ceiling_m:.0} m")),
    }
}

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
            ThreatSpec::Static { shape, floor_m, ceiling_m, .. } => {
                let mut v = json!({
                    "id": id,
                    "ring": shape.outline().iter().map(|p| [r3(p.x / 1000.0), r3(p.y / 1000.0)]).collect::<Vec<_>>(),
                });
                if let Some(b) = band(*floor_m, *ceiling_m) {
                    v["band"] = json!(b);
                }
                Some(v)
            }
            // a radar's range: where it may see the UAV
            ThreatSpec::Radar { radar, .. } => Some(json!({
                "id": id,
                "radar": [r3(radar.center_m().x / 1000.0), r3(radar.center_m().y / 1000.0)],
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
    let mut data = json!({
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
    if let Some(p) = profile_json(scenario, result) {
        data["profile"] = p;
        // the map's terrain over the area, the arrival circle and the path, with a margin
        let mut region = a.union(Aabb::around(scenario.goal.center_m, scenario.goal.radius_m));
        for s in &result.samples {
            region = region.including(Vec2::new(s.x_km * 1000.0, s.y_km * 1000.0));
        }
        let region = region.inflated(0.1 * region.size().max_element());
        if let Some(t) = terrain_json(scenario, &region) {
            data["terrain"] = t;
        }
    }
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
  #pwrap { height: 210px; position: relative; margin-top: 6px; }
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
<div id="pwrap" hidden><canvas id="prof"></canvas></div>
<div class="legend" id="plegend" hidden><span style="color:#8c6440">■ ground</span><span style="color:#c86e1e">╌ clearance</span><span style="color:#b41e1e">■ threat, floor to ceiling</span><span style="color:#8c32dc">━ seen by a radar, ◻ radar site and range</span><span>│ the UAV now</span></div>
<div class="legend"><span style="color:#b41e1e">■ threat areas</span><span style="color:#2ca02c">◯ arrival circle</span><span>━ flown</span><span>╌ planned (horizon in force)</span><span style="color:#d62728">◯ moving threat now, ┄ its trail, ◌ where it was when the UAV passed</span><span style="color:#1f77b4">▲ UAV</span></div>
<script id="data" type="application/json">__DATA__</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const P = D.profile || null, TER = D.terrain || null;
const pwrap = document.getElementById("pwrap"), pcv = document.getElementById("prof"), pg = pcv.getContext("2d");
if (P) { pwrap.hidden = false; document.getElementById("plegend").hidden = false; }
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
// a radar's range may reach far beyond the scene: its site only
for (const t of D.statics) { if (t.radar) grow(t.radar[0], t.radar[1]); else for (const p of t.ring) grow(p[0], p[1]); }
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
// the terrain as an image of the DEM on a coarse grid, in the plots' height tints
let terrainImg = null;
if (TER) {
  let lo = Infinity, hi = -Infinity;
  for (const v of TER.h) if (v !== null) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  const c = document.createElement("canvas"); c.width = TER.nx; c.height = TER.ny;
  const cx = c.getContext("2d"), img = cx.createImageData(TER.nx, TER.ny);
  const stops = [[0, [206, 230, 196]], [0.3, [232, 238, 198]], [0.55, [242, 228, 196]], [0.8, [228, 212, 192]], [1, [244, 244, 244]]];
  for (let j = 0; j < TER.ny; j++) for (let i = 0; i < TER.nx; i++) {
    const v = TER.h[j * TER.nx + i], k = ((TER.ny - 1 - j) * TER.nx + i) * 4;
    if (v === null) continue;
    const f = hi > lo ? (v - lo) / (hi - lo) : 0;
    let s = 0; while (s < stops.length - 2 && stops[s + 1][0] <= f) s++;
    const u = Math.min(1, Math.max(0, (f - stops[s][0]) / (stops[s + 1][0] - stops[s][0])));
    for (let q = 0; q < 3; q++) img.data[k + q] = Math.round(stops[s][1][q] + u * (stops[s + 1][1][q] - stops[s][1][q]));
    img.data[k + 3] = 255;
  }
  cx.putImageData(img, 0, 0);
  terrainImg = { canvas: c, lo: lo, hi: hi };
}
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
  if (terrainImg) {
    const x0 = TER.x0 - TER.step / 2, y1 = TER.y0 + (TER.ny - 0.5) * TER.step;
    g.imageSmoothingEnabled = true;
    g.drawImage(terrainImg.canvas, X(x0), Y(y1), TER.nx * TER.step * scale, TER.ny * TER.step * scale);
  }
  g.setLineDash([6, 4]); g.strokeStyle = "#999"; g.lineWidth = 1;
  g.strokeRect(X(D.area[0]), Y(D.area[3]), (D.area[2] - D.area[0]) * scale, (D.area[3] - D.area[1]) * scale);
  g.setLineDash([]);
  for (const th of D.statics) {
    g.beginPath(); th.ring.forEach((p, i) => i ? g.lineTo(X(p[0]), Y(p[1])) : g.moveTo(X(p[0]), Y(p[1])));
    g.closePath();
    if (th.radar) {
      // a radar's range (where it may see the UAV) and its site
      g.setLineDash([6, 4]); g.strokeStyle = "#8c32dc"; g.lineWidth = 1.5; g.stroke(); g.setLineDash([]);
      g.fillStyle = "#8c32dc"; g.fillRect(X(th.radar[0]) - 5, Y(th.radar[1]) - 5, 10, 10);
      continue;
    }
    g.fillStyle = "rgba(214,39,40,0.18)"; g.fill(); g.strokeStyle = "#b41e1e"; g.lineWidth = 1;
    if (th.band) g.setLineDash([6, 3]);
    g.stroke(); g.setLineDash([]);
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
  D.statics.forEach((th, k) => {
    if (th.radar) label(String(th.id), X(th.radar[0]) + 9, Y(th.radar[1]) - 9, "#6a1fb0", "left");
    else label(th.band ? `${th.id}: ${th.band}` : String(th.id), X(labelAt[k][0]), Y(labelAt[k][1]), "#8c1a1a", "center");
  });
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
  drawProfile(t);
}
// the vertical profile: altitude and ground along the distance flown, the UAV now marked
const PM = { left: 64, right: 14, top: 10, bottom: 34 };
let PW = 0, PH = 0;
const S_END = P ? P.s[P.s.length - 1] : 0;
function fitProfile() {
  if (!P) return;
  const dpr = window.devicePixelRatio || 1;
  PW = Math.max(320, Math.floor(pwrap.clientWidth)); PH = Math.max(120, Math.floor(pwrap.clientHeight));
  pcv.style.width = PW + "px"; pcv.style.height = PH + "px";
  pcv.width = Math.round(PW * dpr); pcv.height = Math.round(PH * dpr);
  pg.setTransform(dpr, 0, 0, dpr, 0, 0);
}
function PX(s) { return PM.left + s / Math.max(S_END, 1e-9) * (PW - PM.left - PM.right); }
function PY(z) { return PM.top + (P.view[1] - z) / (P.view[1] - P.view[0]) * (PH - PM.top - PM.bottom); }
function profileAt(t) {
  const T = P.t;
  if (t <= T[0]) return [P.s[0], P.z[0], P.g[0]];
  for (let i = 1; i < T.length; i++) if (t <= T[i]) {
    const f = (t - T[i - 1]) / Math.max(T[i] - T[i - 1], 1e-9);
    const gr = P.g[i - 1] !== null && P.g[i] !== null ? P.g[i - 1] + f * (P.g[i] - P.g[i - 1]) : null;
    return [P.s[i - 1] + f * (P.s[i] - P.s[i - 1]), P.z[i - 1] + f * (P.z[i] - P.z[i - 1]), gr];
  }
  const n = T.length - 1;
  return [P.s[n], P.z[n], P.g[n]];
}
function drawProfile(t) {
  if (!P) return;
  const lo = P.view[0], hi = P.view[1];
  pg.clearRect(0, 0, PW, PH);
  pg.font = SMALL; pg.lineWidth = 1; pg.strokeStyle = "#eee"; pg.fillStyle = "#333";
  const xs = niceStep(Math.max(S_END, 1e-6), 8);
  pg.textAlign = "center"; pg.textBaseline = "top";
  for (let v = 0; v <= S_END + 1e-9; v += xs) {
    pg.beginPath(); pg.moveTo(PX(v), PM.top); pg.lineTo(PX(v), PH - PM.bottom); pg.stroke();
    pg.fillText(fmt(v, xs), PX(v), PH - PM.bottom + 4);
  }
  const ys = niceStep(hi - lo, 5);
  pg.textAlign = "right"; pg.textBaseline = "middle";
  for (let v = Math.ceil(lo / ys) * ys; v <= hi; v += ys) {
    pg.beginPath(); pg.moveTo(PM.left, PY(v)); pg.lineTo(PW - PM.right, PY(v)); pg.stroke();
    pg.fillText(v.toFixed(0), PM.left - 6, PY(v));
  }
  pg.fillStyle = "#222"; pg.textAlign = "center"; pg.textBaseline = "bottom";
  pg.fillText("distance flown (km)", PM.left + 0.5 * (PW - PM.left - PM.right), PH - 2);
  pg.save(); pg.translate(12, PM.top + 0.5 * (PH - PM.top - PM.bottom)); pg.rotate(-Math.PI / 2);
  pg.textBaseline = "middle"; pg.fillText("altitude (m)", 0, 0); pg.restore();
  pg.save(); pg.beginPath(); pg.rect(PM.left, PM.top, PW - PM.left - PM.right, PH - PM.top - PM.bottom); pg.clip();
  // the footprints passed, from the floor to the ceiling
  for (const q of P.passes) {
    const f = q[3] === null ? lo : Math.max(q[3], lo), c = q[4] === null ? hi : Math.min(q[4], hi);
    if (f >= c) continue;
    pg.fillStyle = q[3] === null && q[4] === null ? "rgba(214,39,40,0.10)" : "rgba(214,39,40,0.22)";
    pg.fillRect(PX(q[1]), PY(c), PX(q[2]) - PX(q[1]), PY(f) - PY(c));
    pg.fillStyle = "#8c1a1a"; pg.textAlign = "center"; pg.textBaseline = "top";
    pg.fillText(String(q[0]), 0.5 * (PX(q[1]) + PX(q[2])), PY(c) + 2);
  }
  // the ground, filled where it is known, and the clearance above it
  let run = [];
  const flush = () => {
    if (run.length > 1) {
      pg.beginPath(); pg.moveTo(PX(run[0][0]), PY(lo));
      for (const p of run) pg.lineTo(PX(p[0]), PY(p[1]));
      pg.lineTo(PX(run[run.length - 1][0]), PY(lo)); pg.closePath();
      pg.fillStyle = "rgba(196,170,130,0.55)"; pg.fill();
      pg.beginPath(); run.forEach((p, i) => i ? pg.lineTo(PX(p[0]), PY(p[1])) : pg.moveTo(PX(p[0]), PY(p[1])));
      pg.strokeStyle = "#6e5032"; pg.lineWidth = 1; pg.stroke();
      pg.beginPath(); run.forEach((p, i) => i ? pg.lineTo(PX(p[0]), PY(p[1] + P.clear)) : pg.moveTo(PX(p[0]), PY(p[1] + P.clear)));
      pg.setLineDash([5, 4]); pg.strokeStyle = "#c86e1e"; pg.stroke(); pg.setLineDash([]);
    }
    run = [];
  };
  for (let i = 0; i < P.s.length; i++) { if (P.g[i] === null) flush(); else run.push([P.s[i], P.g[i]]); }
  flush();
  if (P.ceil > lo && P.ceil < hi) {
    pg.setLineDash([8, 5]); pg.strokeStyle = "#6e6e6e"; pg.beginPath();
    pg.moveTo(PM.left, PY(P.ceil)); pg.lineTo(PW - PM.right, PY(P.ceil)); pg.stroke(); pg.setLineDash([]);
  }
  pg.beginPath(); P.s.forEach((s, i) => i ? pg.lineTo(PX(s), PY(P.z[i])) : pg.moveTo(PX(s), PY(P.z[i])));
  pg.strokeStyle = "#000"; pg.lineWidth = 2; pg.stroke();
  for (const e of P.exposed) {
    pg.beginPath(); let first = true;
    for (let i = 0; i < P.s.length; i++) if (P.s[i] >= e[1] && P.s[i] <= e[2]) { first ? pg.moveTo(PX(P.s[i]), PY(P.z[i])) : pg.lineTo(PX(P.s[i]), PY(P.z[i])); first = false; }
    pg.strokeStyle = "#8c32dc"; pg.lineWidth = 5; pg.stroke();
  }
  // the UAV now
  const [s, z, gr] = profileAt(t);
  pg.strokeStyle = "#1f77b4"; pg.lineWidth = 1; pg.beginPath(); pg.moveTo(PX(s), PM.top); pg.lineTo(PX(s), PH - PM.bottom); pg.stroke();
  pg.beginPath(); pg.arc(PX(s), PY(z), 5, 0, 2 * Math.PI); pg.fillStyle = "#1f77b4"; pg.fill(); pg.strokeStyle = "#fff"; pg.stroke();
  const text = `${s.toFixed(1)} km, ${z.toFixed(0)} m` + (gr !== null ? ` (${(z - gr).toFixed(0)} m above the ground)` : "");
  pg.font = FONT; const tw = pg.measureText(text).width;
  const lx = PX(s) + 8 + tw > PW - PM.right ? PX(s) - 8 - tw : PX(s) + 8;
  pg.textAlign = "left"; pg.textBaseline = "middle";
  pg.lineWidth = 4; pg.strokeStyle = "rgba(255,255,255,0.9)"; pg.strokeText(text, lx, PM.top + 12);
  pg.fillStyle = "#1f4f7a"; pg.fillText(text, lx, PM.top + 12);
  pg.restore();
  pg.strokeStyle = "#666"; pg.lineWidth = 1; pg.strokeRect(PM.left, PM.top, PW - PM.left - PM.right, PH - PM.top - PM.bottom);
  document.body.dataset.profileMarkerKm = s.toFixed(3);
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
window.addEventListener("resize", () => { fit(); fitProfile(); draw(t); document.body.dataset.canvas = `${W}x${H}`; });
try {
  fit();
  fitProfile();
  for (const f of [0, 0.5, 1]) draw(f * T_END);
  const end = new URLSearchParams(location.search).has("end");
  setT(end ? T_END : 0);
  document.body.dataset.viewer = "ok";
  document.body.dataset.frames = String(D.samples.length);
  document.body.dataset.canvas = `${W}x${H}`;
  document.body.dataset.scaleKm = String(scaleKm);
  document.body.dataset.scenarioCodes = Array.from(D.scenario).map(c => c.codePointAt(0).toString(16)).join(" ");
  document.body.dataset.profile = P ? String(P.s.length) : "none";
  document.body.dataset.terrain = TER ? `${TER.nx}x${TER.ny}` : "none";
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
