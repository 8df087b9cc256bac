use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::{GenomeError, Objective};

/// Chooses parents by index from a population's scores.
pub trait Selection {
    /// Appends `count` chosen indices into `scores` to `out`.
    fn select<R: Rng + ?Sized>(
        &self,
        scores: &[f64],
        objective: Objective,
        count: usize,
        rng: &mut R,
        out: &mut Vec<usize>,
    );
}

/// `rng.random_range(0..n)` for `n >= 1`, the same number from the same draws (rand 0.10's
/// single-sample `UniformUsize` path: for `n <= u32::MAX`, one `u32` times `n`, widened, and a
/// second `u32` only when the low half shows a possible bias), but inlined: the tournaments'
/// draws were a fifth of a OneMax-100 generation through the library's out-of-line call.
/// Pinned against `random_range` by a test.
#[inline(always)]
pub fn index_below<R: Rng + ?Sized>(rng: &mut R, n: usize) -> usize {
    if n == 0 || n > u32::MAX as usize {
        return rng.random_range(0..n);
    }
    let range = n as u32;
    let m = u64::from(rng.next_u32()) * u64::from(range);
    let (mut hi, lo) = ((m >> 32) as u32, m as u32);
    if lo > range.wrapping_neg() {
        let m2 = u64::from(rng.next_u32()) * u64::from(range);
        hi += lo.checked_add((m2 >> 32) as u32).is_none() as u32;
    }
    hi as usize
}

/// Tournament selection: `size` aspirants drawn uniformly with replacement; the best wins (the
/// first drawn among equals, as in DEAP's `selTournament`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tournament {
    /// Number of aspirants per tournament (at least 1).
    pub size: usize,
}

