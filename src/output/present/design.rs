//! Sizing's charts and page, from the consolidated `sizing.parquet`: the Pareto front of take-off
//! mass against mission energy per configuration, a carpet of mass over the first two swept
//! design variables, each kept sized aircraft's payload-range diagram, and the page's tables (the
//! lightest design of each configuration, the failures by kind). Reads results a slice at a
//! time; computes nothing but the front.

use super::plots::{figure, Panel, Series};
use super::report::escape;
use crate::mission::payload_range::Point;
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// The lightest closed design of a configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Lightest {
    /// kg.
    pub mtow: f64,
    /// kWh: the mission's (main and reserve) and the battery's.
    pub energy: f64,
    pub battery_kwh: f64,
    /// Its value of each swept parameter, in `Designs::swept` order.
    pub vars: Vec<f64>,
}

/// One configuration's designs, as the page and charts read them.
#[derive(Debug, Clone, Default)]
pub struct Configuration {
    pub name: String,
    pub designs: usize,
    pub closed: usize,
    pub lightest: Option<Lightest>,
    /// Its Pareto front of (mission energy kWh, take-off mass kg), by increasing energy.
    pub front: Vec<(f64, f64)>,
    /// The carpet's designs: (first swept, second swept, take-off mass kg), every other swept
    /// parameter at the lightest design's value.
    pub carpet: Vec<(f64, f64, f64)>,
}

/// A sizing run's designs summarised, read from `sizing.parquet` a slice of rows at a time (its
/// memory bounded by a slice and the fronts, however many designs the run has).
#[derive(Debug, Clone, Default)]
pub struct Designs {
    /// In order of first appearance.
    pub configurations: Vec<Configuration>,
    /// The numeric swept parameters' columns, the design rules first.
    pub swept: Vec<String>,
    /// The designs that did not close, counted by configuration and kind, most first.
    pub kinds: Vec<(String, usize)>,
}

/// Rows read at a time.
const SLICE: usize = 32_768;

/// One slice's columns.
struct Rows {
    aircraft: Vec<String>,
    converged: Vec<bool>,
    mtow: Vec<f64>,
    energy: Vec<f64>,
    battery_kwh: Vec<f64>,
    reason: Vec<String>,
    swept: Vec<Vec<f64>>,
}

