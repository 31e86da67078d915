//! A whole mission for one aircraft: fly the segments, budget the energy, and get the range of
//! Eq. 36, with the reserve of Table 1 (10 % of the main range, flown low). No I/O.

use super::fly::{flag, fly_segment, fly_trimmed, Keep, SegmentResult, Stepping};
use super::plan::{MissionParams, ReserveCruise, ReserveSpeed, SegmentPlan};
use crate::catalog::Aircraft;
use crate::physics::atmosphere::Atmosphere;
use crate::physics::rotor::{OperatingPoint, RotorPower};
use crate::physics::trim::Mode;
use crate::physics::G;
use crate::vocab::{Landing, Mission, Num, SegmentKind};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// Which of Table 2's efficiencies stand between rotor power and the energy drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PowerBasis {
    /// Energy = rotor power (Eqs. 1-7) integrated: no efficiency.
    Rotor,
    /// Rotor power / propulsive efficiency: the paper-fit reading, the one that reproduces
    /// Tables 6, 10 and 11 best (`pipelines/fleet.toml` names it).
    Propulsive,
    /// Rotor power / electrical efficiency: battery power is shaft power over the motor and
    /// inverter chain. The default: BEMT's shaft power already holds the rotor's own losses
    /// (kappa, C_d0), so the electrical chain is the one loss left between it and the battery.
    #[default]
    Electrical,
    /// Rotor power / (electrical x propulsive).
    Battery,
}

impl PowerBasis {
    pub const ALL: [PowerBasis; 4] =
        [PowerBasis::Rotor, PowerBasis::Propulsive, PowerBasis::Electrical, PowerBasis::Battery];

    /// The name, as pipeline files write it.
    pub fn name(self) -> &'static str {
        match self {
            PowerBasis::Rotor => "rotor",
            PowerBasis::Propulsive => "propulsive",
            PowerBasis::Electrical => "electrical",
            PowerBasis::Battery => "battery",
        }
    }

    /// What drawn power is, in words, for the outputs' metadata.
    pub fn describe(self) -> &'static str {
        match self {
            PowerBasis::Rotor => "drawn power = rotor (BEMT shaft) power",
            PowerBasis::Propulsive => {
                "drawn power = rotor (BEMT shaft) power / propulsive_efficiency (the paper-fit reading)"
            }
            PowerBasis::Electrical => "drawn power = rotor (BEMT shaft) power / electrical_efficiency (battery power)",
            PowerBasis::Battery => {
                "drawn power = rotor (BEMT shaft) power / (electrical_efficiency x propulsive_efficiency)"
            }
        }
    }

    /// The divisor from rotor power to drawn power.
    pub fn efficiency(self, aircraft: &Aircraft) -> f64 {
        match self {
            PowerBasis::Rotor => 1.0,
            PowerBasis::Propulsive => aircraft.propulsive_efficiency,
            PowerBasis::Electrical => aircraft.electrical_efficiency,
            PowerBasis::Battery => aircraft.electrical_efficiency * aircraft.propulsive_efficiency,
        }
    }
}

/// Settings that are not the aircraft or the mission geometry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Settings {
    pub atmosphere: Atmosphere,
    pub basis: PowerBasis,
    /// Keep every step's values (for traces); without, only totals (cruise keeps its one step).
    pub keep_traces: bool,
}

impl Settings {
    /// The settings a case flies with: the air of its conditions (elevation, temperature).
    pub fn for_case(self, params: &MissionParams) -> Settings {
        Settings { atmosphere: params.conditions.air(self.atmosphere), ..self }
    }

    /// Whether `params.tolerance` sizes the steps: a run that keeps every step's values flies
    /// every segment at `dt_s` (plots and recordings need it), whatever the tolerance.
    pub fn steps_by_tolerance(&self, params: &MissionParams) -> bool {
        params.tolerance > 0.0 && !self.keep_traces
    }
}

/// How a mission ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Ok,
    /// Flown, but some steps lie outside the model's validity (no such state is modelled yet).
    Warning,
    /// Some steps could not be trimmed, or a rotor exceeds its limit, or the energy ran out.
    Failed,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Warning => "warning",
            Status::Failed => "failed",
        }
    }
}

