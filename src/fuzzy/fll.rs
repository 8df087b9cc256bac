//! fuzzylite FLL: reading and writing, the whole of fuzzylite 6's language (Juan Rada-Vilela,
//! fuzzylite).
//!
//! Settings FLL cannot say (a tolerance other than fuzzylite's, an endpoint grid, the exact
//! centroid, a minimum firing strength) are written as `# animat: key value` comment lines, which
//! fuzzylite ignores and this reader takes back.
//!
//! Where fuzzylite would quietly skip or ignore something (a rule it cannot read, parameters
//! beyond a term's, a rule that needs an operator its block has as `none`), the reader refuses,
//! naming the line. Two terms of one name are read as fuzzylite reads them (rules name the
//! first), with a warning.

use super::lang::{
    self, Activation, Comparison, Language, RuleBlockOptions, VariableOptions, WeightedType,
};
use super::{
    Connective, Defuzzifier, FUZZYLITE_TOLERANCE, FuzzyError, FuzzySystem, Grid, Kind, Mf, Output,
    OutputMethod, Rule, RuleBlock, SNorm, TNorm, Term, Variable, num, parse_num,
};

/// The FLL (and FCL) type name and parameters of a term (a function's formula as its one
/// "parameter" text).
pub(super) fn term_fll(mf: &Mf) -> (String, String) {
    let join = |p: Vec<f64>| p.iter().map(|&x| num(x)).collect::<Vec<_>>().join(" ");
    let (inner, h) = mf.unscaled();
    let height = if h != 1.0 {
        format!(" {}", num(h))
    } else {
        String::new()
    };
    let params = match inner {
        // fuzzylite's Bell is (center, width, slope).
        Mf::Bell { a, b, c } => join(vec![*c, *a, *b]),
        Mf::Singleton { x } => join(vec![*x, 0.0]),
        Mf::Function { formula } => formula.clone(),
        _ => join(inner.params()),
    };
    (inner.type_name().to_string(), format!("{params}{height}"))
}

/// The `if ... then ...` text of a common rule (FLL and FCL share it).
pub(super) fn rule_text(sys: &FuzzySystem, rule: &Rule) -> String {
    let join = match rule.connective {
        Connective::And => " and ",
        Connective::Or => " or ",
    };
    let mut ante: Vec<String> = rule
        .antecedent
        .iter()
        .enumerate()
        .filter_map(|(i, t)| {
            t.map(|t| format!("{} is {}", sys.inputs[i].name, sys.inputs[i].terms[t].name))
        })
        .collect();
    if ante.is_empty() {
        ante.push(format!("{} is any", sys.inputs[0].name));
    }
    let cons: Vec<String> = rule
        .consequent
        .iter()
        .enumerate()
        .filter_map(|(o, t)| {
            t.map(|t| {
                format!(
                    "{} is {}",
                    sys.outputs[o].var.name, sys.outputs[o].var.terms[t].name
                )
            })
        })
        .collect();
    let mut s = format!("if {} then {}", ante.join(join), cons.join(" and "));
    if rule.weight != 1.0 {
        s.push_str(&format!(" with {}", num(rule.weight)));
    }
    s
}

/// The text of rule `r` of `sys`: its expression when the system has a language, else the
/// common rule's.
pub(super) fn rule_line(sys: &FuzzySystem, r: usize) -> String {
    match &sys.language {
        Some(l) => lang::rule_text(sys, &l.rules[r], sys.rules[r].weight),
        None => rule_text(sys, &sys.rules[r]),
    }
}

/// The `# animat:` notes an output needs for its defuzzifier (an endpoint grid, the exact
/// centroid).
fn defuzzifier_notes(d: Defuzzifier) -> Vec<&'static str> {
    match d {
        Defuzzifier::ExactCentroid => vec!["defuzzifier exact-centroid"],
        d if matches!(d.sampling(), Some((_, Grid::Endpoints))) => vec!["grid endpoints"],
        _ => Vec::new(),
    }
}

/// A rule block as the writers see it: name, AND, OR, implication, options, its rules.
pub(super) type BlockView<'a> = (
    &'a str,
    TNorm,
    SNorm,
    TNorm,
    RuleBlockOptions,
    std::ops::Range<usize>,
);

/// The rule blocks of `sys`.
pub(super) fn blocks(sys: &FuzzySystem) -> Vec<BlockView<'_>> {
    let first_end = sys.blocks.first().map_or(sys.rules.len(), |b| b.start);
    let options = |k: usize| {
        sys.language
            .as_ref()
            .and_then(|l| l.blocks.get(k).copied())
            .unwrap_or_default()
    };
    let mut out = vec![(
        "rules",
        sys.and,
        sys.or,
        sys.implication,
        options(0),
        0..first_end,
    )];
    for (k, b) in sys.blocks.iter().enumerate() {
        let end = sys.blocks.get(k + 1).map_or(sys.rules.len(), |n| n.start);
        out.push((
            b.name.as_str(),
            b.and,
            b.or,
            b.implication,
            options(k + 1),
            b.start..end,
        ));
    }
    out
}

