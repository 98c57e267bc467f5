//! Detour: go around whole clusters of threats, never through a gap inside a cluster.
//!
//! Threats whose clearance zones overlap or touch (their inflated pieces meet) form a
//! cluster; the cluster's obstacle is the convex hull of its inflated pieces. Where the hulls
//! of two clusters overlap, they merge into the hull of both, until no two hulls overlap. The
//! path then goes around the hulls. A hull vertex is a vertex of one of the inflated pieces,
//! and the hull turns there by no more than the piece does, so the same smoothing applies.
//!
//! A cluster whose hull holds the start cannot be gone around: it counts as its separate
//! threats, so the UAV leaves it through its gaps as Cross Gaps would, and then goes around
//! every other cluster.

use super::obstacle::Obstacle;
use super::visibility::Scene;
use super::{BaselinePath, Setup, clearance_m, id_list, inflated_pieces, obstacles_covering_goal};
use crate::geometry::convex_hull;
use crate::scenario::Scenario;
use crate::threat::ThreatField;

/// Gap below which two clearance zones count as touching, m.
const TOUCH_GAP_M: f64 = 1e-3;

/// The merged cluster hulls of `pieces`, each with the indices of the pieces it holds.
#[cfg(test)]
pub(crate) fn cluster_hulls(pieces: &[Obstacle]) -> Vec<(Obstacle, Vec<usize>)> {
    cluster_hulls_within(pieces, &super::visibility::Clock::default())
}

