//! CMA-ES: the covariance matrix adaptation evolution strategy, as in Hansen's tutorial "The CMA
//! Evolution Strategy: A Tutorial" (2016), with optional IPOP restarts (Auger and Hansen, "A
//! Restart CMA Evolution Strategy With Increasing Population Size", 2005).
//!
//! Each generation samples `lambda` points `x_k = m + sigma B D z_k` (`z_k` standard normal,
//! `C = B D^2 B^T`), ranks them, and moves the mean to the weighted recombination of the best
//! `mu = lambda / 2`. The step size follows cumulative step-size adaptation (the conjugate
//! evolution path `p_sigma`); the covariance matrix takes the rank-one update (the evolution path
//! `p_c`, with the tutorial's stall of `p_c` when `||p_sigma||` is large, `h_sigma`) and the
//! rank-mu update with the tutorial's negative weights for the worst `lambda - mu` points (the
//! active update, as in pycma's default), their steps rescaled to the length `sqrt(n)` in the
//! metric of `C`. The eigendecomposition of `C` (nalgebra's symmetric eigensolver) is redone only
//! when `lambda / ((c_1 + c_mu) n 10)` evaluations have passed since the last, as the tutorial
//! advises: every generation in small dimensions, rarely in large ones.
//!
//! **Stopping** (the tutorial's, with its defaults): `tolfun` (the best values of the last
//! `10 + ceil(30 n / lambda)` generations and all of this generation's lie within `tol_fun`),
//! `tolx` (every `sigma |p_c,i|` and `sigma sqrt(C_ii)` below `tol_x`), `noeffectaxis` (a step of
//! `0.1 sigma` along the principal axis `g mod n` leaves the mean unchanged), `noeffectcoord`
//! (a step of `0.2 sigma sqrt(C_ii)` along a coordinate does), `conditioncov` (the condition
//! number of `C` above `1e14`). A flat generation (the best and the `ceil(0.7 lambda)`-th value
//! equal) widens the step size by `exp(0.2 + c_sigma / d_sigma)`, as the tutorial does.
//!
//! **Restarts** (IPOP): when a criterion holds and restarts are left, the next generation starts
//! afresh with `lambda` multiplied by `increase` (2 by default), the step size reset and the mean
//! drawn uniformly from the box (or reset to the initial mean when there is no box); the run's
//! generation and evaluation counts go on. With no restart left the evolver is
//! [`finished`](super::Evolver::finished) and the run stops with
//! [`Stopped::Converged`](crate::Stopped::Converged).
//!
//! **Bounds**: with a box, a sample `x` is evaluated at its projection `p(x)` onto the box and
//! ranked by `f(p(x)) + ||x - p(x)||^2` (a maximised score by `f(p(x)) - ||x - p(x)||^2`), while
//! the update uses `x` itself; so the distribution is drawn back into the box and every reported
//! score, best individual and log line is of a point inside it.
//!
//! The whole state (mean, step size, `C`, `B`, `D`, both paths, the population size, the restart
//! and generation counts, the history of best values) is [`CmaState`], in the checkpoint with the
//! run's generator: a resumed run is bit-identical to an uninterrupted one. The samples are drawn
//! from the master generator and only their evaluation is parallel (one seed per sample, as the
//! GA's), so the result does not depend on the thread count. Nor on the machine: the normals come
//! from Marsaglia's polar method, and every `exp` and `ln` is the port of glibc's that SBX uses,
//! whatever the C library; products are matrix-vector ones (nalgebra's products of larger
//! dynamic matrices pick a kernel by the CPU, FMA or not).

use std::collections::VecDeque;
use std::sync::Mutex;

use animat_arenas::Arena;
use animat_genomes::{Objective, RealVector, Stats, exp, ln};
use nalgebra::{DMatrix, DVector};
use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::batch::{Batch, Split};
use super::{Evolver, Report};
use crate::rng::{self, MasterRng};
use crate::{Error, Result};

