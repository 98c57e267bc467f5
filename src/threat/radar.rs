//! Ground radars: a point is exposed when it is within range, high enough above the
//! antenna's horizon, within the radar's altitude band, and in line of sight over the terrain
//! and the Earth's bulge.
//!
//! # The model
//! The antenna stands `antenna_agl_m` above the ground at its site (above sea level without
//! terrain). Radio waves bend with the standard atmosphere: the usual 4/3-Earth-radius model,
//! in which rays are straight over an Earth of radius `k·R` (`k` = 4/3, `R` = 6 371 km), i.e.
//! a straight line whose height above the antenna's tangent plane is corrected by the bulge
//! `x(d − x)/(2kR)` at ground distance `x` of `d`. A point `(p, z)` at ground distance `d`
//! from the site is exposed when all hold:
//!
//! - **range**: its slant range `√(d² + (z − z_a)²)` is at most `range_m` (`z_a` the antenna's
//!   altitude);
//! - **elevation**: the angle of the ray above the antenna's horizontal, `atan((z − z_a)/d −
//!   d/(2kR))`, is at least `min_elevation`;
//! - **line of sight**: at every `x ∈ (0, d)` the ray's height `z_a + (x/d)(z − z_a) −
//!   x(d − x)/(2kR)` is above the ground there (the DEM, bilinear, or sea level without one);
//! - **band**: `floor_m ≤ z ≤ ceiling_m`.
//!
//! Assumptions and limits: a point target; no multipath, ground clutter, Doppler notch or
//! beam pattern; refraction by the standard atmosphere only; the slant range and the
//! elevation in the plane of the local frame (a few metres off over a few hundred km).
//!
//! # The exact test and the planner's surface
//! [`Radar::visibility`] marches the line of sight over the terrain, step by step: the
//! checks and the reports use it. The planner reads a [`RadarMask`] instead: for every point
//! of the plane, an altitude below which the radar surely does not see it, a *lower bound* of
//! the lowest altitude the radar sees there, so that whatever the planner counts as hidden is
//! hidden (it may count as seen what is just hidden).

use crate::geometry::Vec2;
use crate::terrain::{HeightGrid, Terrain, Warp};

/// Mean Earth radius, m.
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;
/// Standard refraction: the effective Earth radius is this many Earth radii.
pub const REFRACTION_FACTOR: f64 = 4.0 / 3.0;
/// Effective Earth radius of the standard atmosphere, m.
pub const EFFECTIVE_EARTH_RADIUS_M: f64 = REFRACTION_FACTOR * EARTH_RADIUS_M;

/// Drop of the sea-level surface below the tangent plane at ground distance `d_m`, m.
#[must_use]
pub fn bulge_m(d_m: f64) -> f64 {
    d_m * d_m / (2.0 * EFFECTIVE_EARTH_RADIUS_M)
}

/// Farthest ground distance at which an antenna `antenna_m` above sea level sees a target
/// `target_m` above sea level over a smooth sea-level Earth: `√(2kR·h_a) + √(2kR·h_t)`.
#[must_use]
pub fn horizon_range_m(antenna_m: f64, target_m: f64) -> f64 {
    let k = 2.0 * EFFECTIVE_EARTH_RADIUS_M;
    (k * antenna_m.max(0.0)).sqrt() + (k * target_m.max(0.0)).sqrt()
}

/// Whether and why a radar sees a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Visibility {
    /// Exposed.
    Seen,
    /// Beyond the slant range.
    OutOfRange,
    /// Below the floor or above the ceiling.
    OutsideBand,
    /// Below the lowest elevation angle.
    BelowElevation,
    /// Hidden by the Earth's bulge (it would be so over a sea-level Earth).
    BelowHorizon,
    /// Hidden by the terrain.
    Masked,
}

impl Visibility {
    /// Short name, as in reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Visibility::Seen => "seen",
            Visibility::OutOfRange => "out of range",
            Visibility::OutsideBand => "outside its altitude band",
            Visibility::BelowElevation => "below its lowest elevation",
            Visibility::BelowHorizon => "below its horizon",
            Visibility::Masked => "masked by terrain",
        }
    }
}

