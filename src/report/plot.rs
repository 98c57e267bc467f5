//! Plots of a planning run, SVG or PNG (plotters), like the paper's Figs. 2, 7 and 8.
//!
//! Static scenes get one panel: area, every threat true to shape (sectors as sectors), the
//! arrival circle, the global route and the flown path. Scenes with moving threats get six
//! panels at evenly spaced replanning times (the paper's Fig. 7 view): the path flown so far
//! (solid), the planned but unflown segments (dashed), each threat where it is then (solid
//! circle) and where it will be at the end of the plan (dashed circle).
//!
//! Comparison plots ([`plot_compare`]) draw one panel per scenario with every method's flown
//! path in its own style over the threats, and end a path that stops short of the arrival
//! circle in a cross.
//!
//! The global route is drawn over the flown path, dashed in its own colour, so that it shows
//! where the two coincide; a threat's id goes where no outline or path runs through it
//! (`label_point`), on a white ground; legend entries of dashed lines are dashed. PNG text
//! is drawn by `report::png` (plotters' own drops each glyph's bearing).
//!
//! # In three dimensions
//! Where altitude is planned ([`Scenario::plans_altitude`]) the plan view also draws the
//! terrain under everything (filled height bands with a legend, `layers.rs`), each radar's
//! site and range and where it sees the UAV at the altitude flown nearest, and a threat's
//! floor and ceiling beside its id (its outline dashed); and a vertical profile panel goes
//! under the plan view (`profile_panel.rs`): altitude and ground along the distance flown,
//! the threats' floors and ceilings where the path passes their footprints, the clearance
//! and the ceiling, and where the radars see it. Comparison plots of such scenes draw the
//! terrain and radars too, and a profile strip with every method's altitude. Plots of
//! scenes planned in the plane are drawn exactly as before.

mod layers;
mod profile_panel;

use crate::geometry::Vec2;
use crate::report::profile::Profile;
use crate::report::result::PlanResult;
use crate::scenario::{Scenario, ThreatSpec};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

/// Why a plot could not be drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The extension is neither `.svg` nor `.png`.
    #[error("plot format of `{0}` is not supported: use .svg or .png")]
    Format(String),
    /// The drawing backend failed (e.g. the file could not be written).
    #[error("drawing failed: {0}")]
    Draw(String),
}

fn register_font() {
    FONT.call_once(|| {
        // The bundled DejaVu Sans makes text layout independent of the fonts installed on
        // the machine.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, crate::report::png::FONT_BYTES);
    });
}

/// Length of a legend entry's line, px.
const LEGEND_STUB_PX: i32 = 22;

/// A legend entry's line from `(x, y)`: dashed `dash` on, `gap` off (px) like the series it
/// stands for, or solid for a gap of 0.
fn legend_line(x: i32, y: i32, dash: u32, gap: u32, style: ShapeStyle) -> LegendLine {
    let (dash, gap) = if gap == 0 { (LEGEND_STUB_PX as u32 + 1, 1) } else { (dash, gap) };
    DashedPathElement::new(vec![(x, y), (x + LEGEND_STUB_PX, y)], dash, gap, style)
}

type LegendLine = DashedPathElement<std::vec::IntoIter<(i32, i32)>, u32>;

fn km(p: Vec2) -> (f64, f64) {
    (p.x / 1000.0, p.y / 1000.0)
}

