//! Payload-range (`study = "payload_range"`, `[payload_range]`): each case's aircraft (a catalog
//! file or a sized one) flown as far as its battery allows, its reserve kept, at payloads from the
//! greatest down to none (`mission::payload_range`). The operating empty mass is the file's mass
//! less its payload (`[weights]`' `payload_kg`, or this table's); the greatest payload is what the
//! greatest take-off mass (`max_takeoff_mass_kg`, else the file's mass) leaves. A row per
//! aircraft x case x landing x payload in `payload_range.parquet`, and `plots/payload_range.png`.

use super::{CaseOutcome, Study};
use crate::mission::payload_range::{diagram, Point};
use crate::output::write::columns::Columns;
use crate::pipeline::{Case, Plan};
use crate::vocab::{Landing, Num};
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::Path;

/// `[payload_range]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PayloadRangeSpec {
    /// Payloads from the greatest to none, evenly spaced (at least 2).
    pub points: u32,
    /// The payload at the file's mass, kg (absent: its `[weights]` `payload_kg`).
    pub payload_kg: Option<f64>,
}

impl Default for PayloadRangeSpec {
    fn default() -> Self {
        PayloadRangeSpec { points: 11, payload_kg: None }
    }
}

impl PayloadRangeSpec {
    fn check(&self) -> Result<(), (String, String)> {
        if !(2..=201).contains(&self.points) {
            return Err(("points".into(), format!("{}: must be within [2, 201]", self.points)));
        }
        if let Some(p) = self.payload_kg.filter(|p| !(p.is_finite() && (0.0..=100_000.0).contains(p))) {
            return Err(("payload_kg".into(), format!("{}: must be within [0, 100000] kg", Num(p))));
        }
        Ok(())
    }
}

/// One landing's diagram.
#[derive(Debug, Clone)]
pub struct Diagram {
    pub landing: Landing,
    /// The operating empty mass and the greatest payload, kg.
    pub empty: f64,
    pub max_payload: f64,
    /// The battery's energy, J.
    pub battery: f64,
    pub points: Vec<Point>,
}

/// One case's diagrams, one per landing.
pub type Diagrams = CaseOutcome<Vec<Diagram>>;

pub struct PayloadRange {
    spec: PayloadRangeSpec,
}

