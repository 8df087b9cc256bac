//! `fis-tune`: the membership functions (and optionally the TSK consequents) of a given `.fis`
//! or `.fll` controller tuned against a CSV of inputs and target outputs, by `[ga]`, `[cmaes]`
//! or `[de]` (the RMSE, minimised), or by `[nsga2]` (the RMSE and the number of rules, or of
//! conditions, that a mask of the rules keeps).
//!
//! ```toml
//! [problem]
//! type = "fis-tune"
//!
//! [tune]
//! controller = "fuzzy/obstacle_perturbed.fll"   # relative to the experiment file
//! consequents = false        # TSK: tune the constant and linear consequents too
//! objectives = ["rmse", "rules"]                # [nsga2] only; or ["rmse", "terms"]
//!
//! [data]                     # as tsk-identify's: train, check, test, inputs, outputs, lag
//! train = "../tests/data/fis-tune/obstacle_train.csv"
//! check = "../tests/data/fis-tune/obstacle_check.csv"
//! inputs = ["left", "front", "right"]           # the k-th column feeds the k-th input
//! outputs = ["action"]
//!
//! [cmaes]                    # or [ga], [de], [nsga2]: exactly one
//! sigma = 0.1
//! ```
//!
//! # The encoding
//!
//! A genome is a vector in `[0, 1]^n` ([`Coder`]); every vector decodes to a valid controller,
//! so no evolver can break a membership function:
//!
//! - the points of a term that must stay in order (a triangle's `a <= b <= c`, a trapezoid's
//!   four, a ramp's two in the order it has, the means of a Gaussian product, a discrete term's
//!   `x`s) are a chain inside the interval `[lo, hi]`, the variable's range widened to cover the
//!   term's own points: `x_1 = lo + g_1 (hi - lo)`, `x_k = x_(k-1) + g_k (hi - x_(k-1))`, so the
//!   points are sorted and inside the interval whatever the genes;
//! - a width (a Gaussian's sigma, a bell's `a`, a spike's or cosine's width) is
//!   `w_lo (w_hi / w_lo)^g` with `[w_lo, w_hi] = [span / 1000, span]` widened to cover the
//!   term's own width, so it stays positive (and keeps its sign);
//! - a slope (a bell's `b`, a sigmoid's) is `s (10^(2 g - 1))` of its own magnitude `|s|`, sign
//!   kept: from a tenth to ten times it;
//! - a centre (a Gaussian's mean, a bell's, a singleton's position, a sigmoid's inflection) is
//!   `lo + g (hi - lo)`;
//! - with `consequents = true`, a TSK constant, and a linear consequent's constant, lie in the
//!   output's range widened by its span on each side, and a linear coefficient of input `i` in
//!   `+-2 span_out / span_i` (each widened to cover the controller's own value).
//!
//! Infinite points (open shoulders), heights, binary edges, formulas and rule weights are kept
//! as they are. The encoding is invertible: the controller given is a point of the box
//! ([`Coder::start`]), CMA-ES's initial mean. `[tune] window` narrows each gene to within that
//! distance of the given controller's value in these unit coordinates (the genome's `[0, 1]`
//! is mapped onto the window), so that the GA's, DE's and NSGA-II's random initial
//! populations lie around it.
//!
//! With `[nsga2]` the genome has one more gene per rule: the rule is kept when it is at least
//! 0.5, else its weight is 0 (it never fires). The second objective is the number of rules kept
//! (`"rules"`) or of their conditions that are not don't-care (`"terms"`).
//!
//! The error is the RMSE over every row and output of the data; where a controller's output is
//! not a number (no rule fired and its default is `nan`), the error of that value is the
//! output's range width.

use std::path::{Path, PathBuf};

use animat_arenas::{Arena, ArenaError, Objectives};
use animat_genomes::{Objective, RealVector};
use serde::{Deserialize, Serialize};

use super::ga::GaSpec;
use super::moo::{Nsga2Spec, Shape};
use super::real::{Chosen, CmaesSpec, DeSpec, FunctionEvolver, FunctionState, exactly_one};
use super::tsk::{DataSpec, Sets};
use super::{BenchCase, Cost, PerRun, ProblemType, RunFolder, System, Work};
use crate::config::Src;
use crate::evolve::{Evolver, Front, Nsga2, Nsga2State, Report, SbxPolynomial};
use crate::fuzzy::{FuzzySystem, Kind, Mf};
use crate::rng::MasterRng;
use crate::tsk::Dataset;
use crate::{Error, Result};

/// The `[tune]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuneSpec {
    /// The controller to tune (`.fis` or `.fll`, relative to the experiment file).
    pub controller: String,
    /// Tune the TSK consequents (constant and linear terms) too (default false).
    #[serde(default)]
    pub consequents: bool,
    /// How far from the controller given the search goes, in the unit coordinates of the
    /// encoding: each parameter gene's box is `[u - window, u + window]` of the given value `u`,
    /// within `[0, 1]` (default 1: every valid controller). The initial populations of `[ga]`,
    /// `[de]` and `[nsga2]` are drawn in it.
    #[serde(default = "one")]
    pub window: f64,
    /// The objectives: `["rmse"]` (the default with `[ga]`, `[cmaes]`, `[de]`), or with
    /// `[nsga2]` `["rmse", "rules"]` (its default) or `["rmse", "terms"]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objectives: Option<Vec<String>>,
}

fn one() -> f64 {
    1.0
}

/// The tables of a `fis-tune` experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FisTuneConfig {
    /// `[problem] type = "fis-tune"`.
    pub problem: ProblemType,
    /// The controller and what is tuned.
    pub tune: TuneSpec,
    /// The data: inputs and target outputs.
    pub data: DataSpec,
    /// The GA.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ga: Option<GaSpec>,
    /// CMA-ES.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cmaes: Option<CmaesSpec>,
    /// Differential evolution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub de: Option<DeSpec>,
    /// NSGA-II: the RMSE and a count of rules or conditions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nsga2: Option<Nsga2Spec>,
}

/// What the second objective of `[nsga2]` counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Count {
    /// The rules kept.
    Rules,
    /// The conditions (antecedent clauses that are not don't-care) of the rules kept.
    Terms,
}

impl Count {
    fn name(self) -> &'static str {
        match self {
            Count::Rules => "rules",
            Count::Terms => "terms",
        }
    }
}

