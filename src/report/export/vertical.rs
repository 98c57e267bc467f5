//! The third dimension of the `.plan` mission: the altitude of each waypoint, how an
//! autopilot flies the altitude along a leg, and the ground and the threat volumes' floors
//! and ceilings the legs are checked against.
//!
//! # How a leg is flown in altitude
//! Between two waypoints an autopilot commands an altitude linear in the distance along the
//! leg: in MAV_FRAME_GLOBAL the altitude above mean sea level, so that `z(f) = (1 − f)·z_a +
//! f·z_b`; in MAV_FRAME_GLOBAL_TERRAIN_ALT the height above its terrain data, so that `z(f) =
//! g(f) + (1 − f)·h_a + f·h_b`, `g` the ground there (the scenario's DEM stands for the
//! autopilot's data) and `h = z − g` at each waypoint. [`Vertical::leg_altitude_m`] is that
//! rule, and every vertical check of a leg reads it.
//!
//! # What a leg must keep
//! - **terrain**: at least `min_clearance_m` above the DEM, or, where the flown path itself
//!   keeps less, as much as the flown path keeps between the same two waypoints. The choice
//!   of waypoints reads the ground every [`LEG_GROUND_STEP_M`] along the leg in the plane:
//!   every reading must keep that clearance, and a lower bound between readings (from the
//!   DEM's slope bound, `Terrain::slope_blocks`, times the distance to the readings and to the
//!   leg as a tool draws it) may fall at most [`GROUND_TOLERANCE_M`] short of it. The final
//!   check reads the exact DEM at every point it tests along both drawings of the leg and
//!   flags any more than [`GROUND_TOLERANCE_M`] short.
//! - **the ceiling** (`vehicle.ceiling_m`), or the flown path's highest altitude there.
//! - **threat volumes**: a leg enters no volume (a footprint between its floor and ceiling)
//!   that the flown path between the same waypoints does not enter, and keeps the path's
//!   3-D separation from it less [`super::LEG_TOLERANCE_M`]. The separation of a point from a
//!   prism is the larger of its horizontal signed distance from the footprint and its
//!   vertical distance outside `[floor, ceiling]` (`Volume::signed_distance_with_gradient`'s
//!   measure: exact inside, a lower bound of the distance outside); for a whole column it is
//!   the horizontal distance, so a scenario without floors and ceilings is checked exactly as
//!   in the plane.
//! - **radars** are measured, not kept: the final check reports how much of the legs as drawn
//!   each radar sees by its exact line of sight ([`crate::threat::Radar::visibility`]),
//!   beside what it sees of the flown path. A leg within the tolerance of a masked path can
//!   be seen where the path is not; the report says how much.

use crate::geometry::{Aabb, Vec2};
use crate::terrain::{SlopeBlocks, Terrain};

/// Largest distance between the ground readings along a leg while the waypoints are chosen,
/// m (the final check reads the ground at every point it tests, every
/// [`super::CHECK_STEP_M`]).
pub const LEG_GROUND_STEP_M: f64 = 10.0;

/// How far below the clearance it must keep a leg may pass between the readings of the
/// ground, m (a reading itself must keep it); the same slack the checks of a flown path allow.
pub const GROUND_TOLERANCE_M: f64 = 1.0;

/// Spacing of the line-of-sight tests along the legs and the flown path, m.
pub const SIGHT_STEP_M: f64 = 25.0;

/// How far beyond its circle the ground under a loiter is read, m: the turn onto the circle
/// and an autopilot's tracking of it.
pub const LOITER_GROUND_MARGIN_M: f64 = 100.0;

/// How much above the ceiling a leg may pass, m (the planner's own altitudes round to it).
pub(super) const CEILING_SLACK_M: f64 = 0.5;

/// The reference a `.plan` writes its altitudes in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum PlanFrame {
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT (3): above home; a scenario planned in the plane.
    RelativeToHome,
    /// MAV_FRAME_GLOBAL (0): above mean sea level.
    Amsl,
    /// MAV_FRAME_GLOBAL_TERRAIN_ALT (10): above the terrain under each waypoint.
    AboveTerrain,
}

