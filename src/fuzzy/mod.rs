//! Fuzzy inference: membership functions, norms, Mamdani and TSK systems, and their file formats.
//!
//! A [`FuzzySystem`] is the description (serde, comparable, writable as `.fis`, FLL or FCL);
//! [`FuzzySystem::engine`] compiles it into an [`Engine`] that evaluates it without allocating.
//!
//! ```
//! use animat::fuzzy::{FuzzySystem, Mf};
//!
//! let fll = "Engine: tip
//! InputVariable: service
//!   range: 0 10
//!   term: poor Triangle 0 0 5
//!   term: good Triangle 5 10 10
//! OutputVariable: tip
//!   range: 0 30
//!   aggregation: Maximum
//!   defuzzifier: Centroid 100
//!   default: 15
//!   term: low Triangle 0 5 10
//!   term: high Triangle 20 25 30
//! RuleBlock:
//!   conjunction: Minimum
//!   implication: Minimum
//!   rule: if service is poor then tip is low
//!   rule: if service is good then tip is high
//! ";
//! let sys = FuzzySystem::from_fll(fll, "tip.fll")?;
//! let mut engine = sys.engine()?;
//! let tip = engine.eval1(&[9.0])?;
//! assert!((tip - 25.0).abs() < 0.5);
//! # Ok::<(), animat::fuzzy::FuzzyError>(())
//! ```

mod engine;
mod fcl;
mod fis;
mod fll;
mod function;
mod general;
mod lang;
mod terms;

pub use engine::Engine;
pub use lang::{
    Activation, Comparison, Conclusion, Expr, Hedge, Language, RuleBlockOptions, RuleText, VarRef,
    VariableOptions, WeightedType,
};

use serde::{Deserialize, Serialize};

/// `:line` of a [`FuzzyError::Parse`], nothing when the whole file is at fault (line 0).
fn at_line(line: &usize) -> String {
    if *line == 0 {
        String::new()
    } else {
        format!(":{line}")
    }
}

/// fuzzylite's comparison tolerance (`fl::fuzzylite::macheps`): `a == b` when `|a - b| < 1e-6`.
pub const FUZZYLITE_TOLERANCE: f64 = 1e-6;

/// Errors of the fuzzy engine and its file formats.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FuzzyError {
    /// A file could not be parsed; names the file, the line and the offending text.
    #[error("{file}{}: {message}", at_line(.line))]
    Parse {
        /// The file (or a label for text).
        file: String,
        /// The 1-based line number (0 when the whole file is at fault).
        line: usize,
        /// What is wrong, with the offending text.
        message: String,
    },
    /// The system is inconsistent (a rule names a missing term, a range is inverted, ...).
    #[error("invalid fuzzy system: {0}")]
    Invalid(String),
    /// An input value is NaN or infinite.
    #[error("input `{name}` = {value} is not a finite number")]
    Input {
        /// The input variable.
        name: String,
        /// The value given.
        value: f64,
    },
    /// The wrong number of inputs was given.
    #[error("{given} inputs given, the system has {expected}")]
    Arity {
        /// How many were given.
        given: usize,
        /// How many the system has.
        expected: usize,
    },
}

/// A membership function (or, for TSK outputs, a consequent function).
///
/// Serialized externally tagged (`{"triangle": {"a": 0, ...}}`), so that it also goes through
/// bincode into checkpoints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mf {
    /// Triangle with feet `a`, `c` and peak `b`; `a == b` or `b == c` gives a shoulder (1 at the
    /// vertex side), and an infinite foot an open shoulder.
    Triangle {
        /// Left foot.
        a: f64,
        /// Peak.
        b: f64,
        /// Right foot.
        c: f64,
    },
    /// Trapezoid with feet `a`, `d` and plateau `[b, c]`.
    Trapezoid {
        /// Left foot.
        a: f64,
        /// Start of the plateau.
        b: f64,
        /// End of the plateau.
        c: f64,
        /// Right foot.
        d: f64,
    },
    /// Gaussian `exp(-(x - mean)^2 / (2 sigma^2))`.
    Gaussian {
        /// Centre.
        mean: f64,
        /// Width (> 0).
        sigma: f64,
    },
    /// Generalised bell `1 / (1 + |(x - c) / a|^(2 b))`.
    Bell {
        /// Width.
        a: f64,
        /// Slope.
        b: f64,
        /// Centre.
        c: f64,
    },
    /// 1 at `x`, 0 elsewhere (for weighted-average Mamdani outputs).
    Singleton {
        /// Where the membership is 1.
        x: f64,
    },
    /// fuzzylite's `Rectangle`: 1 on `[start, end]`, 0 elsewhere.
    Rectangle {
        /// Start of the plateau.
        start: f64,
        /// End of the plateau.
        end: f64,
    },
    /// fuzzylite's `GaussianProduct`: a Gaussian rising to `mean_a`, 1 up to `mean_b`, a
    /// Gaussian falling after it (MATLAB's `gauss2mf`).
    GaussianProduct {
        /// Centre of the rising Gaussian.
        mean_a: f64,
        /// Its width.
        sigma_a: f64,
        /// Centre of the falling Gaussian.
        mean_b: f64,
        /// Its width.
        sigma_b: f64,
    },
    /// fuzzylite's `Cosine`: `0.5 (1 + cos(2 pi (x - center) / width))` on
    /// `[center - width / 2, center + width / 2]`, 0 elsewhere.
    Cosine {
        /// Centre.
        center: f64,
        /// Width of the support.
        width: f64,
    },
    /// fuzzylite's `Concave`: rises (or falls, when `inflection > end`) towards 1 at `end`.
    Concave {
        /// Where the membership is 0.5.
        inflection: f64,
        /// Where it reaches 1.
        end: f64,
    },
    /// fuzzylite's `Ramp`: 0 at `start`, 1 at `end` (falling when `end < start`).
    Ramp {
        /// Where the membership is 0.
        start: f64,
        /// Where it is 1.
        end: f64,
    },
    /// fuzzylite's `Sigmoid` `1 / (1 + exp(-slope (x - inflection)))` (MATLAB's `sigmf`).
    Sigmoid {
        /// Where the membership is 0.5.
        inflection: f64,
        /// The slope there (negative: falling).
        slope: f64,
    },
    /// fuzzylite's `SigmoidDifference`: `|s(rising, left) - s(falling, right)|` (MATLAB's
    /// `dsigmf`).
    SigmoidDifference {
        /// Inflection of the first sigmoid.
        left: f64,
        /// Its slope.
        rising: f64,
        /// Slope of the second sigmoid.
        falling: f64,
        /// Its inflection.
        right: f64,
    },
    /// fuzzylite's `SigmoidProduct`: `s(rising, left) s(falling, right)` (MATLAB's `psigmf`).
    SigmoidProduct {
        /// Inflection of the first sigmoid.
        left: f64,
        /// Its slope.
        rising: f64,
        /// Slope of the second sigmoid.
        falling: f64,
        /// Its inflection.
        right: f64,
    },
    /// fuzzylite's `SShape`: a smooth step from 0 at `start` to 1 at `end` (MATLAB's `smf`).
    SShape {
        /// Where the membership leaves 0.
        start: f64,
        /// Where it reaches 1.
        end: f64,
    },
    /// fuzzylite's `ZShape`: a smooth step from 1 at `start` to 0 at `end` (MATLAB's `zmf`).
    ZShape {
        /// Where the membership leaves 1.
        start: f64,
        /// Where it reaches 0.
        end: f64,
    },
    /// fuzzylite's `PiShape`: an S-shape up to a plateau, a Z-shape down (MATLAB's `pimf`).
    PiShape {
        /// Where the membership leaves 0.
        bottom_left: f64,
        /// Where it reaches 1.
        top_left: f64,
        /// Where it leaves 1.
        top_right: f64,
        /// Where it reaches 0.
        bottom_right: f64,
    },
    /// fuzzylite's `Spike` `exp(-|10 (x - center) / width|)` (a width of 0 is read as a
    /// [`Mf::Singleton`]).
    Spike {
        /// Centre.
        center: f64,
        /// Width (not 0).
        width: f64,
    },
    /// fuzzylite's `Binary`: 1 from `start` on towards `direction` (above or below), else 0.
    Binary {
        /// The edge.
        start: f64,
        /// Any number above `start` (1 from `start` up) or below it (1 up to `start`).
        direction: f64,
    },
    /// fuzzylite's `Discrete`: points `(x, y)` in increasing `x`, interpolated linearly between
    /// them, the first and last `y` held beyond the ends.
    Discrete {
        /// The points.
        xy: Vec<(f64, f64)>,
    },
    /// fuzzylite's `Function`: a formula of the variables' values (and of `x`, the point where
    /// the membership is asked), with fuzzylite's operators and functions. As an output term of
    /// a weighted defuzzifier it gives the consequent value; the engine evaluates it.
    Function {
        /// The formula, as written.
        formula: String,
    },
    /// A term scaled by a height other than 1 (fuzzylite's optional last parameter of every
    /// membership function).
    Height {
        /// The height (the membership is `height` times the term's).
        height: f64,
        /// The term.
        mf: Box<Mf>,
    },
    /// TSK zero-order consequent `z = value`.
    Constant {
        /// The value.
        value: f64,
    },
    /// TSK first-order consequent `z = c_1 x_1 + ... + c_n x_n + c_0`, coefficients in input order,
    /// constant last (MATLAB's order).
    Linear {
        /// `n + 1` coefficients.
        coefficients: Vec<f64>,
    },
}

