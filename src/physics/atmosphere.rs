//! Air density: the paper's constant sea-level value, or the ISA troposphere.
//! Never depends on anything but altitude.

use serde::{Deserialize, Serialize};

/// Sea-level density used throughout the paper, kg/m^3.
pub const RHO_SEA_LEVEL: f64 = 1.225;

/// How density is taken along the flight path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Atmosphere {
    /// 1.225 kg/m^3 at every altitude: the paper's reading, the reproduction default.
    #[default]
    PaperConstant,
    /// International Standard Atmosphere troposphere (ISO 2533), valid below 11 km.
    Isa,
}

impl Atmosphere {
    /// Density at geometric altitude `h_m` above sea level, kg/m^3.
    pub fn density(self, h_m: f64) -> f64 {
        match self {
            Atmosphere::PaperConstant => RHO_SEA_LEVEL,
            Atmosphere::Isa => isa_density(h_m),
        }
    }
}

/// ISA troposphere density (ISO 2533): rho0 (1 - L h / T0)^(g M / (R L) - 1).
pub fn isa_density(h_m: f64) -> f64 {
    const T0: f64 = 288.15; // K
    const LAPSE: f64 = 0.0065; // K/m
    const EXPONENT: f64 = 4.255_876; // g0 M / (R L) - 1
    let h = h_m.clamp(-500.0, 11_000.0);
    RHO_SEA_LEVEL * (1.0 - LAPSE * h / T0).powf(EXPONENT)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isa_matches_the_standard_table() {
        // ISO 2533 table values: 1.225 at 0 m, 1.1117 at 1000 m, 0.7364 at 5000 m.
        assert!((isa_density(0.0) - 1.225).abs() < 1e-12);
        assert!((isa_density(1000.0) - 1.1117).abs() < 5e-4);
        assert!((isa_density(5000.0) - 0.7364).abs() < 5e-4);
    }

    #[test]
    fn paper_density_is_constant() {
        assert_eq!(Atmosphere::PaperConstant.density(457.2), RHO_SEA_LEVEL);
    }
}
