//! fuzzylite's `Function` term: a formula of the variables' values, read as fuzzylite 6 reads
//! it (operators spaced out, then the shunting-yard algorithm with its precedences), with its
//! operators and functions and nothing else.
//!
//! Operators, from the tightest: `!` (logical not) and `~` (negation), right-associative; `^`
//! (power), right-associative; `*`, `/`, `%` (the C `fmod`); `+`, `-`; `and`; `or` (logical, 1
//! when true). There is no unary minus: `~x` negates. Functions: `gt`, `ge`, `eq`, `neq`, `le`,
//! `lt` (comparisons with fuzzylite's tolerance, 1 or 0), `min`, `max`, `pow`, `atan2`, `fmod`
//! (two arguments), `acos`, `asin`, `atan`, `ceil`, `cos`, `cosh`, `exp`, `abs`, `fabs`, `floor`,
//! `log`, `log10`, `round` (halves away from 0), `sin`, `sinh`, `sqrt`, `tan`, `tanh`, `log1p`,
//! `acosh`, `asinh`, `atanh` (one). Names are the system's input and output variables (an
//! output's value is its latest) and `x`, the point where the membership is asked.

use super::{FuzzySystem, eq, gt, lt};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Op1 {
    Not,
    Negate,
    Acos,
    Asin,
    Atan,
    Ceil,
    Cos,
    Cosh,
    Exp,
    Abs,
    Floor,
    Log,
    Log10,
    Round,
    Sin,
    Sinh,
    Sqrt,
    Tan,
    Tanh,
    Log1p,
    Acosh,
    Asinh,
    Atanh,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Op2 {
    Pow,
    Mul,
    Div,
    Mod,
    Add,
    Sub,
    And,
    Or,
    Gt,
    Ge,
    Eq,
    Neq,
    Le,
    Lt,
    Min,
    Max,
    Atan2,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Element {
    Unary(Op1),
    Binary(Op2),
}

/// An operator's precedence and whether it is right-associative; `None` for a function.
fn operator(token: &str) -> Option<(Element, i32, bool)> {
    Some(match token {
        "!" => (Element::Unary(Op1::Not), 100, true),
        "~" => (Element::Unary(Op1::Negate), 100, true),
        "^" => (Element::Binary(Op2::Pow), 90, true),
        "*" => (Element::Binary(Op2::Mul), 80, false),
        "/" => (Element::Binary(Op2::Div), 80, false),
        "%" => (Element::Binary(Op2::Mod), 80, false),
        "+" => (Element::Binary(Op2::Add), 70, false),
        "-" => (Element::Binary(Op2::Sub), 70, false),
        "and" => (Element::Binary(Op2::And), 60, false),
        "or" => (Element::Binary(Op2::Or), 50, false),
        _ => return None,
    })
}

fn function(token: &str) -> Option<Element> {
    use Element::{Binary as B, Unary as U};
    Some(match token {
        "gt" => B(Op2::Gt),
        "ge" => B(Op2::Ge),
        "eq" => B(Op2::Eq),
        "neq" => B(Op2::Neq),
        "le" => B(Op2::Le),
        "lt" => B(Op2::Lt),
        "min" => B(Op2::Min),
        "max" => B(Op2::Max),
        "pow" => B(Op2::Pow),
        "atan2" => B(Op2::Atan2),
        "fmod" => B(Op2::Mod),
        "acos" => U(Op1::Acos),
        "asin" => U(Op1::Asin),
        "atan" => U(Op1::Atan),
        "ceil" => U(Op1::Ceil),
        "cos" => U(Op1::Cos),
        "cosh" => U(Op1::Cosh),
        "exp" => U(Op1::Exp),
        "abs" | "fabs" => U(Op1::Abs),
        "floor" => U(Op1::Floor),
        "log" => U(Op1::Log),
        "log10" => U(Op1::Log10),
        "round" => U(Op1::Round),
        "sin" => U(Op1::Sin),
        "sinh" => U(Op1::Sinh),
        "sqrt" => U(Op1::Sqrt),
        "tan" => U(Op1::Tan),
        "tanh" => U(Op1::Tanh),
        "log1p" => U(Op1::Log1p),
        "acosh" => U(Op1::Acosh),
        "asinh" => U(Op1::Asinh),
        "atanh" => U(Op1::Atanh),
        _ => return None,
    })
}

/// A value a formula reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Operand {
    Value(f64),
    Input(usize),
    Output(usize),
    X,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Step {
    Push(Operand),
    Apply(Element),
}

/// A compiled formula: its steps in postfix order.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Formula {
    steps: Vec<Step>,
    depth: usize,
}

/// fuzzylite's number syntax: what C++ streams read in full, or `nan`, `inf`, `-inf`.
fn number(token: &str) -> Option<f64> {
    if matches!(token, "nan" | "inf" | "-inf") {
        return super::parse_num(token);
    }
    let ok = token
        .chars()
        .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-'))
        && token
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_digit() || c == '.');
    if ok { token.parse().ok() } else { None }
}

