//! The plan view's layers in three dimensions: the terrain (filled height bands, lightly
//! hill-shaded, with a height legend), where each radar sees the UAV, and the radars' sites
//! and ranges.
//!
//! # The terrain
//! The DEM is read on a grid of about [`TERRAIN_CELL_PX`] pixels (`Terrain::ground_grid`) and
//! drawn in bands of a round height step (the legend gives them), pale green low to pale
//! grey high, each cell lightened or darkened in four steps by a hillshade lit from the
//! north-west at 45°. Runs of cells of one colour along a row are drawn as one rectangle,
//! so an SVG holds a few thousand rectangles, not one a cell. The colours stay light so that
//! threats, paths and labels drawn over them keep their contrast.
//!
//! # What a radar sees
//! For each radar, the plan view is shaded where the radar would see the UAV **at the
//! altitude it flew nearest there**: at each cell of about [`SIGHT_CELL_PX`] pixels within
//! the radar's range, the altitude of the flown path's point nearest to the cell in the
//! plane (raised to the vehicle's clearance above the ground where the ground there is
//! higher: no UAV flies underground), tested by the radar's exact line of sight
//! (`Radar::visibility`, the model the metrics and `verify` use). Along the path this is
//! where the radar sees it; off the path it says what the radar would see of the UAV flying
//! there at the same altitude, which is how a masking valley or a shadowing ridge shows. The
//! legend says so.

use super::{Chart, PlotError, draw_err, legend_line};
use crate::geometry::{Aabb, Vec2};
use crate::report::result::PlanResult;
use crate::scenario::{Scenario, ThreatSpec};
use crate::terrain::Terrain;
use crate::threat::Visibility;
use plotters::prelude::*;

/// Size of a terrain cell on the plot, px.
pub const TERRAIN_CELL_PX: f64 = 3.0;
/// Size of a cell of the radars' sight shading, px.
pub const SIGHT_CELL_PX: f64 = 6.0;
/// Most path points searched for the altitude flown nearest a cell.
const NEAREST_POINTS_MAX: usize = 1_500;

/// Colours of the height bands, low to high, before the hillshade (light, so that what is
/// drawn over them keeps its contrast).
const PALETTE: [(f64, (u8, u8, u8)); 5] = [
    (0.0, (206, 230, 196)),
    (0.3, (232, 238, 198)),
    (0.55, (242, 228, 196)),
    (0.8, (228, 212, 192)),
    (1.0, (244, 244, 244)),
];

/// Colour of radar `k` (in the order the scenario lists radars).
pub(super) fn radar_color(k: usize) -> RGBColor {
    const COLORS: [RGBColor; 4] =
        [RGBColor(140, 50, 220), RGBColor(0, 150, 160), RGBColor(200, 90, 160), RGBColor(90, 110, 200)];
    COLORS[k % COLORS.len()]
}

/// The height bands drawn: the first band's bottom, the step and the number of bands, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Bands {
    pub base_m: f64,
    pub step_m: f64,
    pub count: usize,
}

impl Bands {
    /// Round bands over heights from `lo_m` to `hi_m`: the smallest of 1-2-2.5-5 steps giving
    /// at most twelve.
    fn over(lo_m: f64, hi_m: f64) -> Self {
        const STEPS: [f64; 12] = [5.0, 10.0, 20.0, 25.0, 50.0, 100.0, 200.0, 250.0, 500.0, 1_000.0, 2_000.0, 5_000.0];
        let span = (hi_m - lo_m).max(1.0);
        let step_m = STEPS.into_iter().find(|s| span / s <= 12.0).unwrap_or(10_000.0);
        let base_m = (lo_m / step_m).floor() * step_m;
        let count = (((hi_m - base_m) / step_m).ceil() as usize).max(1);
        Self { base_m, step_m, count }
    }

    /// The band of height `h_m`.
    fn band(&self, h_m: f64) -> usize {
        (((h_m - self.base_m) / self.step_m).floor().max(0.0) as usize).min(self.count - 1)
    }

