//! The exact mission cost in three dimensions: `C = L + λ·E` with `L` the 3-D length flown
//! and `E` the 3-D length inside threat volumes (prisms between floor and ceiling, and
//! radars), for straight chords and for Bézier segments with their altitude profile
//! flattened into chords. The plane's version is [`super::terms::ChordCost`]; this one is
//! used where altitude is planned.
//!
//! Gradients as in the plane: a crossing parameter `t` of a chord `a + t·d` with a boundary
//! of outward normal `n` (now a 3-D normal: a wall, a floor or ceiling, a radar's surface or
//! its range) moves as `∂t/∂a = −(1 − t)·n/(n·d)`, `∂t/∂b = −t·n/(n·d)`, with `|n·d|` floored
//! at [`super::terms::GRAZING_FLOOR`]`·|d|`.

use super::terms::{GRAZING_FLOOR, SegmentCost};
use crate::geometry::{Aabb, QuadBezier, Vec2, Vec3};
use crate::scenario::Goal;
use crate::threat::{Inside, Intervals, Volume};
use std::cell::RefCell;

/// Exact 3-D cost over a set of nearby threat volumes.
#[derive(Debug, Clone)]
pub struct VolumeCost {
    volumes: Vec<(Volume, Aabb, (f64, f64))>,
    exposure_weight: f64,
    goal: Goal,
    scratch: RefCell<(Intervals, Vec<Inside>)>,
}

fn crossing_derivative(t: f64, n: Vec3, d: Vec3) -> (Vec3, Vec3) {
    let len = d.length();
    let mut den = n.dot(d);
    let floor = GRAZING_FLOOR * len;
    if den.abs() < floor {
        den = if den < 0.0 { -floor } else { floor };
    }
    (-(1.0 - t) * n / den, -t * n / den)
}

/// The 3-D quadratic Bézier of a plane curve with the altitude control values `z`.
#[must_use]
pub fn point3(curve: &QuadBezier, z: &[f64; 3], u: f64) -> Vec3 {
    let p = curve.point(u);
    Vec3::new(p.x, p.y, altitude_at(z, u))
}

/// The altitude of a segment with altitude control values `z` at parameter `u`, m.
#[must_use]
#[inline]
pub fn altitude_at(z: &[f64; 3], u: f64) -> f64 {
    let v = 1.0 - u;
    v * v * z[0] + 2.0 * u * v * z[1] + u * u * z[2]
}

impl VolumeCost {
    /// Cost over `volumes` (only those near the region of interest need be given), with
    /// exposure weight λ and the arrival circle `goal` (a column: arrival is by position).
    #[must_use]
    pub fn new(volumes: Vec<Volume>, exposure_weight: f64, goal: Goal) -> Self {
        let volumes = volumes
            .into_iter()
            .map(|v| {
                let (b, z) = (v.footprint_box(), v.altitude_range_m());
                (v, b, z)
            })
            .collect();
        Self { volumes, exposure_weight, goal, scratch: RefCell::new((Intervals::new(), Vec::new())) }
    }

    /// The arrival circle.
    #[must_use]
    pub fn goal(&self) -> Goal {
        self.goal
    }

    /// The volumes.
    pub fn volumes(&self) -> impl Iterator<Item = &Volume> {
        self.volumes.iter().map(|v| &v.0)
    }

    /// Length of chord `a`–`b` inside the volumes, summed over volumes, m.
    #[must_use]
    pub fn inside_length_m(&self, a: Vec3, b: Vec3) -> f64 {
        let len = a.distance(b);
        let mut total = 0.0;
        self.for_each_inside(a, b, |iv| total += (iv.t1 - iv.t0) * len);
        total
    }

    fn for_each_inside(&self, a: Vec3, b: Vec3, mut f: impl FnMut(&Inside)) {
        let bbox = Aabb::from_corners(a.truncate(), b.truncate());
        let (zlo, zhi) = (a.z.min(b.z), a.z.max(b.z));
        let mut guard = self.scratch.borrow_mut();
        let (iv, out) = &mut *guard;
        for (v, vb, (lo, hi)) in &self.volumes {
            if !vb.intersects(&bbox) || zhi < *lo || zlo > *hi {
                continue;
            }
            out.clear();
            v.inside(a, b, iv, out);
            for x in out.iter() {
                f(x);
            }
        }
    }

