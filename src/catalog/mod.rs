//! The aircraft catalog: files as written (`spec`) resolved into validated aircraft in SI units.
//! Every error names the file, the field and the reason; nothing downstream sees raw input.

pub mod spec;

use crate::physics::airfoil::{viterna_cd_max, Polar, PolarPoint};
use crate::physics::atmosphere::ZERO_CELSIUS as KELVIN;
use crate::physics::battery::{Arrhenius, Cell, Pack, Thermal};
use crate::physics::blade::{Blade, Flow, Section, Station};
use crate::physics::rotor::{tip_speed, LoadingLimit, OperatingPoint, Rotor, RotorPower, SpeedLaw, TipSpeedMode};
use crate::physics::rotor_map::{direct, MapPoint, RotorMap};
use crate::physics::trim::{GroupGeometry, Layout, Role, MAX_UNKNOWNS};
use crate::physics::wing::Wing;
use crate::vocab::{Landing, Num};
use spec::{AircraftSpec, RotorGroupSpec, RotorModel};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A bad input: which file, which field, why.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogError {
    pub file: PathBuf,
    pub field: String,
    pub reason: String,
}

impl fmt::Display for CatalogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let line = format!("{}: {}: {}", self.file.display(), self.field, self.reason);
        f.write_str(&printable(&line))
    }
}

/// Largest aircraft, airfoil or pipeline file read, bytes (the shipped ones are under 10 kB).
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Text with control characters (newline, NUL, escape) escaped, for one-line messages.
pub fn printable(s: &str) -> String {
    s.chars().flat_map(|c| if c.is_control() { c.escape_default().collect::<Vec<_>>() } else { vec![c] }).collect()
}

/// Reads a small text file: only a regular file (a folder, device or pipe is refused before it
/// is opened, so `/dev/zero` or a FIFO cannot exhaust memory or hang), at most `cap` bytes,
/// UTF-8, a leading byte-order mark dropped. The reason names no path: the caller adds it.
pub fn read_text(path: &Path, cap: u64) -> Result<String, String> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?;
    if !meta.is_file() {
        return Err("cannot read: not a regular file (folders, devices and pipes are refused)".into());
    }
    if meta.len() > cap {
        return Err(format!("cannot read: {} bytes, at most {cap} are read", meta.len()));
    }
    let mut buf = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(cap + 1).read_to_end(&mut buf))
        .map_err(|e| format!("cannot read: {e}"))?;
    if buf.len() as u64 > cap {
        return Err(format!("cannot read: more than {cap} bytes"));
    }
    let text = String::from_utf8(buf).map_err(|e| format!("cannot read: not UTF-8 text ({e})"))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// An aircraft id (its file stem) must be a safe folder name for the hive layout
/// (`aircraft=<id>`): lowercase letters, digits, `.`, `_`, `-`; no leading `.`, no `..`.
pub fn check_id(id: &str) -> Result<(), String> {
    let chars_ok = id.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || matches!(c, '.' | '_' | '-'));
    if !id.is_empty() && id.len() <= 100 && chars_ok && !id.starts_with('.') && !id.contains("..") {
        Ok(())
    } else {
        Err(format!(
            "{:?}: an aircraft id (the file name) takes lowercase letters, digits, '.', '_' and '-' only \
             (no leading '.', no '..', at most 100), to be a safe output folder name",
            printable(id)
        ))
    }
}

/// Environment variable naming further folders (`:`-separated) airfoil tables may come from.
pub const AIRFOIL_DIRS_VAR: &str = "EVTOL_AIRFOIL_DIRS";

/// A file an aircraft file names (airfoil table, cell, OCV curve): relative to its folder, and
/// resolving (symlinks followed) under it or under a folder of `EVTOL_AIRFOIL_DIRS`.
pub fn catalog_file(aircraft_file: &Path, rel: &str) -> Result<PathBuf, String> {
    let dir = aircraft_file.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let path = dir.join(rel);
    let real = std::fs::canonicalize(&path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let extra = std::env::var_os(AIRFOIL_DIRS_VAR).unwrap_or_default();
    let allowed: Vec<PathBuf> = std::iter::once(dir.to_path_buf())
        .chain(std::env::split_paths(&extra))
        .filter(|d| !d.as_os_str().is_empty())
        .filter_map(|d| std::fs::canonicalize(d).ok())
        .collect();
    if allowed.iter().any(|a| real.starts_with(a)) {
        Ok(path)
    } else {
        Err(format!(
            "{}: outside the catalog folder {}; an airfoil table must be a file under it (or under a folder named in {AIRFOIL_DIRS_VAR})",
            path.display(),
            dir.display()
        ))
    }
}

impl std::error::Error for CatalogError {}

/// A group of identical rotors, validated.
#[derive(Debug, Clone)]
pub struct RotorGroup {
    pub name: String,
    pub role: Role,
    pub count: usize,
    pub rotor: Rotor,
    pub blades: u32,
    /// Per rotor, N.
    pub max_thrust: f64,
    /// How the tip speed is set, within which bounds.
    pub speed: SpeedLaw,
    /// Motor rating per rotor, W (None: unchecked): the continuous one.
    pub max_power: Option<f64>,
    /// A peak rating above it, per rotor: (W, the longest it may be held at a stretch, s).
    pub peak: Option<(f64, f64)>,
    /// The blade in sections, where the group's model is `blade_element`.
    pub blade: Option<Arc<BladeModel>>,
}

/// A blade-element rotor: its blade and the collective range it is flown within, and its map
/// (`physics::rotor_map`), tabulated the first time a step reads it and shared by every
/// aircraft built from the same blade in this process.
#[derive(Debug)]
pub struct BladeModel {
    pub blade: Blade,
    /// Least and most collective, rad.
    pub collective: (f64, f64),
    /// Rated tip speed, m/s, and radius, m: the map's tip Mach and Reynolds numbers.
    tip_speed: f64,
    radius: f64,
    /// What the map depends on, as text: the group's blade as written and its polars' files.
    key: String,
    map: std::sync::OnceLock<Arc<RotorMap>>,
}

/// The air a blade-element map is built in: the ISA sea level's density, kg/m^3, and dynamic
/// viscosity, Pa s (Sutherland's law there, ISO 2533).
pub const MAP_AIR: (f64, f64) = (crate::physics::atmosphere::RHO_SEA_LEVEL, 1.7894e-5);

/// Maps built in this process, by `BladeModel::key`.
static MAPS: std::sync::OnceLock<std::sync::Mutex<std::collections::HashMap<String, Arc<RotorMap>>>> =
    std::sync::OnceLock::new();

impl BladeModel {
    /// The blade's map at its rated tip speed in the ISA sea-level air (tip Mach and Reynolds
    /// number held there: a flight's own air differs by a few per cent in each), built once.
    pub fn map(&self) -> &Arc<RotorMap> {
        if let Some(m) = self.map.get() {
            return m;
        }
        // Built outside the cell and the cache's lock: the build runs on rayon, whose waiting
        // workers may fly another segment of this aircraft and ask for the map meanwhile
        // (initialising a OnceLock from within its own initialisation would deadlock). Two
        // such askers may both build it; the first one stored is kept.
        let cache = MAPS.get_or_init(Default::default);
        let cached = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&self.key).cloned();
        let map = cached.unwrap_or_else(|| {
            let at =
                self.flow(&OperatingPoint { thrust: 0.0, axial_velocity: 0.0, inplane_velocity: 0.0, density: 0.0 });
            let built =
                Arc::new(RotorMap::build(&self.blade, self.collective.0, self.collective.1, at.tip_mach, at.reynolds));
            cache.lock().unwrap_or_else(|e| e.into_inner()).entry(self.key.clone()).or_insert(built).clone()
        });
        let _ = self.map.set(map);
        self.map.get().expect("set above")
    }

    /// The most thrust coefficient its blades make over the collective range in `op`'s flow
    /// (their stall boundary): the map's where it holds the flow, solved directly elsewhere (in
    /// descent and off the grid).
    pub fn max_ct(&self, op: &OperatingPoint) -> f64 {
        let flow = self.flow(op);
        let mapped = if flow.lambda_c < 0.0 { None } else { self.map().max_ct(flow.mu, flow.lambda_c) };
        mapped.unwrap_or_else(|| {
            use crate::physics::blade::{collective_for, Collective};
            match collective_for(&self.blade, f64::INFINITY, &flow, self.collective.0, self.collective.1) {
                Collective::Stalled { max_ct, .. } => max_ct,
                Collective::Made(_, loads) => loads.ct,
                Collective::BelowRange { min_ct } => min_ct,
            }
        })
    }

    /// The flow of a rotor at `op`, over its rated tip speed, with the tip Mach and Reynolds
    /// numbers of the sea-level air its map is built in (`MAP_AIR`).
    pub fn flow(&self, op: &OperatingPoint) -> Flow {
        let vt = self.tip_speed;
        let (density, viscosity) = MAP_AIR;
        Flow {
            mu: op.inplane_velocity.abs() / vt,
            lambda_c: op.axial_velocity / vt,
            tip_mach: vt / SEA_LEVEL_SOUND_MPS,
            reynolds: density * vt * self.radius / viscosity,
        }
    }

    /// Power of one rotor at an operating point, at its rated tip speed, by its map in climb,
    /// hover and level flight, solved directly in descent and off the map: (power, blade stall:
    /// a thrust the collective range cannot make).
    pub fn power(&self, rotor: &Rotor, op: &OperatingPoint) -> (RotorPower, bool) {
        if op.thrust < crate::physics::rotor::STOPPED_N {
            return (RotorPower::default(), false);
        }
        let vt = self.tip_speed;
        let area = rotor.disk_area();
        let ct = op.thrust / (op.density * area * vt * vt);
        let flow = self.flow(op);
        // In descent the induced velocity turns from momentum theory to the vortex-ring curve
        // within a fraction of the map's spacing: there the blade is solved directly.
        let point = if flow.lambda_c < 0.0 { MapPoint::Outside } else { self.map().at(ct, flow.mu, flow.lambda_c) };
        // A thrust the range cannot make is reported at the thrust the rotor does make there
        // (the range's peak, or its least), beside the power it takes.
        let (ct, cp, cpi, made) = match point {
            MapPoint::Made { cp, cp_induced, .. } => (ct, cp, cp_induced, true),
            MapPoint::Stalled { max_ct, cp, cp_induced } => (max_ct, cp, cp_induced, false),
            MapPoint::Below { min_ct, cp, cp_induced } => (min_ct, cp, cp_induced, false),
            MapPoint::Outside => {
                let (cp, cpi, made) = direct(&self.blade, ct, &flow, self.collective.0, self.collective.1);
                (ct, cp, cpi, made)
            }
        };
        let scale = op.density * area * vt * vt * vt;
        let (induced, motion) = (cpi * scale, ct * flow.lambda_c * scale);
        let power = RotorPower {
            induced,
            profile: cp * scale - induced - motion,
            motion,
            total: (cp * scale).max(0.0),
            ct,
            inflow: if ct != 0.0 { flow.lambda_c + cpi / ct } else { flow.lambda_c },
            advance: flow.mu,
            vortex_ring: rotor.in_vortex_ring(op),
        };
        (power, !made)
    }
}

