//! The vertical profile panel under a 3-D plan view, and its counterpart in comparison plots
//! (see [`crate::report::profile`] for what is measured).
//!
//! Drawn, bottom to top: the footprints of the static threats the path passes over, under
//! or through, as bands from each threat's floor to its ceiling (cut at the panel's edges;
//! a whole-column threat fills the height, lighter); the ground under the path (filled);
//! the clearance line, the vehicle's `min_clearance_m` above the ground (dashed); the
//! vehicle's ceiling (dashed, where it is in view); the flown altitude (black), drawn in a
//! radar's colour where that radar sees the UAV (the result's crossings of it); and marks
//! at given times (the moments of a six-panel plot).

use super::layers::{radar_color, radars};
use super::{PlotError, draw_err, legend_line, method_style};
use crate::report::profile::Profile;
use crate::report::result::PlanResult;
use crate::scenario::Scenario;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Fill and edge of a threat's band, as its footprint in the plan view.
const THREAT_FILL: RGBColor = RGBColor(214, 39, 40);
/// The ground's fill and line.
const GROUND_FILL: RGBColor = RGBColor(196, 170, 130);
const GROUND_LINE: RGBColor = RGBColor(110, 80, 50);
/// The clearance line.
const CLEARANCE: RGBColor = RGBColor(200, 110, 30);

/// The ground as closed polygons down to `floor_m`, one per stretch where it is known.
fn ground_polygons(p: &Profile, floor_m: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    for (x, g) in p.along_km.iter().zip(&p.ground_m) {
        if g.is_finite() {
            run.push((*x, *g));
        } else if run.len() > 1 {
            out.push(std::mem::take(&mut run));
        } else {
            run.clear();
        }
    }
    if run.len() > 1 {
        out.push(run);
    }
    out.into_iter()
        .map(|mut r| {
            let (first, last) = (r[0].0, r[r.len() - 1].0);
            r.push((last, floor_m));
            r.push((first, floor_m));
            r
        })
        .collect()
}

/// The corner of the panel whose box (two fifths of the width, a third of the height)
/// covers the fewest points of the profiles' lines, where their legend goes.
fn quiet_corner(profiles: &[&Profile], (lo, hi): (f64, f64), len: f64) -> SeriesLabelPosition {
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let count = |right: bool, upper: bool| {
        let (x0, x1) = if right { (0.6 * len, len) } else { (0.0, 0.4 * len) };
        let (y0, y1) = if upper { (hi - (hi - lo) / 3.0, hi) } else { (lo, lo + (hi - lo) / 3.0) };
        let inside = |x: f64, y: f64| x >= x0 && x <= x1 && y >= y0 && y <= y1;
        profiles
            .iter()
            .map(|p| {
                (0..p.along_km.len())
                    .filter(|&k| inside(p.along_km[k], p.altitude_m[k]) || inside(p.along_km[k], p.ground_m[k]))
                    .count()
            })
            .sum::<usize>()
    };
    // the first corner with the fewest: upper right when all are free
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, right, upper) in corners {
        let n = count(right, upper);
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}

