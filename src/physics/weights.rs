//! Component masses for sizing an aircraft to a mission: one pure function per group of a
//! weight statement, each a published conceptual-design equation, evaluated in the units it was
//! fitted in and returned in kg. Structure and equipment are Raymer's general-aviation equations
//! (Aircraft Design: A Conceptual Approach, Sec. 15.3.3, the "general aviation weights" set; the
//! equation numbers are those of its 5th and 6th editions), the rotors NDARC's AFDD82 blade and
//! hub equations (Johnson, NDARC Theory, NASA/TP-2009-215402, Sec. 19-2), the landing gear
//! NDARC's fraction, motors and inverters a specific mass per rated kW, wiring the
//! power-times-length model of A^3's Vahana study, the battery its pack over its cells. Inputs in
//! SI; `Inputs` gathers them, `breakdown` sums them.

/// lb, kg (exact: the international pound).
const LB: f64 = 0.453_592_37;
/// ft, m (exact).
const FT: f64 = 0.3048;
/// lbf/ft^2, Pa (lbf = 4.448 221 615 260 5 N).
const PSF: f64 = 4.448_221_615_260_5 / (FT * FT);

/// Raymer Eq. 15.46, the general-aviation wing: mass, kg, of a wing of `area` m^2, aspect ratio
/// `aspect`, taper ratio `taper`, thickness ratio `thickness` and quarter-chord sweep `sweep`
/// (rad), at the cruise's dynamic pressure `q` (Pa), ultimate load factor `n_ult` and design
/// gross mass `gross` (kg), holding `fuel` kg in the wing. The fit's fuel term W_fw^0.0035 goes
/// to zero with no fuel, which it never saw; an electric wing takes it at 1 lb (a term of 1:
/// within 2 % of its value anywhere from 1 to 300 lb).
#[allow(clippy::too_many_arguments)]
pub fn wing(
    area: f64,
    aspect: f64,
    taper: f64,
    thickness: f64,
    sweep: f64,
    q: f64,
    n_ult: f64,
    gross: f64,
    fuel: f64,
) -> f64 {
    let s = area / (FT * FT);
    let cos = sweep.cos();
    let w_fw = (fuel / LB).max(1.0);
    let lb = 0.036
        * s.powf(0.758)
        * w_fw.powf(0.0035)
        * (aspect / (cos * cos)).powf(0.6)
        * (q / PSF).powf(0.006)
        * taper.powf(0.04)
        * (100.0 * thickness / cos).powf(-0.3)
        * (n_ult * gross / LB).powf(0.49);
    lb * LB
}

/// One tail surface's planform: area (m^2), aspect ratio, taper ratio, thickness ratio and
/// quarter-chord sweep (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    pub area: f64,
    pub aspect: f64,
    pub taper: f64,
    pub thickness: f64,
    pub sweep: f64,
}

/// Raymer Eq. 15.47, the general-aviation horizontal tail: mass, kg, at gross mass `gross` kg,
/// ultimate load factor `n_ult` and cruise dynamic pressure `q` Pa (fitted in lb, ft^2, psf).
pub fn horizontal_tail(t: &Surface, q: f64, n_ult: f64, gross: f64) -> f64 {
    let cos = t.sweep.cos();
    let lb = 0.016
        * (n_ult * gross / LB).powf(0.414)
        * (q / PSF).powf(0.168)
        * (t.area / (FT * FT)).powf(0.896)
        * (100.0 * t.thickness / cos).powf(-0.12)
        * (t.aspect / (cos * cos)).powf(0.043)
        * t.taper.powf(-0.02);
    lb * LB
}

