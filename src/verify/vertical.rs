//! The checker in three dimensions: clearance over the DEM with its own sampling, the
//! vertical limits, threat volumes between their floors and ceilings, and radars by a line
//! of sight it marches itself, all from the result's samples (altitude linear between two).
//!
//! It reads the DEM the scenario names (heights bilinear between pixel centres, as the
//! scenario format defines), not the planner's envelope or masking surfaces.

use super::shapes::{Area, area_of};
use super::{CLAIM_ABSOLUTE_KM, CLAIM_RELATIVE, Violation};
use crate::report::result::PlanResult;
use crate::scenario::{Scenario, ThreatFile};
use crate::terrain::Terrain;

/// Spacing of the clearance checks along the sampled path, m.
pub const CLEARANCE_SPACING_M: f64 = 10.0;
/// How far below the clearance a sampled chord may pass, m: the chord lies within about
/// a metre of the curve between 1 s samples, in the plane and in altitude.
pub const CLEARANCE_SLACK_M: f64 = 2.0;
/// Slack on the vertical speed limits, m/s.
pub const CLIMB_SLACK_MPS: f64 = 0.05;
/// Slack on the ceiling, m.
pub const CEILING_SLACK_M: f64 = 0.5;
/// Spacing of the line-of-sight tests along the sampled path, m.
pub const SIGHT_SPACING_M: f64 = 25.0;

/// Effective Earth radius of the standard 4/3 refraction model, m (written here again, so the
/// checker does not lean on the planner's constant).
const EARTH_4_3_M: f64 = 4.0 / 3.0 * 6_371_000.0;

/// What the checker measured in three dimensions.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VerticalMeasured {
    /// Least height above the DEM over the sampled path, m (with terrain).
    pub min_clearance_m: Option<f64>,
    /// Fastest climb and descent over the samples, m/s.
    pub climb_range_mps: (f64, f64),
    /// Exposure to each radar (id, km).
    pub radar_exposure_km: Vec<(usize, f64)>,
}

/// A radar as the scenario file gives it, in metres.
struct RadarSpec {
    id: usize,
    x: f64,
    y: f64,
    /// The antenna's altitude: the ground at the site plus its height above it, m.
    antenna: f64,
    range: f64,
    tan_e: f64,
    floor: f64,
    ceiling: f64,
}

/// The altitude band a threat covers, m (the whole column without floor and ceiling).
#[must_use]
pub fn band_of(t: &ThreatFile) -> (f64, f64) {
    let (f, c) = match t {
        ThreatFile::Circle { floor_m, ceiling_m, .. }
        | ThreatFile::Sector { floor_m, ceiling_m, .. }
        | ThreatFile::Polygon { floor_m, ceiling_m, .. }
        | ThreatFile::Radar { floor_m, ceiling_m, .. } => (*floor_m, *ceiling_m),
        ThreatFile::MovingCircle { .. } => (None, None),
    };
    (f.unwrap_or(f64::NEG_INFINITY), c.unwrap_or(f64::INFINITY))
}

/// Whether the radar sees `(x, y, z)` (m): range, band, elevation, the sea-level horizon
/// and the line of sight over `ground`, marched every `step` metres.
fn sees(r: &RadarSpec, terrain: Option<&Terrain>, (x, y, z): (f64, f64, f64), step: f64, buf: &mut Vec<f64>) -> bool {
    let antenna = r.antenna;
    let d = (x - r.x).hypot(y - r.y);
    let dz = z - antenna;
    if d.hypot(dz) > r.range || z < r.floor || z > r.ceiling {
        return false;
    }
    if d <= 0.0 {
        return true;
    }
    // elevation of the ray, with the bulge of the 4/3 Earth
    if dz / d - d / (2.0 * EARTH_4_3_M) < r.tan_e {
        return false;
    }
    // over a sea-level Earth
    if z <= 0.0 || d > (2.0 * EARTH_4_3_M * antenna.max(0.0)).sqrt() + (2.0 * EARTH_4_3_M * z).sqrt() {
        return false;
    }
    let Some(t) = terrain else { return true };
    let n = ((d / step).ceil() as usize).max(2);
    t.profile_m(crate::geometry::Vec2::new(r.x, r.y), crate::geometry::Vec2::new(x, y), n, buf);
    (1..n).all(|k| {
        let s = k as f64 / n as f64;
        let h = antenna + s * dz - s * (1.0 - s) * d * d / (2.0 * EARTH_4_3_M);
        // unknown ground does not block the ray
        buf[k].is_nan() || buf[k] < h
    })
}