/// Draws the profile `p` of `result` over `scenario` on `area`, with vertical marks at the
/// times `marks` (`(t_s, label)`).
pub(super) fn profile_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scenario: &Scenario,
    p: &Profile,
    marks: &[(f64, String)],
) -> Result<(), PlotError> {
    let (lo, hi) = p.view_m();
    let len = p.length_km().max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .caption("vertical profile along the flown path", ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(34)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..len, lo..hi)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("distance flown (km)")
        .y_desc("altitude (m AMSL)")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .light_line_style(RGBColor(242, 242, 242))
        .draw()
        .map_err(draw_err)?;
    // footprints passed over, under or through: the threat's floor to its ceiling
    let mut first = [true, true];
    for pass in &p.passes {
        let column = pass.floor_m == f64::NEG_INFINITY && pass.ceiling_m == f64::INFINITY;
        let (b, t) = (pass.floor_m.max(lo), pass.ceiling_m.min(hi));
        if b >= t {
            continue;
        }
        let fill = THREAT_FILL.mix(if column { 0.1 } else { 0.22 });
        let drawn = chart
            .draw_series(std::iter::once(Rectangle::new([(pass.from_km, b), (pass.to_km, t)], fill.filled())))
            .map_err(draw_err)?;
        let k = usize::from(!column);
        if first[k] {
            first[k] = false;
            let label = if column { "threat footprint (whole column)" } else { "threat: floor to ceiling" };
            drawn.label(label).legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], fill.filled()));
        }
        // the floor and the ceiling as lines where they are in view
        for edge in [pass.floor_m, pass.ceiling_m] {
            if edge > lo && edge < hi {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(pass.from_km, edge), (pass.to_km, edge)],
                        THREAT_FILL.stroke_width(1),
                    )))
                    .map_err(draw_err)?;
            }
        }
        let mid = 0.5 * (pass.from_km + pass.to_km);
        let label_y = t - 0.04 * (hi - lo);
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{}", pass.threat),
                (mid, label_y),
                ("sans-serif", 12).into_font().color(&RGBColor(150, 25, 25)),
            )))
            .map_err(draw_err)?;
    }
    // the ground, and the clearance above it
    if p.has_ground() {
        for (k, ring) in ground_polygons(p, lo).into_iter().enumerate() {
            let line: Vec<(f64, f64)> = ring[..ring.len() - 2].to_vec();
            chart.draw_series(std::iter::once(Polygon::new(ring, GROUND_FILL.mix(0.55).filled()))).map_err(draw_err)?;
            let drawn = chart
                .draw_series(std::iter::once(PathElement::new(line, GROUND_LINE.stroke_width(1))))
                .map_err(draw_err)?;
            if k == 0 {
                drawn
                    .label("ground (DEM)")
                    .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], GROUND_FILL.mix(0.7).filled()));
            }
        }
        let clear: Vec<(f64, f64)> = p
            .along_km
            .iter()
            .zip(&p.ground_m)
            .filter(|(_, g)| g.is_finite())
            .map(|(x, g)| (*x, g + p.clearance_m))
            .collect();
        chart
            .draw_series(DashedLineSeries::new(clear, 5, 4, CLEARANCE.stroke_width(1)))
            .map_err(draw_err)?
            .label(format!("clearance ({:.0} m above the ground)", p.clearance_m))
            .legend(|(x, y)| legend_line(x, y, 5, 4, CLEARANCE.stroke_width(1)));
    }
    if p.ceiling_m > lo && p.ceiling_m < hi {
        let grey = RGBColor(110, 110, 110);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(0.0, p.ceiling_m), (len, p.ceiling_m)],
                8,
                5,
                grey.stroke_width(1),
            ))
            .map_err(draw_err)?
            .label(format!("vehicle ceiling ({:.0} m)", p.ceiling_m))
            .legend(move |(x, y)| legend_line(x, y, 8, 5, grey.stroke_width(1)));
    }
    let flown: Vec<(f64, f64)> = p.along_km.iter().copied().zip(p.altitude_m.iter().copied()).collect();
    chart
        .draw_series(std::iter::once(PathElement::new(flown.clone(), BLACK.stroke_width(2))))
        .map_err(draw_err)?
        .label("flown altitude")
        .legend(|(x, y)| legend_line(x, y, 0, 0, BLACK.stroke_width(2)));
    // where each radar sees the UAV
    let order = radars(scenario);
    let mut labelled = Vec::new();
    for e in &p.exposed {
        let k = order.iter().position(|r| r.0 == e.threat).unwrap_or(0);
        let color = radar_color(k);
        let seen: Vec<(f64, f64)> = flown.iter().copied().filter(|q| q.0 >= e.from_km && q.0 <= e.to_km).collect();
        let drawn =
            chart.draw_series(std::iter::once(PathElement::new(seen, color.stroke_width(5)))).map_err(draw_err)?;
        if !labelled.contains(&e.threat) {
            labelled.push(e.threat);
            drawn
                .label(format!("seen by radar {} (line of sight)", e.threat))
                .legend(move |(x, y)| legend_line(x, y, 0, 0, color.stroke_width(5)));
        }
    }
    // the moments of the plan views above
    for (t, label) in marks {
        let k = p.t_s.partition_point(|v| v < t).min(p.along_km.len() - 1);
        let x = p.along_km[k];
        chart
            .draw_series(DashedLineSeries::new(vec![(x, lo), (x, hi)], 3, 3, RGBColor(60, 60, 60).stroke_width(1)))
            .map_err(draw_err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (x + 0.005 * len, hi - 0.02 * (hi - lo)),
                ("sans-serif", 12).into_font(),
            )))
            .map_err(draw_err)?;
    }
    chart
        .configure_series_labels()
        .position(quiet_corner(&[p], (lo, hi), len))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 11))
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

