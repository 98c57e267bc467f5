//! Known geometric answers for every shape, plus randomized agreement between the exact
//! segment clipping and dense point sampling.

use super::*;
use approx::assert_relative_eq;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn v(x: f64, y: f64) -> Vec2 {
    Vec2::new(x, y)
}

/// Length of `a`–`b` inside `shape` by sampling `n` midpoints (independent of the clipping).
fn sampled_inside_length(shape: &Shape, a: Vec2, b: Vec2, n: usize) -> f64 {
    let len = a.distance(b);
    (0..n).filter(|&k| shape.contains(a.lerp(b, (k as f64 + 0.5) / n as f64))).count() as f64 * len / n as f64
}

#[test]
fn segment_distance_known_answers() {
    // sector facing east, 90° opening, radius 10 at the origin: edges at ±45°
    let s = Shape::Sector(Sector::new(v(0.0, 0.0), 10.0, 0.0, FRAC_PI_2));
    // vertical segment beyond the arc: nearest the arc's middle, 12 − 10
    assert_relative_eq!(s.segment_distance_m(v(12.0, -1.0), v(12.0, 1.0)).expect("disjoint"), 2.0, epsilon = 1e-12);
    // behind the apex: nearest the apex
    assert_relative_eq!(s.segment_distance_m(v(-3.0, -5.0), v(-3.0, 5.0)).expect("disjoint"), 3.0, epsilon = 1e-12);
    // above the upper edge (the line y = x), parallel to it at distance √2
    let d = s.segment_distance_m(v(1.0, 3.0), v(4.0, 6.0)).expect("disjoint");
    assert_relative_eq!(d, 2f64.sqrt(), epsilon = 1e-12);
    // through it
    assert_eq!(s.segment_distance_m(v(5.0, -5.0), v(5.0, 5.0)), None);
    // a square polygon 0..2: a segment 3 to its right
    let g = Shape::Polygon(Polygon::new(vec![v(0.0, 0.0), v(2.0, 0.0), v(2.0, 2.0), v(0.0, 2.0)]));
    assert_relative_eq!(g.segment_distance_m(v(5.0, -4.0), v(5.0, 4.0)).expect("disjoint"), 3.0, epsilon = 1e-12);
    assert_eq!(g.segment_distance_m(v(1.0, 1.0), v(5.0, 1.0)), None);
}

#[test]
fn circle_known_answers() {
    let c = Shape::Circle(Circle::new(v(10.0, 0.0), 5.0));
    assert!(c.contains(v(15.0, 0.0)), "rim is inside");
    assert!(!c.contains(v(15.0001, 0.0)));
    assert_relative_eq!(c.signed_distance_m(v(10.0, 0.0)), -5.0);
    assert_relative_eq!(c.signed_distance_m(v(10.0, 8.0)), 3.0);
    assert_relative_eq!(c.depth_m(v(12.0, 0.0)), 3.0);
    assert_relative_eq!(c.depth_m(v(20.0, 0.0)), 0.0);
    // chord through the centre and a chord at distance 3: 2·sqrt(25 − 9) = 8
    assert_relative_eq!(c.inside_length_m(v(0.0, 0.0), v(20.0, 0.0)), 10.0, epsilon = 1e-12);
    assert_relative_eq!(c.inside_length_m(v(0.0, 3.0), v(20.0, 3.0)), 8.0, epsilon = 1e-12);
    // segment ending inside
    assert_relative_eq!(c.inside_length_m(v(0.0, 0.0), v(10.0, 0.0)), 5.0, epsilon = 1e-12);
    // missing segment and a segment wholly inside
    assert_relative_eq!(c.inside_length_m(v(0.0, 6.0), v(20.0, 6.0)), 0.0);
    assert_relative_eq!(c.inside_length_m(v(9.0, 0.0), v(11.0, 1.0)), 5f64.sqrt(), epsilon = 1e-12);
}