/// One mission flown by one aircraft.
#[derive(Debug, Clone)]
pub struct MissionResult {
    pub mission: Mission,
    pub landing: Landing,
    pub segments: Vec<SegmentResult>,
    /// Divisor from rotor to drawn power.
    pub efficiency: f64,
    /// Static hover at the hover altitude, rotor power, W (Table 10's "power to hover").
    pub hover_rotor_power: f64,
    /// Steady cruise, rotor power, W.
    pub cruise_rotor_power: f64,
    /// Drawn energy of all segments, J.
    pub total_energy: f64,
    /// Drawn energy of all but cruise, J.
    pub noncruise_energy: f64,
    /// Cruise distance, m (Eq. 36 for the main mission).
    pub range: f64,
    /// Main only: the range that keeps the reserve mission's energy, m.
    pub range_with_reserve: Option<f64>,
    pub status: Status,
    pub reason: String,
    /// With a pack: its state over this mission.
    pub pack: Option<super::pack::PackSummary>,
    /// Main only, with a pack: the range the pack allows, reserve flown, m.
    pub battery_range: Option<f64>,
    /// With a pack: the limit met first (beyond the pack's range, or at no cruise if none flies).
    pub binding: Option<super::pack::Limit>,
    /// The reserve rule the range with reserve keeps, in words.
    pub reserve_rule: String,
    /// The mission's cruise speed, m/s.
    pub cruise_speed: f64,
    /// Main mission, with `[outputs] oei`: whether every single rotor failure (its mirror with
    /// it off the centre line) in every phase can be survived (`mission::oei`).
    pub oei_ok: Option<bool>,
    /// A mission of a given distance (`distance_km`): the route's verdict.
    pub route: Option<Route>,
}

/// A main mission of a given ground distance and its reserve, judged against the battery.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Route {
    /// The main mission's ground distance, m.
    pub distance: f64,
    /// Ideal store: the energy left at this mission's landing, J (None with a pack: its
    /// `landing_soc` says it).
    pub landing_energy: Option<f64>,
    /// Ideal store: the energy left once the reserve is kept, J (negative: short by that much).
    pub reserve_margin: Option<f64>,
    /// Whether the route flies with its reserve, every limit kept.
    pub feasible: bool,
}

impl MissionResult {
    /// Fails the mission, its reason first among any it had.
    fn fail(&mut self, msg: String) {
        self.reason = if self.reason.is_empty() { msg } else { format!("{msg}; {}", self.reason) };
        self.status = Status::Failed;
    }

    /// Drawn power of a rotor power, W.
    pub fn drawn(&self, rotor_power: f64) -> f64 {
        rotor_power / self.efficiency
    }

    /// Peak drawn power over the mission, W.
    pub fn peak_power(&self) -> f64 {
        self.segments.iter().map(|s| s.peak_power).fold(0.0, f64::max) / self.efficiency
    }

    pub fn segment(&self, kind: SegmentKind) -> Option<&SegmentResult> {
        self.segments.iter().find(|s| s.kind == kind)
    }

    /// Drawn energy of the cruise, J.
    pub fn cruise_energy(&self) -> f64 {
        self.total_energy - self.noncruise_energy
    }
}

/// Static hover (no speed, no acceleration) at altitude `h`: rotor power, W.
pub fn hover_power(aircraft: &Aircraft, atmosphere: Atmosphere, h: f64) -> f64 {
    hover_rotors(aircraft, atmosphere, h).iter().zip(&aircraft.groups).map(|(p, g)| p.total * g.count as f64).sum()
}

/// Static hover at altitude `h`: each group's rotor power, per rotor (Eqs. 1-7).
pub fn hover_rotors(aircraft: &Aircraft, atmosphere: Atmosphere, h: f64) -> Vec<RotorPower> {
    let modes = vec![Mode::Free; aircraft.groups.len()];
    let trim = aircraft.layout.trim(&modes, 0.0, [0.0, aircraft.mass * G, 0.0]);
    let rho = atmosphere.density(h);
    aircraft
        .groups
        .iter()
        .zip(&trim.thrust)
        .map(|(g, t)| {
            let op = OperatingPoint {
                thrust: t.magnitude() / g.count as f64,
                axial_velocity: 0.0,
                inplane_velocity: 0.0,
                density: rho,
            };
            g.power(&op).0
        })
        .collect()
}

