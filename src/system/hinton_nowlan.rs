//! Hinton and Nowlan (1987), "How learning can guide evolution": the needle in a haystack that
//! evolution alone cannot find and evolution with learning can.
//!
//! A genome has `loci` (20) loci of alleles `1`, `0` and `?` (initially drawn with frequencies
//! 0.25, 0.25 and 0.5). Only the all-ones setting is rewarded. In its life an individual makes
//! `trials` (1 000) learning trials: in each, every `?` is guessed at random (1 or 0 with
//! probability 1/2; a fixed allele stays as it is). Its fitness is `1 + 19 n / trials`, where `n`
//! is the number of trials left once the all-ones setting is found (found at trial `t`, counting
//! from 1: `n = trials - t`; never found, or a fixed `0`: `n = 0`, fitness 1). An individual born
//! with twenty `1`s finds it at its first trial.
//!
//! Without `[ga] lifetime` an individual does not learn: its `?` stay undecided, and it scores
//! `1 + 19 (trials - 1) / trials` if it was born with twenty `1`s (what it would score learning),
//! 1 otherwise. With `lifetime = { mode = "baldwin" }` it lives its trials and keeps its genome
//! (Hinton and Nowlan's experiment); with `"lamarck"` an individual that found the setting passes
//! it on (its `?` become the `1`s that worked; one that never found it passes on its genome
//! unchanged, having learned nothing that worked).
//!
//! The log has, per generation, the population's mean allele frequencies `correct` (1),
//! `incorrect` (0) and `undecided` (?), and the picture `alleles.png` is their figure 2.

use std::path::PathBuf;

use animat_arenas::{Arena, ArenaError};
use animat_genomes::Genome;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use super::ga::{CrossoverSpec, Family, GaSpec, MutationSpec};
use super::{BenchCase, Cost, PerRun, RunFolder, System, Work};
use crate::config::Src;
use crate::evolve::{Breeder, Ga, Learns, Life};
use crate::{Error, Result};

/// The shipped experiment (with learning, Baldwinian).
pub(crate) const HINTON_NOWLAN: &str = include_str!("../../experiments/hinton-nowlan.toml");
/// The shipped experiment without learning.
pub(crate) const HINTON_NOWLAN_INNATE: &str =
    include_str!("../../experiments/hinton-nowlan-innate.toml");

/// One locus's allele.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Allele {
    /// Fixed at 0: incorrect.
    #[serde(rename = "0")]
    Zero,
    /// Fixed at 1: correct.
    #[serde(rename = "1")]
    One,
    /// Learnable: guessed in each trial.
    #[serde(rename = "?")]
    Unknown,
}

impl Allele {
    /// Reads `'1'`, `'0'` or `'?'`.
    pub(crate) fn from_char(c: char) -> Option<Self> {
        match c {
            '0' => Some(Allele::Zero),
            '1' => Some(Allele::One),
            '?' => Some(Allele::Unknown),
            _ => None,
        }
    }
}

/// A Hinton-Nowlan genome: one [`Allele`] per locus.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Alleles(pub Vec<Allele>);

impl Alleles {
    /// Reads a genome written as `1`, `0` and `?` (`"11?0"`); `None` on any other character.
    pub fn parse(text: &str) -> Option<Self> {
        text.chars()
            .map(Allele::from_char)
            .collect::<Option<_>>()
            .map(Alleles)
    }

    /// How many loci hold `allele`.
    pub(crate) fn count(&self, allele: Allele) -> usize {
        self.0.iter().filter(|&&a| a == allele).count()
    }
}

impl Genome for Alleles {
    type Phenotype = [Allele];
    fn phenotype(&self) -> &[Allele] {
        &self.0
    }
}

