//! What fuzzylite's language says beyond animat's common model of a fuzzy system: rules as
//! expressions (hedges, parentheses, `and` and `or` mixed, output variables in antecedents,
//! hedged conclusions), activation methods, disabled variables and rule blocks, `lock-range`,
//! `lock-previous`, and the type of a weighted defuzzifier. Each as fuzzylite 6 (Juan
//! Rada-Vilela, fuzzylite) defines it.

use serde::{Deserialize, Serialize};

use super::{Connective, FuzzyError, FuzzySystem, Rule, SNorm, TNorm, eq, gt, lt};

/// The deepest rule expression accepted (deeper ones are refused: their evaluation recurses).
pub const MAX_DEPTH: usize = 200;

/// A linguistic hedge: modifies a membership degree (in an antecedent) or an activation degree
/// (in a conclusion).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Hedge {
    /// `1 - x`.
    Not,
    /// `x^2`.
    Very,
    /// `sqrt(x)`.
    Somewhat,
    /// `2 x^2` up to 0.5, `1 - 2 (1 - x)^2` above.
    Extremely,
    /// `sqrt(x / 2)` up to 0.5, `1 - sqrt((1 - x) / 2)` above.
    Seldom,
    /// 1 whatever the term (`x is any`, which names no term).
    Any,
}

impl Hedge {
    /// Every hedge.
    pub const ALL: [Hedge; 6] = [
        Hedge::Not,
        Hedge::Very,
        Hedge::Somewhat,
        Hedge::Extremely,
        Hedge::Seldom,
        Hedge::Any,
    ];

    /// The hedge named `name` in FLL.
    pub fn from_name(name: &str) -> Option<Hedge> {
        Some(match name {
            "not" => Hedge::Not,
            "very" => Hedge::Very,
            "somewhat" => Hedge::Somewhat,
            "extremely" => Hedge::Extremely,
            "seldom" => Hedge::Seldom,
            "any" => Hedge::Any,
            _ => return None,
        })
    }

    /// Its name in FLL.
    pub fn name(self) -> &'static str {
        match self {
            Hedge::Not => "not",
            Hedge::Very => "very",
            Hedge::Somewhat => "somewhat",
            Hedge::Extremely => "extremely",
            Hedge::Seldom => "seldom",
            Hedge::Any => "any",
        }
    }

    /// Applies the hedge to `x`, comparing with tolerance `tol`.
    #[inline]
    pub fn apply(self, x: f64, tol: f64) -> f64 {
        let at_most_half = eq(x, 0.5, tol) || x < 0.5;
        match self {
            Hedge::Not => 1.0 - x,
            Hedge::Very => x * x,
            Hedge::Somewhat => x.sqrt(),
            Hedge::Extremely => {
                if at_most_half {
                    2.0 * x * x
                } else {
                    1.0 - 2.0 * (1.0 - x) * (1.0 - x)
                }
            }
            Hedge::Seldom => {
                if at_most_half {
                    (0.5 * x).sqrt()
                } else {
                    1.0 - (0.5 * (1.0 - x)).sqrt()
                }
            }
            Hedge::Any => 1.0,
        }
    }
}

/// The variable a proposition is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VarRef {
    /// Input `i`: the membership of its value.
    Input(usize),
    /// Output `o`: how much the rules evaluated so far have activated the term (fuzzylite's
    /// chained controllers).
    Output(usize),
}

/// A rule's antecedent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Expr {
    /// `variable is [hedges] term`; the hedges apply from the last to the first. `term` is
    /// `None` when the last hedge is [`Hedge::Any`].
    Is {
        /// The variable.
        var: VarRef,
        /// The hedges, as written.
        hedges: Vec<Hedge>,
        /// The term's index in the variable.
        term: Option<usize>,
    },
    /// Both, by the rule block's conjunction.
    And(Box<Expr>, Box<Expr>),
    /// Either, by the rule block's disjunction.
    Or(Box<Expr>, Box<Expr>),
}

impl Expr {
    fn depth(&self) -> usize {
        match self {
            Expr::Is { .. } => 1,
            Expr::And(a, b) | Expr::Or(a, b) => 1 + a.depth().max(b.depth()),
        }
    }

