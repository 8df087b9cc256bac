//! Policy-gradient reinforcement learning after Kohl and Stone (2004), as an [`Evolver`]: one
//! iteration scores `policies` perturbations of the parameter vector and steps along the
//! normalised estimated gradient.
//!
//! Per iteration, each of the `t` policies is `theta + Delta_j` with every `Delta_ji` drawn
//! uniformly from `{-eps_i, 0, +eps_i}`; the policies are scored (a cost: smaller is better)
//! in parallel through a [`Batch`] with one seed each, so the result does not depend on the
//! thread count. Per dimension the scores are averaged over the three groups; `A_i = 0` when the
//! unmoved group is best (or empty), else `A_i = avg(+eps) - avg(-eps)`, the groups taken from
//! the policies as projected ([`applied_signs`]: a step clamped back to theta at a bound counts
//! in the unmoved group); at a bound, where one moved group is empty, the one-sided difference
//! `avg(+eps) - avg(0)` or `avg(0) - avg(-eps)` (so a core can leave the bound it starts on);
//! theta moves by
//! `-eta * A / |A|` (per dimension scaled by `eps_i / max eps`, so that `eta` is in the units of
//! the largest perturbation) and is then projected by the objective (clamps, order).
//!
//! **Curriculum**: the objective may have stages ([`PgrlObjective::stages`], the walker's step
//! lengths): the state holds the stage and the iterations done in it; when a stage's iterations
//! are done, theta is carried to the next one (its cost there is logged once as `carried_cost`),
//! and the last stage goes on for as long as the run does.
//!
//! **Consecutive episodes**: an objective may score an iteration's policies one after the other
//! on one episode ([`PgrlObjective::cost_in_sequence`], the walker's consecutive strides of one
//! walk) instead of in parallel from the same kind of start.

use animat_genomes::{Objective, Stats};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::evolve::{Batch, Evolver, Report, Split};
use crate::rng::{self, MasterRng, WorkerRng};
use crate::{Error, Result};

/// What PGRL minimises: a stochastic cost of a parameter vector.
pub trait PgrlObjective: Sync {
    /// The cost of `theta` in curriculum stage `stage`, drawing only from `rng`.
    fn cost(&self, theta: &[f64], stage: usize, rng: &mut WorkerRng) -> Result<f64>;
    /// Makes `theta` admissible after a move (clamps, ordering); nothing by default.
    fn project(&self, theta: &mut [f64]) {
        let _ = theta;
    }
    /// The curriculum: iterations per stage, in order (at least one stage; the last goes on past
    /// its count). By default one stage.
    fn stages(&self) -> Vec<u64> {
        vec![u64::MAX]
    }
    /// Scores an iteration's `policies` in order on one episode, drawing only from `rng`; `None`
    /// (the default) scores them in parallel, one generator each, with [`PgrlObjective::cost`].
    fn cost_in_sequence(
        &self,
        policies: &[Vec<f64>],
        stage: usize,
        rng: &mut WorkerRng,
    ) -> Option<Result<Vec<f64>>> {
        let _ = (policies, stage, rng);
        None
    }
    /// Numbers for the log after `iterations` iterations of stage `stage` (a step length, the
    /// episodes done, ...); none by default.
    fn columns(&self, stage: usize, iterations: u64) -> Vec<(String, f64)> {
        let _ = (stage, iterations);
        Vec::new()
    }
}

/// PGRL's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PgrlParams {
    /// Policies per iteration (Kohl and Stone's `t`; the paper: 16).
    pub policies: usize,
    /// Perturbation per dimension (`eps_i`; one value is used for every dimension).
    pub eps: Vec<f64>,
    /// Step size.
    pub eta: f64,
    /// How the policies are split over the threads.
    #[serde(default)]
    pub split: Split,
}

impl PgrlParams {
    /// Checks the values for a parameter vector of `dims` numbers.
    pub fn check(&self, dims: usize) -> Result<()> {
        if self.policies < 2 {
            return Err(Error::Other(format!(
                "pgrl: `policies` = {}: at least 2 are needed to compare groups",
                self.policies
            )));
        }
        if self.eps.len() != 1 && self.eps.len() != dims {
            return Err(Error::Other(format!(
                "pgrl: `eps` has {} values; give 1 or one per parameter ({dims})",
                self.eps.len()
            )));
        }
        if let Some(e) = self.eps.iter().find(|e| !(e.is_finite() && **e > 0.0)) {
            return Err(Error::Other(format!(
                "pgrl: `eps` = {e}: every perturbation must be a positive number"
            )));
        }
        if !(self.eta.is_finite() && self.eta > 0.0) {
            return Err(Error::Other(format!(
                "pgrl: `eta` = {}: must be a positive number",
                self.eta
            )));
        }
        Ok(())
    }