impl Tournament {
    /// A tournament of `size` aspirants.
    pub fn new(size: usize) -> Result<Self, GenomeError> {
        if size == 0 {
            return Err(GenomeError::OutOfRange {
                name: "size",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        Ok(Self { size })
    }
}

impl Selection for Tournament {
    fn select<R: Rng + ?Sized>(
        &self,
        scores: &[f64],
        objective: Objective,
        count: usize,
        rng: &mut R,
        out: &mut Vec<usize>,
    ) {
        let n = scores.len();
        assert!(n > 0, "selection from an empty population");
        out.reserve(count);
        // One loop per objective, the winner kept by a select: which aspirant wins is a coin
        // flip to the branch predictor.
        match objective {
            Objective::Maximize => self.run(scores, count, rng, out, |a, b| a > b),
            Objective::Minimize => self.run(scores, count, rng, out, |a, b| a < b),
        }
    }
}

impl Tournament {
    #[inline(always)]
    fn run<R: Rng + ?Sized>(
        &self,
        scores: &[f64],
        count: usize,
        rng: &mut R,
        out: &mut Vec<usize>,
        better: impl Fn(f64, f64) -> bool,
    ) {
        let n = scores.len();
        for _ in 0..count {
            let mut best = index_below(rng, n);
            let mut best_score = scores[best];
            for _ in 1..self.size {
                let c = index_below(rng, n);
                let sc = scores[c];
                let win = better(sc, best_score);
                best = if win { c } else { best };
                best_score = if win { sc } else { best_score };
            }
            out.push(best);
        }
    }
}

/// Linear ranking selection with selection pressure `pressure` in `[1, 2]`: the worst individual
/// is chosen with weight `2 - pressure`, the best with weight `pressure`, linearly in between.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rank {
    /// Expected number of copies of the best individual (1 = uniform, 2 = strongest).
    pub pressure: f64,
}

impl Rank {
    /// Ranking with the given pressure.
    pub fn new(pressure: f64) -> Result<Self, GenomeError> {
        if !(1.0..=2.0).contains(&pressure) {
            return Err(GenomeError::OutOfRange {
                name: "pressure",
                value: pressure.to_string(),
                expected: "in [1, 2]",
            });
        }
        Ok(Self { pressure })
    }
}

impl Selection for Rank {
    fn select<R: Rng + ?Sized>(
        &self,
        scores: &[f64],
        objective: Objective,
        count: usize,
        rng: &mut R,
        out: &mut Vec<usize>,
    ) {
        let n = scores.len();
        assert!(n > 0, "selection from an empty population");
        // Order worst .. best; equal scores keep their index order (stable sort).
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| {
            objective
                .fitness(scores[a])
                .total_cmp(&objective.fitness(scores[b]))
        });
        let s = self.pressure;
        let denom = if n > 1 { (n - 1) as f64 } else { 1.0 };
        let weights: Vec<f64> = (0..n)
            .map(|r| (2.0 - s) + 2.0 * (s - 1.0) * r as f64 / denom)
            .collect();
        sample_weighted(&order, &weights, count, rng, out);
    }
}

/// Fitness-proportional (roulette-wheel) selection.
///
/// Scores are shifted so the worst individual has weight 0 (windowing); when every score is equal
/// the choice is uniform. This works for minimisation and for negative scores alike.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Roulette;

impl Selection for Roulette {
    fn select<R: Rng + ?Sized>(
        &self,
        scores: &[f64],
        objective: Objective,
        count: usize,
        rng: &mut R,
        out: &mut Vec<usize>,
    ) {
        let n = scores.len();
        assert!(n > 0, "selection from an empty population");
        let fit: Vec<f64> = scores.iter().map(|&s| objective.fitness(s)).collect();
        let worst = fit.iter().copied().fold(f64::INFINITY, f64::min);
        let mut weights: Vec<f64> = fit.iter().map(|f| f - worst).collect();
        if weights.iter().all(|&w| w <= 0.0) {
            weights.iter_mut().for_each(|w| *w = 1.0);
        }
        let order: Vec<usize> = (0..n).collect();
        sample_weighted(&order, &weights, count, rng, out);
    }
}

/// Fitness-proportional selection on the raw scores, without windowing (Holland's roulette
/// wheel, as Hinton and Nowlan use it): an individual's weight is its score.
///
/// Meant for maximised scores that are never negative; a negative (or minimised, whose fitness
/// is the negated score) weight counts as 0, and when every weight is 0 the choice is uniform.
/// Unlike [`Roulette`], an individual with the worst score is still chosen in proportion to it,
/// so a baseline fitness (Hinton and Nowlan's 1) keeps the selection pressure mild.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Proportional;

impl Selection for Proportional {
    fn select<R: Rng + ?Sized>(
        &self,
        scores: &[f64],
        objective: Objective,
        count: usize,
        rng: &mut R,
        out: &mut Vec<usize>,
    ) {
        let n = scores.len();
        assert!(n > 0, "selection from an empty population");
        let mut weights: Vec<f64> = scores
            .iter()
            .map(|&s| objective.fitness(s).max(0.0))
            .collect();
        if weights.iter().all(|&w| w <= 0.0) {
            weights.iter_mut().for_each(|w| *w = 1.0);
        }
        let order: Vec<usize> = (0..n).collect();
        sample_weighted(&order, &weights, count, rng, out);
    }
}

/// Draws `count` items of `items` with probability proportional to `weights`.
fn sample_weighted<R: Rng + ?Sized>(
    items: &[usize],
    weights: &[f64],
    count: usize,
    rng: &mut R,
    out: &mut Vec<usize>,
) {
    let mut cum = Vec::with_capacity(weights.len());
    let mut total = 0.0;
    for &w in weights {
        total += w;
        cum.push(total);
    }
    out.reserve(count);
    for _ in 0..count {
        let u = rng.random::<f64>() * total;
        let k = cum.partition_point(|&c| c <= u).min(items.len() - 1);
        out.push(items[k]);
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn index_below_is_random_range_to_the_draw() {
        use rand::{Rng, RngExt, SeedableRng};
        for n in [
            1usize,
            2,
            3,
            7,
            100,
            200,
            1_000,
            (1 << 31) + 1,
            u32::MAX as usize - 2,
            u32::MAX as usize,
            u32::MAX as usize + 5,
        ] {
            let mut a = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(n as u64);
            let mut b = a.clone();
            for _ in 0..20_000 {
                assert_eq!(
                    super::index_below(&mut a, n),
                    b.random_range(0..n),
                    "n = {n}"
                );
            }
            assert_eq!(
                a.next_u64(),
                b.next_u64(),
                "n = {n}: the same draws consumed"
            );
        }
    }

    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn counts<S: Selection>(s: &S, scores: &[f64], objective: Objective) -> Vec<usize> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        let mut out = Vec::new();
        s.select(scores, objective, 20_000, &mut rng, &mut out);
        let mut c = vec![0; scores.len()];
        out.iter().for_each(|&i| c[i] += 1);
        c
    }

    #[test]
    fn tournament_prefers_better() {
        let c = counts(
            &Tournament::new(3).unwrap(),
            &[1.0, 2.0, 3.0],
            Objective::Maximize,
        );
        // P(best wins a 3-tournament of 3) = 1 - (2/3)^3 = 0.7037
        assert!((c[2] as f64 / 20_000.0 - 0.7037).abs() < 0.02, "{c:?}");
        let c = counts(
            &Tournament::new(3).unwrap(),
            &[1.0, 2.0, 3.0],
            Objective::Minimize,
        );
        assert!(c[0] > c[1] && c[1] > c[2]);
    }

    #[test]
    fn rank_weights_are_linear() {
        let c = counts(
            &Rank::new(2.0).unwrap(),
            &[5.0, 1.0, 3.0],
            Objective::Maximize,
        );
        // weights worst..best: 0, 1, 2 -> index 1 never, index 2 one third, index 0 two thirds
        assert_eq!(c[1], 0);
        assert!((c[0] as f64 / 20_000.0 - 2.0 / 3.0).abs() < 0.02, "{c:?}");
    }

    #[test]
    fn roulette_is_uniform_on_ties_and_windowed_otherwise() {
        let c = counts(&Roulette, &[4.0, 4.0], Objective::Maximize);
        assert!((c[0] as f64 / 20_000.0 - 0.5).abs() < 0.02);
        let c = counts(&Roulette, &[0.0, 1.0, 3.0], Objective::Minimize);
        // fitness -s, shifted: 3, 2, 0
        assert_eq!(c[2], 0);
        assert!((c[0] as f64 / 20_000.0 - 0.6).abs() < 0.02, "{c:?}");
    }

    #[test]
    fn proportional_weights_are_the_raw_scores() {
        // Weights 1, 1, 2: the worst is still chosen (no windowing), the best half the time.
        let c = counts(&Proportional, &[1.0, 1.0, 2.0], Objective::Maximize);
        assert!((c[0] as f64 / 20_000.0 - 0.25).abs() < 0.02, "{c:?}");
        assert!((c[2] as f64 / 20_000.0 - 0.5).abs() < 0.02, "{c:?}");
        // A negative score weighs 0; all zero is uniform.
        let c = counts(&Proportional, &[-1.0, 3.0], Objective::Maximize);
        assert_eq!(c[0], 0);
        let c = counts(&Proportional, &[0.0, 0.0], Objective::Maximize);
        assert!((c[0] as f64 / 20_000.0 - 0.5).abs() < 0.02, "{c:?}");
    }
}
