//! The airspace of a mission flown in three dimensions: the static threat volumes, the
//! ground under them and the altitudes the vehicle may fly, as the planner reads them.
//!
//! - The **lowest safe altitude** at a point is the terrain envelope there (the highest
//!   ground within [`ENVELOPE_RADIUS_M`], see [`Terrain::envelope`]) plus the clearance the
//!   vehicle keeps, or the clearance above sea level without terrain. Samples of a path
//!   that many metres apart, each at or above it, keep the clearance everywhere between.
//! - The **best coverage** at a point is the least number of threat volumes covering any
//!   altitude the vehicle may fly there (from the lowest safe altitude to its ceiling):
//!   zero where it can pass over a threat whose ceiling is low, under one whose floor is
//!   high, or below a radar's line of sight; `+∞` where no altitude is flyable (terrain
//!   above the ceiling, or unknown). The global route's search weighs exposure by it, which
//!   is how the route sees altitude.

use crate::geometry::{Aabb, Vec2, grid_index};
use crate::terrain::{HeightGrid, Terrain, TerrainError};
use crate::threat::Volume;
use std::sync::Arc;

/// Radius of the terrain envelope the planner reads, m: path samples at most this far
/// apart keep the clearance between them.
pub const ENVELOPE_RADIUS_M: f64 = 150.0;
/// Node spacing of the terrain envelope, m.
pub const ENVELOPE_STEP_M: f64 = 150.0;
/// Most nodes along a side of the best-coverage grid.
const COVERAGE_NODES_MAX: f64 = 400.0;
/// Margin by which a route passes above a ceiling or below a floor, m.
pub const VERTICAL_MARGIN_M: f64 = 60.0;

/// The airspace of a scenario flown in three dimensions.
#[derive(Debug, Clone, PartialEq)]
pub struct Airspace {
    volumes: Vec<(usize, Volume)>,
    terrain: Option<Terrain>,
    envelope: Option<Arc<HeightGrid>>,
    coverage: HeightGrid,
    clearance_m: f64,
    ceiling_m: f64,
}

impl Airspace {
    /// The airspace of `volumes` (with their threat ids) over `terrain` (sea level without
    /// one), for a vehicle keeping `clearance_m` above the ground and flying at most
    /// `ceiling_m`, covering `region`. The terrain must be known over `core` (the area, the
    /// start and the arrival circle); beyond it, within `region`, unknown ground is flown
    /// around.
    ///
    /// # Errors
    /// [`TerrainError::NoData`] where the terrain is unknown within `core`.
    pub fn new(
        volumes: Vec<(usize, Volume)>,
        terrain: Option<Terrain>,
        core: &Aabb,
        region: &Aabb,
        clearance_m: f64,
        ceiling_m: f64,
    ) -> Result<Self, TerrainError> {
        let envelope = match &terrain {
            Some(t) => {
                t.check_covers(core)?;
                Some(Arc::new(t.envelope(region, ENVELOPE_STEP_M, ENVELOPE_RADIUS_M)))
            }
            None => None,
        };
        let mut me = Self {
            volumes,
            terrain,
            envelope,
            coverage: HeightGrid::new(region.min, 1.0, 2, 2, vec![0.0; 4], 0.0),
            clearance_m,
            ceiling_m,
        };
        me.coverage = me.best_coverage_grid(region);
        Ok(me)
    }

    /// The same terrain, envelope, clearance and ceiling with other `volumes` over `region`:
    /// the envelope, the costly part, is shared rather than built again (the scenario with
    /// every threat a whole column is planned over the same ground).
    #[must_use]
    pub fn with_volumes(&self, volumes: Vec<(usize, Volume)>, region: &Aabb) -> Self {
        let mut me = Self {
            volumes,
            terrain: self.terrain.clone(),
            envelope: self.envelope.clone(),
            coverage: HeightGrid::new(region.min, 1.0, 2, 2, vec![0.0; 4], 0.0),
            clearance_m: self.clearance_m,
            ceiling_m: self.ceiling_m,
        };
        me.coverage = me.best_coverage_grid(region);
        me
    }

    /// The threat volumes with their ids.
    #[must_use]
    pub fn volumes(&self) -> &[(usize, Volume)] {
        &self.volumes
    }

