//! The compiled evaluator of a [`FuzzySystem`].

use super::general::General;
use super::{
    Connective, Defuzzifier, FuzzyError, FuzzySystem, Grid, Kind, Mf, OutputMethod, SNorm, TNorm,
};

/// A sampled output term: the samples `[lo, hi)` where its membership is non-zero, and those
/// memberships.
#[derive(Clone, Debug)]
struct Sampled {
    lo: usize,
    mu: Vec<f64>,
}

/// Per output: its method, the sample grid and each term sampled on it (empty for the
/// defuzzifiers that do not sample).
#[derive(Clone, Debug)]
struct OutputGrid {
    method: OutputMethod,
    xs: Vec<f64>,
    terms: Vec<Sampled>,
}

/// A compiled [`FuzzySystem`]: evaluates without allocating.
///
/// Input memberships are computed once per input term; a Mamdani output's terms are sampled on
/// the centroid grid once at compile time. With maximum aggregation, rules that share a
/// consequent term and implication are merged first (`max_r min(d_r, mu) = min(max_r d_r, mu)`,
/// exact in floating point), so the aggregate is built from at most one clipped set per term, over each term's
/// support only; the centroid sums then run over the whole grid in order, exactly as fuzzylite
/// sums them.
#[derive(Clone, Debug)]
pub struct Engine {
    sys: FuzzySystem,
    /// Offset of each input's first term in `mu_in`.
    offsets: Vec<usize>,
    /// Rule antecedents flattened: (index into `mu_in`) per clause; `clause_ends[r]` ends rule r.
    clauses: Vec<usize>,
    clause_ends: Vec<usize>,
    /// Per rule: its block's AND, OR and implication.
    operators: Vec<(TNorm, SNorm, TNorm)>,
    grids: Vec<OutputGrid>,
    /// Per output: whether its rules' activated sets can be merged per term before aggregating
    /// (maximum aggregation, minimum or product implications: exact in floating point).
    mergeable: Vec<bool>,
    /// fuzzylite's rules for an output that rules fired for (a positive tolerance): its value
    /// is the defuzzifier's, NaN included; only an output no rule fired for takes its default.
    fuzzylite: bool,
    /// The evaluator of fuzzylite's whole language, for the systems the fast paths cannot take.
    general: Option<Box<General>>,
    // scratch
    mu_in: Vec<f64>,
    strength: Vec<f64>,
    level: Vec<f64>,
    agg: Vec<f64>,
    fired: usize,
}

impl Engine {
    /// Compiles `sys` (checked first).
    pub fn new(sys: FuzzySystem) -> Result<Self, FuzzyError> {
        sys.check()?;
        let mut offsets = Vec::with_capacity(sys.inputs.len());
        let mut n = 0;
        for v in &sys.inputs {
            offsets.push(n);
            n += v.terms.len();
        }
        let mut clauses = Vec::new();
        let mut clause_ends = Vec::new();
        for r in &sys.rules {
            for (i, a) in r.antecedent.iter().enumerate() {
                if let Some(t) = a {
                    clauses.push(offsets[i] + t);
                }
            }
            clause_ends.push(clauses.len());
        }
        let mut grids = Vec::new();
        let mut max_res = 0;
        for (o, out) in sys.outputs.iter().enumerate() {
            let method = sys.output_method(o);
            let (xs, terms) = match method.defuzzifier.sampling() {
                Some((resolution, grid)) => {
                    max_res = max_res.max(resolution);
                    let xs = sample_points(out.var.range, resolution, grid);
                    let terms = out
                        .var
                        .terms
                        .iter()
                        .map(|t| {
                            let all: Vec<f64> = xs
                                .iter()
                                .map(|&x| t.mf.membership(x, sys.tolerance))
                                .collect();
                            let first = all.iter().position(|&m| m != 0.0).unwrap_or(all.len());
                            let last = all.iter().rposition(|&m| m != 0.0).map_or(first, |l| l + 1);
                            Sampled {
                                lo: first,
                                mu: all[first..last].to_vec(),
                            }
                        })
                        .collect();
                    (xs, terms)
                }
                None => (Vec::new(), Vec::new()),
            };
            grids.push(OutputGrid { method, xs, terms });
        }
        let operators: Vec<(TNorm, SNorm, TNorm)> = (0..sys.rules.len())
            .map(|r| sys.rule_operators(r))
            .collect();
        let mergeable = (0..sys.outputs.len())
            .map(|o| {
                sys.output_method(o).aggregation == SNorm::Maximum
                    && sys.rules.iter().zip(&operators).all(|(r, op)| {
                        r.consequent[o].is_none() || matches!(op.2, TNorm::Minimum | TNorm::Product)
                    })
            })
            .collect();
        let general = if General::needed(&sys) {
            Some(Box::new(General::new(&sys)?))
        } else {
            None
        };
        let max_terms = sys
            .outputs
            .iter()
            .map(|o| o.var.terms.len())
            .max()
            .unwrap_or(0);
        Ok(Self {
            mu_in: vec![0.0; n],
            strength: vec![0.0; sys.rules.len()],
            level: vec![0.0; 2 * max_terms],
            agg: vec![0.0; max_res],
            fired: 0,
            offsets,
            clauses,
            clause_ends,
            operators,
            grids,
            mergeable,
            fuzzylite: sys.tolerance > 0.0,
            general,
            sys,
        })
    }

