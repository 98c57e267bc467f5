//! Static threats in three dimensions: a shape between a floor and a ceiling (a vertical
//! cylinder for a circle, a prism for a sector or polygon; the whole column without them),
//! and radars, exposed where the planner's masking surface says so.
//!
//! Queries on a straight 3-D chord `a + t(b − a)`, `t ∈ [0, 1]` (altitude linear in `t`):
//! the parameter intervals inside, each end with the outward normal of the boundary it
//! crosses there, so that a cost can differentiate the crossing the way the plane's chords
//! do (`∂t/∂a = −(1 − t)·n/(n·d)`).

use super::{Intervals, RadarMask, Shape};
use crate::geometry::{Aabb, Vec2, Vec3};
use crate::terrain::samples_keeping_sign;

/// A parameter interval of a chord inside a volume, with the outward normals of the
/// boundary at its ends (zero at `t = 0` or `1`, where the chord starts or ends inside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inside {
    /// Entry parameter.
    pub t0: f64,
    /// Exit parameter.
    pub t1: f64,
    /// Outward normal at the entry.
    pub n0: Vec3,
    /// Outward normal at the exit.
    pub n1: Vec3,
}

/// A static threat volume.
#[derive(Debug, Clone, PartialEq)]
pub enum Volume {
    /// `shape` between `floor_m` and `ceiling_m` above sea level (`−∞` and `+∞` for the
    /// whole column).
    Prism {
        /// Footprint.
        shape: Shape,
        /// Lowest altitude covered, m.
        floor_m: f64,
        /// Highest altitude covered, m.
        ceiling_m: f64,
    },
    /// A radar, through the planner's masking surface.
    Radar(std::sync::Arc<RadarMask>),
}

/// Margin of [`Volume::signed_distance_along`]'s bound, m: far above the rounding of a
/// footprint distance (nanometres at the planner's kilometres), far below a sample spacing.
const LIPSCHITZ_MARGIN_M: f64 = 1e-3;

/// Largest step along a chord between tests of a radar's surface, m.
const RADAR_STEP_M: f64 = 60.0;

impl Volume {
    /// A whole column over `shape`.
    #[must_use]
    pub fn column(shape: Shape) -> Self {
        Volume::Prism { shape, floor_m: f64::NEG_INFINITY, ceiling_m: f64::INFINITY }
    }

    /// The footprint's bounding box.
    #[must_use]
    pub fn footprint_box(&self) -> Aabb {
        match self {
            Volume::Prism { shape, .. } => shape.bounding_box(),
            Volume::Radar(m) => Aabb::around(m.planning().center_m(), m.planning().range_m()),
        }
    }

    /// The altitudes it can cover, `(lowest, highest)`, m.
    #[must_use]
    pub fn altitude_range_m(&self) -> (f64, f64) {
        match self {
            Volume::Prism { floor_m, ceiling_m, .. } => (*floor_m, *ceiling_m),
            Volume::Radar(m) => {
                let r = m.planning();
                let (f, c) = r.band_m();
                (f, c.min(r.antenna_m() + r.range_m()))
            }
        }
    }

    /// Whether the point `p` at altitude `z_m` is inside.
    #[must_use]
    pub fn contains(&self, p: Vec2, z_m: f64) -> bool {
        match self {
            Volume::Prism { shape, floor_m, ceiling_m } => z_m >= *floor_m && z_m <= *ceiling_m && shape.contains(p),
            Volume::Radar(m) => m.exposed(p, z_m),
        }
    }

    /// Signed distance (negative inside) for the keep-out rows, with its gradient: for a
    /// prism the larger of the horizontal signed distance and the vertical one (exact inside;
    /// outside a lower bound of the distance, which is `√(h² + v²)` at a corner). `None` for
    /// a radar, which has no distance a horizon keeps.
    #[must_use]
    pub fn signed_distance_with_gradient(&self, p: Vec2, z_m: f64) -> Option<(f64, Vec3)> {
        self.signed_distance_along(p, z_m, &mut None)
    }