/// Writes `sys` as FLL: each output with its own aggregation and defuzzifier, each rule block
/// with its own operators, every option of the system's language. The notes for an endpoint
/// grid or the exact centroid go at the top when every output needs the same, else inside the
/// output's section.
pub(super) fn write(sys: &FuzzySystem) -> String {
    let mut s = String::new();
    let mut notes = Vec::new();
    if sys.tolerance != FUZZYLITE_TOLERANCE {
        notes.push(format!("tolerance {}", num(sys.tolerance)));
    }
    if sys.min_firing != 0.0 {
        notes.push(format!("min-firing {}", num(sys.min_firing)));
    }
    let methods: Vec<_> = (0..sys.outputs.len())
        .map(|o| sys.output_method(o))
        .collect();
    let per_output: Vec<Vec<&str>> = methods
        .iter()
        .map(|m| defuzzifier_notes(m.defuzzifier))
        .collect();
    let shared = per_output.windows(2).all(|w| w[0] == w[1]);
    if shared && let Some(first) = per_output.first() {
        notes.extend(first.iter().map(|n| n.to_string()));
    }
    for n in notes {
        s.push_str(&format!("# animat: {n}\n"));
    }
    s.push_str(&format!("Engine: {}\n", sys.name));
    let lang = sys.language.as_deref();
    let var = |s: &mut String, v: &Variable, o: VariableOptions| {
        s.push_str(&format!("  enabled: {}\n", o.enabled));
        s.push_str(&format!("  range: {} {}\n", num(v.range.0), num(v.range.1)));
        s.push_str(&format!("  lock-range: {}\n", o.lock_range));
    };
    let terms = |s: &mut String, v: &Variable| {
        for t in &v.terms {
            let (ty, p) = term_fll(&t.mf);
            s.push_str(&format!("  term: {} {} {}\n", t.name, ty, p));
        }
    };
    for (i, v) in sys.inputs.iter().enumerate() {
        s.push_str(&format!("InputVariable: {}\n", v.name));
        var(
            &mut s,
            v,
            lang.map_or_else(Default::default, |l| l.inputs[i]),
        );
        terms(&mut s, v);
    }
    for (o, out) in sys.outputs.iter().enumerate() {
        s.push_str(&format!("OutputVariable: {}\n", out.var.name));
        if !shared {
            for n in &per_output[o] {
                s.push_str(&format!("# animat: {n}\n"));
            }
        }
        let options = lang.map_or_else(Default::default, |l| l.outputs[o]);
        var(&mut s, &out.var, options);
        let m = methods[o];
        let agg = if m.defuzzifier.is_weighted() && m.aggregation == SNorm::Sum {
            "none"
        } else {
            m.aggregation.fuzzylite_name()
        };
        s.push_str(&format!("  aggregation: {agg}\n"));
        let weighted = lang.map_or(WeightedType::Automatic, |l| l.weighted[o]);
        s.push_str(&format!(
            "  defuzzifier: {}\n",
            defuzzifier_name(m.defuzzifier, weighted)
        ));
        s.push_str(&format!("  default: {}\n", num(out.default)));
        s.push_str(&format!("  lock-previous: {}\n", options.lock_previous));
        terms(&mut s, &out.var);
    }
    let all_weighted = methods.iter().all(|m| m.defuzzifier.is_weighted());
    for (name, and, or, implication, options, rules) in blocks(sys) {
        s.push_str(&format!("RuleBlock: {name}\n"));
        s.push_str(&format!("  enabled: {}\n", options.enabled));
        s.push_str(&format!("  conjunction: {}\n", and.fuzzylite_name()));
        s.push_str(&format!("  disjunction: {}\n", or.fuzzylite_name()));
        let imp = if all_weighted && sys.kind == Kind::Tsk {
            "none"
        } else {
            implication.fuzzylite_name()
        };
        s.push_str(&format!("  implication: {imp}\n"));
        s.push_str(&format!("  activation: {}\n", options.activation.to_fll()));
        for r in rules {
            s.push_str(&format!("  rule: {}\n", rule_line(sys, r)));
        }
    }
    s
}

fn defuzzifier_name(d: Defuzzifier, weighted: WeightedType) -> String {
    let ty = match weighted {
        WeightedType::Automatic => "Automatic",
        WeightedType::TakagiSugeno => "TakagiSugeno",
        WeightedType::Tsukamoto => "Tsukamoto",
    };
    match d {
        Defuzzifier::Centroid { resolution, .. } => format!("Centroid {resolution}"),
        Defuzzifier::ExactCentroid => "Centroid 1000".into(),
        Defuzzifier::WeightedAverage => format!("WeightedAverage {ty}"),
        Defuzzifier::WeightedSum => format!("WeightedSum {ty}"),
        Defuzzifier::Bisector { resolution, .. } => format!("Bisector {resolution}"),
        Defuzzifier::MeanOfMaximum { resolution, .. } => format!("MeanOfMaximum {resolution}"),
        Defuzzifier::SmallestOfMaximum { resolution, .. } => {
            format!("SmallestOfMaximum {resolution}")
        }
        Defuzzifier::LargestOfMaximum { resolution, .. } => {
            format!("LargestOfMaximum {resolution}")
        }
    }
}

