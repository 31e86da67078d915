//! Rotor power by blade element momentum theory (paper Eqs. 1-7, after Johnson's Helicopter Theory).
//! Uniform untwisted rectangular blades: induced power with an empirical factor kappa, profile
//! power with the advance-ratio correction, and motion power along the thrust axis. The inflow
//! equation is solved inside a bracket that always contains a root, so it always converges.
//! Where momentum theory has no physical solution, axial descent between hover and twice the
//! hover induced velocity (the vortex-ring and turbulent-wake states), the induced velocity
//! follows Leishman's empirical curve fit to measurements, and beyond it the windmill-brake
//! root of momentum theory; both fade into forward-flight momentum theory as the in-plane speed
//! reaches the hover induced velocity.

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
    /// In the vortex-ring band: axial descent between a quarter of and twice the hover induced
    /// velocity at low in-plane speed. Modelled (`induced_inflow`), but a state a pilot avoids.
    pub vortex_ring: bool,
}

/// How a rotor's tip speed is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TipSpeedMode {
    /// Held at the rated tip speed (the paper's, Table 2).
    #[default]
    Constant,
    /// At each step the tip speed of least power within the rotor's bounds.
    LeastPower,
}

/// The bounds a rotor's tip speed must keep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedLaw {
    pub mode: TipSpeedMode,
    /// Lowest tip speed, m/s (least-power mode).
    pub min: f64,
    /// Blade-loading limit C_T / sigma (None: not checked).
    pub max_ct_sigma: Option<f64>,
    /// Highest advance ratio mu at which Eq. 5's profile power holds.
    pub max_advance: f64,
}

/// The tip speed a rotor turns at for a thrust, in-plane speed and density, and whether its
/// blades stall (C_T / sigma over the limit even at the highest tip speed allowed).
///
/// In Eqs. 1-7 only the profile power depends on tip speed: induced and motion power are
/// T v_i and T V_c with v_i from momentum theory (or the empirical descent curve) in dimensional
/// form, free of Omega R, while the profile power rho A sigma C_d0 / 8 (V_t^3 + 4.6 V_ip^2 V_t)
/// grows with V_t. So the least-power tip speed is a closed form: the lowest that meets every
/// bound, max(min, sqrt(T / (rho A sigma (C_T/sigma)_max)), V_ip / mu_max), capped at the rated one.
pub fn tip_speed(rotor: &Rotor, law: &SpeedLaw, thrust: f64, inplane: f64, density: f64) -> (f64, bool) {
    let rated = rotor.tip_speed;
    let loading = |vt: f64| thrust / (density * rotor.disk_area() * vt * vt) / rotor.solidity;
    let stalls = |vt: f64| law.max_ct_sigma.is_some_and(|m| thrust >= STOPPED_N && loading(vt) > m * (1.0 + 1e-12));
    match law.mode {
        TipSpeedMode::Constant => (rated, stalls(rated)),
        TipSpeedMode::LeastPower => {
            let for_loading = law
                .max_ct_sigma
                .map_or(0.0, |m| (thrust.max(0.0) / (density * rotor.disk_area() * rotor.solidity * m)).sqrt());
            let for_advance = inplane.abs() / law.max_advance;
            let vt = law.min.max(for_loading).max(for_advance).min(rated);
            (vt, stalls(vt))
        }
    }
}

/// Leishman's fit of measured induced velocity in axial descent, -2 <= V_c / v_h <= 0:
/// v_i / v_h = kappa + k1 x + k2 x^2 + k3 x^3 + k4 x^4 with kappa = 1.15 (Leishman, Principles
/// of Helicopter Aerodynamics, 2nd ed., 2006, Sec. 2.14.3; data of Castles & Gray, Washizu,
/// Yaggy & Mort).
const VRS_FIT: [f64; 5] = [1.15, -1.125, -1.372, -1.718, -0.655];

/// Descent ratio V_c / v_h from which the empirical curve takes over from momentum theory
/// (smoothly, over the first quarter of v_h), and below which a step counts as in the band.
pub const VRS_ONSET: f64 = -0.25;

/// The fit divided by its own kappa (ideal-rotor v_i / v_h, kappa is applied in Eq. 3), with the
/// linear correction that makes it equal momentum theory at both ends: 1 at x = 0 (hover) and
/// 1 at x = -2, where the windmill-brake root -x/2 - sqrt(x^2/4 - 1) is 1 (the fit gives 1.0226).
fn vrs_curve(x: f64) -> f64 {
    let fit = |x: f64| VRS_FIT.iter().rev().fold(0.0, |acc, k| acc * x + k) / VRS_FIT[0];
    let end = fit(-2.0) - 1.0;
    fit(x) - end * (x / -2.0)
}

