//! The ground under the mission: a digital elevation model (DEM) seen from the scenario's
//! plane.
//!
//! # The terrain model
//! A DEM gives heights in metres above mean sea level at its posts. Between posts the ground
//! is the **bilinear interpolation between pixel centres**, GDAL's pixel-is-area convention:
//! a GeoTIFF pixel covers the cell its georeferencing gives, and its value holds at the
//! cell's centre; an SRTM `.hgt` post is such a centre. Within half a pixel outside the
//! outermost centres the edge value holds; beyond that, and in any cell with a post without
//! data, the ground is unknown. A point of the plane reaches the DEM through the plane's
//! geographic origin (azimuthal equidistant on WGS84, [`crate::geo`]) and, for a DEM in a
//! projected CRS (UTM, …), through `proj4rs`.
//!
//! # What the planner reads
//! Exact queries ([`Terrain::height_m`]) cost a geodesic and a projection each, about a
//! microsecond: the checks and the reports use them. The planner reads grids of the plane
//! instead ([`HeightGrid`], nanoseconds): [`Terrain::envelope`] is a grid whose bilinear
//! value at any point is at least the highest ground within a given radius of it, built from
//! the DEM's posts themselves, so that a path whose samples, that radius apart, clear the
//! envelope clears the ground everywhere between them.

mod dem;
mod geotiff;
mod grid;
mod hgt;
mod io;
pub mod synth;

pub use dem::{Crs, Dem, MAX_FILE_BYTES, MAX_POSTS, PixelTransform};
pub use grid::{HeightGrid, samples_keeping_sign};

use crate::geo::{GeoPoint, LocalFrame};
use crate::geometry::{Aabb, Vec2};
use std::sync::Arc;

/// Why terrain could not be read or used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TerrainError {
    /// The file could not be read.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What the system said.
        message: String,
    },
    /// The file is not a DEM this reader understands.
    #[error("{0}")]
    Format(String),
    /// The file has no usable georeferencing.
    #[error("the DEM is not georeferenced: {0}")]
    NotGeoreferenced(String),
    /// The DEM's coordinate reference system is not supported.
    #[error("unsupported CRS{}: {why}", if *epsg > 0 { format!(" EPSG:{epsg}") } else { String::new() })]
    UnsupportedCrs {
        /// EPSG code (0 when the file gives none).
        epsg: u32,
        /// Why.
        why: String,
    },
    /// Part of the mission's reach has no terrain (outside the DEM, or a void in it).
    #[error(
        "no terrain at {lat:.5}° {lon:.5}° ({x_km:.2}, {y_km:.2}) km, within the mission's reach: {why}",
        lat = at.lat_deg,
        lon = at.lon_deg
    )]
    NoData {
        /// Where.
        at: GeoPoint,
        /// The same point in the plane, km.
        x_km: f64,
        /// The same point in the plane, km.
        y_km: f64,
        /// Outside the DEM, or a post without data.
        why: String,
    },
}

/// Posts per side of a block of [`SlopeBlocks`].
const SLOPE_BLOCK: usize = 8;

/// The steepest slope of the bilinear ground (m per m) in each block of
/// `SLOPE_BLOCK`² cells of a DEM: a coarse Lipschitz bound, so that the ground near a
/// sample is bounded by the sample's height and the distance.
#[derive(Debug, Clone, PartialEq)]
pub struct SlopeBlocks {
    c0: usize,
    r0: usize,
    bw: usize,
    bh: usize,
    blocks: Vec<f64>,
}

impl SlopeBlocks {
    /// A bound of the slope over the cells within two posts of pixel `(c, r)`
    /// (`+∞` outside the blocks).
    #[must_use]
    pub fn bound(&self, c: f64, r: f64) -> f64 {
        if !(c.is_finite() && r.is_finite()) {
            return f64::INFINITY;
        }
        let (lo_c, hi_c) = (c - 2.0 - self.c0 as f64, c + 2.0 - self.c0 as f64);
        let (lo_r, hi_r) = (r - 2.0 - self.r0 as f64, r + 2.0 - self.r0 as f64);
        if lo_c < 0.0 || lo_r < 0.0 {
            return f64::INFINITY;
        }
        let (b0, b1) = (lo_c as usize / SLOPE_BLOCK, hi_c as usize / SLOPE_BLOCK);
        let (a0, a1) = (lo_r as usize / SLOPE_BLOCK, hi_r as usize / SLOPE_BLOCK);
        if b1 >= self.bw || a1 >= self.bh {
            return f64::INFINITY;
        }
        let mut m = 0.0f64;
        for a in a0..=a1 {
            for b in b0..=b1 {
                m = m.max(self.blocks[a * self.bw + b]);
            }
        }
        m
    }
}

