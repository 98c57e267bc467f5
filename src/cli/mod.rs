//! Command-line interface: parse, load and validate, call the library, write outputs.

mod output;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use output::{Inputs, Staged, check_distinct};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use uavplan::planner::{self, Method, PlanOptions};
use uavplan::report::{self, PlanResult, ResultOptions, explain, summary};
use uavplan::scenario::{self, Scenario};
use uavplan::sim::metrics;
use uavplan::threat::MotionModel;

/// Threat-aware path planning for fixed-wing UAVs.
#[derive(Debug, Parser)]
#[command(name = "uavplan", version, about, long_about = None)]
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
    /// Planning method.
    #[arg(long, default_value = "through-out")]
    method: Method,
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
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan a mission and report the flown path.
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
        /// Interval of the result's `samples`, s.
        #[arg(long, default_value_t = 1.0)]
        sample_s: f64,
        /// Print the result JSON on stdout instead of the summary.
        #[arg(long)]
        json: bool,
    },
    /// Check a result file against its scenario, independently of the planner.
    ///
    /// Exit status 0 only when every check holds.
    Verify {
        /// Preset name or scenario file the result was planned for.
        scenario: String,
        /// Result file (the documented JSON format, from this tool or another).
        result: PathBuf,
    },
    /// List the built-in scenarios.
    Scenarios,
    /// Work with scenario files.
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    Toml,
    Json,
}

/// Runs the tool; errors are printed with their causes and give exit code 1.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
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
        ThreatMotionArg::Random => {
            let m = match s.threat_motion {
                m @ MotionModel::RandomManoeuvre { .. } => m,
                MotionModel::ConstantVelocity => MotionModel::RandomManoeuvre {
                    speed_max_mps: 50.0 / 3.6,
                    accel_max_mps2: 1.0,
                    turn_rate_max_radps: 0.2,
                    command_hold_s: 10.0,
                },
            };
            (Some(m), "random_manoeuvre")
        }
    }
}

fn apply_overrides(mut s: Scenario, run: &RunArgs) -> Result<Scenario> {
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

/// Plans and builds the result file.
fn plan_result(s: &Scenario, run: &RunArgs, sample_s: f64) -> PlanResult {
    let (motion, motion_name) = motion_model(run.threat_motion, s);
    let options = PlanOptions { seed: run.seed, threat_motion: motion };
    let plan = planner::plan(s, run.method, &options);
    let m = metrics::evaluate(s, &plan.record);
    let why = explain::explain(s, &m);
    PlanResult::new(s, &plan, why, motion_name, &ResultOptions { sample_s, seed: run.seed })
}

/// Plots are drawn by extension; anything but `.svg` and `.png` is refused before planning.
fn check_plot_extension(path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg" | "png") => Ok(()),
        _ => anyhow::bail!("--plot {}: unsupported plot format; use a .svg or .png file", path.display()),
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    let mut inputs = Inputs::default();
    match cli.command {
        Command::Plan { scenario, run, out, plot, sample_s, json } => {
            anyhow::ensure!(sample_s.is_finite() && sample_s > 0.0, "--sample-s: must be > 0, got {sample_s}");
            let s = apply_overrides(load(&scenario, &mut inputs)?, &run)?;
            // every check that can fail without planning comes first, so that a bad output
            // argument costs nothing and leaves nothing behind
            for p in out.iter().chain(plot.iter()) {
                inputs.check(p)?;
            }
            if let Some(p) = &plot {
                check_plot_extension(p)?;
            }
            check_distinct(&out.iter().chain(plot.iter()).map(PathBuf::as_path).collect::<Vec<_>>())?;
            let result = plan_result(&s, &run, sample_s);
            let text = serde_json::to_string_pretty(&result).context("cannot encode the result")?;
            // all outputs are complete in temporary files before any is renamed into place
            let mut staged = Vec::new();
            if let Some(path) = &plot {
                staged.push(Staged::with(&inputs, path, |tmp| {
                    report::plot(&s, &result, tmp).with_context(|| format!("cannot draw {}", path.display()))
                })?);
            }
            if let Some(path) = &out {
                staged.push(Staged::bytes(&inputs, path, text.as_bytes())?);
            }
            for output in staged {
                output.commit()?;
            }
            if json {
                println!("{text}");
            } else {
                print!("{}", summary::summary(&result));
                if let Some(p) = &out {
                    println!("  result:        {}", p.display());
                }
                if let Some(p) = &plot {
                    println!("  plot:          {}", p.display());
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Verify { scenario: name, result } => {
            let s = load(&name, &mut inputs)?;
            let text = std::fs::read_to_string(&result).with_context(|| format!("cannot read {}", result.display()))?;
            let r: PlanResult = serde_json::from_str(&text)
                .with_context(|| format!("{} is not a result file in the documented format", result.display()))?;
            let rep = uavplan::verify::verify(s.file(), &r);
            let m = &rep.measured;
            println!(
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
            );
            if let Some(sep) = m.min_separation_km {
                println!("  closest approach to a moving threat's edge: {sep:.3} km");
            }
            if rep.ok() {
                println!("  all checks hold");
                Ok(ExitCode::SUCCESS)
            } else {
                for v in &rep.violations {
                    println!("  VIOLATION {v}");
                }
                println!("  {} violation(s)", rep.violations.len());
                Ok(ExitCode::FAILURE)
            }
        }
        Command::Scenarios => {
            for p in scenario::PRESETS {
                let s = p.load().with_context(|| format!("preset {} is broken", p.name))?;
                println!("{:<12} {}", p.name, s.description.unwrap_or_default());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Scenario { command } => match command {
            ScenarioCommand::Show { scenario: name, format } => {
                if let (Some(p), FormatArg::Toml) = (scenario::preset(&name), format) {
                    print!("{}", p.source);
                    return Ok(ExitCode::SUCCESS);
                }
                let s = load(&name, &mut inputs)?;
                match format {
                    FormatArg::Toml => print!("{}", toml::to_string_pretty(s.file()).context("cannot encode TOML")?),
                    FormatArg::Json => {
                        println!("{}", serde_json::to_string_pretty(s.file()).context("cannot encode JSON")?)
                    }
                }
                Ok(ExitCode::SUCCESS)
            }
            ScenarioCommand::Check { scenario: name } => {
                let s = load(&name, &mut inputs)?;
                let field = s.static_field();
                println!(
                    "{}: valid; {} static and {} moving threats; start ({:.1}, {:.1}) km, goal ({:.1}, {:.1}) km r {:.1} km",
                    s.name,
                    field.len(),
                    s.moving_threats().len(),
                    s.start.position_m.x / 1e3,
                    s.start.position_m.y / 1e3,
                    s.goal.center_m.x / 1e3,
                    s.goal.center_m.y / 1e3,
                    s.goal.radius_m / 1e3
                );
                let inside: Vec<usize> = (0..field.len())
                    .filter(|&k| field.shape(k).contains(s.start.position_m))
                    .map(|k| field.id(k))
                    .collect();
                if !inside.is_empty() {
                    println!(
                        "  the start lies inside threats {inside:?}: allowed; the planner leaves by the cheapest way"
                    );
                }
                if s.goal.contains(s.start.position_m) {
                    println!("  the start lies inside the arrival circle: the mission is complete before it starts");
                }
                if let Some(ids) = explain::goal_cover(&s, &field) {
                    println!("  the arrival circle is covered by threats {ids:?}: every way in crosses a threat");
                }
                Ok(ExitCode::SUCCESS)
            }
        },
    }
}
