//! The membership functions of [`Mf`], each as fuzzylite 6 defines it (Juan Rada-Vilela,
//! fuzzylite), comparing with the system's tolerance.

use super::{Mf, eq, gt, lt};

#[inline]
fn le(a: f64, b: f64, tol: f64) -> bool {
    eq(a, b, tol) || a < b
}
#[inline]
fn ge(a: f64, b: f64, tol: f64) -> bool {
    eq(a, b, tol) || a > b
}

/// fuzzylite's linear map of `x` from `[from_lo, from_hi]` onto `[to_lo, to_hi]`.
#[inline]
pub(super) fn scale(x: f64, from_lo: f64, from_hi: f64, to_lo: f64, to_hi: f64) -> f64 {
    (to_hi - to_lo) / (from_hi - from_lo) * (x - from_lo) + to_lo
}

/// The index of the first point whose `x` is not below `x` (the C++ standard library's
/// `lower_bound`, step by step, so that it picks the same point on any input).
fn lower_bound(xy: &[(f64, f64)], x: f64) -> usize {
    let (mut first, mut len) = (0usize, xy.len());
    while len > 0 {
        let half = len / 2;
        let mid = first + half;
        if xy[mid].0 < x {
            first = mid + 1;
            len -= half + 1;
        } else {
            len = half;
        }
    }
    first
}

/// The index of the first point whose `x` is above `x` (`upper_bound`).
fn upper_bound(xy: &[(f64, f64)], x: f64) -> usize {
    let (mut first, mut len) = (0usize, xy.len());
    while len > 0 {
        let half = len / 2;
        let mid = first + half;
        if x < xy[mid].0 {
            len = half;
        } else {
            first = mid + 1;
            len -= half + 1;
        }
    }
    first
}

impl Mf {
    /// The membership of `x`, comparing with tolerance `tol` (0 for plain IEEE comparisons,
    /// [`super::FUZZYLITE_TOLERANCE`] to reproduce fuzzylite). Consequent functions (constant,
    /// linear) give 0, and so does a [`Mf::Function`], which only the engine can evaluate (it
    /// needs the values of the variables it names).
    #[inline]
    pub fn membership(&self, x: f64, tol: f64) -> f64 {
        // The terms of the GA systems and arenas, as they always were computed; the others
        // (and heights) out of line.
        match *self {
            Mf::Triangle { a, b, c } => {
                if lt(x, a, tol) || gt(x, c, tol) {
                    0.0
                } else if eq(x, b, tol) {
                    1.0
                } else if lt(x, b, tol) {
                    if a == f64::NEG_INFINITY {
                        1.0
                    } else {
                        (x - a) / (b - a)
                    }
                } else if c == f64::INFINITY {
                    1.0
                } else {
                    (c - x) / (c - b)
                }
            }
            Mf::Gaussian { mean, sigma } => {
                let z = (x - mean) / sigma;
                (-0.5 * z * z).exp()
            }
            Mf::Bell { a, b, c } => 1.0 / (1.0 + ((x - c) / a).abs().powf(2.0 * b)),
            Mf::Singleton { x: s } => {
                if eq(x, s, tol) {
                    1.0
                } else {
                    0.0
                }
            }
            _ => self.membership_out_of_line(x, tol),
        }
    }

    #[inline(never)]
    fn membership_out_of_line(&self, x: f64, tol: f64) -> f64 {
        self.membership_h(x, tol, 1.0)
    }

