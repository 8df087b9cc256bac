//! IEC 61131-7 FCL export, in the form fuzzylite writes it.

use super::fll::{rule_text, term_fll};
use super::{Defuzzifier, FuzzySystem, SNorm, TNorm, Variable, num};

fn tnorm(t: TNorm) -> &'static str {
    match t {
        TNorm::Minimum => "MIN",
        TNorm::Product => "PROD",
    }
}

fn snorm(s: SNorm) -> &'static str {
    match s {
        SNorm::Maximum => "MAX",
        SNorm::BoundedSum => "BSUM",
        SNorm::Sum => "NSUM",
        SNorm::ProbabilisticSum => "ASUM",
    }
}

/// Writes `sys` as FCL.
pub(super) fn write(sys: &FuzzySystem) -> String {
    let mut s = String::new();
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
            let (ty, p) = term_fll(&t.mf);
            let p: Vec<String> = p.iter().map(|&x| num(x)).collect();
            s.push_str(&format!("  TERM {} := {} {};\n", t.name, ty, p.join(" ")));
        }
    };
    for v in &sys.inputs {
        s.push_str(&format!("FUZZIFY {}\n", v.name));
        terms(&mut s, v);
        s.push_str("END_FUZZIFY\n\n");
    }
    for o in &sys.outputs {
        s.push_str(&format!("DEFUZZIFY {}\n", o.var.name));
        terms(&mut s, &o.var);
        let method = match sys.defuzzifier {
            Defuzzifier::Centroid { .. } | Defuzzifier::ExactCentroid => "COG",
            Defuzzifier::WeightedAverage => "COGS",
            Defuzzifier::WeightedSum => "COGSUM",
        };
        s.push_str(&format!("  METHOD : {method};\n"));
        s.push_str(&format!("  ACCU : {};\n", snorm(sys.aggregation)));
        s.push_str(&format!("  DEFAULT := {};\n", num(o.default)));
        s.push_str("END_DEFUZZIFY\n\n");
    }
    s.push_str("RULEBLOCK rules\n");
    s.push_str(&format!("  AND : {};\n", tnorm(sys.and)));
    s.push_str(&format!("  OR : {};\n", snorm(sys.or)));
    s.push_str(&format!("  ACT : {};\n", tnorm(sys.implication)));
    for (i, r) in sys.rules.iter().enumerate() {
        s.push_str(&format!("  RULE {} : {}\n", i + 1, rule_text(sys, r)));
    }
    s.push_str("END_RULEBLOCK\n\nEND_FUNCTION_BLOCK\n");
    s
}
