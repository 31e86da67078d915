//! The payload-range diagram of an electric aircraft: how far it flies, its reserve kept, with
//! each payload. Its battery is fixed and its mass does not fall as it flies, so no fuel trades
//! for payload: the take-off mass is the operating empty mass (battery included) plus the payload,
//! at most the greatest take-off mass (the mass limit), and the range at each payload is where
//! the battery's energy runs out with the reserve still kept (the energy limit). The diagram is
//! the line at the greatest payload out to its range, then the range of each lighter payload,
//! out to the ferry range with none (Raymer, Aircraft Design, sec. 17.2.3, for a store that does
//! not lighten).

use super::evaluate::{evaluate, MissionResult, Settings, Status};
use super::plan::MissionParams;
use crate::catalog::Aircraft;
use crate::vocab::Landing;

/// One point of the diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// kg.
    pub payload: f64,
    /// The take-off mass, kg: the operating empty mass plus the payload.
    pub mass: f64,
    /// Whether the take-off mass is the greatest (the mass limit binds with the energy's).
    pub at_mass_limit: bool,
    /// The ground distance of the main mission that leaves the reserve's energy at its
    /// landing, m: its cruise (Eq. 36 with the reserve kept, or a pack's until its first limit)
    /// and the ground its other segments cover. None where the mission cannot be flown.
    pub range: Option<f64>,
    /// The cruise part of it, m.
    pub cruise_range: Option<f64>,
    /// What ends the range: `energy` for an ideal store, the pack's first limit for a pack
    /// (None where the mission cannot be flown).
    pub limit: Option<String>,
    /// The drawn energy of the main mission and of the reserve, J.
    pub main_energy: f64,
    pub reserve_energy: f64,
    /// Whether the mission flies with its reserve at this payload, every limit kept.
    pub feasible: bool,
    /// Why not, if it does not.
    pub reason: String,
}

/// The payloads of an `n`-point diagram from `max` down to none, kg.
pub fn payloads(max: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n).map(|i| max * (n - 1 - i) as f64 / (n - 1) as f64).collect()
}

/// The ground range of a main mission flown as far as its battery allows, m: its cruise
/// (`cruise`) and the ground its other segments cover.
pub fn ground_range(main: &MissionResult, cruise: f64) -> f64 {
    cruise + super::evaluate::noncruise_distance(&main.segments)
}

/// The diagram of `aircraft` at operating empty mass `empty` (kg) with payloads from `max_payload`
/// (kg, the greatest take-off mass less `empty`) down to none in `n` points, each flown through
/// the main mission and reserve of `params` (a range mission: no route distance) with `landing`.
pub fn diagram(
    aircraft: &Aircraft,
    params: &MissionParams,
    landing: Landing,
    settings: Settings,
    empty: f64,
    max_payload: f64,
    n: usize,
) -> Vec<Point> {
    payloads(max_payload, n)
        .into_iter()
        .enumerate()
        .map(|(i, payload)| {
            let mut a = aircraft.clone();
            a.mass = empty + payload;
            let (main, reserve) = evaluate(&a, params, landing, settings);
            point(&main, &reserve, payload, a.mass, i == 0)
        })
        .collect()
}

/// A point from the missions flown at its mass.
fn point(main: &MissionResult, reserve: &MissionResult, payload: f64, mass: f64, at_mass_limit: bool) -> Point {
    let cruise = if main.pack.is_some() { main.battery_range } else { main.range_with_reserve };
    let failed = [("main mission", main), ("reserve", reserve)].into_iter().find(|m| m.1.status == Status::Failed);
    let cruise = cruise.filter(|c| c.is_finite() && *c >= 0.0 && failed.is_none());
    let limit = cruise.map(|_| main.binding.as_ref().map_or("energy".to_string(), |b| b.names.clone()));
    let reason = match failed {
        Some((name, m)) => format!("the {name} fails: {}", m.reason),
        None if cruise.is_none() => "the reserve alone takes more than the battery holds".to_string(),
        None => String::new(),
    };
    Point {
        payload,
        mass,
        at_mass_limit,
        range: cruise.map(|c| ground_range(main, c)),
        cruise_range: cruise,
        limit,
        main_energy: main.total_energy,
        reserve_energy: reserve.total_energy,
        feasible: cruise.is_some(),
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An 11-point diagram steps the payload by a tenth of the greatest, from it to none.
    #[test]
    fn payloads_step_evenly_from_the_greatest_to_none() {
        let p = payloads(500.0, 11);
        assert_eq!(p.len(), 11);
        assert_eq!(p[0], 500.0);
        assert_eq!(p[10], 0.0);
        assert!((p[3] - 350.0).abs() < 1e-12);
        // Fewer than two points would be no diagram: two at least.
        assert_eq!(payloads(500.0, 1), vec![500.0, 0.0]);
    }
}