struct Ctx<'a> {
    file: &'a str,
    line: usize,
}

impl Ctx<'_> {
    fn err<T>(&self, message: impl Into<String>) -> Result<T, FuzzyError> {
        Err(FuzzyError::Parse {
            file: self.file.to_string(),
            line: self.line,
            message: message.into(),
        })
    }
    fn num(&self, field: &str, s: &str) -> Result<f64, FuzzyError> {
        parse_num(s).map_or_else(|| self.err(format!("`{field}`: `{s}` is not a number")), Ok)
    }
    fn bool(&self, field: &str, s: &str) -> Result<bool, FuzzyError> {
        match s {
            "true" => Ok(true),
            "false" => Ok(false),
            _ => self.err(format!("`{field}`: `{s}` is neither `true` nor `false`")),
        }
    }
}

const TNORMS: &str = "Minimum, AlgebraicProduct, BoundedDifference, DrasticProduct, EinsteinProduct, HamacherProduct, NilpotentMinimum";
const SNORMS: &str = "Maximum, AlgebraicSum, BoundedSum, DrasticSum, EinsteinSum, HamacherSum, NilpotentMaximum, NormalizedSum, UnboundedSum";

fn tnorm(v: &str) -> Option<TNorm> {
    TNorm::ALL.into_iter().find(|t| t.fuzzylite_name() == v)
}

fn snorm(v: &str) -> Option<SNorm> {
    SNorm::ALL.into_iter().find(|t| t.fuzzylite_name() == v)
}

/// A t-norm, or `None` for `none`.
fn parse_tnorm(c: &Ctx, field: &str, v: &str) -> Result<Option<TNorm>, FuzzyError> {
    if v == "none" {
        return Ok(None);
    }
    tnorm(v).map_or_else(
        || c.err(format!("`{field}`: unknown t-norm `{v}` ({TNORMS}, none)")),
        |t| Ok(Some(t)),
    )
}

/// An s-norm, or `None` for `none`.
fn parse_snorm(c: &Ctx, field: &str, v: &str) -> Result<Option<SNorm>, FuzzyError> {
    if v == "none" {
        return Ok(None);
    }
    snorm(v).map_or_else(
        || c.err(format!("`{field}`: unknown s-norm `{v}` ({SNORMS}, none)")),
        |s| Ok(Some(s)),
    )
}

fn parse_activation(c: &Ctx, v: &str) -> Result<Activation, FuzzyError> {
    let p: Vec<&str> = v.split_whitespace().collect();
    let count = |s: &str| -> Result<usize, FuzzyError> {
        // fuzzylite truncates to an integer; fewer than 1 activates no rule.
        let x = c.num("activation", s)?;
        if !x.is_finite() {
            return c.err(format!("`activation`: `{s}` is not a number of rules"));
        }
        Ok(if x < 1.0 {
            0
        } else {
            x.trunc().min(1e9) as usize
        })
    };
    let Some(&name) = p.first() else {
        return Ok(Activation::General);
    };
    let extra = |n: usize| -> Result<(), FuzzyError> {
        if p.len() > n + 1 {
            c.err(format!(
                "`activation`: `{name}` takes {n} parameter{}, got `{v}`",
                if n == 1 { "" } else { "s" }
            ))
        } else {
            Ok(())
        }
    };
    Ok(match name {
        "General" | "none" => {
            extra(0)?;
            Activation::General
        }
        "Proportional" => {
            extra(0)?;
            Activation::Proportional
        }
        "First" | "Last" => {
            extra(2)?;
            let (rules, threshold) = match p.len() {
                1 => (1, 0.0),
                3 => (count(p[1])?, c.num("activation", p[2])?),
                _ => {
                    return c.err(format!(
                        "`activation`: `{name}` takes a number of rules and a threshold, got `{v}`"
                    ));
                }
            };
            if name == "First" {
                Activation::First { rules, threshold }
            } else {
                Activation::Last { rules, threshold }
            }
        }
        "Highest" | "Lowest" => {
            extra(1)?;
            let rules = match p.get(1) {
                Some(s) => count(s)?,
                None => 1,
            };
            if name == "Highest" {
                Activation::Highest { rules }
            } else {
                Activation::Lowest { rules }
            }
        }
        "Threshold" => {
            extra(2)?;
            match p.len() {
                1 => Activation::Threshold {
                    comparison: Comparison::GreaterOrEqual,
                    value: 0.0,
                },
                3 => {
                    let Some(comparison) = Comparison::from_symbol(p[1]) else {
                        return c.err(format!(
                            "`activation`: `{}` is not a comparison (<, <=, ==, !=, >=, >)",
                            p[1]
                        ));
                    };
                    Activation::Threshold {
                        comparison,
                        value: c.num("activation", p[2])?,
                    }
                }
                _ => {
                    return c.err(format!(
                        "`activation`: `Threshold` takes a comparison and a value, got `{v}`"
                    ));
                }
            }
        }
        _ => {
            return c.err(format!(
                "`activation`: unknown method `{v}` (General, First, Last, Highest, Lowest, Proportional, Threshold)"
            ));
        }
    })
}

