//! TSK neuro-fuzzy identification (Wongsuwarn and Laowattana): first-order Takagi-Sugeno-Kang models built from
//! data by subtractive clustering ([`subclust`], as MATLAB's `genfis2`) or a grid partition (as
//! `genfis1`), trained by hybrid learning (Jang 1993, as MATLAB's `anfis`: least squares for the
//! consequents, a normalised gradient step on the premises), measured by VAF, RMSE and NDEI.
//!
//! A [`TskModel`] is the trainable form (premise parameters per input, rules naming one
//! membership function per input, linear consequents per rule and output); [`TskModel::to_system`]
//! gives the same model as a [`FuzzySystem`] of the engine, so it is written as `.fis` and
//! evaluated by `animat fis eval` like any controller. [`Hybrid`] is the training state, one
//! epoch per call; the system `tsk-identify` ([`crate::system::tsk`]) runs it under the executor
//! (one epoch per generation).
//!
//! ```
//! use animat::tsk::{Dataset, Hybrid, HybridParams, MfShape, TskModel, measure};
//!
//! // y = x1 * x2 on a 10 x 10 grid.
//! let mut x = Vec::new();
//! let mut y = Vec::new();
//! for i in 0..10 {
//!     for j in 0..10 {
//!         let (a, b) = (i as f64 / 9.0, j as f64 / 9.0);
//!         x.extend([a, b]);
//!         y.push(a * b);
//!     }
//! }
//! let data = Dataset::new(vec!["a".into(), "b".into()], vec!["y".into()], x, y)?;
//! let model = TskModel::grid(&data, 2, MfShape::Bell)?;
//! let params = HybridParams::default();
//! let mut h = Hybrid::start(model, &data, &params)?;
//! for _ in 0..5 {
//!     h.epoch(&data, &params)?;
//! }
//! let fit = measure(&h.model, &data)?;
//! assert!(fit.vaf[0].unwrap() > 99.9);
//! # Ok::<(), animat::Error>(())
//! ```

mod cluster;
pub mod data;

pub use cluster::{Clusters, subclust};
pub use data::Dataset;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::fuzzy::{Connective, FuzzySystem, Mf, Output, Rule, Term, Variable};
use crate::{Error, Result};

/// The shape of the premise membership functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MfShape {
    /// Gaussian `exp(-(x - c)^2 / (2 sigma^2))` (`gaussmf`).
    Gauss,
    /// Generalised bell `1 / (1 + |(x - c) / a|^(2 b))` (`gbellmf`).
    Bell,
}

/// One premise membership function with its trainable parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Premise {
    /// Gaussian: centre `c`, width `sigma`.
    Gauss {
        /// Centre.
        c: f64,
        /// Width (> 0).
        sigma: f64,
    },
    /// Generalised bell: width `a`, slope `b`, centre `c`.
    Bell {
        /// Width (> 0).
        a: f64,
        /// Slope.
        b: f64,
        /// Centre.
        c: f64,
    },
}

impl Premise {
    /// The membership of `x` (the same arithmetic as the engine's [`Mf::membership`]).
    #[inline]
    pub fn mu(&self, x: f64) -> f64 {
        match *self {
            Premise::Gauss { c, sigma } => {
                let z = (x - c) / sigma;
                (-0.5 * z * z).exp()
            }
            Premise::Bell { a, b, c } => 1.0 / (1.0 + ((x - c) / a).abs().powf(2.0 * b)),
        }
    }

    /// The centre.
    pub fn centre(&self) -> f64 {
        match *self {
            Premise::Gauss { c, .. } | Premise::Bell { c, .. } => c,
        }
    }

    /// The number of parameters (2 for a Gaussian, 3 for a bell).
    pub fn len(&self) -> usize {
        match self {
            Premise::Gauss { .. } => 2,
            Premise::Bell { .. } => 3,
        }
    }

    /// Always false (a premise has parameters); for clippy's `len` convention.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The parameters: `[c, sigma]` or `[a, b, c]`.
    pub fn params(&self) -> [f64; 3] {
        match *self {
            Premise::Gauss { c, sigma } => [c, sigma, 0.0],
            Premise::Bell { a, b, c } => [a, b, c],
        }
    }

    fn set(&mut self, p: &[f64]) {
        match self {
            Premise::Gauss { c, sigma } => {
                *c = p[0];
                *sigma = p[1];
            }
            Premise::Bell { a, b, c } => {
                *a = p[0];
                *b = p[1];
                *c = p[2];
            }
        }
    }

