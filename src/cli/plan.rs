//! `uavplan plan` and `uavplan compare`: plan (through [`uavplan::mission`]), write the
//! result, plot, view and exports, print the summary; exit 3 when a planned result fails the
//! tool's own check.

use super::args::{CommonArgs, CompareArgs, PlanArgs};
use super::output::{Inputs, Staged, check_distinct, write_atomic, write_atomic_with};
use super::{EXIT_CHECK_FAILED, apply_overrides, load};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use uavplan::mission::{self, Checked, MissionError, Request};
use uavplan::planner::Method;
use uavplan::report::export::{self, ExportFormat, ExportOptions};
use uavplan::report::{self, CompareFile, Comparison, PlanResult, compare, summary};
use uavplan::scenario::Scenario;

/// Checks `--sample-s` before planning `s`: within the range `verify` checks through, and at
/// most [`uavplan::report::result::MAX_SAMPLES`] samples over the longest flight the loop
/// allows.
fn check_sample_s(s: &Scenario, sample_s: f64) -> Result<()> {
    anyhow::ensure!(sample_s.is_finite() && sample_s > 0.0, "--sample-s: must be > 0, got {sample_s}");
    match mission::check_sample_interval(s, sample_s) {
        Err(MissionError::SampleInterval { source, .. }) => {
            Err(anyhow::Error::new(source).context(format!("--sample-s {sample_s}: cannot sample `{}` so", s.name)))
        }
        other => Ok(other?),
    }
}

/// The library's request for a run of these options.
fn request(method: Method, run: &CommonArgs, sample_s: f64) -> Request {
    Request { method, seed: run.seed, threat_motion: run.threat_motion.into(), sample_s }
}

/// The library's error, with the interval named as the option that gave it.
fn flag_error(e: MissionError, sample_s: f64) -> anyhow::Error {
    match e {
        MissionError::SampleInterval { source, .. } => {
            anyhow::Error::new(source).context(format!("--sample-s {sample_s}"))
        }
        other => other.into(),
    }
}

/// Plans and checks one method ([`mission::plan_checked`]).
fn plan_result(s: &Scenario, method: Method, run: &CommonArgs, sample_s: f64) -> Result<Checked> {
    mission::plan_checked(s, &request(method, run, sample_s)).map_err(|e| flag_error(e, sample_s))
}

/// Plans and checks every method ([`mission::compare`]).
fn compare_result(s: &Scenario, run: &CommonArgs, sample_s: f64) -> Result<Vec<Checked>> {
    mission::compare(s, &request(Method::ThroughOut, run, sample_s)).map_err(|e| flag_error(e, sample_s))
}

/// The summary of a result, headed by the failure of its check instead of by whether it
/// reached the arrival circle.
fn checked_summary(c: &Checked) -> String {
    let text = summary::summary(&c.result);
    let Some(fail) = c.failure() else {
        return text;
    };
    let mut lines = text.lines();
    lines.next();
    let what = if c.violations.is_empty() {
        "it could not be checked".to_string()
    } else {
        format!("{} violation(s) of the scenario", c.violations.len())
    };
    let mut out =
        format!("{} ({}): FAILED the tool's own check of its result ({what})\n", c.result.scenario, c.result.method);
    for l in lines {
        out.push_str(l);
        out.push('\n');
    }
    out.push_str(&format!("  check:         FAILED: {fail}\n"));
    const SHOWN: usize = 10;
    for v in c.violations.iter().take(SHOWN) {
        out.push_str(&format!("    VIOLATION {v}\n"));
    }
    if c.violations.len() > SHOWN {
        out.push_str(&format!("    … and {} more (uavplan verify lists them all)\n", c.violations.len() - SHOWN));
    }
    out
}

/// Plots are drawn by extension; anything but `.svg` and `.png` is refused before planning.
fn check_plot_extension(path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg" | "png") => Ok(()),
        _ => anyhow::bail!("--plot {}: unsupported plot format; use a .svg or .png file", path.display()),
    }
}