/// A DEM placed under the scenario's plane.
#[derive(Debug, Clone)]
pub struct Terrain {
    dem: Arc<Dem>,
    frame: LocalFrame,
    source: String,
}

impl PartialEq for Terrain {
    fn eq(&self, other: &Self) -> bool {
        self.source == other.source
            && self.frame == other.frame
            && (Arc::ptr_eq(&self.dem, &other.dem) || self.dem == other.dem)
    }
}

/// Largest pixel-coordinate error of the interpolated plane-to-pixel map, pixels.
const WARP_TOLERANCE_PX: f64 = 0.02;
/// Coarsest and finest lattice of the plane-to-pixel map, m.
const WARP_STEP_MAX_M: f64 = 4_000.0;
const WARP_STEP_MIN_M: f64 = 50.0;

/// Evenly spaced points of a plane segment over a DEM ([`Terrain::along`]): their pixels,
/// exact at knots at most 500 m apart and linear between, and the ground there.
#[derive(Debug, Clone)]
pub struct Along<'a> {
    dem: &'a Dem,
    knots: Vec<Option<(f64, f64)>>,
    samples: usize,
}

impl Along<'_> {
    /// The last point's index (there are `samples() + 1`).
    #[must_use]
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Pixel coordinates of point `k` (`None` off the map).
    #[must_use]
    pub fn pixel(&self, k: usize) -> Option<(f64, f64)> {
        let pieces = self.knots.len() - 1;
        let s = k as f64 / self.samples as f64 * pieces as f64;
        let i = (s as usize).min(pieces - 1);
        let t = s - i as f64;
        let (p, q) = (self.knots[i]?, self.knots[i + 1]?);
        Some((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)))
    }

    /// The ground at point `k`, m (`NaN` where unknown).
    #[must_use]
    pub fn height_m(&self, k: usize) -> f64 {
        self.pixel(k).and_then(|(c, r)| self.dem.bilinear(c, r)).unwrap_or(f64::NAN)
    }

    /// At least the ground at every point from `k0` to `k1` (`−∞` where it is all unknown):
    /// the highest post of the blocks under their pixels (the pixels of a stretch lie within
    /// the box of its ends, give or take the bend at a knot inside it, far under a pixel;
    /// the box is widened a pixel for that and for the posts a height reads).
    #[must_use]
    pub fn highest_m(&self, k0: usize, k1: usize) -> f64 {
        match (self.pixel(k0), self.pixel(k1)) {
            (Some(a), Some(b)) => {
                self.dem.highest_post_in(a.0.min(b.0) - 1.0, a.1.min(b.1) - 1.0, a.0.max(b.0) + 1.0, a.1.max(b.1) + 1.0)
            }
            _ => f64::INFINITY,
        }
    }
}

/// The plane-to-pixel map on a lattice, exact at its nodes and bilinear between them (as
/// GDAL's approximate transformer): within `WARP_TOLERANCE_PX` of the exact map, checked
/// at every cell's centre. [`Terrain::plane_map`] gives one for a region.
#[derive(Debug, Clone)]
pub struct Warp {
    origin_m: Vec2,
    step_m: f64,
    nx: usize,
    ny: usize,
    pixels: Vec<(f64, f64)>,
}