    /// The membership of `x` for a term of height `h`, in fuzzylite's order of operations
    /// (`h * ...`), so that a height of 1 gives exactly the plain membership.
    pub(super) fn membership_h(&self, x: f64, tol: f64, h: f64) -> f64 {
        match *self {
            Mf::Triangle { a, b, c } => {
                if lt(x, a, tol) || gt(x, c, tol) {
                    h * 0.0
                } else if eq(x, b, tol) {
                    h * 1.0
                } else if lt(x, b, tol) {
                    if a == f64::NEG_INFINITY {
                        h * 1.0
                    } else {
                        h * (x - a) / (b - a)
                    }
                } else if c == f64::INFINITY {
                    h * 1.0
                } else {
                    h * (c - x) / (c - b)
                }
            }
            Mf::Trapezoid { a, b, c, d } => {
                if lt(x, a, tol) || gt(x, d, tol) {
                    h * 0.0
                } else if lt(x, b, tol) {
                    if a == f64::NEG_INFINITY {
                        h * 1.0
                    } else {
                        h * ((x - a) / (b - a)).min(1.0)
                    }
                } else if !gt(x, c, tol) {
                    h * 1.0
                } else if lt(x, d, tol) {
                    if d == f64::INFINITY {
                        h * 1.0
                    } else {
                        h * (d - x) / (d - c)
                    }
                } else if d == f64::INFINITY {
                    h * 1.0
                } else {
                    h * 0.0
                }
            }
            Mf::Gaussian { mean, sigma } => {
                let z = (x - mean) / sigma;
                h * (-0.5 * z * z).exp()
            }
            Mf::Bell { a, b, c } => h * (1.0 / (1.0 + ((x - c) / a).abs().powf(2.0 * b))),
            Mf::Singleton { x: s } => {
                if eq(x, s, tol) {
                    h * 1.0
                } else {
                    h * 0.0
                }
            }
            Mf::Rectangle { start, end } => {
                if ge(x, start, tol) && le(x, end, tol) {
                    h * 1.0
                } else {
                    h * 0.0
                }
            }
            Mf::GaussianProduct {
                mean_a,
                sigma_a,
                mean_b,
                sigma_b,
            } => {
                let mut a = 1.0;
                let mut b = 1.0;
                if lt(x, mean_a, tol) {
                    a = ((-(x - mean_a) * (x - mean_a)) / (2.0 * sigma_a * sigma_a)).exp();
                }
                if gt(x, mean_b, tol) {
                    b = ((-(x - mean_b) * (x - mean_b)) / (2.0 * sigma_b * sigma_b)).exp();
                }
                h * a * b
            }
            Mf::Cosine { center, width } => {
                if lt(x, center - 0.5 * width, tol) || gt(x, center + 0.5 * width, tol) {
                    h * 0.0
                } else {
                    let pi = std::f64::consts::PI;
                    h * (0.5 * (1.0 + (2.0 / width * pi * (x - center)).cos()))
                }
            }
            Mf::Concave { inflection, end } => {
                if le(inflection, end, tol) {
                    if lt(x, end, tol) {
                        return h * (end - inflection) / (2.0 * end - inflection - x);
                    }
                } else if gt(x, end, tol) {
                    return h * (inflection - end) / (inflection - 2.0 * end + x);
                }
                h * 1.0
            }
            Mf::Ramp { start, end } => {
                if eq(start, end, tol) {
                    h * 0.0
                } else if lt(start, end, tol) {
                    if le(x, start, tol) {
                        h * 0.0
                    } else if ge(x, end, tol) {
                        h * 1.0
                    } else {
                        h * (x - start) / (end - start)
                    }
                } else if ge(x, start, tol) {
                    h * 0.0
                } else if le(x, end, tol) {
                    h * 1.0
                } else {
                    h * (start - x) / (start - end)
                }
            }
            Mf::Sigmoid { inflection, slope } => {
                h * 1.0 / (1.0 + (-slope * (x - inflection)).exp())
            }
            Mf::SigmoidDifference {
                left,
                rising,
                falling,
                right,
            } => {
                let a = 1.0 / (1.0 + (-rising * (x - left)).exp());
                let b = 1.0 / (1.0 + (-falling * (x - right)).exp());
                h * (a - b).abs()
            }
            Mf::SigmoidProduct {
                left,
                rising,
                falling,
                right,
            } => {
                let a = 1.0 + (-rising * (x - left)).exp();
                let b = 1.0 + (-falling * (x - right)).exp();
                h * 1.0 / (a * b)
            }
            Mf::SShape { start, end } => {
                if le(x, start, tol) {
                    h * 0.0
                } else if le(x, 0.5 * (start + end), tol) {
                    h * (2.0 * ((x - start) / (end - start)).powi(2))
                } else if lt(x, end, tol) {
                    h * (1.0 - 2.0 * ((x - end) / (end - start)).powi(2))
                } else {
                    h * 1.0
                }
            }
            Mf::ZShape { start, end } => {
                if le(x, start, tol) {
                    h * 1.0
                } else if le(x, 0.5 * (start + end), tol) {
                    h * (1.0 - 2.0 * ((x - start) / (end - start)).powi(2))
                } else if lt(x, end, tol) {
                    h * (2.0 * ((x - end) / (end - start)).powi(2))
                } else {
                    h * 0.0
                }
            }
            Mf::PiShape {
                bottom_left: bl,
                top_left: tl,
                top_right: tr,
                bottom_right: br,
            } => {
                let s = if le(x, bl, tol) {
                    0.0
                } else if le(x, 0.5 * (bl + tl), tol) {
                    2.0 * ((x - bl) / (tl - bl)).powi(2)
                } else if lt(x, tl, tol) {
                    1.0 - 2.0 * ((x - tl) / (tl - bl)).powi(2)
                } else {
                    1.0
                };
                let z = if le(x, tr, tol) {
                    1.0
                } else if le(x, 0.5 * (tr + br), tol) {
                    1.0 - 2.0 * ((x - tr) / (br - tr)).powi(2)
                } else if lt(x, br, tol) {
                    2.0 * ((x - br) / (br - tr)).powi(2)
                } else {
                    0.0
                };
                h * s * z
            }
            Mf::Spike { center, width } => h * (-(10.0 / width * (x - center)).abs()).exp(),
            Mf::Binary { start, direction } => {
                if (direction > start && ge(x, start, tol))
                    || (direction < start && le(x, start, tol))
                {
                    h * 1.0
                } else {
                    h * 0.0
                }
            }
            Mf::Discrete { ref xy } => {
                let (Some(first), Some(last)) = (xy.first(), xy.last()) else {
                    return f64::NAN;
                };
                if le(x, first.0, tol) {
                    return h * first.1;
                }
                if ge(x, last.0, tol) {
                    return h * last.1;
                }
                let lo = lower_bound(xy, x);
                if eq(x, xy[lo].0, tol) {
                    return h * xy[lo].1;
                }
                let hi = upper_bound(xy, x);
                let (p, q) = (xy[lo - 1], xy[hi]);
                h * scale(x, p.0, q.0, p.1, q.1)
            }
            Mf::Height { height, ref mf } => mf.membership_h(x, tol, h * height),
            Mf::Constant { .. } | Mf::Linear { .. } | Mf::Function { .. } => 0.0,
        }
    }