    fn propositions<'a>(&'a self, out: &mut Vec<(&'a VarRef, &'a [Hedge], Option<usize>)>) {
        match self {
            Expr::Is { var, hedges, term } => out.push((var, hedges, *term)),
            Expr::And(a, b) | Expr::Or(a, b) => {
                a.propositions(out);
                b.propositions(out);
            }
        }
    }
}

/// `output is [hedges] term` in a rule's consequent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Conclusion {
    /// The output.
    pub output: usize,
    /// The hedges, applied to the activation degree from the last to the first.
    pub hedges: Vec<Hedge>,
    /// The term's index in the output.
    pub term: usize,
}

/// A rule as fuzzylite reads it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RuleText {
    /// The antecedent.
    pub antecedent: Expr,
    /// The conclusions, in order.
    pub consequent: Vec<Conclusion>,
}

/// A comparison of fuzzylite's `Threshold` activation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Comparison {
    /// `<`
    Less,
    /// `<=`
    LessOrEqual,
    /// `==`
    Equal,
    /// `!=`
    NotEqual,
    /// `>=`
    GreaterOrEqual,
    /// `>`
    Greater,
}

impl Comparison {
    /// Its symbol in FLL.
    pub fn symbol(self) -> &'static str {
        match self {
            Comparison::Less => "<",
            Comparison::LessOrEqual => "<=",
            Comparison::Equal => "==",
            Comparison::NotEqual => "!=",
            Comparison::GreaterOrEqual => ">=",
            Comparison::Greater => ">",
        }
    }

    /// The comparison written `symbol`.
    pub fn from_symbol(symbol: &str) -> Option<Self> {
        [
            Comparison::Less,
            Comparison::LessOrEqual,
            Comparison::Equal,
            Comparison::NotEqual,
            Comparison::GreaterOrEqual,
            Comparison::Greater,
        ]
        .into_iter()
        .find(|c| c.symbol() == symbol)
    }

    /// Whether `a` compares so with `b` (with tolerance `tol`).
    pub fn holds(self, a: f64, b: f64, tol: f64) -> bool {
        match self {
            Comparison::Less => lt(a, b, tol),
            Comparison::LessOrEqual => !gt(a, b, tol),
            Comparison::Equal => eq(a, b, tol),
            Comparison::NotEqual => !eq(a, b, tol),
            Comparison::GreaterOrEqual => !lt(a, b, tol),
            Comparison::Greater => gt(a, b, tol),
        }
    }
}

/// How a rule block chooses the rules that fire (fuzzylite's activation methods). A rule fires
/// only with a positive activation degree, whatever the method.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Activation {
    /// Every rule, in order.
    General,
    /// The first `rules` rules, in order, whose degree is at least `threshold`.
    First {
        /// How many.
        rules: usize,
        /// The least degree.
        threshold: f64,
    },
    /// The last `rules` rules, from the end, whose degree is at least `threshold`.
    Last {
        /// How many.
        rules: usize,
        /// The least degree.
        threshold: f64,
    },
    /// The `rules` rules of highest degree, highest first.
    Highest {
        /// How many.
        rules: usize,
    },
    /// The `rules` rules of lowest degree, lowest first.
    Lowest {
        /// How many.
        rules: usize,
    },
    /// Every rule, its degree divided by the sum of the block's degrees.
    Proportional,
    /// The rules whose degree compares so with `value`.
    Threshold {
        /// The comparison.
        comparison: Comparison,
        /// The value compared with.
        value: f64,
    },
}

impl Activation {
    /// The FLL text (`General`, `Threshold >= 0.5`, ...).
    pub fn to_fll(self) -> String {
        let n = super::num;
        match self {
            Activation::General => "General".into(),
            Activation::First { rules, threshold } => format!("First {rules} {}", n(threshold)),
            Activation::Last { rules, threshold } => format!("Last {rules} {}", n(threshold)),
            Activation::Highest { rules } => format!("Highest {rules}"),
            Activation::Lowest { rules } => format!("Lowest {rules}"),
            Activation::Proportional => "Proportional".into(),
            Activation::Threshold { comparison, value } => {
                format!("Threshold {} {}", comparison.symbol(), n(value))
            }
        }
    }
}

/// The type of a weighted defuzzifier: how a term becomes the consequent value `z` of a rule
/// activated to `w`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeightedType {
    /// fuzzylite's `Automatic`, which computes as `Tsukamoto`.
    #[default]
    Automatic,
    /// `z` = the term's membership of `w` (a constant's value, a linear function of the inputs).
    TakagiSugeno,
    /// `z` = the point where a monotonic term's membership is `w` (others: as Takagi-Sugeno).
    Tsukamoto,
}

