//! Benchmarks: the step kernel (trim + wing + rotors per time step, through a whole transition
//! segment) and one whole mission. `cargo bench --bench step`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use evtol_mission::catalog;
use evtol_mission::mission::evaluate::{evaluate, Settings};
use evtol_mission::mission::fly::fly_segment;
use evtol_mission::mission::plan::{Landing, Mission, MissionParams, SegmentKind};
use evtol_mission::physics::atmosphere::Atmosphere;
use std::hint::black_box;
use std::path::Path;

fn steps(c: &mut Criterion) {
    let params = MissionParams::default();
    for id in ["generic-tilt", "alia-250-like"] {
        let a = catalog::load(Path::new(&format!("catalog/{id}.toml"))).unwrap();
        let plan = params.plan(Mission::Main, Landing::Vertical);
        let climb = plan.iter().find(|s| s.kind == SegmentKind::TransitionClimb).unwrap();
        let n = (climb.duration / params.dt_s).round() as u64 + 1;
        let mut g = c.benchmark_group(format!("step/{id}"));
        g.throughput(Throughput::Elements(n));
        g.bench_function("transition_climb", |b| {
            b.iter(|| black_box(fly_segment(&a, climb, Atmosphere::PaperConstant, params.dt_s, false).energy))
        });
        g.bench_function("transition_climb_traced", |b| {
            b.iter_batched(
                || (),
                |_| black_box(fly_segment(&a, climb, Atmosphere::PaperConstant, params.dt_s, true)),
                BatchSize::SmallInput,
            )
        });
        g.finish();
    }
}

fn missions(c: &mut Criterion) {
    let params = MissionParams::default();
    let a = catalog::load(Path::new("catalog/generic-tilt.toml")).unwrap();
    let mut g = c.benchmark_group("mission/generic-tilt");
    for (name, keep_traces) in [("main_and_reserve", false), ("main_and_reserve_traced", true)] {
        let settings = Settings { keep_traces, ..Settings::default() };
        g.bench_function(name, |b| b.iter(|| black_box(evaluate(&a, &params, Landing::Vertical, settings).0.range)));
    }
    g.finish();
}

criterion_group!(benches, steps, missions);
criterion_main!(benches);
