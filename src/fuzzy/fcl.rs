//! IEC 61131-7 FCL export, in the form fuzzylite writes it (Juan Rada-Vilela, fuzzylite).
//!
//! Terms FCL has no name for are written as fuzzylite writes them (`Class parameters`; a
//! discrete term as its points, a constant as its value), `lock-previous` as `| NC` after the
//! default, rules with their hedges. What FCL cannot say at all (activation methods other than
//! every rule, disabled variables and rule blocks, `lock-range`, a weighted defuzzifier's type)
//! is listed in a comment at the top, so that the file says what it lost.

use super::fll::{blocks, rule_line, term_fll};

use super::{Defuzzifier, FuzzySystem, Mf, SNorm, TNorm, Variable, num};

fn tnorm(t: TNorm) -> &'static str {
    match t {
        TNorm::Minimum => "MIN",
        TNorm::Product => "PROD",
        TNorm::BoundedDifference => "BDIF",
        TNorm::DrasticProduct => "DPROD",
        TNorm::EinsteinProduct => "EPROD",
        TNorm::HamacherProduct => "HPROD",
        TNorm::NilpotentMinimum => "NMIN",
    }
}

fn snorm(s: SNorm) -> &'static str {
    match s {
        SNorm::Maximum => "MAX",
        SNorm::BoundedSum => "BSUM",
        // fuzzylite writes its unbounded sum by class name (`NSUM` is its normalised sum).
        SNorm::Sum => "UnboundedSum",
        SNorm::ProbabilisticSum => "ASUM",
        SNorm::DrasticSum => "DSUM",
        SNorm::EinsteinSum => "ESUM",
        SNorm::HamacherSum => "HSUM",
        SNorm::NilpotentMaximum => "NMAX",
        SNorm::NormalizedSum => "NSUM",
    }
}

/// A term's FCL text.
fn term_text(mf: &Mf) -> String {
    match mf {
        Mf::Discrete { xy } => xy
            .iter()
            .map(|(x, y)| format!("({}, {})", num(*x), num(*y)))
            .collect::<Vec<_>>()
            .join(" "),
        Mf::Constant { value } => num(*value),
        _ => {
            let (ty, p) = term_fll(mf);
            format!("{ty} {p}")
        }
    }
}

/// What FCL cannot say of `sys` (it says `lock-previous`).
fn lost(sys: &FuzzySystem) -> Vec<String> {
    sys.language
        .as_ref()
        .map_or_else(Vec::new, |lang| super::language_settings(sys, lang, false))
}

/// Writes `sys` as FCL: each output with its own method and accumulation, each rule block with
/// its own operators and rules numbered from 1, as fuzzylite's exporter does.
pub(super) fn write(sys: &FuzzySystem) -> String {
    let mut s = String::new();
    let lost = lost(sys);
    if !lost.is_empty() {
        s.push_str("(* Not said in FCL: ");
        s.push_str(&lost.join("; "));
        s.push_str(". *)\n");
    }
    s.push_str(&format!("FUNCTION_BLOCK {}\n\n", sys.name));
    s.push_str("VAR_INPUT\n");
    for v in &sys.inputs {
        s.push_str(&format!("  {}: REAL;\n", v.name));
    }
    s.push_str("END_VAR\n\nVAR_OUTPUT\n");
    for o in &sys.outputs {
        s.push_str(&format!("  {}: REAL;\n", o.var.name));
    }
    s.push_str("END_VAR\n\n");
    let terms = |s: &mut String, v: &Variable| {
        s.push_str(&format!(
            "  RANGE := ({} .. {});\n",
            num(v.range.0),
            num(v.range.1)
        ));
        for t in &v.terms {
            s.push_str(&format!("  TERM {} := {};\n", t.name, term_text(&t.mf)));
        }
    };
    for v in &sys.inputs {
        s.push_str(&format!("FUZZIFY {}\n", v.name));
        terms(&mut s, v);
        s.push_str("END_FUZZIFY\n\n");
    }
    for (o, out) in sys.outputs.iter().enumerate() {
        s.push_str(&format!("DEFUZZIFY {}\n", out.var.name));
        terms(&mut s, &out.var);
        let m = sys.output_method(o);
        let method = match m.defuzzifier {
            Defuzzifier::Centroid { .. } | Defuzzifier::ExactCentroid => "COG",
            Defuzzifier::Bisector { .. } => "COA",
            Defuzzifier::MeanOfMaximum { .. } => "MM",
            Defuzzifier::SmallestOfMaximum { .. } => "LM",
            Defuzzifier::LargestOfMaximum { .. } => "RM",
            Defuzzifier::WeightedAverage => "COGS",
            Defuzzifier::WeightedSum => "COGSS",
        };
        s.push_str(&format!("  METHOD : {method};\n"));
        s.push_str(&format!("  ACCU : {};\n", snorm(m.aggregation)));
        let nc = sys
            .language
            .as_ref()
            .is_some_and(|l| l.outputs[o].lock_previous);
        s.push_str(&format!(
            "  DEFAULT := {}{};\n",
            num(out.default),
            if nc { " | NC" } else { "" }
        ));
        s.push_str("END_DEFUZZIFY\n\n");
    }
    for (name, and, or, implication, _, rules) in blocks(sys) {
        s.push_str(&format!("RULEBLOCK {name}\n"));
        s.push_str(&format!("  AND : {};\n", tnorm(and)));
        s.push_str(&format!("  OR : {};\n", snorm(or)));
        s.push_str(&format!("  ACT : {};\n", tnorm(implication)));
        for (i, r) in rules.enumerate() {
            s.push_str(&format!("  RULE {} : {}\n", i + 1, rule_line(sys, r)));
        }
        s.push_str("END_RULEBLOCK\n\n");
    }
    s.push_str("END_FUNCTION_BLOCK\n");
    s
}
