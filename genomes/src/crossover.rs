use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::{BitString, Bounds, GenomeError, RealVector, check_eta, check_probability, exp_log};

/// Recombines two parents in place into two children.
///
/// Whether a pair is crossed at all (DEAP's `cxpb`) is the evolver's decision; an operator always
/// recombines.
pub trait Crossover<G> {
    /// Recombines `a` and `b` in place.
    fn crossover<R: Rng + ?Sized>(&self, a: &mut G, b: &mut G, rng: &mut R);
}

/// One-point crossover: cut `c ~ U{1..L-1}`, swap the tails `[c, L)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnePoint;

/// Two-point crossover: two distinct cuts `c1 < c2` in `1..L`, swap `[c1, c2)` (DEAP's `cxTwoPoint`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwoPoint;

/// Uniform crossover: each position is swapped with probability `swap`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uniform {
    /// Probability that a position is swapped.
    pub swap: f64,
}

impl Uniform {
    /// Uniform crossover with swap probability `swap`.
    pub fn new(swap: f64) -> Result<Self, GenomeError> {
        Ok(Self {
            swap: check_probability("swap", swap)?,
        })
    }
}

fn one_point_cut<R: Rng + ?Sized>(len: usize, rng: &mut R) -> Option<usize> {
    (len >= 2).then(|| rng.random_range(1..len))
}

fn two_point_cuts<R: Rng + ?Sized>(len: usize, rng: &mut R) -> Option<(usize, usize)> {
    if len < 2 {
        return None;
    }
    // DEAP: c1 = randint(1, L), c2 = randint(1, L-1); if c2 >= c1 then c2 += 1 else swap.
    let c1 = rng.random_range(1..=len);
    let mut c2 = rng.random_range(1..len);
    Some(if c2 >= c1 {
        c2 += 1;
        (c1, c2.min(len))
    } else {
        (c2, c1)
    })
}

impl Crossover<BitString> for OnePoint {
    fn crossover<R: Rng + ?Sized>(&self, a: &mut BitString, b: &mut BitString, rng: &mut R) {
        if let Some(c) = one_point_cut(a.len(), rng) {
            a.swap_range(b, c, a.len());
        }
    }
}

impl Crossover<BitString> for TwoPoint {
    fn crossover<R: Rng + ?Sized>(&self, a: &mut BitString, b: &mut BitString, rng: &mut R) {
        if let Some((c1, c2)) = two_point_cuts(a.len(), rng) {
            a.swap_range(b, c1, c2);
        }
    }
}

impl Crossover<BitString> for Uniform {
    fn crossover<R: Rng + ?Sized>(&self, a: &mut BitString, b: &mut BitString, rng: &mut R) {
        for i in 0..a.len() {
            if rng.random_bool(self.swap) {
                let (x, y) = (a.get(i), b.get(i));
                a.set(i, y);
                b.set(i, x);
            }
        }
    }
}

impl Crossover<RealVector> for OnePoint {
    fn crossover<R: Rng + ?Sized>(&self, a: &mut RealVector, b: &mut RealVector, rng: &mut R) {
        let n = a.len().min(b.len());
        if let Some(c) = one_point_cut(n, rng) {
            a.values[c..n].swap_with_slice(&mut b.values[c..n]);
        }
    }
}

impl Crossover<RealVector> for TwoPoint {
    fn crossover<R: Rng + ?Sized>(&self, a: &mut RealVector, b: &mut RealVector, rng: &mut R) {
        let n = a.len().min(b.len());
        if let Some((c1, c2)) = two_point_cuts(n, rng) {
            a.values[c1..c2].swap_with_slice(&mut b.values[c1..c2]);
        }
    }
}

impl Crossover<RealVector> for Uniform {
    fn crossover<R: Rng + ?Sized>(&self, a: &mut RealVector, b: &mut RealVector, rng: &mut R) {
        for (x, y) in a.values.iter_mut().zip(b.values.iter_mut()) {
            if rng.random_bool(self.swap) {
                std::mem::swap(x, y);
            }
        }
    }
}

