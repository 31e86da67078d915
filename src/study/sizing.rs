//! Sizing (`study = "sizing"`, `[sizing]`): each case's aircraft file is a template, sized to the
//! pipeline's route (`mission.distance_km`) with its reserve and conditions by mass closure
//! (`mission::sizing`): the take-off mass iterated until the component weights
//! (`physics::weights`) and the mission agree. A row per aircraft x case x landing in
//! `sizing.parquet` (converged or why not, the weight statement, the sized geometry, ratings and
//! battery, the mission's energy, the case's `p_*`), a row per rotor group in
//! `sizing_rotors.parquet`, and each sized aircraft's catalog file under `catalog/`, so that it
//! flies through every other study. The rules are the `[sizing]` table's, which a sweep may set
//! (`sizing.disk_loading_n_m2`).

use super::{CaseOutcome, Study};
use crate::mission::sizing::{size, BatteryRule, Rules, Sized, Unsized};
use crate::output::write::columns::Columns;
use crate::pipeline::{Case, Plan};
use crate::vocab::{Landing, Num};
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::Path;

/// `[sizing]`: the design rules.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SizingSpec {
    /// What the hover rotors hold as the mass changes: `disk_loading` (the default; their
    /// diameters scale) or `diameter`.
    pub rotors: RotorRule,
    /// The disk loading held, N/m^2 (default the template's).
    pub disk_loading_n_m2: Option<f64>,
    /// What the wing holds: `wing_loading` (the default; its area scales) or `area`.
    pub wing: WingRule,
    /// The wing loading held, N/m^2 (default the template's).
    pub wing_loading_n_m2: Option<f64>,
    /// The wing's aspect ratio (absent: the template's).
    pub aspect_ratio: Option<f64>,
    /// `mission` (sized from the mission's energy, the default) or `fixed` (the template's).
    pub battery: BatteryRule,
    /// Ideal store: the share of its energy a mission may draw (default 1: all of it, as the
    /// missions study's budget reads a store).
    pub usable_fraction: f64,
    /// Motor ratings: the mission's peak per rotor times 1 + this (default 0.1, assumed).
    pub motor_margin: f64,
    /// The closure's tolerance on the weights' excess, kg.
    pub tolerance_kg: f64,
    pub max_iterations: u32,
    /// Above this the iteration has diverged, kg.
    pub max_mass_kg: f64,
    /// The cells' specific energy, Wh/kg (absent: the template's cells, or its ideal store's
    /// pack specific energy): a pack's cells weigh their energy over it, an ideal store its
    /// energy over it divided by the pack over its cells.
    pub cell_specific_energy_wh_kg: Option<f64>,
    /// Write each sized aircraft's catalog file under `catalog/` (at most `MAX_FILES` of them;
    /// `sizing.parquet`'s `catalog_toml` holds every one).
    pub write_catalog: bool,
}

/// What the hover rotors hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RotorRule {
    DiskLoading,
    Diameter,
}

/// What the wing holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WingRule {
    WingLoading,
    Area,
}

/// The most catalog files a run writes.
pub const MAX_FILES: usize = 1000;

impl Default for SizingSpec {
    fn default() -> Self {
        SizingSpec {
            rotors: RotorRule::DiskLoading,
            disk_loading_n_m2: None,
            wing: WingRule::WingLoading,
            wing_loading_n_m2: None,
            aspect_ratio: None,
            battery: BatteryRule::Mission,
            usable_fraction: 1.0,
            motor_margin: 0.1,
            tolerance_kg: 0.01,
            max_iterations: 50,
            max_mass_kg: 20_000.0,
            cell_specific_energy_wh_kg: None,
            write_catalog: true,
        }
    }
}

