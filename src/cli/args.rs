//! The command line as clap reads it: every subcommand's arguments, with the help texts
//! `uavplan --help` prints.

use super::{EXIT_HELP, EXIT_HELP_MERGE, EXIT_HELP_OTHER, EXIT_HELP_PLAN, EXIT_HELP_VERIFY};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use uavplan::geo::GeoPoint;
use uavplan::mission::montecarlo::Shard;
use uavplan::planner::Method;
use uavplan::report::export::{AltitudeFrame, Firmware, MissionEnd};
use uavplan::threat::MotionKind;

/// Threat-aware path planning for fixed-wing UAVs.
#[derive(Debug, Parser)]
#[command(name = "uavplan", version, about, long_about = None, after_help = EXIT_HELP)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

/// How moving threats move in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum ThreatMotionArg {
    /// Straight lines at their initial velocity.
    Constant,
    /// Seeded random manoeuvres within the scenario's `threat_motion` bounds (the paper's
    /// model when the scenario gives none).
    Random,
}

#[derive(Debug, clap::Args)]
pub(crate) struct RunArgs {
    /// Planning method: through-out, cross-gaps or detour.
    #[arg(long, default_value = "through-out")]
    pub(crate) method: Method,
    #[command(flatten)]
    pub(crate) common: CommonArgs,
}

/// Options of a run shared by every method.
#[derive(Debug, clap::Args)]
pub(crate) struct CommonArgs {
    /// Seed of the random threat manoeuvres.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// How moving threats move.
    #[arg(long, value_enum, default_value = "constant")]
    pub(crate) threat_motion: ThreatMotionArg,
    /// Override the scenario's exposure weight λ.
    #[arg(long)]
    pub(crate) exposure_weight: Option<f64>,
    /// Override the scenario's planning-time budget, s.
    #[arg(long)]
    pub(crate) max_planning_time_s: Option<f64>,
    /// Geographic origin of the plane, `LAT,LON` in degrees: where (0, 0) km lies. Overrides
    /// the scenario's `origin` (a geographic scenario is projected anew there).
    #[arg(long, value_name = "LAT,LON", value_parser = GeoPoint::parse, allow_hyphen_values = true)]
    pub(crate) origin: Option<GeoPoint>,
}

#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Plan a mission and report the flown path.
    #[command(after_help = EXIT_HELP_PLAN)]
    Plan(PlanArgs),
    /// Make a scenario from other files.
    #[command(after_help = EXIT_HELP_OTHER)]
    Import {
        #[command(subcommand)]
        command: ImportCommand,
    },
    /// Plan missions with every method (through-out, cross-gaps, detour) and compare them.
    #[command(after_help = EXIT_HELP_PLAN)]
    Compare(CompareArgs),
    /// Check a result file against its scenario, independently of the planner.
    ///
    /// Exit status 0 only when every check holds, 1 when the result violates the scenario, 2
    /// when it could not be checked.
    #[command(after_help = EXIT_HELP_VERIFY)]
    Verify(VerifyArgs),
    /// Fly many seeded variants of a scene in parallel and report the statistics.
    #[command(after_help = EXIT_HELP_OTHER)]
    Montecarlo(MontecarloArgs),
    /// Merge the files of a sharded Monte Carlo batch (`montecarlo --shard I/N --json`) into
    /// the file of the whole batch.
    #[command(after_help = EXIT_HELP_MERGE)]
    Merge(MergeArgs),
    /// Time the planner on every preset (and, with --scaling, on growing random scenes).
    #[command(after_help = EXIT_HELP_OTHER)]
    Bench(BenchArgs),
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

/// Arguments of `uavplan plan`.
#[derive(Debug, clap::Args)]
pub(crate) struct PlanArgs {
    /// Preset name (see `uavplan scenarios`) or scenario file (.json or .toml).
    pub(crate) scenario: String,
    #[command(flatten)]
    pub(crate) run: RunArgs,
    /// Write the result (JSON) here.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Draw the result here (.svg or .png).
    #[arg(long)]
    pub(crate) plot: Option<PathBuf>,
    /// Write a self-contained animated view here (.html).
    #[arg(long)]
    pub(crate) html: Option<PathBuf>,
    /// Interval of the result's `samples`, s: in (0, 5] (the most `verify` checks
    /// through), and at most 1 000 000 samples over the mission-time limit.
    #[arg(long, default_value_t = 1.0)]
    pub(crate) sample_s: f64,
    /// Print the result JSON on stdout instead of the summary.
    #[arg(long)]
    pub(crate) json: bool,
    /// Export the mission here, by extension: .geojson, .kml, .plan (QGroundControl) or
    /// .csv; may be repeated.
    #[arg(long, value_name = "PATH")]
    pub(crate) export: Vec<PathBuf>,
    /// Longest distance flown between the waypoints of a .plan export, km; legs are
    /// made shorter where they must be to stay within 10 m of the flown path and clear of
    /// what it clears.
    #[arg(long, default_value_t = 1.0)]
    pub(crate) waypoint_spacing_km: f64,
    /// Flight altitude above home (the start) in .plan and .kml exports of a scenario
    /// planned in the plane, m: the .plan writes it relative to home, the .kml as an
    /// absolute altitude (home altitude plus this, above mean sea level), so both put the
    /// path at the same height. Where altitude is planned (terrain, threats with floors or
    /// ceilings, radars) the exports carry the planned altitudes instead.
    #[arg(long, default_value_t = 100.0)]
    pub(crate) altitude_m: f64,
    /// Altitude of the home position (the start) above mean sea level in .plan and
    /// .kml exports, m (with terrain, home is on the DEM's ground instead).
    #[arg(long, default_value_t = 0.0)]
    pub(crate) home_altitude_m: f64,
    /// Altitude reference of a .plan's waypoints where altitude is planned: amsl (above
    /// mean sea level, MAV_FRAME_GLOBAL) or terrain (above the DEM's ground under each
    /// waypoint, MAV_FRAME_GLOBAL_TERRAIN_ALT; needs terrain in the scenario).
    #[arg(long, value_enum, default_value = "amsl")]
    pub(crate) altitude_frame: AltitudeFrameArg,
    /// Autopilot a .plan export is for (its `firmwareType`).
    #[arg(long, value_enum, default_value = "px4")]
    pub(crate) firmware: FirmwareArg,
    /// How a .plan mission ends at the arrival point: loiter there (MAV_CMD_NAV_LOITER_UNLIM),
    /// land there, or return along the flown path and loiter over the start.
    #[arg(long, value_enum, default_value = "loiter")]
    pub(crate) mission_end: MissionEndArg,
}

