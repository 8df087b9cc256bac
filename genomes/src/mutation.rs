use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::{BitString, Bounds, GenomeError, RealVector, check_eta, check_probability, exp_log};

/// Changes a genome in place.
pub trait Mutation<G> {
    /// Mutates `g` in place.
    fn mutate<R: Rng + ?Sized>(&self, g: &mut G, rng: &mut R);
}

/// Independent Bernoulli(`p`) trials over `0..n` by geometric skipping, with `ln(1 - p)`
/// computed once: what [`BitFlip`] and [`Gaussian`] draw per genome, prepared once per operator
/// so that a mutation costs one logarithm per chosen gene (and one more to end), or, prepared
/// with [`BernoulliSkip::tabled`], mostly a table look-up instead of the logarithm.
#[derive(Clone, Debug, PartialEq)]
pub struct BernoulliSkip {
    p: f64,
    ln_q: f64,
    table: Option<Arc<SkipTable>>,
}

/// The gaps' thresholds for [`BernoulliSkip::tabled`]: the gap before the next success is
/// `g = floor(ln U / ln(1 - p))` for a uniform `U` in `(0, 1]`, so `g >= m` exactly when
/// `U <= t[m] = (1 - p)^m` (up to the rounding of the logarithm and the division). A look-up
/// by the top bits of the draw gives a first `m`, a few comparisons the gap; a `U` within a
/// relative [`SKIP_GUARD`] of a threshold (where the rounding could decide) takes the
/// logarithm, as does one beyond the table. So the gaps are the logarithm's, draw for draw.
#[derive(Debug, PartialEq)]
struct SkipTable {
    /// `t[m] = exp(m ln(1 - p))`, decreasing, `t[0] = 1`.
    t: Vec<f64>,
    /// For the draws `V = 1 - U` in `[j / BINS, (j + 1) / BINS)`: the largest `m` with
    /// `t[m] >= 1 - j / BINS` (so `t[m] >= U` for every `U` of the bin).
    start: Vec<u32>,
}

/// Bins of [`SkipTable::start`] (a power of two, so that `V * BINS` is exact).
const SKIP_BINS: usize = 1024;
/// Thresholds kept at most.
const SKIP_LEN: usize = 2048;
/// Comparisons after the look-up before giving up for the logarithm.
const SKIP_SCAN: usize = 8;
/// Relative distance from a threshold below which the logarithm decides. The computed ratio
/// `ln U / ln(1 - p)` is off the exact one by a few ulps of `m` and of `ln U / ln(1 - p)`, and the
/// thresholds by an ulp: for `|ln U| <= 745` that is below 1e-12 relative in `U`, so 1e-9
/// leaves a margin of a thousand.
const SKIP_GUARD: f64 = 1e-9;

impl SkipTable {
    /// The thresholds for `ln_q = ln(1 - p)`, or `None` when a table would not help: for small
    /// `p`, whose thresholds do not reach down to U = 0.01 (most draws would take the logarithm
    /// after the look-up).
    fn new(ln_q: f64) -> Option<Self> {
        if !(ln_q.is_finite() && -ln_q * (SKIP_LEN - 1) as f64 >= 4.61) {
            return None;
        }
        let mut t = vec![1.0];
        while t.len() < SKIP_LEN {
            let next = (t.len() as f64 * ln_q).exp();
            if next < 1e-300 {
                break;
            }
            t.push(next);
        }
        let mut start = Vec::with_capacity(SKIP_BINS);
        let mut m = 0;
        for j in 0..SKIP_BINS {
            let top = 1.0 - j as f64 / SKIP_BINS as f64;
            while m + 1 < t.len() && t[m + 1] >= top {
                m += 1;
            }
            start.push(m as u32);
        }
        Some(Self { t, start })
    }