impl FisTuneConfig {
    fn chosen(&self) -> Option<Chosen<'_>> {
        Chosen::of(self.ga.as_ref(), self.cmaes.as_ref(), self.de.as_ref())
    }

    /// The second objective (with `[nsga2]`), after [`System::check`].
    fn count(&self) -> Option<Count> {
        self.nsga2.as_ref()?;
        match self.tune.objectives.as_deref() {
            Some([_, c]) if c == "terms" => Some(Count::Terms),
            _ => Some(Count::Rules),
        }
    }

    /// The controller, the coder and the data, loaded and checked against each other.
    fn load(&self) -> Result<(Coder, Sets)> {
        let path = Path::new(&self.tune.controller);
        let sys = FuzzySystem::load(path)?;
        let coder = Coder::new(
            sys,
            &self.tune.controller,
            self.tune.consequents,
            self.tune.window,
            self.count(),
        )?;
        let sets = self.data.load()?;
        let (ni, no) = (coder.base.inputs.len(), coder.base.outputs.len());
        for (key, given, want, what) in [
            ("inputs", &self.data.inputs, ni, "input"),
            ("outputs", &self.data.outputs, no, "output"),
        ] {
            if given.len() != want {
                let names: Vec<&str> = if key == "inputs" {
                    coder.base.inputs.iter().map(|v| v.name.as_str()).collect()
                } else {
                    coder
                        .base
                        .outputs
                        .iter()
                        .map(|o| o.var.name.as_str())
                        .collect()
                };
                return Err(Error::Param {
                    field: format!("data.{key}"),
                    value: format!("{given:?}"),
                    expected: format!(
                        "{want} columns, one per {what} of {} ({}), in its order",
                        self.tune.controller,
                        names.join(", ")
                    ),
                });
            }
        }
        Ok((coder, sets))
    }

    /// The checks that need the controller: the evolver table's population for its genes.
    fn check_loaded(&self, coder: &Coder, src: &Src<'_>) -> Result<()> {
        let n = coder.len();
        if n == 0 {
            return Err(src.field(
                "tune",
                "controller",
                format!("\"{}\"", self.tune.controller),
                "a controller with a parameter to tune (its terms are all fixed: see the \
                 encoding's rules in the documentation)",
            ));
        }
        if let Some(t) = self.chosen() {
            t.check(n, (0.0, 1.0), coder.start(), src)?;
        }
        if let Some(ns) = &self.nsga2 {
            ns.check(
                &Shape {
                    variables: n,
                    objectives: 2,
                    ideal: &[0.0, 0.0],
                },
                src,
            )?;
        }
        Ok(())
    }
}

/// One parameter group of a term and how genes make it (see the module's documentation).
#[derive(Clone, Debug, PartialEq)]
enum Part {
    /// Points kept in order inside `[lo, hi]`, at these indices of the term's parameters, in
    /// increasing order of value.
    Chain { at: Vec<usize>, lo: f64, hi: f64 },
    /// One value in `[lo, hi]`, linearly.
    Line { at: usize, lo: f64, hi: f64 },
    /// One magnitude in `[lo, hi]` (0 < lo <= hi), on a log scale, its sign kept.
    Log {
        at: usize,
        lo: f64,
        hi: f64,
        sign: f64,
    },
}

impl Part {
    fn len(&self) -> usize {
        match self {
            Part::Chain { at, .. } => at.len(),
            _ => 1,
        }
    }

    /// Writes the values that `g` (genes in `[0, 1]`, clamped) makes into `p`.
    fn decode(&self, g: &[f64], p: &mut [f64]) {
        let g = |k: usize| g[k].clamp(0.0, 1.0);
        match self {
            Part::Chain { at, lo, hi } => {
                let mut x = *lo;
                for (k, &i) in at.iter().enumerate() {
                    let next = if k == 0 {
                        lo + g(0) * (hi - lo)
                    } else {
                        x + g(k) * (hi - x)
                    };
                    x = next.clamp(x, *hi);
                    p[i] = x;
                }
            }
            Part::Line { at, lo, hi } => p[*at] = (lo + g(0) * (hi - lo)).clamp(*lo, *hi),
            Part::Log { at, lo, hi, sign } => {
                p[*at] = sign * (lo * (hi / lo).powf(g(0))).clamp(*lo, *hi);
            }
        }
    }

