//! The vertical profile of a flown path: altitude and ground along the distance flown, where
//! the path passes over, under or through a threat's footprint (with the threat's floor and
//! ceiling), and where a radar sees it. The plots and the HTML view draw it.
//!
//! Distance is measured along the path in the plane (the distance over the ground), which is
//! what a profile is read against. The path is the result's samples, subdivided so that the
//! ground is read every [`GROUND_STEP_M`] or closer (at most [`POINTS_MAX`] points), the
//! altitude linear between samples a second apart. The ground is the scenario's DEM
//! (`Terrain::height_m`); footprint passes are exact along that polyline
//! (`Shape::inside_intervals`); a radar's exposed stretches are the result's crossings of it
//! (its exact line of sight, as the metrics measure it), placed by time.

use crate::geometry::Vec2;
use crate::report::result::PlanResult;
use crate::scenario::{Scenario, ThreatSpec};
use crate::threat::Intervals;

/// Largest distance between two readings of the ground along the profile, m.
pub const GROUND_STEP_M: f64 = 25.0;

/// Most points of a profile (the ground is read more sparsely on longer paths).
pub const POINTS_MAX: usize = 4_000;

/// Where the path passes over, under or through a static threat's footprint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootprintPass {
    /// Threat id: index in the scenario's `threats`.
    pub threat: usize,
    /// Distance flown where the path enters the footprint, km.
    pub from_km: f64,
    /// Distance flown where it leaves, km.
    pub to_km: f64,
    /// The threat's floor, m above mean sea level (`−∞`: from the ground).
    pub floor_m: f64,
    /// Its ceiling, m above mean sea level (`+∞`: the whole column).
    pub ceiling_m: f64,
}

/// A stretch a radar sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exposure {
    /// The radar's threat id.
    pub threat: usize,
    /// Distance flown where it starts, km.
    pub from_km: f64,
    /// Distance flown where it ends, km.
    pub to_km: f64,
}

/// The vertical profile of a result.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Distance flown in the plane to each point, km.
    pub along_km: Vec<f64>,
    /// Time at each point, s.
    pub t_s: Vec<f64>,
    /// Altitude at each point, m above mean sea level.
    pub altitude_m: Vec<f64>,
    /// The ground under each point, m above mean sea level (`NaN`: unknown or no terrain).
    pub ground_m: Vec<f64>,
    /// The least height above the ground the vehicle keeps, m.
    pub clearance_m: f64,
    /// The vehicle's ceiling, m above mean sea level.
    pub ceiling_m: f64,
    /// Passes over, under or through the static threats' footprints, in order.
    pub passes: Vec<FootprintPass>,
    /// What the radars see, in order.
    pub exposed: Vec<Exposure>,
}