    /// The membership of `x` and its derivatives with respect to the parameters (in
    /// [`Premise::params`] order).
    #[inline]
    pub(crate) fn mu_grad(&self, x: f64) -> (f64, [f64; 3]) {
        match *self {
            Premise::Gauss { c, sigma } => {
                let d = x - c;
                let z = d / sigma;
                let mu = (-0.5 * z * z).exp();
                (mu, [mu * d / (sigma * sigma), mu * z * z / sigma, 0.0])
            }
            Premise::Bell { a, b, c } => {
                let z = (x - c) / a;
                let az = z.abs();
                let t = az.powf(2.0 * b);
                let mu = 1.0 / (1.0 + t);
                if az == 0.0 {
                    return (mu, [0.0; 3]);
                }
                // d mu / d t = -mu^2; t = |z|^(2b), z = (x - c) / a.
                let dmu_dt = -mu * mu;
                let dt_dz = 2.0 * b * t / z; // = 2b |z|^(2b-1) sign(z)
                let da = dmu_dt * dt_dz * (-z / a);
                let db = dmu_dt * 2.0 * t * az.ln();
                let dc = dmu_dt * dt_dz * (-1.0 / a);
                (mu, [da, db, dc])
            }
        }
    }

    /// The engine's membership function.
    pub fn mf(&self) -> Mf {
        match *self {
            Premise::Gauss { c, sigma } => Mf::Gaussian { mean: c, sigma },
            Premise::Bell { a, b, c } => Mf::Bell { a, b, c },
        }
    }

    /// Keeps the widths positive after a gradient step (at least `floor`).
    fn repair(&mut self, floor: f64) {
        match self {
            Premise::Gauss { sigma, .. } => *sigma = sigma.abs().max(floor),
            Premise::Bell { a, .. } => *a = a.abs().max(floor),
        }
    }
}

/// A first-order TSK model: `if x_1 is A_r1 and ... and x_n is A_rn then
/// y_o = p_ro1 x_1 + ... + p_ron x_n + p_ro0`, product AND, weighted average.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TskModel {
    /// The model's name (the `.fis` system name).
    pub name: String,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// The range of each input in the training data (the `.fis` ranges).
    pub input_ranges: Vec<(f64, f64)>,
    /// The range of each output in the training data; the middle is the value when no rule
    /// fires (as MATLAB).
    pub output_ranges: Vec<(f64, f64)>,
    /// The membership functions of each input.
    pub mfs: Vec<Vec<Premise>>,
    /// Each rule's membership function index per input.
    pub rules: Vec<Vec<usize>>,
    /// Consequent coefficients: rule `r`, output `o`, coefficient `j` (inputs in order, the
    /// constant last) at `(r * outputs + o) * (inputs + 1) + j`.
    pub consequents: Vec<f64>,
}

/// Reusable buffers for evaluating a model.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    mu: Vec<Vec<f64>>,
    w: Vec<f64>,
}

fn ranges(values: &[f64], width: usize) -> Vec<(f64, f64)> {
    let mut r = vec![(f64::INFINITY, f64::NEG_INFINITY); width];
    for row in values.chunks_exact(width) {
        for (j, v) in row.iter().enumerate() {
            r[j] = (r[j].0.min(*v), r[j].1.max(*v));
        }
    }
    r.into_iter()
        .map(|(lo, hi)| {
            if hi > lo {
                (lo, hi)
            } else {
                (lo - 1.0, lo + 1.0)
            }
        })
        .collect()
}

/// The linguistic labels of `k` ranked terms, like the paper's (NB, NM, NS, Z, PS, PM, PB);
/// beyond seven, rank `i` takes the label nearest `6 i / (k - 1)` and labels given to several
/// ranks are numbered (`NB1`, `NB2`, ...), so they stay distinct and in order.
pub fn rank_labels(k: usize) -> Vec<String> {
    const SEVEN: [&str; 7] = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"];
    let l: &[&str] = match k {
        1 => &["Z"],
        2 => &["NB", "PB"],
        3 => &["NB", "Z", "PB"],
        4 => &["NB", "NS", "PS", "PB"],
        5 => &["NB", "NS", "Z", "PS", "PB"],
        6 => &["NB", "NM", "NS", "PS", "PM", "PB"],
        7 => &["NB", "NM", "NS", "Z", "PS", "PM", "PB"],
        _ => {
            let base: Vec<usize> = (0..k)
                .map(|i| ((6 * i) as f64 / (k - 1) as f64).round() as usize)
                .collect();
            return (0..k)
                .map(|i| {
                    let same = base.iter().filter(|&&b| b == base[i]).count();
                    if same == 1 {
                        SEVEN[base[i]].to_string()
                    } else {
                        let nth = base[..i].iter().filter(|&&b| b == base[i]).count() + 1;
                        format!("{}{nth}", SEVEN[base[i]])
                    }
                })
                .collect();
        }
    };
    l.iter().map(|s| s.to_string()).collect()
}

