//! Runs the Levenberg–Marquardt solver on the 53 starts of MINPACK's test driver (the 18
//! Moré–Garbow–Hillstrom least-squares problems) with the driver's options (default tolerances,
//! at most `100 (n + 1)` evaluations), prints one line per start
//! and the totals, and with `--json OUT.json` writes the results as a JSON list of
//! `{"problem", "n", "m", "factor", "ssq", "nfev", "njev", "stop"}` (`ssq` the final `Σ f_i²`,
//! `nfev` counting the starting point's evaluation as MINPACK does).
//!
//! ```text
//! cargo run --release -p ffdkit-rsffd --example mgh -- --json OUT.json
//! ```

use std::ops::ControlFlow;
use std::process::ExitCode;

use ffdkit_rsffd::lm::mgh::driver_starts;
use ffdkit_rsffd::lm::{ConvergenceTest, StopReason, minimize};

/// The stopping reason as one word.
fn stop_name(stop: StopReason) -> &'static str {
    match stop {
        StopReason::Converged { which } => match which {
            ConvergenceTest::Ftol => "ftol",
            ConvergenceTest::Xtol => "xtol",
            ConvergenceTest::Gtol => "gtol",
            ConvergenceTest::ZeroResidual => "zero_residual",
        },
        StopReason::MaxIterations => "max_iterations",
        StopReason::Interrupted => "interrupted",
        StopReason::NumericalFailure => "numerical_failure",
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let json_path = match args.as_slice() {
        [] => None,
        [flag, path] if flag == "--json" => Some(path.clone()),
        _ => {
            eprintln!("error: usage: mgh [--json OUT.json]");
            return ExitCode::from(2);
        }
    };
    let mut rows = Vec::new();
    let (mut total_nfev, mut total_njev) = (0, 0);
    println!("prob   n   m factor           ssq  nfev  njev  stop");
    for start in driver_starts() {
        let mut problem = start.problem;
        let result = minimize(&mut problem, &start.x0(), &start.driver_options(), |_| {
            ControlFlow::Continue(())
        });
        let report = match result {
            Ok(report) => report,
            Err(err) => {
                eprintln!(
                    "error: problem {} (n {}, m {}, factor {}): {err}",
                    problem.problem, problem.n, problem.m, start.factor
                );
                return ExitCode::FAILURE;
            }
        };
        let nfev = report.residual_evaluations();
        let stop = stop_name(report.stop_reason);
        total_nfev += nfev;
        total_njev += report.jacobian_evaluations;
        println!(
            "{:4} {:3} {:3} {:6} {:13.6e} {:5} {:5}  {stop}",
            problem.problem,
            problem.n,
            problem.m,
            start.factor,
            report.cost,
            nfev,
            report.jacobian_evaluations
        );
        rows.push(serde_json::json!({
            "problem": problem.problem,
            "n": problem.n,
            "m": problem.m,
            "factor": start.factor,
            "ssq": report.cost,
            "nfev": nfev,
            "njev": report.jacobian_evaluations,
            "stop": stop,
        }));
    }
    println!("total nfev {total_nfev}, njev {total_njev}");
    if let Some(path) = json_path {
        let text = serde_json::to_string_pretty(&rows).expect("JSON values serialise");
        if let Err(err) = std::fs::write(&path, text + "\n") {
            eprintln!("error: {path}: cannot write: {err}");
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}