/// The trial (counting from 1) at which `alleles` finds the all-ones setting within `trials`
/// trials, `None` if never. `guess()` gives each trial's guesses: bit `i` is the guess for the
/// `i`-th `?` (in locus order), 1 meaning "1". A genome with a fixed `0` never finds it (and
/// makes no guess); one without `?` finds it at trial 1 (without a guess).
pub fn found_at(alleles: &[Allele], trials: u64, mut guess: impl FnMut() -> u64) -> Option<u64> {
    if alleles.contains(&Allele::Zero) {
        return None;
    }
    let unknown = alleles.iter().filter(|&&a| a == Allele::Unknown).count();
    if unknown == 0 {
        return (trials >= 1).then_some(1);
    }
    let mask = if unknown >= 64 {
        u64::MAX
    } else {
        (1u64 << unknown) - 1
    };
    (1..=trials).find(|_| guess() & mask == mask)
}

/// Hinton and Nowlan's fitness `1 + 19 n / trials` of an individual that found the setting at
/// trial `found` (`n = trials - found`; never found: 1).
pub fn fitness(found: Option<u64>, trials: u64) -> f64 {
    match found {
        Some(t) if t <= trials && trials > 0 => 1.0 + 19.0 * (trials - t) as f64 / trials as f64,
        _ => 1.0,
    }
}

/// The arena and the learner: `loci` loci, `trials` learning trials per life.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HintonNowlan {
    /// Loci per genome (at most 64).
    pub loci: usize,
    /// Learning trials per life.
    pub trials: u64,
}

impl HintonNowlan {
    fn fits(&self, alleles: &[Allele]) -> std::result::Result<(), ArenaError> {
        if alleles.len() == self.loci {
            Ok(())
        } else {
            Err(ArenaError::Candidate(format!(
                "{} loci, expected {}",
                alleles.len(),
                self.loci
            )))
        }
    }
}

impl Arena<[Allele]> for HintonNowlan {
    /// Without learning: an undecided locus stays undecided, so only a genome born with every
    /// locus `1` is right (at its first trial).
    fn evaluate<R: Rng + ?Sized>(&self, c: &[Allele], _: &mut R) -> Result<f64, ArenaError> {
        self.fits(c)?;
        let born_right = c.iter().all(|&a| a == Allele::One);
        Ok(fitness(born_right.then_some(1), self.trials))
    }
}

impl Learns<Alleles> for HintonNowlan {
    /// Lives `trials` trials of random guesses (one 64-bit draw from `rng` per trial).
    fn live<R: Rng + ?Sized>(&self, genome: &Alleles, rng: &mut R) -> Result<Life<Alleles>> {
        self.fits(&genome.0)?;
        let found = found_at(&genome.0, self.trials, || rng.next_u64());
        let learned = found.map(|_| Alleles(vec![Allele::One; genome.0.len()]));
        Ok(Life {
            score: fitness(found, self.trials),
            learned,
        })
    }
}

/// Breeds [`Alleles`]: random loci with the initial frequencies, cut crossovers at locus
/// boundaries, `redraw` mutation.
#[derive(Clone, Debug)]
pub struct AlleleBreeder {
    loci: usize,
    ones: f64,
    zeros: f64,
    crossover: CrossoverSpec,
    redraw: f64,
}

impl AlleleBreeder {
    fn draw<R: Rng + ?Sized>(&self, rng: &mut R) -> Allele {
        let u: f64 = rng.random();
        if u < self.ones {
            Allele::One
        } else if u < self.ones + self.zeros {
            Allele::Zero
        } else {
            Allele::Unknown
        }
    }
}