impl Warp {
    /// Pixel-centre coordinates of the plane point `p` (within the map's tolerance inside
    /// its region).
    #[must_use]
    pub fn pixel(&self, p: Vec2) -> (f64, f64) {
        let q = (p - self.origin_m) / self.step_m;
        // truncation of a value at least 0 is its floor, and no call into libm
        let i = (q.x.max(0.0) as usize).min(self.nx - 2);
        let j = (q.y.max(0.0) as usize).min(self.ny - 2);
        let (fx, fy) = (q.x - i as f64, q.y - j as f64);
        let at = |a: usize, b: usize| self.pixels[b * self.nx + a];
        let (p00, p10, p01, p11) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        let lerp =
            |a: f64, b: f64, c: f64, d: f64| (1.0 - fy) * ((1.0 - fx) * a + fx * b) + fy * ((1.0 - fx) * c + fx * d);
        (lerp(p00.0, p10.0, p01.0, p11.0), lerp(p00.1, p10.1, p01.1, p11.1))
    }
}

impl Terrain {
    /// The DEM `dem` under the plane `frame`; `source` names it in messages.
    #[must_use]
    pub fn new(dem: Dem, frame: LocalFrame, source: impl Into<String>) -> Self {
        Self { dem: Arc::new(dem), frame, source: source.into() }
    }

    /// The same DEM under another plane.
    #[must_use]
    pub fn with_frame(&self, frame: LocalFrame) -> Self {
        Self { dem: Arc::clone(&self.dem), frame, source: self.source.clone() }
    }

    /// The DEM.
    #[must_use]
    pub fn dem(&self) -> &Dem {
        &self.dem
    }

    /// What the DEM was read from.
    #[must_use]
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The plane the DEM is seen from.
    #[must_use]
    pub fn frame(&self) -> &LocalFrame {
        &self.frame
    }

    /// Exact pixel-centre coordinates of the plane point `p` (m).
    #[must_use]
    pub fn pixel_of(&self, p: Vec2) -> Option<(f64, f64)> {
        let g = self.frame.to_geo(p);
        let (x, y) = self.dem.crs().from_wgs84(g.lon_deg, g.lat_deg)?;
        Some(self.dem.transform().pixel(x, y))
    }

    /// The ground at the plane point `p` (m), metres above mean sea level: bilinear between
    /// pixel centres; `None` where it is unknown.
    #[must_use]
    pub fn height_m(&self, p: Vec2) -> Option<f64> {
        let (c, r) = self.pixel_of(p)?;
        self.dem.bilinear(c, r)
    }

    /// The ground along the plane segment `a`–`b` at `samples + 1` evenly spaced points
    /// (`a` first), into `out` (`NaN` where unknown). The plane-to-pixel map is exact at
    /// knots at most 500 m apart and linear between them (its curvature moves a pixel by far
    /// less than a millimetre over a knot), so a long profile costs a bilinear lookup a point.
    pub fn profile_m(&self, a: Vec2, b: Vec2, samples: usize, out: &mut Vec<f64>) {
        out.clear();
        self.for_each_along(a, b, samples, None, |_, c, r| {
            out.push(self.dem.bilinear(c, r).unwrap_or(f64::NAN));
            false
        });
    }

    /// As [`Terrain::profile_m`], each height with a bound of the ground's slope near it
    /// (m per m, over the cells within two posts, from `slopes`): the ground within `ρ`
    /// metres of a sample is at least its height less `ρ` times the bound.
    pub fn profile_with_slope_m(
        &self,
        a: Vec2,
        b: Vec2,
        samples: usize,
        slopes: &SlopeBlocks,
        out: &mut Vec<(f64, f64)>,
    ) {
        out.clear();
        self.for_each_along(a, b, samples, None, |_, c, r| {
            out.push((self.dem.bilinear(c, r).unwrap_or(f64::NAN), slopes.bound(c, r)));
            false
        });
    }

    /// The plane-to-pixel map over `region` (exact at a lattice, bilinear between, within
    /// `WARP_TOLERANCE_PX`): for many queries in one region, a bilinear lookup each
    /// instead of a geodesic and a projection.
    #[must_use]
    pub fn plane_map(&self, region: &Aabb) -> Warp {
        self.warp(region)
    }

    /// The ground at the plane point `p` through `map` (see [`Terrain::plane_map`]) and a
    /// bound of its slope there from `slopes`; `NaN` and `+∞` where unknown.
    #[must_use]
    pub fn height_with_slope(&self, map: &Warp, p: Vec2, slopes: &SlopeBlocks) -> (f64, f64) {
        let (c, r) = map.pixel(p);
        (self.dem.bilinear(c, r).unwrap_or(f64::NAN), slopes.bound(c, r))
    }