/// Eq. 5's profile power 1 + 4.6 mu^2 (radial and reversed flow) is the small-mu expansion that
/// holds to about mu = 0.5 (Johnson, Helicopter Theory, Sec. 5.x).
pub const DEFAULT_MAX_ADVANCE: f64 = 0.5;

impl RotorGroup {
    /// Power of one rotor of the group at an operating point, at the tip speed its law sets:
    /// (power, tip speed m/s, blade stall).
    pub fn power(&self, op: &OperatingPoint) -> (RotorPower, f64, bool) {
        if let Some(b) = &self.blade {
            let (p, stall) = b.power(&self.rotor, op);
            return (p, self.rotor.tip_speed, stall);
        }
        let (vt, stall) = tip_speed(&self.rotor, &self.speed, op);
        (Rotor { tip_speed: vt, ..self.rotor }.power(op), vt, stall)
    }
}

/// An aircraft ready to fly: SI units, checked.
#[derive(Debug, Clone)]
pub struct Aircraft {
    /// File stem.
    pub id: String,
    pub name: String,
    pub configuration: String,
    /// kg.
    pub mass: f64,
    /// The certified envelope's masses, kg: (least, greatest take-off), where the file gives them.
    pub certified: (Option<f64>, Option<f64>),
    /// J.
    pub battery_energy: f64,
    /// The pack, when the file has a `[battery]`.
    pub pack: Option<Pack>,
    pub electrical_efficiency: f64,
    pub propulsive_efficiency: f64,
    pub landing: Landing,
    pub wing: Wing,
    /// The file says `incidence_deg = "level_cruise"` and `wing.incidence` (0 until then) is
    /// still to be solved for a mission's cruise (`Plan::resolve` does it, or `evaluate`).
    pub level_cruise_incidence: bool,
    pub groups: Vec<RotorGroup>,
    pub layout: Layout,
    /// The CG's height above the ground on the gear, m (None: no ground effect is flown).
    pub cg_height: Option<f64>,
    /// What sizing's weights read (`[weights]`), where the file gives it.
    pub weights: Option<Weights>,
}

/// An aircraft's `[weights]`, checked, SI: what its component weights read beyond its flight's.
#[derive(Debug, Clone, PartialEq)]
pub struct Weights {
    /// kg.
    pub payload: f64,
    /// Length, width, height, m.
    pub fuselage: (f64, f64, f64),
    /// m.
    pub tail_arm: f64,
    pub thickness: f64,
    pub taper: f64,
    /// rad.
    pub sweep: f64,
    pub gear: crate::physics::weights::Gear,
    /// per rev.
    pub nu: f64,
    /// Uninstalled, kg.
    pub avionics: f64,
    /// The ideal store's pack specific energy, J/kg.
    pub pack_specific_energy: Option<f64>,
    pub pack_over_cells: f64,
    pub n_ult: f64,
    /// The horizontal and vertical tail and whether it is a T-tail (None: no tail is weighed).
    pub tail: Option<(crate::physics::weights::Surface, crate::physics::weights::Surface, bool)>,
}

/// Table 4's rotor thrust limit, N: the paper's, for every rotor.
pub const PAPER_MAX_THRUST_N: f64 = 20_000.0;

impl Aircraft {
    /// The aircraft with the paper's rotors (Sec. 2.2): Eq. 5's constant C_d0, no blade-loading
    /// check and Table 4's 20 kN limit on every momentum group, as a file's `max_ct_sigma =
    /// "none"`, `profile_power = "paper"` and `max_thrust_n = 20000` set them (blade-element
    /// groups are left as they are; motor ratings too).
    pub fn paper_rotors(mut self) -> Self {
        for g in self.groups.iter_mut().filter(|g| g.blade.is_none()) {
            g.rotor.profile = crate::physics::rotor::ProfileModel::Paper;
            g.speed.max_ct_sigma = LoadingLimit::Unchecked;
            g.max_thrust = PAPER_MAX_THRUST_N;
        }
        self
    }
}

/// Reads and validates one aircraft file.
pub fn load(path: &Path) -> Result<Aircraft, CatalogError> {
    from_table(path, load_table(path)?)
}

/// Whether a TOML table is a cell file's (`catalog/cells/<name>.toml`) rather than an aircraft's.
fn is_cell_table(table: &toml::Table) -> bool {
    table.contains_key("capacity_ah") && !table.contains_key("mass_kg")
}

