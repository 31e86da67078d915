//! What a pipeline file says, exactly as written (serde; unknown keys refused).

use super::variants::{Combine, Values};
use super::PipelineError;
use crate::mission::evaluate::PowerBasis;
use crate::mission::plan::{Mission, MissionParams};
use crate::physics::atmosphere::Atmosphere;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Which landings an aircraft flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LandingChoice {
    /// The one its catalog file names (the paper's, Sec. 3.3).
    #[default]
    Paper,
    Vertical,
    NonVertical,
    Both,
}

fn default_catalog() -> String {
    "../catalog".into()
}

fn default_missions() -> Vec<Mission> {
    vec![Mission::Main, Mission::Reserve]
}

fn yes() -> bool {
    true
}

fn default_chunk() -> usize {
    8
}

/// A sweep block: parameters over some aircraft, combined one way.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Aircraft ids or globs this block applies to (default: all of the run's).
    pub aircraft: Option<Vec<String>>,
    #[serde(default)]
    pub mode: Combine,
    /// Parameter path -> values; combined in name order.
    pub parameters: BTreeMap<String, Values>,
}

/// What a pipeline computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Study {
    /// Missions of Table 1 (the fleet runs, the transition study).
    #[default]
    Missions,
    /// Steady level flight at held shaft angles over a speed sweep (Sec. 3.1).
    Tilt,
    /// The main mission flown again with one rotor (and its mirror) out, per rotor group.
    Oei,
    /// The Eq. 27 transition coefficients that minimise energy or maximise range, under limits.
    OptimalTransition,
}

impl Study {
    pub fn name(self) -> &'static str {
        match self {
            Study::Missions => "missions",
            Study::Tilt => "tilt",
            Study::Oei => "oei",
            Study::OptimalTransition => "optimal_transition",
        }
    }

    pub fn parse(s: &str) -> Option<Study> {
        [Study::Missions, Study::Tilt, Study::Oei, Study::OptimalTransition].into_iter().find(|k| k.name() == s)
    }
}

fn default_shafts() -> Vec<f64> {
    vec![90.0, 60.0, 30.0, 0.0]
}

fn one() -> f64 {
    1.0
}

fn default_max_speed() -> f64 {
    120.0
}

/// The tilt study's sweep (Table 3).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TiltSpec {
    #[serde(default = "default_shafts")]
    pub shaft_deg: Vec<f64>,
    #[serde(default = "one")]
    pub speed_step_mps: f64,
    #[serde(default = "default_max_speed")]
    pub max_speed_mps: f64,
}

impl Default for TiltSpec {
    fn default() -> Self {
        TiltSpec { shaft_deg: default_shafts(), speed_step_mps: 1.0, max_speed_mps: default_max_speed() }
    }
}

/// What a run writes besides the summaries.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    /// A row per time step.
    #[serde(default = "yes")]
    pub traces: bool,
    /// A row per time step and rotor group.
    #[serde(default = "yes")]
    pub rotors: bool,
    /// Cases evaluated and written together: bounds memory, sets part-file size.
    #[serde(default = "default_chunk")]
    pub chunk_cases: usize,
    /// PNG charts of the paper's figures in `plots/` (runs of at most 32 cases).
    #[serde(default)]
    pub plots: bool,
    /// Also fly each main mission with one rotor out per group (`study = "oei"`'s check):
    /// `oei_ok` in the summary and fleet tables.
    #[serde(default)]
    pub oei: bool,
}

impl Default for OutputsSpec {
    fn default() -> Self {
        OutputsSpec { traces: true, rotors: true, chunk_cases: default_chunk(), plots: false, oei: false }
    }
}

/// What the optimal transition minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// The main mission's transition energy (climb and vertical-landing descent).
    #[default]
    Energy,
    /// The range with reserve: the main and the reserve transitions' energy together (the
    /// reserve's transitions scale the same coefficients, Table 1), which Eq. 36 turns into range.
    Range,
}

/// `[optimal]`: the optimal transition study's objective and limits.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimalSpec {
    pub objective: Objective,
    /// Largest horizontal acceleration (either sign) at any step, g. Default 0.15: seated,
    /// belted passengers; about twice Table 5's 0.084 g and what rail ride-comfort guidance puts
    /// near the edge of comfortable.
    pub max_longitudinal_g: f64,
    /// Largest vertical acceleration, g. Default 0.1: what lifts are built to (a higher value is
    /// felt as a lurch).
    pub max_vertical_g: f64,
    /// Largest pitch magnitude at any step of the optimised segments, deg (they fly level: it
    /// binds only where a user's mission pitches). Default 15.
    pub max_pitch_deg: f64,
    /// Largest climb or sink rate, m/s. Default 7.62 (1,500 ft/min): Table 5's climb peaks at
    /// 5.2 m/s; a faster sink near the ground at low speed is what the vortex-ring band punishes,
    /// and passengers feel it in their ears.
    pub max_vertical_speed_mps: f64,
    /// Cost evaluations allowed per transition's search (checked between iterations).
    pub max_evaluations: u64,
}

impl Default for OptimalSpec {
    fn default() -> Self {
        OptimalSpec {
            objective: Objective::Energy,
            max_longitudinal_g: 0.15,
            max_vertical_g: 0.1,
            max_pitch_deg: 15.0,
            max_vertical_speed_mps: 7.62,
            max_evaluations: 1500,
        }
    }
}

