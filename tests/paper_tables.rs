//! The paper's tables reproduced from the shipped catalog and the fleet pipeline.
//!
//! Reading of the paper used throughout (docs/model.md, "The model, and the readings of the paper"):
//! - rotor power is Eqs. 1-7 with motion power along the thrust axis;
//! - Table 10's "power to hover" is rotor power with no efficiency (Eqs. 3-6 give it to 0.2 %);
//! - energy and Eq. 36's cruise power are drawn power, rotor power / propulsive efficiency 0.85
//!   (power_basis = "propulsive"): Eq. 36 with Table 10's cruise powers and Table 11's shares
//!   gives Table 11's ranges, so Table 10's cruise column is on the energy basis;
//! - Alia-250-like with Table 9's two rotor diameters swapped (4 x 3.9 m lift, 2.15 m pusher).

use evtol_mission::study::mission::Outcome;
use std::path::Path;
use std::sync::OnceLock;

/// A summary row in display units, as the outputs hold it.
struct SummaryRow {
    aircraft: String,
    mission: Option<&'static str>,
    landing: Option<&'static str>,
    hover_power_kw: Option<f64>,
    hover_rotor_power_kw: Option<f64>,
    cruise_power_kw: Option<f64>,
    total_energy_kwh: Option<f64>,
    noncruise_energy_kwh: Option<f64>,
    cruise_energy_share: Option<f64>,
    range_km: Option<f64>,
    range_with_reserve_km: Option<f64>,
    status: &'static str,
    reason: String,
    /// Time in the vortex-ring band in the transition descent, s.
    descent_vortex_ring_s: f64,
}

fn fleet() -> &'static [SummaryRow] {
    static ROWS: OnceLock<Vec<SummaryRow>> = OnceLock::new();
    ROWS.get_or_init(|| {
        let (plan, _) = evtol_mission::study::load(Path::new("pipelines/fleet.toml")).expect("fleet pipeline loads");
        let cases: Vec<_> = plan.cases.iter().collect();
        let mut rows = Vec::new();
        plan.run(
            &cases,
            |c| evtol_mission::study::mission::evaluate_case(&plan, c),
            |_| (),
            |chunk, ()| {
                for r in chunk {
                    let Outcome::Flown { results, .. } = r.outcome else { panic!("{} did not load", r.aircraft_id) };
                    for m in results {
                        rows.push(SummaryRow {
                            aircraft: r.aircraft_id.clone(),
                            mission: Some(m.mission.name()),
                            landing: Some(m.landing.name()),
                            hover_power_kw: Some(m.drawn(m.hover_rotor_power) / 1e3),
                            hover_rotor_power_kw: Some(m.hover_rotor_power / 1e3),
                            cruise_power_kw: Some(m.drawn(m.cruise_rotor_power) / 1e3),
                            total_energy_kwh: Some(m.total_energy / 3.6e6),
                            noncruise_energy_kwh: Some(m.noncruise_energy / 3.6e6),
                            cruise_energy_share: Some(m.cruise_energy() / m.total_energy),
                            range_km: Some(m.range / 1e3),
                            range_with_reserve_km: m.range_with_reserve.map(|v| v / 1e3),
                            status: m.status.name(),
                            reason: m.reason.clone(),
                            descent_vortex_ring_s: m
                                .segment(evtol_mission::vocab::SegmentKind::TransitionDescent)
                                .map_or(0.0, |s| s.vortex_ring_time),
                        });
                    }
                }
                Ok::<(), ()>(())
            },
        )
        .unwrap();
        rows
    })
}

fn row(aircraft: &str, mission: &str, landing: &str) -> &'static SummaryRow {
    fleet()
        .iter()
        .find(|r| r.aircraft == aircraft && r.mission == Some(mission) && r.landing == Some(landing))
        .unwrap_or_else(|| panic!("no row {aircraft} {mission} {landing}"))
}

fn within(got: f64, paper: f64, tol: f64, what: &str) {
    let err = got / paper - 1.0;
    assert!(err.abs() <= tol, "{what}: {got:.1} vs paper {paper:.1} ({:+.1} %)", 100.0 * err);
}

const A: (&str, &str) = ("alia-250-like", "non_vertical");
const B: (&str, &str) = ("s4-like", "vertical");
const C: (&str, &str) = ("vx4-like", "vertical");

