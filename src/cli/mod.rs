//! Command-line interface: parse, load and validate, call the library, write outputs.
//!
//! Nothing here prints with `print!` or `eprint!`: standard output goes through
//! [`stdout::print`], which turns a failed write into an error (exit status 1) and ignores
//! only a closed pipe; the lints below keep it so.

#![deny(clippy::print_stdout, clippy::print_stderr)]

/// `print!` through [`stdout::print`]: evaluates to a `Result`, an error for any failed write
/// but a broken pipe.
macro_rules! out {
    ($($arg:tt)*) => {
        crate::cli::stdout::print(format_args!($($arg)*))
    };
}

/// `println!` through [`stdout::print`].
macro_rules! outln {
    ($($arg:tt)*) => {
        crate::cli::stdout::print(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that cannot panic ([`stdout::eprint`]).
macro_rules! errln {
    ($($arg:tt)*) => {
        crate::cli::stdout::eprint(format_args!("{}\n", format_args!($($arg)*)))
    };
}

mod montecarlo;
mod output;
mod stdout;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use output::{Inputs, Staged, check_distinct, write_atomic, write_atomic_with};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use uavplan::geo::GeoPoint;
use uavplan::mission;
use uavplan::planner::Method;
use uavplan::report::export::{self, AltitudeFrame, ExportFormat, ExportOptions, Firmware, MissionEnd};
use uavplan::report::{self, CompareFile, Comparison, PlanResult, ResultOptions, compare, explain, summary};
use uavplan::scenario::{self, Scenario};
use uavplan::sim::PlanOptions;
use uavplan::sim::metrics;
use uavplan::threat::MotionModel;

/// Exit status of every command, for `--help`.
const EXIT_HELP: &str = "Exit status: 0 on success; 1 on an error (bad input, a file that cannot be read or \
written, standard output that cannot be written; a closed pipe is not an error); 2 on a usage error. \
plan and compare: 3 when a planned result fails the tool's own check (the checks verify runs). \
verify: 0 when every check holds, 1 when the result violates the scenario, 2 when it could not \
check (the result or scenario unreadable, not in the format, of an unknown format_version).";

/// Exit status of `plan` and `compare`.
const EXIT_HELP_PLAN: &str = "Exit status: 0 when the result passes the tool's own check (arrived, or an honest \
non-arrival with its reason); 1 on an error (bad input or option, an output that cannot be written); \
2 on a usage error; 3 when the planned result fails the check verify runs (the result, plot and view are \
still written, to show what went wrong; exports are not).";

/// Exit status of `verify`.
const EXIT_HELP_VERIFY: &str = "Exit status: 0 when every check holds; 1 when the result violates the scenario; \
2 when it could not check: the result or the scenario cannot be read or is not in its format, the \
result's format_version is unknown, its moving threats' tracks are beyond the checker's work limit, \
the report cannot be written, or the command line is wrong.";

/// Exit status of the other commands.
const EXIT_HELP_OTHER: &str = "Exit status: 0 on success; 1 on an error (bad input or option, a file that cannot \
be read or written, standard output that cannot be written); 2 on a usage error.";

/// Threat-aware path planning for fixed-wing UAVs.
#[derive(Debug, Parser)]
#[command(name = "uavplan", version, about, long_about = None, after_help = EXIT_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How moving threats move in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ThreatMotionArg {
    /// Straight lines at their initial velocity.
    Constant,
    /// Seeded random manoeuvres within the scenario's `threat_motion` bounds (the paper's
    /// model when the scenario gives none).
    Random,
}

#[derive(Debug, clap::Args)]
struct RunArgs {
    /// Planning method: through-out, cross-gaps or detour.
    #[arg(long, default_value = "through-out")]
    method: Method,
    #[command(flatten)]
    common: CommonArgs,
}

/// Options of a run shared by every method.
#[derive(Debug, clap::Args)]
struct CommonArgs {
    /// Seed of the random threat manoeuvres.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// How moving threats move.
    #[arg(long, value_enum, default_value = "constant")]
    threat_motion: ThreatMotionArg,
    /// Override the scenario's exposure weight λ.
    #[arg(long)]
    exposure_weight: Option<f64>,
    /// Override the scenario's planning-time budget, s.
    #[arg(long)]
    max_planning_time_s: Option<f64>,
    /// Geographic origin of the plane, `LAT,LON` in degrees: where (0, 0) km lies. Overrides
    /// the scenario's `origin` (a geographic scenario is projected anew there).
    #[arg(long, value_name = "LAT,LON", value_parser = GeoPoint::parse, allow_hyphen_values = true)]
    origin: Option<GeoPoint>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan a mission and report the flown path.
    #[command(after_help = EXIT_HELP_PLAN)]
    Plan {
        /// Preset name (see `uavplan scenarios`) or scenario file (.json or .toml).
        scenario: String,
        #[command(flatten)]
        run: RunArgs,
        /// Write the result (JSON) here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Draw the result here (.svg or .png).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Write a self-contained animated view here (.html).
        #[arg(long)]
        html: Option<PathBuf>,
        /// Interval of the result's `samples`, s: in (0, 5] (the most `verify` checks
        /// through), and at most 1 000 000 samples over the mission-time limit.
        #[arg(long, default_value_t = 1.0)]
        sample_s: f64,
        /// Print the result JSON on stdout instead of the summary.
        #[arg(long)]
        json: bool,
        /// Export the mission here, by extension: .geojson, .kml, .plan (QGroundControl) or
        /// .csv; may be repeated.
        #[arg(long, value_name = "PATH")]
        export: Vec<PathBuf>,
        /// Longest distance flown between the waypoints of a .plan export, km; legs are
        /// made shorter where they must be to stay within 10 m of the flown path and clear of
        /// what it clears.
        #[arg(long, default_value_t = 1.0)]
        waypoint_spacing_km: f64,
        /// Flight altitude above home (the start) in .plan and .kml exports of a scenario
        /// planned in the plane, m: the .plan writes it relative to home, the .kml as an
        /// absolute altitude (home altitude plus this, above mean sea level), so both put the
        /// path at the same height. Where altitude is planned (terrain, threats with floors or
        /// ceilings, radars) the exports carry the planned altitudes instead.
        #[arg(long, default_value_t = 100.0)]
        altitude_m: f64,
        /// Altitude of the home position (the start) above mean sea level in .plan and
        /// .kml exports, m (with terrain, home is on the DEM's ground instead).
        #[arg(long, default_value_t = 0.0)]
        home_altitude_m: f64,
        /// Altitude reference of a .plan's waypoints where altitude is planned: amsl (above
        /// mean sea level, MAV_FRAME_GLOBAL) or terrain (above the DEM's ground under each
        /// waypoint, MAV_FRAME_GLOBAL_TERRAIN_ALT; needs terrain in the scenario).
        #[arg(long, value_enum, default_value = "amsl")]
        altitude_frame: AltitudeFrameArg,
        /// Autopilot a .plan export is for (its `firmwareType`).
        #[arg(long, value_enum, default_value = "px4")]
        firmware: FirmwareArg,
        /// How a .plan mission ends at the arrival point: loiter there (MAV_CMD_NAV_LOITER_UNLIM),
        /// land there, or return along the flown path and loiter over the start.
        #[arg(long, value_enum, default_value = "loiter")]
        mission_end: MissionEndArg,
    },
    /// Make a scenario from other files.
    #[command(after_help = EXIT_HELP_OTHER)]
    Import {
        #[command(subcommand)]
        command: ImportCommand,
    },
    /// Plan missions with every method (through-out, cross-gaps, detour) and compare them.
    #[command(after_help = EXIT_HELP_PLAN)]
    Compare {
        /// Presets or scenario files.
        #[arg(required = true)]
        scenarios: Vec<String>,
        #[command(flatten)]
        common: CommonArgs,
        /// Draw the three paths over each scenario here (.svg or .png).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Write every result here (JSON).
        #[arg(long)]
        json: Option<PathBuf>,
        /// Interval of the results' `samples`, s: in (0, 5], and at most 1 000 000 samples.
        #[arg(long, default_value_t = 1.0)]
        sample_s: f64,
    },
    /// Check a result file against its scenario, independently of the planner.
    ///
    /// Exit status 0 only when every check holds, 1 when the result violates the scenario, 2
    /// when it could not be checked.
    #[command(after_help = EXIT_HELP_VERIFY)]
    Verify {
        /// Preset name or scenario file the result was planned for.
        scenario: String,
        /// Result file (the documented JSON format, from this tool or another).
        result: PathBuf,
    },
    /// Fly many seeded variants of a scene in parallel and report the statistics.
    #[command(after_help = EXIT_HELP_OTHER)]
    Montecarlo {
        /// Preset name or scenario file.
        scenario: String,
        /// Number of variants, at most 1 000 000.
        #[arg(long, default_value_t = 100)]
        runs: usize,
        /// Base seed (variant i uses seed + i).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Planning method.
        #[arg(long, default_value = "through-out")]
        method: Method,
        /// How moving threats move.
        #[arg(long, value_enum, default_value = "random")]
        threat_motion: ThreatMotionArg,
        /// Write the statistics and every run here (JSON).
        #[arg(long)]
        json: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Time the planner on every preset (and, with --scaling, on growing random scenes).
    #[command(after_help = EXIT_HELP_OTHER)]
    Bench {
        /// Runs per preset (the median is reported).
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Also sweep the number of threats and the mission length.
        #[arg(long)]
        scaling: bool,
        /// Monte Carlo variants of dynamic-1 to time on every core (0: none); the target
        /// is checked on their time scaled to 1000 runs.
        #[arg(long, default_value_t = 200)]
        montecarlo: usize,
        /// Also plan this many variants of static-1 and static-2 with the start heading
        /// turned by a hair (1e-5 rad apart), to see how far their time and cost spread.
        #[arg(long, default_value_t = 0)]
        spread: usize,
        /// Write the figures here (JSON).
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// List the built-in scenarios.
    #[command(after_help = EXIT_HELP_OTHER)]
    Scenarios,
    /// Work with scenario files.
    #[command(after_help = EXIT_HELP_OTHER)]
    Scenario {
        #[command(subcommand)]
        command: ScenarioCommand,
    },
}

#[derive(Debug, Subcommand)]
enum ScenarioCommand {
    /// Print a preset (or a file) as a scenario file.
    Show {
        /// Preset name or scenario file.
        scenario: String,
        /// Output format.
        #[arg(long, value_enum, default_value = "toml")]
        format: FormatArg,
    },
    /// Check a scenario file and print what it holds.
    Check {
        /// Preset name or scenario file.
        scenario: String,
    },
}

#[derive(Debug, Subcommand)]
enum ImportCommand {
    /// A geographic scenario from a GeoJSON file of restricted areas: Polygon and
    /// MultiPolygon features become polygon threats, Point features with `radius_m` circles,
    /// and with `axis_deg` and `span_deg` too, sectors. Prints the scenario (JSON) on stdout.
    Geojson {
        /// GeoJSON file (FeatureCollection, Feature or Geometry).
        file: PathBuf,
        /// Start position, `LAT,LON` in degrees.
        #[arg(long, value_name = "LAT,LON", value_parser = GeoPoint::parse, allow_hyphen_values = true)]
        start: GeoPoint,
        /// Centre of the arrival circle, `LAT,LON` in degrees.
        #[arg(long, value_name = "LAT,LON", value_parser = GeoPoint::parse, allow_hyphen_values = true)]
        goal: GeoPoint,
        /// Radius of the arrival circle, km.
        #[arg(long, default_value_t = 5.0)]
        goal_radius_km: f64,
        /// Start heading, degrees from east, counter-clockwise (the scenario's convention);
        /// default: towards the goal.
        #[arg(long, allow_hyphen_values = true)]
        heading_deg: Option<f64>,
        /// Start airspeed, km/h.
        #[arg(long, default_value_t = 125.0)]
        speed_kmh: f64,
        /// Airspeed range of the vehicle, `MIN,MAX` km/h.
        #[arg(long, value_name = "MIN,MAX", default_value = "100,150")]
        speed_range_kmh: String,
        /// Scenario name (default: the file's stem).
        #[arg(long)]
        name: Option<String>,
        /// Write the scenario here instead of stdout (.json).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Altitude reference of a `.plan` export where altitude is planned.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum AltitudeFrameArg {
    /// Above mean sea level (MAV_FRAME_GLOBAL).
    Amsl,
    /// Above the terrain under each waypoint (MAV_FRAME_GLOBAL_TERRAIN_ALT).
    Terrain,
}

impl From<AltitudeFrameArg> for AltitudeFrame {
    fn from(f: AltitudeFrameArg) -> Self {
        match f {
            AltitudeFrameArg::Amsl => AltitudeFrame::Amsl,
            AltitudeFrameArg::Terrain => AltitudeFrame::Terrain,
        }
    }
}

/// Autopilot of a `.plan` export.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FirmwareArg {
    /// PX4.
    Px4,
    /// ArduPilot (ArduPlane).
    Ardupilot,
}

/// How a `.plan` mission ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MissionEndArg {
    /// Loiter at the arrival point.
    Loiter,
    /// Land at the arrival point.
    Land,
    /// Fly back along the flown path and loiter over the start.
    Return,
}

impl From<MissionEndArg> for MissionEnd {
    fn from(m: MissionEndArg) -> Self {
        match m {
            MissionEndArg::Loiter => MissionEnd::Loiter,
            MissionEndArg::Land => MissionEnd::Land,
            MissionEndArg::Return => MissionEnd::Return,
        }
    }
}

impl From<FirmwareArg> for Firmware {
    fn from(f: FirmwareArg) -> Self {
        match f {
            FirmwareArg::Px4 => Firmware::Px4,
            FirmwareArg::Ardupilot => Firmware::Ardupilot,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    Toml,
    Json,
}

/// Runs the tool; errors are printed with their causes and give exit code 1.
pub fn main() -> ExitCode {
    // help, version and usage errors: clap's own exit status (0, or 2 for a usage error),
    // but a help text that cannot be written is an error like any other output
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            return match e.print() {
                Err(io) if io.kind() != std::io::ErrorKind::BrokenPipe => {
                    errln!("error: cannot write to standard output: {io}");
                    ExitCode::FAILURE
                }
                _ => ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(1)),
            };
        }
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            errln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Loads a scenario by preset name or path, recording file inputs.
fn load(name: &str, inputs: &mut Inputs) -> Result<Scenario> {
    let path = Path::new(name);
    if scenario::preset(name).is_none() && path.exists() {
        inputs.add(path);
    }
    scenario::resolve(name).with_context(|| format!("cannot load scenario `{name}`"))
}

fn motion_model(arg: ThreatMotionArg, s: &Scenario) -> (Option<MotionModel>, &'static str) {
    match arg {
        ThreatMotionArg::Constant => (Some(MotionModel::ConstantVelocity), "constant_velocity"),
        ThreatMotionArg::Random => (Some(uavplan::mission::montecarlo::random_motion(s)), "random_manoeuvre"),
    }
}

fn apply_overrides(mut s: Scenario, run: &CommonArgs) -> Result<Scenario> {
    if let Some(origin) = run.origin {
        // first: a geographic scenario is read anew in the new plane
        s = s.with_origin(origin).with_context(|| format!("cannot place the scenario at --origin {origin}"))?;
    }
    let mut p = s.planner;
    if let Some(w) = run.exposure_weight {
        anyhow::ensure!(w.is_finite() && w >= 0.0, "--exposure-weight: must be a finite number ≥ 0, got {w}");
        p = p.with_exposure_weight(w);
    }
    if let Some(t) = run.max_planning_time_s {
        // the same range as the file's planner.max_planning_time_s
        anyhow::ensure!(
            t.is_finite() && (0.001..=3600.0).contains(&t),
            "--max-planning-time-s: must be in [0.001, 3600], got {t}"
        );
        p = p.with_max_planning_time_s(t);
    }
    s = s.with_planner(p);
    Ok(s)
}

/// Checks `--sample-s` before planning `s`: within the range `verify` checks through, and at
/// most [`report::result::MAX_SAMPLES`] samples over the longest flight the loop allows.
fn check_sample_s(s: &Scenario, sample_s: f64) -> Result<()> {
    anyhow::ensure!(sample_s.is_finite() && sample_s > 0.0, "--sample-s: must be > 0, got {sample_s}");
    let longest_s = uavplan::sim::SimConfig::from_scenario(s, &PlanOptions::default()).max_mission_s;
    report::result::check_sample_interval(sample_s, longest_s)
        .with_context(|| format!("--sample-s {sample_s}: cannot sample `{}` so", s.name))
}

/// A planned result and the tool's own check of it.
struct Checked {
    result: PlanResult,
    /// The violations when the result fails the check (the checks `verify` runs).
    violations: Vec<uavplan::verify::Violation>,
    /// Why the result could not be checked, when it could not.
    unchecked: Option<String>,
}

impl Checked {
    /// A one-line account of the failure, when the result fails its check.
    fn failure(&self) -> Option<String> {
        let first = self.violations.first()?;
        Some(format!("{} violation(s) of the scenario, the first: {first}", self.violations.len()))
    }
}

/// Plans, builds the result file, and checks it with the library's checker before anything
/// reports success. The explanation's search for a way around shares the run's budget.
fn plan_result(s: &Scenario, method: Method, run: &CommonArgs, sample_s: f64) -> Result<Checked> {
    let (motion, motion_name) = motion_model(run.threat_motion, s);
    let options = PlanOptions { seed: run.seed, threat_motion: motion };
    let started = std::time::Instant::now();
    let plan = mission::plan(s, method, &options);
    // exactly, now that the flight is known (a baseline's path may be longer than the loop's
    // limit the first check assumed)
    let flight_s = plan.record.trajectory.end_time_s() - plan.record.trajectory.start_time_s();
    report::result::check_sample_interval(sample_s, flight_s).with_context(|| format!("--sample-s {sample_s}"))?;
    let m = metrics::evaluate(s, &plan.record);
    let why = explain::explain_until(s, &m, uavplan::planner::deadline(started, s));
    let mut result = PlanResult::new(s, &plan, why, motion_name, &ResultOptions { sample_s, seed: run.seed });
    let (violations, unchecked) = match uavplan::verify::check_plan(s, &result) {
        Ok(rep) => (rep.violations, None),
        Err(e) => (Vec::new(), Some(e.to_string())),
    };
    if let Some(first) = violations.first() {
        let n = violations.len();
        result.notes.push(format!(
            "the tool's own check of this result finds {n} violation(s) of the scenario, the first: {first}"
        ));
    }
    Ok(Checked { result, violations, unchecked })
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
    let mut out = format!(
        "{} ({}): FAILED the tool's own check of its result ({} violation(s) of the scenario)\n",
        c.result.scenario,
        c.result.method,
        c.violations.len()
    );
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

/// `MIN,MAX`.
fn parse_range(text: &str) -> Result<[f64; 2]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [a, b] = parts.as_slice() else { anyhow::bail!("expected MIN,MAX, got `{text}`") };
    let num = |s: &str| s.parse::<f64>().with_context(|| format!("`{s}` is not a number"));
    Ok([num(a)?, num(b)?])
}

/// Plots are drawn by extension; anything but `.svg` and `.png` is refused before planning.
fn check_plot_extension(path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg" | "png") => Ok(()),
        _ => anyhow::bail!("--plot {}: unsupported plot format; use a .svg or .png file", path.display()),
    }
}

/// Exit status of `verify` when the result violates the scenario.
const EXIT_VIOLATED: u8 = 1;
/// Exit status of `verify` when the result could not be checked (and of a usage error).
const EXIT_UNCHECKED: u8 = 2;
/// Exit status of `plan` and `compare` when a planned result fails the tool's own check.
const EXIT_CHECK_FAILED: u8 = 3;

/// `uavplan verify`: 0 when every check holds, [`EXIT_VIOLATED`] when one does not; an error
/// is "could not check".
fn verify_command(name: &str, result: &Path, inputs: &mut Inputs) -> Result<ExitCode> {
    let s = load(name, inputs)?;
    let r = report::result::read(result)?;
    // a geographic scenario planned with --origin is checked in the plane it was planned in
    let s = match &r.origin {
        Some(o) if o.source == "option" => s
            .with_origin(GeoPoint::new(o.lat_deg, o.lon_deg))
            .context("cannot place the scenario at the result's origin")?,
        _ => s,
    };
    let rep = uavplan::verify::check_plan(&s, &r)
        .with_context(|| format!("cannot check {} against `{name}`", result.display()))?;
    let m = &rep.measured;
    outln!(
        "{}: {} samples; arrived {}; length {:.2} km; exposure {:.3} km; max depth {:.3} km; speed {:.1}–{:.1} km/h; accel {:.2}..{:.2} m/s²; turn ≤ {:.0}% of the bank limit",
        result.display(),
        r.samples.len(),
        m.arrived,
        m.length_km,
        m.exposure_km,
        m.max_depth_km,
        m.speed_range_kmh.0,
        m.speed_range_kmh.1,
        m.accel_range_mps2.0,
        m.accel_range_mps2.1,
        100.0 * m.turn_ratio_max
    )?;
    if let Some(sep) = m.min_separation_km {
        outln!("  closest approach to a moving threat's edge: {sep:.3} km")?;
    }
    if rep.ok() {
        outln!("  all checks hold")?;
        Ok(ExitCode::SUCCESS)
    } else {
        for v in &rep.violations {
            outln!("  VIOLATION {v}")?;
        }
        outln!("  {} violation(s)", rep.violations.len())?;
        Ok(ExitCode::from(EXIT_VIOLATED))
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    let mut inputs = Inputs::default();
    match cli.command {
        Command::Plan {
            scenario,
            run,
            out,
            plot,
            html,
            sample_s,
            json,
            export: exports,
            waypoint_spacing_km,
            altitude_m,
            home_altitude_m,
            firmware,
            mission_end,
            altitude_frame,
        } => {
            let s = apply_overrides(load(&scenario, &mut inputs)?, &run.common)?;
            check_sample_s(&s, sample_s)?;
            // every check that can fail without planning comes first, so that a bad output
            // argument costs nothing and leaves nothing behind
            for p in out.iter().chain(plot.iter()).chain(html.iter()).chain(exports.iter()) {
                inputs.check(p)?;
            }
            if let Some(p) = &plot {
                check_plot_extension(p)?;
            }
            let export_options = ExportOptions {
                waypoint_spacing_km,
                altitude_m,
                home_altitude_m,
                firmware: firmware.into(),
                mission_end: mission_end.into(),
                altitude_frame: altitude_frame.into(),
            };
            let formats = exports
                .iter()
                .map(|p| {
                    ExportFormat::from_path(p).ok_or_else(|| {
                        anyhow::anyhow!(
                            "--export {}: unknown format; use a .geojson, .kml, .plan or .csv file",
                            p.display()
                        )
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            // checked before planning, like every other argument
            export_options.check()?;
            if formats.contains(&ExportFormat::QgcPlan) {
                export_options.check_plan_for(&s)?;
            }
            check_distinct(
                &out.iter()
                    .chain(plot.iter())
                    .chain(html.iter())
                    .chain(exports.iter())
                    .map(PathBuf::as_path)
                    .collect::<Vec<_>>(),
            )?;
            let checked = plan_result(&s, run.method, &run.common, sample_s)?;
            let failure = checked.failure();
            let result = &checked.result;
            let text = serde_json::to_string_pretty(result).context("cannot encode the result")?;
            // all outputs are complete in temporary files before any is renamed into place
            let mut staged = Vec::new();
            if let Some(path) = &plot {
                staged.push(Staged::with(&inputs, path, |tmp| {
                    report::plot(&s, result, tmp).with_context(|| format!("cannot draw {}", path.display()))
                })?);
            }
            if let Some(path) = &out {
                staged.push(Staged::bytes(&inputs, path, text.as_bytes())?);
            }
            if let Some(path) = &html {
                staged.push(Staged::bytes(&inputs, path, report::html::html(&s, result).as_bytes())?);
            }
            let mut export_notes = Vec::new();
            let mut export_warnings = Vec::new();
            // a mission that fails its check is not exported for flight; the result, plot and
            // view are still written, to show what went wrong
            let exported: &[PathBuf] = if failure.is_some() { &[] } else { &exports };
            for (path, format) in exported.iter().zip(&formats) {
                let e = export::export(&s, result, *format, &export_options)
                    .with_context(|| format!("cannot export {}", path.display()))?;
                staged.push(Staged::bytes(&inputs, path, e.text.as_bytes())?);
                for n in e.notes {
                    if !export_notes.contains(&n) {
                        export_notes.push(n);
                    }
                }
                for n in e.warnings {
                    if !export_warnings.contains(&n) {
                        export_warnings.push(n);
                    }
                }
            }
            for output in staged {
                output.commit()?;
            }
            if json {
                outln!("{text}")?;
                // stdout holds the JSON: what the crew must know goes to stderr
                for n in &export_warnings {
                    errln!("export WARNING: {n}");
                }
            } else {
                out!("{}", checked_summary(&checked))?;
                if let Some(p) = &out {
                    outln!("  result:        {}", p.display())?;
                }
                if let Some(p) = &plot {
                    outln!("  plot:          {}", p.display())?;
                }
                if let Some(p) = &html {
                    outln!("  view:          {}", p.display())?;
                }
                for (p, f) in exported.iter().zip(&formats) {
                    outln!("  export:        {} ({})", p.display(), f.name())?;
                }
                if failure.is_some() && !exports.is_empty() {
                    outln!("  export:        none written: the result fails its check")?;
                }
                for n in &export_notes {
                    outln!("  export note:   {n}")?;
                }
                for n in &export_warnings {
                    outln!("  export WARNING: {n}")?;
                }
            }
            if let Some(why) = &checked.unchecked {
                errln!("warning: the result could not be checked: {why}");
            }
            if let Some(f) = failure {
                errln!("error: the planned result fails the tool's own check: {f}");
                return Ok(ExitCode::from(EXIT_CHECK_FAILED));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Compare { scenarios, common, plot, json, sample_s } => {
            let mut loaded = Vec::with_capacity(scenarios.len());
            for name in &scenarios {
                let s = apply_overrides(load(name, &mut inputs)?, &common)?;
                check_sample_s(&s, sample_s)?;
                loaded.push(s);
            }
            for p in json.iter().chain(plot.iter()) {
                inputs.check(p)?;
            }
            let mut comparisons = Vec::with_capacity(loaded.len());
            let mut failures = 0;
            for s in &loaded {
                let checked =
                    Method::ALL.iter().map(|m| plan_result(s, *m, &common, sample_s)).collect::<Result<Vec<_>>>()?;
                let failed: Vec<Option<String>> = checked.iter().map(Checked::failure).collect();
                failures += failed.iter().flatten().count();
                for c in checked.iter().filter_map(|c| c.unchecked.as_ref().map(|w| (c.result.method.as_str(), w))) {
                    errln!("warning: the {} result could not be checked: {}", c.0, c.1);
                }
                let c =
                    Comparison { scenario: s.name.clone(), results: checked.into_iter().map(|c| c.result).collect() };
                out!("{}", compare::table_checked(&c, &failed))?;
                comparisons.push(c);
            }
            if let Some(path) = &json {
                let file =
                    CompareFile { format_version: compare::COMPARE_FORMAT_VERSION, comparisons: comparisons.clone() };
                let text = serde_json::to_string_pretty(&file).context("cannot encode the results")?;
                write_atomic(&inputs, path, text.as_bytes())?;
                outln!("results: {}", path.display())?;
            }
            if let Some(path) = &plot {
                let scenes: Vec<(&Scenario, &[PlanResult])> =
                    loaded.iter().zip(&comparisons).map(|(s, c)| (s, c.results.as_slice())).collect();
                write_atomic_with(&inputs, path, |tmp| {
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
        Command::Verify { scenario: name, result } => {
            // 1 means "the result violates the scenario": anything that stops the check,
            // down to a report that cannot be written, is 2, "could not check"
            Ok(verify_command(&name, &result, &mut inputs).unwrap_or_else(|e| {
                errln!("error: {e:#}");
                ExitCode::from(EXIT_UNCHECKED)
            }))
        }
        Command::Montecarlo { scenario: name, runs, seed, method, threat_motion, json, quiet } => {
            use uavplan::mission::montecarlo::MAX_RUNS;
            anyhow::ensure!((1..=MAX_RUNS).contains(&runs), "--runs: must be in [1, {MAX_RUNS}], got {runs}");
            let s = load(&name, &mut inputs)?;
            if let Some(p) = &json {
                inputs.check(p)?;
            }
            let (motion, motion_name) = motion_model(threat_motion, &s);
            let cfg = uavplan::mission::montecarlo::McConfig {
                runs,
                seed,
                method,
                threat_motion: motion.unwrap_or(MotionModel::ConstantVelocity),
            };
            let bar = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(runs as u64) };
            bar.set_style(
                indicatif::ProgressStyle::with_template("{spinner} {bar:40} {pos}/{len} runs, {per_sec}, eta {eta}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            let text = montecarlo::run(&s, &cfg, motion_name, json.as_deref(), &inputs, &bar)?;
            out!("{text}")?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench { runs, scaling, montecarlo, spread, json } => {
            // each count is a loop of whole plans: far above any useful figure, far below an
            // allocation that overflows
            const MAX_BENCH_RUNS: usize = 10_000;
            anyhow::ensure!(
                (1..=MAX_BENCH_RUNS).contains(&runs),
                "--runs: must be in [1, {MAX_BENCH_RUNS}], got {runs}"
            );
            anyhow::ensure!(spread <= MAX_BENCH_RUNS, "--spread: must be at most {MAX_BENCH_RUNS}, got {spread}");
            let max_mc = uavplan::mission::montecarlo::MAX_RUNS;
            anyhow::ensure!(montecarlo <= max_mc, "--montecarlo: must be at most {max_mc}, got {montecarlo}");
            if let Some(p) = &json {
                inputs.check(p)?;
            }
            let rows = uavplan::bench::presets(runs).context("a preset failed to load")?;
            outln!(
                "{:<13} {:>8} {:>10} {:>9} {:>8} {:>11} {:>11} {:>10} {:>8}",
                "scenario",
                "paper s",
                "here ms",
                "speedup",
                "horizons",
                "horizon ms",
                "horizon max",
                "evals/h",
                "peak MB"
            )?;
            for r in &rows {
                outln!(
                    "{:<13} {:>8} {:>10.1} {:>9} {:>8} {:>11.3} {:>11.3} {:>10.1} {:>8}",
                    r.scenario,
                    r.paper_s.map_or("-".into(), |p| format!("{p:.3}")),
                    r.median_ms,
                    r.speedup.map_or("-".into(), |x| format!("{x:.0}x")),
                    r.horizons,
                    r.horizon_median_ms,
                    r.horizon_max_ms,
                    r.evaluations_per_horizon,
                    r.peak_mb.map_or("-".into(), |m| format!("{m:.1}"))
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
                outln!(
                    "  {:<40} {:>9.2} {:<2} (limit {} {}) {}",
                    t.name,
                    t.measured,
                    t.unit,
                    t.limit,
                    t.unit,
                    if t.met { "met" } else { "MISSED" }
                )?;
            }
            if let Some(p) = &json {
                let doc = serde_json::json!({"presets": rows, "scaling": sweeps, "spread": spreads, "runs": runs, "montecarlo": mc, "targets": targets});
                write_atomic(&inputs, p, serde_json::to_string_pretty(&doc).context("cannot encode JSON")?.as_bytes())?;
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Import { command } => match command {
            ImportCommand::Geojson {
                file,
                start,
                goal,
                goal_radius_km,
                heading_deg,
                speed_kmh,
                speed_range_kmh,
                name,
                out,
            } => {
                inputs.add(&file);
                if let Some(p) = &out {
                    inputs.check(p)?;
                }
                let speed_range_kmh = parse_range(&speed_range_kmh).context("--speed-range-kmh")?;
                let text = scenario::read_text(&file).with_context(|| format!("cannot read {}", file.display()))?;
                let stem = file.file_stem().map_or_else(|| "imported".into(), |s| s.to_string_lossy().into_owned());
                let settings = scenario::ImportSettings {
                    name: name.unwrap_or(stem),
                    description: Some(format!(
                        "imported from {}",
                        file.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned())
                    )),
                    start,
                    goal,
                    goal_radius_km,
                    heading_deg,
                    speed_kmh,
                    speed_range_kmh,
                };
                let doc = scenario::geojson_scenario(&text, &settings)
                    .with_context(|| format!("cannot import {}", file.display()))?;
                match &out {
                    Some(p) => {
                        write_atomic(&inputs, p, format!("{doc}\n").as_bytes())?;
                        errln!("scenario: {}", p.display());
                    }
                    None => outln!("{doc}")?,
                }
                Ok(ExitCode::SUCCESS)
            }
        },
        Command::Scenarios => {
            for p in scenario::PRESETS {
                let s = p.load().with_context(|| format!("preset {} is broken", p.name))?;
                outln!("{:<12} {}", p.name, s.description.unwrap_or_default())?;
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Scenario { command } => match command {
            ScenarioCommand::Show { scenario: name, format } => {
                if let (Some(p), FormatArg::Toml) = (scenario::preset(&name), format) {
                    out!("{}", p.source)?;
                    return Ok(ExitCode::SUCCESS);
                }
                let s = load(&name, &mut inputs)?;
                // a geographic scenario is shown as written, not as its projection
                match (format, s.source_document()) {
                    (FormatArg::Toml, Some(doc)) => {
                        out!("{}", toml::to_string_pretty(doc).context("cannot encode TOML")?)?
                    }
                    (FormatArg::Json, Some(doc)) => {
                        outln!("{}", serde_json::to_string_pretty(doc).context("cannot encode JSON")?)?
                    }
                    (FormatArg::Toml, None) => {
                        out!("{}", toml::to_string_pretty(s.file()).context("cannot encode TOML")?)?
                    }
                    (FormatArg::Json, None) => {
                        outln!("{}", serde_json::to_string_pretty(s.file()).context("cannot encode JSON")?)?
                    }
                }
                Ok(ExitCode::SUCCESS)
            }
            ScenarioCommand::Check { scenario: name } => {
                let s = load(&name, &mut inputs)?;
                let field = s.static_field();
                outln!(
                    "{}: valid; {} static and {} moving threats; start ({:.1}, {:.1}) km, goal ({:.1}, {:.1}) km r {:.1} km",
                    s.name,
                    field.len(),
                    s.moving_threats().len(),
                    s.start.position_m.x / 1e3,
                    s.start.position_m.y / 1e3,
                    s.goal.center_m.x / 1e3,
                    s.goal.center_m.y / 1e3,
                    s.goal.radius_m / 1e3
                )?;
                let inside: Vec<usize> = (0..field.len())
                    .filter(|&k| field.shape(k).contains(s.start.position_m))
                    .map(|k| field.id(k))
                    .collect();
                if !inside.is_empty() {
                    outln!(
                        "  the start lies inside threats {inside:?}: allowed; the planner leaves by the cheapest way"
                    )?;
                }
                if s.goal.contains(s.start.position_m) {
                    outln!("  the start lies inside the arrival circle: the mission is complete before it starts")?;
                }
                if let Some(ids) = explain::goal_cover(&s, &field) {
                    outln!("  the arrival circle is covered by threats {ids:?}: every way in crosses a threat")?;
                }
                Ok(ExitCode::SUCCESS)
            }
        },
    }
}
