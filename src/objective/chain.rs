//! The decision vector of one horizon and the C1 chain of segments it describes.
//!
//! Variables, three per segment `i`: the scaled end point `(x_i, y_i)` and the scaled duration
//! `τ_i`, with `P2_i = p0 + L·(x_i, y_i)` and `T_i = T_nom·τ_i` (`L`, `T_nom` the nominal segment
//! length and time, so every variable is of order one for the solver). The remaining control
//! points follow from continuity, which therefore holds exactly rather than up to a solver
//! tolerance (paper eq. 6 with durations made explicit):
//!
//! - `P0_1` is the current position, `P1_1 = p0 + v0·T_1/2` (the current velocity);
//! - `P0_i = P2_{i−1}` and `P1_i = P0_i + (T_i/T_{i−1})(P2_{i−1} − P1_{i−1})`, i.e. the velocity
//!   `2(P1_i − P0_i)/T_i` at the start of segment `i` equals `2(P2_{i−1} − P1_{i−1})/T_{i−1}` at
//!   the end of segment `i−1`.
//!
//! Alongside each control point the chain carries its Jacobian with respect to the decision
//! vector (forward mode), so every term can chain its partial derivatives into a gradient.
//!
//! Where altitude is planned ([`ChainFrame::vertical`]), the vector gains one variable per
//! segment after all the others, the scaled end altitude `ζ_i`, with `z(P2_i) = z0 + Z·ζ_i`;
//! the altitudes of the other control points follow from the same continuity, so each
//! segment is a quadratic Bézier in three dimensions whose vertical speed is continuous too.
//! The plane's variables keep their places, so a chain without altitude is exactly the
//! plane's.

use crate::geometry::{QuadBezier, TimedBezier, Vec2};

/// Most segments per horizon.
pub const MAX_SEGMENTS: usize = 6;
/// Most decision variables (four per segment with altitude).
pub const MAX_VARS: usize = 4 * MAX_SEGMENTS;

/// Derivatives of an altitude with respect to the decision variables.
pub type AltitudeJacobian = [f64; MAX_VARS];

/// Where the altitude of a horizon's chain starts, and its scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalFrame {
    /// Altitude at the start of the horizon, m above sea level.
    pub z0_m: f64,
    /// Vertical speed at the start, m/s (positive up).
    pub vz0_mps: f64,
    /// Scale of the altitude variables, m.
    pub scale_m: f64,
}

/// Jacobian of a point: rows `d(x)/dvar` and `d(y)/dvar`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointJacobian {
    /// Derivatives of the x coordinate.
    pub dx: [f64; MAX_VARS],
    /// Derivatives of the y coordinate.
    pub dy: [f64; MAX_VARS],
}

impl PointJacobian {
    /// All zeros.
    pub const ZERO: PointJacobian = PointJacobian { dx: [0.0; MAX_VARS], dy: [0.0; MAX_VARS] };

    /// Adds `gradient · J` (a row vector) into `out`.
    pub fn accumulate(&self, gradient: Vec2, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o += gradient.x * self.dx[k] + gradient.y * self.dy[k];
        }
    }
}

/// One segment of the chain with the Jacobians of its control points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainSegment {
    /// Start point.
    pub p0: Vec2,
    /// Control point.
    pub p1: Vec2,
    /// End point.
    pub p2: Vec2,
    /// Duration, s.
    pub duration_s: f64,
    /// Start time, s.
    pub t0_s: f64,
    /// Jacobian of `p0`.
    pub j0: PointJacobian,
    /// Jacobian of `p1`.
    pub j1: PointJacobian,
    /// Jacobian of `p2`.
    pub j2: PointJacobian,
    /// Altitudes of the three control points, m (constant without [`ChainFrame::vertical`]).
    pub z: [f64; 3],
    /// Their Jacobians (zero without [`ChainFrame::vertical`]).
    pub jz: [AltitudeJacobian; 3],
}