    /// The genes of the values in `p` (the inverse of [`Part::decode`]).
    fn encode(&self, p: &[f64], g: &mut Vec<f64>) {
        let ratio = |num: f64, den: f64| {
            if den > 0.0 {
                (num / den).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        match self {
            Part::Chain { at, lo, hi } => {
                let mut x = *lo;
                for (k, &i) in at.iter().enumerate() {
                    g.push(if k == 0 {
                        ratio(p[i] - lo, hi - lo)
                    } else {
                        ratio(p[i] - x, hi - x)
                    });
                    x = p[i];
                }
            }
            Part::Line { at, lo, hi } => g.push(ratio(p[*at] - lo, hi - lo)),
            Part::Log { at, lo, hi, .. } => g.push(ratio((p[*at].abs() / lo).ln(), (hi / lo).ln())),
        }
    }
}

/// Where a term lives.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Place {
    Input(usize),
    Output(usize),
}

/// A term with genes.
#[derive(Clone, Debug, PartialEq)]
struct Slot {
    place: Place,
    term: usize,
    /// The index of its first gene.
    first: usize,
    parts: Vec<Part>,
}

/// The interval of a chain of `values`: `(lo, hi)` widened to cover them.
fn cover((lo, hi): (f64, f64), values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((lo, hi), |(l, h), v| (l.min(v), h.max(v)))
}

/// The parts of the membership function `mf` of a variable of range `range` (finite), its
/// parameters from `offset` on (a height's term is inside it).
fn mf_parts(mf: &Mf, range: (f64, f64), offset: usize) -> Vec<Part> {
    let p = mf.params();
    let span = range.1 - range.0;
    let chain = |idx: &[usize]| -> Option<Part> {
        let mut at: Vec<usize> = idx.iter().copied().filter(|&i| p[i].is_finite()).collect();
        if at.is_empty() {
            return None;
        }
        at.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
        let (lo, hi) = cover(range, at.iter().map(|&i| p[i]));
        Some(Part::Chain {
            at: at.into_iter().map(|i| i + offset).collect(),
            lo,
            hi,
        })
    };
    let centre = |i: usize| -> Option<Part> {
        p[i].is_finite().then(|| {
            let (lo, hi) = cover(range, [p[i]]);
            Part::Line {
                at: i + offset,
                lo,
                hi,
            }
        })
    };
    let log = |i: usize, lo: f64, hi: f64| -> Option<Part> {
        let v = p[i];
        (v.is_finite() && v != 0.0).then(|| Part::Log {
            at: i + offset,
            lo: lo.min(v.abs()),
            hi: hi.max(v.abs()),
            sign: v.signum(),
        })
    };
    let width = |i: usize| log(i, span * 1e-3, span);
    let slope = |i: usize| log(i, p[i].abs() / 10.0, p[i].abs() * 10.0);
    let parts: Vec<Option<Part>> = match mf {
        Mf::Triangle { .. } => vec![chain(&[0, 1, 2])],
        Mf::Trapezoid { .. } | Mf::PiShape { .. } => vec![chain(&[0, 1, 2, 3])],
        Mf::Rectangle { .. }
        | Mf::Ramp { .. }
        | Mf::SShape { .. }
        | Mf::ZShape { .. }
        | Mf::Concave { .. } => vec![chain(&[0, 1])],
        Mf::Gaussian { .. } => vec![centre(0), width(1)],
        Mf::Bell { .. } => vec![width(0), slope(1), centre(2)],
        Mf::GaussianProduct { .. } => vec![chain(&[0, 2]), width(1), width(3)],
        Mf::Singleton { .. } => vec![centre(0)],
        Mf::Cosine { .. } | Mf::Spike { .. } => vec![centre(0), width(1)],
        Mf::Sigmoid { .. } => vec![centre(0), slope(1)],
        Mf::SigmoidDifference { .. } | Mf::SigmoidProduct { .. } => {
            vec![chain(&[0, 3]), slope(1), slope(2)]
        }
        Mf::Discrete { xy } => {
            let xs: Vec<usize> = (0..xy.len()).map(|k| 2 * k).collect();
            let mut v = vec![chain(&xs)];
            v.extend((0..xy.len()).map(|k| {
                let i = 2 * k + 1;
                p[i].is_finite().then(|| {
                    let (lo, hi) = cover((0.0, 1.0), [p[i]]);
                    Part::Line {
                        at: i + offset,
                        lo,
                        hi,
                    }
                })
            }));
            v
        }
        Mf::Height { mf, .. } => return mf_parts(mf, range, offset),
        Mf::Binary { .. } | Mf::Function { .. } | Mf::Constant { .. } | Mf::Linear { .. } => {
            Vec::new()
        }
    };
    parts.into_iter().flatten().collect()
}

/// The parts of a TSK consequent of an output of range `out` in a system whose inputs have the
/// ranges `inputs`.
fn consequent_parts(mf: &Mf, out: (f64, f64), inputs: &[(f64, f64)]) -> Vec<Part> {
    let span = out.1 - out.0;
    let free = |at: usize, v: f64, (lo, hi): (f64, f64)| {
        v.is_finite().then(|| {
            let (lo, hi) = cover((lo, hi), [v]);
            Part::Line { at, lo, hi }
        })
    };
    let level = (out.0 - span, out.1 + span);
    match mf.unscaled().0 {
        Mf::Constant { value } => free(0, *value, level).into_iter().collect(),
        Mf::Linear { coefficients } => {
            let n = coefficients.len();
            coefficients
                .iter()
                .enumerate()
                .filter_map(|(k, &c)| {
                    if k + 1 == n {
                        free(k, c, level)
                    } else {
                        let s = inputs.get(k).map_or(1.0, |r| r.1 - r.0);
                        let m = 2.0 * span / s;
                        free(k, c, (-m, m))
                    }
                })
                .collect()
        }
        _ => Vec::new(),
    }
}

/// The map from genomes in `[0, 1]^n` to controllers (see the module's documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Coder {
    /// The controller given.
    pub base: FuzzySystem,
    slots: Vec<Slot>,
    /// Genes of parameters (the rule mask's follow).
    params: usize,
    /// The rule mask's objective, when the genome has one.
    count: Option<Count>,
    /// Each output's range width: the error of a value that is not a number.
    widths: Vec<f64>,
    /// The box `(lo, hi)` within `[0, 1]` of each parameter gene (see [`TuneSpec::window`]).
    boxes: Vec<(f64, f64)>,
}