/// Smoothstep 3t^2 - 2t^3 of t clamped to [0, 1]: a C1 blend weight.
fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Induced inflow ratio lambda_i = v_i / (Omega R) at thrust coefficient `ct`, advance ratio
/// `mu` and axial inflow `lambda_c` (positive in climb).
///
/// Momentum theory (`solve_inflow`) in climb, hover and forward flight. In axial descent its
/// normal-working-state root has no physical meaning between 0 and -2 v_h: there the induced
/// velocity follows the empirical curve (`vrs_curve`), and below -2 v_h the windmill-brake root
/// lambda_i = lambda_h (-x/2 - sqrt(x^2/4 - 1)). The axial model enters over
/// 0 > x > `VRS_ONSET` and fades with in-plane speed as (1 - s^2)^2, s = mu / lambda_h, gone at
/// s = 1 (the in-plane speed of one hover induced velocity clears the wake, as the vortex-ring
/// boundaries of Wolkovitch and of Peters & Chen have it). Every piece is continuous, so is the
/// blend, in thrust, axial and in-plane speed.
pub fn induced_inflow(ct: f64, mu: f64, lambda_c: f64) -> f64 {
    if ct <= 0.0 || lambda_c >= 0.0 {
        return solve_inflow(ct, mu, lambda_c) - lambda_c;
    }
    let lambda_h = (0.5 * ct).sqrt();
    let (x, s) = (lambda_c / lambda_h, mu / lambda_h);
    // In descent at low in-plane speed momentum theory has up to three roots, and the one
    // continuous with hover can vanish (a fold): its inflow would jump. For s > |x| / sqrt(8) the
    // root is unique (F is increasing on [lambda_c, inf)); below, the momentum part is taken at
    // that bound, where it is unique and continuous, and the axial model carries the state.
    let unique = -x / 8f64.sqrt() * (1.0 + 1e-9);
    let momentum = solve_inflow(ct, mu.max(unique * lambda_h), lambda_c) - lambda_c;
    let weight = smoothstep(x / VRS_ONSET) * if s < 1.0 { (1.0 - s * s).powi(2) } else { 0.0 };
    if weight == 0.0 {
        return momentum;
    }
    let axial = if x >= -2.0 { vrs_curve(x) } else { -0.5 * x - (0.25 * x * x - 1.0).sqrt() };
    weight * axial * lambda_h + (1.0 - weight) * momentum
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
        let lambda_i = induced_inflow(ct, mu, lambda_c);
        let lambda = lambda_c + lambda_i;
        // Eq. 3: kappa C_T lambda_i, which is kappa C_T^2 / (2 sqrt(lambda^2 + mu^2)) wherever
        // momentum theory holds; elsewhere lambda_i is the empirical or windmill-brake inflow.
        let cp_induced = self.kappa * ct * lambda_i;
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
            // The vortex-ring band: axial descent between a quarter of and twice v_h at an
            // in-plane speed below v_h (beyond 2 v_h is the windmill-brake state, a clean wake).
            vortex_ring: descent_ratio < VRS_ONSET && descent_ratio > -2.0 && op.inplane_velocity < vh,
        }
    }
}