#[test]
fn sector_facing_west_known_answers() {
    // Apex at the origin, radius 10, facing west (180°), 120° opening: bearings 120°..240°.
    let s = Shape::Sector(Sector::new(v(0.0, 0.0), 10.0, PI, 120f64.to_radians()));
    assert!(s.contains(v(-5.0, 0.0)));
    assert!(s.contains(v(0.0, 0.0)), "apex is inside");
    assert!(!s.contains(v(5.0, 0.0)), "behind the apex is outside");
    assert!(!s.contains(v(-1.0, 5.0)), "bearing 101° is outside the span");
    assert!(s.contains(v(-5.0, 5.0)), "bearing 135° is inside");
    assert!(!s.contains(v(-11.0, 0.0)), "beyond the radius");
    // on the edge at bearing 120°
    let edge = 4.0 * Vec2::new(120f64.to_radians().cos(), 120f64.to_radians().sin());
    assert!(s.contains(edge));
    // distance from an interior point to the nearest boundary: the arc (1) vs the edges
    assert_relative_eq!(s.signed_distance_m(v(-9.0, 0.0)), -1.0, epsilon = 1e-12);
    // point straight behind the apex: nearest boundary point is the apex
    assert_relative_eq!(s.signed_distance_m(v(3.0, 0.0)), 3.0, epsilon = 1e-12);
    // point outside beyond the arc on the axis
    assert_relative_eq!(s.signed_distance_m(v(-13.0, 0.0)), 3.0, epsilon = 1e-12);
    // A horizontal line y = 0 from x = 5 to x = -15 is inside on [-10, 0]
    assert_relative_eq!(s.inside_length_m(v(5.0, 0.0), v(-15.0, 0.0)), 10.0, epsilon = 1e-9);
    // A vertical line x = -2: inside while the bearing is within ±60° of west, i.e. |y| ≤ 2·tan 60°
    let half = 2.0 * 60f64.to_radians().tan();
    assert_relative_eq!(s.inside_length_m(v(-2.0, -20.0), v(-2.0, 20.0)), 2.0 * half, epsilon = 1e-9);
}

#[test]
fn reflex_sector_excludes_only_its_notch() {
    // 270° opening facing east: the notch is the 90° wedge around west.
    let s = Shape::Sector(Sector::new(v(0.0, 0.0), 10.0, 0.0, 270f64.to_radians()));
    assert!(s.contains(v(5.0, 0.0)));
    assert!(s.contains(v(0.0, 5.0)));
    assert!(s.contains(v(0.0, -5.0)));
    assert!(!s.contains(v(-5.0, 0.0)));
    assert!(!s.contains(v(-5.0, 4.0)));
    assert!(s.contains(v(-4.0, 5.0)));
    // Line x = -5 from y = -20 to 20: inside where |y| ≥ 5 (bearing beyond ±135°) and r ≤ 10.
    let inside = 2.0 * (75f64.sqrt() - 5.0);
    assert_relative_eq!(s.inside_length_m(v(-5.0, -20.0), v(-5.0, 20.0)), inside, epsilon = 1e-9);
    assert_relative_eq!(s.signed_distance_m(v(-5.0, 0.0)), 5.0 * FRAC_PI_2.sin() * 2f64.sqrt() / 2.0, epsilon = 1e-9);
}

#[test]
fn full_span_sector_is_a_disc() {
    let s = Shape::Sector(Sector::new(v(1.0, 1.0), 3.0, 0.3, std::f64::consts::TAU));
    let c = Shape::Circle(Circle::new(v(1.0, 1.0), 3.0));
    for p in [v(-1.9, 1.0), v(1.0, 3.9), v(4.1, 1.0), v(1.0, 1.0)] {
        assert_eq!(s.contains(p), c.contains(p));
        assert_relative_eq!(s.signed_distance_m(p), c.signed_distance_m(p), epsilon = 1e-12);
    }
    assert_relative_eq!(
        s.inside_length_m(v(-5.0, 1.5), v(6.0, 0.5)),
        c.inside_length_m(v(-5.0, 1.5), v(6.0, 0.5)),
        epsilon = 1e-9
    );
}