impl Coder {
    /// The coder of `sys` (read from `file`): its membership functions, and with `consequents`
    /// its TSK consequents, each gene within `window` of the controller's value; with `count`, a
    /// rule mask. Refuses a variable whose range is not finite, and `consequents` for a Mamdani
    /// controller, naming `file`.
    pub fn new(
        sys: FuzzySystem,
        file: &str,
        consequents: bool,
        window: f64,
        count: Option<Count>,
    ) -> Result<Self> {
        sys.check()
            .map_err(|e| Error::Other(format!("{file}: {e}")))?;
        if consequents && sys.kind != Kind::Tsk {
            return Err(Error::Param {
                field: "tune.consequents".into(),
                value: "true".into(),
                expected: format!(
                    "false for {file}, a Mamdani controller: its consequents are terms, whose \
                     membership functions are tuned already (true is for TSK consequents)"
                ),
            });
        }
        let vars = sys.inputs.iter().chain(sys.outputs.iter().map(|o| &o.var));
        for v in vars {
            let (lo, hi) = v.range;
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::Other(format!(
                    "{file}: variable `{}` has the range [{lo}, {hi}]: fis-tune needs a finite \
                     range with its start below its end (its terms' points are searched in it)",
                    v.name
                )));
            }
        }
        let ranges: Vec<(f64, f64)> = sys.inputs.iter().map(|v| v.range).collect();
        let mut slots = Vec::new();
        let mut first = 0;
        let mut add = |place: Place, term: usize, parts: Vec<Part>| {
            if parts.is_empty() {
                return;
            }
            let len: usize = parts.iter().map(Part::len).sum();
            slots.push(Slot {
                place,
                term,
                first,
                parts,
            });
            first += len;
        };
        for (i, v) in sys.inputs.iter().enumerate() {
            for (t, term) in v.terms.iter().enumerate() {
                add(Place::Input(i), t, mf_parts(&term.mf, v.range, 0));
            }
        }
        for (o, out) in sys.outputs.iter().enumerate() {
            for (t, term) in out.var.terms.iter().enumerate() {
                let parts = if term.mf.is_functional() {
                    if consequents {
                        consequent_parts(&term.mf, out.var.range, &ranges)
                    } else {
                        Vec::new()
                    }
                } else {
                    mf_parts(&term.mf, out.var.range, 0)
                };
                add(Place::Output(o), t, parts);
            }
        }
        let widths = sys
            .outputs
            .iter()
            .map(|o| o.var.range.1 - o.var.range.0)
            .collect();
        let mut coder = Self {
            base: sys,
            slots,
            params: first,
            count,
            widths,
            boxes: vec![(0.0, 1.0); first],
        };
        coder.boxes = coder
            .unit()
            .into_iter()
            .map(|u| ((u - window).max(0.0), (u + window).min(1.0)))
            .collect();
        Ok(coder)
    }

    /// The controller given in the encoding's unit coordinates (before the window).
    fn unit(&self) -> Vec<f64> {
        let mut g = Vec::with_capacity(self.params);
        for s in &self.slots {
            let p = self.term(s).mf.params();
            for part in &s.parts {
                part.encode(&p, &mut g);
            }
        }
        g
    }

    /// Genes of a genome: the parameters', then one per rule with a mask.
    pub fn len(&self) -> usize {
        self.params + self.count.map_or(0, |_| self.base.rules.len())
    }

    /// Whether the genome is empty (nothing to tune).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Genes of the membership functions and consequents (without the mask).
    pub fn params(&self) -> usize {
        self.params
    }

    /// The genome of the controller given (its mask keeps every rule).
    pub fn start(&self) -> Vec<f64> {
        let mut g: Vec<f64> = self
            .unit()
            .into_iter()
            .zip(&self.boxes)
            .map(|(u, &(lo, hi))| if hi > lo { (u - lo) / (hi - lo) } else { 0.0 })
            .collect();
        g.resize(self.len(), 1.0);
        g
    }

    fn term(&self, s: &Slot) -> &crate::fuzzy::Term {
        match s.place {
            Place::Input(i) => &self.base.inputs[i].terms[s.term],
            Place::Output(o) => &self.base.outputs[o].var.terms[s.term],
        }
    }

    /// The controller of `genes` (of [`Coder::len`]; values outside `[0, 1]` are clamped): its
    /// masked rules with weight 0.
    ///
    /// # Panics
    ///
    /// When `genes` is shorter than [`Coder::len`].
    pub fn decode(&self, genes: &[f64]) -> FuzzySystem {
        let mut sys = self.base.clone();
        let unit: Vec<f64> = genes
            .iter()
            .zip(&self.boxes)
            .map(|(g, &(lo, hi))| lo + g.clamp(0.0, 1.0) * (hi - lo))
            .collect();
        for s in &self.slots {
            let term = match s.place {
                Place::Input(i) => &mut sys.inputs[i].terms[s.term],
                Place::Output(o) => &mut sys.outputs[o].var.terms[s.term],
            };
            let mut p = term.mf.params();
            let mut k = s.first;
            for part in &s.parts {
                part.decode(&unit[k..k + part.len()], &mut p);
                k += part.len();
            }
            if let Some(mf) = term.mf.with_params(&p) {
                term.mf = mf;
            }
        }
        if self.count.is_some() {
            for (r, rule) in sys.rules.iter_mut().enumerate() {
                if !self.keeps(genes, r) {
                    rule.weight = 0.0;
                }
            }
        }
        sys
    }

    /// Whether `genes` keep rule `r`.
    fn keeps(&self, genes: &[f64], r: usize) -> bool {
        self.count.is_none() || genes[self.params + r] >= 0.5
    }

    /// The rules `genes` keep (1-based).
    pub fn kept(&self, genes: &[f64]) -> Vec<usize> {
        (0..self.base.rules.len())
            .filter(|&r| self.keeps(genes, r))
            .map(|r| r + 1)
            .collect()
    }

    /// The second objective of `genes`: the rules kept, or their conditions.
    fn counted(&self, genes: &[f64]) -> f64 {
        let rules = &self.base.rules;
        (0..rules.len())
            .filter(|&r| self.keeps(genes, r))
            .map(|r| match self.count {
                Some(Count::Terms) => rules[r].antecedent.iter().flatten().count(),
                _ => 1,
            })
            .sum::<usize>() as f64
    }

    /// The most the second objective can be.
    fn most(&self) -> f64 {
        self.counted(&vec![1.0; self.len()])
    }

    /// The controller of `genes` as it is written: masked rules left out (kept with weight 0
    /// when the controller has rule blocks or fuzzylite language settings, which number its
    /// rules).
    pub fn written(&self, genes: &[f64]) -> FuzzySystem {
        let mut sys = self.decode(genes);
        if self.count.is_some() && sys.blocks.is_empty() && sys.language.is_none() {
            let kept = self.kept(genes);
            sys.rules = kept.iter().map(|&r| sys.rules[r - 1].clone()).collect();
        }
        sys
    }

    /// The RMSE of `sys` on `data` (every row and output; a value that is not a number counts
    /// as the output's range width).
    pub fn rmse(&self, sys: &FuzzySystem, data: &Dataset) -> std::result::Result<f64, ArenaError> {
        let mut engine = sys
            .engine()
            .map_err(|e| ArenaError::Candidate(e.to_string()))?;
        let m = self.widths.len();
        let mut y = vec![0.0; m];
        let mut sum = 0.0;
        for k in 0..data.len() {
            engine
                .eval(data.xs(k), &mut y)
                .map_err(|e| ArenaError::Candidate(e.to_string()))?;
            for ((v, t), w) in y.iter().zip(data.ys(k)).zip(&self.widths) {
                let d = if v.is_finite() { v - t } else { *w };
                sum += d * d;
            }
        }
        Ok((sum / (data.len() * m).max(1) as f64).sqrt())
    }
}

/// The RMSE of a genome's controller on the training data: the arena of `[ga]`, `[cmaes]` and
/// `[de]`.
#[derive(Clone, Debug)]
pub struct Tuning {
    /// The genomes' controllers.
    pub coder: Coder,
    /// The training data.
    pub train: Dataset,
}

impl Arena<[f64]> for Tuning {
    fn evaluate<R: rand::Rng + ?Sized>(
        &self,
        genes: &[f64],
        _: &mut R,
    ) -> std::result::Result<f64, ArenaError> {
        if genes.len() != self.coder.len() {
            return Err(ArenaError::Candidate(format!(
                "{} genes, the encoding has {}",
                genes.len(),
                self.coder.len()
            )));
        }
        self.coder.rmse(&self.coder.decode(genes), &self.train)
    }

    fn lower_is_better(&self) -> bool {
        true
    }
}

impl Objectives<[f64]> for Tuning {
    fn count(&self) -> usize {
        2
    }

    fn name(&self, k: usize) -> String {
        if k == 0 {
            "rmse".into()
        } else {
            self.coder.count.unwrap_or(Count::Rules).name().into()
        }
    }

    fn label(&self) -> String {
        format!("tuning `{}`", self.coder.base.name)
    }

    fn evaluate_into<R: rand::Rng + ?Sized>(
        &self,
        genes: &[f64],
        rng: &mut R,
        out: &mut [f64],
    ) -> std::result::Result<(), ArenaError> {
        out[0] = self.evaluate(genes, rng)?;
        out[1] = self.coder.counted(genes);
        Ok(())
    }
}

/// The search of a tuning: one of the single-objective evolvers, or NSGA-II.
#[derive(Debug)]
pub enum Search {
    /// `[ga]`, `[cmaes]` or `[de]`.
    One(FunctionEvolver<Tuning>),
    /// `[nsga2]`.
    Front(Nsga2<Tuning, SbxPolynomial>),
}

/// The evolver of a tuning: the search, and the data it reports on.
#[derive(Debug)]
pub struct TuneEvolver {
    /// The search.
    pub search: Search,
    /// The genomes' controllers.
    pub coder: Coder,
    /// The data.
    pub sets: Sets,
}

/// The state of a [`TuneEvolver`]: its search's.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum TuneState {
    /// A single-objective evolver's.
    One(FunctionState),
    /// NSGA-II's population.
    Front(Nsga2State<RealVector>),
}