/// `evtol check` of one file, read once: an aircraft file as `load` reads it, or a cell file as
/// a pack of one such cell would use it (its fields named as in the cell file). What it holds,
/// in words: the aircraft's name, or `cell: <name>`.
pub fn check(path: &Path) -> Result<String, CatalogError> {
    let err = |field: &str, reason: String| CatalogError { file: path.to_path_buf(), field: field.into(), reason };
    let mut table = parse_file(path)?;
    if is_rotor_table(&table) {
        return rotors_from_table(path, table).map(|r| format!("rotors: {}", r.name));
    }
    if !is_cell_table(&table) {
        merge_cell(path, &mut table).map_err(|r| err("battery.cell", r))?;
        return from_table(path, table).map(|a| a.name);
    }
    let cell: spec::CellSpec = from_toml(toml::Value::Table(table)).map_err(|(f, r)| err(&f, r))?;
    let battery = spec::BatterySpec {
        cell,
        series: 1,
        parallel: 1,
        min_soc: 0.0,
        state_of_health: 1.0,
        initial_soc: 1.0,
        cooling_w_per_k: None,
        ambient_c: None,
        initial_temperature_c: None,
    };
    match pack(path, &battery) {
        // One cell may be below a pack's least energy: the cell itself is sound.
        Ok(_) => Ok(format!("cell: {}", battery.cell.name)),
        Err((f, _)) if f == "battery" => Ok(format!("cell: {}", battery.cell.name)),
        Err((f, r)) => Err(err(f.strip_prefix("battery.cell.").unwrap_or(&f), r)),
    }
}

/// Reads an aircraft file as a TOML table (syntax only).
pub fn load_table(path: &Path) -> Result<toml::Table, CatalogError> {
    let mut table = parse_file(path)?;
    merge_cell(path, &mut table).map_err(|reason| CatalogError {
        file: path.to_path_buf(),
        field: "battery.cell".into(),
        reason,
    })?;
    Ok(table)
}

/// A catalog file read (at most `MAX_FILE_BYTES`) and parsed as TOML, nothing merged.
fn parse_file(path: &Path) -> Result<toml::Table, CatalogError> {
    let err = |reason: String| CatalogError { file: path.to_path_buf(), field: "-".into(), reason };
    let text = read_text(path, MAX_FILE_BYTES).map_err(err)?;
    text.parse().map_err(|e: toml::de::Error| err(syntax_message(&text, &e)))
}

/// Reads the cell file a `[battery]` names (`cell = "cells/x.toml"`, under the catalog) into the
/// table, its `ocv` made relative to the aircraft file, so the cell's fields are the aircraft's.
fn merge_cell(path: &Path, table: &mut toml::Table) -> Result<(), String> {
    let Some(battery) = table.get_mut("battery").and_then(|b| b.as_table_mut()) else { return Ok(()) };
    let Some(rel) = battery.get("cell").and_then(|c| c.as_str()).map(str::to_string) else { return Ok(()) };
    let file = catalog_file(path, &rel)?;
    let text = read_text(&file, MAX_FILE_BYTES).map_err(|e| format!("{}: {e}", file.display()))?;
    let mut cell: toml::Table =
        text.parse().map_err(|e: toml::de::Error| format!("{}: {}", file.display(), syntax_message(&text, &e)))?;
    if let Some(ocv) = cell.get("ocv").and_then(|o| o.as_str()).map(str::to_string) {
        let joined = Path::new(&rel).parent().unwrap_or(Path::new("")).join(ocv);
        cell.insert("ocv".into(), toml::Value::String(joined.to_string_lossy().into_owned()));
    }
    battery.insert("cell".into(), toml::Value::Table(cell));
    Ok(())
}

/// Validates an aircraft given as a TOML table (a file's, perhaps with overrides applied).
pub fn from_table(path: &Path, table: toml::Table) -> Result<Aircraft, CatalogError> {
    let spec: AircraftSpec = from_toml(toml::Value::Table(table)).map_err(|(field, reason)| CatalogError {
        file: path.to_path_buf(),
        field,
        reason,
    })?;
    resolve(path, spec)
}

/// The first line of a TOML syntax error, with its line number.
pub(crate) fn syntax_message(text: &str, e: &toml::de::Error) -> String {
    let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    let msg = e.message().lines().next().unwrap_or("invalid TOML").to_string();
    match line {
        Some(l) => format!("TOML syntax error at line {l}: {msg}"),
        None => format!("TOML syntax error: {msg}"),
    }
}

/// A TOML value read into `T`: (field, reason) where serde refuses it (`describe_serde`).
pub(crate) fn from_toml<T: serde::de::DeserializeOwned>(value: toml::Value) -> Result<T, (String, String)> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let field = e.path().to_string();
        describe_serde(&field, e.into_inner().message())
    })
}

/// Turns serde's message into (field, reason): unknown and missing keys name themselves.
pub(crate) fn describe_serde(path: &str, message: &str) -> (String, String) {
    let quoted = message.split('`').nth(1).unwrap_or("");
    let join = |name: &str| {
        if path.is_empty() || path == "." {
            name.to_string()
        } else {
            format!("{path}.{name}")
        }
    };
    if message.starts_with("unknown field") {
        // The path already ends at the unknown key itself.
        let named = path == quoted || path.ends_with(&format!(".{quoted}"));
        (if named { path.to_string() } else { join(quoted) }, "unknown key".into())
    } else if message.starts_with("missing field") {
        (join(quoted), "missing field".into())
    } else {
        let field = if path.is_empty() || path == "." { "-".to_string() } else { path.to_string() };
        (field, message.lines().next().unwrap_or(message).to_string())
    }
}

fn positive(field: &str, v: f64) -> Result<f64, (String, String)> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err((field.to_string(), format!("must be a positive finite number, got {}", Num(v))))
    }
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<f64, (String, String)> {
    if v.is_finite() && v > lo && v <= hi {
        Ok(v)
    } else {
        Err((field.to_string(), format!("must be in ({}, {}], got {}", Num(lo), Num(hi), Num(v))))
    }
}

/// A value within [lo, hi], with the reason for the bounds in the message.
fn within(field: &str, v: f64, lo: f64, hi: f64, why: &str) -> Result<f64, (String, String)> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err((field.to_string(), format!("must be within [{}, {}] ({why}), got {}", Num(lo), Num(hi), Num(v))))
    }
}

/// Free text shown in tables and logs: no control characters.
fn plain_text(field: &str, s: &str) -> Result<(), (String, String)> {
    match s.chars().find(|c| c.is_control()) {
        Some(c) => Err((field.to_string(), format!("must not hold control characters, found {:?}", c))),
        None => Ok(()),
    }
}

/// Speed of sound at sea level in the ISA (ISO 2533), m/s.
pub const SEA_LEVEL_SOUND_MPS: f64 = 340.294;
/// Highest hover tip Mach number accepted: past about 0.9 the blade tips pass their
/// drag-divergence Mach number, where the constant C_d0 of Eq. 4 no longer holds.
pub const MAX_TIP_MACH: f64 = 0.9;

fn finite(field: &str, v: f64) -> Result<f64, (String, String)> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err((field.to_string(), format!("must be finite, got {}", Num(v))))
    }
}

/// Checks a spec and converts it to SI.
pub fn resolve(path: &Path, spec: AircraftSpec) -> Result<Aircraft, CatalogError> {
    let id = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    check_id(&id).map_err(|reason| CatalogError { file: path.to_path_buf(), field: "-".into(), reason })?;
    resolve_fields(path, &spec, id).map_err(|(field, reason)| CatalogError { file: path.to_path_buf(), field, reason })
}

