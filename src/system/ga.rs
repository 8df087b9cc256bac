//! The `[ga]` table: the generational GA's parameters and operators, shared by every system
//! that evolves with [`Ga`](crate::evolve::Ga) (the benchmarks, Pittsburgh).

use animat_genomes::{
    BernoulliSkip, BitFlip, BitString, Bounds, Crossover as _, Gaussian, OnePoint, RealVector,
    SbxBounded, TwoPoint, Uniform,
};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::config::Src;
use crate::evolve::{Breeder, GaParams, Lifetime, Select};
use crate::{Error, Result};

/// Crossover, as written in an experiment file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", try_from = "Raw")]
pub enum CrossoverSpec {
    /// One cut point.
    OnePoint,
    /// Two cut points.
    TwoPoint,
    /// Each gene swapped with probability `swap`.
    Uniform {
        /// Swap probability.
        swap: f64,
    },
    /// Rule sets: at rule boundaries, one cut point in each parent.
    Rules,
    /// Bounded simulated binary crossover (real genomes).
    Sbx {
        /// Distribution index.
        eta: f64,
        /// Per-gene crossing probability (0.5 in DEAP, the default).
        gene_rate: f64,
    },
}

/// Mutation, as written in an experiment file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", try_from = "Raw")]
pub enum MutationSpec {
    /// Flip each bit with probability `rate` (default 1/L).
    BitFlip {
        /// Per-bit probability.
        rate: Option<f64>,
    },
    /// Rule sets: redraw each field with `field_rate`, insert a rule with `insert_rate`, delete
    /// one with `delete_rate`.
    Rules {
        /// Per-field redraw probability.
        field_rate: f64,
        /// Probability of inserting a rule.
        insert_rate: f64,
        /// Probability of deleting a rule.
        delete_rate: f64,
    },
    /// Add N(0, sigma^2) to each gene with probability `rate` (default 1/n), clipped to the box.
    Gaussian {
        /// Standard deviation.
        sigma: f64,
        /// Per-gene probability.
        rate: Option<f64>,
    },
    /// Redraw each gene from the initial distribution with probability `rate` (default 1/L):
    /// genomes of a few alleles per locus (Hinton and Nowlan's 1, 0, ?).
    Redraw {
        /// Per-gene probability.
        rate: Option<f64>,
    },
}

/// The fields of any tagged table of the `[ga]` table (`crossover`, `mutation`), read
/// as a plain struct so that a wrong type is reported at its own field and line; serde would
/// buffer a tagged enum and lose both.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    #[serde(rename = "type")]
    kind: String,
    swap: Option<f64>,
    eta: Option<f64>,
    gene_rate: Option<f64>,
    rate: Option<f64>,
    sigma: Option<f64>,
    field_rate: Option<f64>,
    insert_rate: Option<f64>,
    delete_rate: Option<f64>,
}

impl Raw {
    /// Refuses any field that is set but not in `allowed`.
    fn only(&self, allowed: &[&str]) -> std::result::Result<(), String> {
        let set = [
            ("swap", self.swap.is_some()),
            ("eta", self.eta.is_some()),
            ("gene_rate", self.gene_rate.is_some()),
            ("rate", self.rate.is_some()),
            ("sigma", self.sigma.is_some()),
            ("field_rate", self.field_rate.is_some()),
            ("insert_rate", self.insert_rate.is_some()),
            ("delete_rate", self.delete_rate.is_some()),
        ];
        match set.iter().find(|(f, on)| *on && !allowed.contains(f)) {
            Some((f, _)) => Err(format!("type `{}` takes no field `{f}`", self.kind)),
            None => Ok(()),
        }
    }

    fn need<T>(&self, v: Option<T>, field: &str) -> std::result::Result<T, String> {
        v.ok_or_else(|| format!("type `{}` needs field `{field}`", self.kind))
    }
}

impl TryFrom<Raw> for CrossoverSpec {
    type Error = String;
    fn try_from(r: Raw) -> std::result::Result<Self, String> {
        match r.kind.as_str() {
            "one-point" => r.only(&[]).map(|_| CrossoverSpec::OnePoint),
            "two-point" => r.only(&[]).map(|_| CrossoverSpec::TwoPoint),
            "rules" => r.only(&[]).map(|_| CrossoverSpec::Rules),
            "uniform" => {
                r.only(&["swap"])?;
                Ok(CrossoverSpec::Uniform {
                    swap: r.need(r.swap, "swap")?,
                })
            }
            "sbx" => {
                r.only(&["eta", "gene_rate"])?;
                Ok(CrossoverSpec::Sbx {
                    eta: r.need(r.eta, "eta")?,
                    gene_rate: r.gene_rate.unwrap_or(0.5),
                })
            }
            k => Err(format!(
                "unknown crossover type `{k}` (one-point, two-point, uniform, sbx)"
            )),
        }
    }
}