impl TskModel {
    fn empty(data: &Dataset, mfs: Vec<Vec<Premise>>, rules: Vec<Vec<usize>>) -> Self {
        let (d, m) = (data.inputs.len(), data.outputs.len());
        let n_rules = rules.len();
        Self {
            name: "tsk".into(),
            inputs: data.inputs.clone(),
            outputs: data.outputs.clone(),
            input_ranges: ranges(&data.x, d),
            output_ranges: ranges(&data.y, m),
            mfs,
            rules,
            consequents: vec![0.0; n_rules * m * (d + 1)],
        }
    }

    /// One rule per cluster centre of subtractive clustering on the joint input-output data (as
    /// MATLAB's `genfis2`): Gaussian premises at the centre's inputs with the clustering's
    /// spreads (a bell of the same half-height width and slope 2 for [`MfShape::Bell`]).
    /// Consequents are zero until [`TskModel::fit_consequents`].
    pub fn from_clusters(data: &Dataset, radius: f64, squash: f64, shape: MfShape) -> Result<Self> {
        let (d, m) = (data.inputs.len(), data.outputs.len());
        let mut joint = Vec::with_capacity(data.len() * (d + m));
        for k in 0..data.len() {
            joint.extend_from_slice(data.xs(k));
            joint.extend_from_slice(data.ys(k));
        }
        let cl = subclust(&joint, d + m, radius, squash)?;
        let mut mfs = vec![Vec::new(); d];
        for c in &cl.centres {
            for (i, mf) in mfs.iter_mut().enumerate() {
                let sigma = cl.sigmas[i];
                mf.push(match shape {
                    MfShape::Gauss => Premise::Gauss { c: c[i], sigma },
                    MfShape::Bell => Premise::Bell {
                        a: sigma * (2.0 * 2f64.ln()).sqrt(),
                        b: 2.0,
                        c: c[i],
                    },
                });
            }
        }
        let rules = (0..cl.centres.len()).map(|r| vec![r; d]).collect();
        Ok(Self::empty(data, mfs, rules))
    }

    /// A grid partition (as MATLAB's `genfis1`): `per_input` (at least 2) membership functions
    /// evenly spread over each input's range, bells with `a = range / (2 (k - 1))`, `b = 2`
    /// (Gaussians of the same half-height width), and one rule per combination (`k^n` rules, the
    /// first input varying slowest).
    pub fn grid(data: &Dataset, per_input: usize, shape: MfShape) -> Result<Self> {
        let d = data.inputs.len();
        if per_input < 2 {
            return Err(Error::param(
                "grid",
                per_input,
                "at least 2 membership functions per input",
            ));
        }
        let total = (per_input as f64).powi(d as i32);
        if total > 100_000.0 {
            return Err(Error::param(
                "grid",
                per_input,
                &format!("{per_input}^{d} rules is too many (at most 100000); use clustering"),
            ));
        }
        let ranges = ranges(&data.x, d);
        let mfs: Vec<Vec<Premise>> = ranges
            .iter()
            .map(|&(lo, hi)| {
                let a = (hi - lo) / (2.0 * (per_input - 1) as f64);
                (0..per_input)
                    .map(|k| {
                        let c = lo + (hi - lo) * k as f64 / (per_input - 1) as f64;
                        match shape {
                            MfShape::Bell => Premise::Bell { a, b: 2.0, c },
                            MfShape::Gauss => Premise::Gauss {
                                c,
                                sigma: a / (2.0 * 2f64.ln()).sqrt(),
                            },
                        }
                    })
                    .collect()
            })
            .collect();
        let mut rules = Vec::with_capacity(total as usize);
        for r in 0..total as usize {
            let mut rule = vec![0; d];
            let mut rest = r;
            for i in (0..d).rev() {
                rule[i] = rest % per_input;
                rest /= per_input;
            }
            rules.push(rule);
        }
        Ok(Self::empty(data, mfs, rules))
    }

    /// Number of rules.
    pub fn n_rules(&self) -> usize {
        self.rules.len()
    }

    /// The value of output `o` when no rule fires (the middle of its range, as MATLAB).
    pub(crate) fn default_output(&self, o: usize) -> f64 {
        let (lo, hi) = self.output_ranges[o];
        0.5 * (lo + hi)
    }

    /// The firing strengths of `x` into `s.w`; returns their sum.
    fn fire(&self, x: &[f64], s: &mut Scratch) -> f64 {
        s.mu.resize(self.mfs.len(), Vec::new());
        for (i, mfs) in self.mfs.iter().enumerate() {
            s.mu[i].clear();
            s.mu[i].extend(mfs.iter().map(|p| p.mu(x[i])));
        }
        s.w.clear();
        let mut sum = 0.0;
        for rule in &self.rules {
            let w = rule
                .iter()
                .enumerate()
                .fold(1.0, |acc, (i, &k)| acc * s.mu[i][k]);
            sum += w;
            s.w.push(w);
        }
        sum
    }

    /// The consequent of rule `r` for output `o` at `x`.
    #[inline]
    fn consequent(&self, r: usize, o: usize, x: &[f64]) -> f64 {
        let d = self.inputs.len();
        let p = &self.consequents[(r * self.outputs.len() + o) * (d + 1)..][..d + 1];
        x.iter().zip(p).map(|(a, b)| a * b).sum::<f64>() + p[d]
    }