impl SizingSpec {
    fn check(&self) -> Result<Rules, (String, String)> {
        let bad = |f: &str, why: &str| Err((f.to_string(), why.to_string()));
        let positive = |v: Option<f64>, lo: f64, hi: f64| v.is_none_or(|x| x.is_finite() && (lo..=hi).contains(&x));
        if !positive(self.disk_loading_n_m2, 10.0, 20_000.0) {
            return bad("disk_loading_n_m2", "must be within [10, 20000] N/m^2 (a quadrotor's 150 to a jet lift's)");
        }
        if !positive(self.wing_loading_n_m2, 100.0, 20_000.0) {
            return bad("wing_loading_n_m2", "must be within [100, 20000] N/m^2");
        }
        if self.rotors == RotorRule::Diameter && self.disk_loading_n_m2.is_some() {
            return bad("disk_loading_n_m2", "the rotors hold their diameter (rotors = \"diameter\"): remove it");
        }
        if self.wing == WingRule::Area && self.wing_loading_n_m2.is_some() {
            return bad("wing_loading_n_m2", "the wing holds its area (wing = \"area\"): remove it");
        }
        if !positive(self.aspect_ratio, 0.5, 60.0) {
            return bad("aspect_ratio", "must be within [0.5, 60]");
        }
        if !(self.usable_fraction.is_finite() && self.usable_fraction > 0.0 && self.usable_fraction <= 1.0) {
            return bad("usable_fraction", "must be within (0, 1]");
        }
        if !(self.motor_margin.is_finite() && (0.0..=2.0).contains(&self.motor_margin)) {
            return bad("motor_margin", "must be within [0, 2]");
        }
        if !(self.tolerance_kg.is_finite() && (1e-3..=100.0).contains(&self.tolerance_kg)) {
            return bad("tolerance_kg", "must be within [0.001, 100] kg");
        }
        if !(1..=1000).contains(&self.max_iterations) {
            return bad("max_iterations", "must be within [1, 1000]");
        }
        if !(self.max_mass_kg.is_finite() && (1.0..=100_000.0).contains(&self.max_mass_kg)) {
            return bad("max_mass_kg", "must be within [1, 100000] kg");
        }
        if !positive(self.cell_specific_energy_wh_kg, 50.0, 2000.0) {
            return bad(
                "cell_specific_energy_wh_kg",
                "must be within [50, 2000] Wh/kg (a lead-acid cell's to beyond lithium-sulphur's)",
            );
        }
        use crate::mission::sizing::Scaling;
        let scaling = |held: bool, v: Option<f64>| if held { Scaling::Held } else { Scaling::Loading(v) };
        Ok(Rules {
            disk_loading: scaling(self.rotors == RotorRule::Diameter, self.disk_loading_n_m2),
            wing_loading: scaling(self.wing == WingRule::Area, self.wing_loading_n_m2),
            aspect_ratio: self.aspect_ratio,
            battery: self.battery,
            usable: self.usable_fraction,
            motor_margin: self.motor_margin,
            tolerance: self.tolerance_kg,
            max_iterations: self.max_iterations as usize,
            max_mass: self.max_mass_kg,
            cell_specific_energy: self.cell_specific_energy_wh_kg.map(|e| e * 3600.0),
        })
    }
}

/// One landing's sizing.
#[derive(Debug, Clone)]
pub struct Row {
    pub landing: Landing,
    pub result: Result<Box<Sized>, Unsized>,
}

/// One case's sizings, a row per landing.
pub type Sizings = CaseOutcome<Vec<Row>>;

pub struct Sizing {
    spec: SizingSpec,
}