/// Inflow ratio from momentum theory: lambda = lambda_c + C_T / (2 sqrt(mu^2 + lambda^2)).
///
/// Where the root is positive (climb, hover, forward flight) it is the root on
/// lambda >= max(lambda_c, 0) of the inflow equation squared, the quartic
/// G(lambda) = (lambda - lambda_c)^2 (mu^2 + lambda^2) - C_T^2 / 4: there G is increasing and convex (a product of two
/// nonnegative, increasing, convex factors, less a constant), its derivatives are polynomials, and
/// Halley's method (cubic convergence, one division a step) takes about two steps from the least
/// of three upper bounds of the root: the axial-flow root (exact at mu = 0, since
/// sqrt(mu^2 + l^2) >= l), the first-order inflow (close in forward flight) and, in climb, the
/// root at lambda_c = 0 shifted by lambda_c (close in hover). A root below zero (fast descent at
/// low thrust) is found by Newton on the unsquared equation kept inside a sign-changing bracket.
/// Of several roots (only possible in steep slow descent) the normal-working-state one,
/// continuous with hover, is taken. Returns lambda_c when C_T = 0.
pub fn solve_inflow(ct: f64, mu: f64, lambda_c: f64) -> f64 {
    if ct <= 0.0 {
        return lambda_c;
    }
    let base = lambda_c.max(0.0);
    // F(0+) < 0 means the root is positive (always so in climb, hover, or mu = 0).
    let positive = mu == 0.0 || lambda_c >= 0.0 || 2.0 * (-lambda_c) * mu < ct;
    if positive {
        let root = (0.25 * lambda_c * lambda_c + 0.5 * ct).sqrt();
        // In descent the difference form cancels; the product form keeps every digit.
        let axial = if lambda_c >= 0.0 { 0.5 * lambda_c + root } else { 0.5 * ct / (root - 0.5 * lambda_c) };
        if mu == 0.0 {
            return axial;
        }
        let mu2 = mu * mu;
        let first_order = base + ct / (2.0 * (mu2 + base * base).sqrt());
        let mut x = axial.min(first_order);
        if lambda_c >= 0.0 {
            // The exact root at lambda_c = 0, lambda_i^2 = (sqrt(mu^4 + C_T^2) - mu^2) / 2 in
            // product form: in climb the induced part is smaller, so lambda_c + it bounds the root.
            x = x.min(lambda_c + ct / (2.0 * (mu2 + (mu2 * mu2 + ct * ct).sqrt())).sqrt());
        }
        let quarter = 0.25 * ct * ct;
        for _ in 0..60 {
            let d = x - lambda_c;
            let s2 = mu2 + x * x;
            let g = d * d * s2 - quarter;
            if g == 0.0 {
                return x;
            }
            let g1 = 2.0 * d * (s2 + x * d);
            let g2 = 2.0 * s2 + 8.0 * x * d + 2.0 * d * d;
            // Halley's step g g' / (g'^2 - g g'' / 2); Newton's where the correction would more
            // than double it (far from the root).
            let den = g1 * g1 - 0.5 * g * g2;
            let step = if den > 0.5 * g1 * g1 { g * g1 / den } else { g / g1 };
            let next = (x - step).max(base);
            // Cubic convergence in the induced part d = lambda - lambda_c: after a step below 1e-4
            // of d the error is near 1e-12 of d, however fast the climb.
            if (next - x).abs() <= 1e-4 * d {
                return next;
            }
            x = next;
        }
        x
    } else {
        // Fast descent at low thrust: the root lies in [lambda_c, 0], near the first-order inflow.
        rtsafe(|l| unsquared(ct, mu, lambda_c, l), lambda_c, 0.0, descent_guess(ct, mu, lambda_c))
    }
}

/// The inflow equation unsquared, F(lambda) = 2 (lambda - lambda_c) sqrt(mu^2 + lambda^2) - C_T,
/// and its derivative.
fn unsquared(ct: f64, mu: f64, lambda_c: f64, l: f64) -> (f64, f64) {
    let s = (mu * mu + l * l).sqrt();
    let d = l - lambda_c;
    (2.0 * d * s - ct, 2.0 * s + 2.0 * d * l / s)
}