/// The settings of a [`CmaEs`] run (the `[cmaes]` table of an experiment file).
#[derive(Clone, Debug, PartialEq)]
pub struct CmaParams {
    /// The initial mean (one value per coordinate).
    pub mean: Vec<f64>,
    /// The initial step size `sigma_0` (positive).
    pub sigma: f64,
    /// The population size `lambda` of the first run (`None`: `4 + floor(3 ln n)`).
    pub population: Option<usize>,
    /// The box `[low, high]` of every coordinate, if the search is bounded (see the module's
    /// bounds rule).
    pub bounds: Option<(f64, f64)>,
    /// IPOP restarts allowed after the first run (0: none).
    pub restarts: u32,
    /// The factor of the population size at each restart (IPOP: 2).
    pub increase: f64,
    /// `tolfun`: the range of recent best values below which a run has converged (1e-12).
    pub tol_fun: f64,
    /// `tolx`: the step below which a run has converged (`None`: `1e-12 sigma_0`).
    pub tol_x: Option<f64>,
    /// `conditioncov`: the condition number of `C` above which a run stops (1e14).
    pub max_condition: f64,
    /// `maxfevals`: the evaluations (all restarts together) after which the evolver is finished
    /// (`None`: no limit but the run's generations).
    pub max_evaluations: Option<u64>,
    /// How evaluations are split over the threads.
    pub split: Split,
}

impl CmaParams {
    /// The tutorial's defaults around a mean and a step size: no box, no restart.
    pub fn new(mean: Vec<f64>, sigma: f64) -> Self {
        Self {
            mean,
            sigma,
            population: None,
            bounds: None,
            restarts: 0,
            increase: 2.0,
            tol_fun: 1e-12,
            tol_x: None,
            max_condition: 1e14,
            max_evaluations: None,
            split: Split::Auto,
        }
    }

    /// The default population size for `n` coordinates: `4 + floor(3 ln n)`.
    pub fn default_population(n: usize) -> usize {
        4 + (3.0 * ln(n as f64)).floor() as usize
    }

    /// Refuses settings the algorithm cannot run with, naming the field (`mean`, `sigma`, ...).
    pub fn check(&self) -> Result<()> {
        let n = self.mean.len();
        if n == 0 {
            return Err(Error::param("mean", "[]", "at least one coordinate"));
        }
        if let Some(x) = self.mean.iter().find(|x| !x.is_finite()) {
            return Err(Error::param("mean", x, "finite numbers"));
        }
        if !(self.sigma.is_finite() && self.sigma > 0.0) {
            return Err(Error::param("sigma", self.sigma, "a positive number"));
        }
        if let Some(l) = self.population
            && l < 2
        {
            return Err(Error::param("population", l, "at least 2"));
        }
        if self.max_evaluations == Some(0) {
            return Err(Error::param("max_evaluations", 0, "at least 1"));
        }
        if let Some((lo, hi)) = self.bounds {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::param(
                    "bounds",
                    format!("[{lo}, {hi}]"),
                    "finite, low below high",
                ));
            }
            if let Some(x) = self.mean.iter().find(|x| !(lo..=hi).contains(*x)) {
                return Err(Error::param(
                    "mean",
                    x,
                    &format!("inside the box [{lo}, {hi}]"),
                ));
            }
        }
        if !(self.increase.is_finite() && self.increase >= 1.0) {
            return Err(Error::param("increase", self.increase, "at least 1"));
        }
        if !(self.tol_fun.is_finite() && self.tol_fun >= 0.0) {
            return Err(Error::param("tol_fun", self.tol_fun, "a number >= 0"));
        }
        if let Some(t) = self.tol_x
            && !(t.is_finite() && t >= 0.0)
        {
            return Err(Error::param("tol_x", t, "a number >= 0"));
        }
        if !(self.max_condition.is_finite() && self.max_condition > 1.0) {
            return Err(Error::param("max_condition", self.max_condition, "above 1"));
        }
        Ok(())
    }
}

/// The strategy constants of one population size (the tutorial's Table 1 with its negative
/// weights), derived from `n` and `lambda` and never stored.
#[derive(Clone, Debug)]
struct Strategy {
    lambda: usize,
    mu: usize,
    /// All `lambda` weights: positive for the best `mu` (summing to 1), negative after.
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    /// `E||N(0, I)||`.
    chi_n: f64,
    /// Generations between eigendecompositions.
    eigen_gap: u64,
}

