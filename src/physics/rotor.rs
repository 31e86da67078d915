//! Rotor power by blade element momentum theory (paper Eqs. 1-7, after Johnson's Helicopter Theory).
//! Uniform untwisted rectangular blades: induced power with an empirical factor kappa, profile
//! power with the advance-ratio correction, and motion power along the thrust axis. The inflow
//! equation is solved inside a bracket that always contains a root, so it always converges.

/// Thrust below which a rotor counts as stopped, N: the allocation's numerical zero (its
/// solutions carry ~1e-10 N where a rotor carries nothing), far below any thrust that flies.
pub const STOPPED_N: f64 = 1e-3;

/// A rotor's geometry and blade properties (one rotor of a group).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotor {
    /// Radius R, m.
    pub radius: f64,
    /// Tip speed Omega R, m/s (held constant, paper Table 2).
    pub tip_speed: f64,
    /// Solidity sigma = N_b c R / (pi R^2) (Eq. 6).
    pub solidity: f64,
    /// Blade section drag coefficient C_d0.
    pub cd0: f64,
    /// Induced-power correction kappa (paper: 1.15).
    pub kappa: f64,
}

/// Where a rotor is in the air: its thrust and the velocity of the air it meets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Thrust of this rotor, N (>= 0; a rotor at zero thrust is stopped).
    pub thrust: f64,
    /// Rotor velocity along its thrust axis, m/s: positive when moving the way it pushes (climb).
    pub axial_velocity: f64,
    /// Rotor velocity in its disk plane, m/s (>= 0).
    pub inplane_velocity: f64,
    /// Air density, kg/m^3.
    pub density: f64,
}

/// Power of one rotor, W, with the nondimensional state it was solved at.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RotorPower {
    pub induced: f64,
    pub profile: f64,
    /// Motion power T V_axial (Eq. 7); negative in descent.
    pub motion: f64,
    /// Sum of the three (Eq. 1), floored at zero: the model does not regenerate.
    pub total: f64,
    /// Thrust coefficient C_T (Eq. 4).
    pub ct: f64,
    /// Inflow ratio lambda through the disk.
    pub inflow: f64,
    /// Advance ratio mu.
    pub advance: f64,
    /// Axial descent beyond a quarter of the hover induced velocity at low in-plane speed
    /// (vortex ring, windmill brake): momentum theory's power is unreliable there.
    pub vortex_ring: bool,
}

impl Rotor {
    /// Disk area pi R^2, m^2.
    pub fn disk_area(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius
    }

    /// Induced velocity in hover by momentum theory, v_h = sqrt(T / (2 rho A)), m/s.
    pub fn hover_induced_velocity(&self, thrust: f64, density: f64) -> f64 {
        (thrust.max(0.0) / (2.0 * density * self.disk_area())).sqrt()
    }

    /// Power at an operating point (Eqs. 1-7). A rotor asked for less than `STOPPED_N` is stopped.
    pub fn power(&self, op: &OperatingPoint) -> RotorPower {
        if op.thrust < STOPPED_N {
            return RotorPower::default();
        }
        let area = self.disk_area();
        let vt = self.tip_speed;
        let scale = op.density * area * vt * vt * vt;
        let ct = op.thrust / (op.density * area * vt * vt); // Eq. 4
        let mu = op.inplane_velocity.abs() / vt;
        let lambda_c = op.axial_velocity / vt;
        let lambda = solve_inflow(ct, mu, lambda_c);
        let cp_induced = self.kappa * ct * ct / (2.0 * (lambda * lambda + mu * mu).sqrt()); // Eq. 3
        let cp_profile = self.solidity * self.cd0 / 8.0 * (1.0 + 4.6 * mu * mu); // Eq. 5
        let cp_motion = ct * lambda_c; // Eq. 7, V_net taken along the thrust axis
        let (induced, profile, motion) = (cp_induced * scale, cp_profile * scale, cp_motion * scale);
        let vh = self.hover_induced_velocity(op.thrust, op.density);
        let descent_ratio = op.axial_velocity / vh;
        RotorPower {
            induced,
            profile,
            motion,
            total: (induced + profile + motion).max(0.0), // Eq. 1
            ct,
            inflow: lambda,
            advance: mu,
            // Axial descent faster than a quarter of v_h at low in-plane speed: the vortex-ring band
            // and, below -2 v_h, the windmill-brake state, where the normal-working-state root
            // kept here for continuity overstates power (a reversed pusher braking, say).
            vortex_ring: descent_ratio < -0.25 && op.inplane_velocity < 0.95 * vh,
        }
    }
}

