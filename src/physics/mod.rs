//! The physics of one time step: atmosphere, airfoil polar, wing, rotor power (BEMT) and trim.
//! Pure functions in SI units (angles in radians); nothing here reads a file or knows a mission.

pub mod airfoil;
pub mod atmosphere;
pub mod battery;
pub mod blade;
pub mod rotor;
pub mod rotor_map;
pub mod trim;
pub mod wing;

/// Standard gravity, m/s^2 (ISO 80000-3; the paper does not state its value).
pub const G: f64 = 9.806_65;
