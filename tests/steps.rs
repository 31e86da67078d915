//! Steps sized by accuracy (`[mission] tolerance`, `fly::fly_segment_to_tolerance`): energies
//! against a fine fixed-step reference, and a limit that a coarse fixed step misses.

use evtol_mission::catalog;
use evtol_mission::mission::fly::{flag, fly_segment, Keep, Stepping};
use evtol_mission::mission::plan::MissionParams;
use evtol_mission::mission::quadrature::Tolerance;
use evtol_mission::physics::atmosphere::Atmosphere;
use evtol_mission::vocab::{Landing, Mission, SegmentKind};
use std::path::Path;

const TOL: Tolerance = Tolerance { relative: 1e-5, max_dt: 10.0, resolution: 0.05, fixed_dt: 1e-3 };

#[test]
fn every_transient_segment_of_the_fleet_meets_its_energy_within_1e_4_of_a_0_01_s_reference() {
    // The reference is the trapezoid at 0.01 s, whose own error is ~100x below the 0.1 s one's
    // (6e-6 at most on fleet-sweep): a bound of 1e-4 checks the tolerance's steps,
    // not the reference's. The estimate the segment reports must cover the error it makes.
    let params = MissionParams::default();
    for id in ["alia-250-like", "s4-like", "vx4-like", "generic-tilt"] {
        let a = catalog::load(Path::new(&format!("catalog/{id}.toml"))).unwrap();
        for (mission, landing) in [
            (Mission::Main, Landing::Vertical),
            (Mission::Main, Landing::NonVertical),
            (Mission::Reserve, Landing::Vertical),
        ] {
            for seg in params.plan(mission, landing).iter().filter(|s| s.kind != SegmentKind::Cruise) {
                let fine = fly_segment(&a, seg, Atmosphere::PAPER, Stepping::Fixed(0.01), Keep::Totals);
                // The shipped sweeps' 1e-4 (pipelines/million.toml) and a tenth of it.
                for relative in [1e-4, 1e-5] {
                    let tol = Tolerance { relative, ..TOL };
                    let adaptive = fly_segment(&a, seg, Atmosphere::PAPER, Stepping::Tolerance(tol), Keep::Totals);
                    let fixed = (seg.duration / 0.1).ceil() as usize + 1;
                    let rel = (adaptive.energy - fine.energy).abs() / fine.energy;
                    let what =
                        format!("{id} {} {} {} at {relative:e}", mission.name(), landing.name(), seg.kind.name());
                    assert!(rel < 1e-4, "{what}: energy {rel:.2e} from the 0.01 s reference");
                    assert!(
                        (adaptive.distance - fine.distance).abs() <= 1e-4 * fine.distance.max(1.0),
                        "{what}: distance"
                    );
                    assert_eq!(adaptive.flags, fine.flags, "{what}: flags");
                    assert!(
                        adaptive.steps < fixed,
                        "{what}: {} steps, more than the 0.1 s grid's {fixed}",
                        adaptive.steps
                    );
                    assert!(
                        (adaptive.energy - fine.energy).abs() <= 10.0 * adaptive.energy_error + 1e-6 * fine.energy,
                        "{what}: error {:.3e} J, estimated {:.3e} J",
                        adaptive.energy - fine.energy,
                        adaptive.energy_error
                    );
                }
            }
        }
    }
}

#[test]
fn a_short_excursion_over_a_thrust_limit_is_caught_where_a_coarse_step_misses_it() {
    // The generic aircraft's transition climb, its rear lift rotors rated just under the peak
    // thrust the 0.01 s reference reaches: only a short stretch around the peak is over the
    // limit. A 5 s fixed step samples past it; the tolerance's steps, refined wherever a rotor
    // comes within 2 % of its limit, must find it, and its first instant within the stated
    // 0.05 s resolution of the reference's.
    let params = MissionParams::default();
    let plan = params.plan(Mission::Main, Landing::Vertical);
    let seg = plan.iter().find(|s| s.kind == SegmentKind::TransitionClimb).unwrap();
    let mut a = catalog::load(Path::new("catalog/generic-tilt.toml")).unwrap();
    let rear = a.groups.iter().position(|g| g.name == "rear_lift").unwrap();
    let fine = fly_segment(&a, seg, Atmosphere::PAPER, Stepping::Fixed(0.01), Keep::Everything);
    let per_rotor: Vec<f64> = fine.trace.groups[rear].thrust.iter().map(|t| t / a.groups[rear].count as f64).collect();
    let peak = per_rotor.iter().cloned().fold(0.0, f64::max);
    a.groups[rear].max_thrust = peak * (1.0 - 2e-5);
    let over = per_rotor.iter().filter(|&&t| t > a.groups[rear].max_thrust).count();
    let fine = fly_segment(&a, seg, Atmosphere::PAPER, Stepping::Fixed(0.01), Keep::Totals);
    assert!(fine.flags & flag::THRUST_LIMIT != 0 && over > 0 && over < 300, "{over} reference steps over the limit");
    let coarse = fly_segment(&a, seg, Atmosphere::PAPER, Stepping::Fixed(5.0), Keep::Totals);
    assert_eq!(
        coarse.flags & flag::THRUST_LIMIT,
        0,
        "the 5 s step should miss a {:.2} s excursion",
        over as f64 * 0.01
    );
    let adaptive = fly_segment(&a, seg, Atmosphere::PAPER, Stepping::Tolerance(TOL), Keep::Totals);
    assert!(adaptive.flags & flag::THRUST_LIMIT != 0, "the tolerance's steps miss the excursion");
    let (t_ref, t) = (fine.first_failure.unwrap(), adaptive.first_failure.unwrap());
    assert!((t - t_ref).abs() <= 0.05 + 0.01, "first over the limit at {t} s, the reference at {t_ref} s");
}

#[test]
fn a_battery_pack_flown_to_a_tolerance_keeps_its_range_and_binding_limit() {
    // The pack's pass (Heun's rule over the instants the tolerance chose) against the same pass
    // over 0.01 s steps, for the three Table 9 aircraft with their P42A packs: the limit that
    // binds must be the same, the range with the pack within 5e-4 (measured: 1.5e-4 at most on
    // pipelines/feasibility.toml), the landing charge within 1e-4 of charge.
    use evtol_mission::mission::evaluate::{evaluate, Settings};
    for id in ["alia-250-like-p42a", "s4-like-p42a", "vx4-like-p42a"] {
        let a = catalog::load(Path::new(&format!("catalog/{id}.toml"))).unwrap();
        let fine = MissionParams { dt_s: 0.01, ..MissionParams::default() };
        let coarse = MissionParams { tolerance: 1e-4, ..MissionParams::default() };
        let (f, _) = evaluate(&a, &fine, Landing::Vertical, Settings::default());
        let (c, _) = evaluate(&a, &coarse, Landing::Vertical, Settings::default());
        let (fr, cr) = (f.battery_range.unwrap(), c.battery_range.unwrap());
        assert!((cr - fr).abs() <= 5e-4 * fr, "{id}: range {cr} m against {fr} m");
        let (fp, cp) = (f.pack.unwrap(), c.pack.unwrap());
        assert!((cp.landing_soc - fp.landing_soc).abs() <= 1e-4, "{id}: landing charge");
        let names = |m: &evtol_mission::mission::evaluate::MissionResult| m.binding.as_ref().map(|b| b.names.clone());
        assert_eq!(names(&c), names(&f), "{id}: binding limit");
    }
}