    /// `eps_i` of dimension `i`.
    pub fn eps_of(&self, i: usize) -> f64 {
        if self.eps.len() == 1 {
            self.eps[0]
        } else {
            self.eps[i]
        }
    }
}

/// One PGRL update: `signs[j][i]` in `{-1, 0, 1}` is policy `j`'s perturbation of dimension `i`
/// and `scores[j]` its cost. Returns the move of theta per dimension (zero where the unmoved
/// group is best or empty, or both moved groups are empty; with one moved group empty, the
/// one-sided difference against the unmoved group; all zero when every `A_i` is zero).
pub fn pgrl_step(signs: &[Vec<i8>], scores: &[f64], eps: &[f64], eta: f64) -> Vec<f64> {
    let dims = eps.len();
    let mut a = vec![0.0; dims];
    for (i, ai) in a.iter_mut().enumerate() {
        let mut sum = [0.0f64; 3];
        let mut n = [0usize; 3];
        for (s, &score) in signs.iter().zip(scores) {
            let g = (s[i] + 1) as usize;
            sum[g] += score;
            n[g] += 1;
        }
        if n[1] == 0 || (n[0] == 0 && n[2] == 0) {
            continue;
        }
        let avg = [0, 1, 2].map(|g| {
            if n[g] > 0 {
                sum[g] / n[g] as f64
            } else {
                f64::INFINITY
            }
        });
        // A cost: the unmoved group best means the smallest average.
        if avg[1] <= avg[0] && avg[1] <= avg[2] {
            continue;
        }
        // One side empty (theta at a bound, where the projection took every step beyond it
        // back): the one-sided difference towards the side that was tried.
        *ai = if n[0] == 0 {
            avg[2] - avg[1]
        } else if n[2] == 0 {
            avg[1] - avg[0]
        } else {
            avg[2] - avg[0]
        };
    }
    let max_eps = eps.iter().cloned().fold(0.0, f64::max);
    let scaled: Vec<f64> = a.iter().zip(eps).map(|(a, e)| a * e / max_eps).collect();
    let norm = scaled.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm == 0.0 || !norm.is_finite() {
        return vec![0.0; dims];
    }
    scaled.iter().map(|x| -eta * x / norm).collect()
}

/// The perturbations the policies actually apply to `theta` after the objective's projection:
/// per policy `j` and dimension `i`, `+1` when the policy's value is above `theta_i`, `-1` below
/// and `0` when the projection took it back to `theta_i` (within `1e-9 eps_i`). A `+eps` step
/// clamped at a bound is no `+` sample: averaging it as one (the unprojected sign) credits the
/// bound with a move it never made and keeps pushing theta into it.
pub fn applied_signs(theta: &[f64], policies: &[Vec<f64>], eps: &[f64]) -> Vec<Vec<i8>> {
    policies
        .iter()
        .map(|p| {
            p.iter()
                .zip(theta)
                .zip(eps)
                .map(|((v, t), e)| {
                    let d = v - t;
                    if d > 1e-9 * e {
                        1
                    } else if d < -1e-9 * e {
                        -1
                    } else {
                        0
                    }
                })
                .collect()
        })
        .collect()
}

/// PGRL's state: the parameter vector, the cost of its last re-evaluation and where the
/// curriculum is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PgrlState {
    /// The parameter vector.
    pub theta: Vec<f64>,
    /// The cost of theta, re-evaluated once per iteration.
    pub theta_cost: f64,
    /// The curriculum stage (index into [`PgrlObjective::stages`]).
    pub stage: usize,
    /// Iterations done in this stage.
    pub stage_iterations: u64,
}

/// PGRL over an objective, as an [`Evolver`].
pub struct Pgrl<O> {
    params: PgrlParams,
    objective: O,
    start: Vec<f64>,
    batch: Batch,
}

impl<O: PgrlObjective> Pgrl<O> {
    /// PGRL from `start` over `objective`; `params` are checked.
    pub fn new(params: PgrlParams, objective: O, start: Vec<f64>) -> Result<Self> {
        params.check(start.len())?;
        let batch = Batch::new(params.split);
        Ok(Self {
            params,
            objective,
            start,
            batch,
        })
    }

    /// The objective.
    pub fn objective_fn(&self) -> &O {
        &self.objective
    }