#[inline]
fn eq(a: f64, b: f64, tol: f64) -> bool {
    a == b || (a - b).abs() < tol
}
#[inline]
fn lt(a: f64, b: f64, tol: f64) -> bool {
    !eq(a, b, tol) && a < b
}
#[inline]
fn gt(a: f64, b: f64, tol: f64) -> bool {
    !eq(a, b, tol) && a > b
}

impl Mf {
    /// The consequent value of a TSK term (or the position of a singleton) for `inputs`
    /// (`None` for membership functions and for a [`Mf::Function`], which the engine evaluates).
    pub fn consequent(&self, inputs: &[f64]) -> Option<f64> {
        match self {
            Mf::Constant { value } => Some(*value),
            Mf::Singleton { x } => Some(*x),
            Mf::Linear { coefficients } => {
                let (c0, cs) = coefficients.split_last()?;
                Some(cs.iter().zip(inputs).map(|(c, x)| c * x).sum::<f64>() + c0)
            }
            // fuzzylite's constant and linear terms ignore their height.
            Mf::Height { mf, .. } if matches!(**mf, Mf::Constant { .. } | Mf::Linear { .. }) => {
                mf.consequent(inputs)
            }
            _ => None,
        }
    }

    /// The interval outside which the membership is 0 (infinite where it is not bounded).
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Mf::Triangle { a, c, .. } => (a, c),
            Mf::Trapezoid { a, d, .. } => (a, d),
            Mf::Singleton { x } => (x, x),
            Mf::Rectangle { start, end } => (start, end),
            Mf::Cosine { center, width } => {
                (center - 0.5 * width.abs(), center + 0.5 * width.abs())
            }
            Mf::PiShape {
                bottom_left,
                bottom_right,
                ..
            } => (bottom_left, bottom_right),
            Mf::Height { ref mf, .. } => mf.support(),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }

    /// The parameters in the order the file formats write them (a height last; a discrete
    /// term's points as `x y` pairs; none for a function, whose formula is text).
    pub fn params(&self) -> Vec<f64> {
        match self {
            Mf::Triangle { a, b, c } => vec![*a, *b, *c],
            Mf::Trapezoid { a, b, c, d } => vec![*a, *b, *c, *d],
            Mf::Gaussian { mean, sigma } => vec![*mean, *sigma],
            Mf::Bell { a, b, c } => vec![*a, *b, *c],
            Mf::Singleton { x } => vec![*x],
            Mf::Constant { value } => vec![*value],
            Mf::Linear { coefficients } => coefficients.clone(),
            Mf::Rectangle { start, end }
            | Mf::Ramp { start, end }
            | Mf::SShape { start, end }
            | Mf::ZShape { start, end } => vec![*start, *end],
            Mf::GaussianProduct {
                mean_a,
                sigma_a,
                mean_b,
                sigma_b,
            } => vec![*mean_a, *sigma_a, *mean_b, *sigma_b],
            Mf::Cosine { center, width } | Mf::Spike { center, width } => vec![*center, *width],
            Mf::Concave { inflection, end } => vec![*inflection, *end],
            Mf::Sigmoid { inflection, slope } => vec![*inflection, *slope],
            Mf::SigmoidDifference {
                left,
                rising,
                falling,
                right,
            }
            | Mf::SigmoidProduct {
                left,
                rising,
                falling,
                right,
            } => vec![*left, *rising, *falling, *right],
            Mf::PiShape {
                bottom_left,
                top_left,
                top_right,
                bottom_right,
            } => vec![*bottom_left, *top_left, *top_right, *bottom_right],
            Mf::Binary { start, direction } => vec![*start, *direction],
            Mf::Discrete { xy } => xy.iter().flat_map(|&(x, y)| [x, y]).collect(),
            Mf::Function { .. } => Vec::new(),
            Mf::Height { height, mf } => {
                let mut p = mf.params();
                p.push(*height);
                p
            }
        }
    }

    /// The same kind of term with the parameters `p`, in the order of [`Mf::params`] (a height
    /// last; a discrete term's points as `x y` pairs): `None` when `p` has another length. The
    /// result is not checked (see [`FuzzySystem::check`]).
    pub fn with_params(&self, p: &[f64]) -> Option<Mf> {
        let n = self.params().len();
        if p.len() != n {
            return None;
        }
        Some(match self {
            Mf::Triangle { .. } => Mf::Triangle {
                a: p[0],
                b: p[1],
                c: p[2],
            },
            Mf::Trapezoid { .. } => Mf::Trapezoid {
                a: p[0],
                b: p[1],
                c: p[2],
                d: p[3],
            },
            Mf::Gaussian { .. } => Mf::Gaussian {
                mean: p[0],
                sigma: p[1],
            },
            Mf::Bell { .. } => Mf::Bell {
                a: p[0],
                b: p[1],
                c: p[2],
            },
            Mf::Singleton { .. } => Mf::Singleton { x: p[0] },
            Mf::Constant { .. } => Mf::Constant { value: p[0] },
            Mf::Linear { .. } => Mf::Linear {
                coefficients: p.to_vec(),
            },
            Mf::Rectangle { .. } => Mf::Rectangle {
                start: p[0],
                end: p[1],
            },
            Mf::Ramp { .. } => Mf::Ramp {
                start: p[0],
                end: p[1],
            },
            Mf::SShape { .. } => Mf::SShape {
                start: p[0],
                end: p[1],
            },
            Mf::ZShape { .. } => Mf::ZShape {
                start: p[0],
                end: p[1],
            },
            Mf::GaussianProduct { .. } => Mf::GaussianProduct {
                mean_a: p[0],
                sigma_a: p[1],
                mean_b: p[2],
                sigma_b: p[3],
            },
            Mf::Cosine { .. } => Mf::Cosine {
                center: p[0],
                width: p[1],
            },
            Mf::Spike { .. } => Mf::Spike {
                center: p[0],
                width: p[1],
            },
            Mf::Concave { .. } => Mf::Concave {
                inflection: p[0],
                end: p[1],
            },
            Mf::Sigmoid { .. } => Mf::Sigmoid {
                inflection: p[0],
                slope: p[1],
            },
            Mf::SigmoidDifference { .. } => Mf::SigmoidDifference {
                left: p[0],
                rising: p[1],
                falling: p[2],
                right: p[3],
            },
            Mf::SigmoidProduct { .. } => Mf::SigmoidProduct {
                left: p[0],
                rising: p[1],
                falling: p[2],
                right: p[3],
            },
            Mf::PiShape { .. } => Mf::PiShape {
                bottom_left: p[0],
                top_left: p[1],
                top_right: p[2],
                bottom_right: p[3],
            },
            Mf::Binary { .. } => Mf::Binary {
                start: p[0],
                direction: p[1],
            },
            Mf::Discrete { .. } => Mf::Discrete {
                xy: p.chunks(2).map(|c| (c[0], c[1])).collect(),
            },
            Mf::Function { formula } => Mf::Function {
                formula: formula.clone(),
            },
            Mf::Height { mf, .. } => Mf::Height {
                height: p[n - 1],
                mf: Box::new(mf.with_params(&p[..n - 1])?),
            },
        })
    }

    /// fuzzylite's name of the term's type (`Triangle`, ..., `Spike` for a singleton).
    pub fn type_name(&self) -> &'static str {
        match self {
            Mf::Triangle { .. } => "Triangle",
            Mf::Trapezoid { .. } => "Trapezoid",
            Mf::Gaussian { .. } => "Gaussian",
            Mf::Bell { .. } => "Bell",
            Mf::Singleton { .. } | Mf::Spike { .. } => "Spike",
            Mf::Constant { .. } => "Constant",
            Mf::Linear { .. } => "Linear",
            Mf::Rectangle { .. } => "Rectangle",
            Mf::GaussianProduct { .. } => "GaussianProduct",
            Mf::Cosine { .. } => "Cosine",
            Mf::Concave { .. } => "Concave",
            Mf::Ramp { .. } => "Ramp",
            Mf::Sigmoid { .. } => "Sigmoid",
            Mf::SigmoidDifference { .. } => "SigmoidDifference",
            Mf::SigmoidProduct { .. } => "SigmoidProduct",
            Mf::SShape { .. } => "SShape",
            Mf::ZShape { .. } => "ZShape",
            Mf::PiShape { .. } => "PiShape",
            Mf::Binary { .. } => "Binary",
            Mf::Discrete { .. } => "Discrete",
            Mf::Function { .. } => "Function",
            Mf::Height { mf, .. } => mf.type_name(),
        }
    }

    /// Whether it is a consequent function (constant, linear or function) rather than a
    /// membership function.
    pub fn is_functional(&self) -> bool {
        matches!(
            self.unscaled().0,
            Mf::Constant { .. } | Mf::Linear { .. } | Mf::Function { .. }
        )
    }

    fn check(&self, what: &str) -> Result<(), FuzzyError> {
        let p = self.params();
        let bad = |m: &str| {
            Err(FuzzyError::Invalid(format!(
                "{what}: {m} (parameters {p:?})"
            )))
        };
        if p.iter().any(|v| v.is_nan()) {
            return bad("a parameter is NaN");
        }
        match *self {
            Mf::Triangle { a, b, c } if !(a <= b && b <= c) => bad("needs a <= b <= c"),
            Mf::Trapezoid { a, b, c, d } if !(a <= b && b <= c && c <= d) => {
                bad("needs a <= b <= c <= d")
            }
            Mf::Gaussian { sigma, .. } if !(sigma > 0.0 && sigma.is_finite()) => {
                bad("needs sigma > 0")
            }
            Mf::Bell { a: 0.0, .. } => bad("needs a != 0"),
            Mf::Cosine { width: 0.0, .. } => bad("needs width != 0"),
            Mf::Spike { width: 0.0, .. } => bad("needs width != 0"),
            Mf::Discrete { ref xy } if xy.is_empty() => bad("needs at least one point"),
            Mf::Discrete { ref xy } if xy.windows(2).any(|w| w[0].0 > w[1].0) => {
                bad("needs its points in increasing x")
            }
            Mf::Function { ref formula } if formula.trim().is_empty() => bad("has no formula"),
            Mf::Height { ref mf, .. } if matches!(**mf, Mf::Height { .. }) => {
                bad("has two heights")
            }
            Mf::Height { ref mf, .. } => mf.check(what),
            _ => Ok(()),
        }
    }
}