    /// As [`Volume::signed_distance_with_gradient`], along a run of nearby points: `last`
    /// holds the last footprint distance computed and where (updated when one is). The
    /// footprint's signed distance is 1-Lipschitz, so where `last`'s distance plus the way
    /// from it is below the vertical gap, the gap is the answer and the footprint is not
    /// priced: under a floor or over a ceiling that spans the flight, nearly every sample.
    /// The answer is the one [`Volume::signed_distance_with_gradient`] gives (this with no
    /// run before `p`), bit for bit.
    #[must_use]
    pub fn signed_distance_along(&self, p: Vec2, z_m: f64, last: &mut Option<(Vec2, f64)>) -> Option<(f64, Vec3)> {
        let Volume::Prism { shape, floor_m, ceiling_m } = self else { return None };
        let (below, above) = (floor_m - z_m, z_m - ceiling_m);
        let (v, gz) = if below > above { (below, -1.0) } else { (above, 1.0) };
        if let Some((a, h)) = *last {
            // the margin covers the rounding of the footprint's distance and of the bound
            if h + (p - a).length() + LIPSCHITZ_MARGIN_M < v {
                return Some((v, Vec3::new(0.0, 0.0, gz)));
            }
        }
        let (h, g) = shape.signed_distance_with_gradient(p);
        *last = Some((p, h));
        Some(if v > h { (v, Vec3::new(0.0, 0.0, gz)) } else { (h, Vec3::new(g.x, g.y, 0.0)) })
    }

    /// The intervals of chord `a`–`b` inside, appended to `out` in order.
    pub fn inside(&self, a: Vec3, b: Vec3, scratch: &mut Intervals, out: &mut Vec<Inside>) {
        match self {
            Volume::Prism { shape, floor_m, ceiling_m } => {
                prism_inside(shape, *floor_m, *ceiling_m, a, b, scratch, out)
            }
            Volume::Radar(m) => radar_inside(m, a, b, out),
        }
    }
}

/// The parameter interval of `[lo, hi]` in which `z = za + t(zb − za)` lies, with normals.
fn band(za: f64, zb: f64, lo: f64, hi: f64) -> Option<(f64, Vec3, f64, Vec3)> {
    let dz = zb - za;
    if dz.abs() <= f64::MIN_POSITIVE {
        return (za >= lo && za <= hi).then_some((0.0, Vec3::ZERO, 1.0, Vec3::ZERO));
    }
    let (t_lo, t_hi) = ((lo - za) / dz, (hi - za) / dz);
    // entering through the floor when climbing, through the ceiling when descending
    let (mut t0, mut n0, mut t1, mut n1) = if dz > 0.0 {
        (t_lo, Vec3::new(0.0, 0.0, -1.0), t_hi, Vec3::new(0.0, 0.0, 1.0))
    } else {
        (t_hi, Vec3::new(0.0, 0.0, 1.0), t_lo, Vec3::new(0.0, 0.0, -1.0))
    };
    if !(t0 < 1.0 && t1 > 0.0) {
        return None;
    }
    if t0 <= 0.0 || !t0.is_finite() {
        (t0, n0) = (0.0, Vec3::ZERO);
    }
    if t1 >= 1.0 || !t1.is_finite() {
        (t1, n1) = (1.0, Vec3::ZERO);
    }
    Some((t0, n0, t1, n1))
}

fn prism_inside(
    shape: &Shape,
    floor: f64,
    ceiling: f64,
    a: Vec3,
    b: Vec3,
    scratch: &mut Intervals,
    out: &mut Vec<Inside>,
) {
    let Some((v0, vn0, v1, vn1)) = band(a.z, b.z, floor, ceiling) else { return };
    let (a2, b2) = (a.truncate(), b.truncate());
    scratch.clear();
    shape.inside_intervals(a2, b2, scratch);
    let normal = |t: f64| {
        if t <= 0.0 || t >= 1.0 {
            return Vec3::ZERO;
        }
        let n = shape.boundary_normal(a2.lerp(b2, t));
        Vec3::new(n.x, n.y, 0.0)
    };
    for (h0, h1) in scratch.iter() {
        let (t0, n0) = if v0 > h0 { (v0, vn0) } else { (h0, normal(h0)) };
        let (t1, n1) = if v1 < h1 { (v1, vn1) } else { (h1, normal(h1)) };
        if t1 > t0 {
            out.push(Inside { t0, t1, n0, n1 });
        }
    }
}

/// Roots of `f` on `[lo, hi]` bracketed by a sign change, by bisection to `1e-9`.
fn bisect(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = f(lo);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) >= 0.0) == (f_lo >= 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-9 {
            break;
        }
    }
    0.5 * (lo + hi)
}

fn radar_inside(mask: &RadarMask, a: Vec3, b: Vec3, out: &mut Vec<Inside>) {
    radar_inside_marched(mask, a, b, out, true);
}