impl Study for PayloadRange {
    const NAME: &'static str = "payload_range";
    const SETTINGS: Option<&'static str> = Some("payload_range");
    const KINDS: &'static [&'static str] = &["payload_range"];
    const TABLES: &'static [&'static str] = &["payload_range.parquet", "plots"];
    type Outcome = Diagrams;

    fn load(settings: Option<toml::Value>) -> Result<Self, (String, String)> {
        let spec: PayloadRangeSpec = super::settings(settings)?;
        spec.check()?;
        Ok(PayloadRange { spec })
    }

    fn check(&self, plan: &Plan, _cases: usize) -> Result<(), String> {
        let swept = plan.param_paths.iter().any(|p| p == "mission.distance_km");
        if plan.params.distance_km > 0.0 || swept {
            return Err(format!(
                "{}: mission.distance_km: the payload-range diagram finds how far each payload flies: remove the route's \
                 distance",
                plan.path.display()
            ));
        }
        Ok(())
    }

    fn evaluate(&self, plan: &Plan, case: &Case) -> Diagrams {
        let diagrams = super::resolved(plan, case).and_then(|(aircraft, params)| {
            let path = plan.aircraft[case.aircraft].path.display();
            let payload = match (self.spec.payload_kg, aircraft.weights.as_ref()) {
                (Some(p), _) => p,
                (None, Some(w)) => w.payload,
                (None, None) => {
                    return Err(format!(
                        "{path}: weights.payload_kg: missing field: the diagram needs the payload at the file's mass \
                         (or give [payload_range] payload_kg)"
                    ))
                }
            };
            let empty = aircraft.mass - payload;
            let greatest = aircraft.certified.1.unwrap_or(aircraft.mass);
            if empty <= 0.0 || greatest <= empty {
                return Err(format!(
                    "{path}: mass_kg: {} kg less a {} kg payload leaves no empty aircraft below the greatest take-off \
                     mass ({} kg)",
                    Num(aircraft.mass),
                    Num(payload),
                    Num(greatest)
                ));
            }
            let n = self.spec.points as usize;
            Ok(plan
                .landings_for(&aircraft)
                .into_iter()
                .map(|landing| Diagram {
                    landing,
                    empty,
                    max_payload: greatest - empty,
                    battery: aircraft.battery_energy,
                    points: diagram(&aircraft, &params, landing, plan.settings, empty, greatest - empty, n),
                })
                .collect())
        });
        Diagrams::of(plan, case, diagrams)
    }

    fn ids<'a>(&self, d: &'a Diagrams) -> (&'a str, &'a str) {
        d.ids()
    }

    /// A case fails when it cannot be built; a payload too heavy to fly is a point of the diagram.
    fn failure(&self, d: &Diagrams) -> Option<String> {
        d.result.as_ref().err().cloned()
    }

    fn tables(&self, plan: &Plan, outcomes: &[&Diagrams]) -> Vec<(&'static str, Columns)> {
        type RowOf<'a> = (&'a Diagrams, Option<(&'a Diagram, usize)>);
        let rows: Vec<RowOf> = outcomes
            .iter()
            .flat_map(|d| match &d.result {
                Ok(ds) => {
                    ds.iter().flat_map(|g| (0..g.points.len()).map(move |i| (*d, Some((g, i))))).collect::<Vec<_>>()
                }
                Err(_) => vec![(*d, None)],
            })
            .collect();
        fn p<'a>(r: &RowOf<'a>) -> Option<&'a Point> {
            r.1.map(|(g, i)| &g.points[i])
        }
        fn g<'a>(r: &RowOf<'a>) -> Option<&'a Diagram> {
            r.1.map(|(g, _)| g)
        }
        let mut c = Columns::new();
        c.text("case", rows.iter().map(|r| Some(r.0.case_id.as_str())))
            .uint("case_index", rows.iter().map(|r| Some(r.0.case_index as u32)));
        super::param_columns(plan, &mut c, &rows.iter().map(|r| r.0.param_values.as_slice()).collect::<Vec<_>>());
        c.text("landing", rows.iter().map(|r| g(r).map(|g| g.landing.name())))
            .uint("point_index", rows.iter().map(|r| r.1.map(|(_, i)| i as u32)))
            .float("payload_kg", "kg", rows.iter().map(|r| p(r).map(|p| p.payload)))
            .float("takeoff_mass_kg", "kg", rows.iter().map(|r| p(r).map(|p| p.mass)))
            .float("operating_empty_mass_kg", "kg", rows.iter().map(|r| g(r).map(|g| g.empty)))
            .float("max_payload_kg", "kg", rows.iter().map(|r| g(r).map(|g| g.max_payload)))
            .boolean("at_mass_limit", rows.iter().map(|r| p(r).map(|p| p.at_mass_limit)))
            .float("range_km", "km", rows.iter().map(|r| p(r).and_then(|p| p.range).map(|v| v / 1e3)))
            .float("cruise_range_km", "km", rows.iter().map(|r| p(r).and_then(|p| p.cruise_range).map(|v| v / 1e3)))
            .text("range_limit", rows.iter().map(|r| p(r).and_then(|p| p.limit.as_deref())))
            .float("battery_kwh", "kWh", rows.iter().map(|r| g(r).map(|g| g.battery / 3.6e6)))
            .float("main_energy_kwh", "kWh", rows.iter().map(|r| p(r).map(|p| p.main_energy / 3.6e6)))
            .float("reserve_energy_kwh", "kWh", rows.iter().map(|r| p(r).map(|p| p.reserve_energy / 3.6e6)))
            .boolean("feasible", rows.iter().map(|r| p(r).map(|p| p.feasible)))
            .text("status", rows.iter().map(|r| Some(if p(r).is_some_and(|p| p.feasible) { "ok" } else { "failed" })))
            .text(
                "reason",
                rows.iter().map(|r| match (&r.0.result, p(r)) {
                    (Err(e), _) => Some(e.clone()),
                    (_, Some(p)) if !p.reason.is_empty() => Some(p.reason.clone()),
                    _ => None,
                }),
            );
        vec![("payload_range", c)]
    }

    fn keeps(&self, plan: &Plan) -> bool {
        plan.outputs.plots
    }

    fn finish(&self, plan: &Plan, dir: &Path, kept: &[Diagrams]) -> Result<Option<String>, String> {
        if plan.outputs.plots {
            chart(&dir.join("plots"), kept)?;
        }
        Ok(None)
    }

    fn consolidate(dir: &Path) -> Result<String, String> {
        use crate::output::present::aggregate::{self, floats, texts};
        let manifests = aggregate::verified(dir)?;
        let by = ["case_index", "landing", "point_index"];
        let Some(df) = aggregate::consolidate_kind(dir, &manifests, "payload_range", &by)? else {
            return Ok("payload_range: no case could be built\n".into());
        };
        let text = |n: &str| texts(&df, n, "payload_range");
        let num = |n: &str| floats(&df, n, "payload_range");
        let (aircraft, case, landing, reason) = (text("aircraft")?, text("case")?, text("landing")?, text("reason")?);
        let (payload, empty, range) = (num("payload_kg")?, num("operating_empty_mass_kg")?, num("range_km")?);
        let w = aircraft.iter().map(|a| a.len()).max().unwrap_or(0).max(8);
        let mut s = String::new();
        let _ = writeln!(s, "payload_range: range with the reserve kept at each payload (payload_range.parquet)");
        let _ = writeln!(
            s,
            "{:<w$} {:<13} {:<13} {:>9} {:>12} {:>14} {:>12}",
            "aircraft", "case", "landing", "oew_kg", "payload_kg", "range_max_pl", "ferry_km"
        );
        // A diagram's rows run from its greatest payload to none.
        let mut i = 0;
        while i < df.height() {
            let j = (i..df.height())
                .take_while(|&j| aircraft[j] == aircraft[i] && case[j] == case[i] && landing[j] == landing[i])
                .last()
                .unwrap_or(i);
            let km = |v: f64| if v.is_finite() { format!("{v:.1}") } else { "-".into() };
            if payload[i].is_finite() {
                let _ = writeln!(
                    s,
                    "{:<w$} {:<13} {:<13} {:>9.1} {:>12.1} {:>14} {:>12}",
                    aircraft[i],
                    case[i],
                    landing[i],
                    empty[i],
                    payload[i],
                    km(range[i]),
                    km(range[j])
                );
            } else {
                let _ = writeln!(s, "{:<w$} {:<13} failed: {}", aircraft[i], case[i], reason[i]);
            }
            i = j + 1;
        }
        Ok(s)
    }
}

/// `plots/payload_range.png`: a line per aircraft x case x landing (the first twelve).
fn chart(dir: &Path, kept: &[Diagrams]) -> Result<(), String> {
    let lines: Vec<(String, f64, &[Point])> = kept
        .iter()
        .flat_map(|d| {
            d.result.iter().flatten().map(move |g| {
                (format!("{} {} {}", d.aircraft_id, d.case_id, g.landing.name()), g.max_payload, g.points.as_slice())
            })
        })
        .collect();
    if lines.is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    crate::output::present::figures::payload_range(&dir.join("payload_range.png"), "Payload-range", &lines)
}
