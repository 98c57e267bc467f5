//! Measuring the planner: the presets against the paper's reported times, and scaling with
//! the number of threats and the mission length.
//!
//! Timings are wall-clock medians over repeated runs in this process, single-threaded.
//! Memory is the process's peak resident set (Linux `VmHWM`), reset before each scene where
//! the kernel allows (`/proc/self/clear_refs`).

use crate::mission;
use crate::planner::Method;
use crate::scenario::{self, AreaFile, GoalFile, Scenario, ScenarioFile, StartFile, ThreatFile, VehicleFile};
use crate::sim::PlanOptions;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::time::Instant;

/// Timing of one scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneTiming {
    /// Scenario name.
    pub scenario: String,
    /// Planning time the paper reports, s.
    pub paper_s: Option<f64>,
    /// Median wall time of a whole run, ms.
    pub median_ms: f64,
    /// Paper time over this median.
    pub speedup: Option<f64>,
    /// Horizons of a run.
    pub horizons: usize,
    /// Median time of one horizon solve, ms.
    pub horizon_median_ms: f64,
    /// Slowest horizon solve, ms.
    pub horizon_max_ms: f64,
    /// Objective evaluations per horizon.
    pub evaluations_per_horizon: f64,
    /// Horizon solves of a run that ran to their evaluation budget without converging
    /// (`static-1`'s target is none).
    pub solves_at_budget: usize,
    /// Peak resident memory, MB (`None` where unknown).
    pub peak_mb: Option<f64>,
    /// Whether the run reached the arrival circle.
    pub reached_goal: bool,
    /// Moving threats entered.
    pub collisions: usize,
    /// `median_ms` over the reference workload's median time in the same run
    /// ([`reference_workload`]): the scene's time in units that travel between machines.
    pub reference_ratio: Option<f64>,
    /// Whether altitude is planned (the scenario has terrain or threats with floors and
    /// ceilings): a 3-D preset, judged against `static-1`'s time in the same run.
    pub altitude_planned: bool,
}

/// The reference workload's size: a 48 × 48 dense system (the size of a large SLSQP
/// subproblem) factored and solved this many times.
pub const REFERENCE_SOLVES: usize = 400;

/// A fixed computation timed beside the presets, so that their times can be stated in its
/// units and compared across machines: [`REFERENCE_SOLVES`] Cholesky factorisations and
/// solves of one fixed symmetric positive definite 48 × 48 system, with a square root and a
/// few trigonometric calls per entry to set it up, dense floating-point work like the
/// solver's. It uses none of the planner's code, so a faster planner shows as a lower ratio
/// and a faster machine does not. Returns a checksum (to keep the work from being optimised
/// away; the same on every run).
#[must_use]
pub fn reference_workload() -> f64 {
    const N: usize = 48;
    let mut checksum = 0.0;
    let mut a = vec![0.0f64; N * N];
    let mut x = vec![0.0f64; N];
    for rep in 0..REFERENCE_SOLVES {
        let shift = (rep % 7) as f64;
        for i in 0..N {
            for j in 0..=i {
                let v = ((i * 31 + j * 17) as f64 * 0.01 + shift).sin() * ((i + j + 1) as f64).sqrt().recip();
                a[i * N + j] = v;
                a[j * N + i] = v;
            }
            a[i * N + i] += N as f64;
            x[i] = ((i as f64) * 0.3 + shift).cos();
        }
        // Cholesky, lower triangle in place
        for j in 0..N {
            let mut d = a[j * N + j];
            for k in 0..j {
                d -= a[j * N + k] * a[j * N + k];
            }
            let d = d.sqrt();
            a[j * N + j] = d;
            for i in j + 1..N {
                let mut v = a[i * N + j];
                for k in 0..j {
                    v -= a[i * N + k] * a[j * N + k];
                }
                a[i * N + j] = v / d;
            }
        }
        // forward and back substitution
        for i in 0..N {
            let mut v = x[i];
            for k in 0..i {
                v -= a[i * N + k] * x[k];
            }
            x[i] = v / a[i * N + i];
        }
        for i in (0..N).rev() {
            let mut v = x[i];
            for k in i + 1..N {
                v -= a[k * N + i] * x[k];
            }
            x[i] = v / a[i * N + i];
        }
        checksum += x.iter().sum::<f64>();
    }
    checksum
}

/// Wall time of one [`reference_workload`], ms.
#[must_use]
pub fn time_reference() -> f64 {
    let t = Instant::now();
    std::hint::black_box(reference_workload());
    t.elapsed().as_secs_f64() * 1e3
}

