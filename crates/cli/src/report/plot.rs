//! The report's plots, as SVG (for the HTML page) and PNG (for papers and slides).
//!
//! - [`Plot::Convergence`]: ε_reg (Eq. 13, mean correspondence distance) and the constraint cost
//!   per LM iteration [RS-FFD, Fig. 13 / 16];
//! - [`Plot::Distances`]: histogram of correspondence distances before and after [RS-FFD, Fig. 15];
//! - [`Plot::LengthChanges`]: per-component length change against the ±ξ_th band [RS-FFD, Table 2].
//!
//! Fonts: plotters' default text stack (`ttf`, font-kit) needs fontconfig and system fonts,
//! which a build or CI machine may not have. We enable only `ab_glyph` (pure Rust) and bundle a
//! 25 kB subset of DejaVu Sans (`assets/fonts/`, Bitstream Vera licence beside it, made by
//! `make_subset.sh`), so PNGs carry the same labels as the SVGs at a few seconds' compile cost.
//! Bars and histograms are drawn as rectangles on `f64` axes, so only `line_series` is needed
//! besides the two backends.

use std::sync::Once;

use anyhow::{Result, anyhow};
use ffdkit_geom::image::{Channels, Image};
use ffdkit_rsffd::assembly::solve::HistoryRow;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// The bundled font (see the module docs).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");
/// The family name the plots ask for.
const FAMILY: &str = "sans-serif";

/// Registers [`FONT`] with plotters once per process.
fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the bundled font parses"));
    });
}

/// One bar of the length-change plot.
#[derive(Debug, Clone, PartialEq)]
pub struct LengthChange {
    /// Component name.
    pub name: String,
    /// `100 · (ξ / ξ̃ − 1)`, percent.
    pub change_pct: f64,
}

/// A plot and its data.
#[derive(Debug, Clone, Copy)]
pub enum Plot<'a> {
    /// ε_reg and constraint cost per iteration (two stacked panels).
    Convergence(&'a [HistoryRow]),
    /// Histograms of correspondence distances (input units) before and after.
    Distances {
        /// Distances of the input state.
        before: &'a [f64],
        /// Distances of the result.
        after: &'a [f64],
    },
    /// Length change per component (percent) with the ±`threshold_pct` band shaded.
    LengthChanges {
        /// One bar per component, in order.
        components: &'a [LengthChange],
        /// ξ_th in percent (the paper's 0.5 %).
        threshold_pct: f64,
    },
}

/// Plot size in pixels (SVG user units).
const SIZE: (u32, u32) = (800, 480);
const BEFORE: RGBColor = RGBColor(230, 120, 30);
const AFTER: RGBColor = RGBColor(31, 119, 180);
const INSIDE: RGBColor = RGBColor(31, 119, 180);
const OUTSIDE: RGBColor = RGBColor(214, 39, 40);
const BAND: RGBColor = RGBColor(200, 235, 200);

type Drawn<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

impl Plot<'_> {
    /// The plot as an SVG document.
    pub fn svg(&self) -> Result<String> {
        register_font();
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
            self.draw(&root)
                .map_err(|e| anyhow!("drawing the SVG plot: {e}"))?;
            root.present()
                .map_err(|e| anyhow!("finishing the SVG plot: {e}"))?;
        }
        Ok(text)
    }

    /// The plot as an RGB image.
    pub fn png(&self) -> Result<Image> {
        register_font();
        let (w, h) = (SIZE.0 as usize, SIZE.1 as usize);
        let mut data = vec![255u8; w * h * 3];
        {
            let root = BitMapBackend::with_buffer(&mut data, SIZE).into_drawing_area();
            self.draw(&root)
                .map_err(|e| anyhow!("drawing the PNG plot: {e}"))?;
            root.present()
                .map_err(|e| anyhow!("finishing the PNG plot: {e}"))?;
        }
        Ok(Image {
            width: w,
            height: h,
            channels: Channels::Rgb,
            data,
        })
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn<DB> {
        root.fill(&WHITE)?;
        match *self {
            Plot::Convergence(rows) => convergence(root, rows),
            Plot::Distances { before, after } => distances(root, before, after),
            Plot::LengthChanges {
                components,
                threshold_pct,
            } => length_changes(root, components, threshold_pct),
        }
    }
}