fn circle_km(c: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    (0..=120)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 120.0;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

/// Position of a track at time `t_s` (linear between samples).
fn track_at(samples: &[crate::report::result::TrackSampleOut], t_s: f64) -> (f64, f64) {
    let Some(first) = samples.first() else { return (0.0, 0.0) };
    if t_s <= first.t_s {
        return (first.x_km, first.y_km);
    }
    for w in samples.windows(2) {
        if t_s <= w[1].t_s {
            let f = (t_s - w[0].t_s) / (w[1].t_s - w[0].t_s).max(1e-9);
            return (w[0].x_km + f * (w[1].x_km - w[0].x_km), w[0].y_km + f * (w[1].y_km - w[0].y_km));
        }
    }
    samples.last().map_or((0.0, 0.0), |s| (s.x_km, s.y_km))
}

fn bezier_points(seg: &crate::report::result::SegmentOut) -> Vec<(f64, f64)> {
    (0..=24)
        .map(|k| {
            let u = f64::from(k) / 24.0;
            let v = 1.0 - u;
            let f = |i: usize| v * v * seg.p0_km[i] + 2.0 * u * v * seg.p1_km[i] + u * u * seg.p2_km[i];
            (f(0), f(1))
        })
        .collect()
}

/// View extent: the area, the arrival circle, the paths and the threats near them.
fn extent(scenario: &Scenario, results: &[&PlanResult]) -> ((f64, f64), (f64, f64)) {
    use crate::geometry::Aabb;
    let mut view = scenario.area.union(Aabb::around(scenario.goal.center_m, scenario.goal.radius_m));
    for s in results.iter().flat_map(|r| &r.samples) {
        view = view.including(Vec2::new(s.x_km * 1000.0, s.y_km * 1000.0));
    }
    let core = view;
    for t in &scenario.threats {
        match t {
            ThreatSpec::Static { shape, .. } => {
                // threats that touch the area or the path are drawn whole
                let b = shape.bounding_box();
                if b.intersects(&core) {
                    view = view.union(b);
                }
            }
            // a radar's site (its range may reach far beyond the scene)
            ThreatSpec::Radar { radar, .. } => view = view.including(radar.center_m()),
            ThreatSpec::Moving { .. } => {}
        }
    }
    let (lo, hi) = (km(view.min), km(view.max));
    let pad = 0.04 * (hi.0 - lo.0).max(hi.1 - lo.1);
    ((lo.0 - pad, hi.0 + pad), (lo.1 - pad, hi.1 + pad))
}

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

/// The chart every panel draws on: km on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A km chart on `area` over `x` × `y` with its caption, grid and axis labels, and the scene
/// drawn on it. The margins and label sizes are the ones `compare_panel` allows for when it
/// makes the axes equal. Where altitude is planned, the terrain goes under the grid, and the
/// radars' sites over the scene, with what each sees of `sight`'s path under it; the
/// terrain's height bands are returned for the legend, drawn last.
fn scene_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    scenario: &Scenario,
    caption: &str,
    x: (f64, f64),
    y: (f64, f64),
    sight: Option<&PlanResult>,
) -> Result<(Chart<'a, DB>, Option<layers::Bands>), PlotError> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(draw_err)?;
    let bands = match (&scenario.terrain, scenario.plans_altitude()) {
        (Some(t), true) => layers::draw_terrain(&mut chart, t, x, y)?,
        _ => None,
    };
    // over the terrain the fine grid would hatch it: the main lines only
    let light = if bands.is_some() { TRANSPARENT.into() } else { RGBColor(235, 235, 235).into() };
    chart
        .configure_mesh()
        .x_desc("east (km)")
        .y_desc("north (km)")
        .light_line_style::<ShapeStyle>(light)
        .draw()
        .map_err(draw_err)?;
    if scenario.is_geographic() {
        draw_graticule(&mut chart, scenario.frame(), x, y)?;
    }
    if let (Some(r), true) = (sight, scenario.plans_altitude()) {
        layers::draw_radar_sight(&mut chart, scenario, r, x, y)?;
    }
    draw_scene(&mut chart, scenario)?;
    if scenario.plans_altitude() {
        layers::draw_radar_sites(&mut chart, scenario)?;
    }
    Ok((chart, bands))
}

/// Spacing of graticule lines, degrees: the first of 1-2-5 steps (and quarters of a degree)
/// that gives at most six lines over `span_deg`.
fn graticule_step_deg(span_deg: f64) -> f64 {
    const STEPS: [f64; 16] =
        [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 30.0];
    STEPS.into_iter().find(|s| span_deg / s <= 6.0).unwrap_or(30.0)
}

/// A degree value for a graticule label, as few decimals as the step needs, with its
/// hemisphere letter (`pos` north or east, `neg` south or west).
fn degree_label(v: f64, step: f64, pos: char, neg: char) -> String {
    // the fewest decimals that write the step exactly (0.25 needs two, 0.5 one)
    let decimals = (0..=4).find(|&d| (step * 10f64.powi(d)).fract().abs() < 1e-9).unwrap_or(4) as usize;
    let hemisphere = if v < 0.0 { neg } else { pos };
    format!("{:.*}°{hemisphere}", decimals, v.abs())
}