#[test]
fn concave_polygon_known_answers() {
    // A "U": the square [0,30]² minus the notch [10,20]×[10,30].
    let g = Shape::Polygon(Polygon::new(vec![
        v(0.0, 0.0),
        v(30.0, 0.0),
        v(30.0, 30.0),
        v(20.0, 30.0),
        v(20.0, 10.0),
        v(10.0, 10.0),
        v(10.0, 30.0),
        v(0.0, 30.0),
    ]));
    assert!(g.contains(v(5.0, 25.0)));
    assert!(!g.contains(v(15.0, 25.0)), "inside the notch");
    assert!(g.contains(v(15.0, 10.0)), "on the notch floor");
    assert_relative_eq!(g.signed_distance_m(v(15.0, 20.0)), 5.0, epsilon = 1e-12);
    assert_relative_eq!(g.signed_distance_m(v(15.0, 5.0)), -5.0, epsilon = 1e-12);
    // y = 20 crosses both arms: 10 + 10 inside
    assert_relative_eq!(g.inside_length_m(v(-5.0, 20.0), v(35.0, 20.0)), 20.0, epsilon = 1e-9);
    assert_relative_eq!(g.scale_m(), (700.0 / PI).sqrt(), epsilon = 1e-9);
}

#[test]
fn boundary_pieces_are_the_arcs_edges_and_convex_corners() {
    let corners = |s: &Shape| -> Vec<Vec2> {
        s.boundary_pieces()
            .into_iter()
            .filter_map(|p| if let BoundaryPiece::Corner(c) = p { Some(c) } else { None })
            .collect()
    };
    let count = |s: &Shape, arc: bool| {
        s.boundary_pieces()
            .iter()
            .filter(
                |p| if arc { matches!(p, BoundaryPiece::Arc { .. }) } else { matches!(p, BoundaryPiece::Edge { .. }) },
            )
            .count()
    };
    let close = |got: Vec<Vec2>, want: &[Vec2]| {
        assert_eq!(got.len(), want.len(), "{got:?}");
        for w in want {
            assert!(got.iter().any(|g| g.distance(*w) < 1e-9), "{w:?} missing from {got:?}");
        }
    };
    // a quarter sector facing east: its arc, both edges, both arc ends and the apex
    let quarter = Shape::Sector(Sector::new(v(0.0, 0.0), 10.0, 0.0, FRAC_PI_2));
    let h = 10.0 * (0.25 * PI).cos();
    close(corners(&quarter), &[v(h, h), v(h, -h), v(0.0, 0.0)]);
    assert_eq!((count(&quarter, true), count(&quarter, false)), (1, 2));
    // a reflex sector: the apex is a reflex corner
    let wide = Shape::Sector(Sector::new(v(0.0, 0.0), 10.0, 0.0, 1.5 * PI));
    close(corners(&wide), &[v(-h, h), v(-h, -h)]);
    // a disc, as a circle or a full sector: one arc
    for disc in
        [Shape::Sector(Sector::new(v(0.0, 0.0), 10.0, 0.0, 2.0 * PI)), Shape::Circle(Circle::new(v(0.0, 0.0), 10.0))]
    {
        assert_eq!(disc.boundary_pieces(), vec![BoundaryPiece::Arc { center_m: v(0.0, 0.0), radius_m: 10.0 }]);
    }
    // an L-shaped polygon, either way round: six edges, five convex vertices (not the inner one)
    let l = vec![v(0.0, 0.0), v(4.0, 0.0), v(4.0, 1.0), v(1.0, 1.0), v(1.0, 3.0), v(0.0, 3.0)];
    let convex = [v(0.0, 0.0), v(4.0, 0.0), v(4.0, 1.0), v(1.0, 3.0), v(0.0, 3.0)];
    for ring in [l.clone(), l.into_iter().rev().collect()] {
        let shape = Shape::Polygon(Polygon::new(ring));
        close(corners(&shape), &convex);
        assert_eq!(count(&shape, false), 6);
    }
}

