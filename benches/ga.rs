//! Generations per second of the baselines' GA workloads, and the cost of one checkpoint.
//!
//! One iteration is one generation (`Evolver::step`) of the shipped experiment, from a
//! population already evolved for a few generations, at the default thread count.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;

use animat::driver::experiment::Experiment;
use animat::evolve::Evolver;
use animat::prelude::*;
use animat::system::benchmarks::{ONEMAX_100, ONEMAX_1000, OneMaxGa};
use animat::system::real::{RASTRIGIN_200, RastriginSystem};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn step_bench<E: Evolver>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: &str,
    ga: E,
) {
    let mut exec = Executor::new(ga).terminate(Termination {
        generations: Some(5),
        target: None,
    });
    let mut state = exec.run(exec.init(7, "").unwrap()).unwrap();
    let ga = exec.evolver();
    let mut generation = state.generation;
    c.bench_function(BenchmarkId::from_parameter(id), |b| {
        b.iter(|| {
            generation += 1;
            black_box(
                ga.step(&mut state.evolver, generation, &mut state.rng)
                    .unwrap(),
            );
        })
    });
}

fn generations(c: &mut Criterion) {
    let mut g = c.benchmark_group("generation");
    g.throughput(Throughput::Elements(1));
    for (id, text) in [
        ("onemax-100", ONEMAX_100),
        ("onemax-1000", ONEMAX_1000),
        ("rastrigin-200", RASTRIGIN_200),
    ] {
        let exp = Experiment::parse(text, id).unwrap();
        if let Ok(ga) = exp.build::<OneMaxGa>() {
            step_bench(&mut g, id, ga);
        } else {
            step_bench(&mut g, id, exp.build::<RastriginSystem>().unwrap());
        }
    }
    g.finish();
}

fn checkpoint(c: &mut Criterion) {
    let ga = Experiment::parse(ONEMAX_1000, "onemax-1000")
        .unwrap()
        .build::<OneMaxGa>()
        .unwrap();
    let mut exec = Executor::new(ga).terminate(Termination {
        generations: Some(200),
        target: None,
    });
    let state = exec.run(exec.init(7, "").unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let exec = exec.checkpoint(Checkpointing {
        dir: dir.path().to_owned(),
        kind: "onemax".into(),
        policy: CheckpointPolicy {
            keep: 2,
            ..CheckpointPolicy::default()
        },
    });
    let mut g = c.benchmark_group("checkpoint");
    g.bench_function("onemax-1000 write+fsync (generation 200)", |b| {
        b.iter(|| black_box(exec.write_checkpoint(&state).unwrap()))
    });
    g.bench_function("onemax-1000 encode only", |b| {
        b.iter(|| black_box(animat::checkpoint::encode(&state)))
    });
    g.finish();
}

criterion_group!(benches, generations, checkpoint);
criterion_main!(benches);