fn resolve_fields(path: &Path, spec: &AircraftSpec, id: String) -> Result<Aircraft, (String, String)> {
    positive("mass_kg", spec.mass_kg)?;
    let mass = within("mass_kg", spec.mass_kg, 1.0, 100_000.0, "an aircraft of 1 kg to 100 t")?;
    let certified = certified(spec)?;
    let pack = match &spec.battery {
        Some(b) => Some(pack(path, b)?),
        None => None,
    };
    let energy = match (spec.battery_energy_kwh, &pack) {
        (Some(e), p) => {
            positive("battery_energy_kwh", e)?;
            let e = within("battery_energy_kwh", e, 1e-3, 100_000.0, "1 Wh to 100 MWh")?;
            if let Some(p) = p {
                let kwh = p.energy() / 3.6e6;
                if (kwh - e).abs() > 0.02 * e {
                    return Err((
                        "battery_energy_kwh".into(),
                        format!(
                            "{e} kWh disagrees with [battery]: {} x {} cells hold {kwh:.1} kWh (more than 2 %)",
                            p.series, p.parallel
                        ),
                    ));
                }
            }
            e
        }
        (None, Some(p)) => p.energy() / 3.6e6,
        (None, None) => return Err(("battery_energy_kwh".into(), "missing field (or give a [battery] pack)".into())),
    };
    in_range("electrical_efficiency", spec.electrical_efficiency, 0.0, 1.0)?;
    in_range("propulsive_efficiency", spec.propulsive_efficiency, 0.0, 1.0)?;
    let eta_e = within("electrical_efficiency", spec.electrical_efficiency, 0.1, 1.0, "a fraction of 10 % or more")?;
    let eta_p = within("propulsive_efficiency", spec.propulsive_efficiency, 0.1, 1.0, "a fraction of 10 % or more")?;
    plain_text("name", &spec.name)?;
    plain_text("configuration", &spec.configuration)?;
    let w = &spec.wing;
    positive("wing.span_m", w.span_m)?;
    positive("wing.area_m2", w.area_m2)?;
    let span = within("wing.span_m", w.span_m, 0.1, 200.0, "0.1 to 200 m")?;
    let area = within("wing.area_m2", w.area_m2, 0.01, 2_000.0, "0.01 to 2,000 m^2")?;
    within("wing.span_m", span * span / area, 0.5, 60.0, "an aspect ratio span^2/area of 0.5 to 60")?;
    let oswald = in_range("wing.oswald", w.oswald, 0.0, 1.0)?;
    let (incidence, level_cruise_incidence) = match &w.incidence_deg {
        spec::IncidenceSpec::Degrees(d) => (finite("wing.incidence_deg", *d)?, false),
        spec::IncidenceSpec::Rule(r) if r == "level_cruise" => (0.0, true),
        spec::IncidenceSpec::Rule(r) => {
            return Err(("wing.incidence_deg".into(), format!("{:?}: give degrees or \"level_cruise\"", printable(r))))
        }
    };
    if incidence.abs() > 20.0 {
        return Err(("wing.incidence_deg".into(), format!("must be within +/-20 deg, got {}", Num(incidence))));
    }
    if !(w.cd_fuselage.is_finite() && w.cd_fuselage >= 0.0) {
        return Err(("wing.cd_fuselage".into(), format!("must be >= 0 and finite, got {}", Num(w.cd_fuselage))));
    }
    within("wing.cd_fuselage", w.cd_fuselage, 0.0, 10.0, "a drag coefficient on the wing area")?;
    let aspect_ratio = span * span / area;
    let airfoil_path = catalog_file(path, &w.airfoil).map_err(|r| ("wing.airfoil".to_string(), r))?;
    let points = read_airfoil(&airfoil_path).map_err(|r| ("wing.airfoil".to_string(), r))?;
    let polar = Polar::new(points, viterna_cd_max(aspect_ratio))
        .map_err(|e| ("wing.airfoil".to_string(), format!("{}: {e}", airfoil_path.display())))?;
    let wing =
        Wing { area, aspect_ratio, oswald, incidence: incidence.to_radians(), cd_fuselage: w.cd_fuselage, polar };

    if spec.rotors.is_empty() {
        return Err(("rotors".into(), "at least one rotor group is needed".into()));
    }
    let mut groups = Vec::new();
    for (i, g) in spec.rotors.iter().enumerate() {
        let group = rotor_group(path, &format!("rotors[{i}]"), g)?;
        if groups.iter().any(|o: &RotorGroup| o.name == group.name) {
            return Err((format!("rotors[{i}].name"), format!("duplicate group name {:?}", group.name)));
        }
        groups.push(group);
    }
    let unknowns: usize = groups.iter().map(|g| if g.role == Role::Tilt { 2 } else { 1 }).sum();
    if unknowns > MAX_UNKNOWNS {
        return Err(("rotors".into(), format!("{unknowns} trim unknowns; at most {MAX_UNKNOWNS}")));
    }
    let layout = Layout::new(
        spec.rotors
            .iter()
            .zip(&groups)
            .map(|(s, g)| GroupGeometry {
                role: g.role,
                x: s.x_m,
                z: s.z_m,
                disk_area: g.count as f64 * g.rotor.disk_area(),
            })
            .collect(),
    );
    // Every hub stands above the ground on the gear.
    let cg_height = match spec.cg_height_m {
        None => None,
        Some(h) => {
            within("cg_height_m", h, 0.1, 20.0, "a CG of 0.1 to 20 m above the ground")?;
            if let Some((g, s)) = groups.iter().zip(&spec.rotors).find(|(_, s)| h + s.z_m <= 0.0) {
                return Err((
                    "cg_height_m".into(),
                    format!(
                        "{} m puts the {} rotors' hubs at {:.2} m (z_m {}): a hub stands above the ground",
                        Num(h),
                        g.name,
                        h + s.z_m,
                        s.z_m
                    ),
                ));
            }
            Some(h)
        }
    };
    let weights = spec.weights.as_ref().map(|w| weights(w, spec.battery.is_some())).transpose()?;
    Ok(Aircraft {
        id,
        name: spec.name.clone(),
        configuration: spec.configuration.clone(),
        mass,
        certified,
        battery_energy: energy * 3.6e6,
        pack,
        electrical_efficiency: eta_e,
        propulsive_efficiency: eta_p,
        landing: spec.landing,
        wing,
        level_cruise_incidence,
        groups,
        layout,
        cg_height,
        weights,
    })
}

/// `[weights]`, checked: each length and mass within what a conceptual aircraft has.
fn weights(w: &spec::WeightsSpec, pack: bool) -> Result<Weights, (String, String)> {
    let field = |f: &str| format!("weights.{f}");
    let length = |f: &str, v: f64| within(&field(f), v, 0.1, 100.0, "0.1 to 100 m");
    let fuselage = (
        length("fuselage_length_m", w.fuselage_length_m)?,
        length("fuselage_width_m", w.fuselage_width_m)?,
        length("fuselage_height_m", w.fuselage_height_m)?,
    );
    let pack_specific_energy = match (w.pack_specific_energy_wh_kg, pack) {
        (Some(_), true) => {
            return Err((
                field("pack_specific_energy_wh_kg"),
                "the [battery] pack weighs its cells (cell mass_g times pack_over_cells): remove it".into(),
            ))
        }
        (Some(e), false) => {
            Some(within(&field("pack_specific_energy_wh_kg"), e, 10.0, 2000.0, "10 to 2,000 Wh/kg")? * 3600.0)
        }
        (None, false) => {
            return Err((
                field("pack_specific_energy_wh_kg"),
                "missing field: an ideal store's mass is its energy over it (or give a [battery] pack)".into(),
            ))
        }
        (None, true) => None,
    };
    Ok(Weights {
        payload: within(&field("payload_kg"), w.payload_kg, 0.0, 100_000.0, "0 to 100 t")?,
        fuselage,
        tail_arm: length("tail_arm_m", w.tail_arm_m)?,
        thickness: within(
            &field("wing_thickness_ratio"),
            w.wing_thickness_ratio,
            0.02,
            0.5,
            "a thickness ratio of 0.02 to 0.5",
        )?,
        taper: within(&field("wing_taper"), w.wing_taper, 0.05, 1.0, "a taper ratio of 0.05 to 1")?,
        sweep: within(&field("wing_sweep_deg"), w.wing_sweep_deg, -45.0, 45.0, "within +/-45 deg")?.to_radians(),
        gear: w.landing_gear,
        nu: within(
            &field("flap_frequency_per_rev"),
            w.flap_frequency_per_rev,
            1.0,
            3.0,
            "1 to 3 per rev (1: a hinge at the hub)",
        )?,
        avionics: within(&field("avionics_kg"), w.avionics_kg, 0.0, 10_000.0, "0 to 10 t")?,
        pack_specific_energy,
        pack_over_cells: within(
            &field("pack_over_cells"),
            w.pack_over_cells.unwrap_or(crate::physics::weights::PACK_OVER_CELLS),
            1.0,
            5.0,
            "a pack of 1 to 5 times its cells' mass",
        )?,
        n_ult: within(
            &field("ultimate_load_factor"),
            w.ultimate_load_factor.unwrap_or(crate::physics::weights::ULTIMATE_LOAD_FACTOR),
            1.0,
            20.0,
            "1 to 20 g",
        )?,
        tail: w.tail.as_ref().map(tail).transpose()?,
    })
}

