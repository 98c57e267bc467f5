//! Monte Carlo runs: many seeded variants of a scene, in parallel.
//!
//! Variant `i` of a run with seed `S` flies the scenario with threat-manoeuvre seed `S + i`.
//! Every variant is also compared with the same planner's flight in the same scene without
//! its moving threats (the *reference flight*): a variant is an *encounter* when the reference
//! flight would enter one of that variant's moving threats, and its *extra time* and *extra
//! length* are its flight time and flown length minus the reference's: what avoiding cost.
//!
//! A batch holds at most [`MAX_RUNS`] variants. They are planned in chunks of [`CHUNK`]
//! on every core and handed on in seed order as each chunk completes ([`run_each`]), so a
//! batch's memory is one chunk's, not one record per variant allocated up front (a count
//! of 2⁶⁴ − 1 overflowed that allocation, 10¹² asked for 56 TB).
//!
//! A batch can also be run in contiguous slices ([`Shard`]), on one machine after another or
//! on many at once, and their files merged into the file of the whole batch ([`merge()`]):
//! variant `i` of the batch has seed `seed + i` whichever slice runs it, and every statistic
//! is computed from the variants' records ([`Tally`]), so the merged file is that of one
//! run of the whole batch but for its timing.
//!
//! ```
//! use uavplan::mission::montecarlo::{self, McConfig, Shard};
//! use uavplan::mission::motion_model;
//! use uavplan::planner::Method;
//! use uavplan::threat::MotionKind;
//!
//! let s = uavplan::scenario::resolve("static-2")?;
//! let cfg = McConfig {
//!     runs: 3,
//!     seed: 7,
//!     method: Method::ThroughOut,
//!     threat_motion: motion_model(MotionKind::RandomManoeuvre, &s),
//! };
//! let whole = montecarlo::run_file(&s, &cfg, None, &|| ())?;
//! let parts = [Shard::new(1, 2)?, Shard::new(2, 2)?]
//!     .into_iter()
//!     .map(|shard| Ok((shard.to_string(), montecarlo::run_file(&s, &cfg, Some(shard), &|| ())?)))
//!     .collect::<Result<Vec<_>, montecarlo::McConfigError>>()?;
//! let merged = montecarlo::merge(&parts)?;
//! assert_eq!(merged.variants, whole.variants);
//! assert_eq!(merged.summary, whole.summary);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod file;
mod merge;

pub use file::{FORMAT_VERSION, Header, McFile, ShardOut, Summary, Tally, Timing, Variant, Writer};
pub use merge::{MAX_FILE_BYTES, MergeError, ReadError, merge, read};

use crate::mission;
use crate::planner::Method;
use crate::scenario::{Scenario, ThreatSpec};
use crate::sim::PlanOptions;
use crate::threat::{MotionModel, ThreatTracks};
use crate::trajectory::Trajectory;
use rayon::prelude::*;
use std::ops::Range;
use std::time::Instant;

/// Most variants of a batch: a million, about seven hours of `dynamic-1` on two cores
/// (40 variants a second). A larger count is a mistake, not a plan.
pub const MAX_RUNS: usize = 1_000_000;

/// Variants planned in parallel before their records are handed on.
pub const CHUNK: usize = 1024;

/// Why a batch cannot run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum McConfigError {
    /// The number of variants is 0 or more than [`MAX_RUNS`].
    #[error("the number of variants must be in [1, {MAX_RUNS}], got {runs}")]
    Runs {
        /// The number asked for.
        runs: usize,
    },
    /// The variants asked for are not within the batch.
    #[error("variants {start}..{end} are not within the batch's {runs}")]
    Slice {
        /// First variant asked for.
        start: usize,
        /// One past the last.
        end: usize,
        /// Variants of the batch.
        runs: usize,
    },
    /// The batch has fewer variants than shards.
    #[error("{count} shards of {runs} variants would leave a shard empty; use at most {runs} shards")]
    Shards {
        /// Shards asked for.
        count: usize,
        /// Variants of the batch.
        runs: usize,
    },
}

/// Settings of a Monte Carlo batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McConfig {
    /// Number of variants.
    pub runs: usize,
    /// Base seed; variant `i` uses `seed + i`.
    pub seed: u64,
    /// Planning method.
    pub method: Method,
    /// Motion model of the moving threats.
    pub threat_motion: MotionModel,
}

