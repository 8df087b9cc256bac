//! MATLAB `.fis`: reading and writing.
//!
//! A `.fis` file has no centroid resolution or grid: MATLAB's `evalfis` samples the output range
//! on 101 points from its start to its end, so a system read from `.fis` does the same
//! ([`Grid::Endpoints`], 101 points), with plain comparisons (tolerance 0).
//!
//! Writing refuses, with a message naming the setting, what MATLAB would read back as a
//! different system: a bounded sum (MATLAB has no such OR or aggregation method; its `sum` is
//! the unbounded sum), singleton terms (MATLAB's Mamdani outputs have no singleton membership
//! function, and `trimf [x x x]` reads back as a triangle), a Mamdani system with weighted
//! defuzzification (`wtaver`/`wtsum` are Sugeno methods: write it as TSK with `constant` terms),
//! outputs or rule blocks with operators of their own (`.fis` has one of each per system), a
//! minimum firing strength, a default other than the middle of the output's range (a NaN
//! default, fuzzylite's `default: nan`, is written as fuzzylite writes it: MATLAB gives the middle
//! then), terms MATLAB has no function for (fuzzylite's ramp, cosine, concave, rectangle, spike,
//! binary, discrete, function, heights), norms it has no name for, and fuzzylite's language
//! settings (hedges, activation methods, variable options). fuzzylite's `SShape`, `ZShape`,
//! `PiShape`, `GaussianProduct`, `Sigmoid`, `SigmoidDifference` and `SigmoidProduct` are
//! MATLAB's `smf`, `zmf`, `pimf`, `gauss2mf`, `sigmf`, `dsigmf` and `psigmf`. The numerical settings of a sampled defuzzifier (resolution, grid,
//! the exact centroid) and the comparison tolerance are not carried: the file reads back with
//! MATLAB's 101 points and plain comparisons.

use super::{
    Connective, Defuzzifier, FuzzyError, FuzzySystem, Grid, Kind, Mf, Output, Rule, SNorm, TNorm,
    Term, Variable, language_summary, num, parse_num,
};

/// MATLAB's default number of points for evaluating a Mamdani output.
pub const MATLAB_POINTS: usize = 101;

fn tnorm(t: TNorm) -> &'static str {
    match t {
        TNorm::Minimum => "min",
        TNorm::Product => "prod",
        // Refused before writing (see `refusal`).
        t => t.fuzzylite_name(),
    }
}

fn snorm(s: SNorm) -> &'static str {
    match s {
        SNorm::Maximum => "max",
        SNorm::Sum => "sum",
        SNorm::ProbabilisticSum => "probor",
        // Refused before writing (see `refusal`).
        s => s.fuzzylite_name(),
    }
}

/// MATLAB's name and parameters of a term; `None` for the terms MATLAB has no function for.
fn mf_text(mf: &Mf) -> Option<(&'static str, Vec<f64>)> {
    Some(match mf {
        Mf::Triangle { .. } => ("trimf", mf.params()),
        Mf::Trapezoid { .. } => ("trapmf", mf.params()),
        Mf::Gaussian { mean, sigma } => ("gaussmf", vec![*sigma, *mean]),
        Mf::Bell { a, b, c } => ("gbellmf", vec![*a, *b, *c]),
        Mf::Constant { value } => ("constant", vec![*value]),
        Mf::Linear { coefficients } => ("linear", coefficients.clone()),
        Mf::GaussianProduct {
            mean_a,
            sigma_a,
            mean_b,
            sigma_b,
        } => ("gauss2mf", vec![*sigma_a, *mean_a, *sigma_b, *mean_b]),
        Mf::Sigmoid { inflection, slope } => ("sigmf", vec![*slope, *inflection]),
        Mf::SigmoidDifference {
            left,
            rising,
            falling,
            right,
        } => ("dsigmf", vec![*rising, *left, *falling, *right]),
        Mf::SigmoidProduct {
            left,
            rising,
            falling,
            right,
        } => ("psigmf", vec![*rising, *left, *falling, *right]),
        Mf::SShape { start, end } => ("smf", vec![*start, *end]),
        Mf::ZShape { start, end } => ("zmf", vec![*start, *end]),
        Mf::PiShape { .. } => ("pimf", mf.params()),
        _ => return None,
    })
}

