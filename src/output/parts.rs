//! Part files: each chunk of cases becomes, per aircraft, one Parquet file per output kind under
//! `<kind>/aircraft=<id>/part-<K>of<N>-<chunk>.parquet` (hive layout; the aircraft lives in the
//! folder name). Long and tidy: one row per summary, segment, time step, or step x rotor group.

use super::columns::Columns;
use crate::mission::evaluate::MissionResult;
use crate::mission::fly::flag;
use crate::mission::plan::SegmentKind;
use crate::pipeline::{CaseResult, Outcome, Plan};
use std::path::{Path, PathBuf};

/// The output kinds any study writes as parts (the mission study's four, then the others').
pub const KINDS: [&str; 7] = ["summary", "segments", "traces", "rotors", "tilt", "oei", "optimal"];

/// Writes the parts of one shard: each chunk's tables, per aircraft and kind.
pub struct PartWriter {
    pub dir: PathBuf,
    pub shard: (usize, usize),
    pub metadata: Vec<(String, String)>,
    chunk: usize,
    /// Files written, relative to `dir`, with their rows and sizes.
    pub written: Vec<super::manifest::Part>,
}

impl PartWriter {
    pub fn new(dir: &Path, shard: (usize, usize), metadata: Vec<(String, String)>) -> Self {
        PartWriter { dir: dir.to_path_buf(), shard, metadata, chunk: 0, written: Vec::new() }
    }

    /// Writes one chunk: for each aircraft (in the chunk's order), its tables by kind.
    pub fn write_chunk(&mut self, tables: Vec<(String, Vec<(&'static str, Columns)>)>) -> std::io::Result<()> {
        for (id, kinds) in tables {
            let name = format!("part-{}of{}-{:05}.parquet", self.shard.0, self.shard.1, self.chunk);
            for (kind, cols) in kinds {
                let rel = format!("{kind}/aircraft={id}/{name}");
                let path = self.dir.join(&rel);
                cols.write_with(&path, &self.metadata, 1)?;
                let bytes = std::fs::metadata(&path)?.len();
                self.written.push(super::manifest::Part { path: rel, rows: cols.rows() as u64, bytes });
            }
        }
        self.chunk += 1;
        Ok(())
    }
}

/// The mission study's tables of one aircraft's results: summary and segments, and traces and
/// rotors where the plan asks for them.
pub fn mission_tables(plan: &Plan, results: &[&CaseResult]) -> Vec<(&'static str, Columns)> {
    let b = Builder { plan, results: results.to_vec() };
    let mut kinds: Vec<(&str, Columns)> = vec![("summary", b.summary()), ("segments", b.segments())];
    if plan.outputs.traces {
        kinds.push(("traces", b.traces()));
    }
    if plan.outputs.rotors {
        kinds.push(("rotors", b.rotors()));
    }
    kinds
}

/// Rows of one chunk for one aircraft, column by column.
struct Builder<'a> {
    plan: &'a Plan,
    results: Vec<&'a CaseResult>,
}

/// The flown missions of the chunk: (case result, mission result).
fn missions<'a, 'b>(results: &'b [&'a CaseResult]) -> impl Iterator<Item = (&'a CaseResult, &'a MissionResult)> + 'b {
    results.iter().flat_map(|&r| {
        let flown: &'a [MissionResult] = match &r.outcome {
            Outcome::Flown { results, .. } => results,
            Outcome::Invalid { .. } => &[],
        };
        flown.iter().map(move |m| (r, m))
    })
}