/// A variable's options.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct VariableOptions {
    /// A disabled input gives 0 to its propositions; a disabled output is never computed (NaN).
    pub enabled: bool,
    /// Values (inputs as given, outputs as computed) are clamped to the range.
    pub lock_range: bool,
    /// An output for which no rule fires keeps its previous value (when it had one) instead of
    /// its default.
    pub lock_previous: bool,
}

impl Default for VariableOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            lock_range: false,
            lock_previous: false,
        }
    }
}

/// A rule block's options.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RuleBlockOptions {
    /// A disabled block's rules never fire.
    pub enabled: bool,
    /// How it chooses its rules.
    pub activation: Activation,
}

impl Default for RuleBlockOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            activation: Activation::General,
        }
    }
}

/// The parts of fuzzylite's language that [`FuzzySystem`]'s common fields cannot say. When a
/// system has it, its rules are `rules` (the common [`FuzzySystem::rules`] hold their
/// projection: the same weights and first conclusions, the clauses they can say).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Language {
    /// One per rule of [`FuzzySystem::rules`], in order.
    pub rules: Vec<RuleText>,
    /// One per rule block: the first (the system's operators), then [`FuzzySystem::blocks`].
    pub blocks: Vec<RuleBlockOptions>,
    /// One per input.
    pub inputs: Vec<VariableOptions>,
    /// One per output.
    pub outputs: Vec<VariableOptions>,
    /// One per output: the type of its weighted defuzzifier (ignored for the others).
    pub weighted: Vec<WeightedType>,
}

impl Language {
    /// The language of a system that has none: its rules as expressions (clauses in input
    /// order, joined by the rule's connective; a rule without clause as `x is any`), every
    /// option at its default.
    pub fn of(sys: &FuzzySystem) -> Language {
        let rules = sys.rules.iter().map(rule_expression).collect();
        Language {
            rules,
            blocks: vec![RuleBlockOptions::default(); sys.blocks.len() + 1],
            inputs: vec![VariableOptions::default(); sys.inputs.len()],
            outputs: vec![VariableOptions::default(); sys.outputs.len()],
            weighted: vec![WeightedType::default(); sys.outputs.len()],
        }
    }

    /// Whether it says nothing the common fields do not (every option at its default and every
    /// rule its projection's expression).
    pub fn is_trivial(&self, sys: &FuzzySystem) -> bool {
        *self == Language::of(sys)
    }

    pub(super) fn check(&self, sys: &FuzzySystem) -> Result<(), FuzzyError> {
        let inv = |m: String| Err(FuzzyError::Invalid(m));
        if self.rules.len() != sys.rules.len()
            || self.blocks.len() != sys.blocks.len() + 1
            || self.inputs.len() != sys.inputs.len()
            || self.outputs.len() != sys.outputs.len()
            || self.weighted.len() != sys.outputs.len()
        {
            return inv(format!(
                "the language has {} rules, {} blocks, {} inputs, {} outputs and {} weighted types for {} rules, {} blocks, {} inputs and {} outputs",
                self.rules.len(),
                self.blocks.len(),
                self.inputs.len(),
                self.outputs.len(),
                self.weighted.len(),
                sys.rules.len(),
                sys.blocks.len() + 1,
                sys.inputs.len(),
                sys.outputs.len()
            ));
        }
        for (r, rule) in self.rules.iter().enumerate() {
            if rule.antecedent.depth() > MAX_DEPTH {
                return inv(format!(
                    "rule {} nests deeper than {MAX_DEPTH} levels",
                    r + 1
                ));
            }
            let mut props = Vec::new();
            rule.antecedent.propositions(&mut props);
            for (var, hedges, term) in props {
                let v = match *var {
                    VarRef::Input(i) => sys.inputs.get(i),
                    VarRef::Output(o) => sys.outputs.get(o).map(|o| &o.var),
                };
                let Some(v) = v else {
                    return inv(format!(
                        "rule {} names variable {var:?}, which is missing",
                        r + 1
                    ));
                };
                let any = hedges.last() == Some(&Hedge::Any);
                match term {
                    None if !any => {
                        return inv(format!(
                            "rule {}: a proposition on `{}` has no term",
                            r + 1,
                            v.name
                        ));
                    }
                    Some(t) if t >= v.terms.len() => {
                        return inv(format!(
                            "rule {} names term {} of `{}`, which has {}",
                            r + 1,
                            t + 1,
                            v.name,
                            v.terms.len()
                        ));
                    }
                    _ => {}
                }
            }
            if rule.consequent.is_empty() {
                return inv(format!("rule {} concludes nothing", r + 1));
            }
            for c in &rule.consequent {
                match sys.outputs.get(c.output) {
                    Some(o) if c.term < o.var.terms.len() => {}
                    _ => {
                        return inv(format!(
                            "rule {} concludes term {} of output {}, which is missing",
                            r + 1,
                            c.term + 1,
                            c.output + 1
                        ));
                    }
                }
                if c.hedges.contains(&Hedge::Any) {
                    return inv(format!("rule {}: `any` in a conclusion", r + 1));
                }
            }
        }
        for (b, block) in self.blocks.iter().enumerate() {
            let bad = match block.activation {
                Activation::First { threshold, .. } | Activation::Last { threshold, .. } => {
                    threshold.is_nan()
                }
                Activation::Threshold { value, .. } => value.is_nan(),
                _ => false,
            };
            if bad {
                return inv(format!(
                    "rule block {}: activation {} compares with NaN",
                    b + 1,
                    block.activation.to_fll()
                ));
            }
        }
        Ok(())
    }
}

