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
    profile_with(airspace, points, limits, true)
}

/// The altitude of level `j` above the lowest, `z_min`, m.
fn level_m(z_min: f64, j: usize) -> f64 {
    z_min + j as f64 * LEVEL_M
}

/// How many levels the program holds: up to the lowest level at or above the start and every
/// floor that no volume covers, or all `levels` when that level is above the ceiling.
///
/// Clipping a profile at such a level keeps it within the floors and the ceiling and keeps
/// its moves (a climb past the level becomes level flight), shortens every stretch it
/// changes and covers none more (every volume is wholly below the level or starts above
/// it, so none covers the level that does not cover all above it): the cheapest profile
/// is strictly cheaper than any that flies above it, and the program need not hold the
/// levels above. Scenes without volumes over their terrain gain most: their ceiling is
/// often kilometres above the highest ground.
fn top_level(airspace: &Airspace, floor: &[f64], z_min: f64, ceiling: f64, start_m: f64, levels: usize) -> usize {
    let top = floor.iter().copied().filter(|f| f.is_finite()).fold(start_m, f64::max);
    let ranges: Vec<(f64, f64)> = airspace.volumes().iter().map(|(_, v)| v.altitude_range_m()).collect();
    let z = |j: usize| level_m(z_min, j);
    let mut j = ((top - z_min) / LEVEL_M).ceil().max(0.0) as usize;
    while j < levels {
        // a radar counts as covering its whole band: exposure within it may change with
        // altitude
        if z(j) < top {
            j += 1;
        } else if let Some(hi) =
            ranges.iter().filter(|(lo, hi)| *lo <= z(j) && z(j) <= *hi).map(|r| r.1).reduce(f64::max)
        {
            j = (((hi - z_min) / LEVEL_M).floor().max(0.0) as usize + 1).max(j + 1);
        } else {
            break;
        }
    }
    // the level must be flyable; else the program keeps every level
    if j >= levels || z(j) > ceiling { levels } else { j + 1 }
}

