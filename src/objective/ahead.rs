//! The moving threats as the cost-to-go meets them past the horizon's end.
//!
//! The cost-to-go flies a straight chord from the horizon's end to a route point. Priced by
//! the static scene alone, a chord straight through where a moving threat will be is as cheap
//! as one that clears it, so a horizon ends wherever its own clearance rows let it, and the
//! next horizon finds the threat in its way: the path bends late and wide, and a threat
//! passed on one side at one replan can be passed on the other at the next.
//!
//! Here the chord is flown at the cruise speed from the horizon's end time, and each moving
//! threat is predicted along it at constant velocity. In the threat's frame the chord is a
//! straight line; where its closest approach comes within the threat's required clearance by
//! a depth `h`, the chord is charged `2·h²/L` (`L` its length): the extra length of bending
//! a straight leg of length `L` sideways by `h` at its middle, to first order. The charge is
//! continuous with a continuous gradient (it starts at zero depth with zero slope), so it
//! steers the horizon's end without a wall for the solver.

use super::PredictedMover;
use crate::geometry::Vec2;
use crate::scenario::Goal;

/// The moving threats a horizon's cost-to-go chord is priced against.
#[derive(Debug, Clone, Copy)]
pub struct Ahead<'a> {
    /// The predicted threats (their required clearance as the horizon's rows ask it, without
    /// the growth with prediction time).
    pub movers: &'a [PredictedMover],
    /// Time at the horizon's end, s.
    pub t_end_s: f64,
    /// Speed the chord is flown at, m/s.
    pub speed_mps: f64,
}