/// A common rule as an expression: its clauses in input order joined by its connective (left
/// to right, as fuzzylite reads `a and b and c`); no clause is `x is any`.
pub(super) fn rule_expression(r: &Rule) -> RuleText {
    let mut expr: Option<Expr> = None;
    for (i, t) in r.antecedent.iter().enumerate() {
        if let Some(t) = t {
            let p = Expr::Is {
                var: VarRef::Input(i),
                hedges: Vec::new(),
                term: Some(*t),
            };
            expr = Some(match expr {
                None => p,
                Some(e) => match r.connective {
                    Connective::And => Expr::And(Box::new(e), Box::new(p)),
                    Connective::Or => Expr::Or(Box::new(e), Box::new(p)),
                },
            });
        }
    }
    let antecedent = expr.unwrap_or(Expr::Is {
        var: VarRef::Input(0),
        hedges: vec![Hedge::Any],
        term: None,
    });
    let consequent = r
        .consequent
        .iter()
        .enumerate()
        .filter_map(|(o, t)| {
            t.map(|term| Conclusion {
                output: o,
                hedges: Vec::new(),
                term,
            })
        })
        .collect();
    RuleText {
        antecedent,
        consequent,
    }
}

/// The common rule a rule's expression is, when it is one exactly: a chain of propositions on
/// distinct inputs in input order, joined all by `and` or all by `or`, without hedges (but
/// `any`, under a conjunction that ignores a 1: minimum or product), concluding on distinct
/// outputs without hedges.
pub(super) fn flatten(
    text: &RuleText,
    weight: f64,
    n_in: usize,
    n_out: usize,
    (and, or): (TNorm, SNorm),
) -> Option<Rule> {
    fn chain<'a>(e: &'a Expr, conn: &mut Option<Connective>, out: &mut Vec<&'a Expr>) -> bool {
        let (c, a, b) = match e {
            Expr::Is { .. } => {
                out.push(e);
                return true;
            }
            Expr::And(a, b) => (Connective::And, a, b),
            Expr::Or(a, b) => (Connective::Or, a, b),
        };
        if conn.is_some_and(|k| k != c) || !matches!(**b, Expr::Is { .. }) {
            return false;
        }
        *conn = Some(c);
        chain(a, conn, out) && chain(b, conn, out)
    }
    let mut conn = None;
    let mut leaves = Vec::new();
    if !chain(&text.antecedent, &mut conn, &mut leaves) {
        return None;
    }
    let connective = conn.unwrap_or(Connective::And);
    // The common model folds the clauses in input order. Every norm is symmetric, so two
    // clauses may come in any order; more may under the norms the common model always had
    // (exactly for minimum and maximum, to the last bit for the others).
    let any_order = leaves.len() <= 2
        || match connective {
            Connective::And => matches!(and, TNorm::Minimum | TNorm::Product),
            Connective::Or => matches!(
                or,
                SNorm::Maximum | SNorm::ProbabilisticSum | SNorm::Sum | SNorm::BoundedSum
            ),
        };
    let n_leaves = leaves.len();
    let mut antecedent = vec![None; n_in];
    let mut last = None;
    let mut any = false;
    for leaf in leaves {
        let Expr::Is { var, hedges, term } = leaf else {
            return None;
        };
        let VarRef::Input(i) = *var else {
            return None;
        };
        match (hedges.as_slice(), term) {
            ([], Some(t)) => {
                if antecedent[i].is_some() || (!any_order && last.is_some_and(|l| l >= i)) {
                    return None;
                }
                last = Some(i);
                antecedent[i] = Some(*t);
            }
            ([Hedge::Any], None) => any = true,
            _ => return None,
        }
    }
    // `x is any or ...` is 1 (the common model would drop the clause), and other t-norms of 1
    // need not give the other operand exactly.
    if any
        && n_leaves > 1
        && (connective == Connective::Or || !matches!(and, TNorm::Minimum | TNorm::Product))
    {
        return None;
    }
    let mut consequent = vec![None; n_out];
    for c in &text.consequent {
        if !c.hedges.is_empty() || consequent[c.output].is_some() {
            return None;
        }
        consequent[c.output] = Some(c.term);
    }
    Some(Rule {
        antecedent,
        consequent,
        weight,
        connective,
    })
}