/// Where `uavplan plan` writes, and how it exports.
struct Outputs {
    out: Option<PathBuf>,
    plot: Option<PathBuf>,
    html: Option<PathBuf>,
    exports: Vec<PathBuf>,
    formats: Vec<ExportFormat>,
    export_options: ExportOptions,
    json: bool,
}

/// What the exports said, for the summary.
#[derive(Default)]
struct ExportReport {
    /// The exports written (none when the result fails its check).
    written: Vec<(PathBuf, ExportFormat)>,
    notes: Vec<String>,
    warnings: Vec<String>,
}

/// Every check of the outputs that can fail without planning, so that a bad output argument
/// costs nothing and leaves nothing behind.
fn check_outputs(a: &PlanArgs, s: &Scenario, inputs: &Inputs) -> Result<Outputs> {
    let exports = &a.export;
    for p in a.out.iter().chain(a.plot.iter()).chain(a.html.iter()).chain(exports.iter()) {
        inputs.check(p)?;
    }
    if let Some(p) = &a.plot {
        check_plot_extension(p)?;
    }
    let export_options = ExportOptions {
        waypoint_spacing_km: a.waypoint_spacing_km,
        altitude_m: a.altitude_m,
        home_altitude_m: a.home_altitude_m,
        firmware: a.firmware.into(),
        mission_end: a.mission_end.into(),
        altitude_frame: a.altitude_frame.into(),
    };
    let formats = exports
        .iter()
        .map(|p| {
            ExportFormat::from_path(p).ok_or_else(|| {
                anyhow::anyhow!("--export {}: unknown format; use a .geojson, .kml, .plan or .csv file", p.display())
            })
        })
        .collect::<Result<Vec<_>>>()?;
    export_options.check()?;
    if formats.contains(&ExportFormat::QgcPlan) {
        export_options.check_plan_for(s)?;
    }
    check_distinct(
        &a.out
            .iter()
            .chain(a.plot.iter())
            .chain(a.html.iter())
            .chain(exports.iter())
            .map(PathBuf::as_path)
            .collect::<Vec<_>>(),
    )?;
    Ok(Outputs {
        out: a.out.clone(),
        plot: a.plot.clone(),
        html: a.html.clone(),
        exports: exports.clone(),
        formats,
        export_options,
        json: a.json,
    })
}

/// Writes every output of `checked`: all are complete in temporary files before any is
/// renamed into place. A mission that fails its check is not exported for flight; the
/// result, plot and view are still written, to show what went wrong.
fn write_outputs(s: &Scenario, checked: &Checked, text: &str, o: &Outputs, inputs: &Inputs) -> Result<ExportReport> {
    let result = &checked.result;
    let mut staged = Vec::new();
    if let Some(path) = &o.plot {
        staged.push(Staged::with(inputs, path, |tmp| {
            report::plot(s, result, tmp).with_context(|| format!("cannot draw {}", path.display()))
        })?);
    }
    if let Some(path) = &o.out {
        staged.push(Staged::bytes(inputs, path, text.as_bytes())?);
    }
    if let Some(path) = &o.html {
        staged.push(Staged::bytes(inputs, path, report::html::html(s, result).as_bytes())?);
    }
    let mut rep = ExportReport::default();
    if checked.failure().is_none() {
        for (path, format) in o.exports.iter().zip(&o.formats) {
            let e = export::export(s, result, *format, &o.export_options)
                .with_context(|| format!("cannot export {}", path.display()))?;
            staged.push(Staged::bytes(inputs, path, e.text.as_bytes())?);
            for n in e.notes {
                if !rep.notes.contains(&n) {
                    rep.notes.push(n);
                }
            }
            for n in e.warnings {
                if !rep.warnings.contains(&n) {
                    rep.warnings.push(n);
                }
            }
            rep.written.push((path.clone(), *format));
        }
    }
    for output in staged {
        output.commit()?;
    }
    Ok(rep)
}

