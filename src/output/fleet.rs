//! The fleet outputs: `summary.parquet` (a row per aircraft x mission x landing) and
//! `segments.parquet` (a row per segment), and the table printed at the end of a run.
//! Column names and units are a contract that users' queries rely on.

use super::columns::Columns;
use crate::mission::evaluate::MissionResult;
use crate::pipeline::{Outcome, Plan};
use std::fmt::Write as _;
use std::path::Path;

/// One summary row, in display units.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    pub aircraft: String,
    pub mission: Option<&'static str>,
    pub landing: Option<&'static str>,
    pub hover_power_kw: Option<f64>,
    pub cruise_power_kw: Option<f64>,
    pub peak_power_kw: Option<f64>,
    pub total_energy_kwh: Option<f64>,
    pub noncruise_energy_kwh: Option<f64>,
    pub cruise_energy_share: Option<f64>,
    pub range_km: Option<f64>,
    pub range_with_reserve_km: Option<f64>,
    pub hover_rotor_power_kw: Option<f64>,
    pub cruise_rotor_power_kw: Option<f64>,
    pub status: &'static str,
    pub reason: String,
}

fn summary_row(id: &str, r: &MissionResult) -> SummaryRow {
    let share = if r.total_energy > 0.0 {
        r.cruise_energy() / r.total_energy
    } else {
        0.0
    };
    SummaryRow {
        aircraft: id.to_string(),
        mission: Some(r.mission.name()),
        landing: Some(r.landing.name()),
        hover_power_kw: Some(r.drawn(r.hover_rotor_power) / 1e3),
        cruise_power_kw: Some(r.drawn(r.cruise_rotor_power) / 1e3),
        peak_power_kw: Some(r.peak_power() / 1e3),
        total_energy_kwh: Some(r.total_energy / 3.6e6),
        noncruise_energy_kwh: Some(r.noncruise_energy / 3.6e6),
        cruise_energy_share: Some(share),
        range_km: Some(r.range / 1e3),
        range_with_reserve_km: r.range_with_reserve.map(|m| m / 1e3),
        hover_rotor_power_kw: Some(r.hover_rotor_power / 1e3),
        cruise_rotor_power_kw: Some(r.cruise_rotor_power / 1e3),
        status: r.status.name(),
        reason: r.reason.clone(),
    }
}

/// Summary rows of a run, in plan order; an aircraft that could not be loaded is one failed row.
pub fn summary_rows(outcomes: &[Outcome]) -> Vec<SummaryRow> {
    let mut rows = Vec::new();
    for o in outcomes {
        match o {
            Outcome::Flown { aircraft, results } => {
                rows.extend(results.iter().map(|r| summary_row(&aircraft.id, r)))
            }
            Outcome::Invalid { id, error } => rows.push(SummaryRow {
                aircraft: id.clone(),
                mission: None,
                landing: None,
                hover_power_kw: None,
                cruise_power_kw: None,
                peak_power_kw: None,
                total_energy_kwh: None,
                noncruise_energy_kwh: None,
                cruise_energy_share: None,
                range_km: None,
                range_with_reserve_km: None,
                hover_rotor_power_kw: None,
                cruise_rotor_power_kw: None,
                status: "failed",
                reason: error.to_string(),
            }),
        }
    }
    rows
}

fn summary_columns(rows: &[SummaryRow]) -> Columns {
    let f = |get: fn(&SummaryRow) -> Option<f64>| rows.iter().map(get).collect::<Vec<_>>();
    let mut c = Columns::new();
    c.text("aircraft", rows.iter().map(|r| Some(r.aircraft.as_str())))
        .text("mission", rows.iter().map(|r| r.mission))
        .text("landing", rows.iter().map(|r| r.landing))
        .float("hover_power_kw", "kW", f(|r| r.hover_power_kw))
        .float("cruise_power_kw", "kW", f(|r| r.cruise_power_kw))
        .float("peak_power_kw", "kW", f(|r| r.peak_power_kw))
        .float("total_energy_kwh", "kWh", f(|r| r.total_energy_kwh))
        .float("noncruise_energy_kwh", "kWh", f(|r| r.noncruise_energy_kwh))
        .float("cruise_energy_share", "1", f(|r| r.cruise_energy_share))
        .float("range_km", "km", f(|r| r.range_km))
        .float(
            "range_with_reserve_km",
            "km",
            f(|r| r.range_with_reserve_km),
        )
        .float("hover_rotor_power_kw", "kW", f(|r| r.hover_rotor_power_kw))
        .float(
            "cruise_rotor_power_kw",
            "kW",
            f(|r| r.cruise_rotor_power_kw),
        )
        .text("status", rows.iter().map(|r| Some(r.status)))
        .text("reason", rows.iter().map(|r| Some(r.reason.as_str())));
    c
}