    /// Exact cost of chord `a`–`b`, m: its 3-D length plus λ times its length inside the
    /// volumes. Adds `∂/∂a` and `∂/∂b` into `grad` when given.
    pub fn chord(&self, a: Vec3, b: Vec3, grad: Option<(&mut Vec3, &mut Vec3)>) -> f64 {
        let d = b - a;
        let len = d.length();
        if len <= 1e-9 {
            return 0.0;
        }
        let unit = d / len;
        let w = self.exposure_weight;
        let mut frac = 0.0;
        let (mut ga, mut gb) = (Vec3::ZERO, Vec3::ZERO);
        let want = grad.is_some();
        self.for_each_inside(a, b, |iv| {
            frac += iv.t1 - iv.t0;
            if want {
                for (t, n, sign) in [(iv.t0, iv.n0, -1.0), (iv.t1, iv.n1, 1.0)] {
                    if t <= 0.0 || t >= 1.0 || n == Vec3::ZERO {
                        continue;
                    }
                    let (dta, dtb) = crossing_derivative(t, n, d);
                    ga += w * len * sign * dta;
                    gb += w * len * sign * dtb;
                }
            }
        });
        if let Some((pa, pb)) = grad {
            let k = 1.0 + w * frac;
            *pa += ga - k * unit;
            *pb += gb + k * unit;
        }
        len * (1.0 + w * frac)
    }

    /// Parameter at which chord `a`–`b` first enters the arrival circle (by position), if
    /// it does and `a` is outside it.
    #[must_use]
    pub fn goal_entry(&self, a: Vec3, b: Vec3) -> Option<f64> {
        let g = self.goal;
        let (a2, b2) = (a.truncate(), b.truncate());
        if g.contains(a2) {
            return None;
        }
        let d = b2 - a2;
        let f = a2 - g.center_m;
        let qa = d.length_squared();
        let qb = f.dot(d);
        let qc = f.length_squared() - g.radius_m * g.radius_m;
        let disc = qb * qb - qa * qc;
        if qa <= f64::MIN_POSITIVE || disc < 0.0 {
            return None;
        }
        let t = (-qb - disc.sqrt()) / qa;
        (0.0..=1.0).contains(&t).then_some(t)
    }

    /// Cost of chord `a`–`b` cut at its entry into the arrival circle at `t`, with gradient.
    fn cut_chord(&self, a: Vec3, b: Vec3, t: f64, grad: Option<(&mut Vec3, &mut Vec3)>) -> f64 {
        let d = b - a;
        let e = a + t * d;
        let Some((pa, pb)) = grad else {
            return self.chord(a, e, None);
        };
        let (mut ga, mut ge) = (Vec3::ZERO, Vec3::ZERO);
        let cost = self.chord(a, e, Some((&mut ga, &mut ge)));
        let n2 = (e.truncate() - self.goal.center_m).normalize_or_zero();
        let n = Vec3::new(n2.x, n2.y, 0.0);
        let (dta, dtb) = crossing_derivative(t, n, Vec3::new(d.x, d.y, 0.0));
        let ged = ge.dot(d);
        *pa += ga + (1.0 - t) * ge + ged * dta;
        *pb += t * ge + ged * dtb;
        cost
    }

