//! The evaluator of fuzzylite 6's whole language (Juan Rada-Vilela, fuzzylite), step by step as
//! fuzzylite evaluates an engine: input values (clamped under `lock-range`), each enabled rule
//! block's activation method over its rules (a rule's degree is its weight times its antecedent,
//! hedges included; a rule fires with a positive degree, its conclusions' hedges modifying the
//! degree), then each enabled output: no rule fired gives the previous value under
//! `lock-previous` (when there is one) or the default, else the defuzzifier's value (NaN
//! included), clamped under `lock-range`. Used for the systems the engine's fast paths cannot
//! take; it computes what they compute for the others.

use super::engine::{sample_points, sampled};
use super::function::{Formula, Operand};
use super::lang::{Activation, Expr, Hedge, Language, VarRef, WeightedType};
use super::{Defuzzifier, FuzzyError, FuzzySystem, Mf, OutputMethod, SNorm, TNorm, gt, lt};

/// An activated term: term index, degree, implication.
type Activated = (usize, f64, TNorm);

#[derive(Clone, Debug)]
struct OutputState {
    method: OutputMethod,
    /// The sample points of a sampled defuzzifier (empty otherwise).
    xs: Vec<f64>,
    /// Each term's membership on `xs` (empty for a function, evaluated each time).
    mu: Vec<Vec<f64>>,
    formulas: Vec<Option<Formula>>,
}

/// The compiled general evaluator.
#[derive(Clone, Debug)]
pub(super) struct General {
    lang: Language,
    offsets: Vec<usize>,
    formulas_in: Vec<Option<Formula>>,
    outputs: Vec<OutputState>,
    blocks: Vec<(std::ops::Range<usize>, TNorm, SNorm, TNorm)>,
    // state
    values: Vec<f64>,
    previous: Vec<f64>,
    // scratch
    x: Vec<f64>,
    mu: Vec<f64>,
    activated: Vec<Vec<Activated>>,
    degree: Vec<f64>,
    heap: Vec<usize>,
    agg: Vec<f64>,
    stack: Vec<f64>,
}

/// The C++ standard library's binary heap (`std::priority_queue`), step by step, so that rules
/// of equal degree come out in fuzzylite's order. `less(a, b)`: `a` comes out after `b`.
fn heap_push(heap: &mut Vec<usize>, v: usize, less: &dyn Fn(usize, usize) -> bool) {
    heap.push(v);
    let mut hole = heap.len() - 1;
    while hole > 0 {
        let parent = (hole - 1) / 2;
        if !less(heap[parent], v) {
            break;
        }
        heap[hole] = heap[parent];
        hole = parent;
    }
    heap[hole] = v;
}

fn heap_pop(heap: &mut Vec<usize>, less: &dyn Fn(usize, usize) -> bool) {
    let n = heap.len();
    if n > 1 {
        let value = heap[n - 1];
        heap[n - 1] = heap[0];
        let len = n - 1;
        let mut hole = 0;
        let mut child = 0;
        while child < (len.saturating_sub(1)) / 2 {
            child = 2 * (child + 1);
            if less(heap[child], heap[child - 1]) {
                child -= 1;
            }
            heap[hole] = heap[child];
            hole = child;
        }
        if len.is_multiple_of(2) && len >= 2 && child == (len - 2) / 2 {
            child = 2 * (child + 1);
            heap[hole] = heap[child - 1];
            hole = child - 1;
        }
        // Push `value` up from the hole.
        while hole > 0 {
            let parent = (hole - 1) / 2;
            if !less(heap[parent], value) {
                break;
            }
            heap[hole] = heap[parent];
            hole = parent;
        }
        heap[hole] = value;
    }
    heap.pop();
}

fn bound(x: f64, (lo, hi): (f64, f64)) -> f64 {
    if x > hi {
        hi
    } else if x < lo {
        lo
    } else {
        x
    }
}