/// The design incidence of `incidence_deg = "level_cruise"`: the wing incidence at which the
/// main cruise trims at zero pitch (thrust horizontal, so the wing lifts the whole weight:
/// Eq. 10 solved for alpha at gamma = 0), rad; None if no angle below stall does.
pub fn level_cruise_incidence(aircraft: &Aircraft, params: &MissionParams, atmosphere: Atmosphere) -> Option<f64> {
    let rho = atmosphere.density(params.main.cruise_altitude_m);
    aircraft.wing.incidence_for_lift(aircraft.mass * G, params.cruise_speed_mps, rho)
}

/// Solves an aircraft's level-cruise incidence for these parameters if its file asks for one
/// and it is not solved yet. False if no angle below stall lifts it (the incidence stays 0).
pub fn design_incidence(aircraft: &mut Aircraft, params: &MissionParams, atmosphere: Atmosphere) -> bool {
    if !aircraft.level_cruise_incidence {
        return true;
    }
    let solved = level_cruise_incidence(aircraft, params, atmosphere);
    aircraft.wing.incidence = solved.unwrap_or(0.0);
    aircraft.level_cruise_incidence = false;
    solved.is_some()
}

/// Flies the main mission and its reserve with one landing (Table 1, Eq. 36). An aircraft
/// whose file asks for the level-cruise incidence flies with it solved for these parameters.
pub fn evaluate(
    aircraft: &Aircraft,
    params: &MissionParams,
    landing: Landing,
    settings: Settings,
) -> (MissionResult, MissionResult) {
    let settings = settings.for_case(params);
    let aircraft = &designed(aircraft, params, settings.atmosphere);
    // The reserve departs from the landing: its best-endurance speed is solved over that ground.
    let reserve_air = params.air_for(settings.atmosphere, Mission::Reserve, SegmentKind::Cruise);
    let (params, unflyable) = with_reserve_speed(aircraft, params, reserve_air);
    let params = &params;
    let eta = settings.basis.efficiency(aircraft);
    let mut main = fly_mission(aircraft, params, Mission::Main, landing, settings, eta);
    let mut reserve = fly_mission(aircraft, params, Mission::Reserve, landing, settings, eta);
    // A given distance: the cruise is what the transitions leave of it, climbing or sinking to
    // the landing's ground.
    let route = (params.distance_km > 0.0).then(|| route_cruise(params, &main));
    if let Some(Ok(cruise_s)) = route {
        if params.conditions.terrain_step() != 0.0 {
            main.fly_cruise(aircraft, &params.cruise_over_terrain(cruise_s), settings.atmosphere);
        }
    }
    let budget = Budget::of(aircraft.battery_energy, params, eta, &main, &reserve);
    let route_cruise_s = route.as_ref().map(|r| r.as_ref().map_or(0.0, |s| *s));
    // The reserve's cruise: its rule's share of the main cruise that keeps it.
    let reserve_cruise_s = budget.reserve.duration(route_cruise_s.unwrap_or(budget.range_kept / budget.v));
    main.set_cruise(route_cruise_s.unwrap_or(budget.range / budget.v));
    reserve.set_cruise(reserve_cruise_s);
    let pack = aircraft
        .pack
        .as_ref()
        .map(|p| p.on_day(settings.atmosphere.temperature(0.0)))
        .map(|p| fly_pack(&p, [&mut main, &mut reserve], eta, &budget, route_cruise_s, settings.keep_traces));
    let common = Common {
        landing,
        eta,
        hover: hover_power(aircraft, settings.atmosphere, params.hover_altitude_m),
        budget: &budget,
        pack: pack.as_ref(),
        unflyable: unflyable.as_deref(),
        params,
        groups: &aircraft.groups,
    };
    let mut main = common.result(Mission::Main, main, budget.range, Some(budget.range_kept));
    let mut reserve = common.result(Mission::Reserve, reserve, reserve_cruise_s * budget.v_res, None);
    if let Some(route) = route {
        // A route that cannot be flown has no landing charge (its pack flew no cruise).
        if route.is_err() {
            for r in [&mut main, &mut reserve] {
                if let Some(p) = r.pack.as_mut() {
                    p.landing_soc = f64::NAN;
                }
            }
        }
        judge_route(params, &budget, pack.as_ref(), route, [&mut main, &mut reserve]);
    }
    (main, reserve)
}

