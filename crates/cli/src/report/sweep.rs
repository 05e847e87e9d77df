//! `DIR/index.html` of an `ffdkit sweep`: the alternative restorations side by side, each a
//! thumbnail from one shared camera with its settings, `ε_reg`, lengths, overlaps and a link to its
//! own report, then the distances between alternatives. Self-contained like every report page.

use std::fmt::Write;

use ffdkit_rsffd::assembly::report::Report;

use super::html::{IMAGES_DECODED, STYLE, escape};
use super::{base64, fmt_num};

/// One alternative as the page shows it.
#[derive(Debug, Clone)]
pub struct AlternativeCard {
    /// Its folder under the sweep directory (also its name).
    pub name: String,
    /// What differs from the project, in words.
    pub label: String,
    /// Its assembly report.
    pub report: Report,
    /// PNG thumbnail bytes (every alternative from the same camera and framing).
    pub thumbnail: Vec<u8>,
    /// Whether `NAME/report.html` exists to link to.
    pub has_report: bool,
}

/// The whole page: `scanned` is the thumbnail of the scanned state from the same camera;
/// `distances[i][j]` the RMS distance between alternatives `i` and `j` (input units);
/// `spread` the largest distance of a point from the mean of all alternatives (the top of the
/// thumbnails' colour scale).
pub fn page(
    project: &str,
    scanned: &[u8],
    cards: &[AlternativeCard],
    distances: &[Vec<f64>],
    spread: f64,
) -> String {
    let mut out = String::new();
    let title = format!("ffdkit sweep: {project}");
    let _ = write!(
        out,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\
         <style>{STYLE}.alts{{display:flex;flex-wrap:wrap;gap:1em}}\
         .alternative{{flex:0 1 360px;border:1px solid #ccc;padding:.5em}}\
         .alternative img{{width:100%;height:auto;border:1px solid #ddd}}\
         .alternative table{{width:100%}}.bad{{color:#b00000;font-weight:bold}}</style></head><body>",
        escape(&title)
    );
    let _ = write!(
        out,
        "<h1>{}</h1><p>{} alternative restorations of one project, each solved from the same \
         setup with the constraint settings named on its card (the paper's Exp. 1 asks whether \
         alternative overall shapes can be obtained; the solution is not unique). Every picture \
         is taken from the same camera; in the alternatives' pictures each point is coloured by \
         its distance from the mean of all alternatives (viridis, 0 at the bottom of the bar to \
         {} at the top, the project's units): where the settings disagree. Lower \
         ε<sub>reg</sub> closes the gaps better; a length change outside its band (red) means \
         the constraint let the timber stretch.</p>",
        escape(&title),
        cards.len(),
        fmt_num(spread)
    );
    let _ = write!(
        out,
        "<h2>Scanned state</h2><p>Coloured by component.</p><figure class=\"scanned\" style=\"max-width:360px\">\
         <img alt=\"scanned state\" src=\"data:image/png;base64,{}\"></figure>",
        base64(scanned)
    );
    out.push_str("<h2>Alternatives</h2><div class=\"alts\">");
    for c in cards {
        let r = &c.report;
        let band = 100.0 * r.parameters.total_elasticity;
        let worst = r
            .components
            .iter()
            .map(|x| x.length_change_pct.abs())
            .fold(0.0, f64::max);
        let fall = if r.mean_distance_initial > 0.0 {
            100.0 * (1.0 - r.mean_distance_final / r.mean_distance_initial)
        } else {
            0.0
        };
        let name = escape(&c.name);
        let heading = if c.has_report {
            format!("<a href=\"{name}/report.html\">{name}</a>")
        } else {
            name.clone()
        };
        let length_class = if worst > band { " class=\"bad\"" } else { "" };
        let _ = write!(
            out,
            "<div class=\"alternative\" data-name=\"{name}\"><h3>{heading}</h3><p>{}</p>\
             <img alt=\"{name}\" src=\"data:image/png;base64,{}\"><table>\
             <tr><td>ε<sub>reg</sub> scanned → restored</td><td>{} → {} (−{} %)</td></tr>\
             <tr><td>largest length change (band ±{} %)</td><td{length_class}>{} %</td></tr>\
             <tr><td>overlapping pairs</td><td>{} → {}</td></tr>\
             <tr><td>iterations, stop</td><td>{}, {}</td></tr></table></div>",
            escape(&c.label),
            base64(&c.thumbnail),
            fmt_num(r.mean_distance_initial),
            fmt_num(r.mean_distance_final),
            fmt_num(fall),
            fmt_num(band),
            fmt_num(worst),
            r.overlaps_initial,
            r.overlaps_final,
            r.iterations,
            escape(&r.stop_reason),
        );
    }
    out.push_str("</div>");
    out.push_str(
        "<h2>Distances between alternatives</h2><p>RMS distance between the restored points of \
         two alternatives (same points, the project's units): how far apart the shapes the \
         settings allow are.</p><table class=\"distances\"><tr><th></th>",
    );
    for c in cards {
        let _ = write!(out, "<th>{}</th>", escape(&c.name));
    }
    out.push_str("</tr>");
    for (c, row) in cards.iter().zip(distances) {
        let _ = write!(out, "<tr><td>{}</td>", escape(&c.name));
        for d in row {
            let _ = write!(out, "<td>{}</td>", fmt_num(*d));
        }
        out.push_str("</tr>");
    }
    out.push_str("</table>");
    out.push_str(IMAGES_DECODED);
    out.push_str("</body></html>\n");
    out
}