impl Study for Sizing {
    const NAME: &'static str = "sizing";
    const SETTINGS: Option<&'static str> = Some("sizing");
    const SWEEPS_SETTINGS: bool = true;
    const KINDS: &'static [&'static str] = &["sizing", "sizing_rotors"];
    const TABLES: &'static [&'static str] =
        &["sizing.parquet", "sizing_rotors.parquet", "catalog", "plots", "report.html"];
    type Outcome = Sizings;

    fn load(settings: Option<toml::Value>) -> Result<Self, (String, String)> {
        let spec: SizingSpec = super::settings(settings)?;
        spec.check()?;
        Ok(Sizing { spec })
    }

    fn check(&self, plan: &Plan, _cases: usize) -> Result<(), String> {
        let swept = plan.param_paths.iter().any(|p| p == "mission.distance_km");
        if plan.params.distance_km <= 0.0 && !swept {
            return Err(format!(
                "{}: mission.distance_km: sizing flies a route: give its distance (0 means as far as the battery \
                 allows, which the battery sizing would chase)",
                plan.path.display()
            ));
        }
        Ok(())
    }

    fn evaluate(&self, plan: &Plan, case: &Case) -> Sizings {
        let rows = (|| {
            let spec: SizingSpec = match plan.study_settings(case)? {
                Some(v) => super::settings(Some(v)).map_err(|(f, r)| format!("sizing.{f}: {r}"))?,
                None => self.spec.clone(),
            };
            let rules = spec.check().map_err(|(f, r)| format!("{}: sizing.{f}: {r}", plan.path.display()))?;
            let (table, params) = plan.resolve_table(case)?;
            if params.distance_km <= 0.0 {
                return Err("mission.distance_km: sizing flies a route: give its distance".to_string());
            }
            let entry = &plan.aircraft[case.aircraft];
            let paper = crate::catalog::from_table(&entry.path, table.clone()).map_err(|e| e.to_string())?.landing;
            Ok(plan
                .landings_of(&entry.id, paper)
                .into_iter()
                .map(|landing| Row {
                    landing,
                    result: size(&entry.path, &table, &params, landing, plan.settings, &rules).map(Box::new),
                })
                .collect())
        })();
        Sizings::of(plan, case, rows)
    }

    fn ids<'a>(&self, s: &'a Sizings) -> (&'a str, &'a str) {
        s.ids()
    }

    /// A case fails when it cannot be built or a landing's sizing does not close.
    fn failure(&self, s: &Sizings) -> Option<String> {
        match &s.result {
            Err(e) => Some(e.clone()),
            Ok(rows) => rows.iter().find_map(|r| r.result.as_ref().err().map(|u| u.reason.clone())),
        }
    }

    fn tables(&self, plan: &Plan, outcomes: &[&Sizings]) -> Vec<(&'static str, Columns)> {
        let rows: Vec<(&Sizings, Option<&Row>)> = outcomes
            .iter()
            .flat_map(|s| match &s.result {
                Ok(rows) => rows.iter().map(|r| (*s, Some(r))).collect::<Vec<_>>(),
                Err(_) => vec![(*s, None)],
            })
            .collect();
        fn ok<'a>(r: &(&'a Sizings, Option<&'a Row>)) -> Option<&'a Sized> {
            r.1.and_then(|r| r.result.as_ref().ok()).map(|b| &**b)
        }
        let mut c = Columns::new();
        c.text("case", rows.iter().map(|r| Some(r.0.case_id.as_str())))
            .uint("case_index", rows.iter().map(|r| Some(r.0.case_index as u32)));
        super::param_columns(plan, &mut c, &rows.iter().map(|r| r.0.param_values.as_slice()).collect::<Vec<_>>());
        c.text("landing", rows.iter().map(|r| r.1.map(|r| r.landing.name())))
            .boolean("converged", rows.iter().map(|r| Some(ok(r).is_some())))
            .uint(
                "iterations",
                rows.iter().map(|r| {
                    r.1.map(|r| match &r.result {
                        Ok(s) => s.iterations as u32,
                        Err(u) => u.iterations as u32,
                    })
                }),
            )
            .float("mtow_kg", "kg", rows.iter().map(|r| ok(r).map(|s| s.aircraft.mass)));
        let w = |f: fn(&crate::physics::weights::Breakdown) -> f64| {
            rows.iter().map(move |r| ok(r).map(|s| f(&s.weights))).collect::<Vec<_>>()
        };
        c.float("empty_mass_kg", "kg", w(|b| b.empty()))
            .float("empty_mass_fraction", "1", rows.iter().map(|r| ok(r).map(|s| s.weights.empty() / s.aircraft.mass)))
            .float("closure_error_kg", "kg", rows.iter().map(|r| ok(r).map(|s| s.weights.total() - s.aircraft.mass)))
            .float("payload_kg", "kg", w(|b| b.payload))
            .float("battery_kg", "kg", w(|b| b.battery))
            .float("structure_kg", "kg", w(|b| b.structure()))
            .float("propulsion_kg", "kg", w(|b| b.propulsion()))
            .float("equipment_kg", "kg", w(|b| b.equipment()))
            .float("wing_kg", "kg", w(|b| b.wing))
            .float("horizontal_tail_kg", "kg", w(|b| b.horizontal_tail))
            .float("vertical_tail_kg", "kg", w(|b| b.vertical_tail))
            .float("fuselage_kg", "kg", w(|b| b.fuselage))
            .float("landing_gear_kg", "kg", w(|b| b.landing_gear))
            .float("blades_kg", "kg", w(|b| b.blades))
            .float("hubs_kg", "kg", w(|b| b.hubs))
            .float("motors_kg", "kg", w(|b| b.motors))
            .float("inverters_kg", "kg", w(|b| b.inverters))
            .float("wiring_kg", "kg", w(|b| b.wiring))
            .float("flight_controls_kg", "kg", w(|b| b.flight_controls))
            .float("avionics_kg", "kg", w(|b| b.avionics))
            .float("electrical_kg", "kg", w(|b| b.electrical))
            .float("furnishings_kg", "kg", w(|b| b.furnishings))
            .float("battery_kwh", "kWh", rows.iter().map(|r| ok(r).map(|s| s.aircraft.battery_energy / 3.6e6)))
            .uint(
                "battery_parallel",
                rows.iter().map(|r| ok(r).and_then(|s| s.aircraft.pack.as_ref().map(|p| p.parallel))),
            )
            .float(
                "cell_specific_energy_wh_kg",
                "Wh/kg",
                rows.iter().map(|r| ok(r).map(|s| s.cell_specific_energy / 3600.0)),
            )
            .text("battery_sized_by", rows.iter().map(|r| ok(r).map(|s| s.battery_sized_by.as_str())))
            .float("disk_loading_n_m2", "N/m^2", rows.iter().map(|r| ok(r).map(|s| s.disk_loading)))
            .float("wing_loading_n_m2", "N/m^2", rows.iter().map(|r| ok(r).map(|s| s.wing_loading)))
            .float("wing_area_m2", "m^2", rows.iter().map(|r| ok(r).map(|s| s.aircraft.wing.area)))
            .float(
                "wing_span_m",
                "m",
                rows.iter().map(|r| ok(r).map(|s| (s.aircraft.wing.area * s.aircraft.wing.aspect_ratio).sqrt())),
            )
            .float(
                "installed_power_kw",
                "kW",
                rows.iter().map(|r| {
                    ok(r).map(|s| {
                        s.ratings.iter().zip(&s.aircraft.groups).map(|(r, g)| r.0 * g.count as f64).sum::<f64>() / 1e3
                    })
                }),
            )
            .text(
                "motors_sized_by",
                rows.iter().map(|r| {
                    ok(r).and_then(|s| {
                        let (i, _) = s.ratings.iter().zip(&s.aircraft.groups).enumerate().max_by(|a, b| {
                            (a.1 .0 .0 * a.1 .1.count as f64).total_cmp(&(b.1 .0 .0 * b.1 .1.count as f64))
                        })?;
                        Some(format!("{}: {}", s.aircraft.groups[i].name, s.ratings[i].1.name()))
                    })
                }),
            )
            .float("mission_energy_kwh", "kWh", rows.iter().map(|r| ok(r).map(|s| s.mission_energy / 3.6e6)))
            .float("main_energy_kwh", "kWh", rows.iter().map(|r| ok(r).map(|s| s.main.total_energy / 3.6e6)))
            .float("reserve_energy_kwh", "kWh", rows.iter().map(|r| ok(r).map(|s| s.reserve.total_energy / 3.6e6)))
            .float(
                "route_distance_km",
                "km",
                rows.iter().map(|r| ok(r).and_then(|s| s.main.route.map(|x| x.distance / 1e3))),
            )
            .float(
                "peak_power_kw",
                "kW",
                rows.iter().map(|r| ok(r).map(|s| s.main.peak_power().max(s.reserve.peak_power()) / 1e3)),
            )
            .text("status", rows.iter().map(|r| Some(if ok(r).is_some() { "ok" } else { "failed" })))
            .text(
                "reason",
                rows.iter().map(|r| match (&r.0.result, r.1.map(|x| &x.result)) {
                    (Err(e), _) => Some(e.clone()),
                    (_, Some(Err(u))) => Some(u.reason.clone()),
                    _ => None,
                }),
            )
            .float(
                "last_mass_kg",
                "kg",
                rows.iter().map(|r| r.1.and_then(|x| x.result.as_ref().err().and_then(|u| u.mass))),
            )
            .text(
                "catalog_toml",
                rows.iter().map(|r| {
                    ok(r)
                        .filter(|_| self.spec.write_catalog)
                        .map(|s| catalog_text(r.0, r.1.map_or(Landing::Vertical, |x| x.landing), s))
                }),
            );
        // A row per sized rotor group.
        let groups: Vec<(&Sizings, Landing, &Sized, usize)> = rows
            .iter()
            .filter_map(|r| Some((r.0, r.1?.landing, ok(r)?)))
            .flat_map(|(c, l, s)| (0..s.aircraft.groups.len()).map(move |i| (c, l, s, i)))
            .collect();
        let mut g = Columns::new();
        g.text("case", groups.iter().map(|r| Some(r.0.case_id.as_str())))
            .uint("case_index", groups.iter().map(|r| Some(r.0.case_index as u32)))
            .text("landing", groups.iter().map(|r| Some(r.1.name())))
            .uint("group_index", groups.iter().map(|r| Some(r.3 as u32)))
            .text("group", groups.iter().map(|r| Some(r.2.aircraft.groups[r.3].name.as_str())))
            .text("role", groups.iter().map(|r| Some(r.2.aircraft.groups[r.3].role.name())))
            .uint("count", groups.iter().map(|r| Some(r.2.aircraft.groups[r.3].count as u32)))
            .float("diameter_m", "m", groups.iter().map(|r| Some(2.0 * r.2.aircraft.groups[r.3].rotor.radius)))
            .float("max_thrust_n", "N", groups.iter().map(|r| Some(r.2.aircraft.groups[r.3].max_thrust)))
            .float("max_power_kw", "kW", groups.iter().map(|r| Some(r.2.ratings[r.3].0 / 1e3)))
            .float("peak_power_kw", "kW", groups.iter().map(|r| r.2.aircraft.groups[r.3].peak.map(|p| p.0 / 1e3)))
            .text("rated_in", groups.iter().map(|r| Some(r.2.ratings[r.3].1.name())));
        vec![("sizing", c), ("sizing_rotors", g)]
    }

    fn keeps(&self, plan: &Plan) -> bool {
        plan.cases.len() <= MAX_FILES
    }

    fn finish(&self, plan: &Plan, dir: &Path, kept: &[Sizings]) -> Result<Option<String>, String> {
        let sized: Vec<(&Sizings, &Row, &Sized)> = kept
            .iter()
            .filter_map(|s| s.result.as_ref().ok().map(|rows| (s, rows)))
            .flat_map(|(s, rows)| rows.iter().filter_map(move |r| Some((s, r, &**r.result.as_ref().ok()?))))
            .collect();
        let write = self.spec.write_catalog && sized.len() <= MAX_FILES;
        if write && !sized.is_empty() {
            let out = dir.join("catalog");
            std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
            for (s, r, z) in &sized {
                let entry = plan.aircraft.iter().find(|a| a.id == s.aircraft_id).ok_or("an outcome of no aircraft")?;
                copy_referenced(&z.table, entry.path.parent().unwrap_or(Path::new(".")), &out)?;
                let path = out.join(format!("{}.toml", file_stem(s, r.landing)));
                std::fs::write(&path, catalog_text(s, r.landing, z)).map_err(|e| format!("{}: {e}", path.display()))?;
            }
        }
        use crate::output::present::design;
        let designs = design::Designs::read(dir)?;
        if plan.outputs.plots {
            // Each kept sized aircraft's payload-range diagram (the first twelve), on the
            // sizing's mission flown as far as its battery allows.
            let diagrams: Vec<(String, f64, Vec<crate::mission::payload_range::Point>)> = sized
                .iter()
                .take(12)
                .filter_map(|(s, r, z)| {
                    let case = plan.cases.iter().find(|k| k.index == s.case_index)?;
                    let (_, mut params) = plan.resolve_table(case).ok()?;
                    params.distance_km = 0.0;
                    let payload = z.weights.payload;
                    let points = crate::mission::payload_range::diagram(
                        &z.aircraft,
                        &params,
                        r.landing,
                        plan.settings,
                        z.aircraft.mass - payload,
                        payload,
                        11,
                    );
                    Some((file_stem(s, r.landing), payload, points))
                })
                .collect();
            design::charts(&dir.join("plots"), &designs, &diagrams)?;
        }
        crate::output::present::report::write_study(dir, &design::body(&designs))?;
        Ok(None)
    }

    fn consolidate(dir: &Path) -> Result<String, String> {
        use crate::output::present::aggregate::{self, floats, texts};
        let manifests = aggregate::verified(dir)?;
        // The first rows for the terminal, the rest counted (a design space has 10^5).
        let (mut lines, mut rows, mut closed) = (Vec::new(), 0usize, 0usize);
        let mut show = |df: &polars::prelude::DataFrame| -> Result<(), String> {
            let text = |n: &str| texts(df, n, "sizing");
            let (aircraft, case, landing, status, reason) =
                (text("aircraft")?, text("case")?, text("landing")?, text("status")?, text("reason")?);
            let num = |n: &str| floats(df, n, "sizing");
            let (mtow, empty, battery, kwh, energy) = (
                num("mtow_kg")?,
                num("empty_mass_fraction")?,
                num("battery_kg")?,
                num("battery_kwh")?,
                num("mission_energy_kwh")?,
            );
            for i in 0..df.height() {
                rows += 1;
                closed += usize::from(status[i] == "ok");
                if lines.len() >= SHOWN_ROWS {
                    continue;
                }
                lines.push(if status[i] == "ok" {
                    format!(
                        "{:<22} {:<13} {:<13} {:>9.1} {:>7.3} {:>9.1} {:>9.1} {:>10.1}",
                        aircraft[i], case[i], landing[i], mtow[i], empty[i], battery[i], kwh[i], energy[i]
                    )
                } else {
                    format!("{:<22} {:<13} {:<13} failed: {}", aircraft[i], case[i], landing[i], reason[i])
                });
            }
            Ok(())
        };
        let by = ["case_index", "landing"];
        if aggregate::consolidate_streamed(dir, &manifests, "sizing", &by, &mut show)?.is_none() {
            return Ok("sizing: no case could be built\n".into());
        }
        let by = ["case_index", "landing", "group_index"];
        aggregate::consolidate_streamed(dir, &manifests, "sizing_rotors", &by, &mut |_| Ok(()))?;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "sizing: take-off mass closed on the route, {closed} of {rows} designs (sizing.parquet, report.html)"
        );
        let _ = writeln!(
            s,
            "{:<22} {:<13} {:<13} {:>9} {:>7} {:>9} {:>9} {:>10}",
            "aircraft", "case", "landing", "mtow_kg", "empty", "batt_kg", "batt_kWh", "energy_kWh"
        );
        for l in &lines {
            let _ = writeln!(s, "{l}");
        }
        if rows > lines.len() {
            let _ = writeln!(s, "... and {} more rows in sizing.parquet", rows - lines.len());
        }
        Ok(s)
    }
}

