//! Unit conversions and named tolerances.
//!
//! Files and reports speak the units of the mission planner (km, km/h, degrees); the library
//! computes in SI (metres, seconds, radians). Conversions happen once, at the edges: when a
//! scenario is loaded and when a result is written. Every public quantity carries its unit in
//! its name (`radius_m`, `speed_kmh`, `heading_deg`).

/// Metres per kilometre.
pub const M_PER_KM: f64 = 1000.0;

/// Standard gravity, m/s², used for the coordinated-turn limit `ω = g·tan φ / v`.
pub const G_MPS2: f64 = 9.806_65;

/// Geometric tolerance in metres below which two positions count as the same point.
pub const POSITION_EPS_M: f64 = 1e-6;

/// Relative slack granted to the vehicle limits when a finished path is checked.
///
/// The planner enforces the limits exactly on its own Bézier segments; samples recomputed from
/// them with finite differences carry truncation error of this order.
pub const LIMIT_CHECK_SLACK_RATIO: f64 = 1e-3;

/// Kilometres to metres.
#[must_use]
pub fn km_to_m(km: f64) -> f64 {
    km * M_PER_KM
}

/// Metres to kilometres.
#[must_use]
pub fn m_to_km(m: f64) -> f64 {
    m / M_PER_KM
}

/// km/h to m/s.
#[must_use]
pub fn kmh_to_mps(kmh: f64) -> f64 {
    kmh / 3.6
}

/// m/s to km/h.
#[must_use]
pub fn mps_to_kmh(mps: f64) -> f64 {
    mps * 3.6
}

/// Degrees to radians.
#[must_use]
pub fn deg_to_rad(deg: f64) -> f64 {
    deg.to_radians()
}

/// Radians to degrees.
#[must_use]
pub fn rad_to_deg(rad: f64) -> f64 {
    rad.to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn speed_conversions_round_trip() {
        assert_relative_eq!(kmh_to_mps(36.0), 10.0);
        assert_relative_eq!(mps_to_kmh(kmh_to_mps(125.0)), 125.0);
    }

    #[test]
    fn length_and_angle_conversions() {
        assert_relative_eq!(km_to_m(1.5), 1500.0);
        assert_relative_eq!(m_to_km(250.0), 0.25);
        assert_relative_eq!(deg_to_rad(180.0), std::f64::consts::PI);
        assert_relative_eq!(rad_to_deg(std::f64::consts::FRAC_PI_2), 90.0);
    }
}