/// The first line of the text [`FuzzySystem::to_fis`] gives for a system `.fis` cannot carry.
pub(super) const REFUSED: &str = "% animat: not written:";

/// Why `sys` cannot be written as `.fis`, naming the setting; `None` when it can.
fn refusal(sys: &FuzzySystem) -> Option<String> {
    let bounded = |what: &str| {
        format!(
            "{what} is a bounded sum, which MATLAB's .fis cannot say (its `sum` is the unbounded sum)"
        )
    };
    if sys.min_firing != 0.0 {
        return Some(format!(
            "min_firing = {} (a minimum firing strength) has no .fis setting",
            sys.min_firing
        ));
    }
    if sys.or == SNorm::BoundedSum {
        return Some(bounded("OrMethod (the OR norm)"));
    }
    for (o, out) in sys.outputs.iter().enumerate() {
        let m = sys.output_method(o);
        let name = &out.var.name;
        if m.aggregation != sys.aggregation || m.defuzzifier != sys.defuzzifier {
            return Some(format!(
                "output `{name}` has its own aggregation/defuzzifier ({:?}, {:?}); .fis has one AggMethod and one DefuzzMethod per system ({:?}, {:?})",
                m.aggregation, m.defuzzifier, sys.aggregation, sys.defuzzifier
            ));
        }
    }
    for b in &sys.blocks {
        if (b.and, b.or, b.implication) != (sys.and, sys.or, sys.implication) {
            return Some(format!(
                "rule block `{}` has its own operators (AND {:?}, OR {:?}, implication {:?}); .fis has one AndMethod, OrMethod and ImpMethod per system ({:?}, {:?}, {:?})",
                b.name, b.and, b.or, b.implication, sys.and, sys.or, sys.implication
            ));
        }
    }
    if sys.kind == Kind::Mamdani {
        if sys.aggregation == SNorm::BoundedSum {
            return Some(bounded("AggMethod (the aggregation)"));
        }
        if sys.defuzzifier.is_weighted() {
            return Some(format!(
                "DefuzzMethod: a Mamdani system defuzzified by {:?} has no .fis form (MATLAB's wtaver/wtsum are Sugeno methods; make it TSK with constant terms)",
                sys.defuzzifier
            ));
        }
    }
    if let Some(lang) = &sys.language {
        return Some(format!(
            "it uses fuzzylite language settings .fis cannot say ({})",
            language_summary(sys, lang)
        ));
    }
    for v in sys.inputs.iter().chain(sys.outputs.iter().map(|o| &o.var)) {
        for t in &v.terms {
            if matches!(t.mf, Mf::Singleton { .. }) {
                continue;
            }
            if mf_text(&t.mf).is_none() {
                return Some(format!(
                    "term `{}.{}` is a {}{}, which .fis has no membership function for (trimf, trapmf, gaussmf, gauss2mf, gbellmf, sigmf, dsigmf, psigmf, smf, zmf, pimf, constant, linear)",
                    v.name,
                    t.name,
                    t.mf.type_name(),
                    if matches!(t.mf, Mf::Height { .. }) {
                        " with a height"
                    } else {
                        ""
                    }
                ));
            }
        }
    }
    for t in [sys.and, sys.implication] {
        if !matches!(t, TNorm::Minimum | TNorm::Product) {
            return Some(format!(
                "the t-norm {} has no .fis name (min, prod)",
                t.fuzzylite_name()
            ));
        }
    }
    for s in [sys.or, sys.aggregation] {
        if !matches!(s, SNorm::Maximum | SNorm::Sum | SNorm::ProbabilisticSum) {
            return Some(format!(
                "the s-norm {} has no .fis name (max, sum, probor)",
                s.fuzzylite_name()
            ));
        }
    }
    for out in &sys.outputs {
        let middle = 0.5 * (out.var.range.0 + out.var.range.1);
        // A NaN default (fuzzylite's `default: nan`) is written as fuzzylite writes it: .fis
        // has no default, MATLAB gives the middle of the range.
        if out.default != middle && !out.default.is_nan() {
            return Some(format!(
                "output `{}` has default {}; .fis has no default (MATLAB gives the middle of the range, {middle}, when no rule fires)",
                out.var.name, out.default
            ));
        }
        if let Some(t) = out
            .var
            .terms
            .iter()
            .find(|t| matches!(t.mf, Mf::Singleton { .. }))
        {
            return Some(format!(
                "term `{}.{}` is a singleton, which .fis has no membership function for (`trimf [x x x]` reads back as a triangle; use a `constant` term in a TSK system)",
                out.var.name, t.name
            ));
        }
    }
    None
}