    /// The log's numbers of a state: the stage, the objective's columns and theta.
    fn columns(&self, state: &PgrlState) -> Vec<(String, f64)> {
        let mut out = vec![("stage".to_string(), state.stage as f64)];
        out.extend(self.objective.columns(state.stage, state.stage_iterations));
        out.extend(
            state
                .theta
                .iter()
                .enumerate()
                .map(|(i, t)| (format!("theta{i}"), *t)),
        );
        out
    }

    fn eps(&self) -> Vec<f64> {
        (0..self.start.len())
            .map(|i| self.params.eps_of(i))
            .collect()
    }
}

fn stats(v: &[f64]) -> Stats {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    Stats {
        best: v.iter().cloned().fold(f64::INFINITY, f64::min),
        mean,
        worst: v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        std: var.sqrt(),
    }
}

impl<O: PgrlObjective> Evolver for Pgrl<O> {
    type State = PgrlState;
    type Best = Vec<f64>;

    fn objective(&self) -> Objective {
        Objective::Minimize
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(PgrlState, Report<Vec<f64>>)> {
        if self.objective.stages().is_empty() {
            return Err(Error::Other("pgrl: the curriculum has no stage".into()));
        }
        let cost = self
            .objective
            .cost(&self.start, 0, &mut rng::worker(rng.next_u64()))?;
        let state = PgrlState {
            theta: self.start.clone(),
            theta_cost: cost,
            stage: 0,
            stage_iterations: 0,
        };
        let mut extra = vec![("theta_cost".to_string(), cost)];
        extra.extend(self.columns(&state));
        let report = Report {
            stats: stats(&[cost]),
            evaluations: 1,
            champion: Some((cost, self.start.clone())),
            extra,
        };
        Ok((state, report))
    }

    fn step(
        &self,
        state: &mut PgrlState,
        _generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<Vec<f64>>> {
        let eps = self.eps();
        let dims = eps.len();
        // The curriculum: a finished stage hands theta on to the next.
        let stages = self.objective.stages();
        let mut carried = None;
        if state.stage + 1 < stages.len() && state.stage_iterations >= stages[state.stage] {
            state.stage += 1;
            state.stage_iterations = 0;
            carried = Some(self.objective.cost(
                &state.theta,
                state.stage,
                &mut rng::worker(rng.next_u64()),
            )?);
        }
        let stage = state.stage;
        let signs: Vec<Vec<i8>> = (0..self.params.policies)
            .map(|_| (0..dims).map(|_| rng.random_range(-1i8..=1)).collect())
            .collect();
        let policies: Vec<Vec<f64>> = signs
            .iter()
            .map(|s| {
                let mut p: Vec<f64> = state
                    .theta
                    .iter()
                    .zip(s)
                    .zip(&eps)
                    .map(|((t, &s), e)| t + f64::from(s) * e)
                    .collect();
                self.objective.project(&mut p);
                p
            })
            .collect();
        let finite = |c: f64| {
            if c.is_finite() {
                Ok(c)
            } else {
                Err(Error::Other(format!("pgrl: a policy's cost is {c}")))
            }
        };
        let mut walk = rng::worker(rng.next_u64());
        let scores = match self.objective.cost_in_sequence(&policies, stage, &mut walk) {
            Some(scores) => {
                let scores = scores?;
                if scores.len() != policies.len() {
                    return Err(Error::Other(format!(
                        "pgrl: {} costs for {} policies",
                        scores.len(),
                        policies.len()
                    )));
                }
                scores.into_iter().map(finite).collect::<Result<Vec<_>>>()?
            }
            None => {
                let mut seeds = Vec::new();
                rng::seeds(rng, policies.len(), &mut seeds);
                self.batch.evaluate(&policies, &seeds, |_, p, r| {
                    finite(self.objective.cost(p, stage, r)?)
                })?
            }
        };
        // The gradient from the perturbations actually applied: the projection may have
        // clamped or reordered a policy's values, so its groups are read off the policy.
        let applied = applied_signs(&state.theta, &policies, &eps);
        let delta = pgrl_step(&applied, &scores, &eps, self.params.eta);
        for (t, d) in state.theta.iter_mut().zip(&delta) {
            *t += d;
        }
        self.objective.project(&mut state.theta);
        state.theta_cost =
            self.objective
                .cost(&state.theta, stage, &mut rng::worker(rng.next_u64()))?;
        state.stage_iterations += 1;
        let st = stats(&scores);
        let mut extra = vec![
            ("policies_mean".to_string(), st.mean),
            ("theta_cost".to_string(), state.theta_cost),
        ];
        if let Some(c) = carried {
            extra.push(("carried_cost".to_string(), c));
        }
        extra.extend(self.columns(state));
        Ok(Report {
            extra,
            stats: st,
            evaluations: policies.len() as u64 + 1 + u64::from(carried.is_some()),
            champion: Some((state.theta_cost, state.theta.clone())),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::{Executor, Termination};

    #[test]
    fn the_step_on_hand_made_scores() {
        // Dimension 0: + group better (lower cost) than -: moves by +. Dimension 1: the unmoved
        // group is best: stays. Dimension 2: never perturbed by -, its cost flat: the + and
        // unmoved groups average alike (each has every s0 once per 6 policies), stays.
        let mut signs = Vec::new();
        let mut scores = Vec::new();
        for j in 0..16 {
            let s0 = [-1i8, 0, 1][j % 3];
            let s1 = [-1i8, 0, 1][(j / 3) % 3];
            let s2 = [0i8, 1][j % 2];
            signs.push(vec![s0, s1, s2]);
            scores.push(10.0 - 2.0 * f64::from(s0) + 3.0 * f64::from(s1).abs());
        }
        let d = pgrl_step(&signs, &scores, &[0.1, 0.1, 0.1], 0.2);
        assert!((d[0] - 0.2).abs() < 1e-12, "{d:?}");
        assert_eq!(d[1], 0.0);
        assert_eq!(d[2], 0.0);
        // Every A zero: no move.
        let d = pgrl_step(&signs, &[1.0; 16], &[0.1, 0.1, 0.1], 0.2);
        assert_eq!(d, vec![0.0; 3]);
    }

    #[test]
    fn the_update_groups_the_clamped_perturbations_not_the_drawn_signs() {
        // Dimension 0 at its upper bound 1 (the +eps steps are clamped back to it), dimension 1
        // free; the cost is dimension 1's value, plus a small noise that happens to favour the
        // policies whose drawn dimension-0 sign was + (they did not move dimension 0 at all).
        let theta = [1.0, 0.0];
        let eps = [0.1, 0.1];
        let mut drawn = Vec::new();
        for j in 0..18 {
            drawn.push(vec![[-1i8, 0, 1][j % 3], [-1i8, 0, 1][(j / 3) % 3]]);
        }
        let policies: Vec<Vec<f64>> = drawn
            .iter()
            .map(|s| {
                (0..2)
                    .map(|i| (theta[i] + f64::from(s[i]) * eps[i]).clamp(-1.0, 1.0))
                    .collect()
            })
            .collect();
        let scores: Vec<f64> = policies
            .iter()
            .zip(&drawn)
            .map(|(p, s)| p[1] - if s[0] == 1 { 0.05 } else { 0.0 })
            .collect();
        let applied = applied_signs(&theta, &policies, &eps);
        assert!(
            applied
                .iter()
                .zip(&drawn)
                .all(|(a, d)| a[0] == d[0].min(0) && a[1] == d[1])
        );
        let old = pgrl_step(&drawn, &scores, &eps, 0.2);
        let new = pgrl_step(&applied, &scores, &eps, 0.2);
        // The drawn signs credit the clamped + group with the noise and push theta into the
        // bound, a move the projection undoes, which takes a share of the step from dimension 1.
        assert!(old[0] > 0.0 && old[1] > -0.2 + 1e-6, "{old:?}");
        // The applied ones see no + sample; the - group is no better than the unmoved one: the
        // whole step goes to dimension 1.
        assert_eq!(new[0], 0.0, "{new:?}");
        assert!((new[1] + 0.2).abs() < 1e-12, "{new:?}");
    }

    #[test]
    fn a_dimension_at_its_bound_leaves_it_when_the_inner_side_is_better() {
        // theta at the lower bound: no - sample; the + group beats the unmoved one.
        let signs: Vec<Vec<i8>> = (0..12).map(|j| vec![[0i8, 1][j % 2]]).collect();
        let scores: Vec<f64> = signs.iter().map(|s| 1.0 - f64::from(s[0])).collect();
        assert_eq!(pgrl_step(&signs, &scores, &[0.1], 0.2), vec![0.2]);
        // And stays when staying is best.
        let scores: Vec<f64> = signs.iter().map(|s| 1.0 + f64::from(s[0])).collect();
        assert_eq!(pgrl_step(&signs, &scores, &[0.1], 0.2), vec![0.0]);
    }

    struct Quadratic;
    impl PgrlObjective for Quadratic {
        fn cost(&self, t: &[f64], _stage: usize, r: &mut WorkerRng) -> Result<f64> {
            let noise: f64 = r.random_range(-0.01..0.01);
            Ok(t.iter()
                .enumerate()
                .map(|(i, x)| (x - i as f64 * 0.1).powi(2))
                .sum::<f64>()
                + noise)
        }
    }

    fn run(threads: usize, generations: u64) -> crate::executor::State<Pgrl<Quadratic>> {
        let params = PgrlParams {
            policies: 16,
            eps: vec![0.05],
            eta: 0.1,
            split: Split::Always,
        };
        let pgrl = Pgrl::new(params, Quadratic, vec![1.0; 10]).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut exec = Executor::new(pgrl).terminate(Termination {
                generations: Some(generations),
                target: None,
            });
            let s = exec.init(11, "").unwrap();
            exec.run(s).unwrap()
        })
    }

    #[test]
    fn pgrl_improves_a_noisy_quadratic_the_same_at_one_and_two_threads() {
        let one = run(1, 60);
        let two = run(2, 60);
        assert_eq!(one.evolver, two.evolver);
        let start: f64 = (0..10).map(|i| (1.0 - i as f64 * 0.1).powi(2)).sum();
        assert!(
            one.evolver.theta_cost < 0.2 * start,
            "start {start}, after 60 iterations {}",
            one.evolver.theta_cost
        );
    }

    /// Two stages (a quadratic around 0, then around 1), scored in sequence when `sequence`.
    struct Staged {
        sequence: bool,
        sequenced: std::sync::atomic::AtomicUsize,
    }
    impl PgrlObjective for Staged {
        fn cost(&self, t: &[f64], stage: usize, _r: &mut WorkerRng) -> Result<f64> {
            Ok(t.iter().map(|x| (x - stage as f64).powi(2)).sum())
        }
        fn stages(&self) -> Vec<u64> {
            vec![3, 5]
        }
        fn cost_in_sequence(
            &self,
            policies: &[Vec<f64>],
            stage: usize,
            r: &mut WorkerRng,
        ) -> Option<Result<Vec<f64>>> {
            if !self.sequence {
                return None;
            }
            self.sequenced
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            Some(policies.iter().map(|p| self.cost(p, stage, r)).collect())
        }
        fn columns(&self, stage: usize, iterations: u64) -> Vec<(String, f64)> {
            vec![("episodes".into(), (stage as u64 * 100 + iterations) as f64)]
        }
    }

    #[test]
    fn the_curriculum_carries_theta_to_the_next_stage_and_the_last_goes_on() {
        for sequence in [false, true] {
            let o = Staged {
                sequence,
                sequenced: Default::default(),
            };
            let params = PgrlParams {
                policies: 16,
                eps: vec![0.05],
                eta: 0.1,
                split: Split::Auto,
            };
            let pgrl = Pgrl::new(params, o, vec![0.5; 2]).unwrap();
            let mut rng = rng::master(3);
            let (mut s, r0) = pgrl.init(&mut rng).unwrap();
            assert!(r0.extra.contains(&("episodes".into(), 0.0)));
            let mut reports = Vec::new();
            for g in 1..=10 {
                reports.push(pgrl.step(&mut s, g, &mut rng).unwrap());
            }
            let has =
                |r: &Report<Vec<f64>>, k: &str| r.extra.iter().find(|(n, _)| n == k).map(|x| x.1);
            // Stage 0 for 3 iterations, then stage 1 for the rest (past its 5).
            let stages: Vec<f64> = reports.iter().map(|r| has(r, "stage").unwrap()).collect();
            assert_eq!(stages, [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]);
            assert_eq!(has(&reports[3], "episodes"), Some(101.0));
            assert_eq!(has(&reports[9], "episodes"), Some(107.0));
            // The carried cost is theta's after stage 0 at stage 1, logged once.
            let carried = has(&reports[3], "carried_cost").unwrap();
            let t2 = [
                has(&reports[2], "theta0").unwrap(),
                has(&reports[2], "theta1").unwrap(),
            ];
            assert!((carried - t2.iter().map(|x| (x - 1.0).powi(2)).sum::<f64>()).abs() < 1e-12);
            assert!(
                reports
                    .iter()
                    .enumerate()
                    .all(|(k, r)| (k == 3) == has(r, "carried_cost").is_some())
            );
            // Stage 1 pulls theta towards 1.
            assert!(s.theta.iter().all(|x| *x > 0.6), "{:?}", s.theta);
            let calls = pgrl
                .objective_fn()
                .sequenced
                .load(std::sync::atomic::Ordering::Relaxed);
            assert_eq!(calls, if sequence { 10 } else { 0 });
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        let p = PgrlParams {
            policies: 16,
            eps: vec![0.0],
            eta: 0.1,
            split: Split::Auto,
        };
        let e = Pgrl::new(p, Quadratic, vec![0.0; 3])
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("eps") && e.contains("positive"), "{e}");
    }
}
