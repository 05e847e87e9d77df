//! `ffdkit`: constrained free-form deformation of 3D scans and meshes.
//!
//! Every subcommand lives in its own module under `cmd/`. Errors from the library crates are
//! typed; here they become one line on stderr and exit code 2 (bad input or a failed run).

mod cmd;
mod input;
mod paths;
mod report;
mod run_folder;
mod signals;

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// Constrained free-form deformation of 3D scans and meshes: ruled-surface FFD assembly of
/// timbers (RS-FFD) and view-dependent models.
#[derive(Parser)]
#[command(
    name = "ffdkit",
    version,
    about,
    long_about = None,
    propagate_version = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Assemble timbers non-rigidly from a project file (RS-FFD, Sect. 4).
    Assemble(cmd::assemble::Args),
    /// Compare same-named clouds of two directories point by point (RMS, max).
    Compare(cmd::compare::Args),
    /// Convert a geometry file to another format, chosen by the output's extension.
    Convert(cmd::convert::Args),
    /// Deform a timber by new directrix control points and twist angles (RS-FFD).
    Deform(cmd::deform::Args),
    /// Run everything on synthetic and built-in data, with reports and DIR/index.html (start here).
    Demo(cmd::demo::Args),
    /// Fit a timber's ruled surface (directrix + generator) and write it as JSON (RS-FFD).
    Fit(cmd::fit::Args),
    /// Straighten a timber's directrix, keeping its length by default (RS-FFD, Exp. 2).
    Flatten(cmd::flatten::Args),
    /// Print point/vertex counts, bounds and properties of a geometry file.
    Info(cmd::info::Args),
    /// Propose correspondence pairs along seams, or check a project's pairs files.
    Pairs(cmd::pairs::Args),
    /// Assemble over a small grid of constraint settings; the alternatives side by side in DIR/index.html.
    Sweep(cmd::sweep::Args),
    /// Write RUN_DIR/report.html for an assembly or vdm run (self-contained, works offline).
    Report(cmd::report::Args),
    /// Make synthetic data sets (a boat of planks for the assembly).
    Synth(cmd::synth::Args),
    /// Make a view-dependent model: M1 deformed to show M2's silhouette from V1 (VDM 2007).
    Vdm(cmd::vdm::Args),
}

/// A closed standard output (`ffdkit info FILE | head`) ends the program quietly with exit 0
/// instead of a panic message: the standard library's `println!` panics on a broken pipe.
fn quiet_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if payload.contains("failed printing to stdout") && payload.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    quiet_broken_pipe();
    signals::install();
    let cli = match with_negative_numbers(Cli::command())
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m))
    {
        Ok(cli) => cli,
        Err(e) => return usage_error(&e),
    };
    let result = match cli.command {
        Command::Assemble(args) => cmd::assemble::run(args),
        Command::Compare(args) => cmd::compare::run(args),
        Command::Convert(args) => cmd::convert::run(args),
        Command::Deform(args) => cmd::deform::run(args),
        Command::Demo(args) => cmd::demo::run(args),
        Command::Fit(args) => cmd::fit::run(args),
        Command::Flatten(args) => cmd::flatten::run(args),
        Command::Info(args) => cmd::info::run(args),
        Command::Pairs(args) => cmd::pairs::run(args),
        Command::Sweep(args) => cmd::sweep::run(args),
        Command::Report(args) => cmd::report::run(args),
        Command::Synth(args) => cmd::synth::run(args),
        Command::Vdm(args) => cmd::vdm::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<signals::Interrupted>().is_some() || signals::interrupted() => {
            eprintln!("ffdkit: interrupted");
            ExitCode::from(signals::EXIT_INTERRUPTED)
        }
        Err(e) => {
            eprintln!("ffdkit: error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}

/// `cmd` and all its subcommands accepting values such as `-1` or `-0.5` without `=` (a value
/// out of range is then reported as such, not as an unknown option).
fn with_negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.allow_negative_numbers(true)
        .mut_subcommands(with_negative_numbers)
}

/// A clap error: help and version are printed as clap prints them (exit 0); a usage error is
/// one line, `ffdkit: error: …` and a pointer to `--help`, with exit code 2.
fn usage_error(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        let _ = e.print();
        return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
            ExitCode::from(2)
        } else {
            ExitCode::SUCCESS
        };
    }
    let text = e.render().to_string();
    // The first paragraph (clap lists missing arguments on the lines after the first).
    let message = text
        .trim_start()
        .split("\n\n")
        .next()
        .unwrap_or("invalid usage")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let message = message.strip_prefix("error: ").unwrap_or(&message);
    eprintln!("ffdkit: error: {message} (see `ffdkit --help`)");
    ExitCode::from(2)
}

/// The error and its causes on one line: `outer: cause: root cause`, skipping causes whose text
/// the outer message already contains.
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string().replace('\n', " ");
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
    }
    line
}