impl General {
    /// Whether `sys` needs the general evaluator: it has a language, a function term, or a
    /// weighted output with a term that is not a constant, a linear function or a singleton.
    pub(super) fn needed(sys: &FuzzySystem) -> bool {
        let function = sys
            .inputs
            .iter()
            .chain(sys.outputs.iter().map(|o| &o.var))
            .flat_map(|v| &v.terms)
            .any(|t| matches!(t.mf.unscaled().0, Mf::Function { .. }));
        let tsukamoto = (0..sys.outputs.len()).any(|o| {
            sys.output_method(o).defuzzifier.is_weighted()
                && sys.outputs[o].var.terms.iter().any(|t| {
                    !matches!(
                        t.mf,
                        Mf::Constant { .. } | Mf::Linear { .. } | Mf::Singleton { .. }
                    )
                })
        });
        sys.language.is_some() || function || tsukamoto
    }

    pub(super) fn new(sys: &FuzzySystem) -> Result<Self, FuzzyError> {
        let lang = sys
            .language
            .as_deref()
            .cloned()
            .unwrap_or_else(|| Language::of(sys));
        let compile = |mf: &Mf| -> Result<Option<Formula>, FuzzyError> {
            match mf.unscaled().0 {
                Mf::Function { formula } => Formula::compile(formula, sys)
                    .map(Some)
                    .map_err(FuzzyError::Invalid),
                _ => Ok(None),
            }
        };
        let mut offsets = Vec::new();
        let mut formulas_in = Vec::new();
        for v in &sys.inputs {
            offsets.push(formulas_in.len());
            for t in &v.terms {
                formulas_in.push(compile(&t.mf)?);
            }
        }
        let tol = sys.tolerance;
        let mut outputs = Vec::new();
        let mut max_res = 0;
        for (o, out) in sys.outputs.iter().enumerate() {
            let method = sys.output_method(o);
            if method.defuzzifier == Defuzzifier::ExactCentroid {
                return Err(FuzzyError::Invalid(format!(
                    "output `{}`: the exact centroid is not available with function terms, Tsukamoto terms or fuzzylite's language settings",
                    out.var.name
                )));
            }
            let formulas = out
                .var
                .terms
                .iter()
                .map(|t| compile(&t.mf))
                .collect::<Result<Vec<_>, _>>()?;
            let (xs, mu) = match method.defuzzifier.sampling() {
                Some((res, grid)) => {
                    max_res = max_res.max(res);
                    let xs = sample_points(out.var.range, res, grid);
                    let mu = out
                        .var
                        .terms
                        .iter()
                        .zip(&formulas)
                        .map(|(t, f)| match f {
                            Some(_) => Vec::new(),
                            None => xs.iter().map(|&x| fl_membership(&t.mf, x, tol)).collect(),
                        })
                        .collect();
                    (xs, mu)
                }
                None => (Vec::new(), Vec::new()),
            };
            outputs.push(OutputState {
                method,
                xs,
                mu,
                formulas,
            });
        }
        let first_end = sys.blocks.first().map_or(sys.rules.len(), |b| b.start);
        let mut blocks = vec![(0..first_end, sys.and, sys.or, sys.implication)];
        for (k, b) in sys.blocks.iter().enumerate() {
            let end = sys.blocks.get(k + 1).map_or(sys.rules.len(), |n| n.start);
            blocks.push((b.start..end, b.and, b.or, b.implication));
        }
        let n_in: usize = sys.inputs.iter().map(|v| v.terms.len()).sum();
        Ok(Self {
            lang,
            offsets,
            formulas_in,
            outputs,
            blocks,
            values: vec![f64::NAN; sys.outputs.len()],
            previous: vec![f64::NAN; sys.outputs.len()],
            x: vec![0.0; sys.inputs.len()],
            mu: vec![0.0; n_in],
            activated: vec![Vec::new(); sys.outputs.len()],
            degree: vec![0.0; sys.rules.len()],
            heap: Vec::with_capacity(sys.rules.len()),
            agg: vec![0.0; max_res],
            stack: Vec::new(),
        })
    }

