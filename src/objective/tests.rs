//! Analytic gradients of the horizon program against central finite differences.

use super::*;
use crate::scenario::Goal;
use crate::threat::{Circle, Polygon, Sector, Shape};
use crate::units::kmh_to_mps;
use approx::assert_relative_eq;

fn spec(with_avoidance: bool) -> HorizonSpec {
    let limits = VehicleLimits {
        speed_min_mps: kmh_to_mps(100.0),
        speed_max_mps: kmh_to_mps(150.0),
        accel_min_mps2: -3.0,
        accel_max_mps2: 5.0,
        max_bank_rad: 25f64.to_radians(),
    };
    let goal = Goal { center_m: Vec2::new(30_000.0, 30_000.0), radius_m: 5_000.0 };
    let cost = ChordCost::new(
        vec![
            Shape::Circle(Circle::new(Vec2::new(6_000.0, 3_000.0), 3_000.0)),
            Shape::Sector(Sector::new(Vec2::new(12_000.0, 9_000.0), 6_000.0, 3.8, 2.0)),
        ],
        10.0,
        goal,
    );
    let frame = ChainFrame {
        p0_m: Vec2::new(0.0, 0.0),
        v0_mps: Vec2::new(30.0, 18.0),
        t0_s: 40.0,
        segments: 3,
        length_scale_m: 5_000.0,
        time_scale_s: 150.0,
        vertical: None,
    };
    let points = vec![Vec2::new(16_000.0, 15_000.0), Vec2::new(22_000.0, 21_000.0)];
    HorizonSpec {
        frame,
        limits,
        cost,
        terminal: Terminal::Route { points, remaining_m: vec![25_000.0, 17_000.0], direct: true },
        movers: vec![PredictedMover {
            position_m: Vec2::new(9_000.0, 11_000.0),
            velocity_mps: Vec2::new(-6.0, -6.0),
            clearance_m: 5_500.0,
            growth_mps: 2.0,
            growth_cap_m: 400.0,
            t_ref_s: 40.0,
        }],
        fence: Some(Fence::rectangle(Vec2::new(-5_000.0, -5_000.0), Vec2::new(50_000.0, 50_000.0))),
        keep_out: vec![
            Shape::Circle(Circle::new(Vec2::new(4_000.0, 9_000.0), 2_000.0)),
            Shape::Sector(Sector::new(Vec2::new(15_000.0, 3_000.0), 5_000.0, 2.5, 1.5)),
        ],
        keep_out_clearance_m: 30.0,
        avoidance: with_avoidance.then_some(Avoidance {
            heading_weight: 5.0,
            speed_weight: 10.0,
            scale_m: 1_000.0,
            heading0: Vec2::new(30.0, 18.0).normalize(),
        }),
        min_total_s: Some(500.0),
        settings: HorizonSettings {
            chords: 16,
            keep_out_samples: 16,
            mover_samples: 6,
            cruise_speed_mps: 34.7,
            speed_preference_m: 50.0,
            slowdown_weight: 1.0,
            look_ahead: false,
            duration_preference_m: 20.0,
            duration_bounds_s: (10.0, 300.0),
        },
        vertical: None,
        sides: Vec::new(),
        loop_guard: None,
    }
}

fn x0() -> Vec<f64> {
    vec![1.0, 0.5, 1.05, 1.8, 1.4, 0.9, 2.6, 2.3, 1.2]
}

/// [`spec`] with a second moving threat ahead of the chain's end, in the way of the
/// cost-to-go's chords, and the look-ahead on.
fn spec_looking_ahead() -> HorizonSpec {
    let mut s = spec(false);
    s.movers.push(PredictedMover {
        position_m: Vec2::new(16_500.0, 12_500.0),
        velocity_mps: Vec2::new(-3.0, 2.0),
        clearance_m: 2_500.0,
        growth_mps: 0.0,
        growth_cap_m: 0.0,
        t_ref_s: 40.0,
    });
    s.settings.look_ahead = true;
    s
}

#[test]
fn the_look_ahead_charges_the_cost_to_go_for_a_moving_threat_in_its_way() {
    let ahead = spec_looking_ahead();
    let mut blind = ahead.clone();
    blind.settings.look_ahead = false;
    let (with, without) =
        (HorizonProblem::new(ahead).objective(&x0(), None), HorizonProblem::new(blind).objective(&x0(), None));
    assert!(with > without + 1e-3, "{with} vs {without}");
}

