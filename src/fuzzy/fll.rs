//! fuzzylite FLL: reading and writing.
//!
//! Settings FLL cannot say (a tolerance other than fuzzylite's, an endpoint grid, the exact
//! centroid, a minimum firing strength) are written as `# animat: key value` comment lines, which
//! fuzzylite ignores and this reader takes back.

use super::{
    Connective, Defuzzifier, FUZZYLITE_TOLERANCE, FuzzyError, FuzzySystem, Grid, Kind, Mf, Output,
    OutputMethod, Rule, RuleBlock, SNorm, TNorm, Term, Variable, num, parse_num,
};

fn tnorm_name(t: TNorm) -> &'static str {
    match t {
        TNorm::Minimum => "Minimum",
        TNorm::Product => "AlgebraicProduct",
    }
}

fn snorm_name(s: SNorm) -> &'static str {
    match s {
        SNorm::Maximum => "Maximum",
        SNorm::BoundedSum => "BoundedSum",
        SNorm::Sum => "UnboundedSum",
        SNorm::ProbabilisticSum => "AlgebraicSum",
    }
}

/// The FLL (and FCL) type name and parameters of a term.
pub(super) fn term_fll(mf: &Mf) -> (String, Vec<f64>) {
    match mf {
        Mf::Triangle { .. } => ("Triangle".into(), mf.params()),
        Mf::Trapezoid { .. } => ("Trapezoid".into(), mf.params()),
        Mf::Gaussian { .. } => ("Gaussian".into(), mf.params()),
        // fuzzylite's Bell is (center, width, slope).
        Mf::Bell { a, b, c } => ("Bell".into(), vec![*c, *a, *b]),
        Mf::Singleton { x } => ("Spike".into(), vec![*x, 0.0]),
        Mf::Constant { value } => ("Constant".into(), vec![*value]),
        Mf::Linear { coefficients } => ("Linear".into(), coefficients.clone()),
    }
}

/// The `if ... then ...` text of a rule (FLL and FCL share it).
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

/// The `# animat:` notes an output needs for its defuzzifier (an endpoint grid, the exact
/// centroid).
fn defuzzifier_notes(d: Defuzzifier) -> Vec<&'static str> {
    match d {
        Defuzzifier::ExactCentroid => vec!["defuzzifier exact-centroid"],
        d if matches!(d.sampling(), Some((_, Grid::Endpoints))) => vec!["grid endpoints"],
        _ => Vec::new(),
    }
}

/// Writes `sys` as FLL: each output with its own aggregation and defuzzifier, each rule block
/// with its own operators. The notes for an endpoint grid or the exact centroid go at the top
/// when every output needs the same, else inside the output's section.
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
    let var = |s: &mut String, v: &Variable| {
        s.push_str("  enabled: true\n");
        s.push_str(&format!("  range: {} {}\n", num(v.range.0), num(v.range.1)));
        s.push_str("  lock-range: false\n");
    };
    let terms = |s: &mut String, v: &Variable| {
        for t in &v.terms {
            let (ty, p) = term_fll(&t.mf);
            let p: Vec<String> = p.iter().map(|&x| num(x)).collect();
            s.push_str(&format!("  term: {} {} {}\n", t.name, ty, p.join(" ")));
        }
    };
    for v in &sys.inputs {
        s.push_str(&format!("InputVariable: {}\n", v.name));
        var(&mut s, v);
        terms(&mut s, v);
    }
    for (o, out) in sys.outputs.iter().enumerate() {
        s.push_str(&format!("OutputVariable: {}\n", out.var.name));
        if !shared {
            for n in &per_output[o] {
                s.push_str(&format!("# animat: {n}\n"));
            }
        }
        var(&mut s, &out.var);
        let m = methods[o];
        let agg = match sys.kind {
            Kind::Mamdani => snorm_name(m.aggregation),
            Kind::Tsk => "none",
        };
        s.push_str(&format!("  aggregation: {agg}\n"));
        s.push_str(&format!(
            "  defuzzifier: {}\n",
            defuzzifier_name(m.defuzzifier)
        ));
        s.push_str(&format!("  default: {}\n", num(out.default)));
        s.push_str("  lock-previous: false\n");
        terms(&mut s, &out.var);
    }
    let first_end = sys.blocks.first().map_or(sys.rules.len(), |b| b.start);
    let mut blocks = vec![("rules", sys.and, sys.or, sys.implication, 0..first_end)];
    for (k, b) in sys.blocks.iter().enumerate() {
        let end = sys.blocks.get(k + 1).map_or(sys.rules.len(), |n| n.start);
        blocks.push((b.name.as_str(), b.and, b.or, b.implication, b.start..end));
    }
    for (name, and, or, implication, rules) in blocks {
        s.push_str(&format!("RuleBlock: {name}\n"));
        s.push_str("  enabled: true\n");
        s.push_str(&format!("  conjunction: {}\n", tnorm_name(and)));
        s.push_str(&format!("  disjunction: {}\n", snorm_name(or)));
        let imp = match sys.kind {
            Kind::Mamdani => tnorm_name(implication),
            Kind::Tsk => "none",
        };
        s.push_str(&format!("  implication: {imp}\n"));
        s.push_str("  activation: General\n");
        for r in &sys.rules[rules] {
            s.push_str(&format!("  rule: {}\n", rule_text(sys, r)));
        }
    }
    s
}