/// Writes `sys` as `.fis`, or refuses (see the module's documentation).
pub(super) fn write(sys: &FuzzySystem) -> Result<String, FuzzyError> {
    if let Some(why) = refusal(sys) {
        return Err(FuzzyError::Invalid(format!(
            "`{}` cannot be written as .fis: {why}",
            sys.name
        )));
    }
    let mut s = String::new();
    let (ty, defuzz) = match (sys.kind, sys.defuzzifier) {
        (Kind::Tsk, Defuzzifier::WeightedSum) => ("sugeno", "wtsum"),
        (Kind::Tsk, _) => ("sugeno", "wtaver"),
        (Kind::Mamdani, Defuzzifier::Bisector { .. }) => ("mamdani", "bisector"),
        (Kind::Mamdani, Defuzzifier::MeanOfMaximum { .. }) => ("mamdani", "mom"),
        (Kind::Mamdani, Defuzzifier::SmallestOfMaximum { .. }) => ("mamdani", "som"),
        (Kind::Mamdani, Defuzzifier::LargestOfMaximum { .. }) => ("mamdani", "lom"),
        (Kind::Mamdani, _) => ("mamdani", "centroid"),
    };
    s.push_str("[System]\n");
    s.push_str(&format!("Name='{}'\n", sys.name));
    s.push_str(&format!("Type='{ty}'\n"));
    s.push_str("Version=2.0\n");
    s.push_str(&format!("NumInputs={}\n", sys.inputs.len()));
    s.push_str(&format!("NumOutputs={}\n", sys.outputs.len()));
    s.push_str(&format!("NumRules={}\n", sys.rules.len()));
    s.push_str(&format!("AndMethod='{}'\n", tnorm(sys.and)));
    s.push_str(&format!("OrMethod='{}'\n", snorm(sys.or)));
    s.push_str(&format!("ImpMethod='{}'\n", tnorm(sys.implication)));
    s.push_str(&format!("AggMethod='{}'\n", snorm(sys.aggregation)));
    s.push_str(&format!("DefuzzMethod='{defuzz}'\n"));
    let var = |s: &mut String, head: String, v: &Variable| {
        s.push_str(&format!("\n[{head}]\n"));
        s.push_str(&format!("Name='{}'\n", v.name));
        s.push_str(&format!("Range=[{} {}]\n", num(v.range.0), num(v.range.1)));
        s.push_str(&format!("NumMFs={}\n", v.terms.len()));
        for (k, t) in v.terms.iter().enumerate() {
            let (ty, p) = mf_text(&t.mf).unwrap_or(("singleton", t.mf.params()));
            let p: Vec<String> = p.iter().map(|&x| num(x)).collect();
            s.push_str(&format!(
                "MF{}='{}':'{ty}',[{}]\n",
                k + 1,
                t.name,
                p.join(" ")
            ));
        }
    };
    for (i, v) in sys.inputs.iter().enumerate() {
        var(&mut s, format!("Input{}", i + 1), v);
    }
    for (o, v) in sys.outputs.iter().enumerate() {
        var(&mut s, format!("Output{}", o + 1), &v.var);
    }
    s.push_str("\n[Rules]\n");
    let idx = |t: &Option<usize>| t.map_or(0, |t| t + 1).to_string();
    for r in &sys.rules {
        let a: Vec<String> = r.antecedent.iter().map(idx).collect();
        let c: Vec<String> = r.consequent.iter().map(idx).collect();
        let conn = match r.connective {
            Connective::And => 1,
            Connective::Or => 2,
        };
        s.push_str(&format!(
            "{}, {} ({}) : {conn}\n",
            a.join(" "),
            c.join(" "),
            num(r.weight)
        ));
    }
    Ok(s)
}