/// `[weights.tail]`, checked.
fn tail(
    t: &spec::TailSpec,
) -> Result<(crate::physics::weights::Surface, crate::physics::weights::Surface, bool), (String, String)> {
    use crate::physics::weights::Surface;
    let field = |f: &str| format!("weights.tail.{f}");
    let area = |f: &str, v: f64| within(&field(f), v, 0.01, 500.0, "0.01 to 500 m^2");
    let aspect = |f: &str, v: f64| within(&field(f), v, 0.2, 20.0, "an aspect ratio of 0.2 to 20");
    let taper = within(&field("taper"), t.taper, 0.05, 1.0, "a taper ratio of 0.05 to 1")?;
    let thickness = within(
        &field("thickness_ratio"),
        t.thickness_ratio.unwrap_or(0.12),
        0.02,
        0.5,
        "a thickness ratio of 0.02 to 0.5",
    )?;
    let sweep = within(&field("vertical_sweep_deg"), t.vertical_sweep_deg, 0.0, 60.0, "0 to 60 deg")?.to_radians();
    let horizontal = Surface {
        area: area("horizontal_area_m2", t.horizontal_area_m2)?,
        aspect: aspect("horizontal_aspect_ratio", t.horizontal_aspect_ratio)?,
        taper,
        thickness,
        sweep: 0.0,
    };
    let vertical = Surface {
        area: area("vertical_area_m2", t.vertical_area_m2)?,
        aspect: aspect("vertical_aspect_ratio", t.vertical_aspect_ratio)?,
        taper,
        thickness,
        sweep,
    };
    Ok((horizontal, vertical, t.t_tail))
}

/// The certified masses, checked: each an aircraft's (1 kg to 100 t), the least below the
/// greatest. The flown mass may lie outside them (a sweep over mass asks what a heavier aircraft
/// would do); a WAT chart keeps within them.
fn certified(spec: &AircraftSpec) -> Result<(Option<f64>, Option<f64>), (String, String)> {
    let mass = |field: &str, v: Option<f64>| {
        v.map(|m| within(field, m, 1.0, 100_000.0, "an aircraft of 1 kg to 100 t")).transpose()
    };
    let (least, greatest) =
        (mass("min_mass_kg", spec.min_mass_kg)?, mass("max_takeoff_mass_kg", spec.max_takeoff_mass_kg)?);
    if let (Some(lo), Some(hi)) = (least, greatest) {
        if lo >= hi {
            return Err((
                "min_mass_kg".into(),
                format!("{} kg must be below max_takeoff_mass_kg ({} kg)", Num(lo), Num(hi)),
            ));
        }
    }
    Ok((least, greatest))
}

/// A `[battery]` pack, checked: cells, a monotone OCV curve over the whole window, limits.
fn pack(path: &Path, b: &spec::BatterySpec) -> Result<Pack, (String, String)> {
    let c = &b.cell;
    plain_text("battery.cell.name", &c.name)?;
    let capacity = positive("battery.cell.capacity_ah", c.capacity_ah)?;
    // The largest prismatic cells made hold about 1,000 Ah; a bigger "cell" is a typo or a pack.
    within("battery.cell.capacity_ah", capacity, 0.01, 1_000.0, "a cell's capacity")?;
    if let Some(m) = c.mass_g {
        within("battery.cell.mass_g", m, 1.0, 100_000.0, "a cell of 1 g to 100 kg")?;
    }
    let resistance =
        within("battery.cell.resistance_mohm", c.resistance_mohm, 0.0, 10_000.0, "a cell's DC resistance")?;
    let max_c = positive("battery.cell.max_continuous_c", c.max_continuous_c)?;
    let min_voltage = positive("battery.cell.min_voltage_v", c.min_voltage_v)?;
    if b.series == 0 {
        return Err(("battery.series".into(), "must be at least 1".into()));
    }
    if b.parallel == 0 {
        return Err(("battery.parallel".into(), "must be at least 1".into()));
    }
    within("battery.series", b.series as f64, 1.0, 10_000.0, "cells in series")?;
    within("battery.parallel", b.parallel as f64, 1.0, 100_000.0, "strings in parallel")?;
    let min_soc = within("battery.min_soc", b.min_soc, 0.0, 0.95, "a state of charge")?;
    let health = in_range("battery.state_of_health", b.state_of_health, 0.0, 1.0)?;
    let initial_soc = within("battery.initial_soc", b.initial_soc, min_soc, 1.0, "from min_soc to 1")?;
    let file = catalog_file(path, &c.ocv).map_err(|r| ("battery.cell.ocv".to_string(), r))?;
    let ocv = read_ocv(&file).map_err(|r| ("battery.cell.ocv".to_string(), r))?;
    if ocv.last().is_some_and(|p| p.1 <= min_voltage) {
        return Err((
            "battery.cell.min_voltage_v".into(),
            format!("{min_voltage} V: the full cell's OCV is not above it"),
        ));
    }
    let peak = match (c.peak_c, c.peak_s) {
        (Some(pc), Some(ps)) => {
            let pc = positive("battery.cell.peak_c", pc)?;
            if pc <= max_c {
                return Err(("battery.cell.peak_c".into(), format!("{pc} must be above max_continuous_c ({max_c})")));
            }
            Some((pc, positive("battery.cell.peak_s", ps)?))
        }
        (None, None) => None,
        (Some(_), None) => {
            return Err(("battery.cell.peak_s".into(), "missing field (peak_c needs its duration)".into()))
        }
        (None, Some(_)) => return Err(("battery.cell.peak_c".into(), "missing field (peak_s needs its rate)".into())),
    };
    let thermal = thermal(b)?;
    let arrhenius = arrhenius(c)?;
    let cell =
        Cell { capacity: capacity * 3600.0, resistance: resistance * 1e-3, arrhenius, ocv, max_c, peak, min_voltage };
    let pack = Pack { cell, series: b.series, parallel: b.parallel, health, min_soc, initial_soc, thermal };
    // As `battery_energy_kwh` is bounded: a pack holds 1 Wh to 100 MWh.
    let kwh = pack.energy() / 3.6e6;
    if !(1e-3..=1e5).contains(&kwh) {
        return Err((
            "battery".into(),
            format!(
                "{} x {} cells of {} Ah hold {} kWh: a pack must hold 1 Wh to 100 MWh",
                b.series,
                b.parallel,
                Num(capacity),
                Num(kwh)
            ),
        ));
    }
    Ok(pack)
}

/// The cell resistance's temperature law, if the cell file gives one (it needs the thermal
/// model: without it the cells have no temperature).
fn arrhenius(c: &spec::CellSpec) -> Result<Option<Arrhenius>, (String, String)> {
    let Some(ea) = c.resistance_activation_kj_per_mol else {
        if c.resistance_temperature_c.is_some() {
            return Err((
                "battery.cell.resistance_temperature_c".into(),
                "needs battery.cell.resistance_activation_kj_per_mol (the resistance's temperature law)".into(),
            ));
        }
        return Ok(None);
    };
    // Measured lithium-ion cells lie near 5-60 kJ/mol (electrolyte transport to charge transfer).
    let ea = within("battery.cell.resistance_activation_kj_per_mol", ea, 0.0, 200.0, "an activation energy")?;
    let reference = within(
        "battery.cell.resistance_temperature_c",
        c.resistance_temperature_c.unwrap_or(25.0),
        -60.0,
        80.0,
        "a cell temperature",
    )?;
    // The molar gas constant, J/(mol K) (CODATA 2018, exact).
    const GAS: f64 = 8.314_462_618;
    Ok(Some(Arrhenius { reference: reference + KELVIN, activation: ea * 1e3 / GAS }))
}