fn defuzzifier_name(d: Defuzzifier) -> String {
    match d {
        Defuzzifier::Centroid { resolution, .. } => format!("Centroid {resolution}"),
        Defuzzifier::ExactCentroid => "Centroid 1000".into(),
        Defuzzifier::WeightedAverage => "WeightedAverage Automatic".into(),
        Defuzzifier::WeightedSum => "WeightedSum Automatic".into(),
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
}

fn parse_tnorm(c: &Ctx, field: &str, v: &str) -> Result<TNorm, FuzzyError> {
    match v {
        "Minimum" => Ok(TNorm::Minimum),
        "AlgebraicProduct" => Ok(TNorm::Product),
        _ => c.err(format!(
            "`{field}`: unsupported t-norm `{v}` (Minimum, AlgebraicProduct)"
        )),
    }
}

fn parse_snorm(c: &Ctx, field: &str, v: &str) -> Result<SNorm, FuzzyError> {
    match v {
        "Maximum" => Ok(SNorm::Maximum),
        "BoundedSum" => Ok(SNorm::BoundedSum),
        "UnboundedSum" => Ok(SNorm::Sum),
        "AlgebraicSum" => Ok(SNorm::ProbabilisticSum),
        _ => c.err(format!(
            "`{field}`: unsupported s-norm `{v}` (Maximum, BoundedSum, UnboundedSum, AlgebraicSum)"
        )),
    }
}

fn parse_term(c: &Ctx, v: &str) -> Result<Term, FuzzyError> {
    let parts: Vec<&str> = v.split_whitespace().collect();
    if parts.len() < 2 {
        return c.err(format!("`term`: `{v}` needs a name, a type and parameters"));
    }
    let (name, ty) = (parts[0].to_string(), parts[1]);
    let p: Vec<f64> = parts[2..]
        .iter()
        .map(|s| c.num("term", s))
        .collect::<Result<_, _>>()?;
    let want = |n: usize| -> Result<(), FuzzyError> {
        // An explicit height of 1 is accepted too.
        if p.len() == n || (p.len() == n + 1 && p[n] == 1.0) {
            Ok(())
        } else {
            c.err(format!("term `{name}`: {ty} takes {n} parameters, got {} (`{v}`; heights other than 1 are not supported)", p.len()))
        }
    };
    let mf = match ty {
        "Triangle" => {
            want(3)?;
            Mf::Triangle { a: p[0], b: p[1], c: p[2] }
        }
        "Trapezoid" => {
            want(4)?;
            Mf::Trapezoid { a: p[0], b: p[1], c: p[2], d: p[3] }
        }
        "Gaussian" => {
            want(2)?;
            Mf::Gaussian { mean: p[0], sigma: p[1] }
        }
        "Bell" => {
            want(3)?;
            Mf::Bell { a: p[1], b: p[2], c: p[0] }
        }
        "Spike" if p.len() == 2 && p[1] == 0.0 => Mf::Singleton { x: p[0] },
        "Constant" => {
            want(1)?;
            Mf::Constant { value: p[0] }
        }
        "Linear" => Mf::Linear { coefficients: p },
        _ => return c.err(format!("term `{name}`: unsupported type `{ty}` (Triangle, Trapezoid, Gaussian, Bell, Constant, Linear)")),
    };
    // Checked here, so an error names this line (not the whole system afterwards).
    if let Err(FuzzyError::Invalid(m)) = mf.check(&format!("term `{name}`")) {
        return c.err(m);
    }
    Ok(Term { name, mf })
}

enum Section {
    None,
    Input,
    Output,
    Rules,
}

/// What an output section said (its own notes included).
#[derive(Default)]
struct OutputSpec {
    aggregation: Option<SNorm>,
    defuzzifier: Option<Defuzzifier>,
    default: Option<f64>,
    grid: Option<Grid>,
    exact: bool,
}

/// Parses a `defuzzifier:` value.
fn parse_defuzzifier(c: &Ctx, value: &str) -> Result<Defuzzifier, FuzzyError> {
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
    Ok(match name {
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
            match it.next() {
                None | Some("Automatic" | "TakagiSugeno") => {}
                Some(t) => {
                    return c.err(format!(
                        "`defuzzifier`: `{name}` of type `{t}` is not supported (Automatic, TakagiSugeno)"
                    ));
                }
            }
            if name == "WeightedAverage" {
                Defuzzifier::WeightedAverage
            } else {
                Defuzzifier::WeightedSum
            }
        }
        _ => {
            return c.err(format!(
                "`defuzzifier`: unsupported `{value}` (Centroid, Bisector, MeanOfMaximum, SmallestOfMaximum, LargestOfMaximum, WeightedAverage, WeightedSum)"
            ));
        }
    })
}

