//! Sizing an aircraft to a mission: the take-off mass iterated until the weights
//! (`physics::weights`) and the mission agree. An aircraft file is the template: its layout,
//! sections, efficiencies and `[weights]`; the design rules say what scales with the mass (the
//! hover rotors' diameter at a disk loading, the wing's area at a wing loading and its span at an
//! aspect ratio, the battery from the mission's energy, each motor's rating from its rotor's peak
//! power on the mission with a margin) and what is held (whatever a rule leaves out). Each
//! iteration is a design written as a catalog table, read as any file is and flown through the
//! mission with every check the missions study makes; the last is the sized aircraft's file, so
//! that flying it again gives its mission's energy exactly.
//!
//! The mass is found by the secant method on the weights' excess W(m) - m (a fixed-point step to
//! start, and wherever the secant would leave the range). While it iterates the aircraft flies on
//! an ideal store of the greatest energy a file may hold, so that no energy check binds a flight:
//! only the physics does (trim, blade loading, tip Mach); the energy the mission drew sizes the
//! battery. A cell pack is then given the strings that hold that energy in its usable window,
//! rounded up, the mass closed again with the pack held, and the pack flown: a pack that meets a
//! limit (its floor, a C-rate, its voltage, its temperature) takes more strings until it flies.

use crate::catalog::{self, Aircraft, CatalogError};
use crate::mission::evaluate::{evaluate, MissionResult, Settings, Status};
use crate::mission::plan::{MissionParams, ReserveKind};
use crate::physics::trim::Role;
use crate::physics::weights::{self, Breakdown, Inputs, RotorSet};
use crate::vocab::{Landing, Num, SegmentKind};
use std::path::Path;

/// The greatest store a file may hold, kWh: what the iterations fly on.
const UNBOUNDED_KWH: f64 = 100_000.0;

/// How the battery is sized.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BatteryRule {
    /// From the mission's energy (main and reserve) over the usable share.
    Mission,
    /// The template's, held: the mission must fit in it.
    Fixed,
}

/// What a loading rule holds as the mass changes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scaling {
    /// The size (rotor diameter, wing area): the loading follows the mass.
    Held,
    /// The loading, N/m^2 (None: the template's at its mass): the size follows the mass.
    Loading(Option<f64>),
}

/// The design rules.
#[derive(Debug, Clone, PartialEq)]
pub struct Rules {
    /// The hover disk loading, N/m^2: every lift and tilt group's diameter scales by one factor
    /// so that the weight over their disks is this (pushers are held).
    pub disk_loading: Scaling,
    /// The wing loading, N/m^2: the wing's area scales.
    pub wing_loading: Scaling,
    /// The wing's aspect ratio (None: the template's).
    pub aspect_ratio: Option<f64>,
    pub battery: BatteryRule,
    /// Ideal store: the share of its energy a mission may draw (its depth of discharge and
    /// health; a pack has its own window).
    pub usable: f64,
    /// Each motor rated at its rotor's peak shaft power on the mission times (1 + this).
    pub motor_margin: f64,
    /// The closure's tolerance on W(m) - m, kg.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Beyond this mass the iteration has diverged, kg.
    pub max_mass: f64,
    /// The cells' specific energy, J/kg (None: the template's): a pack's cells weigh their
    /// energy over it, an ideal store its energy over it divided by the pack over its cells.
    pub cell_specific_energy: Option<f64>,
}

/// A design: what the rules set at one mass.
#[derive(Debug, Clone, PartialEq)]
struct Design {
    mass: f64,
    /// The hover groups' diameter factor over the template's.
    scale: f64,
    wing_area: f64,
    span: f64,
    /// Ideal store: its energy, J (pack: the strings).
    energy: f64,
    parallel: Option<u32>,
    /// Each group's motor rating per rotor, W (None: unrated, while iterating).
    ratings: Option<Vec<f64>>,
}