impl Designs {
    /// Reads a finished sizing run's `sizing.parquet`: a pass for the counts, fronts, lightest
    /// designs and failures, and one for the carpets (which need the lightest first).
    pub fn read(dir: &Path) -> Result<Designs, String> {
        let path = dir.join("sizing.parquet");
        let err = |e: PolarsError| format!("{}: {e}", path.display());
        let file = std::fs::File::open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut reader = ParquetReader::new(file);
        let schema = reader.schema().map_err(err)?;
        let height = reader.num_rows().map_err(err)?;
        let mut swept: Vec<String> = schema
            .iter()
            .filter(|(n, f)| n.starts_with("p_") && f.dtype == polars::prelude::ArrowDataType::Float64)
            .map(|(n, _)| n.to_string())
            .collect();
        // The design rules first: the carpet draws the first two.
        swept.sort_by_key(|n| !n.starts_with("p_sizing_"));
        let lf =
            LazyFrame::scan_parquet(PlRefPath::new(path.to_string_lossy().to_string()), ScanArgsParquet::default())
                .map_err(err)?;
        let slice = |offset: usize| -> Result<Rows, String> {
            let mut cols: Vec<Expr> =
                ["aircraft", "converged", "mtow_kg", "mission_energy_kwh", "battery_kwh", "reason"]
                    .iter()
                    .map(|n| col(*n))
                    .collect();
            cols.extend(swept.iter().map(|n| col(n.as_str())));
            let df = lf.clone().slice(offset as i64, SLICE as IdxSize).select(cols).collect().map_err(err)?;
            let what = "sizing.parquet";
            Ok(Rows {
                aircraft: super::aggregate::texts(&df, "aircraft", what)?,
                converged: super::aggregate::bools(&df, "converged", what)?,
                mtow: super::aggregate::floats(&df, "mtow_kg", what)?,
                energy: super::aggregate::floats(&df, "mission_energy_kwh", what)?,
                battery_kwh: super::aggregate::floats(&df, "battery_kwh", what)?,
                reason: super::aggregate::texts(&df, "reason", what)?,
                swept: swept.iter().map(|n| super::aggregate::floats(&df, n, what)).collect::<Result<_, _>>()?,
            })
        };
        let mut d = Designs { swept: swept.clone(), ..Designs::default() };
        let at = |d: &mut Designs, name: &str| -> usize {
            match d.configurations.iter().position(|c| c.name == name) {
                Some(k) => k,
                None => {
                    d.configurations.push(Configuration { name: name.to_string(), ..Configuration::default() });
                    d.configurations.len() - 1
                }
            }
        };
        for offset in (0..height).step_by(SLICE) {
            let r = slice(offset)?;
            let mut candidates: Vec<Vec<(f64, f64)>> = d.configurations.iter().map(|c| c.front.clone()).collect();
            for i in 0..r.aircraft.len() {
                let k = at(&mut d, &r.aircraft[i]);
                candidates.resize(d.configurations.len(), Vec::new());
                let c = &mut d.configurations[k];
                c.designs += 1;
                if !r.converged[i] {
                    if !r.reason[i].is_empty() {
                        let key = format!("{}: {}", r.aircraft[i], kind(&r.reason[i]));
                        match d.kinds.iter_mut().find(|(x, _)| *x == key) {
                            Some(e) => e.1 += 1,
                            None => d.kinds.push((key, 1)),
                        }
                    }
                    continue;
                }
                c.closed += 1;
                candidates[k].push((r.energy[i], r.mtow[i]));
                if c.lightest.as_ref().is_none_or(|l| r.mtow[i] < l.mtow) {
                    c.lightest = Some(Lightest {
                        mtow: r.mtow[i],
                        energy: r.energy[i],
                        battery_kwh: r.battery_kwh[i],
                        vars: r.swept.iter().map(|v| v[i]).collect(),
                    });
                }
            }
            for (c, p) in d.configurations.iter_mut().zip(candidates) {
                c.front = pareto(&p).into_iter().map(|k| p[k]).collect();
            }
        }
        d.kinds.sort_by_key(|k| std::cmp::Reverse(k.1));
        if d.swept.len() >= 2 {
            for offset in (0..height).step_by(SLICE) {
                let r = slice(offset)?;
                for i in (0..r.aircraft.len()).filter(|&i| r.converged[i]) {
                    let Some(c) = d.configurations.iter_mut().find(|c| c.name == r.aircraft[i]) else { continue };
                    let Some(l) = &c.lightest else { continue };
                    if (2..r.swept.len()).all(|j| r.swept[j][i] == l.vars[j]) {
                        c.carpet.push((r.swept[0][i], r.swept[1][i], r.mtow[i]));
                    }
                }
            }
        }
        Ok(d)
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
    let none = |p: Panel, c: &Configuration| if c.closed == 0 { p.noted("no design closed".into()) } else { p };
    // The front of each configuration, a panel each (each its own scale).
    let panels: Vec<Panel> = d
        .configurations
        .iter()
        .map(|c| {
            let name = format!("{} of {} closed designs", c.front.len(), c.closed);
            let series = vec![Series::new(name, c.front.clone())];
            none(Panel::new(&c.name, "mission energy, main and reserve (kWh)", "take-off mass (kg)", series), c)
        })
        .collect();
    let cols = panels.len().min(3);
    let title = "Pareto front: the designs no other beats in both mass and energy";
    figure(&dir.join("sizing_pareto.png"), title, &panels, cols)?;
    written.push("sizing_pareto.png".to_string());
    // The carpet: mass over the first swept variable, a line per value of the second, the
    // others at the lightest design's values.
    if let [x_name, l_name, rest @ ..] = d.swept.as_slice() {
        let panels: Vec<Panel> = d
            .configurations
            .iter()
            .map(|c| {
                let mut values: Vec<f64> = c.carpet.iter().map(|p| p.1).collect();
                values.sort_by(f64::total_cmp);
                values.dedup();
                let series = values
                    .iter()
                    .map(|&v| {
                        let mut p: Vec<(f64, f64)> = c.carpet.iter().filter(|p| p.1 == v).map(|p| (p.0, p.2)).collect();
                        p.sort_by(|a, b| a.0.total_cmp(&b.0));
                        Series::new(format!("{l_name} = {v}"), p)
                    })
                    .collect();
                let others: Vec<String> = match &c.lightest {
                    Some(l) => rest.iter().zip(&l.vars[2..]).map(|(n, v)| format!("{n} = {v}")).collect(),
                    None => Vec::new(),
                };
                let title =
                    if others.is_empty() { c.name.clone() } else { format!("{}; {}", c.name, others.join(", ")) };
                none(Panel::new(&title, x_name, "take-off mass (kg)", series), c)
            })
            .collect();
        figure(&dir.join("sizing_carpet.png"), "Sizing: take-off mass over two design variables", &panels, 1)?;
        written.push("sizing_carpet.png".to_string());
    }
    if !diagrams.is_empty() {
        let lines: Vec<(String, f64, &[Point])> =
            diagrams.iter().map(|(label, max, points)| (label.clone(), *max, points.as_slice())).collect();
        super::figures::payload_range(&dir.join("sizing_payload_range.png"), "Sized aircraft: payload-range", &lines)?;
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
    // (the level law's hint, the same on every row held level, left out)
    let out = out.split("; held level").next().unwrap_or("");
    out.split(':').take(3).collect::<Vec<_>>().join(":").trim().to_string()
}

/// The page's body: per configuration its designs, how many closed and its lightest, and the
/// failures counted by kind.
pub fn body(d: &Designs) -> String {
    let mut h = String::from(
        "<h2>Designs</h2>\n<table id=\"designs\"><tr><th>configuration</th><th>designs</th><th>closed</th>\
         <th>lightest, kg</th><th>its energy, kWh</th><th>its battery, kWh</th><th>its design variables</th></tr>\n",
    );
    for c in &d.configurations {
        let _ = write!(h, "<tr><td class=\"t\">{}</td><td>{}</td><td>{}</td>", escape(&c.name), c.designs, c.closed);
        match &c.lightest {
            Some(l) => {
                let vars: Vec<String> = d.swept.iter().zip(&l.vars).map(|(n, v)| format!("{n} = {v}")).collect();
                let _ = writeln!(
                    h,
                    "<td>{:.1}</td><td>{:.1}</td><td>{:.1}</td><td class=\"t\">{}</td></tr>",
                    l.mtow,
                    l.energy,
                    l.battery_kwh,
                    escape(&vars.join(", "))
                );
            }
            None => h.push_str("<td></td><td></td><td></td><td class=\"t\">none closed</td></tr>\n"),
        }
    }
    h.push_str("</table>\n");
    if !d.kinds.is_empty() {
        h.push_str("<h2>Designs that did not close, by kind</h2>\n<ul>\n");
        for (k, n) in d.kinds.iter().take(30) {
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
            kind(
                "at 2177 kg the main mission fails: no_trim in cruise (3 steps); held level (the paper's attitude): \
                  attitude = \"solved\" takes the pitch as a trim variable and may trim it"
            ),
            "at # kg the main mission fails: no_trim in cruise"
        );
        assert_eq!(
            kind("at 2177 kg the main mission fails: blade_stall in transition_climb (65 steps from t = 69.7 s)"),
            "at # kg the main mission fails: blade_stall in transition_climb"
        );
    }
}