    /// Colour of band `k`.
    fn color(&self, k: usize) -> (u8, u8, u8) {
        let f = if self.count > 1 { k as f64 / (self.count - 1) as f64 } else { 0.0 };
        let i = PALETTE.iter().rposition(|s| s.0 <= f).unwrap_or(0).min(PALETTE.len() - 2);
        let ((f0, c0), (f1, c1)) = (PALETTE[i], PALETTE[i + 1]);
        let t = ((f - f0) / (f1 - f0)).clamp(0.0, 1.0);
        let mix = |a: u8, b: u8| (f64::from(a) + t * (f64::from(b) - f64::from(a))).round() as u8;
        (mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
    }
}

/// One of four hillshade steps for the ground's gradient `(gx, gy)` (m per m), lit from the
/// north-west at 45°: the factor a colour is scaled by.
fn shade(gx: f64, gy: f64) -> f64 {
    // unit vector towards the light: azimuth 315° (north-west), elevation 45°
    let (lx, ly, lz) = (-0.5, 0.5, std::f64::consts::FRAC_1_SQRT_2);
    let n = (gx * gx + gy * gy + 1.0).sqrt();
    let lit = (-gx * lx - gy * ly + lz) / n / lz;
    match lit {
        l if l < 0.8 => 0.86,
        l if l < 0.95 => 0.94,
        l if l > 1.05 => 1.04,
        _ => 1.0,
    }
}

/// Draws runs of equal keys along each row of a grid of `nx` × `ny` cells (`key(i, j)`, `None`
/// for none) whose cell `(i, j)` spans `rect(i, j)` in km, each run one rectangle of
/// `color(key)`.
fn draw_runs<DB: DrawingBackend, K: PartialEq + Copy>(
    chart: &mut Chart<'_, DB>,
    (nx, ny): (usize, usize),
    key: impl Fn(usize, usize) -> Option<K>,
    rect: impl Fn(usize, usize) -> ((f64, f64), (f64, f64)),
    color: impl Fn(K) -> ShapeStyle,
) -> Result<(), PlotError> {
    let mut rects = Vec::new();
    for j in 0..ny {
        let mut i = 0;
        while i < nx {
            let Some(k) = key(i, j) else {
                i += 1;
                continue;
            };
            let mut end = i + 1;
            while end < nx && key(end, j) == Some(k) {
                end += 1;
            }
            let (a, _) = rect(i, j);
            let (_, b) = rect(end - 1, j);
            rects.push(Rectangle::new([a, b], color(k)));
            i = end;
        }
    }
    chart.draw_series(rects).map_err(draw_err)?;
    Ok(())
}

/// Draws `terrain` over the chart's view `x` × `y` (km) and returns the bands it used
/// (`None` where the DEM covers none of the view).
pub(super) fn draw_terrain<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    terrain: &Terrain,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<Option<Bands>, PlotError> {
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let cols = (f64::from(w) / TERRAIN_CELL_PX).max(8.0);
    let rows = (f64::from(h) / TERRAIN_CELL_PX).max(8.0);
    let step_m = (1000.0 * (x.1 - x.0) / cols).max(1000.0 * (y.1 - y.0) / rows);
    let region = Aabb::from_corners(Vec2::new(x.0 * 1000.0, y.0 * 1000.0), Vec2::new(x.1 * 1000.0, y.1 * 1000.0));
    let grid = terrain.ground_grid(&region, step_m);
    let (nx, ny) = grid.dimensions();
    let known =
        (0..ny).flat_map(|j| (0..nx).map(move |i| (i, j))).map(|(i, j)| grid.at(i, j)).filter(|v| v.is_finite());
    let (lo, hi) = known.fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| (a.0.min(v), a.1.max(v)));
    if !lo.is_finite() {
        return Ok(None);
    }
    let bands = Bands::over(lo, hi);
    let gradient = |i: usize, j: usize| {
        let at = |a: usize, b: usize| grid.at(a.min(nx - 1), b.min(ny - 1));
        let (i0, i1, j0, j1) = (i.saturating_sub(1), i + 1, j.saturating_sub(1), j + 1);
        let gx = (at(i1, j) - at(i0, j)) / (step_m * (i1.min(nx - 1) - i0).max(1) as f64);
        let gy = (at(i, j1) - at(i, j0)) / (step_m * (j1.min(ny - 1) - j0).max(1) as f64);
        if gx.is_finite() && gy.is_finite() { (gx, gy) } else { (0.0, 0.0) }
    };
    let key = |i: usize, j: usize| {
        let v = grid.at(i, j);
        v.is_finite().then(|| {
            let (gx, gy) = gradient(i, j);
            (bands.band(v), (shade(gx, gy) * 100.0).round() as u32)
        })
    };
    let half_km = 0.5 * step_m / 1000.0;
    let clamp = |p: (f64, f64)| (p.0.clamp(x.0, x.1), p.1.clamp(y.0, y.1));
    let rect = |i: usize, j: usize| {
        let c = grid.node_m(i, j) / 1000.0;
        (clamp((c.x - half_km, c.y + half_km)), clamp((c.x + half_km, c.y - half_km)))
    };
    draw_runs(chart, (nx, ny), key, rect, |(band, s): (usize, u32)| {
        let (r, g, b) = bands.color(band);
        let f = f64::from(s) / 100.0;
        let c = |v: u8| (f64::from(v) * f).round().clamp(0.0, 255.0) as u8;
        RGBColor(c(r), c(g), c(b)).filled()
    })?;
    Ok(Some(bands))
}