impl Strategy {
    fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| ln((lambda as f64 + 1.0) / 2.0) - ln(i as f64))
            .collect();
        let (pos, neg) = raw.split_at(mu);
        let sum_pos: f64 = pos.iter().sum();
        let mu_eff = sum_pos * sum_pos / pos.iter().map(|w| w * w).sum::<f64>();
        let sum_neg: f64 = neg.iter().filter(|w| **w < 0.0).map(|w| -w).sum();
        let sq_neg: f64 = neg.iter().filter(|w| **w < 0.0).map(|w| w * w).sum();
        let mu_eff_neg = if sq_neg > 0.0 {
            sum_neg * sum_neg / sq_neg
        } else {
            0.0
        };
        let alpha_cov = 2.0;
        let c_1 = alpha_cov / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu = (1.0 - c_1).min(
            alpha_cov * (0.25 + mu_eff - 2.0 + 1.0 / mu_eff)
                / ((nf + 2.0).powi(2) + alpha_cov * mu_eff / 2.0),
        );
        let c_mu = c_mu.max(0.0);
        let alpha_mu_neg = 1.0 + c_1 / c_mu.max(f64::MIN_POSITIVE);
        let alpha_mu_eff_neg = 1.0 + 2.0 * mu_eff_neg / (mu_eff + 2.0);
        let alpha_posdef_neg = (1.0 - c_1 - c_mu) / (nf * c_mu.max(f64::MIN_POSITIVE));
        let neg_scale = alpha_mu_neg.min(alpha_mu_eff_neg).min(alpha_posdef_neg);
        let weights = raw
            .iter()
            .map(|&w| {
                if w >= 0.0 {
                    w / sum_pos
                } else {
                    neg_scale * w / sum_neg
                }
            })
            .collect();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let eigen_gap = (1.0 / ((c_1 + c_mu) * nf * 10.0)).floor().max(1.0) as u64;
        Self {
            lambda,
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            eigen_gap,
        }
    }
}

/// Everything of a CMA-ES run that changes: what a checkpoint holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CmaState {
    /// The mean `m`.
    pub mean: DVector<f64>,
    /// The step size `sigma`.
    pub sigma: f64,
    /// The covariance matrix `C`.
    pub c: DMatrix<f64>,
    /// The eigenvectors of `C` at its last decomposition (columns).
    pub b: DMatrix<f64>,
    /// The square roots of `C`'s eigenvalues at its last decomposition.
    pub d: DVector<f64>,
    /// The conjugate evolution path `p_sigma`.
    pub p_sigma: DVector<f64>,
    /// The evolution path `p_c`.
    pub p_c: DVector<f64>,
    /// The population size of the current run.
    pub lambda: usize,
    /// Restarts done so far.
    pub restarts: u32,
    /// Generations of the current run (since its last restart).
    pub generation: u64,
    /// The generation of the current run at which `C` was last decomposed.
    pub eigen_at: u64,
    /// The best value of each of the current run's recent generations, newest last.
    pub history: VecDeque<f64>,
    /// The stopping criterion that held at the end of the last generation, if any: the next
    /// generation restarts, or (with no restart left) the run is over.
    pub stop: Option<String>,
    /// Evaluations of all runs so far (restarts included).
    pub evaluations: u64,
}

/// What a generation needs besides the state, kept between generations so that it allocates
/// little: the normals, the samples, the points evaluated, the seeds and the ranking. None of it is state: a resumed run starts with empty buffers and gives the same results.
#[derive(Debug, Default)]
struct Scratch {
    z: DMatrix<f64>,
    y: DMatrix<f64>,
    points: Vec<f64>,
    seeds: Vec<u64>,
    order: Vec<usize>,
}

/// The CMA-ES evolver minimising (or maximising) an arena over real vectors.
#[derive(Debug)]
pub struct CmaEs<A> {
    params: CmaParams,
    arena: A,
    objective: Objective,
    batch: Batch,
    /// The strategy of the first run and of every restart's population size.
    strategies: Vec<Strategy>,
    scratch: Mutex<Vec<Scratch>>,
}

impl<A: Arena<[f64]>> CmaEs<A> {
    /// CMA-ES on `arena` with `params` (checked here).
    pub fn new(params: CmaParams, arena: A) -> Result<Self> {
        params.check()?;
        let objective = super::objective_of(&arena);
        let n = params.mean.len();
        let mut lambda = params
            .population
            .unwrap_or_else(|| CmaParams::default_population(n));
        let mut strategies = Vec::new();
        for _ in 0..=params.restarts {
            strategies.push(Strategy::new(n, lambda));
            lambda = next_population(lambda, params.increase);
        }
        Ok(Self {
            batch: Batch::new(params.split),
            params,
            arena,
            objective,
            strategies,
            scratch: Mutex::new(Vec::new()),
        })
    }