/// The cells' lumped thermal model: on when the cell gives its heat capacity.
fn thermal(b: &spec::BatterySpec) -> Result<Option<Thermal>, (String, String)> {
    let c = &b.cell;
    let Some(capacity) = c.heat_capacity_j_per_k else {
        for (field, given) in [
            ("battery.cell.max_temperature_c", c.max_temperature_c.is_some()),
            ("battery.cell.min_temperature_c", c.min_temperature_c.is_some()),
            ("battery.cell.resistance_activation_kj_per_mol", c.resistance_activation_kj_per_mol.is_some()),
            ("battery.cooling_w_per_k", b.cooling_w_per_k.is_some()),
            ("battery.ambient_c", b.ambient_c.is_some()),
            ("battery.initial_temperature_c", b.initial_temperature_c.is_some()),
        ] {
            if given {
                return Err((field.into(), "needs battery.cell.heat_capacity_j_per_k (the thermal model)".into()));
            }
        }
        return Ok(None);
    };
    let capacity = positive("battery.cell.heat_capacity_j_per_k", capacity)?;
    within("battery.cell.heat_capacity_j_per_k", capacity, 0.1, 1e6, "a cell's heat capacity")?;
    let max = c.max_temperature_c.ok_or_else(|| {
        ("battery.cell.max_temperature_c".to_string(), "missing field (the thermal model needs it)".into())
    })?;
    let max = within("battery.cell.max_temperature_c", max, -40.0, 200.0, "a cell temperature")?;
    let conductance = within("battery.cooling_w_per_k", b.cooling_w_per_k.unwrap_or(0.0), 0.0, 1e4, "W/K per cell")?;
    let min = match c.min_temperature_c {
        Some(m) => {
            let m = within("battery.cell.min_temperature_c", m, -100.0, 200.0, "a cell temperature")?;
            if m >= max {
                return Err((
                    "battery.cell.min_temperature_c".into(),
                    format!("{m} degC must be below max_temperature_c ({max} degC)"),
                ));
            }
            m + KELVIN
        }
        None => f64::NEG_INFINITY,
    };
    // Unset, the ambient is the day's outside air (`Pack::on_day`); 25 degC until a day is known.
    let ambient = within("battery.ambient_c", b.ambient_c.unwrap_or(25.0), -60.0, 80.0, "an ambient temperature")?;
    let initial = within(
        "battery.initial_temperature_c",
        b.initial_temperature_c.unwrap_or(ambient),
        -60.0,
        200.0,
        "a cell temperature",
    )?;
    if initial > max {
        return Err((
            "battery.initial_temperature_c".into(),
            format!("{initial} degC is above the cell's max_temperature_c ({max} degC)"),
        ));
    }
    Ok(Some(Thermal {
        heat_capacity: capacity,
        conductance,
        ambient: ambient + KELVIN,
        initial: initial + KELVIN,
        max: max + KELVIN,
        min,
        ambient_is_day: b.ambient_c.is_none(),
        starts_at_ambient: b.initial_temperature_c.is_none(),
    }))
}

/// Highest open-circuit voltage of one cell, V: lithium-ion cells charge to 4.2-4.4 V, the
/// highest-voltage chemistries (LiCoPO4, LiNi0.5Mn1.5O4) to about 5 V.
pub const MAX_CELL_VOLTS: f64 = 6.0;

/// Reads an OCV curve, CSV `soc,ocv_v`: state of charge from 0 to 1, both strictly increasing.
pub fn read_ocv(path: &Path) -> Result<Vec<(f64, f64)>, String> {
    let shown = path.display();
    let text = read_text(path, MAX_FILE_BYTES).map_err(|e| format!("{shown}: {e}"))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header = lines.next().ok_or_else(|| format!("{shown}: empty file"))?;
    if header.split(',').map(str::trim).collect::<Vec<_>>() != ["soc", "ocv_v"] {
        return Err(format!("{shown}: header must be soc,ocv_v"));
    }
    let mut points: Vec<(f64, f64)> = Vec::new();
    for (i, line) in lines.enumerate() {
        let v: Vec<f64> = line
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("{shown}: data row {}: expected two numbers", i + 1))?;
        if v.len() != 2 || !v.iter().all(|x| x.is_finite()) {
            return Err(format!("{shown}: data row {}: expected a state of charge and a voltage", i + 1));
        }
        if !(0.0..=1.0).contains(&v[0]) {
            return Err(format!("{shown}: data row {}: state of charge {} is outside [0, 1]", i + 1, Num(v[0])));
        }
        if !(v[1] > 0.0 && v[1] <= MAX_CELL_VOLTS) {
            return Err(format!(
                "{shown}: data row {}: {} V is no cell's voltage: must be within (0, {MAX_CELL_VOLTS}] V \
                 (no electrochemical cell reaches 6 V; give a module as cells in series)",
                i + 1,
                Num(v[1])
            ));
        }
        if let Some(&(s, o)) = points.last() {
            if v[0] <= s || v[1] <= o {
                return Err(format!(
                    "{shown}: data row {}: state of charge and voltage must both increase (the curve is not monotone)",
                    i + 1
                ));
            }
        }
        points.push((v[0], v[1]));
    }
    match (points.first(), points.last()) {
        (Some(a), Some(b)) if a.0 == 0.0 && b.0 == 1.0 => Ok(points),
        _ => Err(format!("{shown}: the curve must span state of charge 0 to 1")),
    }
}