impl Profile {
    /// The profile of `result` over `scenario`; `None` when altitude is not planned there or
    /// the result has fewer than two samples.
    #[must_use]
    pub fn new(scenario: &Scenario, result: &PlanResult) -> Option<Self> {
        if !scenario.plans_altitude() || result.samples.len() < 2 {
            return None;
        }
        let start_z = scenario.start_altitude_m();
        let samples: Vec<(f64, Vec2, f64)> = result
            .samples
            .iter()
            .map(|s| (s.t_s, Vec2::new(s.x_km * 1000.0, s.y_km * 1000.0), s.altitude_m.unwrap_or(start_z)))
            .collect();
        let total_m: f64 = samples.windows(2).map(|w| w[0].1.distance(w[1].1)).sum();
        let step_m = GROUND_STEP_M.max(total_m / POINTS_MAX as f64);
        let mut points: Vec<(f64, Vec2, f64)> = vec![samples[0]];
        for w in samples.windows(2) {
            let ((ta, a, za), (tb, b, zb)) = (w[0], w[1]);
            let n = ((a.distance(b) / step_m).ceil() as usize).max(1);
            points.extend((1..=n).map(|k| {
                let f = k as f64 / n as f64;
                (ta + f * (tb - ta), a.lerp(b, f), za + f * (zb - za))
            }));
        }
        let mut along_km = Vec::with_capacity(points.len());
        let mut run_m = 0.0;
        for (k, p) in points.iter().enumerate() {
            if k > 0 {
                run_m += p.1.distance(points[k - 1].1);
            }
            along_km.push(run_m / 1000.0);
        }
        let ground_m = points
            .iter()
            .map(|p| scenario.terrain.as_ref().and_then(|t| t.height_m(p.1)).unwrap_or(f64::NAN))
            .collect();
        let mut passes = Vec::new();
        let mut iv = Intervals::new();
        for (id, t) in scenario.threats.iter().enumerate() {
            let ThreatSpec::Static { shape, floor_m, ceiling_m, .. } = t else { continue };
            let bbox = shape.bounding_box();
            let mut open: Option<(f64, f64)> = None;
            for k in 0..points.len() - 1 {
                let (a, b) = (points[k].1, points[k + 1].1);
                iv.clear();
                if bbox.intersects(&crate::geometry::Aabb::from_corners(a, b)) {
                    shape.inside_intervals(a, b, &mut iv);
                }
                let (s0, s1) = (along_km[k], along_km[k + 1]);
                for (f0, f1) in iv.iter() {
                    let (x0, x1) = (s0 + f0 * (s1 - s0), s0 + f1 * (s1 - s0));
                    open = match open {
                        // continuing from the previous piece
                        Some((from, to)) if (x0 - to).abs() <= 1e-9 => Some((from, x1)),
                        Some((from, to)) => {
                            passes.push(FootprintPass {
                                threat: id,
                                from_km: from,
                                to_km: to,
                                floor_m: *floor_m,
                                ceiling_m: *ceiling_m,
                            });
                            Some((x0, x1))
                        }
                        None => Some((x0, x1)),
                    };
                }
            }
            if let Some((from, to)) = open {
                passes.push(FootprintPass {
                    threat: id,
                    from_km: from,
                    to_km: to,
                    floor_m: *floor_m,
                    ceiling_m: *ceiling_m,
                });
            }
        }
        passes.sort_by(|a, b| a.from_km.total_cmp(&b.from_km));
        let t_s: Vec<f64> = points.iter().map(|p| p.0).collect();
        let at_time = |t: f64| {
            let k = t_s.partition_point(|v| *v < t);
            if k == 0 {
                return along_km[0];
            }
            if k >= t_s.len() {
                return along_km[along_km.len() - 1];
            }
            let f = (t - t_s[k - 1]) / (t_s[k] - t_s[k - 1]).max(1e-12);
            along_km[k - 1] + f * (along_km[k] - along_km[k - 1])
        };
        let radars: Vec<usize> = scenario
            .threats
            .iter()
            .enumerate()
            .filter_map(|(id, t)| matches!(t, ThreatSpec::Radar { .. }).then_some(id))
            .collect();
        let exposed = result
            .crossings
            .iter()
            .filter(|c| radars.contains(&c.threat))
            .map(|c| Exposure { threat: c.threat, from_km: at_time(c.enter_t_s), to_km: at_time(c.exit_t_s) })
            .collect();
        Some(Self {
            along_km,
            t_s,
            altitude_m: points.iter().map(|p| p.2).collect(),
            ground_m,
            clearance_m: scenario.vertical.min_clearance_m,
            ceiling_m: scenario.vertical.ceiling_m,
            passes,
            exposed,
        })
    }

    /// Total distance flown, km.
    #[must_use]
    pub fn length_km(&self) -> f64 {
        self.along_km.last().copied().unwrap_or(0.0)
    }

    /// Whether the ground is known anywhere along the path.
    #[must_use]
    pub fn has_ground(&self) -> bool {
        self.ground_m.iter().any(|g| g.is_finite())
    }

