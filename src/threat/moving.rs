//! Moving circular threats and how they move.
//!
//! A moving threat is a disc whose centre moves. The world simulator advances every threat
//! with a fixed step; the planner only ever sees the present [`MovingState`] of threats within
//! sensing range, never their future.
//!
//! Random manoeuvres are piecewise-constant commands: every `command_hold_s` seconds a new
//! tangential acceleration and turn rate are drawn uniformly within the bounds, and integrated
//! with the world step, the speed clamped to `[0, speed_max]`. The draw uses ChaCha8 seeded
//! from the run seed and the threat's index, so a seed reproduces a run bit for bit on any
//! platform.

use crate::geometry::{Vec2, heading_of};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How a moving threat moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotionModel {
    /// Straight line at the initial velocity.
    ConstantVelocity,
    /// Seeded random manoeuvres within bounds (the paper's threat model).
    RandomManoeuvre {
        /// Speed bound, m/s (the paper: 50 km/h).
        speed_max_mps: f64,
        /// Tangential acceleration bound, m/s² (the paper: 1).
        accel_max_mps2: f64,
        /// Turn-rate bound, rad/s (the paper: 0.2).
        turn_rate_max_radps: f64,
        /// How long each random command is held, s.
        command_hold_s: f64,
    },
}

/// The kind of a [`MotionModel`], as result files name it (`constant_velocity`,
/// `random_manoeuvre`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// Straight lines at the initial velocities.
    ConstantVelocity,
    /// Seeded random manoeuvres.
    RandomManoeuvre,
}

impl MotionKind {
    /// Name used in files.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            MotionKind::ConstantVelocity => "constant_velocity",
            MotionKind::RandomManoeuvre => "random_manoeuvre",
        }
    }
}

/// A kind equals its name (`MotionKind::ConstantVelocity == "constant_velocity"`).
impl PartialEq<&str> for MotionKind {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

impl std::fmt::Display for MotionKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl MotionModel {
    /// Its kind, without its bounds.
    #[must_use]
    pub fn kind(&self) -> MotionKind {
        match self {
            MotionModel::ConstantVelocity => MotionKind::ConstantVelocity,
            MotionModel::RandomManoeuvre { .. } => MotionKind::RandomManoeuvre,
        }
    }

    /// Random manoeuvres within the paper's bounds: speed 0–50 km/h, acceleration ±1 m/s²,
    /// turn rate ±0.2 rad/s, each command held 10 s.
    pub const PAPER_RANDOM: MotionModel = MotionModel::RandomManoeuvre {
        speed_max_mps: 50.0 / 3.6,
        accel_max_mps2: 1.0,
        turn_rate_max_radps: 0.2,
        command_hold_s: 10.0,
    };
}

/// A moving disc-shaped threat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingCircle {
    /// Centre at mission time zero, m.
    pub center_m: Vec2,
    /// Radius, m.
    pub radius_m: f64,
    /// Initial velocity, m/s.
    pub velocity_mps: Vec2,
    /// Motion model for this threat; `None` uses the scenario's.
    pub motion: Option<MotionModel>,
}

/// What is known of a moving threat at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingState {
    /// Index of the threat in the scenario's threat list.
    pub id: usize,
    /// Centre, m.
    pub position_m: Vec2,
    /// Velocity, m/s.
    pub velocity_mps: Vec2,
    /// Radius, m.
    pub radius_m: f64,
}

impl MovingState {
    /// Centre predicted `dt_s` ahead at constant velocity.
    #[must_use]
    pub fn predict(&self, dt_s: f64) -> Vec2 {
        self.position_m + dt_s * self.velocity_mps
    }
}

#[derive(Debug, Clone)]
struct Mover {
    state: MovingState,
    model: MotionModel,
    speed_mps: f64,
    heading_rad: f64,
    accel_cmd_mps2: f64,
    turn_cmd_radps: f64,
    until_next_cmd_s: f64,
    rng: ChaCha8Rng,
}

/// The moving threats of a scene, advanced in fixed steps.
#[derive(Debug, Clone)]
pub struct ThreatTracks {
    movers: Vec<Mover>,
    time_s: f64,
}