    /// The terrain, if the scenario has one.
    #[must_use]
    pub fn terrain(&self) -> Option<&Terrain> {
        self.terrain.as_ref()
    }

    /// The terrain envelope (see [`Terrain::envelope`]), if there is terrain.
    #[must_use]
    pub fn envelope(&self) -> Option<&HeightGrid> {
        self.envelope.as_deref()
    }

    /// Clearance above the ground, m.
    #[must_use]
    pub fn clearance_m(&self) -> f64 {
        self.clearance_m
    }

    /// Highest altitude, m above sea level.
    #[must_use]
    pub fn ceiling_m(&self) -> f64 {
        self.ceiling_m
    }

    /// The lowest safe altitude at `p` and its gradient: the envelope plus the clearance
    /// (`+∞` where the ground is unknown), or the clearance above sea level.
    #[must_use]
    #[inline]
    pub fn lowest_safe_m(&self, p: Vec2) -> (f64, Vec2) {
        match &self.envelope {
            Some(e) => {
                let (v, g) = e.value_and_gradient(p);
                (v + self.clearance_m, g)
            }
            None => (self.clearance_m, Vec2::ZERO),
        }
    }

    /// A bound of the slope of [`Airspace::lowest_safe_m`], m per m, over the disc of the
    /// returned radius around `p` (see [`HeightGrid::slope_near`]): `(0, ∞)` with no terrain.
    #[must_use]
    pub fn safe_slope_near(&self, p: Vec2) -> (f64, f64) {
        match &self.envelope {
            Some(e) => (e.slope_near(p), e.slope_reach_m()),
            None => (0.0, f64::INFINITY),
        }
    }

    /// How many volumes cover `p` at altitude `z_m`.
    #[must_use]
    pub fn coverage(&self, p: Vec2, z_m: f64) -> usize {
        self.volumes.iter().filter(|(_, v)| v.contains(p, z_m)).count()
    }

    /// Spacing of the best-coverage grid, m.
    #[must_use]
    pub fn coverage_step_m(&self) -> f64 {
        self.coverage.step_m()
    }

    /// The best coverage at `p` (see the module's documentation): the least number of volumes
    /// over the flyable altitudes, read from a grid at the nearest node.
    #[must_use]
    pub fn best_coverage(&self, p: Vec2) -> f64 {
        self.coverage_at_node_nearest(self.coverage_coordinates(p))
    }

    /// `p` in the best-coverage grid's coordinates (node `(i, j)` at `(i, j)`).
    fn coverage_coordinates(&self, p: Vec2) -> Vec2 {
        (p - self.coverage.node_m(0, 0)) / self.coverage.step_m()
    }

    /// The best-coverage grid at the node nearest the grid coordinates `q`; `+∞` beyond
    /// half a cell outside the nodes.
    fn coverage_at_node_nearest(&self, q: Vec2) -> f64 {
        let g = &self.coverage;
        let (nx, ny) = g.dimensions();
        if !(q.x >= -0.5 && q.y >= -0.5 && q.x <= nx as f64 - 0.5 && q.y <= ny as f64 - 0.5) {
            return f64::INFINITY;
        }
        g.at(nearest_node(q.x, nx), nearest_node(q.y, ny))
    }

    /// The mean of [`Airspace::best_coverage`] over `n` points of `a`–`b`, each at the middle
    /// of its stretch (`+∞` if any is): the grid's coordinates are found once for the
    /// segment, not once a point, since a route search prices tens of thousands of edges.
    #[must_use]
    pub fn mean_best_coverage(&self, a: Vec2, b: Vec2, n: usize) -> f64 {
        self.mean_best_coverage_or(a, b, n, |_| f64::INFINITY)
    }

    /// [`Airspace::mean_best_coverage`], with `uncovered(p)` in place of an infinite best
    /// coverage at a point `p` of the segment (the route search's exception near the start
    /// and the arrival circle).
    #[must_use]
    pub fn mean_best_coverage_or(&self, a: Vec2, b: Vec2, n: usize, uncovered: impl Fn(Vec2) -> f64) -> f64 {
        let (qa, qb) = (self.coverage_coordinates(a), self.coverage_coordinates(b));
        let n = n.max(1);
        let mut sum = 0.0;
        for k in 0..n {
            let s = (k as f64 + 0.5) / n as f64;
            let mut c = self.coverage_at_node_nearest(qa.lerp(qb, s));
            if !c.is_finite() {
                c = uncovered(a.lerp(b, s));
            }
            if !c.is_finite() {
                return f64::INFINITY;
            }
            sum += c;
        }
        sum / n as f64
    }

