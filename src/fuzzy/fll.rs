//! fuzzylite FLL: reading and writing.
//!
//! Settings FLL cannot say (a tolerance other than fuzzylite's, an endpoint grid, the exact
//! centroid, a minimum firing strength) are written as `# animat: key value` comment lines, which
//! fuzzylite ignores and this reader takes back.

use super::{
    Connective, Defuzzifier, FUZZYLITE_TOLERANCE, FuzzyError, FuzzySystem, Grid, Kind, Mf, Output,
    Rule, SNorm, TNorm, Term, Variable, num, parse_num,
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

/// Writes `sys` as FLL.
pub(super) fn write(sys: &FuzzySystem) -> String {
    let mut s = String::new();
    let mut notes = Vec::new();
    if sys.tolerance != FUZZYLITE_TOLERANCE {
        notes.push(format!("tolerance {}", num(sys.tolerance)));
    }
    if sys.min_firing != 0.0 {
        notes.push(format!("min-firing {}", num(sys.min_firing)));
    }
    match sys.defuzzifier {
        Defuzzifier::Centroid {
            grid: Grid::Endpoints,
            ..
        } => notes.push("grid endpoints".into()),
        Defuzzifier::ExactCentroid => notes.push("defuzzifier exact-centroid".into()),
        _ => {}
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
    for o in &sys.outputs {
        s.push_str(&format!("OutputVariable: {}\n", o.var.name));
        var(&mut s, &o.var);
        let (agg, defuzz) = match sys.kind {
            Kind::Mamdani => (
                snorm_name(sys.aggregation).to_string(),
                defuzzifier_name(sys.defuzzifier),
            ),
            Kind::Tsk => ("none".to_string(), defuzzifier_name(sys.defuzzifier)),
        };
        s.push_str(&format!("  aggregation: {agg}\n"));
        s.push_str(&format!("  defuzzifier: {defuzz}\n"));
        s.push_str(&format!("  default: {}\n", num(o.default)));
        s.push_str("  lock-previous: false\n");
        terms(&mut s, &o.var);
    }
    s.push_str("RuleBlock: rules\n");
    s.push_str("  enabled: true\n");
    s.push_str(&format!("  conjunction: {}\n", tnorm_name(sys.and)));
    s.push_str(&format!("  disjunction: {}\n", snorm_name(sys.or)));
    let imp = match sys.kind {
        Kind::Mamdani => tnorm_name(sys.implication),
        Kind::Tsk => "none",
    };
    s.push_str(&format!("  implication: {imp}\n"));
    s.push_str("  activation: General\n");
    for r in &sys.rules {
        s.push_str(&format!("  rule: {}\n", rule_text(sys, r)));
    }
    s
}

fn defuzzifier_name(d: Defuzzifier) -> String {
    match d {
        Defuzzifier::Centroid { resolution, .. } => format!("Centroid {resolution}"),
        Defuzzifier::ExactCentroid => "Centroid 1000".into(),
        Defuzzifier::WeightedAverage => "WeightedAverage Automatic".into(),
        Defuzzifier::WeightedSum => "WeightedSum Automatic".into(),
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
    Ok(Term { name, mf })
}

enum Section {
    None,
    Input,
    Output,
    Rules,
}

/// Parses FLL text.
pub(super) fn parse(text: &str, file: &str) -> Result<FuzzySystem, FuzzyError> {
    let mut sys = FuzzySystem::mamdani("");
    sys.tolerance = FUZZYLITE_TOLERANCE;
    sys.defuzzifier = Defuzzifier::Centroid {
        resolution: 100,
        grid: Grid::Midpoint,
    };
    sys.and = TNorm::Minimum;
    let mut section = Section::None;
    let mut rule_lines: Vec<(usize, String)> = Vec::new();
    let mut grid = Grid::Midpoint;
    let mut exact = false;
    let mut tsk = false;
    let mut defaults: Vec<f64> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let c = Ctx { file, line: i + 1 };
        let line = raw.trim();
        if let Some(note) = line.strip_prefix("# animat:") {
            let mut it = note.split_whitespace();
            match (it.next(), it.next()) {
                (Some("tolerance"), Some(v)) => sys.tolerance = c.num("tolerance", v)?,
                (Some("min-firing"), Some(v)) => sys.min_firing = c.num("min-firing", v)?,
                (Some("grid"), Some("endpoints")) => grid = Grid::Endpoints,
                (Some("defuzzifier"), Some("exact-centroid")) => exact = true,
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
                defaults.push(f64::NAN);
            }
            "RuleBlock" => section = Section::Rules,
            "description" | "enabled" | "lock-range" | "lock-previous" | "activation" => {}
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
            "aggregation" if value != "none" => sys.aggregation = parse_snorm(&c, key, value)?,
            "aggregation" => {}
            "defuzzifier" => {
                let mut it = value.split_whitespace();
                sys.defuzzifier = match it.next() {
                    Some("Centroid") => {
                        let resolution = match it.next() {
                            Some(r) => r.parse().map_or_else(|_| c.err(format!("`defuzzifier`: resolution `{r}` is not a whole number")), Ok)?,
                            None => 100,
                        };
                        Defuzzifier::Centroid { resolution, grid: Grid::Midpoint }
                    }
                    Some("WeightedAverage") => Defuzzifier::WeightedAverage,
                    Some("WeightedSum") => Defuzzifier::WeightedSum,
                    _ => return c.err(format!("`defuzzifier`: unsupported `{value}` (Centroid, WeightedAverage, WeightedSum)")),
                };
            }
            "default" => {
                let d = c.num("default", value)?;
                *defaults
                    .last_mut()
                    .map_or_else(|| c.err("`default` outside an output"), Ok)? = d;
            }
            "conjunction" if value != "none" => sys.and = parse_tnorm(&c, key, value)?,
            "disjunction" if value != "none" => sys.or = parse_snorm(&c, key, value)?,
            "implication" if value != "none" => sys.implication = parse_tnorm(&c, key, value)?,
            "conjunction" | "disjunction" | "implication" => {}
            "rule" => rule_lines.push((i + 1, value.to_string())),
            _ => return c.err(format!("unknown key `{key}`")),
        }
    }
    if tsk {
        sys.kind = Kind::Tsk;
    }
    if let Defuzzifier::Centroid { resolution, .. } = sys.defuzzifier {
        sys.defuzzifier = if exact {
            Defuzzifier::ExactCentroid
        } else {
            Defuzzifier::Centroid { resolution, grid }
        };
    }
    for (o, d) in sys.outputs.iter_mut().zip(defaults) {
        // fuzzylite's default is NaN; animat never returns NaN, so it falls back to the middle of
        // the range.
        o.default = if d.is_finite() {
            d
        } else {
            0.5 * (o.var.range.0 + o.var.range.1)
        };
    }
    for (line, text) in rule_lines {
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