    pub(super) fn reset(&mut self) {
        self.values.iter_mut().for_each(|v| *v = f64::NAN);
        self.previous.iter_mut().for_each(|v| *v = f64::NAN);
    }

    /// The value of a formula operand.
    fn operand(x: &[f64], values: &[f64], at: f64, o: Operand) -> f64 {
        match o {
            Operand::Value(v) => v,
            Operand::Input(i) => x[i],
            Operand::Output(k) => values[k],
            Operand::X => at,
        }
    }

    /// The degree of an antecedent.
    fn antecedent(&self, sys: &FuzzySystem, e: &Expr, and: TNorm, or: SNorm) -> f64 {
        let tol = sys.tolerance;
        match e {
            Expr::Is { var, hedges, term } => {
                let enabled = match *var {
                    VarRef::Input(i) => self.lang.inputs[i].enabled,
                    VarRef::Output(o) => self.lang.outputs[o].enabled,
                };
                if !enabled {
                    return 0.0;
                }
                let (mut d, rest) = match (hedges.split_last(), term) {
                    (Some((Hedge::Any, rest)), _) => (1.0, rest),
                    (_, Some(t)) => {
                        let d = match *var {
                            VarRef::Input(i) => self.mu[self.offsets[i] + t],
                            VarRef::Output(o) => {
                                let agg = sys.output_method(o).aggregation;
                                self.activated[o]
                                    .iter()
                                    .filter(|a| a.0 == *t)
                                    .fold(0.0, |acc, a| agg.apply_tol(acc, a.1, tol))
                            }
                        };
                        (d, hedges.as_slice())
                    }
                    (_, None) => (f64::NAN, hedges.as_slice()),
                };
                for h in rest.iter().rev() {
                    d = h.apply(d, tol);
                }
                d
            }
            Expr::And(a, b) => and.apply_tol(
                self.antecedent(sys, a, and, or),
                self.antecedent(sys, b, and, or),
                tol,
            ),
            Expr::Or(a, b) => or.apply_tol(
                self.antecedent(sys, a, and, or),
                self.antecedent(sys, b, and, or),
                tol,
            ),
        }
    }

    /// Fires rule `r` with degree `d` (when positive): its conclusions' hedges modify the
    /// degree in turn (as fuzzylite, the modified degree carries over to the next conclusion).
    fn trigger(
        &mut self,
        sys: &FuzzySystem,
        r: usize,
        d: f64,
        imp: TNorm,
        strength: &mut [f64],
    ) -> bool {
        let tol = sys.tolerance;
        if !gt(d, sys.min_firing, tol) {
            return false;
        }
        let mut w = d;
        for c in &self.lang.rules[r].consequent {
            if !self.lang.outputs[c.output].enabled {
                continue;
            }
            for h in c.hedges.iter().rev() {
                w = h.apply(w, tol);
            }
            self.activated[c.output].push((c.term, w, imp));
        }
        strength[r] = d;
        true
    }