impl McConfig {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`McConfigError::Runs`] for 0 or more than [`MAX_RUNS`] variants.
    pub fn check(&self) -> Result<(), McConfigError> {
        if self.runs == 0 || self.runs > MAX_RUNS {
            return Err(McConfigError::Runs { runs: self.runs });
        }
        Ok(())
    }
}

/// One variant's outcome.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct McRun {
    /// Seed of this variant.
    pub seed: u64,
    /// Whether the arrival circle was entered.
    pub reached_goal: bool,
    /// Moving threats entered.
    pub collisions: usize,
    /// Smallest distance to a moving threat's edge, m.
    pub min_separation_m: f64,
    /// Flight time, s.
    pub flight_time_s: f64,
    /// Wall time of the run, s.
    pub planning_time_s: f64,
    /// Whether the reference flight would enter one of this variant's moving threats.
    pub encounter: bool,
    /// Flight time minus the reference flight's, s.
    pub extra_time_s: f64,
    /// Flown length minus the reference flight's, m (the avoidance cost in length).
    #[serde(default)]
    pub extra_length_m: f64,
    /// Loops flown (full turns of the heading within
    /// [`LOOP_WINDOW_S`](crate::sim::metrics::LOOP_WINDOW_S)).
    #[serde(default)]
    pub loops: usize,
}

/// Outcome of a batch.
#[derive(Debug, Clone, PartialEq)]
pub struct McReport {
    /// Every variant, in seed order.
    pub runs: Vec<McRun>,
    /// Flight time of the reference flight, s.
    pub reference_flight_time_s: f64,
    /// Wall time of the whole batch, s.
    pub wall_time_s: f64,
}

/// The random manoeuvres of a batch: the scenario's own model when it is random, else the
/// paper's bounds ([`MotionModel::PAPER_RANDOM`]).
#[must_use]
pub fn random_motion(s: &Scenario) -> MotionModel {
    match s.threat_motion {
        m @ MotionModel::RandomManoeuvre { .. } => m,
        MotionModel::ConstantVelocity => MotionModel::PAPER_RANDOM,
    }
}

/// The scenario without its moving threats.
#[must_use]
pub fn without_moving_threats(s: &Scenario) -> Scenario {
    let mut out = s.clone();
    // keep ids stable: moving threats become absent by filtering them out of the static view
    out.threats.retain(|t| matches!(t, ThreatSpec::Static { .. }));
    out
}

/// Whether `trajectory` (clamped at its end) enters a moving threat of `scenario` flown with
/// `model` and `seed`, checked at every world step.
#[must_use]
pub fn would_collide(scenario: &Scenario, trajectory: &Trajectory, model: MotionModel, seed: u64) -> bool {
    let movers = scenario.moving_threats();
    if movers.is_empty() || trajectory.is_empty() {
        return false;
    }
    let mut world = ThreatTracks::new(&movers, model, seed);
    let dt = scenario.planner.world_step_s;
    let end = trajectory.end_time_s();
    let mut k: u64 = 0;
    loop {
        let t = k as f64 * dt;
        if t > end {
            return false;
        }
        if let Some(p) = trajectory.at(t) {
            if world.states().any(|s| s.position_m.distance(p.position_m) < s.radius_m) {
                return true;
            }
        }
        world.step(dt);
        k += 1;
    }
}

/// What a batch gives besides its variants' records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McSummary {
    /// Flight time of the reference flight, s.
    pub reference_flight_time_s: f64,
    /// Wall time of the whole batch, s.
    pub wall_time_s: f64,
}

/// Runs the batch on all cores: `on_started` is given the reference flight time once, before
/// any variant; `on_run` every variant's record, in seed order; `on_done` is called once per
/// finished variant, from any thread, as it finishes (for a progress bar).
///
/// # Errors
/// [`McConfigError`] when the settings are out of range ([`McConfig::check`]), before any
/// planning.
pub fn run_each(
    scenario: &Scenario,
    cfg: &McConfig,
    on_started: &mut dyn FnMut(f64),
    on_run: &mut dyn FnMut(McRun),
    on_done: &(dyn Fn() + Sync),
) -> Result<McSummary, McConfigError> {
    run_slice(scenario, cfg, 0..cfg.runs, on_started, on_run, on_done)
}