/// Inflow ratio from momentum theory: lambda = lambda_c + C_T / (2 sqrt(mu^2 + lambda^2)).
///
/// Solved as F(lambda) = 2 (lambda - lambda_c) sqrt(mu^2 + lambda^2) - C_T = 0. On
/// lambda >= max(lambda_c, 0), F is increasing and convex, so Newton's method started at any point
/// with F >= 0 falls monotonically onto the root; the first-order inflow is such a point and is
/// close to the root in forward flight. A root below zero (fast descent at low thrust) is found by
/// Newton kept inside a sign-changing bracket. Of several roots (only possible in steep slow
/// descent) the normal-working-state one, continuous with hover, is taken. Returns lambda_c when
/// C_T = 0.
pub fn solve_inflow(ct: f64, mu: f64, lambda_c: f64) -> f64 {
    if ct <= 0.0 {
        return lambda_c;
    }
    let f = |l: f64| {
        let s = (mu * mu + l * l).sqrt();
        let d = l - lambda_c;
        (2.0 * d * s - ct, 2.0 * s + 2.0 * d * l / s)
    };
    let base = lambda_c.max(0.0);
    // F(0+) < 0 means the root is positive (always so in climb, hover, or mu = 0).
    let positive = mu == 0.0 || lambda_c >= 0.0 || 2.0 * (-lambda_c) * mu < ct;
    if positive {
        // Upper starting points (F >= 0): the axial-flow root, exact at mu = 0 since
        // sqrt(mu^2 + l^2) >= l, and the first-order inflow, close to the root in forward flight.
        let root = (0.25 * lambda_c * lambda_c + 0.5 * ct).sqrt();
        // In descent the difference form cancels; the product form keeps every digit.
        let axial = if lambda_c >= 0.0 { 0.5 * lambda_c + root } else { 0.5 * ct / (root - 0.5 * lambda_c) };
        let first_order = base + ct / (2.0 * (mu * mu + base * base).sqrt());
        let mut x = if first_order.is_finite() { axial.min(first_order) } else { axial };
        if mu == 0.0 {
            return axial;
        }
        for _ in 0..60 {
            let (fx, dfx) = f(x);
            if fx <= 0.0 {
                return x;
            }
            let next = x - fx / dfx;
            // Quadratic convergence: after a step below 1e-9 of x the error is near 1e-18 of x.
            if next >= x - 1e-9 * x.abs().max(1e-12) {
                return next;
            }
            x = next.max(base);
        }
        x
    } else {
        // Fast descent at low thrust: the root lies in [lambda_c, 0], near the first-order inflow.
        let guess = (lambda_c + ct / (2.0 * (mu * mu + lambda_c * lambda_c).sqrt())).clamp(lambda_c, 0.0);
        rtsafe(f, lambda_c, 0.0, guess)
    }
}