/// Arguments of `uavplan compare`.
#[derive(Debug, clap::Args)]
pub(crate) struct CompareArgs {
    /// Presets or scenario files.
    #[arg(required = true)]
    pub(crate) scenarios: Vec<String>,
    #[command(flatten)]
    pub(crate) common: CommonArgs,
    /// Draw the three paths over each scenario here (.svg or .png).
    #[arg(long)]
    pub(crate) plot: Option<PathBuf>,
    /// Write every result here (JSON).
    #[arg(long)]
    pub(crate) json: Option<PathBuf>,
    /// Interval of the results' `samples`, s: in (0, 5], and at most 1 000 000 samples.
    #[arg(long, default_value_t = 1.0)]
    pub(crate) sample_s: f64,
}

/// Arguments of `uavplan verify`.
#[derive(Debug, clap::Args)]
pub(crate) struct VerifyArgs {
    /// Preset name or scenario file the result was planned for.
    pub(crate) scenario: String,
    /// Result file (the documented JSON format, from this tool or another).
    pub(crate) result: PathBuf,
}

/// Arguments of `uavplan montecarlo`.
#[derive(Debug, clap::Args)]
pub(crate) struct MontecarloArgs {
    /// Preset name or scenario file.
    pub(crate) scenario: String,
    /// Number of variants, at most 1 000 000.
    #[arg(long, default_value_t = 100)]
    pub(crate) runs: usize,
    /// Base seed (variant i uses seed + i).
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Planning method.
    #[arg(long, default_value = "through-out")]
    pub(crate) method: Method,
    /// How moving threats move.
    #[arg(long, value_enum, default_value = "random")]
    pub(crate) threat_motion: ThreatMotionArg,
    /// Run only the I-th of N contiguous slices of the variants (1-based: 1/4 is the first
    /// quarter); variant i keeps seed + i, so `uavplan merge` of the N files gives the file
    /// of the whole batch.
    #[arg(long, value_name = "I/N")]
    pub(crate) shard: Option<Shard>,
    /// Write the statistics and every run here (JSON).
    #[arg(long)]
    pub(crate) json: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// Arguments of `uavplan merge`.
#[derive(Debug, clap::Args)]
pub(crate) struct MergeArgs {
    /// The files of every shard of one batch (`montecarlo … --shard I/N --json`), in any
    /// order.
    #[arg(required = true)]
    pub(crate) parts: Vec<PathBuf>,
    /// Write the file of the whole batch here (JSON).
    #[arg(long)]
    pub(crate) json: Option<PathBuf>,
}

/// Arguments of `uavplan bench`.
#[derive(Debug, clap::Args)]
pub(crate) struct BenchArgs {
    /// Runs per preset (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub(crate) runs: usize,
    /// Also sweep the number of threats and the mission length.
    #[arg(long)]
    pub(crate) scaling: bool,
    /// Monte Carlo variants of dynamic-1 to time on every core (0: none); the target
    /// is checked on their time scaled to 1000 runs.
    #[arg(long, default_value_t = 200)]
    pub(crate) montecarlo: usize,
    /// Also plan this many variants of static-1 and static-2 with the start heading
    /// turned by a hair (1e-5 rad apart), to see how far their time and cost spread.
    #[arg(long, default_value_t = 0)]
    pub(crate) spread: usize,
    /// Write the figures here (JSON).
    #[arg(long)]
    pub(crate) json: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub(crate) enum ScenarioCommand {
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
pub(crate) enum ImportCommand {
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
pub(crate) enum AltitudeFrameArg {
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
pub(crate) enum FirmwareArg {
    /// PX4.
    Px4,
    /// ArduPilot (ArduPlane).
    Ardupilot,
}

/// How a `.plan` mission ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum MissionEndArg {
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
pub(crate) enum FormatArg {
    Toml,
    Json,
}

impl From<ThreatMotionArg> for MotionKind {
    fn from(m: ThreatMotionArg) -> Self {
        match m {
            ThreatMotionArg::Constant => MotionKind::ConstantVelocity,
            ThreatMotionArg::Random => MotionKind::RandomManoeuvre,
        }
    }
}
