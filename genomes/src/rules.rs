//! Fuzzy rules as integer fields, and variable-length rule sets (the classifier systems' genomes).

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::{Crossover, Genome, GenomeError, Mutation, check_probability};

/// What a rule's fields may hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleShape {
    /// Number of input fields.
    pub inputs: usize,
    /// Membership functions per input (fields 1..=this; 0 is don't care).
    pub input_mfs: u8,
    /// Membership functions of the output (field 1..=this).
    pub output_mfs: u8,
    /// Whether an input field may be 0 (don't care).
    pub dont_care: bool,
}

impl RuleShape {
    /// The maze controller's rules: five inputs with 3 MFs, an output with 17.
    pub fn maze(dont_care: bool) -> Self {
        Self {
            inputs: 5,
            input_mfs: 3,
            output_mfs: 17,
            dont_care,
        }
    }

    fn random_input<R: Rng + ?Sized>(&self, rng: &mut R) -> u8 {
        let lo = if self.dont_care { 0 } else { 1 };
        rng.random_range(lo..=self.input_mfs)
    }

    /// A random rule.
    pub fn random_rule<R: Rng + ?Sized>(&self, rng: &mut R) -> FuzzyRule {
        let mut fields: Vec<u8> = (0..self.inputs).map(|_| self.random_input(rng)).collect();
        fields.push(rng.random_range(1..=self.output_mfs));
        FuzzyRule { fields }
    }
}

/// A fuzzy rule as integer fields: one per input (1..=MFs, or 0 = don't care), then the output
/// (1..=MFs). For the maze the order is the paper's: 0, 45L, 90L, 45R, 90R, OUT.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct FuzzyRule {
    /// The fields; the last is the output.
    pub fields: Vec<u8>,
}

impl FuzzyRule {
    /// The input fields.
    pub fn inputs(&self) -> &[u8] {
        &self.fields[..self.fields.len() - 1]
    }

    /// The output field.
    pub fn output(&self) -> u8 {
        self.fields[self.fields.len() - 1]
    }
}

/// A variable-length set of rules (a Pittsburgh individual).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RuleSet {
    /// The rules.
    pub rules: Vec<FuzzyRule>,
}

impl Genome for RuleSet {
    type Phenotype = RuleSet;
    fn phenotype(&self) -> &RuleSet {
        self
    }
    fn size(&self) -> Option<usize> {
        Some(self.rules.len())
    }
}

/// Limits and initial size of rule sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleSetShape {
    /// The rules' shape.
    pub rule: RuleShape,
    /// Smallest size (at least 1).
    pub min_rules: usize,
    /// Largest size.
    pub max_rules: usize,
    /// Size of a random rule set.
    pub initial_rules: usize,
}

impl RuleSetShape {
    /// Checks the limits.
    pub fn check(&self) -> Result<(), GenomeError> {
        let bad = |name, value: usize, expected| {
            Err(GenomeError::OutOfRange {
                name,
                value: value.to_string(),
                expected,
            })
        };
        if self.min_rules == 0 {
            return bad("min_rules", 0, "at least 1");
        }
        if self.max_rules < self.min_rules {
            return bad("max_rules", self.max_rules, "at least min_rules");
        }
        if !(self.min_rules..=self.max_rules).contains(&self.initial_rules) {
            return bad(
                "initial_rules",
                self.initial_rules,
                "between min_rules and max_rules",
            );
        }
        if self.rule.inputs == 0 || self.rule.input_mfs == 0 || self.rule.output_mfs == 0 {
            return bad("rule shape", 0, "at least one input and one MF each");
        }
        Ok(())
    }

    /// A random rule set of `initial_rules` rules.
    pub fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> RuleSet {
        RuleSet {
            rules: (0..self.initial_rules)
                .map(|_| self.rule.random_rule(rng))
                .collect(),
        }
    }
}

/// Mutation of rule sets: each field is redrawn with probability `field_rate`; then, with
/// probability `insert_rate`, a random rule is inserted at a random place, and with probability
/// `delete_rate` a random rule is deleted (within the size limits).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleMutation {
    /// The shape the rules must keep.
    pub shape: RuleSetShape,
    /// Per-field redraw probability.
    pub field_rate: f64,
    /// Probability of inserting a rule.
    pub insert_rate: f64,
    /// Probability of deleting a rule.
    pub delete_rate: f64,
}