/// The comparison's profile strip: every result's flown altitude in its method's style, with
/// the ground under each (thin, in the method's colour) and the clearance under the first.
pub(super) fn compare_profile<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scenario: &Scenario,
    results: &[PlanResult],
) -> Result<(), PlotError> {
    let profiles: Vec<(&PlanResult, Profile)> =
        results.iter().filter_map(|r| Profile::new(scenario, r).map(|p| (r, p))).collect();
    let Some((_, first)) = profiles.first() else { return Ok(()) };
    let (mut lo, mut hi) = first.view_m();
    let mut len: f64 = 1e-3;
    for (_, p) in &profiles {
        let (a, b) = p.view_m();
        lo = lo.min(a);
        hi = hi.max(b);
        len = len.max(p.length_km());
    }
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..len, lo..hi)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("distance flown (km)")
        .y_desc("altitude (m AMSL)")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .light_line_style(RGBColor(242, 242, 242))
        .draw()
        .map_err(draw_err)?;
    if first.has_ground() {
        for ring in ground_polygons(first, lo) {
            chart.draw_series(std::iter::once(Polygon::new(ring, GROUND_FILL.mix(0.45).filled()))).map_err(draw_err)?;
        }
    }
    for (k, (r, p)) in profiles.iter().enumerate() {
        let (color, dash, gap) = method_style(r.method.name());
        if k > 0 && p.has_ground() {
            let ground: Vec<(f64, f64)> =
                p.along_km.iter().zip(&p.ground_m).filter(|(_, g)| g.is_finite()).map(|(x, g)| (*x, *g)).collect();
            chart
                .draw_series(std::iter::once(PathElement::new(ground, color.mix(0.5).stroke_width(1))))
                .map_err(draw_err)?;
        }
        let flown: Vec<(f64, f64)> = p.along_km.iter().copied().zip(p.altitude_m.iter().copied()).collect();
        let style = color.stroke_width(2);
        let drawn = if gap == 0 {
            chart.draw_series(std::iter::once(PathElement::new(flown, style))).map_err(draw_err)?
        } else {
            chart.draw_series(DashedLineSeries::new(flown, dash, gap, style)).map_err(draw_err)?
        };
        let least = r.metrics.min_clearance_m.map_or_else(String::new, |c| format!(", ≥ {c:.0} m above the ground"));
        drawn
            .label(format!("{}: {:.0}–{:.0} m{least}", r.method, lo_of(p), hi_of(p)))
            .legend(move |(x, y)| legend_line(x, y, dash, gap, color.stroke_width(2)));
    }
    if first.has_ground() {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(draw_err)?
            .label(format!("ground under the {} path (the others': thin lines)", profiles[0].0.method))
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], GROUND_FILL.mix(0.6).filled()));
    }
    let all: Vec<&Profile> = profiles.iter().map(|(_, p)| p).collect();
    chart
        .configure_series_labels()
        .position(quiet_corner(&all, (lo, hi), len))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 11))
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

fn lo_of(p: &Profile) -> f64 {
    p.altitude_m.iter().copied().fold(f64::INFINITY, f64::min)
}

fn hi_of(p: &Profile) -> f64 {
    p.altitude_m.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}
