//! One module per subcommand, each with an `Args` (clap) and a `run`.

pub mod assemble;
pub mod compare;
pub mod convert;
pub mod deform;
pub mod demo;
pub mod fit;
pub mod flatten;
pub mod info;
pub mod pairs;
pub mod report;
pub mod sweep;
pub mod synth;
pub mod vdm;
