//! What an aircraft file says, exactly as written (serde; unknown keys refused).
//! Units are in the key names; nothing here is checked beyond its type.

use crate::physics::trim::Role;
use crate::vocab::Landing;
use serde::{Deserialize, Serialize};

fn default_electrical() -> f64 {
    0.9
}
fn default_propulsive() -> f64 {
    0.85
}
fn default_oswald() -> f64 {
    0.75
}
fn default_kappa() -> f64 {
    1.15
}

/// An aircraft file: `catalog/<id>.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftSpec {
    /// Human name, e.g. "Lift+Cruise (Beta Alia-250-like)".
    pub name: String,
    /// Free-text configuration type: lift_cruise, tiltrotor, lift_tiltrotor, ...
    pub configuration: String,
    pub mass_kg: f64,
    /// The certified envelope's greatest take-off mass, kg: a WAT chart never reports more.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_takeoff_mass_kg: Option<f64>,
    /// Its least mass, kg (an empty aircraft with its least crew): a WAT chart's lowest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_mass_kg: Option<f64>,
    /// Height of the CG above the ground, the aircraft standing on its gear, m: with it the
    /// rotors feel the ground (`physics::rotor::ground_effect`) near a pad; without, none do.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cg_height_m: Option<f64>,
    /// Energy of the full store; with a `[battery]` pack optional (then the pack's).
    pub battery_energy_kwh: Option<f64>,
    /// Battery to shaft (motors, inverters), Table 2: 0.9.
    #[serde(default = "default_electrical")]
    pub electrical_efficiency: f64,
    /// Table 2: 0.85.
    #[serde(default = "default_propulsive")]
    pub propulsive_efficiency: f64,
    /// The landing the paper flies this configuration with (Sec. 3.3).
    pub landing: Landing,
    pub wing: WingSpec,
    pub rotors: Vec<RotorGroupSpec>,
    /// A battery pack (optional: without, the ideal energy store of Eq. 36).
    pub battery: Option<BatterySpec>,
    /// What sizing's weight model reads beyond what the flight does (`physics::weights`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weights: Option<WeightsSpec>,
}

/// `[weights]`: the design's payload and the geometry its component weights read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeightsSpec {
    /// Crew, passengers and baggage of the sizing mission, kg.
    pub payload_kg: f64,
    pub fuselage_length_m: f64,
    pub fuselage_width_m: f64,
    pub fuselage_height_m: f64,
    /// The tail's arm: the wing's quarter chord to the tail's, m.
    pub tail_arm_m: f64,
    pub wing_thickness_ratio: f64,
    /// Tip chord over root chord (default 1: the rectangular wing a span and area describe).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub wing_taper: f64,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub wing_sweep_deg: f64,
    /// `wheels` or `skids`.
    pub landing_gear: crate::physics::weights::Gear,
    /// The rotors' flap frequency, per rev (AFDD82's blade and hub fits).
    pub flap_frequency_per_rev: f64,
    /// The avionics before installation, kg (Raymer Eq. 15.57).
    pub avionics_kg: f64,
    /// The ideal store's pack specific energy, Wh/kg (a `[battery]` pack weighs its cells).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pack_specific_energy_wh_kg: Option<f64>,
    /// A pack's mass over its cells' (default 1.42, `physics::weights::PACK_OVER_CELLS`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pack_over_cells: Option<f64>,
    /// Ultimate load factor (default 5.7: 3.8 g times 1.5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ultimate_load_factor: Option<f64>,
    /// `[weights.tail]`: the tail's surfaces (absent: no tail is weighed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tail: Option<TailSpec>,
}