    /// The gap `floor(ln U / ln q)` for `U = 1 - v`, or `None` when the logarithm must decide.
    #[inline(always)]
    fn gap(&self, v: f64, u: f64) -> Option<usize> {
        let t = &self.t[..];
        let mut m = self.start[(v * SKIP_BINS as f64) as usize] as usize;
        // Mostly no step or one (a branch that is well predicted: a counting loop without
        // branches over SKIP_SCAN thresholds measured slower).
        let end = (m + SKIP_SCAN).min(t.len() - 1);
        while m < end && t[m + 1] >= u {
            m += 1;
        }
        // Now t[m] >= u; the gap is m if u is clearly inside (t[m + 1], t[m]].
        let below = m + 1 < t.len() && u > t[m + 1] * (1.0 + SKIP_GUARD);
        let above = m == 0 || u < t[m] * (1.0 - SKIP_GUARD);
        (below && above).then_some(m)
    }
}

impl BernoulliSkip {
    /// Trials of probability `p` (at most 0: none chosen; at least 1: all chosen).
    pub fn new(p: f64) -> Self {
        Self {
            p,
            ln_q: (-p).ln_1p(),
            table: None,
        }
    }

    /// The same trials (the same indices for the same draws) with a table of the gaps'
    /// thresholds (up to 2048 of them, 16 KiB, made here once): most gaps then cost a look-up
    /// and a few comparisons instead of a logarithm and a division. For an operator applied many
    /// times; rates below about 1/450 get no table (it would not help).
    pub fn tabled(p: f64) -> Self {
        let mut s = Self::new(p);
        if p > 0.0 && p < 1.0 {
            s.table = SkipTable::new(s.ln_q).map(Arc::new);
        }
        s
    }

    /// Calls `f(i, rng)` for each index of `0..n` chosen independently with probability `p`.
    #[inline]
    pub fn for_each<R: Rng + ?Sized>(
        &self,
        n: usize,
        rng: &mut R,
        mut f: impl FnMut(usize, &mut R),
    ) {
        let p = self.p;
        if p <= 0.0 || n == 0 {
            return;
        }
        if p >= 1.0 {
            for i in 0..n {
                f(i, rng);
            }
            return;
        }
        let mut i = 0usize;
        loop {
            // U in (0, 1]; gap = floor(ln U / ln(1-p)) ~ Geometric(p) (failures before a success).
            // The ratio is >= 0 (or -0), so floor(x) >= m <=> x >= m for the integer m, and
            // floor is the truncation of `as`: no call to floor.
            let v = rng.random::<f64>();
            let u = 1.0 - v;
            let gap = match self.table.as_deref().and_then(|t| t.gap(v, u)) {
                Some(g) => g,
                None => {
                    let gap = u.ln() / self.ln_q;
                    if gap >= (n - i) as f64 {
                        return;
                    }
                    gap as usize
                }
            };
            if gap >= n - i {
                return;
            }
            i += gap;
            f(i, rng);
            i += 1;
            if i >= n {
                return;
            }
        }
    }
}

/// Flips every bit independently with probability `rate` (DEAP's `mutFlipBit`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BitFlip {
    /// Per-bit flip probability.
    pub rate: f64,
}

impl BitFlip {
    /// Bit flip with per-bit probability `rate`; panics on a rate outside `[0, 1]` (use
    /// [`BitFlip::checked`] for user input).
    pub fn new(rate: f64) -> Self {
        Self::checked(rate).expect("bit-flip rate in [0, 1]")
    }

    /// Bit flip with per-bit probability `rate`, refusing a rate outside `[0, 1]`.
    pub fn checked(rate: f64) -> Result<Self, GenomeError> {
        Ok(Self {
            rate: check_probability("rate", rate)?,
        })
    }
}

impl BitFlip {
    /// [`Mutation::mutate`] with the trials prepared once (`skip` must be
    /// `BernoulliSkip::new(self.rate)`; the result is the same).
    #[inline]
    pub fn mutate_with<R: Rng + ?Sized>(
        &self,
        skip: &BernoulliSkip,
        g: &mut BitString,
        rng: &mut R,
    ) {
        skip.for_each(g.len(), rng, |i, _| g.flip(i));
    }
}

impl Mutation<BitString> for BitFlip {
    fn mutate<R: Rng + ?Sized>(&self, g: &mut BitString, rng: &mut R) {
        self.mutate_with(&BernoulliSkip::new(self.rate), g, rng);
    }
}

