//! Sizing's charts and page, from the consolidated `sizing.parquet`: the Pareto front of take-off
//! mass against mission energy per configuration, a carpet of mass over the first two swept
//! design variables, each kept sized aircraft's payload-range diagram, and the page's tables (the
//! lightest design of each configuration, the failures by kind). Reads results; computes
//! nothing but the front.

use super::plots::{figure, Panel, Series};
use super::report::escape;
use crate::mission::payload_range::Point;
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// The designs of a sizing run, as the charts read them.
#[derive(Debug, Clone, Default)]
pub struct Designs {
    pub aircraft: Vec<String>,
    pub converged: Vec<bool>,
    /// kg.
    pub mtow: Vec<f64>,
    /// kWh, main and reserve.
    pub energy: Vec<f64>,
    pub battery_kwh: Vec<f64>,
    pub reason: Vec<String>,
    /// The numeric swept parameters: (column, a value per design).
    pub swept: Vec<(String, Vec<f64>)>,
}

impl Designs {
    /// Reads a finished sizing run's `sizing.parquet`.
    pub fn read(dir: &Path) -> Result<Designs, String> {
        let path = dir.join("sizing.parquet");
        let err = |e: PolarsError| format!("{}: {e}", path.display());
        let open = || std::fs::File::open(&path).map_err(|e| format!("{}: {e}", path.display()));
        // Only the columns read (not each sized file's text).
        let schema = ParquetReader::new(open()?).schema().map_err(err)?;
        let wanted = ["aircraft", "converged", "mtow_kg", "mission_energy_kwh", "battery_kwh", "reason"];
        let columns: Vec<String> = schema
            .iter_names()
            .filter(|n| wanted.contains(&n.as_str()) || n.starts_with("p_"))
            .map(|n| n.to_string())
            .collect();
        let df = ParquetReader::new(open()?).with_columns(Some(columns)).finish().map_err(err)?;
        let text = |n: &str| super::aggregate::texts(&df, n, "sizing.parquet");
        let num = |n: &str| super::aggregate::floats(&df, n, "sizing.parquet");
        let swept = df
            .get_column_names()
            .iter()
            .filter(|n| n.starts_with("p_") && df.column(n).is_ok_and(|c| c.dtype() == &DataType::Float64))
            .map(|n| Ok((n.to_string(), num(n)?)))
            .collect::<Result<Vec<(String, Vec<f64>)>, String>>()?;
        // The design rules first: the carpet draws the first two.
        let mut swept = swept;
        swept.sort_by_key(|(n, _)| !n.starts_with("p_sizing_"));
        Ok(Designs {
            aircraft: text("aircraft")?,
            converged: super::aggregate::bools(&df, "converged", "sizing.parquet")?,
            mtow: num("mtow_kg")?,
            energy: num("mission_energy_kwh")?,
            battery_kwh: num("battery_kwh")?,
            reason: text("reason")?,
            swept,
        })
    }

    /// The configurations, in order of first appearance.
    fn configurations(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for a in &self.aircraft {
            if !out.contains(&a.as_str()) {
                out.push(a);
            }
        }
        out
    }

    /// The converged designs of `aircraft`.
    fn of<'a>(&'a self, aircraft: &'a str) -> impl Iterator<Item = usize> + 'a {
        (0..self.aircraft.len()).filter(move |&i| self.aircraft[i] == aircraft && self.converged[i])
    }
}

/// The points no other point beats in both coordinates (each to be least), by increasing x:
/// the Pareto front of two costs.
pub fn pareto(points: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> =
        (0..points.len()).filter(|&i| points[i].0.is_finite() && points[i].1.is_finite()).collect();
    order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(points[a].1.total_cmp(&points[b].1)));
    let mut front = Vec::new();
    let mut least = f64::INFINITY;
    for i in order {
        if points[i].1 < least {
            least = points[i].1;
            front.push(i);
        }
    }
    front
}