#[test]
fn objective_gradient_matches_finite_differences() {
    for (avoid, look) in [(false, false), (true, false), (false, true)] {
        let p = HorizonProblem::new(if look { spec_looking_ahead() } else { spec(avoid) });
        let x = x0();
        let mut g = vec![0.0; p.dimension()];
        p.objective(&x, Some(&mut g));
        for k in 0..p.dimension() {
            let h = 1e-6;
            let mut xp = x.clone();
            xp[k] += h;
            let mut xm = x.clone();
            xm[k] -= h;
            let fd = (p.objective(&xp, None) - p.objective(&xm, None)) / (2.0 * h);
            assert_relative_eq!(g[k], fd, epsilon = 1e-2, max_relative = 1e-4);
        }
    }
}

/// A triangle to evade whose lowest vertex lies `offset_m` beside the chain of [`x0`], at a
/// parameter of its second segment between two keep-out samples.
fn triangle_beside_the_chain(offset_m: f64) -> Shape {
    let chain = HorizonProblem::new(spec(false)).segments(&x0());
    let curve = QuadBezier::new(chain[1].p0, chain[1].p1, chain[1].p2);
    let u = 8.5 / 16.0;
    let left = curve.deriv(u).perp().normalize();
    let tip = curve.point(u) + offset_m * left;
    let along = curve.deriv(u).normalize();
    Shape::Polygon(Polygon::new(vec![tip, tip + 2_000.0 * left + 600.0 * along, tip + 2_000.0 * left - 600.0 * along]))
}

#[test]
fn constraint_jacobian_matches_finite_differences() {
    // also with a vertex near the chain, where the closest-approach samples count
    let mut near_corner = spec(false);
    near_corner.keep_out.push(triangle_beside_the_chain(60.0));
    for s in [spec(false), near_corner] {
        jacobian_matches_finite_differences(&HorizonProblem::new(s));
    }
}

fn jacobian_matches_finite_differences(p: &HorizonProblem) {
    let x = x0();
    let m = p.constraint_count();
    let n = p.dimension();
    let mut c = vec![0.0; m];
    let mut j = vec![0.0; m * n];
    p.constraints(&x, &mut c, Some(&mut j));
    let h = 1e-7;
    for k in 0..n {
        let mut xp = x.clone();
        xp[k] += h;
        let mut xm = x.clone();
        xm[k] -= h;
        let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
        p.constraints(&xp, &mut cp, None);
        p.constraints(&xm, &mut cm, None);
        for r in 0..m {
            let fd = (cp[r] - cm[r]) / (2.0 * h);
            assert_relative_eq!(j[r * n + k], fd, epsilon = 1e-5, max_relative = 1e-4);
        }
    }
}

#[test]
fn keep_out_rows_see_a_corner_or_a_small_circle_passed_between_their_samples() {
    // The chain passes a vertex, or a 100 m circle, 10 m away, between two samples that are
    // far from it: the row must see it and report the 30 m clearance as broken.
    let chain = HorizonProblem::new(spec(false)).segments(&x0());
    let curve = QuadBezier::new(chain[1].p0, chain[1].p1, chain[1].p2);
    let u = 8.5 / 16.0;
    let left = curve.deriv(u).perp().normalize();
    let small_circle = Shape::Circle(Circle::new(curve.point(u) + 110.0 * left, 100.0));
    for shape in [triangle_beside_the_chain(10.0), small_circle] {
        let mut s = spec(false);
        s.movers.clear();
        s.min_total_s = None;
        s.keep_out = vec![shape.clone()];
        let p = HorizonProblem::new(s.clone());
        let x = x0();
        let sampled =
            (1..=16).map(|j| shape.signed_distance_m(curve.point(f64::from(j) / 16.0))).fold(f64::INFINITY, f64::min);
        let dense = (0..=20_000)
            .map(|k| shape.signed_distance_m(curve.point(f64::from(k) / 20_000.0)))
            .fold(f64::INFINITY, f64::min);
        assert!(sampled > 60.0 && (dense - 10.0).abs() < 0.5, "setup: samples {sampled} m, closest {dense} m");
        let mut c = vec![0.0; p.constraint_count()];
        p.constraints(&x, &mut c, None);
        let row = c[c.len() - 1];
        let softmin_m = s.keep_out_clearance_m - row * s.frame.length_scale_m;
        assert!(row > 0.0, "the clearance is broken at the closest approach");
        assert!(softmin_m <= dense + 1e-6, "the row's distance {softmin_m} m is above the closest approach {dense} m");
        assert!(softmin_m > dense - 3.0 * SOFTMIN_M, "the soft minimum stays near the closest approach");
    }
}

