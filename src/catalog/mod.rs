//! The aircraft catalog: files as written (`spec`) resolved into validated aircraft in SI units.
//! Every error names the file, the field and the reason; nothing downstream sees raw input.

pub mod spec;

use crate::mission::plan::Landing;
use crate::physics::airfoil::{viterna_cd_max, Polar, PolarPoint};
use crate::physics::rotor::Rotor;
use crate::physics::trim::{GroupGeometry, Layout, Role, MAX_UNKNOWNS};
use crate::physics::wing::Wing;
use spec::{AircraftSpec, RotorGroupSpec};
use std::fmt;
use std::path::{Path, PathBuf};

/// A bad input: which file, which field, why.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogError {
    pub file: PathBuf,
    pub field: String,
    pub reason: String,
}

impl fmt::Display for CatalogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}: {}", self.file.display(), self.field, self.reason)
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
    /// J.
    pub battery_energy: f64,
    pub electrical_efficiency: f64,
    pub propulsive_efficiency: f64,
    pub landing: Landing,
    pub wing: Wing,
    pub groups: Vec<RotorGroup>,
    pub layout: Layout,
}

/// Reads and validates one aircraft file.
pub fn load(path: &Path) -> Result<Aircraft, CatalogError> {
    from_table(path, load_table(path)?)
}

/// Reads an aircraft file as a TOML table (syntax only).
pub fn load_table(path: &Path) -> Result<toml::Table, CatalogError> {
    let err = |field: &str, reason: String| CatalogError { file: path.to_path_buf(), field: field.into(), reason };
    let text = std::fs::read_to_string(path).map_err(|e| err("-", format!("cannot read: {e}")))?;
    text.parse().map_err(|e: toml::de::Error| err("-", syntax_message(&text, &e)))
}

/// Validates an aircraft given as a TOML table (a file's, perhaps with overrides applied).
pub fn from_table(path: &Path, table: toml::Table) -> Result<Aircraft, CatalogError> {
    let spec: AircraftSpec = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        let message = inner.message().to_string();
        let (field, reason) = describe_serde(&field, &message);
        CatalogError { file: path.to_path_buf(), field, reason }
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
        Err((field.to_string(), format!("must be a positive finite number, got {v}")))
    }
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<f64, (String, String)> {
    if v.is_finite() && v > lo && v <= hi {
        Ok(v)
    } else {
        Err((field.to_string(), format!("must be in ({lo}, {hi}], got {v}")))
    }
}

fn finite(field: &str, v: f64) -> Result<f64, (String, String)> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err((field.to_string(), format!("must be finite, got {v}")))
    }
}

/// Checks a spec and converts it to SI.
pub fn resolve(path: &Path, spec: AircraftSpec) -> Result<Aircraft, CatalogError> {
    let id = path.file_stem().and_then(|s| s.to_str()).unwrap_or("aircraft").to_string();
    resolve_fields(path, &spec, id).map_err(|(field, reason)| CatalogError { file: path.to_path_buf(), field, reason })
}

fn resolve_fields(path: &Path, spec: &AircraftSpec, id: String) -> Result<Aircraft, (String, String)> {
    let mass = positive("mass_kg", spec.mass_kg)?;
    let energy = positive("battery_energy_kwh", spec.battery_energy_kwh)?;
    let eta_e = in_range("electrical_efficiency", spec.electrical_efficiency, 0.0, 1.0)?;
    let eta_p = in_range("propulsive_efficiency", spec.propulsive_efficiency, 0.0, 1.0)?;
    let w = &spec.wing;
    let span = positive("wing.span_m", w.span_m)?;
    let area = positive("wing.area_m2", w.area_m2)?;
    let oswald = in_range("wing.oswald", w.oswald, 0.0, 1.0)?;
    let incidence = finite("wing.incidence_deg", w.incidence_deg)?;
    if incidence.abs() > 20.0 {
        return Err(("wing.incidence_deg".into(), format!("must be within +/-20 deg, got {incidence}")));
    }
    if !(w.cd_fuselage.is_finite() && w.cd_fuselage >= 0.0) {
        return Err(("wing.cd_fuselage".into(), format!("must be >= 0 and finite, got {}", w.cd_fuselage)));
    }
    let aspect_ratio = span * span / area;
    let airfoil_path = path.parent().unwrap_or(Path::new(".")).join(&w.airfoil);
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
        let group = rotor_group(&format!("rotors[{i}]"), g)?;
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
    Ok(Aircraft {
        id,
        name: spec.name.clone(),
        configuration: spec.configuration.clone(),
        mass,
        battery_energy: energy * 3.6e6,
        electrical_efficiency: eta_e,
        propulsive_efficiency: eta_p,
        landing: spec.landing,
        wing,
        groups,
        layout,
    })
}

fn rotor_group(at: &str, g: &RotorGroupSpec) -> Result<RotorGroup, (String, String)> {
    let f = |name: &str| format!("{at}.{name}");
    if g.name.trim().is_empty() {
        return Err((f("name"), "must not be empty".into()));
    }
    if g.count == 0 {
        return Err((f("count"), "must be at least 1".into()));
    }
    if g.blades == 0 {
        return Err((f("blades"), "must be at least 1".into()));
    }
    let diameter = positive(&f("diameter_m"), g.diameter_m)?;
    let radius = diameter / 2.0;
    let solidity = match (g.solidity, g.chord_m) {
        (Some(s), None) => in_range(&f("solidity"), s, 0.0, 1.0)?,
        (None, Some(c)) => {
            let c = positive(&f("chord_m"), c)?;
            in_range(&f("chord_m"), g.blades as f64 * c / (std::f64::consts::PI * radius), 0.0, 1.0)?
        }
        (Some(_), Some(_)) => return Err((f("solidity"), "give solidity or chord_m, not both".into())),
        (None, None) => return Err((f("solidity"), "missing field (or give chord_m)".into())),
    };
    let tip_speed = positive(&f("tip_speed_mps"), g.tip_speed_mps)?;
    if !(g.cd0.is_finite() && g.cd0 >= 0.0) {
        return Err((f("cd0"), format!("must be >= 0 and finite, got {}", g.cd0)));
    }
    if !(g.kappa.is_finite() && g.kappa >= 1.0) {
        return Err((f("kappa"), format!("must be >= 1 and finite, got {}", g.kappa)));
    }
    finite(&f("x_m"), g.x_m)?;
    finite(&f("z_m"), g.z_m)?;
    let max_thrust = positive(&f("max_thrust_n"), g.max_thrust_n)?;
    Ok(RotorGroup {
        name: g.name.clone(),
        role: g.role,
        count: g.count as usize,
        rotor: Rotor { radius, tip_speed, solidity, cd0: g.cd0, kappa: g.kappa },
        blades: g.blades,
        max_thrust,
    })
}

/// Reads a polar CSV with header `alpha_deg,cl,cd[,cm]`; angles in degrees become radians.
pub fn read_airfoil(path: &Path) -> Result<Vec<PolarPoint>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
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
            Ok(v) if v.len() == 3 => points.push(PolarPoint { alpha: v[0].to_radians(), cl: v[1], cd: v[2] }),
            _ => return Err(format!("{}: data row {}: expected three numbers", path.display(), i + 1)),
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
