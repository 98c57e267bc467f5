//! Geographic coordinates: WGS84 latitude and longitude, and the local east-north plane the
//! planner works in.
//!
//! The planner is planar (km east and north of an origin). A geographic scenario is projected
//! into that plane with the **azimuthal equidistant projection** centred on the origin,
//! computed on the WGS84 ellipsoid with GeographicLib's geodesics (`geographiclib-rs`): a
//! point at geodesic distance `s` and azimuth `α` (clockwise from north) from the origin lands
//! at `(s·sin α, s·cos α)`. Distances and bearings *from the origin* are exact; any other
//! distance is stretched across the radial direction by `(ρ/R)/sin(ρ/R)` at range `ρ`, which is
//! `1 + ρ²/(6R²)`: 0.01 % at 150 km, 0.1 % at about 490 km, 0.4 % at [`MAX_RANGE_KM`]. See
//! `docs/geo.md`.
//!
//! Headings and sector axes stay in the plane's convention (degrees from the plane's east
//! axis, counter-clockwise); the plane's north is true north at the origin only (meridians
//! converge by about `Δlon·sin(lat)` away from it). [`LocalFrame::course_deg`] gives the true
//! course of a planar direction at any point.

use crate::geometry::Vec2;
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use serde::{Deserialize, Serialize};

/// Origin used when a scenario in the km frame names none: 0° N, 0° E, in the Gulf of
/// Guinea. Obviously not a real mission area, so an export placed there is recognisably
/// unanchored; the summary says so.
pub const DEFAULT_ORIGIN: GeoPoint = GeoPoint { lat_deg: 0.0, lon_deg: 0.0 };

/// Largest geodesic distance of a geographic position from the origin, km: the projection's
/// scale error reaches 0.4 % there, which is already more than a planner should silently
/// absorb.
pub const MAX_RANGE_KM: f64 = 1_000.0;

/// A WGS84 position, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoPoint {
    /// Latitude, degrees north, in [−90, 90].
    pub lat_deg: f64,
    /// Longitude, degrees east, in [−180, 180].
    pub lon_deg: f64,
}

impl GeoPoint {
    /// A position from latitude and longitude, degrees.
    #[must_use]
    pub const fn new(lat_deg: f64, lon_deg: f64) -> Self {
        Self { lat_deg, lon_deg }
    }

    /// Why this is not a usable position, if it is not (checked before projecting).
    #[must_use]
    pub fn problem(&self) -> Option<(&'static str, String)> {
        if !self.lat_deg.is_finite() || !(-90.0..=90.0).contains(&self.lat_deg) {
            return Some(("lat_deg", format!("must be in [-90, 90], got {}", self.lat_deg)));
        }
        if !self.lon_deg.is_finite() || !(-180.0..=180.0).contains(&self.lon_deg) {
            return Some(("lon_deg", format!("must be in [-180, 180], got {}", self.lon_deg)));
        }
        None
    }

    /// Parses `LAT,LON` (degrees, as on the command line), e.g. `57.6,-4.4`.
    ///
    /// # Errors
    /// A message saying what is wrong.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut parts = text.split(',').map(str::trim);
        let (Some(lat), Some(lon), None) = (parts.next(), parts.next(), parts.next()) else {
            return Err(format!("expected LAT,LON in degrees (e.g. 57.6,-4.4), got `{text}`"));
        };
        let num = |s: &str, what: &str| s.parse::<f64>().map_err(|_| format!("{what} `{s}` is not a number"));
        let p = Self::new(num(lat, "latitude")?, num(lon, "longitude")?);
        match p.problem() {
            Some((field, msg)) => Err(format!("{field}: {msg}")),
            None => Ok(p),
        }
    }
}

impl std::fmt::Display for GeoPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let ns = if self.lat_deg < 0.0 { 'S' } else { 'N' };
        let ew = if self.lon_deg < 0.0 { 'W' } else { 'E' };
        write!(f, "{:.6}° {ns}, {:.6}° {ew}", self.lat_deg.abs(), self.lon_deg.abs())
    }
}

/// Where the origin of a scenario's plane came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OriginSource {
    /// The scenario's `origin`.
    Scenario,
    /// The scenario's geographic start position (it names no `origin`).
    Start,
    /// The command line (`--origin`), overriding the scenario.
    Option,
    /// [`DEFAULT_ORIGIN`]: a km-frame scenario without an origin.
    Default,
}

impl OriginSource {
    /// Name as written in result files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            OriginSource::Scenario => "scenario",
            OriginSource::Start => "start",
            OriginSource::Option => "option",
            OriginSource::Default => "default",
        }
    }
}

/// The local east-north plane of a scenario: azimuthal equidistant on WGS84 at `origin`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: GeoPoint,
    source: OriginSource,
    geodesic: Geodesic,
}

impl LocalFrame {
    /// The plane centred on `origin` (a valid position, see [`GeoPoint::problem`]).
    #[must_use]
    pub fn new(origin: GeoPoint, source: OriginSource) -> Self {
        Self { origin, source, geodesic: Geodesic::wgs84() }
    }