    /// Whether fuzzylite treats the term as monotonic (its Tsukamoto value inverts it): ramp,
    /// sigmoid, S- and Z-shape, concave.
    pub fn is_monotonic(&self) -> bool {
        match self {
            Mf::Ramp { .. }
            | Mf::Sigmoid { .. }
            | Mf::SShape { .. }
            | Mf::ZShape { .. }
            | Mf::Concave { .. } => true,
            Mf::Height { mf, .. } => mf.is_monotonic(),
            _ => false,
        }
    }

    /// fuzzylite's Tsukamoto value of a term activated to `w` on an output of range
    /// `[lo, hi]`: the `z` whose membership is `w` for the monotonic terms, else
    /// `membership(w)` (fuzzylite's default, which it uses for every other term). `membership`
    /// evaluates the terms the engine must evaluate (constant, linear, function).
    pub(super) fn tsukamoto_with(
        &self,
        w: f64,
        lo: f64,
        hi: f64,
        tol: f64,
        h: f64,
        membership: &mut dyn FnMut(&Mf, f64) -> f64,
    ) -> f64 {
        match *self {
            Mf::Ramp { start, end } => scale(w, 0.0, 1.0, start, end),
            Mf::Sigmoid { inflection, slope } => {
                if eq(w, 1.0, tol) {
                    if ge(slope, 0.0, tol) { hi } else { lo }
                } else if eq(w, 0.0, tol) {
                    if ge(slope, 0.0, tol) { lo } else { hi }
                } else {
                    inflection + ((1.0 / w - 1.0).ln() / -slope)
                }
            }
            Mf::SShape { start, end } => {
                let d = end - start;
                let a = start + (0.5 * w * d * d).sqrt();
                let b = end + (-0.5 * (w - 1.0) * d * d).sqrt();
                if (w - self.membership_h(a, tol, h)).abs()
                    < (w - self.membership_h(b, tol, h)).abs()
                {
                    a
                } else {
                    b
                }
            }
            Mf::ZShape { start, end } => {
                let d = end - start;
                let a = start + (-0.5 * (w - 1.0) * d * d).sqrt();
                let b = end + (0.5 * w * d * d).sqrt();
                if (w - self.membership_h(a, tol, h)).abs()
                    < (w - self.membership_h(b, tol, h)).abs()
                {
                    a
                } else {
                    b
                }
            }
            Mf::Concave { inflection, end } => {
                (inflection - end) / self.membership_h(w, tol, h) + 2.0 * end - inflection
            }
            Mf::Height { height, ref mf } => {
                mf.tsukamoto_with(w, lo, hi, tol, h * height, membership)
            }
            Mf::Constant { .. }
            | Mf::Linear { .. }
            | Mf::Function { .. }
            | Mf::Singleton { .. } => membership(self, w),
            _ => self.membership_h(w, tol, h),
        }
    }