/// A name that FLL, `.fis` and FCL all carry unchanged: letters, digits, `_`, `-` and `.`.
pub(crate) fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

/// A t-norm (fuzzy AND, implication), each as fuzzylite 6 computes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TNorm {
    /// `min(a, b)` (for implication: clipping).
    Minimum,
    /// `a * b` (fuzzylite's `AlgebraicProduct`; for implication: scaling).
    Product,
    /// `max(0, a + b - 1)`.
    BoundedDifference,
    /// `min(a, b)` when `max(a, b) = 1`, else 0.
    DrasticProduct,
    /// `a b / (2 - (a + b - a b))`.
    EinsteinProduct,
    /// `a b / (a + b - a b)` (0 when `a + b = 0`).
    HamacherProduct,
    /// `min(a, b)` when `a + b > 1`, else 0.
    NilpotentMinimum,
}

impl TNorm {
    /// Every t-norm, in fuzzylite's order.
    pub const ALL: [TNorm; 7] = [
        TNorm::Minimum,
        TNorm::Product,
        TNorm::BoundedDifference,
        TNorm::DrasticProduct,
        TNorm::EinsteinProduct,
        TNorm::HamacherProduct,
        TNorm::NilpotentMinimum,
    ];

    /// Applies the norm (the comparisons of the drastic, Hamacher and nilpotent norms exact).
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        self.apply_tol(a, b, 0.0)
    }

    /// Applies the norm, comparing with tolerance `tol` where the norm compares
    /// ([`FUZZYLITE_TOLERANCE`] to reproduce fuzzylite).
    #[inline]
    pub fn apply_tol(self, a: f64, b: f64, tol: f64) -> f64 {
        match self {
            TNorm::Minimum => a.min(b),
            TNorm::Product => a * b,
            TNorm::BoundedDifference => (a + b - 1.0).max(0.0),
            TNorm::DrasticProduct => {
                if eq(a.max(b), 1.0, tol) {
                    a.min(b)
                } else {
                    0.0
                }
            }
            TNorm::EinsteinProduct => (a * b) / (2.0 - (a + b - a * b)),
            TNorm::HamacherProduct => {
                if eq(a + b, 0.0, tol) {
                    0.0
                } else {
                    (a * b) / (a + b - a * b)
                }
            }
            TNorm::NilpotentMinimum => {
                if gt(a + b, 1.0, tol) {
                    a.min(b)
                } else {
                    0.0
                }
            }
        }
    }

    /// fuzzylite's class name (what FLL writes).
    pub fn fuzzylite_name(self) -> &'static str {
        match self {
            TNorm::Minimum => "Minimum",
            TNorm::Product => "AlgebraicProduct",
            TNorm::BoundedDifference => "BoundedDifference",
            TNorm::DrasticProduct => "DrasticProduct",
            TNorm::EinsteinProduct => "EinsteinProduct",
            TNorm::HamacherProduct => "HamacherProduct",
            TNorm::NilpotentMinimum => "NilpotentMinimum",
        }
    }
}