/// Parses FLL text: every output keeps its own aggregation and defuzzifier, every rule block its
/// own operators (the first output's and the first block's become the system's).
pub(super) fn parse(text: &str, file: &str) -> Result<FuzzySystem, FuzzyError> {
    let mut sys = FuzzySystem::mamdani("");
    sys.tolerance = FUZZYLITE_TOLERANCE;
    sys.and = TNorm::Minimum;
    let mut section = Section::None;
    // (line, block, text) per rule; blocks as (name, and, or, implication).
    let mut rule_lines: Vec<(usize, usize, String)> = Vec::new();
    let mut blocks: Vec<(String, TNorm, SNorm, TNorm)> = Vec::new();
    let mut grid = Grid::Midpoint;
    let mut exact = false;
    let mut tsk = false;
    let mut specs: Vec<OutputSpec> = Vec::new();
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
        if line.is_empty() || line.starts_with('#') {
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
                blocks.push((
                    value.to_string(),
                    TNorm::Minimum,
                    SNorm::Maximum,
                    TNorm::Minimum,
                ));
            }
            "description" => {}
            "enabled" | "lock-range" | "lock-previous" => {
                let unsupported = if key == "enabled" { "false" } else { "true" };
                if value == unsupported {
                    return c.err(format!("`{key}: {value}` is not supported"));
                }
            }
            "activation" => {
                if !matches!(value, "General" | "none" | "") {
                    return c.err(format!(
                        "`activation`: `{value}` is not supported (General: every rule fires)"
                    ));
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
                    Section::Input => sys.inputs.last_mut().expect("input").terms.push(t),
                    Section::Output => {
                        tsk |= matches!(t.mf, Mf::Constant { .. } | Mf::Linear { .. });
                        sys.outputs.last_mut().expect("output").var.terms.push(t)
                    }
                    _ => return c.err("`term` outside a variable"),
                }
            }
            "aggregation" | "defuzzifier" | "default" if !matches!(section, Section::Output) => {
                return c.err(format!("`{key}` outside an output"));
            }
            "aggregation" => {
                let spec = specs.last_mut().expect("output");
                spec.aggregation = if value == "none" {
                    None
                } else {
                    Some(parse_snorm(&c, key, value)?)
                };
            }
            "defuzzifier" => {
                let spec = specs.last_mut().expect("output");
                spec.defuzzifier = Some(parse_defuzzifier(&c, value)?);
            }
            "default" => {
                specs.last_mut().expect("output").default = Some(c.num("default", value)?);
            }
            "conjunction" | "disjunction" | "implication" if blocks.is_empty() => {
                return c.err(format!("`{key}` outside a rule block"));
            }
            "conjunction" | "disjunction" | "implication" if value == "none" => {}
            "conjunction" => blocks.last_mut().expect("block").1 = parse_tnorm(&c, key, value)?,
            "disjunction" => blocks.last_mut().expect("block").2 = parse_snorm(&c, key, value)?,
            "implication" => blocks.last_mut().expect("block").3 = parse_tnorm(&c, key, value)?,
            "rule" if blocks.is_empty() => return c.err("`rule` outside a rule block"),
            "rule" => rule_lines.push((i + 1, blocks.len() - 1, value.to_string())),
            _ => return c.err(format!("unknown key `{key}`")),
        }
    }
    if tsk {
        sys.kind = Kind::Tsk;
    }
    let mut methods = Vec::with_capacity(specs.len());
    for (o, spec) in sys.outputs.iter_mut().zip(&specs) {
        // fuzzylite's default is NaN; animat never returns NaN, so it falls back to the middle of
        // the range.
        o.default = match spec.default {
            Some(d) if d.is_finite() => d,
            _ => 0.5 * (o.var.range.0 + o.var.range.1),
        };
        let mut defuzzifier = spec.defuzzifier.unwrap_or(Defuzzifier::Centroid {
            resolution: 100,
            grid: Grid::Midpoint,
        });
        if let Some((resolution, _)) = defuzzifier.sampling() {
            defuzzifier = defuzzifier.with_sampling(resolution, spec.grid.unwrap_or(grid));
        }
        if (exact || spec.exact) && matches!(defuzzifier, Defuzzifier::Centroid { .. }) {
            defuzzifier = Defuzzifier::ExactCentroid;
        }
        methods.push(OutputMethod {
            aggregation: spec.aggregation.unwrap_or(SNorm::Maximum),
            defuzzifier,
        });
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
    for (k, (name, and, or, implication)) in blocks.into_iter().enumerate() {
        if k == 0 {
            (sys.and, sys.or, sys.implication) = (and, or, implication);
        } else {
            sys.blocks.push(RuleBlock {
                name,
                start: starts[k],
                and,
                or,
                implication,
            });
        }
    }
    for (line, _, text) in rule_lines {
        let c = Ctx { file, line };
        let rule = parse_rule(&c, &sys, &text)?;
        sys.rules.push(rule);
    }
    sys.check().map_err(|e| FuzzyError::Parse {
        file: file.into(),
        line: 0,
        message: e.to_string(),
    })?;
    Ok(sys)
}