/// The best of a tuning: a genome, or NSGA-II's first front.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum TuneBest {
    /// The genome of least training RMSE.
    Genome(RealVector),
    /// The first front.
    Front(Front<RealVector>),
}

impl TuneBest {
    /// The genome whose controller is written: the best one, or the front's of least RMSE.
    pub fn genes(&self) -> &[f64] {
        match self {
            TuneBest::Genome(g) => &g.values,
            TuneBest::Front(f) => f
                .members
                .iter()
                .min_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]))
                .map_or(&[][..], |m| &m.genome.values),
        }
    }
}

fn mismatch() -> Error {
    Error::Other("the state is of another evolver than the experiment's".into())
}

impl TuneEvolver {
    /// The RMSE of `genes`' controller on the check data, if there is any.
    fn check_rmse(&self, genes: &[f64]) -> Result<Option<f64>> {
        let Some(check) = &self.sets.check else {
            return Ok(None);
        };
        Ok(Some(self.coder.rmse(&self.coder.decode(genes), check)?))
    }

    /// A single-objective report with the check RMSE of its champion.
    fn one(&self, r: Report<RealVector>) -> Result<Report<TuneBest>> {
        let mut extra = r.extra;
        if let Some((_, g)) = &r.champion
            && let Some(c) = self.check_rmse(&g.values)?
        {
            extra.push(("check_rmse".into(), c));
        }
        Ok(Report {
            stats: r.stats,
            evaluations: r.evaluations,
            champion: r.champion.map(|(s, g)| (s, TuneBest::Genome(g))),
            extra,
        })
    }

    /// NSGA-II's report with the least RMSE of its first front, that member's count and its
    /// check RMSE.
    fn front(
        &self,
        r: Report<Front<RealVector>>,
        s: &Nsga2State<RealVector>,
    ) -> Result<Report<TuneBest>> {
        let mut extra = r.extra;
        if let Some(&i) = s
            .first_front()
            .iter()
            .min_by(|&&a, &&b| s.objectives_of(a)[0].total_cmp(&s.objectives_of(b)[0]))
        {
            let o = s.objectives_of(i);
            extra.push(("rmse".into(), o[0]));
            extra.push((format!("{}_at_least_rmse", self.count_name()), o[1]));
            if let Some(c) = self.check_rmse(&s.genomes[i].values)? {
                extra.push(("check_rmse".into(), c));
            }
        }
        Ok(Report {
            stats: r.stats,
            evaluations: r.evaluations,
            champion: r.champion.map(|(v, f)| (v, TuneBest::Front(f))),
            extra,
        })
    }

    fn count_name(&self) -> &'static str {
        self.coder.count.unwrap_or(Count::Rules).name()
    }
}

impl Evolver for TuneEvolver {
    type State = TuneState;
    type Best = TuneBest;

    fn objective(&self) -> Objective {
        match &self.search {
            Search::One(e) => e.objective(),
            Search::Front(e) => e.objective(),
        }
    }

    fn init(&self, rng: &mut MasterRng) -> Result<(TuneState, Report<TuneBest>)> {
        match &self.search {
            Search::One(e) => {
                let (s, r) = e.init(rng)?;
                Ok((TuneState::One(s), self.one(r)?))
            }
            Search::Front(e) => {
                let (s, r) = e.init(rng)?;
                let r = self.front(r, &s)?;
                Ok((TuneState::Front(s), r))
            }
        }
    }

    fn step(
        &self,
        state: &mut TuneState,
        generation: u64,
        rng: &mut MasterRng,
    ) -> Result<Report<TuneBest>> {
        match (&self.search, state) {
            (Search::One(e), TuneState::One(s)) => self.one(e.step(s, generation, rng)?),
            (Search::Front(e), TuneState::Front(s)) => {
                let r = e.step(s, generation, rng)?;
                self.front(r, s)
            }
            _ => Err(mismatch()),
        }
    }

    fn finished(&self, state: &TuneState) -> Option<String> {
        match (&self.search, state) {
            (Search::One(e), TuneState::One(s)) => e.finished(s),
            _ => None,
        }
    }
}

/// Tuning a controller's membership functions against data (`type = "fis-tune"`).
#[derive(Debug)]
pub struct FisTune;

/// The objectives `[tune] objectives` may name, by evolver.
const ONE: &str = "[\"rmse\"]";
const TWO: &str = "[\"rmse\", \"rules\"] or [\"rmse\", \"terms\"]";

impl System for FisTune {
    const KIND: &'static str = "fis-tune";
    const ABOUT: &'static str = "a .fis/.fll controller's membership functions tuned against data (RMSE), [tune] and [data], by [ga], [cmaes], [de] or [nsga2]";
    type Config = FisTuneConfig;
    type Evolver = TuneEvolver;

    fn check(c: &FisTuneConfig, src: &Src<'_>) -> Result<()> {
        exactly_one(
            Self::KIND,
            &[
                ("ga", c.ga.is_some()),
                ("cmaes", c.cmaes.is_some()),
                ("de", c.de.is_some()),
                ("nsga2", c.nsga2.is_some()),
            ],
            src,
        )?;
        super::tsk::check_data(&c.data, src)?;
        let w = c.tune.window;
        if !(w > 0.0 && w <= 1.0) {
            return Err(src.field("tune", "window", w, "a number in (0, 1]"));
        }
        if let Some(o) = &c.tune.objectives {
            let shown = format!("{o:?}");
            let ok = match (c.nsga2.is_some(), o.as_slice()) {
                (false, [a]) => a == "rmse",
                (true, [a, b]) => a == "rmse" && (b == "rules" || b == "terms"),
                _ => false,
            };
            if !ok {
                let expected = if c.nsga2.is_some() { TWO } else { ONE };
                return Err(src.field(
                    "tune",
                    "objectives",
                    shown,
                    &format!(
                        "{expected} with [{}]",
                        c.chosen().map_or("nsga2", |t| t.table())
                    ),
                ));
            }
        }
        if let Some(cm) = &c.cmaes
            && cm.mean.is_some()
        {
            return Err(src.field(
                "cmaes",
                "mean",
                "given",
                "no mean: CMA-ES starts from the controller's own parameters",
            ));
        }
        Ok(())
    }

    fn resolve(c: &mut FisTuneConfig, base: &Path, src: &Src<'_>) -> Result<()> {
        c.tune.controller = src.resolve(base, &c.tune.controller, "tune", "controller")?;
        super::tsk::resolve_data(&mut c.data, base, src)?;
        let (coder, _) = c.load().map_err(|e| match e {
            Error::Param {
                field,
                value,
                expected,
            } => src.dotted(&field, value, &expected),
            e => src.msg(e.to_string()),
        })?;
        c.check_loaded(&coder, src)
    }