/// `[lo, hi]` of the finite values, widened so that a constant series still has a range.
fn span(values: impl Iterator<Item = f64>, include_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    if include_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1.0) * 0.05
    };
    (
        if include_zero && lo == 0.0 {
            0.0
        } else {
            lo - pad
        },
        hi + pad,
    )
}

/// A chart on `f64` axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the series legend boxed at `position`.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
) -> Drawn<DB> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(label_font())
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()
}

fn label_font() -> TextStyle<'static> {
    (FAMILY, 15).into_font().into()
}

fn convergence<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[HistoryRow],
) -> Drawn<DB> {
    let (top, bottom) = root.split_vertically(SIZE.1 / 2);
    let last = rows.iter().map(|r| r.iteration).max().unwrap_or(1).max(1) as f64;
    let mean: fn(&HistoryRow) -> f64 = |r| r.mean_distance;
    let cost: fn(&HistoryRow) -> f64 = |r| r.constraint_cost;
    let panels = [
        (&top, "ε_reg (mean distance)", mean, AFTER),
        (&bottom, "constraint cost", cost, OUTSIDE),
    ];
    for (area, name, value, colour) in panels {
        let (lo, hi) = span(rows.iter().map(value), true);
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(34)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..last, lo..hi)?;
        chart
            .configure_mesh()
            .x_label_formatter(&|x| format!("{x:.0}"))
            .x_desc("iteration")
            .y_desc(name)
            .label_style(label_font())
            .axis_desc_style(label_font())
            .draw()?;
        chart
            .draw_series(LineSeries::new(
                rows.iter().map(|r| (r.iteration as f64, value(r))),
                colour.stroke_width(2),
            ))?
            .label(name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
        legend(&mut chart, SeriesLabelPosition::MiddleRight)?;
    }
    Ok(())
}

/// Number of histogram bins.
const BINS: usize = 30;

fn distances<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    before: &[f64],
    after: &[f64],
) -> Drawn<DB> {
    let (_, top) = span(before.iter().chain(after).copied(), true);
    let width = top / BINS as f64;
    let counts = |d: &[f64]| {
        let mut c = [0usize; BINS];
        for &v in d.iter().filter(|v| v.is_finite()) {
            c[((v / width) as usize).min(BINS - 1)] += 1;
        }
        c
    };
    let (cb, ca) = (counts(before), counts(after));
    let peak = cb.iter().chain(&ca).copied().max().unwrap_or(0).max(1) as f64;
    let mut chart = ChartBuilder::on(root)
        .margin(10)
        .caption("correspondence distances", label_font())
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..top, 0.0..peak * 1.08)?;
    chart
        .configure_mesh()
        .y_label_formatter(&|y| format!("{y:.0}"))
        .x_desc("distance (input units)")
        .y_desc("pairs")
        .label_style(label_font())
        .axis_desc_style(label_font())
        .draw()?;
    for (name, c, colour) in [("before", cb, BEFORE), ("after", ca, AFTER)] {
        chart
            .draw_series(
                c.iter()
                    .enumerate()
                    .filter(|(_, n)| **n > 0)
                    .map(|(k, &n)| {
                        let x0 = k as f64 * width;
                        Rectangle::new(
                            [(x0, 0.0), (x0 + width, n as f64)],
                            colour.mix(0.55).filled(),
                        )
                    }),
            )?
            .label(name)
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 16, y + 5)], colour.mix(0.55).filled())
            });
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

