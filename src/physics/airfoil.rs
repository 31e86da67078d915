//! Airfoil section polar over the full circle: measured points kept exactly, the rest derived
//! by the Viterna-Corrigan flat-plate extrapolation (as AirfoilPrep and AeroDyn users do).
//! Never reads a file: it is built from points the catalog loaded.

use std::f64::consts::PI;

/// One measured point of a section polar (angles in radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolarPoint {
    pub alpha: f64,
    pub cl: f64,
    pub cd: f64,
}

/// Viterna-Corrigan coefficients at one end of the measured range.
#[derive(Debug, Clone, Copy)]
struct Viterna {
    a2: f64,
    b2: f64,
}

impl Viterna {
    /// Viterna & Corrigan (1982): A2 = (CLs - CDmax sin cos) sin / cos^2, B2 = (CDs - CDmax sin^2) / cos.
    fn at(end: PolarPoint, cd_max: f64) -> Self {
        let (s, c) = end.alpha.sin_cos();
        Viterna { a2: (end.cl - cd_max * s * c) * s / (c * c), b2: (end.cd - cd_max * s * s) / c }
    }
}

/// A section polar defined for every angle of attack.
#[derive(Debug, Clone)]
pub struct Polar {
    points: Vec<PolarPoint>,
    cd_max: f64,
    low: Viterna,
    high: Viterna,
}

/// Where a polar value came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Provenance {
    Measured,
    Derived,
}

/// Viterna's drag at 90 deg for a finite aspect ratio: CDmax = 1.11 + 0.018 AR (AR <= 50).
pub fn viterna_cd_max(aspect_ratio: f64) -> f64 {
    1.11 + 0.018 * aspect_ratio.min(50.0)
}

/// Why a table cannot be a polar.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolarError {
    #[error("needs at least 2 points, has {0}")]
    TooFew(usize),
    #[error("angles must increase strictly (row {0})")]
    NotIncreasing(usize),
    #[error("value not finite (row {0})")]
    NotFinite(usize),
    #[error("a partial table must span 0 deg within -90..90 deg (or cover -180..180 whole)")]
    OutOfRange,
    #[error("negative drag coefficient (row {0})")]
    NegativeDrag(usize),
}

impl Polar {
    /// Builds the polar from measured points sorted by angle, extended with `cd_max` at +/-90 deg.
    pub fn new(points: Vec<PolarPoint>, cd_max: f64) -> Result<Self, PolarError> {
        if points.len() < 2 {
            return Err(PolarError::TooFew(points.len()));
        }
        for (i, p) in points.iter().enumerate() {
            if !(p.alpha.is_finite() && p.cl.is_finite() && p.cd.is_finite()) {
                return Err(PolarError::NotFinite(i + 1));
            }
            if i > 0 && p.alpha <= points[i - 1].alpha {
                return Err(PolarError::NotIncreasing(i + 1));
            }
        }
        let (first, last) = (points[0], points[points.len() - 1]);
        let full_circle = first.alpha <= -PI + 1e-9 && last.alpha >= PI - 1e-9;
        if !full_circle
            && (first.alpha <= -PI / 2.0 || last.alpha >= PI / 2.0 || first.alpha >= 0.0 || last.alpha <= 0.0)
        {
            return Err(PolarError::OutOfRange);
        }
        if let Some(i) = points.iter().position(|p| p.cd < 0.0) {
            return Err(PolarError::NegativeDrag(i + 1));
        }
        Ok(Polar { low: Viterna::at(first, cd_max), high: Viterna::at(last, cd_max), points, cd_max })
    }

    /// The stall angle, rad: the first peak of the lift coefficient at a positive angle, the
    /// lowest angle up to 35 deg whose c_l no point within the next 5 deg exceeds (so a
    /// full-circle table's post-stall rise toward 45 deg is not taken for it); infinite if no
    /// point lies there.
    pub fn stall_alpha(&self) -> f64 {
        let (window, top) = (5f64.to_radians(), 35f64.to_radians());
        let pts: Vec<&PolarPoint> = self.points.iter().filter(|p| p.alpha > 0.0 && p.alpha <= top).collect();
        pts.iter()
            .enumerate()
            .find(|(i, p)| pts[i + 1..].iter().take_while(|q| q.alpha <= p.alpha + window).all(|q| q.cl <= p.cl))
            .map_or(f64::INFINITY, |(_, p)| p.alpha)
    }

    /// The measured range, radians.
    pub fn measured_range(&self) -> (f64, f64) {
        (self.points[0].alpha, self.points[self.points.len() - 1].alpha)
    }

    /// Whether the value at `alpha` is a measured one or derived.
    pub fn provenance(&self, alpha: f64) -> Provenance {
        let (lo, hi) = self.measured_range();
        if (lo..=hi).contains(&alpha) {
            Provenance::Measured
        } else {
            Provenance::Derived
        }
    }