/// Median of `v` (`NaN` when empty).
#[must_use]
pub fn median(v: &[f64]) -> f64 {
    crate::mission::montecarlo::quantile(v, 0.5)
}

fn reset_peak_memory() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// Peak resident memory of this process, MB, where the platform tells it.
#[must_use]
pub fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Plans `scenario` `runs` times and times it.
#[must_use]
pub fn time_scene(scenario: &Scenario, paper_s: Option<f64>, runs: usize) -> SceneTiming {
    reset_peak_memory();
    let mut walls = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        let plan = mission::plan(scenario, Method::ThroughOut, &PlanOptions::default());
        walls.push(t.elapsed().as_secs_f64() * 1e3);
        last = Some(plan);
    }
    let plan = last.expect("at least one run");
    let h = &plan.record.horizons;
    let solves: Vec<f64> = h.iter().map(|x| x.solve_time_s * 1e3).collect();
    let evals: usize = h.iter().map(|x| x.plan.evaluations).sum();
    let at_budget: usize = h.iter().map(|x| x.plan.solves_at_budget).sum();
    let m = median(&walls);
    SceneTiming {
        scenario: scenario.name.clone(),
        paper_s,
        median_ms: m,
        speedup: paper_s.map(|p| p * 1e3 / m),
        horizons: h.len(),
        horizon_median_ms: median(&solves),
        horizon_max_ms: solves.iter().copied().fold(0.0, f64::max),
        evaluations_per_horizon: evals as f64 / h.len().max(1) as f64,
        solves_at_budget: at_budget,
        peak_mb: peak_memory_mb(),
        reached_goal: plan.reached_goal(),
        collisions: plan.record.collisions.len(),
        reference_ratio: None,
        altitude_planned: scenario.plans_altitude(),
    }
}

/// The presets' timings and the reference workload's median time, ms: the workload is
/// timed `runs` times before each preset, so that it shares the presets' conditions (a
/// machine busier in one part of the run shows in both), and every preset's
/// [`SceneTiming::reference_ratio`] is set against that median.
///
/// # Errors
/// Only if a shipped preset fails to load.
pub fn presets_with_reference(runs: usize) -> Result<(Vec<SceneTiming>, f64), scenario::ScenarioError> {
    let mut reference = Vec::new();
    let mut rows = Vec::new();
    for p in scenario::PRESETS {
        let s = p.load()?;
        reference.extend((0..runs.max(1)).map(|_| time_reference()));
        rows.push(time_scene(&s, p.paper_time_s, runs));
    }
    let reference_ms = median(&reference);
    for r in &mut rows {
        r.reference_ratio = Some(r.median_ms / reference_ms);
    }
    Ok((rows, reference_ms))
}

/// Times every preset.
///
/// # Errors
/// Only if a shipped preset fails to load.
pub fn presets(runs: usize) -> Result<Vec<SceneTiming>, scenario::ScenarioError> {
    scenario::PRESETS.iter().map(|p| Ok(time_scene(&p.load()?, p.paper_time_s, runs))).collect()
}

/// How a preset's planning time and cost spread over starts turned by a hair.
///
/// A receding horizon is a chain of local solves, each started from the last: a change in
/// the last bits of one solve can send a later one into another local optimum, so the time
/// of a single scene can move by a third with rounding alone. The spread over starts
/// turned by up to [`SPREAD_STEP_RAD`] times half the variants tells a change that is
/// faster from one that is lucky.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spread {
    /// Scenario name.
    pub scenario: String,
    /// Variants planned.
    pub variants: usize,
    /// Largest turn of the start heading, degrees.
    pub max_turn_deg: f64,
    /// Median wall time of a whole run, ms.
    pub median_ms: f64,
    /// 90th percentile of the wall time, ms.
    pub p90_ms: f64,
    /// Mean objective evaluations of a whole run.
    pub evaluations_mean: f64,
    /// Least, median and largest mission cost `C`, km.
    pub cost_km: [f64; 3],
}

/// Turn between neighbouring variants of [`spread`], rad.
pub const SPREAD_STEP_RAD: f64 = 1e-5;