impl ChainSegment {
    /// The segment as a timed curve.
    #[must_use]
    pub fn timed(&self) -> TimedBezier {
        TimedBezier::new(QuadBezier::new(self.p0, self.p1, self.p2), self.t0_s, self.duration_s).with_altitude(self.z)
    }
}

/// Fixed data of a horizon's chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainFrame {
    /// Position at the start of the horizon, m.
    pub p0_m: Vec2,
    /// Velocity at the start of the horizon, m/s.
    pub v0_mps: Vec2,
    /// Time at the start of the horizon, s.
    pub t0_s: f64,
    /// Number of segments.
    pub segments: usize,
    /// Length scale of the position variables, m.
    pub length_scale_m: f64,
    /// Time scale of the duration variables, s.
    pub time_scale_s: f64,
    /// The altitude, when it is planned.
    pub vertical: Option<VerticalFrame>,
}

impl ChainFrame {
    /// Number of decision variables.
    #[must_use]
    pub fn dimension(&self) -> usize {
        if self.vertical.is_some() { 4 * self.segments } else { 3 * self.segments }
    }

    /// Index of the first variable of segment `i` (`x_i`; then `y_i`, `τ_i`).
    #[must_use]
    pub fn var(i: usize) -> usize {
        3 * i
    }

    /// Index of the altitude variable `ζ_i` of segment `i` (with [`ChainFrame::vertical`]).
    #[must_use]
    pub fn z_var(&self, i: usize) -> usize {
        3 * self.segments + i
    }

    /// Decision vector placing segment ends at `ends` with `durations_s` (at the start's
    /// altitude, where altitude is planned).
    #[must_use]
    pub fn encode(&self, ends: &[Vec2], durations_s: &[f64]) -> Vec<f64> {
        let z0 = self.vertical.map_or(0.0, |v| v.z0_m);
        self.encode3(ends, &vec![z0; ends.len()], durations_s)
    }