fn err<T>(file: &str, line: usize, message: impl Into<String>) -> Result<T, FuzzyError> {
    Err(FuzzyError::Parse {
        file: file.into(),
        line,
        message: message.into(),
    })
}

fn unquote(s: &str) -> &str {
    s.trim().trim_matches('\'')
}

fn numbers(file: &str, line: usize, field: &str, s: &str) -> Result<Vec<f64>, FuzzyError> {
    let inner = s.trim().trim_start_matches('[').trim_end_matches(']');
    inner
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| {
            parse_num(t).map_or_else(
                || err(file, line, format!("`{field}`: `{t}` is not a number")),
                Ok,
            )
        })
        .collect()
}

fn index(file: &str, line: usize, x: f64, rule: &str) -> Result<Option<usize>, FuzzyError> {
    if x.fract() != 0.0 {
        return err(
            file,
            line,
            format!("rule `{rule}`: index {x} is not a whole number"),
        );
    }
    if x < 0.0 {
        return err(
            file,
            line,
            format!("rule `{rule}`: negated clause {x} (NOT) is not supported"),
        );
    }
    Ok(if x == 0.0 { None } else { Some(x as usize - 1) })
}

/// Parses `.fis` text.
pub(super) fn parse(text: &str, file: &str) -> Result<FuzzySystem, FuzzyError> {
    parse_with_warnings(text, file).map(|(s, _)| s)
}

/// Parses `.fis` text, with warnings (two terms of one name: rules name them by index, so
/// each rule keeps its own, but the FLL and FCL written from the system name the first).
pub(super) fn parse_with_warnings(
    text: &str,
    file: &str,
) -> Result<(FuzzySystem, Vec<String>), FuzzyError> {
    let sys = parse_system(text, file)?;
    let mut warnings = Vec::new();
    for v in sys.inputs.iter().chain(sys.outputs.iter().map(|o| &o.var)) {
        for (k, t) in v.terms.iter().enumerate() {
            if let Some(first) = v.terms[..k].iter().position(|u| u.name == t.name) {
                warnings.push(format!(
                    "{file}: variable `{}` has two terms named `{}` (MF{} and MF{}); FLL and FCL name terms, and fuzzylite's rules name the first",
                    v.name,
                    t.name,
                    first + 1,
                    k + 1
                ));
            }
        }
    }
    Ok((sys, warnings))
}