/// An s-norm (fuzzy OR, aggregation), each as fuzzylite 6 computes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SNorm {
    /// `max(a, b)`.
    Maximum,
    /// `min(1, a + b)`.
    BoundedSum,
    /// `a + b` (fuzzylite's `UnboundedSum`, MATLAB's `sum` aggregation).
    Sum,
    /// `a + b - a b` (fuzzylite's `AlgebraicSum`, MATLAB's `probor`).
    ProbabilisticSum,
    /// `max(a, b)` when `min(a, b) = 0`, else 1.
    DrasticSum,
    /// `(a + b) / (1 + a b)`.
    EinsteinSum,
    /// `(a + b - 2 a b) / (1 - a b)` (1 when `a b = 1`).
    HamacherSum,
    /// `max(a, b)` when `a + b < 1`, else 1.
    NilpotentMaximum,
    /// `(a + b) / max(1, a + b)`.
    NormalizedSum,
}

impl SNorm {
    /// Every s-norm, in fuzzylite's order.
    pub const ALL: [SNorm; 9] = [
        SNorm::Maximum,
        SNorm::ProbabilisticSum,
        SNorm::BoundedSum,
        SNorm::DrasticSum,
        SNorm::EinsteinSum,
        SNorm::HamacherSum,
        SNorm::NilpotentMaximum,
        SNorm::NormalizedSum,
        SNorm::Sum,
    ];

    /// Applies the norm (the comparisons of the drastic, Hamacher and nilpotent norms exact).
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        self.apply_tol(a, b, 0.0)
    }

    /// Applies the norm, comparing with tolerance `tol` where the norm compares
    /// ([`FUZZYLITE_TOLERANCE`] to reproduce fuzzylite).
    #[inline]
    pub fn apply_tol(self, a: f64, b: f64, tol: f64) -> f64 {
        match self {
            SNorm::Maximum => a.max(b),
            SNorm::BoundedSum => (a + b).min(1.0),
            SNorm::Sum => a + b,
            SNorm::ProbabilisticSum => a + b - a * b,
            SNorm::DrasticSum => {
                if eq(a.min(b), 0.0, tol) {
                    a.max(b)
                } else {
                    1.0
                }
            }
            SNorm::EinsteinSum => (a + b) / (1.0 + a * b),
            SNorm::HamacherSum => {
                if eq(a * b, 1.0, tol) {
                    1.0
                } else {
                    (a + b - 2.0 * a * b) / (1.0 - a * b)
                }
            }
            SNorm::NilpotentMaximum => {
                if lt(a + b, 1.0, tol) {
                    a.max(b)
                } else {
                    1.0
                }
            }
            SNorm::NormalizedSum => (a + b) / (a + b).max(1.0),
        }
    }

    /// fuzzylite's class name (what FLL writes).
    pub fn fuzzylite_name(self) -> &'static str {
        match self {
            SNorm::Maximum => "Maximum",
            SNorm::BoundedSum => "BoundedSum",
            SNorm::Sum => "UnboundedSum",
            SNorm::ProbabilisticSum => "AlgebraicSum",
            SNorm::DrasticSum => "DrasticSum",
            SNorm::EinsteinSum => "EinsteinSum",
            SNorm::HamacherSum => "HamacherSum",
            SNorm::NilpotentMaximum => "NilpotentMaximum",
            SNorm::NormalizedSum => "NormalizedSum",
        }
    }
}

/// Where a numeric centroid samples the output range `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Grid {
    /// `x_i = lo + (i + 0.5) (hi - lo) / n`, `i = 0..n` (fuzzylite's midpoint rule).
    Midpoint,
    /// `n` points from `lo` to `hi` inclusive (MATLAB's `linspace`).
    Endpoints,
}

/// How a Mamdani output fuzzy set (or a TSK rule set) becomes a number.
///
/// The sampled defuzzifiers (centroid, bisector and the three maxima) evaluate the aggregate on
/// `resolution` points of the output range. On the [`Grid::Midpoint`] grid they compute exactly
/// what fuzzylite 6 computes (its `Centroid`, `Bisector`, `MeanOfMaximum`, `SmallestOfMaximum`,
/// `LargestOfMaximum`, comparing with the system's tolerance); on the [`Grid::Endpoints`] grid
/// what MATLAB's `defuzz` computes (`centroid`, `bisector`, `mom`, `som`, `lom`: there the
/// smallest and largest of maximum are the maximisers of smallest and largest magnitude, and the
/// mean of maximum averages every maximiser). When the aggregate is 0 on every sample the output
/// takes its default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Defuzzifier {
    /// Numeric centroid `sum x_i mu(x_i) / sum mu(x_i)` over `resolution` samples.
    Centroid {
        /// Number of samples.
        resolution: usize,
        /// Where the samples lie.
        grid: Grid,
    },
    /// Exact centroid of the piecewise-linear aggregate (triangle and trapezoid terms only, maximum
    /// or sum aggregation; [`FuzzySystem::check`] refuses the rest), computed by integrating
    /// between breakpoints.
    ExactCentroid,
    /// `sum w_r z_r / sum w_r` over fired rules (TSK, or singleton Mamdani outputs).
    WeightedAverage,
    /// `sum w_r z_r` over fired rules.
    WeightedSum,
    /// The point that splits the sampled area in two halves (fuzzylite: walks in from both ends,
    /// then interpolates; MATLAB: the first sample where the running sum reaches half).
    Bisector {
        /// Number of samples.
        resolution: usize,
        /// Where the samples lie.
        grid: Grid,
    },
    /// The middle of the maximum (fuzzylite: of the first plateau of maximum samples; MATLAB: the
    /// mean of all maximum samples).
    MeanOfMaximum {
        /// Number of samples.
        resolution: usize,
        /// Where the samples lie.
        grid: Grid,
    },
    /// The smallest sample of maximum membership (MATLAB: of smallest magnitude).
    SmallestOfMaximum {
        /// Number of samples.
        resolution: usize,
        /// Where the samples lie.
        grid: Grid,
    },
    /// The largest sample of maximum membership (MATLAB: of largest magnitude).
    LargestOfMaximum {
        /// Number of samples.
        resolution: usize,
        /// Where the samples lie.
        grid: Grid,
    },
}

impl Defuzzifier {
    /// The resolution and grid of a sampled defuzzifier (`None` for the exact centroid and the
    /// weighted ones).
    pub fn sampling(self) -> Option<(usize, Grid)> {
        match self {
            Defuzzifier::Centroid { resolution, grid }
            | Defuzzifier::Bisector { resolution, grid }
            | Defuzzifier::MeanOfMaximum { resolution, grid }
            | Defuzzifier::SmallestOfMaximum { resolution, grid }
            | Defuzzifier::LargestOfMaximum { resolution, grid } => Some((resolution, grid)),
            Defuzzifier::ExactCentroid
            | Defuzzifier::WeightedAverage
            | Defuzzifier::WeightedSum => None,
        }
    }

    /// The same defuzzifier sampled with `resolution` points on `grid` (unchanged when it does not
    /// sample).
    pub fn with_sampling(self, resolution: usize, grid: Grid) -> Self {
        match self {
            Defuzzifier::Centroid { .. } => Defuzzifier::Centroid { resolution, grid },
            Defuzzifier::Bisector { .. } => Defuzzifier::Bisector { resolution, grid },
            Defuzzifier::MeanOfMaximum { .. } => Defuzzifier::MeanOfMaximum { resolution, grid },
            Defuzzifier::SmallestOfMaximum { .. } => {
                Defuzzifier::SmallestOfMaximum { resolution, grid }
            }
            Defuzzifier::LargestOfMaximum { .. } => {
                Defuzzifier::LargestOfMaximum { resolution, grid }
            }
            d => d,
        }
    }

