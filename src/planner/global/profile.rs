//! Altitudes along a route in the plane: the cheapest climb-limited altitude profile, by a
//! dynamic program over route samples and altitude levels.
//!
//! The route is sampled at most [`crate::airspace::ENVELOPE_RADIUS_M`] apart (so samples
//! at or above the lowest safe altitude keep the clearance between them) and the altitudes
//! from the lowest safe one to the ceiling are cut into levels [`LEVEL_M`] apart. A path
//! through the program stays at a level from one sample to the next, or climbs or descends
//! one level over as many samples as the climb gradient needs; each step costs its 3-D
//! length times `1 + λ·coverage` (the volumes covering its ends, averaged), and no sample
//! may lie below the lowest safe altitude or above the ceiling. The cheapest path to the
//! route's end is the profile: over a threat whose ceiling is low, under one whose floor is
//! high, low behind a ridge that hides a radar, over the terrain in between.

use crate::airspace::{Airspace, ENVELOPE_RADIUS_M};
use crate::geometry::{Vec2, Vec3};

/// Spacing of the altitude levels, m.
pub const LEVEL_M: f64 = 25.0;
/// Fraction of the vehicle's climb and descent rates a route may use: the horizons
/// following it need room to turn and to round its corners.
pub const GRADIENT_SHARE: f64 = 0.7;

/// What a profile needs beyond the airspace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileLimits {
    /// Altitude at the route's start, m.
    pub start_m: f64,
    /// Largest climb per metre flown (climb rate over cruise speed).
    pub climb_gradient: f64,
    /// Largest descent per metre flown (positive).
    pub descent_gradient: f64,
    /// λ.
    pub exposure_weight: f64,
}

/// The route `points` sampled at most `spacing_m` apart (its vertices kept).
fn samples(points: &[Vec2], spacing_m: f64) -> Vec<Vec2> {
    let mut out = Vec::new();
    for w in points.windows(2) {
        let n = ((w[0].distance(w[1]) / spacing_m).ceil() as usize).max(1);
        for k in 0..n {
            out.push(w[0].lerp(w[1], k as f64 / n as f64));
        }
    }
    out.extend(points.last());
    out
}

