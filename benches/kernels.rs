//! The hot kernels of the GA workloads, one by one, so that a regression in any of them shows:
//! the Rastrigin sum (30 and 1 000 dimensions), bounded SBX and Gaussian mutation on the
//! Rastrigin-30 vectors, one-point crossover and bit-flip mutation on the OneMax-100 strings,
//! the OneMax count, and 199 tournaments of 3 from 200 scores.
//!
//! Every kernel runs with the shipped workloads' settings and from a fixed seed; the inputs are
//! restored (copied back) before each call, so every iteration does the same work.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;

use animat_arenas::{Arena, OneMax, Rastrigin, rastrigin_sum};
use animat_genomes::{
    BernoulliSkip, BitFlip, BitString, Bounds, Crossover, Gaussian, Objective, OnePoint,
    RealVector, SbxBounded, Selection, Tournament,
};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

fn box512() -> Bounds {
    Bounds::new(Rastrigin::BOX.0, Rastrigin::BOX.1).unwrap()
}

fn rastrigin(c: &mut Criterion) {
    let mut g = c.benchmark_group("rastrigin");
    for dims in [30usize, 1_000] {
        let x = RealVector::random(dims, box512(), &mut rng(1)).values;
        g.throughput(Throughput::Elements(dims as u64));
        g.bench_function(format!("sum {dims}"), |b| {
            b.iter(|| black_box(rastrigin_sum(black_box(&x))))
        });
    }
    let arena = Rastrigin::new(30);
    let x = RealVector::random(30, box512(), &mut rng(2)).values;
    let mut r = rng(3);
    g.throughput(Throughput::Elements(1));
    g.bench_function("evaluate 30", |b| {
        b.iter(|| black_box(arena.evaluate(black_box(&x[..]), &mut r).unwrap()))
    });
    g.finish();
}

fn real_operators(c: &mut Criterion) {
    let mut g = c.benchmark_group("real");
    g.throughput(Throughput::Elements(1));
    let bounds = box512();
    // The shipped Rastrigin-30 operators: SBX eta 20, each gene with p = 0.5; N(0, 0.1^2) with
    // p = 1/30, clipped.
    let sbx = SbxBounded::new(20.0, bounds)
        .unwrap()
        .with_gene_rate(0.5)
        .unwrap();
    let a0 = RealVector::random(30, bounds, &mut rng(4));
    let b0 = RealVector::random(30, bounds, &mut rng(5));
    let (mut a, mut b) = (a0.clone(), b0.clone());
    let mut r = rng(6);
    g.bench_function("sbx pair 30", |bn| {
        bn.iter(|| {
            a.clone_from(&a0);
            b.clone_from(&b0);
            sbx.crossover(&mut a, &mut b, &mut r);
            black_box((&a, &b));
        })
    });
    let gauss = Gaussian::new(0.1, 1.0 / 30.0, Some(bounds)).unwrap();
    let skip = BernoulliSkip::tabled(gauss.rate);
    let mut r = rng(7);
    g.bench_function("gaussian 30", |bn| {
        bn.iter(|| {
            a.clone_from(&a0);
            gauss.mutate_with(&skip, &mut a, &mut r);
            black_box(&a);
        })
    });
    g.finish();
}

fn bit_operators(c: &mut Criterion) {
    let mut g = c.benchmark_group("bits");
    g.throughput(Throughput::Elements(1));
    let a0 = BitString::random(100, &mut rng(8));
    let b0 = BitString::random(100, &mut rng(9));
    let (mut a, mut b) = (a0.clone(), b0.clone());
    let mut r = rng(10);
    g.bench_function("one-point pair 100", |bn| {
        bn.iter(|| {
            a.clone_from(&a0);
            b.clone_from(&b0);
            OnePoint.crossover(&mut a, &mut b, &mut r);
            black_box((&a, &b));
        })
    });
    let flip = BitFlip::new(0.01);
    let skip = BernoulliSkip::tabled(flip.rate);
    let mut r = rng(11);
    g.bench_function("bit-flip 100", |bn| {
        bn.iter(|| {
            a.clone_from(&a0);
            flip.mutate_with(&skip, &mut a, &mut r);
            black_box(&a);
        })
    });
    let arena = OneMax::new(100);
    let mut r = rng(12);
    g.bench_function("onemax 100", |bn| {
        bn.iter(|| black_box(arena.evaluate(black_box(a0.words()), &mut r).unwrap()))
    });
    g.finish();
}

fn selection(c: &mut Criterion) {
    let mut g = c.benchmark_group("selection");
    let mut r = rng(13);
    let scores: Vec<f64> = (0..200).map(|_| r.random::<f64>()).collect();
    let mut out = Vec::with_capacity(199);
    g.throughput(Throughput::Elements(199));
    g.bench_function("tournament 3, 199 of 200", |bn| {
        bn.iter(|| {
            out.clear();
            Tournament { size: 3 }.select(&scores, Objective::Minimize, 199, &mut r, &mut out);
            black_box(&out);
        })
    });
    g.finish();
}

criterion_group!(benches, rastrigin, real_operators, bit_operators, selection);
criterion_main!(benches);