/// `[reserve]`: a named preset, then any field over it.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReserveSpec {
    pub preset: Option<String>,
    pub rule: Option<crate::mission::plan::ReserveKind>,
    /// Time and distance rules: "cruise" (default) or "best_endurance".
    pub speed: Option<crate::mission::plan::ReserveSpeed>,
    pub minutes: Option<f64>,
    pub km: Option<f64>,
    pub energy_fraction: Option<f64>,
}

/// Reserve presets: (name, minutes of a time reserve, what the rule says and where); "paper"
/// is Table 1's rule, the others time reserves.
pub const RESERVE_PRESETS: &[(&str, f64, &str)] = &[
    ("paper", 0.0, "Table 1: 10 % of the main range at 152.4 m"),
    ("14cfr91.151-day-airplane", 30.0, "14 CFR 91.151(a)(1): VFR, airplane, by day: 30 min at normal cruising speed"),
    (
        "14cfr91.151-night-airplane",
        45.0,
        "14 CFR 91.151(a)(2): VFR, airplane, at night: 45 min at normal cruising speed",
    ),
    ("14cfr91.151-rotorcraft", 20.0, "14 CFR 91.151(b): VFR, rotorcraft: 20 min at normal cruising speed"),
    ("14cfr135.209-day-airplane", 30.0, "14 CFR 135.209(a): VFR, airplane, by day: 30 min"),
    ("14cfr135.209-night-airplane", 45.0, "14 CFR 135.209(a): VFR, airplane, at night: 45 min"),
    ("14cfr135.209-helicopter", 20.0, "14 CFR 135.209(b): VFR, helicopter: 20 min"),
];

impl ReserveSpec {
    /// The rule over `base`, and the preset's description if one is named.
    pub fn apply(
        &self,
        base: crate::mission::plan::ReserveRule,
    ) -> Result<(crate::mission::plan::ReserveRule, Option<String>), String> {
        use crate::mission::plan::ReserveKind;
        let mut rule = base;
        let mut label = None;
        if let Some(name) = &self.preset {
            let Some(&(_, minutes, what)) = RESERVE_PRESETS.iter().find(|p| p.0 == name) else {
                let names: Vec<&str> = RESERVE_PRESETS.iter().map(|p| p.0).collect();
                return Err(format!("{name:?}: not a preset; one of {}", names.join(", ")));
            };
            rule.rule = if name == "paper" { ReserveKind::Paper } else { ReserveKind::Time };
            rule.minutes = if name == "paper" { rule.minutes } else { minutes };
            label = Some(what.to_string());
        }
        if let Some(r) = self.rule {
            rule.rule = r;
            label = None;
        }
        if let Some(m) = self.minutes {
            rule.minutes = m;
            label = None;
        }
        if let Some(v) = self.speed {
            rule.speed = v;
            // A preset's words name the rule's speed: they no longer hold at another.
            if v != crate::mission::plan::ReserveSpeed::Cruise {
                label = None;
            }
        }
        if let Some(k) = self.km {
            rule.km = k;
            label = None;
        }
        if let Some(e) = self.energy_fraction {
            rule.energy_fraction = e;
            label = None;
        }
        Ok((rule, label))
    }
}

/// `pipelines/<name>.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipelineSpec {
    #[serde(default)]
    pub study: Study,
    #[serde(default)]
    pub tilt: TiltSpec,
    #[serde(default)]
    pub optimal: OptimalSpec,
    /// Folder of aircraft files, relative to the pipeline file.
    #[serde(default = "default_catalog")]
    pub catalog: String,
    /// Aircraft ids (file stems in the catalog) or globs over them ("*-like").
    pub aircraft: Vec<String>,
    /// Missions written (both are always flown: the main range keeps the reserve's energy).
    #[serde(default = "default_missions")]
    pub missions: Vec<Mission>,
    #[serde(default)]
    pub landing: LandingChoice,
    /// Per-aircraft landing choice, by id.
    #[serde(default)]
    pub landing_overrides: BTreeMap<String, LandingChoice>,
    #[serde(default)]
    pub atmosphere: Atmosphere,
    #[serde(default)]
    pub power_basis: PowerBasis,
    #[serde(default)]
    pub mission: MissionParams,
    /// The reserve rule: a preset or its fields (Table 1's by default).
    #[serde(default)]
    pub reserve: ReserveSpec,
    /// Aircraft id or glob -> parameter path -> value, applied to every case of that aircraft.
    #[serde(default)]
    pub overrides: BTreeMap<String, BTreeMap<String, super::variants::Param>>,
    #[serde(default)]
    pub sweep: Vec<SweepSpec>,
    #[serde(default)]
    pub outputs: OutputsSpec,
}

impl PipelineSpec {
    /// Parses a pipeline file's text; errors name the file and the field.
    pub fn parse(path: &Path, text: &str) -> Result<Self, PipelineError> {
        let file = path.display().to_string();
        let de = toml::Deserializer::parse(text).map_err(|e| PipelineError {
            file: file.clone(),
            field: "-".into(),
            reason: crate::catalog::syntax_message(text, &e),
        })?;
        serde_path_to_error::deserialize(de).map_err(|e| {
            let field = e.path().to_string();
            let message = e.into_inner().message().to_string();
            let (field, reason) = crate::catalog::describe_serde(&field, &message);
            PipelineError { file, field, reason }
        })
    }
}