/// Bounded simulated binary crossover (SBX), as DEAP's `cxSimulatedBinaryBounded` (Deb's NSGA-II
/// code): each gene is crossed with probability `gene_rate` (0.5 in DEAP) unless the parents
/// agree to 1e-14, children are clipped to the box, and the two children are assigned to the
/// parents in random order.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SbxBounded {
    /// Distribution index: large values make children close to their parents.
    pub eta: f64,
    /// Probability that a gene is crossed.
    #[serde(default = "half")]
    pub gene_rate: f64,
    /// The box every gene lies in.
    pub bounds: Bounds,
}

fn half() -> f64 {
    0.5
}

impl SbxBounded {
    /// SBX with distribution index `eta` (> 0) in `bounds`, crossing each gene with probability 0.5.
    pub fn new(eta: f64, bounds: Bounds) -> Result<Self, GenomeError> {
        Ok(Self {
            eta: check_eta(eta)?,
            gene_rate: 0.5,
            bounds,
        })
    }

    /// The same operator with another per-gene crossing probability.
    pub fn with_gene_rate(mut self, rate: f64) -> Result<Self, GenomeError> {
        self.gene_rate = check_probability("gene_rate", rate)?;
        Ok(self)
    }
}

/// Genes per block of [`SbxBounded`]'s arithmetic: the random draws of a block's genes are
/// taken first, one gene after another (the same draws in the same order as a gene-by-gene
/// loop), then the crossed genes' spread factors are computed together in loops the compiler
/// vectorises (powers, logarithms, exponentials: the bulk of the work).
const SBX_BLOCK: usize = 32;

/// The crossed genes of one block: the sorted parents' values and the gene's uniform draw, with
/// both spread factors' lanes side by side (lane `2j` for the lower child of gene `j`, `2j + 1`
/// for the upper).
struct SbxLanes {
    index: [usize; SBX_BLOCK],
    x1: [f64; SBX_BLOCK],
    x2: [f64; SBX_BLOCK],
    swap: [bool; SBX_BLOCK],
    beta: [f64; 2 * SBX_BLOCK],
    rand: [f64; 2 * SBX_BLOCK],
    /// Room for `beta^-(eta + 1)`, then for the roots' logarithms.
    p: [f64; 2 * SBX_BLOCK],
}

impl SbxLanes {
    const EMPTY: Self = Self {
        index: [0; SBX_BLOCK],
        x1: [0.0; SBX_BLOCK],
        x2: [0.0; SBX_BLOCK],
        swap: [false; SBX_BLOCK],
        beta: [0.0; 2 * SBX_BLOCK],
        rand: [0.0; 2 * SBX_BLOCK],
        p: [0.0; 2 * SBX_BLOCK],
    };
}

thread_local! {
    static SBX_LANES: std::cell::RefCell<SbxLanes> =
        const { std::cell::RefCell::new(SbxLanes::EMPTY) };
}

/// The children of lanes `0..m` (crossed genes) of `l`, into `l.x1` and `l.x2`: bounded SBX
/// with `e1 = eta + 1` in `[xl, xu]`.
///
/// Compiled twice: for the baseline x86-64 and for AVX2 with FMA, chosen once at run time by the
/// CPU (the `multiversion` crate). Both run the same IEEE operations in the same order (Rust never
/// fuses a multiply and an add unless told to, and the logarithm's and exponential's fused ones
/// are exact on either, if much slower without the instruction), so for an integral `eta + 1` of
/// at most 64 the children are the same bits on every machine; another `eta` takes the C
/// library's `powf`, whose last bit can depend on it.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn sbx_children(l: &mut SbxLanes, m: usize, e1: f64, int_e1: Option<u32>, xl: f64, xu: f64) {
    for j in 0..m {
        let (x1, x2) = (l.x1[j], l.x2[j]);
        let two_over_d = 2.0 / (x2 - x1);
        l.beta[2 * j] = 1.0 + (x1 - xl) * two_over_d;
        l.beta[2 * j + 1] = 1.0 + (xu - x2) * two_over_d;
    }
    beta_q_lanes(l, 2 * m, e1, int_e1);
    for j in 0..m {
        let (x1, x2) = (l.x1[j], l.x2[j]);
        let d = x2 - x1;
        l.x1[j] = (0.5 * (x1 + x2 - l.beta[2 * j] * d)).clamp(xl, xu);
        l.x2[j] = (0.5 * (x1 + x2 + l.beta[2 * j + 1] * d)).clamp(xl, xu);
    }
}