/// Lines of constant latitude and longitude over the chart of a geographic scene, labelled
/// at the chart's left and bottom edges: the km axes are the local plane's, and the
/// graticule shows where that plane lies on the Earth (its lines are curves in the plane).
fn draw_graticule<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    frame: &crate::geo::LocalFrame,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<(), PlotError> {
    use crate::geo::GeoPoint;
    // the geographic box of the view, from points around its border
    let n = 16;
    let border: Vec<GeoPoint> = (0..=n)
        .flat_map(|k| {
            let f = k as f64 / n as f64;
            let (xa, ya) = (x.0 + f * (x.1 - x.0), y.0 + f * (y.1 - y.0));
            [[xa, y.0], [xa, y.1], [x.0, ya], [x.1, ya]]
        })
        .map(|p| frame.km_to_geo(p))
        .collect();
    let (lat_lo, lat_hi) =
        border.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.lat_deg), a.1.max(p.lat_deg)));
    let (lon_lo, lon_hi) =
        border.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.lon_deg), a.1.max(p.lon_deg)));
    // a view across the antimeridian or a pole is left without a graticule
    if !(lat_hi > lat_lo && lon_hi > lon_lo) || lon_hi - lon_lo > 180.0 {
        return Ok(());
    }
    let style = RGBColor(70, 110, 170).mix(0.45);
    let label = ("sans-serif", 11).into_font().color(&RGBColor(50, 80, 140));
    let inside = |p: (f64, f64)| p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1;
    let samples = 64;
    let mut line = |points: Vec<(f64, f64)>, text: String, at_left: bool| -> Result<(), PlotError> {
        let visible: Vec<(f64, f64)> = points.iter().copied().filter(|p| inside(*p)).collect();
        if visible.len() < 2 {
            return Ok(());
        }
        chart.draw_series(LineSeries::new(visible.iter().copied(), style.stroke_width(1))).map_err(draw_err)?;
        // label where the line meets the left (latitudes) or bottom (longitudes) edge
        let anchor = if at_left {
            visible.iter().copied().min_by(|a, b| a.0.total_cmp(&b.0))
        } else {
            visible.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1))
        };
        if let Some(a) = anchor {
            let dx = 0.01 * (x.1 - x.0);
            let dy = 0.01 * (y.1 - y.0);
            chart
                .draw_series(std::iter::once(Text::new(text, (a.0 + dx, a.1 + dy), label.clone())))
                .map_err(draw_err)?;
        }
        Ok(())
    };
    let step = graticule_step_deg((lat_hi - lat_lo).max(lon_hi - lon_lo));
    // multiples of the step within [lo, hi], each computed afresh (no drift from summing)
    let ticks =
        |lo: f64, hi: f64| ((lo / step).ceil() as i64..=(hi / step).floor() as i64).map(move |k| k as f64 * step);
    // a graticule line in the plane, from `at(f)` for f from 0 to 1
    let curve = |at: &dyn Fn(f64) -> GeoPoint| -> Vec<(f64, f64)> {
        (0..=samples).map(|k| frame.to_local_km(at(k as f64 / samples as f64))).map(|p| (p[0], p[1])).collect()
    };
    for lat in ticks(lat_lo, lat_hi) {
        let pts = curve(&|f| GeoPoint::new(lat, lon_lo + (lon_hi - lon_lo) * f));
        line(pts, degree_label(lat, step, 'N', 'S'), true)?;
    }
    for lon in ticks(lon_lo, lon_hi) {
        let pts = curve(&|f| GeoPoint::new(lat_lo + (lat_hi - lat_lo) * f, lon));
        line(pts, degree_label(lon, step, 'E', 'W'), false)?;
    }
    Ok(())
}