impl PlanFrame {
    /// The MAV_FRAME code of the mission items.
    #[must_use]
    pub fn mav_frame(self) -> u32 {
        match self {
            PlanFrame::RelativeToHome => 3,
            PlanFrame::Amsl => 0,
            PlanFrame::AboveTerrain => 10,
        }
    }

    /// QGroundControl's `AltitudeMode` for it (`QGroundControlQmlGlobal::AltMode`:
    /// `AltitudeModeRelative` 1, `AltitudeModeAbsolute` 2, `AltitudeModeTerrainFrame` 4), as
    /// QGroundControl writes it in a `SimpleItem` and as `globalPlanAltitudeMode`.
    #[must_use]
    pub fn qgc_altitude_mode(self) -> u32 {
        match self {
            PlanFrame::RelativeToHome => 1,
            PlanFrame::Amsl => 2,
            PlanFrame::AboveTerrain => 4,
        }
    }

    /// The reference in words.
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            PlanFrame::RelativeToHome => "above home (MAV_FRAME_GLOBAL_RELATIVE_ALT)",
            PlanFrame::Amsl => "above mean sea level (MAV_FRAME_GLOBAL)",
            PlanFrame::AboveTerrain => "above the terrain (MAV_FRAME_GLOBAL_TERRAIN_ALT)",
        }
    }
}

/// The vertical side of the flown path and of the legs, where altitude is planned.
pub(super) struct Vertical {
    /// Altitude of the flown path at each of its points, m above mean sea level.
    pub z_m: Vec<f64>,
    /// The ground under each point, m above mean sea level (`NaN`: unknown, or no terrain).
    pub ground_m: Vec<f64>,
    /// The DEM and the bounds of its slope over the mission, when the scenario has one.
    pub terrain: Option<(Terrain, SlopeBlocks)>,
    /// The least height above the ground the vehicle keeps, m.
    pub clearance_m: f64,
    /// The highest altitude the vehicle flies, m above mean sea level.
    pub ceiling_m: f64,
    /// The frame the legs are flown in (`Amsl` or `AboveTerrain`).
    pub frame: PlanFrame,
}

/// The vertical side of one leg, read every few metres in the plane.
pub(super) struct LegProfile {
    /// The points, in the plane, m.
    pub q: Vec<Vec2>,
    /// The altitude the autopilot flies there, m above mean sea level.
    pub z: Vec<f64>,
    /// The ground there (`NaN` where unknown or without terrain), m.
    pub g: Vec<f64>,
    /// A bound of the ground's slope near each point, m per m (`+∞` where unknown, 0
    /// without terrain).
    pub slope: Vec<f64>,
    /// Distance between consecutive points, m.
    pub step_m: f64,
    /// Largest rate of change of the altitude along the leg, m per m.
    pub dz_ds_max: f64,
}

impl Vertical {
    /// The flown path's altitudes `z_m` at `points` over `terrain` (with its slope bounds over
    /// the path's reach), for a vehicle keeping `clearance_m` below `ceiling_m`, flown in
    /// `frame`.
    pub(super) fn new(
        points: &[Vec2],
        z_m: Vec<f64>,
        terrain: Option<&Terrain>,
        clearance_m: f64,
        ceiling_m: f64,
        frame: PlanFrame,
    ) -> Self {
        let ground_m = match terrain {
            Some(t) => points.iter().map(|p| t.height_m(*p).unwrap_or(f64::NAN)).collect(),
            None => vec![f64::NAN; points.len()],
        };
        let terrain = terrain.map(|t| {
            let reach = Aabb::from_points(points.iter().copied()).inflated(2_000.0);
            (t.clone(), t.slope_blocks(&reach))
        });
        Self { z_m, ground_m, terrain, clearance_m, ceiling_m, frame }
    }

    /// Height of point `i` above the ground (`NaN` where the ground is unknown), m.
    pub(super) fn height_m(&self, i: usize) -> f64 {
        self.z_m[i] - self.ground_m[i]
    }

    /// The altitude an autopilot flies at fraction `f` of the leg from point `i` to point
    /// `j`, over the ground `ground_m` there (see the module docs), m above mean sea level.
    pub(super) fn leg_altitude_m(&self, i: usize, j: usize, f: f64, ground_m: f64) -> f64 {
        match self.frame {
            PlanFrame::AboveTerrain if ground_m.is_finite() && self.ground_m[i].is_finite() => {
                let h = (1.0 - f) * self.height_m(i) + f * self.height_m(j);
                ground_m + h
            }
            _ => (1.0 - f) * self.z_m[i] + f * self.z_m[j],
        }
    }