/// `plots/sizing_pareto.png`, `plots/sizing_carpet.png` (two swept variables or more) and
/// `plots/sizing_payload_range.png` (sized aircraft kept: (label, greatest payload, points)).
pub fn charts(dir: &Path, d: &Designs, diagrams: &[(String, f64, Vec<Point>)]) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = Vec::new();
    let configurations = d.configurations();
    // The front of each configuration, a panel each (each its own scale).
    let panels: Vec<Panel> = configurations
        .iter()
        .map(|a| {
            let idx: Vec<usize> = d.of(a).collect();
            let points: Vec<(f64, f64)> = idx.iter().map(|&i| (d.energy[i], d.mtow[i])).collect();
            let front: Vec<(f64, f64)> = pareto(&points).into_iter().map(|k| points[k]).collect();
            let name = format!("{} of {} closed designs", front.len(), idx.len());
            let panel = Panel::new(
                a,
                "mission energy, main and reserve (kWh)",
                "take-off mass (kg)",
                vec![Series::new(name, front)],
            );
            if idx.is_empty() {
                panel.noted("no design closed".into())
            } else {
                panel
            }
        })
        .collect();
    let cols = panels.len().min(3);
    figure(
        &dir.join("sizing_pareto.png"),
        "Pareto front: the designs no other beats in both mass and energy",
        &panels,
        cols,
    )?;
    written.push("sizing_pareto.png".to_string());
    // The carpet: mass over the first swept variable, a line per value of the second, the
    // others at the lightest design's values.
    if let [(x_name, xs), (l_name, ls), rest @ ..] = d.swept.as_slice() {
        let mut panels = Vec::new();
        for a in &configurations {
            let Some(best) = d.of(a).min_by(|&i, &j| d.mtow[i].total_cmp(&d.mtow[j])) else {
                panels.push(Panel::new(a, x_name, "take-off mass (kg)", Vec::new()).noted("no design closed".into()));
                continue;
            };
            let held = |i: usize| rest.iter().all(|(_, v)| v[i] == v[best]);
            let mut values: Vec<f64> = d.of(a).filter(|&i| held(i)).map(|i| ls[i]).collect();
            values.sort_by(f64::total_cmp);
            values.dedup();
            let series = values
                .iter()
                .map(|&v| {
                    let mut p: Vec<(f64, f64)> =
                        d.of(a).filter(|&i| held(i) && ls[i] == v).map(|i| (xs[i], d.mtow[i])).collect();
                    p.sort_by(|a, b| a.0.total_cmp(&b.0));
                    Series::new(format!("{l_name} = {v}"), p)
                })
                .collect();
            let others: Vec<String> = rest.iter().map(|(n, v)| format!("{n} = {}", v[best])).collect();
            let title = if others.is_empty() { a.to_string() } else { format!("{a}; {}", others.join(", ")) };
            panels.push(Panel::new(&title, x_name, "take-off mass (kg)", series));
        }
        figure(&dir.join("sizing_carpet.png"), "Sizing: take-off mass over two design variables", &panels, 1)?;
        written.push("sizing_carpet.png".to_string());
    }
    if !diagrams.is_empty() {
        let series = diagrams
            .iter()
            .take(12)
            .map(|(label, max, points)| {
                let mut p: Vec<(f64, f64)> = Vec::new();
                if points.first().is_some_and(|p| p.range.is_some()) {
                    p.push((0.0, *max));
                }
                p.extend(points.iter().filter_map(|q| Some((q.range? / 1e3, q.payload))));
                Series::new(label.clone(), p)
            })
            .collect();
        let panel = Panel::new("Payload against range, reserve kept", "range (km)", "payload (kg)", series);
        figure(&dir.join("sizing_payload_range.png"), "Sized aircraft: payload-range", &[panel], 1)?;
        written.push("sizing_payload_range.png".to_string());
    }
    Ok(written)
}

/// A reason's kind: its words, its numbers and bracketed detail left out.
fn kind(reason: &str) -> String {
    let mut out = String::new();
    let mut depth = 0;
    for c in reason.chars() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            _ if depth > 0 => {}
            c if c.is_ascii_digit() || c == '.' => {
                if !out.ends_with('#') {
                    out.push('#');
                }
            }
            c => out.push(c),
        }
    }
    out.split(':').take(2).collect::<Vec<_>>().join(":").trim().to_string()
}

/// The page's body: per configuration its designs, how many closed and its lightest, and the
/// failures counted by kind.
pub fn body(d: &Designs) -> String {
    let mut h = String::from(
        "<h2>Designs</h2>\n<table id=\"designs\"><tr><th>configuration</th><th>designs</th><th>closed</th>\
         <th>lightest, kg</th><th>its energy, kWh</th><th>its battery, kWh</th><th>its design variables</th></tr>\n",
    );
    for a in d.configurations() {
        let n = d.aircraft.iter().filter(|x| *x == a).count();
        let closed = d.of(a).count();
        let best = d.of(a).min_by(|&i, &j| d.mtow[i].total_cmp(&d.mtow[j]));
        let _ = write!(h, "<tr><td class=\"t\">{}</td><td>{n}</td><td>{closed}</td>", escape(a));
        match best {
            Some(i) => {
                let vars: Vec<String> = d.swept.iter().map(|(name, v)| format!("{name} = {}", v[i])).collect();
                let _ = writeln!(
                    h,
                    "<td>{:.1}</td><td>{:.1}</td><td>{:.1}</td><td class=\"t\">{}</td></tr>",
                    d.mtow[i],
                    d.energy[i],
                    d.battery_kwh[i],
                    escape(&vars.join(", "))
                );
            }
            None => h.push_str("<td></td><td></td><td></td><td class=\"t\">none closed</td></tr>\n"),
        }
    }
    h.push_str("</table>\n");
    let mut kinds: Vec<(String, usize)> = Vec::new();
    for (i, r) in d.reason.iter().enumerate().filter(|(i, r)| !d.converged[*i] && !r.is_empty()) {
        let k = format!("{}: {}", d.aircraft[i], kind(r));
        match kinds.iter_mut().find(|(x, _)| *x == k) {
            Some(e) => e.1 += 1,
            None => kinds.push((k, 1)),
        }
    }
    if !kinds.is_empty() {
        kinds.sort_by_key(|k| std::cmp::Reverse(k.1));
        h.push_str("<h2>Designs that did not close, by kind</h2>\n<ul>\n");
        for (k, n) in kinds.iter().take(30) {
            let _ = writeln!(h, "<li>{n} x {}</li>", escape(k));
        }
        h.push_str("</ul>\n<p>Each row of <code>sizing.parquet</code> gives its own reason in full.</p>\n");
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The front of four points: (3, 1) and (1, 3) beat (3, 3); (2, 2) beats neither and is
    /// beaten by none.
    #[test]
    fn the_front_holds_what_nothing_beats() {
        let p = [(3.0, 3.0), (3.0, 1.0), (1.0, 3.0), (2.0, 2.0), (f64::NAN, 0.0)];
        assert_eq!(pareto(&p), [2, 3, 1]);
    }

    #[test]
    fn a_reasons_kind_drops_its_numbers_and_detail() {
        assert_eq!(
            kind("at 2177 kg the main mission fails: blade_stall in transition_climb (65 steps from t = 69.7 s)"),
            "at # kg the main mission fails: blade_stall in transition_climb"
        );
    }
}