/// The cheapest altitude profile along `points` (the plane route, from the start to the
/// arrival circle), as 3-D points: the route's samples with their altitudes, simplified
/// where the altitude changes linearly, and whether it keeps the lowest safe altitude
/// everywhere. Where the ground near the start rises faster than a climb from the start
/// altitude can follow (or the start is below it), the lowest safe altitude there is lowered
/// to what the steepest climb reaches, so that the profile climbs as it can instead of there
/// being none (the flag is then `false`). `None` when no profile keeps every sample between
/// that floor and the ceiling within the gradients.
#[must_use]
pub fn profile(airspace: &Airspace, points: &[Vec2], limits: &ProfileLimits) -> Option<(Vec<Vec3>, bool)> {
    let ps = samples(points, ENVELOPE_RADIUS_M);
    let n = ps.len();
    if n < 2 {
        return ps.first().map(|p| (vec![Vec3::new(p.x, p.y, limits.start_m)], true));
    }
    let mut floor: Vec<f64> = ps.iter().map(|p| airspace.lowest_safe_m(*p).0).collect();
    let ceiling = airspace.ceiling_m();
    let z_min = floor.iter().copied().filter(|v| v.is_finite()).fold(limits.start_m, f64::min);
    let z_max = ceiling.max(limits.start_m);
    let levels = (((z_max - z_min) / LEVEL_M).floor() as usize + 1).clamp(1, 2_000);
    let z_of = |j: usize| z_min + j as f64 * LEVEL_M;
    // coverage of every sample at every level, from each sample's covered bands
    let mut bands = Vec::new();
    let mut cover = vec![0u16; n * levels];
    for (i, p) in ps.iter().enumerate() {
        bands.clear();
        for (_, v) in airspace.volumes() {
            let (lo, hi) = v.altitude_range_m();
            if !v.footprint_box().contains(*p) || hi < z_min || lo > z_max {
                continue;
            }
            bands.push(v);
        }
        for j in 0..levels {
            let z = z_of(j);
            cover[i * levels + j] =
                bands.iter().filter(|v| v.contains(*p, z)).count().min(usize::from(u16::MAX)) as u16;
        }
    }
    let step = ps[0].distance(ps[1]).max(1.0);
    let climb_run = ((LEVEL_M / (limits.climb_gradient * GRADIENT_SHARE * step)).ceil() as usize).max(1);
    let descent_run = ((LEVEL_M / (limits.descent_gradient * GRADIENT_SHARE * step)).ceil() as usize).max(1);
    // the steepest climb from the start's level reaches one level every `climb_run` samples,
    // linearly between: a floor above that is lowered to it (the start may be below the
    // floor, or the ground rise faster than the vehicle climbs)
    let start_level_m = z_min + ((limits.start_m - z_min) / LEVEL_M).round().max(0.0) * LEVEL_M;
    let mut kept = true;
    for (i, f) in floor.iter_mut().enumerate() {
        let reach = start_level_m + LEVEL_M * i as f64 / climb_run as f64;
        if f.is_finite() && *f > reach {
            *f = reach;
            kept = false;
        }
    }
    let floor = floor;
    let ok = |i: usize, z: f64| z >= floor[i] && z <= ceiling;
    let w = limits.exposure_weight;
    // the 3-D length of each stretch between consecutive samples flown level, in a climb and
    // in a descent (a leg changes one level over `climb_run` or `descent_run` stretches)
    let run2: Vec<f64> = ps.windows(2).map(|p| p[0].distance_squared(p[1])).collect();
    let stretch = |rise: f64| -> Vec<f64> { run2.iter().map(|r| (r + rise * rise).sqrt()).collect() };
    let (d_level, d_climb, d_descent) =
        (stretch(0.0), stretch(LEVEL_M / climb_run as f64), stretch(LEVEL_M / descent_run as f64));
    // cost of flying from sample i at level j to sample i + m at level j2 (j, or one level up
    // over `climb_run` samples, or down over `descent_run`), altitude linear; the coverage of
    // each stretch is that of its ends, each at the level nearest its altitude
    let leg = |i: usize, j: usize, m: usize, j2: usize| -> f64 {
        let (z0, z1) = (z_of(j), z_of(j2));
        let d = match j2.cmp(&j) {
            std::cmp::Ordering::Greater => &d_climb,
            std::cmp::Ordering::Less => &d_descent,
            std::cmp::Ordering::Equal => &d_level,
        };
        // the level nearest the altitude at the leg's k-th sample (halfway rounds up)
        let level_at = |k: usize| match j2.cmp(&j) {
            std::cmp::Ordering::Greater => j + usize::from(2 * k >= m),
            std::cmp::Ordering::Less => j - usize::from(2 * k > m),
            std::cmp::Ordering::Equal => j,
        };
        let mut c = 0.0;
        for k in 0..m {
            let (a, b) = (i + k, i + k + 1);
            if b >= n {
                return f64::INFINITY;
            }
            if !ok(b, z0 + (z1 - z0) * (k + 1) as f64 / m as f64) {
                return f64::INFINITY;
            }
            let cov =
                0.5 * (f64::from(cover[a * levels + level_at(k)]) + f64::from(cover[b * levels + level_at(k + 1)]));
            c += d[a] * (1.0 + w * cov);
        }
        c
    };
    let mut cost = vec![f64::INFINITY; n * levels];
    let mut from = vec![(usize::MAX, usize::MAX); n * levels];
    let j0 = (((limits.start_m - z_min) / LEVEL_M).round().max(0.0) as usize).min(levels - 1);
    cost[j0] = 0.0;
    for i in 0..n - 1 {
        for j in 0..levels {
            let c0 = cost[i * levels + j];
            if !c0.is_finite() {
                continue;
            }
            let mut relax = |m: usize, j2: usize| {
                if i + m >= n {
                    return;
                }
                let c = c0 + leg(i, j, m, j2);
                let k = (i + m) * levels + j2;
                if c < cost[k] {
                    cost[k] = c;
                    from[k] = (i, j);
                }
            };
            relax(1, j);
            if j + 1 < levels {
                relax(climb_run, j + 1);
            }
            if j > 0 {
                relax(descent_run, j - 1);
            }
        }
    }
    let last = (n - 1) * levels;
    let (mut j, best) = (0..levels).map(|j| (j, cost[last + j])).min_by(|a, b| a.1.total_cmp(&b.1))?;
    if !best.is_finite() {
        return None;
    }
    let mut z = vec![0.0; n];
    let mut i = n - 1;
    z[i] = z_of(j);
    while i > 0 {
        let (pi, pj) = from[i * levels + j];
        let (zi, zp) = (z_of(j), z_of(pj));
        for (k, zk) in z.iter_mut().enumerate().take(i).skip(pi) {
            *zk = zp + (zi - zp) * (k - pi) as f64 / (i - pi) as f64;
        }
        (i, j) = (pi, pj);
    }
    z[0] = limits.start_m;
    Some((simplify(&ps, &z), kept))
}