/// The projection of a rule into the common model (when it is not one exactly): its weight,
/// its first conclusion per output, the clauses of a chain it can say.
pub(super) fn project(text: &RuleText, weight: f64, n_in: usize, n_out: usize) -> Rule {
    let mut consequent = vec![None; n_out];
    for c in &text.consequent {
        if consequent[c.output].is_none() {
            consequent[c.output] = Some(c.term);
        }
    }
    Rule {
        antecedent: vec![None; n_in],
        consequent,
        weight,
        connective: Connective::And,
    }
}

/// The FLL text of an expression (parentheses where the tree needs them).
pub(super) fn expr_text(sys: &FuzzySystem, e: &Expr) -> String {
    match e {
        Expr::Is { var, hedges, term } => {
            let v = match *var {
                VarRef::Input(i) => &sys.inputs[i],
                VarRef::Output(o) => &sys.outputs[o].var,
            };
            let mut s = format!("{} is", v.name);
            for h in hedges {
                s.push(' ');
                s.push_str(h.name());
            }
            if let Some(t) = term {
                s.push(' ');
                s.push_str(&v.terms[*t].name);
            }
            s
        }
        Expr::And(a, b) | Expr::Or(a, b) => {
            let and = matches!(e, Expr::And(..));
            let left = match (and, &**a) {
                (true, Expr::Or(..)) => format!("({})", expr_text(sys, a)),
                _ => expr_text(sys, a),
            };
            let right = match (and, &**b) {
                (_, Expr::Is { .. }) | (false, Expr::And(..)) => expr_text(sys, b),
                _ => format!("({})", expr_text(sys, b)),
            };
            format!("{left} {} {right}", if and { "and" } else { "or" })
        }
    }
}

/// The FLL text of a rule (`if ... then ... [with w]`).
pub(super) fn rule_text(sys: &FuzzySystem, text: &RuleText, weight: f64) -> String {
    let cons: Vec<String> = text
        .consequent
        .iter()
        .map(|c| {
            let o = &sys.outputs[c.output].var;
            let mut s = format!("{} is", o.name);
            for h in &c.hedges {
                s.push(' ');
                s.push_str(h.name());
            }
            s.push(' ');
            s.push_str(&o.terms[c.term].name);
            s
        })
        .collect();
    let mut s = format!(
        "if {} then {}",
        expr_text(sys, &text.antecedent),
        cons.join(" and ")
    );
    if weight != 1.0 {
        s.push_str(&format!(" with {}", super::num(weight)));
    }
    s
}

