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

use crate::mission;
use crate::planner::Method;
use crate::scenario::{Scenario, ThreatSpec};
use crate::sim::PlanOptions;
use crate::threat::{MotionModel, ThreatTracks};
use crate::trajectory::Trajectory;
use rayon::prelude::*;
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
    cfg.check()?;
    let started = Instant::now();
    let calm = without_moving_threats(scenario);
    let reference = mission::plan(&calm, cfg.method, &PlanOptions::default());
    let reference_time = reference.record.trajectory.end_time_s();
    let reference_length = flown_length_m(scenario, &reference.record.trajectory);
    on_started(reference_time);
    let mut first = 0;
    while first < cfg.runs {
        let last = (first + CHUNK).min(cfg.runs);
        let chunk: Vec<McRun> = (first..last)
            .into_par_iter()
            .map(|i| variant(scenario, cfg, &reference, (reference_time, reference_length), i, on_done))
            .collect();
        chunk.into_iter().for_each(&mut *on_run);
        first = last;
    }
    Ok(McSummary { reference_flight_time_s: reference_time, wall_time_s: started.elapsed().as_secs_f64() })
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
