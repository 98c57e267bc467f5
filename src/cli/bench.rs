//! `uavplan bench`: time the planner on every preset and, when asked, on growing random
//! scenes, perturbed starts and a Monte Carlo batch; print the table and the targets.

use super::args::BenchArgs;
use super::output::{Inputs, write_atomic};
use anyhow::{Context, Result};
use std::process::ExitCode;
use uavplan::scenario;

/// `uavplan bench`.
pub(crate) fn bench(a: &BenchArgs, inputs: &Inputs) -> Result<ExitCode> {
    let BenchArgs { runs, scaling, montecarlo, spread, json } = a;
    let (runs, scaling, montecarlo, spread) = (*runs, *scaling, *montecarlo, *spread);
    // each count is a loop of whole plans: far above any useful figure, far below an
    // allocation that overflows
    const MAX_BENCH_RUNS: usize = 10_000;
    anyhow::ensure!((1..=MAX_BENCH_RUNS).contains(&runs), "--runs: must be in [1, {MAX_BENCH_RUNS}], got {runs}");
    anyhow::ensure!(spread <= MAX_BENCH_RUNS, "--spread: must be at most {MAX_BENCH_RUNS}, got {spread}");
    let max_mc = uavplan::mission::montecarlo::MAX_RUNS;
    anyhow::ensure!(montecarlo <= max_mc, "--montecarlo: must be at most {max_mc}, got {montecarlo}");
    if let Some(p) = &json {
        inputs.check(p)?;
    }
    let (rows, reference_ms) = uavplan::bench::presets_with_reference(runs).context("a preset failed to load")?;
    outln!(
        "reference workload: {reference_ms:.2} ms (median of {} timings beside the presets); `x ref` is a preset's time over it",
        runs * uavplan::scenario::PRESETS.len()
    )?;
    outln!(
        "{:<13} {:>8} {:>10} {:>9} {:>8} {:>11} {:>11} {:>10} {:>9} {:>8} {:>8}",
        "scenario",
        "paper s",
        "here ms",
        "speedup",
        "horizons",
        "horizon ms",
        "horizon max",
        "evals/h",
        "at budget",
        "peak MB",
        "x ref"
    )?;
    for r in &rows {
        outln!(
            "{:<13} {:>8} {:>10.1} {:>9} {:>8} {:>11.3} {:>11.3} {:>10.1} {:>9} {:>8} {:>8}",
            r.scenario,
            r.paper_s.map_or("-".into(), |p| format!("{p:.3}")),
            r.median_ms,
            r.speedup.map_or("-".into(), |x| format!("{x:.0}x")),
            r.horizons,
            r.horizon_median_ms,
            r.horizon_max_ms,
            r.evaluations_per_horizon,
            r.solves_at_budget,
            r.peak_mb.map_or("-".into(), |m| format!("{m:.1}")),
            r.reference_ratio.map_or("-".into(), |x| format!("{x:.2}"))
        )?;
    }
    let mut sweeps = Vec::new();
    if scaling {
        outln!("\nscaling: random circles and sectors, one per 2500 km², mission along y = 0")?;
        outln!(
            "{:>8} {:>12} {:>11} {:>10} {:>9} {:>11} {:>8}",
            "threats",
            "near path",
            "mission km",
            "total ms",
            "horizons",
            "horizon ms",
            "reached"
        )?;
        let mut cases: Vec<(usize, f64)> = [10usize, 100, 1_000, 10_000].iter().map(|&n| (n, 300.0)).collect();
        cases.extend([(100usize, 100.0), (1_000, 1_000.0), (10_000, 3_000.0)]);
        for (n, km) in cases {
            let scene = uavplan::bench::scaling_scene(n, km, 2_500.0, 7).context("scaling scene")?;
            let pt = uavplan::bench::time_scaling(&scene);
            outln!(
                "{:>8} {:>12} {:>11.0} {:>10.1} {:>9} {:>11.3} {:>8}",
                pt.threats,
                pt.threats_near_path,
                pt.mission_km,
                pt.total_ms,
                pt.horizons,
                pt.horizon_median_ms,
                pt.reached_goal
            )?;
            sweeps.push(pt);
        }
    }
    let mut spreads = Vec::new();
    if spread > 0 {
        outln!(
            "\nspread: {spread} variants, start heading turned by up to {:.4}°",
            ((spread / 2) as f64 * uavplan::bench::SPREAD_STEP_RAD).to_degrees()
        )?;
        outln!(
            "{:<13} {:>10} {:>8} {:>10} {:>9} {:>9} {:>9}",
            "scenario",
            "median ms",
            "p90 ms",
            "evals",
            "C min",
            "C median",
            "C max"
        )?;
        for name in ["static-1", "static-2"] {
            let s = scenario::resolve(name).context("a preset failed to load")?;
            let sp = uavplan::bench::spread(&s, spread);
            outln!(
                "{:<13} {:>10.1} {:>8.1} {:>10.0} {:>9.2} {:>9.2} {:>9.2}",
                sp.scenario,
                sp.median_ms,
                sp.p90_ms,
                sp.evaluations_mean,
                sp.cost_km[0],
                sp.cost_km[1],
                sp.cost_km[2]
            )?;
            spreads.push(sp);
        }
    }
    let mc = if montecarlo > 0 {
        let s = scenario::resolve("dynamic-1").context("a preset failed to load")?;
        let m = uavplan::bench::montecarlo(&s, montecarlo);
        outln!(
            "\nmontecarlo {}: {} runs on {} threads in {:.1} s: {:.1} runs/s, {} with a collision, arrival rate {:.3}",
            m.scenario,
            m.runs,
            m.threads,
            m.wall_s,
            m.runs_per_s,
            m.collisions,
            m.arrival_rate
        )?;
        Some(m)
    } else {
        None
    };
    let targets = uavplan::bench::targets(&rows, mc.as_ref());
    outln!("\ntargets")?;
    for t in &targets {
        let limit = if t.unit.is_empty() { format!("{}", t.limit) } else { format!("{} {}", t.limit, t.unit) };
        outln!(
            "  {:<40} {:>9.2} {:<2} (limit {limit}) {}",
            t.name,
            t.measured,
            t.unit,
            if t.met { "met" } else { "MISSED" }
        )?;
    }
    if let Some(p) = &json {
        let doc = serde_json::json!({"presets": rows, "scaling": sweeps, "spread": spreads, "runs": runs, "montecarlo": mc, "targets": targets, "reference_ms": reference_ms});
        write_atomic(inputs, p, serde_json::to_string_pretty(&doc).context("cannot encode JSON")?.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}