    /// The altitudes `[lo, hi]` covered by each volume over `p`, clipped to `[z_lo, z_hi]`.
    fn covered_bands(&self, p: Vec2, z_lo: f64, z_hi: f64, out: &mut Vec<(f64, f64)>) {
        out.clear();
        for (_, v) in &self.volumes {
            if !v.footprint_box().contains(p) {
                continue;
            }
            let band = match v {
                Volume::Prism { shape, floor_m, ceiling_m } => shape.contains(p).then_some((*floor_m, *ceiling_m)),
                Volume::Radar(m) => {
                    let r = m.planning();
                    let d2 = p.distance_squared(r.center_m());
                    let reach2 = r.range_m() * r.range_m() - d2;
                    (reach2 > 0.0).then(|| {
                        let (floor, ceiling) = r.band_m();
                        let top = r.antenna_m() + reach2.sqrt();
                        (floor.max(m.lowest_seen_m(p).0), ceiling.min(top))
                    })
                }
            };
            if let Some((lo, hi)) = band {
                let (lo, hi) = (lo.max(z_lo), hi.min(z_hi));
                if lo <= hi {
                    out.push((lo, hi));
                }
            }
        }
    }

    /// The best coverage at `p`, exactly (`bands` and `events` are scratch space: the grid
    /// asks at every one of up to 160 000 nodes).
    fn best_coverage_at(&self, p: Vec2, bands: &mut Vec<(f64, f64)>, events: &mut Vec<(f64, i32)>) -> f64 {
        let z_lo = self.lowest_safe_m(p).0;
        let z_hi = self.ceiling_m;
        // unknown ground (an infinite or NaN floor) or ground above the ceiling
        if z_lo.is_nan() || z_lo > z_hi {
            return f64::INFINITY;
        }
        // a volume must be passed by a margin: widen each band by it
        self.covered_bands(p, z_lo, z_hi, bands);
        if bands.is_empty() {
            return 0.0;
        }
        for b in bands.iter_mut() {
            *b = ((b.0 - VERTICAL_MARGIN_M).max(z_lo), (b.1 + VERTICAL_MARGIN_M).min(z_hi));
        }
        // least coverage over [z_lo, z_hi]: sweep the band ends
        events.clear();
        for &(lo, hi) in bands.iter() {
            events.push((lo, 1));
            events.push((hi, -1));
        }
        // at equal altitudes, a band ends after another begins (closed bands)
        events.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
        let mut count = 0i32;
        let mut best = i32::MAX;
        let mut z = z_lo;
        for &(at, delta) in events.iter() {
            if at > z {
                best = best.min(count);
            }
            count += delta;
            z = at;
        }
        if z < z_hi {
            best = best.min(count);
        }
        if best == i32::MAX {
            // a single flyable altitude: the bands through it
            return bands.iter().filter(|b| b.0 <= z_lo && b.1 >= z_lo).count() as f64;
        }
        f64::from(best)
    }

    fn best_coverage_grid(&self, region: &Aabb) -> HeightGrid {
        let step = (region.size().max_element() / COVERAGE_NODES_MAX).max(ENVELOPE_STEP_M);
        let (origin, nx, ny) = HeightGrid::layout(region, step);
        let (mut bands, mut events) = (Vec::new(), Vec::new());
        let values = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| self.best_coverage_at(origin + step * Vec2::new(i as f64, j as f64), &mut bands, &mut events))
            .collect();
        HeightGrid::new(origin, step, nx, ny, values, f64::INFINITY)
    }
}