/// The height legend of the terrain `bands`: a colour bar with its heights, at the lower
/// right of the chart's plotting area.
pub(super) fn draw_height_legend<DB: DrawingBackend>(chart: &Chart<'_, DB>, bands: Bands) -> Result<(), PlotError> {
    let area = chart.plotting_area().strip_coord_spec();
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let cell = (((h as f64) * 0.4 / bands.count as f64).floor() as i32).clamp(6, 16);
    let bar_h = cell * bands.count as i32;
    let (x0, y1) = (w - 62, h - 12);
    let y0 = y1 - bar_h;
    let font = ("sans-serif", 11).into_font();
    area.draw(&Rectangle::new([(x0 - 8, y0 - 22), (w - 4, y1 + 8)], WHITE.mix(0.85).filled())).map_err(draw_err)?;
    area.draw(&Text::new("ground (m)", (x0 - 4, y0 - 18), font.clone())).map_err(draw_err)?;
    // label every band edge, or every other one when the bands are thin
    let every = if cell < 12 { 2 } else { 1 };
    for k in 0..bands.count {
        let (r, g, b) = bands.color(k);
        let top = y1 - (k as i32 + 1) * cell;
        area.draw(&Rectangle::new([(x0, top), (x0 + 14, top + cell)], RGBColor(r, g, b).filled())).map_err(draw_err)?;
        if k % every == 0 {
            let v = bands.base_m + k as f64 * bands.step_m;
            area.draw(&Text::new(format!("{v:.0}"), (x0 + 18, top + cell - 6), font.clone())).map_err(draw_err)?;
        }
    }
    let top_v = bands.base_m + bands.count as f64 * bands.step_m;
    area.draw(&Text::new(format!("{top_v:.0}"), (x0 + 18, y0 - 6), font)).map_err(draw_err)?;
    area.draw(&Rectangle::new([(x0, y0), (x0 + 14, y1)], RGBColor(120, 120, 120).stroke_width(1))).map_err(draw_err)?;
    Ok(())
}

/// The radars of `scenario` with their ids, in order.
pub(super) fn radars(scenario: &Scenario) -> Vec<(usize, crate::threat::Radar)> {
    scenario
        .threats
        .iter()
        .enumerate()
        .filter_map(|(id, t)| match t {
            ThreatSpec::Radar { radar, .. } => Some((id, *radar)),
            _ => None,
        })
        .collect()
}