/// Newton's method from `start`, kept inside a sign-changing bracket [lo, hi] with
/// F(lo) <= 0 <= F(hi); a step that would leave the bracket bisects instead.
fn rtsafe(f: impl Fn(f64) -> (f64, f64), mut lo: f64, mut hi: f64, start: f64) -> f64 {
    let mut x = start;
    let (mut fx, mut dfx) = f(x);
    for _ in 0..200 {
        if fx == 0.0 {
            return x;
        }
        if fx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - fx / dfx;
        let took_newton = dfx > 0.0 && newton > lo && newton < hi;
        let next = if took_newton { newton } else { 0.5 * (lo + hi) };
        let small = 1e-9 * x.abs().max(1e-12);
        if (took_newton && (next - x).abs() <= small) || hi - lo <= 1e-15 * hi.abs().max(lo.abs()).max(1e-12) {
            return next;
        }
        x = next;
        (fx, dfx) = f(x);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    const RHO: f64 = 1.225;

    fn rotor(kappa: f64, solidity: f64) -> Rotor {
        Rotor { radius: 1.95, tip_speed: 182.88, solidity, cd0: 0.012, kappa }
    }

    fn hover(thrust: f64) -> OperatingPoint {
        OperatingPoint { thrust, axial_velocity: 0.0, inplane_velocity: 0.0, density: RHO }
    }

    #[test]
    fn ideal_hover_is_momentum_theory() {
        // Limit case kappa = 1, sigma = 0: P = T^1.5 / sqrt(2 rho A).
        let r = rotor(1.0, 0.0);
        for t in [100.0, 7787.0, 20_000.0] {
            let p = r.power(&hover(t));
            let ideal = t.powf(1.5) / (2.0 * RHO * r.disk_area()).sqrt();
            assert!((p.total - ideal).abs() < 1e-9 * ideal, "{t}: {} vs {ideal}", p.total);
        }
    }

    #[test]
    fn hover_power_of_a_table_10_rotor() {
        // Hand calculation (Eqs. 3-6): 7787 N on a 3.9 m rotor, kappa 1.15, sigma 0.115:
        // 1.15 * 127.04 kW induced + 15.44 kW profile = 161.5 kW.
        let p = rotor(1.15, 0.115).power(&hover(7787.0));
        assert!((p.total / 1e3 - 161.5).abs() < 0.2, "{}", p.total / 1e3);
    }

    #[test]
    fn axial_climb_matches_the_closed_form() {
        // Momentum theory in axial climb: lambda = lc/2 + sqrt((lc/2)^2 + C_T/2).
        let (ct, lc) = (0.01, 0.05);
        let exact = lc / 2.0 + ((lc / 2.0f64).powi(2) + ct / 2.0).sqrt();
        assert!((solve_inflow(ct, 0.0, lc) - exact).abs() < 1e-14);
    }

    #[test]
    fn inflow_satisfies_momentum_everywhere() {
        for &mu in &[0.0, 0.01, 0.1, 0.4] {
            for &lc in &[-0.3, -0.05, -0.01, 0.0, 0.02, 0.4] {
                for &ct in &[1e-5, 0.005, 0.02] {
                    let l = solve_inflow(ct, mu, lc);
                    let res = l - lc - ct / (2.0 * (mu * mu + l * l).sqrt());
                    assert!(res.abs() < 1e-12, "mu {mu} lc {lc} ct {ct}: {res}");
                }
            }
        }
    }

    #[test]
    fn power_is_continuous_in_thrust_and_speed() {
        // No jump larger than the local slope allows over a fine sweep (1 N, 0.01 m/s steps).
        let r = rotor(1.15, 0.115);
        let op = |t: f64, va: f64, vi: f64| OperatingPoint {
            thrust: t,
            axial_velocity: va,
            inplane_velocity: vi,
            density: RHO,
        };
        for &(va, vi) in &[(0.0, 0.0), (5.0, 0.0), (-3.0, 0.0), (0.0, 30.0), (70.0, 0.0), (-2.0, 60.0)] {
            let mut prev = r.power(&op(500.0, va, vi)).total;
            for i in 1..5000 {
                let p = r.power(&op(500.0 + i as f64, va, vi)).total;
                assert!((p - prev).abs() < 500.0, "thrust jump at {i} N ({va}, {vi}): {prev} -> {p}");
                prev = p;
            }
        }
        for &t in &[1000.0, 8000.0] {
            let mut prev = r.power(&op(t, -20.0, 0.0)).total;
            for i in 1..9000 {
                let v = -20.0 + 0.01 * i as f64;
                let p = r.power(&op(t, v, 0.0)).total;
                assert!((p - prev).abs() < 0.02 * t, "axial speed jump at {v} m/s: {prev} -> {p}");
                prev = p;
                let q = r.power(&op(t, 0.0, 0.01 * i as f64)).total;
                let q0 = r.power(&op(t, 0.0, 0.01 * (i - 1) as f64)).total;
                assert!((q - q0).abs() < 0.02 * t, "in-plane jump at {v}");
            }
        }
    }

    #[test]
    fn a_stopped_rotor_draws_nothing() {
        assert_eq!(rotor(1.15, 0.115).power(&hover(0.0)), RotorPower::default());
    }
}