/// [`radar_inside`], passing the samples a slope bound decides when `pass_bounded` (without
/// it every sample is read: the march the tests hold the passing one to).
fn radar_inside_marched(mask: &RadarMask, a: Vec3, b: Vec3, out: &mut Vec<Inside>, pass_bounded: bool) {
    let r = mask.planning();
    let d = b - a;
    // slant range: |a + t·d − c|² ≤ R², c the antenna
    let c = Vec3::new(r.center_m().x, r.center_m().y, r.antenna_m());
    let f0 = a - c;
    let (qa, qb, qc) = (d.length_squared(), f0.dot(d), f0.length_squared() - r.range_m() * r.range_m());
    let disc = qb * qb - qa * qc;
    let (mut s0, mut s1) = if qa <= f64::MIN_POSITIVE {
        if qc > 0.0 {
            return;
        }
        (0.0, 1.0)
    } else {
        if disc <= 0.0 {
            return;
        }
        ((-qb - disc.sqrt()) / qa, (-qb + disc.sqrt()) / qa)
    };
    if s1 <= 0.0 || s0 >= 1.0 {
        return;
    }
    let sphere_normal = |t: f64| (a + t * d - c).normalize_or_zero();
    let (mut sn0, mut sn1) = (sphere_normal(s0), sphere_normal(s1));
    if s0 <= 0.0 {
        (s0, sn0) = (0.0, Vec3::ZERO);
    }
    if s1 >= 1.0 {
        (s1, sn1) = (1.0, Vec3::ZERO);
    }
    let (floor, ceiling) = r.band_m();
    let Some((v0, vn0, v1, vn1)) = band(a.z, b.z, floor, ceiling) else { return };
    let (lo, nlo) = if v0 > s0 { (v0, vn0) } else { (s0, sn0) };
    let (hi, nhi) = if v1 < s1 { (v1, vn1) } else { (s1, sn1) };
    if hi <= lo {
        return;
    }
    // above the surface: f(t) = z(t) − M(p(t)) ≥ 0, sampled and bisected at sign changes
    let f = |t: f64| {
        let p = a + t * d;
        p.z - mask.lowest_seen_m(p.truncate()).0
    };
    let surface_normal = |t: f64| {
        let p = a + t * d;
        let (_, g) = mask.lowest_seen_m(p.truncate());
        Vec3::new(g.x, g.y, -1.0).normalize_or_zero()
    };
    let len = (hi - lo) * d.truncate().length();
    let steps = ((len / RADAR_STEP_M).ceil() as usize).clamp(1, 4096);
    let h = (hi - lo) / steps as f64;
    let t_at = |k: usize| if k == steps { hi } else { lo + k as f64 * h };
    // f changes by at most `slope·|d_xy|·h + |d_z|·h` a step where the surface's slope is
    // bounded: samples whose sign that already decides are passed, and the roots found are
    // those of the plain march (the same pairs of samples are bisected)
    let (dxy, dz) = (d.truncate().length(), d.z.abs());
    let passable = |t: f64, ft: f64| -> usize {
        if !pass_bounded {
            return 0;
        }
        let (slope, reach_m) = mask.slope_near((a + t * d).truncate());
        samples_keeping_sign(ft.abs(), slope, reach_m, h * dxy, h * dz)
    };
    let mut t_prev = lo;
    let mut f_prev = f(lo);
    let mut open = (f_prev >= 0.0).then_some((lo, nlo));
    let mut k = passable(lo, f_prev).saturating_add(1);
    if k > 1 {
        t_prev = t_at(k - 1);
    }
    while k <= steps {
        let t = t_at(k);
        let ft = f(t);
        if (ft >= 0.0) != (f_prev >= 0.0) {
            let root = bisect(&f, t_prev, t);
            match open.take() {
                Some((t0, n0)) => out.push(Inside { t0, t1: root, n0, n1: surface_normal(root) }),
                None => open = Some((root, surface_normal(root))),
            }
        }
        f_prev = ft;
        k = k.saturating_add(passable(t, ft)).saturating_add(1);
        t_prev = t_at(k - 1);
    }
    if let Some((t0, n0)) = open {
        out.push(Inside { t0, t1: hi, n0, n1: nhi });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::threat::{Circle, Radar};

    fn cylinder() -> Volume {
        Volume::Prism { shape: Shape::Circle(Circle::new(Vec2::ZERO, 1_000.0)), floor_m: 200.0, ceiling_m: 800.0 }
    }

    fn inside(v: &Volume, a: Vec3, b: Vec3) -> Vec<Inside> {
        let mut out = Vec::new();
        v.inside(a, b, &mut Intervals::new(), &mut out);
        out
    }

    #[test]
    fn a_chord_over_a_cylinder_misses_it_and_one_through_its_ceiling_enters() {
        let v = cylinder();
        assert!(inside(&v, Vec3::new(-2_000.0, 0.0, 900.0), Vec3::new(2_000.0, 0.0, 900.0)).is_empty());
        // level at 500 m: the horizontal crossing, normals along x
        let level = inside(&v, Vec3::new(-2_000.0, 0.0, 500.0), Vec3::new(2_000.0, 0.0, 500.0));
        assert_eq!(level.len(), 1);
        assert!((level[0].t0 - 0.25).abs() < 1e-12 && (level[0].t1 - 0.75).abs() < 1e-12);
        assert!((level[0].n0 - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-9);
        // descending from 1000 m to 0 across it: within the band for t in [0.2, 0.8], over
        // the disc for t in [0.25, 0.75], which binds
        let dive = inside(&v, Vec3::new(-2_000.0, 0.0, 1_000.0), Vec3::new(2_000.0, 0.0, 0.0));
        assert_eq!(dive.len(), 1);
        assert!((dive[0].t0 - 0.25).abs() < 1e-12, "{:?}", dive[0]);
        assert!((dive[0].t1 - 0.75).abs() < 1e-12);
        let steep = inside(&v, Vec3::new(-500.0, 0.0, 1_000.0), Vec3::new(500.0, 0.0, 0.0));
        assert!((steep[0].t0 - 0.2).abs() < 1e-12 && (steep[0].n0 - Vec3::Z).length() < 1e-12);
        assert!((steep[0].t1 - 0.8).abs() < 1e-12 && (steep[0].n1 + Vec3::Z).length() < 1e-12);
    }

    #[test]
    fn under_a_wide_floor_the_footprint_is_priced_once_along_a_run() {
        let v = Volume::Prism {
            shape: Shape::Circle(Circle::new(Vec2::ZERO, 20_000.0)),
            floor_m: 1_500.0,
            ceiling_m: 6_000.0,
        };
        let mut last = None;
        for k in 0..50 {
            let p = Vec2::new(-5_000.0 + 150.0 * f64::from(k), 300.0);
            let (d, g) = v.signed_distance_along(p, 1_400.0 - f64::from(k), &mut last).expect("prism");
            assert_eq!((d, g), (100.0 + f64::from(k), -Vec3::Z));
            // the first sample's footprint distance (15 km inside) bounds every later one
            assert_eq!(last.map(|(a, _)| a), Some(Vec2::new(-5_000.0, 300.0)));
        }
        // beside the footprint the horizontal distance decides, and is priced
        let p = Vec2::new(20_500.0, 0.0);
        let (d, _) = v.signed_distance_along(p, 1_400.0, &mut last).expect("prism");
        assert!((d - 500.0).abs() < 1e-9);
        assert_eq!(last.map(|(a, _)| a), Some(p));
    }

    #[test]
    fn the_keep_out_distance_is_vertical_above_and_horizontal_beside() {
        let v = cylinder();
        let (d, g) = v.signed_distance_with_gradient(Vec2::new(0.0, 0.0), 900.0).expect("prism");
        assert!((d - 100.0).abs() < 1e-12 && (g - Vec3::Z).length() < 1e-12);
        let (d, g) = v.signed_distance_with_gradient(Vec2::new(1_300.0, 0.0), 500.0).expect("prism");
        assert!((d - 300.0).abs() < 1e-9 && (g - Vec3::X).length() < 1e-9);
        let (d, _) = v.signed_distance_with_gradient(Vec2::new(900.0, 0.0), 750.0).expect("prism");
        assert!((d + 50.0).abs() < 1e-9, "inside: the nearest face is the ceiling, 50 m up: {d}");
    }

    #[test]
    fn a_radar_over_sea_level_sees_a_high_chord_and_not_a_low_one_beyond_its_horizon() {
        let r = Radar::new(Vec2::ZERO, 20.0, 0.0, 120_000.0, -0.5, -1e9, 1e9).expect("valid");
        let v = Volume::Radar(std::sync::Arc::new(RadarMask::sea_level(r)));
        // at 60 km, 95 m up: beyond the horizon (18.4 + 40.2 = 58.6 km), 6.6 m under the
        // lowest altitude seen there and so under the planner's margin too (at 100 m, 1.6 m
        // under it, the planner counts it as seen)
        let low = inside(&v, Vec3::new(60_000.0, -5_000.0, 95.0), Vec3::new(60_000.0, 5_000.0, 95.0));
        assert!(low.is_empty(), "{low:?}");
        let high = inside(&v, Vec3::new(60_000.0, -5_000.0, 2_000.0), Vec3::new(60_000.0, 5_000.0, 2_000.0));
        assert_eq!(high.len(), 1);
        assert!(high[0].t0 == 0.0 && high[0].t1 == 1.0);
        // a climb out of the horizon's shadow is seen from where it crosses the surface
        let climb = inside(&v, Vec3::new(80_000.0, 0.0, 50.0), Vec3::new(80_000.0, 1_000.0, 1_050.0));
        assert_eq!(climb.len(), 1);
        let t = climb[0].t0;
        let z = 50.0 + 1_000.0 * t;
        let y = 1_000.0 * t;
        let seen = RadarMask::sea_level(r).lowest_seen_m(Vec2::new(80_000.0, y)).0;
        assert!((z - seen).abs() < 1e-3, "{z} vs {seen}");
        assert!(climb[0].n0.z < 0.0);
    }

    #[test]
    fn the_march_that_passes_bounded_samples_finds_the_plain_march_s_stretches() {
        use crate::geo::{GeoPoint, LocalFrame, OriginSource};
        use crate::geometry::Aabb;
        use crate::terrain::{Terrain, synth};
        // hills with ripples a few hundred metres long, and a knife-edge ridge
        let hills = |p: Vec2| {
            let (x, y) = (p.x / 1000.0, p.y / 1000.0);
            let ridge = 700.0 * (1.0 - ((x - 6.0).abs() / 0.15)).max(0.0);
            300.0 + 250.0 * (0.31 * x).sin() * (0.23 * y).cos() + 40.0 * (3.1 * x + 2.3 * y).sin() + ridge
        };
        let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
        let region = Aabb::from_corners(Vec2::new(-16_000.0, -16_000.0), Vec2::new(16_000.0, 16_000.0));
        let terrain = Terrain::new(synth::dem_from_fn(&frame, &region, 100.0, hills), frame, "hills");
        let site = Vec2::new(-2_000.0, 1_000.0);
        let r = Radar::new(site, 20.0, hills(site), 14_000.0, 0.0, -1e9, 1e9).expect("valid");
        let r = r.with_site_ground_m(terrain.height_m(site).expect("covered"));
        let mask = RadarMask::over_terrain(r, &terrain, 150.0);
        let (mut crossings, mut fewer_reads) = (0, 0);
        for k in 0..300 {
            // chords of 1 to 12 km at the surface's heights, level, climbing and diving
            let a_deg = k as f64 * 137.5;
            let p = site + (1_000.0 + (k as f64 * 331.0) % 12_000.0) * Vec2::new(a_deg.cos(), a_deg.sin());
            let dir = Vec2::new((a_deg * 0.7).cos(), (a_deg * 0.7).sin());
            let q = p + (1_000.0 + (k as f64 * 577.0) % 11_000.0) * dir;
            let z0 = mask.lowest_seen_m(p).0.min(3_000.0) + ((k % 7) as f64 - 3.0) * 60.0;
            let z1 = z0 + ((k % 5) as f64 - 2.0) * 150.0;
            let (a, b) = (Vec3::new(p.x, p.y, z0), Vec3::new(q.x, q.y, z1));
            let (mut passing, mut plain) = (Vec::new(), Vec::new());
            radar_inside_marched(&mask, a, b, &mut passing, true);
            radar_inside_marched(&mask, a, b, &mut plain, false);
            assert_eq!(passing, plain, "chord {a} to {b}");
            crossings += plain.len();
            let (bound, reach_m) = mask.slope_near(p);
            fewer_reads += usize::from(bound.is_finite() && reach_m > 0.0);
        }
        // the chords do cross the surface, and the bound is known where they start
        assert!(crossings > 100, "too few crossings to test: {crossings}");
        assert!(fewer_reads > 150, "the slope bound is rarely known: {fewer_reads}");
    }
}
