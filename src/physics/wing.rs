//! Wing and fuselage aerodynamics in the longitudinal plane (paper Eqs. 10-15).
//! Inputs are the flight-path velocity and the pitch attitude; no trim, no rotors.

use super::airfoil::Polar;

/// A wing: planform, section polar and the airframe drag referred to its area.
#[derive(Debug, Clone)]
pub struct Wing {
    /// Reference (planform) area S, m^2.
    pub area: f64,
    /// Aspect ratio AR = b^2 / S.
    pub aspect_ratio: f64,
    /// Oswald efficiency e (paper: 0.75).
    pub oswald: f64,
    /// Incidence of the wing chord to the fuselage reference line, rad.
    pub incidence: f64,
    /// Fuselage (airframe) drag coefficient on the wing area.
    pub cd_fuselage: f64,
    /// Section polar over the full circle.
    pub polar: Polar,
}

/// Aerodynamic state of the wing at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WingState {
    /// Flight-path (climb) angle gamma, rad (Eq. 10).
    pub gamma: f64,
    /// Effective angle of attack of the wing chord, rad (Eq. 11 plus incidence).
    pub alpha: f64,
    /// Airspeed V_net, m/s (Eq. 12).
    pub airspeed: f64,
    pub cl: f64,
    /// Total drag coefficient: section + fuselage + induced (Eq. 15).
    pub cd: f64,
    /// Lift, N, normal to the flight path (Eq. 13).
    pub lift: f64,
    /// Drag, N, opposite to the flight path (Eq. 14).
    pub drag: f64,
    /// Inertial force of lift + drag: x forward, z up, N.
    pub force_x: f64,
    pub force_z: f64,
}

/// The flight path of an inertial velocity (vx, vz) in still air (Eqs. 10 and 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flow {
    /// Flight-path angle gamma = atan2(vz, vx), rad (0 at rest).
    pub gamma: f64,
    /// V_net^2, m^2/s^2.
    pub v2: f64,
    /// V_net, m/s.
    pub airspeed: f64,
    /// sin and cos of gamma, straight from the velocity ((0, 1) at rest).
    pub sin_gamma: f64,
    pub cos_gamma: f64,
}

impl Flow {
    /// Eq. 10 (gamma) and Eq. 12 (V_net) of a velocity.
    pub fn new(vx: f64, vz: f64) -> Flow {
        let v2 = vx * vx + vz * vz;
        let airspeed = v2.sqrt();
        if airspeed > 0.0 {
            Flow { gamma: vz.atan2(vx), v2, airspeed, sin_gamma: vz / airspeed, cos_gamma: vx / airspeed }
        } else {
            Flow { gamma: 0.0, v2, airspeed, sin_gamma: 0.0, cos_gamma: 1.0 }
        }
    }
}

impl Wing {
    /// Induced-drag factor k = 1 / (pi e AR) (Eq. 15).
    pub fn k(&self) -> f64 {
        1.0 / (std::f64::consts::PI * self.oswald * self.aspect_ratio)
    }

    /// Lift and drag at inertial velocity (vx, vz), pitch `theta` and density `rho` (Eqs. 10-15).
    /// Eq. 10 solved for the incidence: the smallest angle of attack in [-10, 25] deg at which
    /// the wing in level flight (pitch and flight path 0, so alpha = incidence) lifts `lift` at
    /// airspeed `v` (a 0.25 deg scan, then bisection to 1e-12 rad); None if no angle does.
    pub fn incidence_for_lift(&self, lift: f64, v: f64, rho: f64) -> Option<f64> {
        let excess = |a: f64| 0.5 * rho * v * v * self.area * self.polar.coefficients(a).0 - lift;
        let (lo, hi, step) = ((-10f64).to_radians(), 25f64.to_radians(), 0.25f64.to_radians());
        let mut a = lo;
        while a < hi {
            let (mut l, mut h) = (a, a + step);
            if excess(l) <= 0.0 && excess(h) >= 0.0 {
                while h - l > 1e-12 {
                    let m = 0.5 * (l + h);
                    if excess(m) < 0.0 {
                        l = m;
                    } else {
                        h = m;
                    }
                }
                return Some(0.5 * (l + h));
            }
            a = h;
        }
        None
    }