/// As [`cluster_hulls`]; past the `clock`'s deadline the clustering stops (the planning
/// then reports that it ran out of time, whatever it found).
fn cluster_hulls_within(pieces: &[Obstacle], clock: &super::visibility::Clock) -> Vec<(Obstacle, Vec<usize>)> {
    // clusters: connected components of "inflated pieces meet"
    let n = pieces.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        if clock.expired() {
            break;
        }
        for j in i + 1..n {
            let same_threat = pieces[i].threats.iter().any(|t| pieces[j].threats.contains(t));
            if same_threat || pieces[i].touches(&pieces[j], TOUCH_GAP_M) {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    if clock.expired() {
        // the result is not used: each piece on its own, at no cost
        return pieces.iter().enumerate().map(|(i, p)| (p.clone(), vec![i])).collect();
    }
    let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
    for i in 0..n {
        let r = root(&mut parent, i);
        match groups.iter_mut().find(|(g, _)| *g == r) {
            Some((_, members)) => members.push(i),
            None => groups.push((r, vec![i])),
        }
    }
    let hull_of = |members: &[usize]| {
        let pts: Vec<_> = members.iter().flat_map(|&i| pieces[i].vertices.iter().copied()).collect();
        let mut threats: Vec<usize> = members.iter().flat_map(|&i| pieces[i].threats.iter().copied()).collect();
        threats.sort_unstable();
        threats.dedup();
        (Obstacle::new(convex_hull(&pts), threats), members.to_vec())
    };
    let mut hulls: Vec<(Obstacle, Vec<usize>)> = groups.iter().map(|(_, m)| hull_of(m)).collect();
    // merge overlapping hulls until none overlap
    'merge: loop {
        if clock.expired() {
            break;
        }
        for i in 0..hulls.len() {
            for j in i + 1..hulls.len() {
                if hulls[i].0.touches(&hulls[j].0, -TOUCH_GAP_M) {
                    let (_, b) = hulls.swap_remove(j);
                    let (_, a) = hulls.swap_remove(i);
                    hulls.push(hull_of(&[a, b].concat()));
                    continue 'merge;
                }
            }
        }
        break;
    }
    hulls
}

/// Detour's obstacles: the merged cluster hulls, except that a cluster whose hull holds
/// `start` counts as its separate pieces (the UAV is inside it already and cannot go around
/// it; it leaves the way Cross Gaps would).
#[cfg(test)]
pub(crate) fn obstacles(pieces: Vec<Obstacle>, start: crate::geometry::Vec2) -> Vec<Obstacle> {
    obstacles_within(pieces, start, &super::visibility::Clock::default())
}

/// As [`obstacles`], within the `clock`.
fn obstacles_within(
    pieces: Vec<Obstacle>,
    start: crate::geometry::Vec2,
    clock: &super::visibility::Clock,
) -> Vec<Obstacle> {
    let mut out = Vec::new();
    for (hull, members) in cluster_hulls_within(&pieces, clock) {
        if hull.contains(start) {
            out.extend(members.iter().map(|&i| pieces[i].clone()));
        } else {
            out.push(hull);
        }
    }
    out
}

/// Plans `scenario` by Detour.
#[must_use]
pub fn plan(scenario: &Scenario) -> BaselinePath {
    plan_until(scenario, None)
}

/// As [`plan`], within a wall-time `deadline`: a search that does not finish in time flies
/// nothing, with `reached_goal` false and the reason.
#[must_use]
pub fn plan_until(scenario: &Scenario, deadline: Option<std::time::Instant>) -> BaselinePath {
    let field = scenario.column_field();
    let (clearance, _) = clearance_m(scenario);
    let clock = super::visibility::Clock::until(deadline);
    let hulls = obstacles_within(inflated_pieces(&field, clearance, &clock), scenario.start.position_m, &clock);
    let why = |scene: &Scene<'_>, _field: &ThreatField| -> String {
        let lead = "no way around the threat clusters reaches the arrival circle";
        match obstacles_covering_goal(scenario, scene) {
            Some(ids) => format!("{lead}: it lies inside the hull of the cluster of threats {}", id_list(&ids)),
            None => format!("{lead}: the hulls of the clusters wall it off"),
        }
    };
    super::plan(scenario, Setup { name: "detour", obstacles: hulls, why_unreachable: &why }, clock)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    fn square(x0: f64, y0: f64, id: usize) -> Obstacle {
        Obstacle::new(
            vec![Vec2::new(x0, y0), Vec2::new(x0 + 1.0, y0), Vec2::new(x0 + 1.0, y0 + 1.0), Vec2::new(x0, y0 + 1.0)],
            vec![id],
        )
    }

    #[test]
    fn touching_pieces_form_one_hull_and_separate_ones_stay_apart() {
        let pieces = [square(0.0, 0.0, 0), square(1.0, 1.0, 1), square(5.0, 0.0, 2)];
        let hulls = cluster_hulls(&pieces);
        assert_eq!(hulls.len(), 2);
        let (joined, members) = hulls.iter().find(|h| h.0.threats == vec![0, 1]).expect("cluster of 0 and 1");
        assert_eq!(members.len(), 2);
        // the hull fills the notch between the two squares
        assert!(joined.contains(Vec2::new(1.5, 0.5)));
    }

    #[test]
    fn overlapping_hulls_merge() {
        // an L of two touching squares whose hull covers the corner where a third sits apart
        let l =
            [square(0.0, 0.0, 0), square(0.0, 1.0, 0), square(0.0, 2.0, 0), square(1.0, 0.0, 1), square(2.0, 0.0, 1)];
        let mut pieces = l.to_vec();
        pieces.push(Obstacle::new(
            vec![Vec2::new(1.6, 1.6), Vec2::new(2.6, 1.6), Vec2::new(2.6, 2.6), Vec2::new(1.6, 2.6)],
            vec![2],
        ));
        let hulls = cluster_hulls(&pieces);
        assert_eq!(hulls.len(), 1, "{hulls:?}");
        assert_eq!(hulls[0].0.threats, vec![0, 1, 2]);
        // a start inside the merged hull turns it back into its pieces
        assert_eq!(obstacles(pieces.clone(), Vec2::new(1.5, 1.5)).len(), pieces.len());
        assert_eq!(obstacles(pieces, Vec2::new(9.0, 9.0)).len(), 1);
    }
}
