//! `uavplan montecarlo`: a seeded batch (or one `--shard` of it), its statistics on the
//! terminal and, with `--json`, the file of every variant; `uavplan merge`: the files of a
//! sharded batch made into the file of the whole batch.
//!
//! Variants arrive from the library in seed order as each chunk completes
//! ([`uavplan::mission::montecarlo::run_with`]); each is written to the output's temporary
//! file at once ([`Writer`]) and only the few numbers the statistics need are kept, so a
//! batch of a million variants costs tens of megabytes, not one record per variant up front.
//!
//! Everything that depends on the machine's speed (wall time, throughput, planning times)
//! is in the file's `timing` object alone, so two batches with the same seed give files
//! that differ only there. No statistic is written as `NaN`: a statistic over no values
//! (no encounter, no moving threat) is `null` in the file and "none" on the terminal.

use super::args::{MergeArgs, MontecarloArgs};
use super::load;
use super::output::{Inputs, Staged, write_atomic};
use anyhow::{Context, Result};
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;
use uavplan::mission;
use uavplan::mission::montecarlo::{self as mc, Header, McConfig, Shard, Summary, Timing, Writer};
use uavplan::scenario::Scenario;

/// The batch's statistics as text.
fn text(h: &Header, s: &Summary, t: &Timing) -> String {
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
    let (first, held) = h.shard.map_or((0, h.runs), |s| (s.first_variant, s.variants));
    let runs = match h.shard {
        Some(s) => format!("shard {}/{}: {held} of {} runs", s.index, s.count, h.runs),
        None => format!("{} runs", h.runs),
    };
    let seed = h.seed.wrapping_add(first as u64);
    format!(
        "{} ({}), {runs}, seeds {}..{}, threats: {}\n  collision rate:       {:.4}\n  arrival rate:         {:.4}\n  min separation km:    {}\n  flight time s:        {}\n  planning time ms:     {}\n  encounters:           {} (runs whose threat-free reference flight would collide)\n  extra time on them:   {extra}, against the reference flight of {:.0} s\n  extra km on them:     {extra_km}\n  loops:                {} in {} runs (full turns within five minutes)\n  throughput:           {:.1} runs/s ({:.1} s wall)\n",
        h.scenario,
        h.method,
        seed,
        seed.wrapping_add(held as u64 - 1),
        h.threat_motion,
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

/// Runs the batch, prints its statistics and, when `json` is given, writes every variant
/// there as the batch goes.
fn run(
    s: &Scenario,
    cfg: &McConfig,
    shard: Option<Shard>,
    json: Option<&Path>,
    inputs: &Inputs,
    bar: &indicatif::ProgressBar,
) -> Result<String> {
    let batch = |mut w: Option<&mut dyn Write>| -> Result<(Header, Summary, Timing)> {
        // the header opens the file, then each variant goes on as it arrives
        let writer = std::cell::RefCell::new(None);
        let (header, summary, timing) = mc::run_with(
            s,
            cfg,
            shard,
            &mut |h| {
                if let Some(w) = w.take() {
                    *writer.borrow_mut() = Some(Writer::new(w, h));
                }
            },
            &mut |v| {
                if let Some(w) = writer.borrow_mut().as_mut() {
                    w.variant(v);
                }
            },
            &|| bar.inc(1),
        )
        .context(if shard.is_some() { "--shard" } else { "--runs" })?;
        if let Some(w) = writer.into_inner() {
            w.finish(&summary, &timing).context("cannot write the Monte Carlo file")?;
        }
        Ok((header, summary, timing))
    };
    let (header, summary, timing) = match json {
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
    let mut out = text(&header, &summary, &timing);
    if let Some(p) = json {
        out.push_str(&format!("  json:                 {}\n", p.display()));
    }
    Ok(out)
}

/// `uavplan montecarlo`.
pub(crate) fn montecarlo(a: MontecarloArgs, inputs: &mut Inputs) -> Result<ExitCode> {
    let MontecarloArgs { scenario: name, runs, seed, method, threat_motion, shard, json, quiet } = a;
    use uavplan::mission::montecarlo::MAX_RUNS;
    anyhow::ensure!((1..=MAX_RUNS).contains(&runs), "--runs: must be in [1, {MAX_RUNS}], got {runs}");
    if let Some(sh) = shard {
        anyhow::ensure!(
            sh.count() <= runs,
            "--shard {sh}: {} shards of {runs} runs would leave a shard empty; use at most {runs} shards",
            sh.count()
        );
    }
    let s = load(&name, inputs)?;
    if let Some(p) = &json {
        inputs.check(p)?;
    }
    let cfg = McConfig { runs, seed, method, threat_motion: mission::motion_model(threat_motion.into(), &s) };
    let held = shard.map_or(runs, |sh| sh.variants(runs).len());
    let bar = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(held as u64) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {bar:40} {pos}/{len} runs, {per_sec}, eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let text = run(&s, &cfg, shard, json.as_deref(), inputs, &bar)?;
    out!("{text}")?;
    Ok(ExitCode::SUCCESS)
}

/// `uavplan merge`.
pub(crate) fn merge(a: &MergeArgs, inputs: &mut Inputs) -> Result<ExitCode> {
    let mut parts = Vec::with_capacity(a.parts.len());
    for p in &a.parts {
        inputs.add(p);
        parts.push((p.display().to_string(), mc::read(p)?));
    }
    if let Some(p) = &a.json {
        inputs.check(p)?;
    }
    let merged = mc::merge(&parts)?;
    if let Some(p) = &a.json {
        write_atomic(inputs, p, merged.to_text().as_bytes())?;
    }
    let mut out = text(&merged.header(), &merged.summary, &merged.timing);
    if let Some(p) = &a.json {
        out.push_str(&format!("  json:                 {}\n", p.display()));
    }
    out!("{out}")?;
    Ok(ExitCode::SUCCESS)
}