/// `[weights.tail]`: the horizontal and vertical tail surfaces (Raymer Eqs. 15.47-15.48).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TailSpec {
    pub horizontal_area_m2: f64,
    pub horizontal_aspect_ratio: f64,
    pub vertical_area_m2: f64,
    /// The fin's height squared over its area.
    pub vertical_aspect_ratio: f64,
    /// Both surfaces' tip chord over root chord (default 1).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub taper: f64,
    /// Both surfaces' (default 0.12).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thickness_ratio: Option<f64>,
    /// The fin's quarter-chord sweep (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub vertical_sweep_deg: f64,
    /// The tailplane on top of the fin (default false).
    #[serde(default, skip_serializing_if = "is_false")]
    pub t_tail: bool,
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// A pack of identical cells: `catalog/<id>.toml`'s `[battery]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatterySpec {
    /// The cell: a file under the catalog (`cell = "cells/molicel-p42a.toml"`), read into this
    /// table when the aircraft file loads, so `battery.cell.<field>` can be swept.
    pub cell: CellSpec,
    pub series: u32,
    pub parallel: u32,
    /// The usable window's floor: lowest state of charge, 0-1.
    pub min_soc: f64,
    /// Capacity left as a fraction of new (default 1).
    #[serde(default = "one")]
    pub state_of_health: f64,
    /// State of charge at take-off (default 1).
    #[serde(default = "one")]
    pub initial_soc: f64,
    /// Heat each cell rejects per kelvin above the ambient, W/K (the cooling system seen from a
    /// cell); with a cell's `heat_capacity_j_per_k`, default 0: adiabatic, no credit for cooling.
    pub cooling_w_per_k: Option<f64>,
    /// Ambient (coolant) temperature, degC (default the day's outside air).
    pub ambient_c: Option<f64>,
    /// Cell temperature at take-off, degC (default the ambient: a pack that has stood in it).
    pub initial_temperature_c: Option<f64>,
}

fn one() -> f64 {
    1.0
}

/// A cell, as its file (`catalog/cells/<name>.toml`) gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    pub name: String,
    pub capacity_ah: f64,
    /// CSV `soc,ocv_v` (a path relative to the aircraft file once loaded).
    pub ocv: String,
    pub resistance_mohm: f64,
    pub max_continuous_c: f64,
    /// A peak discharge rate above the continuous one, and how long it may last (both or neither).
    pub peak_c: Option<f64>,
    pub peak_s: Option<f64>,
    pub min_voltage_v: f64,
    pub mass_g: Option<f64>,
    /// Heat capacity of one cell, J/K: given, the cells' temperature is modelled (with
    /// `max_temperature_c`).
    pub heat_capacity_j_per_k: Option<f64>,
    /// Highest cell temperature in discharge, degC.
    pub max_temperature_c: Option<f64>,
    /// Lowest cell temperature in discharge, degC (the datasheet's operating range).
    pub min_temperature_c: Option<f64>,
    /// The temperature `resistance_mohm` is given at, degC (default 25, the datasheets').
    pub resistance_temperature_c: Option<f64>,
    /// The resistance's Arrhenius activation energy, kJ/mol: R(T) = R exp(E_a/R_g (1/T - 1/T_ref))
    /// (unset: the resistance holds at every temperature).
    pub resistance_activation_kj_per_mol: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WingSpec {
    pub span_m: f64,
    pub area_m2: f64,
    #[serde(default = "default_oswald")]
    pub oswald: f64,
    /// Wing chord to fuselage reference line: degrees, or "level_cruise" (solved per case so
    /// that the cruise trims at zero pitch).
    #[serde(default)]
    pub incidence_deg: IncidenceSpec,
    /// Section polar CSV (alpha_deg, cl, cd, cm), relative to the aircraft file.
    pub airfoil: String,
    /// Airframe drag coefficient on the wing area.
    pub cd_fuselage: f64,
}

/// A blade-loading limit as written: a number, or the name of a boundary ("untwisted_blade", "none").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LimitSpec {
    Value(f64),
    Rule(String),
}

/// A wing incidence as written: a number of degrees, or the name of a design rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum IncidenceSpec {
    Degrees(f64),
    /// "level_cruise": the incidence at which the main cruise trims at zero pitch.
    Rule(String),
}

impl Default for IncidenceSpec {
    fn default() -> Self {
        IncidenceSpec::Degrees(0.0)
    }
}