/// As [`run_each`], for variants `variants` of the batch only (variant `i` has seed
/// `cfg.seed + i`, as in the whole batch). The reference flight is flown for every slice.
///
/// # Errors
/// [`McConfigError`] when the settings are out of range, or [`McConfigError::Slice`] when
/// the variants are not within `0..cfg.runs`, before any planning.
pub fn run_slice(
    scenario: &Scenario,
    cfg: &McConfig,
    variants: Range<usize>,
    on_started: &mut dyn FnMut(f64),
    on_run: &mut dyn FnMut(McRun),
    on_done: &(dyn Fn() + Sync),
) -> Result<McSummary, McConfigError> {
    cfg.check()?;
    if variants.start > variants.end || variants.end > cfg.runs {
        return Err(McConfigError::Slice { start: variants.start, end: variants.end, runs: cfg.runs });
    }
    let started = Instant::now();
    let calm = without_moving_threats(scenario);
    let reference = mission::plan(&calm, cfg.method, &PlanOptions::default());
    let reference_time = reference.record.trajectory.end_time_s();
    let reference_length = flown_length_m(scenario, &reference.record.trajectory);
    on_started(reference_time);
    let mut first = variants.start;
    while first < variants.end {
        let last = (first + CHUNK).min(variants.end);
        let chunk: Vec<McRun> = (first..last)
            .into_par_iter()
            .map(|i| variant(scenario, cfg, &reference, (reference_time, reference_length), i, on_done))
            .collect();
        chunk.into_iter().for_each(&mut *on_run);
        first = last;
    }
    Ok(McSummary { reference_flight_time_s: reference_time, wall_time_s: started.elapsed().as_secs_f64() })
}

/// One of `count` contiguous slices of a batch's variants, `index` 1-based
/// (`--shard 2/4` is the second of four). Slice `I` of `N` of a batch of `R` variants holds
/// variants `(I − 1)·R / N` up to but not including `I·R / N` (rounded down): the slices
/// are disjoint, cover the batch and differ in size by one variant at most.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

/// Why a shard is not one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ShardError {
    /// The text is not `I/N`.
    #[error("expected I/N (the I-th of N slices, 1 ≤ I ≤ N), got `{0}`")]
    Format(String),
    /// `I` is not within `1..=N`.
    #[error("shard {index}/{count}: the index must be in [1, {count}] (shards are numbered from 1)")]
    Index {
        /// `I`.
        index: usize,
        /// `N`.
        count: usize,
    },
}

impl Shard {
    /// The `index`-th (1-based) of `count` slices.
    ///
    /// # Errors
    /// [`ShardError::Index`] unless `1 ≤ index ≤ count`.
    pub fn new(index: usize, count: usize) -> Result<Self, ShardError> {
        if index == 0 || index > count {
            return Err(ShardError::Index { index, count });
        }
        Ok(Self { index, count })
    }

    /// Which slice, 1-based.
    #[must_use]
    pub fn index(&self) -> usize {
        self.index
    }

    /// Into how many slices.
    #[must_use]
    pub fn count(&self) -> usize {
        self.count
    }

    /// The variants of a batch of `runs` this slice holds.
    #[must_use]
    pub fn variants(&self, runs: usize) -> Range<usize> {
        let at = |k: usize| usize::try_from(k as u128 * runs as u128 / self.count as u128).unwrap_or(usize::MAX);
        at(self.index - 1)..at(self.index)
    }

    /// What a file of this slice of a batch of `runs` says of it.
    #[must_use]
    pub fn describe(&self, runs: usize) -> ShardOut {
        let v = self.variants(runs);
        ShardOut { index: self.index, count: self.count, first_variant: v.start, variants: v.len() }
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = ShardError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || ShardError::Format(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let i: usize = i.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n)
    }
}