    /// Evaluates the model at `x` into `out` (one value per output).
    pub fn eval(&self, x: &[f64], out: &mut [f64], s: &mut Scratch) {
        let sum = self.fire(x, s);
        for (o, y) in out.iter_mut().enumerate() {
            if sum > 0.0 {
                let mut acc = 0.0;
                for (r, &w) in s.w.iter().enumerate() {
                    if w > 0.0 {
                        acc += w * self.consequent(r, o, x);
                    }
                }
                *y = acc / sum;
            } else {
                *y = self.default_output(o);
            }
        }
    }

    /// The model's outputs for every sample of `x` (row-major, one row per sample), in parallel.
    pub fn predict(&self, x: &[f64]) -> Vec<f64> {
        let (d, m) = (self.inputs.len(), self.outputs.len());
        let mut out = vec![0.0; x.len() / d * m];
        out.par_chunks_mut(m * 256)
            .zip(x.par_chunks(d * 256))
            .for_each_init(Scratch::default, |s, (o, xs)| {
                for (yo, xi) in o.chunks_exact_mut(m).zip(xs.chunks_exact(d)) {
                    self.eval(xi, yo, s);
                }
            });
        out
    }

    /// Solves the consequents by least squares on `data` with the premises fixed: minimises
    /// `|A p - y|^2 + ridge |p|^2` by a QR decomposition of `[A; sqrt(ridge) I]` (nalgebra),
    /// falling back to an SVD when the triangular factor is singular (`ridge = 0` on rank-
    /// deficient data). Returns the training sum of squared errors of the new consequents.
    pub fn fit_consequents(&mut self, data: &Dataset, ridge: f64) -> Result<f64> {
        if !(ridge.is_finite() && ridge >= 0.0) {
            return Err(Error::param("ridge", ridge, "a number >= 0"));
        }
        let (d, m, r) = (self.inputs.len(), self.outputs.len(), self.n_rules());
        let p = r * (d + 1);
        let n = data.len();
        let extra = if ridge > 0.0 { p } else { 0 };
        let mut a = nalgebra::DMatrix::<f64>::zeros(n + extra, p);
        let mut b = nalgebra::DMatrix::<f64>::zeros(n + extra, m);
        let mut s = Scratch::default();
        // Squared errors of the samples no rule fires (their output is the default).
        let mut unfired = 0.0;
        for k in 0..n {
            let x = data.xs(k);
            let sum = self.fire(x, &mut s);
            if sum > 0.0 {
                for (rr, &w) in s.w.iter().enumerate() {
                    let wn = w / sum;
                    for (j, &xj) in x.iter().enumerate() {
                        a[(k, rr * (d + 1) + j)] = wn * xj;
                    }
                    a[(k, rr * (d + 1) + d)] = wn;
                }
            }
            for (o, &y) in data.ys(k).iter().enumerate() {
                // A sample no rule fires gives the default whatever the consequents.
                b[(k, o)] = if sum > 0.0 { y } else { 0.0 };
                if sum <= 0.0 {
                    unfired += (self.default_output(o) - y).powi(2);
                }
            }
        }
        let a_data = a.rows(0, n).into_owned();
        let b_data = b.rows(0, n).into_owned();
        let sq = ridge.sqrt();
        for j in 0..extra {
            a[(n + j, j)] = sq;
        }
        let theta = solve_least_squares(a, b)?;
        let residual = a_data * &theta - b_data;
        let sse = residual.iter().map(|v| v * v).sum::<f64>() + unfired;
        for rr in 0..r {
            for o in 0..m {
                for j in 0..=d {
                    self.consequents[(rr * m + o) * (d + 1) + j] = theta[(rr * (d + 1) + j, o)];
                }
            }
        }
        Ok(sse)
    }

    /// The premise parameters in order: input by input, membership function by membership
    /// function, each's [`Premise::params`] (2 for a Gaussian, 3 for a bell).
    pub fn premise_params(&self) -> Vec<f64> {
        self.mfs
            .iter()
            .flatten()
            .flat_map(|p| p.params()[..p.len()].to_vec())
            .collect()
    }

    /// Sets the premise parameters ([`TskModel::premise_params`] order).
    pub fn set_premise_params(&mut self, v: &[f64]) {
        let mut at = 0;
        for p in self.mfs.iter_mut().flatten() {
            let n = p.len();
            p.set(&v[at..at + n]);
            at += n;
        }
    }

