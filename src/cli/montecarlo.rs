//! `uavplan montecarlo`: a seeded batch, its statistics on the terminal and, with `--json`,
//! the file of every variant.
//!
//! Variants arrive from the library in seed order as each chunk completes
//! ([`uavplan::mission::montecarlo::run_each`]); each is written to the output's temporary file at
//! once and only the few numbers the statistics need are kept, so a batch of a million
//! variants costs tens of megabytes, not one record per variant up front.
//!
//! Everything that depends on the machine's speed (wall time, throughput, planning times)
//! is in the file's `timing` object alone, so two batches with the same seed give files
//! that differ only there. No statistic is written as `NaN`: a statistic over no values
//! (no encounter, no moving threat) is `null` in the file and "none" on the terminal.

use super::args::MontecarloArgs;
use super::load;
use super::output::{Inputs, Staged};
use anyhow::{Context, Result};
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;
use uavplan::mission;
use uavplan::mission::montecarlo::{McConfig, McRun, quantile};
use uavplan::planner::Method;
use uavplan::scenario::Scenario;

/// Version of the Monte Carlo file format.
pub const MC_FORMAT_VERSION: u32 = 1;

/// What the statistics keep of each variant.
#[derive(Debug, Default)]
struct Tally {
    runs: usize,
    collisions: usize,
    arrivals: usize,
    separation_km: Vec<f64>,
    flight_s: Vec<f64>,
    planning_ms: Vec<f64>,
    extra_s: Vec<f64>,
    extra_km: Vec<f64>,
    loops: usize,
    runs_with_loops: usize,
}

impl Tally {
    fn add(&mut self, r: &McRun) {
        self.runs += 1;
        self.collisions += usize::from(r.collisions > 0);
        self.arrivals += usize::from(r.reached_goal);
        if r.min_separation_m.is_finite() {
            self.separation_km.push(r.min_separation_m / 1000.0);
        }
        self.flight_s.push(r.flight_time_s);
        self.planning_ms.push(r.planning_time_s * 1000.0);
        if r.encounter {
            self.extra_s.push(r.extra_time_s);
            self.extra_km.push(r.extra_length_m / 1000.0);
        }
        self.loops += r.loops;
        self.runs_with_loops += usize::from(r.loops > 0);
    }
}

/// `[min, p5, p50, p95]`, `None` for no values.
fn spread_low(v: &[f64]) -> Option<[f64; 4]> {
    (!v.is_empty()).then(|| [quantile(v, 0.0), quantile(v, 0.05), quantile(v, 0.5), quantile(v, 0.95)])
}

/// `[p5, p50, p95, max]`, `None` for no values.
fn spread_high(v: &[f64]) -> Option<[f64; 4]> {
    (!v.is_empty()).then(|| [quantile(v, 0.05), quantile(v, 0.5), quantile(v, 0.95), quantile(v, 1.0)])
}

/// The statistics of a batch that do not depend on the machine.
#[derive(Debug, Serialize)]
struct Summary {
    collision_rate: f64,
    arrival_rate: f64,
    /// `[min, p5, p50, p95]`; `null` without moving threats.
    min_separation_km: Option<[f64; 4]>,
    /// `[p5, p50, p95, max]`.
    flight_time_s: Option<[f64; 4]>,
    encounters: usize,
    /// `null` without encounters.
    extra_time_on_encounters_s_median: Option<f64>,
    reference_flight_time_s: f64,
    /// Extra length flown on the encounters, `[median, p90, max]`, km; `null` without
    /// encounters.
    extra_length_on_encounters_km: Option<[f64; 3]>,
    /// Loops flown over every variant (full turns within five minutes).
    loops: usize,
    /// Variants with at least one loop.
    runs_with_loops: usize,
}

/// Everything that depends on the machine's speed.
#[derive(Debug, Serialize)]
struct Timing {
    wall_time_s: f64,
    runs_per_second: f64,
    /// `[p5, p50, p95, max]` over the variants.
    planning_time_ms: Option<[f64; 4]>,
    /// Each variant's wall time, in seed order.
    planning_time_s: Vec<f64>,
}

/// A variant as written: its record without its wall time (which is in `timing`).
#[derive(Debug, Serialize)]
struct Variant {
    seed: u64,
    reached_goal: bool,
    collisions: usize,
    /// `null` without moving threats.
    min_separation_m: Option<f64>,
    flight_time_s: f64,
    encounter: bool,
    extra_time_s: f64,
    extra_length_m: f64,
    loops: usize,
}