/// The scene under the paths: mission area, fence, static threats true to shape with their
/// ids, and the arrival circle.
fn draw_scene<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, scenario: &Scenario) -> Result<(), PlotError> {
    let threat_fill = RGBColor(214, 39, 40).mix(0.18);
    let threat_edge = RGBColor(180, 30, 30);
    // mission area outline
    let (a0, a1) = (km(scenario.area.min), km(scenario.area.max));
    chart
        .draw_series(DashedLineSeries::new(
            vec![(a0.0, a0.1), (a1.0, a0.1), (a1.0, a1.1), (a0.0, a1.1), (a0.0, a0.1)],
            6,
            4,
            RGBColor(120, 120, 120).stroke_width(1),
        ))
        .map_err(draw_err)?
        .label("mission area")
        .legend(|(x, y)| legend_line(x, y, 6, 4, RGBColor(120, 120, 120).stroke_width(1)));
    if let Some(f) = &scenario.fence {
        let mut ring: Vec<(f64, f64)> = f.vertices_m().iter().map(|p| km(*p)).collect();
        ring.extend(ring.first().copied());
        chart
            .draw_series(std::iter::once(PathElement::new(ring, RGBColor(31, 119, 180).stroke_width(2))))
            .map_err(draw_err)?
            .label("fence")
            .legend(|(x, y)| legend_line(x, y, 0, 0, RGBColor(31, 119, 180).stroke_width(2)));
    }
    // static threats, true to shape; one with a floor or a ceiling edged dashed
    let mut first_static = true;
    let mut first_banded = true;
    for t in &scenario.threats {
        if let ThreatSpec::Static { shape, floor_m, ceiling_m, .. } = t {
            let ring: Vec<(f64, f64)> = shape.outline().into_iter().map(km).collect();
            chart.draw_series(std::iter::once(Polygon::new(ring.clone(), threat_fill.filled()))).map_err(draw_err)?;
            if band_label(*floor_m, *ceiling_m).is_some() {
                let s = chart
                    .draw_series(DashedLineSeries::new(ring.clone(), 6, 3, threat_edge.stroke_width(1)))
                    .map_err(draw_err)?;
                if first_banded {
                    s.label("threat with a floor or a ceiling (m AMSL)")
                        .legend(move |(x, y)| legend_line(x, y, 6, 3, threat_edge.stroke_width(1)));
                    first_banded = false;
                }
                continue;
            }
            let s = chart
                .draw_series(std::iter::once(PathElement::new(ring.clone(), threat_edge.stroke_width(1))))
                .map_err(draw_err)?;
            if first_static {
                s.label("threat area").legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 18, y + 5)], RGBColor(214, 39, 40).mix(0.3).filled())
                });
                first_static = false;
            }
        }
    }
    // arrival circle
    let g = km(scenario.goal.center_m);
    let gring = circle_km(g, scenario.goal.radius_m / 1000.0);
    let goal_color = RGBColor(44, 160, 44);
    chart.draw_series(std::iter::once(Polygon::new(gring.clone(), goal_color.mix(0.12).filled()))).map_err(draw_err)?;
    chart
        .draw_series(DashedLineSeries::new(gring, 5, 3, goal_color.stroke_width(2)))
        .map_err(draw_err)?
        .label("arrival circle")
        .legend(move |(x, y)| legend_line(x, y, 5, 3, goal_color.stroke_width(2)));
    Ok(())
}

/// Where the id of the static threat `shape` goes, km: of the points of an 11 × 11 grid over
/// its box that lie inside it, the one farthest from every line drawn near it (its own
/// outline, the other threats', the arrival circle's, and the polylines `avoid`: the paths),
/// so that no line runs through the label; the centroid of its outline when no grid point
/// lies inside.
fn label_point(scenario: &Scenario, shape: &crate::threat::Shape, avoid: &[Vec<(f64, f64)>]) -> (f64, f64) {
    let others: Vec<&crate::threat::Shape> = scenario
        .threats
        .iter()
        .filter_map(|t| match t {
            ThreatSpec::Static { shape: o, .. } if o != shape => Some(o),
            _ => None,
        })
        .collect();
    let goal = &scenario.goal;
    let paths: Vec<Vec<Vec2>> =
        avoid.iter().map(|l| l.iter().map(|p| Vec2::new(p.0 * 1000.0, p.1 * 1000.0)).collect()).collect();
    let clearance = |p: Vec2| {
        let mut d = -shape.signed_distance_m(p);
        d = d.min((p.distance(goal.center_m) - goal.radius_m).abs());
        for o in &others {
            d = d.min(o.signed_distance_m(p).abs());
        }
        for w in paths.iter().flat_map(|l| l.windows(2)) {
            d = d.min(crate::geometry::point_segment_distance(p, w[0], w[1]));
        }
        d
    };
    let b = shape.bounding_box();
    let mut best: Option<(Vec2, f64)> = None;
    for i in 1..12 {
        for j in 1..12 {
            let p = Vec2::new(
                b.min.x + (b.max.x - b.min.x) * f64::from(i) / 12.0,
                b.min.y + (b.max.y - b.min.y) * f64::from(j) / 12.0,
            );
            if shape.contains(p) {
                let d = clearance(p);
                if best.is_none_or(|(_, bd)| d > bd) {
                    best = Some((p, d));
                }
            }
        }
    }
    match best {
        Some((p, _)) => km(p),
        None => {
            let ring: Vec<(f64, f64)> = shape.outline().into_iter().map(km).collect();
            let n = ring.len().max(1) as f64;
            ring.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n))
        }
    }
}