    /// The system this engine evaluates.
    pub fn system(&self) -> &FuzzySystem {
        &self.sys
    }

    /// Firing strength of each rule in the last evaluation (0 for rules that did not fire).
    pub fn strengths(&self) -> &[f64] {
        &self.strength
    }

    /// Number of rules that fired in the last evaluation.
    pub fn fired(&self) -> usize {
        self.fired
    }

    /// Evaluates the system on `inputs`, writing one value per output into `outputs`.
    ///
    /// An output for which no rule fires takes its default value (NaN for `default: nan`; its
    /// previous value under `lock-previous`). With plain comparisons (tolerance 0) an output
    /// whose defuzzifier gives no number (an aggregate of 0) takes its default too; with
    /// fuzzylite's tolerance it is what fuzzylite gives (NaN for a centroid of nothing, the
    /// middle of the range for the mean of maximum of nothing). The engine keeps the values of
    /// the last evaluation (for `lock-previous`); [`Engine::reset`] forgets them.
    pub fn eval(&mut self, inputs: &[f64], outputs: &mut [f64]) -> Result<(), FuzzyError> {
        let sys = &self.sys;
        if inputs.len() != sys.inputs.len() {
            return Err(FuzzyError::Arity {
                given: inputs.len(),
                expected: sys.inputs.len(),
            });
        }
        if outputs.len() != sys.outputs.len() {
            return Err(FuzzyError::Arity {
                given: outputs.len(),
                expected: sys.outputs.len(),
            });
        }
        let tol = sys.tolerance;
        if let Some(g) = self.general.as_mut() {
            if let Some(v) = sys.inputs.iter().zip(inputs).find(|(_, x)| !x.is_finite()) {
                return Err(FuzzyError::Input {
                    name: v.0.name.clone(),
                    value: *v.1,
                });
            }
            let fired = g.eval(sys, inputs, outputs, &mut self.strength);
            self.fired = fired;
            return Ok(());
        }
        for (i, (v, &x)) in sys.inputs.iter().zip(inputs).enumerate() {
            if !x.is_finite() {
                return Err(FuzzyError::Input {
                    name: v.name.clone(),
                    value: x,
                });
            }
            let o = self.offsets[i];
            for (k, t) in v.terms.iter().enumerate() {
                self.mu_in[o + k] = t.mf.membership(x, tol);
            }
        }
        // Firing strengths (the slices taken once: the loop writes `strength`).
        let threshold = sys.min_firing;
        let mut start = 0;
        let mut fired = 0;
        let (mu, clauses, clause_ends, operators) = (
            &self.mu_in[..],
            &self.clauses[..],
            &self.clause_ends[..],
            &self.operators[..],
        );
        let strength = &mut self.strength[..];
        for (r, rule) in sys.rules.iter().enumerate() {
            let end = clause_ends[r];
            let cl = &clauses[start..end];
            start = end;
            let (and, or, _) = operators[r];
            let d = match rule.connective {
                Connective::And => match and {
                    TNorm::Product => cl.iter().fold(1.0, |acc, &k| acc * mu[k]),
                    TNorm::Minimum => cl.iter().fold(1.0, |acc: f64, &k| acc.min(mu[k])),
                    t => fold_from_first(cl, mu, |a, b| t.apply_tol(a, b, tol)),
                },
                Connective::Or => match or {
                    SNorm::Maximum => cl.iter().fold(0.0, |acc: f64, &k| acc.max(mu[k])),
                    SNorm::ProbabilisticSum => {
                        cl.iter().fold(0.0, |acc, &k| acc + mu[k] - acc * mu[k])
                    }
                    s => fold_from_first(cl, mu, |a, b| s.apply_tol(a, b, tol)),
                },
            };
            // A rule with no clause (all don't care) always fires fully.
            let d = rule.weight * if cl.is_empty() { 1.0 } else { d };
            // fuzzylite: the rule fires when isGt(d, 0), i.e. d > 0 beyond the tolerance.
            let fires = d > threshold && !(tol > 0.0 && (d - threshold).abs() < tol);
            strength[r] = if fires { d } else { 0.0 };
            fired += fires as usize;
        }
        self.fired = fired;
        for o in 0..sys.outputs.len() {
            outputs[o] = self.defuzzify(o, inputs);
        }
        Ok(())
    }

