//! A seeded generator of random scenes for property tests.
//!
//! A scene is the paper's vehicle in a 100 km × 100 km area: the start in the south-west
//! third with a random heading and speed, the arrival circle in the north-east third, and a
//! few static threats anywhere (circles, sectors of any orientation, star-shaped polygons,
//! convex or not). About a third of the scenes also cover the arrival circle with threats
//! (one disc over it, or four discs around it as in the paper's `static-1`), so that every way
//! in crosses a threat. A start inside a threat is allowed and happens now and then.
//!
//! The same seed always gives the same scene, so a failing case can be replayed from its
//! seed alone.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uavplan::scenario::{
    AreaFile, GoalFile, PlannerFile, Scenario, ScenarioFile, StartFile, ThreatFile, VehicleFile, from_file,
};

/// How the arrival circle is covered, if it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cover {
    /// Not on purpose (a random threat may still overlap it).
    None,
    /// One disc centred on the arrival circle, larger than it.
    Disc,
    /// Four discs on the arrival circle's rim whose union contains it.
    Ring,
}

/// The scene file for `seed`.
#[must_use]
pub fn random_scene_file(seed: u64) -> (ScenarioFile, Cover) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let round = |v: f64| (v * 1000.0).round() / 1000.0; // metre resolution keeps files short
    let mut threats = Vec::new();
    for _ in 0..rng.random_range(1..=5) {
        let c = [round(rng.random_range(10.0..90.0)), round(rng.random_range(10.0..90.0))];
        let t = match rng.random_range(0..3) {
            0 => ThreatFile::Circle {
                center_km: c,
                radius_km: round(rng.random_range(3.0..15.0)),
                floor_m: None,
                ceiling_m: None,
                name: None,
            },
            1 => ThreatFile::Sector {
                center_km: c,
                radius_km: round(rng.random_range(10.0..30.0)),
                axis_deg: round(rng.random_range(-180.0..180.0)),
                span_deg: round(rng.random_range(30.0..180.0)),
                floor_m: None,
                ceiling_m: None,
                name: None,
            },
            _ => {
                // star-shaped around c: vertices at increasing angles, so the ring is simple
                let n = rng.random_range(3..=7);
                let phase: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let vertices_km = (0..n)
                    .map(|k| {
                        let a = phase + std::f64::consts::TAU * (k as f64 + rng.random_range(0.0..0.6)) / n as f64;
                        let r = rng.random_range(4.0..14.0);
                        [round(c[0] + r * a.cos()), round(c[1] + r * a.sin())]
                    })
                    .collect();
                ThreatFile::Polygon { vertices_km, floor_m: None, ceiling_m: None, name: None }
            }
        };
        threats.push(t);
    }
    let goal = GoalFile {
        center_km: [round(rng.random_range(70.0..95.0)), round(rng.random_range(70.0..95.0))],
        radius_km: round(rng.random_range(5.0..12.0)),
    };
    let cover = match rng.random_range(0..6) {
        0 | 1 => Cover::Disc,
        2 => Cover::Ring,
        _ => Cover::None,
    };
    let [gx, gy] = goal.center_km;
    let gr = goal.radius_km;
    match cover {
        Cover::None => {}
        Cover::Disc => threats.push(ThreatFile::Circle {
            center_km: goal.center_km,
            radius_km: round(gr + rng.random_range(2.0..8.0)),
            floor_m: None,
            ceiling_m: None,
            name: None,
        }),
        Cover::Ring => {
            // discs of radius 1.5·r on the rim at 90° steps cover the whole circle
            let phase: f64 = rng.random_range(0.0..std::f64::consts::FRAC_PI_2);
            for k in 0..4 {
                let a = phase + std::f64::consts::FRAC_PI_2 * f64::from(k);
                threats.push(ThreatFile::Circle {
                    center_km: [round(gx + gr * a.cos()), round(gy + gr * a.sin())],
                    radius_km: round(1.5 * gr),
                    floor_m: None,
                    ceiling_m: None,
                    name: None,
                });
            }
        }
    }
    let file = ScenarioFile {
        name: format!("random-{seed}"),
        description: Some(format!("random scene from seed {seed}")),
        area: AreaFile { min_km: [0.0, 0.0], max_km: [100.0, 100.0] },
        fence: None,
        terrain: None,
        start: StartFile {
            position_km: [round(rng.random_range(0.0..30.0)), round(rng.random_range(0.0..30.0))],
            heading_deg: round(rng.random_range(-180.0..180.0)),
            speed_kmh: round(rng.random_range(100.0..150.0)),
            altitude_m: None,
        },
        goal,
        vehicle: VehicleFile {
            speed_kmh: [100.0, 150.0],
            accel_mps2: [-5.0, 5.0],
            max_bank_deg: 30.0,
            sensing_range_km: None,
            climb_mps: None,
            min_clearance_m: None,
            ceiling_m: None,
        },
        threats,
        threat_motion: None,
        planner: PlannerFile { exposure_weight: Some(round(rng.random_range(2.0..30.0))), ..PlannerFile::default() },
    };
    (file, cover)
}

/// The validated scene for `seed`.
///
/// # Panics
/// When the generator made an invalid scene (a bug of the generator).
#[must_use]
pub fn random_scene(seed: u64) -> Scenario {
    let (file, _) = random_scene_file(seed);
    from_file(file).unwrap_or_else(|e| panic!("seed {seed} made an invalid scene: {e}"))
}