    /// The altitude range worth drawing, m: the path, the ground and the clearance above it,
    /// with a margin; the vehicle's ceiling where it is near. Floors and ceilings beyond it
    /// are drawn cut off.
    #[must_use]
    pub fn view_m(&self) -> (f64, f64) {
        let finite = |v: &f64| v.is_finite();
        let ground = self.ground_m.iter().copied().filter(finite);
        let lo = self.altitude_m.iter().copied().chain(ground.clone()).fold(f64::INFINITY, f64::min);
        let hi = self
            .altitude_m
            .iter()
            .copied()
            .chain(ground.map(|g| g + self.clearance_m))
            .fold(f64::NEG_INFINITY, f64::max);
        let span = (hi - lo).max(200.0);
        let mut top = hi + 0.15 * span;
        if self.ceiling_m > hi && self.ceiling_m <= hi + 0.6 * span {
            top = top.max(self.ceiling_m + 0.08 * span);
        }
        // the ground down to sea level when it is near, else a margin under the lowest
        let bottom = if lo > 0.0 && lo < 0.3 * span { 0.0 } else { lo - 0.1 * span };
        (bottom, top)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::Method;
    use crate::report::result::ResultOptions;
    use crate::sim::PlanOptions;

    fn low_ceiling() -> Scenario {
        let text = r#"
name = "profile"
[area]
min_km = [-5.0, -20.0]
max_km = [65.0, 20.0]
[start]
position_km = [0.0, 0.0]
heading_deg = 0.0
speed_kmh = 125.0
altitude_m = 500.0
[goal]
center_km = [60.0, 0.0]
radius_km = 3.0
[vehicle]
speed_kmh = [100.0, 150.0]
accel_mps2 = [-5.0, 5.0]
max_bank_deg = 30.0
climb_mps = [-5.0, 5.0]
ceiling_m = 2500.0
[[threats]]
kind = "circle"
center_km = [30.0, 0.0]
radius_km = 10.0
ceiling_m = 800.0
"#;
        crate::scenario::from_str(text, crate::scenario::Format::Toml).expect("valid")
    }

    #[test]
    fn the_profile_passes_over_the_footprint_where_the_path_crosses_it() {
        let s = low_ceiling();
        let plan = crate::mission::plan(&s, Method::ThroughOut, &PlanOptions::default());
        let r =
            PlanResult::new(&s, &plan, None, crate::threat::MotionKind::ConstantVelocity, &ResultOptions::default());
        let p = Profile::new(&s, &r).expect("altitude is planned");
        assert!(!p.has_ground(), "no terrain");
        // the along-track distance is the sampled path's length in the plane
        let len: f64 = r.samples.windows(2).map(|w| (w[1].x_km - w[0].x_km).hypot(w[1].y_km - w[0].y_km)).sum();
        assert!((p.length_km() - len).abs() < 1e-9);
        assert!(p.along_km.windows(2).all(|w| w[1] >= w[0]));
        // one pass over the circle: the path runs east near y = 0, so about 20 km of it
        assert_eq!(p.passes.len(), 1, "{:?}", p.passes);
        let pass = p.passes[0];
        assert_eq!((pass.threat, pass.ceiling_m), (0, 800.0));
        assert!(pass.floor_m == f64::NEG_INFINITY);
        assert!((pass.to_km - pass.from_km - 20.0).abs() < 1.0, "{pass:?}");
        // over the footprint the path is above the ceiling (it overflies the threat)
        for (k, s) in p.along_km.iter().enumerate() {
            if *s > pass.from_km + 0.01 && *s < pass.to_km - 0.01 {
                assert!(p.altitude_m[k] > 800.0, "at {s} km: {} m", p.altitude_m[k]);
            }
        }
        let (lo, hi) = p.view_m();
        assert!(lo <= p.altitude_m.iter().copied().fold(f64::INFINITY, f64::min));
        assert!(hi >= p.altitude_m.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    }
}