/// A ground radar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Radar {
    center_m: Vec2,
    antenna_agl_m: f64,
    site_ground_m: f64,
    range_m: f64,
    min_elevation_rad: f64,
    /// `tan(min_elevation_rad)`, which every exposure test reads (a libm call each otherwise).
    tan_min_elevation: f64,
    floor_m: f64,
    ceiling_m: f64,
}

impl Radar {
    /// A radar at `center_m` whose antenna stands `antenna_agl_m` above the ground
    /// `site_ground_m` (metres above sea level; 0 without terrain), seeing to `range_m`, at
    /// elevations of at least `min_elevation_rad`, between `floor_m` and `ceiling_m` (metres
    /// above sea level).
    ///
    /// # Errors
    /// A value out of its range, named.
    pub fn new(
        center_m: Vec2,
        antenna_agl_m: f64,
        site_ground_m: f64,
        range_m: f64,
        min_elevation_rad: f64,
        floor_m: f64,
        ceiling_m: f64,
    ) -> Result<Self, String> {
        if !(center_m.is_finite() && site_ground_m.is_finite()) {
            return Err("the site must be finite".into());
        }
        if !(antenna_agl_m.is_finite() && antenna_agl_m >= 0.0) {
            return Err(format!("antenna_agl_m: must be ≥ 0, got {antenna_agl_m}"));
        }
        if !(range_m.is_finite() && range_m > 0.0) {
            return Err(format!("range_km: must be > 0, got {}", range_m / 1e3));
        }
        if !(min_elevation_rad.is_finite() && min_elevation_rad.abs() < std::f64::consts::FRAC_PI_2) {
            return Err("min_elevation_deg: must be in (-90, 90)".into());
        }
        if floor_m.is_nan() || ceiling_m.is_nan() || floor_m >= ceiling_m {
            return Err(format!("floor_m must be below ceiling_m, got {floor_m} and {ceiling_m}"));
        }
        let tan_min_elevation = min_elevation_rad.tan();
        Ok(Self {
            center_m,
            antenna_agl_m,
            site_ground_m,
            range_m,
            min_elevation_rad,
            tan_min_elevation,
            floor_m,
            ceiling_m,
        })
    }

    /// The site, m.
    #[must_use]
    pub fn center_m(&self) -> Vec2 {
        self.center_m
    }

    /// Slant range, m.
    #[must_use]
    pub fn range_m(&self) -> f64 {
        self.range_m
    }

    /// Altitude of the antenna above sea level, m.
    #[must_use]
    pub fn antenna_m(&self) -> f64 {
        self.site_ground_m + self.antenna_agl_m
    }

    /// Antenna height above its ground, m.
    #[must_use]
    pub fn antenna_agl_m(&self) -> f64 {
        self.antenna_agl_m
    }

    /// Lowest elevation angle, rad.
    #[must_use]
    pub fn min_elevation_rad(&self) -> f64 {
        self.min_elevation_rad
    }

    /// The altitude band `(floor, ceiling)`, m above sea level.
    #[must_use]
    pub fn band_m(&self) -> (f64, f64) {
        (self.floor_m, self.ceiling_m)
    }

    /// The same radar with its antenna above another ground.
    #[must_use]
    pub fn with_site_ground_m(self, site_ground_m: f64) -> Self {
        Self { site_ground_m, ..self }
    }

    /// Range, band and elevation: the tests that need no terrain.
    fn outside(&self, p: Vec2, z: f64) -> Option<Visibility> {
        let d = p.distance(self.center_m);
        let dz = z - self.antenna_m();
        if d * d + dz * dz > self.range_m * self.range_m {
            return Some(Visibility::OutOfRange);
        }
        if z < self.floor_m || z > self.ceiling_m {
            return Some(Visibility::OutsideBand);
        }
        if d > 0.0 && dz / d - d / (2.0 * EFFECTIVE_EARTH_RADIUS_M) < self.tan_min_elevation {
            return Some(Visibility::BelowElevation);
        }
        None
    }