/// A sized aircraft.
#[derive(Debug, Clone)]
pub struct Sized {
    /// The sized aircraft's catalog file.
    pub table: toml::Table,
    pub aircraft: Aircraft,
    pub weights: Breakdown,
    /// Flights the closure took (the pack's included).
    pub iterations: usize,
    pub main: MissionResult,
    pub reserve: MissionResult,
    /// The energy the mission drew, J (main and what the reserve keeps), on the run's basis.
    pub mission_energy: f64,
    /// Each group: its rating per rotor (W) and the segment of its peak.
    pub ratings: Vec<(f64, SegmentKind)>,
    /// What set the battery: the mission's energy, or the pack limit that asked more strings.
    pub battery_sized_by: String,
    /// The hover disk loading and wing loading, N/m^2.
    pub disk_loading: f64,
    pub wing_loading: f64,
    /// The cells' specific energy, J/kg: a pack's cell energy over its mass, or an ideal store's
    /// pack specific energy times the pack over its cells.
    pub cell_specific_energy: f64,
}

/// A sizing that did not close: after how many flights, at what mass, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Unsized {
    pub iterations: usize,
    pub mass: Option<f64>,
    pub reason: String,
}

/// What one design's flight gave.
struct Flight {
    main: MissionResult,
    reserve: MissionResult,
    /// J.
    energy: f64,
    /// Each group's peak shaft power per rotor (W) and the segment where it was.
    peaks: Vec<(f64, SegmentKind)>,
}

/// Sizes the aircraft of `template` (a catalog table read from `path`) to the mission of
/// `params` with one landing.
pub fn size(
    path: &Path,
    template: &toml::Table,
    params: &MissionParams,
    landing: Landing,
    settings: Settings,
    rules: &Rules,
) -> Result<Sized, Unsized> {
    let fail = |iterations: usize, mass: Option<f64>, reason: String| Unsized { iterations, mass, reason };
    let base = catalog::from_table(path, template.clone()).map_err(|e| fail(0, None, e.to_string()))?;
    let Some(w) = base.weights.clone() else {
        return Err(fail(0, None, format!("{}: weights: missing table: sizing reads [weights]", path.display())));
    };
    let cell = match &base.pack {
        None => None,
        Some(p) if rules.cell_specific_energy.is_some() => {
            Some((p.clone(), p.cell.energy() / rules.cell_specific_energy.unwrap_or(f64::NAN)))
        }
        Some(p) => {
            let grams = template
                .get("battery")
                .and_then(|b| b.get("cell"))
                .and_then(|c| c.get("mass_g"))
                .and_then(|m| m.as_float().or(m.as_integer().map(|i| i as f64)));
            let Some(g) = grams else {
                return Err(fail(
                    0,
                    None,
                    format!("{}: battery.cell.mass_g: missing field: sizing weighs the cells", path.display()),
                ));
            };
            Some((p.clone(), g / 1e3))
        }
    };
    let flights = std::cell::Cell::new(0);
    let sizer = Sizer { path, template, base: &base, weights: &w, cell, params, landing, settings, rules, flights };
    sizer.close()
}

struct Sizer<'a> {
    path: &'a Path,
    template: &'a toml::Table,
    base: &'a Aircraft,
    weights: &'a catalog::Weights,
    /// The pack and its cell's mass, kg.
    cell: Option<(crate::physics::battery::Pack, f64)>,
    params: &'a MissionParams,
    landing: Landing,
    settings: Settings,
    rules: &'a Rules,
    /// Flights so far.
    flights: std::cell::Cell<usize>,
}