    /// The settings.
    pub fn params(&self) -> &CmaParams {
        &self.params
    }

    fn dims(&self) -> usize {
        self.params.mean.len()
    }

    /// A fresh run of population `lambda` around `mean`.
    fn fresh(&self, mean: DVector<f64>, lambda: usize, restarts: u32) -> CmaState {
        let n = self.dims();
        CmaState {
            mean,
            sigma: self.params.sigma,
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            lambda,
            restarts,
            generation: 0,
            eigen_at: 0,
            history: VecDeque::new(),
            stop: None,
            evaluations: 0,
        }
    }

    /// The next run after a restart: population times `increase`, the mean drawn from the box
    /// (the initial mean without one).
    fn restart(&self, state: &CmaState, rng: &mut MasterRng) -> CmaState {
        let lambda = next_population(state.lambda, self.params.increase);
        let mean = match self.params.bounds {
            Some((lo, hi)) => DVector::from_iterator(
                self.dims(),
                (0..self.dims()).map(|_| rng.random_range(lo..=hi)),
            ),
            None => DVector::from_column_slice(&self.params.mean),
        };
        let mut next = self.fresh(mean, lambda, state.restarts + 1);
        next.evaluations = state.evaluations;
        next
    }

    /// The strategy of the current run's population size: precomputed for every restart.
    fn strategy(&self, s: &CmaState) -> std::borrow::Cow<'_, Strategy> {
        match self.strategies.get(s.restarts as usize) {
            Some(st) if st.lambda == s.lambda => std::borrow::Cow::Borrowed(st),
            _ => std::borrow::Cow::Owned(Strategy::new(self.dims(), s.lambda)),
        }
    }

    /// One generation of the current run: sample, evaluate, update, test the stopping criteria.
    fn generation(
        &self,
        s: &mut CmaState,
        gen_no: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<RealVector>> {
        let n = self.dims();
        let st = self.strategy(s);
        let lambda = st.lambda;
        let mut scratch = self
            .scratch
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .pop()
            .unwrap_or_default();
        let Scratch {
            z,
            y,
            points,
            seeds,
            order,
        } = &mut scratch;
        // Samples y_k = B D z_k (the columns of Y = B D Z) and x_k = m + sigma y_k, the normals
        // drawn in order from the master generator.
        if z.shape() != (n, lambda) {
            *z = DMatrix::zeros(n, lambda);
            *y = DMatrix::zeros(n, lambda);
        }
        normals(rng, z.as_mut_slice());
        for mut col in z.column_iter_mut() {
            col.component_mul_assign(&s.d);
        }
        // Column by column: nalgebra's matrix product of larger dynamic matrices goes through
        // a kernel chosen by the CPU at run time (FMA or not), whose bits differ between machines.
        for (mut yk, zk) in y.column_iter_mut().zip(z.column_iter()) {
            yk.gemv(1.0, &s.b, &zk, 0.0);
        }
        // The points evaluated (inside the box) and how far outside each sample was.
        points.clear();
        let mut excess = vec![0.0; lambda];
        for (k, col) in y.column_iter().enumerate() {
            for (m, v) in s.mean.iter().zip(col.iter()) {
                let x = m + s.sigma * v;
                let p = match self.params.bounds {
                    Some((lo, hi)) => x.clamp(lo, hi),
                    None => x,
                };
                excess[k] += (x - p) * (x - p);
                points.push(p);
            }
        }
        rng::seeds(rng, lambda, seeds);
        let points: &[f64] = points;
        let chunks: Vec<&[f64]> = points.chunks_exact(n).collect();
        let scores = if self.arena.batched() {
            super::scores_at_once(&self.arena, &chunks, gen_no, 0)?
        } else {
            self.batch.evaluate(&chunks, seeds, |i, x, r| {
                super::finite(self.arena.evaluate(x, r)?, gen_no, i)
            })?
        };
        // Ranked by the penalised value, as a cost (smaller first); ties by index.
        let sign = match self.objective {
            Objective::Minimize => 1.0,
            Objective::Maximize => -1.0,
        };
        let ranked: Vec<f64> = scores
            .iter()
            .zip(&excess)
            .map(|(f, e)| sign * f + e)
            .collect();
        order.clear();
        order.extend(0..lambda);
        order.sort_by(|&a, &b| ranked[a].total_cmp(&ranked[b]).then(a.cmp(&b)));

        // Mean: m += sigma <y>_w (c_m = 1).
        let mut y_w = DVector::zeros(n);
        for (k, &i) in order.iter().take(st.mu).enumerate() {
            y_w.axpy(st.weights[k], &y.column(i), 1.0);
        }
        s.mean.axpy(s.sigma, &y_w, 1.0);
        // Step size: p_sigma with C^{-1/2} <y>_w = B D^{-1} B^T <y>_w.
        // D^{-1} B^T v into `t`: C^{-1/2} v is B t, and its length is t's (B is orthogonal).
        let mut t = DVector::zeros(n);
        t.gemv_tr(1.0, &s.b, &y_w, 0.0);
        t.component_div_assign(&s.d);
        let cs = st.c_sigma;
        s.p_sigma.scale_mut(1.0 - cs);
        s.p_sigma
            .gemv((cs * (2.0 - cs) * st.mu_eff).sqrt(), &s.b, &t, 1.0);
        let ps_norm = s.p_sigma.norm();
        let g1 = (s.generation + 1) as f64;
        let h_sigma = ps_norm / (1.0 - exp(2.0 * g1 * ln(1.0 - cs))).sqrt()
            < (1.4 + 2.0 / (n as f64 + 1.0)) * st.chi_n;
        let cc = st.c_c;
        s.p_c.scale_mut(1.0 - cc);
        if h_sigma {
            s.p_c.axpy((cc * (2.0 - cc) * st.mu_eff).sqrt(), &y_w, 1.0);
        }
        // Covariance: rank one and rank mu (C += c_mu Y W Y^T, W the weights by rank), the
        // negative weights' steps rescaled to length sqrt(n) in the metric of C.
        let sum_w: f64 = st.weights.iter().sum();
        let delta = if h_sigma { 0.0 } else { cc * (2.0 - cc) };
        let keep = 1.0 + st.c_1 * delta - st.c_1 - st.c_mu * sum_w;
        s.c.scale_mut(keep);
        s.c.ger(st.c_1, &s.p_c, &s.p_c, 1.0);
        for (k, &i) in order.iter().enumerate() {
            let mut w = st.weights[k];
            if w < 0.0 {
                t.gemv_tr(1.0, &s.b, &y.column(i), 0.0);
                t.component_div_assign(&s.d);
                let len2 = t.norm_squared();
                if len2 > 0.0 {
                    w *= n as f64 / len2;
                }
            }
            if w != 0.0 {
                s.c.ger(st.c_mu * w, &y.column(i), &y.column(i), 1.0);
            }
        }
        s.sigma *= exp((cs / st.d_sigma) * (ps_norm / st.chi_n - 1.0));
        // A flat generation: widen the step size (the tutorial's escape).
        let flat_at = ((0.7 * lambda as f64).ceil() as usize).clamp(1, lambda) - 1;
        if ranked[order[0]] == ranked[order[flat_at]] {
            s.sigma *= exp(0.2 + cs / st.d_sigma);
        }
        s.generation += 1;
        s.evaluations += lambda as u64;
        let mut broken = false;
        if s.generation - s.eigen_at >= st.eigen_gap {
            broken = !self.decompose(s);
        }

        // The history of best values, for tolfun.
        let window = 10 + (30.0 * n as f64 / lambda as f64).ceil() as usize;
        s.history.push_back(ranked[order[0]]);
        while s.history.len() > window {
            s.history.pop_front();
        }
        s.stop = if broken {
            Some("the covariance matrix lost its positive definiteness".into())
        } else {
            self.criterion(s, &ranked, window, gen_no)
        };

        let best = order[0];
        let champion = RealVector {
            values: chunks[best].to_vec(),
        };
        drop(chunks);
        self.scratch
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(scratch);
        Ok(Report {
            stats: Stats::of(&scores, self.objective),
            evaluations: lambda as u64,
            champion: Some((scores[best], champion)),
            extra: vec![
                ("sigma".to_string(), s.sigma),
                ("lambda".to_string(), lambda as f64),
                ("restarts".to_string(), s.restarts as f64),
                ("axis_ratio".to_string(), axis_ratio(&s.d)),
            ],
        })
    }

    /// Decomposes `C` (symmetrised) into `B` and `D`; false when an eigenvalue is not positive
    /// or not finite.
    fn decompose(&self, s: &mut CmaState) -> bool {
        let n = s.c.nrows();
        for j in 0..n {
            for i in 0..j {
                let v = 0.5 * (s.c[(i, j)] + s.c[(j, i)]);
                s.c[(i, j)] = v;
                s.c[(j, i)] = v;
            }
        }
        if s.c.iter().any(|v| !v.is_finite()) {
            return false;
        }
        let eig = nalgebra::SymmetricEigen::new(s.c.clone());
        if eig.eigenvalues.iter().any(|&l| !(l > 0.0 && l.is_finite())) {
            return false;
        }
        s.d = eig.eigenvalues.map(f64::sqrt);
        s.b = eig.eigenvectors;
        s.eigen_at = s.generation;
        true
    }

    /// The first of the tutorial's stopping criteria that holds, by name.
    fn criterion(
        &self,
        s: &CmaState,
        ranked: &[f64],
        window: usize,
        gen_no: u64,
    ) -> Option<String> {
        let n = self.dims();
        let p = &self.params;
        let range = |v: &mut dyn Iterator<Item = f64>| {
            let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
            hi - lo
        };
        if s.history.len() >= window
            && range(&mut s.history.iter().copied()) < p.tol_fun
            && range(&mut ranked.iter().copied()) < p.tol_fun
        {
            return Some("tolfun".into());
        }
        let tol_x = p.tol_x.unwrap_or(1e-12 * p.sigma);
        if (0..n).all(|i| s.sigma * s.p_c[i].abs() < tol_x && s.sigma * s.c[(i, i)].sqrt() < tol_x)
        {
            return Some("tolx".into());
        }
        let axis = (gen_no % n as u64) as usize;
        let step = 0.1 * s.sigma * s.d[axis];
        if (0..n).all(|i| s.mean[i] + step * s.b[(i, axis)] == s.mean[i]) {
            return Some("noeffectaxis".into());
        }
        if (0..n).any(|i| s.mean[i] + 0.2 * s.sigma * s.c[(i, i)].sqrt() == s.mean[i]) {
            return Some("noeffectcoord".into());
        }
        let ratio = axis_ratio(&s.d);
        if ratio * ratio > p.max_condition {
            return Some("conditioncov".into());
        }
        None
    }
}

