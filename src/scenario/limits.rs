//! Bounds on what a scenario may hold: each keeps a unit mistake or a hostile file from
//! becoming an unbounded computation, and each is named in the message that enforces it.

/// Most threats a scenario may hold.
pub const MAX_THREATS: usize = 50_000;
/// Longest side of the area, and longest start–goal distance, km.
pub const MAX_AREA_SIDE_KM: f64 = 5_000.0;
/// Fastest moving threat, km/h (the paper's threat model: 0–600 km/h).
pub const MAX_THREAT_SPEED_KMH: f64 = 600.0;
/// Most vertices of one polygon.
pub const MAX_POLYGON_VERTICES: usize = 5_000;
/// Most polygon vertices of a whole scenario (threats and fence): the simplicity check is
/// quadratic per polygon, and the global route places nodes along every edge.
pub const MAX_TOTAL_VERTICES: usize = 100_000;
/// Largest absolute coordinate of any position, km: the frame is a flat local east-north
/// plane, which means nothing beyond a few thousand km, and bounding it keeps every squared
/// distance far from overflow.
pub const MAX_COORDINATE_KM: f64 = 10_000.0;
/// Largest radius of a threat or of the arrival circle, km.
pub const MAX_RADIUS_KM: f64 = 5_000.0;
/// Slowest airspeed a vehicle's speed range may start at, km/h. The slowest fixed wings
/// (ultralights, hand-launched UAVs) stall at 20–30 km/h; below 10 km/h a file holds a
/// unit mistake, not an aircraft, and the work that scales with the flight (route points,
/// world steps, samples) per km flown grows without bound: `[1e-9, 2e-9]` km/h asked for
/// route points a hundred-millionth of a metre apart and ran out of memory.
pub const MIN_SPEED_KMH: f64 = 10.0;
/// Largest absolute angle (headings, sector axes), degrees: one turn either way is enough
/// to write any direction; a larger value is almost certainly a unit mistake (radians × 1000?).
pub const MAX_ANGLE_DEG: f64 = 360.0;

/// Largest scenario file read, bytes (64 MiB): far above any scenario within the other
/// limits, and small enough that a wrong path (a disk image, a log, `/dev/zero`) fails at
/// once instead of filling the memory. Reading stops one byte past it whatever size the file
/// reports: a device or a pipe reports none.
pub const MAX_FILE_BYTES: u64 = 64 << 20;