    /// Cost of a segment: the plane curve `curve` with the altitude control values `z`
    /// (a quadratic Bézier in 3-D), flattened into `chords` equal-parameter chords and cut at
    /// the arrival circle. When `grad` is given, adds `∂cost/∂P` and `∂length/∂P` of the
    /// three 3-D control points into it.
    pub fn bezier(
        &self,
        curve: &QuadBezier,
        z: &[f64; 3],
        chords: usize,
        mut grad: Option<(&mut [Vec3; 3], &mut [Vec3; 3])>,
    ) -> SegmentCost {
        let m = chords.max(1);
        let mut out = SegmentCost { cost_m: 0.0, length_m: 0.0, arrived: false };
        let basis = |u: f64| {
            let v = 1.0 - u;
            [v * v, 2.0 * u * v, u * u]
        };
        let mut a = point3(curve, z, 0.0);
        for j in 0..m {
            let (u0, u1) = (j as f64 / m as f64, (j + 1) as f64 / m as f64);
            let b = point3(curve, z, u1);
            let entry = self.goal_entry(a, b);
            let (mut ga, mut gb) = (Vec3::ZERO, Vec3::ZERO);
            let want = grad.is_some();
            let (cost, length) = match entry {
                Some(t) => (self.cut_chord(a, b, t, want.then_some((&mut ga, &mut gb))), t * a.distance(b)),
                None => (self.chord(a, b, want.then_some((&mut ga, &mut gb))), a.distance(b)),
            };
            out.cost_m += cost;
            out.length_m += length;
            if let Some((gc, gl)) = grad.as_mut() {
                let (ba, bb) = (basis(u0), basis(u1));
                let d = b - a;
                let len = d.length();
                let (mut la, mut lb) = (Vec3::ZERO, Vec3::ZERO);
                if len > 1e-9 {
                    let unit = d / len;
                    match entry {
                        Some(t) => {
                            let n2 = (a.truncate() + t * d.truncate() - self.goal.center_m).normalize_or_zero();
                            let n = Vec3::new(n2.x, n2.y, 0.0);
                            let (dta, dtb) = crossing_derivative(t, n, Vec3::new(d.x, d.y, 0.0));
                            la = -t * unit + len * dta;
                            lb = t * unit + len * dtb;
                        }
                        None => {
                            la = -unit;
                            lb = unit;
                        }
                    }
                }
                for c in 0..3 {
                    gc[c] += ba[c] * ga + bb[c] * gb;
                    gl[c] += ba[c] * la + bb[c] * lb;
                }
            }
            if entry.is_some() {
                out.arrived = true;
                break;
            }
            a = b;
        }
        out
    }