    /// The plane at [`DEFAULT_ORIGIN`].
    #[must_use]
    pub fn default_origin() -> Self {
        Self::new(DEFAULT_ORIGIN, OriginSource::Default)
    }

    /// The origin: the position of the plane's (0, 0).
    #[must_use]
    pub fn origin(&self) -> GeoPoint {
        self.origin
    }

    /// Where the origin came from.
    #[must_use]
    pub fn source(&self) -> OriginSource {
        self.source
    }

    /// Whether the origin is the made-up default rather than a real place.
    #[must_use]
    pub fn is_default(&self) -> bool {
        self.source == OriginSource::Default
    }

    /// Geodesic distance from the origin, m.
    #[must_use]
    pub fn range_m(&self, p: GeoPoint) -> f64 {
        self.geodesic.inverse(self.origin.lat_deg, self.origin.lon_deg, p.lat_deg, p.lon_deg)
    }

    /// The planar position of `p`, m east and north of the origin.
    #[must_use]
    pub fn to_local_m(&self, p: GeoPoint) -> Vec2 {
        let (s12, azi1, _azi2, _a12): (f64, f64, f64, f64) =
            self.geodesic.inverse(self.origin.lat_deg, self.origin.lon_deg, p.lat_deg, p.lon_deg);
        if s12 == 0.0 {
            return Vec2::ZERO;
        }
        let a = azi1.to_radians();
        Vec2::new(s12 * a.sin(), s12 * a.cos())
    }

    /// The planar position of `p`, km.
    #[must_use]
    pub fn to_local_km(&self, p: GeoPoint) -> [f64; 2] {
        let v = self.to_local_m(p);
        [v.x / 1000.0, v.y / 1000.0]
    }

    /// The geographic position of the planar point `v` (m).
    #[must_use]
    pub fn to_geo(&self, v: Vec2) -> GeoPoint {
        let s = v.length();
        if s == 0.0 {
            return self.origin;
        }
        let azi = v.x.atan2(v.y).to_degrees();
        let (lat, lon): (f64, f64) = self.geodesic.direct(self.origin.lat_deg, self.origin.lon_deg, azi, s);
        GeoPoint::new(lat, lon)
    }

    /// The geographic position of the planar point `[x, y]` (km).
    #[must_use]
    pub fn km_to_geo(&self, p: [f64; 2]) -> GeoPoint {
        self.to_geo(Vec2::new(p[0] * 1000.0, p[1] * 1000.0))
    }

    /// True course (degrees clockwise from true north, in [0, 360)) of the planar direction
    /// `heading_rad` (from the plane's east, counter-clockwise) at the planar point `v` (m):
    /// the azimuth of the geodesic towards a point 1 m ahead.
    #[must_use]
    pub fn course_deg(&self, v: Vec2, heading_rad: f64) -> f64 {
        let a = self.to_geo(v);
        let b = self.to_geo(v + Vec2::new(heading_rad.cos(), heading_rad.sin()));
        let (_s12, azi1, _azi2, _a12): (f64, f64, f64, f64) =
            self.geodesic.inverse(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg);
        azi1.rem_euclid(360.0)
    }

    /// Geodesic distance between two geographic positions, m.
    #[must_use]
    pub fn geodesic_distance_m(&self, a: GeoPoint, b: GeoPoint) -> f64 {
        self.geodesic.inverse(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact_to_a_millimetre() {
        let f = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
        for (x, y) in [(0.0, 0.0), (150e3, 0.0), (-80e3, 120e3), (3e5, -4e5)] {
            let v = Vec2::new(x, y);
            let back = f.to_local_m(f.to_geo(v));
            assert!(back.distance(v) < 1e-3, "{v:?} -> {back:?}");
        }
    }

    #[test]
    fn distance_from_the_origin_is_the_geodesic_distance() {
        let f = LocalFrame::new(GeoPoint::new(-33.9, 151.2), OriginSource::Scenario);
        let p = GeoPoint::new(-34.8, 150.1);
        let g = Geodesic::wgs84();
        let s: f64 = g.inverse(-33.9, 151.2, -34.8, 150.1);
        assert!((f.to_local_m(p).length() - s).abs() < 1e-6);
    }

    #[test]
    fn parses_lat_lon() {
        assert_eq!(GeoPoint::parse("57.6, -4.4"), Ok(GeoPoint::new(57.6, -4.4)));
        assert!(GeoPoint::parse("95,0").is_err_and(|e| e.contains("lat_deg")));
        assert!(GeoPoint::parse("1;2").is_err());
    }

    #[test]
    fn east_is_a_course_of_ninety_degrees_at_the_origin() {
        let f = LocalFrame::new(GeoPoint::new(45.0, 7.0), OriginSource::Scenario);
        assert!((f.course_deg(Vec2::ZERO, 0.0) - 90.0).abs() < 1e-6);
        let north = f.course_deg(Vec2::ZERO, std::f64::consts::FRAC_PI_2);
        assert!(!(1e-6..=360.0 - 1e-6).contains(&north), "{north}");
    }
}
