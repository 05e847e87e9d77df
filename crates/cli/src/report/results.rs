//! The results of an assembly report as people read them: labelled rows grouped as fit,
//! lengths, overlaps, convergence and timing, each with its unit and what is good (the band,
//! the threshold, before → after), read from the typed [`Report`]. Long arrays (the pair
//! distances) are plotted, not listed.
//!
//! `ε_reg` is the mean pair distance without the penalty [RS-FFD, Eq. 13], `ε_cons` the
//! constraint cost [RS-FFD, Eq. 18], the overlap flags those of the penalty [RS-FFD, Eq. 12],
//! the length change that of Table 2 against `ξ_th` [RS-FFD, Eq. 19].

use ffdkit_rsffd::assembly::report::{ComponentReport, Report, Seconds};

use super::{Section, fmt_num};

/// The unit of lengths and distances: the input's, which a project does not name.
const UNIT: &str = "input units";

/// The length-change band `±ξ_th`, in percent.
pub fn band_pct(report: &Report) -> f64 {
    100.0 * report.parameters.total_elasticity
}

/// `100 (after / before − 1)` as `−92 %` (whole percent from 10 %, else one decimal); `None`
/// when `before` is zero.
fn relative(before: f64, after: f64) -> Option<String> {
    if before == 0.0 || !before.is_finite() || !after.is_finite() {
        return None;
    }
    let r = 100.0 * (after / before - 1.0);
    Some(signed_pct(r, if r.abs() >= 10.0 { 0 } else { 1 }))
}

/// `r` percent with its sign (`−`, U+2212, or `+`) and `decimals` decimals: `−0.19 %`.
fn signed_pct(r: f64, decimals: usize) -> String {
    let sign = if r < 0.0 { "−" } else { "+" };
    format!("{sign}{:.decimals$} %", r.abs())
}

/// `a → b UNIT (±r %)`.
fn change(before: f64, after: f64) -> String {
    let base = format!("{} → {} {UNIT}", fmt_num(before), fmt_num(after));
    match relative(before, after) {
        Some(r) => format!("{base} ({r})"),
        None => base,
    }
}

/// How the run stopped, in words: `converged (ftol; overlap flags repeated)`.
fn stop(report: &Report) -> String {
    let test = report.convergence_test.as_deref().map(|t| match t {
        "zero_residual" => "zero residual".to_string(),
        t => t.to_string(),
    });
    let rounds = report.rounds_end.as_deref().map(|r| match r {
        "flags_repeated" => "overlap flags repeated".to_string(),
        "settled" => "ε_reg settled over a round".to_string(),
        r => r.replace('_', " "),
    });
    let why: Vec<String> = test.into_iter().chain(rounds).collect();
    let reason = match report.stop_reason.as_str() {
        "max_iterations" => "iteration limit reached".to_string(),
        "max_rounds" => "overlap round limit reached".to_string(),
        other => other.replace('_', " "),
    };
    let head = if report.converged || reason == "converged" {
        reason
    } else {
        format!("not converged: {reason}")
    };
    if why.is_empty() {
        head
    } else {
        format!("{head} ({})", why.join("; "))
    }
}

/// `(value, name)` of the component whose `value` is worst, the largest `badness(value)`.
fn worst(
    report: &Report,
    value: impl Fn(&ComponentReport) -> f64,
    badness: impl Fn(f64) -> f64,
) -> Option<(f64, &str)> {
    report
        .components
        .iter()
        .map(|c| (value(c), c.name.as_str()))
        .max_by(|a, b| badness(a.0).total_cmp(&badness(b.0)))
}

/// The results table: fit, lengths, overlaps, convergence, timing.
pub fn sections(report: &Report) -> Vec<Section> {
    let row = |label: &str, value: String| (label.to_string(), value);
    let c = &report.components;

    let mut fit = vec![
        row(
            "ε_reg (mean pair distance), scanned → restored (lower is better)",
            change(report.mean_distance_initial, report.mean_distance_final),
        ),
        row(
            "ε_cons above its floor (Eq. 18), start → end (0: undeformed; steep past a threshold)",
            format!(
                "{} → {}",
                fmt_num(report.constraint_cost_initial),
                fmt_num(report.constraint_cost_final)
            ),
        ),
    ];
    if let Some((rms, name)) = worst(report, |x| x.quality.rms_residual, |v| v) {
        fit.push(row(
            "ruled-surface fit, largest RMS residual of a piece (lower is better)",
            format!("{} {UNIT} ({name})", fmt_num(rms)),
        ));
    }
    if let Some((cov, name)) = worst(report, |x| x.quality.coverage, |v| -v) {
        fit.push(row(
            "directrix coverage, lowest of a piece (1: reaches both ends)",
            format!("{} ({name})", fmt_num(cov)),
        ));
    }

    let band = band_pct(report);
    let mut lengths = Vec::new();
    if let Some((pct, name)) = worst(report, |x| x.length_change_pct, f64::abs) {
        lengths.push(row(
            "largest length change (inside the band is good)",
            format!("{} ({name}; band ±{band:.2} %)", signed_pct(pct, 2)),
        ));
    }
    let outside: Vec<&str> = c
        .iter()
        .filter(|x| x.length_change_pct.abs() > band)
        .map(|x| x.name.as_str())
        .collect();
    lengths.push(row(
        "components outside the band (0 is good)",
        if outside.is_empty() {
            format!("0 of {}", c.len())
        } else {
            format!("{} of {} ({})", outside.len(), c.len(), outside.join(", "))
        },
    ));

    let overlaps = vec![
        row(
            "overlapping pairs, start → end (fewer is better)",
            format!("{} → {}", report.overlaps_initial, report.overlaps_final),
        ),
        row(
            "pair ends far from their own cloud (0 is good)",
            report.far_pairs.len().to_string(),
        ),
    ];

    let mut convergence = vec![
        row("stop", stop(report)),
        row(
            "trial steps / overlap rounds",
            format!("{} / {}", report.iterations, report.rounds),
        ),
    ];
    if report.from_flat {
        convergence.push(row(
            "start",
            if report.flat_violations.is_empty() {
                "flattened state (Exp. 2)".to_string()
            } else {
                format!(
                    "flattened state (Exp. 2); over a threshold when flat: {}",
                    report.flat_violations.join(", ")
                )
            },
        ));
    }

    let s = &report.seconds;
    let timing = vec![row(
        "wall clock",
        format!(
            "{} s (setup {} s, solve {} s, writing {} s)",
            fmt_num(s.setup + s.solve + s.writing),
            fmt_num(s.setup),
            fmt_num(s.solve),
            fmt_num(s.writing)
        ),
    )];

    [
        ("fit", fit),
        ("lengths", lengths),
        ("overlaps", overlaps),
        ("convergence", convergence),
        ("timing", timing),
    ]
    .into_iter()
    .map(|(title, rows)| Section {
        title: title.to_string(),
        rows,
    })
    .collect()
}

