//! A rotor on a test stand: one blade-element rotor group at a rotor speed, axial and edgewise
//! speed and collective (or thrust), in dimensional terms and in both conventions a test
//! reports, the propeller's (T / (rho n^2 D^4)) and the helicopter's (over rho A (Omega R)^2 and
//! the solidity). Pure: the rotor study (`study::rotor`) and the validation tests fly it.

use crate::catalog::RotorGroup;
use crate::physics::blade::{collective_for, loads, Collective, Flow, Loads};
use std::f64::consts::PI;

/// One point of the grid: the rotor's state and what it makes there.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorPoint {
    pub rpm: f64,
    /// J = V / (n D).
    pub advance_ratio: f64,
    pub axial_speed: f64,
    pub edgewise_speed: f64,
    /// The thrust asked, N (thrust settings only).
    pub asked_thrust: Option<f64>,
    /// Thrust, N; shaft power, W; torque, N m.
    pub thrust: f64,
    pub power: f64,
    pub torque: f64,
    /// Propeller convention: T / (rho n^2 D^4), P / (rho n^3 D^5).
    pub ct: f64,
    pub cp: f64,
    /// Helicopter convention over the thrust-weighted solidity: C_T / sigma, C_P / sigma.
    pub ct_sigma: f64,
    pub cp_sigma: f64,
    /// C_T^1.5 / (sqrt 2 C_P) in hover (no axial or edgewise speed), else NaN.
    pub figure_of_merit: f64,
    /// T V / P along the shaft where the rotor climbs, pushes and draws power, else NaN.
    pub efficiency: f64,
    pub collective: f64,
    pub stalled_fraction: f64,
    /// "ok", "blade_stall" (the thrust asked is past the most the blades make in the collective
    /// range: the row is at that most) or "below_range" (less than the least collective makes).
    pub status: &'static str,
}

/// The test-stand air: density, kg/m^3, speed of sound, m/s, and dynamic viscosity, Pa s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Air {
    pub density: f64,
    pub sound: f64,
    pub viscosity: f64,
}

/// One grid point of a blade-element group: `collective` (rad) set, or `thrust` (N) made.
pub fn point(
    group: &RotorGroup,
    air: Air,
    rpm: f64,
    axial_speed: f64,
    edgewise: f64,
    set: PointSetting,
) -> Option<RotorPoint> {
    let model = group.blade.as_ref()?;
    let radius = group.rotor.radius;
    let omega = rpm * 2.0 * PI / 60.0;
    let vt = omega * radius;
    let area = PI * radius * radius;
    let flow = Flow {
        mu: edgewise / vt,
        lambda_c: axial_speed / vt,
        tip_mach: vt / air.sound,
        reynolds: air.density * vt * radius / air.viscosity,
    };
    let scale_t = air.density * area * vt * vt;
    let (collective, l, status, asked): (f64, Loads, &'static str, Option<f64>) = match set {
        PointSetting::Collective(theta) => (theta, loads(&model.blade, theta, &flow), "ok", None),
        PointSetting::Thrust(t) => {
            let (lo, hi) = model.collective;
            match collective_for(&model.blade, t / scale_t, &flow, lo, hi) {
                Collective::Made(theta, l) => (theta, l, "ok", Some(t)),
                Collective::Stalled { at, .. } => (at, loads(&model.blade, at, &flow), "blade_stall", Some(t)),
                Collective::BelowRange { .. } => (lo, loads(&model.blade, lo, &flow), "below_range", Some(t)),
            }
        }
    };
    let thrust = l.ct * scale_t;
    let power = l.cp * scale_t * vt;
    let n = rpm / 60.0;
    let d = 2.0 * radius;
    let sigma = model.blade.solidity;
    let hover = axial_speed == 0.0 && edgewise == 0.0;
    Some(RotorPoint {
        rpm,
        advance_ratio: axial_speed / (n * d),
        axial_speed,
        edgewise_speed: edgewise,
        asked_thrust: asked,
        thrust,
        power,
        torque: power / omega,
        ct: thrust / (air.density * n * n * d.powi(4)),
        cp: power / (air.density * n.powi(3) * d.powi(5)),
        ct_sigma: l.ct / sigma,
        cp_sigma: l.cp / sigma,
        figure_of_merit: if hover && l.ct > 0.0 && l.cp > 0.0 {
            l.ct.powf(1.5) / (2f64.sqrt() * l.cp)
        } else {
            f64::NAN
        },
        efficiency: if axial_speed > 0.0 && thrust > 0.0 && power > 0.0 {
            thrust * axial_speed / power
        } else {
            f64::NAN
        },
        collective,
        stalled_fraction: l.stalled,
        status,
    })
}

/// What a grid point sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointSetting {
    /// Collective, rad.
    Collective(f64),
    /// Thrust, N.
    Thrust(f64),
}