impl ThreatTracks {
    /// Starts every threat at its initial state. `default_model` applies to threats without a
    /// model of their own; `seed` drives the random manoeuvres.
    #[must_use]
    pub fn new(threats: &[(usize, MovingCircle)], default_model: MotionModel, seed: u64) -> Self {
        let movers = threats
            .iter()
            .map(|&(id, t)| {
                let mut seed_bytes = [0u8; 32];
                seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
                seed_bytes[8..16].copy_from_slice(&(id as u64).to_le_bytes());
                seed_bytes[16..24].copy_from_slice(b"uavplan!");
                Mover {
                    state: MovingState {
                        id,
                        position_m: t.center_m,
                        velocity_mps: t.velocity_mps,
                        radius_m: t.radius_m,
                    },
                    model: t.motion.unwrap_or(default_model),
                    speed_mps: t.velocity_mps.length(),
                    heading_rad: heading_of(t.velocity_mps),
                    accel_cmd_mps2: 0.0,
                    turn_cmd_radps: 0.0,
                    until_next_cmd_s: 0.0,
                    rng: ChaCha8Rng::from_seed(seed_bytes),
                }
            })
            .collect();
        Self { movers, time_s: 0.0 }
    }

    /// Current simulation time, s.
    #[must_use]
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Present state of every threat.
    pub fn states(&self) -> impl Iterator<Item = &MovingState> + '_ {
        self.movers.iter().map(|m| &m.state)
    }

    /// Number of threats.
    #[must_use]
    pub fn len(&self) -> usize {
        self.movers.len()
    }

    /// Whether there is no moving threat.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.movers.is_empty()
    }

    /// Advances every threat by `dt_s`.
    pub fn step(&mut self, dt_s: f64) {
        for m in &mut self.movers {
            match m.model {
                MotionModel::ConstantVelocity => {
                    m.state.position_m += dt_s * m.state.velocity_mps;
                }
                MotionModel::RandomManoeuvre { speed_max_mps, accel_max_mps2, turn_rate_max_radps, command_hold_s } => {
                    if m.until_next_cmd_s <= 1e-9 {
                        m.accel_cmd_mps2 = m.rng.random_range(-1.0..=1.0) * accel_max_mps2;
                        m.turn_cmd_radps = m.rng.random_range(-1.0..=1.0) * turn_rate_max_radps;
                        m.until_next_cmd_s += command_hold_s;
                    }
                    m.until_next_cmd_s -= dt_s;
                    m.speed_mps = (m.speed_mps + m.accel_cmd_mps2 * dt_s).clamp(0.0, speed_max_mps);
                    m.heading_rad += m.turn_cmd_radps * dt_s;
                    let v = m.speed_mps * Vec2::new(m.heading_rad.cos(), m.heading_rad.sin());
                    m.state.position_m += dt_s * v;
                    m.state.velocity_mps = v;
                }
            }
        }
        self.time_s += dt_s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn one(model: Option<MotionModel>) -> Vec<(usize, MovingCircle)> {
        vec![(
            0,
            MovingCircle {
                center_m: Vec2::new(1000.0, 0.0),
                radius_m: 5000.0,
                velocity_mps: Vec2::new(-6.0, -6.0),
                motion: model,
            },
        )]
    }

    #[test]
    fn constant_velocity_moves_in_a_straight_line() {
        let mut w = ThreatTracks::new(&one(None), MotionModel::ConstantVelocity, 7);
        for _ in 0..1000 {
            w.step(0.1);
        }
        let s = w.states().next().copied().expect("one threat");
        assert_relative_eq!(s.position_m.x, 1000.0 - 600.0, epsilon = 1e-6);
        assert_relative_eq!(s.position_m.y, -600.0, epsilon = 1e-6);
        assert_relative_eq!(w.time_s(), 100.0, epsilon = 1e-9);
    }

    #[test]
    fn random_manoeuvres_respect_bounds_and_repeat_with_the_seed() {
        let model = MotionModel::RandomManoeuvre {
            speed_max_mps: 50.0 / 3.6,
            accel_max_mps2: 1.0,
            turn_rate_max_radps: 0.2,
            command_hold_s: 10.0,
        };
        let run = |seed| {
            let mut w = ThreatTracks::new(&one(None), model, seed);
            let mut prev = w.states().next().copied().expect("one threat");
            let mut out = Vec::new();
            for _ in 0..3000 {
                w.step(0.1);
                let s = w.states().next().copied().expect("one threat");
                let v = s.velocity_mps.length();
                assert!(v <= 50.0 / 3.6 + 1e-9);
                assert!((v - prev.velocity_mps.length()).abs() <= 0.1 * 1.0 + 1e-9);
                prev = s;
                out.push(s.position_m);
            }
            out
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }
}