impl RuleMutation {
    /// Checks the rates and the shape.
    pub fn check(&self) -> Result<Self, GenomeError> {
        self.shape.check()?;
        check_probability("field_rate", self.field_rate)?;
        check_probability("insert_rate", self.insert_rate)?;
        check_probability("delete_rate", self.delete_rate)?;
        Ok(*self)
    }
}

impl Mutation<RuleSet> for RuleMutation {
    fn mutate<R: Rng + ?Sized>(&self, g: &mut RuleSet, rng: &mut R) {
        let shape = self.shape.rule;
        for rule in &mut g.rules {
            let n = rule.fields.len();
            for (k, f) in rule.fields.iter_mut().enumerate() {
                if rng.random_bool(self.field_rate) {
                    *f = if k + 1 == n {
                        rng.random_range(1..=shape.output_mfs)
                    } else {
                        shape.random_input(rng)
                    };
                }
            }
        }
        if g.rules.len() < self.shape.max_rules && rng.random_bool(self.insert_rate) {
            let at = rng.random_range(0..=g.rules.len());
            g.rules.insert(at, shape.random_rule(rng));
        }
        if g.rules.len() > self.shape.min_rules && rng.random_bool(self.delete_rate) {
            let at = rng.random_range(0..g.rules.len());
            g.rules.remove(at);
        }
    }
}

/// Crossover of rule sets at rule boundaries, with an independent cut point in each parent:
/// the children are `a[..i] + b[j..]` and `b[..j] + a[i..]`, with cut points drawn until both
/// children fit the size limits (rules are never split).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleCrossover {
    /// Smallest size of a child.
    pub min_rules: usize,
    /// Largest size of a child.
    pub max_rules: usize,
}

impl Crossover<RuleSet> for RuleCrossover {
    fn crossover<R: Rng + ?Sized>(&self, a: &mut RuleSet, b: &mut RuleSet, rng: &mut R) {
        let (la, lb) = (a.rules.len(), b.rules.len());
        let fits = |n: usize| (self.min_rules..=self.max_rules).contains(&n);
        // Cut points whose children fit the size limits; after 32 misses the parents stay as
        // they are (rules are never split or copied).
        for _ in 0..32 {
            let i = rng.random_range(0..=la);
            let j = rng.random_range(0..=lb);
            if fits(i + lb - j) && fits(j + la - i) {
                let a_tail = a.rules.split_off(i);
                let b_tail = b.rules.split_off(j);
                a.rules.extend(b_tail);
                b.rules.extend(a_tail);
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn shape(dc: bool) -> RuleSetShape {
        RuleSetShape {
            rule: RuleShape::maze(dc),
            min_rules: 2,
            max_rules: 30,
            initial_rules: 10,
        }
    }

    #[test]
    fn random_rules_respect_the_fields() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        for dc in [true, false] {
            let s = shape(dc).random(&mut rng);
            assert_eq!(s.rules.len(), 10);
            for r in &s.rules {
                assert_eq!(r.fields.len(), 6);
                assert!(r.inputs().iter().all(|&f| f <= 3 && (dc || f >= 1)));
                assert!((1..=17).contains(&r.output()));
            }
        }
    }

    #[test]
    fn crossover_keeps_rules_whole_and_sizes_in_limits() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(2);
        let sh = shape(true);
        let x = RuleCrossover {
            min_rules: 2,
            max_rules: 30,
        };
        for _ in 0..300 {
            let (a0, b0) = (sh.random(&mut rng), sh.random(&mut rng));
            let (mut a, mut b) = (a0.clone(), b0.clone());
            x.crossover(&mut a, &mut b, &mut rng);
            assert!((2..=30).contains(&a.rules.len()) && (2..=30).contains(&b.rules.len()));
            for r in a.rules.iter().chain(&b.rules) {
                assert!(
                    a0.rules.contains(r) || b0.rules.contains(r),
                    "a rule was split: {r:?}"
                );
            }
            assert_eq!(
                a.rules.len() + b.rules.len(),
                20,
                "cuts move rules between children, never copy"
            );
        }
    }

    #[test]
    fn mutation_without_dont_care_never_makes_one() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let m = RuleMutation {
            shape: shape(false),
            field_rate: 0.5,
            insert_rate: 0.5,
            delete_rate: 0.5,
        }
        .check()
        .unwrap();
        let mut s = shape(false).random(&mut rng);
        for _ in 0..200 {
            m.mutate(&mut s, &mut rng);
            assert!((2..=30).contains(&s.rules.len()));
            assert!(s.rules.iter().all(|r| r.inputs().iter().all(|&f| f >= 1)));
        }
    }
}