#[test]
fn closest_approach_to_each_piece_is_the_nearest_curve_point() {
    // A curve bending past a sector. For a corner or an arc, the parameter found is where the
    // distance to the piece is least along the curve; for an edge, where the curve's signed
    // distance to the edge's line is extreme (least when the curve bends away from the
    // line, as it does past a threat it keeps clear of). Dense checks.
    let sector = Shape::Sector(Sector::new(v(0.0, 0.0), 1_000.0, FRAC_PI_2, 1.0));
    // (its heading turns from 69° to −69°, so it runs parallel to both edges somewhere)
    let curve = crate::geometry::QuadBezier::new(v(-1_500.0, 200.0), v(0.0, 4_000.0), v(1_500.0, 200.0));
    let dense = |f: &dyn Fn(Vec2) -> f64| {
        (0..=10_000)
            .map(|k| f(curve.point(f64::from(k) / 10_000.0)))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| (lo.min(d), hi.max(d)))
    };
    for piece in sector.boundary_pieces() {
        let u = piece.closest_param(&curve, 0.0, 1.0, 1e9).expect("every piece has a closest approach here");
        let at = curve.point(u);
        match piece {
            BoundaryPiece::Corner(c) => assert!((at.distance(c) - dense(&|p| p.distance(c)).0).abs() < 1e-3),
            BoundaryPiece::Arc { center_m, .. } => {
                assert!((at.distance(center_m) - dense(&|p| p.distance(center_m)).0).abs() < 1e-3);
            }
            BoundaryPiece::Edge { from_m, to_m } => {
                let line = |p: Vec2| (p - from_m).perp_dot((to_m - from_m).normalize());
                let (lo, hi) = dense(&line);
                let d = line(at);
                assert!((d - lo).abs() < 1e-3 || (d - hi).abs() < 1e-3, "{piece:?}: {d} outside [{lo}, {hi}]");
            }
        }
    }
}

#[test]
fn gradient_points_outward_and_matches_finite_differences() {
    let shapes = [
        Shape::Circle(Circle::new(v(0.0, 0.0), 10.0)),
        Shape::Sector(Sector::new(v(0.0, 0.0), 10.0, 0.7, 100f64.to_radians())),
        Shape::Polygon(Polygon::new(vec![v(0.0, 0.0), v(10.0, 0.0), v(12.0, 9.0), v(-3.0, 7.0)])),
    ];
    let h = 1e-6;
    for s in &shapes {
        for p in [v(3.0, 2.0), v(14.0, -3.0), v(-6.0, 8.0), v(5.0, 5.0)] {
            let (_, g) = s.signed_distance_with_gradient(p);
            let fx = (s.signed_distance_m(p + v(h, 0.0)) - s.signed_distance_m(p - v(h, 0.0))) / (2.0 * h);
            let fy = (s.signed_distance_m(p + v(0.0, h)) - s.signed_distance_m(p - v(0.0, h))) / (2.0 * h);
            assert_relative_eq!(g.x, fx, epsilon = 1e-5);
            assert_relative_eq!(g.y, fy, epsilon = 1e-5);
        }
    }
}

fn arb_shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        (-50.0..50.0f64, -50.0..50.0f64, 1.0..30.0f64).prop_map(|(x, y, r)| Shape::Circle(Circle::new(v(x, y), r))),
        (-50.0..50.0f64, -50.0..50.0f64, 1.0..30.0f64, -PI..PI, 0.1..6.2f64)
            .prop_map(|(x, y, r, a, s)| Shape::Sector(Sector::new(v(x, y), r, a, s))),
        (-30.0..30.0f64, -30.0..30.0f64, 2.0..20.0f64, 3usize..9, 0.0..1.0f64).prop_map(|(x, y, r, n, wobble)| {
            // star-shaped around (x, y): simple by construction
            let pts = (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    let rr = r * (1.0 - 0.6 * wobble * ((k % 2) as f64));
                    v(x + rr * a.cos(), y + rr * a.sin())
                })
                .collect();
            Shape::Polygon(Polygon::new(pts))
        }),
    ]
}