/// Rows of `sizing.parquet` the terminal shows.
const SHOWN_ROWS: usize = 40;

/// A sized aircraft's file name: its template's id, its case and landing.
fn file_stem(s: &Sizings, landing: Landing) -> String {
    format!("{}-sized-{}-{}", s.aircraft_id, s.case_id, landing.name())
}

/// A sized aircraft's catalog file: a header saying what it is, then its table.
fn catalog_text(s: &Sizings, landing: Landing, z: &Sized) -> String {
    let mut t = z.table.clone();
    let name = t.get("name").and_then(|n| n.as_str()).unwrap_or(&s.aircraft_id).to_string();
    t.insert("name".into(), toml::Value::String(format!("{name}, sized")));
    format!(
        "# {}: {} sized to its route by `study = \"sizing\"` (case {}, {} landing): {} kg, {} kWh.\n\
         # Flown through the missions study with the sizing run's mission and steps (no traces or rotors kept), it draws {} kWh.\n{}",
        file_stem(s, landing),
        s.aircraft_id,
        s.case_id,
        landing.name(),
        Num((z.aircraft.mass * 10.0).round() / 10.0),
        Num((z.aircraft.battery_energy / 3.6e5).round() / 10.0),
        Num((z.mission_energy / 3.6e5).round() / 10.0),
        toml::to_string(&t).unwrap_or_default()
    )
}

/// Copies every file a table names (its airfoils, a cell's OCV table) from the template's
/// folder into `out`, at the same relative path, so that the sized file reads them as its
/// template did.
fn copy_referenced(table: &toml::Table, from: &Path, out: &Path) -> Result<(), String> {
    fn walk(v: &toml::Value, found: &mut Vec<String>) {
        match v {
            toml::Value::String(s) if s.ends_with(".csv") || s.ends_with(".toml") => found.push(s.clone()),
            toml::Value::Table(t) => t.values().for_each(|v| walk(v, found)),
            toml::Value::Array(a) => a.iter().for_each(|v| walk(v, found)),
            _ => {}
        }
    }
    let mut found = Vec::new();
    table.values().for_each(|v| walk(v, &mut found));
    for rel in found {
        let src = from.join(&rel);
        if !src.is_file() || Path::new(&rel).components().any(|c| matches!(c, std::path::Component::ParentDir)) {
            continue;
        }
        let dst = out.join(&rel);
        if dst.exists() {
            continue;
        }
        if let Some(parent) = dst.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        std::fs::copy(&src, &dst).map_err(|e| format!("{} -> {}: {e}", src.display(), dst.display()))?;
    }
    Ok(())
}