    fn files(c: &FisTuneConfig) -> Vec<PathBuf> {
        let mut v = vec![PathBuf::from(&c.tune.controller)];
        v.extend(super::tsk::data_files(&c.data));
        v
    }

    fn cost(c: &FisTuneConfig) -> Result<Cost> {
        let (coder, sets) = c.load()?;
        let n = coder.len();
        let sys = &coder.base;
        let pop = match (c.chosen(), &c.nsga2) {
            (Some(t), _) => t.largest_population(n, (0.0, 1.0)),
            (None, Some(ns)) => ns.population as f64,
            _ => 0.0,
        };
        let table = format!("{}.population", c.chosen().map_or("nsga2", |t| t.table()));
        let samples: f64 = (0..sys.outputs.len())
            .map(|o| {
                sys.output_method(o)
                    .defuzzifier
                    .sampling()
                    .map_or(1.0, |(r, _)| r as f64)
            })
            .sum();
        let terms: usize = sys.inputs.iter().map(|v| v.terms.len()).sum();
        Ok(Cost::of(
            &[
                (table.as_str(), pop),
                ("rows of data.train", sets.train.len() as f64),
                ("rules", sys.rules.len().max(1) as f64),
                ("(input terms + output samples)", terms as f64 + samples),
            ],
            3.0 * pop * n as f64 * 8.0,
        ))
    }

    fn evolver(c: &FisTuneConfig) -> Result<TuneEvolver> {
        let (coder, sets) = c.load()?;
        c.check_loaded(&coder, &Src::unplaced())?;
        let n = coder.len();
        let arena = Tuning {
            coder: coder.clone(),
            train: sets.train.clone(),
        };
        let search = if let Some(ns) = &c.nsga2 {
            let mut ns = ns.clone();
            if ns.reference.is_none() {
                let given = coder.rmse(&coder.base, &sets.train)?;
                let width = coder.widths.iter().copied().fold(0.0, f64::max);
                ns.reference = Some(vec![width.max(2.0 * given), coder.most() + 1.0]);
            }
            Search::Front(ns.evolver(arena, n)?)
        } else {
            let t = c.chosen().ok_or_else(|| {
                Error::Other(
                    "a `fis-tune` experiment needs an evolver table: [ga], [cmaes], [de] or [nsga2]"
                        .into(),
                )
            })?;
            Search::One(t.evolver(arena, n, (0.0, 1.0), coder.start())?)
        };
        Ok(TuneEvolver {
            search,
            coder,
            sets,
        })
    }

    fn bench() -> Vec<BenchCase> {
        vec![BenchCase {
            name: "fis-tune-obstacle",
            parallel: true,
            long: false,
            work: Work::Experiment {
                text: OBSTACLE.into(),
                generations: Some(100),
                files: OBSTACLE_FILES,
                per_run: PerRun::Generations,
            },
        }]
    }

    fn pictures(c: &FisTuneConfig, run: &RunFolder<'_, Self>) -> Result<Vec<PathBuf>> {
        let (_, state) = run.state()?;
        let Some(best) = &state.best else {
            return Ok(Vec::new());
        };
        let ev = run.evolver;
        // NSGA-II: the final first front's least-RMSE member, as front.json lists it (the
        // champion is the front of the largest hypervolume so far, which may be an earlier one).
        let last = match &state.evolver {
            TuneState::Front(s) => Some(TuneBest::Front(Front::of(s))),
            TuneState::One(_) => None,
        };
        let genes = last.as_ref().unwrap_or(&best.individual).genes();
        if genes.len() != ev.coder.len() {
            return Err(Error::Other(format!(
                "{}: the best genome has {} genes, the experiment's encoding {}",
                run.dir.display(),
                genes.len(),
                ev.coder.len()
            )));
        }
        let mut out = Vec::new();
        let ext = Path::new(&c.tune.controller)
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("fll")
            .to_ascii_lowercase();
        let tuned = run.dir.join(format!("tuned.{ext}"));
        ev.coder.written(genes).save(&tuned)?;
        out.push(tuned);
        out.push(fit_csv(run.dir, ev, genes)?);
        out.push(error_png(run.dir, ev)?);
        out.push(mfs_png(run.dir, &ev.coder.base, &ev.coder.decode(genes))?);
        if let TuneState::Front(s) = &state.evolver {
            out.extend(front_files(run.dir, ev, s, state.seed, state.generation)?);
        }
        Ok(out)
    }
}

/// The shipped recovery experiment (the perturbed obstacle controller tuned by CMA-ES).
pub const OBSTACLE: &str = include_str!("../../experiments/fis-tune.toml");

/// The files [`OBSTACLE`] names.
const OBSTACLE_FILES: &[(&str, &[u8])] = &[
    (
        "fuzzy/obstacle_perturbed.fll",
        include_bytes!("../../experiments/fuzzy/obstacle_perturbed.fll"),
    ),
    (
        "../tests/data/fis-tune/obstacle_train.csv",
        include_bytes!("../../tests/data/fis-tune/obstacle_train.csv"),
    ),
    (
        "../tests/data/fis-tune/obstacle_check.csv",
        include_bytes!("../../tests/data/fis-tune/obstacle_check.csv"),
    ),
];