fn length_changes<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    components: &[LengthChange],
    threshold_pct: f64,
) -> Drawn<DB> {
    let th = threshold_pct.abs();
    let (lo, hi) = span(
        components
            .iter()
            .map(|c| c.change_pct)
            .chain([-1.5 * th, 1.5 * th]),
        true,
    );
    let n = components.len().max(1);
    let mut chart = ChartBuilder::on(root)
        .margin(10)
        .caption(
            format!("length change per component, band ±{th:.2} %"),
            label_font(),
        )
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, lo..hi)?;
    chart.draw_series([Rectangle::new(
        [(-0.5, -th), (n as f64 - 0.5, th)],
        BAND.filled(),
    )])?;
    let name_of = |x: &f64| {
        let k = x.round();
        if (x - k).abs() < 1e-6 && k >= 0.0 {
            components
                .get(k as usize)
                .map(|c| c.name.clone())
                .unwrap_or_default()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n.min(40))
        .x_label_formatter(&name_of)
        .x_desc("component")
        .y_desc("length change (%)")
        .label_style(label_font())
        .axis_desc_style(label_font())
        .draw()?;
    chart.draw_series(components.iter().enumerate().map(|(k, c)| {
        let colour = if c.change_pct.abs() <= th {
            INSIDE
        } else {
            OUTSIDE
        };
        let x = k as f64;
        Rectangle::new([(x - 0.35, 0.0), (x + 0.35, c.change_pct)], colour.filled())
    }))?;
    for (y, label) in [
        (th, format!("+ξ_th = {th:.2} %")),
        (-th, format!("−ξ_th = −{th:.2} %")),
    ] {
        chart
            .draw_series(LineSeries::new(
                [(-0.5, y), (n as f64 - 0.5, y)],
                RGBColor(40, 120, 40).stroke_width(1),
            ))?
            .label(label)
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RGBColor(40, 120, 40)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history() -> Vec<HistoryRow> {
        (0..20)
            .map(|i| HistoryRow {
                iteration: i,
                mean_distance: 0.2 * (-(i as f64) / 4.0).exp(),
                constraint_cost: 0.01 * i as f64,
                overlaps: 20 - i,
            })
            .collect()
    }

    fn changes() -> Vec<LengthChange> {
        [("p01", 0.1), ("p02", -0.3), ("p03", 0.9)]
            .map(|(n, c)| LengthChange {
                name: n.into(),
                change_pct: c,
            })
            .to_vec()
    }

    /// Distinct RGB colours in an image.
    fn colours(img: &Image) -> usize {
        let mut c: Vec<&[u8]> = img.data.chunks(3).collect();
        c.sort();
        c.dedup();
        c.len()
    }

    #[test]
    fn svg_plots_carry_their_series_and_labels() {
        let h = history();
        let svg = Plot::Convergence(&h).svg().unwrap();
        for needle in [
            "<svg",
            "ε_reg (mean distance)",
            "constraint cost",
            "iteration",
            "<polyline",
        ] {
            assert!(svg.contains(needle), "convergence SVG lacks {needle}");
        }
        let before = [0.5, 0.4, 0.45, 0.3];
        let after = [0.01, 0.02, 0.015, 0.05];
        let svg = Plot::Distances {
            before: &before,
            after: &after,
        }
        .svg()
        .unwrap();
        assert!(svg.contains("before") && svg.contains("after") && svg.contains("<rect"));
        let c = changes();
        let svg = Plot::LengthChanges {
            components: &c,
            threshold_pct: 0.5,
        }
        .svg()
        .unwrap();
        for needle in ["p01", "p02", "p03", "+ξ_th = 0.50 %", "length change (%)"] {
            assert!(svg.contains(needle), "length SVG lacks {needle}");
        }
        // p03 leaves the band: its bar is red, the others blue.
        assert!(svg.contains("#D62728") || svg.to_ascii_lowercase().contains("#d62728"));
    }

    #[test]
    fn png_plots_are_not_blank() {
        let h = history();
        let c = changes();
        let d = [0.1, 0.2];
        for plot in [
            Plot::Convergence(&h),
            Plot::Distances {
                before: &d,
                after: &d,
            },
            Plot::LengthChanges {
                components: &c,
                threshold_pct: 0.5,
            },
        ] {
            let img = plot.png().unwrap();
            assert_eq!((img.width, img.height), (800, 480));
            // Lines, bars, anti-aliased text: many colours, not a white sheet.
            assert!(colours(&img) > 20, "{plot:?} looks blank");
            let dark = img
                .data
                .chunks(3)
                .filter(|p| p.iter().all(|&c| c < 80))
                .count();
            assert!(dark > 500, "{plot:?}: too little text/axis ink ({dark} px)");
        }
    }

    #[test]
    fn empty_data_still_draws_axes() {
        let svg = Plot::Convergence(&[]).svg().unwrap();
        assert!(svg.contains("iteration"));
        let svg = Plot::Distances {
            before: &[],
            after: &[],
        }
        .svg()
        .unwrap();
        assert!(svg.contains("pairs"));
    }
}