fn parse_term(c: &Ctx, v: &str) -> Result<Term, FuzzyError> {
    let parts: Vec<&str> = v.split_whitespace().collect();
    if parts.len() < 2 {
        return c.err(format!("`term`: `{v}` needs a name, a type and parameters"));
    }
    let (name, ty) = (parts[0].to_string(), parts[1]);
    if ty == "Function" {
        let formula = parts[2..].join(" ");
        if formula.is_empty() {
            return c.err(format!("term `{name}`: a Function needs a formula"));
        }
        return Ok(Term {
            name,
            mf: Mf::Function { formula },
        });
    }
    let p: Vec<f64> = parts[2..]
        .iter()
        .map(|s| c.num("term", s))
        .collect::<Result<_, _>>()?;
    // `n` parameters and an optional height.
    let want = |n: usize| -> Result<Option<f64>, FuzzyError> {
        if p.len() == n {
            Ok(None)
        } else if p.len() == n + 1 {
            Ok(Some(p[n]))
        } else {
            c.err(format!(
                "term `{name}`: {ty} takes {n} parameters and an optional height, got {} (`{v}`)",
                p.len()
            ))
        }
    };
    let (mf, height) = match ty {
        "Triangle" => (
            Mf::Triangle {
                a: p.first().copied().unwrap_or(0.0),
                b: p.get(1).copied().unwrap_or(0.0),
                c: p.get(2).copied().unwrap_or(0.0),
            },
            want(3)?,
        ),
        "Trapezoid" => {
            let h = want(4)?;
            (
                Mf::Trapezoid {
                    a: p[0],
                    b: p[1],
                    c: p[2],
                    d: p[3],
                },
                h,
            )
        }
        "Rectangle" | "Ramp" | "SShape" | "ZShape" | "Concave" | "Sigmoid" | "Cosine" | "Spike"
        | "Binary" | "Gaussian" => {
            let h = want(2)?;
            let (a, b) = (p[0], p[1]);
            let mf = match ty {
                "Rectangle" => Mf::Rectangle { start: a, end: b },
                "Ramp" => Mf::Ramp { start: a, end: b },
                "SShape" => Mf::SShape { start: a, end: b },
                "ZShape" => Mf::ZShape { start: a, end: b },
                "Concave" => Mf::Concave {
                    inflection: a,
                    end: b,
                },
                "Sigmoid" => Mf::Sigmoid {
                    inflection: a,
                    slope: b,
                },
                "Cosine" => Mf::Cosine {
                    center: a,
                    width: b,
                },
                "Spike" if b == 0.0 => Mf::Singleton { x: a },
                "Spike" => Mf::Spike {
                    center: a,
                    width: b,
                },
                "Binary" => Mf::Binary {
                    start: a,
                    direction: b,
                },
                _ => Mf::Gaussian { mean: a, sigma: b },
            };
            (mf, h)
        }
        "Bell" => {
            let h = want(3)?;
            (
                Mf::Bell {
                    a: p[1],
                    b: p[2],
                    c: p[0],
                },
                h,
            )
        }
        "GaussianProduct" | "SigmoidDifference" | "SigmoidProduct" | "PiShape" => {
            let h = want(4)?;
            let mf = match ty {
                "GaussianProduct" => Mf::GaussianProduct {
                    mean_a: p[0],
                    sigma_a: p[1],
                    mean_b: p[2],
                    sigma_b: p[3],
                },
                "SigmoidDifference" => Mf::SigmoidDifference {
                    left: p[0],
                    rising: p[1],
                    falling: p[2],
                    right: p[3],
                },
                "SigmoidProduct" => Mf::SigmoidProduct {
                    left: p[0],
                    rising: p[1],
                    falling: p[2],
                    right: p[3],
                },
                _ => Mf::PiShape {
                    bottom_left: p[0],
                    top_left: p[1],
                    top_right: p[2],
                    bottom_right: p[3],
                },
            };
            (mf, h)
        }
        "Discrete" => {
            if p.len() < 2 {
                return c.err(format!(
                    "term `{name}`: Discrete takes pairs `x y` and an optional height, got `{v}`"
                ));
            }
            let h = (p.len() % 2 == 1).then(|| p[p.len() - 1]);
            let xy = p.chunks_exact(2).map(|w| (w[0], w[1])).collect();
            (Mf::Discrete { xy }, h)
        }
        "Constant" => {
            // fuzzylite's constant and linear terms have no height.
            if p.len() != 1 {
                return c.err(format!(
                    "term `{name}`: Constant takes one value, got {} (`{v}`)",
                    p.len()
                ));
            }
            (Mf::Constant { value: p[0] }, None)
        }
        "Linear" => (Mf::Linear { coefficients: p }, None),
        _ => {
            return c.err(format!(
                "term `{name}`: unknown type `{ty}` (Triangle, Trapezoid, Rectangle, Gaussian, GaussianProduct, Bell, Cosine, Concave, Ramp, Sigmoid, SigmoidDifference, SigmoidProduct, SShape, ZShape, PiShape, Spike, Binary, Discrete, Constant, Linear, Function)"
            ));
        }
    };
    let mf = match height {
        Some(h) if h != 1.0 => Mf::Height {
            height: h,
            mf: Box::new(mf),
        },
        _ => mf,
    };
    // Checked here, so an error names this line (not the whole system afterwards).
    if let Err(FuzzyError::Invalid(m)) = mf.check(&format!("term `{name}`")) {
        return c.err(m);
    }
    Ok(Term { name, mf })
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    None,
    Input,
    Output,
    Rules,
}