    /// The sum of squared errors on `data` and its gradient with respect to the premise
    /// parameters ([`TskModel::premise_params`] order), consequents fixed. Computed in parallel
    /// over fixed blocks of samples and summed in block order, so the result does not depend on
    /// the number of threads.
    pub fn premise_gradient(&self, data: &Dataset) -> (f64, Vec<f64>) {
        let (d, m) = (self.inputs.len(), self.outputs.len());
        let mut offsets = Vec::with_capacity(d);
        let mut at = 0;
        for mfs in &self.mfs {
            let mut o = Vec::with_capacity(mfs.len());
            for p in mfs {
                o.push(at);
                at += p.len();
            }
            offsets.push(o);
        }
        let total = at;
        const BLOCK: usize = 128;
        let blocks: Vec<(f64, Vec<f64>)> = (0..data.len().div_ceil(BLOCK))
            .into_par_iter()
            .map(|blk| {
                let mut g = vec![0.0; total];
                let mut sse = 0.0;
                let mut mu: Vec<Vec<(f64, [f64; 3])>> = vec![Vec::new(); d];
                let mut dmu: Vec<Vec<f64>> = self.mfs.iter().map(|v| vec![0.0; v.len()]).collect();
                let mut w = vec![0.0; self.n_rules()];
                let mut yhat = vec![0.0; m];
                let mut f = vec![0.0; m];
                let mut prefix = vec![1.0; d + 1];
                for k in blk * BLOCK..((blk + 1) * BLOCK).min(data.len()) {
                    let x = data.xs(k);
                    let y = data.ys(k);
                    for i in 0..d {
                        mu[i].clear();
                        mu[i].extend(self.mfs[i].iter().map(|p| p.mu_grad(x[i])));
                    }
                    let mut sum = 0.0;
                    for (r, rule) in self.rules.iter().enumerate() {
                        w[r] = rule
                            .iter()
                            .enumerate()
                            .fold(1.0, |acc, (i, &kk)| acc * mu[i][kk].0);
                        sum += w[r];
                    }
                    if sum <= 0.0 {
                        for (o, yo) in y.iter().enumerate() {
                            let e = self.default_output(o) - yo;
                            sse += e * e;
                        }
                        continue;
                    }
                    for o in 0..m {
                        yhat[o] = w
                            .iter()
                            .enumerate()
                            .map(|(r, &wr)| wr * self.consequent(r, o, x))
                            .sum::<f64>()
                            / sum;
                        let e = yhat[o] - y[o];
                        sse += e * e;
                    }
                    for v in dmu.iter_mut() {
                        v.iter_mut().for_each(|z| *z = 0.0);
                    }
                    for (r, rule) in self.rules.iter().enumerate() {
                        // dE/dw_r = sum_o 2 e_o (f_ro - yhat_o) / sum.
                        let mut gr = 0.0;
                        for o in 0..m {
                            f[o] = self.consequent(r, o, x);
                            gr += 2.0 * (yhat[o] - y[o]) * (f[o] - yhat[o]);
                        }
                        gr /= sum;
                        if gr == 0.0 {
                            continue;
                        }
                        // Products of the other inputs' memberships, by prefix and suffix.
                        prefix[0] = 1.0;
                        for i in 0..d {
                            prefix[i + 1] = prefix[i] * mu[i][rule[i]].0;
                        }
                        let mut suffix = 1.0;
                        for i in (0..d).rev() {
                            dmu[i][rule[i]] += gr * prefix[i] * suffix;
                            suffix *= mu[i][rule[i]].0;
                        }
                    }
                    for i in 0..d {
                        for (kk, p) in self.mfs[i].iter().enumerate() {
                            let c = dmu[i][kk];
                            if c != 0.0 {
                                let at = offsets[i][kk];
                                let (_, dp) = mu[i][kk];
                                for (j, dpj) in dp.iter().take(p.len()).enumerate() {
                                    g[at + j] += c * dpj;
                                }
                            }
                        }
                    }
                }
                (sse, g)
            })
            .collect();
        let mut g = vec![0.0; total];
        let mut sse = 0.0;
        for (s, b) in blocks {
            sse += s;
            for (a, v) in g.iter_mut().zip(b) {
                *a += v;
            }
        }
        (sse, g)
    }

    /// The linguistic labels of each input's membership functions: ranked by centre (NB ... PB).
    pub fn labels(&self) -> Vec<Vec<String>> {
        self.mfs
            .iter()
            .map(|mfs| {
                let mut order: Vec<usize> = (0..mfs.len()).collect();
                order.sort_by(|&a, &b| mfs[a].centre().total_cmp(&mfs[b].centre()).then(a.cmp(&b)));
                let names = rank_labels(mfs.len());
                let mut out = vec![String::new(); mfs.len()];
                for (rank, &k) in order.iter().enumerate() {
                    out[k] = names[rank].clone();
                }
                out
            })
            .collect()
    }