/// `fit.csv`: the RMSE of the controller given and of the tuned one on each data set.
fn fit_csv(dir: &Path, ev: &TuneEvolver, genes: &[f64]) -> Result<PathBuf> {
    let tuned = ev.coder.decode(genes);
    let mut text = String::from("data,rows,given_rmse,tuned_rmse\n");
    for (name, d) in [
        ("train", Some(&ev.sets.train)),
        ("check", ev.sets.check.as_ref()),
        ("test", ev.sets.test.as_ref()),
    ] {
        let Some(d) = d else { continue };
        let given = ev.coder.rmse(&ev.coder.base, d)?;
        let after = ev.coder.rmse(&tuned, d)?;
        text.push_str(&format!("{name},{},{given:?},{after:?}\n", d.len()));
    }
    let path = dir.join("fit.csv");
    crate::checkpoint::write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

/// `error.png`: the training RMSE of each generation's best (NSGA-II: its front's least) and
/// the check RMSE of that controller, from the log.
fn error_png(dir: &Path, ev: &TuneEvolver) -> Result<PathBuf> {
    use crate::plot::{Series, column, lines, read_log};
    use plotters::style::RGBColor;
    let log = read_log(dir)?;
    let train = match ev.search {
        Search::One(_) => column(&log, "best"),
        Search::Front(_) => column(&log, "rmse"),
    };
    let mut series = vec![Series {
        label: "training RMSE",
        points: train,
        color: RGBColor(0, 90, 200),
    }];
    let check = column(&log, "check_rmse");
    if !check.is_empty() {
        series.push(Series {
            label: "check RMSE",
            points: check,
            color: RGBColor(210, 60, 30),
        });
    }
    let path = dir.join("error.png");
    lines(
        &path,
        &format!("tuning `{}`: error per generation", ev.coder.base.name),
        "generation",
        "RMSE",
        &series,
    )?;
    Ok(path)
}

/// `mfs.png`: the membership functions of each variable (inputs, and a Mamdani controller's
/// outputs) as given and as tuned, one panel per variable.
fn mfs_png(dir: &Path, given: &FuzzySystem, tuned: &FuzzySystem) -> Result<PathBuf> {
    use crate::plot::{Panel, Series, panels};
    use plotters::style::RGBColor;
    let vars = |s: &FuzzySystem| -> Vec<crate::fuzzy::Variable> {
        let mut v = s.inputs.clone();
        v.extend(s.outputs.iter().map(|o| o.var.clone()));
        v
    };
    let (before, after) = (vars(given), vars(tuned));
    let tol = given.tolerance;
    let drawn: Vec<Panel<'_>> = before
        .iter()
        .zip(&after)
        .filter(|(v, _)| v.terms.iter().any(|t| !t.mf.is_functional()))
        .map(|(b, a)| {
            let (lo, hi) = b.range;
            let curve = |mf: &Mf| -> Vec<(f64, f64)> {
                (0..=200)
                    .map(|k| lo + (hi - lo) * k as f64 / 200.0)
                    .map(|x| (x, mf.membership(x, tol)))
                    .collect()
            };
            let mut series = Vec::new();
            for (k, (s, t)) in b.terms.iter().zip(&a.terms).enumerate() {
                if s.mf.is_functional() {
                    continue;
                }
                series.push(Series {
                    label: if k == 0 { "tuned" } else { "" },
                    points: curve(&t.mf),
                    color: RGBColor(0, 90, 200),
                });
                series.push(Series {
                    label: if k == 0 { "given" } else { "" },
                    points: curve(&s.mf),
                    color: RGBColor(170, 170, 170),
                });
            }
            Panel {
                title: format!("`{}`", b.name),
                x_label: "value",
                y_label: "membership",
                series,
            }
        })
        .collect();
    let path = dir.join("mfs.png");
    panels(
        &path,
        &format!("`{}`: membership functions given and tuned", given.name),
        drawn.len().min(3),
        &drawn,
    )?;
    Ok(path)
}

/// One member of `front.json`.
#[derive(Serialize)]
struct Listed {
    rmse: f64,
    count: f64,
    check_rmse: Option<f64>,
    rules: Vec<usize>,
}

/// `front.json` (the final first front, least RMSE first, with each member's kept rules and
/// check RMSE) and `front.png` (the first fronts of generation 0 and of the last).
fn front_files(
    dir: &Path,
    ev: &TuneEvolver,
    s: &Nsga2State<RealVector>,
    seed: u64,
    generation: u64,
) -> Result<Vec<PathBuf>> {
    use crate::plot::{DotPanel, Dots, scatter};
    use plotters::style::RGBColor;
    let Search::Front(nsga) = &ev.search else {
        return Ok(Vec::new());
    };
    let mut last = s.first_front();
    last.sort_by(|&a, &b| s.objectives_of(a)[0].total_cmp(&s.objectives_of(b)[0]));
    let front = last
        .iter()
        .map(|&i| {
            let g = &s.genomes[i].values;
            Ok(Listed {
                rmse: s.objectives_of(i)[0],
                count: s.objectives_of(i)[1],
                check_rmse: ev.check_rmse(g)?,
                rules: ev.coder.kept(g),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let json = dir.join("front.json");
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "generation": generation,
        "objectives": ["rmse", ev.count_name()],
        "reference": nsga.params().reference,
        "hypervolume": nsga.hypervolume(s),
        "front": front,
    }))
    .map_err(|e| Error::Other(format!("{}: {e}", json.display())))?;
    crate::checkpoint::write_atomic(&json, text.as_bytes())?;
    let (start, _) = nsga.init(&mut crate::rng::master(seed))?;
    let of = |st: &Nsga2State<RealVector>| -> Vec<(f64, f64)> {
        st.first_front()
            .iter()
            .map(|&i| (st.objectives_of(i)[1], st.objectives_of(i)[0]))
            .collect()
    };
    let final_label = format!("generation {generation}");
    let x_label = ev.count_name();
    let png = dir.join("front.png");
    scatter(
        &png,
        &format!("tuning `{}`: first fronts", ev.coder.base.name),
        1,
        &[DotPanel {
            title: format!("training RMSE against {x_label}"),
            x_label,
            y_label: "RMSE",
            dots: vec![
                Dots {
                    label: &final_label,
                    points: of(s),
                    color: RGBColor(0, 90, 200),
                    size: 5,
                },
                Dots {
                    label: "generation 0",
                    points: of(&start),
                    color: RGBColor(230, 120, 20),
                    size: 5,
                },
            ],
        }],
    )?;
    Ok(vec![json, png])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sys() -> FuzzySystem {
        let text = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/fuzzy/obstacle_prior.fll"),
        )
        .unwrap();
        FuzzySystem::from_fll(&text, "obstacle_prior.fll").unwrap()
    }

    #[test]
    fn the_controller_given_is_a_point_of_the_box() {
        let c = Coder::new(sys(), "x", false, 1.0, None).unwrap();
        // 9 input triangles and 5 output triangles, three points each.
        assert_eq!(c.len(), 42);
        let g = c.start();
        assert!(g.iter().all(|v| (0.0..=1.0).contains(v)));
        let narrow = Coder::new(sys(), "x", false, 0.2, None).unwrap();
        for (c, g) in [(&c, g.clone()), (&narrow, narrow.start())] {
            let back = c.decode(&g);
            let vars = |s: &FuzzySystem| {
                let mut v = s.inputs.clone();
                v.extend(s.outputs.iter().map(|o| o.var.clone()));
                v
            };
            for (a, b) in vars(&back).iter().zip(&vars(&c.base)) {
                for (s, t) in a.terms.iter().zip(&b.terms) {
                    for (x, y) in s.mf.params().iter().zip(t.mf.params()) {
                        assert!((x - y).abs() < 1e-9, "{:?} {:?}", s.mf, t.mf);
                    }
                }
            }
        }
        // The window's edges are within 0.2 of the given genes in unit coordinates.
        let far = narrow.decode(&vec![1.0; 42]);
        let p = far.inputs[0].terms[0].mf.params();
        assert!(p[0] <= 0.2 * 255.0 + 1e-9, "{p:?}");
    }

    #[test]
    fn every_genome_decodes_to_a_valid_controller() {
        use rand::RngExt;
        let mut rng = crate::rng::master(7);
        let c = Coder::new(sys(), "x", false, 0.3, Some(Count::Terms)).unwrap();
        for _ in 0..200 {
            // Beyond the box too: decoding clamps.
            let g: Vec<f64> = (0..c.len()).map(|_| rng.random_range(-0.5..1.5)).collect();
            let s = c.decode(&g);
            s.check().unwrap();
            for v in s.inputs.iter().chain(s.outputs.iter().map(|o| &o.var)) {
                for t in &v.terms {
                    let p = t.mf.params();
                    assert!(p.windows(2).all(|w| w[0] <= w[1]), "{:?}", t.mf);
                }
            }
        }
    }

    /// The obstacle controller with terms of many shapes on its inputs.
    fn shapes() -> FuzzySystem {
        let mut s = sys();
        let mfs = [
            Mf::Trapezoid {
                a: 0.0,
                b: 20.0,
                c: 60.0,
                d: 120.0,
            },
            Mf::Gaussian {
                mean: 127.5,
                sigma: 30.0,
            },
            Mf::Bell {
                a: 40.0,
                b: 2.0,
                c: 255.0,
            },
            Mf::GaussianProduct {
                mean_a: 20.0,
                sigma_a: 10.0,
                mean_b: 60.0,
                sigma_b: 15.0,
            },
            Mf::PiShape {
                bottom_left: 50.0,
                top_left: 100.0,
                top_right: 150.0,
                bottom_right: 200.0,
            },
            Mf::Ramp {
                start: 200.0,
                end: 50.0,
            },
            Mf::Sigmoid {
                inflection: 60.0,
                slope: -0.2,
            },
            Mf::Height {
                height: 0.5,
                mf: Box::new(Mf::Triangle {
                    a: 50.0,
                    b: 127.5,
                    c: 200.0,
                }),
            },
            Mf::Discrete {
                xy: vec![(100.0, 0.0), (180.0, 1.0), (255.0, 0.2)],
            },
        ];
        for (k, mf) in mfs.into_iter().enumerate() {
            s.inputs[k / 3].terms[k % 3].mf = mf;
        }
        s
    }

    #[test]
    fn terms_of_every_shape_stay_valid_and_keep_their_direction() {
        use rand::RngExt;
        let c = Coder::new(shapes(), "x", false, 1.0, None).unwrap();
        // 4 + 2 + 3 | 4 + 4 + 2 | 2 + 3 + 6 input genes, 15 output genes.
        assert_eq!(c.len(), 30 + 15);
        let back = c.decode(&c.start());
        for (a, b) in back.inputs.iter().zip(&c.base.inputs) {
            for (s, t) in a.terms.iter().zip(&b.terms) {
                for (x, y) in s.mf.params().iter().zip(t.mf.params()) {
                    assert!((x - y).abs() < 1e-9, "{:?} {:?}", s.mf, t.mf);
                }
            }
        }
        let mut rng = crate::rng::master(3);
        for _ in 0..300 {
            let g: Vec<f64> = (0..c.len()).map(|_| rng.random_range(0.0..1.0)).collect();
            let s = c.decode(&g);
            s.check().unwrap();
            for t in s.inputs.iter().flat_map(|v| &v.terms) {
                let p = t.mf.params();
                let ok = match &t.mf {
                    Mf::Trapezoid { .. } | Mf::PiShape { .. } => p.windows(2).all(|w| w[0] <= w[1]),
                    Mf::Gaussian { sigma, .. } => *sigma > 0.0,
                    Mf::Bell { a, b, .. } => *a > 0.0 && *b > 0.0,
                    Mf::GaussianProduct {
                        mean_a,
                        sigma_a,
                        mean_b,
                        sigma_b,
                    } => mean_a <= mean_b && *sigma_a > 0.0 && *sigma_b > 0.0,
                    // A falling ramp stays falling, a falling sigmoid falling.
                    Mf::Ramp { start, end } => start >= end,
                    Mf::Sigmoid { slope, .. } => *slope < 0.0,
                    Mf::Height { height, mf } => {
                        *height == 0.5 && mf.params().windows(2).all(|w| w[0] <= w[1])
                    }
                    Mf::Discrete { xy } => {
                        xy.windows(2).all(|w| w[0].0 <= w[1].0)
                            && xy.iter().all(|&(x, y)| {
                                (0.0..=255.0).contains(&x) && (0.0..=1.0).contains(&y)
                            })
                    }
                    _ => true,
                };
                assert!(ok, "{:?}", t.mf);
                assert!(p.iter().all(|v| v.is_finite()), "{:?}", t.mf);
            }
        }
    }

    #[test]
    fn with_params_gives_back_the_term_of_its_params() {
        for mf in shapes()
            .inputs
            .iter()
            .flat_map(|v| v.terms.iter().map(|t| t.mf.clone()))
        {
            assert_eq!(mf.with_params(&mf.params()), Some(mf.clone()));
            assert_eq!(mf.with_params(&[1.0]), None);
        }
    }

    #[test]
    fn the_mask_counts_rules_or_their_conditions() {
        // The obstacle controller's 10 rules have 3, 2, 2, 3, 1, 1, 2, 2, 2, 2 conditions.
        let rules = Coder::new(sys(), "x", false, 1.0, Some(Count::Rules)).unwrap();
        let terms = Coder::new(sys(), "x", false, 1.0, Some(Count::Terms)).unwrap();
        assert_eq!((rules.len(), terms.len()), (52, 52));
        let mut g = rules.start();
        assert_eq!((rules.counted(&g), terms.counted(&g)), (10.0, 20.0));
        // Rules 1 and 5 dropped: their weights are 0, and the written controller leaves them out.
        g[42] = 0.49;
        g[46] = 0.0;
        assert_eq!((rules.counted(&g), terms.counted(&g)), (8.0, 16.0));
        assert_eq!(rules.kept(&g), vec![2, 3, 4, 6, 7, 8, 9, 10]);
        let d = rules.decode(&g);
        assert_eq!(
            (d.rules[0].weight, d.rules[4].weight, d.rules[1].weight),
            (0.0, 0.0, 1.0)
        );
        let w = rules.written(&g);
        assert_eq!(w.rules.len(), 8);
        assert_eq!(w.rules[0], sys().rules[1]);
        assert_eq!(terms.most(), 20.0);
    }

    #[test]
    fn widths_stay_positive_and_slopes_keep_their_sign() {
        let bell = Mf::Bell {
            a: 2.0,
            b: -3.0,
            c: 5.0,
        };
        let parts = mf_parts(&bell, (0.0, 10.0), 0);
        assert_eq!(parts.len(), 3);
        for g in [0.0, 0.3, 1.0] {
            let mut p = bell.params();
            for part in &parts {
                part.decode(&[g], &mut p);
            }
            assert!(
                p[0] > 0.0 && p[1] < 0.0 && (0.0..=10.0).contains(&p[2]),
                "{p:?}"
            );
            // A slope spans a tenth to ten times its magnitude.
            assert!((0.3..=30.0).contains(&-p[1]), "{p:?}");
        }
    }
}