proptest! {
    #[test]
    fn containment_agrees_with_signed_distance(s in arb_shape(), x in -80.0..80.0f64, y in -80.0..80.0f64) {
        let p = v(x, y);
        let sd = s.signed_distance_m(p);
        if sd.abs() > 1e-9 {
            prop_assert_eq!(s.contains(p), sd < 0.0);
        }
        prop_assert!(s.depth_m(p) >= 0.0);
    }

    #[test]
    fn exact_clipping_matches_dense_sampling(
        s in arb_shape(),
        ax in -80.0..80.0f64, ay in -80.0..80.0f64,
        bx in -80.0..80.0f64, by in -80.0..80.0f64,
    ) {
        let (a, b) = (v(ax, ay), v(bx, by));
        let exact = s.inside_length_m(a, b);
        let n = 20_000;
        let sampled = sampled_inside_length(&s, a, b, n);
        // each boundary crossing can be off by one sample
        let tol = 8.0 * a.distance(b) / n as f64 + 1e-9;
        prop_assert!((exact - sampled).abs() <= tol, "exact {} sampled {}", exact, sampled);
    }

    #[test]
    fn a_segment_the_quick_test_rejects_misses_the_sector(
        x in -50.0..50.0f64, y in -50.0..50.0f64, r in 1.0..30.0f64, axis in -PI..PI, span in 0.1..6.2f64,
        ax in -80.0..80.0f64, ay in -80.0..80.0f64,
        bx in -80.0..80.0f64, by in -80.0..80.0f64,
    ) {
        let s = Sector::new(v(x, y), r, axis, span);
        let (a, b) = (v(ax, ay), v(bx, by));
        if s.misses_wedge(a, b) {
            let n = 2_000;
            // no point of the segment lies in the wedge, let alone in the sector
            for k in 0..=n {
                let p = a.lerp(b, k as f64 / n as f64);
                let d = p - v(x, y);
                let bearing = d.y.atan2(d.x);
                let off = (bearing - axis + PI).rem_euclid(2.0 * PI) - PI;
                prop_assert!(off.abs() > 0.5 * span - 1e-9, "point {:?} at {} from the axis", p, off);
            }
        }
    }

    #[test]
    fn the_lower_bound_is_below_the_signed_distance(s in arb_shape(), x in -80.0..80.0f64, y in -80.0..80.0f64) {
        let p = v(x, y);
        prop_assert!(s.signed_distance_lower_bound_m(p) <= s.signed_distance_m(p) + 1e-9);
        // and so is the distance to the shape's box, outside the box
        let b = s.bounding_box();
        if !b.contains(p) {
            prop_assert!(b.distance_m(p) <= s.signed_distance_m(p) + 1e-9);
        }
    }

    #[test]
    fn the_signed_distance_is_1_lipschitz(
        s in arb_shape(),
        ax in -80.0..80.0f64, ay in -80.0..80.0f64,
        bx in -80.0..80.0f64, by in -80.0..80.0f64,
    ) {
        // what the keep-out rows' skipping of samples and Volume::signed_distance_along rely on
        let (a, b) = (v(ax, ay), v(bx, by));
        let change = (s.signed_distance_m(a) - s.signed_distance_m(b)).abs();
        prop_assert!(change <= a.distance(b) + 1e-9, "{} over {}", change, a.distance(b));
    }

    #[test]
    fn a_prism_distance_along_a_run_is_the_direct_one_bit_for_bit(
        s in arb_shape(), floor in -50.0..50.0f64, depth in 1.0..100.0f64,
        x in -80.0..80.0f64, y in -80.0..80.0f64, z in -150.0..150.0f64,
        steps in proptest::collection::vec((-3.0..3.0f64, -3.0..3.0f64, -5.0..5.0f64), 1..80),
    ) {
        let vol = Volume::Prism { shape: s, floor_m: floor, ceiling_m: floor + depth };
        let (mut p, mut alt, mut last) = (v(x, y), z, None);
        for (dx, dy, dz) in steps {
            let along = vol.signed_distance_along(p, alt, &mut last);
            prop_assert_eq!(along, vol.signed_distance_with_gradient(p, alt), "at {:?}, {}", p, alt);
            p += v(dx, dy);
            alt += dz;
        }
    }

    #[test]
    fn segment_distance_matches_dense_sampling(
        s in arb_shape(),
        ax in -80.0..80.0f64, ay in -80.0..80.0f64,
        bx in -80.0..80.0f64, by in -80.0..80.0f64,
    ) {
        let (a, b) = (v(ax, ay), v(bx, by));
        let n = 20_000;
        let sampled = (0..=n).map(|k| s.signed_distance_m(a.lerp(b, k as f64 / n as f64))).fold(f64::INFINITY, f64::min);
        match s.segment_distance_m(a, b) {
            // a disjoint segment: the exact distance is the sampled minimum, which can only
            // be above it by the sample spacing
            Some(d) => {
                let step = a.distance(b) / n as f64;
                prop_assert!(sampled >= d - 1e-9 && sampled <= d + step + 1e-9, "exact {} sampled {}", d, sampled);
            }
            // touching or entering: some sample is at most a spacing away from the boundary
            None => prop_assert!(sampled <= a.distance(b) / n as f64 + 1e-9, "sampled {}", sampled),
        }
    }

    #[test]
    fn queries_are_invariant_under_rigid_motion(
        r in 1.0..20.0f64, axis in -PI..PI, span in 0.2..6.2f64,
        px in -30.0..30.0f64, py in -30.0..30.0f64,
        rot in -PI..PI, tx in -1e5..1e5f64, ty in -1e5..1e5f64,
    ) {
        let base = Shape::Sector(Sector::new(v(0.0, 0.0), r, axis, span));
        let moved = Shape::Sector(Sector::new(v(tx, ty), r, axis + rot, span));
        let p = v(px, py);
        let q = crate::geometry::rotate(p, rot) + v(tx, ty);
        let (d0, d1) = (base.signed_distance_m(p), moved.signed_distance_m(q));
        prop_assert!((d0 - d1).abs() < 1e-7);
        if d0.abs() > 1e-6 {
            prop_assert_eq!(base.contains(p), moved.contains(q));
        }
    }
}

