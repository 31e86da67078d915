//! The fleet table printed at the end of a run: every row when there are few, otherwise one line
//! per aircraft x mission x landing with the spread over its cases.

use polars::prelude::*;
use std::fmt::Write as _;

/// Rows printed one by one up to this many; beyond, the grouped view.
pub const FULL_ROWS: usize = 40;

fn strs(df: &DataFrame, name: &str) -> Vec<Option<String>> {
    match df.column(name).and_then(|c| c.str().cloned()) {
        Ok(ca) => ca.iter().map(|v| v.map(str::to_string)).collect(),
        Err(_) => vec![None; df.height()],
    }
}

fn nums(df: &DataFrame, name: &str) -> Vec<Option<f64>> {
    match df.column(name).and_then(|c| c.cast(&DataType::Float64)).and_then(|c| c.f64().cloned()) {
        Ok(ca) => ca.iter().collect(),
        Err(_) => vec![None; df.height()],
    }
}

fn num(v: Option<f64>, p: usize) -> String {
    v.map_or("-".to_string(), |v| format!("{v:.p$}"))
}

/// The table as text.
pub fn render(fleet: &DataFrame) -> Result<String, String> {
    if fleet.height() <= FULL_ROWS {
        Ok(full(fleet))
    } else {
        grouped(fleet)
    }
}

fn full(df: &DataFrame) -> String {
    let (a, c, m, l, st, re) = (
        strs(df, "aircraft"),
        strs(df, "case"),
        strs(df, "mission"),
        strs(df, "landing"),
        strs(df, "status"),
        strs(df, "reason"),
    );
    let cols = [
        "hover_power_kw",
        "cruise_power_kw",
        "peak_power_kw",
        "total_energy_kwh",
        "noncruise_energy_kwh",
        "cruise_energy_share",
        "range_km",
    ];
    let v: Vec<Vec<Option<f64>>> = cols.iter().map(|n| nums(df, n)).collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<24} {:<12} {:<8} {:<13} {:>9} {:>10} {:>9} {:>10} {:>13} {:>7} {:>9}  status",
        "aircraft",
        "case",
        "mission",
        "landing",
        "hover_kW",
        "cruise_kW",
        "peak_kW",
        "energy_kWh",
        "noncruise_kWh",
        "cruise%",
        "range_km"
    );
    for i in 0..df.height() {
        let reason = re[i].clone().unwrap_or_default();
        let _ = writeln!(
            s,
            "{:<24} {:<12} {:<8} {:<13} {:>9} {:>10} {:>9} {:>10} {:>13} {:>7} {:>9}  {}{}",
            a[i].as_deref().unwrap_or("-"),
            c[i].as_deref().unwrap_or("-"),
            m[i].as_deref().unwrap_or("-"),
            l[i].as_deref().unwrap_or("-"),
            num(v[0][i], 1),
            num(v[1][i], 1),
            num(v[2][i], 1),
            num(v[3][i], 1),
            num(v[4][i], 1),
            num(v[5][i].map(|x| 100.0 * x), 1),
            num(v[6][i], 1),
            st[i].as_deref().unwrap_or("-"),
            if reason.is_empty() { String::new() } else { format!(": {reason}") }
        );
    }
    s
}

fn grouped(df: &DataFrame) -> Result<String, String> {
    let ok = col("status").neq(lit("failed"));
    let g = df
        .clone()
        .lazy()
        .group_by_stable([col("aircraft"), col("mission"), col("landing")])
        .agg([
            len().alias("cases"),
            col("status").eq(lit("failed")).sum().alias("failed"),
            col("range_km").filter(ok.clone()).min().alias("range_min"),
            col("range_km").filter(ok.clone()).median().alias("range_median"),
            col("range_km").filter(ok.clone()).max().alias("range_max"),
            col("cruise_power_kw").filter(ok.clone()).min().alias("cruise_min"),
            col("cruise_power_kw").filter(ok.clone()).max().alias("cruise_max"),
            col("peak_power_kw").filter(ok).max().alias("peak_max"),
        ])
        .collect()
        .map_err(|e| e.to_string())?;
    let (a, m, l) = (strs(&g, "aircraft"), strs(&g, "mission"), strs(&g, "landing"));
    let cols = ["cases", "failed", "range_min", "range_median", "range_max", "cruise_min", "cruise_max", "peak_max"];
    let v: Vec<Vec<Option<f64>>> = cols.iter().map(|n| nums(&g, n)).collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<24} {:<8} {:<13} {:>6} {:>6} {:>10} {:>12} {:>10} {:>11} {:>11} {:>9}",
        "aircraft",
        "mission",
        "landing",
        "cases",
        "failed",
        "range_min",
        "range_median",
        "range_max",
        "cruise_min",
        "cruise_max",
        "peak_max"
    );
    for i in 0..g.height() {
        let _ = writeln!(
            s,
            "{:<24} {:<8} {:<13} {:>6} {:>6} {:>10} {:>12} {:>10} {:>11} {:>11} {:>9}",
            a[i].as_deref().unwrap_or("-"),
            m[i].as_deref().unwrap_or("-"),
            l[i].as_deref().unwrap_or("-"),
            num(v[0][i], 0),
            num(v[1][i], 0),
            num(v[2][i], 1),
            num(v[3][i], 1),
            num(v[4][i], 1),
            num(v[5][i], 1),
            num(v[6][i], 1),
            num(v[7][i], 1)
        );
    }
    let _ =
        writeln!(s, "(ranges in km, powers in kW, over the cases that did not fail; every row is in fleet.parquet)");
    Ok(s)
}