/// The ground the segments other than the cruise cover, m.
pub fn noncruise_distance(segments: &[SegmentResult]) -> f64 {
    segments.iter().filter(|s| s.kind != SegmentKind::Cruise).map(|s| s.distance).sum()
}

/// The main cruise of a mission of `params.distance_km`, s: the ground distance less what the
/// non-cruise segments cover, at the cruise speed; or why there is none.
fn route_cruise(params: &MissionParams, main: &Flown) -> Result<f64, String> {
    let transitions = noncruise_distance(&main.segments);
    let cruise = params.distance_km * 1e3 - transitions;
    let step = params.conditions.terrain_step();
    if cruise < 0.0 {
        Err(format!(
            "route: the transitions alone cover {:.2} km, past the {} km route",
            transitions / 1e3,
            params.distance_km
        ))
    } else if cruise == 0.0 && step != 0.0 {
        Err(format!("route: no cruise is left to climb the {step} m between the vertiports' grounds"))
    } else {
        Ok(cruise / params.ground_speed(Mission::Main))
    }
}

/// The route's verdict on both missions: the energy left at each landing and once the reserve
/// is kept (the ideal store), or the pack's pass at the route's cruise; a route that cannot be
/// flown fails both rows with the reason.
fn judge_route(
    params: &MissionParams,
    budget: &Budget,
    pack: Option<&super::pack::PackRun>,
    route: Result<f64, String>,
    missions: [&mut MissionResult; 2],
) {
    let [main, reserve] = missions;
    let distance = params.distance_km * 1e3;
    let (main_used, reserve_used) = (main.total_energy, reserve.total_energy);
    // What the reserve rule keeps: its mission's energy, or a share of the store.
    let need = match budget.reserve {
        ReserveCruise::EnergyLeft(share) => share * budget.energy,
        _ => reserve_used,
    };
    let margin = budget.energy - main_used - need;
    let (feasible, why) = match (&route, pack) {
        (Err(msg), _) => (false, Some(msg.clone())),
        // The pack's own verdict names the limit (`Common::result`).
        (Ok(_), Some(p)) => (p.feasible, None),
        (Ok(_), None) if margin >= 0.0 => (true, None),
        (Ok(_), None) => (
            false,
            Some(format!(
                "route: {:.1} kWh with its reserve, {:.1} kWh in the store (short by {:.1} kWh)",
                (main_used + need) / 3.6e6,
                budget.energy / 3.6e6,
                -margin / 3.6e6
            )),
        ),
    };
    // A route is flown by both missions: a step that fails either (a limit, no trim) fails it.
    let (mut feasible, mut why) = (feasible, why);
    // An energy rule flies no reserve mission: only the main one counts then.
    let reserve_flown = !matches!(budget.reserve, ReserveCruise::EnergyLeft(_));
    for (name, m, counts) in [("main mission", &*main, true), ("reserve", &*reserve, reserve_flown)] {
        if counts && m.status == Status::Failed && feasible {
            feasible = false;
            why = Some(format!("route: the {name} fails ({})", m.reason));
        }
    }
    let ideal = pack.is_none();
    for (r, left) in
        [(&mut *main, budget.energy - main_used), (&mut *reserve, budget.energy - main_used - reserve_used)]
    {
        r.route = Some(Route {
            distance,
            landing_energy: ideal.then_some(left),
            reserve_margin: ideal.then_some(margin),
            feasible,
        });
        // A row that failed already says why.
        if let Some(msg) = why.as_ref().filter(|_| r.status != Status::Failed) {
            r.fail(msg.clone());
        }
    }
}

/// The aircraft with its level-cruise incidence solved for these parameters where its file asks
/// for one (no angle below stall: it stays 0; the cruise then cannot trim and says so).
fn designed<'a>(aircraft: &'a Aircraft, params: &MissionParams, atmosphere: Atmosphere) -> Cow<'a, Aircraft> {
    if !aircraft.level_cruise_incidence {
        return Cow::Borrowed(aircraft);
    }
    let mut a = aircraft.clone();
    design_incidence(&mut a, params, atmosphere);
    Cow::Owned(a)
}