/// The spread factors `beta_q` of Deb's bounded SBX for lanes `0..m` of `l.beta` (the
/// bound-side `beta`s, replaced by `beta_q`), with `e1 = eta + 1` (`int_e1`: `e1` as an
/// integer power, when it is one of at most 64).
#[inline(always)]
fn beta_q_lanes(l: &mut SbxLanes, m: usize, e1: f64, int_e1: Option<u32>) {
    let inv_e1 = 1.0 / e1;
    let beta = &mut l.beta[..m];
    let rand = &l.rand[..m];
    let p = &mut l.p[..m];
    // p = beta^-(eta + 1): an integer power for the usual integral eta (much cheaper than
    // powf).
    match int_e1 {
        Some(n) => {
            powi_lanes(beta, n, p);
            p.iter_mut().for_each(|p| *p = 1.0 / *p);
        }
        None => p
            .iter_mut()
            .zip(beta.iter())
            .for_each(|(p, b)| *p = b.powf(-e1)),
    }
    for ((b, &p), &rand) in beta.iter_mut().zip(p.iter()).zip(rand) {
        let alpha = 2.0 - p;
        let ra = rand * alpha;
        // rand <= 1/alpha, with alpha in [1, 2): the root of `ra`, else of `1 / (2 - ra)`,
        // chosen without a branch (half the genes take either side at random).
        let inv = 1.0 / (2.0 - ra);
        *b = if ra <= 1.0 { ra } else { inv };
    }
    // x^(1/(eta+1)) as exp(ln x / (eta+1)): within a few ulps of powf, at half its cost; the
    // logarithm and exponential are glibc's, across the lanes (see `exp_log`).
    exp_log::ln_lanes(&l.beta[..m], &mut l.p[..m]);
    l.p[..m].iter_mut().for_each(|l| *l *= inv_e1);
    exp_log::exp_lanes(&l.p[..m], &mut l.beta[..m]);
}

/// `out[i] = base[i]^n` by the square-and-multiply loop of compiler-builtins' `__powidf2` (what
/// `f64::powi` calls for an exponent known only at run time), multiplication for multiplication,
/// so the same bits, but with each step taken across the lanes (loops the compiler vectorises).
/// `base` is used up (squared in place).
#[inline(always)]
fn powi_lanes(a: &mut [f64], n: u32, out: &mut [f64]) {
    out.fill(1.0);
    let mut pow = n;
    loop {
        if pow & 1 != 0 {
            out.iter_mut().zip(a.iter()).for_each(|(p, a)| *p *= a);
        }
        pow >>= 1;
        if pow == 0 {
            break;
        }
        a.iter_mut().for_each(|a| *a *= *a);
    }
}

impl Crossover<RealVector> for SbxBounded {
    fn crossover<R: Rng + ?Sized>(&self, a: &mut RealVector, b: &mut RealVector, rng: &mut R) {
        let n = a.len().min(b.len());
        let (a, b) = (&mut a.values[..n], &mut b.values[..n]);
        // The thread's lanes: a fresh set would be 2 KiB to clear per pair (4 % of a
        // Rastrigin-30 generation in memset). What a previous crossover left there is never read.
        SBX_LANES.with_borrow_mut(|l| self.blocks(a, b, rng, l));
    }
}