#[test]
fn table_10_hover_power_within_3_percent() {
    // Paper Table 10: 644.7, 409.7, 576.1 kW.
    for ((id, landing), paper) in [(A, 644.7), (B, 409.7), (C, 576.1)] {
        let r = row(id, "main", landing);
        within(r.hover_rotor_power_kw.unwrap(), paper, 0.03, &format!("{id} hover"));
    }
}

#[test]
fn table_10_cruise_power_within_10_percent() {
    // Paper Table 10: 239.8, 196.1, 284.2 kW; drawn power (rotor power / 0.85).
    for ((id, landing), paper) in [(A, 239.8), (B, 196.1), (C, 284.2)] {
        let r = row(id, "main", landing);
        within(r.cruise_power_kw.unwrap(), paper, 0.10, &format!("{id} cruise"));
    }
}

#[test]
fn table_10_cruise_ordering_c_over_a_over_b() {
    // Paper Sec. 3.3: "eVTOL (C) requires the most power, followed by eVTOL (A) and eVTOL (B)".
    let p = |(id, l): (&str, &str)| row(id, "main", l).cruise_power_kw.unwrap();
    assert!(p(C) > p(A) && p(A) > p(B), "C {} A {} B {}", p(C), p(A), p(B));
}

#[test]
fn table_11_range_of_a_within_10_percent_and_order_a_c_b() {
    // Paper Table 11: A 184.3 km > C 139.9 km > B 124.2 km.
    let range = |(id, l): (&str, &str)| row(id, "main", l).range_km.unwrap();
    within(range(A), 184.3, 0.10, "A range");
    assert!(range(A) > range(C) && range(C) > range(B), "A {} C {} B {}", range(A), range(C), range(B));
}

#[test]
fn table_11_ranges_of_b_and_c_follow_their_own_non_cruise_energy() {
    // Where the paper cannot be matched (B +25 %, C +15 %), assert what the physics gives.
    // Every aircraft flies the same Table 1 timeline, so non-cruise energy scales with hover
    // power: the hours of hover-power-equivalent it takes agree within 25 % across A, B, C here.
    // Table 11 and Table 10 together imply 0.081 h (A), 0.148 h (B), 0.122 h (C): B spends more
    // non-cruise energy than A (60.5 vs 52.0 kWh) on 64 % of A's hover power, which no reading
    // of the shared mission reproduces. See docs/model.md, "Where the paper differs".
    let hours = |(id, l): (&str, &str)| {
        let r = row(id, "main", l);
        r.noncruise_energy_kwh.unwrap() / r.hover_power_kw.unwrap()
    };
    let h = [hours(A), hours(B), hours(C)];
    let (lo, hi) = (h.iter().cloned().fold(f64::MAX, f64::min), h.iter().cloned().fold(0.0, f64::max));
    assert!(hi / lo < 1.25, "hover-equivalent hours {h:?}");
    // And each range is Eq. 36 on its own energies: (E - E_nc) / P_cruise x 70 m/s.
    for (id, l) in [A, B, C] {
        let r = row(id, "main", l);
        let eq36 =
            (r.total_energy_kwh.unwrap() - r.noncruise_energy_kwh.unwrap()) / r.cruise_power_kw.unwrap() * 70.0 * 3.6;
        assert!((r.range_km.unwrap() - eq36).abs() < 1e-9 * eq36, "{id}: {} vs {eq36}", r.range_km.unwrap());
    }
}

#[test]
fn table_6_vertical_landing_goes_further_both_within_10_percent() {
    // Paper Table 6: 150.4 km vertical, 143.2 km non-vertical, 230 kWh, 70 m/s.
    let v = row("generic-tilt", "main", "vertical");
    let nv = row("generic-tilt", "main", "non_vertical");
    within(v.range_km.unwrap(), 150.4, 0.10, "vertical landing range");
    within(nv.range_km.unwrap(), 143.2, 0.10, "non-vertical landing range");
    assert!(v.range_km > nv.range_km);
    // Table 6's shares: cruise 68.7 % (vertical) vs 65.4 %: the vertical landing keeps more.
    assert!(v.cruise_energy_share > nv.cruise_energy_share);
    // The main mission spends all of the available energy (Eq. 36 flies the rest as cruise).
    assert!((v.total_energy_kwh.unwrap() - 230.0).abs() < 1e-9);
}