    /// Evaluates a single-output system and returns its value.
    pub fn eval1(&mut self, inputs: &[f64]) -> Result<f64, FuzzyError> {
        let mut out = [0.0];
        self.eval(inputs, &mut out)?;
        Ok(out[0])
    }

    fn defuzzify(&mut self, o: usize, inputs: &[f64]) -> f64 {
        let defuzzifier = self.grids[o].method.defuzzifier;
        let value = match defuzzifier {
            Defuzzifier::WeightedAverage | Defuzzifier::WeightedSum => {
                let sys = &self.sys;
                let out = &sys.outputs[o];
                let (mut num, mut den) = (0.0, 0.0);
                for (r, rule) in sys.rules.iter().enumerate() {
                    let w = self.strength[r];
                    if let (true, Some(t)) = (w > 0.0, rule.consequent[o]) {
                        let z = out.var.terms[t].mf.consequent(inputs).unwrap_or(0.0);
                        num += w * z;
                        den += w;
                    }
                }
                if den <= 0.0 {
                    return self.sys.outputs[o].default;
                } else if defuzzifier == Defuzzifier::WeightedAverage {
                    num / den
                } else {
                    num
                }
            }
            Defuzzifier::ExactCentroid => self.exact_centroid(o),
            _ => match self.aggregate(o) {
                None => return self.sys.outputs[o].default,
                Some((lo, hi)) if matches!(defuzzifier, Defuzzifier::Centroid { .. }) => {
                    // The common case, here (the same sums as `sampled`): over the samples
                    // where the aggregate may be nonzero.
                    let (mut num, mut den) = (0.0, 0.0);
                    if lo < hi {
                        let xs = &self.grids[o].xs[lo..hi];
                        for (y, x) in self.agg[lo..hi].iter().zip(xs) {
                            num += y * x;
                            den += y;
                        }
                    }
                    if den > 0.0 || self.fuzzylite {
                        num / den
                    } else {
                        f64::NAN
                    }
                }
                Some((lo, hi)) => {
                    let grid = &self.grids[o];
                    let res = grid.xs.len();
                    // fuzzylite's maxima and bisector have a value for an aggregate of 0, so
                    // they look at the whole grid (the centroid took the arm above).
                    let whole = self.fuzzylite;
                    let (lo, hi) = if whole { (0, res) } else { (lo, hi) };
                    sampled(
                        grid.method.defuzzifier,
                        &self.agg[..res],
                        &grid.xs,
                        self.sys.outputs[o].var.range,
                        (lo, hi),
                        self.sys.tolerance,
                        self.fuzzylite,
                    )
                }
            },
        };
        if value.is_finite() || self.fuzzylite {
            value
        } else {
            self.sys.outputs[o].default
        }
    }

    /// Forgets the values of the previous evaluation (what `lock-previous` keeps and a
    /// function term reads of an output): the next evaluation starts as the first.
    pub fn reset(&mut self) {
        if let Some(g) = self.general.as_mut() {
            g.reset();
        }
    }