/// What an output section said (its own notes included).
#[derive(Default)]
struct OutputSpec {
    /// `Some(None)` for `aggregation: none`.
    aggregation: Option<Option<SNorm>>,
    aggregation_line: usize,
    defuzzifier: Option<Option<(Defuzzifier, WeightedType)>>,
    defuzzifier_line: usize,
    default: Option<f64>,
    grid: Option<Grid>,
    exact: bool,
    options: VariableOptions,
}

/// What a rule block section said: operators (`None` for `none`), options, line.
struct BlockSpec {
    name: String,
    and: Option<TNorm>,
    or: Option<SNorm>,
    implication: Option<TNorm>,
    options: RuleBlockOptions,
}

/// Parses a `defuzzifier:` value (`None` for `none`).
fn parse_defuzzifier(
    c: &Ctx,
    value: &str,
) -> Result<Option<(Defuzzifier, WeightedType)>, FuzzyError> {
    let mut it = value.split_whitespace();
    let name = it.next().unwrap_or("");
    let resolution = |it: &mut std::str::SplitWhitespace| -> Result<usize, FuzzyError> {
        match it.next() {
            Some(r) => r.parse().map_or_else(
                |_| {
                    c.err(format!(
                        "`defuzzifier`: resolution `{r}` of `{name}` is not a whole number"
                    ))
                },
                Ok,
            ),
            None => Ok(100),
        }
    };
    let grid = Grid::Midpoint;
    let auto = WeightedType::Automatic;
    let d = match name {
        "none" => return Ok(None),
        "Centroid" => Defuzzifier::Centroid {
            resolution: resolution(&mut it)?,
            grid,
        },
        "Bisector" => Defuzzifier::Bisector {
            resolution: resolution(&mut it)?,
            grid,
        },
        "MeanOfMaximum" => Defuzzifier::MeanOfMaximum {
            resolution: resolution(&mut it)?,
            grid,
        },
        "SmallestOfMaximum" => Defuzzifier::SmallestOfMaximum {
            resolution: resolution(&mut it)?,
            grid,
        },
        "LargestOfMaximum" => Defuzzifier::LargestOfMaximum {
            resolution: resolution(&mut it)?,
            grid,
        },
        "WeightedAverage" | "WeightedSum" => {
            let ty = match it.next() {
                None | Some("Automatic") => auto,
                Some("TakagiSugeno") => WeightedType::TakagiSugeno,
                Some("Tsukamoto") => WeightedType::Tsukamoto,
                Some(t) => {
                    return c.err(format!(
                        "`defuzzifier`: `{name}` of type `{t}` (Automatic, TakagiSugeno, Tsukamoto)"
                    ));
                }
            };
            if let Some(t) = it.next() {
                return c.err(format!("`defuzzifier`: unexpected `{t}` after `{name}`"));
            }
            let d = if name == "WeightedAverage" {
                Defuzzifier::WeightedAverage
            } else {
                Defuzzifier::WeightedSum
            };
            return Ok(Some((d, ty)));
        }
        _ => {
            return c.err(format!(
                "`defuzzifier`: unknown `{value}` (Centroid, Bisector, MeanOfMaximum, SmallestOfMaximum, LargestOfMaximum, WeightedAverage, WeightedSum)"
            ));
        }
    };
    if let Some(t) = it.next() {
        return c.err(format!("`defuzzifier`: unexpected `{t}` after `{name}`"));
    }
    Ok(Some((d, auto)))
}

/// Parses FLL text (see [`parse_with_warnings`]).
pub(super) fn parse(text: &str, file: &str) -> Result<FuzzySystem, FuzzyError> {
    parse_with_warnings(text, file).map(|(s, _)| s)
}