    /// Whether it averages rule consequents (weighted average or sum) instead of a fuzzy set.
    pub fn is_weighted(self) -> bool {
        matches!(
            self,
            Defuzzifier::WeightedAverage | Defuzzifier::WeightedSum
        )
    }
}

/// An output's aggregation and defuzzifier.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutputMethod {
    /// How the output's activated terms combine (Mamdani).
    pub aggregation: SNorm,
    /// How the output's fuzzy set (or its rules' consequents) becomes a number.
    pub defuzzifier: Defuzzifier,
}

/// The operators of a rule block: the rules from `start` up to the next block's `start` (or the
/// end) are evaluated with them (fuzzylite's `RuleBlock`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RuleBlock {
    /// The block's name (as written in FLL and FCL).
    pub name: String,
    /// Index of the block's first rule in [`FuzzySystem::rules`].
    pub start: usize,
    /// Fuzzy AND.
    pub and: TNorm,
    /// Fuzzy OR.
    pub or: SNorm,
    /// Implication (Mamdani).
    pub implication: TNorm,
}

/// A named term of a linguistic variable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Term {
    /// The term's name.
    pub name: String,
    /// Its membership (or consequent) function.
    pub mf: Mf,
}

/// A linguistic variable: a name, a range and its terms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    /// The variable's name.
    pub name: String,
    /// The range `[min, max]`.
    pub range: (f64, f64),
    /// The terms.
    pub terms: Vec<Term>,
}

/// An output variable: a variable with the value it takes when no rule fires.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Output {
    /// The variable.
    pub var: Variable,
    /// The value when no rule fires for the output (or all firing is below the minimum); NaN
    /// (fuzzylite's `default: nan`) makes the output NaN then.
    pub default: f64,
}

/// Outputs compare equal when their variables are equal and their defaults are equal or both
/// NaN (so that a system with `default: nan` equals itself).
impl PartialEq for Output {
    fn eq(&self, other: &Self) -> bool {
        self.var == other.var
            && (self.default == other.default || (self.default.is_nan() && other.default.is_nan()))
    }
}

/// How a rule's antecedent clauses combine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Connective {
    /// All clauses (the system's AND norm).
    And,
    /// Any clause (the system's OR norm).
    Or,
}

/// `if x_1 is A_1 and ... then y_1 is B_1, ...`; `None` is "don't care" (a missing clause).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rule {
    /// One entry per input: the term index, or `None` for don't care.
    pub antecedent: Vec<Option<usize>>,
    /// One entry per output: the term index, or `None` when the rule says nothing of it.
    pub consequent: Vec<Option<usize>>,
    /// The rule's weight (multiplies its firing strength).
    pub weight: f64,
    /// How the clauses combine.
    pub connective: Connective,
}

/// Mamdani or Takagi-Sugeno-Kang.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Fuzzy consequents, aggregated and defuzzified.
    Mamdani,
    /// Function consequents (constant or linear), averaged by firing strength.
    Tsk,
}

/// A complete fuzzy inference system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FuzzySystem {
    /// The system's name.
    pub name: String,
    /// Mamdani or TSK.
    pub kind: Kind,
    /// The inputs.
    pub inputs: Vec<Variable>,
    /// The outputs.
    pub outputs: Vec<Output>,
    /// The rules.
    pub rules: Vec<Rule>,
    /// Fuzzy AND (of the first rule block; see [`FuzzySystem::blocks`]).
    pub and: TNorm,
    /// Fuzzy OR (of the first rule block).
    pub or: SNorm,
    /// Implication (Mamdani; of the first rule block).
    pub implication: TNorm,
    /// Aggregation (Mamdani; of every output without its own, see
    /// [`FuzzySystem::output_methods`]).
    pub aggregation: SNorm,
    /// Defuzzification (of every output without its own).
    pub defuzzifier: Defuzzifier,
    /// A rule fires only when its strength exceeds this (0 = any positive strength).
    pub min_firing: f64,
    /// Comparison tolerance: 0 for plain IEEE comparisons, [`FUZZYLITE_TOLERANCE`] to reproduce
    /// fuzzylite (which uses it in membership functions and in the rule-fires test).
    pub tolerance: f64,
    /// Outputs whose aggregation and defuzzifier differ from the system's `aggregation` and
    /// `defuzzifier`: entry `o` (when present and `Some`) is output `o`'s own; the others use the
    /// system's. Empty for a system whose outputs all agree.
    #[serde(default)]
    pub output_methods: Vec<Option<OutputMethod>>,
    /// Rule blocks after the first: the rules before `blocks[0].start` (all rules, when empty) use
    /// the system's `and`, `or` and `implication`; the rules from each block's `start` on use that
    /// block's. Starts must not decrease and must not exceed the number of rules.
    #[serde(default)]
    pub blocks: Vec<RuleBlock>,
    /// What fuzzylite's language says beyond the fields above: rule expressions with hedges,
    /// parentheses and output variables, activation methods, disabled variables and rule
    /// blocks, `lock-range` and `lock-previous`, the weighted defuzzifiers' types. `None` for a
    /// system that needs none of it (the engine then takes its fast paths).
    #[serde(default)]
    pub language: Option<Box<Language>>,
}