#[test]
fn constraints_measure_the_true_kinematics() {
    // A straight segment at exactly v_max is on the speed bound; half-speed violates v_min.
    let mut s = spec(false);
    s.movers.clear();
    s.fence = None;
    s.keep_out.clear();
    s.min_total_s = None;
    s.frame.segments = 1;
    let vmax = s.limits.speed_max_mps;
    s.frame.v0_mps = Vec2::new(vmax, 0.0);
    let p = HorizonProblem::new(s.clone());
    let x = s.frame.encode(&[Vec2::new(vmax * 100.0, 0.0)], &[100.0]);
    let mut c = vec![0.0; p.constraint_count()];
    p.constraints(&x, &mut c, None);
    assert_relative_eq!(c[0], 0.0, epsilon = 1e-12);
    assert!(c[1] < 0.0 && c[2] < 0.0 && c[3] < 0.0);
    let slow = s.frame.encode(&[Vec2::new(vmax * 100.0, 0.0)], &[300.0]);
    p.constraints(&slow, &mut c, None);
    assert!(c[1] > 0.0, "the curve doubles back, so its slowest speed violates v_min");
    // Braking from v_max to v_min within 4 s along a line: 3.5 m/s² exceeds a_min = −3.
    let vmin = s.limits.speed_min_mps;
    let brake = s.frame.encode(&[Vec2::new(2.0 * vmax + 2.0 * vmin, 0.0)], &[4.0]);
    p.constraints(&brake, &mut c, None);
    assert_relative_eq!(c[1], 0.0, epsilon = 1e-12);
    assert!(c[0] < 0.0);
    // rows: v_max, v_min, |a|, lateral (25° of bank: 4.57 < 5 m/s²), a_t min (−3 > −5); the
    // a_t max row (5 m/s², the magnitude bound itself) is implied and left out
    assert_eq!(c.len(), 5);
    assert_relative_eq!(c[4], (-3.0 + (vmax - vmin) / 4.0) / 5.0, epsilon = 1e-12);
    assert!(c[4] > 0.0);
}

#[test]
fn moving_threats_count_only_until_the_arrival_circle() {
    // A parked threat on the chain's end: a collision course, unless the mission has ended
    // by then in an arrival circle the chain enters in its second segment.
    let mut s = spec(false);
    s.keep_out.clear();
    s.min_total_s = None;
    let x = x0();
    let chain = HorizonProblem::new(s.clone()).segments(&x);
    let end = chain[2].p2;
    let clearance_m = 500.0;
    s.movers = vec![PredictedMover {
        position_m: end,
        velocity_mps: Vec2::ZERO,
        clearance_m,
        growth_mps: 0.0,
        growth_cap_m: 0.0,
        t_ref_s: s.frame.t0_s,
    }];
    let mid = chain[1];
    let radius_m = 0.3 * mid.p0.distance(mid.p2);
    let inside = Goal { center_m: mid.p2, radius_m };
    assert!(inside.center_m.distance(end) > radius_m, "the threat waits beyond the arrival circle");
    // the chain up to its entry into the circle stays clear of the threat (dense check)
    let mut before_entry = f64::INFINITY;
    'chain: for sg in &chain {
        let curve = QuadBezier::new(sg.p0, sg.p1, sg.p2);
        for k in 0..=1000 {
            let q = curve.point(k as f64 / 1000.0);
            if inside.contains(q) {
                break 'chain;
            }
            before_entry = before_entry.min(q.distance(end));
        }
    }
    assert!(before_entry > clearance_m + 100.0, "setup: {before_entry} m before the entry");

    // with the arrival circle far away, the threat must be cleared
    let far = HorizonProblem::new(s.clone());
    assert!(far.violations(&x).clearance > 0.0);
    assert!(far.clearance_left_m(&x)[0] < 0.0);
    // entering the circle first: nothing to clear
    s.cost = ChordCost::new(Vec::new(), 10.0, inside);
    let arrive = HorizonProblem::new(s);
    assert!(arrive.violations(&x).clearance <= 0.0);
    assert!(arrive.clearance_left_m(&x)[0] > 0.0);
}

