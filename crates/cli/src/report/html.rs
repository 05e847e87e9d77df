//! [`ReportData`] → one self-contained HTML page: inline CSS, PNGs as data URIs, SVG plots inline,
//! the viewer's data as base64 arrays in a JSON script block and `viewer.js` inlined.

use std::fmt::Write;

use super::{FigureBody, ReportData, RunKind, Viewer, base64, fmt_num};

/// The WebGL viewer (see the file's header for why it is not three.js).
const VIEWER_JS: &str = include_str!("viewer.js");

/// The pages' shared style sheet.
pub(crate) const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1200px;color:#222;padding:0 1em}\
h1{font-size:1.6em}h2{font-size:1.2em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}\
th{background:#f2f2f2}td:first-child,th:first-child{text-align:left}tr.flag td{background:#fde2e2}\
.figs{display:flex;flex-wrap:wrap;gap:1em}figure{margin:0;flex:0 1 560px;min-width:0}figure img,figure svg{width:100%;height:auto;border:1px solid #ddd}\
figcaption{font-size:.9em;color:#555}#ffdkit-viewer{width:100%;height:560px;border:1px solid #ccc;display:block;cursor:grab}\
#ffdkit-viewer-states button{margin:.3em .3em .3em 0}.note{color:#8a5a00}";

/// Escapes `&`, `<`, `>`, `"` and `'` for HTML text and attributes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A two-column key/value table.
fn pairs(out: &mut String, rows: &[(String, String)]) {
    out.push_str("<table>");
    for (k, v) in rows {
        let _ = write!(out, "<tr><td>{}</td><td>{}</td></tr>", escape(k), escape(v));
    }
    out.push_str("</table>");
}

/// The viewer's data as JSON, safe inside a `<script>` element.
fn viewer_json(viewer: &Viewer) -> String {
    let states: Vec<_> = viewer
        .states
        .iter()
        .map(|s| {
            let objects: Vec<_> = s
                .objects
                .iter()
                .map(|o| {
                    let pos: Vec<u8> = o.positions.iter().flat_map(|c| c.to_le_bytes()).collect();
                    let tri: Vec<u8> = o.triangles.iter().flat_map(|c| c.to_le_bytes()).collect();
                    serde_json::json!({
                        "name": o.name, "colour": o.colour,
                        "positions": base64(&pos), "triangles": base64(&tri),
                    })
                })
                .collect();
            serde_json::json!({ "name": s.name, "objects": objects })
        })
        .collect();
    serde_json::json!({ "states": states })
        .to_string()
        .replace("</", "<\\/")
}

/// The whole page.
pub fn page(data: &ReportData) -> String {
    let mut out = String::new();
    let kind = match data.kind {
        RunKind::Assembly => "assembly",
        RunKind::Vdm => "view-dependent model",
    };
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>\
         <h1>{}</h1><p>ffdkit {} · {kind} run in <code>{}</code></p>",
        escape(&data.title),
        escape(&data.title),
        env!("CARGO_PKG_VERSION"),
        escape(&data.run_dir.display().to_string()),
    );
    if !data.summary.is_empty() {
        out.push_str("<h2>Results</h2>");
        for section in &data.summary {
            if !section.title.is_empty() {
                let _ = write!(out, "<h3>{}</h3>", escape(&section.title));
            }
            pairs(&mut out, &section.rows);
        }
    }
    if let Some(t) = &data.table {
        let _ = write!(out, "<h2>{}</h2><table><tr>", escape(&t.caption));
        for h in &t.header {
            let _ = write!(out, "<th>{}</th>", escape(h));
        }
        out.push_str("</tr>");
        for (row, &flag) in t
            .rows
            .iter()
            .zip(t.flagged.iter().chain(std::iter::repeat(&false)))
        {
            out.push_str(if flag { "<tr class=\"flag\">" } else { "<tr>" });
            for c in row {
                let _ = write!(out, "<td>{}</td>", escape(c));
            }
            out.push_str("</tr>");
        }
        out.push_str("</table>");
    }
    if let Some(v) = &data.viewer {
        let _ = write!(
            out,
            "<h2>3D viewer</h2><div id=\"ffdkit-viewer-states\"></div><canvas id=\"ffdkit-viewer\"></canvas>\
             <p id=\"ffdkit-viewer-status\">loading…</p>\
             <script type=\"application/json\" id=\"ffdkit-viewer-data\">{}</script><script>{VIEWER_JS}</script>",
            viewer_json(v)
        );
    }
    if !data.figures.is_empty() {
        out.push_str("<h2>Pictures and plots</h2><div class=\"figs\">");
        for f in &data.figures {
            out.push_str("<figure>");
            match &f.body {
                FigureBody::Png(bytes) => {
                    let _ = write!(
                        out,
                        "<img alt=\"{}\" src=\"data:image/png;base64,{}\">",
                        escape(&f.caption),
                        base64(bytes)
                    );
                }
                // plotters writes a bare <svg> element (no XML prolog): inline it as is.
                FigureBody::Plot { svg, .. } => out.push_str(svg),
            }
            let _ = write!(
                out,
                "<figcaption>{}</figcaption></figure>",
                escape(&f.caption)
            );
        }
        out.push_str("</div>");
    }
    if !data.parameters.is_empty() {
        out.push_str("<h2>Parameters</h2>");
        pairs(&mut out, &data.parameters);
    }
    if !data.timings.is_empty() {
        out.push_str("<h2>Timings</h2>");
        let rows: Vec<(String, String)> = data
            .timings
            .iter()
            .map(|(k, s)| (k.clone(), format!("{} s", fmt_num(*s))))
            .collect();
        pairs(&mut out, &rows);
    }
    if !data.notes.is_empty() {
        out.push_str("<h2>Notes</h2><ul>");
        for n in &data.notes {
            let _ = write!(out, "<li class=\"note\">{}</li>", escape(n));
        }
        out.push_str("</ul>");
    }
    out.push_str(IMAGES_DECODED);
    out.push_str("</body></html>\n");
    out
}

/// A script that marks on `<body data-images="OK/ALL">` how many of the page's images the
/// browser decoded, for the headless-browser checks (scripts/report_browser_test.sh).
pub(crate) const IMAGES_DECODED: &str = "<script>window.addEventListener('load',function(){\
    var im=document.images,ok=0;for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)ok++;}\
    document.body.dataset.images=ok+'/'+im.length;});</script>";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{Figure, Section, Table, ViewerObject, ViewerState};
    use std::path::PathBuf;

    #[test]
    fn page_escapes_text_and_embeds_everything() {
        let data = ReportData {
            title: "run <1> & \"two\"".into(),
            kind: RunKind::Vdm,
            run_dir: PathBuf::from("/tmp/x"),
            summary: vec![Section {
                title: "fit <".into(),
                rows: vec![("iou".into(), "0.99".into())],
            }],
            parameters: vec![("grid".into(), "16".into())],
            figures: vec![
                Figure {
                    name: "a".into(),
                    caption: "a png".into(),
                    body: FigureBody::Png(vec![1, 2, 3]),
                },
                Figure {
                    name: "b".into(),
                    caption: "a plot".into(),
                    body: FigureBody::Plot {
                        svg: "<svg id=\"s\"></svg>".into(),
                        png: vec![],
                    },
                },
            ],
            table: Some(Table {
                caption: "T".into(),
                header: vec!["name".into()],
                rows: vec![vec!["p</td>".into()]],
                flagged: vec![true],
            }),
            timings: vec![("solve".into(), 1.5)],
            viewer: Some(Viewer {
                states: vec![ViewerState {
                    name: "after".into(),
                    objects: vec![ViewerObject {
                        name: "</script>".into(),
                        colour: [1, 2, 3],
                        positions: vec![1.0, 2.0, 3.0],
                        triangles: vec![],
                    }],
                }],
            }),
            notes: vec!["no inputs".into()],
        };
        let html = page(&data);
        assert!(html.contains("<title>run &lt;1&gt; &amp; &quot;two&quot;</title>"));
        assert!(html.contains("src=\"data:image/png;base64,AQID\""));
        assert!(html.contains("<svg id=\"s\"></svg>"));
        assert!(html.contains("<tr class=\"flag\"><td>p&lt;/td&gt;</td></tr>"));
        assert!(html.contains("1.500 s"));
        assert!(html.contains("<h3>fit &lt;</h3><table><tr><td>iou</td><td>0.99</td></tr>"));
        // 1.0, 2.0, 3.0 as f32 little-endian, base64.
        assert!(html.contains("\"positions\":\"AACAPwAAAEAAAEBA\""));
        assert_eq!(
            html.matches("</script>").count(),
            3,
            "a name closed the data block early"
        );
        assert!(html.contains("getContext(\"webgl\""));
        assert!(
            !html.contains("http://") && !html.contains("https://"),
            "the page must not fetch anything"
        );
    }
}