/// The parameters with a best-endurance reserve's speed solved for this aircraft at the
/// reserve's altitude, and why the reserve cannot be flown if no such speed trims.
fn with_reserve_speed(
    aircraft: &Aircraft,
    params: &MissionParams,
    atmosphere: Atmosphere,
) -> (MissionParams, Option<String>) {
    let mut p = *params;
    if p.reserve_rule.speed != ReserveSpeed::BestEndurance {
        return (p, None);
    }
    let h = p.reserve.cruise_altitude_m;
    // The speed of least power is an airspeed: solved in still air, then flown against the wind.
    let still = atmosphere.with_headwind(0.0);
    match super::endurance::best_endurance_speed(aircraft, h, still, p.cruise_speed_mps) {
        Some(e) if e.speed <= atmosphere.headwind => {
            let why = format!(
                "conditions.headwind_mps: a {} m/s headwind leaves the best-endurance reserve no way over the ground (its airspeed is {:.1} m/s, no slower than 1.3 V_S = 1.3 x {:.1} m/s)",
                Num(atmosphere.headwind),
                e.speed,
                e.stall_speed
            );
            p.reserve_cruise_speed_mps = Some(e.speed);
            (p, Some(why))
        }
        Some(e) => {
            p.reserve_cruise_speed_mps = Some(e.speed);
            (p, None)
        }
        None => {
            let why = format!(
                "no best-endurance speed: steady wing-borne flight at {h} m trims below stall at no speed from {:.0} to {:.0} m/s (with the 1.3 V_S margin)",
                0.3 * p.cruise_speed_mps,
                1.5 * p.cruise_speed_mps
            );
            (p, Some(why))
        }
    }
}

/// A mission's segments flown, before its cruise is sized.
struct Flown {
    segments: Vec<SegmentResult>,
    /// Drawn energy of all but cruise, J.
    noncruise: f64,
    /// The cruise's rotor power, W.
    cruise_power: f64,
}

impl Flown {
    /// Flies the cruise again as `plan` says (a route's over rising or falling ground).
    fn fly_cruise(&mut self, aircraft: &Aircraft, plan: &SegmentPlan, atmosphere: Atmosphere) {
        let cruise = fly_segment(aircraft, plan, atmosphere, Stepping::Fixed(plan.duration), Keep::Everything);
        self.cruise_power = cruise.trace.power[0];
        if let Some(s) = self.segments.iter_mut().find(|s| s.kind == SegmentKind::Cruise) {
            *s = cruise;
        }
    }

    /// Sizes the steady cruise: its duration, and with it its energy and distance.
    fn set_cruise(&mut self, duration: f64) {
        for s in self.segments.iter_mut().filter(|s| s.kind == SegmentKind::Cruise) {
            s.set_steady_duration(duration);
        }
    }
}

/// Flies one mission's segments, in parallel (each is independent given its plan), at fixed
/// steps or to the tolerance (`Settings::steps_by_tolerance`), keeping what the traces and a
/// pack need; `eta` divides rotor into drawn energy.
fn fly_mission(
    aircraft: &Aircraft,
    params: &MissionParams,
    mission: Mission,
    landing: Landing,
    settings: Settings,
    eta: f64,
) -> Flown {
    // A pack needs every step's power and time, traces or not.
    let keep = match (settings.keep_traces, aircraft.pack.is_some()) {
        (true, _) => Keep::Everything,
        (false, true) => Keep::Power,
        (false, false) => Keep::Totals,
    };
    let stepping = if settings.steps_by_tolerance(params) {
        Stepping::Tolerance(params.stepping_tolerance())
    } else {
        Stepping::Fixed(params.dt_s)
    };
    // (the search's trims kept for a flight at its fixed steps)
    let takes_trims = matches!(stepping, Stepping::Fixed(_));
    let (plans, trimmed) =
        super::attitude::flown_plans_trimmed(aircraft, params, mission, landing, settings.atmosphere, takes_trims);
    let segments: Vec<SegmentResult> = plans
        .par_iter()
        .zip(trimmed)
        .map(|(plan, trimmed)| {
            let air = params.air_for(settings.atmosphere, mission, plan.kind);
            fly_trimmed(aircraft, plan, air, stepping, keep, trimmed)
        })
        .collect();
    let noncruise = segments.iter().filter(|s| s.kind != SegmentKind::Cruise).map(|s| s.energy).sum::<f64>() / eta;
    let cruise_power = segments.iter().find(|s| s.kind == SegmentKind::Cruise).map_or(0.0, |s| s.trace.power[0]);
    Flown { segments, noncruise, cruise_power }
}