/// Raymer Eq. 15.48, the general-aviation vertical tail: mass, kg; `t_tail` where the
/// horizontal tail sits on top of it (H_t/H_v = 1, else 0).
pub fn vertical_tail(t: &Surface, t_tail: bool, q: f64, n_ult: f64, gross: f64) -> f64 {
    let cos = t.sweep.cos();
    let lb = 0.073
        * (1.0 + 0.2 * f64::from(u8::from(t_tail)))
        * (n_ult * gross / LB).powf(0.376)
        * (q / PSF).powf(0.122)
        * (t.area / (FT * FT)).powf(0.873)
        * (100.0 * t.thickness / cos).powf(-0.49)
        * (t.aspect / (cos * cos)).powf(0.357)
        * t.taper.powf(0.039);
    lb * LB
}

/// Raymer Eq. 15.49, the general-aviation fuselage, unpressurised (no W_press): mass, kg, of a
/// fuselage of wetted area `wetted` m^2, structural `length` and `depth` (m), with its tail
/// `tail_arm` m behind the wing (quarter chord to quarter chord), at dynamic pressure `q` (Pa),
/// load factor `n_ult` and gross mass `gross` (kg).
pub fn fuselage(wetted: f64, length: f64, depth: f64, tail_arm: f64, q: f64, n_ult: f64, gross: f64) -> f64 {
    let lb = 0.052
        * (wetted / (FT * FT)).powf(1.086)
        * (n_ult * gross / LB).powf(0.177)
        * (tail_arm / FT).powf(-0.051)
        * (length / depth).powf(-0.072)
        * (q / PSF).powf(0.241);
    lb * LB
}

/// The wetted area of a fuselage taken as an ellipsoid of its `length`, `width` and `height`
/// (m), m^2: Knud Thomsen's approximation of an ellipsoid's surface (exponent p = 1.6075,
/// within 1.061 % of the exact area for any axes).
pub fn ellipsoid_area(length: f64, width: f64, height: f64) -> f64 {
    const P: f64 = 1.6075;
    let (a, b, c) = (0.5 * length, 0.5 * width, 0.5 * height);
    4.0 * std::f64::consts::PI * (((a * b).powf(P) + (a * c).powf(P) + (b * c).powf(P)) / 3.0).powf(1.0 / P)
}

/// The landing gear, kg: NDARC's fraction of the design gross mass, 0.0325 on wheels and 0.014
/// on skids (as MCEVS applies it, `Weight/Structure/Landing_Gear.py`, after NASA/TP-20220000355
/// Appendix A).
pub fn landing_gear(gross: f64, gear: Gear) -> f64 {
    gross
        * match gear {
            Gear::Wheels => 0.0325,
            Gear::Skids => 0.014,
        }
}

/// What the aircraft stands on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Gear {
    Wheels,
    Skids,
}

/// NDARC's AFDD82 rotor blades (NASA/TP-2009-215402, Sec. 19-2, average error 7.7 % over 37
/// aircraft): mass, kg, of the blades of `rotors` rotors of `blades` blades each, of radius
/// `radius` and mean chord `chord` (m), tip speed `tip_speed` (m/s) and flap frequency `nu`
/// (per rev).
pub fn blades(rotors: f64, blades: f64, radius: f64, chord: f64, tip_speed: f64, nu: f64) -> f64 {
    let lb = 0.02606
        * rotors
        * blades.powf(0.6592)
        * (radius / FT).powf(1.3371)
        * (chord / FT).powf(0.9959)
        * (tip_speed / FT).powf(0.6682)
        * nu.powf(2.5279);
    lb * LB
}

/// NDARC's AFDD82 hubs and hinges (Sec. 19-2, average error 10.2 % over 35 aircraft): mass, kg,
/// of the hubs of `rotors` rotors with blades of total mass `blades_mass` kg (`blades`).
pub fn hubs(rotors: f64, blades: f64, radius: f64, tip_speed: f64, nu: f64, blades_mass: f64) -> f64 {
    let lb = 0.003722
        * rotors
        * blades.powf(0.2807)
        * (radius / FT).powf(1.5377)
        * (tip_speed / FT).powf(0.4290)
        * nu.powf(2.1414)
        * (blades_mass / LB / rotors).powf(0.5505);
    lb * LB
}

