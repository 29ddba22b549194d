//! `cargo bench`: the pipeline's costs, stage by stage (criterion). `shipevac bench`
//! prints the same headline figures without criterion's statistics.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use shipevac::benchmarks;
use shipevac::ship::builtin;

fn crowd_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("crowd_step");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for n in [250usize, 1000, 4000] {
        let sc = benchmarks::room(n, 5.0);
        let ship = match &sc.ship {
            shipevac::scenario::ShipRef::Inline(s) => (**s).clone(),
            _ => unreachable!("inline ship"),
        };
        let world = sc.world(ship).expect("valid scenario");
        // Throughput in agent-steps: the people walking at each step, counted by a run.
        let steps = world.run_with(1, false).agent_steps;
        g.throughput(Throughput::Elements(steps));
        g.bench_with_input(BenchmarkId::new("room", n), &world, |b, w| {
            b.iter(|| black_box(w.run_with(1, false)))
        });
    }
    let ship = builtin::get("costa-allegra").expect("built-in ship");
    let world = benchmarks::builtin_ship(1000, 5.0)
        .world(ship)
        .expect("valid scenario");
    g.throughput(Throughput::Elements(world.run_with(1, false).agent_steps));
    g.bench_with_input(BenchmarkId::new("built-in ship", 1000), &world, |b, w| {
        b.iter(|| black_box(w.run_with(1, false)))
    });
    g.finish();
}

fn motion_hour(c: &mut Criterion) {
    let sea = shipevac::sea::SeaSpec::from_points(7).expect("table row");
    let hull = shipevac::sea::Hull::default();
    let mut g = c.benchmark_group("motion");
    g.sample_size(10);
    g.bench_function("1 h, dt 0.05 s, sea state 7, 15 kn, 30°", |b| {
        b.iter(|| {
            shipevac::sea::simulate(
                &hull,
                &sea,
                15.0 * shipevac::sea::KNOT_M_S,
                30f64.to_radians(),
                3600.0,
                0.05,
                1,
            )
            .expect("motion")
        })
    });
    g.finish();
}

fn route_graph(c: &mut Criterion) {
    let ship = builtin::get("costa-allegra").expect("built-in ship");
    let sc = benchmarks::builtin_ship(1, 1.0);
    let mut g = c.benchmark_group("route_graph");
    g.sample_size(10);
    // Building the world is the deck maps, the quadtree, the route graph and its fields.
    g.bench_function("built-in ship", |b| {
        b.iter(|| sc.world(ship.clone()).expect("valid"))
    });
    g.finish();
}

fn seed_replication(c: &mut Criterion) {
    let ship = builtin::get("costa-allegra").expect("built-in ship");
    let sc = benchmarks::seed_scenario();
    let world = sc.world(ship).expect("valid");
    let mut g = c.benchmark_group("replication");
    g.sample_size(10).measurement_time(Duration::from_secs(60));
    g.bench_function("seed scenario, 500 people, sea state 7, 15 kn, 30°", |b| {
        b.iter(|| black_box(world.run_with(1, false)))
    });
    g.finish();
}

criterion_group!(
    benches,
    crowd_step,
    motion_hour,
    route_graph,
    seed_replication
);
criterion_main!(benches);
