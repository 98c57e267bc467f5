//! CSV: one row per sample of the result, in both frames, with a header row.
//!
//! `altitude_m` is the altitude the exports fly there, m above mean sea level: the planned
//! altitude where altitude is planned, else home's altitude plus the export altitude above
//! it (as the `.plan` and the KML fly it). `ground_m` is the DEM's ground under the sample,
//! m above mean sea level, empty without terrain (the ground is unknown).

use super::{Export, ExportError, Mission, encode};
use crate::geometry::Vec2;

/// The header row.
pub(super) const HEADER: [&str; 10] =
    ["t_s", "x_km", "y_km", "lat_deg", "lon_deg", "speed_kmh", "heading_deg", "course_deg", "altitude_m", "ground_m"];

pub(super) fn write(m: &Mission<'_>) -> Result<Export, ExportError> {
    let err = encode("CSV");
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(HEADER).map_err(|e| err(&e))?;
    for p in &m.path {
        let at = Vec2::new(p.local_km[0] * 1000.0, p.local_km[1] * 1000.0);
        let course = m.frame.course_deg(at, p.heading_deg.to_radians());
        w.write_record([
            format!("{:.3}", p.t_s),
            format!("{:.6}", p.local_km[0]),
            format!("{:.6}", p.local_km[1]),
            format!("{:.8}", p.geo.lat_deg),
            format!("{:.8}", p.geo.lon_deg),
            format!("{:.3}", p.speed_kmh),
            format!("{:.3}", p.heading_deg),
            format!("{course:.3}"),
            format!("{:.3}", p.altitude_m),
            p.ground_m.map_or_else(String::new, |g| format!("{g:.3}")),
        ])
        .map_err(|e| err(&e))?;
    }
    let bytes = w.into_inner().map_err(|e| err(&e.error()))?;
    let text = String::from_utf8(bytes).map_err(|e| err(&e))?;
    Ok(Export { text, notes: m.notes(), warnings: Vec::new() })
}