/// Electric motors, kg per W of rated power: 0.2138 kg/kW, MCEVS's fit to its motor data
/// (`Weight/Propulsion/Motor.py`; 4.68 kW/kg).
pub const MOTOR_KG_PER_W: f64 = 0.2138e-3;

/// Motor controllers (inverters), kg per W of rated power: 0.1149 kg/kW (Duffy et al., AIAA
/// 2018-4978, as MCEVS applies it; 8.70 kW/kg).
pub const INVERTER_KG_PER_W: f64 = 0.1149e-3;

/// High-voltage cable, kg per W carried per m run: 5.7e-6 kg/(W m), the Vahana study's (as
/// SUAVE's `Buildups/Common/wiring.py` applies it).
pub const CABLE_KG_PER_W_M: f64 = 5.7e-6;

/// Signal wire, kg per m: 4.6e-3 (the same study), in bundles of 6.
pub const SIGNAL_KG_PER_M: f64 = 4.6e-3;

/// The wiring, kg: each motor's cable carrying `cable_power` W (its rated power drawn through the
/// motor and inverter) over its run of `runs` m, at 5.7e-6 kg/(W m); and the signal wiring, two
/// bundles of six wires of 4.6 g/m along the cables, ten fuselage lengths and four spans (the
/// Vahana study's layout allowance).
pub fn wiring(cables: &[(f64, f64)], fuselage_length: f64, span: f64) -> f64 {
    let power: f64 = cables.iter().map(|(p, l)| CABLE_KG_PER_W_M * p * l).sum();
    let run: f64 = cables.iter().map(|(_, l)| l).sum();
    power + 2.0 * SIGNAL_KG_PER_M * 6.0 * (run + 10.0 * fuselage_length + 4.0 * span)
}

/// Raymer Eq. 15.54, flight controls: kg, for a fuselage `length` m, a `span` m, load factor
/// `n_ult` and gross mass `gross` kg.
pub fn flight_controls(length: f64, span: f64, n_ult: f64, gross: f64) -> f64 {
    let lb = 0.053 * (length / FT).powf(1.536) * (span / FT).powf(0.371) * (n_ult * gross / LB * 1e-4).powf(0.8);
    lb * LB
}

/// Raymer Eq. 15.57, installed avionics: kg, from the uninstalled avionics' `uninstalled` kg.
pub fn avionics(uninstalled: f64) -> f64 {
    2.117 * (uninstalled / LB).powf(0.933) * LB
}

/// Raymer Eq. 15.56, the electrical system (low voltage: generation, distribution, lights),
/// kg, from the installed avionics' `avionics` kg and the fuel system's (none: electric).
pub fn electrical(avionics: f64) -> f64 {
    12.57 * (avionics / LB).powf(0.51) * LB
}

/// Raymer Eq. 15.59, furnishings: kg, 0.0582 W_dg - 65 lb (none below the 1,117 lb where the
/// fit crosses zero).
pub fn furnishings(gross: f64) -> f64 {
    ((0.0582 * gross / LB - 65.0) * LB).max(0.0)
}

/// A battery pack's mass over its cells': 1.42, casing, internal wiring, thermal management and
/// management system (Chin et al., "Battery Performance Modeling on Maxwell X-57", AIAA SciTech
/// 2019, as RCAIDE's battery module applies it).
pub const PACK_OVER_CELLS: f64 = 1.42;

/// Ultimate load factor: Raymer's and the Vahana study's 3.8 g limit load (the normal category's
/// greatest, 14 CFR 23.337 before Amendment 64) times the 1.5 factor of safety (14 CFR 23.303).
pub const ULTIMATE_LOAD_FACTOR: f64 = 3.8 * 1.5;

/// One rotor group as the weights read it.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorSet {
    pub count: f64,
    pub blades: f64,
    /// m.
    pub radius: f64,
    pub solidity: f64,
    /// m/s.
    pub tip_speed: f64,
    /// Flap frequency, per rev.
    pub nu: f64,
    /// Each motor's rating, W.
    pub rating: f64,
    /// Each motor's cable run from the pack, m.
    pub cable_run: f64,
}