    /// Where the membership peaks (the middle of a plateau; an edge's top for the monotonic
    /// terms; a constant's value; 0 for linear and function terms).
    pub fn peak(&self) -> f64 {
        match *self {
            Mf::Triangle { b, .. } => b,
            Mf::Trapezoid { b, c, .. } => 0.5 * (b + c),
            Mf::Gaussian { mean, .. } => mean,
            Mf::Bell { c, .. } => c,
            Mf::Singleton { x } => x,
            Mf::Constant { value } => value,
            Mf::Linear { .. } | Mf::Function { .. } => 0.0,
            Mf::Rectangle { start, end } => 0.5 * (start + end),
            Mf::GaussianProduct { mean_a, mean_b, .. } => 0.5 * (mean_a + mean_b),
            Mf::Cosine { center, .. } | Mf::Spike { center, .. } => center,
            Mf::Concave { end, .. } | Mf::Ramp { end, .. } | Mf::SShape { end, .. } => end,
            Mf::ZShape { start, .. } | Mf::Binary { start, .. } => start,
            Mf::Sigmoid { inflection, .. } => inflection,
            Mf::SigmoidDifference { left, right, .. } | Mf::SigmoidProduct { left, right, .. } => {
                0.5 * (left + right)
            }
            Mf::PiShape {
                top_left,
                top_right,
                ..
            } => 0.5 * (top_left + top_right),
            Mf::Discrete { ref xy } => {
                xy.iter()
                    .fold((f64::NAN, f64::NEG_INFINITY), |best, &(x, y)| {
                        if y > best.1 { (x, y) } else { best }
                    })
                    .0
            }
            Mf::Height { ref mf, .. } => mf.peak(),
        }
    }

    /// The term without its height (and the height, 1 when it has none).
    pub fn unscaled(&self) -> (&Mf, f64) {
        match self {
            Mf::Height { height, mf } => {
                let (inner, h) = mf.unscaled();
                (inner, h * height)
            }
            mf => (mf, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_follow_the_standard_library() {
        let xy = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.5), (2.0, 0.0)];
        assert_eq!(lower_bound(&xy, 1.0), 1);
        assert_eq!(upper_bound(&xy, 1.0), 3);
        assert_eq!(lower_bound(&xy, 1.5), 3);
        assert_eq!(upper_bound(&xy, 1.5), 3);
        assert_eq!(lower_bound(&xy, -1.0), 0);
        assert_eq!(upper_bound(&xy, 5.0), 4);
    }

    #[test]
    fn discrete_interpolates_and_holds_its_ends() {
        let d = Mf::Discrete {
            xy: vec![(0.0, 0.0), (1.0, 1.0), (3.0, 0.0)],
        };
        assert_eq!(d.membership(-1.0, 0.0), 0.0);
        assert_eq!(d.membership(0.5, 0.0), 0.5);
        assert_eq!(d.membership(2.0, 0.0), 0.5);
        assert_eq!(d.membership(1.0, 0.0), 1.0);
        assert_eq!(d.membership(9.0, 0.0), 0.0);
    }
}