/// Seconds per stage, for the timings table.
pub fn timings(s: &Seconds) -> Vec<(String, f64)> {
    vec![
        ("setup".into(), s.setup),
        ("solve".into(), s.solve),
        ("writing".into(), s.writing),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A report of two components stopped by `stop`, from its JSON as `ffdkit assemble` writes it.
    fn report(stop: serde_json::Value) -> Report {
        let parameters =
            serde_json::to_value(ffdkit_rsffd::project::Parameters::default()).unwrap();
        let component = |name: &str, pct: f64, rms: f64| {
            serde_json::json!({"name": name, "piece": name, "points": 10, "fixed": false,
                "initial_length": 1.0, "final_length": 1.0 + pct / 100.0, "length_change_pct": pct,
                "quality": {"coverage": 1.0 - rms, "rms_residual": rms, "elongation": 9.0,
                    "branches": 1, "outside": 0.0}})
        };
        let mut v = serde_json::json!({
            "components": [component("a", -0.7, 0.01), component("b", 0.3, 0.02)],
            "mean_distance_initial": 1.0, "mean_distance_final": 0.5,
            "constraint_cost_initial": 0.0, "constraint_cost_final": 0.0,
            "overlaps_initial": 0, "overlaps_final": 0, "iterations": 4, "rounds": 1,
            "seconds": {"setup": 1.0, "solve": 2.0, "writing": 0.5}, "parameters": parameters,
        });
        v.as_object_mut()
            .unwrap()
            .extend(stop.as_object().unwrap().clone());
        serde_json::from_value(v).unwrap()
    }

    #[test]
    fn the_stop_reads_in_words() {
        let converged = report(
            serde_json::json!({"converged": true, "stop_reason": "converged",
            "convergence_test": "zero_residual", "rounds_end": "settled"}),
        );
        assert_eq!(
            stop(&converged),
            "converged (zero residual; ε_reg settled over a round)"
        );
        let stalled = report(serde_json::json!({"converged": false, "stop_reason": "stalled"}));
        assert_eq!(stop(&stalled), "not converged: stalled");
        let rounds = report(serde_json::json!({"converged": false, "stop_reason": "max_rounds"}));
        assert_eq!(stop(&rounds), "not converged: overlap round limit reached");
    }

    #[test]
    fn the_worst_component_is_named_with_its_value() {
        let r = report(serde_json::json!({"converged": true, "stop_reason": "converged"}));
        let rows: Vec<(String, String)> = sections(&r).into_iter().flat_map(|s| s.rows).collect();
        let value = |label: &str| {
            rows.iter()
                .find(|(l, _)| l.starts_with(label))
                .map(|(_, v)| v.as_str())
                .unwrap_or_else(|| panic!("no row {label}"))
        };
        assert_eq!(value("largest length change"), "−0.70 % (a; band ±0.50 %)");
        assert_eq!(value("components outside"), "1 of 2 (a)");
        assert_eq!(value("ruled-surface fit"), "0.02000 input units (b)");
        assert_eq!(value("directrix coverage"), "0.9800 (b)");
        assert_eq!(value("ε_reg"), "1.000 → 0.5000 input units (−50 %)");
        assert_eq!(
            value("wall clock"),
            "3.500 s (setup 1.000 s, solve 2.000 s, writing 0.5000 s)"
        );
    }

    #[test]
    fn relative_changes_read_as_signed_percentages() {
        assert_eq!(relative(0.0444, 0.00354).as_deref(), Some("−92 %"));
        assert_eq!(relative(2.0, 2.01).as_deref(), Some("+0.5 %"));
        assert_eq!(relative(0.0, 1.0), None);
        assert_eq!(signed_pct(-0.194, 2), "−0.19 %");
        assert_eq!(change(0.15, 0.01), "0.1500 → 0.01000 input units (−93 %)");
    }
}