fn rotor_group(path: &Path, at: &str, g: &RotorGroupSpec) -> Result<RotorGroup, (String, String)> {
    let f = |name: &str| format!("{at}.{name}");
    if g.name.trim().is_empty() {
        return Err((f("name"), "must not be empty".into()));
    }
    plain_text(&f("name"), &g.name)?;
    if g.count == 0 {
        return Err((f("count"), "must be at least 1".into()));
    }
    within(&f("count"), g.count as f64, 1.0, 64.0, "rotors at one station")?;
    if g.blades == 0 {
        return Err((f("blades"), "must be at least 1".into()));
    }
    within(&f("blades"), g.blades as f64, 1.0, 20.0, "blades per rotor")?;
    positive(&f("diameter_m"), g.diameter_m)?;
    let diameter = within(&f("diameter_m"), g.diameter_m, 0.05, 50.0, "0.05 to 50 m")?;
    let radius = diameter / 2.0;
    let blade = match (g.model, &g.blade) {
        (RotorModel::BladeElement, Some(b)) => {
            if g.tip_speed_mode != TipSpeedMode::Constant {
                return Err((
                    f("tip_speed_mode"),
                    "a blade-element rotor holds its rated tip speed and sets its collective: \"constant\" only".into(),
                ));
            }
            if g.max_ct_sigma.is_some() {
                return Err((
                    f("max_ct_sigma"),
                    "a blade-element rotor's sections set its stall: give no limit".into(),
                ));
            }
            if g.profile_power.is_some() {
                return Err((
                    f("profile_power"),
                    "applies to model = \"momentum\" only (a blade-element rotor's drag is its sections')".into(),
                ));
            }
            Some(blade(path, &f("blade"), b, g.blades, radius, g.tip_speed_mps)?)
        }
        (RotorModel::BladeElement, None) => {
            return Err((f("blade"), "missing table (model = \"blade_element\" needs the blade's geometry)".into()))
        }
        (RotorModel::Momentum, Some(_)) => {
            return Err((
                f("blade"),
                "applies to model = \"blade_element\" only (this group's model is momentum)".into(),
            ))
        }
        (RotorModel::Momentum, None) => None,
    };
    let solidity = match (g.solidity, g.chord_m, &blade) {
        // The blade's own thrust-weighted solidity; a solidity given beside it must agree.
        (given, None, Some(b)) => {
            let own = b.blade.solidity;
            if let Some(s) = given.filter(|s| !(s.is_finite() && (s - own).abs() <= 0.01 * own)) {
                return Err((
                    f("solidity"),
                    format!("{s} disagrees with the blade's thrust-weighted solidity {own:.4} (more than 1 %)"),
                ));
            }
            own
        }
        (_, Some(_), Some(_)) => {
            return Err((f("chord_m"), "give the chord in [rotors.blade] for model = \"blade_element\"".into()))
        }
        (s, c, None) => momentum_solidity(&f, g, s, c, radius)?,
    };
    let cd0 = match (g.cd0, &blade) {
        (Some(c), _) => c,
        // Unused by the blade model (its sections' drag is the polar's); NaN so that no reading
        // of it goes unnoticed.
        (None, Some(_)) => f64::NAN,
        (None, None) => return Err((f("cd0"), "missing field (the momentum model's Eq. 5 needs it)".into())),
    };

    let tip_speed = positive(&f("tip_speed_mps"), g.tip_speed_mps)?;
    let max_tip = MAX_TIP_MACH * SEA_LEVEL_SOUND_MPS;
    if tip_speed > max_tip {
        return Err((
            f("tip_speed_mps"),
            format!(
                "{tip_speed} m/s is tip Mach {:.2} at sea level; at most {MAX_TIP_MACH} ({max_tip:.1} m/s), \
                 past which the tips' compressibility drag rise breaks Eq. 4's constant C_d0",
                tip_speed / SEA_LEVEL_SOUND_MPS
            ),
        ));
    }
    if blade.is_none() {
        if !(cd0.is_finite() && cd0 >= 0.0) {
            return Err((f("cd0"), format!("must be >= 0 and finite, got {}", Num(cd0))));
        }
        within(&f("cd0"), cd0, 0.0, 1.0, "a section drag coefficient")?;
    }
    if !(g.kappa.is_finite() && g.kappa >= 1.0) {
        return Err((f("kappa"), format!("must be >= 1 and finite, got {}", Num(g.kappa))));
    }
    within(&f("kappa"), g.kappa, 1.0, 3.0, "an induced power factor")?;
    finite(&f("x_m"), g.x_m)?;
    finite(&f("z_m"), g.z_m)?;
    within(&f("x_m"), g.x_m, -100.0, 100.0, "a station within 100 m of the CG")?;
    within(&f("z_m"), g.z_m, -100.0, 100.0, "a station within 100 m of the CG")?;
    let max_thrust = positive(&f("max_thrust_n"), g.max_thrust_n)?;
    within(&f("max_thrust_n"), max_thrust, 0.0, 1e7, "at most 10 MN per rotor")?;
    let least = g.tip_speed_mode == TipSpeedMode::LeastPower;
    let min = match g.tip_speed_min_mps {
        Some(v) => within(&f("tip_speed_min_mps"), v, 1.0, tip_speed, "from 1 m/s to tip_speed_mps")?,
        None => 0.5 * tip_speed,
    };
    let max_ct_sigma = match (&g.max_ct_sigma, &blade) {
        (_, Some(_)) => LoadingLimit::Unchecked,
        (Some(spec::LimitSpec::Value(v)), None) => {
            LoadingLimit::Constant(within(&f("max_ct_sigma"), *v, 0.01, 1.0, "a blade loading C_T/sigma")?)
        }
        (Some(spec::LimitSpec::Rule(r)), None) if r == "untwisted_blade" => LoadingLimit::Blade,
        (Some(spec::LimitSpec::Rule(r)), None) if r == "none" => LoadingLimit::Unchecked,
        (Some(spec::LimitSpec::Rule(r)), None) => {
            return Err((
                f("max_ct_sigma"),
                format!("{:?}: give a number, \"untwisted_blade\" or \"none\"", printable(r)),
            ))
        }
        (None, None) => LoadingLimit::Blade,
    };
    let max_advance = match g.max_advance_ratio {
        Some(v) => within(&f("max_advance_ratio"), v, 0.05, 1.0, "an advance ratio")?,
        None => DEFAULT_MAX_ADVANCE,
    };
    if !least && g.tip_speed_min_mps.is_some() {
        return Err((f("tip_speed_min_mps"), "applies to tip_speed_mode = \"least_power\" only".into()));
    }
    let max_power = match g.max_power_kw {
        Some(kw) => Some(within(&f("max_power_kw"), kw, 0.1, 1e5, "a motor rating of 0.1 kW to 100 MW")? * 1e3),
        None => None,
    };
    let peak = match (g.peak_power_kw, g.peak_s, max_power) {
        (Some(kw), Some(s), Some(continuous)) => {
            let w = within(&f("peak_power_kw"), kw, 0.1, 1e5, "a motor rating of 0.1 kW to 100 MW")? * 1e3;
            if w < continuous {
                return Err((
                    f("peak_power_kw"),
                    format!("{} kW is below max_power_kw, the continuous rating", Num(kw)),
                ));
            }
            Some((w, within(&f("peak_s"), s, 0.1, 86_400.0, "a duration of 0.1 s to a day")?))
        }
        (Some(_), _, None) | (None, Some(_), None) => {
            let field = if g.peak_power_kw.is_some() { "peak_power_kw" } else { "peak_s" };
            return Err((f(field), "needs max_power_kw, the continuous rating it is above".into()));
        }
        (Some(_), None, _) => return Err((f("peak_s"), "missing field (peak_power_kw needs its duration)".into())),
        (None, Some(_), _) => return Err((f("peak_power_kw"), "missing field (peak_s needs its power)".into())),
        (None, None, _) => None,
    };
    Ok(RotorGroup {
        name: g.name.clone(),
        role: g.role,
        count: g.count as usize,
        rotor: Rotor { radius, tip_speed, solidity, cd0, kappa: g.kappa, profile: g.profile_power.unwrap_or_default() },
        blades: g.blades,
        max_thrust,
        speed: SpeedLaw { mode: g.tip_speed_mode, min, max_ct_sigma, max_advance },
        max_power,
        peak,
        blade: blade.map(Arc::new),
    })
}

