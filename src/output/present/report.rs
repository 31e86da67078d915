//! `report.html`: one self-contained page a person reads the morning after a run: the fleet
//! table, the failures with their reasons, the charts (inlined as base64 PNG), the provenance
//! (pipeline, catalog hashes, version, settings), and, once `evtol compare` has run, the
//! comparison. No script, no network: styles inline, images inline.

use super::table::Shown;
use crate::output::write::manifest::{read_complete, Manifest};
use base64::Engine as _;
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// The text of the last comparison with this run as NEW (`evtol compare`).
pub const COMPARISON: &str = "compare.txt";

/// The fleet columns shown, in order, with their headings (absent columns are left out).
const SHOWN: &[(&str, &str)] = &[
    ("aircraft", "aircraft"),
    ("case", "case"),
    ("mission", "mission"),
    ("landing", "landing"),
    ("range_km", "range, km"),
    ("range_with_reserve_km", "range with reserve, km"),
    ("battery_range_km", "range with the pack, km"),
    ("total_energy_kwh", "energy, kWh"),
    ("hover_power_kw", "hover power, kW"),
    ("cruise_power_kw", "cruise power, kW"),
    ("cruise_energy_share", "cruise share"),
    ("oei_ok", "one rotor out ok"),
    ("status", "status"),
    ("reason", "reason"),
];

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn cell(c: &Column, i: usize) -> String {
    match c.get(i) {
        Ok(AnyValue::Null) | Err(_) => String::new(),
        Ok(AnyValue::Float64(v)) => format!("{v:.3}"),
        Ok(AnyValue::Boolean(b)) => if b { "yes" } else { "no" }.into(),
        Ok(AnyValue::String(s)) => escape(s),
        Ok(AnyValue::StringOwned(s)) => escape(s.as_str()),
        Ok(v) => escape(&v.to_string()),
    }
}