/// The summary with the outputs written, the export notes and warnings.
fn print_summary(checked: &Checked, o: &Outputs, rep: &ExportReport) -> Result<()> {
    out!("{}", checked_summary(checked))?;
    if let Some(p) = &o.out {
        outln!("  result:        {}", p.display())?;
    }
    if let Some(p) = &o.plot {
        outln!("  plot:          {}", p.display())?;
    }
    if let Some(p) = &o.html {
        outln!("  view:          {}", p.display())?;
    }
    for (p, f) in &rep.written {
        outln!("  export:        {} ({})", p.display(), f.name())?;
    }
    if checked.failure().is_some() && !o.exports.is_empty() {
        outln!("  export:        none written: the result fails its check")?;
    }
    for n in &rep.notes {
        outln!("  export note:   {n}")?;
    }
    for n in &rep.warnings {
        outln!("  export WARNING: {n}")?;
    }
    Ok(())
}

/// `uavplan plan`.
pub(crate) fn plan(a: PlanArgs, inputs: &mut Inputs) -> Result<ExitCode> {
    let s = apply_overrides(load(&a.scenario, inputs)?, &a.run.common)?;
    check_sample_s(&s, a.sample_s)?;
    let outputs = check_outputs(&a, &s, inputs)?;
    let checked = plan_result(&s, a.run.method, &a.run.common, a.sample_s)?;
    let text = serde_json::to_string_pretty(&checked.result).context("cannot encode the result")?;
    let rep = write_outputs(&s, &checked, &text, &outputs, inputs)?;
    if outputs.json {
        outln!("{text}")?;
        // stdout holds the JSON: what the crew must know goes to stderr
        for n in &rep.warnings {
            errln!("export WARNING: {n}");
        }
    } else {
        print_summary(&checked, &outputs, &rep)?;
    }
    if let Some(f) = checked.failure() {
        errln!("error: the planned result fails the tool's own check: {f}");
        return Ok(ExitCode::from(EXIT_CHECK_FAILED));
    }
    Ok(ExitCode::SUCCESS)
}

/// `uavplan compare`.
pub(crate) fn compare(a: CompareArgs, inputs: &mut Inputs) -> Result<ExitCode> {
    let CompareArgs { scenarios, common, plot, json, sample_s } = a;
    let mut loaded = Vec::with_capacity(scenarios.len());
    for name in &scenarios {
        let s = apply_overrides(load(name, inputs)?, &common)?;
        check_sample_s(&s, sample_s)?;
        loaded.push(s);
    }
    for p in json.iter().chain(plot.iter()) {
        inputs.check(p)?;
    }
    let mut comparisons = Vec::with_capacity(loaded.len());
    let mut failures = 0;
    for s in &loaded {
        let checked = compare_result(s, &common, sample_s)?;
        let failed: Vec<Option<String>> = checked.iter().map(Checked::failure).collect();
        failures += failed.iter().flatten().count();
        let c = Comparison { scenario: s.name.clone(), results: checked.into_iter().map(|c| c.result).collect() };
        out!("{}", compare::table_checked(&c, &failed))?;
        comparisons.push(c);
    }
    if let Some(path) = &json {
        let file = CompareFile { format_version: compare::COMPARE_FORMAT_VERSION, comparisons: comparisons.clone() };
        let text = serde_json::to_string_pretty(&file).context("cannot encode the results")?;
        write_atomic(inputs, path, text.as_bytes())?;
        outln!("results: {}", path.display())?;
    }
    if let Some(path) = &plot {
        let scenes: Vec<(&Scenario, &[PlanResult])> =
            loaded.iter().zip(&comparisons).map(|(s, c)| (s, c.results.as_slice())).collect();
        write_atomic_with(inputs, path, |tmp| {
            report::plot_compare(&scenes, tmp).with_context(|| format!("cannot draw {}", path.display()))
        })?;
        outln!("plot:    {}", path.display())?;
    }
    if failures > 0 {
        errln!("error: {failures} planned result(s) fail the tool's own check (rows marked FAILED)");
        return Ok(ExitCode::from(EXIT_CHECK_FAILED));
    }
    Ok(ExitCode::SUCCESS)
}