    /// Cost of flying straight from `p` at its altitude into the arrival circle, to the point
    /// a little inside the rim nearest `p`; adds its gradient into `grad` when given. Zero
    /// inside the circle.
    pub fn to_goal(&self, p: Vec3, grad: Option<&mut Vec3>) -> f64 {
        let g = self.goal;
        let off = p.truncate() - g.center_m;
        let dist = off.length();
        if dist <= g.radius_m {
            return 0.0;
        }
        let u = off / dist;
        let inset = g.aim_radius_m();
        let q2 = g.center_m + inset * u;
        let q = Vec3::new(q2.x, q2.y, p.z);
        let Some(gp) = grad else {
            return self.chord(p, q, None);
        };
        let (mut ga, mut gq) = (Vec3::ZERO, Vec3::ZERO);
        let cost = self.chord(p, q, Some((&mut ga, &mut gq)));
        // dq/dp: (r/|off|)(I − u uᵀ) in the plane, and q follows p's altitude
        let k = inset / dist;
        let gq2 = Vec2::new(gq.x, gq.y);
        let horizontal = k * (gq2 - gq2.dot(u) * u);
        *gp += ga + Vec3::new(horizontal.x, horizontal.y, gq.z);
        cost
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::threat::{Circle, Radar, RadarMask, Sector, Shape};
    use approx::assert_relative_eq;

    fn cost() -> VolumeCost {
        VolumeCost::new(
            vec![
                Volume::Prism {
                    shape: Shape::Circle(Circle::new(Vec2::ZERO, 10_000.0)),
                    floor_m: 0.0,
                    ceiling_m: 1_200.0,
                },
                Volume::Prism {
                    shape: Shape::Sector(Sector::new(Vec2::new(20_000.0, 12_000.0), 8_000.0, 3.5, 1.8)),
                    floor_m: 1_500.0,
                    ceiling_m: 4_000.0,
                },
                Volume::column(Shape::Circle(Circle::new(Vec2::new(-12_000.0, 15_000.0), 4_000.0))),
                Volume::Radar(std::sync::Arc::new(RadarMask::sea_level(
                    Radar::new(Vec2::new(30_000.0, -40_000.0), 25.0, 0.0, 40_000.0, 2f64.to_radians(), 0.0, 10_000.0)
                        .expect("valid"),
                ))),
            ],
            10.0,
            Goal { center_m: Vec2::new(50_000.0, 0.0), radius_m: 5_000.0 },
        )
    }

    #[test]
    fn a_chord_over_a_low_ceiling_costs_its_length_and_one_through_it_its_exposure() {
        let c = cost();
        let over = c.chord(Vec3::new(-20_000.0, 0.0, 1_300.0), Vec3::new(9_000.0, -1_000.0, 1_300.0), None);
        assert_relative_eq!(over, 29_000f64.hypot(1_000.0), max_relative = 1e-12);
        let through = c.chord(Vec3::new(-20_000.0, 0.0, 500.0), Vec3::new(20_000.0, 0.0, 500.0), None);
        assert_relative_eq!(through, 40_000.0 + 10.0 * 20_000.0, max_relative = 1e-12);
        // climbing across the ceiling: exposed until the ceiling, 3-D lengths
        let (a, b) = (Vec3::new(-10_000.0, 0.0, 700.0), Vec3::new(0.0, 0.0, 1_700.0));
        let inside = c.inside_length_m(a, b);
        assert_relative_eq!(inside, 0.5 * a.distance(b), max_relative = 1e-9);
    }

    #[test]
    fn gradients_match_finite_differences() {
        let c = cost();
        let h = 0.01;
        let pairs = [
            (Vec3::new(-14_000.0, 6_000.0, 600.0), Vec3::new(45_000.0, 2_000.0, 1_900.0)),
            (Vec3::new(9_000.0, 20_000.0, 2_500.0), Vec3::new(26_000.0, 5_000.0, 900.0)),
            (Vec3::new(-3_000.0, 10_000.0, 300.0), Vec3::new(8_000.0, 21_000.0, 1_400.0)),
            (Vec3::new(-16_000.0, 13_000.0, 100.0), Vec3::new(-7_000.0, 16_000.0, 200.0)),
            (Vec3::new(20_000.0, -30_000.0, 100.0), Vec3::new(40_000.0, -5_000.0, 3_000.0)),
            // across the radar's elevation limit, level and climbing
            (Vec3::new(30_000.0, -20_000.0, 300.0), Vec3::new(30_500.0, -35_000.0, 300.0)),
            (Vec3::new(31_000.0, -15_000.0, 200.0), Vec3::new(29_000.0, -30_000.0, 900.0)),
        ];
        for (a, b) in &pairs[5..] {
            let inside = c.inside_length_m(*a, *b);
            assert!(inside > 100.0 && inside < a.distance(*b) - 100.0, "the radar's surface is crossed: {inside}");
        }
        for (a, b) in pairs {
            let (mut ga, mut gb) = (Vec3::ZERO, Vec3::ZERO);
            c.chord(a, b, Some((&mut ga, &mut gb)));
            for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                let fa = (c.chord(a + h * axis, b, None) - c.chord(a - h * axis, b, None)) / (2.0 * h);
                let fb = (c.chord(a, b + h * axis, None) - c.chord(a, b - h * axis, None)) / (2.0 * h);
                // the radar's surface is bisected to 1e-9 of the chord: a looser tolerance
                assert_relative_eq!(ga.dot(axis), fa, epsilon = 2e-2, max_relative = 1e-3);
                assert_relative_eq!(gb.dot(axis), fb, epsilon = 2e-2, max_relative = 1e-3);
            }
        }
        let curve =
            QuadBezier::new(Vec2::new(-15_000.0, 3_000.0), Vec2::new(20_000.0, 16_000.0), Vec2::new(52_000.0, 2_000.0));
        let z = [800.0, 2_000.0, 1_000.0];
        let mut gc = [Vec3::ZERO; 3];
        let mut gl = [Vec3::ZERO; 3];
        c.bezier(&curve, &z, 16, Some((&mut gc, &mut gl)));
        for k in 0..3 {
            for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                let bump = |s: f64| {
                    let mut q = [curve.p0, curve.p1, curve.p2];
                    let mut zz = z;
                    q[k] += s * h * axis.truncate();
                    zz[k] += s * h * axis.z;
                    c.bezier(&QuadBezier::new(q[0], q[1], q[2]), &zz, 16, None)
                };
                let (p, m) = (bump(1.0), bump(-1.0));
                assert_relative_eq!(
                    gc[k].dot(axis),
                    (p.cost_m - m.cost_m) / (2.0 * h),
                    epsilon = 2e-2,
                    max_relative = 1e-3
                );
                assert_relative_eq!(
                    gl[k].dot(axis),
                    (p.length_m - m.length_m) / (2.0 * h),
                    epsilon = 1e-6,
                    max_relative = 1e-6
                );
            }
        }
        let p = Vec3::new(30_000.0, 9_000.0, 1_000.0);
        let mut gp = Vec3::ZERO;
        c.to_goal(p, Some(&mut gp));
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            let fd = (c.to_goal(p + h * axis, None) - c.to_goal(p - h * axis, None)) / (2.0 * h);
            assert_relative_eq!(gp.dot(axis), fd, epsilon = 1e-4, max_relative = 1e-5);
        }
    }
}