impl Breeder for AlleleBreeder {
    type Genome = Alleles;
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> Alleles {
        Alleles((0..self.loci).map(|_| self.draw(rng)).collect())
    }
    fn crossover<R: Rng + ?Sized>(&self, a: &mut Alleles, b: &mut Alleles, rng: &mut R) {
        let n = a.0.len().min(b.0.len());
        if n < 2 {
            return;
        }
        let (from, to) = match self.crossover {
            CrossoverSpec::OnePoint => (rng.random_range(1..n), n),
            CrossoverSpec::TwoPoint => {
                // DEAP's cxTwoPoint, as the bit strings' two-point crossover.
                let c1 = rng.random_range(1..=n);
                let c2 = rng.random_range(1..n);
                if c2 >= c1 {
                    (c1, (c2 + 1).min(n))
                } else {
                    (c2, c1)
                }
            }
            CrossoverSpec::Uniform { swap } => {
                for i in 0..n {
                    if rng.random_bool(swap) {
                        std::mem::swap(&mut a.0[i], &mut b.0[i]);
                    }
                }
                return;
            }
            // Refused by the check.
            CrossoverSpec::Rules | CrossoverSpec::Sbx { .. } => return,
        };
        a.0[from..to].swap_with_slice(&mut b.0[from..to]);
    }
    fn mutate<R: Rng + ?Sized>(&self, g: &mut Alleles, rng: &mut R) {
        for i in 0..g.0.len() {
            if rng.random_bool(self.redraw) {
                g.0[i] = self.draw(rng);
            }
        }
    }
    fn census(&self, genomes: &[Alleles]) -> Vec<(String, f64)> {
        let loci: usize = genomes.iter().map(|g| g.0.len()).sum();
        let share = |a: Allele| {
            genomes.iter().map(|g| g.count(a)).sum::<usize>() as f64 / loci.max(1) as f64
        };
        vec![
            ("correct".into(), share(Allele::One)),
            ("incorrect".into(), share(Allele::Zero)),
            ("undecided".into(), share(Allele::Unknown)),
        ]
    }
}

/// `[problem]` of Hinton and Nowlan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HintonNowlanProblem {
    /// `"hinton-nowlan"`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Loci per genome, 1 to 64 (20 in the paper).
    #[serde(default = "twenty")]
    pub loci: usize,
    /// Learning trials per life (1 000 in the paper).
    #[serde(default = "thousand")]
    pub trials: u64,
    /// Initial frequency of `1` (0.25).
    #[serde(default = "quarter")]
    pub ones: f64,
    /// Initial frequency of `0` (0.25); `?` has the rest.
    #[serde(default = "quarter")]
    pub zeros: f64,
}

fn twenty() -> usize {
    20
}
fn thousand() -> u64 {
    1000
}
fn quarter() -> f64 {
    0.25
}

/// The tables of a Hinton-Nowlan experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HintonNowlanConfig {
    /// `[problem] type = "hinton-nowlan"`, `loci`, `trials`, `ones`, `zeros`.
    pub problem: HintonNowlanProblem,
    /// The GA (cut crossovers, `redraw` mutation, `lifetime` to learn).
    pub ga: GaSpec,
}

/// Hinton and Nowlan's experiment: the GA over genomes of `1`, `0`, `?` that learn in their life.
#[derive(Debug)]
pub struct HintonNowlanSystem;

impl System for HintonNowlanSystem {
    const KIND: &'static str = "hinton-nowlan";
    const ABOUT: &'static str =
        "Hinton and Nowlan's needle in a haystack, with learning ([ga] lifetime) or without";
    type Config = HintonNowlanConfig;
    type Evolver = Ga<HintonNowlan, AlleleBreeder, HintonNowlan>;

