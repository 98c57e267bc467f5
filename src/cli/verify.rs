//! `uavplan verify`: check a result file against its scenario with the library's checker;
//! 0 when every check holds, 1 when the result violates the scenario, 2 when it could not be
//! checked.

use super::args::VerifyArgs;
use super::output::Inputs;
use super::{EXIT_UNCHECKED, EXIT_VIOLATED, load};
use anyhow::{Context, Result};
use std::path::Path;
use std::process::ExitCode;
use uavplan::mission::{self, MissionError};
use uavplan::report;

/// `uavplan verify`: anything that stops the check, down to a report that cannot be
/// written, is [`EXIT_UNCHECKED`], "could not check".
pub(crate) fn verify(a: &VerifyArgs, inputs: &mut Inputs) -> ExitCode {
    check(&a.scenario, &a.result, inputs).unwrap_or_else(|e| {
        errln!("error: {e:#}");
        ExitCode::from(EXIT_UNCHECKED)
    })
}

/// `uavplan verify`: 0 when every check holds, [`EXIT_VIOLATED`] when one does not; an error
/// is "could not check".
fn check(name: &str, result: &Path, inputs: &mut Inputs) -> Result<ExitCode> {
    let s = load(name, inputs)?;
    let r = report::result::read(result)?;
    // a geographic scenario planned with --origin is checked in the plane it was planned in
    let rep = match mission::verify(&s, &r) {
        Err(MissionError::Origin(e)) => {
            return Err(anyhow::Error::new(e).context("cannot place the scenario at the result's origin"));
        }
        other => other.with_context(|| format!("cannot check {} against `{name}`", result.display()))?,
    };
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
    if let Some(v) = &m.vertical {
        let clearance = v.min_clearance_m.map_or_else(
            || "the ground is unknown (no terrain)".to_string(),
            |c| format!("least height above the ground {c:.1} m"),
        );
        outln!("  altitude: {clearance}; climb {:.2}..{:.2} m/s", v.climb_range_mps.0, v.climb_range_mps.1)?;
        for (id, km) in &v.radar_exposure_km {
            outln!("  radar {id}: seen for {km:.3} km (line of sight marched from the samples)")?;
        }
    }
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