/// Fills `out` with standard normal numbers from `rng` by Marsaglia's polar method, pairs in
/// order: only uniform numbers, a square root and [`ln`] (glibc's bits on any machine), so the
/// samples do not depend on the C library or the CPU (rand_distr's ziggurat calls the platform's
/// `exp` and `ln` in its rare branches).
fn normals(rng: &mut MasterRng, out: &mut [f64]) {
    let mut k = 0;
    while k < out.len() {
        let (u, v, q) = loop {
            let u = 2.0 * rng.random::<f64>() - 1.0;
            let v = 2.0 * rng.random::<f64>() - 1.0;
            let q = u * u + v * v;
            if q > 0.0 && q < 1.0 {
                break (u, v, q);
            }
        };
        let f = (-2.0 * ln(q) / q).sqrt();
        out[k] = u * f;
        if k + 1 < out.len() {
            out[k + 1] = v * f;
        }
        k += 2;
    }
}

/// The population size after a restart: `lambda` times `increase`, and at least one more.
fn next_population(lambda: usize, increase: f64) -> usize {
    (((lambda as f64) * increase).round() as usize).max(lambda + 1)
}

/// The ratio of the longest principal axis of `C` to the shortest (`max d / min d`).
fn axis_ratio(d: &DVector<f64>) -> f64 {
    d.max() / d.min()
}

