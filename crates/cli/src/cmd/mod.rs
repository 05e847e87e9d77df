//! One module per subcommand, each with an `Args` (clap) and a `run`.

pub mod convert;
pub mod info;
pub mod vdm;