/// Plans `variants` copies of `scenario` whose start headings are turned by
/// `k·`[`SPREAD_STEP_RAD`] (`k` from `−variants/2`), once each.
#[must_use]
pub fn spread(scenario: &Scenario, variants: usize) -> Spread {
    let n = variants.max(1);
    let (mut walls, mut costs, mut evals) = (Vec::with_capacity(n), Vec::with_capacity(n), 0usize);
    let half = (n / 2) as f64;
    for k in 0..n {
        let mut s = scenario.clone();
        s.start.velocity_mps = crate::geometry::rotate(s.start.velocity_mps, (k as f64 - half) * SPREAD_STEP_RAD);
        let t = Instant::now();
        let plan = mission::plan(&s, Method::ThroughOut, &PlanOptions::default());
        walls.push(t.elapsed().as_secs_f64() * 1e3);
        evals += plan.record.horizons.iter().map(|h| h.plan.evaluations).sum::<usize>();
        costs.push(crate::sim::metrics::evaluate(&s, &plan.record).cost_m / 1e3);
    }
    let q = crate::mission::montecarlo::quantile;
    Spread {
        scenario: scenario.name.clone(),
        variants: n,
        max_turn_deg: (half * SPREAD_STEP_RAD).to_degrees(),
        median_ms: median(&walls),
        p90_ms: q(&walls, 0.9),
        evaluations_mean: evals as f64 / n as f64,
        cost_km: [q(&costs, 0.0), median(&costs), q(&costs, 1.0)],
    }
}

/// One point of a scaling sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScalingPoint {
    /// Threats in the scene.
    pub threats: usize,
    /// Threats whose box lies within 20 km of the straight start–goal line.
    pub threats_near_path: usize,
    /// Start–goal distance, km.
    pub mission_km: f64,
    /// Wall time of the whole run, ms.
    pub total_ms: f64,
    /// Horizons.
    pub horizons: usize,
    /// Median time of one horizon solve, ms.
    pub horizon_median_ms: f64,
    /// Whether the run reached the arrival circle.
    pub reached_goal: bool,
}

/// A seeded random scene: a straight mission of `mission_km` east along `y = 0` through
/// `threats` random circles and sectors scattered at a fixed density (one per
/// `km2_per_threat` km²) over a square centred on the mission, large enough to hold them.
///
/// # Errors
/// Never for sensible arguments; the scene is validated like any file.
pub fn scaling_scene(
    threats: usize,
    mission_km: f64,
    km2_per_threat: f64,
    seed: u64,
) -> Result<Scenario, scenario::ScenarioError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let side = (threats as f64 * km2_per_threat).sqrt().max(mission_km * 1.2);
    let (cx, cy) = (0.5 * mission_km, 0.0);
    let mut list = Vec::with_capacity(threats);
    let clear = |x: f64, y: f64, r: f64| x.hypot(y) > r + 3.0 && (x - mission_km).hypot(y) > r + 8.0;
    while list.len() < threats {
        let x = cx + rng.random_range(-0.5..0.5) * side;
        let y = cy + rng.random_range(-0.5..0.5) * side;
        if rng.random_bool(0.6) {
            let r: f64 = rng.random_range(3.0..10.0);
            if clear(x, y, r) {
                list.push(ThreatFile::Circle {
                    center_km: [x, y],
                    radius_km: r,
                    floor_m: None,
                    ceiling_m: None,
                    name: None,
                });
            }
        } else {
            let r: f64 = rng.random_range(5.0..15.0);
            if clear(x, y, r) {
                list.push(ThreatFile::Sector {
                    center_km: [x, y],
                    radius_km: r,
                    axis_deg: rng.random_range(0.0..360.0),
                    span_deg: rng.random_range(40.0..200.0),
                    floor_m: None,
                    ceiling_m: None,
                    name: None,
                });
            }
        }
    }
    let file = ScenarioFile {
        name: format!("scaling-{threats}-{mission_km:.0}km"),
        description: Some("random circles and sectors at a fixed density".into()),
        area: AreaFile {
            min_km: [-10.0, -0.25 * mission_km - 10.0],
            max_km: [mission_km + 10.0, 0.25 * mission_km + 10.0],
        },
        fence: None,
        terrain: None,
        start: StartFile { position_km: [0.0, 0.0], heading_deg: 0.0, speed_kmh: 125.0, altitude_m: None },
        goal: GoalFile { center_km: [mission_km, 0.0], radius_km: 5.0 },
        vehicle: VehicleFile {
            speed_kmh: [100.0, 150.0],
            accel_mps2: [-5.0, 5.0],
            max_bank_deg: 30.0,
            sensing_range_km: None,
            climb_mps: None,
            min_clearance_m: None,
            ceiling_m: None,
        },
        threats: list,
        threat_motion: None,
        planner: scenario::PlannerFile {
            max_planning_time_s: Some(600.0),
            max_horizons: Some(100_000),
            ..Default::default()
        },
    };
    scenario::from_file(file)
}