/// Eq. 36's energy budget of a main mission and its reserve.
struct Budget {
    /// Energy available, J.
    energy: f64,
    /// Main and reserve non-cruise energy, J.
    main_nc: f64,
    res_nc: f64,
    /// Energy left for the main cruise without a reserve, J.
    main_cruise_energy: f64,
    /// Cruise speeds, m/s.
    v: f64,
    v_res: f64,
    /// Main cruise distance: with no reserve kept, and keeping the reserve, m.
    range: f64,
    range_kept: f64,
    /// The reserve's cruise, as its rule sizes it.
    reserve: ReserveCruise,
}

impl Budget {
    fn of(energy: f64, params: &MissionParams, eta: f64, main: &Flown, reserve: &Flown) -> Self {
        // Over the ground: distances are ground speed x time.
        let v = params.ground_speed(Mission::Main);
        let f = params.reserve_range_fraction;
        let (main_nc, res_nc) = (main.noncruise, reserve.noncruise);
        let (main_pd, res_pd) = (main.cruise_power / eta, reserve.cruise_power / eta);
        // Eq. 36: Range = (energy left for cruise) / (cruise power) x cruise speed.
        let main_cruise_energy = energy - main_nc;
        let range = (main_cruise_energy / main_pd * v).max(0.0);
        // Keeping the reserve, Table 1's: E = E_nc,main + E_nc,res + R (P_main + f P_res) / V;
        // a time or distance rule's fixed reserve cruise T: E = E_nc,main + E_nc,res + P_res T + R P_main / V.
        let v_res = params.ground_speed(Mission::Reserve);
        let reserve_cruise = params.reserve_rule.cruise(f, v_res);
        let range_kept = match reserve_cruise {
            ReserveCruise::Fraction(f) => (energy - main_nc - res_nc) * v / (main_pd + f * res_pd),
            ReserveCruise::Seconds(t) => (energy - main_nc - res_nc - res_pd * t) * v / main_pd,
            // E (1 - share) = E_nc,main + R P_main / V: no reserve mission in the budget.
            ReserveCruise::EnergyLeft(share) => (energy * (1.0 - share) - main_nc) * v / main_pd,
        }
        .max(0.0);
        Budget { energy, main_nc, res_nc, main_cruise_energy, v, v_res, range, range_kept, reserve: reserve_cruise }
    }

    /// Why the budget fails a mission: no energy left for its cruise, or none for a reserve.
    fn short(&self, mission: Mission) -> Option<String> {
        if mission == Mission::Main && self.main_cruise_energy <= 0.0 {
            Some(format!(
                "non-cruise segments draw {:.1} kWh of {:.1} kWh available",
                self.main_nc / 3.6e6,
                self.energy / 3.6e6
            ))
        } else if self.energy - self.main_nc - self.res_nc <= 0.0 {
            Some(format!(
                "main and reserve non-cruise segments draw {:.1} kWh of {:.1} kWh available: no reserve can be kept",
                (self.main_nc + self.res_nc) / 3.6e6,
                self.energy / 3.6e6
            ))
        } else {
            None
        }
    }
}

/// With a pack: both missions flown on it at the cruise it allows, reserve kept; each segment's
/// pack state kept with the traces, the per-step values dropped without them.
fn fly_pack(
    pack: &crate::physics::battery::Pack,
    missions: [&mut Flown; 2],
    eta: f64,
    budget: &Budget,
    route_cruise_s: Option<f64>,
    keep_traces: bool,
) -> super::pack::PackRun {
    let [main, reserve] = missions;
    let flown = [&main.segments[..], &reserve.segments[..]];
    let run = match route_cruise_s {
        // A route's cruise is given: the pack flies it, or says where it cannot.
        Some(cruise_s) => super::pack::fly_at(pack, flown, eta, budget.reserve, cruise_s, keep_traces),
        None => super::pack::fly(pack, flown, eta, budget.reserve, budget.range_kept / budget.v, keep_traces),
    };
    main.set_cruise(run.cruise_s);
    reserve.set_cruise(budget.reserve.duration(run.cruise_s));
    for (flown, points) in [(main, &run.points[0]), (reserve, &run.points[1])] {
        // Every segment, flown on the pack or not (an energy rule flies no reserve on it).
        for (i, s) in flown.segments.iter_mut().enumerate() {
            if keep_traces {
                s.pack = points.get(i).cloned().unwrap_or_default();
            } else {
                s.drop_steps();
            }
        }
    }
    run
}

