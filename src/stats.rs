//! Summary statistics of samples: the one place the median and quantiles are computed (bench
//! figures, many-seed summaries, learners' scores).

/// Quantile `q` (in `[0, 1]`) of values sorted in ascending order, interpolated linearly between
/// the two nearest ranks (numpy's default); NaN when `sorted` is empty.
///
/// ```
/// use animat::stats::quantile;
/// let v = [1.0, 2.0, 3.0, 4.0];
/// assert_eq!(quantile(&v, 0.5), 2.5);
/// assert_eq!(quantile(&v, 0.25), 1.75);
/// assert!(quantile(&[], 0.5).is_nan());
/// ```
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The values sorted by [`f64::total_cmp`] (NaNs last).
pub fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// The median of `v` (the mean of the two middle values for an even count; NaN when empty).
///
/// ```
/// assert_eq!(animat::stats::median(vec![3.0, 1.0, 2.0]), 2.0);
/// assert_eq!(animat::stats::median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
/// ```
pub fn median(v: Vec<f64>) -> f64 {
    // `0.5 (a + b)` for an even count, not `quantile(.., 0.5)`'s `a + 0.5 (b - a)`: the two can
    // differ in the last bit, and logged medians (the walker's wobble) keep their bits.
    let v = sorted(v);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The lower quartile, median and upper quartile of `v`.
pub fn quartiles(v: Vec<f64>) -> [f64; 3] {
    let s = sorted(v);
    [quantile(&s, 0.25), quantile(&s, 0.5), quantile(&s, 0.75)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts_matches_the_middle() {
        assert_eq!(median(vec![5.0]), 5.0);
        assert_eq!(median(vec![2.0, 1.0]), 1.5);
        assert!(median(Vec::new()).is_nan());
        assert_eq!(quartiles(vec![1.0, 2.0, 3.0, 4.0, 5.0]), [2.0, 3.0, 4.0]);
    }
}