/// Parses FLL text: every output keeps its own aggregation and defuzzifier, every rule block its
/// own operators (the first output's and the first block's become the system's); what the
/// common fields cannot say goes into the system's [`Language`]. Also returns warnings (each
/// naming the file and line): two terms of one name.
pub(super) fn parse_with_warnings(
    text: &str,
    file: &str,
) -> Result<(FuzzySystem, Vec<String>), FuzzyError> {
    let mut sys = FuzzySystem::mamdani("");
    sys.tolerance = FUZZYLITE_TOLERANCE;
    sys.and = TNorm::Minimum;
    let mut section = Section::None;
    // (line, block, text) per rule.
    let mut rule_lines: Vec<(usize, usize, String)> = Vec::new();
    let mut blocks: Vec<BlockSpec> = Vec::new();
    let mut grid = Grid::Midpoint;
    let mut exact = false;
    let mut tsk = false;
    let mut specs: Vec<OutputSpec> = Vec::new();
    let mut input_options: Vec<VariableOptions> = Vec::new();
    // (variable is output, variable index, term name, line) per term.
    let mut term_lines: Vec<(bool, usize, String, usize)> = Vec::new();
    let mut warnings = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let c = Ctx { file, line: i + 1 };
        let line = raw.trim();
        if let Some(note) = line.strip_prefix("# animat:") {
            let mut it = note.split_whitespace();
            let here = match section {
                Section::None => None,
                Section::Output => specs.last_mut(),
                _ => {
                    if !matches!(it.clone().next(), Some("tolerance" | "min-firing")) {
                        return c.err(format!(
                            "animat setting `{}` belongs at the top or in an output's section",
                            note.trim()
                        ));
                    }
                    None
                }
            };
            match (it.next(), it.next(), here) {
                (Some("tolerance"), Some(v), _) => sys.tolerance = c.num("tolerance", v)?,
                (Some("min-firing"), Some(v), _) => sys.min_firing = c.num("min-firing", v)?,
                (Some("grid"), Some("endpoints"), None) => grid = Grid::Endpoints,
                (Some("grid"), Some("endpoints"), Some(o)) => o.grid = Some(Grid::Endpoints),
                (Some("defuzzifier"), Some("exact-centroid"), None) => exact = true,
                (Some("defuzzifier"), Some("exact-centroid"), Some(o)) => o.exact = true,
                _ => return c.err(format!("unknown animat setting `{}`", note.trim())),
            }
            continue;
        }
        // fuzzylite: `#` starts a comment anywhere on a line.
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let Some((key, value)) = line.split_once(':') else {
            return c.err(format!("expected `key: value`, found `{line}`"));
        };
        let (key, value) = (key.trim(), value.trim());
        match key {
            "Engine" => sys.name = value.to_string(),
            "InputVariable" => {
                section = Section::Input;
                sys.inputs.push(Variable {
                    name: value.into(),
                    range: (0.0, 1.0),
                    terms: Vec::new(),
                });
                input_options.push(VariableOptions::default());
            }
            "OutputVariable" => {
                section = Section::Output;
                sys.outputs.push(Output {
                    var: Variable {
                        name: value.into(),
                        range: (0.0, 1.0),
                        terms: Vec::new(),
                    },
                    default: f64::NAN,
                });
                specs.push(OutputSpec::default());
            }
            "RuleBlock" => {
                section = Section::Rules;
                blocks.push(BlockSpec {
                    name: value.to_string(),
                    and: Some(TNorm::Minimum),
                    or: Some(SNorm::Maximum),
                    implication: Some(TNorm::Minimum),
                    options: RuleBlockOptions::default(),
                });
            }
            "description" => {}
            "enabled" => {
                let on = c.bool(key, value)?;
                match section {
                    Section::Input => input_options.last_mut().expect("input").enabled = on,
                    Section::Output => specs.last_mut().expect("output").options.enabled = on,
                    Section::Rules => blocks.last_mut().expect("block").options.enabled = on,
                    Section::None => return c.err("`enabled` outside a variable or rule block"),
                }
            }
            "lock-range" => {
                let on = c.bool(key, value)?;
                match section {
                    Section::Input => input_options.last_mut().expect("input").lock_range = on,
                    Section::Output => specs.last_mut().expect("output").options.lock_range = on,
                    _ => return c.err("`lock-range` outside a variable"),
                }
            }
            "lock-previous" | "lock-valid" => {
                let on = c.bool(key, value)?;
                match section {
                    Section::Output => specs.last_mut().expect("output").options.lock_previous = on,
                    _ => return c.err(format!("`{key}` outside an output")),
                }
            }
            "activation" if section != Section::Rules => {
                return c.err("`activation` outside a rule block");
            }
            "activation" => {
                let block = blocks.last_mut().expect("block");
                // fuzzylite 5 named the implication `activation`; fuzzylite 6 still reads it so.
                if let Some(t) = tnorm(value) {
                    block.implication = Some(t);
                } else {
                    block.options.activation = parse_activation(&c, value)?;
                }
            }
            "range" => {
                let p: Vec<&str> = value.split_whitespace().collect();
                if p.len() != 2 {
                    return c.err(format!("`range`: `{value}` needs two numbers"));
                }
                let r = (c.num("range", p[0])?, c.num("range", p[1])?);
                match section {
                    Section::Input => sys.inputs.last_mut().expect("input").range = r,
                    Section::Output => sys.outputs.last_mut().expect("output").var.range = r,
                    _ => return c.err("`range` outside a variable"),
                }
            }
            "term" => {
                let t = parse_term(&c, value)?;
                match section {
                    Section::Input => {
                        term_lines.push((false, sys.inputs.len() - 1, t.name.clone(), i + 1));
                        sys.inputs.last_mut().expect("input").terms.push(t)
                    }
                    Section::Output => {
                        tsk |= t.mf.is_functional();
                        term_lines.push((true, sys.outputs.len() - 1, t.name.clone(), i + 1));
                        sys.outputs.last_mut().expect("output").var.terms.push(t)
                    }
                    _ => return c.err("`term` outside a variable"),
                }
            }
            "aggregation" | "accumulation" | "defuzzifier" | "default"
                if section != Section::Output =>
            {
                return c.err(format!("`{key}` outside an output"));
            }
            "aggregation" | "accumulation" => {
                let spec = specs.last_mut().expect("output");
                spec.aggregation = Some(parse_snorm(&c, key, value)?);
                spec.aggregation_line = i + 1;
            }
            "defuzzifier" => {
                let spec = specs.last_mut().expect("output");
                spec.defuzzifier = Some(parse_defuzzifier(&c, value)?);
                spec.defuzzifier_line = i + 1;
            }
            "default" => {
                specs.last_mut().expect("output").default = Some(c.num("default", value)?);
            }
            "conjunction" | "disjunction" | "implication" if section != Section::Rules => {
                return c.err(format!("`{key}` outside a rule block"));
            }
            "conjunction" => blocks.last_mut().expect("block").and = parse_tnorm(&c, key, value)?,
            "disjunction" => blocks.last_mut().expect("block").or = parse_snorm(&c, key, value)?,
            "implication" => {
                blocks.last_mut().expect("block").implication = parse_tnorm(&c, key, value)?
            }
            "rule" if section != Section::Rules => return c.err("`rule` outside a rule block"),
            "rule" => rule_lines.push((i + 1, blocks.len() - 1, value.to_string())),
            _ => return c.err(format!("unknown key `{key}`")),
        }
    }
    if tsk {
        sys.kind = Kind::Tsk;
    }
    // fuzzylite's linear terms take fewer coefficients than inputs and one: the missing ones
    // count 0 (and no constant), which is what padding with zeros computes.
    let n_in = sys.inputs.len();
    for o in &mut sys.outputs {
        for t in &mut o.var.terms {
            if let Mf::Linear { coefficients } = &mut t.mf
                && coefficients.len() <= n_in
            {
                coefficients.resize(n_in + 1, 0.0);
            }
        }
    }
    let mut methods = Vec::with_capacity(specs.len());
    let mut weighted_types = Vec::with_capacity(specs.len());
    let mut integral = Vec::with_capacity(specs.len());
    for (o, spec) in sys.outputs.iter_mut().zip(&specs) {
        let c = Ctx {
            file,
            line: spec.defuzzifier_line,
        };
        // fuzzylite's default is NaN: an output for which no rule fires is NaN.
        o.default = spec.default.unwrap_or(f64::NAN);
        let (mut defuzzifier, ty) = match spec.defuzzifier {
            None => (
                Defuzzifier::Centroid {
                    resolution: 100,
                    grid: Grid::Midpoint,
                },
                WeightedType::Automatic,
            ),
            Some(Some(d)) => d,
            Some(None) => {
                return c.err(format!(
                    "output `{}`: `defuzzifier: none` (fuzzylite gives no value then; name a defuzzifier)",
                    o.var.name
                ));
            }
        };
        if let Some((resolution, _)) = defuzzifier.sampling() {
            defuzzifier = defuzzifier.with_sampling(resolution, spec.grid.unwrap_or(grid));
        }
        if (exact || spec.exact) && matches!(defuzzifier, Defuzzifier::Centroid { .. }) {
            defuzzifier = Defuzzifier::ExactCentroid;
        }
        let aggregation = match spec.aggregation {
            None => SNorm::Maximum,
            Some(Some(a)) => a,
            // For a weighted defuzzifier `none` is fuzzylite's sum of a term's activations.
            Some(None) if defuzzifier.is_weighted() => SNorm::Sum,
            Some(None) => {
                return Ctx {
                    file,
                    line: spec.aggregation_line,
                }
                .err(format!(
                    "output `{}`: `aggregation: none` with {} (fuzzylite cannot aggregate then; name an s-norm)",
                    o.var.name,
                    defuzzifier_name(defuzzifier, ty)
                ));
            }
        };
        integral.push(!defuzzifier.is_weighted());
        methods.push(OutputMethod {
            aggregation,
            defuzzifier,
        });
        weighted_types.push(ty);
    }
    if let Some(first) = methods.first().copied() {
        sys.aggregation = first.aggregation;
        sys.defuzzifier = first.defuzzifier;
        if methods.iter().any(|m| *m != first) {
            sys.output_methods = methods
                .iter()
                .map(|m| (*m != first).then_some(*m))
                .collect();
        }
    }
    let mut starts = vec![0; blocks.len()];
    for (k, start) in starts.iter_mut().enumerate() {
        *start = rule_lines.iter().filter(|(_, b, _)| *b < k).count();
    }
    let unwrap = |b: &BlockSpec| {
        (
            b.and.unwrap_or(TNorm::Minimum),
            b.or.unwrap_or(SNorm::Maximum),
            b.implication.unwrap_or(TNorm::Minimum),
        )
    };
    for (k, b) in blocks.iter().enumerate() {
        let (and, or, implication) = unwrap(b);
        if k == 0 {
            (sys.and, sys.or, sys.implication) = (and, or, implication);
        } else {
            sys.blocks.push(RuleBlock {
                name: b.name.clone(),
                start: starts[k],
                and,
                or,
                implication,
            });
        }
    }
    // Rules: read as fuzzylite reads them, then said in the common model where they can be.
    let mut texts = Vec::with_capacity(rule_lines.len());
    let mut common = true;
    for (line, b, text) in &rule_lines {
        let c = Ctx { file, line: *line };
        let (rule, weight) = match lang::parse_rule(&sys, text) {
            Ok(r) => r,
            Err(m) => return c.err(format!("rule `{}`: {m}", text.trim())),
        };
        let block = &blocks[*b];
        let needs = |e: &lang::Expr, and: &mut bool, or: &mut bool| {
            fn walk(e: &lang::Expr, and: &mut bool, or: &mut bool) {
                match e {
                    lang::Expr::Is { .. } => {}
                    lang::Expr::And(a, b) => {
                        *and = true;
                        walk(a, and, or);
                        walk(b, and, or);
                    }
                    lang::Expr::Or(a, b) => {
                        *or = true;
                        walk(a, and, or);
                        walk(b, and, or);
                    }
                }
            }
            walk(e, and, or)
        };
        let (mut uses_and, mut uses_or) = (false, false);
        needs(&rule.antecedent, &mut uses_and, &mut uses_or);
        if uses_and && block.and.is_none() {
            return c.err(format!(
                "rule `{}` needs a conjunction, its rule block has `conjunction: none`",
                text.trim()
            ));
        }
        if uses_or && block.or.is_none() {
            return c.err(format!(
                "rule `{}` needs a disjunction, its rule block has `disjunction: none`",
                text.trim()
            ));
        }
        if block.implication.is_none()
            && let Some(cl) = rule.consequent.iter().find(|cl| integral[cl.output])
        {
            return c.err(format!(
                "rule `{}` concludes on `{}`, whose defuzzifier needs an implication; its rule block has `implication: none`",
                text.trim(),
                sys.outputs[cl.output].var.name
            ));
        }
        if !(weight.is_finite() && weight >= 0.0) {
            return c.err(format!(
                "rule `{}`: weight {weight} (needs a number >= 0)",
                text.trim()
            ));
        }
        let (and, or, _) = unwrap(block);
        let flat = lang::flatten(
            &rule,
            weight,
            sys.inputs.len(),
            sys.outputs.len(),
            (and, or),
        );
        common &= flat.is_some();
        sys.rules.push(
            flat.unwrap_or_else(|| {
                lang::project(&rule, weight, sys.inputs.len(), sys.outputs.len())
            }),
        );
        texts.push(rule);
    }
    let mut block_options: Vec<RuleBlockOptions> = blocks.iter().map(|b| b.options).collect();
    if block_options.is_empty() {
        block_options.push(RuleBlockOptions::default());
    }
    let language = Language {
        rules: texts,
        blocks: block_options,
        inputs: input_options,
        outputs: specs.iter().map(|s| s.options).collect(),
        weighted: weighted_types,
    };
    let plain_types = language.weighted.iter().zip(&sys.outputs).all(|(t, o)| {
        *t == WeightedType::Automatic
            || (*t == WeightedType::TakagiSugeno
                && !o.var.terms.iter().any(|t| t.mf.is_monotonic()))
    });
    let plain = common
        && plain_types
        && language
            .blocks
            .iter()
            .all(|b| *b == RuleBlockOptions::default())
        && language
            .inputs
            .iter()
            .chain(&language.outputs)
            .all(|o| *o == VariableOptions::default());
    if !plain {
        sys.language = Some(Box::new(language));
    }
    // Function terms compile against every variable, so an error names the term's line.
    let mut index = std::collections::HashMap::new();
    for (output, v, _, line) in &term_lines {
        let k = index.entry((*output, *v)).or_insert(0usize);
        let var = if *output {
            &sys.outputs[*v].var
        } else {
            &sys.inputs[*v]
        };
        if let Some(t) = var.terms.get(*k)
            && let Mf::Linear { coefficients } = &t.mf
            && coefficients.len() > n_in + 1
        {
            return Ctx { file, line: *line }.err(format!(
                "term `{}`: Linear has {} coefficients for {n_in} inputs (at most one per input and a constant; fuzzylite would skip the extra ones)",
                t.name,
                coefficients.len()
            ));
        }
        if let Some(t) = var.terms.get(*k)
            && let Mf::Function { formula } = t.mf.unscaled().0
            && let Err(m) = super::function::Formula::compile(formula, &sys)
        {
            return Ctx { file, line: *line }.err(format!("term `{}`: {m}", t.name));
        }
        *k += 1;
    }
    // fuzzylite reads two terms of one name; rules name the first.
    for (k, (output, v, name, line)) in term_lines.iter().enumerate() {
        if let Some((_, _, _, first)) = term_lines[..k]
            .iter()
            .find(|(o, w, n, _)| o == output && w == v && n == name)
        {
            let var = if *output {
                &sys.outputs[*v].var.name
            } else {
                &sys.inputs[*v].name
            };
            warnings.push(format!(
                "{file}:{line}: variable `{var}` has a second term named `{name}` (the first is on line {first}); rules name the first, as in fuzzylite"
            ));
        }
    }
    sys.check().map_err(|e| FuzzyError::Parse {
        file: file.into(),
        line: 0,
        message: e.to_string(),
    })?;
    Ok((sys, warnings))
}