    pub fn state(&self, vx: f64, vz: f64, theta: f64, rho: f64) -> WingState {
        self.state_in(&Flow::new(vx, vz), theta, rho)
    }

    /// `state` in a flow already resolved (a step's velocity at several trial pitches).
    pub fn state_in(&self, flow: &Flow, theta: f64, rho: f64) -> WingState {
        let Flow { gamma, v2, airspeed, sin_gamma: sg, cos_gamma: cg } = *flow;
        let alpha = theta - gamma + self.incidence;
        let (cl, cd_section) = self.polar.coefficients(alpha);
        let cd = cd_section + self.cd_fuselage + self.k() * cl * cl;
        let qs = 0.5 * rho * v2 * self.area;
        let (lift, drag) = (qs * cl, qs * cd);
        WingState {
            gamma,
            alpha,
            airspeed,
            cl,
            cd,
            lift,
            drag,
            force_x: -lift * sg - drag * cg,
            force_z: lift * cg - drag * sg,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::airfoil::{Polar, PolarPoint};

    fn flat_wing() -> Wing {
        // A linear section: cl = 2 pi alpha, cd = 0.01 over +/-10 deg.
        let pts = [-10.0f64, 10.0]
            .iter()
            .map(|d| PolarPoint { alpha: d.to_radians(), cl: 2.0 * std::f64::consts::PI * d.to_radians(), cd: 0.01 })
            .collect();
        Wing {
            area: 20.0,
            aspect_ratio: 10.0,
            oswald: 0.75,
            incidence: 0.0,
            cd_fuselage: 0.02,
            polar: Polar::new(pts, 1.3).unwrap(),
        }
    }

    #[test]
    fn level_flight_lift_is_up_and_drag_is_back() {
        // Hand calculation: q = 0.5 1.225 50^2 = 1531.25 Pa, alpha 2 deg.
        let w = flat_wing();
        let s = w.state(50.0, 0.0, 2f64.to_radians(), 1.225);
        let cl = 2.0 * std::f64::consts::PI * 2f64.to_radians();
        assert!((s.lift - 1531.25 * 20.0 * cl).abs() < 1e-6);
        let cd = 0.01 + 0.02 + cl * cl / (std::f64::consts::PI * 0.75 * 10.0);
        assert!((s.drag - 1531.25 * 20.0 * cd).abs() < 1e-6);
        assert!((s.force_z - s.lift).abs() < 1e-9 && (s.force_x + s.drag).abs() < 1e-9);
    }

    #[test]
    fn a_steep_climb_at_level_attitude_sees_negative_alpha() {
        // Eq. 11: alpha = theta - gamma; climbing at 45 deg with theta = 0 gives alpha = -45 deg.
        let s = flat_wing().state(10.0, 10.0, 0.0, 1.225);
        assert!((s.alpha + std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    }

    #[test]
    fn no_airspeed_no_force() {
        let s = flat_wing().state(0.0, 0.0, 0.3, 1.225);
        assert_eq!((s.lift, s.drag, s.force_x, s.force_z), (0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn the_incidence_for_a_lift_inverts_the_lift_curve() {
        // Thin-airfoil section cl = 2 pi alpha (the test wing): 20 kN at 50 m/s on 20 m^2 needs
        // cl = 20000 / (1531.25 x 20) = 0.6531, alpha = 0.6531 / (2 pi) = 5.955 deg.
        let w = flat_wing();
        let a = w.incidence_for_lift(20_000.0, 50.0, 1.225).unwrap();
        assert!((a.to_degrees() - 20_000.0 / (1531.25 * 20.0) / (2.0 * std::f64::consts::PI) * 57.29578).abs() < 1e-6);
        assert!(w.incidence_for_lift(1e7, 50.0, 1.225).is_none(), "beyond stall: none");
    }
}
