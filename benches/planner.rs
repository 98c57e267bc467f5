//! Criterion benches of the planner's hot paths: one horizon solve, a whole static plan, a
//! closed-loop dynamic run, and the exposure/cost evaluation the objective is built on.
//!
//! `cargo bench` runs them; `uavplan bench` gives the per-preset table against the paper.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use uavplan::geometry::{QuadBezier, Vec2};
use uavplan::mission;
use uavplan::objective::terms::ChordCost;
use uavplan::planner::Method;
use uavplan::planner::Pilot;
use uavplan::planner::through_out::ThroughOut;
use uavplan::scenario::{self, Scenario};
use uavplan::sim::PlanOptions;
use uavplan::vehicle::VehicleState;

fn preset(name: &str) -> Scenario {
    scenario::resolve(name).expect("shipped preset")
}

/// The pilot and the state after flying the first segment of `horizons` horizons, so that a
/// bench can time a horizon in the middle of a mission (with a previous plan to start from).
fn mid_mission(
    s: &Scenario,
    horizons: usize,
) -> (ThroughOut<'_>, VehicleState, f64, Vec<uavplan::geometry::TimedBezier>) {
    let mut pilot = ThroughOut::new(s);
    let (mut state, mut t, mut previous) = (s.start, 0.0, Vec::new());
    for _ in 0..horizons {
        let plan = pilot.plan(state, t, &[], &previous);
        let first = plan.segments[0];
        t = first.t1_s();
        state = VehicleState::at(first.curve.p2, first.velocity(1.0), first.z_m[2], first.climb_rate_mps(1.0));
        previous = plan.segments[1..].to_vec();
    }
    (pilot, state, t, previous)
}

fn horizon(c: &mut Criterion) {
    let mut g = c.benchmark_group("horizon");
    for name in ["static-1", "static-2"] {
        let s = preset(name);
        let (mut pilot, state, t, previous) = mid_mission(&s, 10);
        g.bench_function(format!("{name}/mid-mission"), |b| {
            b.iter(|| black_box(pilot.plan(black_box(state), t, &[], &previous)));
        });
    }
    g.finish();
}

fn whole_plans(c: &mut Criterion) {
    let mut g = c.benchmark_group("plan");
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    for name in ["static-1", "static-2", "dynamic-1", "dynamic-2"] {
        let s = preset(name);
        g.bench_function(name, |b| {
            b.iter(|| black_box(mission::plan(&s, Method::ThroughOut, &PlanOptions::default())));
        });
    }
    g.finish();
}

fn cost(c: &mut Criterion) {
    let s = preset("static-1");
    let field = s.static_field();
    let cost = ChordCost::new(field.shapes().to_vec(), s.planner.exposure_weight, s.goal);
    // a 20 km curve through the sectors at (60, 80) and (95, 75) km
    let curve =
        QuadBezier::new(Vec2::new(55_000.0, 62_000.0), Vec2::new(70_000.0, 78_000.0), Vec2::new(88_000.0, 70_000.0));
    let mut g = c.benchmark_group("cost");
    g.bench_function("bezier-16-chords", |b| b.iter(|| black_box(cost.bezier(black_box(&curve), 16, None))));
    g.bench_function("bezier-16-chords-with-gradient", |b| {
        b.iter(|| {
            let (mut gc, mut gl) = ([Vec2::ZERO; 3], [Vec2::ZERO; 3]);
            black_box(cost.bezier(black_box(&curve), 16, Some((&mut gc, &mut gl))))
        });
    });
    let (a, z) = (Vec2::new(0.0, 0.0), Vec2::new(100_000.0, 100_000.0));
    g.bench_function("field-segment-exposure", |b| b.iter(|| black_box(field.inside_length_m(black_box(a), z))));
    g.finish();
}

// no plots: criterion's plotting needs system fonts that a server may lack, and the
// figures are what count
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = horizon, whole_plans, cost
}
criterion_main!(benches);