/// Runs a batch, or one `shard` of it, and hands on its file as it goes: `on_started` gets
/// the header once, `on_variant` each variant in seed order, `on_done` is called once per
/// finished variant from any thread. Returns the header, the statistics of the variants
/// run and their timing.
///
/// # Errors
/// [`McConfigError`] before any planning: the settings are out of range, or the batch has
/// fewer variants than shards.
pub fn run_with(
    scenario: &Scenario,
    cfg: &McConfig,
    shard: Option<Shard>,
    on_started: &mut dyn FnMut(&Header),
    on_variant: &mut dyn FnMut(&Variant),
    on_done: &(dyn Fn() + Sync),
) -> Result<(Header, Summary, Timing), McConfigError> {
    cfg.check()?;
    let (variants, out) = match shard {
        Some(s) if s.count > cfg.runs => return Err(McConfigError::Shards { count: s.count, runs: cfg.runs }),
        Some(s) => (s.variants(cfg.runs), Some(s.describe(cfg.runs))),
        None => (0..cfg.runs, None),
    };
    let mut header = None;
    let mut tally = Tally::default();
    let sum = run_slice(
        scenario,
        cfg,
        variants,
        &mut |reference_s| {
            let h = Header::new(&scenario.name, cfg, out, reference_s);
            on_started(&h);
            header = Some(h);
        },
        &mut |r| {
            let v = Variant::from(&r);
            tally.add(&v, r.planning_time_s);
            on_variant(&v);
        },
        on_done,
    )?;
    let header = header.unwrap_or_else(|| Header::new(&scenario.name, cfg, out, sum.reference_flight_time_s));
    let summary = tally.summary(sum.reference_flight_time_s);
    let timing = tally.timing(sum.wall_time_s);
    Ok((header, summary, timing))
}

/// Runs a batch, or one `shard` of it, into its file, kept in memory; `on_done` is called
/// once per finished variant.
///
/// # Errors
/// As [`run_with`].
pub fn run_file(
    scenario: &Scenario,
    cfg: &McConfig,
    shard: Option<Shard>,
    on_done: &(dyn Fn() + Sync),
) -> Result<McFile, McConfigError> {
    let mut variants = Vec::new();
    let (header, summary, timing) = run_with(scenario, cfg, shard, &mut |_| (), &mut |v| variants.push(*v), on_done)?;
    Ok(McFile::new(header, variants, summary, timing))
}

/// Runs the batch on all cores and keeps every record; `on_done` is called once per
/// finished variant (for a progress bar). A batch out of range ([`McConfig::check`]) runs no
/// variant.
#[must_use]
pub fn run(scenario: &Scenario, cfg: &McConfig, on_done: &(dyn Fn() + Sync)) -> McReport {
    let mut runs = Vec::new();
    let mut reference = f64::NAN;
    let started = Instant::now();
    match run_each(scenario, cfg, &mut |t| reference = t, &mut |r| runs.push(r), on_done) {
        Ok(sum) => {
            McReport { runs, reference_flight_time_s: sum.reference_flight_time_s, wall_time_s: sum.wall_time_s }
        }
        Err(_) => McReport { runs, reference_flight_time_s: reference, wall_time_s: started.elapsed().as_secs_f64() },
    }
}

/// Variant `i` of the batch, flown and compared with the reference flight.
fn variant(
    scenario: &Scenario,
    cfg: &McConfig,
    reference: &crate::sim::Plan,
    (reference_time, reference_length): (f64, f64),
    i: usize,
    on_done: &(dyn Fn() + Sync),
) -> McRun {
    let seed = cfg.seed.wrapping_add(i as u64);
    let opts = PlanOptions { seed, threat_motion: Some(cfg.threat_motion) };
    let plan = mission::plan(scenario, cfg.method, &opts);
    let r = &plan.record;
    let flight = r.trajectory.end_time_s();
    let out = McRun {
        seed,
        reached_goal: r.reached_goal,
        collisions: r.collisions.len(),
        min_separation_m: r.min_separation_m.unwrap_or(f64::INFINITY),
        flight_time_s: flight,
        planning_time_s: r.planning_time.as_secs_f64(),
        encounter: would_collide(scenario, &reference.record.trajectory, cfg.threat_motion, seed),
        extra_time_s: flight - reference_time,
        extra_length_m: flown_length_m(scenario, &r.trajectory) - reference_length,
        loops: crate::sim::metrics::loop_times(&r.trajectory).len(),
    };
    on_done();
    out
}

/// Length of `trajectory` as the result's metrics measure it: in three dimensions where
/// `scenario` plans altitude, else in the plane, m.
fn flown_length_m(scenario: &Scenario, trajectory: &Trajectory) -> f64 {
    if scenario.plans_altitude() { trajectory.length3_m() } else { trajectory.length_m() }
}

/// The `q`-quantile (0..=1) of `values` by nearest rank; `NaN` for none.
#[must_use]
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    let idx = ((q.clamp(0.0, 1.0) * (v.len() - 1) as f64).round() as usize).min(v.len() - 1);
    v[idx]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_by_nearest_rank() {
        let v = [5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 1.0), 5.0);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