impl Builder<'_> {
    fn params(&self, c: &mut Columns, rows: &[(usize, &CaseResult)]) {
        use crate::pipeline::Param;
        for (j, path) in self.plan.param_paths.iter().enumerate() {
            let name = crate::pipeline::variants::column_name(path);
            // A parameter any case sets as text is a text column; the rest are numbers.
            if self.plan.param_text[j] {
                c.text(&name, rows.iter().map(|(_, r)| r.param_values[j].as_ref().map(|v| v.to_string())));
            } else {
                c.float(&name, "", rows.iter().map(|(_, r)| r.param_values[j].as_ref().and_then(Param::as_num)));
            }
        }
    }

    fn summary(&self) -> Columns {
        // One row per flown mission; an invalid case is one row per written mission, landing null.
        struct Row<'a> {
            r: &'a CaseResult,
            m: Option<&'a MissionResult>,
            mission: &'static str,
        }
        let mut rows = Vec::new();
        for r in &self.results {
            match &r.outcome {
                Outcome::Flown { results, .. } => {
                    rows.extend(results.iter().map(|m| Row { r, m: Some(m), mission: m.mission.name() }))
                }
                Outcome::Invalid { .. } => {
                    rows.extend(self.plan.missions.iter().map(|m| Row { r, m: None, mission: m.name() }))
                }
            }
        }
        let f = |get: &dyn Fn(&MissionResult) -> f64| rows.iter().map(|row| row.m.map(get)).collect::<Vec<_>>();
        let mut c = Columns::new();
        c.text("case", rows.iter().map(|x| Some(x.r.case.id.as_str())))
            .uint("case_index", rows.iter().map(|x| Some(x.r.case.index as u32)))
            .text("mission", rows.iter().map(|x| Some(x.mission)))
            .text("landing", rows.iter().map(|x| x.m.map(|m| m.landing.name())));
        let idx: Vec<(usize, &CaseResult)> = rows.iter().enumerate().map(|(i, x)| (i, x.r)).collect();
        self.params(&mut c, &idx);
        c.float(
            "wing_incidence_deg",
            "deg",
            rows.iter().map(|x| match &x.r.outcome {
                Outcome::Flown { aircraft, .. } => Some(aircraft.wing.incidence.to_degrees()),
                Outcome::Invalid { .. } => None,
            }),
        );
        c.float("hover_power_kw", "kW", f(&|m| m.drawn(m.hover_rotor_power) / 1e3))
            .float("cruise_power_kw", "kW", f(&|m| m.drawn(m.cruise_rotor_power) / 1e3))
            .float("cruise_speed_mps", "m/s", f(&|m| m.cruise_speed))
            .float("peak_power_kw", "kW", f(&|m| m.peak_power() / 1e3))
            .float("total_energy_kwh", "kWh", f(&|m| m.total_energy / 3.6e6))
            .float("noncruise_energy_kwh", "kWh", f(&|m| m.noncruise_energy / 3.6e6))
            .float(
                "cruise_energy_share",
                "1",
                f(&|m| if m.total_energy > 0.0 { m.cruise_energy() / m.total_energy } else { 0.0 }),
            )
            .float("range_km", "km", f(&|m| m.range / 1e3))
            .float(
                "range_with_reserve_km",
                "km",
                rows.iter().map(|x| x.m.and_then(|m| m.range_with_reserve).map(|v| v / 1e3)),
            )
            .float("battery_range_km", "km", rows.iter().map(|x| x.m.and_then(|m| m.battery_range).map(|v| v / 1e3)))
            .float("landing_soc", "1", rows.iter().map(|x| x.m.and_then(|m| m.pack).map(|p| p.landing_soc)))
            .float("peak_c_rate", "1/h", rows.iter().map(|x| x.m.and_then(|m| m.pack).map(|p| p.peak_c_rate)))
            .float("min_pack_voltage_v", "V", rows.iter().map(|x| x.m.and_then(|m| m.pack).map(|p| p.min_voltage)))
            .float("ohmic_loss_kwh", "kWh", rows.iter().map(|x| x.m.and_then(|m| m.pack).map(|p| p.ohmic / 3.6e6)))
            // Null without a thermal model (its temperature is 0 K).
            .float(
                "peak_cell_temperature_c",
                "degC",
                rows.iter().map(|x| {
                    x.m.and_then(|m| m.pack).filter(|p| p.peak_temperature > 0.0).map(|p| p.peak_temperature - 273.15)
                }),
            );
        // The preset's citation where the run names one and the case does not sweep the rule.
        let label = |r: &CaseResult, m: &MissionResult| {
            let swept =
                r.case.params.iter().any(|(p, _)| p.starts_with("reserve.") || p.starts_with("mission.reserve_rule."));
            match (&self.plan.reserve_label, swept) {
                (Some(l), false) => l.clone(),
                _ => m.reserve_rule.clone(),
            }
        };
        c.text("reserve_rule", rows.iter().map(|x| x.m.map(|m| label(x.r, m))));
        c.text("binding_limit", rows.iter().map(|x| x.m.and_then(|m| m.binding.as_ref()).map(|b| b.names.clone())))
            .text(
                "binding_limit_at",
                rows.iter().map(|x| {
                    x.m.and_then(|m| m.binding.as_ref())
                        .map(|b| format!("{} {}", if b.mission == 0 { "main" } else { "reserve" }, b.segment.name()))
                }),
            )
            .float("binding_limit_t_s", "s", rows.iter().map(|x| x.m.and_then(|m| m.binding.as_ref()).map(|b| b.t)));
        c.float("hover_rotor_power_kw", "kW", f(&|m| m.hover_rotor_power / 1e3))
            .float("cruise_rotor_power_kw", "kW", f(&|m| m.cruise_rotor_power / 1e3))
            .boolean("oei_ok", rows.iter().map(|x| x.m.and_then(|m| m.oei_ok)))
            .text("status", rows.iter().map(|x| Some(x.m.map_or("failed", |m| m.status.name()))))
            .text(
                "reason",
                rows.iter().map(|x| {
                    Some(match (&x.r.outcome, x.m) {
                        (Outcome::Invalid { error }, _) => error.clone(),
                        (_, Some(m)) => m.reason.clone(),
                        _ => String::new(),
                    })
                }),
            );
        c
    }

    fn segments(&self) -> Columns {
        let rows: Vec<(&CaseResult, &MissionResult, usize)> =
            missions(&self.results).flat_map(|(r, m)| (0..m.segments.len()).map(move |k| (r, m, k))).collect();
        let mut c = Columns::new();
        c.text("case", rows.iter().map(|x| Some(x.0.case.id.as_str())))
            .uint("case_index", rows.iter().map(|x| Some(x.0.case.index as u32)))
            .text("mission", rows.iter().map(|x| Some(x.1.mission.name())))
            .text("landing", rows.iter().map(|x| Some(x.1.landing.name())))
            .text("segment", rows.iter().map(|x| Some(x.1.segments[x.2].kind.name())))
            .uint("segment_index", rows.iter().map(|x| Some(x.2 as u32)));
        let idx: Vec<(usize, &CaseResult)> = rows.iter().enumerate().map(|(i, x)| (i, x.0)).collect();
        self.params(&mut c, &idx);
        let seg = |get: &dyn Fn(&MissionResult, usize) -> f64| {
            rows.iter().map(|&(_, m, k)| Some(get(m, k))).collect::<Vec<_>>()
        };
        c.float("duration_s", "s", seg(&|m, k| m.segments[k].duration))
            .float("energy_kwh", "kWh", seg(&|m, k| m.drawn(m.segments[k].energy) / 3.6e6))
            .float("peak_power_kw", "kW", seg(&|m, k| m.drawn(m.segments[k].peak_power) / 1e3))
            .float("mean_power_kw", "kW", seg(&|m, k| m.drawn(m.segments[k].mean_power()) / 1e3))
            .float("distance_m", "m", seg(&|m, k| m.segments[k].distance))
            .text("flags", rows.iter().map(|&(_, m, k)| Some(flag::names(m.segments[k].flags).join("+"))))
            .uint("vortex_ring_steps", rows.iter().map(|&(_, m, k)| Some(m.segments[k].vortex_ring_steps as u32)))
            .float("vortex_ring_s", "s", seg(&|m, k| m.segments[k].vortex_ring_time));
        c
    }

    /// Step rows: (case, mission, segment index, step index, mission time, mission x).
    fn steps(&self) -> Vec<Step<'_>> {
        let mut out = Vec::new();
        for (r, m) in missions(&self.results) {
            let (mut t0, mut x0) = (0.0, 0.0);
            for (k, s) in m.segments.iter().enumerate() {
                let tr = &s.trace;
                if s.kind == SegmentKind::Cruise {
                    // Steady: its one step stands at both ends of the segment.
                    out.push(Step { r, m, k, i: 0, pk: 0, t: t0, x: x0 });
                    out.push(Step { r, m, k, i: 0, pk: 1, t: t0 + s.duration, x: x0 + s.distance });
                } else {
                    out.extend((0..tr.len()).map(|i| Step { r, m, k, i, pk: i, t: t0 + tr.t[i], x: x0 + tr.x[i] }));
                }
                t0 += s.duration;
                x0 += s.distance;
            }
        }
        out
    }

    fn traces(&self) -> Columns {
        let steps = self.steps();
        let v = |get: &dyn Fn(&Step) -> f64| steps.iter().map(get).collect::<Vec<f64>>();
        let mut c = Columns::new();
        keys(&mut c, &steps);
        c.dense("x_m", "m", v(&|s| s.x))
            .dense("h_m", "m", v(&|s| tr(s).h[s.i]))
            .dense("vx_mps", "m/s", v(&|s| tr(s).vx[s.i]))
            .dense("vz_mps", "m/s", v(&|s| tr(s).vz[s.i]))
            .dense("ax_mps2", "m/s^2", v(&|s| tr(s).ax[s.i]))
            .dense("az_mps2", "m/s^2", v(&|s| tr(s).az[s.i]))
            .dense("pitch_deg", "deg", v(&|s| tr(s).pitch[s.i].to_degrees()))
            .dense("gamma_deg", "deg", v(&|s| tr(s).gamma[s.i].to_degrees()))
            .dense("alpha_deg", "deg", v(&|s| tr(s).alpha[s.i].to_degrees()))
            .dense("cl", "1", v(&|s| tr(s).cl[s.i]))
            .dense("cd", "1", v(&|s| tr(s).cd[s.i]))
            .dense("lift_n", "N", v(&|s| tr(s).lift[s.i]))
            .dense("drag_n", "N", v(&|s| tr(s).drag[s.i]))
            .dense("lift_ratio", "1", v(&|s| tr(s).lift[s.i] / (s.r_mass() * crate::physics::G)))
            .dense("power_kw", "kW", v(&|s| s.m.drawn(tr(s).power[s.i]) / 1e3))
            .dense("rotor_power_kw", "kW", v(&|s| tr(s).power[s.i] / 1e3))
            .dense("imbalance_n", "N", v(&|s| tr(s).imbalance[s.i]))
            // Null without a pack (NaN is written as null).
            .dense("soc", "1", v(&|s| s.pack().map_or(f64::NAN, |p| p.soc)))
            .dense("pack_voltage_v", "V", v(&|s| s.pack().map_or(f64::NAN, |p| p.voltage)))
            .dense("pack_current_a", "A", v(&|s| s.pack().map_or(f64::NAN, |p| p.current)))
            .dense("c_rate", "1/h", v(&|s| s.pack().map_or(f64::NAN, |p| p.c_rate)))
            .dense(
                "cell_temperature_c",
                "degC",
                v(&|s| s.pack().filter(|p| p.temperature > 0.0).map_or(f64::NAN, |p| p.temperature - 273.15)),
            )
            .uint("flags", steps.iter().map(|s| Some(tr(s).flags[s.i])));
        c
    }

    fn rotors(&self) -> Columns {
        let steps = self.steps();
        let rows: Vec<(&Step, usize)> =
            steps.iter().flat_map(|s| (0..s.m.segments[s.k].trace.groups.len()).map(move |g| (s, g))).collect();
        let grp = |get: &dyn Fn(&crate::mission::fly::GroupTrace, usize) -> f64| {
            rows.iter().map(|(s, g)| get(&s.m.segments[s.k].trace.groups[*g], s.i)).collect::<Vec<f64>>()
        };
        let step_rows: Vec<Step> = rows.iter().map(|(s, _)| (*s).clone()).collect();
        let mut c = Columns::new();
        keys(&mut c, &step_rows);
        c.category("group", rows.iter().map(|(s, g)| s.aircraft().groups[*g].name.as_str()))
            .category("role", rows.iter().map(|(s, g)| role(s.aircraft().groups[*g].role)))
            .uint("count", rows.iter().map(|(s, g)| Some(s.aircraft().groups[*g].count as u32)))
            .dense("thrust_n", "N", grp(&|t, i| t.thrust[i]))
            .dense("thrust_x_n", "N", grp(&|t, i| t.thrust_x[i]))
            .dense("thrust_z_n", "N", grp(&|t, i| t.thrust_z[i]))
            .dense("shaft_deg", "deg", grp(&|t, i| t.shaft[i].to_degrees()))
            .dense("power_kw", "kW", grp(&|t, i| t.total[i] / 1e3))
            .dense("induced_kw", "kW", grp(&|t, i| t.induced[i] / 1e3))
            .dense("profile_kw", "kW", grp(&|t, i| t.profile[i] / 1e3))
            .dense("motion_kw", "kW", grp(&|t, i| t.motion[i] / 1e3))
            .dense("tip_speed_mps", "m/s", grp(&|t, i| t.tip_speed[i]));
        c
    }
}