impl Formula {
    /// Compiles `formula` against `sys`'s variables; the error says what is wrong.
    pub(super) fn compile(formula: &str, sys: &FuzzySystem) -> Result<Formula, String> {
        const LIMIT: usize = 10_000;
        let mut spaced = String::with_capacity(formula.len() * 2);
        for c in formula.chars() {
            if "(),!~^*/%+-".contains(c) {
                spaced.push(' ');
                spaced.push(c);
                spaced.push(' ');
            } else {
                spaced.push(c);
            }
        }
        let tokens: Vec<&str> = spaced.split_whitespace().collect();
        if tokens.is_empty() {
            return Err("the formula is empty".into());
        }
        if tokens.len() > LIMIT {
            return Err(format!("the formula has more than {LIMIT} tokens"));
        }
        // Shunting-yard, as fuzzylite: the output queue holds tokens.
        let mut queue: Vec<&str> = Vec::new();
        let mut stack: Vec<&str> = Vec::new();
        let mismatch = || format!("mismatching parentheses in `{formula}`");
        for &token in &tokens {
            if let Some((_, p1, right)) = operator(token) {
                while let Some(&top) = stack.last() {
                    let p2 = match (operator(top), function(top)) {
                        (Some((_, p2, _)), _) => p2,
                        (None, Some(_)) => 0,
                        _ => break,
                    };
                    if (!right && p1 == p2) || p1 < p2 {
                        queue.push(top);
                        stack.pop();
                    } else {
                        break;
                    }
                }
                stack.push(token);
            } else if function(token).is_some() || token == "(" {
                stack.push(token);
            } else if token == "," || token == ")" {
                while let Some(&top) = stack.last() {
                    if top == "(" {
                        break;
                    }
                    queue.push(top);
                    stack.pop();
                }
                if stack.last() != Some(&"(") {
                    return Err(mismatch());
                }
                if token == ")" {
                    stack.pop();
                    if let Some(&top) = stack.last()
                        && function(top).is_some()
                    {
                        queue.push(top);
                        stack.pop();
                    }
                }
            } else {
                queue.push(token);
            }
        }
        while let Some(top) = stack.pop() {
            if top == "(" || top == ")" {
                return Err(mismatch());
            }
            queue.push(top);
        }
        // Postfix to steps, checking arities as fuzzylite does.
        let mut steps = Vec::with_capacity(queue.len());
        let (mut size, mut depth) = (0usize, 0usize);
        for token in queue {
            let element = operator(token).map(|o| o.0).or_else(|| function(token));
            match element {
                Some(e) => {
                    let arity = match e {
                        Element::Unary(_) => 1,
                        Element::Binary(_) => 2,
                    };
                    if size < arity {
                        return Err(format!(
                            "`{token}` takes {arity} operand{}, found {size} in `{formula}`",
                            if arity == 1 { "" } else { "s" }
                        ));
                    }
                    size -= arity - 1;
                    steps.push(Step::Apply(e));
                }
                None => {
                    let operand = if let Some(v) = number(token) {
                        Operand::Value(v)
                    } else if token == "x" {
                        Operand::X
                    } else if let Some(i) = sys.input_index(token) {
                        Operand::Input(i)
                    } else if let Some(o) = sys.output_index(token) {
                        Operand::Output(o)
                    } else {
                        return Err(format!(
                            "`{token}` in `{formula}` is neither a number, a variable, `x`, nor one of fuzzylite's operators and functions"
                        ));
                    };
                    size += 1;
                    depth = depth.max(size);
                    steps.push(Step::Push(operand));
                }
            }
        }
        if size != 1 {
            return Err(format!("ill-formed formula `{formula}`"));
        }
        Ok(Formula { steps, depth })
    }