impl From<&McRun> for Variant {
    fn from(r: &McRun) -> Self {
        Self {
            seed: r.seed,
            reached_goal: r.reached_goal,
            collisions: r.collisions,
            min_separation_m: r.min_separation_m.is_finite().then_some(r.min_separation_m),
            flight_time_s: r.flight_time_s,
            encounter: r.encounter,
            extra_time_s: r.extra_time_s,
            extra_length_m: r.extra_length_m,
            loops: r.loops,
        }
    }
}

/// `value` as pretty JSON with every line but the first indented by `indent` spaces.
fn pretty(value: &impl Serialize, indent: usize) -> Result<String> {
    let text = serde_json::to_string_pretty(value).context("cannot encode JSON")?;
    Ok(text.replace('\n', &format!("\n{}", " ".repeat(indent))))
}

/// The batch's statistics as text.
fn text(name: &str, method: Method, motion: &str, cfg: &McConfig, s: &Summary, t: &Timing) -> String {
    let f = |a: Option<[f64; 4]>| {
        a.map_or("none".into(), |a| {
            format!("{:.1} / {:.1} / {:.1} / {:.1} (p5 / p50 / p95 / max)", a[0], a[1], a[2], a[3])
        })
    };
    let f3 = |a: Option<[f64; 4]>| {
        a.map_or("none (no moving threats)".into(), |a| {
            format!("{:.3} / {:.3} / {:.3} / {:.3} (min / p5 / p50 / p95)", a[0], a[1], a[2], a[3])
        })
    };
    let extra = s
        .extra_time_on_encounters_s_median
        .map_or_else(|| "none (no encounters)".to_string(), |x| format!("{x:.1} s median"));
    let extra_km = s.extra_length_on_encounters_km.map_or_else(
        || "none (no encounters)".to_string(),
        |a| format!("{:.3} / {:.3} / {:.3} (p50 / p90 / max)", a[0], a[1], a[2]),
    );
    format!(
        "{name} ({method}), {} runs, seeds {}..{}, threats: {motion}\n  collision rate:       {:.4}\n  arrival rate:         {:.4}\n  min separation km:    {}\n  flight time s:        {}\n  planning time ms:     {}\n  encounters:           {} (runs whose threat-free reference flight would collide)\n  extra time on them:   {extra}, against the reference flight of {:.0} s\n  extra km on them:     {extra_km}\n  loops:                {} in {} runs (full turns within five minutes)\n  throughput:           {:.1} runs/s ({:.1} s wall)\n",
        cfg.runs,
        cfg.seed,
        cfg.seed.wrapping_add(cfg.runs as u64 - 1),
        s.collision_rate,
        s.arrival_rate,
        f3(s.min_separation_km),
        f(s.flight_time_s),
        f(t.planning_time_ms),
        s.encounters,
        s.reference_flight_time_s,
        s.loops,
        s.runs_with_loops,
        t.runs_per_second,
        t.wall_time_s
    )
}

/// Where the variants go as they arrive: the JSON file being written, if any, and its first
/// write error (reported after the batch: the batch cannot be stopped midway).
struct Sink<'a> {
    w: Option<&'a mut dyn Write>,
    failed: Option<std::io::Error>,
    variants: usize,
}

impl Sink<'_> {
    fn put(&mut self, text: std::fmt::Arguments<'_>) {
        if let (Some(w), None) = (self.w.as_deref_mut(), &self.failed) {
            if let Err(e) = w.write_fmt(text) {
                self.failed = Some(e);
            }
        }
    }
}