    /// The rules, one line each: `if x1 is NB and x2 is PS then y = 0.37 x1 + 0.05 x2 + 2.14`
    /// (several outputs separated by `;`).
    pub fn rules_text(&self) -> Vec<String> {
        let labels = self.labels();
        let d = self.inputs.len();
        (0..self.n_rules())
            .map(|r| {
                let ante: Vec<String> = (0..d)
                    .map(|i| format!("{} is {}", self.inputs[i], labels[i][self.rules[r][i]]))
                    .collect();
                let cons: Vec<String> = (0..self.outputs.len())
                    .map(|o| {
                        let p =
                            &self.consequents[(r * self.outputs.len() + o) * (d + 1)..][..d + 1];
                        let mut s = format!("{} =", self.outputs[o]);
                        for (j, c) in p.iter().enumerate() {
                            let value = if j == 0 {
                                format!(" {c:.4}")
                            } else if *c < 0.0 {
                                format!(" - {:.4}", -c)
                            } else {
                                format!(" + {c:.4}")
                            };
                            s.push_str(&value);
                            if j < d {
                                s.push_str(&format!(" {}", self.inputs[j]));
                            }
                        }
                        s
                    })
                    .collect();
                format!("if {} then {}", ante.join(" and "), cons.join("; "))
            })
            .collect()
    }

    /// The model as a TSK [`FuzzySystem`] of the engine (MATLAB's sugeno settings, see
    /// [`FuzzySystem::tsk`]): input terms named by rank, one linear term `r<k>` per rule and
    /// output, each output's default the middle of its range. It evaluates to the same outputs.
    pub fn to_system(&self) -> FuzzySystem {
        let labels = self.labels();
        let mut sys = FuzzySystem::tsk(self.name.clone());
        let d = self.inputs.len();
        for (i, name) in self.inputs.iter().enumerate() {
            sys.inputs.push(Variable {
                name: name.clone(),
                range: self.input_ranges[i],
                terms: self.mfs[i]
                    .iter()
                    .zip(&labels[i])
                    .map(|(p, l)| Term {
                        name: l.clone(),
                        mf: p.mf(),
                    })
                    .collect(),
            });
        }
        for o in 0..self.outputs.len() {
            sys.outputs.push(Output {
                var: Variable {
                    name: self.outputs[o].clone(),
                    range: self.output_ranges[o],
                    terms: (0..self.n_rules())
                        .map(|r| Term {
                            name: format!("r{}", r + 1),
                            mf: Mf::Linear {
                                coefficients: self.consequents
                                    [(r * self.outputs.len() + o) * (d + 1)..][..d + 1]
                                    .to_vec(),
                            },
                        })
                        .collect(),
                },
                default: self.default_output(o),
            });
        }
        for (r, rule) in self.rules.iter().enumerate() {
            sys.rules.push(Rule {
                antecedent: rule.iter().map(|&k| Some(k)).collect(),
                consequent: vec![Some(r); self.outputs.len()],
                weight: 1.0,
                connective: Connective::And,
            });
        }
        sys
    }
}

/// Least squares `min |A X - B|` by QR (Householder, nalgebra), with an SVD of the triangular
/// factor when it is singular.
fn solve_least_squares(
    a: nalgebra::DMatrix<f64>,
    mut b: nalgebra::DMatrix<f64>,
) -> Result<nalgebra::DMatrix<f64>> {
    let p = a.ncols();
    let m = b.ncols();
    if a.nrows() < p {
        // Fewer equations than unknowns: the minimum-norm solution.
        let svd = a.svd(true, true);
        return svd
            .solve(&b, 1e-12)
            .map_err(|e| Error::Other(format!("least squares: {e}")));
    }
    let qr = a.qr();
    qr.q_tr_mul(&mut b);
    let top = b.rows(0, p).into_owned();
    let r = qr.r();
    let max_diag = (0..p).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    let min_diag = (0..p)
        .map(|i| r[(i, i)].abs())
        .fold(f64::INFINITY, f64::min);
    let x = if min_diag > max_diag * 1e-13 {
        r.solve_upper_triangular(&top)
    } else {
        None
    };
    let x = match x {
        Some(x) => x,
        None => r
            .svd(true, true)
            .solve(&top, max_diag * 1e-13)
            .map_err(|e| Error::Other(format!("least squares: {e}")))?,
    };
    if x.iter().any(|v| !v.is_finite()) {
        return Err(Error::Other(format!(
            "least squares gave a non-finite coefficient ({p} unknowns, {m} outputs)"
        )));
    }
    Ok(x)
}

/// The settings of hybrid learning.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HybridParams {
    /// Ridge of the consequents' least squares (MATLAB's recursive least squares, started at
    /// `1e6 I`, implies 1e-6).
    pub ridge: f64,
    /// The initial step size (MATLAB: 0.01).
    pub step_size: f64,
    /// Step-size growth after four consecutive error decreases (MATLAB: 1.1).
    pub increase: f64,
    /// Step-size shrink after two up-down alternations (MATLAB: 0.9).
    pub decrease: f64,
}