/// What both missions' results share.
struct Common<'a> {
    landing: Landing,
    eta: f64,
    /// Static hover rotor power, W.
    hover: f64,
    budget: &'a Budget,
    pack: Option<&'a super::pack::PackRun>,
    unflyable: Option<&'a str>,
    params: &'a MissionParams,
    /// The rotor groups, whose peak ratings bound their stretches above the continuous ones.
    groups: &'a [crate::catalog::RotorGroup],
}

impl Common<'_> {
    /// A mission's result: its totals and range, judged by its steps' flags, the energy budget,
    /// the reserve's speed, the pack and the finiteness of every number.
    fn result(&self, mission: Mission, flown: Flown, range: f64, kept: Option<f64>) -> MissionResult {
        let Flown { segments, noncruise: nc, cruise_power: pc } = flown;
        let eta = self.eta;
        let total = nc + segments.iter().filter(|s| s.kind == SegmentKind::Cruise).map(|s| s.energy).sum::<f64>() / eta;
        let (mut status, mut reason) = judge(&segments, self.groups);
        // Held level, a step that cannot trim may trim pitched: say so where it fails.
        let level = self.params.attitude.law == super::pitch::Law::Level;
        if level && segments.iter().any(|s| s.flags & flag::NO_TRIM != 0) {
            reason.push_str(
                "; held level (the paper's attitude): attitude = \"solved\" takes the pitch as a trim variable and may trim it",
            );
        }
        if let Some(msg) = self.budget.short(mission) {
            status = Status::Failed;
            reason = if reason.is_empty() { msg } else { format!("{msg}; {reason}") };
        }
        let mi = usize::from(mission == Mission::Reserve);
        let reserve = self.budget.reserve;
        let mut r = MissionResult {
            mission,
            landing: self.landing,
            segments,
            efficiency: eta,
            hover_rotor_power: self.hover,
            cruise_rotor_power: pc,
            total_energy: total,
            noncruise_energy: nc,
            range,
            range_with_reserve: kept,
            status,
            reason,
            // An energy rule flies no reserve on the pack: that mission has no pack state.
            pack: self.pack.filter(|_| mi == 0 || !matches!(reserve, ReserveCruise::EnergyLeft(_))).map(|p| {
                // A pack that cannot fly the mission has no landing charge (its pass ran on
                // past the limit: the charge it reached is no state of the cells).
                // A route's pass that only lands below the floor keeps a real charge.
                let s = p.summaries[mi];
                let floor_only = p.binding.as_ref().is_some_and(|b| b.names == "soc_floor");
                let real = p.feasible || (self.params.distance_km > 0.0 && floor_only && s.landing_soc >= 0.0);
                super::pack::PackSummary { landing_soc: if real { s.landing_soc } else { f64::NAN }, ..s }
            }),
            // The cruise a pack allows (a route's pack flies the route's, not the longest).
            battery_range: self
                .pack
                .filter(|_| mi == 0 && self.params.distance_km == 0.0)
                .map(|p| p.cruise_s * self.budget.v),
            binding: self.pack.and_then(|p| p.binding.clone()),
            reserve_rule: self.params.reserve_rule.describe(self.params.reserve_range_fraction),
            cruise_speed: self.params.speed(mission),
            oei_ok: None,
            route: None,
        };
        if let Some(msg) = self.unflyable {
            r.fail(msg.to_string());
        }
        if let Some(p) = self.pack.filter(|p| !p.feasible) {
            let b = p.binding.as_ref().expect("an infeasible pack names its limit");
            let msg = format!(
                "pack: {} in {} at t = {:.1} s of the {} mission",
                b.names,
                b.segment.name(),
                b.t,
                if b.mission == 0 { "main" } else { "reserve" }
            );
            r.fail(msg);
        }
        // A number that is not finite is never reported as a result.
        if let Some(what) = first_non_finite(&r) {
            r.fail(format!("non-finite {what}: the inputs are outside the model's range"));
        }
        r
    }
}