/// Runs the batch, prints its statistics and, when `json` is given, writes every variant
/// there as the batch goes.
fn run(
    s: &Scenario,
    cfg: &McConfig,
    json: Option<&Path>,
    inputs: &Inputs,
    bar: &indicatif::ProgressBar,
) -> Result<String> {
    let motion_name = cfg.threat_motion.kind().name();
    let batch = |w: Option<&mut dyn Write>| -> Result<(Summary, Timing)> {
        let sink = std::cell::RefCell::new(Sink { w, failed: None, variants: 0 });
        let mut tally = Tally::default();
        let sum = uavplan::mission::montecarlo::run_each(
            s,
            cfg,
            &mut |reference_s| {
                let mut sink = sink.borrow_mut();
                let head = [
                    ("format_version", serde_json::json!(MC_FORMAT_VERSION)),
                    ("scenario", serde_json::json!(s.name)),
                    ("method", serde_json::json!(cfg.method.name())),
                    ("threat_motion", serde_json::json!(motion_name)),
                    ("runs", serde_json::json!(cfg.runs)),
                    ("seed", serde_json::json!(cfg.seed)),
                    ("reference_flight_time_s", serde_json::json!(reference_s)),
                ];
                sink.put(format_args!("{{\n"));
                for (k, v) in head {
                    sink.put(format_args!("  \"{k}\": {v},\n"));
                }
                sink.put(format_args!("  \"variants\": ["));
            },
            &mut |r| {
                tally.add(&r);
                let mut sink = sink.borrow_mut();
                if sink.w.is_some() {
                    let item = pretty(&Variant::from(&r), 4).unwrap_or_default();
                    let sep = if sink.variants == 0 { "" } else { "," };
                    sink.put(format_args!("{sep}\n    {item}"));
                    sink.variants += 1;
                }
            },
            &|| bar.inc(1),
        )
        .context("--runs")?;
        let n = tally.runs.max(1) as f64;
        let summary = Summary {
            collision_rate: tally.collisions as f64 / n,
            arrival_rate: tally.arrivals as f64 / n,
            min_separation_km: spread_low(&tally.separation_km),
            flight_time_s: spread_high(&tally.flight_s),
            encounters: tally.extra_s.len(),
            extra_time_on_encounters_s_median: (!tally.extra_s.is_empty()).then(|| quantile(&tally.extra_s, 0.5)),
            reference_flight_time_s: sum.reference_flight_time_s,
            extra_length_on_encounters_km: (!tally.extra_km.is_empty()).then(|| {
                [quantile(&tally.extra_km, 0.5), quantile(&tally.extra_km, 0.9), quantile(&tally.extra_km, 1.0)]
            }),
            loops: tally.loops,
            runs_with_loops: tally.runs_with_loops,
        };
        let timing = Timing {
            wall_time_s: sum.wall_time_s,
            runs_per_second: tally.runs as f64 / sum.wall_time_s.max(1e-9),
            planning_time_ms: spread_high(&tally.planning_ms),
            planning_time_s: tally.planning_ms.iter().map(|ms| ms / 1000.0).collect(),
        };
        let mut sink = sink.into_inner();
        let (summary_text, timing_text) = (pretty(&summary, 2)?, pretty(&timing, 2)?);
        sink.put(format_args!("\n  ],\n  \"summary\": {summary_text},\n  \"timing\": {timing_text}\n}}\n"));
        if let (Some(w), None) = (sink.w.as_deref_mut(), &sink.failed) {
            if let Err(e) = w.flush() {
                sink.failed = Some(e);
            }
        }
        if let Some(e) = sink.failed {
            return Err(e).context("cannot write the Monte Carlo file");
        }
        Ok((summary, timing))
    };
    let (summary, timing) = match json {
        Some(path) => {
            let mut stats = None;
            let staged = Staged::with(inputs, path, |tmp| {
                let file = std::fs::File::create(tmp).with_context(|| format!("cannot write {}", path.display()))?;
                let mut w = std::io::BufWriter::new(file);
                stats = Some(batch(Some(&mut w))?);
                Ok(())
            })?;
            staged.commit()?;
            stats.context("the batch gave no statistics")?
        }
        None => batch(None)?,
    };
    bar.finish_and_clear();
    let mut out = text(&s.name, cfg.method, motion_name, cfg, &summary, &timing);
    if let Some(p) = json {
        out.push_str(&format!("  json:                 {}\n", p.display()));
    }
    Ok(out)
}

/// `uavplan montecarlo`.
pub(crate) fn montecarlo(a: MontecarloArgs, inputs: &mut Inputs) -> Result<ExitCode> {
    let MontecarloArgs { scenario: name, runs, seed, method, threat_motion, json, quiet } = a;
    use uavplan::mission::montecarlo::MAX_RUNS;
    anyhow::ensure!((1..=MAX_RUNS).contains(&runs), "--runs: must be in [1, {MAX_RUNS}], got {runs}");
    let s = load(&name, inputs)?;
    if let Some(p) = &json {
        inputs.check(p)?;
    }
    let cfg = McConfig { runs, seed, method, threat_motion: mission::motion_model(threat_motion.into(), &s) };
    let bar = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(runs as u64) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {bar:40} {pos}/{len} runs, {per_sec}, eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let text = run(&s, &cfg, json.as_deref(), inputs, &bar)?;
    out!("{text}")?;
    Ok(ExitCode::SUCCESS)
}
