//! Why a shape cannot be built from the numbers given.

/// Why a threat shape's checked constructor (`try_new`) refuses its numbers. Scenario
/// validation reports the same problems by field path; this is for shapes built in code.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ShapeError {
    /// A coordinate is NaN or infinite.
    #[error("the {what} is not finite")]
    NotFinite {
        /// Which number.
        what: &'static str,
    },
    /// A radius is zero or negative.
    #[error("the radius must be positive, got {radius_m} m")]
    Radius {
        /// The radius given, m.
        radius_m: f64,
    },
    /// A sector's opening is outside `(0, 2π]`.
    #[error("the sector's span must be in (0, 2π] rad, got {span_rad}")]
    Span {
        /// The span given, rad.
        span_rad: f64,
    },
    /// A polygon with fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// The number given (after dropping a last vertex that repeats the first).
        count: usize,
    },
    /// A polygon that is not simple or has no area.
    #[error("{0}")]
    NotSimple(String),
}
