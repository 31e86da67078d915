//! Trajectory functions of time with analytic derivatives: the paper's Eq. 27,
//! f(t) = C1 (1 - exp(-(t/a)^b)), its mirror for the vertical-landing descent, and the linear
//! profile of the non-vertical landing (Eqs. 34-35). Pure functions of time; no physics.

/// A value and its first two time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    pub value: f64,
    pub rate: f64,
    pub accel: f64,
}

/// How one quantity (altitude or horizontal speed) goes from `from` to `to` over a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    /// Constant.
    Hold(f64),
    /// Linear in time (the non-vertical landing, Eq. 34).
    Linear { from: f64, to: f64, duration: f64 },
    /// Eq. 27 normalised to reach `to` at `duration`: from + (to - from) g(t) / g(T),
    /// g(t) = 1 - exp(-(t/a)^b). With `mirrored`, g runs backwards in time (T - t), which
    /// reflects the climb about the time axis for the vertical-landing descent. Made by
    /// `Profile::smooth`, which holds (to - from) / g(T) as `span`.
    Smooth { from: f64, to: f64, a: f64, b: f64, duration: f64, mirrored: bool, span: f64 },
}

/// Eq. 27 with C1 = 1 and its derivatives: (g, g', g'').
pub fn eq27(t: f64, a: f64, b: f64) -> (f64, f64, f64) {
    if t <= 0.0 {
        // g(0) = 0; g'(0) = 1/a for b = 1 and 0 for b > 1; curvature ignored at the origin.
        let d1 = if b == 1.0 { 1.0 / a } else { 0.0 };
        return (0.0, d1, 0.0);
    }
    let s = t / a;
    let sb = if b == 3.0 { s * s * s } else { s.powf(b) };
    let e = (-sb).exp();
    let g = 1.0 - e;
    let d1 = b / a * (sb / s) * e;
    let d2 = b / (a * a) * e * (sb / (s * s)) * ((b - 1.0) - b * sb);
    (g, d1, d2)
}

impl Profile {
    /// Eq. 27 from `from` to `to` over `duration` with coefficients `a` (s) and `b`, mirrored for
    /// the vertical-landing descent; g(T) is evaluated once here, not at every step.
    pub fn smooth(from: f64, to: f64, a: f64, b: f64, duration: f64, mirrored: bool) -> Profile {
        let (g_end, _, _) = eq27(duration, a, b);
        Profile::Smooth { from, to, a, b, duration, mirrored, span: (to - from) / g_end }
    }

    /// Value and derivatives at time `t` into the segment.
    pub fn at(&self, t: f64) -> Sample {
        match *self {
            Profile::Hold(v) => Sample { value: v, rate: 0.0, accel: 0.0 },
            Profile::Linear { from, to, duration } => {
                let f = (t / duration).clamp(0.0, 1.0);
                Sample { value: from + (to - from) * f, rate: (to - from) / duration, accel: 0.0 }
            }
            Profile::Smooth { from, to, a, b, duration, mirrored, span } => {
                if mirrored {
                    let (g, d1, d2) = eq27((duration - t).max(0.0), a, b);
                    // value = to - span g(T - t): equals `from` at t = 0 and `to` at t = T.
                    Sample { value: to - span * g, rate: span * d1, accel: -span * d2 }
                } else {
                    let (g, d1, d2) = eq27(t, a, b);
                    Sample { value: from + span * g, rate: span * d1, accel: span * d2 }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn central(p: &Profile, t: f64, h: f64) -> (f64, f64) {
        let (a, b, c) = (p.at(t - h), p.at(t), p.at(t + h));
        ((c.value - a.value) / (2.0 * h), (c.value - 2.0 * b.value + a.value) / (h * h))
    }

    #[test]
    fn derivatives_match_finite_differences() {
        // Table 5's climb (a = 100, b = 3) and descent (a = 110 and 143, mirrored) over 204 s.
        let profiles = [
            Profile::smooth(15.24, 457.2, 100.0, 3.0, 204.0, false),
            Profile::smooth(457.2, 15.24, 110.0, 3.0, 204.0, true),
            Profile::smooth(70.0, 0.0, 143.0, 3.0, 204.0, true),
            Profile::smooth(0.0, 1.0, 2.0, 1.7, 5.0, false),
        ];
        for p in &profiles {
            for i in 1..200 {
                let t = i as f64
                    * 0.0249
                    * match p {
                        Profile::Smooth { duration, .. } => *duration,
                        _ => 1.0,
                    };
                let s = p.at(t);
                let (d1, d2) = central(p, t, 1e-3);
                let scale = s.value.abs().max(1.0);
                assert!((s.rate - d1).abs() < 1e-6 * scale, "rate at {t}: {} vs {d1}", s.rate);
                assert!((s.accel - d2).abs() < 1e-4 * scale.sqrt(), "accel at {t}: {} vs {d2}", s.accel);
            }
        }
    }

    #[test]
    fn smooth_profiles_meet_their_end_states() {
        // Limit case: the normalised Eq. 27 starts at `from` and ends at `to` exactly.
        let climb = Profile::smooth(0.0, 70.0, 100.0, 3.0, 204.0, false);
        assert_eq!(climb.at(0.0).value, 0.0);
        assert!((climb.at(204.0).value - 70.0).abs() < 1e-12);
        let descent = Profile::smooth(70.0, 0.0, 143.0, 3.0, 204.0, true);
        assert!((descent.at(0.0).value - 70.0).abs() < 1e-12);
        assert!(descent.at(204.0).value.abs() < 1e-12);
        // b = 3: the climb starts from rest with no rate and the descent ends with none.
        assert_eq!(climb.at(0.0).rate, 0.0);
        assert_eq!(descent.at(204.0).rate, 0.0);
    }

    #[test]
    fn eq27_rises_like_the_paper_figure_11() {
        // Hand values: g(a) = 1 - 1/e; g(2a) = 1 - e^-8 for b = 3.
        let (g1, _, _) = eq27(100.0, 100.0, 3.0);
        assert!((g1 - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
        let (g2, _, _) = eq27(200.0, 100.0, 3.0);
        assert!((g2 - (1.0 - (-8.0f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn linear_profile_has_constant_rate() {
        let p = Profile::Linear { from: 457.2, to: 15.24, duration: 300.0 };
        assert!((p.at(150.0).value - 236.22).abs() < 1e-9);
        assert!((p.at(10.0).rate + 441.96 / 300.0).abs() < 1e-12);
    }
}
