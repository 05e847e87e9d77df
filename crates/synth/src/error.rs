//! The crate's one error type.

/// Everything that can go wrong in `ffdkit-synth`: each variant names the offending item and
/// says what would be accepted, so the CLI can print it as one line.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A generator parameter is outside its valid range (or not finite).
    #[error("{name} = {value}: {remedy}")]
    InvalidParameter {
        /// The parameter, as the user knows it (e.g. `"plank width"`).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What is accepted instead.
        remedy: String,
    },
    /// Writing a file failed (the error names it).
    #[error(transparent)]
    Geom(#[from] ffdkit_geom::GeomError),
    /// The project file could not be formed (the error says why).
    #[error(transparent)]
    Project(#[from] ffdkit_rsffd::RsffdError),
    /// An option outside its range (`ffdkit_rsffd::ranges`), with the range.
    #[error(transparent)]
    OutOfRange(#[from] ffdkit_rsffd::ranges::OutOfRange),
}

impl SynthError {
    /// A [`SynthError::InvalidParameter`] for `name = value`, with the accepted range `remedy`.
    pub fn invalid(name: &'static str, value: f64, remedy: impl Into<String>) -> Self {
        SynthError::InvalidParameter {
            name,
            value,
            remedy: remedy.into(),
        }
    }
}