impl Sizer<'_> {
    /// The template's hover disk area, m^2.
    fn hover_area(&self) -> f64 {
        self.base.groups.iter().filter(|g| g.role != Role::Pusher).map(|g| g.count as f64 * g.rotor.disk_area()).sum()
    }

    /// The design the rules give at `mass` with a battery and ratings.
    fn design(&self, mass: f64, energy: f64, parallel: Option<u32>, ratings: Option<Vec<f64>>) -> Design {
        let weight = mass * crate::physics::G;
        let template = self.base.mass * crate::physics::G;
        let wing = &self.base.wing;
        let scale = match self.rules.disk_loading {
            Scaling::Held => 1.0,
            Scaling::Loading(dl) => (weight / (dl.unwrap_or(template / self.hover_area()) * self.hover_area())).sqrt(),
        };
        let wing_area = match self.rules.wing_loading {
            Scaling::Held => wing.area,
            Scaling::Loading(wl) => weight / wl.unwrap_or(template / wing.area),
        };
        let aspect = self.rules.aspect_ratio.unwrap_or(wing.aspect_ratio);
        Design { mass, scale, wing_area, span: (aspect * wing_area).sqrt(), energy, parallel, ratings }
    }

    /// A design as a catalog table: the template with the rules' values written in.
    fn table(&self, d: &Design) -> toml::Table {
        let mut t = self.template.clone();
        let num = toml::Value::Float;
        t.insert("mass_kg".into(), num(d.mass));
        t.insert("max_takeoff_mass_kg".into(), num(d.mass));
        if t.get("min_mass_kg").and_then(value).is_some_and(|m| m >= d.mass) {
            t.remove("min_mass_kg");
        }
        if let Some(wing) = t.get_mut("wing").and_then(|w| w.as_table_mut()) {
            wing.insert("area_m2".into(), num(d.wing_area));
            wing.insert("span_m".into(), num(d.span));
        }
        match d.parallel {
            Some(p) => {
                t.remove("battery_energy_kwh");
                if let Some(b) = t.get_mut("battery").and_then(|b| b.as_table_mut()) {
                    b.insert("parallel".into(), toml::Value::Integer(p.into()));
                }
            }
            None if self.cell.is_some() => {
                // (a trial on the ideal store: the flight reads no weights, whose pack is gone)
                t.remove("battery");
                t.remove("weights");
                t.insert("battery_energy_kwh".into(), num(d.energy / 3.6e6));
            }
            // (rounded up to the Wh: the store holds the energy as its file reads it back)
            None => {
                t.insert("battery_energy_kwh".into(), num((d.energy / 3.6e3).ceil() / 1e3));
            }
        }
        // The tail at the design's wing, as the file will weigh it when sized again.
        if let (Some((h, v, _)), Some(tail)) =
            (self.tail(d), t.get_mut("weights").and_then(|w| w.get_mut("tail")).and_then(|x| x.as_table_mut()))
        {
            tail.insert("horizontal_area_m2".into(), num(h.area));
            tail.insert("vertical_area_m2".into(), num(v.area));
        }
        // The cells the rule gives, weighed as the file will weigh them when sized again.
        if let Some(e) = self.rules.cell_specific_energy {
            match (&self.cell, t.get_mut("battery").and_then(|b| b.get_mut("cell")).and_then(|c| c.as_table_mut())) {
                (Some((_, kg)), Some(cell)) => {
                    cell.insert("mass_g".into(), num(kg * 1e3));
                }
                (None, _) => {
                    if let Some(w) = t.get_mut("weights").and_then(|w| w.as_table_mut()) {
                        w.insert("pack_specific_energy_wh_kg".into(), num(e / self.weights.pack_over_cells / 3600.0));
                    }
                }
                _ => {}
            }
        }
        if let Some(rotors) = t.get_mut("rotors").and_then(|r| r.as_array_mut()) {
            for (i, r) in rotors.iter_mut().enumerate() {
                let Some(r) = r.as_table_mut() else { continue };
                let hover = self.base.groups.get(i).is_some_and(|g| g.role != Role::Pusher);
                if hover && d.scale != 1.0 {
                    let k = d.scale;
                    for (key, power) in [("diameter_m", 1), ("chord_m", 1), ("max_thrust_n", 2)] {
                        if let Some(v) = r.get(key).and_then(value) {
                            r.insert(key.into(), num(v * k.powi(power)));
                        }
                    }
                    if let Some(chords) =
                        r.get_mut("blade").and_then(|b| b.get_mut("chord_m")).and_then(|c| c.as_array_mut())
                    {
                        for c in chords.iter_mut() {
                            if let Some(v) = value(c) {
                                *c = num(v * k);
                            }
                        }
                    }
                }
                let ratio = match (r.get("peak_power_kw").and_then(value), r.get("max_power_kw").and_then(value)) {
                    (Some(p), Some(m)) => Some(p / m),
                    _ => None,
                };
                match d.ratings.as_ref().map(|rs| rs[i]) {
                    Some(rating) => {
                        r.insert("max_power_kw".into(), num(rating / 1e3));
                        if let Some(ratio) = ratio {
                            r.insert("peak_power_kw".into(), num(rating * ratio / 1e3));
                        }
                    }
                    None => {
                        for key in ["max_power_kw", "peak_power_kw", "peak_s"] {
                            r.remove(key);
                        }
                    }
                }
            }
        }
        t
    }

    /// Flies a design: the mission's energy and each group's peak, or why it cannot fly.
    fn fly(&self, d: &Design) -> Result<(Aircraft, Flight), String> {
        let aircraft = catalog::from_table(self.path, self.table(d)).map_err(|e: CatalogError| e.to_string())?;
        let (main, reserve) = evaluate(&aircraft, self.params, self.landing, self.settings);
        // What the reserve keeps: its mission's energy, or an energy rule's share of the store
        // (the store then E = main / (1 - share)).
        let energy = match self.params.reserve_rule.rule {
            ReserveKind::Energy => main.total_energy / (1.0 - self.params.reserve_rule.energy_fraction),
            _ => main.total_energy + reserve.total_energy,
        };
        let mut peaks = vec![(0.0, SegmentKind::HoverClimb); aircraft.groups.len()];
        let reserve_flown = self.params.reserve_rule.rule != ReserveKind::Energy;
        for s in main.segments.iter().chain(reserve.segments.iter().filter(|_| reserve_flown)) {
            for (p, &g) in peaks.iter_mut().zip(&s.group_peak) {
                if g > p.0 {
                    *p = (g, s.kind);
                }
            }
        }
        Ok((aircraft, Flight { main, reserve, energy, peaks }))
    }

    /// The weights of a design whose flight drew `energy` J with `peaks`.
    fn weigh(&self, d: &Design, battery: f64, ratings: &[f64]) -> Breakdown {
        let w = self.weights;
        let rho = self.settings.for_case(self.params).atmosphere.density(self.params.main.cruise_altitude_m);
        let v = self.params.cruise_speed_mps;
        let span = d.span;
        let rotors = self
            .base
            .groups
            .iter()
            .zip(ratings)
            .map(|(g, &rating)| {
                let k = if g.role != Role::Pusher { d.scale } else { 1.0 };
                // A cable from the pack along half the fuselage's length and height, and out to a
                // rotor off the centre line at a quarter of the span (the Vahana study's runs,
                // rotors spread evenly over the span).
                let lateral = if g.count > 1 { 0.25 * span } else { 0.0 };
                RotorSet {
                    count: g.count as f64,
                    blades: g.blades as f64,
                    radius: g.rotor.radius * k,
                    solidity: g.rotor.solidity,
                    tip_speed: g.rotor.tip_speed,
                    nu: w.nu,
                    rating,
                    cable_run: 0.5 * (w.fuselage.0 + w.fuselage.2) + lateral,
                }
            })
            .collect();
        weights::breakdown(&Inputs {
            gross: d.mass,
            payload: w.payload,
            battery,
            wing_area: d.wing_area,
            aspect: span * span / d.wing_area,
            taper: w.taper,
            thickness: w.thickness,
            sweep: w.sweep,
            fuselage: w.fuselage,
            tail_arm: w.tail_arm,
            q: 0.5 * rho * v * v,
            n_ult: w.n_ult,
            gear: w.gear,
            rotors,
            electrical_efficiency: self.base.electrical_efficiency,
            avionics: w.avionics,
            tail: self.tail(d),
        })
    }

    /// The design's tail: the template's surfaces at the template's tail volume coefficients
    /// with the tail arm held (Raymer sec. 6.4): the tailplane's area follows the wing's area
    /// times its mean chord, the fin's the wing's area times its span; aspect ratios held.
    fn tail(&self, d: &Design) -> Option<(weights::Surface, weights::Surface, bool)> {
        let (h, v, t_tail) = self.weights.tail?;
        let w = &self.base.wing;
        let span0 = (w.area * w.aspect_ratio).sqrt();
        let chord = |area: f64, span: f64| area / span;
        let kh = d.wing_area * chord(d.wing_area, d.span) / (w.area * chord(w.area, span0));
        let kv = d.wing_area * d.span / (w.area * span0);
        Some((weights::Surface { area: h.area * kh, ..h }, weights::Surface { area: v.area * kv, ..v }, t_tail))
    }

    /// The cells' specific energy, J/kg.
    fn cell_specific_energy(&self) -> f64 {
        match (&self.cell, self.rules.cell_specific_energy) {
            (_, Some(e)) => e,
            (Some((p, kg)), None) => p.cell.energy() / kg,
            (None, None) => self.weights.pack_specific_energy.unwrap_or(f64::NAN) * self.weights.pack_over_cells,
        }
    }

    /// An ideal store's mass, kg, for `energy` J.
    fn store_mass(&self, energy: f64) -> f64 {
        let specific = match self.rules.cell_specific_energy {
            Some(e) => e / self.weights.pack_over_cells,
            None => self.weights.pack_specific_energy.unwrap_or(f64::INFINITY),
        };
        energy / specific
    }

    /// A pack's mass, kg, of `parallel` strings (continuous while iterating).
    fn pack_mass(&self, parallel: f64) -> f64 {
        let (p, cell) = self.cell.as_ref().expect("a pack");
        p.series as f64 * parallel * cell * self.weights.pack_over_cells
    }

    /// A pack's strings that hold `energy` J in its usable window (continuous).
    fn strings_for(&self, energy: f64) -> f64 {
        let (p, _) = self.cell.as_ref().expect("a pack");
        let window = (p.initial_soc - p.min_soc) * p.health;
        energy / (window * p.series as f64 * p.cell.energy())
    }

    /// One trial: the design at mass `m` (the pack's strings held, or sized from the energy),
    /// flown and weighed.
    fn trial(&self, m: f64, strings: Option<u32>) -> Result<Trial, String> {
        let rules = self.rules;
        self.flights.set(self.flights.get() + 1);
        let d = self.design(m, UNBOUNDED_KWH * 3.6e6, None, None);
        let (_, f) = self.fly(&d)?;
        if let Some(r) = [&f.main, &f.reserve].into_iter().find(|r| r.status == Status::Failed) {
            let which = if r.mission == crate::vocab::Mission::Main { "main" } else { "reserve" };
            return Err(format!("at {} kg the {which} mission fails: {}", Num(round(m)), r.reason));
        }
        let ratings: Vec<f64> = f.peaks.iter().map(|p| p.0 * (1.0 + rules.motor_margin)).collect();
        let battery = match (&self.cell, strings) {
            (Some(_), Some(s)) => self.pack_mass(s as f64),
            (Some(_), None) => self.pack_mass(self.strings_for(f.energy)),
            (None, _) => self.store_mass(self.fixed_energy().unwrap_or(f.energy / rules.usable)),
        };
        let weights = self.weigh(&d, battery, &ratings);
        Ok(Trial { excess: weights.total() - m, design: Design { ratings: Some(ratings), ..d }, flight: f, weights })
    }

    /// The ideal store's energy where the rules hold it, J.
    fn fixed_energy(&self) -> Option<f64> {
        (self.rules.battery == BatteryRule::Fixed && self.cell.is_none()).then_some(self.base.battery_energy)
    }

    /// The mass at which W(m) - m is within the tolerance, from `start`: the secant through the
    /// last two trials (a fixed-point step first, and wherever the secant leaves the range).
    fn secant(&self, start: f64, strings: Option<u32>) -> Result<Trial, String> {
        let rules = self.rules;
        let mut m0 = start;
        let mut t0 = self.trial(m0, strings)?;
        let mut m1 = m0 + t0.excess;
        for _ in 0..rules.max_iterations {
            if t0.excess.abs() < rules.tolerance {
                return Ok(t0);
            }
            if !(m1.is_finite() && m1 > 0.0 && m1 <= rules.max_mass) {
                return Err(format!(
                    "no mass closes: at {} kg the weights add to {} kg ({} kg of battery), and the next trial leaves (0, {}] kg",
                    Num(round(m0)),
                    Num(round(m0 + t0.excess)),
                    Num(round(t0.weights.battery)),
                    Num(rules.max_mass)
                ));
            }
            let t1 = self.trial(m1, strings)?;
            let (r0, r1) = (t0.excess, t1.excess);
            // Heavier and still short by more: the weights grow faster than the mass.
            if r0 > 0.0 && m1 > m0 && r1 >= r0 {
                let slope = (r1 - r0) / (m1 - m0) + 1.0;
                let battery = (t1.weights.battery - t0.weights.battery) / (m1 - m0);
                return Err(format!(
                    "no mass closes: from {} to {} kg the weights grow {slope:.3} kg per kg of take-off mass ({battery:.3} \
                     of it battery), and at {} kg they add to {} kg",
                    Num(round(m0)),
                    Num(round(m1)),
                    Num(round(m1)),
                    Num(round(m1 + r1))
                ));
            }
            let next = if r1 != r0 { m1 - r1 * (m1 - m0) / (r1 - r0) } else { m1 + r1 };
            let next = if next.is_finite() && next > 0.0 { next } else { m1 + r1 };
            (m0, t0, m1) = (m1, t1, next);
        }
        Err(format!(
            "did not close in {} trials: at {} kg the weights differ by {} kg",
            rules.max_iterations,
            Num(round(m0)),
            Num(round(t0.excess))
        ))
    }

    /// The closure, then the battery it sized, flown with its ratings.
    fn close(&self) -> Result<Sized, Unsized> {
        let not_closed = |mass: Option<f64>, reason: String| Unsized { iterations: self.flights.get(), mass, reason };
        let rules = self.rules;
        let held = self.cell.as_ref().filter(|_| rules.battery == BatteryRule::Fixed).map(|(p, _)| p.parallel);
        let mut t = self.secant(self.base.mass, held).map_err(|r| not_closed(None, r))?;
        let mut battery_sized_by = match rules.battery {
            BatteryRule::Fixed => "held".to_string(),
            BatteryRule::Mission => "the mission's energy".to_string(),
        };
        // The battery at the closed mass: the store, or the pack's strings rounded up.
        let mut strings = match &self.cell {
            Some(_) if held.is_some() => held,
            Some(_) => Some(self.strings_for(t.flight.energy).ceil().max(1.0) as u32),
            None => None,
        };
        let energy = self.fixed_energy().unwrap_or(t.flight.energy / rules.usable);
        if self.fixed_energy().is_some() && t.flight.energy > rules.usable * energy {
            return Err(not_closed(
                Some(t.design.mass),
                format!(
                    "the held battery is short: at {} kg the mission draws {:.1} kWh of its {:.1} kWh usable",
                    Num(round(t.design.mass)),
                    t.flight.energy / 3.6e6,
                    rules.usable * energy / 3.6e6
                ),
            ));
        }
        // The pack's landing charge below its floor after each raise (floor only): a shortfall
        // that does not shrink as strings are added means no pack closes.
        let mut short: Option<(u32, f64)> = None;
        for _ in 0..rules.max_iterations {
            if strings.is_some() && held.is_none() {
                // The mass again with the pack's strings (rounded up, or raised) held.
                t = self.secant(t.design.mass, strings).map_err(|r| not_closed(Some(t.design.mass), r))?;
            }
            let sized = Design { energy, parallel: strings, ..t.design.clone() };
            self.flights.set(self.flights.get() + 1);
            let (aircraft, last) = self.fly(&sized).map_err(|r| not_closed(Some(sized.mass), r))?;
            let failed = [&last.main, &last.reserve].into_iter().find(|r| r.status == Status::Failed);
            match failed {
                None => {
                    let weight = sized.mass * crate::physics::G;
                    let ratings = sized.ratings.clone().unwrap_or_default();
                    return Ok(Sized {
                        table: self.table(&sized),
                        aircraft,
                        weights: t.weights,
                        iterations: self.flights.get(),
                        mission_energy: last.energy,
                        ratings: ratings.into_iter().zip(t.flight.peaks.iter().map(|p| p.1)).collect(),
                        main: last.main,
                        reserve: last.reserve,
                        battery_sized_by,
                        disk_loading: weight / (self.hover_area() * sized.scale * sized.scale),
                        wing_loading: weight / sized.wing_area,
                        cell_specific_energy: self.cell_specific_energy(),
                    });
                }
                // A pack that meets a limit takes a string more.
                Some(r) if held.is_none() && strings.is_some() && r.binding.is_some() => {
                    battery_sized_by = r.reason.clone();
                    // Short of its floor only: the strings that land at it, from the charge the
                    // missions drew; any other limit (a C-rate, the voltage, the temperature): one
                    // string more at a time.
                    let (p, _) = self.cell.as_ref().expect("a pack");
                    let landed = last.reserve.pack.as_ref().map_or(f64::NAN, |k| k.landing_soc);
                    let floor_only = r.binding.as_ref().is_some_and(|b| b.names == "soc_floor");
                    let now = strings.unwrap_or(1);
                    let shortfall = p.min_soc - landed;
                    if let Some((before, was)) = short.filter(|_| floor_only && shortfall.is_finite()) {
                        if shortfall >= was {
                            return Err(not_closed(
                                Some(sized.mass),
                                format!(
                                    "no pack closes: with {before} strings it lands {:.4} below its floor, with {now} \
                                     at {} kg {:.4} below: each string asks for more than it holds",
                                    was,
                                    Num(round(sized.mass)),
                                    shortfall
                                ),
                            ));
                        }
                    }
                    if floor_only && shortfall.is_finite() {
                        short = Some((now, shortfall));
                    }
                    let estimate = (now as f64 * (p.initial_soc - landed) / (p.initial_soc - p.min_soc)).ceil();
                    strings = Some(if floor_only && estimate.is_finite() && estimate > now as f64 {
                        estimate as u32
                    } else {
                        now + 1
                    });
                }
                Some(r) => {
                    return Err(not_closed(
                        Some(sized.mass),
                        format!("the sized aircraft ({} kg) fails its mission: {}", Num(round(sized.mass)), r.reason),
                    ))
                }
            }
        }
        Err(not_closed(
            Some(t.design.mass),
            format!("the pack met a limit with {} strings more (last: {battery_sized_by})", rules.max_iterations),
        ))
    }
}

/// One design at one mass, flown and weighed.
struct Trial {
    /// W(m) - m, kg.
    excess: f64,
    design: Design,
    flight: Flight,
    weights: Breakdown,
}

/// A number of a TOML table (integer or float).
fn value(v: &toml::Value) -> Option<f64> {
    v.as_float().or(v.as_integer().map(|i| i as f64))
}

/// A mass to the gram, for messages.
fn round(m: f64) -> f64 {
    (m * 1e3).round() / 1e3
}