/// Whether every value is finite: a fold without an early exit, which the compiler vectorizes
/// (the check reads every trace value of every mission).
fn all_finite(v: &[f64]) -> bool {
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

/// The first quantity of a mission result that is not a finite number, named.
pub fn first_non_finite(r: &MissionResult) -> Option<String> {
    let totals = [
        ("hover power", r.hover_rotor_power),
        ("cruise power", r.cruise_rotor_power),
        ("total energy", r.total_energy),
        ("non-cruise energy", r.noncruise_energy),
        ("range", r.range),
        ("range with reserve", r.range_with_reserve.unwrap_or(0.0)),
    ];
    if let Some((name, _)) = totals.iter().find(|(_, v)| !v.is_finite()) {
        return Some(name.to_string());
    }
    for s in &r.segments {
        let t = &s.trace;
        let scalars =
            [("energy", s.energy), ("peak power", s.peak_power), ("distance", s.distance), ("duration", s.duration)];
        let steps: [(&str, &[f64]); 16] = [
            ("time", &t.t),
            ("distance", &t.x),
            ("altitude", &t.h),
            ("horizontal speed", &t.vx),
            ("vertical speed", &t.vz),
            ("horizontal acceleration", &t.ax),
            ("vertical acceleration", &t.az),
            ("pitch", &t.pitch),
            ("flight-path angle", &t.gamma),
            ("angle of attack", &t.alpha),
            ("lift coefficient", &t.cl),
            ("drag coefficient", &t.cd),
            ("lift", &t.lift),
            ("drag", &t.drag),
            ("power", &t.power),
            ("imbalance", &t.imbalance),
        ];
        let bad = scalars.iter().find(|(_, v)| !v.is_finite()).map(|(n, _)| *n).or_else(|| {
            steps.iter().find(|(_, v)| !all_finite(v)).map(|(n, _)| *n).or_else(|| {
                t.groups
                    .iter()
                    .any(|g| {
                        [
                            &g.thrust_x,
                            &g.thrust_z,
                            &g.thrust,
                            &g.shaft,
                            &g.induced,
                            &g.profile,
                            &g.motion,
                            &g.total,
                            &g.tip_speed,
                            &g.ct_sigma,
                        ]
                        .iter()
                        .any(|v| !all_finite(v))
                    })
                    .then_some("rotor thrust or power")
            })
        });
        if let Some(name) = bad {
            return Some(format!("{name} in {}", s.kind.name()));
        }
    }
    None
}

/// Status and reason from the segments' flags, and from each rotor group's stretches above its
/// continuous motor rating against the seconds its peak rating allows.
fn judge(segments: &[SegmentResult], groups: &[crate::catalog::RotorGroup]) -> (Status, String) {
    let mut status = Status::Ok;
    let mut reasons = Vec::new();
    for (g, group) in groups.iter().enumerate() {
        let (name, Some((_, allowed))) = (&group.name, group.peak) else { continue };
        if let Some((held, kind)) = super::fly::longest_above(segments, g).filter(|(h, _)| *h > allowed * (1.0 + 1e-12))
        {
            status = Status::Failed;
            reasons.push(format!(
                "power_limit in {} ({name} above its continuous rating for {held:.1} s, its peak rating's {allowed} s)",
                kind.name()
            ));
        }
    }
    for s in segments {
        let failing = s.flags & flag::FAILING;
        if failing != 0 {
            status = Status::Failed;
            reasons.push(format!(
                "{} in {} ({} steps from t = {:.1} s)",
                flag::names(failing).join("+"),
                s.kind.name(),
                s.failed_steps,
                s.first_failure.unwrap_or(0.0)
            ));
        }
        // The vortex-ring band is modelled (empirical inflow): counted per segment
        // (`vortex_ring_s` in segments.parquet), not a warning.
    }
    (status, reasons.join("; "))
}