impl TryFrom<Raw> for MutationSpec {
    type Error = String;
    fn try_from(r: Raw) -> std::result::Result<Self, String> {
        match r.kind.as_str() {
            "bit-flip" => {
                r.only(&["rate"])?;
                Ok(MutationSpec::BitFlip { rate: r.rate })
            }
            "gaussian" => {
                r.only(&["sigma", "rate"])?;
                Ok(MutationSpec::Gaussian {
                    sigma: r.need(r.sigma, "sigma")?,
                    rate: r.rate,
                })
            }
            "redraw" => {
                r.only(&["rate"])?;
                Ok(MutationSpec::Redraw { rate: r.rate })
            }
            "rules" => {
                r.only(&["field_rate", "insert_rate", "delete_rate"])?;
                Ok(MutationSpec::Rules {
                    field_rate: r.need(r.field_rate, "field_rate")?,
                    insert_rate: r.need(r.insert_rate, "insert_rate")?,
                    delete_rate: r.need(r.delete_rate, "delete_rate")?,
                })
            }
            k => Err(format!(
                "unknown mutation type `{k}` (bit-flip, gaussian, redraw, rules)"
            )),
        }
    }
}

impl MutationSpec {
    /// Checks the mutation of the evolver table `table` for individuals of `family`: its type
    /// fits them and its numbers are in range, refused by field, line and value.
    pub(crate) fn check(&self, table: &str, family: Family, src: &Src<'_>) -> Result<()> {
        let probability = "a probability in [0, 1]";
        let (m_family, m_type) = match *self {
            MutationSpec::BitFlip { .. } => (Family::Bits, "bit-flip"),
            MutationSpec::Gaussian { .. } => (Family::Reals, "gaussian"),
            MutationSpec::Rules { .. } => (Family::Rules, "rules"),
            MutationSpec::Redraw { .. } => (Family::Alleles, "redraw"),
        };
        if m_family != family {
            let needs = if m_family == Family::Bits {
                "a bit-string problem"
            } else {
                m_family.name()
            };
            return Err(src.field(
                table,
                "mutation.type",
                format!("\"{m_type}\""),
                &format!("this mutation needs {needs}"),
            ));
        }
        match *self {
            MutationSpec::BitFlip { rate: Some(r) }
            | MutationSpec::Gaussian { rate: Some(r), .. }
            | MutationSpec::Redraw { rate: Some(r) }
                if !(0.0..=1.0).contains(&r) =>
            {
                Err(src.field(table, "mutation.rate", r, probability))
            }
            MutationSpec::Gaussian { sigma, .. } if !(sigma.is_finite() && sigma >= 0.0) => {
                Err(src.field(table, "mutation.sigma", sigma, "a finite number >= 0"))
            }
            MutationSpec::Rules {
                field_rate,
                insert_rate,
                delete_rate,
            } => {
                for (k, v) in [
                    ("field_rate", field_rate),
                    ("insert_rate", insert_rate),
                    ("delete_rate", delete_rate),
                ] {
                    if !(0.0..=1.0).contains(&v) {
                        return Err(src.field(table, &format!("mutation.{k}"), v, probability));
                    }
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

/// The `[ga]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaSpec {
    /// Population size.
    pub population: usize,
    /// Elite count.
    #[serde(default = "crate::evolve::ga::one")]
    pub elitism: usize,
    /// Pair crossover probability.
    #[serde(default = "crate::evolve::ga::cx_rate")]
    pub crossover_rate: f64,
    /// Offspring mutation probability.
    #[serde(default = "crate::evolve::ga::one_f")]
    pub mutation_rate: f64,
    /// Parent selection.
    #[serde(default = "crate::evolve::ga::tournament3")]
    pub selection: Select,
    /// Crossover operator.
    pub crossover: CrossoverSpec,
    /// Mutation operator.
    pub mutation: MutationSpec,
    /// How evaluations are split over the worker threads: `"auto"` (by measured cost, the
    /// default) or `"always"` (every pool thread gets work, even when it is cheap; for tests of
    /// the parallel path). Never changes a result.
    #[serde(default)]
    pub split: crate::evolve::batch::Split,
    /// Learning inside evolution: `{ mode = "baldwin" }` or `{ mode = "lamarck" }` (see
    /// [`Lifetime`]; elites do not learn again). Only for problems whose individuals learn
    /// (`hinton-nowlan`); absent (the default), they do not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lifetime: Option<Lifetime>,
}

/// The genomes a problem evolves, which decide the operators that fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Bit strings.
    Bits,
    /// Real vectors.
    Reals,
    /// Rule sets.
    Rules,
    /// A few alleles per locus (Hinton and Nowlan's 1, 0, ?): cut crossovers, `redraw` mutation.
    Alleles,
}

impl Family {
    fn name(self) -> &'static str {
        match self {
            Family::Bits => "a bit-string or real-valued problem",
            Family::Reals => "a real-valued problem",
            Family::Rules => "a rule-set problem (the maze)",
            Family::Alleles => "a problem of a few alleles per locus (hinton-nowlan)",
        }
    }
}

impl GaSpec {
    /// The GA's own parameters.
    pub(crate) fn params(&self) -> GaParams {
        GaParams {
            population: self.population,
            elitism: self.elitism,
            crossover_rate: self.crossover_rate,
            mutation_rate: self.mutation_rate,
            selection: self.selection,
            split: self.split,
            lifetime: self.lifetime,
        }
    }

    /// Checks the table for a problem that evolves `family` and whose individuals do not learn:
    /// every value in range, operators that fit the genome, and no `lifetime`.
    pub(crate) fn check(&self, family: Family, src: &Src<'_>) -> Result<()> {
        if let Some(l) = self.lifetime {
            let mode = serde_json::to_string(&l.mode).unwrap_or_default();
            return Err(src.field(
                "ga",
                "lifetime.mode",
                mode,
                "no `lifetime`: this problem's individuals cannot learn (hinton-nowlan's can)",
            ));
        }
        self.check_learning(family, src)
    }

    /// Checks the table like [`GaSpec::check`] for a problem whose individuals can learn, so
    /// `lifetime` may be set.
    pub(crate) fn check_learning(&self, family: Family, src: &Src<'_>) -> Result<()> {
        self.params().check().map_err(|e| src.param("ga", e))?;
        // Cut-point and uniform crossovers fit bits and reals; SBX only reals; `rules` only rules.
        let (cx_family, cx_type) = match self.crossover {
            CrossoverSpec::Sbx { .. } => (Family::Reals, "sbx"),
            CrossoverSpec::Rules => (Family::Rules, "rules"),
            CrossoverSpec::OnePoint => (Family::Bits, "one-point"),
            CrossoverSpec::TwoPoint => (Family::Bits, "two-point"),
            CrossoverSpec::Uniform { .. } => (Family::Bits, "uniform"),
        };
        let cx_ok = cx_family == family
            || (cx_family == Family::Bits && matches!(family, Family::Reals | Family::Alleles));
        if !cx_ok {
            return Err(src.field(
                "ga",
                "crossover.type",
                format!("\"{cx_type}\""),
                &format!("this crossover needs {}", cx_family.name()),
            ));
        }
        let probability = "a probability in [0, 1]";
        match self.crossover {
            CrossoverSpec::Uniform { swap } if !(0.0..=1.0).contains(&swap) => {
                return Err(src.field("ga", "crossover.swap", swap, probability));
            }
            CrossoverSpec::Sbx { eta, .. } if !(eta.is_finite() && eta > 0.0) => {
                return Err(src.field("ga", "crossover.eta", eta, "a finite number > 0"));
            }
            CrossoverSpec::Sbx { gene_rate, .. } if !(0.0..=1.0).contains(&gene_rate) => {
                return Err(src.field("ga", "crossover.gene_rate", gene_rate, probability));
            }
            _ => {}
        }
        self.mutation.check("ga", family, src)
    }
}

/// A crossover that cuts or swaps genes of equal-length genomes.
#[derive(Clone, Copy, Debug)]
pub enum CutCrossover {
    /// One cut point.
    OnePoint,
    /// Two cut points.
    TwoPoint,
    /// Each gene swapped with its probability.
    Uniform(Uniform),
}

impl CutCrossover {
    /// The cut crossover of `spec`, or `None` for SBX and rule crossover.
    fn of(spec: CrossoverSpec) -> Option<Self> {
        match spec {
            CrossoverSpec::OnePoint => Some(CutCrossover::OnePoint),
            CrossoverSpec::TwoPoint => Some(CutCrossover::TwoPoint),
            CrossoverSpec::Uniform { swap } => Some(CutCrossover::Uniform(Uniform { swap })),
            CrossoverSpec::Sbx { .. } | CrossoverSpec::Rules => None,
        }
    }

    fn apply<G, R: Rng + ?Sized>(&self, a: &mut G, b: &mut G, rng: &mut R)
    where
        OnePoint: animat_genomes::Crossover<G>,
        TwoPoint: animat_genomes::Crossover<G>,
        Uniform: animat_genomes::Crossover<G>,
    {
        match self {
            CutCrossover::OnePoint => OnePoint.crossover(a, b, rng),
            CutCrossover::TwoPoint => TwoPoint.crossover(a, b, rng),
            CutCrossover::Uniform(u) => u.crossover(a, b, rng),
        }
    }
}

/// Bit-string breeding from an experiment file.
#[derive(Clone, Debug)]
pub struct BitBreeder {
    bits: usize,
    crossover: CutCrossover,
    mutation: BitFlip,
    skip: BernoulliSkip,
}

impl BitBreeder {
    /// Breeds strings of `bits` bits with the operators of `ga`; refuses operators that do not
    /// fit bit strings.
    pub(crate) fn new(bits: usize, ga: &GaSpec) -> Result<Self> {
        let crossover = CutCrossover::of(ga.crossover).ok_or_else(|| {
            Error::param(
                "ga.crossover",
                format!("{:?}", ga.crossover),
                "a crossover for bit strings (one-point, two-point, uniform)",
            )
        })?;
        let rate = match ga.mutation {
            MutationSpec::BitFlip { rate } => rate.unwrap_or(1.0 / bits as f64),
            m => {
                return Err(Error::param(
                    "ga.mutation",
                    format!("{m:?}"),
                    "bit-flip (bit strings)",
                ));
            }
        };
        Ok(Self {
            bits,
            crossover,
            mutation: BitFlip::checked(rate)?,
            skip: BernoulliSkip::tabled(rate),
        })
    }
}

impl Breeder for BitBreeder {
    type Genome = BitString;
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> BitString {
        BitString::random(self.bits, rng)
    }
    fn crossover<R: Rng + ?Sized>(&self, a: &mut BitString, b: &mut BitString, rng: &mut R) {
        self.crossover.apply(a, b, rng);
    }
    fn mutate<R: Rng + ?Sized>(&self, g: &mut BitString, rng: &mut R) {
        self.mutation.mutate_with(&self.skip, g, rng);
    }
}

/// How real vectors are recombined.
#[derive(Clone, Debug)]
enum RealCrossover {
    Cut(CutCrossover),
    Sbx(SbxBounded),
}

/// Real-vector breeding from an experiment file.
#[derive(Clone, Debug)]
pub struct RealBreeder {
    dims: usize,
    bounds: Bounds,
    crossover: RealCrossover,
    mutation: Gaussian,
    skip: BernoulliSkip,
}

impl RealBreeder {
    /// Breeds vectors of `dims` numbers in `bounds` with the operators of `ga`; refuses
    /// operators that do not fit real vectors.
    pub(crate) fn new(dims: usize, bounds: Bounds, ga: &GaSpec) -> Result<Self> {
        let crossover = match ga.crossover {
            CrossoverSpec::Sbx { eta, gene_rate } => {
                RealCrossover::Sbx(SbxBounded::new(eta, bounds)?.with_gene_rate(gene_rate)?)
            }
            spec => RealCrossover::Cut(CutCrossover::of(spec).ok_or_else(|| {
                Error::param(
                    "ga.crossover",
                    format!("{spec:?}"),
                    "a crossover for real vectors (sbx, one-point, two-point, uniform)",
                )
            })?),
        };
        let mutation = match ga.mutation {
            MutationSpec::Gaussian { sigma, rate } => {
                Gaussian::new(sigma, rate.unwrap_or(1.0 / dims as f64), Some(bounds))?
            }
            m => {
                return Err(Error::param(
                    "ga.mutation",
                    format!("{m:?}"),
                    "gaussian (real vectors)",
                ));
            }
        };
        Ok(Self {
            dims,
            bounds,
            crossover,
            skip: BernoulliSkip::tabled(mutation.rate),
            mutation,
        })
    }
}

impl Breeder for RealBreeder {
    type Genome = RealVector;
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> RealVector {
        RealVector::random(self.dims, self.bounds, rng)
    }
    fn crossover<R: Rng + ?Sized>(&self, a: &mut RealVector, b: &mut RealVector, rng: &mut R) {
        match &self.crossover {
            RealCrossover::Cut(c) => c.apply(a, b, rng),
            RealCrossover::Sbx(sbx) => sbx.crossover(a, b, rng),
        }
    }
    fn mutate<R: Rng + ?Sized>(&self, g: &mut RealVector, rng: &mut R) {
        self.mutation.mutate_with(&self.skip, g, rng);
    }
}
