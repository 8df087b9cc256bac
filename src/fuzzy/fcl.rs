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
        // fuzzylite writes its unbounded sum by class name (`NSUM` is IEC's normalised sum).
        SNorm::Sum => "UnboundedSum",
        SNorm::ProbabilisticSum => "ASUM",
    }
}

/// Writes `sys` as FCL: each output with its own method and accumulation, each rule block with
/// its own operators and rules numbered from 1, as fuzzylite's exporter does.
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
        s.push_str(&format!("  DEFAULT := {};\n", num(out.default)));
        s.push_str("END_DEFUZZIFY\n\n");
    }
    let first_end = sys.blocks.first().map_or(sys.rules.len(), |b| b.start);
    let mut blocks = vec![("rules", sys.and, sys.or, sys.implication, 0..first_end)];
    for (k, b) in sys.blocks.iter().enumerate() {
        let end = sys.blocks.get(k + 1).map_or(sys.rules.len(), |n| n.start);
        blocks.push((b.name.as_str(), b.and, b.or, b.implication, b.start..end));
    }
    for (name, and, or, implication, rules) in blocks {
        s.push_str(&format!("RULEBLOCK {name}\n"));
        s.push_str(&format!("  AND : {};\n", tnorm(and)));
        s.push_str(&format!("  OR : {};\n", snorm(or)));
        s.push_str(&format!("  ACT : {};\n", tnorm(implication)));
        for (i, r) in sys.rules[rules].iter().enumerate() {
            s.push_str(&format!("  RULE {} : {}\n", i + 1, rule_text(sys, r)));
        }
        s.push_str("END_RULEBLOCK\n\n");
    }
    s.push_str("END_FUNCTION_BLOCK\n");
    s
}