impl Default for HybridParams {
    fn default() -> Self {
        Self {
            ridge: 1e-6,
            step_size: 0.01,
            increase: 1.1,
            decrease: 0.9,
        }
    }
}

/// Hybrid learning in progress: the model, the step size and the training errors so far.
///
/// [`Hybrid::start`] is MATLAB's first epoch (least squares on the initial premises, its error);
/// each [`Hybrid::epoch`] adapts the step size to the errors so far, takes a gradient step on
/// the premises of length `step_size` (the gradient normalised, as MATLAB), solves the
/// consequents again and records the error. `E` MATLAB epochs are `start` and `E - 1` epochs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hybrid {
    /// The current model (consequents solved for its premises).
    pub model: TskModel,
    /// The current step size.
    pub step_size: f64,
    /// Epochs made (1 after [`Hybrid::start`]).
    pub epochs: usize,
    /// The training RMSE of the latest epochs, oldest first: the last five, all the step-size
    /// rule looks at (so the state, and a checkpoint, does not grow with the epochs).
    pub recent: Vec<f64>,
    last_increase: usize,
    last_decrease: usize,
}

impl Hybrid {
    /// Solves the consequents of `model` on `train` and records its error (the first epoch).
    pub fn start(mut model: TskModel, train: &Dataset, params: &HybridParams) -> Result<Self> {
        check_params(params)?;
        let sse = model.fit_consequents(train, params.ridge)?;
        let e = (sse / train.y.len() as f64).sqrt();
        Ok(Self {
            model,
            step_size: params.step_size,
            epochs: 1,
            recent: vec![e],
            last_increase: 0,
            last_decrease: 0,
        })
    }

    /// One more epoch; returns its training RMSE.
    pub fn epoch(&mut self, train: &Dataset, params: &HybridParams) -> Result<f64> {
        check_params(params)?;
        self.update_step_size(params);
        let (_, g) = self.model.premise_gradient(train);
        let norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm.is_finite() && norm > 0.0 {
            let mut p = self.model.premise_params();
            for (a, gv) in p.iter_mut().zip(&g) {
                *a -= self.step_size * gv / norm;
            }
            self.model.set_premise_params(&p);
            for (i, mfs) in self.model.mfs.iter_mut().enumerate() {
                let (lo, hi) = self.model.input_ranges[i];
                let floor = 1e-6 * (hi - lo);
                mfs.iter_mut().for_each(|p| p.repair(floor));
            }
        }
        let sse = self.model.fit_consequents(train, params.ridge)?;
        let e = (sse / train.y.len() as f64).sqrt();
        if !e.is_finite() {
            return Err(Error::Other(format!(
                "hybrid learning: epoch {} gave training error {e}",
                self.epochs + 1
            )));
        }
        self.epochs += 1;
        self.recent.push(e);
        if self.recent.len() > 5 {
            self.recent.remove(0);
        }
        Ok(e)
    }

    /// The training RMSE of the latest epoch.
    pub fn error(&self) -> f64 {
        *self.recent.last().expect("start records an error")
    }

    /// MATLAB's rule: x `increase` after four consecutive decreases of the error, x `decrease`
    /// after down-up-down-up, each at most once in four epochs.
    fn update_step_size(&mut self, params: &HybridParams) {
        let k = self.epochs - 1;
        if k < 4 || self.recent.len() < 5 {
            return;
        }
        // recent[j] is the error of epoch k - 4 + j.
        let e = |i: usize| self.recent[i + 4 - k];
        let down = |i: usize| e(i) < e(i - 1);
        let up = |i: usize| e(i) > e(i - 1);
        if k - self.last_decrease >= 4 && down(k - 3) && up(k - 2) && down(k - 1) && up(k) {
            self.step_size *= params.decrease;
            self.last_decrease = k;
        }
        if k - self.last_increase >= 4 && (k - 3..=k).all(down) {
            self.step_size *= params.increase;
            self.last_increase = k;
        }
    }
}

fn check_params(p: &HybridParams) -> Result<()> {
    for (name, v) in [
        ("step_size", p.step_size),
        ("increase", p.increase),
        ("decrease", p.decrease),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::param(name, v, "a positive number"));
        }
    }
    if !(p.ridge.is_finite() && p.ridge >= 0.0) {
        return Err(Error::param("ridge", p.ridge, "a number >= 0"));
    }
    Ok(())
}

/// The RMSE over all outputs and samples.
pub(crate) fn rmse_all(model: &TskModel, data: &Dataset) -> f64 {
    let yhat = model.predict(&data.x);
    rmse(&data.y, &yhat)
}

/// Root mean squared error of `yhat` against `y`.
pub fn rmse(y: &[f64], yhat: &[f64]) -> f64 {
    let n = y.len().max(1) as f64;
    (y.iter()
        .zip(yhat)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        / n)
        .sqrt()
}

fn variance(v: &[f64]) -> f64 {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n
}