/// A group of identical rotors at one (x, z) station (left/right pairs, say).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorGroupSpec {
    pub name: String,
    pub role: Role,
    pub count: u32,
    pub diameter_m: f64,
    pub blades: u32,
    /// Give solidity, or chord (then sigma = blades c / (pi R), Eq. 6).
    pub solidity: Option<f64>,
    pub chord_m: Option<f64>,
    /// The rated (highest) tip speed, m/s.
    pub tip_speed_mps: f64,
    /// "constant" (the paper's) or "least_power" (each step, within the bounds below).
    #[serde(default)]
    pub tip_speed_mode: crate::physics::rotor::TipSpeedMode,
    /// Least-power mode: the lowest tip speed, m/s (default: half the rated one, assumed).
    pub tip_speed_min_mps: Option<f64>,
    /// Blade-loading limit C_T / sigma: a number, "untwisted_blade" (the default: the stall of
    /// the momentum model's own blade against advance ratio, `rotor::lift_boundary`) or "none"
    /// (unchecked, as the paper flies).
    pub max_ct_sigma: Option<LimitSpec>,
    /// Highest advance ratio at which Eq. 5 holds (default 0.5).
    pub max_advance_ratio: Option<f64>,
    /// The section drag coefficient at zero blade loading (the momentum model; the blade
    /// model's sections take theirs from the polar). With `profile_power = "paper"`, Eq. 5's
    /// constant C_d0.
    pub cd0: Option<f64>,
    /// "loaded" (the default: the drag grows with the blade loading and the sections' speed
    /// includes the inflow) or "paper" (Eq. 5 with a constant C_d0). Momentum model only.
    pub profile_power: Option<crate::physics::rotor::ProfileModel>,
    /// "momentum" (the paper's Eqs. 1-7, the default) or "blade_element" (`[rotors.blade]`).
    #[serde(default)]
    pub model: RotorModel,
    /// The blade in sections, for `model = "blade_element"`.
    pub blade: Option<BladeSpec>,
    #[serde(default = "default_kappa")]
    pub kappa: f64,
    /// Station from the CG: forward positive, m.
    pub x_m: f64,
    /// Station from the CG: up positive, m.
    pub z_m: f64,
    /// Per rotor, N.
    pub max_thrust_n: f64,
    /// Motor rating: highest continuous shaft power per rotor, kW (optional: unchecked without).
    pub max_power_kw: Option<f64>,
    /// A peak rating above it, per rotor, kW, and how long it may be held at a stretch, s (a
    /// take-off or one-engine-inoperative rating; both or neither, with `max_power_kw`).
    pub peak_power_kw: Option<f64>,
    pub peak_s: Option<f64>,
}

/// How a rotor group's power is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RotorModel {
    /// Momentum theory with the paper's two constants (Eqs. 1-7).
    #[default]
    Momentum,
    /// Blade elements from the group's `[rotors.blade]` geometry and section polars.
    BladeElement,
}

/// A blade as written: stations from root to tip (`[rotors.blade]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BladeSpec {
    /// Stations r/R, increasing, from at most the root cutout to 1.
    pub r_over_r: Vec<f64>,
    /// Chord over radius at each station (or `chord_m`).
    pub chord_over_r: Option<Vec<f64>>,
    /// Chord at each station, m (or `chord_over_r`).
    pub chord_m: Option<Vec<f64>>,
    /// Geometric pitch at each station at zero collective, deg (twist plus built-in pitch; a
    /// fixed-pitch propeller's beta).
    pub twist_deg: Vec<f64>,
    /// Root cutout r/R: no blade inboard (default: the first station).
    pub root_cutout: Option<f64>,
    /// Section polar CSV (alpha_deg, cl, cd), relative to the file: one for the blade, or one
    /// per station (blended linearly between stations).
    pub airfoil: AirfoilSpec,
    /// Collective range [least, most], deg, added to every station's pitch (default [0, 0]: a
    /// fixed-pitch blade, whose thrust is set by its speed).
    pub collective_deg: Option<[f64; 2]>,
}

/// One section polar for a blade, one per station, or one section's polars at several
/// Reynolds numbers (`{ reynolds = [5e4, 1e5], tables = ["a.csv", "b.csv"] }`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AirfoilSpec {
    One(String),
    PerStation(Vec<String>),
    ByReynolds(ReynoldsTables),
}

/// A section's polars by Reynolds number, increasing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReynoldsTables {
    pub reynolds: Vec<f64>,
    pub tables: Vec<String>,
}

/// A rotor file (`catalog/validation/<id>.toml`, say): rotor groups written as an aircraft file
/// writes them, with no aircraft round them, for `study = "rotor"` (a test stand).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorFileSpec {
    /// Human name, e.g. "APC Thin Electric 10x7 (UIUC)".
    pub name: String,
    pub rotors: Vec<RotorGroupSpec>,
}