    /// Builds output `o`'s aggregate on its grid into `agg[..resolution]`; returns the samples
    /// `[lo, hi)` outside which it is 0, or `None` when no rule fired for `o`.
    fn aggregate(&mut self, o: usize) -> Option<(usize, usize)> {
        let sys = &self.sys;
        let grid = &self.grids[o];
        let aggregation = grid.method.aggregation;
        let res = grid.xs.len();
        let agg = &mut self.agg[..res];
        agg.iter_mut().for_each(|a| *a = 0.0);
        let (mut lo, mut hi) = (res, 0);
        let tol = sys.tolerance;
        let mut clip = |sampled: &Sampled, d: f64, imp: TNorm, agg: &mut [f64]| {
            let s = sampled.lo;
            let e = s + sampled.mu.len();
            lo = lo.min(s);
            hi = hi.max(e);
            let a = &mut agg[s..e];
            match (imp, aggregation) {
                (TNorm::Minimum, SNorm::Maximum) => {
                    for (y, &m) in a.iter_mut().zip(&sampled.mu) {
                        *y = y.max(m.min(d));
                    }
                }
                (imp, ag) => {
                    for (y, &m) in a.iter_mut().zip(&sampled.mu) {
                        *y = ag.apply_tol(*y, imp.apply_tol(m, d, tol), tol);
                    }
                }
            }
        };
        let mut any = false;
        if self.mergeable[o] {
            // Levels per term: minimum implication first, product after.
            let nt = sys.outputs[o].var.terms.len();
            let level = &mut self.level[..2 * nt];
            level.iter_mut().for_each(|l| *l = 0.0);
            for (r, rule) in sys.rules.iter().enumerate() {
                let d = self.strength[r];
                if let (true, Some(t)) = (d > 0.0, rule.consequent[o]) {
                    let k = match self.operators[r].2 {
                        TNorm::Minimum => t,
                        _ => nt + t,
                    };
                    level[k] = level[k].max(d);
                    any = true;
                }
            }
            for (k, &d) in level.iter().enumerate() {
                if d > 0.0 {
                    let (t, imp) = if k < nt {
                        (k, TNorm::Minimum)
                    } else {
                        (k - nt, TNorm::Product)
                    };
                    clip(&grid.terms[t], d, imp, agg);
                }
            }
        } else {
            for (r, rule) in sys.rules.iter().enumerate() {
                let d = self.strength[r];
                if let (true, Some(t)) = (d > 0.0, rule.consequent[o]) {
                    clip(&grid.terms[t], d, self.operators[r].2, agg);
                    any = true;
                }
            }
        }
        any.then_some((lo, hi))
    }

    /// The exact centroid of a piecewise-linear aggregate: every breakpoint of the clipped or
    /// scaled sets and every crossing between two of their pieces is collected, the aggregate
    /// is linear between consecutive breakpoints, and both integrals are taken exactly there.
    fn exact_centroid(&self, o: usize) -> f64 {
        let sys = &self.sys;
        let out = &sys.outputs[o];
        let (rlo, rhi) = out.var.range;
        let tol = sys.tolerance;
        let aggregation = self.grids[o].method.aggregation;
        // Activated sets: (term, degree, implication).
        let mut sets: Vec<(&Mf, f64, TNorm)> = Vec::new();
        for (r, rule) in sys.rules.iter().enumerate() {
            let d = self.strength[r];
            if let (true, Some(t)) = (d > 0.0, rule.consequent[o]) {
                sets.push((&out.var.terms[t].mf, d, self.operators[r].2));
            }
        }
        if sets.is_empty() {
            return f64::NAN;
        }
        let mut xs = vec![rlo, rhi];
        // Linear pieces (x0, x1, slope, intercept) of every activated set, for crossings.
        let mut pieces: Vec<(f64, f64, f64, f64)> = Vec::new();
        for &(mf, d, imp) in &sets {
            let knots: Vec<(f64, f64)> = match *mf {
                Mf::Triangle { a, b, c } => vec![(a, 0.0), (b, 1.0), (c, 0.0)],
                Mf::Trapezoid { a, b, c, d } => vec![(a, 0.0), (b, 1.0), (c, 1.0), (d, 0.0)],
                _ => return f64::NAN,
            };
            for w in knots.windows(2) {
                let ((x0, y0), (x1, y1)) = (w[0], w[1]);
                let (x0, x1) = (x0.max(rlo), x1.min(rhi));
                if x1 <= x0 {
                    continue;
                }
                xs.push(x0);
                xs.push(x1);
                let slope = (y1 - y0) / (w[1].0 - w[0].0);
                let at = |x: f64| y0 + slope * (x - w[0].0);
                // Where a clipped edge meets its clip level.
                if imp == TNorm::Minimum && slope != 0.0 {
                    let xc = w[0].0 + (d - y0) / slope;
                    if xc > x0 && xc < x1 {
                        xs.push(xc);
                    }
                }
                let (m, q) = (slope, at(0.0));
                match imp {
                    TNorm::Product => pieces.push((x0, x1, m * d, q * d)),
                    // Refused by `FuzzySystem::check`: the aggregate is not piecewise linear.
                    TNorm::BoundedDifference
                    | TNorm::DrasticProduct
                    | TNorm::EinsteinProduct
                    | TNorm::HamacherProduct
                    | TNorm::NilpotentMinimum => return f64::NAN,
                    TNorm::Minimum => {
                        pieces.push((x0, x1, m, q));
                        pieces.push((x0, x1, 0.0, d));
                    }
                }
            }
        }
        for i in 0..pieces.len() {
            for j in i + 1..pieces.len() {
                let (a0, a1, ma, qa) = pieces[i];
                let (b0, b1, mb, qb) = pieces[j];
                if ma != mb {
                    let x = (qb - qa) / (ma - mb);
                    if x > a0.max(b0) && x < a1.min(b1) {
                        xs.push(x);
                    }
                }
            }
        }
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        let agg = |x: f64| {
            sets.iter().fold(0.0, |acc, &(mf, d, imp)| {
                aggregation.apply(acc, imp.apply(mf.membership(x, tol), d))
            })
        };
        let (mut area, mut moment) = (0.0, 0.0);
        for w in xs.windows(2) {
            let (x0, x1) = (w[0], w[1]);
            let h = x1 - x0;
            if h <= 0.0 {
                continue;
            }
            // The aggregate is linear inside the segment: take the line through two interior
            // points, so a jump at a knot (a vertical shoulder) does not leak in.
            let (yp, yq) = (agg(x0 + 0.25 * h), agg(x0 + 0.75 * h));
            let slope = (yq - yp) / (0.5 * h);
            let (y0, y1) = (yp - 0.25 * h * slope, yq + 0.25 * h * slope);
            area += 0.5 * h * (y0 + y1);
            moment += h * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1)) / 6.0;
        }
        if area > 0.0 { moment / area } else { f64::NAN }
    }

    /// The kind of system.
    pub fn kind(&self) -> Kind {
        self.sys.kind
    }
}