    /// Evaluates; returns the number of rules that fired.
    pub(super) fn eval(
        &mut self,
        sys: &FuzzySystem,
        inputs: &[f64],
        outputs: &mut [f64],
        strength: &mut [f64],
    ) -> usize {
        let tol = sys.tolerance;
        let mut stack = std::mem::take(&mut self.stack);
        for (i, v) in sys.inputs.iter().enumerate() {
            self.x[i] = if self.lang.inputs[i].lock_range {
                bound(inputs[i], v.range)
            } else {
                inputs[i]
            };
        }
        for (i, v) in sys.inputs.iter().enumerate() {
            let x = self.x[i];
            for (k, t) in v.terms.iter().enumerate() {
                let at = self.offsets[i] + k;
                self.mu[at] = match &self.formulas_in[at] {
                    Some(f) => f.eval(tol, &mut stack, |o| {
                        Self::operand(&self.x, &self.values, x, o)
                    }),
                    None => fl_membership(&t.mf, x, tol),
                };
            }
        }
        self.activated.iter_mut().for_each(Vec::clear);
        strength.iter_mut().for_each(|s| *s = 0.0);
        let mut fired = 0;
        for k in 0..self.blocks.len() {
            if !self.lang.blocks[k].enabled {
                continue;
            }
            let (range, and, or, imp) = self.blocks[k].clone();
            let degree = |g: &Self, r: usize| {
                sys.rules[r].weight * g.antecedent(sys, &g.lang.rules[r].antecedent, and, or)
            };
            match self.lang.blocks[k].activation {
                Activation::General => {
                    for r in range {
                        let d = degree(self, r);
                        fired += self.trigger(sys, r, d, imp, strength) as usize;
                    }
                }
                Activation::First { rules, threshold } | Activation::Last { rules, threshold } => {
                    let last = matches!(self.lang.blocks[k].activation, Activation::Last { .. });
                    let mut count = 0;
                    for j in 0..range.len() {
                        let r = if last {
                            range.end - 1 - j
                        } else {
                            range.start + j
                        };
                        let d = degree(self, r);
                        if count < rules && gt(d, 0.0, tol) && !lt(d, threshold, tol) {
                            fired += self.trigger(sys, r, d, imp, strength) as usize;
                            count += 1;
                        }
                    }
                }
                Activation::Highest { rules } | Activation::Lowest { rules } => {
                    let highest =
                        matches!(self.lang.blocks[k].activation, Activation::Highest { .. });
                    for r in range.clone() {
                        self.degree[r] = degree(self, r);
                    }
                    let deg = std::mem::take(&mut self.degree);
                    let less = |a: usize, b: usize| {
                        if highest {
                            deg[a] < deg[b]
                        } else {
                            deg[a] > deg[b]
                        }
                    };
                    let mut heap = std::mem::take(&mut self.heap);
                    heap.clear();
                    for r in range {
                        if gt(deg[r], 0.0, tol) {
                            heap_push(&mut heap, r, &less);
                        }
                    }
                    let mut count = 0;
                    while let Some(&r) = heap.first() {
                        if count >= rules {
                            break;
                        }
                        count += 1;
                        fired += self.trigger(sys, r, deg[r], imp, strength) as usize;
                        heap_pop(&mut heap, &less);
                    }
                    self.heap = heap;
                    self.degree = deg;
                }
                Activation::Proportional => {
                    let mut sum = 0.0;
                    for r in range.clone() {
                        let d = degree(self, r);
                        self.degree[r] = d;
                        sum += d;
                    }
                    for r in range {
                        let d = self.degree[r] / sum;
                        fired += self.trigger(sys, r, d, imp, strength) as usize;
                    }
                }
                Activation::Threshold { comparison, value } => {
                    for r in range {
                        let d = degree(self, r);
                        if comparison.holds(d, value, tol) {
                            fired += self.trigger(sys, r, d, imp, strength) as usize;
                        }
                    }
                }
            }
        }
        for o in 0..sys.outputs.len() {
            let options = self.lang.outputs[o];
            if !options.enabled {
                outputs[o] = self.values[o];
                continue;
            }
            if self.values[o].is_finite() {
                self.previous[o] = self.values[o];
            }
            let result = if self.activated[o].is_empty() {
                if options.lock_previous && !self.previous[o].is_nan() {
                    self.previous[o]
                } else {
                    sys.outputs[o].default
                }
            } else {
                self.defuzzify(sys, o, &mut stack)
            };
            let value = if options.lock_range {
                bound(result, sys.outputs[o].var.range)
            } else {
                result
            };
            self.values[o] = value;
            outputs[o] = value;
        }
        self.stack = stack;
        fired
    }