/// Reads a rule (`if ... then ... [with w]`) as fuzzylite 6 does: `and` binds tighter than
/// `or`, both left to right, parentheses group; after `is` come hedges, then a term (none after
/// `any`); variables are the inputs, then the outputs; a term name means the variable's first
/// term of that name. `Err` says what is wrong.
pub(super) fn parse_rule(sys: &FuzzySystem, text: &str) -> Result<(RuleText, f64), String> {
    let text = text.split('#').next().unwrap_or("");
    let mut tokens = text.split_whitespace();
    if tokens.next() != Some("if") {
        return Err("a rule starts with `if`".into());
    }
    let (mut ante, mut cons, mut weight) = (Vec::new(), Vec::new(), None);
    let mut state = 0; // 0 antecedent, 1 consequent, 2 weight, 3 end
    for t in tokens {
        match state {
            0 if t == "then" => state = 1,
            0 => ante.push(t),
            1 if t == "with" => state = 2,
            1 => cons.push(t),
            2 => {
                weight = Some(
                    super::parse_num(t).ok_or_else(|| format!("weight `{t}` is not a number"))?,
                );
                state = 3;
            }
            _ => return Err(format!("unexpected `{t}` after the weight")),
        }
    }
    match state {
        0 => return Err("no `then`".into()),
        2 => return Err("`with` needs a weight".into()),
        _ => {}
    }
    let antecedent = parse_antecedent(sys, &ante)?;
    let consequent = parse_consequent(sys, &cons)?;
    Ok((
        RuleText {
            antecedent,
            consequent,
        },
        weight.unwrap_or(1.0),
    ))
}

fn term_of(v: &super::Variable, name: &str) -> Option<usize> {
    v.terms.iter().position(|t| t.name == name)
}

fn parse_antecedent(sys: &FuzzySystem, tokens: &[&str]) -> Result<Expr, String> {
    if tokens.is_empty() {
        return Err("the antecedent is empty".into());
    }
    // Parentheses stand apart, then to postfix (shunting-yard) with `and` above `or`.
    let mut spaced = Vec::new();
    for t in tokens {
        let mut rest = *t;
        while !rest.is_empty() {
            if let Some(i) = rest.find(['(', ')']) {
                if i > 0 {
                    spaced.push(&rest[..i]);
                }
                spaced.push(&rest[i..i + 1]);
                rest = &rest[i + 1..];
            } else {
                spaced.push(rest);
                rest = "";
            }
        }
    }
    let prec = |t: &str| match t {
        "and" => Some(2),
        "or" => Some(1),
        _ => None,
    };
    let mut postfix = Vec::new();
    let mut stack: Vec<&str> = Vec::new();
    for &t in &spaced {
        if let Some(p) = prec(t) {
            while let Some(&top) = stack.last() {
                match prec(top) {
                    Some(q) if q >= p => {
                        postfix.push(top);
                        stack.pop();
                    }
                    _ => break,
                }
            }
            stack.push(t);
        } else if t == "(" {
            stack.push(t);
        } else if t == ")" {
            loop {
                match stack.pop() {
                    Some("(") => break,
                    Some(top) => postfix.push(top),
                    None => return Err("mismatching parentheses".into()),
                }
            }
        } else {
            postfix.push(t);
        }
    }
    while let Some(top) = stack.pop() {
        if top == "(" {
            return Err("mismatching parentheses".into());
        }
        postfix.push(top);
    }
    // fuzzylite's state machine over the postfix tokens.
    const VARIABLE: u8 = 1;
    const IS: u8 = 2;
    const HEDGE: u8 = 4;
    const TERM: u8 = 8;
    const AND_OR: u8 = 16;
    let mut state = VARIABLE;
    let mut exprs: Vec<(Expr, usize)> = Vec::new();
    // The proposition being read: variable, hedges.
    let mut current: Option<(VarRef, Vec<Hedge>)> = None;
    let finish = |current: &mut Option<(VarRef, Vec<Hedge>)>,
                  exprs: &mut Vec<(Expr, usize)>,
                  term: Option<usize>| {
        if let Some((var, hedges)) = current.take() {
            exprs.push((Expr::Is { var, hedges, term }, 1));
        }
    };
    for &t in &postfix {
        if state & VARIABLE != 0 {
            let var = sys
                .input_index(t)
                .map(VarRef::Input)
                .or_else(|| sys.output_index(t).map(VarRef::Output));
            if let Some(var) = var {
                current = Some((var, Vec::new()));
                state = IS;
                continue;
            }
        }
        if state & IS != 0 && t == "is" {
            state = HEDGE | TERM;
            continue;
        }
        if state & HEDGE != 0
            && let Some(h) = Hedge::from_name(t)
        {
            if let Some((_, hedges)) = current.as_mut() {
                hedges.push(h);
            }
            if h == Hedge::Any {
                finish(&mut current, &mut exprs, None);
                state = VARIABLE | AND_OR;
            } else {
                state = HEDGE | TERM;
            }
            continue;
        }
        if state & TERM != 0
            && let Some((var, _)) = &current
        {
            let v = match *var {
                VarRef::Input(i) => &sys.inputs[i],
                VarRef::Output(o) => &sys.outputs[o].var,
            };
            if let Some(k) = term_of(v, t) {
                finish(&mut current, &mut exprs, Some(k));
                state = VARIABLE | AND_OR;
                continue;
            }
        }
        if state & AND_OR != 0 && (t == "and" || t == "or") {
            if exprs.len() < 2 {
                return Err(format!("`{t}` needs two operands"));
            }
            let (b, db) = exprs.pop().expect("two operands");
            let (a, da) = exprs.pop().expect("two operands");
            let depth = 1 + da.max(db);
            if depth > MAX_DEPTH {
                return Err(format!(
                    "the antecedent nests deeper than {MAX_DEPTH} levels"
                ));
            }
            let (a, b) = (Box::new(a), Box::new(b));
            exprs.push((
                if t == "and" {
                    Expr::And(a, b)
                } else {
                    Expr::Or(a, b)
                },
                depth,
            ));
            state = VARIABLE | AND_OR;
            continue;
        }
        return Err(if state & (VARIABLE | AND_OR) != 0 {
            format!("expected a variable or `and`/`or`, found `{t}`")
        } else if state & IS != 0 {
            format!("expected `is`, found `{t}`")
        } else {
            let name = match current.as_ref().map(|c| c.0) {
                Some(VarRef::Input(i)) => &sys.inputs[i].name,
                Some(VarRef::Output(o)) => &sys.outputs[o].var.name,
                None => "?",
            };
            format!("expected a hedge or a term of `{name}`, found `{t}`")
        });
    }
    if state & (VARIABLE | AND_OR) == 0 {
        return Err(if state & IS != 0 {
            "the antecedent ends before `is`".to_string()
        } else {
            "the antecedent ends before its term".to_string()
        });
    }
    if exprs.len() != 1 {
        return Err("the antecedent's propositions are not joined by `and` or `or`".into());
    }
    Ok(exprs.pop().expect("one expression").0)
}