/// Plans a scaling scene once and times it.
#[must_use]
pub fn time_scaling(s: &Scenario) -> ScalingPoint {
    let t = Instant::now();
    let plan = mission::plan(s, Method::ThroughOut, &PlanOptions::default());
    let total_ms = t.elapsed().as_secs_f64() * 1e3;
    let solves: Vec<f64> = plan.record.horizons.iter().map(|x| x.solve_time_s * 1e3).collect();
    let field = s.static_field();
    let (a, b) = (s.start.position_m, s.goal.center_m);
    let near = (0..field.len())
        .filter(|&k| {
            let bb = field.bounding_box(k).inflated(20_000.0);
            bb.intersects(&crate::geometry::Aabb::from_corners(a, b))
        })
        .count();
    ScalingPoint {
        threats: field.len(),
        threats_near_path: near,
        mission_km: a.distance(b) / 1000.0,
        total_ms,
        horizons: solves.len(),
        horizon_median_ms: median(&solves),
        reached_goal: plan.reached_goal(),
    }
}

/// Throughput of a Monte Carlo batch on every core.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MonteCarloTiming {
    /// Scenario name.
    pub scenario: String,
    /// Variants run.
    pub runs: usize,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the batch, s.
    pub wall_s: f64,
    /// Variants per second.
    pub runs_per_s: f64,
    /// Variants that entered a moving threat.
    pub collisions: usize,
    /// Share of variants that arrived.
    pub arrival_rate: f64,
}

/// Runs `runs` seeded variants of `scenario` (threats manoeuvring at random within the
/// paper's bounds, as `montecarlo` does by default) on every core, and times the batch.
#[must_use]
pub fn montecarlo(scenario: &Scenario, runs: usize) -> MonteCarloTiming {
    let threat_motion = crate::mission::montecarlo::random_motion(scenario);
    let cfg = crate::mission::montecarlo::McConfig { runs, seed: 1, method: Method::ThroughOut, threat_motion };
    let rep = crate::mission::montecarlo::run(scenario, &cfg, &|| {});
    MonteCarloTiming {
        scenario: scenario.name.clone(),
        runs,
        threads: rayon::current_num_threads(),
        wall_s: rep.wall_time_s,
        runs_per_s: runs as f64 / rep.wall_time_s.max(1e-9),
        collisions: rep.runs.iter().filter(|r| r.collisions > 0).count(),
        arrival_rate: rep.runs.iter().filter(|r| r.reached_goal).count() as f64 / runs.max(1) as f64,
    }
}

/// One performance target and what was measured against it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Target {
    /// What is measured.
    pub name: String,
    /// The limit.
    pub limit: f64,
    /// The measurement (same unit).
    pub measured: f64,
    /// Unit of both.
    pub unit: &'static str,
    /// Whether the measurement is within the limit.
    pub met: bool,
}

