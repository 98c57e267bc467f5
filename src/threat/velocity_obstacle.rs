//! Velocity obstacles of moving circular threats (paper eqs. 13–14, Figs. 3–5) and the
//! collision-risk assessment μ(cpa).
//!
//! For a UAV at `p` and a threat disc of radius `R` (radius plus safety margin) centred at
//! `c` moving with `v_obs`:
//!
//! - the **relative collision cone** (RCC) is the set of relative velocities
//!   `v_rel = v_uav − v_obs` whose ray from `p` meets the disc: with `d = c − p`, half-angle
//!   `δ = asin(R/|d|)` (eq. 13) and `ε` the angle between `v_rel` and `d` (eq. 14),
//!   `v_rel ∈ RCC ⇔ ε < δ`. When `|d| ≤ R` the UAV is at or inside the boundary: `δ` is taken
//!   as `≥ π/2` and every velocity with a component toward the centre, or zero, is in the
//!   cone;
//! - the **absolute collision cone** (ACC) is the RCC translated by `v_obs`:
//!   `v_uav ∈ ACC ⇔ v_uav − v_obs ∈ RCC`;
//! - several threats give the union `MACC = ∪ ACC_i`.
//!
//! **Risk** μ(cpa) ∈ [0, 1] grades how soon and how close the closest point of approach
//! (cpa) at constant velocities is: with `t_cpa ≥ 0` its time and `miss = d_cpa − R` its miss
//! distance from the disc's edge,
//!
//! `μ = exp(−max(0, miss)/D) · exp(−t_cpa/T)`,  `D` = [`RISK_DISTANCE_M`], `T` = [`RISK_TIME_S`].
//!
//! A collision course has μ = exp(−t_cpa/T): above the default threshold 0.6 when contact is
//! less than about five minutes away. A pass within about one kilometre of the edge right now
//! is also above 0.6; a threat moving away has `t_cpa = 0` and a growing miss, so μ decays.

use crate::geometry::Vec2;

/// Miss distance scale of the risk, m.
pub const RISK_DISTANCE_M: f64 = 2_000.0;
/// Time scale of the risk, s.
pub const RISK_TIME_S: f64 = 600.0;

/// Relative collision cone of one threat seen from the UAV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeCone {
    /// Unit vector from the UAV towards the threat's centre.
    pub axis: Vec2,
    /// Half-angle δ, rad (`≥ π/2` when the UAV is at or inside the boundary).
    pub half_angle_rad: f64,
    /// Whether the UAV is at or inside the boundary.
    pub inside: bool,
}

impl RelativeCone {
    /// Cone of a disc of radius `radius_m` at `threat_m`, seen from `uav_m` (eq. 13).
    #[must_use]
    pub fn new(uav_m: Vec2, threat_m: Vec2, radius_m: f64) -> Self {
        let d = threat_m - uav_m;
        let dist = d.length();
        let axis = if dist > 0.0 { d / dist } else { Vec2::X };
        if dist <= radius_m {
            // At the boundary δ = π/2; inside it grows towards π (every direction but straight
            // out is a collision): report π/2 + the depth ratio, capped below π.
            let depth = if radius_m > 0.0 { 1.0 - dist / radius_m } else { 0.0 };
            return Self { axis, half_angle_rad: std::f64::consts::FRAC_PI_2 * (1.0 + depth.min(0.999)), inside: true };
        }
        Self { axis, half_angle_rad: (radius_m / dist).asin(), inside: false }
    }

    /// Angle ε between `v_rel` and the line of sight (eq. 14), rad.
    #[must_use]
    pub fn angle_to(&self, v_rel: Vec2) -> f64 {
        let s = v_rel.length();
        if s <= f64::MIN_POSITIVE {
            return 0.0;
        }
        (v_rel.dot(self.axis) / s).clamp(-1.0, 1.0).acos()
    }

    /// Whether relative velocity `v_rel` is in the cone (`ε < δ`); from inside, also a zero
    /// relative velocity.
    #[must_use]
    pub fn contains(&self, v_rel: Vec2) -> bool {
        if self.inside && v_rel.length_squared() <= f64::MIN_POSITIVE {
            return true;
        }
        self.angle_to(v_rel) < self.half_angle_rad
    }
}

/// Absolute collision cone: the relative cone translated by the threat's velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AbsoluteCone {
    /// The relative cone.
    pub relative: RelativeCone,
    /// Apex of the cone in velocity space: the threat's velocity, m/s.
    pub apex_mps: Vec2,
}

impl AbsoluteCone {
    /// Cone of a threat at `threat_m` moving at `threat_velocity_mps`, radius `radius_m`.
    #[must_use]
    pub fn new(uav_m: Vec2, threat_m: Vec2, threat_velocity_mps: Vec2, radius_m: f64) -> Self {
        Self { relative: RelativeCone::new(uav_m, threat_m, radius_m), apex_mps: threat_velocity_mps }
    }

    /// Whether the UAV's velocity lies in the cone.
    #[must_use]
    pub fn contains(&self, uav_velocity_mps: Vec2) -> bool {
        self.relative.contains(uav_velocity_mps - self.apex_mps)
    }
}