/// Adds `N(0, sigma^2)` to each gene independently with probability `rate`, then clips to
/// `bounds` when given (DEAP's `mutGaussian` with a clipping decorator).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gaussian {
    /// Standard deviation of the perturbation.
    pub sigma: f64,
    /// Per-gene mutation probability.
    pub rate: f64,
    /// Box to clip the mutated genes into.
    #[serde(default)]
    pub bounds: Option<Bounds>,
}

impl Gaussian {
    /// Gaussian mutation; refuses a negative or non-finite `sigma` or a rate outside `[0, 1]`.
    pub fn new(sigma: f64, rate: f64, bounds: Option<Bounds>) -> Result<Self, GenomeError> {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(GenomeError::OutOfRange {
                name: "sigma",
                value: sigma.to_string(),
                expected: "a finite number >= 0",
            });
        }
        Ok(Self {
            sigma,
            rate: check_probability("rate", rate)?,
            bounds,
        })
    }
}

impl Gaussian {
    /// [`Mutation::mutate`] with the trials prepared once (`skip` must be
    /// `BernoulliSkip::new(self.rate)`; the result is the same).
    #[inline]
    pub fn mutate_with<R: Rng + ?Sized>(
        &self,
        skip: &BernoulliSkip,
        g: &mut RealVector,
        rng: &mut R,
    ) {
        let values = &mut g.values;
        skip.for_each(values.len(), rng, |i, rng| {
            let z: f64 = StandardNormal.sample(rng);
            let x = values[i] + self.sigma * z;
            values[i] = match self.bounds {
                Some(b) => b.clip(x),
                None => x,
            };
        });
    }
}

impl Mutation<RealVector> for Gaussian {
    fn mutate<R: Rng + ?Sized>(&self, g: &mut RealVector, rng: &mut R) {
        self.mutate_with(&BernoulliSkip::new(self.rate), g, rng);
    }
}

/// Deb's bounded polynomial mutation (Deb and Goyal 1996, in the form of Deb's NSGA-II code and
/// pymoo's `PM`): each gene is chosen independently with probability `rate` (1/n is usual) and
/// moved by `deltaq * (high - low)`, where `deltaq` in `[-1, 1]` is drawn from a polynomial
/// distribution of index `eta` shaped so that the child stays in the box (larger `eta`: smaller
/// steps). With `delta1 = (x - low) / (high - low)`, `delta2 = (high - x) / (high - low)` and a
/// uniform `u`:
///
/// * `u <= 0.5`: `deltaq = (2u + (1 - 2u) (1 - delta1)^(eta + 1))^(1 / (eta + 1)) - 1`;
/// * `u > 0.5`: `deltaq = 1 - (2 (1 - u) + 2 (u - 0.5) (1 - delta2)^(eta + 1))^(1 / (eta + 1))`.
///
/// The child is clipped to the box against rounding. The root is taken as
/// `exp(ln v / (eta + 1))` with the crate's own logarithm and exponential, and the power as an
/// integer power when `eta + 1` is an integer of at most 64, so that for such an `eta` the
/// children are the same bits on every machine; another `eta` takes the C library's `powf`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Polynomial {
    /// Distribution index (> 0): large values make small steps.
    pub eta: f64,
    /// Per-gene mutation probability.
    pub rate: f64,
    /// The box every gene lies in.
    pub bounds: Bounds,
}

impl Polynomial {
    /// Polynomial mutation of index `eta` (finite, > 0), per-gene probability `rate`, in `bounds`.
    pub fn new(eta: f64, rate: f64, bounds: Bounds) -> Result<Self, GenomeError> {
        Ok(Self {
            eta: check_eta(eta)?,
            rate: check_probability("rate", rate)?,
            bounds,
        })
    }