    /// Whether the radar sees the point `p` at altitude `z_m`, marching the line of sight
    /// every `step_m` or less over `terrain` (sea level without one; where the DEM has no
    /// data, sea level too).
    #[must_use]
    pub fn visibility(&self, p: Vec2, z_m: f64, terrain: Option<&Terrain>, step_m: f64) -> Visibility {
        self.visibility_above(p, z_m, terrain, None, step_m, f64::NEG_INFINITY)
    }

    /// As [`Radar::visibility`], given an altitude `hidden_below_m` under which the line of
    /// sight to `p` is known to meet the terrain (a [`RadarMask`]'s surface, which lies below
    /// the exact one): a point in range, above the horizon and under it is masked without a
    /// march. The answer is the march's; only its cost changes. With `map` (a
    /// [`Terrain::plane_map`] over a region holding the site and `p`) the march reads pixels
    /// through it, within its tolerance (hundredths of a pixel) of the exact map.
    #[must_use]
    pub fn visibility_above(
        &self,
        p: Vec2,
        z_m: f64,
        terrain: Option<&Terrain>,
        map: Option<&Warp>,
        step_m: f64,
        hidden_below_m: f64,
    ) -> Visibility {
        if let Some(v) = self.outside(p, z_m) {
            return v;
        }
        let za = self.antenna_m();
        let d = p.distance(self.center_m);
        // over a sea-level Earth first: the horizon
        if z_m <= 0.0 || d > horizon_range_m(za, z_m) {
            return Visibility::BelowHorizon;
        }
        let Some(t) = terrain else { return Visibility::Seen };
        if z_m < hidden_below_m {
            return Visibility::Masked;
        }
        let n = ((d / step_m.max(1.0)).ceil() as usize).max(2);
        let along = t.along(self.center_m, p, n, map);
        let kr2 = 2.0 * EFFECTIVE_EARTH_RADIUS_M;
        let ray = |k: usize| {
            let x = k as f64 / n as f64 * d;
            za + x / d * (z_m - za) - x * (d - x) / kr2
        };
        // by stretches of samples: one whose ground is surely under the ray's lowest point
        // over it (the chord's lower end less the Earth's bulge at its widest there) is
        // passed without reading its samples one by one
        let mut blocked = false;
        let mut k = 1;
        while k < n && !blocked {
            let e = (k + SIGHT_STRETCH - 1).min(n - 1);
            let (xk, xe) = (k as f64 / n as f64 * d, e as f64 / n as f64 * d);
            let chord = (za + xk / d * (z_m - za)).min(za + xe / d * (z_m - za));
            let widest = (0.5 * d).clamp(xk, xe);
            if along.highest_m(k, e) >= chord - widest * (d - widest) / kr2 {
                blocked = (k..=e).any(|j| {
                    let g = along.height_m(j);
                    g.is_finite() && g >= ray(j)
                });
            }
            k = e + 1;
        }
        if blocked { Visibility::Masked } else { Visibility::Seen }
    }
}

/// The planner's view of a radar: a lower bound `M(p)` of the lowest altitude at which the
/// radar sees the plane point `p` (line of sight, horizon and elevation together), so that a
/// point below `M` is hidden.
#[derive(Debug, Clone, PartialEq)]
pub struct RadarMask {
    radar: Radar,
    /// The radar as the planner counts it: its range and band widened by the margin.
    planning: Radar,
    grid: Option<HeightGrid>,
}

/// Samples of a line of sight passed at once where the ground under them is surely below it.
const SIGHT_STRETCH: usize = 16;

/// Altitude the planner's surface keeps below the exact one, m, and how far its range and
/// altitude band reach beyond the exact ones: a plan that hugs a boundary of what the planner
/// counts as seen (which costs it nothing) stays this far on the hidden side of the exact
/// boundary, where a checker's own discretisation of the path cannot put it back across.
const MASK_MARGIN_M: f64 = 2.0;

/// `r` with its range and altitude band widened by [`MASK_MARGIN_M`].
fn widened(r: Radar) -> Radar {
    Radar {
        range_m: r.range_m + MASK_MARGIN_M,
        floor_m: r.floor_m - MASK_MARGIN_M,
        ceiling_m: r.ceiling_m + MASK_MARGIN_M,
        ..r
    }
}