/// Union of absolute cones (MACC).
#[must_use]
pub fn union_contains(cones: &[AbsoluteCone], uav_velocity_mps: Vec2) -> bool {
    cones.iter().any(|c| c.contains(uav_velocity_mps))
}

/// Closest point of approach at constant velocities: `(t_cpa ≥ 0, distance between centres)`.
#[must_use]
pub fn closest_approach(uav_m: Vec2, uav_velocity_mps: Vec2, threat_m: Vec2, threat_velocity_mps: Vec2) -> (f64, f64) {
    let d = threat_m - uav_m;
    let v = uav_velocity_mps - threat_velocity_mps;
    let vv = v.length_squared();
    let t = if vv <= f64::MIN_POSITIVE { 0.0 } else { (d.dot(v) / vv).max(0.0) };
    (t, (d - t * v).length())
}

/// Collision risk μ(cpa) ∈ [0, 1] of a disc of radius `radius_m` (see the module docs).
#[must_use]
pub fn risk(uav_m: Vec2, uav_velocity_mps: Vec2, threat_m: Vec2, threat_velocity_mps: Vec2, radius_m: f64) -> f64 {
    let (t, d) = closest_approach(uav_m, uav_velocity_mps, threat_m, threat_velocity_mps);
    let miss = (d - radius_m).max(0.0);
    (-miss / RISK_DISTANCE_M).exp() * (-t / RISK_TIME_S).exp()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn cone_half_angle_from_geometry() {
        let c = RelativeCone::new(Vec2::ZERO, Vec2::new(10_000.0, 0.0), 5_000.0);
        assert_relative_eq!(c.half_angle_rad, (0.5f64).asin());
        assert!(c.contains(Vec2::new(30.0, 10.0)));
        assert!(!c.contains(Vec2::new(30.0, 20.0)), "tan ε = 2/3 > tan 30°");
        assert!(!c.contains(Vec2::new(-30.0, 0.0)));
        let at = RelativeCone::new(Vec2::ZERO, Vec2::new(5_000.0, 0.0), 5_000.0);
        assert!(at.inside);
        assert_relative_eq!(at.half_angle_rad, FRAC_PI_2);
        let deep = RelativeCone::new(Vec2::ZERO, Vec2::new(1_000.0, 0.0), 5_000.0);
        assert!(deep.half_angle_rad > FRAC_PI_2);
        assert!(deep.contains(Vec2::new(0.1, 30.0)), "almost any direction is in the cone from inside");
    }

    #[test]
    fn absolute_cone_is_the_relative_one_shifted() {
        // Head-on: a threat ahead flying towards the UAV.
        let acc = AbsoluteCone::new(Vec2::ZERO, Vec2::new(20_000.0, 0.0), Vec2::new(-10.0, 0.0), 5_000.0);
        assert!(acc.contains(Vec2::new(30.0, 0.0)));
        // A sideways velocity fast enough moves the relative velocity out of the cone.
        assert!(!acc.contains(Vec2::new(0.0, 35.0)));
        // A threat moving away faster than the UAV is never reached.
        let away = AbsoluteCone::new(Vec2::ZERO, Vec2::new(20_000.0, 0.0), Vec2::new(40.0, 0.0), 5_000.0);
        assert!(!away.contains(Vec2::new(30.0, 0.0)));
        assert!(union_contains(&[away, acc], Vec2::new(30.0, 0.0)));
    }

    #[test]
    fn risk_grades_time_and_miss() {
        let head_on = risk(Vec2::ZERO, Vec2::new(35.0, 0.0), Vec2::new(20_000.0, 0.0), Vec2::new(-8.0, 0.0), 5_500.0);
        let t = 20_000.0 / 43.0;
        assert_relative_eq!(head_on, (-t / RISK_TIME_S).exp(), max_relative = 1e-12);
        assert!(head_on < 0.6);
        let close = risk(Vec2::ZERO, Vec2::new(35.0, 0.0), Vec2::new(8_000.0, 0.0), Vec2::new(-8.0, 0.0), 5_500.0);
        assert!(close > 0.6, "contact within a minute is risky");
        let miss = risk(Vec2::ZERO, Vec2::new(35.0, 0.0), Vec2::new(8_000.0, 20_000.0), Vec2::new(0.0, 0.0), 5_500.0);
        assert!(miss < 1e-3);
    }

    proptest! {
        /// From outside the disc, a relative velocity off the cone misses the disc (the miss
        /// distance at closest approach is at least R); one inside the cone hits it.
        #[test]
        fn cone_is_sound(
            dx in -50_000.0..50_000.0f64, dy in -50_000.0..50_000.0f64, r in 100.0..10_000.0f64,
            vx in -60.0..60.0f64, vy in -60.0..60.0f64,
        ) {
            let d = Vec2::new(dx, dy);
            prop_assume!(d.length() > r * 1.001);
            let v = Vec2::new(vx, vy);
            prop_assume!(v.length() > 1e-3);
            let cone = RelativeCone::new(Vec2::ZERO, d, r);
            let (_, miss) = closest_approach(Vec2::ZERO, v, d, Vec2::ZERO);
            if cone.contains(v) {
                prop_assert!(miss <= r * (1.0 + 1e-9));
            } else {
                prop_assert!(miss >= r * (1.0 - 1e-9));
            }
        }
    }
}
