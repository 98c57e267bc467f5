//! Stretches of a flown polyline inside each static threat, clipped exactly.

use super::{Intervals, ThreatField};
use crate::geometry::{Aabb, Vec2};

/// Largest spacing of the points where the depth of a crossing is measured, m.
pub const DEPTH_SPACING_M: f64 = 5.0;
/// Most depth samples on one chord's piece inside a threat.
const DEPTH_SAMPLES_MAX: usize = 20_000;

/// One stretch of the path inside one static threat.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// Threat id (index in the scenario's threat list).
    pub threat: usize,
    /// Time of entry, s.
    pub enter_t_s: f64,
    /// Time of exit (or of the end of the path), s.
    pub exit_t_s: f64,
    /// Length flown inside, m.
    pub exposure_m: f64,
    /// Deepest penetration, m.
    pub max_depth_m: f64,
}

/// Stretches of a polyline inside each static threat.
#[must_use]
pub fn crossings(field: &ThreatField, polyline: &[(f64, Vec2)]) -> Vec<Crossing> {
    let mut out: Vec<Crossing> = Vec::new();
    let mut iv = Intervals::new();
    for k in 0..field.len() {
        let shape = field.shape(k);
        let bbox = field.bounding_box(k);
        let mut open: Option<Crossing> = None;
        for w in polyline.windows(2) {
            let ((ta, a), (tb, b)) = (w[0], w[1]);
            iv.clear();
            if bbox.intersects(&Aabb::from_corners(a, b)) {
                shape.inside_intervals(a, b, &mut iv);
            }
            let len = a.distance(b);
            for (t0, t1) in iv.iter() {
                let enter = ta + t0 * (tb - ta);
                let exit = ta + t1 * (tb - ta);
                // depth: the deepest point of the piece, sampled every DEPTH_SPACING_M at
                // most. Depth is 1-Lipschitz, so this is within half a spacing of the truth;
                // a fixed handful of points per chord was not, as chords of straight flight
                // are kilometres long and the deepest point of a polygon lies anywhere.
                let piece_m = (t1 - t0) * len;
                let n = ((piece_m / DEPTH_SPACING_M).ceil() as usize).clamp(8, DEPTH_SAMPLES_MAX);
                let mut depth = 0.0f64;
                for q in 0..=n {
                    let u = t0 + (t1 - t0) * q as f64 / n as f64;
                    depth = depth.max(shape.depth_m(a.lerp(b, u)));
                }
                match &mut open {
                    Some(c) if t0 <= 1e-12 && (c.exit_t_s - enter).abs() <= 1e-6 => {
                        c.exit_t_s = exit;
                        c.exposure_m += (t1 - t0) * len;
                        c.max_depth_m = c.max_depth_m.max(depth);
                    }
                    _ => {
                        if let Some(c) = open.take() {
                            out.push(c);
                        }
                        open = Some(Crossing {
                            threat: field.id(k),
                            enter_t_s: enter,
                            exit_t_s: exit,
                            exposure_m: (t1 - t0) * len,
                            max_depth_m: depth,
                        });
                    }
                }
            }
        }
        out.extend(open);
    }
    out.sort_by(|a, b| a.enter_t_s.total_cmp(&b.enter_t_s));
    out
}