    /// Evaluates the formula; `value` gives the operands' values, `stack` is scratch.
    pub(super) fn eval(
        &self,
        tol: f64,
        stack: &mut Vec<f64>,
        mut value: impl FnMut(Operand) -> f64,
    ) -> f64 {
        stack.clear();
        stack.reserve(self.depth);
        let truth = |b: bool| if b { 1.0 } else { 0.0 };
        for step in &self.steps {
            match *step {
                Step::Push(o) => stack.push(value(o)),
                Step::Apply(Element::Unary(op)) => {
                    let a = stack.pop().unwrap_or(f64::NAN);
                    stack.push(match op {
                        Op1::Not => truth(!eq(a, 1.0, tol)),
                        Op1::Negate => -a,
                        Op1::Acos => a.acos(),
                        Op1::Asin => a.asin(),
                        Op1::Atan => a.atan(),
                        Op1::Ceil => a.ceil(),
                        Op1::Cos => a.cos(),
                        Op1::Cosh => a.cosh(),
                        Op1::Exp => a.exp(),
                        Op1::Abs => a.abs(),
                        Op1::Floor => a.floor(),
                        Op1::Log => a.ln(),
                        Op1::Log10 => a.log10(),
                        Op1::Round => {
                            if a > 0.0 {
                                (a + 0.5).floor()
                            } else {
                                (a - 0.5).ceil()
                            }
                        }
                        Op1::Sin => a.sin(),
                        Op1::Sinh => a.sinh(),
                        Op1::Sqrt => a.sqrt(),
                        Op1::Tan => a.tan(),
                        Op1::Tanh => a.tanh(),
                        Op1::Log1p => a.ln_1p(),
                        Op1::Acosh => a.acosh(),
                        Op1::Asinh => a.asinh(),
                        Op1::Atanh => a.atanh(),
                    });
                }
                Step::Apply(Element::Binary(op)) => {
                    let b = stack.pop().unwrap_or(f64::NAN);
                    let a = stack.pop().unwrap_or(f64::NAN);
                    stack.push(match op {
                        Op2::Pow => a.powf(b),
                        Op2::Mul => a * b,
                        Op2::Div => a / b,
                        Op2::Mod => a % b,
                        Op2::Add => a + b,
                        Op2::Sub => a - b,
                        Op2::And => truth(eq(a, 1.0, tol) && eq(b, 1.0, tol)),
                        Op2::Or => truth(eq(a, 1.0, tol) || eq(b, 1.0, tol)),
                        Op2::Gt => truth(gt(a, b, tol)),
                        Op2::Ge => truth(!lt(a, b, tol)),
                        Op2::Eq => truth(eq(a, b, tol)),
                        Op2::Neq => truth(!eq(a, b, tol)),
                        Op2::Le => truth(!gt(a, b, tol)),
                        Op2::Lt => truth(lt(a, b, tol)),
                        Op2::Min => a.min(b),
                        Op2::Max => a.max(b),
                        Op2::Atan2 => a.atan2(b),
                    });
                }
            }
        }
        stack.pop().unwrap_or(f64::NAN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::{Term, Variable};

    fn sys() -> FuzzySystem {
        let mut s = FuzzySystem::mamdani("f");
        s.inputs.push(Variable {
            name: "u".into(),
            range: (0.0, 1.0),
            terms: vec![Term {
                name: "t".into(),
                mf: super::super::Mf::Triangle {
                    a: 0.0,
                    b: 0.5,
                    c: 1.0,
                },
            }],
        });
        s
    }

    fn eval(f: &str, u: f64, x: f64) -> f64 {
        let formula = Formula::compile(f, &sys()).unwrap();
        formula.eval(1e-6, &mut Vec::new(), |o| match o {
            Operand::Value(v) => v,
            Operand::Input(_) => u,
            Operand::X => x,
            Operand::Output(_) => f64::NAN,
        })
    }

    #[test]
    fn precedence_and_associativity_are_fuzzylites() {
        assert_eq!(eval("1+2*3", 0.0, 0.0), 7.0);
        assert_eq!(eval("2^3^2", 0.0, 0.0), 512.0);
        assert_eq!(eval("8-4-2", 0.0, 0.0), 2.0);
        assert_eq!(eval("~2^2", 0.0, 0.0), 4.0);
        assert_eq!(eval("max(u, x) * 2", 0.25, 0.5), 1.0);
        assert_eq!(eval("sin(u)/u", 0.5, 0.0), 0.5f64.sin() / 0.5);
        assert_eq!(eval("gt(u, 0.5) or eq(x, 1)", 0.0, 1.0), 1.0);
        assert_eq!(eval("fmod(7, 4) + 7 % 4", 0.0, 0.0), 6.0);
        assert_eq!(eval("round(~2.5)", 0.0, 0.0), -3.0);
    }

    #[test]
    fn what_fuzzylite_refuses_is_refused() {
        for bad in [
            "", "-1", "1 +", "(1", "1)", "sin()", "y + 1", "1e-3", "foo(1)",
        ] {
            assert!(Formula::compile(bad, &sys()).is_err(), "{bad}");
        }
    }
}
