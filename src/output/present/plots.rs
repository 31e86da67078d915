//! PNG charts of the figures the paper's studies show (plotters, with an embedded DejaVu Sans so
//! that text renders on any machine). Titled axes with units, one line per case, a legend.

use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// One line of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Points that are bounds, not values (a WAT edge above the masses searched): drawn as
    /// triangles at the bound, in the line's colour, never joined to it, with a key saying so.
    pub above: Vec<(f64, f64)>,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series { name: name.into(), points, above: Vec::new() }
    }
}

/// One chart: a panel of a figure.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Written across a panel with no line to draw: why it is empty.
    pub note: Option<String>,
    /// A level drawn across the panel, dashed, and its name (a certified mass).
    pub reference: Option<(String, f64)>,
}

impl Panel {
    pub fn new(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            note: None,
            reference: None,
        }
    }

    /// The panel with a dashed level `y` named `name` drawn across it.
    pub fn with_reference(self, name: String, y: f64) -> Self {
        Panel { reference: Some((name, y)), ..self }
    }

    /// The panel with `note` written across it when it has no line to draw.
    pub fn noted(self, note: String) -> Self {
        Panel { note: Some(note), ..self }
    }
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
        // A font that fails to load leaves charts without text rather than failing the run.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { lo.abs().max(1.0) * 0.05 };
    (lo - pad, hi + pad)
}

/// An axis label: whole numbers from 100 up (no "1500.0" run into its neighbour) on an axis
/// spanning 20 or more, else as many decimals as the axis's `span` needs to tell its ticks
/// apart (at most three), trailing zeros dropped.
fn tick(v: f64, span: f64) -> String {
    if v.abs() >= 100.0 {
        let decimals = if span >= 20.0 {
            0
        } else if span >= 2.0 {
            1
        } else {
            2
        };
        let s = format!("{v:.decimals$}");
        return if decimals == 0 { s } else { s.trim_end_matches('0').trim_end_matches('.').into() };
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// Writes a figure of `panels` (in a grid `cols` wide) to `path` as PNG.
pub fn figure(path: &Path, title: &str, panels: &[Panel], cols: usize) -> Result<(), String> {
    register_font();
    let cols = cols.max(1).min(panels.len().max(1));
    let rows = panels.len().div_ceil(cols);
    let size = ((520 * cols as u32).max(860), 400 * rows as u32 + 50);
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root.titled(title, ("sans-serif", 26)).map_err(|e| err(&e))?;
    let areas = root.split_evenly((rows, cols));
    for (area, panel) in areas.iter().zip(panels) {
        let all = || panel.series.iter().flat_map(|s| s.points.iter().chain(&s.above));
        let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let drawn = all().any(finite);
        let xs = range(all().map(|p| p.0));
        // (a reference level only where there is something to read against it)
        let reference = panel.reference.as_ref().filter(|_| drawn);
        let level = reference.map(|r| r.1);
        let ys = range(all().map(|p| p.1).chain(level));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v| tick(*v, xs.1 - xs.0))
            .y_label_formatter(&|v| tick(*v, ys.1 - ys.0))
            .x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(|e| err(&e))?;
        for (i, s) in panel.series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            // Break the line where a value is missing (an untrimmable speed, say).
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for &p in &s.points {
                if p.0.is_finite() && p.1.is_finite() {
                    runs.last_mut().expect("one run at least").push(p);
                } else if !runs.last().expect("one run at least").is_empty() {
                    runs.push(Vec::new());
                }
            }
            let mut first = true;
            for run in runs.into_iter().filter(|r| !r.is_empty()) {
                // (a value alone between gaps is a dot: a line of one point draws nothing)
                let alone = (run.len() == 1).then(|| Circle::new(run[0], 3, color.filled()));
                chart.draw_series(alone).map_err(|e| err(&e))?;
                let drawn = chart.draw_series(LineSeries::new(run, color.stroke_width(2))).map_err(|e| err(&e))?;
                if std::mem::take(&mut first) {
                    drawn
                        .label(s.name.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3)));
                }
            }
            let bounds = s.above.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite());
            let drawn = chart
                .draw_series(bounds.map(|p| TriangleMarker::new(p, 7, color.stroke_width(2))))
                .map_err(|e| err(&e))?;
            if first && !s.above.is_empty() {
                drawn
                    .label(s.name.clone())
                    .legend(move |(x, y)| TriangleMarker::new((x + 11, y), 6, color.stroke_width(2)));
            }
        }
        if panel.series.iter().any(|s| !s.above.is_empty()) {
            let at = (xs.0 + 0.02 * (xs.1 - xs.0), ys.0 + 0.04 * (ys.1 - ys.0));
            let key = "triangles: above the range searched (a bound, not a value)";
            chart.draw_series(std::iter::once(Text::new(key, at, ("sans-serif", 12)))).map_err(|e| err(&e))?;
        }
        if let Some((name, y)) = reference {
            let dashed = DashedLineSeries::new(vec![(xs.0, *y), (xs.1, *y)], 8, 5, BLACK.stroke_width(1));
            chart.draw_series(dashed).map_err(|e| err(&e))?;
            let at = (xs.0 + 0.02 * (xs.1 - xs.0), *y);
            chart.draw_series(std::iter::once(Text::new(name.clone(), at, ("sans-serif", 13)))).map_err(|e| err(&e))?;
        }
        // A legend only for lines drawn; an empty panel says why across it.
        if let (false, Some(note)) = (drawn, &panel.note) {
            let at = (xs.0 + 0.05 * (xs.1 - xs.0), 0.5 * (ys.0 + ys.1));
            chart.draw_series(std::iter::once(Text::new(note.clone(), at, ("sans-serif", 16)))).map_err(|e| err(&e))?;
        }
        if drawn && panel.series.iter().any(|s| !s.name.is_empty()) {
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn ticks_tell_their_neighbours_apart() {
        // A mass axis of 1,500 kg: whole kilograms; one of 3 kg: tenths (1631.5 beside 1632).
        assert_eq!(tick(1500.0, 1500.0), "1500");
        assert_eq!(tick(1631.5, 3.0), "1631.5");
        assert_eq!(tick(1632.0, 3.0), "1632");
        assert_eq!(tick(0.25, 1.0), "0.25");
    }
}