/// A route table's run (`p_route`, missions of a given distance): which aircraft flies which
/// route with its reserve, and the charge (or energy) left at the main landing, a row per route
/// and a column per aircraft, in order of first appearance (the first landing of each).
fn route_matrix(fleet: &DataFrame) -> Option<String> {
    let text = |n: &str| fleet.column(n).ok()?.cast(&DataType::String).ok()?.str().ok().cloned();
    let num = |n: &str| fleet.column(n).ok()?.cast(&DataType::Float64).ok()?.f64().ok().cloned();
    let (route, aircraft, mission) = (text("p_route")?, text("aircraft")?, text("mission")?);
    let feasible = fleet.column("feasible").ok()?.bool().ok()?.clone();
    let (soc, energy) = (num("landing_soc")?, num("landing_energy_kwh")?);
    let mut routes: Vec<&str> = Vec::new();
    let mut fleet_ids: Vec<&str> = Vec::new();
    let mut cells: std::collections::BTreeMap<(&str, &str), String> = Default::default();
    for i in (0..fleet.height()).filter(|&i| mission.get(i) == Some("main")) {
        let (Some(r), Some(a)) = (route.get(i), aircraft.get(i)) else { continue };
        if !routes.contains(&r) {
            routes.push(r);
        }
        if !fleet_ids.contains(&a) {
            fleet_ids.push(a);
        }
        let left = match (soc.get(i), energy.get(i)) {
            (Some(s), _) => format!("{s:.2}"),
            (None, Some(e)) => format!("{e:.1} kWh"),
            _ => String::new(),
        };
        let verdict = match feasible.get(i) {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        cells.entry((r, a)).or_insert_with(|| format!("{verdict} {left}"));
    }
    let mut h = String::from(
        "<h2>Routes</h2>\n<p>Whether each aircraft flies each route with its reserve, every limit kept, and the \
         charge (or energy) left at the main landing.</p>\n<table id=\"routes\"><tr><th>route</th>",
    );
    for a in &fleet_ids {
        let _ = write!(h, "<th>{}</th>", escape(a));
    }
    h.push_str("</tr>\n");
    for r in &routes {
        let _ = write!(h, "<tr><td class=\"t\">{}</td>", escape(r));
        for a in &fleet_ids {
            let c = cells.get(&(*r, *a)).map_or("", String::as_str);
            let class = if c.starts_with("no") { " class=\"t failed\"" } else { " class=\"t\"" };
            let _ = write!(h, "<td{class}>{}</td>", escape(c));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    Some(h)
}

/// The page for a finished mission run's folder, with an optional comparison section (text).
pub fn render(dir: &Path, shown: &Shown, comparison: Option<&str>) -> Result<String, String> {
    let manifests = read_complete(dir)?;
    let m: &Manifest = &manifests[0];
    let mut h = head(&m.run);
    let cases: usize = manifests.iter().map(|m| m.cases).sum();
    let failed: usize = manifests.iter().map(|m| m.failed).sum();
    let _ = writeln!(h, "<p>{cases} cases, {failed} failed, {} fleet rows.</p>", shown.rows);
    if let Some(c) = comparison {
        let _ = writeln!(h, "<h2 id=\"comparison\">Compared with the previous run</h2>\n<pre>{}</pre>", escape(c));
    }
    // The fleet table.
    let _ = writeln!(h, "<h2>Fleet</h2>");
    if let Some(fleet) = &shown.full {
        let status = fleet.column("status").ok().and_then(|c| c.str().ok().cloned());
        let cols: Vec<(&Column, &str, bool)> = SHOWN
            .iter()
            .filter_map(|(n, head)| {
                fleet.column(n).ok().map(|c| (c, *head, matches!(c.dtype(), DataType::String | DataType::Boolean)))
            })
            .collect();
        let _ = write!(h, "<table id=\"fleet\"><tr>");
        for (_, head, _) in &cols {
            let _ = write!(h, "<th>{}</th>", escape(head));
        }
        let _ = writeln!(h, "</tr>");
        for i in 0..fleet.height() {
            let failed = status.as_ref().and_then(|s| s.get(i)) == Some("failed");
            let _ = write!(h, "<tr{}>", if failed { " class=\"failed\"" } else { "" });
            for (c, _, text) in &cols {
                let _ = write!(h, "<td{}>{}</td>", if *text { " class=\"t\"" } else { "" }, cell(c, i));
            }
            let _ = writeln!(h, "</tr>");
        }
        let _ = writeln!(h, "</table>");
    } else {
        let text = super::table::render(shown);
        let _ = writeln!(
            h,
            "<p>{} rows: grouped by aircraft, mission and landing; every row is in <code>fleet.parquet</code>.</p>\n<pre id=\"fleet\">{}</pre>",
            shown.rows,
            escape(&text)
        );
    }
    if let Some(m) = shown.full.as_ref().and_then(route_matrix) {
        h.push_str(&m);
    }
    // Failures, with their reasons.
    if shown.failed > 0 {
        let _ = writeln!(h, "<h2>Failures ({})</h2>\n<ul>", shown.failed);
        for [aircraft, case, reason] in &shown.failures {
            let _ = writeln!(h, "<li><code>{}</code> {}: {}</li>", escape(aircraft), escape(case), escape(reason));
        }
        let _ = writeln!(h, "</ul>");
    }
    charts(dir, &mut h)?;
    provenance(&manifests, &mut h);
    Ok(h)
}

/// A page's head and title.
fn head(run: &str) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>evtol run {run}</title>\n<style>\
         body{{font-family:sans-serif;margin:2em;color:#222}} table{{border-collapse:collapse;font-size:13px}}\
         td,th{{border:1px solid #ccc;padding:3px 6px;text-align:right}} td.t,th{{text-align:left}}\
         tr.failed td,td.failed{{background:#fde0e0}} pre{{background:#f6f6f6;padding:1em;overflow-x:auto}}\
         img{{max-width:100%;border:1px solid #ddd;margin:0.5em 0}} dt{{font-weight:bold}}</style></head><body>\n\
         <h1>evtol run <code>{run}</code></h1>\n",
        run = escape(run)
    );
    h
}

/// Every chart of `dir/plots`, inline.
fn charts(dir: &Path, h: &mut String) -> Result<(), String> {
    // The charts, inline.
    let mut pngs: Vec<std::path::PathBuf> = std::fs::read_dir(dir.join("plots"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .collect();
    pngs.sort();
    if !pngs.is_empty() {
        let _ = writeln!(h, "<h2>Charts</h2>");
        for p in pngs {
            let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            let name = p.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
            let data = base64::engine::general_purpose::STANDARD.encode(bytes);
            let _ = writeln!(
                h,
                "<figure><img alt=\"{0}\" src=\"data:image/png;base64,{data}\"><figcaption>{0}</figcaption></figure>",
                escape(&name)
            );
        }
    }
    Ok(())
}

/// The run's provenance, and the page's end.
fn provenance(manifests: &[Manifest], h: &mut String) {
    let m = &manifests[0];
    // Provenance.
    let _ = writeln!(h, "<h2>Provenance</h2>\n<dl>");
    let settings = m.settings.to_string();
    for (k, v) in [
        ("evtol", m.version.as_str()),
        ("study", m.study.as_str()),
        ("pipeline", m.pipeline.as_str()),
        ("pipeline sha256", m.pipeline_sha256.as_str()),
        ("settings", settings.as_str()),
    ] {
        let _ = writeln!(h, "<dt>{}</dt><dd><code>{}</code></dd>", escape(k), escape(v));
    }
    let _ = writeln!(h, "<dt>aircraft files (sha256)</dt><dd><ul>");
    for pair in m.catalog_sha256.split(',').filter(|p| !p.is_empty()) {
        let _ = writeln!(h, "<li><code>{}</code></li>", escape(pair));
    }
    let _ = writeln!(h, "</ul></dd>\n<dt>shards</dt><dd>{}</dd>\n</dl>\n</body></html>", manifests.len());
}

/// A study's page for a finished run's folder: its title, `body` (HTML the study writes: its
/// table, its findings), the charts of `plots/` and the provenance.
pub fn study_page(dir: &Path, body: &str) -> Result<String, String> {
    let manifests = read_complete(dir)?;
    let mut h = head(&manifests[0].run);
    let cases: usize = manifests.iter().map(|m| m.cases).sum();
    let failed: usize = manifests.iter().map(|m| m.failed).sum();
    let _ = writeln!(h, "<p>study <code>{}</code>: {cases} cases, {failed} failed.</p>", escape(&manifests[0].study));
    h.push_str(body);
    charts(dir, &mut h)?;
    provenance(&manifests, &mut h);
    Ok(h)
}

/// Writes a study's page (`study_page`) to `dir/report.html` atomically.
pub fn write_study(dir: &Path, body: &str) -> Result<(), String> {
    let page = study_page(dir, body)?;
    let path = dir.join("report.html");
    crate::output::write::atomic::write_atomically(&path, |f| std::io::Write::write_all(f, page.as_bytes()))
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes `dir/report.html` atomically.
/// Without a comparison given, the one `evtol compare` left in `compare.txt` is kept.
pub fn write(dir: &Path, shown: &Shown, comparison: Option<&str>) -> Result<(), String> {
    let kept = match comparison {
        Some(_) => None,
        None => std::fs::read_to_string(dir.join(COMPARISON)).ok(),
    };
    let page = render(dir, shown, comparison.or(kept.as_deref()))?;
    let path = dir.join("report.html");
    crate::output::write::atomic::write_atomically(&path, |f| std::io::Write::write_all(f, page.as_bytes()))
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// The fleet table of a finished folder.
pub fn read_fleet(dir: &Path) -> Result<DataFrame, String> {
    let path = dir.join("fleet.parquet");
    let file = std::fs::File::open(&path)
        .map_err(|e| format!("{}: {e} (is this a finished mission run's folder?)", path.display()))?;
    ParquetReader::new(file).finish().map_err(|e| format!("{}: {e}", path.display()))
}