impl<A: Arena<[f64]>> Evolver for CmaEs<A> {
    type State = CmaState;
    type Best = RealVector;

    fn objective(&self) -> Objective {
        self.objective
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(CmaState, Report<RealVector>)> {
        let n = self.dims();
        let lambda = self
            .params
            .population
            .unwrap_or_else(|| CmaParams::default_population(n));
        let mut state = self.fresh(DVector::from_column_slice(&self.params.mean), lambda, 0);
        let report = self.generation(&mut state, 0, rng)?;
        Ok((state, report))
    }

    fn step(
        &self,
        state: &mut CmaState,
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<RealVector>> {
        if let Some(why) = self.finished(state) {
            return Err(Error::Other(format!("{why}: nothing more to do")));
        }
        if state.stop.is_some() {
            if state.restarts >= self.params.restarts {
                return Err(Error::Other(format!(
                    "CMA-ES has converged ({}) with no restart left",
                    state.stop.as_deref().unwrap_or_default()
                )));
            }
            *state = self.restart(state, rng);
        }
        self.generation(state, generation, rng)
    }

    fn finished(&self, state: &CmaState) -> Option<String> {
        if let Some(max) = self.params.max_evaluations
            && state.evaluations >= max
        {
            return Some(format!("CMA-ES reached max_evaluations ({max})"));
        }
        state
            .stop
            .as_ref()
            .filter(|_| state.restarts >= self.params.restarts)
            .map(|why| format!("CMA-ES converged: {why}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use animat_arenas::{Rastrigin, Rosenbrock, Sphere};
    use rand::Rng;
    use rand_distr::StandardNormal;

    fn run<A: Arena<[f64]>>(es: &CmaEs<A>, seed: u64, target: f64, max_gens: u64) -> (u64, f64) {
        let mut rng = rng::master(seed);
        let (mut s, r) = es.init(&mut rng).unwrap();
        let mut evals = r.evaluations;
        let mut best = r.stats.best;
        let mut g = 0;
        while best > target && g < max_gens && es.finished(&s).is_none() {
            g += 1;
            let r = es.step(&mut s, g, &mut rng).unwrap();
            evals += r.evaluations;
            best = best.min(r.stats.best);
        }
        (evals, best)
    }

    #[test]
    fn the_strategy_constants_are_the_tutorials() {
        // n = 10: lambda 10, mu 5, the positive weights sum to 1; mu_eff about 3.17.
        let st = Strategy::new(10, 10);
        assert_eq!((st.lambda, st.mu), (10, 5));
        let pos: f64 = st.weights[..5].iter().sum();
        assert!((pos - 1.0).abs() < 1e-12);
        assert!((st.mu_eff - 3.1672).abs() < 1e-3, "{}", st.mu_eff);
        assert!(st.weights[5..].iter().all(|w| *w <= 0.0));
        assert!(st.weights.windows(2).all(|w| w[0] >= w[1]));
        // c_1 = 2 / ((n + 1.3)^2 + mu_eff).
        assert!((st.c_1 - 2.0 / (11.3f64.powi(2) + st.mu_eff)).abs() < 1e-15);
        assert!(st.c_1 + st.c_mu <= 1.0);
    }

    #[test]
    fn sphere_converges_linearly_and_the_run_is_reproducible() {
        let es = CmaEs::new(CmaParams::new(vec![3.0; 10], 2.0), Sphere::new(10)).unwrap();
        let (evals, best) = run(&es, 1, 1e-8, 10_000);
        assert!(best <= 1e-8, "{best}");
        // pycma needs about 1 460 evaluations here; a wrong update needs many more or never
        // gets there.
        assert!((1000..2200).contains(&evals), "{evals}");
        assert_eq!(run(&es, 1, 1e-8, 10_000), (evals, best));
    }

    #[test]
    fn rosenbrock_is_solved() {
        let es = CmaEs::new(CmaParams::new(vec![3.0; 10], 2.0), Rosenbrock::new(10)).unwrap();
        let (evals, best) = run(&es, 2, 1e-8, 20_000);
        assert!(best <= 1e-8, "{best} after {evals}");
    }

    /// On an ellipsoid rotated by a random orthogonal matrix, `C` learns the inverse Hessian:
    /// the condition number of `C H` (H the Hessian) approaches 1 from about 1e4.
    #[test]
    fn the_covariance_learns_a_rotated_ellipsoid() {
        struct Rotated {
            h: DMatrix<f64>,
        }
        impl Arena<[f64]> for Rotated {
            fn evaluate<R: Rng + ?Sized>(
                &self,
                x: &[f64],
                _: &mut R,
            ) -> std::result::Result<f64, animat_arenas::ArenaError> {
                let v = DVector::from_column_slice(x);
                Ok((v.transpose() * &self.h * &v)[(0, 0)])
            }
            fn lower_is_better(&self) -> bool {
                true
            }
        }
        let n = 6;
        let mut r = rng::master(5);
        let a = DMatrix::from_fn(n, n, |_, _| r.sample::<f64, _>(StandardNormal));
        let q = a.qr().q();
        let diag = DMatrix::from_diagonal(&DVector::from_fn(n, |i, _| {
            10f64.powf(4.0 * i as f64 / (n - 1) as f64)
        }));
        let h = &q * diag * q.transpose();
        let cond = |m: &DMatrix<f64>| {
            let s = m.clone().svd(false, false).singular_values;
            s.max() / s.min()
        };
        assert!(cond(&h) > 9e3);
        let es = CmaEs::new(CmaParams::new(vec![1.0; n], 1.0), Rotated { h: h.clone() }).unwrap();
        let mut rng = rng::master(3);
        let (mut s, _) = es.init(&mut rng).unwrap();
        let mut g = 0;
        while es.finished(&s).is_none() && g < 2000 {
            g += 1;
            es.step(&mut s, g, &mut rng).unwrap();
        }
        assert!(g > 100, "converged after {g} generations");
        // The eigenvalues of C H are those of the symmetric (B D)^T H (B D).
        let bd = &s.b * DMatrix::from_diagonal(&s.d);
        let m = bd.transpose() * &h * &bd;
        let e = nalgebra::SymmetricEigen::new(m).eigenvalues;
        let ratio = e.max() / e.min();
        assert!(
            ratio < 10.0,
            "condition of C H: {ratio} after {g} generations"
        );
    }

    #[test]
    fn ipop_restarts_double_the_population_and_stop_when_none_is_left() {
        let mut p = CmaParams::new(vec![2.0; 4], 1.0);
        p.bounds = Some(Rastrigin::BOX);
        p.restarts = 2;
        p.tol_fun = 1e-3;
        let es = CmaEs::new(p, Rastrigin::new(4)).unwrap();
        let mut rng = rng::master(9);
        let (mut s, _) = es.init(&mut rng).unwrap();
        let mut lambdas = vec![s.lambda];
        let mut g = 0;
        while es.finished(&s).is_none() {
            g += 1;
            es.step(&mut s, g, &mut rng).unwrap();
            if lambdas.last() != Some(&s.lambda) {
                lambdas.push(s.lambda);
            }
            assert!(g < 100_000);
        }
        assert_eq!(lambdas, vec![8, 16, 32]);
        assert_eq!(s.restarts, 2);
        assert!(es.step(&mut s, g + 1, &mut rng).is_err());
    }

    #[test]
    fn bounded_samples_are_evaluated_inside_the_box() {
        let mut p = CmaParams::new(vec![5.0; 3], 3.0);
        p.bounds = Some(Rastrigin::BOX);
        let es = CmaEs::new(p, Rastrigin::new(3)).unwrap();
        let mut rng = rng::master(1);
        let (mut s, r) = es.init(&mut rng).unwrap();
        let inside = |r: &Report<RealVector>| {
            r.champion
                .as_ref()
                .unwrap()
                .1
                .values
                .iter()
                .all(|v| (-5.12..=5.12).contains(v))
        };
        assert!(inside(&r));
        for g in 1..50 {
            assert!(inside(&es.step(&mut s, g, &mut rng).unwrap()));
        }
    }

    #[test]
    fn bad_settings_are_refused_by_field() {
        let bad = |f: &dyn Fn(&mut CmaParams), field: &str| {
            let mut p = CmaParams::new(vec![0.0; 2], 1.0);
            f(&mut p);
            let e = CmaEs::new(p, Sphere::new(2)).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        };
        bad(&|p| p.sigma = 0.0, "sigma");
        bad(&|p| p.sigma = f64::NAN, "sigma");
        bad(&|p| p.mean.clear(), "mean");
        bad(&|p| p.population = Some(1), "population");
        bad(&|p| p.bounds = Some((1.0, -1.0)), "bounds");
        bad(
            &|p| {
                p.bounds = Some((1.0, 2.0));
            },
            "mean",
        );
        bad(&|p| p.increase = 0.5, "increase");
    }
}