impl Ahead<'_> {
    /// No moving threats.
    pub const NONE: Ahead<'static> = Ahead { movers: &[], t_end_s: 0.0, speed_mps: 1.0 };

    /// The charge of the chord `p → q` (plane coordinates, m), with its gradient in `p` and
    /// in the end time.
    #[must_use]
    pub fn chord(&self, p: Vec2, q: Vec2) -> (f64, Vec2, f64) {
        let (c, gp, _, gt) = self.chord_with_end(p, q);
        (c, gp, gt)
    }

    /// The charge of the straight flight from `p` into the arrival circle `goal` (to its
    /// nearest point), with its gradient in `p` and in the end time; nothing from inside it.
    #[must_use]
    pub fn to_circle(&self, p: Vec2, goal: Goal) -> (f64, Vec2, f64) {
        let off = p - goal.center_m;
        let r = off.length();
        if r <= goal.radius_m || self.movers.is_empty() {
            return (0.0, Vec2::ZERO, 0.0);
        }
        let e = off / r;
        let (c, mut gp, gq, gt) = self.chord_with_end(p, goal.center_m + goal.radius_m * e);
        // the entry point q = c + R·e moves with p: ∂q/∂p = R·(I − e·eᵀ)/|p − c|
        gp += goal.radius_m / r * (gq - gq.dot(e) * e);
        (c, gp, gt)
    }

    /// [`Ahead::chord`], with the gradient in `q` too: `(charge, ∂/∂p, ∂/∂q, ∂/∂t)`.
    fn chord_with_end(&self, p: Vec2, q: Vec2) -> (f64, Vec2, Vec2, f64) {
        let (mut total, mut gp, mut gq, mut gt) = (0.0, Vec2::ZERO, Vec2::ZERO, 0.0);
        let d = q - p;
        let len = d.length();
        if len < 1.0 || self.movers.is_empty() {
            return (total, gp, gq, gt);
        }
        let u = d / len;
        for m in self.movers {
            let v = m.velocity_mps;
            // relative position at the chord's start, and its change per metre of chord
            let d0 = p - (m.position_m + (self.t_end_s - m.t_ref_s) * v);
            let w = u - v / self.speed_mps;
            let ww = w.length_squared();
            let s = if ww > 1e-12 { (-d0.dot(w) / ww).clamp(0.0, len) } else { 0.0 };
            let closest = d0 + s * w;
            let dist = closest.length();
            let depth = m.clearance_m - dist;
            if depth <= 0.0 || dist <= 1e-9 {
                continue;
            }
            total += 2.0 * depth * depth / len;
            // d(dist): the envelope of the least over s (∂/∂d0 = n, ∂/∂w = s·n, ∂/∂L = n·w at
            // the upper end), with ∂d0/∂p = I, ∂u/∂p = −(I − u·uᵀ)/L, ∂L/∂p = −u, ∂d0/∂t = −v
            let n = closest / dist;
            let mut ddist_dp = n - s * (n - n.dot(u) * u) / len;
            if s >= len {
                ddist_dp -= n.dot(w) * u;
            }
            let ddist_dt = -n.dot(v);
            // q enters through u and L alone, opposite to p: ∂dist/∂q = n − ∂dist/∂p
            let ddist_dq = n - ddist_dp;
            // charge = 2·depth²/L: ∂/∂dist = −4·depth/L, ∂/∂L = −2·depth²/L² (∂L/∂p = −u,
            // ∂L/∂q = u)
            let k = -4.0 * depth / len;
            let dl = 2.0 * depth * depth / (len * len);
            gp += k * ddist_dp + dl * u;
            gq += k * ddist_dq - dl * u;
            gt += k * ddist_dt;
        }
        (total, gp, gq, gt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mover(at: Vec2, v: Vec2, clearance_m: f64) -> PredictedMover {
        PredictedMover {
            position_m: at,
            velocity_mps: v,
            clearance_m,
            growth_mps: 0.0,
            growth_cap_m: 0.0,
            t_ref_s: 0.0,
        }
    }

    #[test]
    fn a_chord_is_charged_the_detour_of_its_depth_into_the_predicted_clearance() {
        // the chord runs 20 km east from the origin at 20 m/s; a threat with a 1 km
        // clearance, 4.5 km south of the chord's middle, comes north at 10 m/s: in its frame
        // the chord is the line (−10, 4.5) km + s·(1, −0.5), which passes 447 m from it
        let speed = 20.0;
        let m = [mover(Vec2::new(10_000.0, -4_500.0), Vec2::new(0.0, 10.0), 1_000.0)];
        let ahead = Ahead { movers: &m, t_end_s: 0.0, speed_mps: speed };
        // the least over s of |(−10 000, 4 500) + s·(1, −0.5)|: at s = 9 800 m, (−200, −400) m
        let depth = 1_000.0 - 200.0 * 5f64.sqrt();
        let (c, _, _) = ahead.chord(Vec2::ZERO, Vec2::new(20_000.0, 0.0));
        assert!((c - 2.0 * depth * depth / 20_000.0).abs() < 1e-9, "{c}");
        assert!((c - 30.557).abs() < 1e-3, "{c}");
        // a chord that clears the threat, and one with no threats, cost nothing
        let far = [mover(Vec2::new(10_000.0, -30_000.0), Vec2::new(0.0, 10.0), 1_000.0)];
        assert_eq!(Ahead { movers: &far, ..ahead }.chord(Vec2::ZERO, Vec2::new(20_000.0, 0.0)).0, 0.0);
        assert_eq!(Ahead::NONE.chord(Vec2::ZERO, Vec2::new(20_000.0, 0.0)).0, 0.0);
    }

    #[test]
    fn the_charge_s_gradient_matches_finite_differences() {
        let m = [
            mover(Vec2::new(9_000.0, 2_500.0), Vec2::new(-3.0, -9.0), 3_000.0),
            mover(Vec2::new(15_000.0, -500.0), Vec2::new(5.0, 0.0), 2_000.0),
        ];
        let q = Vec2::new(18_000.0, 1_000.0);
        for (p, t) in
            [(Vec2::new(0.0, 0.0), 0.0), (Vec2::new(1_000.0, -700.0), 40.0), (Vec2::new(14_000.0, 300.0), 90.0)]
        {
            let at = |p: Vec2, t: f64| Ahead { movers: &m, t_end_s: t, speed_mps: 30.0 }.chord(p, q);
            let (c, gp, gt) = at(p, t);
            assert!(c > 0.0, "setup: the chord from {p} runs into a threat");
            let h = 1e-3;
            let fx = (at(p + Vec2::new(h, 0.0), t).0 - at(p - Vec2::new(h, 0.0), t).0) / (2.0 * h);
            let fy = (at(p + Vec2::new(0.0, h), t).0 - at(p - Vec2::new(0.0, h), t).0) / (2.0 * h);
            let ft = (at(p, t + h).0 - at(p, t - h).0) / (2.0 * h);
            let tol = |a: f64| 1e-5 * (1.0 + a.abs());
            assert!((gp.x - fx).abs() < tol(fx), "∂x {} vs {fx} at {p}", gp.x);
            assert!((gp.y - fy).abs() < tol(fy), "∂y {} vs {fy} at {p}", gp.y);
            assert!((gt - ft).abs() < tol(ft), "∂t {gt} vs {ft} at {p}");
        }
        // into an arrival circle, whose nearest point moves with p
        let goal = Goal { center_m: Vec2::new(24_000.0, 3_000.0), radius_m: 4_000.0 };
        for p in [Vec2::new(0.0, 0.0), Vec2::new(2_000.0, 1_500.0)] {
            let at = |p: Vec2, t: f64| Ahead { movers: &m, t_end_s: t, speed_mps: 30.0 }.to_circle(p, goal);
            let (c, gp, gt) = at(p, 10.0);
            assert!(c > 0.0, "setup: the way in from {p} runs into a threat");
            let h = 1e-3;
            let fx = (at(p + Vec2::new(h, 0.0), 10.0).0 - at(p - Vec2::new(h, 0.0), 10.0).0) / (2.0 * h);
            let fy = (at(p + Vec2::new(0.0, h), 10.0).0 - at(p - Vec2::new(0.0, h), 10.0).0) / (2.0 * h);
            let ft = (at(p, 10.0 + h).0 - at(p, 10.0 - h).0) / (2.0 * h);
            let tol = |a: f64| 1e-5 * (1.0 + a.abs());
            assert!((gp.x - fx).abs() < tol(fx) && (gp.y - fy).abs() < tol(fy), "{gp} vs ({fx}, {fy}) at {p}");
            assert!((gt - ft).abs() < tol(ft), "∂t {gt} vs {ft} at {p}");
        }
        // from inside the circle: nothing
        assert_eq!(Ahead { movers: &m, t_end_s: 0.0, speed_mps: 30.0 }.to_circle(goal.center_m, goal).0, 0.0);
    }
}