    /// Decision vector placing segment ends at `ends` and altitudes `z_m` with
    /// `durations_s` (the altitudes are ignored where altitude is not planned).
    #[must_use]
    pub fn encode3(&self, ends: &[Vec2], z_m: &[f64], durations_s: &[f64]) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.dimension());
        for (e, t) in ends.iter().zip(durations_s) {
            let d = (*e - self.p0_m) / self.length_scale_m;
            x.extend_from_slice(&[d.x, d.y, t / self.time_scale_s]);
        }
        if let Some(v) = self.vertical {
            x.extend(z_m.iter().take(ends.len()).map(|z| (z - v.z0_m) / v.scale_m));
        }
        x
    }

    /// Builds the chain for decision vector `x` into `out` (cleared first).
    pub fn build(&self, x: &[f64], out: &mut Vec<ChainSegment>) {
        out.clear();
        let (ls, ts) = (self.length_scale_m, self.time_scale_s);
        let mut t0 = self.t0_s;
        for i in 0..self.segments {
            let vi = Self::var(i);
            let duration = ts * x[vi + 2];
            let p2 = self.p0_m + ls * Vec2::new(x[vi], x[vi + 1]);
            let mut j2 = PointJacobian::ZERO;
            j2.dx[vi] = ls;
            j2.dy[vi + 1] = ls;
            let seg = if i == 0 {
                let mut j1 = PointJacobian::ZERO;
                j1.dx[vi + 2] = 0.5 * self.v0_mps.x * ts;
                j1.dy[vi + 2] = 0.5 * self.v0_mps.y * ts;
                ChainSegment {
                    p0: self.p0_m,
                    p1: self.p0_m + 0.5 * duration * self.v0_mps,
                    p2,
                    duration_s: duration,
                    t0_s: t0,
                    j0: PointJacobian::ZERO,
                    j1,
                    j2,
                    z: [0.0; 3],
                    jz: [[0.0; MAX_VARS]; 3],
                }
            } else {
                let prev = out[i - 1];
                let ratio = duration / prev.duration_s;
                let d = prev.p2 - prev.p1;
                let mut j1 = prev.j2;
                for k in 0..MAX_VARS {
                    j1.dx[k] += ratio * (prev.j2.dx[k] - prev.j1.dx[k]);
                    j1.dy[k] += ratio * (prev.j2.dy[k] - prev.j1.dy[k]);
                }
                // d(ratio)/dτ_i = T_nom / T_{i−1};  d(ratio)/dτ_{i−1} = −T_i T_nom / T_{i−1}²
                let dr_self = ts / prev.duration_s;
                let dr_prev = -duration * ts / (prev.duration_s * prev.duration_s);
                let vp = Self::var(i - 1) + 2;
                j1.dx[vi + 2] += d.x * dr_self;
                j1.dy[vi + 2] += d.y * dr_self;
                j1.dx[vp] += d.x * dr_prev;
                j1.dy[vp] += d.y * dr_prev;
                ChainSegment {
                    p0: prev.p2,
                    p1: prev.p2 + ratio * d,
                    p2,
                    duration_s: duration,
                    t0_s: t0,
                    j0: prev.j2,
                    j1,
                    j2,
                    z: [0.0; 3],
                    jz: [[0.0; MAX_VARS]; 3],
                }
            };
            t0 += duration;
            out.push(seg);
        }
        if let Some(v) = self.vertical {
            self.build_altitude(x, &v, out);
        }
    }

    /// The altitudes of a built chain's control points, with the same continuity as the
    /// plane's: `z1_1 = z0 + vz0·T_1/2`, `z1_i = z2_{i−1} + (T_i/T_{i−1})(z2_{i−1} − z1_{i−1})`.
    fn build_altitude(&self, x: &[f64], v: &VerticalFrame, out: &mut [ChainSegment]) {
        let ts = self.time_scale_s;
        for i in 0..out.len() {
            let zi = self.z_var(i);
            let vt = Self::var(i) + 2;
            let mut jz2 = [0.0; MAX_VARS];
            jz2[zi] = v.scale_m;
            let z2 = v.z0_m + v.scale_m * x[zi];
            let (z, jz) = if i == 0 {
                let mut jz1 = [0.0; MAX_VARS];
                jz1[vt] = 0.5 * v.vz0_mps * ts;
                ([v.z0_m, v.z0_m + 0.5 * out[0].duration_s * v.vz0_mps, z2], [[0.0; MAX_VARS], jz1, jz2])
            } else {
                let prev = &out[i - 1];
                let ratio = out[i].duration_s / prev.duration_s;
                let dz = prev.z[2] - prev.z[1];
                let mut jz1 = prev.jz[2];
                for ((j, p2), p1) in jz1.iter_mut().zip(&prev.jz[2]).zip(&prev.jz[1]) {
                    *j += ratio * (p2 - p1);
                }
                let dr_self = ts / prev.duration_s;
                let dr_prev = -out[i].duration_s * ts / (prev.duration_s * prev.duration_s);
                jz1[vt] += dz * dr_self;
                jz1[Self::var(i - 1) + 2] += dz * dr_prev;
                ([prev.z[2], prev.z[2] + ratio * dz, z2], [prev.jz[2], jz1, jz2])
            };
            out[i].z = z;
            out[i].jz = jz;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn frame() -> ChainFrame {
        ChainFrame {
            p0_m: Vec2::new(100.0, -50.0),
            v0_mps: Vec2::new(30.0, 10.0),
            t0_s: 12.0,
            segments: 3,
            length_scale_m: 5000.0,
            time_scale_s: 150.0,
            vertical: None,
        }
    }

    fn x0() -> Vec<f64> {
        vec![0.9, 0.4, 1.1, 1.7, 1.2, 0.8, 2.1, 2.4, 1.3]
    }

    fn frame3() -> ChainFrame {
        ChainFrame { vertical: Some(VerticalFrame { z0_m: 800.0, vz0_mps: 2.0, scale_m: 700.0 }), ..frame() }
    }

    fn x3() -> Vec<f64> {
        let mut x = x0();
        x.extend_from_slice(&[0.3, -0.2, 0.5]);
        x
    }

    #[test]
    fn altitude_is_c1_in_time_and_its_jacobians_match_finite_differences() {
        let f = frame3();
        let x = x3();
        let mut segs = Vec::new();
        f.build(&x, &mut segs);
        let timed: Vec<_> = segs.iter().map(ChainSegment::timed).collect();
        assert!((timed[0].climb_rate_mps(0.0) - 2.0).abs() < 1e-12);
        assert!((timed[0].altitude_m(0.0) - 800.0).abs() < 1e-12);
        for w in timed.windows(2) {
            assert!((w[0].climb_rate_mps(1.0) - w[1].climb_rate_mps(0.0)).abs() < 1e-9);
            assert!((w[0].altitude_m(1.0) - w[1].altitude_m(0.0)).abs() < 1e-9);
        }
        assert!((segs[2].z[2] - (800.0 + 700.0 * 0.5)).abs() < 1e-9);
        let h = 1e-6;
        for k in 0..f.dimension() {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let (mut sp, mut sm) = (Vec::new(), Vec::new());
            f.build(&xp, &mut sp);
            f.build(&xm, &mut sm);
            for i in 0..3 {
                for c in 0..3 {
                    let fd = (sp[i].z[c] - sm[i].z[c]) / (2.0 * h);
                    assert_relative_eq!(segs[i].jz[c][k], fd, epsilon = 1e-4, max_relative = 1e-6);
                }
            }
        }
        // the plane's part is the plane's chain
        let mut plane = Vec::new();
        frame().build(&x0(), &mut plane);
        for (a, b) in plane.iter().zip(&segs) {
            assert_eq!((a.p0, a.p1, a.p2, a.duration_s), (b.p0, b.p1, b.p2, b.duration_s));
        }
        let enc = f.encode3(
            &[segs[0].p2, segs[1].p2, segs[2].p2],
            &[segs[0].z[2], segs[1].z[2], segs[2].z[2]],
            &[segs[0].duration_s, segs[1].duration_s, segs[2].duration_s],
        );
        for (a, b) in enc.iter().zip(x3()) {
            assert_relative_eq!(*a, b, epsilon = 1e-12);
        }
    }

    #[test]
    fn chain_is_c1_in_time_and_starts_with_the_current_velocity() {
        let f = frame();
        let mut segs = Vec::new();
        f.build(&x0(), &mut segs);
        let timed: Vec<_> = segs.iter().map(ChainSegment::timed).collect();
        assert!((timed[0].velocity(0.0) - f.v0_mps).length() < 1e-12);
        for w in timed.windows(2) {
            let (dv, dp) = w[0].join_error(&w[1]);
            assert!(dv < 1e-9 && dp < 1e-9);
            assert_relative_eq!(w[0].t1_s(), w[1].t0_s);
        }
        let enc = f.encode(
            &[segs[0].p2, segs[1].p2, segs[2].p2],
            &[segs[0].duration_s, segs[1].duration_s, segs[2].duration_s],
        );
        for (a, b) in enc.iter().zip(x0()) {
            assert_relative_eq!(*a, b, epsilon = 1e-12);
        }
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let f = frame();
        let x = x0();
        let mut base = Vec::new();
        f.build(&x, &mut base);
        let h = 1e-6;
        for k in 0..f.dimension() {
            let mut xp = x.clone();
            xp[k] += h;
            let mut xm = x.clone();
            xm[k] -= h;
            let (mut sp, mut sm) = (Vec::new(), Vec::new());
            f.build(&xp, &mut sp);
            f.build(&xm, &mut sm);
            for i in 0..3 {
                for (jac, pick) in [(base[i].j0, 0usize), (base[i].j1, 1), (base[i].j2, 2)] {
                    let get = |s: &ChainSegment| match pick {
                        0 => s.p0,
                        1 => s.p1,
                        _ => s.p2,
                    };
                    let fd = (get(&sp[i]) - get(&sm[i])) / (2.0 * h);
                    assert_relative_eq!(jac.dx[k], fd.x, epsilon = 1e-4, max_relative = 1e-6);
                    assert_relative_eq!(jac.dy[k], fd.y, epsilon = 1e-4, max_relative = 1e-6);
                }
            }
        }
    }
}