    /// Calls `f(k, column, row)` with the pixel coordinates of `samples + 1` evenly spaced
    /// points of `a`–`b` (`k` from 0 at `a`) until it returns true; whether it did. Pixels
    /// at the knots come from `map` when given, else from the exact map.
    fn for_each_along(
        &self,
        a: Vec2,
        b: Vec2,
        samples: usize,
        map: Option<&Warp>,
        mut f: impl FnMut(usize, f64, f64) -> bool,
    ) -> bool {
        let along = self.along(a, b, samples, map);
        (0..=along.samples()).any(|k| {
            let (c, r) = along.pixel(k).unwrap_or((f64::NAN, f64::NAN));
            f(k, c, r)
        })
    }

    /// The `samples + 1` evenly spaced points of `a`–`b` as [`Terrain::profile_m`] reads them
    /// (see there), to be read one by one or by stretches.
    #[must_use]
    pub fn along(&self, a: Vec2, b: Vec2, samples: usize, map: Option<&Warp>) -> Along<'_> {
        const KNOT_M: f64 = 500.0;
        let n = samples.max(1);
        let pieces = ((a.distance(b) / KNOT_M).ceil() as usize).clamp(1, n);
        let pixel = |p: Vec2| match map {
            Some(w) => Some(w.pixel(p)).filter(|q| q.0.is_finite() && q.1.is_finite()),
            None => self.pixel_of(p),
        };
        let knots = (0..=pieces).map(|k| pixel(a.lerp(b, k as f64 / pieces as f64))).collect();
        Along { dem: &self.dem, knots, samples: n }
    }

    /// Slope bounds over the DEM cells under `region`, in blocks of posts (see
    /// [`SlopeBlocks`]).
    #[must_use]
    pub fn slope_blocks(&self, region: &Aabb) -> SlopeBlocks {
        let warp = self.warp(region);
        let corners =
            [region.min, Vec2::new(region.max.x, region.min.y), region.max, Vec2::new(region.min.x, region.max.y)];
        let px: Vec<(f64, f64)> = corners.iter().map(|p| warp.pixel(*p)).collect();
        let (w, h) = (self.dem.width(), self.dem.height());
        let lo = |v: f64, n: usize| (v.floor() - 4.0).clamp(0.0, (n - 1) as f64) as usize;
        let hi = |v: f64, n: usize| (v.ceil() + 4.0).clamp(0.0, (n - 1) as f64) as usize;
        let c0 = lo(px.iter().map(|p| p.0).fold(f64::INFINITY, f64::min), w);
        let c1 = hi(px.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max), w);
        let r0 = lo(px.iter().map(|p| p.1).fold(f64::INFINITY, f64::min), h);
        let r1 = hi(px.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max), h);
        // metres per pixel along columns and rows, the smaller over the region (steeper)
        let (mut dc, mut dr) = (0.0f64, 0.0f64);
        for p in corners {
            let (a, b) = self.pixels_per_m(p);
            dc = dc.max(a);
            dr = dr.max(b);
        }
        let (bw, bh) = ((c1 - c0) / SLOPE_BLOCK + 1, (r1 - r0) / SLOPE_BLOCK + 1);
        let mut blocks = vec![0.0f64; bw * bh];
        for row in r0..r1 {
            for col in c0..c1 {
                let q = [
                    self.dem.post(col, row),
                    self.dem.post(col + 1, row),
                    self.dem.post(col, row + 1),
                    self.dem.post(col + 1, row + 1),
                ];
                let [Some(h00), Some(h10), Some(h01), Some(h11)] = q else { continue };
                // the bilinear gradient in a cell is bounded by its steepest edges
                let gx = (h10 - h00).abs().max((h11 - h01).abs()) * dc;
                let gy = (h01 - h00).abs().max((h11 - h10).abs()) * dr;
                // |∇g| ≤ |∂g/∂c|·|∇c| + |∂g/∂r|·|∇r| whatever the map's angles
                let g = gx + gy;
                let k = ((row - r0) / SLOPE_BLOCK) * bw + (col - c0) / SLOPE_BLOCK;
                blocks[k] = blocks[k].max(g);
            }
        }
        SlopeBlocks { c0, r0, bw, bh, blocks }
    }

    /// The plane-to-pixel map over `region`, on a lattice fine enough for its tolerance.
    fn warp(&self, region: &Aabb) -> Warp {
        let mut step = WARP_STEP_MAX_M.min(region.size().max_element().max(1.0));
        loop {
            let (origin, nx, ny) = HeightGrid::layout(region, step);
            let exact = |p: Vec2| self.pixel_of(p).unwrap_or((f64::NAN, f64::NAN));
            let pixels: Vec<(f64, f64)> = (0..ny)
                .flat_map(|j| (0..nx).map(move |i| (i, j)))
                .map(|(i, j)| exact(origin + step * Vec2::new(i as f64, j as f64)))
                .collect();
            let warp = Warp { origin_m: origin, step_m: step, nx, ny, pixels };
            if step <= WARP_STEP_MIN_M {
                return warp;
            }
            let worst = (0..ny - 1)
                .flat_map(|j| (0..nx - 1).map(move |i| (i, j)))
                .map(|(i, j)| {
                    let c = origin + step * Vec2::new(i as f64 + 0.5, j as f64 + 0.5);
                    let (a, b) = (exact(c), warp.pixel(c));
                    (a.0 - b.0).abs().max((a.1 - b.1).abs())
                })
                .fold(0.0f64, |m, e| if e.is_nan() { m } else { m.max(e) });
            if worst <= WARP_TOLERANCE_PX {
                return warp;
            }
            step = (0.5 * step).max(WARP_STEP_MIN_M);
        }
    }

    /// Pixels per metre of the plane at `p`, along the DEM's columns and rows: the norms of
    /// the rows of the map's Jacobian.
    fn pixels_per_m(&self, p: Vec2) -> (f64, f64) {
        const H_M: f64 = 50.0;
        let at = |q: Vec2| self.pixel_of(q).unwrap_or((f64::NAN, f64::NAN));
        let (x0, x1) = (at(p - Vec2::X * H_M), at(p + Vec2::X * H_M));
        let (y0, y1) = (at(p - Vec2::Y * H_M), at(p + Vec2::Y * H_M));
        let dcx = (x1.0 - x0.0) / (2.0 * H_M);
        let dcy = (y1.0 - y0.0) / (2.0 * H_M);
        let drx = (x1.1 - x0.1) / (2.0 * H_M);
        let dry = (y1.1 - y0.1) / (2.0 * H_M);
        (dcx.hypot(dcy), drx.hypot(dry))
    }

    /// The ground on a grid of the plane over `region` (each node the bilinear terrain at
    /// it, within `WARP_TOLERANCE_PX` of the exact position; `NaN` where unknown).
    #[must_use]
    pub fn ground_grid(&self, region: &Aabb, step_m: f64) -> HeightGrid {
        let warp = self.warp(region);
        let (origin, nx, ny) = HeightGrid::layout(region, step_m);
        let values = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| {
                let (c, r) = warp.pixel(origin + step_m * Vec2::new(i as f64, j as f64));
                self.dem.bilinear(c, r).unwrap_or(f64::NAN)
            })
            .collect();
        HeightGrid::new(origin, step_m, nx, ny, values, f64::NAN)
    }

    /// A grid over `region` whose bilinear value at any point is at least the highest
    /// ground within `radius_m` of that point (`+∞` where that ground is not wholly known:
    /// near a void or beyond the DEM).
    ///
    /// Each node holds the highest post of every DEM cell that meets the disc of radius
    /// `radius_m + step·√2` around it (the bilinear ground never rises above its cell's
    /// posts, and every point of a grid cell is within `step·√2` of each of its corners, so
    /// their disc holds the point's): a running maximum of the posts over the disc's pixel
    /// box, read at the four posts around the node.
    #[must_use]
    pub fn envelope(&self, region: &Aabb, step_m: f64, radius_m: f64) -> HeightGrid {
        self.bound(region, step_m, radius_m, 1.0)
    }

    /// A grid over `region` whose bilinear value at any point is at most the lowest ground
    /// within `radius_m` of it (`−∞` where that ground is not wholly known), as
    /// [`Terrain::envelope`] with minima: what a line of sight near that point surely
    /// clears.
    #[must_use]
    pub fn lower_envelope(&self, region: &Aabb, step_m: f64, radius_m: f64) -> HeightGrid {
        self.bound(region, step_m, radius_m, -1.0)
    }

    /// [`Terrain::envelope`] (`sign` 1) or [`Terrain::lower_envelope`] (`sign` −1): the
    /// running maximum of `sign ×` the posts, unknown posts counting as `+∞`.
    fn bound(&self, region: &Aabb, step_m: f64, radius_m: f64, sign: f64) -> HeightGrid {
        let (origin, nx, ny) = HeightGrid::layout(region, step_m);
        let inf = f64::INFINITY;
        let unknown = sign * inf;
        let warp = self.warp(region);
        let node_px: Vec<(f64, f64)> = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| warp.pixel(origin + step_m * Vec2::new(i as f64, j as f64)))
            .collect();
        // the disc's pixel box: the largest pixel density over the region, with a margin
        let reach_m = radius_m + step_m * std::f64::consts::SQRT_2;
        let mut density = (0.0f64, 0.0f64);
        for k in 0..=4 {
            for l in 0..=4 {
                let p = region.min + region.size() * Vec2::new(f64::from(k) / 4.0, f64::from(l) / 4.0);
                let (dc, dr) = self.pixels_per_m(p);
                density = (density.0.max(dc), density.1.max(dr));
            }
        }
        let all_unknown = || HeightGrid::new(origin, step_m, nx, ny, vec![unknown; nx * ny], unknown);
        if !(density.0.is_finite() && density.1.is_finite()) {
            return all_unknown();
        }
        let slack = 1.0 + 2.0 * WARP_TOLERANCE_PX;
        let wx = (reach_m * density.0 * 1.02 + slack).ceil() as usize;
        let wy = (reach_m * density.1 * 1.02 + slack).ceil() as usize;
        // the posts the nodes can read, with their windows
        let (mut c_lo, mut c_hi, mut r_lo, mut r_hi) = (inf, -inf, inf, -inf);
        for p in node_px.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
            c_lo = c_lo.min(p.0);
            c_hi = c_hi.max(p.0);
            r_lo = r_lo.min(p.1);
            r_hi = r_hi.max(p.1);
        }
        if !c_lo.is_finite() {
            return all_unknown();
        }
        let (w, h) = (self.dem.width() as i64, self.dem.height() as i64);
        // crop in post indices (may extend beyond the DEM: unknown there)
        let ci0 = c_lo.floor() as i64 - wx as i64 - 1;
        let ci1 = c_hi.ceil() as i64 + wx as i64 + 1;
        let ri0 = r_lo.floor() as i64 - wy as i64 - 1;
        let ri1 = r_hi.ceil() as i64 + wy as i64 + 1;
        let (cw, ch) = ((ci1 - ci0 + 1) as usize, (ri1 - ri0 + 1) as usize);
        let mut crop = vec![inf; cw * ch];
        for rr in 0..ch {
            let row = ri0 + rr as i64;
            if row < 0 || row >= h {
                continue;
            }
            for cc in 0..cw {
                let col = ci0 + cc as i64;
                if col < 0 || col >= w {
                    continue;
                }
                crop[rr * cw + cc] = self.dem.post(col as usize, row as usize).map_or(inf, |v| sign * v);
            }
        }
        // separable running maximum: rows, then columns
        let (mut pre, mut suf) = (Vec::new(), Vec::new());
        for rr in 0..ch {
            grid::running_max(&mut crop[rr * cw..(rr + 1) * cw], wx, inf, &mut pre, &mut suf);
        }
        let mut column = vec![0.0; ch];
        for cc in 0..cw {
            for rr in 0..ch {
                column[rr] = crop[rr * cw + cc];
            }
            grid::running_max(&mut column, wy, inf, &mut pre, &mut suf);
            for rr in 0..ch {
                crop[rr * cw + cc] = column[rr];
            }
        }
        let read = |col: i64, row: i64| -> f64 {
            let (cc, rr) = (col - ci0, row - ri0);
            if cc < 0 || rr < 0 || cc >= cw as i64 || rr >= ch as i64 {
                inf
            } else {
                crop[rr as usize * cw + cc as usize]
            }
        };
        let values = node_px
            .iter()
            .map(|&(c, r)| {
                if !(c.is_finite() && r.is_finite()) {
                    return unknown;
                }
                let (c0, r0) = (c.floor() as i64, r.floor() as i64);
                sign * read(c0, r0).max(read(c0 + 1, r0)).max(read(c0, r0 + 1)).max(read(c0 + 1, r0 + 1))
            })
            .collect();
        HeightGrid::new(origin, step_m, nx, ny, values, unknown)
    }

    /// Checks that the ground is known everywhere in `region`: inside the DEM's pixels and
    /// with data at every post of every cell there.
    ///
    /// # Errors
    /// [`TerrainError::NoData`] naming the first place (latitude, longitude and plane
    /// position) where it is not.
    pub fn check_covers(&self, region: &Aabb) -> Result<(), TerrainError> {
        let no_data = |p: Vec2, why: &str| {
            let at = self.frame.to_geo(p);
            TerrainError::NoData { at, x_km: p.x / 1e3, y_km: p.y / 1e3, why: why.into() }
        };
        // the region's rim inside the DEM (the map is nearly affine over a mission, so the
        // whole region is then inside), every 100 m
        let size = region.size();
        let n = ((size.x.max(size.y) / 100.0).ceil() as usize).clamp(4, 100_000);
        let (w, h) = (self.dem.width() as f64, self.dem.height() as f64);
        let inside = |(c, r): (f64, f64)| c >= -0.5 && c <= w - 0.5 && r >= -0.5 && r <= h - 0.5;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            for p in [
                Vec2::new(region.min.x + t * size.x, region.min.y),
                Vec2::new(region.min.x + t * size.x, region.max.y),
                Vec2::new(region.min.x, region.min.y + t * size.y),
                Vec2::new(region.max.x, region.min.y + t * size.y),
            ] {
                if !self.pixel_of(p).is_some_and(inside) {
                    return Err(no_data(p, "outside the DEM"));
                }
            }
        }
        // voids: posts without data whose cells meet the region
        let warp = self.warp(region);
        let corners =
            [region.min, Vec2::new(region.max.x, region.min.y), region.max, Vec2::new(region.min.x, region.max.y)];
        let px: Vec<(f64, f64)> = corners.iter().map(|p| warp.pixel(*p)).collect();
        let c0 = px.iter().map(|p| p.0).fold(f64::INFINITY, f64::min).floor().max(0.0) as usize;
        let c1 = (px.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max).ceil().max(0.0) as usize)
            .min(self.dem.width() - 1);
        let r0 = px.iter().map(|p| p.1).fold(f64::INFINITY, f64::min).floor().max(0.0) as usize;
        let r1 = (px.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max).ceil().max(0.0) as usize)
            .min(self.dem.height() - 1);
        let grow = region.size().max_element() * 1e-3 + 2.0 * self.meters_per_pixel();
        let reach = region.inflated(grow);
        for row in r0..=r1 {
            for col in c0..=c1 {
                if self.dem.post(col, row).is_some() {
                    continue;
                }
                let (x, y) = self.dem.transform().position(col as f64, row as f64);
                let Some((lon, lat)) = self.dem.crs().to_wgs84(x, y) else { continue };
                let p = self.frame.to_local_m(GeoPoint::new(lat, lon));
                if reach.contains(p) {
                    return Err(no_data(p, "a post without data (a void in the DEM)"));
                }
            }
        }
        Ok(())
    }

    /// A rough size of one pixel in metres (the larger side), at the plane's origin.
    #[must_use]
    pub fn meters_per_pixel(&self) -> f64 {
        let (dc, dr) = self.pixels_per_m(Vec2::ZERO);
        let m = 1.0 / dc.min(dr);
        if m.is_finite() { m } else { 0.0 }
    }
}

#[cfg(test)]
mod tests;