fn parse_consequent(sys: &FuzzySystem, tokens: &[&str]) -> Result<Vec<Conclusion>, String> {
    if tokens.is_empty() {
        return Err("the consequent is empty".into());
    }
    let mut out = Vec::new();
    let mut it = tokens.iter().peekable();
    loop {
        let Some(&v) = it.next() else {
            return Err("the consequent ends after `and`".into());
        };
        let Some(o) = sys.output_index(v) else {
            return Err(format!("`{v}` is not an output variable"));
        };
        if it.next() != Some(&"is") {
            return Err(format!("expected `is` after `{v}`"));
        }
        let mut hedges = Vec::new();
        let term = loop {
            let Some(&t) = it.next() else {
                return Err(format!("the consequent ends before a term of `{v}`"));
            };
            if let Some(h) = Hedge::from_name(t)
                && h != Hedge::Any
            {
                hedges.push(h);
                continue;
            }
            match term_of(&sys.outputs[o].var, t) {
                Some(k) => break k,
                None => return Err(format!("output `{v}` has no term `{t}`")),
            }
        };
        out.push(Conclusion {
            output: o,
            hedges,
            term,
        });
        match it.next() {
            None => break,
            Some(&"and") => continue,
            Some(t) => return Err(format!("expected `and` or `with`, found `{t}`")),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hedges_are_fuzzylites() {
        let tol = 1e-6;
        assert_eq!(Hedge::Very.apply(0.5, tol), 0.25);
        assert_eq!(Hedge::Not.apply(0.25, tol), 0.75);
        assert_eq!(Hedge::Extremely.apply(0.25, tol), 0.125);
        assert_eq!(Hedge::Extremely.apply(0.75, tol), 0.875);
        assert_eq!(Hedge::Seldom.apply(0.5, tol), 0.5);
        assert_eq!(Hedge::Any.apply(0.1, tol), 1.0);
    }

    #[test]
    fn comparisons() {
        assert!(Comparison::GreaterOrEqual.holds(0.5, 0.5000001, 1e-6));
        assert!(!Comparison::Greater.holds(0.5, 0.5000001, 1e-6));
        assert_eq!(Comparison::from_symbol("!="), Some(Comparison::NotEqual));
    }
}