/// The 3-D points of the samples with their altitudes, dropping every sample on the straight
/// line of its neighbours (in the plane and in altitude) within a few centimetres.
fn simplify(ps: &[Vec2], z: &[f64]) -> Vec<Vec3> {
    let pts: Vec<Vec3> = ps.iter().zip(z).map(|(p, z)| Vec3::new(p.x, p.y, *z)).collect();
    let mut out = vec![pts[0]];
    for k in 1..pts.len() - 1 {
        let (a, b, c) = (*out.last().unwrap_or(&pts[0]), pts[k], pts[k + 1]);
        let ac = c - a;
        let t = (b - a).dot(ac) / ac.length_squared().max(f64::MIN_POSITIVE);
        if (a + t * ac).distance(b) > 0.05 {
            out.push(b);
        }
    }
    out.extend(pts.last());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aabb;
    use crate::threat::{Circle, Shape, Volume};

    fn airspace(volumes: Vec<Volume>) -> Airspace {
        let region = Aabb::from_corners(Vec2::new(-5_000.0, -10_000.0), Vec2::new(65_000.0, 10_000.0));
        Airspace::new(volumes.into_iter().enumerate().collect(), None, &region, &region, 100.0, 4_000.0)
            .expect("no terrain")
    }

    fn limits(start_m: f64) -> ProfileLimits {
        ProfileLimits { start_m, climb_gradient: 0.14, descent_gradient: 0.14, exposure_weight: 10.0 }
    }

    fn altitude_at(profile: &[Vec3], x: f64) -> f64 {
        let k = profile.iter().position(|p| p.x >= x).expect("on the route");
        let (a, b) = (profile[k.saturating_sub(1)], profile[k]);
        if b.x == a.x { b.z } else { a.z + (b.z - a.z) * (x - a.x) / (b.x - a.x) }
    }

    #[test]
    fn the_profile_climbs_over_a_low_ceiling_within_the_gradient() {
        let a = airspace(vec![Volume::Prism {
            shape: Shape::Circle(Circle::new(Vec2::new(30_000.0, 0.0), 10_000.0)),
            floor_m: 0.0,
            ceiling_m: 1_200.0,
        }]);
        let route = [Vec2::ZERO, Vec2::new(60_000.0, 0.0)];
        let p = profile(&a, &route, &limits(400.0)).expect("feasible").0;
        // above the ceiling over the whole footprint, with its margin
        for x in [20_000.0, 25_000.0, 30_000.0, 39_900.0] {
            assert!(altitude_at(&p, x) > 1_200.0, "at {x}: {}", altitude_at(&p, x));
        }
        // within the gradient everywhere
        for w in p.windows(2) {
            let (dh, dz) = (w[0].truncate().distance(w[1].truncate()), w[1].z - w[0].z);
            assert!(dz.abs() <= 0.14 * GRADIENT_SHARE * dh + LEVEL_M + 1e-6, "{w:?}");
        }
        // and no exposure: the route's cost is its 3-D length
        let length: f64 = p.windows(2).map(|w| w[0].distance(w[1])).sum();
        assert!(length < 60_000.0 * 1.01);
    }

    #[test]
    fn the_profile_descends_under_a_high_floor_and_stays_above_the_clearance() {
        let a = airspace(vec![Volume::Prism {
            shape: Shape::Circle(Circle::new(Vec2::new(40_000.0, 0.0), 8_000.0)),
            floor_m: 900.0,
            ceiling_m: 6_000.0,
        }]);
        let p = profile(&a, &[Vec2::ZERO, Vec2::new(60_000.0, 0.0)], &limits(2_000.0)).expect("feasible").0;
        for x in [32_000.0, 40_000.0, 47_900.0] {
            let z = altitude_at(&p, x);
            assert!((100.0..900.0).contains(&z), "at {x}: {z}");
        }
    }

    #[test]
    fn no_profile_climbs_faster_than_the_gradient() {
        // a column of a low ceiling right after the start that needs 1 km of climb in 2 km
        let a = airspace(vec![Volume::Prism {
            shape: Shape::Circle(Circle::new(Vec2::new(12_000.0, 0.0), 10_000.0)),
            floor_m: 0.0,
            ceiling_m: 1_400.0,
        }]);
        let p = profile(&a, &[Vec2::ZERO, Vec2::new(60_000.0, 0.0)], &limits(400.0)).expect("feasible").0;
        // it cannot be above the ceiling at the rim (2 km in): it crosses, then climbs out
        assert!(altitude_at(&p, 2_100.0) < 1_400.0);
        assert!(altitude_at(&p, 21_900.0) > 1_400.0);
    }
}
