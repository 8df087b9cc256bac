//! Learner steps per second of the 27-rule fuzzy Q-learner in the obstacle course.
//!
//! `act+learn` times the learner alone on a recorded stream of observations and rewards (the
//! robot's own trial); `trial` times whole 600-step trials, the course's simulation included.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;

use animat::driver::experiment::Experiment;
use animat::learn::Learner;
use animat::system::obstacle::OBSTACLE_FQL;
use animat::system::obstacle::ObstacleFql;
use animat_arenas::Environment;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn fql(c: &mut Criterion) {
    let run = Experiment::parse(OBSTACLE_FQL, "obstacle-fql")
        .unwrap()
        .build::<ObstacleFql>()
        .unwrap();
    let fql = run.learner();
    let mut rng = animat::rng::master(3);
    let mut state = fql.init(&mut rng).unwrap();
    // Record one trial's observations and rewards.
    let mut env = run.environment().clone();
    let mut obs = vec![0.0; 3];
    let mut next = vec![0.0; 3];
    let mut act = [0.0];
    let mut stream = Vec::new();
    env.reset(&mut rng, &mut obs);
    fql.begin_trial(&mut state, 1);
    for _ in 0..600 {
        fql.act(&mut state, 1, &obs, &mut rng, &mut act);
        let s = env.step(&act, &mut rng, &mut next).unwrap();
        fql.learn(&mut state, &s, &next, &mut rng);
        stream.push((obs.clone(), s, next.clone()));
        std::mem::swap(&mut obs, &mut next);
    }
    let mut g = c.benchmark_group("fql-27-rules");
    g.throughput(Throughput::Elements(stream.len() as u64));
    g.bench_function(BenchmarkId::from_parameter("act+learn"), |b| {
        b.iter(|| {
            for (x, s, y) in &stream {
                fql.act(&mut state, 5, x, &mut rng, &mut act);
                fql.learn(&mut state, s, y, &mut rng);
            }
            black_box(act[0])
        })
    });
    let mut seed = 0;
    g.bench_function(BenchmarkId::from_parameter("trial"), |b| {
        b.iter(|| {
            seed += 1;
            black_box(run.trial(&mut state, 5, seed).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, fql);
criterion_main!(benches);
