//! Dense-graph estimate of the optimal mission cost, for checking the planner.
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use uavplan::geometry::Vec2;
use uavplan::planner::global::{RouteProblem, plan_route};
use uavplan::scenario;

#[derive(PartialEq)]
struct E(f64, usize);
impl Eq for E {}
impl Ord for E {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0)
    }
}
impl PartialOrd for E {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

pub fn dense(p: &RouteProblem, step: f64, radius_steps: i64) -> f64 {
    let r = p.region;
    let nx = (r.size().x / step) as i64 + 1;
    let ny = (r.size().y / step) as i64 + 1;
    let node = |i: i64, j: i64| r.min + Vec2::new(i as f64 * step, j as f64 * step);
    let n = (nx * ny) as usize;
    let mut dist = vec![f64::INFINITY; n + 1];
    let start = n; // virtual start node
    let mut heap = BinaryHeap::new();
    // connect start to grid nodes within radius
    for i in 0..nx {
        for j in 0..ny {
            let q = node(i, j);
            if q.distance(p.start_m) <= radius_steps as f64 * step {
                let c = p.edge_cost(p.start_m, q);
                let k = (j * nx + i) as usize;
                if c < dist[k] {
                    dist[k] = c;
                    heap.push(E(c, k));
                }
            }
        }
    }
    dist[start] = 0.0;
    let mut best = f64::INFINITY;
    let mut done = vec![false; n];
    while let Some(E(d, k)) = heap.pop() {
        if d >= best {
            break;
        }
        if done[k] {
            continue;
        }
        done[k] = true;
        let (i, j) = ((k as i64) % nx, (k as i64) / nx);
        let a = node(i, j);
        // finish: straight into the goal from here
        let g = p.goal;
        let off = a - g.center_m;
        if off.length() <= g.radius_m {
            best = best.min(d);
            continue;
        }
        let q = g.center_m + g.radius_m * off.normalize();
        if a.distance(q) <= radius_steps as f64 * step {
            best = best.min(d + p.edge_cost(a, q));
        }
        for di in -radius_steps..=radius_steps {
            for dj in -radius_steps..=radius_steps {
                if di == 0 && dj == 0 {
                    continue;
                }
                if di * di + dj * dj > radius_steps * radius_steps {
                    continue;
                }
                // only primitive directions
                if gcd(di.abs(), dj.abs()) != 1 {
                    continue;
                }
                let (ii, jj) = (i + di, j + dj);
                if ii < 0 || jj < 0 || ii >= nx || jj >= ny {
                    continue;
                }
                let kk = (jj * nx + ii) as usize;
                if done[kk] {
                    continue;
                }
                let nd = d + p.edge_cost(a, node(ii, jj));
                if nd < dist[kk] {
                    dist[kk] = nd;
                    heap.push(E(nd, kk));
                }
            }
        }
    }
    best
}
fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

fn main() {
    let names: Vec<String> = std::env::args().skip(1).collect();
    for name in names {
        let s = scenario::resolve(&name).unwrap();
        let field = s.static_field();
        let region = RouteProblem::default_region(s.area, s.start.position_m, s.goal, s.fence.as_ref());
        let p = RouteProblem {
            field: &field,
            exposure_weight: s.planner.exposure_weight,
            goal: s.goal,
            fence: s.fence.as_ref(),
            start_m: s.start.position_m,
            region,
        };
        let t = std::time::Instant::now();
        let route = plan_route(&p).unwrap();
        let tr = t.elapsed();
        let t = std::time::Instant::now();
        let d = dense(&p, 500.0, 8);
        println!(
            "{name}: route {:.3} km ({:?}), dense {:.3} km ({:?}), route/dense {:.4}",
            route.cost_m / 1e3,
            tr,
            d / 1e3,
            t.elapsed(),
            route.cost_m / d
        );
    }
}

#[allow(dead_code)]
pub fn random_scene(seed: u64) -> uavplan::scenario::Scenario {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut threats = String::new();
    let n = rng.random_range(3..10);
    for _ in 0..n {
        let x: f64 = rng.random_range(15.0..95.0);
        let y: f64 = rng.random_range(15.0..95.0);
        if rng.random_bool(0.6) {
            let r: f64 = rng.random_range(5.0..20.0);
            threats += &format!("[[threats]]\nkind = \"circle\"\ncenter_km = [{x}, {y}]\nradius_km = {r}\n");
        } else {
            let r: f64 = rng.random_range(10.0..30.0);
            let a: f64 = rng.random_range(0.0..360.0);
            let sp: f64 = rng.random_range(40.0..200.0);
            threats += &format!(
                "[[threats]]\nkind = \"sector\"\ncenter_km = [{x}, {y}]\nradius_km = {r}\naxis_deg = {a}\nspan_deg = {sp}\n"
            );
        }
    }
    let gx: f64 = rng.random_range(70.0..100.0);
    let gy: f64 = rng.random_range(70.0..100.0);
    let h: f64 = rng.random_range(0.0..90.0);
    let text = format!(
        "name = \"random-{seed}\"\n[area]\nmin_km = [0.0, 0.0]\nmax_km = [100.0, 100.0]\n[start]\nposition_km = [0.0, 0.0]\nheading_deg = {h}\nspeed_kmh = 125.0\n[goal]\ncenter_km = [{gx}, {gy}]\nradius_km = 5.0\n[vehicle]\nspeed_kmh = [100.0, 150.0]\naccel_mps2 = [-5.0, 5.0]\n{threats}"
    );
    uavplan::scenario::from_str(&text, uavplan::scenario::Format::Toml).unwrap()
}
