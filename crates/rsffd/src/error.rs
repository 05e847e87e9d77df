//! The crate's one error type.

/// Everything that can go wrong in `ffdkit-rsffd`. Each variant names the offending item and its
/// value, and says what would be accepted, so the CLI can print it as one line.
#[derive(Debug, thiserror::Error)]
pub enum RsffdError {
    /// A user parameter is outside its valid range (or not finite).
    #[error("{name} = {value}: {remedy}")]
    InvalidParameter {
        /// The parameter, as the user knows it (e.g. `"plank width"`).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What is accepted instead.
        remedy: String,
    },
    /// The least-squares residuals are not finite at the solver's starting point.
    #[error(
        "the residuals at the starting point are not finite (cost {cost}); check the inputs for NaN \
         or degenerate geometry"
    )]
    NonFiniteStart {
        /// The sum of squares found there.
        cost: f64,
    },
    /// Too few points (or skeleton points) for the operation.
    #[error("{what}: {got} points given, at least {need} are needed")]
    TooFewPoints {
        /// What was short of points (e.g. `"ruled-surface fit"`).
        what: &'static str,
        /// Number of points given.
        got: usize,
        /// Minimum number needed.
        need: usize,
    },
    /// A parameter list has the wrong length.
    #[error("{item}: {got} values given, the ruled surface has {expected} control points")]
    ParameterCount {
        /// The list (e.g. `"control_points"`, `"twist"`).
        item: &'static str,
        /// Its length.
        got: usize,
        /// The length required.
        expected: usize,
    },
    /// A parameter is NaN or infinite.
    #[error("{item}[{index}] = {value} is not finite")]
    NonFiniteParameter {
        /// The list (e.g. `"control_points"`, `"twist"`, `"generator"`).
        item: &'static str,
        /// Index of the offending entry.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A twist angle outside `[−π, π]`.
    #[error("twist[{index}] = {value} rad is outside [-pi, pi]; give angles in radians within one half turn")]
    TwistOutOfRange {
        /// Control point index.
        index: usize,
        /// The angle, radians.
        value: f64,
    },
    /// The directrix frame is undefined at a parameter: zero tangent (coincident control points)
    /// or a generator parallel to the tangent.
    #[error("the ruled-surface frame is degenerate at beta = {beta}: {reason}")]
    DegenerateFrame {
        /// Curve parameter where it happens.
        beta: f64,
        /// Which part degenerates, and what to change.
        reason: &'static str,
    },
    /// A spline could not be built or fitted.
    #[error(transparent)]
    Spline(#[from] ffdkit_spline::SplineError),
    /// A geometric operation failed (PCA, skeleton, …).
    #[error(transparent)]
    Geom(#[from] ffdkit_geom::GeomError),
}

impl RsffdError {
    /// An [`RsffdError::InvalidParameter`] for `name = value`, with the accepted range `remedy`.
    pub fn invalid(name: &'static str, value: f64, remedy: impl Into<String>) -> Self {
        RsffdError::InvalidParameter {
            name,
            value,
            remedy: remedy.into(),
        }
    }
}