/// Variance accounted for, in percent (the paper's eq. 6): `100 (1 - var(y - yhat) / var(y))`;
/// `None` when `y` is constant (the measure is undefined).
pub fn vaf(y: &[f64], yhat: &[f64]) -> Option<f64> {
    let vy = variance(y);
    if vy <= 0.0 || y.len() != yhat.len() {
        return None;
    }
    let r: Vec<f64> = y.iter().zip(yhat).map(|(a, b)| a - b).collect();
    Some(100.0 * (1.0 - variance(&r) / vy))
}

/// Non-dimensional error index: RMSE over the standard deviation of `y`; `None` when `y` is
/// constant.
pub fn ndei(y: &[f64], yhat: &[f64]) -> Option<f64> {
    let sd = variance(y).sqrt();
    (sd > 0.0).then(|| rmse(y, yhat) / sd)
}

/// A model's measures on a data set, per output.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fit {
    /// VAF per output (percent; `None` for a constant output).
    pub vaf: Vec<Option<f64>>,
    /// RMSE per output.
    pub rmse: Vec<f64>,
    /// NDEI per output.
    pub ndei: Vec<Option<f64>>,
}

/// Measures `model` on `data` (whose outputs must be the model's, in order).
pub fn measure(model: &TskModel, data: &Dataset) -> Result<Fit> {
    if data.inputs.len() != model.inputs.len() || data.outputs.len() != model.outputs.len() {
        return Err(Error::Other(format!(
            "the data have {} inputs and {} outputs, the model {} and {}",
            data.inputs.len(),
            data.outputs.len(),
            model.inputs.len(),
            model.outputs.len()
        )));
    }
    let yhat = model.predict(&data.x);
    let m = model.outputs.len();
    let col = |v: &[f64], o: usize| v.iter().skip(o).step_by(m).copied().collect::<Vec<f64>>();
    let mut fit = Fit {
        vaf: Vec::new(),
        rmse: Vec::new(),
        ndei: Vec::new(),
    };
    for o in 0..m {
        let (y, h) = (col(&data.y, o), col(&yhat, o));
        fit.vaf.push(vaf(&y, &h));
        fit.rmse.push(rmse(&y, &h));
        fit.ndei.push(ndei(&y, &h));
    }
    Ok(fit)
}

impl Fit {
    /// `VAF [93.88 80.77] RMSE [0.0123 0.0456]` (as the command line prints it).
    pub fn line(&self) -> String {
        let v: Vec<String> = self
            .vaf
            .iter()
            .map(|v| v.map_or("-".into(), |v| format!("{v:.2}")))
            .collect();
        let r: Vec<String> = self.rmse.iter().map(|v| format!("{v:.6}")).collect();
        format!("VAF [{}] RMSE [{}]", v.join(" "), r.join(" "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hybrid() -> Hybrid {
        let x: Vec<f64> = (0..20).map(|k| k as f64 / 19.0).collect();
        let y: Vec<f64> = x.iter().map(|v| v * v).collect();
        let data = Dataset::new(vec!["x".into()], vec!["y".into()], x, y).unwrap();
        let model = TskModel::grid(&data, 2, MfShape::Bell).unwrap();
        Hybrid::start(model, &data, &HybridParams::default()).unwrap()
    }

    /// Feeds the errors of epochs 1, 2, ... into the step-size rule as `epoch` would.
    fn step_sizes(errors: &[f64]) -> Vec<f64> {
        let mut h = hybrid();
        h.recent = vec![errors[0]];
        let mut out = vec![h.step_size];
        for &e in &errors[1..] {
            h.update_step_size(&HybridParams::default());
            h.epochs += 1;
            h.recent.push(e);
            if h.recent.len() > 5 {
                h.recent.remove(0);
            }
            out.push(h.step_size);
        }
        h.update_step_size(&HybridParams::default());
        out.push(h.step_size);
        out
    }

    #[test]
    fn step_size_grows_after_four_decreases_and_shrinks_after_two_alternations() {
        // Steady decrease: x1.1 once the fifth error is in, then again four epochs later.
        let s = step_sizes(&[9.0, 8.0, 7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0]);
        assert_eq!(s[..5], [0.01; 5]);
        assert!((s[5] - 0.011).abs() < 1e-15, "{s:?}");
        assert!(
            (s[8] - 0.011).abs() < 1e-15 && (s[9] - 0.0121).abs() < 1e-15,
            "{s:?}"
        );
        // Down, up, down, up: x0.9.
        let s = step_sizes(&[5.0, 4.0, 4.5, 3.0, 3.5]);
        assert!((s[5] - 0.009).abs() < 1e-15, "{s:?}");
        // Neither pattern: unchanged.
        let s = step_sizes(&[5.0, 4.0, 4.0, 3.0, 2.0, 2.5]);
        assert!(s.iter().all(|v| *v == 0.01), "{s:?}");
    }
}