/// Checks `result`'s altitudes against `scenario`: the clearance over its DEM, the vertical
/// speed limits, the ceiling, and the exposure claimed for each radar.
#[must_use]
pub fn verify_vertical(scenario: &Scenario, result: &PlanResult) -> (Vec<Violation>, VerticalMeasured) {
    let mut v = Vec::new();
    let mut m = VerticalMeasured::default();
    let samples = &result.samples;
    let file = scenario.file();
    let has_altitude = samples.iter().all(|s| s.altitude_m.is_some_and(f64::is_finite));
    let vertical_scene = scenario.plans_altitude();
    if !has_altitude {
        if vertical_scene {
            v.push(Violation {
                t_s: None,
                rule: "altitude",
                message: "the scenario plans altitude, but the samples have no altitude_m".into(),
            });
        }
        return (v, m);
    }
    let z = |k: usize| samples[k].altitude_m.unwrap_or(0.0);
    let lim = &scenario.vertical;
    // vertical speed and ceiling
    let mut range = (0.0f64, 0.0f64);
    for (k, s) in samples.iter().enumerate() {
        if z(k) > lim.ceiling_m + CEILING_SLACK_M {
            v.push(Violation {
                t_s: Some(s.t_s),
                rule: "ceiling",
                message: format!("{:.1} m is above vehicle.ceiling_m ({} m)", z(k), lim.ceiling_m),
            });
            break;
        }
        let mut rates = Vec::with_capacity(2);
        if let Some(c) = s.climb_mps {
            rates.push(c);
        }
        if k > 0 {
            let dt = s.t_s - samples[k - 1].t_s;
            if dt > 0.0 {
                rates.push((z(k) - z(k - 1)) / dt);
            }
        }
        for r in rates {
            range = (range.0.min(r), range.1.max(r));
            if r > lim.climb_max_mps + CLIMB_SLACK_MPS || r < lim.descent_max_mps - CLIMB_SLACK_MPS {
                v.push(Violation {
                    t_s: Some(s.t_s),
                    rule: "climb_rate",
                    message: format!(
                        "vertical speed {r:.2} m/s outside vehicle.climb_mps [{}, {}]",
                        lim.descent_max_mps, lim.climb_max_mps
                    ),
                });
            }
        }
    }
    m.climb_range_mps = range;
    v.dedup_by(|a, b| a.rule == b.rule && a.rule == "climb_rate");
    // clearance over the DEM
    let terrain = scenario.terrain.as_ref();
    if let Some(t) = terrain {
        let mut least = (f64::INFINITY, 0.0);
        let mut ground = Vec::new();
        for k in 1..samples.len() {
            let (a, b) = (&samples[k - 1], &samples[k]);
            let pa = crate::geometry::Vec2::new(a.x_km * 1e3, a.y_km * 1e3);
            let pb = crate::geometry::Vec2::new(b.x_km * 1e3, b.y_km * 1e3);
            let n = ((pa.distance(pb) / CLEARANCE_SPACING_M).ceil() as usize).max(1);
            t.profile_m(pa, pb, n, &mut ground);
            for (j, g) in ground.iter().enumerate() {
                let f = j as f64 / n as f64;
                let zz = z(k - 1) + f * (z(k) - z(k - 1));
                if !g.is_finite() {
                    v.push(Violation {
                        t_s: Some(a.t_s + f * (b.t_s - a.t_s)),
                        rule: "terrain",
                        message: "the path leaves the DEM: the ground under it is unknown".into(),
                    });
                    return (v, m);
                }
                if zz - g < least.0 {
                    least = (zz - g, a.t_s + f * (b.t_s - a.t_s));
                }
            }
        }
        if samples.len() == 1 {
            if let Some(g) = t.height_m(crate::geometry::Vec2::new(samples[0].x_km * 1e3, samples[0].y_km * 1e3)) {
                least = (z(0) - g, 0.0);
            }
        }
        if least.0.is_finite() {
            m.min_clearance_m = Some(least.0);
            if least.0 < lim.min_clearance_m - CLEARANCE_SLACK_M {
                v.push(Violation {
                    t_s: Some(least.1),
                    rule: "clearance",
                    message: format!(
                        "{:.1} m above the ground, less than vehicle.min_clearance_m ({} m)",
                        least.0, lim.min_clearance_m
                    ),
                });
            }
            if let Some(claimed) = result.metrics.min_clearance_m {
                if claimed > least.0 + 5.0 {
                    v.push(Violation {
                        t_s: None,
                        rule: "min_clearance",
                        message: format!("claims {claimed:.1} m, the samples give {:.1} m", least.0),
                    });
                }
            }
        }
    }
    // radars: exposure by the checker's own line of sight
    let step = terrain.map_or(30.0, |t| (0.5 * t.meters_per_pixel()).clamp(2.0, 30.0));
    let mut buf = Vec::new();
    for (id, t) in file.threats.iter().enumerate() {
        let ThreatFile::Radar { center_km, antenna_agl_m, range_km, min_elevation_deg, .. } = t else { continue };
        let (floor, ceiling) = band_of(t);
        let (x, y) = (center_km[0] * 1e3, center_km[1] * 1e3);
        let site = terrain.and_then(|t| t.height_m(crate::geometry::Vec2::new(x, y))).unwrap_or(0.0);
        let r = RadarSpec {
            id,
            x,
            y,
            antenna: site + antenna_agl_m,
            range: range_km * 1e3,
            tan_e: min_elevation_deg.unwrap_or(0.0).to_radians().tan(),
            floor,
            ceiling,
        };
        let (mut seen, mut sure, mut maybe) = (0.0, 0.0, 0.0);
        for k in 1..samples.len() {
            let (a, b) = (&samples[k - 1], &samples[k]);
            let (ax, ay, bx, by) = (a.x_km * 1e3, a.y_km * 1e3, b.x_km * 1e3, b.y_km * 1e3);
            let len = (bx - ax).hypot(by - ay).hypot(z(k) - z(k - 1));
            let n = ((len / SIGHT_SPACING_M).ceil() as usize).max(1);
            let at = |f: f64| (ax + f * (bx - ax), ay + f * (by - ay), z(k - 1) + f * (z(k) - z(k - 1)));
            let mut prev = sees(&r, terrain, at(0.0), step, &mut buf);
            for j in 1..=n {
                let now = sees(&r, terrain, at(j as f64 / n as f64), step, &mut buf);
                let piece = len / n as f64;
                // a piece between a seen and an unseen sample is seen for part of it
                if prev && now {
                    sure += piece;
                }
                if prev || now {
                    maybe += piece;
                }
                seen += 0.5 * piece * (f64::from(u8::from(prev)) + f64::from(u8::from(now)));
                prev = now;
            }
        }
        let (seen, sure, maybe) = (seen / 1e3, sure / 1e3, maybe / 1e3);
        m.radar_exposure_km.push((r.id, seen));
        let claimed: f64 =
            result.crossings.iter().filter(|c| c.threat == r.id).map(|c| c.exposure_km).fold(0.0, |a, b| a + b);
        let outside = |c: f64| {
            let tol = |x: f64| CLAIM_RELATIVE * x.abs().max(c.abs()) + CLAIM_ABSOLUTE_KM;
            (c < sure && sure - c > tol(sure)) || (c > maybe && c - maybe > tol(maybe))
        };
        if outside(claimed) {
            v.push(Violation {
                t_s: None,
                rule: "radar_exposure",
                message: format!(
                    "radar {id}: crossings claim {claimed:.3} km seen, the line of sight gives {seen:.3} km ({sure:.3}–{maybe:.3} km)"
                ),
            });
        }
    }
    (v, m)
}

