//! The crate's one error type.

use std::path::PathBuf;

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
    #[error(
        "twist[{index}] = {value} rad is outside [-pi, pi]; give angles in radians within one half turn"
    )]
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
    /// A timber's rest state cannot be measured by the constraints (Eq. 14–17).
    #[error("rest state of the directrix, discrete point {point}: {message}")]
    DegenerateRest {
        /// Index of the offending discrete point (or the number of points when too few).
        point: usize,
        /// What is wrong and what is needed.
        message: String,
    },
    /// The project file cannot be read.
    #[error("{}: cannot read the project file: {source}", file.display())]
    ProjectRead {
        /// The project file.
        file: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The project file is not valid TOML, has a value of the wrong type or an unknown key.
    #[error("{}{}: {message}", file.display(), line_suffix(*line))]
    ProjectSyntax {
        /// The project file.
        file: PathBuf,
        /// 1-based line, when known.
        line: Option<usize>,
        /// The parser's message.
        message: String,
    },
    /// A setting outside its range (see [`crate::ranges`]).
    #[error(transparent)]
    OutOfRange(#[from] crate::ranges::OutOfRange),
    /// A `[parameters]` value is out of range.
    #[error("{}: [parameters] {key} = {value}: expected {expected}", file.display())]
    ProjectParameter {
        /// The project file.
        file: PathBuf,
        /// The key, e.g. `penalty`.
        key: &'static str,
        /// The offending value.
        value: String,
        /// The accepted range.
        expected: String,
    },
    /// A `[sweep]` value is out of range, repeated, or the grid too large.
    #[error("{}: [sweep] {key} = {value}: expected {expected}", file.display())]
    ProjectSweep {
        /// The project file.
        file: PathBuf,
        /// The axis, e.g. `bending`, or `alternatives` for the grid's size.
        key: &'static str,
        /// The offending value.
        value: String,
        /// The accepted range.
        expected: String,
    },
    /// The project has no `[[component]]`.
    #[error("{}: no [[component]] entries; add at least two components", file.display())]
    NoComponents {
        /// The project file.
        file: PathBuf,
    },
    /// A component name is empty or not usable as a file name.
    #[error(
        "{}:{line}: component name \"{name}\" must be non-empty and use only letters, digits, '_', '-', '.' (not first)",
        file.display()
    )]
    InvalidComponentName {
        /// The project file.
        file: PathBuf,
        /// 1-based line of the name.
        line: usize,
        /// The offending name.
        name: String,
    },
    /// Two components share a name.
    #[error("{}:{line}: component name \"{name}\" is used twice; names must be unique", file.display())]
    DuplicateComponent {
        /// The project file.
        file: PathBuf,
        /// 1-based line of the second use.
        line: usize,
        /// The repeated name.
        name: String,
    },
    /// A component's cloud file does not exist.
    #[error("{}:{line}: component \"{component}\": {what} file {} does not exist", file.display(), escaped(path))]
    MissingFile {
        /// The project file.
        file: PathBuf,
        /// 1-based line of the path.
        line: usize,
        /// The component.
        component: String,
        /// Which file (`points` or `rest`).
        what: &'static str,
        /// The resolved path that is missing.
        path: PathBuf,
    },
    /// A group has a component marked fixed and another marked free.
    #[error(
        "{}: group \"{group}\" mixes fixed component \"{fixed}\" and free component \"{free}\"; a group moves as one piece, so mark all of it fixed or free",
        file.display()
    )]
    MixedGroup {
        /// The project file.
        file: PathBuf,
        /// The group.
        group: String,
        /// A member with `fixed = true`.
        fixed: String,
        /// A member with `fixed = false`.
        free: String,
    },
    /// The project has no `[[correspondence]]`.
    #[error("{}: no [[correspondence]] entries; the assembly needs corresponding points", file.display())]
    NoCorrespondences {
        /// The project file.
        file: PathBuf,
    },
    /// A correspondence names a component that does not exist.
    #[error("{}:{line}: correspondence names unknown component \"{name}\" (components: {known})", file.display())]
    UnknownComponent {
        /// The project file.
        file: PathBuf,
        /// 1-based line of the name.
        line: usize,
        /// The unknown name.
        name: String,
        /// The component names defined, comma-separated.
        known: String,
    },
    /// A correspondence pairs a component with itself.
    #[error("{}:{line}: correspondence pairs component \"{name}\" with itself; a and b must differ", file.display())]
    SelfCorrespondence {
        /// The project file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// The component.
        name: String,
    },
    /// Inline correspondence pairs are malformed.
    #[error("{}:{line}: {message}", file.display())]
    InlinePairs {
        /// The project file.
        file: PathBuf,
        /// 1-based line of the `pairs` value.
        line: usize,
        /// What is wrong (names the pair and column).
        message: String,
    },
    /// A pairs CSV file is unreadable or malformed.
    #[error("{}:{line}: {message}", file.display())]
    PairsFile {
        /// The CSV file.
        file: PathBuf,
        /// 1-based line (0 when the file cannot be read).
        line: usize,
        /// What is wrong and what is expected.
        message: String,
    },
    /// A spline could not be built or fitted.
    #[error(transparent)]
    Spline(#[from] ffdkit_spline::SplineError),
    /// A geometric operation failed (PCA, skeleton, …).
    #[error(transparent)]
    Geom(#[from] ffdkit_geom::GeomError),
    /// Setting up one assembly component (or group) failed.
    #[error("component \"{component}\": {source}")]
    ComponentSetup {
        /// The component's (or group's) name.
        component: String,
        /// What went wrong.
        #[source]
        source: Box<RsffdError>,
    },
    /// A rest cloud does not have the component's point count.
    #[error(
        "rest cloud of component \"{component}\" has {got} points, the scanned cloud {expected}; give the same points in the same order"
    )]
    RestPointCount {
        /// The component's name.
        component: String,
        /// Points in the rest cloud.
        got: usize,
        /// Points in the scanned cloud.
        expected: usize,
    },
    /// A project cannot be written as TOML (a path that is not valid UTF-8, say).
    #[error("cannot write the project file: {message}; give UTF-8 names and paths")]
    ProjectWrite {
        /// What the TOML writer said.
        message: String,
    },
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

/// `path` for a one-line message: control characters (a line break a project file's string
/// may hold) written as escapes such as `\n`.
pub(crate) fn escaped(path: &std::path::Path) -> String {
    path.display()
        .to_string()
        .chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// `":N"` for a known line, empty otherwise.
fn line_suffix(line: Option<usize>) -> String {
    line.map(|n| format!(":{n}")).unwrap_or_default()
}