/// Shades, for each radar, where it sees the UAV at the altitude flown nearest (module docs)
/// over the view `x` × `y` (km).
pub(super) fn draw_radar_sight<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    scenario: &Scenario,
    result: &PlanResult,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<(), PlotError> {
    let radars = radars(scenario);
    if radars.is_empty() || result.samples.is_empty() {
        return Ok(());
    }
    let start_z = scenario.start_altitude_m();
    let every = result.samples.len().div_ceil(NEAREST_POINTS_MAX).max(1);
    let path: Vec<(Vec2, f64)> = result
        .samples
        .iter()
        .step_by(every)
        .map(|s| (Vec2::new(s.x_km * 1000.0, s.y_km * 1000.0), s.altitude_m.unwrap_or(start_z)))
        .collect();
    let nearest_z = |p: Vec2| {
        path.iter().min_by(|a, b| a.0.distance_squared(p).total_cmp(&b.0.distance_squared(p))).map_or(start_z, |n| n.1)
    };
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let step_km = ((x.1 - x.0) / (f64::from(w) / SIGHT_CELL_PX)).max((y.1 - y.0) / (f64::from(h) / SIGHT_CELL_PX));
    let nx = ((x.1 - x.0) / step_km).ceil() as usize;
    let ny = ((y.1 - y.0) / step_km).ceil() as usize;
    let terrain = scenario.terrain.as_ref();
    let sight_step = crate::sim::metrics::vertical::sight_step_m(terrain);
    let clearance = scenario.vertical.min_clearance_m;
    let centre = |i: usize, j: usize| (x.0 + (i as f64 + 0.5) * step_km, y.1 - (j as f64 + 0.5) * step_km);
    for (k, (id, radar)) in radars.iter().enumerate() {
        // one plane-to-pixel map for every cell's line of sight
        let region = crate::geometry::Aabb::from_corners(
            Vec2::new(x.0 * 1000.0, y.0 * 1000.0),
            Vec2::new(x.1 * 1000.0, y.1 * 1000.0),
        )
        .including(radar.center_m());
        let map = terrain.map(|t| t.plane_map(&region));
        let mut seen = vec![false; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let (cx, cy) = centre(i, j);
                let p = Vec2::new(cx * 1000.0, cy * 1000.0);
                if p.distance(radar.center_m()) <= radar.range_m() {
                    let lowest = terrain.and_then(|t| t.height_m(p)).map_or(f64::NEG_INFINITY, |g| g + clearance);
                    let z = nearest_z(p).max(lowest);
                    seen[j * nx + i] =
                        radar.visibility_above(p, z, terrain, map.as_ref(), sight_step, f64::NEG_INFINITY)
                            == Visibility::Seen;
                }
            }
        }
        let color = radar_color(k);
        let half = 0.5 * step_km;
        let clamp = |p: (f64, f64)| (p.0.clamp(x.0, x.1), p.1.clamp(y.0, y.1));
        draw_runs(
            chart,
            (nx, ny),
            |i, j| seen[j * nx + i].then_some(()),
            |i, j| {
                let (cx, cy) = centre(i, j);
                (clamp((cx - half, cy + half)), clamp((cx + half, cy - half)))
            },
            |()| color.mix(0.28).filled(),
        )?;
        // the legend entry, from an empty series
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(draw_err)?
            .label(format!("radar {id} would see the UAV here, at the altitude flown nearest"))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], color.mix(0.35).filled()));
    }
    Ok(())
}

/// Each radar's site (a filled square with its id) and range (dashed).
pub(super) fn draw_radar_sites<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    scenario: &Scenario,
) -> Result<(), PlotError> {
    for (k, (id, radar)) in radars(scenario).into_iter().enumerate() {
        let color = radar_color(k);
        let c = (radar.center_m().x / 1000.0, radar.center_m().y / 1000.0);
        let r = radar.range_m() / 1000.0;
        let ring: Vec<(f64, f64)> = (0..=180)
            .map(|a| {
                let t = std::f64::consts::TAU * f64::from(a) / 180.0;
                (c.0 + r * t.cos(), c.1 + r * t.sin())
            })
            .collect();
        let drawn = chart.draw_series(DashedLineSeries::new(ring, 6, 4, color.stroke_width(1))).map_err(draw_err)?;
        if k == 0 {
            drawn.label("radar site and range").legend(move |(x, y)| legend_line(x, y, 6, 4, color.stroke_width(1)));
        }
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(c)
                    + Rectangle::new([(-5, -5), (5, 5)], color.filled())
                    + Rectangle::new([(-5, -5), (5, 5)], BLACK.stroke_width(1))
                    + Text::new(format!("{id}"), (8, -6), ("sans-serif", 14).into_font().color(&color)),
            ))
            .map_err(draw_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_are_round_and_cover_the_heights() {
        let b = Bands::over(412.0, 2_588.0);
        assert_eq!((b.step_m, b.base_m), (200.0, 400.0));
        assert!(b.base_m + b.count as f64 * b.step_m >= 2_588.0 && b.count <= 12);
        assert_eq!(b.band(412.0), 0);
        assert_eq!(b.band(2_588.0), b.count - 1);
        let flat = Bands::over(250.0, 250.0);
        assert!(flat.count >= 1 && flat.band(250.0) < flat.count);
        // low is green, high is pale grey
        assert!(b.color(0).1 > b.color(0).0 && b.color(b.count - 1).0 > 235);
    }

    #[test]
    fn the_hillshade_lights_slopes_facing_the_north_west() {
        assert_eq!(shade(0.0, 0.0), 1.0);
        // ground falling towards the north-west faces the light
        assert!(shade(0.5, -0.5) > 1.0);
        assert!(shade(-0.5, 0.5) < 1.0);
    }
}