fn parse_system(text: &str, file: &str) -> Result<FuzzySystem, FuzzyError> {
    let mut sys = FuzzySystem::mamdani("");
    sys.and = TNorm::Minimum;
    sys.defuzzifier = Defuzzifier::Centroid {
        resolution: MATLAB_POINTS,
        grid: Grid::Endpoints,
    };
    let mut section = String::new();
    let mut sections: Vec<(String, usize)> = Vec::new();
    let mut defuzz = ("centroid".to_string(), 0);
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        let line = raw.trim();
        if let Some(why) = line.strip_prefix(REFUSED) {
            return err(
                file,
                ln,
                format!("this file holds no system: {}", why.trim()),
            );
        }
        if line.is_empty() || line.starts_with('#') || line.starts_with('%') {
            continue;
        }
        if line.starts_with('[') && line.ends_with(']') {
            section = line[1..line.len() - 1].to_string();
            sections.push((section.clone(), ln));
            if let Some(n) = section.strip_prefix("Input") {
                if n.parse::<usize>().ok() != Some(sys.inputs.len() + 1) {
                    return err(file, ln, format!("section `[{section}]` out of order"));
                }
                sys.inputs.push(Variable {
                    name: String::new(),
                    range: (0.0, 1.0),
                    terms: Vec::new(),
                });
            } else if let Some(n) = section.strip_prefix("Output") {
                if n.parse::<usize>().ok() != Some(sys.outputs.len() + 1) {
                    return err(file, ln, format!("section `[{section}]` out of order"));
                }
                sys.outputs.push(Output {
                    var: Variable {
                        name: String::new(),
                        range: (0.0, 1.0),
                        terms: Vec::new(),
                    },
                    default: f64::NAN,
                });
            } else if section != "System" && section != "Rules" {
                return err(file, ln, format!("unknown section `[{section}]`"));
            }
            continue;
        }
        if section == "Rules" {
            sys.rules.push(parse_rule(
                file,
                ln,
                line,
                sys.inputs.len(),
                sys.outputs.len(),
            )?);
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            return err(file, ln, format!("expected `Key=value`, found `{line}`"));
        };
        let (key, value) = (key.trim(), value.trim());
        let var = if section.starts_with("Input") {
            sys.inputs.last_mut()
        } else if section.starts_with("Output") {
            sys.outputs.last_mut().map(|o| &mut o.var)
        } else {
            None
        };
        match (section.as_str(), key, var) {
            ("System", "Name", _) => sys.name = unquote(value).into(),
            ("System", "Type", _) => {
                sys.kind = match unquote(value) {
                    "mamdani" => Kind::Mamdani,
                    "sugeno" => Kind::Tsk,
                    v => {
                        return err(
                            file,
                            ln,
                            format!("`Type`: unsupported `{v}` (mamdani, sugeno)"),
                        );
                    }
                }
            }
            ("System", "Version" | "NumInputs" | "NumOutputs" | "NumRules", _) => {}
            ("System", "AndMethod", _) => {
                sys.and = match unquote(value) {
                    "min" => TNorm::Minimum,
                    "prod" => TNorm::Product,
                    v => {
                        return err(
                            file,
                            ln,
                            format!("`AndMethod`: unsupported `{v}` (min, prod)"),
                        );
                    }
                }
            }
            ("System", "ImpMethod", _) => {
                sys.implication = match unquote(value) {
                    "min" => TNorm::Minimum,
                    "prod" => TNorm::Product,
                    v => {
                        return err(
                            file,
                            ln,
                            format!("`ImpMethod`: unsupported `{v}` (min, prod)"),
                        );
                    }
                }
            }
            ("System", k @ ("OrMethod" | "AggMethod"), _) => {
                let s = match unquote(value) {
                    "max" => SNorm::Maximum,
                    "sum" => SNorm::Sum,
                    "probor" => SNorm::ProbabilisticSum,
                    v => {
                        return err(
                            file,
                            ln,
                            format!("`{k}`: unsupported `{v}` (max, sum, probor)"),
                        );
                    }
                };
                if k == "OrMethod" {
                    sys.or = s;
                } else {
                    sys.aggregation = s;
                }
            }
            ("System", "DefuzzMethod", _) => defuzz = (unquote(value).to_string(), ln),
            (_, "Name", Some(v)) => v.name = unquote(value).into(),
            (_, "Range", Some(v)) => {
                let r = numbers(file, ln, "Range", value)?;
                if r.len() != 2 {
                    return err(file, ln, format!("`Range`: `{value}` needs two numbers"));
                }
                v.range = (r[0], r[1]);
            }
            (_, "NumMFs", Some(_)) => {}
            (_, k, Some(v)) if k.starts_with("MF") => {
                // 'name':'type',[params]
                let mut parts = value.splitn(2, ':');
                let name = unquote(parts.next().unwrap_or(""));
                let rest = parts.next().unwrap_or("");
                let Some((ty, params)) = rest.split_once(',') else {
                    return err(
                        file,
                        ln,
                        format!("`{k}`: cannot read `{value}` (expected 'name':'type',[params])"),
                    );
                };
                let ty = unquote(ty);
                let p = numbers(file, ln, k, params)?;
                let need = |n: usize| {
                    if p.len() == n {
                        Ok(())
                    } else {
                        err(
                            file,
                            ln,
                            format!("`{k}`: {ty} takes {n} parameters, got {}", p.len()),
                        )
                    }
                };
                let mf = match ty {
                    "trimf" => {
                        need(3)?;
                        Mf::Triangle {
                            a: p[0],
                            b: p[1],
                            c: p[2],
                        }
                    }
                    "trapmf" => {
                        need(4)?;
                        Mf::Trapezoid {
                            a: p[0],
                            b: p[1],
                            c: p[2],
                            d: p[3],
                        }
                    }
                    "gaussmf" => {
                        need(2)?;
                        Mf::Gaussian {
                            mean: p[1],
                            sigma: p[0],
                        }
                    }
                    "gbellmf" => {
                        need(3)?;
                        Mf::Bell {
                            a: p[0],
                            b: p[1],
                            c: p[2],
                        }
                    }
                    "gauss2mf" => {
                        need(4)?;
                        Mf::GaussianProduct {
                            mean_a: p[1],
                            sigma_a: p[0],
                            mean_b: p[3],
                            sigma_b: p[2],
                        }
                    }
                    "sigmf" => {
                        need(2)?;
                        Mf::Sigmoid {
                            inflection: p[1],
                            slope: p[0],
                        }
                    }
                    "dsigmf" | "psigmf" => {
                        need(4)?;
                        let (left, rising, falling, right) = (p[1], p[0], p[2], p[3]);
                        if ty == "dsigmf" {
                            Mf::SigmoidDifference {
                                left,
                                rising,
                                falling,
                                right,
                            }
                        } else {
                            Mf::SigmoidProduct {
                                left,
                                rising,
                                falling,
                                right,
                            }
                        }
                    }
                    "smf" => {
                        need(2)?;
                        Mf::SShape {
                            start: p[0],
                            end: p[1],
                        }
                    }
                    "zmf" => {
                        need(2)?;
                        Mf::ZShape {
                            start: p[0],
                            end: p[1],
                        }
                    }
                    "pimf" => {
                        need(4)?;
                        Mf::PiShape {
                            bottom_left: p[0],
                            top_left: p[1],
                            top_right: p[2],
                            bottom_right: p[3],
                        }
                    }
                    "constant" => {
                        need(1)?;
                        Mf::Constant { value: p[0] }
                    }
                    "linear" => Mf::Linear { coefficients: p },
                    _ => {
                        return err(
                            file,
                            ln,
                            format!(
                                "`{k}`: unsupported membership function `{ty}` (trimf, trapmf, gaussmf, gauss2mf, gbellmf, sigmf, dsigmf, psigmf, smf, zmf, pimf, constant, linear)"
                            ),
                        );
                    }
                };
                // Checked here, so an error names this line.
                if let Err(FuzzyError::Invalid(m)) = mf.check(&format!("`{k}` ('{name}')")) {
                    return err(file, ln, m);
                }
                v.terms.push(Term {
                    name: name.into(),
                    mf,
                });
            }
            _ => {
                return err(
                    file,
                    ln,
                    format!("unknown key `{key}` in section `[{section}]`"),
                );
            }
        }
    }
    let sampled = |d: fn(usize, Grid) -> Defuzzifier| d(MATLAB_POINTS, Grid::Endpoints);
    sys.defuzzifier = match (defuzz.0.as_str(), sys.kind) {
        ("centroid", Kind::Mamdani) => sys.defuzzifier,
        ("bisector", Kind::Mamdani) => {
            sampled(|resolution, grid| Defuzzifier::Bisector { resolution, grid })
        }
        ("mom", Kind::Mamdani) => {
            sampled(|resolution, grid| Defuzzifier::MeanOfMaximum { resolution, grid })
        }
        ("som", Kind::Mamdani) => {
            sampled(|resolution, grid| Defuzzifier::SmallestOfMaximum { resolution, grid })
        }
        ("lom", Kind::Mamdani) => {
            sampled(|resolution, grid| Defuzzifier::LargestOfMaximum { resolution, grid })
        }
        ("wtaver", _) => Defuzzifier::WeightedAverage,
        ("wtsum", _) => Defuzzifier::WeightedSum,
        (d, _) => {
            return err(
                file,
                defuzz.1,
                format!(
                    "`DefuzzMethod`: unsupported `{d}` (centroid, bisector, mom, som, lom for mamdani; wtaver, wtsum)"
                ),
            );
        }
    };
    // Every variable needs a name: rules and other formats refer to it.
    let names = sys
        .inputs
        .iter()
        .map(|v| ("Input", v))
        .chain(sys.outputs.iter().map(|o| ("Output", &o.var)));
    let mut counts = (0, 0);
    for (kind, v) in names {
        let k = if kind == "Input" {
            counts.0 += 1;
            counts.0
        } else {
            counts.1 += 1;
            counts.1
        };
        let head = format!("{kind}{k}");
        if v.name.trim().is_empty() {
            let at = sections
                .iter()
                .find(|(s, _)| *s == head)
                .map_or(0, |(_, l)| *l);
            return err(file, at, format!("section `[{head}]` has no `Name=`"));
        }
    }
    for o in &mut sys.outputs {
        // MATLAB returns the middle of the range when no rule fires.
        o.default = 0.5 * (o.var.range.0 + o.var.range.1);
    }
    sys.check().map_err(|e| FuzzyError::Parse {
        file: file.into(),
        line: 0,
        message: e.to_string(),
    })?;
    Ok(sys)
}