mod vertical {
    //! The horizon program with altitude planned, over synthetic hills.

    use super::*;
    use crate::airspace::{Airspace, ENVELOPE_RADIUS_M};
    use crate::geo::{GeoPoint, LocalFrame, OriginSource};
    use crate::geometry::Aabb;
    use crate::objective::chain::VerticalFrame;
    use crate::objective::volume_cost::VolumeCost;
    use crate::terrain::{Terrain, synth};
    use crate::threat::Volume;
    use std::sync::Arc;

    /// Rolling hills and, across the chains' way, a knife-edge ridge 400 m wide at its
    /// foot: samples far enough apart straddle it.
    fn hills(p: Vec2) -> f64 {
        let (x, y) = (p.x / 1000.0, p.y / 1000.0);
        let ridge = 1000.0 * (1.0 - ((x + y - 14.0).abs() / 0.2 / std::f64::consts::SQRT_2)).max(0.0);
        300.0 + 180.0 * (0.35 * x).sin() * (0.28 * y + 0.4).cos() + 90.0 * (0.9 * x - 0.6 * y).sin() + ridge
    }

    fn airspace() -> Arc<Airspace> {
        let frame = LocalFrame::new(GeoPoint::new(46.0, 8.0), OriginSource::Scenario);
        let region = Aabb::from_corners(Vec2::new(-8_000.0, -8_000.0), Vec2::new(36_000.0, 36_000.0));
        let terrain = Terrain::new(synth::dem_from_fn(&frame, &region, 100.0, hills), frame, "hills");
        let volumes = vec![(
            0,
            Volume::Prism {
                shape: Shape::Circle(Circle::new(Vec2::new(14_000.0, 11_000.0), 2_500.0)),
                floor_m: 0.0,
                ceiling_m: 700.0,
            },
        )];
        let core = region.inflated(-1_000.0);
        Arc::new(Airspace::new(volumes, Some(terrain), &core, &region, 100.0, 3_000.0).expect("covered"))
    }

    #[test]
    fn a_cost_to_go_chord_pays_for_the_ground_it_runs_through() {
        use crate::objective::vertical::{CHORD_GROUND_WEIGHT, chord_ground_m};
        let a = airspace();
        // across the ridge (x + y = 14 km, some 1300 m high) at 800 m: through it
        let (p, q) = (Vec3::new(4_000.0, 5_000.0, 800.0), Vec3::new(12_000.0, 9_000.0, 800.0));
        let priced = chord_ground_m(&a, p, q, None);
        // the same integral, w·∫ max(0, S − z) ds, by 1 m steps
        let n = p.distance(q).ceil() as usize;
        let fine: f64 = (0..n)
            .map(|j| {
                let x = p.lerp(q, (j as f64 + 0.5) / n as f64);
                (a.lowest_safe_m(x.truncate()).0 - x.z).max(0.0)
            })
            .sum::<f64>()
            * CHORD_GROUND_WEIGHT
            * p.distance(q)
            / n as f64;
        assert!(fine > 5_000.0, "the chord runs deep through the ridge: {fine}");
        assert!((priced - fine).abs() <= 0.15 * fine, "{priced} against {fine}");
        // over everything: free
        let lift = Vec3::new(0.0, 0.0, 1_700.0);
        assert_eq!(chord_ground_m(&a, p + lift, q + lift, None), 0.0);
        // the gradient in p against central differences, off the samples' kinks
        let p = p + Vec3::new(1.23, -2.34, 0.456);
        let mut g = Vec3::ZERO;
        let value = chord_ground_m(&a, p, q, Some(&mut g));
        assert!(value > 0.0);
        for e in [Vec3::X, Vec3::Y, Vec3::Z] {
            let h = 0.05;
            let fd = (chord_ground_m(&a, p + h * e, q, None) - chord_ground_m(&a, p - h * e, q, None)) / (2.0 * h);
            assert_relative_eq!(g.dot(e), fd, max_relative = 1e-3, epsilon = 1e-6);
        }
    }