impl SbxBounded {
    /// [`Crossover::crossover`] over the genes of `a` and `b` (of one length) with lanes `l`.
    #[inline(always)]
    fn blocks<R: Rng + ?Sized>(&self, a: &mut [f64], b: &mut [f64], rng: &mut R, l: &mut SbxLanes) {
        let (xl, xu) = (self.bounds.low, self.bounds.high);
        let e1 = self.eta + 1.0;
        let int_e1 = (e1.fract() == 0.0 && e1 <= 64.0).then_some(e1 as u32);
        let n = a.len();
        for start in (0..n).step_by(SBX_BLOCK) {
            // The draws, gene by gene: whether it is crossed, its uniform, the children's order.
            let mut m = 0;
            for i in start..(start + SBX_BLOCK).min(n) {
                if rng.random::<f64>() > self.gene_rate {
                    continue;
                }
                let (g1, g2) = (a[i], b[i]);
                if (g1 - g2).abs() <= 1e-14 {
                    continue;
                }
                let (x1, x2) = if g1 < g2 { (g1, g2) } else { (g2, g1) };
                let rand = rng.random::<f64>();
                l.index[m] = i;
                l.x1[m] = x1;
                l.x2[m] = x2;
                l.rand[2 * m] = rand;
                l.rand[2 * m + 1] = rand;
                l.swap[m] = rng.random::<f64>() <= 0.5;
                m += 1;
            }
            // The arithmetic, across the crossed genes: the children replace x1 and x2.
            sbx_children(l, m, e1, int_e1, xl, xu);
            for j in 0..m {
                let (c1, c2) = (l.x1[j], l.x2[j]);
                // The children in random order, chosen by selects rather than a (random) jump.
                let (i, swap) = (l.index[j], l.swap[j]);
                a[i] = if swap { c2 } else { c1 };
                b[i] = if swap { c1 } else { c2 };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn one_point_swaps_a_tail() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        for _ in 0..200 {
            let mut a = BitString::from_bools(&[true; 100]);
            let mut b = BitString::zeros(100);
            OnePoint.crossover(&mut a, &mut b, &mut rng);
            let c = (0..100)
                .position(|i| !a.get(i))
                .expect("a tail was swapped");
            assert!((1..100).contains(&c));
            assert!((c..100).all(|i| !a.get(i) && b.get(i)));
            assert!((0..c).all(|i| a.get(i) && !b.get(i)));
        }
    }

    #[test]
    fn two_point_keeps_the_multiset_of_genes() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(6);
        for _ in 0..200 {
            let mut a = RealVector {
                values: (0..10).map(f64::from).collect(),
            };
            let mut b = RealVector {
                values: (10..20).map(f64::from).collect(),
            };
            TwoPoint.crossover(&mut a, &mut b, &mut rng);
            for i in 0..10 {
                let (x, y) = (a.values[i], b.values[i]);
                assert!(
                    x == i as f64 && y == (i + 10) as f64 || x == (i + 10) as f64 && y == i as f64
                );
            }
        }
    }

    #[test]
    fn power_lanes_are_powi_to_the_bit() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        for n in 1..=64u32 {
            let base: Vec<f64> = (0..2 * SBX_BLOCK)
                .map(|_| 1.0 + 3.0 * rng.random::<f64>())
                .collect();
            for m in [1, 7, 2 * SBX_BLOCK] {
                let mut out = vec![0.0; m];
                powi_lanes(&mut base[..m].to_vec(), n, &mut out);
                for (a, p) in base.iter().zip(&out) {
                    assert_eq!(
                        p.to_bits(),
                        a.powi(std::hint::black_box(n as i32)).to_bits(),
                        "{a}^{n}"
                    );
                }
            }
        }
    }

    /// Deb's bounded SBX gene by gene (DEAP's `cxSimulatedBinaryBounded`), with the arithmetic
    /// of the blocks: they must give the same children, bit for bit.
    fn sbx_gene_by_gene<R: Rng>(sbx: &SbxBounded, a: &mut [f64], b: &mut [f64], rng: &mut R) {
        let (xl, xu) = (sbx.bounds.low, sbx.bounds.high);
        let e1 = sbx.eta + 1.0;
        let inv_e1 = 1.0 / e1;
        let beta_q = |rand: f64, beta: f64| {
            let p = if e1.fract() == 0.0 && e1 <= 64.0 {
                1.0 / beta.powi(std::hint::black_box(e1 as i32))
            } else {
                beta.powf(-e1)
            };
            let ra = rand * (2.0 - p);
            let x = if ra <= 1.0 { ra } else { 1.0 / (2.0 - ra) };
            // The ported logarithm and exponential, one at a time (they are glibc's bits, which
            // their own tests check against the C library).
            exp_log::exp(exp_log::ln(x) * inv_e1)
        };
        for (g1, g2) in a.iter_mut().zip(b.iter_mut()) {
            if rng.random::<f64>() > sbx.gene_rate || (*g1 - *g2).abs() <= 1e-14 {
                continue;
            }
            let (x1, x2) = if *g1 < *g2 { (*g1, *g2) } else { (*g2, *g1) };
            let rand = rng.random::<f64>();
            let (d, t) = (x2 - x1, 2.0 / (x2 - x1));
            let c1 = (0.5 * (x1 + x2 - beta_q(rand, 1.0 + (x1 - xl) * t) * d)).clamp(xl, xu);
            let c2 = (0.5 * (x1 + x2 + beta_q(rand, 1.0 + (xu - x2) * t) * d)).clamp(xl, xu);
            let swap = rng.random::<f64>() <= 0.5;
            (*g1, *g2) = if swap { (c2, c1) } else { (c1, c2) };
        }
    }