/// The targets of the performance work, checked against preset timings (and a Monte Carlo
/// batch when given): median horizon solve ≤ 1 ms on every preset, whole static-1/static-2
/// plan ≤ 20 ms, dynamic-1/dynamic-2 closed loop ≤ 100 ms, every 3-D preset's whole plan
/// ≤ 3 × static-1's in the same run (a ratio, so it holds on any machine), peak memory
/// ≤ 50 MB, 1000 Monte Carlo runs of dynamic-1 ≤ 60 s (the batch's time scaled to
/// 1000 runs), and no static-1 horizon solve run to its evaluation budget.
#[must_use]
pub fn targets(rows: &[SceneTiming], mc: Option<&MonteCarloTiming>) -> Vec<Target> {
    let mut out = Vec::new();
    let mut push = |name: String, limit: f64, measured: f64, unit: &'static str| {
        out.push(Target { name, limit, measured, unit, met: measured <= limit });
    };
    let worst_horizon = rows.iter().map(|r| r.horizon_median_ms).fold(0.0, f64::max);
    push("median horizon solve, slowest preset".into(), 1.0, worst_horizon, "ms");
    for r in rows {
        match r.scenario.as_str() {
            "static-1" | "static-2" => push(format!("whole {} plan", r.scenario), 20.0, r.median_ms, "ms"),
            "dynamic-1" | "dynamic-2" => push(format!("{} closed loop", r.scenario), 100.0, r.median_ms, "ms"),
            _ => {}
        }
    }
    let static_1 = rows.iter().find(|r| r.scenario == "static-1");
    if let Some(r) = static_1 {
        push("static-1 solves at the evaluation budget".into(), 0.0, r.solves_at_budget as f64, "");
    }
    let slowest_3d = rows.iter().filter(|r| r.altitude_planned).map(|r| r.median_ms).reduce(f64::max);
    if let (Some(s1), Some(worst)) = (static_1, slowest_3d) {
        push("whole 3-D plan / static-1, slowest 3-D".into(), 3.0, worst / s1.median_ms, "x");
    }
    if let Some(peak) = rows.iter().filter_map(|r| r.peak_mb).reduce(f64::max) {
        push("peak memory, any preset".into(), 50.0, peak, "MB");
    }
    if let Some(m) = mc {
        push(format!("{} Monte Carlo, 1000 runs", m.scenario), 60.0, 1000.0 / m.runs_per_s, "s");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(name: &str, median_ms: f64, horizon_ms: f64, peak_mb: f64) -> SceneTiming {
        SceneTiming {
            scenario: name.into(),
            paper_s: None,
            median_ms,
            speedup: None,
            horizons: 10,
            horizon_median_ms: horizon_ms,
            horizon_max_ms: horizon_ms,
            evaluations_per_horizon: 20.0,
            solves_at_budget: usize::from(name == "static-1"),
            peak_mb: Some(peak_mb),
            reached_goal: true,
            collisions: 0,
            reference_ratio: Some(median_ms / 5.0),
            altitude_planned: name.starts_with("3d-"),
        }
    }

    #[test]
    fn targets_flag_what_is_over_its_limit() {
        let rows = [
            row("static-1", 25.0, 0.4, 6.0),
            row("static-2", 15.0, 0.3, 7.0),
            row("dynamic-1", 120.0, 1.5, 60.0),
            row("3d-a", 70.0, 0.9, 20.0),
            row("3d-b", 80.0, 0.9, 20.0),
        ];
        let mc = MonteCarloTiming {
            scenario: "dynamic-1".into(),
            runs: 100,
            threads: 2,
            wall_s: 2.0,
            runs_per_s: 50.0,
            collisions: 0,
            arrival_rate: 1.0,
        };
        let t = targets(&rows, Some(&mc));
        let get = |name: &str| t.iter().find(|x| x.name == name).expect(name);
        assert!(!get("whole static-1 plan").met);
        assert!(get("whole static-2 plan").met);
        assert!(!get("dynamic-1 closed loop").met);
        // the slowest preset's median horizon and the largest peak are the ones judged
        let h = get("median horizon solve, slowest preset");
        assert!(!h.met && (h.measured - 1.5).abs() < 1e-12);
        assert!(!get("peak memory, any preset").met);
        // the slowest 3-D plan against static-1's: 80 / 25
        let r = get("whole 3-D plan / static-1, slowest 3-D");
        assert!(!r.met && (r.measured - 3.2).abs() < 1e-12);
        // 1000 runs at 50 runs/s take 20 s
        let m = get("dynamic-1 Monte Carlo, 1000 runs");
        assert!(m.met && (m.measured - 20.0).abs() < 1e-12);
        // one static-1 solve ran to its budget: the target is none
        let b = get("static-1 solves at the evaluation budget");
        assert!(!b.met && (b.measured - 1.0).abs() < 1e-12);
        let mut none = rows.clone();
        none[0].solves_at_budget = 0;
        assert!(targets(&none, None).iter().any(|t| t.name == "static-1 solves at the evaluation budget" && t.met));
    }

    #[test]
    fn a_spread_plans_every_variant_and_orders_its_costs() {
        let s = scaling_scene(10, 60.0, 2_500.0, 5).expect("valid scene");
        let sp = spread(&s, 3);
        assert_eq!(sp.variants, 3);
        assert!((sp.max_turn_deg - SPREAD_STEP_RAD.to_degrees()).abs() < 1e-15);
        let [lo, mid, hi] = sp.cost_km;
        assert!(lo > 55.0 && lo <= mid && mid <= hi, "{:?}", sp.cost_km);
        assert!(sp.median_ms > 0.0 && sp.p90_ms >= sp.median_ms && sp.evaluations_mean > 0.0);
    }

    #[test]
    fn a_scaling_scene_has_the_threats_asked_for_and_plans() {
        let s = scaling_scene(30, 150.0, 2_500.0, 3).expect("valid scene");
        let pt = time_scaling(&s);
        assert_eq!(pt.threats, 30);
        assert!(pt.reached_goal);
        assert!((pt.mission_km - 150.0).abs() < 1e-9);
    }
}