    #[test]
    fn a_chord_s_ground_price_passes_only_samples_that_would_add_nothing() {
        use crate::objective::vertical::{CHORD_GROUND_WEIGHT, chord_ground_m};
        let a = airspace();
        // the price as a plain midpoint sum over the same 48 samples, each read
        let plain = |p: Vec3, q: Vec3| -> (f64, Vec3) {
            let (d, m) = (q - p, 48.0);
            let (mut area, mut g) = (0.0, Vec3::ZERO);
            for j in 0..48 {
                let s = (j as f64 + 0.5) / m;
                let x = p + s * d;
                let (safe, gs) = a.lowest_safe_m(x.truncate());
                if safe - x.z > 0.0 && safe.is_finite() {
                    area += safe - x.z;
                    g += (1.0 - s) * Vec3::new(gs.x, gs.y, -1.0);
                }
            }
            let (k, len) = (CHORD_GROUND_WEIGHT / m, d.length());
            if area <= 0.0 { (0.0, Vec3::ZERO) } else { (k * len * area, k * (len * g - area * d / len)) }
        };
        let mut priced = 0;
        for k in 0..400 {
            let t = k as f64;
            let p = Vec2::new(-4_000.0 + (t * 613.0) % 36_000.0, -4_000.0 + (t * 419.0) % 36_000.0);
            let q = p + (500.0 + (t * 97.0) % 12_000.0) * Vec2::new((t * 2.4).cos(), (t * 2.4).sin());
            // from well under the ground to grazing it and well over it
            let z = |x: Vec2, j: f64| a.lowest_safe_m(x).0.min(3_000.0) + ((k as f64 * j) % 9.0 - 4.0) * 80.0;
            let (p, q) = (Vec3::new(p.x, p.y, z(p, 1.0)), Vec3::new(q.x, q.y, z(q, 2.0)));
            let mut g = Vec3::ZERO;
            let value = chord_ground_m(&a, p, q, Some(&mut g));
            let (want, want_g) = plain(p, q);
            assert!(value == want && g == want_g, "chord {p} to {q}: {value} {g} against {want} {want_g}");
            priced += usize::from(want > 0.0);
        }
        assert!((50..350).contains(&priced), "the chords both run through the ground and clear it: {priced}");
    }

    fn spec3() -> HorizonSpec {
        let mut s = spec(false);
        let a = airspace();
        s.frame.vertical = Some(VerticalFrame { z0_m: 900.0, vz0_mps: 1.0, scale_m: 750.0 });
        let evade = Volume::Prism {
            shape: Shape::Sector(Sector::new(Vec2::new(15_000.0, 3_000.0), 5_000.0, 2.5, 1.5)),
            floor_m: 0.0,
            ceiling_m: 1_000.0,
        };
        let cost = VolumeCost::new(a.volumes().iter().map(|(_, v)| v.clone()).collect(), 10.0, s.cost.goal());
        s.keep_out.clear();
        let (tmax, vmax) = (s.settings.duration_bounds_s.1, s.limits.speed_max_mps);
        s.vertical = Some(VerticalSpec {
            cost,
            terminal: Terminal3 {
                points: vec![Vec3::new(16_000.0, 15_000.0, 1_100.0), Vec3::new(22_000.0, 21_000.0, 900.0)],
                remaining_m: vec![25_000.0, 17_000.0],
                direct: true,
                ground_top_m: f64::INFINITY,
            },
            keep_out: vec![evade],
            airspace: a,
            climb_mps: (-4.0, 5.0),
            vertical_accel_max_mps2: 1.0,
            terrain_samples: (tmax * vmax / ENVELOPE_RADIUS_M).ceil() as usize,
            terrain_margin_m: 10.0,
        });
        s
    }

