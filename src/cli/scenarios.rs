//! `uavplan scenarios`, `uavplan scenario show|check` and `uavplan import geojson`: the
//! presets, scenario files, and scenarios made from other files.

use super::args::{FormatArg, ImportCommand, ScenarioCommand};
use super::load;
use super::output::{Inputs, write_atomic};
use anyhow::{Context, Result};
use std::process::ExitCode;
use uavplan::report::explain;
use uavplan::scenario;

/// `MIN,MAX`.
fn parse_range(text: &str) -> Result<[f64; 2]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [a, b] = parts.as_slice() else { anyhow::bail!("expected MIN,MAX, got `{text}`") };
    let num = |s: &str| s.parse::<f64>().with_context(|| format!("`{s}` is not a number"));
    Ok([num(a)?, num(b)?])
}

/// `uavplan scenarios`.
pub(crate) fn list() -> Result<ExitCode> {
    for p in scenario::PRESETS {
        let s = p.load().with_context(|| format!("preset {} is broken", p.name))?;
        outln!("{:<12} {}", p.name, s.description.unwrap_or_default())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `uavplan scenario show|check`.
pub(crate) fn scenario(command: ScenarioCommand, inputs: &mut Inputs) -> Result<ExitCode> {
    match command {
        ScenarioCommand::Show { scenario: name, format } => {
            if let (Some(p), FormatArg::Toml) = (scenario::preset(&name), format) {
                out!("{}", p.source)?;
                return Ok(ExitCode::SUCCESS);
            }
            let s = load(&name, inputs)?;
            // a geographic scenario is shown as written, not as its projection
            match (format, s.source_document()) {
                (FormatArg::Toml, Some(doc)) => out!("{}", toml::to_string_pretty(doc).context("cannot encode TOML")?)?,
                (FormatArg::Json, Some(doc)) => {
                    outln!("{}", serde_json::to_string_pretty(doc).context("cannot encode JSON")?)?
                }
                (FormatArg::Toml, None) => out!("{}", toml::to_string_pretty(s.file()).context("cannot encode TOML")?)?,
                (FormatArg::Json, None) => {
                    outln!("{}", serde_json::to_string_pretty(s.file()).context("cannot encode JSON")?)?
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        ScenarioCommand::Check { scenario: name } => {
            let s = load(&name, inputs)?;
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
                outln!("  the start lies inside threats {inside:?}: allowed; the planner leaves by the cheapest way")?;
            }
            if s.goal.contains(s.start.position_m) {
                outln!("  the start lies inside the arrival circle: the mission is complete before it starts")?;
            }
            if let Some(ids) = explain::goal_cover(&s, &field) {
                outln!("  the arrival circle is covered by threats {ids:?}: every way in crosses a threat")?;
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// `uavplan import geojson`.
pub(crate) fn import(command: ImportCommand, inputs: &mut Inputs) -> Result<ExitCode> {
    match command {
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
                    write_atomic(inputs, p, format!("{doc}\n").as_bytes())?;
                    errln!("scenario: {}", p.display());
                }
                None => outln!("{doc}")?,
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