/// A threat's floor and ceiling as its plan view label shows them (`None` for the whole
/// column): `≤ 900 m`, `≥ 1500 m`, `200–800 m`.
fn band_label(floor_m: f64, ceiling_m: f64) -> Option<String> {
    match (floor_m > f64::NEG_INFINITY, ceiling_m < f64::INFINITY) {
        (false, false) => None,
        (false, true) => Some(format!("≤ {ceiling_m:.0} m")),
        (true, false) => Some(format!("≥ {floor_m:.0} m")),
        (true, true) => Some(format!("{floor_m:.0}–{ceiling_m:.0} m")),
    }
}

/// The static threats' ids, on a white ground at `label_point`, over everything drawn.
fn draw_threat_labels<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    scenario: &Scenario,
    avoid: &[Vec<(f64, f64)>],
) -> Result<(), PlotError> {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let edge = RGBColor(150, 25, 25);
    for (id, t) in scenario.threats.iter().enumerate() {
        if let ThreatSpec::Static { shape, floor_m, ceiling_m, .. } = t {
            let at = label_point(scenario, shape, avoid);
            let text = match band_label(*floor_m, *ceiling_m) {
                Some(band) => format!("{id}: {band}"),
                None => format!("{id}"),
            };
            let half = 4 * text.chars().count() as i32 + 3;
            let font = ("sans-serif", 14).into_font().color(&edge).pos(Pos::new(HPos::Center, VPos::Center));
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(at)
                        + Rectangle::new([(-half, -9), (half, 9)], WHITE.mix(0.85).filled())
                        + Text::new(text, (0, 0), font),
                ))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// One panel at time `at_s` (`None`: the whole flight).
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scenario: &Scenario,
    result: &PlanResult,
    caption: &str,
    at_s: Option<f64>,
    legend: bool,
) -> Result<(), PlotError> {
    let ((x0, x1), (y0, y1)) = extent(scenario, &[result]);
    let (mut chart, bands) = scene_chart(area, scenario, caption, (x0, x1), (y0, y1), Some(result))?;

    // moving threats: now (solid) and where they will be (dashed)
    let t_now = at_s.unwrap_or(0.0);
    let horizon = at_s.and_then(|t| result.horizons.iter().rev().find(|h| h.t_s <= t + 1e-9));
    let t_future = horizon
        .and_then(|h| h.segments.last().map(|s| s.t1_s))
        .unwrap_or_else(|| result.samples.last().map_or(0.0, |s| s.t_s));
    let mover_color = RGBColor(214, 39, 40);
    for (i, tr) in result.threat_tracks.iter().enumerate() {
        let trail: Vec<(f64, f64)> =
            tr.samples.iter().filter(|s| s.t_s <= t_future).map(|s| (s.x_km, s.y_km)).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(trail, mover_color.mix(0.35).stroke_width(1))))
            .map_err(draw_err)?;
        let now = track_at(&tr.samples, t_now);
        let s = chart
            .draw_series(std::iter::once(PathElement::new(circle_km(now, tr.radius_km), mover_color.stroke_width(2))))
            .map_err(draw_err)?;
        if i == 0 {
            s.label("moving threat now").legend(move |(x, y)| legend_line(x, y, 0, 0, mover_color.stroke_width(2)));
        }
        let later = track_at(&tr.samples, t_future);
        let s = chart
            .draw_series(DashedLineSeries::new(circle_km(later, tr.radius_km), 4, 3, mover_color.stroke_width(1)))
            .map_err(draw_err)?;
        if i == 0 {
            s.label("... at the end of the plan")
                .legend(move |(x, y)| legend_line(x, y, 4, 3, mover_color.stroke_width(1)));
        }
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{}", tr.id),
                now,
                ("sans-serif", 12).into_font().color(&mover_color),
            )))
            .map_err(draw_err)?;
    }

    // flown path (up to at_s), then the planned but unflown segments
    let flown: Vec<(f64, f64)> =
        result.samples.iter().filter(|s| at_s.is_none_or(|t| s.t_s <= t + 1e-9)).map(|s| (s.x_km, s.y_km)).collect();
    chart
        .draw_series(std::iter::once(PathElement::new(flown.clone(), BLACK.stroke_width(2))))
        .map_err(draw_err)?
        .label("flown path")
        .legend(|(x, y)| legend_line(x, y, 0, 0, BLACK.stroke_width(2)));
    // the global route over the flown path, dashed in its own colour: it shows where the
    // two coincide
    if !result.route_km.is_empty() {
        let route: Vec<(f64, f64)> = result.route_km.iter().map(|p| (p[0], p[1])).collect();
        let route_color = RGBColor(0, 140, 210);
        chart
            .draw_series(DashedLineSeries::new(route, 8, 6, route_color.stroke_width(2)))
            .map_err(draw_err)?
            .label("global route")
            .legend(move |(x, y)| legend_line(x, y, 8, 6, route_color.stroke_width(2)));
    }
    if let Some(h) = horizon {
        let mut first = true;
        for seg in &h.segments {
            let s = chart
                .draw_series(DashedLineSeries::new(bezier_points(seg), 5, 4, BLACK.stroke_width(1)))
                .map_err(draw_err)?;
            if first {
                s.label("planned, not yet flown").legend(|(x, y)| legend_line(x, y, 5, 4, BLACK.stroke_width(1)));
                first = false;
            }
        }
        if let Some(last) = flown.last() {
            chart.draw_series(std::iter::once(Circle::new(*last, 4, BLACK.filled()))).map_err(draw_err)?;
        }
    }
    let s0 = km(scenario.start.position_m);
    chart
        .draw_series(std::iter::once(TriangleMarker::new(s0, 7, RGBColor(31, 119, 180).filled())))
        .map_err(draw_err)?
        .label("start")
        .legend(|(x, y)| TriangleMarker::new((x + 9, y), 6, RGBColor(31, 119, 180).filled()));
    let route: Vec<(f64, f64)> = result.route_km.iter().map(|p| (p[0], p[1])).collect();
    draw_threat_labels(&mut chart, scenario, &[flown, route])?;
    if let (Some(b), true) = (bands, legend) {
        layers::draw_height_legend(&chart, b)?;
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    scenario: &Scenario,
    result: &PlanResult,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_err)?;
    let m = &result.metrics;
    let status = if result.reached_goal { "reached" } else { "not reached" };
    let title = format!(
        "{} — {}: {status}, L = {:.1} km, E = {:.2} km, C = {:.1}",
        result.scenario, result.method, m.length_km, m.exposure_km, m.cost
    );
    // a 3-D result: the vertical profile under the plan view
    let profile = Profile::new(scenario, result);
    let (_, h) = root.dim_in_pixel();
    let (root, below) = match &profile {
        Some(_) => {
            let (plan, rest) = root.split_vertically(h.saturating_sub(PROFILE_PX));
            (plan, Some(rest))
        }
        None => (root, None),
    };
    let mut marks = Vec::new();
    if result.threat_tracks.is_empty() || result.horizons.is_empty() {
        panel(&root, scenario, result, &title, None, true)?;
    } else {
        let (top, rest) = root.split_vertically(36);
        top.titled(&title, ("sans-serif", 20)).map_err(draw_err)?;
        let panels = rest.split_evenly((2, 3));
        let n = result.horizons.len();
        for (k, area) in panels.iter().enumerate() {
            let idx = if n <= 6 { k.min(n - 1) } else { (k * (n - 1)) / 5 };
            let t = result.horizons[idx].t_s;
            let letter = (b'a' + k as u8) as char;
            panel(area, scenario, result, &format!("({letter}) t = {t:.0} s"), Some(t), k == 0)?;
            marks.push((t, format!("({letter})")));
        }
    }
    if let (Some(p), Some(area)) = (&profile, below) {
        profile_panel::profile_panel(&area, scenario, p, &marks)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// Height of the vertical profile panel under a 3-D plan view, px.
const PROFILE_PX: u32 = 320;

/// Draws `result` over `scenario` into `path` (`.svg` or `.png`).
///
/// # Errors
/// [`PlotError::Format`] for other extensions, [`PlotError::Draw`] when drawing fails.
pub fn plot(scenario: &Scenario, result: &PlanResult, path: &Path) -> Result<(), PlotError> {
    register_font();
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let ((x0, x1), (y0, y1)) = extent(scenario, &[result]);
    let aspect = ((y1 - y0) / (x1 - x0)).clamp(0.3, 3.0);
    let multi = !(result.threat_tracks.is_empty() || result.horizons.is_empty());
    let mut size =
        if multi { (1500u32, (36.0 + 2.0 * 500.0 * aspect) as u32) } else { (900u32, (60.0 + 840.0 * aspect) as u32) };
    if scenario.plans_altitude() && result.samples.len() >= 2 {
        size.1 += PROFILE_PX;
    }
    match ext.as_deref() {
        Some("svg") => draw(SVGBackend::new(path, size).into_drawing_area(), scenario, result),
        Some("png") => draw(crate::report::png::Backend::new(path, size).into_drawing_area(), scenario, result),
        _ => Err(PlotError::Format(path.display().to_string())),
    }
}

/// Line style of each method in comparison plots: colour, dash and gap length (px; a gap of
/// 0 draws a solid line).
fn method_style(method: &str) -> (RGBColor, u32, u32) {
    match method {
        "through-out" => (RGBColor(0, 0, 0), 0, 0),
        "cross-gaps" => (RGBColor(31, 119, 180), 12, 6),
        "detour" => (RGBColor(230, 110, 0), 4, 5),
        _ => (RGBColor(148, 103, 189), 8, 3),
    }
}

/// One comparison panel: the scene, moving threats' tracks, and every result's path in its
/// own style; a path that stops short of the arrival circle ends in a cross.
fn compare_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scenario: &Scenario,
    results: &[PlanResult],
) -> Result<(), PlotError> {
    let refs: Vec<&PlanResult> = results.iter().collect();
    let ((mut x0, mut x1), (mut y0, mut y1)) = extent(scenario, &refs);
    // the same km per pixel on both axes, so that circles stay round: widen the view along
    // the axis it is short on (the plotting area is the panel less margins, labels, caption)
    let (w, h) = area.dim_in_pixel();
    let plot_w = f64::from(w.saturating_sub(2 * 12 + 44).max(1));
    let plot_h = f64::from(h.saturating_sub(2 * 12 + 36 + 30).max(1));
    let (span_x, span_y) = (x1 - x0, y1 - y0);
    if span_y / span_x < plot_h / plot_w {
        let grow = 0.5 * (span_x * plot_h / plot_w - span_y);
        (y0, y1) = (y0 - grow, y1 + grow);
    } else {
        let grow = 0.5 * (span_y * plot_w / plot_h - span_x);
        (x0, x1) = (x0 - grow, x1 + grow);
    }
    let caption = format!("{}: the methods compared", scenario.name);
    let (mut chart, bands) = scene_chart(area, scenario, &caption, (x0, x1), (y0, y1), None)?;
    // moving threats: their tracks (the same in every run), where they start
    if let Some(r) = results.first() {
        let mover = RGBColor(214, 39, 40);
        for (i, tr) in r.threat_tracks.iter().enumerate() {
            let trail: Vec<(f64, f64)> = tr.samples.iter().map(|s| (s.x_km, s.y_km)).collect();
            chart
                .draw_series(std::iter::once(PathElement::new(trail, mover.mix(0.35).stroke_width(1))))
                .map_err(draw_err)?;
            let now = track_at(&tr.samples, 0.0);
            let drawn = chart
                .draw_series(std::iter::once(PathElement::new(circle_km(now, tr.radius_km), mover.stroke_width(2))))
                .map_err(draw_err)?;
            if i == 0 {
                drawn
                    .label("moving threat at the start, and its track")
                    .legend(move |(x, y)| legend_line(x, y, 0, 0, mover.stroke_width(2)));
            }
        }
    }
    let mut first_stop = true;
    let paths: Vec<Vec<(f64, f64)>> =
        results.iter().map(|r| r.samples.iter().map(|s| (s.x_km, s.y_km)).collect()).collect();
    for r in results {
        let (color, dash, gap) = method_style(r.method.name());
        let style = color.stroke_width(2);
        let path: Vec<(f64, f64)> = r.samples.iter().map(|s| (s.x_km, s.y_km)).collect();
        let label = format!(
            "{}: {}, L = {:.1} km, E = {:.2} km, C = {:.1}",
            r.method,
            if r.reached_goal { "reached" } else { "not reached" },
            r.metrics.length_km,
            r.metrics.exposure_km,
            r.metrics.cost
        );
        let drawn = if gap == 0 {
            chart.draw_series(std::iter::once(PathElement::new(path.clone(), style))).map_err(draw_err)?
        } else {
            chart.draw_series(DashedLineSeries::new(path.clone(), dash, gap, style)).map_err(draw_err)?
        };
        drawn.label(label).legend(move |(x, y)| legend_line(x, y, dash, gap, color.stroke_width(2)));
        if !r.reached_goal {
            if let Some(end) = path.last() {
                let s =
                    chart.draw_series(std::iter::once(Cross::new(*end, 7, color.stroke_width(3)))).map_err(draw_err)?;
                if first_stop {
                    s.label("stops: closest safe approach")
                        .legend(|(x, y)| Cross::new((x + 9, y), 5, BLACK.stroke_width(2)));
                    first_stop = false;
                }
            }
        }
    }
    let s0 = km(scenario.start.position_m);
    chart
        .draw_series(std::iter::once(TriangleMarker::new(s0, 7, RGBColor(31, 119, 180).filled())))
        .map_err(draw_err)?
        .label("start")
        .legend(|(x, y)| TriangleMarker::new((x + 9, y), 6, RGBColor(31, 119, 180).filled()));
    draw_threat_labels(&mut chart, scenario, &paths)?;
    if let Some(b) = bands {
        layers::draw_height_legend(&chart, b)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 12))
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