impl FuzzySystem {
    /// An empty Mamdani system with the given norms (product AND, max OR, min implication, max
    /// aggregation, centroid over 200 midpoints: the maze controller's settings).
    pub fn mamdani(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            kind: Kind::Mamdani,
            inputs: Vec::new(),
            outputs: Vec::new(),
            rules: Vec::new(),
            and: TNorm::Product,
            or: SNorm::Maximum,
            implication: TNorm::Minimum,
            aggregation: SNorm::Maximum,
            defuzzifier: Defuzzifier::Centroid {
                resolution: 200,
                grid: Grid::Midpoint,
            },
            min_firing: 0.0,
            tolerance: 0.0,
            output_methods: Vec::new(),
            blocks: Vec::new(),
            language: None,
        }
    }

    /// An empty first-order TSK system with MATLAB's sugeno settings: product AND, probabilistic
    /// OR, product implication, sum aggregation, weighted average (what `.fis` writes as
    /// `sugeno`/`wtaver`; the identification of [`crate::tsk`] builds its models on it).
    pub fn tsk(name: impl Into<String>) -> Self {
        Self {
            kind: Kind::Tsk,
            or: SNorm::ProbabilisticSum,
            implication: TNorm::Product,
            aggregation: SNorm::Sum,
            defuzzifier: Defuzzifier::WeightedAverage,
            ..Self::mamdani(name)
        }
    }

    /// The aggregation and defuzzifier of output `o` (its own, or the system's).
    pub fn output_method(&self, o: usize) -> OutputMethod {
        self.output_methods
            .get(o)
            .copied()
            .flatten()
            .unwrap_or(OutputMethod {
                aggregation: self.aggregation,
                defuzzifier: self.defuzzifier,
            })
    }

    /// The block rule `r` belongs to: `None` for the first (the system's operators), else the
    /// index into [`FuzzySystem::blocks`].
    pub fn block_of(&self, r: usize) -> Option<usize> {
        self.blocks.iter().rposition(|b| b.start <= r)
    }

    /// The AND, OR and implication of rule `r` (those of its block).
    pub fn rule_operators(&self, r: usize) -> (TNorm, SNorm, TNorm) {
        match self.block_of(r) {
            Some(b) => {
                let b = &self.blocks[b];
                (b.and, b.or, b.implication)
            }
            None => (self.and, self.or, self.implication),
        }
    }

    /// Index of the input named `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|v| v.name == name)
    }

    /// Index of the output named `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|v| v.var.name == name)
    }

    /// The settings in which `other` (this system written to another format and read back, say)
    /// differs from this one, by name, and the largest difference of their outputs on a grid of
    /// at most 4 096 input points (5 per input, fewer for many inputs). Empty when nothing was lost.
    pub fn differences(&self, other: &FuzzySystem) -> Vec<String> {
        let mut out = Vec::new();
        let mut cmp = |what: String, a: String, b: String| {
            if a != b {
                out.push(format!("{what}: {a} -> {b}"));
            }
        };
        cmp(
            "kind".into(),
            format!("{:?}", self.kind),
            format!("{:?}", other.kind),
        );
        cmp(
            "inputs".into(),
            self.inputs.len().to_string(),
            other.inputs.len().to_string(),
        );
        cmp(
            "outputs".into(),
            self.outputs.len().to_string(),
            other.outputs.len().to_string(),
        );
        cmp(
            "rules".into(),
            self.rules.len().to_string(),
            other.rules.len().to_string(),
        );
        cmp(
            "tolerance".into(),
            self.tolerance.to_string(),
            other.tolerance.to_string(),
        );
        cmp(
            "min_firing".into(),
            self.min_firing.to_string(),
            other.min_firing.to_string(),
        );
        let summary = |s: &FuzzySystem| {
            s.language
                .as_deref()
                .map_or_else(|| "none".to_string(), |l| language_summary(s, l))
        };
        cmp(
            "fuzzylite language settings".into(),
            summary(self),
            summary(other),
        );
        for (a, b) in self.inputs.iter().zip(&other.inputs).chain(
            self.outputs
                .iter()
                .map(|o| &o.var)
                .zip(other.outputs.iter().map(|o| &o.var)),
        ) {
            for (s, t) in a.terms.iter().zip(&b.terms) {
                cmp(
                    format!("term `{}.{}`", a.name, s.name),
                    format!("{:?}", s.mf),
                    format!("{:?}", t.mf),
                );
            }
        }
        for r in 0..self.rules.len().min(other.rules.len()) {
            cmp(
                format!("rule {} operators", r + 1),
                format!("{:?}", self.rule_operators(r)),
                format!("{:?}", other.rule_operators(r)),
            );
        }
        for (o, (a, b)) in self.outputs.iter().zip(&other.outputs).enumerate() {
            let name = &a.var.name;
            cmp(
                format!("output `{name}` aggregation and defuzzifier"),
                format!("{:?}", self.output_method(o)),
                format!("{:?}", other.output_method(o)),
            );
            cmp(
                format!("output `{name}` default"),
                a.default.to_string(),
                b.default.to_string(),
            );
        }
        if self.inputs.len() == other.inputs.len()
            && self.outputs.len() == other.outputs.len()
            && !self.inputs.is_empty()
            && let (Ok(mut ea), Ok(mut eb)) = (self.engine(), other.engine())
        {
            let n = self.inputs.len();
            let per = (4096f64.powf(1.0 / n as f64).floor() as usize).clamp(2, 5);
            let points = per.pow(n as u32);
            let (mut ya, mut yb) = (vec![0.0; self.outputs.len()], vec![0.0; self.outputs.len()]);
            let mut x = vec![0.0; n];
            let mut worst: f64 = 0.0;
            for k in 0..points {
                let mut rest = k;
                for (i, v) in self.inputs.iter().enumerate() {
                    let j = rest % per;
                    rest /= per;
                    let (lo, hi) = v.range;
                    x[i] = lo + (hi - lo) * j as f64 / (per - 1) as f64;
                }
                if ea.eval(&x, &mut ya).is_ok() && eb.eval(&x, &mut yb).is_ok() {
                    for (p, q) in ya.iter().zip(&yb) {
                        worst = worst.max((p - q).abs());
                    }
                }
            }
            if worst > 1e-12 {
                out.push(format!(
                    "outputs differ by up to {worst:.3e} on a grid of {points} input points"
                ));
            }
        }
        out
    }

    /// Checks the system's consistency.
    pub fn check(&self) -> Result<(), FuzzyError> {
        let inv = |m: String| Err(FuzzyError::Invalid(m));
        if self.inputs.is_empty() || self.outputs.is_empty() {
            return inv(format!(
                "`{}` needs at least one input and one output",
                self.name
            ));
        }
        // Names are how rules and every file format refer to variables and terms.
        let mut names = std::collections::BTreeSet::new();
        for v in self
            .inputs
            .iter()
            .chain(self.outputs.iter().map(|o| &o.var))
        {
            if !names.insert(v.name.as_str()) {
                return inv(format!("two variables are named `{}`", v.name));
            }
            if !valid_name(&v.name) {
                return inv(format!(
                    "variable name `{}`: use letters, digits, `_`, `-` and `.` (every format must carry it)",
                    v.name
                ));
            }
            // Two terms of one name are allowed, as in fuzzylite: rules name the first (the readers
            // warn).
            if let Some(t) = v.terms.iter().find(|t| !valid_name(&t.name)) {
                return inv(format!(
                    "term name `{}` of `{}`: use letters, digits, `_`, `-` and `.` (every format must carry it)",
                    t.name, v.name
                ));
            }
        }
        for v in self
            .inputs
            .iter()
            .chain(self.outputs.iter().map(|o| &o.var))
        {
            let (lo, hi) = v.range;
            // An empty range (fuzzylite reads MATLAB's `[0 0]`) is only refused where it is
            // sampled (below).
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return inv(format!("variable `{}` has range [{lo}, {hi}]", v.name));
            }
            for t in &v.terms {
                t.mf.check(&format!("term `{}.{}`", v.name, t.name))?;
            }
        }
        for o in &self.outputs {
            if o.default.is_infinite() {
                return inv(format!(
                    "output `{}` has default {} (must be a number or NaN)",
                    o.var.name, o.default
                ));
            }
            let functional = o.var.terms.iter().any(|t| t.mf.is_functional());
            if functional && self.kind == Kind::Mamdani {
                return inv(format!(
                    "Mamdani output `{}` has constant/linear/function terms",
                    o.var.name
                ));
            }
            for t in &o.var.terms {
                if let Mf::Linear { coefficients } = &t.mf
                    && coefficients.len() != self.inputs.len() + 1
                {
                    return inv(format!(
                        "linear term `{}.{}` has {} coefficients, needs {}",
                        o.var.name,
                        t.name,
                        coefficients.len(),
                        self.inputs.len() + 1
                    ));
                }
            }
        }
        if self.output_methods.len() > self.outputs.len() {
            return inv(format!(
                "{} output methods for {} outputs",
                self.output_methods.len(),
                self.outputs.len()
            ));
        }
        for (o, out) in self.outputs.iter().enumerate() {
            let name = &out.var.name;
            let OutputMethod {
                aggregation,
                defuzzifier,
            } = self.output_method(o);
            let (lo, hi) = out.var.range;
            if (defuzzifier.sampling().is_some() || defuzzifier == Defuzzifier::ExactCentroid)
                && lo >= hi
            {
                return inv(format!(
                    "output `{name}` has range [{lo}, {hi}], which its defuzzifier cannot sample"
                ));
            }
            if let Some((resolution, _)) = defuzzifier.sampling()
                && !(2..=crate::limits::RESOLUTION).contains(&resolution)
            {
                return inv(format!(
                    "output `{name}`: defuzzifier resolution {resolution} (needs 2 to {})",
                    crate::limits::RESOLUTION
                ));
            }
            let weighted = defuzzifier.is_weighted();
            // A TSK system may have Mamdani outputs too (fuzzylite's hybrid controllers); an
            // output with consequent functions needs a weighted defuzzifier.
            if let Some(t) = out.var.terms.iter().find(|t| t.mf.is_functional())
                && !weighted
            {
                return inv(format!(
                    "output `{name}` has the consequent function `{}` ({}) and needs a weighted-average or weighted-sum defuzzifier, has {defuzzifier:?}",
                    t.name,
                    t.mf.type_name()
                ));
            }
            // fuzzylite's weighted defuzzifiers take any term: a monotonic one by its Tsukamoto
            // inverse, any other by its membership of the activation degree (what fuzzylite
            // computes); the engine evaluates those as fuzzylite does.
            if defuzzifier == Defuzzifier::ExactCentroid {
                if let Some(t) = out
                    .var
                    .terms
                    .iter()
                    .find(|t| !matches!(t.mf, Mf::Triangle { .. } | Mf::Trapezoid { .. }))
                {
                    return inv(format!(
                        "output `{name}`: the exact centroid integrates triangles and trapezoids only, term `{}` is {:?} (use a sampled centroid)",
                        t.name, t.mf
                    ));
                }
                if let Some(r) = (0..self.rules.len()).find(|&r| {
                    self.rules[r].consequent[o].is_some()
                        && !matches!(self.rule_operators(r).2, TNorm::Minimum | TNorm::Product)
                }) {
                    return inv(format!(
                        "output `{name}`: the exact centroid needs minimum or product implication, rule {} has {:?}",
                        r + 1,
                        self.rule_operators(r).2
                    ));
                }
                if self.language.is_some() {
                    return inv(format!(
                        "output `{name}`: the exact centroid is not available with fuzzylite's language settings (hedges, activation methods, variable options); use a sampled centroid"
                    ));
                }
                if !matches!(aggregation, SNorm::Maximum | SNorm::Sum) {
                    return inv(format!(
                        "output `{name}`: the exact centroid needs maximum or sum aggregation (the aggregate is not piecewise linear under {aggregation:?})"
                    ));
                }
            }
        }
        let mut previous = 0;
        for b in &self.blocks {
            if b.start < previous || b.start > self.rules.len() {
                return inv(format!(
                    "rule block `{}` starts at rule {} (after {previous}, at most {})",
                    b.name,
                    b.start,
                    self.rules.len()
                ));
            }
            previous = b.start;
        }
        if !(self.min_firing >= 0.0 && self.tolerance >= 0.0) {
            return inv(format!(
                "min_firing {} / tolerance {} must be >= 0",
                self.min_firing, self.tolerance
            ));
        }
        for (r, rule) in self.rules.iter().enumerate() {
            if rule.antecedent.len() != self.inputs.len()
                || rule.consequent.len() != self.outputs.len()
            {
                return inv(format!(
                    "rule {} has {} antecedent and {} consequent entries",
                    r + 1,
                    rule.antecedent.len(),
                    rule.consequent.len()
                ));
            }
            for (i, a) in rule.antecedent.iter().enumerate() {
                if let Some(t) = a
                    && *t >= self.inputs[i].terms.len()
                {
                    return inv(format!(
                        "rule {} names term {} of input `{}`, which has {}",
                        r + 1,
                        t + 1,
                        self.inputs[i].name,
                        self.inputs[i].terms.len()
                    ));
                }
            }
            for (o, c) in rule.consequent.iter().enumerate() {
                if let Some(t) = c
                    && *t >= self.outputs[o].var.terms.len()
                {
                    return inv(format!(
                        "rule {} names term {} of output `{}`, which has {}",
                        r + 1,
                        t + 1,
                        self.outputs[o].var.name,
                        self.outputs[o].var.terms.len()
                    ));
                }
            }
            if !(rule.weight.is_finite() && rule.weight >= 0.0) {
                return inv(format!("rule {} has weight {}", r + 1, rule.weight));
            }
        }
        if let Some(lang) = &self.language {
            lang.check(self)?;
        }
        for (v, output) in self
            .inputs
            .iter()
            .map(|v| (v, false))
            .chain(self.outputs.iter().map(|o| (&o.var, true)))
        {
            for t in &v.terms {
                if let Mf::Function { formula } = t.mf.unscaled().0 {
                    function::Formula::compile(formula, self).map_err(|m| {
                        FuzzyError::Invalid(format!(
                            "{} `{}`, term `{}`: {m}",
                            if output { "output" } else { "input" },
                            v.name,
                            t.name
                        ))
                    })?;
                }
            }
        }
        Ok(())
    }

    /// Compiles the system into an evaluator.
    pub fn engine(&self) -> Result<Engine, FuzzyError> {
        Engine::new(self.clone())
    }

    /// Reads a system from fuzzylite FLL text (`file` names it in errors). fuzzylite compares with
    /// a tolerance of 1e-6; the system read uses the same ([`FUZZYLITE_TOLERANCE`]).
    pub fn from_fll(text: &str, file: &str) -> Result<Self, FuzzyError> {
        fll::parse(text, file)
    }

    /// Reads a system from FLL text as [`FuzzySystem::from_fll`] does, with the warnings the
    /// reader gives (each naming the file and line): a variable with two terms of one name,
    /// which fuzzylite reads too (rules name the first).
    pub fn from_fll_with_warnings(
        text: &str,
        file: &str,
    ) -> Result<(Self, Vec<String>), FuzzyError> {
        fll::parse_with_warnings(text, file)
    }

    /// Writes the system as fuzzylite FLL.
    pub fn to_fll(&self) -> String {
        fll::write(self)
    }

    /// Reads a system from MATLAB `.fis` text. A `.fis` file has no centroid resolution: MATLAB
    /// evaluates on 101 points from the range's start to its end, and so does the system read.
    pub fn from_fis(text: &str, file: &str) -> Result<Self, FuzzyError> {
        fis::parse(text, file)
    }

    /// Writes the system as MATLAB `.fis`, or refuses with a message naming the setting `.fis`
    /// cannot carry: a bounded sum, singleton terms, a weighted Mamdani system, outputs or rule
    /// blocks with operators of their own, a minimum firing strength, a default other than NaN
    /// or the middle of the range (what MATLAB gives when no rule fires), terms, norms and
    /// fuzzylite language settings MATLAB has no name for. A sampled defuzzifier's
    /// resolution and grid, the exact centroid and the tolerance are not carried: the file reads
    /// back with MATLAB's 101 points and plain comparisons.
    pub fn try_to_fis(&self) -> Result<String, FuzzyError> {
        fis::write(self)
    }

    /// Writes the system as MATLAB `.fis` ([`FuzzySystem::try_to_fis`]); for a system `.fis`
    /// cannot carry, the text is a single `%` comment saying why, which [`FuzzySystem::from_fis`]
    /// refuses with that reason (never a file that reads back as another system).
    pub fn to_fis(&self) -> String {
        fis::write(self).unwrap_or_else(|e| format!("{} {e}\n", fis::REFUSED))
    }

    /// Writes the system as IEC 61131-7 FCL.
    pub fn to_fcl(&self) -> String {
        fcl::write(self)
    }

    /// Reads a system from a file, by extension (`.fis` or `.fll`); the readers' warnings
    /// (two terms of one name) go to standard error.
    pub fn load(path: &std::path::Path) -> Result<Self, crate::Error> {
        Self::load_text(path).map(|(sys, _)| sys)
    }

    /// Reads a prior rule base for a learner (FQL, DFQL) as [`FuzzySystem::load`] does, and
    /// refuses a term with an infinite parameter (which a controller may have: an open shoulder),
    /// naming the file, the term's line, the term and the value: a learner's units need finite
    /// centres and widths.
    pub fn load_prior(path: &std::path::Path) -> Result<Self, crate::Error> {
        let (sys, text) = Self::load_text(path)?;
        for v in sys.inputs.iter().chain(sys.outputs.iter().map(|o| &o.var)) {
            for t in &v.terms {
                if let Some(x) = t.mf.params().into_iter().find(|x| !x.is_finite()) {
                    let line = text
                        .lines()
                        .position(|l| {
                            // FLL `term: NAME Shape ...`, .fis `MFk='NAME':...`; the whole name.
                            let l = l.trim();
                            l.strip_prefix("term:")
                                .and_then(|r| r.split_whitespace().next())
                                .is_some_and(|n| n == t.name)
                                || l.contains(&format!("='{}'", t.name))
                        })
                        .map(|i| i + 1);
                    let at = line.map_or(String::new(), |l| format!(" (line {l})"));
                    return Err(crate::Error::Config {
                        file: path.display().to_string(),
                        field: Some(format!("{}.{}", v.name, t.name)),
                        line,
                        value: Some(x.to_string()),
                        message: format!(
                            "term `{}.{}`{at} has a parameter {x}: a prior rule base's terms \
                             must have finite parameters",
                            v.name, t.name
                        ),
                    });
                }
            }
        }
        Ok(sys)
    }

    /// [`FuzzySystem::load`], with the file's text.
    fn load_text(path: &std::path::Path) -> Result<(Self, String), crate::Error> {
        let text = crate::config::read(path)?;
        let name = path.display().to_string();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let (sys, warnings) = match ext.as_str() {
            "fis" => fis::parse_with_warnings(&text, &name)?,
            "fll" => fll::parse_with_warnings(&text, &name)?,
            _ => {
                return Err(crate::Error::Other(format!(
                    "{name}: unknown controller format `.{ext}` (expected .fis or .fll)"
                )));
            }
        };
        for w in warnings {
            eprintln!("warning: {w}");
        }
        Ok((sys, text))
    }

    /// Writes the system to a file, by extension (`.fis`, `.fll` or `.fcl`), atomically.
    pub fn save(&self, path: &std::path::Path) -> Result<(), crate::Error> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let text = match ext.as_str() {
            "fis" => self
                .try_to_fis()
                .map_err(|e| crate::Error::Other(format!("{}: {e}", path.display())))?,
            "fll" => self.to_fll(),
            "fcl" => self.to_fcl(),
            _ => {
                return Err(crate::Error::Other(format!(
                    "{}: unknown controller format `.{ext}` (expected .fis, .fll or .fcl)",
                    path.display()
                )));
            }
        };
        crate::checkpoint::write_atomic(path, text.as_bytes()).map_err(crate::Error::from)
    }
}