/// What the weights of one design read, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    /// Design gross (take-off) mass, kg.
    pub gross: f64,
    pub payload: f64,
    /// The battery pack's mass, kg (its cells' times `PACK_OVER_CELLS`, or its energy over a
    /// pack specific energy).
    pub battery: f64,
    /// Wing area (m^2), aspect ratio, taper ratio, thickness ratio, quarter-chord sweep (rad).
    pub wing_area: f64,
    pub aspect: f64,
    pub taper: f64,
    pub thickness: f64,
    pub sweep: f64,
    /// The fuselage's length, width and height, m, and the tail's arm behind the wing, m.
    pub fuselage: (f64, f64, f64),
    pub tail_arm: f64,
    /// The sizing cruise's dynamic pressure, Pa.
    pub q: f64,
    pub n_ult: f64,
    pub gear: Gear,
    pub rotors: Vec<RotorSet>,
    /// Electrical efficiency from pack to shaft: a cable carries a motor's rating over it.
    pub electrical_efficiency: f64,
    /// Uninstalled avionics, kg.
    pub avionics: f64,
    /// The tail: horizontal and vertical surfaces (None: no tail is weighed), and whether it is
    /// a T-tail.
    pub tail: Option<(Surface, Surface, bool)>,
}

/// A weight statement, kg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Breakdown {
    pub wing: f64,
    pub horizontal_tail: f64,
    pub vertical_tail: f64,
    pub fuselage: f64,
    pub landing_gear: f64,
    pub blades: f64,
    pub hubs: f64,
    pub motors: f64,
    pub inverters: f64,
    pub wiring: f64,
    pub flight_controls: f64,
    pub avionics: f64,
    pub electrical: f64,
    pub furnishings: f64,
    pub battery: f64,
    pub payload: f64,
}

impl Breakdown {
    /// Wing, tail, fuselage and landing gear.
    pub fn structure(&self) -> f64 {
        self.wing + self.horizontal_tail + self.vertical_tail + self.fuselage + self.landing_gear
    }

    /// Rotors (blades and hubs), motors and inverters.
    pub fn propulsion(&self) -> f64 {
        self.blades + self.hubs + self.motors + self.inverters
    }

    /// Wiring, flight controls, avionics, electrical and furnishings.
    pub fn equipment(&self) -> f64 {
        self.wiring + self.flight_controls + self.avionics + self.electrical + self.furnishings
    }

    /// Everything but the payload (the battery included, as NASA's concept vehicles count it).
    pub fn empty(&self) -> f64 {
        self.structure() + self.propulsion() + self.equipment() + self.battery
    }

    /// The take-off mass these weights add up to.
    pub fn total(&self) -> f64 {
        self.empty() + self.payload
    }
}

