//! Property: whatever numbers an aircraft file holds, loading and flying it never panics, and
//! every mission either fails with a reason or reports finite numbers only. Values are drawn
//! log-uniformly over many decades around the shipped aircraft (and past the load bounds),
//! for each landing. With these spreads about half the draws load and fly (131 of 256 when
//! counted), the rest are refused by a load bound, naming it.

use evtol_mission::catalog;
use evtol_mission::mission::evaluate::{evaluate, first_non_finite, Settings, Status};
use evtol_mission::mission::plan::MissionParams;
use evtol_mission::pipeline::variants::{set_aircraft, Param};
use evtol_mission::vocab::Landing;
use proptest::prelude::*;
use std::path::Path;

/// A value `base * 10^e` with e in [-span, span], sign flipped sometimes: most draws load,
/// some pass a load bound (and must be refused with a reason).
fn around(base: f64, span: f64) -> impl Strategy<Value = f64> {
    (-span..span, prop::bool::weighted(0.01)).prop_map(move |(e, neg)| {
        let v = base * 10f64.powf(e);
        if neg {
            -v
        } else {
            v
        }
    })
}

fn aircraft_values() -> impl Strategy<Value = Vec<(&'static str, f64)>> {
    (
        (around(2177.0, 1.5), around(160.0, 2.0), 0.05..1.02f64, 0.05..1.02f64),
        (around(10.5, 0.5), around(11.6, 0.5), -22.0..22.0f64, around(0.022, 1.5)),
        ((1u32..70).prop_map(f64::from), around(3.1, 0.7), around(182.88, 0.25), around(0.012, 1.0)),
        (0.95..2.5f64, -105.0..105.0f64, around(20000.0, 1.5), (1u32..22).prop_map(f64::from)),
    )
        .prop_map(|((m, e, ep, ee), (span, area, inc, cdf), (count, d, tip, cd0), (kappa, x, tmax, blades))| {
            vec![
                ("mass_kg", m),
                ("battery_energy_kwh", e),
                ("propulsive_efficiency", ep),
                ("electrical_efficiency", ee),
                ("wing.span_m", span),
                ("wing.area_m2", area),
                ("wing.incidence_deg", inc),
                ("wing.cd_fuselage", cdf),
                ("rotors.wing_tilt.count", count.round()),
                ("rotors.*.diameter_m", d),
                ("rotors.*.tip_speed_mps", tip),
                ("rotors.*.cd0", cd0),
                ("rotors.*.kappa", kappa),
                ("rotors.wing_tilt.x_m", x),
                ("rotors.*.max_thrust_n", tmax),
                ("rotors.*.blades", blades.round()),
            ]
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn any_aircraft_fails_with_a_reason_or_reports_finite_numbers(values in aircraft_values()) {
        let file = Path::new("catalog/s4-like.toml");
        let mut table = catalog::load_table(file).unwrap();
        for (path, v) in &values {
            set_aircraft(&mut table, path, &Param::Num(*v)).unwrap();
        }
        let aircraft = match catalog::from_table(file, table) {
            Ok(a) => a,
            Err(e) => {
                prop_assert!(!e.field.is_empty() && !e.reason.is_empty(), "{e}");
                return Ok(());
            }
        };
        // A coarse step keeps the property fast; the physics per step is the same.
        let params = MissionParams { dt_s: 0.5, ..MissionParams::default() };
        for landing in [Landing::Vertical, Landing::NonVertical] {
            let (main, reserve) = evaluate(&aircraft, &params, landing, Settings { keep_traces: true, ..Settings::default() });
            for r in [&main, &reserve] {
                if r.status == Status::Failed {
                    prop_assert!(!r.reason.is_empty(), "failed without a reason: {values:?}");
                } else {
                    prop_assert_eq!(first_non_finite(r), None, "{:?} with {:?}", r.status, values);
                    prop_assert!(r.range >= 0.0 && r.total_energy >= 0.0, "{values:?}");
                }
            }
        }
    }
}