fn segment_columns(outcomes: &[Outcome]) -> Columns {
    let (mut keys, mut seg, mut dur, mut energy, mut peak, mut mean, mut dist, mut status) = (
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
    );
    for o in outcomes {
        let Outcome::Flown { aircraft, results } = o else {
            continue;
        };
        for r in results {
            for s in &r.segments {
                keys.push((aircraft.id.clone(), r.mission.name(), r.landing.name()));
                seg.push(s.kind.name());
                dur.push(s.duration);
                energy.push(r.drawn(s.energy) / 3.6e6);
                peak.push(r.drawn(s.peak_power) / 1e3);
                mean.push(r.drawn(s.mean_power()) / 1e3);
                dist.push(s.distance);
                status.push(crate::mission::fly::flag::names(s.flags).join("+"));
            }
        }
    }
    let mut c = Columns::new();
    c.text("aircraft", keys.iter().map(|k| Some(k.0.as_str())))
        .text("mission", keys.iter().map(|k| Some(k.1)))
        .text("landing", keys.iter().map(|k| Some(k.2)))
        .text("segment", seg.iter().map(|s| Some(*s)))
        .float("duration_s", "s", dur.into_iter().map(Some))
        .float("energy_kwh", "kWh", energy.into_iter().map(Some))
        .float("peak_power_kw", "kW", peak.into_iter().map(Some))
        .float("mean_power_kw", "kW", mean.into_iter().map(Some))
        .float("distance_m", "m", dist.into_iter().map(Some))
        .text("flags", status.iter().map(|s| Some(s.as_str())));
    c
}

/// Key-value metadata every output file carries.
pub fn metadata(plan: &Plan) -> Vec<(String, String)> {
    vec![
        ("evtol.version".into(), env!("CARGO_PKG_VERSION").into()),
        ("evtol.pipeline".into(), plan.path.display().to_string()),
        (
            "evtol.power_basis".into(),
            format!("{:?}", plan.settings.basis).to_lowercase(),
        ),
        (
            "evtol.atmosphere".into(),
            format!("{:?}", plan.settings.atmosphere).to_lowercase(),
        ),
        ("evtol.dt_s".into(), plan.params.dt_s.to_string()),
    ]
}

/// Writes `summary.parquet` and `segments.parquet` into `dir`.
pub fn write(dir: &Path, plan: &Plan, outcomes: &[Outcome]) -> std::io::Result<()> {
    let meta = metadata(plan);
    summary_columns(&summary_rows(outcomes)).write(&dir.join("summary.parquet"), &meta)?;
    segment_columns(outcomes).write(&dir.join("segments.parquet"), &meta)?;
    Ok(())
}

/// The fleet table, as printed at the end of a run.
pub fn table(rows: &[SummaryRow]) -> String {
    let mut s = String::new();
    let num = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |v| format!("{v:.p$}"));
    let _ = writeln!(
        s,
        "{:<24} {:<8} {:<13} {:>9} {:>10} {:>9} {:>10} {:>12} {:>7} {:>9}  status",
        "aircraft",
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
    for r in rows {
        let _ = writeln!(
            s,
            "{:<24} {:<8} {:<13} {:>9} {:>10} {:>9} {:>10} {:>12} {:>7} {:>9}  {}{}",
            r.aircraft,
            r.mission.unwrap_or("-"),
            r.landing.unwrap_or("-"),
            num(r.hover_power_kw, 1),
            num(r.cruise_power_kw, 1),
            num(r.peak_power_kw, 1),
            num(r.total_energy_kwh, 1),
            num(r.noncruise_energy_kwh, 1),
            num(r.cruise_energy_share.map(|x| 100.0 * x), 1),
            num(r.range_km, 1),
            r.status,
            if r.reason.is_empty() {
                String::new()
            } else {
                format!(": {}", r.reason)
            }
        );
    }
    s
}