    /// [`x0`] moved off the envelope's nodes (where its slope jumps), with altitudes.
    fn x3() -> Vec<f64> {
        let mut x: Vec<f64> = x0().iter().map(|v| v + 0.001_23).collect();
        x.extend_from_slice(&[0.2, 0.35, 0.1]);
        x
    }

    #[test]
    fn objective_and_constraint_gradients_match_finite_differences() {
        let p = HorizonProblem::new(spec3());
        let x = x3();
        assert_eq!(p.dimension(), 12);
        let mut g = vec![0.0; p.dimension()];
        p.objective(&x, Some(&mut g));
        for k in 0..p.dimension() {
            let h = 1e-6;
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let fd = (p.objective(&xp, None) - p.objective(&xm, None)) / (2.0 * h);
            assert_relative_eq!(g[k], fd, epsilon = 1e-2, max_relative = 1e-4);
        }
        let m = p.constraint_count();
        let n = p.dimension();
        let (mut c, mut j) = (vec![0.0; m], vec![0.0; m * n]);
        p.constraints(&x, &mut c, Some(&mut j));
        let h = 1e-7;
        for k in 0..n {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
            p.constraints(&xp, &mut cp, None);
            p.constraints(&xm, &mut cm, None);
            for r in 0..m {
                let fd = (cp[r] - cm[r]) / (2.0 * h);
                // the envelope is bilinear: its slope jumps between cells
                assert_relative_eq!(j[r * n + k], fd, epsilon = 2e-4, max_relative = 1e-3);
            }
        }
    }

    #[test]
    fn the_ground_and_volume_rows_alone_have_their_own_tolerance() {
        use crate::solver::slsqp::FEASIBILITY_TOL;
        let flat = HorizonProblem::new(spec(false));
        assert!((0..flat.constraint_count()).all(|r| flat.row_tolerance(r) == FEASIBILITY_TOL));
        let p = HorizonProblem::new(spec3());
        let m = p.constraint_count();
        let loose: Vec<usize> = (0..m).filter(|&r| p.row_tolerance(r) == crate::objective::GROUND_ROW_TOL).collect();
        // one ground row per segment and the one volume's row, which comes last
        assert_eq!(loose.len(), 3 + 1, "{loose:?}");
        assert_eq!(loose.last(), Some(&(m - 1)));
        assert!((0..m).filter(|r| !loose.contains(r)).all(|r| p.row_tolerance(r) == FEASIBILITY_TOL));
    }

    #[test]
    fn a_chain_whose_terrain_rows_hold_clears_the_ground_everywhere() {
        // random chains over the hills: wherever the terrain rows are met, the exact ground,
        // sampled every few metres along every segment, stays the clearance below the path;
        // with the least sample count from the longest segment, and with none (each segment
        // then counts its own samples from its length)
        for least in [None, Some(2)] {
            let mut spec = spec3();
            if let (Some(least), Some(v)) = (least, spec.vertical.as_mut()) {
                v.terrain_samples = least;
            }
            chains_meeting_the_terrain_rows_clear_the_ground(&HorizonProblem::new(spec));
        }
    }

    fn chains_meeting_the_terrain_rows_clear_the_ground(p: &HorizonProblem) {
        let a = airspace();
        let terrain = a.terrain().expect("terrain");
        let mut next = crate::test_support::uniform(7);
        let mut checked = 0;
        for _ in 0..400 {
            let mut x = x3();
            for v in x.iter_mut().take(9) {
                *v += 0.4 * (next() - 0.5);
            }
            for v in x.iter_mut().skip(9) {
                *v = 0.1 + 0.6 * next();
            }
            let mut c = vec![0.0; p.constraint_count()];
            p.constraints(&x, &mut c, None);
            let v = p.violations(&x);
            if v.terrain > 0.0 {
                continue;
            }
            checked += 1;
            for seg in p.segments(&x) {
                let timed = seg.timed();
                for k in 1..=2_000 {
                    let u = f64::from(k) / 2_000.0;
                    let q = timed.curve.point(u);
                    let ground = terrain.height_m(q).expect("covered");
                    assert!(timed.altitude_m(u) >= ground + 100.0, "at {q}: {} over {ground}", timed.altitude_m(u));
                }
            }
        }
        assert!(checked > 40, "too few random chains clear the terrain rows: {checked}");
    }
}