/// Parses `if X is A and Y is B then Z is C [and ...] [with w]` against `sys`'s variables.
fn parse_rule(c: &Ctx, sys: &FuzzySystem, text: &str) -> Result<Rule, FuzzyError> {
    let t = text.trim();
    let Some(rest) = t.strip_prefix("if ") else {
        return c.err(format!("rule `{t}` does not start with `if`"));
    };
    let Some((ante, cons)) = rest.split_once(" then ") else {
        return c.err(format!("rule `{t}` has no `then`"));
    };
    let (cons, weight) = match cons.rsplit_once(" with ") {
        Some((cons, w)) => (cons, c.num("with", w)?),
        None => (cons, 1.0),
    };
    let has_and = ante.contains(" and ");
    let has_or = ante.contains(" or ");
    if has_and && has_or {
        return c.err(format!("rule `{t}` mixes `and` and `or` (not supported)"));
    }
    let (connective, sep) = if has_or {
        (Connective::Or, " or ")
    } else {
        (Connective::And, " and ")
    };
    if ante.contains('(') {
        return c.err(format!("rule `{t}`: parentheses are not supported"));
    }
    let mut antecedent = vec![None; sys.inputs.len()];
    for clause in ante.split(sep) {
        let (var, term) = clause_parts(c, clause, t)?;
        let Some(i) = sys.input_index(var) else {
            return c.err(format!("rule `{t}`: unknown input `{var}`"));
        };
        if term == "any" {
            continue;
        }
        let Some(k) = sys.inputs[i].terms.iter().position(|x| x.name == term) else {
            return c.err(format!("rule `{t}`: input `{var}` has no term `{term}`"));
        };
        if antecedent[i].is_some() {
            return c.err(format!("rule `{t}`: input `{var}` appears twice"));
        }
        antecedent[i] = Some(k);
    }
    let mut consequent = vec![None; sys.outputs.len()];
    for clause in cons.split(" and ") {
        let (var, term) = clause_parts(c, clause, t)?;
        let Some(o) = sys.output_index(var) else {
            return c.err(format!("rule `{t}`: unknown output `{var}`"));
        };
        let Some(k) = sys.outputs[o].var.terms.iter().position(|x| x.name == term) else {
            return c.err(format!("rule `{t}`: output `{var}` has no term `{term}`"));
        };
        consequent[o] = Some(k);
    }
    Ok(Rule {
        antecedent,
        consequent,
        weight,
        connective,
    })
}

fn clause_parts<'a>(
    c: &Ctx,
    clause: &'a str,
    rule: &str,
) -> Result<(&'a str, &'a str), FuzzyError> {
    let w: Vec<&str> = clause.split_whitespace().collect();
    match w.as_slice() {
        [var, "is", term] => Ok((var, term)),
        [_, "is", hedge, _] => c.err(format!("rule `{rule}`: hedge `{hedge}` is not supported")),
        _ => c.err(format!(
            "rule `{rule}`: cannot read clause `{clause}` (expected `variable is term`)"
        )),
    }
}