/// The 3-D exposure of the samples to the static threats that are areas (prisms between
/// their floors and ceilings), per threat: `(id, exposure, sure, maybe)` in km, with the
/// band a chord leaves open (`band_km` in the plane, `band_z_m` in altitude).
#[must_use]
pub fn prism_exposure(
    scenario: &Scenario,
    result: &PlanResult,
    band_km: f64,
    band_z_m: f64,
) -> Vec<(usize, f64, f64, f64)> {
    let samples = &result.samples;
    let areas: Vec<(usize, Area, (f64, f64))> = scenario
        .file()
        .threats
        .iter()
        .enumerate()
        .filter_map(|(i, t)| area_of(t).map(|a| (i, a, band_of(t))))
        .collect();
    let z = |k: usize| samples[k].altitude_m.unwrap_or(0.0);
    let mut out: Vec<(usize, f64, f64, f64)> = areas.iter().map(|(i, _, _)| (*i, 0.0, 0.0, 0.0)).collect();
    for k in 1..samples.len() {
        let (a, b) = (&samples[k - 1], &samples[k]);
        let len2 = (b.x_km - a.x_km).hypot(b.y_km - a.y_km);
        let len = len2.hypot((z(k) - z(k - 1)) / 1e3);
        let n = ((len2 / super::DENSIFY_KM).ceil() as usize).max(1);
        let piece = len / n as f64;
        for j in 0..n {
            let f = (j as f64 + 0.5) / n as f64;
            let (x, y) = (a.x_km + f * (b.x_km - a.x_km), a.y_km + f * (b.y_km - a.y_km));
            let zz = z(k - 1) + f * (z(k) - z(k - 1));
            for (slot, (_, area, (floor, ceiling))) in out.iter_mut().zip(&areas) {
                let in_band = zz >= *floor && zz <= *ceiling;
                let near_band = zz >= floor - band_z_m && zz <= ceiling + band_z_m;
                let inside = in_band && area.contains(x, y);
                let near_edge = area.boundary_distance(x, y) <= band_km;
                let near_face = (zz - floor).abs() <= band_z_m || (zz - ceiling).abs() <= band_z_m;
                if inside {
                    slot.1 += piece;
                    if !near_edge && !near_face {
                        slot.2 += piece;
                    }
                }
                if inside || (near_band && (area.contains(x, y) || near_edge)) {
                    slot.3 += piece;
                }
            }
        }
    }
    out
}
