//! Bare physics step rate of the world, in process: 1 and 22 Nao (type 0), idle (all joints
//! commanded to 0) and moving (a sine velocity on every joint). Criterion's throughput line is
//! in steps (cycles of 0.02 s) per second.
//!
//! `SPARK_PROFILE=N[,STEPS]` skips criterion and runs STEPS (default 100) moving steps of N
//! robots after 50 warm-up steps, in [`measured_steps`], for
//! `valgrind --tool=callgrind --toggle-collect='*measured_steps*'` (instruction counts per step
//! are reproducible on a loaded machine, wall-clock rates are not).

use criterion::{Criterion, Throughput, criterion_group};
use spark_server::world::{RobotId, World, WorldConfig};

fn setup(n: usize) -> (World, Vec<RobotId>, Vec<String>) {
    let model = spark_rsg::load_robot(&spark_rsg::SearchPath::new(), spark_rsg::NAO, &[])
        .expect("nao model");
    let effectors = model
        .joints
        .iter()
        .filter_map(|j| j.effector.clone())
        .collect();
    // SPARK_BENCH_SUBSTEPS overrides the steps per cycle for experiments.
    let defaults = WorldConfig::default();
    let substeps = std::env::var("SPARK_BENCH_SUBSTEPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(defaults.substeps);
    let mut world = World::new(WorldConfig {
        substeps,
        ..defaults
    });
    let ids = (0..n)
        .map(|i| {
            let (x, y) = ((i % 6) as f64 - 2.5, (i / 6) as f64 - 2.0);
            world.spawn_robot(&model, x, y, 0.0).expect("spawn")
        })
        .collect();
    (world, ids, effectors)
}

/// One cycle's commands: a sine velocity on every joint of every robot.
fn drive(world: &mut World, ids: &[RobotId], effectors: &[String], cycle: u64) {
    let t = cycle as f64 * 0.02;
    for &id in ids {
        for (k, e) in effectors.iter().enumerate() {
            let v = (t * 3.0 + k as f64).sin();
            let _ = world.set_hinge_velocity(id, e, v);
        }
    }
}

/// The profiled loop (kept out of line so callgrind can toggle on it). Returns the active-set
/// rounds the steps took: a change that alters rounding changes how the robots fall, and
/// with it the rounds, so instructions compare per round.
#[inline(never)]
fn measured_steps(
    world: &mut World,
    ids: &[RobotId],
    effectors: &[String],
    from: u64,
    n: u64,
) -> usize {
    let mut rounds = 0;
    for cycle in from..from + n {
        drive(world, ids, effectors, cycle);
        world.step();
        rounds += world.step_stats().rounds;
    }
    rounds
}

fn profile(spec: &str) {
    let mut it = spec.split(',').map(|x| x.trim().parse::<u64>().ok());
    let n = it.next().flatten().unwrap_or(1) as usize;
    let steps = it.next().flatten().unwrap_or(100);
    let (mut world, ids, effectors) = setup(n);
    for cycle in 0..50 {
        drive(&mut world, &ids, &effectors, cycle);
        world.step();
    }
    let t0 = std::time::Instant::now();
    let rounds = measured_steps(&mut world, &ids, &effectors, 50, steps);
    let secs = t0.elapsed().as_secs_f64();
    eprintln!(
        "{n} robots: {steps} moving steps in {secs:.3} s ({:.0} steps/s), {:.2} solver rounds per robot step",
        steps as f64 / secs,
        rounds as f64 / (steps as f64 * n as f64)
    );
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("world_step");
    g.throughput(Throughput::Elements(1));
    g.sample_size(20);
    g.measurement_time(std::time::Duration::from_secs(6));
    let counts: Vec<usize> = match std::env::var("SPARK_BENCH_ROBOTS") {
        Ok(v) => v.split(',').filter_map(|x| x.parse().ok()).collect(),
        Err(_) => vec![1, 22],
    };
    for n in counts {
        for moving in [false, true] {
            let name = format!("{n}_robots_{}", if moving { "moving" } else { "idle" });
            let (mut world, ids, effectors) = setup(n);
            let mut cycle = 0u64;
            g.bench_function(name, |b| {
                b.iter(|| {
                    if moving {
                        drive(&mut world, &ids, &effectors, cycle);
                    }
                    world.step();
                    cycle += 1;
                    // Keep the robots from wandering off for the whole run: re-seat now and then.
                    if cycle % 500 == 0 {
                        for &id in &ids {
                            let p = world.torso_pose(id).translation.vector;
                            world.place_standing(id, p.x, p.y, 0.0);
                        }
                    }
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);

fn main() {
    if let Ok(spec) = std::env::var("SPARK_PROFILE") {
        profile(&spec);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