/// A brute-force crossing-number test, independent of the polygon's index.
fn scan_contains(ring: &[Vec2], p: Vec2) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

/// Distance from `p` to the ring, by every edge.
fn scan_distance(ring: &[Vec2], p: Vec2) -> f64 {
    let n = ring.len();
    (0..n).map(|i| crate::geometry::point_segment_distance(p, ring[i], ring[(i + 1) % n])).fold(f64::INFINITY, f64::min)
}

/// Issue 18, item 17: a polygon of many vertices answers through an R-tree of its edges (and
/// containment by the nearest edge); the answers are those of scanning every edge, on stars
/// of long spikes, a wavy ring and a fine convex one, for points everywhere and segments
/// across.
#[test]
fn an_indexed_polygon_answers_as_a_scan_of_every_edge() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let ring = |n: usize, radius: &dyn Fn(usize, f64) -> f64| -> Vec<Vec2> {
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                v(50_000.0 + radius(i, a) * a.cos(), 50_000.0 + radius(i, a) * a.sin())
            })
            .collect()
    };
    let rings = [
        ring(500, &|i, _| if i % 2 == 0 { 20_000.0 } else { 8_000.0 }),
        ring(5_000, &|i, _| if i % 2 == 0 { 20_000.0 } else { 19_000.0 }),
        ring(3_000, &|_, a| 6_000.0 + 300.0 * (30.0 * a).sin()),
        ring(2_000, &|_, _| 20_000.0),
    ];
    for pts in rings {
        let g = Polygon::new(pts.clone());
        assert!(pts.len() > crate::threat::INDEXED_VERTICES);
        let shape = Shape::Polygon(g);
        for _ in 0..300 {
            let p = v(rng.random_range(25_000.0..75_000.0), rng.random_range(25_000.0..75_000.0));
            let d = scan_distance(&pts, p);
            if d > 1e-6 {
                assert_eq!(shape.contains(p), scan_contains(&pts, p), "{} vertices at {p}", pts.len());
            }
            let sd = shape.signed_distance_m(p);
            assert!((sd.abs() - d).abs() < 1e-6, "{} vertices at {p}: {sd} vs {d}", pts.len());
            // a segment's inside length against dense sampling, and its distance when clear
            let q = p + v(rng.random_range(-8_000.0..8_000.0), rng.random_range(-8_000.0..8_000.0));
            let exact = shape.inside_length_m(p, q);
            let len = p.distance(q);
            // each sample stands for 1/N of the segment: off by at most one sample per crossing
            const N: usize = 1_000;
            let inside: Vec<bool> =
                (0..N).map(|k| scan_contains(&pts, p.lerp(q, (k as f64 + 0.5) / N as f64))).collect();
            let sampled = inside.iter().filter(|x| **x).count() as f64 * len / N as f64;
            let crossings = inside.windows(2).filter(|w| w[0] != w[1]).count();
            assert!((exact - sampled).abs() <= (crossings + 1) as f64 * len / N as f64 + 1e-6, "{exact} vs {sampled}");
            if let Some(gap) = shape.segment_distance_m(p, q) {
                let scanned = (0..pts.len())
                    .map(|i| crate::geometry::segment_segment_distance(p, q, pts[i], pts[(i + 1) % pts.len()]))
                    .fold(f64::INFINITY, f64::min);
                assert!((gap - scanned).abs() < 1e-6, "{gap} vs {scanned}");
            }
        }
        // the vertices themselves are on the boundary
        for &p in pts.iter().step_by(97) {
            assert!(shape.contains(p));
        }
    }
}