fn draw_compare<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    scenes: &[(&Scenario, &[PlanResult])],
    cols: usize,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_err)?;
    let rows = scenes.len().div_ceil(cols);
    let panels = root.split_evenly((rows, cols));
    for (area, (scenario, results)) in panels.iter().zip(scenes) {
        if scenario.plans_altitude() && results.iter().any(|r| r.samples.len() >= 2) {
            // the plan view over a profile strip with every method's altitude
            let (_, h) = area.dim_in_pixel();
            let (plan, strip) = area.split_vertically((f64::from(h) * 0.7) as u32);
            compare_panel(&plan, scenario, results)?;
            profile_panel::compare_profile(&strip, scenario, results)?;
        } else {
            compare_panel(area, scenario, results)?;
        }
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// Draws the paths of several methods over each scenario into `path` (`.svg` or `.png`), one
/// panel per scenario, two panels a row.
///
/// # Errors
/// [`PlotError::Format`] for other extensions, [`PlotError::Draw`] when drawing fails.
pub fn plot_compare(scenes: &[(&Scenario, &[PlanResult])], path: &Path) -> Result<(), PlotError> {
    register_font();
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let cols = scenes.len().clamp(1, 2);
    let rows = scenes.len().div_ceil(cols).max(1);
    let size = (900 * cols as u32, 900 * rows as u32);
    match ext.as_deref() {
        Some("svg") => draw_compare(SVGBackend::new(path, size).into_drawing_area(), scenes, cols),
        Some("png") => draw_compare(crate::report::png::Backend::new(path, size).into_drawing_area(), scenes, cols),
        _ => Err(PlotError::Format(path.display().to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn graticule_steps_give_a_few_lines_and_labels_write_them_exactly() {
        assert_eq!(graticule_step_deg(1.2), 0.2);
        assert_eq!(graticule_step_deg(1.4), 0.25);
        assert_eq!(graticule_step_deg(3.0), 0.5);
        assert_eq!(graticule_step_deg(0.04), 0.01);
        assert_eq!(graticule_step_deg(100.0), 30.0);
        for span in [0.003, 0.05, 0.7, 2.0, 40.0] {
            let step = graticule_step_deg(span);
            assert!(span / step <= 6.0 && span / step > 1.0, "span {span}: step {step}");
        }
        assert_eq!(degree_label(57.5, 0.5, 'N', 'S'), "57.5°N");
        assert_eq!(degree_label(-4.25, 0.25, 'E', 'W'), "4.25°W");
        assert_eq!(degree_label(12.0, 1.0, 'E', 'W'), "12°E");
        assert_eq!(degree_label(-33.86, 0.02, 'N', 'S'), "33.86°S");
    }
}