#[test]
fn reserve_is_ten_percent_of_the_main_range_kept() {
    // Sec. 2.1: the reserve covers 10 % of the main range, at 152.4 m (Table 1).
    for r in fleet().iter().filter(|r| r.mission == Some("main")) {
        let reserve = row(&r.aircraft, "reserve", r.landing.unwrap());
        let kept = r.range_with_reserve_km.unwrap();
        assert!((reserve.range_km.unwrap() - 0.1 * kept).abs() < 1e-9 * kept);
        assert!(kept < r.range_km.unwrap(), "keeping a reserve shortens the range");
    }
}

#[test]
fn every_paper_case_trims() {
    // No step of the shipped fleet is left unbalanced or over a rotor's limit.
    for r in fleet() {
        assert_ne!(r.status, "failed", "{} {:?} {:?}: {}", r.aircraft, r.mission, r.landing, r.reason);
    }
}

#[test]
fn a_level_cruise_incidence_cruises_at_zero_pitch() {
    // Alia-250-like and S4-like ship `incidence_deg = "level_cruise"`: at 70 m/s, 457.2 m and
    // 1.225 kg/m^3 the wing alone lifts the weight at zero pitch, so the pusher's (or the tilt
    // rotors') thrust is horizontal. A hand check of A: W / (q S) = 31,136 N / (3001 Pa x 19.8 m^2)
    // = 0.524, the DU 96-W-180 cl at 1.81 deg.
    let (plan, _) = evtol_mission::study::load(Path::new("pipelines/fleet.toml")).unwrap();
    for (id, incidence) in [("alia-250-like", 1.811), ("s4-like", 2.586)] {
        let case = plan.cases.iter().find(|c| plan.aircraft[c.aircraft].id == id).unwrap();
        let r = evtol_mission::study::mission::evaluate_case(&plan, case);
        let Outcome::Flown { aircraft, results } = r.outcome else { panic!("{id}") };
        assert!(
            (aircraft.wing.incidence.to_degrees() - incidence).abs() < 5e-3,
            "{id}: {}",
            aircraft.wing.incidence.to_degrees()
        );
        let cruise = results[0].segments.iter().find(|s| s.kind.name() == "cruise").unwrap();
        assert!(
            cruise.trace.pitch[0].to_degrees().abs() < 0.01,
            "{id}: cruise pitch {}",
            cruise.trace.pitch[0].to_degrees()
        );
        assert!(results.iter().all(|m| m.status.name() == "ok"), "{id}: every step trims");
    }
}

#[test]
fn table_11_and_6_energy_shares_differ_in_the_documented_direction() {
    // No cruise share is reproduced within 3 points (docs/model.md, "The paper's tables, reproduced"): A's lies
    // below the paper's, every other one above. If a change brings one within 3 points, or turns
    // a direction, this fails, and the account in docs/model.md has to be rewritten with it.
    for (aircraft, landing, paper, above) in [
        ("alia-250-like", "non_vertical", 0.774, false),
        ("s4-like", "vertical", 0.622, true),
        ("vx4-like", "vertical", 0.696, true),
        ("generic-tilt", "vertical", 0.687, true),
        ("generic-tilt", "non_vertical", 0.654, true),
    ] {
        let share = row(aircraft, "main", landing).cruise_energy_share.unwrap();
        let diff = share - paper;
        assert!(diff.abs() > 0.03, "{aircraft} {landing}: {share:.3} is within 3 points of {paper}");
        assert_eq!(diff > 0.0, above, "{aircraft} {landing}: {share:.3} against the paper's {paper}");
    }
}

#[test]
fn time_in_the_vortex_ring_band_through_the_main_descents() {
    // docs/model.md: A's reversed pusher brakes its 300 s non-vertical descent in the band for
    // 939 steps of 0.1 s (191.6-285.4 s into it); the vertical landings enter it from about
    // 120 s, when Eq. 27's descent steepens over rotors carrying the weight.
    for (aircraft, landing, seconds) in [
        ("alia-250-like", "non_vertical", 93.9),
        ("s4-like", "vertical", 21.2),
        ("vx4-like", "vertical", 23.9),
        ("generic-tilt", "vertical", 24.1),
    ] {
        let t = row(aircraft, "main", landing).descent_vortex_ring_s;
        assert!((t - seconds).abs() < 0.05, "{aircraft}: {t} s in the band, docs/model.md says {seconds}");
    }
}