    #[test]
    fn sbx_blocks_are_the_gene_by_gene_loop() {
        let bounds = Bounds::new(-5.12, 5.12).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
        for (eta, rate) in [(20.0, 0.5), (20.0, 1.0), (2.5, 0.9), (70.0, 0.5)] {
            let sbx = SbxBounded::new(eta, bounds)
                .unwrap()
                .with_gene_rate(rate)
                .unwrap();
            for n in [
                1,
                2,
                30,
                SBX_BLOCK - 1,
                SBX_BLOCK,
                SBX_BLOCK + 1,
                3 * SBX_BLOCK + 5,
            ] {
                for _ in 0..20 {
                    let mut a = RealVector::random(n, bounds, &mut rng);
                    let mut b = RealVector::random(n, bounds, &mut rng);
                    // An equal gene (not crossed) and one near a bound.
                    a.values[n / 2] = b.values[n / 2];
                    a.values[0] = 5.12 - 1e-9;
                    let (mut ra, mut rb) = (a.values.clone(), b.values.clone());
                    let seed = rng.random::<u64>();
                    sbx.crossover(&mut a, &mut b, &mut Xoshiro256PlusPlus::seed_from_u64(seed));
                    let mut r = Xoshiro256PlusPlus::seed_from_u64(seed);
                    sbx_gene_by_gene(&sbx, &mut ra, &mut rb, &mut r);
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&a.values), bits(&ra), "eta {eta}, n {n}");
                    assert_eq!(bits(&b.values), bits(&rb), "eta {eta}, n {n}");
                }
            }
        }
    }

    #[test]
    fn sbx_children_stay_in_bounds() {
        let bounds = Bounds::new(-5.12, 5.12).unwrap();
        let sbx = SbxBounded::new(20.0, bounds)
            .unwrap()
            .with_gene_rate(1.0)
            .unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
        for _ in 0..500 {
            let mut a = RealVector::random(30, bounds, &mut rng);
            let mut b = RealVector::random(30, bounds, &mut rng);
            sbx.crossover(&mut a, &mut b, &mut rng);
            assert!(
                a.values
                    .iter()
                    .chain(&b.values)
                    .all(|x| (-5.12..=5.12).contains(x))
            );
        }
    }

    #[test]
    fn sbx_far_from_the_bounds_keeps_the_parents_mean() {
        // Far from the box, both spread factors agree and SBX is mean-preserving.
        let bounds = Bounds::new(-1e6, 1e6).unwrap();
        let sbx = SbxBounded::new(2.0, bounds)
            .unwrap()
            .with_gene_rate(1.0)
            .unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(10);
        let unit = Bounds::new(-1.0, 1.0).unwrap();
        let mut moved = 0;
        for _ in 0..200 {
            let mut a = RealVector::random(10, unit, &mut rng);
            let mut b = RealVector::random(10, unit, &mut rng);
            let sums: Vec<f64> = a.values.iter().zip(&b.values).map(|(x, y)| x + y).collect();
            let a0 = a.clone();
            sbx.crossover(&mut a, &mut b, &mut rng);
            moved += a
                .values
                .iter()
                .zip(&a0.values)
                .filter(|(x, y)| x != y)
                .count();
            for (i, s) in sums.iter().enumerate() {
                assert!((a.values[i] + b.values[i] - s).abs() < 1e-9);
            }
        }
        assert!(moved > 1000, "SBX changed only {moved} genes");
    }
}