fn role(r: crate::physics::trim::Role) -> &'static str {
    match r {
        crate::physics::trim::Role::Lift => "lift",
        crate::physics::trim::Role::Pusher => "pusher",
        crate::physics::trim::Role::Tilt => "tilt",
    }
}

/// The trace a step row reads from.
fn tr<'a>(s: &Step<'a>) -> &'a crate::mission::fly::Trace {
    &s.m.segments[s.k].trace
}

#[derive(Clone)]
struct Step<'a> {
    r: &'a CaseResult,
    m: &'a MissionResult,
    k: usize,
    i: usize,
    /// Index into the segment's pack states (cruise: 0 start, 1 end).
    pk: usize,
    t: f64,
    x: f64,
}

impl Step<'_> {
    /// The pack's state at this row, if the aircraft has one.
    fn pack(&self) -> Option<&crate::physics::battery::PackPoint> {
        self.m.segments[self.k].pack.get(self.pk)
    }
}

impl Step<'_> {
    fn aircraft(&self) -> &crate::catalog::Aircraft {
        match &self.r.outcome {
            Outcome::Flown { aircraft, .. } => aircraft,
            Outcome::Invalid { .. } => unreachable!("steps exist only for flown cases"),
        }
    }

    fn r_mass(&self) -> f64 {
        self.aircraft().mass
    }
}

/// The key columns of step rows: case, mission, landing, segment, mission time.
fn keys(c: &mut Columns, steps: &[Step]) {
    c.category("case", steps.iter().map(|s| s.r.case.id.as_str()))
        .category("mission", steps.iter().map(|s| s.m.mission.name()))
        .category("landing", steps.iter().map(|s| s.m.landing.name()))
        .category("segment", steps.iter().map(|s| s.m.segments[s.k].kind.name()))
        .dense("t_s", "s", steps.iter().map(|s| s.t).collect());
}