    /// The gene `x` moved for the uniform draw `u` in `[0, 1)` (see the type).
    #[inline]
    pub fn perturb(&self, x: f64, u: f64) -> f64 {
        let (low, high) = (self.bounds.low, self.bounds.high);
        let width = high - low;
        let e1 = self.eta + 1.0;
        let pow = |b: f64| match (e1.fract() == 0.0 && e1 <= 64.0).then_some(e1 as i32) {
            Some(n) => b.powi(n),
            None => b.powf(e1),
        };
        let root = |v: f64| root(v, e1);
        let deltaq = if u <= 0.5 {
            let xy = 1.0 - (x - low) / width;
            root(2.0 * u + (1.0 - 2.0 * u) * pow(xy)) - 1.0
        } else {
            let xy = 1.0 - (high - x) / width;
            1.0 - root(2.0 * (1.0 - u) + 2.0 * (u - 0.5) * pow(xy))
        };
        self.bounds.clip(x + deltaq * width)
    }

    /// [`Mutation::mutate`] with the trials prepared once (`skip` must be
    /// `BernoulliSkip::new(self.rate)`; the result is the same).
    #[inline]
    pub fn mutate_with<R: Rng + ?Sized>(
        &self,
        skip: &BernoulliSkip,
        g: &mut RealVector,
        rng: &mut R,
    ) {
        let values = &mut g.values;
        skip.for_each(values.len(), rng, |i, rng| {
            values[i] = self.perturb(values[i], rng.random::<f64>());
        });
    }
}

/// `v^(1 / e1)` as `exp(ln v / e1)`, by the crate's own logarithm and exponential.
///
/// Compiled twice, for the baseline x86-64 and for AVX2 with FMA, chosen once at run time by the
/// CPU (the `multiversion` crate): the two run the same operations (the fused ones are exact on
/// either, but without the instruction a software routine, several times slower), so the same
/// bits.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn root(v: f64, e1: f64) -> f64 {
    exp_log::exp(exp_log::ln(v) / e1)
}

impl Mutation<RealVector> for Polynomial {
    fn mutate<R: Rng + ?Sized>(&self, g: &mut RealVector, rng: &mut R) {
        self.mutate_with(&BernoulliSkip::new(self.rate), g, rng);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn bernoulli_skipping_has_the_right_rate_per_position() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let n = 50;
        let trials = 40_000;
        let mut hits = vec![0u32; n];
        for _ in 0..trials {
            BernoulliSkip::new(0.1).for_each(n, &mut rng, |i, _| hits[i] += 1);
        }
        for (i, &h) in hits.iter().enumerate() {
            let f = h as f64 / trials as f64;
            assert!((f - 0.1).abs() < 0.006, "position {i}: rate {f}");
        }
    }