impl RadarMask {
    /// Over a sea-level Earth: the surface in closed form.
    #[must_use]
    pub fn sea_level(radar: Radar) -> Self {
        Self { radar, planning: widened(radar), grid: None }
    }

    /// Over `terrain`, on a grid of `step_m` (coarser for long ranges: at most 800 nodes
    /// along each side of the range's box).
    ///
    /// The line of sight is marched along rays from the site, half a step apart at full
    /// range, sampled every half step, keeping along each ray the running maximum `A(x)` of
    /// the bulge-corrected slope `(g(x) − z_a − x²/(2kR))/x`, where `g` is the ground at the
    /// sample less its slope bound times the distance to the neighbouring rays (so it is no
    /// higher than the ground under any ray between them). The radar sees a point at
    /// distance `d` when its altitude is above `z_a + d²/(2kR) + d·A(d)` (and above the
    /// elevation limit). A node takes the least of that over every ray and distance its
    /// neighbourhood reaches, so its bilinear surface stays below the exact one everywhere.
    #[must_use]
    pub fn over_terrain(radar: Radar, terrain: &Terrain, step_m: f64) -> Self {
        let range = radar.range_m;
        let s = step_m.max(2.0 * range / 800.0);
        let za = radar.antenna_m();
        let c = radar.center_m;
        let kr2 = 2.0 * EFFECTIVE_EARTH_RADIUS_M;
        let region = crate::geometry::Aabb::around(c, range + 2.0 * s);
        let slopes = terrain.slope_blocks(&region);
        let map = terrain.plane_map(&region);
        // rays: half a step apart at full range; samples: every half step
        let ray_spacing = 0.5 * s;
        let rays = ((std::f64::consts::TAU * range / ray_spacing).ceil() as usize).max(16);
        let dtheta = std::f64::consts::TAU / rays as f64;
        let dx = 0.5 * s;
        let steps = (range / dx).ceil() as usize + 2;
        // how far a line of sight between two rays strays from the nearer one, with the
        // plane-to-pixel map's error
        let stray_m = 0.5 * ray_spacing + 0.05 * terrain.meters_per_pixel();
        // rays and nodes are independent of each other: both cores work on them
        use rayon::prelude::*;
        let mut slope = vec![f32::NEG_INFINITY; rays * steps];
        slope.par_chunks_mut(steps).enumerate().for_each(|(k, ray)| {
            let dir = Vec2::new((k as f64 * dtheta).cos(), (k as f64 * dtheta).sin());
            let mut run = f64::NEG_INFINITY;
            for (j, out) in ray.iter_mut().enumerate().skip(1) {
                let x = j as f64 * dx;
                let (g, bound) = terrain.height_with_slope(&map, c + x * dir, &slopes);
                let low = g - bound * stray_m;
                if low.is_finite() {
                    run = run.max((low - za - x * x / kr2) / x);
                }
                *out = round_down(run);
            }
        });
        let a_at = |k: usize, j: usize| f64::from(slope[(k % rays) * steps + j.min(steps - 1)]);
        let (origin, nx, ny) = HeightGrid::layout(&region, s);
        let reach = s * std::f64::consts::SQRT_2;
        let tan_e = radar.tan_min_elevation;
        let mut values = vec![0.0; nx * ny];
        values.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            for (i, out) in row.iter_mut().enumerate() {
                let p = origin + s * Vec2::new(i as f64, j as f64);
                let off = p - c;
                let d = off.length();
                let (d_lo, d_hi) = (d - reach, d + reach);
                if d_lo <= 2.0 * s {
                    // next to the site: take it as seen at any altitude
                    *out = f64::NEG_INFINITY;
                    continue;
                }
                // rays through the node's neighbourhood, and the nearest one beyond each side
                let theta = off.y.atan2(off.x).rem_euclid(std::f64::consts::TAU);
                let half = (reach / d).min(1.0).asin() + dtheta;
                let k_lo = ((theta - half) / dtheta).floor() as i64;
                let k_hi = ((theta + half) / dtheta).ceil() as i64;
                let jj = (d_lo / dx).floor() as usize;
                let mut a = f64::INFINITY;
                for k in k_lo..=k_hi {
                    a = a.min(a_at(k.rem_euclid(rays as i64) as usize, jj));
                }
                // least over [d_lo, d_hi] of z_a + d²/(2kR) + d·A, a convex quadratic
                let sight = if a.is_finite() { min_quadratic(za, 1.0 / kr2, a, d_lo, d_hi) } else { f64::NEG_INFINITY };
                let elevation = min_quadratic(za, 1.0 / kr2, tan_e, d_lo, d_hi);
                *out = sight.max(elevation) - MASK_MARGIN_M;
            }
        });
        Self {
            radar,
            planning: widened(radar),
            grid: Some(HeightGrid::new(origin, s, nx, ny, values, f64::NEG_INFINITY)),
        }
    }

    /// The radar.
    #[must_use]
    pub fn radar(&self) -> &Radar {
        &self.radar
    }

    /// The radar as the planner counts it: its range and altitude band widened by the
    /// surface's margin (2 m), so that, like the surface, what the planner counts as hidden
    /// is hidden with room to spare.
    #[must_use]
    pub fn planning(&self) -> &Radar {
        &self.planning
    }

    /// The surface `M` at `p`, m above sea level, and its gradient: below it the radar
    /// surely does not see `p` (range and band aside).
    #[must_use]
    pub fn lowest_seen_m(&self, p: Vec2) -> (f64, Vec2) {
        match &self.grid {
            Some(g) => g.value_and_gradient(p),
            None => {
                // the same margin as the terrain's grid: a plan that hugs the exact horizon
                // (it costs nothing to) leaves a checker's own discretisation of the path on
                // either side of it by millimetres, over stretches of hundreds of metres
                let (m, g) = sea_level_surface(&self.radar, p);
                (m - MASK_MARGIN_M, g)
            }
        }
    }

    /// A bound of the slope of [`RadarMask::lowest_seen_m`], m per m, over the disc of the
    /// returned radius around `p` (`+∞` where none is known, as over a sea-level Earth).
    #[must_use]
    pub fn slope_near(&self, p: Vec2) -> (f64, f64) {
        match &self.grid {
            Some(g) => (g.slope_near(p), g.slope_reach_m()),
            None => (f64::INFINITY, 0.0),
        }
    }

    /// Whether the planner counts `(p, z_m)` as exposed: within range and band, and at or
    /// above the surface.
    #[must_use]
    pub fn exposed(&self, p: Vec2, z_m: f64) -> bool {
        let r = &self.planning;
        let d2 = p.distance_squared(r.center_m);
        let dz = z_m - r.antenna_m();
        d2 + dz * dz <= r.range_m * r.range_m
            && z_m >= r.floor_m
            && z_m <= r.ceiling_m
            && z_m >= self.lowest_seen_m(p).0
    }
}