fn parse_rule(
    file: &str,
    ln: usize,
    line: &str,
    n_in: usize,
    n_out: usize,
) -> Result<Rule, FuzzyError> {
    let Some((ante, rest)) = line.split_once(',') else {
        return err(
            file,
            ln,
            format!("rule `{line}`: expected `inputs, outputs (weight) : connective`"),
        );
    };
    let Some((cons, rest)) = rest.split_once('(') else {
        return err(file, ln, format!("rule `{line}`: missing `(weight)`"));
    };
    let Some((weight, conn)) = rest.split_once(')') else {
        return err(file, ln, format!("rule `{line}`: missing `)`"));
    };
    let a = numbers(file, ln, "rule", ante)?;
    let c = numbers(file, ln, "rule", cons)?;
    if !c.is_empty() && c.iter().all(|&x| x == 0.0) {
        return err(
            file,
            ln,
            format!("rule `{line}`: its consequent names no output term (every entry is 0)"),
        );
    }
    if a.len() != n_in || c.len() != n_out {
        return err(
            file,
            ln,
            format!(
                "rule `{line}`: {} antecedent and {} consequent entries for {n_in} inputs and {n_out} outputs",
                a.len(),
                c.len()
            ),
        );
    }
    let w = numbers(file, ln, "rule weight", weight)?;
    let conn = conn.trim().trim_start_matches(':').trim();
    let connective = match conn {
        "1" => Connective::And,
        "2" => Connective::Or,
        _ => {
            return err(
                file,
                ln,
                format!("rule `{line}`: connective `{conn}` (1 = AND, 2 = OR)"),
            );
        }
    };
    Ok(Rule {
        antecedent: a
            .iter()
            .map(|&x| index(file, ln, x, line))
            .collect::<Result<_, _>>()?,
        consequent: c
            .iter()
            .map(|&x| index(file, ln, x, line))
            .collect::<Result<_, _>>()?,
        weight: *w.first().unwrap_or(&1.0),
        connective,
    })
}