    /// Altitude `amsl_m` (over `ground_m`) as the `.plan` writes it in [`Self::frame`], m.
    pub(super) fn frame_altitude_m(&self, amsl_m: f64, ground_m: Option<f64>) -> f64 {
        match (self.frame, ground_m) {
            (PlanFrame::AboveTerrain, Some(g)) => amsl_m - g,
            _ => amsl_m,
        }
    }

    /// The least clearance of the flown path above the ground over points `i..=j` (`+∞`
    /// where the ground is nowhere known), m.
    pub(super) fn path_clearance_m(&self, i: usize, j: usize) -> f64 {
        (i..=j).map(|k| self.height_m(k)).filter(|h| !h.is_nan()).fold(f64::INFINITY, f64::min)
    }

    /// The highest altitude of the flown path over points `i..=j`, m.
    pub(super) fn path_top_m(&self, i: usize, j: usize) -> f64 {
        self.z_m[i..=j].iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// The clearance a leg over points `i..=j` must keep above the ground: the vehicle's,
    /// or the flown path's where it keeps less, m.
    pub(super) fn required_clearance_m(&self, i: usize, j: usize) -> f64 {
        self.clearance_m.min(self.path_clearance_m(i, j))
    }

    /// The leg from point `i` (at `a`) to point `j` (at `b`) read every
    /// [`LEG_GROUND_STEP_M`] or less.
    pub(super) fn leg_profile(&self, i: usize, j: usize, a: Vec2, b: Vec2) -> LegProfile {
        let len = a.distance(b);
        let n = ((len / LEG_GROUND_STEP_M).ceil() as usize).max(1);
        let (g, slope): (Vec<f64>, Vec<f64>) = match &self.terrain {
            Some((t, slopes)) => {
                let mut out = Vec::with_capacity(n + 1);
                t.profile_with_slope_m(a, b, n, slopes, &mut out);
                out.into_iter().unzip()
            }
            None => (vec![f64::NAN; n + 1], vec![0.0; n + 1]),
        };
        let q: Vec<Vec2> = (0..=n).map(|k| a.lerp(b, k as f64 / n as f64)).collect();
        let z: Vec<f64> = (0..=n).map(|k| self.leg_altitude_m(i, j, k as f64 / n as f64, g[k])).collect();
        let step_m = len / n as f64;
        let dz_ds_max =
            if step_m > 0.0 { z.windows(2).map(|w| (w[1] - w[0]).abs() / step_m).fold(0.0, f64::max) } else { 0.0 };
        LegProfile { q, z, g, slope, step_m, dz_ds_max }
    }

    /// The leg's clearance above the ground: the least reading, and a lower bound over the
    /// whole leg as a tool draws it (within `render_m` of the plane's straight line), m;
    /// `None` where the ground is unknown under all of it.
    ///
    /// Between two readings `δ` apart the clearance is at least their mean less `δ/2` times
    /// its rate of change (the altitude's, and the ground's bounded by its slope near either
    /// reading), and the drawing moves the ground by at most the slope times `render_m`.
    pub(super) fn leg_clearance_m(&self, leg: &LegProfile, render_m: f64) -> Option<(f64, f64)> {
        let c: Vec<f64> = (0..leg.q.len()).map(|k| leg.z[k] - leg.g[k]).collect();
        let read = c.iter().copied().filter(|v| !v.is_nan()).fold(f64::INFINITY, f64::min);
        if !read.is_finite() {
            return None;
        }
        if self.frame == PlanFrame::AboveTerrain {
            // the height above the ground is held, linear between the waypoints' heights
            return Some((read, read));
        }
        let mut bound = f64::INFINITY;
        for k in 0..c.len().saturating_sub(1) {
            let (a, b) = (c[k], c[k + 1]);
            if a.is_nan() || b.is_nan() {
                continue;
            }
            let slope = leg.slope[k].max(leg.slope[k + 1]);
            let between = 0.5 * (a + b) - 0.5 * leg.step_m * (slope + leg.dz_ds_max);
            bound = bound.min(between.min(a.min(b)) - slope * render_m);
        }
        Some((read, bound.min(read)))
    }

    /// An upper bound of the leg's altitude above mean sea level over the whole leg as a
    /// tool draws it (within `render_m` of the plane's straight line), m. Above mean sea level
    /// the altitude is linear along the leg, so the highest reading is the top; above the
    /// terrain the altitude follows the ground, which may rise between two readings `δ` apart
    /// by at most `δ/2` times its slope near them, and under the drawing by the slope times
    /// `render_m`.
    pub(super) fn leg_top_m(&self, leg: &LegProfile, render_m: f64) -> f64 {
        let read = leg.z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if self.frame != PlanFrame::AboveTerrain {
            return read;
        }
        let mut bound = read;
        for k in 0..leg.z.len().saturating_sub(1) {
            let slope = leg.slope[k].max(leg.slope[k + 1]);
            bound = bound.max(leg.z[k].max(leg.z[k + 1]) + slope * (0.5 * leg.step_m + render_m));
        }
        bound
    }

    /// Whether a leg's clearance (least reading, lower bound) keeps what a leg over points
    /// `i..=j` must keep (see the module docs).
    pub(super) fn clearance_kept(&self, i: usize, j: usize, (read_m, bound_m): (f64, f64)) -> bool {
        let required = self.required_clearance_m(i, j);
        // where the flown path keeps less than the clearance, the legs keep what it keeps
        // at its own points, to the tolerance
        let read_slack = if required < self.clearance_m { GROUND_TOLERANCE_M } else { 0.0 };
        read_m >= required - read_slack && bound_m >= required - GROUND_TOLERANCE_M
    }
}

/// The vertical distance of altitude `z_m` outside the band `(floor, ceiling)`, m: positive
/// below the floor or above the ceiling, negative within it, `−∞` for the whole column.
#[must_use]
pub(super) fn outside_band_m(band_m: (f64, f64), z_m: f64) -> f64 {
    (band_m.0 - z_m).max(z_m - band_m.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_band_distance_is_vertical_above_and_below_and_absent_for_a_column() {
        assert_eq!(outside_band_m((0.0, 900.0), 1_000.0), 100.0);
        assert_eq!(outside_band_m((1_500.0, 6_000.0), 1_200.0), 300.0);
        assert_eq!(outside_band_m((0.0, 900.0), 850.0), -50.0);
        assert_eq!(outside_band_m((f64::NEG_INFINITY, f64::INFINITY), 500.0), f64::NEG_INFINITY);
    }

    #[test]
    fn qgroundcontrol_altitude_modes_match_the_mavlink_frames() {
        // QGroundControlQmlGlobal::AltMode: Mixed 0, Relative 1, Absolute 2,
        // CalcAboveTerrain 3, TerrainFrame 4
        let frames = [PlanFrame::RelativeToHome, PlanFrame::Amsl, PlanFrame::AboveTerrain];
        assert_eq!(frames.map(PlanFrame::mav_frame), [3, 0, 10]);
        assert_eq!(frames.map(PlanFrame::qgc_altitude_mode), [1, 2, 4]);
    }

    #[test]
    fn a_leg_in_the_terrain_frame_follows_the_ground_and_one_in_amsl_is_straight() {
        let points = [Vec2::ZERO, Vec2::new(1_000.0, 0.0)];
        let mut v = Vertical::new(&points, vec![500.0, 700.0], None, 100.0, 3_000.0, PlanFrame::Amsl);
        v.ground_m = vec![300.0, 400.0];
        assert!((v.leg_altitude_m(0, 1, 0.5, 900.0) - 600.0).abs() < 1e-12);
        v.frame = PlanFrame::AboveTerrain;
        // heights 200 and 300 above the ground: 250 at the middle, over ground 900
        assert!((v.leg_altitude_m(0, 1, 0.5, 900.0) - 1_150.0).abs() < 1e-12);
        assert_eq!(v.required_clearance_m(0, 1), 100.0);
        v.ground_m = vec![450.0, 400.0];
        assert_eq!(v.required_clearance_m(0, 1), 50.0, "the flown path keeps only 50 m at its start");
    }
}
