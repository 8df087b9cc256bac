use serde::{Deserialize, Serialize};

/// Whether larger or smaller scores are better.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Larger scores are better.
    #[default]
    Maximize,
    /// Smaller scores are better.
    Minimize,
}

impl Objective {
    /// True when `a` is strictly better than `b`.
    #[inline]
    pub fn better(self, a: f64, b: f64) -> bool {
        match self {
            Objective::Maximize => a > b,
            Objective::Minimize => a < b,
        }
    }

    /// The score turned into a fitness where larger is always better.
    #[inline]
    pub fn fitness(self, score: f64) -> f64 {
        match self {
            Objective::Maximize => score,
            Objective::Minimize => -score,
        }
    }

    /// Index of the best score (the first one on ties); `None` for an empty slice.
    pub fn best_index(self, scores: &[f64]) -> Option<usize> {
        let mut best: Option<usize> = None;
        for (i, &s) in scores.iter().enumerate() {
            match best {
                Some(b) if !self.better(s, scores[b]) => {}
                _ => best = Some(i),
            }
        }
        best
    }
}

/// Summary of one generation's scores.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Best score.
    pub best: f64,
    /// Mean score.
    pub mean: f64,
    /// Worst score.
    pub worst: f64,
    /// Population standard deviation of the scores.
    pub std: f64,
}

impl Stats {
    /// Statistics of `scores` under `objective`. An empty slice gives NaN everywhere.
    pub fn of(scores: &[f64], objective: Objective) -> Self {
        if scores.is_empty() {
            return Self {
                best: f64::NAN,
                mean: f64::NAN,
                worst: f64::NAN,
                std: f64::NAN,
            };
        }
        let n = scores.len() as f64;
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut sum = 0.0;
        for &s in scores {
            lo = lo.min(s);
            hi = hi.max(s);
            sum += s;
        }
        let mean = sum / n;
        let var = scores.iter().map(|s| (s - mean) * (s - mean)).sum::<f64>() / n;
        let (best, worst) = match objective {
            Objective::Maximize => (hi, lo),
            Objective::Minimize => (lo, hi),
        };
        Self {
            best,
            mean,
            worst,
            std: var.sqrt(),
        }
    }
}

/// Genomes with their scores.
///
/// `scores[i]` belongs to `genomes[i]`; a population is always fully evaluated when it is stored
/// in a run's state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Population<G> {
    /// The individuals.
    pub genomes: Vec<G>,
    /// Their scores, index for index.
    pub scores: Vec<f64>,
}

impl<G> Population<G> {
    /// A population from genomes and their scores (equal lengths).
    pub fn new(genomes: Vec<G>, scores: Vec<f64>) -> Self {
        assert_eq!(genomes.len(), scores.len(), "one score per genome");
        Self { genomes, scores }
    }

    /// Number of individuals.
    pub fn len(&self) -> usize {
        self.genomes.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.genomes.is_empty()
    }

    /// Index of the best individual.
    pub fn best_index(&self, objective: Objective) -> Option<usize> {
        objective.best_index(&self.scores)
    }

    /// The best individual and its score.
    pub fn best(&self, objective: Objective) -> Option<(&G, f64)> {
        self.best_index(objective)
            .map(|i| (&self.genomes[i], self.scores[i]))
    }

    /// Statistics of the scores.
    pub fn stats(&self, objective: Objective) -> Stats {
        Stats::of(&self.scores, objective)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_by_objective() {
        let s = Stats::of(&[1.0, 3.0, 2.0], Objective::Maximize);
        assert_eq!((s.best, s.worst, s.mean), (3.0, 1.0, 2.0));
        assert!((s.std - (2.0f64 / 3.0).sqrt()).abs() < 1e-15);
        let s = Stats::of(&[1.0, 3.0, 2.0], Objective::Minimize);
        assert_eq!((s.best, s.worst), (1.0, 3.0));
        assert_eq!(Objective::Maximize.best_index(&[1.0, 3.0, 3.0]), Some(1));
        assert_eq!(Objective::Minimize.best_index(&[]), None);
    }
}
