//! The crate's single error type.

/// Everything that can go wrong when building or fitting splines.
///
/// Every variant carries the offending value(s) and its message says how to fix the input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// A degree of 0 (piecewise constant) was requested.
    #[error("spline degree 0 is not supported; use degree >= 1 (1 = polyline, 3 = smooth cubic)")]
    DegreeZero,
    /// The degree exceeds [`crate::MAX_DEGREE`] (basis evaluation uses fixed-size stack buffers).
    #[error("spline degree {degree} exceeds the supported maximum {max}; use a lower degree")]
    DegreeTooHigh {
        /// Requested degree.
        degree: usize,
        /// Largest supported degree.
        max: usize,
    },
    /// Fewer control points than a spline of this degree needs.
    #[error(
        "a degree-{degree} spline needs at least {min} control points, got {n_ctrl}; \
         add control points or lower the degree"
    )]
    TooFewControlPoints {
        /// Spline degree.
        degree: usize,
        /// Number of control points given.
        n_ctrl: usize,
        /// Minimum number of control points for this degree.
        min: usize,
    },
    /// A knot vector that is too short for its degree.
    #[error(
        "a degree-{degree} knot vector needs at least {min} knots, got {len}; \
         use KnotVector::clamped or add knots"
    )]
    TooFewKnots {
        /// Spline degree.
        degree: usize,
        /// Number of knots given.
        len: usize,
        /// Minimum number of knots.
        min: usize,
    },
    /// Knot `index` is smaller than the knot before it.
    #[error(
        "knots must be non-decreasing, but knot {index} = {value} < previous knot {previous}; \
         sort the knot vector"
    )]
    KnotsDecreasing {
        /// Index of the offending knot.
        index: usize,
        /// The preceding knot value.
        previous: f64,
        /// The offending knot value.
        value: f64,
    },
    /// A knot value is repeated more than `degree + 1` times, which gives an identically zero basis function.
    #[error(
        "knot value {value} (from index {index}) is repeated more than {max} times; \
         a knot may appear at most degree + 1 times"
    )]
    KnotMultiplicity {
        /// Index of the first occurrence of the repeated value.
        index: usize,
        /// The repeated knot value.
        value: f64,
        /// Largest allowed multiplicity (degree + 1).
        max: usize,
    },
    /// The parameter domain `[knots[p], knots[len - p - 1]]` has zero length.
    #[error("the knot vector's domain [{start}, {end}] is empty; spread the knots")]
    EmptyDomain {
        /// Domain start.
        start: f64,
        /// Domain end.
        end: f64,
    },
    /// The number of control points does not match what the knot vector (or grid) defines.
    #[error(
        "{what}: expected {expected} control points, got {got}; \
         a knot vector of m knots and degree p carries m - p - 1 control points"
    )]
    ControlPointCount {
        /// Which object was being built.
        what: &'static str,
        /// Number the knot vector(s) define.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// A NaN or infinite input value.
    #[error("{what} {index} is not finite (NaN or infinite); remove or repair it")]
    NonFinite {
        /// Which kind of input (knot, control point, point, parameter, target, ...).
        what: &'static str,
        /// Index of the offending item.
        index: usize,
    },
    /// Two input slices that must match in length do not.
    #[error("{what}: {expected} expected but {got} given; pass one entry per point")]
    LengthMismatch {
        /// Which inputs.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A fit has fewer data points than unknown control points.
    #[error(
        "degenerate fit: {points} points for {needed} unknown control points; \
         give more points or use fewer control points"
    )]
    TooFewPoints {
        /// Number of data points.
        points: usize,
        /// Number of points needed (unknown control points).
        needed: usize,
    },
    /// All data points coincide, so no curve shape can be determined.
    #[error("degenerate fit: all {count} points coincide; a curve needs spread-out points")]
    CoincidentPoints {
        /// Number of (coincident) points.
        count: usize,
    },
    /// A linear system has no unique solution.
    #[error("singular system in {what}: {remedy}")]
    SingularSystem {
        /// Which solve failed.
        what: &'static str,
        /// How to make the system solvable.
        remedy: &'static str,
    },
}

/// Checks that every vector is finite; `what` names the kind of item in the error.
pub(crate) fn check_finite<const D: usize>(
    what: &'static str,
    items: &[crate::Vector<D>],
) -> Result<(), SplineError> {
    match items.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        Some(index) => Err(SplineError::NonFinite { what, index }),
        None => Ok(()),
    }
}