/// The settings of a system's language beyond the common fields, a phrase each: disabled rule
/// blocks, activation methods other than General, disabled variables, `lock-range`,
/// `lock-previous` (when `previous`), weighted defuzzifiers of a set type.
pub(crate) fn language_settings(sys: &FuzzySystem, lang: &Language, previous: bool) -> Vec<String> {
    let mut parts = Vec::new();
    for (k, b) in lang.blocks.iter().enumerate() {
        if !b.enabled {
            parts.push(format!("rule block {} disabled", k + 1));
        }
        if b.activation != Activation::General {
            parts.push(format!(
                "rule block {} activation {}",
                k + 1,
                b.activation.to_fll()
            ));
        }
    }
    let vars = sys
        .inputs
        .iter()
        .zip(&lang.inputs)
        .chain(sys.outputs.iter().map(|o| &o.var).zip(&lang.outputs));
    for (v, o) in vars {
        if !o.enabled {
            parts.push(format!("`{}` disabled", v.name));
        }
        if o.lock_range {
            parts.push(format!("`{}` lock-range", v.name));
        }
        if previous && o.lock_previous {
            parts.push(format!("`{}` lock-previous", v.name));
        }
    }
    for (o, t) in lang.weighted.iter().enumerate() {
        if *t != WeightedType::Automatic {
            parts.push(format!("`{}` weighted type {t:?}", sys.outputs[o].var.name));
        }
    }
    parts
}