/// Least of `c + q·d² + a·d` over `d ∈ [lo, hi]` (`q > 0`).
fn min_quadratic(c: f64, q: f64, a: f64, lo: f64, hi: f64) -> f64 {
    let f = |d: f64| c + q * d * d + a * d;
    let vertex = -a / (2.0 * q);
    let d = vertex.clamp(lo, hi);
    f(d).min(f(lo)).min(f(hi))
}

/// The nearest `f32` at or below `v`.
fn round_down(v: f64) -> f32 {
    #[expect(clippy::cast_possible_truncation, reason = "rounded toward −∞ below")]
    let f = v as f32;
    // one step toward −∞ (`f32::next_down` needs a newer Rust than the crate's minimum)
    if f64::from(f) > v { f - f.abs().max(f32::MIN_POSITIVE) * f32::EPSILON } else { f }
}

/// The closed-form surface over a sea-level Earth: visible beyond the antenna's horizon
/// distance `x* = √(2kR·z_a)` above `(d − x*)²/(2kR)`, everywhere above sea level within it;
/// and above `z_a + d·tan(e_min) + d²/(2kR)` for the elevation. Gradient with it.
fn sea_level_surface(r: &Radar, p: Vec2) -> (f64, Vec2) {
    let kr2 = 2.0 * EFFECTIVE_EARTH_RADIUS_M;
    let off = p - r.center_m;
    let d = off.length();
    let u = if d > 0.0 { off / d } else { Vec2::ZERO };
    let za = r.antenna_m();
    let x_star = (kr2 * za.max(0.0)).sqrt();
    let (horizon, dh) = if d <= x_star { (0.0, 0.0) } else { ((d - x_star).powi(2) / kr2, 2.0 * (d - x_star) / kr2) };
    let tan_e = r.tan_min_elevation;
    let elevation = za + d * tan_e + d * d / kr2;
    let de = tan_e + 2.0 * d / kr2;
    if elevation > horizon { (elevation, de * u) } else { (horizon, dh * u) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::{GeoPoint, LocalFrame, OriginSource};
    use crate::terrain::{Crs, Dem, PixelTransform};

    fn radar(agl: f64, ground: f64) -> Radar {
        Radar::new(Vec2::ZERO, agl, ground, 200_000.0, -0.5, -1e9, 1e9).expect("valid")
    }

    #[test]
    fn the_sea_level_horizon_matches_its_closed_form() {
        // antenna 30 m up, target 500 m up: d_max = √(2kR·30) + √(2kR·500)
        let r = radar(30.0, 0.0);
        let d_max = (2.0 * EFFECTIVE_EARTH_RADIUS_M * 30.0).sqrt() + (2.0 * EFFECTIVE_EARTH_RADIUS_M * 500.0).sqrt();
        assert!((horizon_range_m(30.0, 500.0) - d_max).abs() < 1e-9);
        assert!((d_max / 1000.0 - 114.8).abs() < 0.1, "{d_max}");
        let p = |d: f64| Vec2::new(d * 0.6, d * 0.8);
        assert_eq!(r.visibility(p(d_max - 50.0), 500.0, None, 20.0), Visibility::Seen);
        assert_eq!(r.visibility(p(d_max + 50.0), 500.0, None, 20.0), Visibility::BelowHorizon);
        // the planner's closed-form surface: 500 m is the lowest seen altitude at d_max, and
        // the planner keeps its margin under it
        let mask = RadarMask::sea_level(r);
        let (m, _) = mask.lowest_seen_m(p(d_max));
        assert!((m - (500.0 - MASK_MARGIN_M)).abs() < 1e-6, "{m}");
        assert!(mask.exposed(p(d_max), 500.0 - 0.9 * MASK_MARGIN_M));
        // the surface climbs 2(d − x*)/(2kR) ≈ 1.1 cm per m here: 500 m on, 5 m above 500
        assert!(!mask.exposed(p(d_max + 500.0), 500.0) && mask.exposed(p(d_max - 50.0), 500.0));
    }

    #[test]
    fn the_planner_counts_a_margin_beyond_the_range_and_the_band_as_seen() {
        // a plan flown along the edge of the range sphere (or the band) the planner counts
        // must lie outside the exact one, or a checker's samples cross it back and forth
        let r = Radar::new(Vec2::ZERO, 10.0, 0.0, 40_000.0, -0.5, 100.0, 5_000.0).expect("valid");
        let mask = RadarMask::sea_level(r);
        let at = |slant: f64, z: f64| Vec2::new((slant * slant - (z - 10.0).powi(2)).sqrt(), 0.0);
        let z = 3_000.0;
        for (beyond, planner) in [(-1.0, true), (1.0, true), (0.5 * MASK_MARGIN_M, true), (1.5 * MASK_MARGIN_M, false)]
        {
            let p = at(40_000.0 + beyond, z);
            let exact = r.visibility(p, z, None, 20.0) == Visibility::Seen;
            assert_eq!(exact, beyond < 0.0, "{beyond} m beyond the range");
            assert_eq!(mask.exposed(p, z), planner, "{beyond} m beyond the range");
        }
        let p = Vec2::new(10_000.0, 0.0);
        assert_eq!(r.visibility(p, 5_001.0, None, 20.0), Visibility::OutsideBand);
        assert!(mask.exposed(p, 5_001.0) && !mask.exposed(p, 5_000.0 + 1.5 * MASK_MARGIN_M));
        assert!(mask.exposed(p, 99.0) && !mask.exposed(p, 100.0 - 1.5 * MASK_MARGIN_M));
    }

    #[test]
    fn range_band_and_elevation_hide_a_point() {
        let r = Radar::new(Vec2::ZERO, 10.0, 0.0, 40_000.0, 2f64.to_radians(), 100.0, 5_000.0).expect("valid");
        assert_eq!(r.visibility(Vec2::new(41_000.0, 0.0), 3_000.0, None, 20.0), Visibility::OutOfRange);
        assert_eq!(r.visibility(Vec2::new(20_000.0, 0.0), 50.0, None, 20.0), Visibility::OutsideBand);
        // 2° at 20 km is 698 m up, plus the bulge (23.5 m), plus the antenna
        assert_eq!(r.visibility(Vec2::new(20_000.0, 0.0), 700.0, None, 20.0), Visibility::BelowElevation);
        assert_eq!(r.visibility(Vec2::new(20_000.0, 0.0), 760.0, None, 20.0), Visibility::Seen);
        assert!(Radar::new(Vec2::ZERO, 10.0, 0.0, 40_000.0, 0.0, 500.0, 100.0).is_err());
    }

    /// A north-up DEM around 57° N 4° W, heights from `f(x, y)` of the plane point of each
    /// post (an approximation good to metres: the tests only need a ridge where it is).
    fn dem_of(frame: &LocalFrame, f: impl Fn(Vec2) -> f64) -> Dem {
        let (w, h) = (400, 300);
        let step = 0.0025;
        let (lon0, lat0) = (-4.5, 57.206);
        let mut heights = Vec::with_capacity(w * h);
        for r in 0..h {
            for c in 0..w {
                let p = frame.to_local_m(GeoPoint::new(lat0 - r as f64 * step * 0.55, lon0 + c as f64 * step));
                heights.push(f(p) as f32);
            }
        }
        let t = PixelTransform::new([lon0, step, 0.0, lat0, 0.0, -step * 0.55]).expect("regular");
        Dem::new(w, h, heights, t, Crs::wgs84()).expect("valid")
    }

    #[test]
    fn a_ridge_between_radar_and_target_masks_it() {
        let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
        // flat ground at 100 m with a 600 m ridge along x = 10 km
        let terrain = Terrain::new(
            dem_of(&frame, |p| 100.0 + 500.0 * (-((p.x - 10_000.0) / 600.0).powi(2)).exp()),
            frame,
            "ridge",
        );
        let r = Radar::new(Vec2::ZERO, 15.0, 100.0, 60_000.0, 0.0, -1e9, 1e9).expect("valid");
        // behind the ridge at 20 km: the ray from 115 m over the 600 m crest (at half the
        // distance) reaches 2·600 − 115 = 1085 m at 20 km, plus the bulge's share
        let behind = Vec2::new(20_000.0, 0.0);
        let crest_bulge = 10_000.0 * 10_000.0 / (2.0 * EFFECTIVE_EARTH_RADIUS_M);
        let lowest = 115.0 + 2.0 * (600.0 + crest_bulge - 115.0);
        assert_eq!(r.visibility(behind, lowest - 25.0, Some(&terrain), 10.0), Visibility::Masked);
        assert_eq!(r.visibility(behind, lowest + 25.0, Some(&terrain), 10.0), Visibility::Seen);
        // in front of the ridge, low: seen
        assert_eq!(r.visibility(Vec2::new(5_000.0, 0.0), 250.0, Some(&terrain), 10.0), Visibility::Seen);
        // the planner's surface is below the exact one: just under it, hidden
        let mask = RadarMask::over_terrain(r, &terrain, 150.0);
        let (m, _) = mask.lowest_seen_m(behind);
        assert!(m <= lowest + 1.0 && m > lowest - 150.0, "surface {m} against {lowest}");
        assert_eq!(r.visibility(behind, m - 1.0, Some(&terrain), 10.0), Visibility::Masked);
    }

    #[test]
    fn whatever_the_surface_hides_the_line_of_sight_hides() {
        let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
        let hills = |p: Vec2| {
            let (x, y) = (p.x / 1000.0, p.y / 1000.0);
            300.0 + 250.0 * (0.31 * x).sin() * (0.23 * y).cos() + 150.0 * (0.11 * x + 0.17 * y).sin()
        };
        let terrain = Terrain::new(dem_of(&frame, hills), frame, "hills");
        let r = Radar::new(
            Vec2::new(-2_000.0, 1_000.0),
            20.0,
            hills(Vec2::new(-2_000.0, 1_000.0)),
            14_000.0,
            0.0,
            -1e9,
            1e9,
        )
        .expect("valid");
        let r = r.with_site_ground_m(terrain.height_m(r.center_m()).expect("covered"));
        let mask = RadarMask::over_terrain(r, &terrain, 150.0);
        let mut hidden = 0;
        for k in 0..400 {
            let a = k as f64 * 2.399;
            let d = 1_500.0 + (k as f64 * 37.0) % 12_000.0;
            let p = r.center_m() + d * Vec2::new(a.cos(), a.sin());
            let (m, _) = mask.lowest_seen_m(p);
            let ground = terrain.height_m(p).expect("covered");
            if m > ground + 1.0 {
                // just below the surface, above the ground: the march agrees it is hidden
                let z = (m - 0.5).max(ground + 0.5);
                let v = r.visibility(p, z, Some(&terrain), 10.0);
                assert!(v != Visibility::Seen, "at {p} z {z}: surface {m}, but seen");
                hidden += 1;
            }
        }
        assert!(hidden > 50, "the scene hides too little to test: {hidden}");
    }

    #[test]
    fn the_stretched_march_answers_as_the_sample_by_sample_one() {
        // rough ground (ripples of a few hundred metres on hills) and points near the
        // masking altitude: skipping stretches under the ray must never change an answer
        let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
        let rough = |p: Vec2| {
            let (x, y) = (p.x / 1000.0, p.y / 1000.0);
            400.0 + 300.0 * (0.29 * x).sin() * (0.21 * y).cos() + 40.0 * (3.1 * x).sin() * (2.7 * y).cos()
        };
        let terrain = Terrain::new(dem_of(&frame, rough), frame, "rough");
        let site = Vec2::new(500.0, -800.0);
        // no least elevation: the line of sight alone decides
        let r =
            Radar::new(site, 25.0, terrain.height_m(site).expect("covered"), 14_000.0, -1.5, -1e9, 1e9).expect("valid");
        let step = 10.0;
        let mut profile = Vec::new();
        // the plain march: every sample of the profile against the ray
        let mut plain_masked = |p: Vec2, z: f64| {
            let d = p.distance(site);
            let n = ((d / step).ceil() as usize).max(2);
            terrain.profile_m(site, p, n, &mut profile);
            let za = r.antenna_m();
            (1..n).any(|j| {
                let x = j as f64 / n as f64 * d;
                let ray = za + x / d * (z - za) - x * (d - x) / (2.0 * EFFECTIVE_EARTH_RADIUS_M);
                profile[j].is_finite() && profile[j] >= ray
            })
        };
        let (mut seen, mut masked) = (0, 0);
        for k in 0..300 {
            let a = k as f64 * 2.399;
            let d = 800.0 + (k as f64 * 53.0) % 12_500.0;
            let p = site + d * Vec2::new(a.cos(), a.sin());
            let ground = terrain.height_m(p).expect("covered");
            // the lowest altitude the plain march sees, to a few centimetres, and a metre
            // either side of it (where a stretch wrongly passed would show)
            let (mut lo, mut hi) = (ground + 1.0, ground + 3_000.0);
            if !plain_masked(p, lo) || plain_masked(p, hi) {
                continue;
            }
            while hi - lo > 0.05 {
                let mid = 0.5 * (lo + hi);
                if plain_masked(p, mid) { lo = mid } else { hi = mid }
            }
            assert_eq!(r.visibility(p, lo - 1.0, Some(&terrain), step), Visibility::Masked, "at {p} z {}", lo - 1.0);
            assert_eq!(r.visibility(p, hi + 1.0, Some(&terrain), step), Visibility::Seen, "at {p} z {}", hi + 1.0);
            masked += 1;
            seen += 1;
        }
        assert!(seen > 100 && masked > 100, "both sides tested: {seen} seen, {masked} masked");
    }
}