    /// Section lift and drag coefficients (cl, cd) at any angle of attack, radians.
    pub fn coefficients(&self, alpha: f64) -> (f64, f64) {
        // Wrap into (-pi, pi].
        let a = if alpha.abs() <= PI { alpha } else { alpha - 2.0 * PI * ((alpha + PI) / (2.0 * PI)).floor() };
        let (lo, hi) = self.measured_range();
        if lo <= -PI / 2.0 || hi >= PI / 2.0 {
            // A full-circle table: measured (or tabulated) everywhere.
            return self.front(a);
        }
        if a > PI / 2.0 {
            // Reversed flow: mirror of the front half with the lift reduced by 0.7 (AirfoilPrep).
            let (cl, cd) = self.front(PI - a);
            (-0.7 * cl, cd)
        } else if a < -PI / 2.0 {
            let (cl, cd) = self.front(-PI - a);
            (-0.7 * cl, cd)
        } else {
            self.front(a)
        }
    }

    /// Coefficients for -90..90 deg: linear between measured points, Viterna outside them.
    fn front(&self, a: f64) -> (f64, f64) {
        let pts = &self.points;
        let (lo, hi) = (pts[0], pts[pts.len() - 1]);
        if a < lo.alpha {
            return if lo.alpha <= -PI / 2.0 { (lo.cl, lo.cd) } else { self.viterna(a, self.low) };
        }
        if a > hi.alpha {
            return if hi.alpha >= PI / 2.0 { (hi.cl, hi.cd) } else { self.viterna(a, self.high) };
        }
        // First point with alpha > a; the segment is [i-1, i].
        let i = pts.partition_point(|p| p.alpha <= a).clamp(1, pts.len() - 1);
        let (p0, p1) = (pts[i - 1], pts[i]);
        let f = (a - p0.alpha) / (p1.alpha - p0.alpha);
        (p0.cl + f * (p1.cl - p0.cl), p0.cd + f * (p1.cd - p0.cd))
    }

    /// Viterna-Corrigan: CL = CDmax/2 sin 2a + A2 cos^2 a / sin a, CD = CDmax sin^2 a + B2 cos a.
    fn viterna(&self, a: f64, v: Viterna) -> (f64, f64) {
        let (s, c) = a.sin_cos();
        let cl = 0.5 * self.cd_max * (2.0 * a).sin() + v.a2 * c * c / s;
        let cd = self.cd_max * s * s + v.b2 * c;
        (cl, cd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(d: f64) -> f64 {
        d.to_radians()
    }

    fn sample() -> Polar {
        let pts = [(-8.0, -0.5, 0.011), (0.0, 0.3, 0.006), (10.0, 1.25, 0.02), (20.0, 1.05, 0.2)]
            .iter()
            .map(|&(a, cl, cd)| PolarPoint { alpha: deg(a), cl, cd })
            .collect();
        Polar::new(pts, viterna_cd_max(8.41)).unwrap()
    }

    #[test]
    fn measured_points_are_untouched() {
        let p = sample();
        for q in &p.points.clone() {
            assert_eq!(p.coefficients(q.alpha), (q.cl, q.cd));
        }
    }

    #[test]
    fn extension_is_continuous_at_the_joins_and_flat_plate_at_90() {
        // Limit case: the Viterna terms reproduce the end point exactly and give (0, CDmax) at 90 deg.
        let p = sample();
        let (lo, hi) = p.measured_range();
        for end in [lo, hi] {
            let (a, b) = (p.coefficients(end - 1e-9), p.coefficients(end + 1e-9));
            assert!((a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6, "jump at {end}");
        }
        for a in [deg(90.0), deg(-90.0)] {
            let (cl, cd) = p.coefficients(a);
            assert!(cl.abs() < 1e-12);
            assert!((cd - viterna_cd_max(8.41)).abs() < 1e-12);
        }
        // Continuous across +/-90 and the +/-180 wrap.
        for a in [deg(90.0), deg(-90.0), deg(180.0)] {
            let (x, y) = (p.coefficients(a - 1e-7), p.coefficients(a + 1e-7));
            assert!((x.0 - y.0).abs() < 1e-5 && (x.1 - y.1).abs() < 1e-5, "jump at {a}");
        }
    }

    #[test]
    fn stall_is_the_first_peak_of_lift() {
        // A measured peak at 10 deg, stall to 13 deg, then the flat plate's rise to 1.05 at
        // 40 deg (a full-circle table's shape, Sheldahl & Klimas): stall is the 10 deg peak.
        let pts = [
            (-10.0, -0.9, 0.02),
            (0.0, 0.0, 0.01),
            (5.0, 0.55, 0.012),
            (10.0, 0.98, 0.018),
            (13.0, 0.3, 0.1),
            (20.0, 0.6, 0.3),
            (30.0, 0.97, 0.57),
            (40.0, 1.05, 0.92),
        ]
        .iter()
        .map(|&(a, cl, cd)| PolarPoint { alpha: deg(a), cl, cd })
        .collect();
        let p = Polar::new(pts, 1.3).unwrap();
        assert!((p.stall_alpha() - deg(10.0)).abs() < 1e-12, "{}", p.stall_alpha().to_degrees());
        assert!((sample().stall_alpha() - deg(10.0)).abs() < 1e-12);
    }

    #[test]
    fn unsorted_or_short_tables_are_refused() {
        let p = |a: f64| PolarPoint { alpha: a, cl: 0.0, cd: 0.01 };
        assert_eq!(Polar::new(vec![p(0.0)], 1.2).unwrap_err(), PolarError::TooFew(1));
        assert_eq!(Polar::new(vec![p(0.1), p(0.0)], 1.2).unwrap_err(), PolarError::NotIncreasing(2));
    }
}