/// What a system's language says beyond the common fields, in a few words (for messages).
pub(crate) fn language_summary(sys: &FuzzySystem, lang: &Language) -> String {
    let mut parts = Vec::new();
    let expressions = lang
        .rules
        .iter()
        .zip(&sys.rules)
        .filter(|(t, r)| **t != lang::rule_expression(r))
        .count();
    if expressions > 0 {
        parts.push(format!(
            "{expressions} rule{} with hedges, parentheses, mixed connectives or output variables",
            if expressions == 1 { "" } else { "s" }
        ));
    }
    parts.extend(language_settings(sys, lang, true));
    if parts.is_empty() {
        parts.push("nothing beyond the common settings".into());
    }
    parts.join(", ")
}

/// Formats a number so that it reads back to the same `f64` (shortest round-trip form).
pub(crate) fn num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x == f64::INFINITY {
        "inf".into()
    } else if x == f64::NEG_INFINITY {
        "-inf".into()
    } else {
        format!("{x:?}")
    }
}

/// Parses a number as the formats write them (`nan`, `inf`, `-inf` included).
pub(crate) fn parse_num(s: &str) -> Option<f64> {
    match s.trim() {
        "nan" | "NaN" => Some(f64::NAN),
        "inf" | "Inf" | "+inf" => Some(f64::INFINITY),
        "-inf" | "-Inf" => Some(f64::NEG_INFINITY),
        t => t.parse().ok(),
    }
}

/// Reads a CSV of inputs for `sys`: a header naming the inputs (in any order, each once; other
/// columns, such as the outputs of identification data, are ignored), then one row per
/// evaluation. Returns the rows, each in the system's input order.
pub fn read_inputs_csv(
    path: &std::path::Path,
    sys: &FuzzySystem,
) -> Result<Vec<Vec<f64>>, crate::Error> {
    let name = path.display().to_string();
    let bad =
        |line: u64, message: String| crate::Error::Other(format!("{name}: line {line}: {message}"));
    let text = crate::config::read(path)?;
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| bad(1, e.to_string()))?.clone();
    let mut column = Vec::with_capacity(sys.inputs.len());
    for v in &sys.inputs {
        let idx: Vec<usize> = header
            .iter()
            .enumerate()
            .filter(|(_, h)| *h == v.name)
            .map(|(i, _)| i)
            .collect();
        match idx.as_slice() {
            [i] => column.push(*i),
            [] => {
                return Err(bad(
                    1,
                    format!(
                        "no column for input `{}` (header: {})",
                        v.name,
                        header.iter().collect::<Vec<_>>().join(",")
                    ),
                ));
            }
            _ => {
                return Err(bad(
                    1,
                    format!("input `{}` appears more than once in the header", v.name),
                ));
            }
        }
    }
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| crate::Error::Other(format!("{name}: {e}")))?;
        let line = rec.position().map_or(0, |p| p.line());
        let mut row = Vec::with_capacity(column.len());
        for (v, &c) in sys.inputs.iter().zip(&column) {
            let text = rec.get(c).unwrap_or("");
            match parse_num(text) {
                Some(x) if x.is_finite() => row.push(x),
                _ => {
                    return Err(bad(
                        line,
                        format!("column `{}`: `{text}` is not a finite number", v.name),
                    ));
                }
            }
        }
        rows.push(row);
    }
    Ok(rows)
}