/// The start in fast descent: the first-order inflow at lambda_c, kept in [lambda_c, 0].
fn descent_guess(ct: f64, mu: f64, lambda_c: f64) -> f64 {
    (lambda_c + ct / (2.0 * (mu * mu + lambda_c * lambda_c).sqrt())).clamp(lambda_c, 0.0)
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
        // Converged: a Newton step this small from inside the bracket (it may land on an end of
        // it, once rounding leaves nothing to step: that is the root, not a reason to bisect).
        if dfx > 0.0 && (newton - x).abs() <= 1e-9 * x.abs().max(1e-12) {
            return newton;
        }
        let took_newton = dfx > 0.0 && newton > lo && newton < hi;
        let next = if took_newton { newton } else { 0.5 * (lo + hi) };
        if hi - lo <= 1e-15 * hi.abs().max(lo.abs()).max(1e-12) {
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
    fn fast_descent_inflow_converges_without_bisecting() {
        // A state of the fleet sweep's descents (C_T 0.0092, mu 0.076, lambda_c -0.216): Newton
        // reaches the root from below in four evaluations; the bracket's lower end then sits on
        // it, and a step that lands there is convergence, not a reason to bisect (it once took
        // 55 evaluations, bisecting a bracket already collapsed onto the root).
        let (ct, mu, lc) = (0.009167283094007352, 0.07626830444531092, -0.21571934083579847);
        let evaluations = std::cell::Cell::new(0);
        let f = |l: f64| {
            evaluations.set(evaluations.get() + 1);
            unsquared(ct, mu, lc, l)
        };
        let l = rtsafe(f, lc, 0.0, descent_guess(ct, mu, lc));
        assert!((l - lc - ct / (2.0 * (mu * mu + l * l).sqrt())).abs() < 1e-12);
        assert!(evaluations.get() <= 6, "{} evaluations", evaluations.get());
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
        // In axial and in-plane speed, through the vortex-ring band and the windmill brake.
        for &t in &[1000.0, 8000.0] {
            assert_continuous(|v| r.power(&op(t, v, 0.0)).total, -30.0, 70.0, &format!("axial at {t} N"));
            assert_continuous(|v| r.power(&op(t, 0.0, v)).total, 0.0, 90.0, &format!("in-plane at {t} N"));
            for &vi in &[2.0, 5.0] {
                assert_continuous(|v| r.power(&op(t, v, vi)).total, -30.0, 10.0, &format!("axial at {t} N, {vi} m/s"));
            }
        }
    }

    #[test]
    fn descent_inflow_meets_momentum_theory_at_its_ends() {
        let ct = 0.008;
        let lh = (ct / 2.0f64).sqrt();
        let momentum = |mu: f64, lc: f64| solve_inflow(ct, mu, lc) - lc;
        // Hover and climb, any in-plane speed: momentum theory exactly.
        for &(mu, lc) in &[(0.0, 0.0), (0.0, 0.05), (0.02, 0.01), (0.2, 0.03)] {
            assert_eq!(induced_inflow(ct, mu, lc), momentum(mu, lc), "mu {mu} lc {lc}");
        }
        // At V_c = -2 v_h in axial flow: the windmill-brake root, v_i = v_h.
        assert!((induced_inflow(ct, 0.0, -2.0 * lh) / lh - 1.0).abs() < 1e-12);
        // Beyond: the windmill-brake root of momentum theory, v_i = v_h (-x/2 - sqrt(x^2/4 - 1)).
        let x: f64 = -5.0;
        let brake = -x / 2.0 - (x * x / 4.0 - 1.0).sqrt();
        assert!((induced_inflow(ct, 0.0, x * lh) / lh - brake).abs() < 1e-12);
        // In the band, the measured curve: at V_c = -v_h, Leishman's fit gives 1.966 v_h with its
        // kappa of 1.15, so 1.710 for an ideal rotor (less the 0.011 end correction).
        let mid = induced_inflow(ct, 0.0, -lh) / lh;
        assert!((mid - (1.966 / 1.15 - 0.0226 / 2.0)).abs() < 1e-3, "{mid}");
        // Fast in-plane flight (mu >= lambda_h): momentum theory again.
        assert_eq!(induced_inflow(ct, 1.5 * lh, -lh), momentum(1.5 * lh, -lh));
    }

    /// The largest change of `f` between neighbours of `n` even steps over [a, b].
    fn max_jump(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        (1..=n).map(|i| (f(a + h * i as f64) - f(a + h * (i - 1) as f64)).abs()).fold(0.0, f64::max)
    }

    /// Continuous: the largest jump at a ten times finer step is at most half of it (it falls
    /// tenfold where the slope is bounded, about sqrt(10)-fold where it is not, as the
    /// windmill-brake root's is at -2 v_h; a true jump would stay).
    fn assert_continuous(f: impl Fn(f64) -> f64, a: f64, b: f64, what: &str) {
        let (coarse, fine) = (max_jump(&f, a, b, 2_000), max_jump(&f, a, b, 20_000));
        assert!(fine <= 0.5 * coarse + 1e-15, "{what}: jump {coarse} at 2,000 steps, {fine} at 20,000");
    }

    #[test]
    fn descent_inflow_is_continuous() {
        // Across the onset, the band, -2 v_h and the in-plane fade.
        let ct = 0.008;
        let lh = (ct / 2.0f64).sqrt();
        for &s in &[0.0, 0.3, 0.8, 0.99, 1.01] {
            assert_continuous(|x| induced_inflow(ct, s * lh, x * lh), -3.0, 0.5, &format!("in x at s = {s}"));
        }
        for &x in &[-0.1, -0.5, -1.0, -1.9, -2.1, -4.0] {
            assert_continuous(|s| induced_inflow(ct, s * lh, x * lh), 0.0, 2.0, &format!("in s at x = {x}"));
        }
    }

    #[test]
    fn a_braking_pusher_draws_nothing() {
        // A 2.15 m pusher reversed at 70 m/s, 2 kN: axial descent far beyond 2 v_h (v_h = 12.2 m/s),
        // the windmill-brake state. The air drives the rotor: kappa T v_i + profile + T V_c < 0,
        // so it draws nothing (no regeneration). The normal-state root drew ~300 kW here.
        let r = Rotor { radius: 1.075, tip_speed: 182.88, solidity: 0.115, cd0: 0.012, kappa: 1.15 };
        let op = OperatingPoint { thrust: 2000.0, axial_velocity: -70.0, inplane_velocity: 0.0, density: RHO };
        let p = r.power(&op);
        assert!(!p.vortex_ring);
        assert_eq!(p.total, 0.0, "{p:?}");
        // v_i = v_h (-x/2 - sqrt(x^2/4 - 1)) with x = -70 / 12.2: 1.1 m/s, so induced 1.15 T v_i.
        let vh = r.hover_induced_velocity(2000.0, RHO);
        let x = -70.0 / vh;
        let vi = vh * (-x / 2.0 - (x * x / 4.0 - 1.0).sqrt());
        assert!((p.induced - 1.15 * 2000.0 * vi).abs() < 1e-6 * p.induced, "{} vs {}", p.induced, 1.15 * 2000.0 * vi);
    }

    #[test]
    fn only_the_profile_power_depends_on_tip_speed() {
        // Same thrust and air, two tip speeds: induced and motion power agree to rounding, the
        // profile power scales as V_t^3 + 4.6 V_ip^2 V_t (Eq. 5 in dimensional form).
        let slow = Rotor { tip_speed: 120.0, ..rotor(1.15, 0.115) };
        let fast = rotor(1.15, 0.115);
        for &(va, vi) in &[(0.0, 0.0), (5.0, 20.0), (-3.0, 2.0), (40.0, 30.0)] {
            let op = OperatingPoint { thrust: 6000.0, axial_velocity: va, inplane_velocity: vi, density: RHO };
            let (a, b) = (slow.power(&op), fast.power(&op));
            assert!((a.induced - b.induced).abs() < 1e-9 * b.induced, "{va} {vi}: {} vs {}", a.induced, b.induced);
            assert!((a.motion - b.motion).abs() < 1e-9 * b.motion.abs().max(1.0));
            let scale = |vt: f64| vt.powi(3) + 4.6 * vi * vi * vt;
            assert!((a.profile / b.profile - scale(120.0) / scale(182.88)).abs() < 1e-12);
        }
    }

    #[test]
    fn the_least_power_tip_speed_is_the_lowest_the_bounds_allow() {
        let r = rotor(1.15, 0.115);
        let law = SpeedLaw { mode: TipSpeedMode::LeastPower, min: 100.0, max_ct_sigma: Some(0.14), max_advance: 0.5 };
        // Light thrust, no in-plane speed: the floor.
        assert_eq!(tip_speed(&r, &law, 500.0, 0.0, RHO), (100.0, false));
        // 7787 N (Table 10's A per rotor): C_T/sigma = 0.14 at sqrt(7787 / (1.225 x 11.946 x 0.115 x 0.14)) = 181.2 m/s.
        let (vt, stall) = tip_speed(&r, &law, 7787.0, 0.0, RHO);
        assert!((vt - (7787.0 / (RHO * r.disk_area() * 0.115 * 0.14)).sqrt()).abs() < 1e-9 && !stall, "{vt}");
        // 70 m/s in-plane: mu <= 0.5 asks for 140 m/s.
        assert_eq!(tip_speed(&r, &law, 500.0, 70.0, RHO).0, 140.0);
        // More thrust than the blades carry at the rated speed: capped there, and stalled.
        assert_eq!(tip_speed(&r, &law, 9000.0, 0.0, RHO), (182.88, true));
        // Constant speed checks the loading only where a limit is given.
        let constant = SpeedLaw { mode: TipSpeedMode::Constant, max_ct_sigma: None, ..law };
        assert_eq!(tip_speed(&r, &constant, 9000.0, 0.0, RHO), (182.88, false));
    }

    #[test]
    fn a_stopped_rotor_draws_nothing() {
        assert_eq!(rotor(1.15, 0.115).power(&hover(0.0)), RotorPower::default());
    }
}