/// A `[rotors.blade]` table checked and cut into annuli, its polars read (`at`: its field).
fn blade(
    path: &Path,
    at: &str,
    b: &spec::BladeSpec,
    blades: u32,
    radius: f64,
    tip_speed: f64,
) -> Result<BladeModel, (String, String)> {
    let f = |name: &str| format!("{at}.{name}");
    let n = b.r_over_r.len();
    if n < 2 {
        return Err((f("r_over_r"), format!("needs at least 2 stations, has {n}")));
    }
    let chords: Vec<f64> = match (&b.chord_over_r, &b.chord_m) {
        (Some(c), None) => c.clone(),
        (None, Some(c)) => c.iter().map(|m| m / radius).collect(),
        (Some(_), Some(_)) => return Err((f("chord_m"), "give chord_over_r or chord_m, not both".into())),
        (None, None) => return Err((f("chord_over_r"), "missing field (or give chord_m)".into())),
    };
    let chord_field = if b.chord_m.is_some() { "chord_m" } else { "chord_over_r" };
    for (name, len) in [(chord_field, chords.len()), ("twist_deg", b.twist_deg.len())] {
        if len != n {
            return Err((f(name), format!("has {len} values for {n} stations (r_over_r)")));
        }
    }
    let root_cutout = match b.root_cutout {
        Some(r) => within(&f("root_cutout"), r, 0.0, 0.89, "a radius r/R inboard of the tip")?,
        None => b.r_over_r[0],
    };
    // Viterna's 90-deg drag for the blade's aspect ratio: its span over its mean chord.
    let mean_chord = chords.iter().sum::<f64>() / n as f64;
    let aspect = (1.0 - root_cutout) / mean_chord.max(1e-6);
    let texts = std::cell::RefCell::new(String::new());
    let polar = |rel: &str| -> Result<Polar, (String, String)> {
        let file = catalog_file(path, rel).map_err(|r| (f("airfoil"), r))?;
        let text = read_text(&file, MAX_FILE_BYTES).map_err(|e| (f("airfoil"), format!("{}: {e}", file.display())))?;
        let points = parse_airfoil(&text, &file).map_err(|r| (f("airfoil"), r))?;
        // Each file's length before it, so that no two sets of files read as the same text.
        texts.borrow_mut().push_str(&format!("{}:{text}", text.len()));
        Polar::new(points, viterna_cd_max(aspect)).map_err(|e| (f("airfoil"), format!("{}: {e}", file.display())))
    };
    let (sections, index): (Vec<Section>, Vec<usize>) = match &b.airfoil {
        spec::AirfoilSpec::One(a) => (vec![Section::one(polar(a)?)], vec![0; n]),
        spec::AirfoilSpec::PerStation(list) if list.len() == n => {
            let mut names: Vec<&String> = Vec::new();
            let mut sections = Vec::new();
            let mut index = Vec::with_capacity(n);
            for rel in list {
                match names.iter().position(|t| *t == rel) {
                    Some(i) => index.push(i),
                    None => {
                        names.push(rel);
                        sections.push(Section::one(polar(rel)?));
                        index.push(sections.len() - 1);
                    }
                }
            }
            (sections, index)
        }
        spec::AirfoilSpec::PerStation(list) => {
            return Err((
                f("airfoil"),
                format!("has {} tables for {n} stations: give one, or one per station", list.len()),
            ))
        }
        spec::AirfoilSpec::ByReynolds(t) => {
            if t.reynolds.len() != t.tables.len() || t.tables.is_empty() {
                return Err((
                    f("airfoil.tables"),
                    format!(
                        "{} tables for {} Reynolds numbers: give one table per number",
                        t.tables.len(),
                        t.reynolds.len()
                    ),
                ));
            }
            let tables = t.tables.iter().map(|rel| polar(rel)).collect::<Result<Vec<_>, _>>()?;
            let section = Section::by_reynolds(t.reynolds.iter().copied().zip(tables).collect()).ok_or_else(|| {
                (f("airfoil.reynolds"), "must be positive, finite and strictly increasing".to_string())
            })?;
            (vec![section], vec![0; n])
        }
    };
    let stations: Vec<Station> = (0..n)
        .map(|i| Station { r: b.r_over_r[i], chord: chords[i], twist: b.twist_deg[i].to_radians(), polar: index[i] })
        .collect();
    let blade = Blade::new(blades, root_cutout, &stations, sections).map_err(|e| {
        let field = match e {
            crate::physics::blade::BladeError::Chord(_) => chord_field,
            crate::physics::blade::BladeError::Twist(_) => "twist_deg",
            crate::physics::blade::BladeError::Cutout => "root_cutout",
            _ => "r_over_r",
        };
        (f(field), e.to_string())
    })?;
    let [lo, hi] = b.collective_deg.unwrap_or([0.0, 0.0]);
    if !(lo.is_finite() && hi.is_finite() && lo <= hi && lo >= -45.0 && hi <= 60.0) {
        return Err((
            f("collective_deg"),
            format!("[{}, {}] must be [least, most] within -45..60 deg", Num(lo), Num(hi)),
        ));
    }
    let key = format!("{b:?} {blades} {radius} {tip_speed}\n{}", texts.borrow());
    Ok(BladeModel {
        blade,
        collective: (lo.to_radians(), hi.to_radians()),
        tip_speed,
        radius,
        key,
        map: std::sync::OnceLock::new(),
    })
}

/// A rotor file's groups, validated (a test stand's: no aircraft round them).
#[derive(Debug, Clone)]
pub struct RotorFile {
    pub name: String,
    pub groups: Vec<RotorGroup>,
}

/// Whether a TOML table is a rotor file's: a name and rotor groups, nothing of an aircraft
/// (an aircraft file that lacks a field is still an aircraft file, and told what it lacks).
pub fn is_rotor_table(table: &toml::Table) -> bool {
    table.contains_key("rotors") && table.keys().all(|k| k == "name" || k == "rotors")
}

/// The rotor groups of a catalog file given as a TOML table: a rotor file's, or an aircraft's.
pub fn groups_from_table(path: &Path, table: toml::Table) -> Result<Vec<RotorGroup>, CatalogError> {
    if is_rotor_table(&table) {
        rotors_from_table(path, table).map(|r| r.groups)
    } else {
        from_table(path, table).map(|a| a.groups)
    }
}

/// Validates a rotor file given as a TOML table.
pub fn rotors_from_table(path: &Path, table: toml::Table) -> Result<RotorFile, CatalogError> {
    let err = |(field, reason): (String, String)| CatalogError { file: path.to_path_buf(), field, reason };
    let spec: spec::RotorFileSpec = from_toml(toml::Value::Table(table)).map_err(err)?;
    plain_text("name", &spec.name).map_err(err)?;
    if spec.rotors.is_empty() {
        return Err(err(("rotors".into(), "at least one rotor group is needed".into())));
    }
    let mut groups: Vec<RotorGroup> = Vec::new();
    for (i, g) in spec.rotors.iter().enumerate() {
        let group = rotor_group(path, &format!("rotors[{i}]"), g).map_err(err)?;
        if groups.iter().any(|o| o.name == group.name) {
            return Err(err((format!("rotors[{i}].name"), format!("duplicate group name {:?}", group.name))));
        }
        groups.push(group);
    }
    Ok(RotorFile { name: spec.name, groups })
}

/// A momentum rotor's solidity: given, or from blades and chord by Eq. 6.
fn momentum_solidity(
    f: &dyn Fn(&str) -> String,
    g: &RotorGroupSpec,
    solidity: Option<f64>,
    chord: Option<f64>,
    radius: f64,
) -> Result<f64, (String, String)> {
    Ok(match (solidity, chord) {
        (Some(s), None) => in_range(&f("solidity"), s, 0.0, 1.0)?,
        (None, Some(c)) => {
            let c = positive(&f("chord_m"), c)?;
            in_range(&f("chord_m"), g.blades as f64 * c / (std::f64::consts::PI * radius), 0.0, 1.0)?
        }
        (Some(s), Some(c)) => {
            // Both given: they must agree through Eq. 6, sigma = N_b c / (pi R), within 1 %.
            let c = positive(&f("chord_m"), c)?;
            let eq6 = g.blades as f64 * c / (std::f64::consts::PI * radius);
            if !(s.is_finite() && (s - eq6).abs() <= 0.01 * eq6) {
                return Err((
                    f("solidity"),
                    format!(
                        "{s} disagrees with Eq. 6 from blades and chord_m: {} x {c} m / (pi x {radius} m) = {eq6:.4}",
                        g.blades
                    ),
                ));
            }
            in_range(&f("solidity"), s, 0.0, 1.0)?
        }
        (None, None) => return Err((f("solidity"), "missing field (or give chord_m)".into())),
    })
}

/// Reads a polar CSV with header `alpha_deg,cl,cd[,cm]`; angles in degrees become radians.
pub fn read_airfoil(path: &Path) -> Result<Vec<PolarPoint>, String> {
    let text = read_text(path, MAX_FILE_BYTES).map_err(|e| format!("{}: {e}", path.display()))?;
    parse_airfoil(&text, path)
}

/// A polar CSV's text (`read_airfoil`), read from `path` (named in its errors).
fn parse_airfoil(text: &str, path: &Path) -> Result<Vec<PolarPoint>, String> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header = lines.next().ok_or_else(|| format!("{}: empty file", path.display()))?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    if cols.len() < 3 || cols[..3] != ["alpha_deg", "cl", "cd"] {
        return Err(format!("{}: header must start alpha_deg,cl,cd", path.display()));
    }
    let mut points = Vec::new();
    for (i, line) in lines.enumerate() {
        let v: Result<Vec<f64>, _> = line.split(',').take(3).map(|s| s.trim().parse::<f64>()).collect();
        match v {
            Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
                points.push(PolarPoint { alpha: v[0].to_radians(), cl: v[1], cd: v[2] })
            }
            _ => return Err(format!("{}: data row {}: expected three finite numbers", path.display(), i + 1)),
        }
    }
    Ok(points)
}

/// Aircraft files in a folder (`*.toml`), sorted by name.
pub fn files_in(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}