/// `f(f(mu[c0], mu[c1]), mu[c2])...` over the clauses `cl` (1 for none): how fuzzylite reads
/// `a and b and c`, for the norms that do not leave a 1 (or a 0) alone exactly.
#[inline(never)]
fn fold_from_first(cl: &[usize], mu: &[f64], f: impl Fn(f64, f64) -> f64) -> f64 {
    match cl.split_first() {
        Some((&first, rest)) => rest.iter().fold(mu[first], |acc, &k| f(acc, mu[k])),
        None => 1.0,
    }
}

/// The `resolution` sample points of `range` on `grid`.
pub(super) fn sample_points((lo, hi): (f64, f64), resolution: usize, grid: Grid) -> Vec<f64> {
    match grid {
        Grid::Midpoint => {
            let dx = (hi - lo) / resolution as f64;
            (0..resolution)
                .map(|i| lo + (i as f64 + 0.5) * dx)
                .collect()
        }
        Grid::Endpoints => {
            let dx = (hi - lo) / (resolution - 1) as f64;
            (0..resolution).map(|i| lo + i as f64 * dx).collect()
        }
    }
}

/// Defuzzifies a sampled aggregate `agg` (on the points `xs` of `range`, zero outside samples
/// `[lo, hi)`) by `defuzzifier`. On the midpoint grid: fuzzylite 6's algorithms; with
/// `fuzzylite` they also give fuzzylite's value for an aggregate of zero (else NaN, for the
/// default). On the endpoint grid: MATLAB's `defuzz`.
pub(super) fn sampled(
    defuzzifier: Defuzzifier,
    agg: &[f64],
    xs: &[f64],
    (rlo, rhi): (f64, f64),
    (lo, hi): (usize, usize),
    tol: f64,
    fuzzylite: bool,
) -> f64 {
    let Some((res, kind)) = defuzzifier.sampling() else {
        return f64::NAN;
    };
    let agg = &agg[..res];
    if lo >= hi {
        return f64::NAN;
    }
    let fl_gt = |a: f64, b: f64| a > b && !(a == b || (a - b).abs() < tol);
    let fl_eq = |a: f64, b: f64| a == b || (a - b).abs() < tol;
    let some = |found: bool, x: f64| if found || fuzzylite { x } else { f64::NAN };
    match (defuzzifier, kind) {
        (Defuzzifier::Centroid { .. }, _) => {
            let (mut num, mut den) = (0.0, 0.0);
            for (y, x) in agg[lo..hi].iter().zip(&xs[lo..hi]) {
                num += y * x;
                den += y;
            }
            if den > 0.0 || fuzzylite {
                num / den
            } else {
                f64::NAN
            }
        }
        (Defuzzifier::Bisector { .. }, Grid::Midpoint) => {
            // fuzzylite 6 `Bisector::defuzzify`.
            let dx = (rhi - rlo) / res as f64;
            let (mut left, mut right) = (0usize, 0usize);
            let (mut left_area, mut right_area) = (0.0f64, 0.0f64);
            let (mut x_left, mut x_right) = (rlo, rhi);
            for _ in 0..res {
                let le = left_area <= right_area || (left_area - right_area).abs() < tol;
                if le {
                    x_left = rlo + (left as f64 + 0.5) * dx;
                    left_area += agg[left];
                    left += 1;
                } else {
                    x_right = rhi - (right as f64 + 0.5) * dx;
                    right_area += agg[res - 1 - right];
                    right += 1;
                }
            }
            (left_area * x_right + right_area * x_left) / (left_area + right_area)
        }
        (Defuzzifier::Bisector { .. }, Grid::Endpoints) => {
            // MATLAB `defuzz(x, mf, 'bisector')`.
            let total: f64 = agg.iter().sum();
            if total <= 0.0 {
                return f64::NAN;
            }
            let mut run = 0.0;
            for (k, y) in agg.iter().enumerate() {
                run += y;
                if run >= total / 2.0 {
                    return xs[k];
                }
            }
            xs[res - 1]
        }
        (Defuzzifier::MeanOfMaximum { .. }, Grid::Midpoint) => {
            // fuzzylite 6 `MeanOfMaximum::defuzzify`.
            let mut ymax = -1.0;
            let (mut small, mut large) = (rlo, rhi);
            let mut same = false;
            for (&y, &x) in agg.iter().zip(xs) {
                if fl_gt(y, ymax) {
                    ymax = y;
                    small = x;
                    large = x;
                    same = true;
                } else if same && fl_eq(y, ymax) {
                    large = x;
                } else if fl_gt(ymax, y) {
                    same = false;
                }
            }
            some(ymax > 0.0, 0.5 * (large + small))
        }
        (Defuzzifier::SmallestOfMaximum { .. }, Grid::Midpoint) => {
            // fuzzylite 6 `SmallestOfMaximum::defuzzify`.
            let mut ymax = -1.0;
            let mut small = rlo;
            for (&y, &x) in agg.iter().zip(xs) {
                if fl_gt(y, ymax) {
                    ymax = y;
                    small = x;
                }
            }
            some(ymax > 0.0, small)
        }
        (Defuzzifier::LargestOfMaximum { .. }, Grid::Midpoint) => {
            // fuzzylite 6 `LargestOfMaximum::defuzzify`: up the samples, the last at least the
            // maximum so far.
            let mut ymax = -1.0;
            let mut large = rhi;
            for (&y, &x) in agg.iter().zip(xs) {
                if fl_gt(y, ymax) || fl_eq(y, ymax) {
                    ymax = y;
                    large = x;
                }
            }
            some(ymax > 0.0, large)
        }
        (d, Grid::Endpoints) => {
            // MATLAB `defuzz` mom / som / lom: the samples equal to the maximum.
            let ymax = agg.iter().fold(0.0, |m: f64, &y| m.max(y));
            if ymax <= 0.0 {
                return f64::NAN;
            }
            let at_max = || {
                agg.iter()
                    .zip(xs)
                    .filter(move |&(&y, _)| y == ymax || (y - ymax).abs() < tol)
                    .map(|(_, &x)| x)
            };
            match d {
                Defuzzifier::MeanOfMaximum { .. } => {
                    let (sum, n) = at_max().fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
                    sum / n as f64
                }
                Defuzzifier::SmallestOfMaximum { .. } => at_max()
                    .reduce(|best, x| if x.abs() < best.abs() { x } else { best })
                    .unwrap_or(f64::NAN),
                _ => at_max()
                    .reduce(|best, x| if x.abs() > best.abs() { x } else { best })
                    .unwrap_or(f64::NAN),
            }
        }
        _ => f64::NAN,
    }
}