/// The nearest of `n` nodes to the grid coordinate `q` (at least −0.5): `f64::round` is a
/// software routine on the baseline x86-64 target and a route search calls this millions of
/// times, while truncating `q + 0.5 ≥ 0` is one instruction ([`grid_index`]).
fn nearest_node(q: f64, n: usize) -> usize {
    grid_index(q + 0.5).min(n - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::threat::{Circle, Shape};

    fn region() -> Aabb {
        Aabb::from_corners(Vec2::new(-20_000.0, -20_000.0), Vec2::new(20_000.0, 20_000.0))
    }

    /// The airspace of `volumes` over sea level, a clearance of 100 m and `ceiling_m`.
    fn without_terrain(volumes: Vec<(usize, Volume)>, ceiling_m: f64) -> Airspace {
        Airspace::new(volumes, None, &region(), &region(), 100.0, ceiling_m).expect("no terrain")
    }

    fn prism(c: Vec2, r: f64, floor: f64, ceiling: f64) -> Volume {
        Volume::Prism { shape: Shape::Circle(Circle::new(c, r)), floor_m: floor, ceiling_m: ceiling }
    }

    #[test]
    fn best_coverage_sees_over_a_low_ceiling_and_under_a_high_floor() {
        let a = without_terrain(
            vec![
                (0, prism(Vec2::new(-10_000.0, 0.0), 4_000.0, 0.0, 1_200.0)),
                (1, prism(Vec2::new(10_000.0, 0.0), 4_000.0, 1_500.0, 6_000.0)),
                (2, Volume::column(Shape::Circle(Circle::new(Vec2::new(0.0, 10_000.0), 4_000.0)))),
                // stacked: together they leave no altitude free
                (3, prism(Vec2::new(0.0, -10_000.0), 4_000.0, 0.0, 2_000.0)),
                (4, prism(Vec2::new(0.0, -10_000.0), 3_000.0, 1_900.0, 9_000.0)),
            ],
            4_000.0,
        );
        assert_eq!(a.best_coverage(Vec2::new(-10_000.0, 0.0)), 0.0, "over the low ceiling");
        assert_eq!(a.best_coverage(Vec2::new(10_000.0, 0.0)), 0.0, "under the high floor");
        assert_eq!(a.best_coverage(Vec2::new(0.0, 10_000.0)), 1.0, "a whole column");
        assert_eq!(a.best_coverage(Vec2::new(0.0, -10_000.0)), 1.0, "stacked: one at least");
        assert_eq!(a.best_coverage(Vec2::new(0.0, 0.0)), 0.0);
        assert_eq!(a.coverage(Vec2::new(0.0, -10_000.0), 1_950.0), 2);
        assert_eq!(a.lowest_safe_m(Vec2::ZERO).0, 100.0);
        // a ceiling the vehicle cannot climb above: covered
        let low_ceiling_vehicle = without_terrain(vec![(0, prism(Vec2::ZERO, 4_000.0, 0.0, 1_200.0))], 1_000.0);
        assert_eq!(low_ceiling_vehicle.best_coverage(Vec2::ZERO), 1.0);
    }

    #[test]
    fn mean_best_coverage_is_the_mean_of_the_points_it_reads() {
        let a = without_terrain(
            vec![
                (0, Volume::column(Shape::Circle(Circle::new(Vec2::new(-6_000.0, 2_000.0), 5_000.0)))),
                (1, Volume::column(Shape::Circle(Circle::new(Vec2::new(4_000.0, -3_000.0), 6_000.0)))),
                (2, Volume::column(Shape::Circle(Circle::new(Vec2::new(3_000.0, -1_000.0), 3_000.0)))),
            ],
            4_000.0,
        );
        let mut next = crate::test_support::uniform(11);
        let mut nonzero = 0;
        for _ in 0..300 {
            let mut point = || Vec2::new(-19_000.0 + 38_000.0 * next(), -19_000.0 + 38_000.0 * next());
            let (p, q) = (point(), point());
            let n = 1 + (p.distance(q) / 300.0) as usize;
            let direct: f64 =
                (0..n).map(|k| a.best_coverage(p.lerp(q, (k as f64 + 0.5) / n as f64))).sum::<f64>() / n as f64;
            let mean = a.mean_best_coverage(p, q, n);
            // the grid's nearest node can differ where a point lies halfway between two
            assert!((mean - direct).abs() <= 2.0 / n as f64 + 1e-12, "{p}–{q}: {mean} against {direct}");
            nonzero += usize::from(direct > 0.0);
        }
        assert!(nonzero > 50, "too few segments over the threats: {nonzero}");
        // beyond the grid: unknown
        assert!(a.mean_best_coverage(Vec2::ZERO, Vec2::new(90_000.0, 0.0), 40).is_infinite());
    }
}