/// [`profile`], with the levels above [`top_level`] left out or not (`prune`): the same
/// answer either way, which a test holds it to.
fn profile_with(
    airspace: &Airspace,
    points: &[Vec2],
    limits: &ProfileLimits,
    prune: bool,
) -> Option<(Vec<Vec3>, bool)> {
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
    let levels = if prune { top_level(airspace, &floor, z_min, ceiling, limits.start_m, levels) } else { levels };
    // the levels' altitudes, once: a `usize` to `f64` conversion is several instructions on
    // the baseline target, and the program reads them millions of times
    let z_levels: Vec<f64> = (0..levels).map(|j| level_m(z_min, j)).collect();
    let z_of = |j: usize| z_levels[j];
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
    // 1, 2, … as f64, up to each run's length
    let (climb_steps, descent_steps): (Vec<f64>, Vec<f64>) =
        ((1..=climb_run).map(|k| k as f64).collect(), (1..=descent_run).map(|k| k as f64).collect());
    // cost of flying from sample i at level j one level up over `climb_run` samples or down
    // over `descent_run`, altitude linear; the coverage of each stretch is that of its ends,
    // each at the level nearest its altitude
    let slope_leg = |i: usize, j: usize, up: bool| -> f64 {
        let (m, j2, d, steps) = if up {
            (climb_run, j + 1, &d_climb, &climb_steps)
        } else {
            (descent_run, j - 1, &d_descent, &descent_steps)
        };
        if i + m >= n {
            return f64::INFINITY;
        }
        let (z0, z1) = (z_of(j), z_of(j2));
        let mut c = 0.0;
        // stretch k runs from sample i + k at the level nearest its altitude (halfway rounds
        // up) to sample i + k + 1 at the level nearest its
        let mut level_a = j;
        for k in 0..m {
            let (a, b) = (i + k, i + k + 1);
            let z = z0 + (z1 - z0) * steps[k] / steps[m - 1];
            if !ok(b, z) {
                return f64::INFINITY;
            }
            let level_b = if up { j + usize::from(2 * (k + 1) >= m) } else { j - usize::from(2 * (k + 1) > m) };
            let cov = 0.5 * (f64::from(cover[a * levels + level_a]) + f64::from(cover[b * levels + level_b]));
            c += d[a] * (1.0 + w * cov);
            level_a = level_b;
        }
        c
    };
    // the same for a level stretch from sample i
    let level_leg = |i: usize, j: usize| -> f64 {
        let b = i + 1;
        if b >= n || !ok(b, z_of(j)) {
            return f64::INFINITY;
        }
        let cov = 0.5 * (f64::from(cover[i * levels + j]) + f64::from(cover[b * levels + j]));
        d_level[i] * (1.0 + w * cov)
    };
    let mut cost = vec![f64::INFINITY; n * levels];
    // where each state's cheapest path came from, as (sample, level); u32 halves the table
    let mut from = vec![(u32::MAX, u32::MAX); n * levels];
    let j0 = (((limits.start_m - z_min) / LEVEL_M).round().max(0.0) as usize).min(levels - 1);
    cost[j0] = 0.0;
    for i in 0..n - 1 {
        for j in 0..levels {
            let c0 = cost[i * levels + j];
            if !c0.is_finite() {
                continue;
            }
            let here = (i as u32, j as u32);
            let k = (i + 1) * levels + j;
            let c = c0 + level_leg(i, j);
            if c < cost[k] {
                cost[k] = c;
                from[k] = here;
            }
            let mut relax = |m: usize, j2: usize| {
                if i + m >= n {
                    return;
                }
                let c = c0 + slope_leg(i, j, j2 > j);
                let k = (i + m) * levels + j2;
                if c < cost[k] {
                    cost[k] = c;
                    from[k] = here;
                }
            };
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
        let (pi, pj) = (pi as usize, pj as usize);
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

    proptest::proptest! {
        #[test]
        fn leaving_out_the_levels_above_the_top_changes_no_profile(
            start_m in 100.0..3_000.0f64,
            volumes in proptest::collection::vec(
                (0.0..60_000.0f64, -8_000.0..8_000.0f64, 1_000.0..9_000.0f64, 0.0..3_500.0f64, 25.0..3_000.0f64),
                0..4,
            ),
            bend_m in -8_000.0..8_000.0f64,
        ) {
            let a = airspace(
                volumes
                    .into_iter()
                    .map(|(x, y, r, floor_m, depth_m)| Volume::Prism {
                        shape: Shape::Circle(Circle::new(Vec2::new(x, y), r)),
                        floor_m,
                        ceiling_m: floor_m + depth_m,
                    })
                    .collect(),
            );
            let route = [Vec2::ZERO, Vec2::new(30_000.0, bend_m), Vec2::new(60_000.0, 0.0)];
            let lim = limits(start_m);
            proptest::prop_assert_eq!(profile_with(&a, &route, &lim, true), profile_with(&a, &route, &lim, false));
        }
    }

    #[test]
    fn above_the_ground_and_every_volume_no_level_is_kept() {
        // no terrain: the floor is the clearance, 100 m; a volume from 500 to 1 000 m
        let a = airspace(vec![Volume::Prism {
            shape: Shape::Circle(Circle::new(Vec2::new(30_000.0, 0.0), 5_000.0)),
            floor_m: 500.0,
            ceiling_m: 1_000.0,
        }]);
        let floor = [100.0, 100.0];
        // from a start at 300 m the lowest level above the start clears the volume's floor
        assert_eq!(top_level(&a, &floor, 100.0, 4_000.0, 300.0, 157), 9);
        // from 700 m, inside the volume's band, the top is the first level over its ceiling
        assert_eq!(top_level(&a, &floor, 100.0, 4_000.0, 700.0, 157), 38);
        // a volume reaching past the ceiling keeps every level
        let tall = airspace(vec![Volume::Prism {
            shape: Shape::Circle(Circle::new(Vec2::new(30_000.0, 0.0), 5_000.0)),
            floor_m: 500.0,
            ceiling_m: 6_000.0,
        }]);
        assert_eq!(top_level(&tall, &floor, 100.0, 4_000.0, 700.0, 157), 157);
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