    #[test]
    fn the_table_gives_the_logarithms_gaps() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        for p in [0.0023, 0.005, 1.0 / 30.0, 0.01, 0.1, 0.5, 0.9, 0.999] {
            let skip = BernoulliSkip::tabled(p);
            let table = skip.table.as_deref().expect("a table for these rates");
            let formula = |u: f64| (u.ln() / skip.ln_q) as usize;
            let (mut looked_up, mut n) = (0, 0);
            let mut check = |v: f64| {
                let u = 1.0 - v;
                n += 1;
                if let Some(g) = table.gap(v, u) {
                    looked_up += 1;
                    assert_eq!(g, formula(u), "p {p}, u {u:e}");
                }
            };
            for _ in 0..200_000 {
                check(rng.random::<f64>());
            }
            // Draws at, next to and near the thresholds themselves.
            for &t in table.t.iter().take(300) {
                for d in [0.0, 1e-16, -1e-16, 1e-10, -1e-10, 2e-9, -2e-9, 1e-6, -1e-6] {
                    let v = ((1.0 - t * (1.0 + d)) * 2f64.powi(53)).round() / 2f64.powi(53);
                    if (0.0..1.0).contains(&v) {
                        check(v);
                    }
                }
            }
            assert!(
                looked_up * 10 > n * 9,
                "p {p}: {looked_up} of {n} looked up"
            );
        }
        assert!(BernoulliSkip::tabled(0.002).table.is_none());
        assert!(BernoulliSkip::tabled(0.0).table.is_none());
    }

    #[test]
    fn tabled_trials_are_the_plain_ones_draw_for_draw() {
        for p in [0.001, 0.01, 1.0 / 30.0, 0.3, 1e-5] {
            let (plain, tabled) = (BernoulliSkip::new(p), BernoulliSkip::tabled(p));
            for seed in 0..200 {
                for n in [1, 30, 100, 1000] {
                    let mut a = Vec::new();
                    let mut b = Vec::new();
                    let mut ra = Xoshiro256PlusPlus::seed_from_u64(seed);
                    let mut rb = Xoshiro256PlusPlus::seed_from_u64(seed);
                    plain.for_each(n, &mut ra, |i, r| a.push((i, r.random::<u32>())));
                    tabled.for_each(n, &mut rb, |i, r| b.push((i, r.random::<u32>())));
                    assert_eq!(a, b, "p {p}, n {n}, seed {seed}");
                    assert_eq!(ra.random::<u64>(), rb.random::<u64>());
                }
            }
        }
    }

    #[test]
    fn bit_flip_extremes() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        let mut g = BitString::zeros(77);
        BitFlip::new(1.0).mutate(&mut g, &mut rng);
        assert_eq!(g.count_ones(), 77);
        BitFlip::new(0.0).mutate(&mut g, &mut rng);
        assert_eq!(g.count_ones(), 77);
        assert!(BitFlip::checked(1.5).is_err());
        assert!(BitFlip::checked(f64::NAN).is_err());
    }

    #[test]
    fn gaussian_clips() {
        let b = Bounds::new(-1.0, 1.0).unwrap();
        let m = Gaussian::new(10.0, 1.0, Some(b)).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let mut g = RealVector {
            values: vec![0.0; 100],
        };
        m.mutate(&mut g, &mut rng);
        assert!(g.values.iter().all(|x| (-1.0..=1.0).contains(x)));
        assert!(g.values.iter().any(|&x| x == 1.0 || x == -1.0));
    }

    #[test]
    fn polynomial_follows_debs_formula_and_stays_in_the_box() {
        let b = Bounds::new(-1.0, 3.0).unwrap();
        let m = Polynomial::new(20.0, 1.0, b).unwrap();
        // Deb's formula written out with the C library's powers.
        let deb = |x: f64, u: f64| {
            let (d1, d2) = ((x + 1.0) / 4.0, (3.0 - x) / 4.0);
            let p = 1.0 / 21.0;
            let dq = if u <= 0.5 {
                (2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(21.0)).powf(p) - 1.0
            } else {
                1.0 - (2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(21.0)).powf(p)
            };
            (x + dq * 4.0).clamp(-1.0, 3.0)
        };
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
        for _ in 0..20_000 {
            let x = rng.random_range(-1.0..=3.0);
            let u = rng.random::<f64>();
            let y = m.perturb(x, u);
            assert!((-1.0..=3.0).contains(&y), "{x} {u} -> {y}");
            assert!(
                (y - deb(x, u)).abs() < 1e-12,
                "{x} {u}: {y} vs {}",
                deb(x, u)
            );
        }
        // u = 0.5 leaves the gene where it is; u -> 0 and u -> 1 reach the bounds.
        assert!((m.perturb(1.0, 0.5) - 1.0).abs() < 1e-15);
        assert!((m.perturb(1.0, 0.0) + 1.0).abs() < 1e-12);
        assert!((m.perturb(1.0, 1.0 - f64::EPSILON / 2.0) - 3.0).abs() < 1e-9);
        // A step is small for a large index: eta = 20 moves most genes by a few percent.
        let mut g = RealVector {
            values: vec![1.0; 10_000],
        };
        m.mutate(&mut g, &mut rng);
        let moved: Vec<f64> = g.values.iter().map(|v| (v - 1.0).abs() / 4.0).collect();
        let median = {
            let mut s = moved.clone();
            s.sort_by(f64::total_cmp);
            s[s.len() / 2]
        };
        assert!(median > 0.005 && median < 0.05, "median step {median}");
        assert!(Polynomial::new(0.0, 0.1, b).is_err());
        assert!(Polynomial::new(20.0, 1.5, b).is_err());
        // A non-integral index takes powf and is still Deb's distribution, in the box.
        let m = Polynomial::new(2.5, 1.0, b).unwrap();
        for _ in 0..1000 {
            let y = m.perturb(rng.random_range(-1.0..=3.0), rng.random::<f64>());
            assert!((-1.0..=3.0).contains(&y));
        }
    }
}