    fn check(c: &HintonNowlanConfig, src: &Src<'_>) -> Result<()> {
        let p = &c.problem;
        if !(1..=64).contains(&p.loci) {
            return Err(src.field("problem", "loci", p.loci, "1 to 64"));
        }
        src.count("problem", "trials", p.trials, 1, crate::limits::GUESSES)?;
        for (k, v) in [("ones", p.ones), ("zeros", p.zeros)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(src.field("problem", k, v, "a frequency in [0, 1]"));
            }
        }
        if p.ones + p.zeros > 1.0 {
            return Err(src.field(
                "problem",
                "zeros",
                p.zeros,
                &format!("at most 1 - ones = {} (`?` has the rest)", 1.0 - p.ones),
            ));
        }
        c.ga.check_learning(Family::Alleles, src)
    }

    fn cost(c: &HintonNowlanConfig) -> Result<Cost> {
        let (pop, loci) = (c.ga.population as f64, c.problem.loci as f64);
        Ok(Cost::of(
            &[
                ("ga.population", pop),
                ("problem.trials", c.problem.trials as f64),
                ("problem.loci", loci),
            ],
            3.0 * pop * loci,
        ))
    }

    fn evolver(c: &HintonNowlanConfig) -> Result<Self::Evolver> {
        let p = &c.problem;
        let redraw = match c.ga.mutation {
            MutationSpec::Redraw { rate } => rate.unwrap_or(1.0 / p.loci as f64),
            m => {
                return Err(Error::param(
                    "ga.mutation",
                    format!("{m:?}"),
                    "redraw (genomes of alleles)",
                ));
            }
        };
        if !matches!(
            c.ga.crossover,
            CrossoverSpec::OnePoint | CrossoverSpec::TwoPoint | CrossoverSpec::Uniform { .. }
        ) {
            return Err(Error::param(
                "ga.crossover",
                format!("{:?}", c.ga.crossover),
                "one-point, two-point or uniform",
            ));
        }
        let breeder = AlleleBreeder {
            loci: p.loci,
            ones: p.ones,
            zeros: p.zeros,
            crossover: c.ga.crossover,
            redraw,
        };
        let world = HintonNowlan {
            loci: p.loci,
            trials: p.trials,
        };
        Ga::learning(c.ga.params(), world, breeder, world)
    }

    fn pictures(c: &HintonNowlanConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        use crate::plot::{Series, column, lines, read_log};
        use plotters::style::RGBColor;
        let log = read_log(run.dir)?;
        let p = run.dir.join("alleles.png");
        let how = match c.ga.lifetime {
            Some(l) => format!("learning ({:?})", l.mode).to_lowercase(),
            None => "no learning".into(),
        };
        lines(
            &p,
            &format!("allele frequencies, {how} (Hinton and Nowlan's figure 2)"),
            "generation",
            "relative frequency",
            &[
                Series {
                    label: "correct (1)",
                    points: column(&log, "correct"),
                    color: RGBColor(0, 140, 60),
                },
                Series {
                    label: "incorrect (0)",
                    points: column(&log, "incorrect"),
                    color: RGBColor(200, 40, 40),
                },
                Series {
                    label: "undecided (?)",
                    points: column(&log, "undecided"),
                    color: RGBColor(0, 90, 200),
                },
            ],
        )?;
        Ok(vec![p])
    }

    fn bench() -> Vec<BenchCase> {
        vec![
            BenchCase {
                name: "hinton-nowlan",
                parallel: true,
                long: false,
                work: Work::Experiment {
                    text: HINTON_NOWLAN.into(),
                    generations: None,
                    files: &[],
                    per_run: PerRun::Generations,
                },
            },
            BenchCase {
                name: "hinton-nowlan-innate",
                parallel: true,
                long: false,
                work: Work::Experiment {
                    text: HINTON_NOWLAN_INNATE.into(),
                    generations: None,
                    files: &[],
                    per_run: PerRun::Generations,
                },
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_genome_reads_from_text() {
        let g = Alleles::parse("1?0").unwrap();
        assert_eq!(g.0, vec![Allele::One, Allele::Unknown, Allele::Zero]);
        assert!(Alleles::parse("1x").is_none());
    }

    #[test]
    fn the_fitness_is_one_plus_nineteen_times_the_share_of_trials_left() {
        assert_eq!(fitness(None, 1000), 1.0);
        assert_eq!(fitness(Some(1000), 1000), 1.0);
        assert!((fitness(Some(1), 1000) - 19.981).abs() < 1e-12);
        assert!((fitness(Some(500), 1000) - 10.5).abs() < 1e-12);
    }
}