/// The weight statement of a design.
pub fn breakdown(d: &Inputs) -> Breakdown {
    let (length, width, height) = d.fuselage;
    let span = (d.aspect * d.wing_area).sqrt();
    let mut b = Breakdown {
        wing: wing(d.wing_area, d.aspect, d.taper, d.thickness, d.sweep, d.q, d.n_ult, d.gross, 0.0),
        fuselage: fuselage(ellipsoid_area(length, width, height), length, height, d.tail_arm, d.q, d.n_ult, d.gross),
        landing_gear: landing_gear(d.gross, d.gear),
        flight_controls: flight_controls(length, span, d.n_ult, d.gross),
        furnishings: furnishings(d.gross),
        battery: d.battery,
        payload: d.payload,
        ..Breakdown::default()
    };
    if let Some((h, v, t_tail)) = &d.tail {
        b.horizontal_tail = horizontal_tail(h, d.q, d.n_ult, d.gross);
        b.vertical_tail = vertical_tail(v, *t_tail, d.q, d.n_ult, d.gross);
    }
    b.avionics = avionics(d.avionics);
    b.electrical = electrical(b.avionics);
    let mut cables = Vec::new();
    for r in &d.rotors {
        let chord = r.solidity * std::f64::consts::PI * r.radius / r.blades;
        let m = blades(r.count, r.blades, r.radius, chord, r.tip_speed, r.nu);
        b.blades += m;
        b.hubs += hubs(r.count, r.blades, r.radius, r.tip_speed, r.nu, m);
        b.motors += MOTOR_KG_PER_W * r.rating * r.count;
        b.inverters += INVERTER_KG_PER_W * r.rating * r.count;
        let cable = (r.rating / d.electrical_efficiency, r.cable_run);
        cables.extend(std::iter::repeat_n(cable, r.count as usize));
    }
    b.wiring = wiring(&cables, length, span);
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    // The worked example: the Cessna 172 of SUAVE's general-aviation regression
    // (suavecode/SUAVE f551a68, regression/scripts/weights/weights.py with
    // Vehicles/Cessna_172.py), its inputs in its units.
    const IN: f64 = 0.0254;
    const W0: f64 = 2550.0 * LB;
    const N: f64 = 5.7;
    /// 124 kt at 8,500 ft in the 1976 standard atmosphere, Pa (SUAVE's).
    const Q: f64 = 1928.95;

    fn close(got: f64, want: f64, rel: f64) {
        assert!((got / want - 1.0).abs() < rel, "{got} vs {want}");
    }

    /// The Cessna's tail (SUAVE's Cessna_172.py): the horizontal 5,800 in^2 over a 136 in span,
    /// 12 % thick, unswept; the vertical 3,500 in^2 over 73 in, taper 27/66, 25 deg, 12 %, not a
    /// T-tail. SUAVE passes the horizontal tail's projected span in metres (3.4544) where
    /// Raymer's taper ratio goes: fed the same, Eq. 15.47 gives its 14.90115 kg (re-derived
    /// independently to 1e-6); Eq. 15.48 gives its 10.50559 kg.
    #[test]
    fn the_cessna_tail() {
        let area = |in2: f64| in2 * IN * IN;
        let h =
            Surface { area: area(5800.0), aspect: 136.0 * 136.0 / 5800.0, taper: 3.4544, thickness: 0.12, sweep: 0.0 };
        close(horizontal_tail(&h, Q, N, W0), 14.90115, 1e-5);
        let v = Surface {
            area: area(3500.0),
            aspect: 73.0 * 73.0 / 3500.0,
            taper: 27.0 / 66.0,
            thickness: 0.12,
            sweep: 25f64.to_radians(),
        };
        close(vertical_tail(&v, false, Q, N, W0), 10.50559, 1e-5);
        // A T-tail's fin carries the tailplane's loads: 1.2 times as heavy (Eq. 15.48).
        close(vertical_tail(&v, true, Q, N, W0), 1.2 * 10.50559, 1e-5);
        // A real taper ratio in place of the span: 0.9755 of the quirk's 3.4544^-0.02 undone.
        let tapered = Surface { taper: 1.0, ..h };
        close(horizontal_tail(&tapered, Q, N, W0), 14.90115 * 3.4544f64.powf(0.02), 1e-5);
    }

    #[test]
    fn the_cessna_wing() {
        // SUAVE's 147.65984 kg reads q in lb(mass)/ft^2 (Pa / 4.8824) where Raymer's is in
        // lbf/ft^2 (Pa / 47.880): this function's value is SUAVE's times 9.80665^-0.006.
        let span = 36.0 * FT + IN;
        let area = 174.0 * FT * FT;
        let w = wing(area, span * span / area, 45.0 / 66.0, 0.12, 0.0, Q, N, W0, 319.0 * LB);
        close(w, 147.659_843_234_975_54 * 9.806_65f64.powf(-0.006), 2e-5);
    }

    #[test]
    fn the_cessna_fuselage_and_equipment() {
        // SUAVE's fuselage, 126.850 kg, adds a pressurisation term 11.9 (V dP)^0.271 lb of its
        // own form (V = 0.4 L pi/4 H^2 in m^3, dP = 8 psi in psf); without it, at SUAVE's
        // structural depth (0.025 (W + H)/2 + 1 in) and tail arm (14.0664 ft):
        let (l, w, h) = (326.0 * IN, 42.0 * IN, 62.0 * IN);
        let volume = 0.4 * l * std::f64::consts::FRAC_PI_4 * h * h;
        let dp = 8.0 * (4.448_221_615_260_5 / (IN * IN)) / PSF;
        let press = 11.9 * (volume * dp).powf(0.271) * LB;
        let depth = 0.025 * (w + h) / 2.0 + IN;
        let got = fuselage(30000.0 * IN * IN, 165.0 * IN, depth, 14.0664 * FT, Q, N, W0);
        close(got, 126.850_121_776_313_37 - press, 1e-4);
        // Avionics from 2 lb uninstalled, the electrical system from them (no fuel system in
        // this reading, so SUAVE's 41.286 kg, which adds its 20.17 kg fuel system, is not
        // comparable) and furnishings, as SUAVE's 37.834 kg.
        close(furnishings(W0), 37.834_139_581_7, 1e-9);
        let avi = avionics(2.0 * LB);
        close(avi, 2.117 * 2f64.powf(0.933) * LB, 1e-12);
        close(electrical(avi + 20.173_688_786_768_366), 41.286_493_996_496_84, 1e-9);
    }

    #[test]
    fn the_cessna_flight_controls() {
        // Raymer's form (N W0 1e-4)^0.8 at SUAVE's structural length (165 in) and span: 6.87175 kg
        // (SUAVE codes (N W0^1e-4)^0.8 and reports 20.517 kg).
        close(flight_controls(165.0 * IN, 36.0 * FT + IN, N, W0), 6.871_75, 1e-5);
    }

    #[test]
    fn afdd82_rotors_by_hand() {
        // NASA's electric six-passenger quadrotor (Table 12 of NASA/TM-20210017971: 4 rotors of
        // 13.1 ft, 550 ft/s, solidity 0.055, 3 blades), flapping at 1.03/rev: by hand, the blades
        // 0.02606 * 4 * 3^0.6592 * 13.1^1.3371 * 0.7545^0.9959 * 550^0.6682 * 1.03^2.5279 =
        // 370.0 lb, the hubs 204.2 lb; 574 lb against the report's 628 lb rotor group (-8.6 %,
        // within the two fits' 7.7 % and 10.2 % average errors).
        let r = 13.1 * FT;
        let c = 0.055 * std::f64::consts::PI * r / 3.0;
        let b = blades(4.0, 3.0, r, c, 550.0 * FT, 1.03);
        close(b / LB, 370.0, 2e-3);
        let h = hubs(4.0, 3.0, r, 550.0 * FT, 1.03, b);
        close(h / LB, 204.2, 2e-3);
        assert!(((b + h) / LB / 628.0 - 1.0).abs() < 0.10);
    }

    #[test]
    fn an_ellipsoid_and_a_sphere() {
        // A sphere of radius 1: 4 pi exactly (the approximation is exact for equal axes).
        close(ellipsoid_area(2.0, 2.0, 2.0), 4.0 * std::f64::consts::PI, 1e-12);
        // A prolate spheroid a = 2, b = c = 1: 2 pi b^2 (1 + a/(b e) asin e), e = sqrt(3)/2.
        let e = 0.75f64.sqrt();
        let exact = 2.0 * std::f64::consts::PI * (1.0 + 2.0 / e * e.asin());
        close(ellipsoid_area(4.0, 2.0, 2.0), exact, 0.011);
    }

    #[test]
    fn wiring_by_hand() {
        // One 100 kW cable of 5 m: 2.85 kg; signal 2 x 6 x 4.6 g/m over 5 + 10 x 6 + 4 x 10 m.
        let w = wiring(&[(100e3, 5.0)], 6.0, 10.0);
        close(w, 2.85 + 0.0552 * 105.0, 1e-12);
    }
}