    /// The membership of output `o`'s term `t` at `x` (sample `i` of its grid when `Some`).
    fn output_membership(
        &self,
        sys: &FuzzySystem,
        o: usize,
        t: usize,
        x: f64,
        i: Option<usize>,
        stack: &mut Vec<f64>,
    ) -> f64 {
        let state = &self.outputs[o];
        match (&state.formulas[t], i) {
            (Some(f), _) => f.eval(sys.tolerance, stack, |op| {
                Self::operand(&self.x, &self.values, x, op)
            }),
            (None, Some(i)) => state.mu[t][i],
            (None, None) => {
                let mf = &sys.outputs[o].var.terms[t].mf;
                match mf.unscaled().0 {
                    // fuzzylite's constant and linear terms ignore their height; a singleton
                    // (animat's) gives its position, as in the fast path.
                    Mf::Linear { .. } | Mf::Constant { .. } | Mf::Singleton { .. } => {
                        mf.unscaled().0.consequent(&self.x).unwrap_or(f64::NAN)
                    }
                    _ => fl_membership(mf, x, sys.tolerance),
                }
            }
        }
    }

    fn defuzzify(&mut self, sys: &FuzzySystem, o: usize, stack: &mut Vec<f64>) -> f64 {
        let tol = sys.tolerance;
        let method = self.outputs[o].method;
        let range = sys.outputs[o].var.range;
        if method.defuzzifier.is_weighted() {
            let ty = self.lang.weighted[o];
            let (mut sum, mut weights) = (0.0, 0.0);
            for k in 0..self.activated[o].len() {
                let (t, w, _) = self.activated[o][k];
                let mf = &sys.outputs[o].var.terms[t].mf;
                let z = if ty == WeightedType::TakagiSugeno {
                    self.output_membership(sys, o, t, w, None, stack)
                } else {
                    let mut eval =
                        |_: &Mf, at: f64| self.output_membership(sys, o, t, at, None, stack);
                    mf.tsukamoto_with(w, range.0, range.1, tol, 1.0, &mut eval)
                };
                sum += w * z;
                weights += w;
            }
            return if method.defuzzifier == Defuzzifier::WeightedAverage {
                sum / weights
            } else {
                sum
            };
        }
        let res = self.outputs[o].xs.len();
        let aggregation = method.aggregation;
        let mut agg = std::mem::take(&mut self.agg);
        for (i, a) in agg[..res].iter_mut().enumerate() {
            let x = self.outputs[o].xs[i];
            let mut mu = 0.0;
            for &(t, d, imp) in &self.activated[o] {
                let m = self.output_membership(sys, o, t, x, Some(i), stack);
                mu = aggregation.apply_tol(mu, imp.apply_tol(m, d, tol), tol);
            }
            *a = mu;
        }
        let value = sampled(
            method.defuzzifier,
            &agg[..res],
            &self.outputs[o].xs,
            range,
            (0, res),
            tol,
            true,
        );
        self.agg = agg;
        value
    }
}

/// fuzzylite's membership of `x` in a term the engine evaluates directly (constant: its value;
/// a singleton, animat's own, its membership).
fn fl_membership(mf: &Mf, x: f64, tol: f64) -> f64 {
    match mf.unscaled().0 {
        Mf::Constant { value } => *value,
        _ => mf.membership(x, tol),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order a priority queue of `deg` (max-heap) gives, by the C++ library's algorithm.
    fn order(deg: &[f64]) -> Vec<usize> {
        let less = |a: usize, b: usize| deg[a] < deg[b];
        let mut heap = Vec::new();
        for r in 0..deg.len() {
            heap_push(&mut heap, r, &less);
        }
        let mut out = Vec::new();
        while let Some(&r) = heap.first() {
            out.push(r);
            heap_pop(&mut heap, &less);
        }
        out
    }

    #[test]
    fn the_heap_pops_in_order() {
        let deg = [0.3, 0.9, 0.1, 0.5, 0.7, 0.2, 0.8];
        let o = order(&deg);
        let got: Vec<f64> = o.iter().map(|&r| deg[r]).collect();
        assert_eq!(got, vec![0.9, 0.8, 0.7, 0.5, 0.3, 0.2, 0.1]);
        assert_eq!(order(&[0.5; 5]).len(), 5);
    }
}
