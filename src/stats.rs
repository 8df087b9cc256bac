//! Summary statistics of samples: the one place the median and quantiles are computed (bench
//! figures, many-seed summaries, learners' scores), and the tests and effect sizes of comparisons
//! of methods over seeds (Mann-Whitney U, Holm's correction, Vargha and Delaney's A12).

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

/// Samples of at most this many values each, without ties, get the exact distribution of
/// [`mann_whitney_u`]'s U; larger samples, or any tie, the normal approximation. The exact
/// distribution of two samples of 50 takes a few million additions, well under a millisecond.
pub const EXACT_MAX: usize = 50;

/// A two-sided Mann-Whitney U test of two samples (Mann and Whitney, "On a test of whether one of
/// two random variables is stochastically larger than the other").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MannWhitney {
    /// U of the first sample: the pairs `(x, y)` with `x > y`, ties counting one half.
    pub u: f64,
    /// The two-sided p-value.
    pub p: f64,
    /// Whether `p` comes from the exact distribution of U (else from the normal approximation).
    pub exact: bool,
}

/// The two-sided Mann-Whitney U test of `x` against `y` (finite values; `None` when either is
/// empty). U is the first sample's: the rank sum of `x` in the pooled sample (ties get the mean of
/// their ranks) less `n_x (n_x + 1) / 2`. With no tie and both samples of at most [`EXACT_MAX`]
/// values, p is twice the exact probability of a U at least as far from `n_x n_y / 2` as the one
/// seen (at most 1); otherwise `z = (|U - n_x n_y / 2| - 1/2) / sigma` with the tie-corrected
/// `sigma^2 = n_x n_y / 12 ((n + 1) - sum(t^3 - t) / (n (n - 1)))` (`t` the size of each group of
/// ties, `n = n_x + n_y`), and p is twice the normal upper tail of `z` (1 when every value is the
/// same). These are scipy's `mannwhitneyu(x, y, alternative='two-sided')` with
/// `method='exact'` and `method='asymptotic'`.
///
/// ```
/// use animat::stats::mann_whitney_u;
/// let t = mann_whitney_u(&[1.1, 3.4, 2.2, 5.0, 4.1], &[6.3, 2.9, 7.7, 8.0, 5.5, 9.1]).unwrap();
/// assert_eq!(t.u, 3.0);
/// assert!(t.exact && (t.p - 2.0 / 66.0).abs() < 1e-12);
/// ```
pub fn mann_whitney_u(x: &[f64], y: &[f64]) -> Option<MannWhitney> {
    let (n1, n2) = (x.len(), y.len());
    if n1 == 0 || n2 == 0 {
        return None;
    }
    let (ranks, ties) = ranks(x.iter().chain(y).copied().collect());
    let r1: f64 = ranks[..n1].iter().sum();
    let u = r1 - (n1 * (n1 + 1)) as f64 / 2.0;
    let nn = (n1 * n2) as f64;
    // The U of whichever sample is larger: its upper tail is the two-sided test's half.
    let far = u.max(nn - u);
    let exact = ties.is_empty() && n1 <= EXACT_MAX && n2 <= EXACT_MAX;
    let half = if exact {
        // Without ties U is an integer; the tail from `far` up.
        let d = u_distribution(n1, n2);
        d[far.round() as usize..].iter().sum::<f64>()
    } else {
        let n = (n1 + n2) as f64;
        let t: f64 = ties.iter().map(|&t| (t * t * t - t) as f64).sum();
        let var = nn / 12.0 * ((n + 1.0) - t / (n * (n - 1.0)));
        if var <= 0.0 {
            return Some(MannWhitney { u, p: 1.0, exact });
        }
        normal_sf((far - nn / 2.0 - 0.5) / var.sqrt())
    };
    Some(MannWhitney {
        u,
        p: (2.0 * half).min(1.0),
        exact,
    })
}

/// The ranks of `v` (1 to n, ties the mean of theirs) and the size of each group of ties (of two
/// or more).
fn ranks(v: Vec<f64>) -> (Vec<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut ranks = vec![0.0; v.len()];
    let mut ties = Vec::new();
    let mut i = 0;
    while i < order.len() {
        let mut j = i + 1;
        while j < order.len() && v[order[j]] == v[order[i]] {
            j += 1;
        }
        // Ranks i+1 ..= j share their mean.
        let r = (i + 1 + j) as f64 / 2.0;
        for &k in &order[i..j] {
            ranks[k] = r;
        }
        if j - i > 1 {
            ties.push(j - i);
        }
        i = j;
    }
    (ranks, ties)
}

/// The exact distribution of U for samples of `n1` and `n2` values without ties: element `u` is
/// the probability of U = u. Built up from smaller samples: the largest of the `m + n` values is
/// the first sample's with probability `m / (m + n)` (and then beats all `n` of the second), else
/// the second's.
fn u_distribution(n1: usize, n2: usize) -> Vec<f64> {
    // prev[n]: the distribution for (m - 1, n); m = 0 has U = 0 whatever n.
    let mut prev: Vec<Vec<f64>> = vec![vec![1.0]; n2 + 1];
    for m in 1..=n1 {
        let mut cur: Vec<Vec<f64>> = Vec::with_capacity(n2 + 1);
        cur.push(vec![1.0]);
        for n in 1..=n2 {
            let (a, b) = (m as f64 / (m + n) as f64, n as f64 / (m + n) as f64);
            let d: Vec<f64> = (0..=m * n)
                .map(|u| {
                    let first = if u >= n {
                        prev[n].get(u - n).copied().unwrap_or(0.0)
                    } else {
                        0.0
                    };
                    a * first + b * cur[n - 1].get(u).copied().unwrap_or(0.0)
                })
                .collect();
            cur.push(d);
        }
        prev = cur;
    }
    prev.swap_remove(n2)
}

/// The upper tail `P(Z > z)` of the standard normal distribution.
///
/// ```
/// assert!((animat::stats::normal_sf(1.959963984540054) - 0.025).abs() < 1e-15);
/// ```
pub fn normal_sf(z: f64) -> f64 {
    0.5 * libm::erfc(z / std::f64::consts::SQRT_2)
}

/// Holm's step-down correction of a family of p-values (Holm, "A simple sequentially rejective
/// multiple test procedure"): the `i`-th smallest of `m` becomes the largest of
/// `(m - j + 1) p_(j)` over `j <= i`, at most 1; returned in the order given. Rejecting where the
/// adjusted value is below alpha keeps the family-wise error rate at alpha.
///
/// ```
/// let adj = animat::stats::holm(&[0.01, 0.04, 0.03, 0.005]);
/// let want = [0.03, 0.06, 0.06, 0.02];
/// assert!(adj.iter().zip(want).all(|(a, w)| (a - w).abs() < 1e-12), "{adj:?}");
/// ```
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut out = vec![0.0; m];
    let mut running = 0.0_f64;
    for (i, &k) in order.iter().enumerate() {
        running = running.max(((m - i) as f64 * p[k]).min(1.0));
        out[k] = running;
    }
    out
}

/// Vargha and Delaney's A12 ("A critique and improvement of the CL common language effect size
/// statistics of McGraw and Wong"): the probability that a value drawn from `x` is larger than one
/// drawn from `y`, ties counting one half; 0.5 is no effect, and Vargha and Delaney call 0.56,
/// 0.64 and 0.71 small, medium and large. NaN when either sample is empty.
///
/// ```
/// use animat::stats::{a12, cliffs_delta};
/// // Of the 6 pairs, x wins (3, 1), (3, 2), (2, 1) and ties (2, 2): (3 + 0.5) / 6.
/// assert_eq!(a12(&[3.0, 2.0], &[1.0, 2.0, 5.0]), 3.5 / 6.0);
/// assert_eq!(cliffs_delta(&[3.0, 2.0], &[1.0, 2.0, 5.0]), 2.0 * 3.5 / 6.0 - 1.0);
/// ```
pub fn a12(x: &[f64], y: &[f64]) -> f64 {
    let wins: f64 = x
        .iter()
        .flat_map(|a| y.iter().map(move |b| a.total_cmp(b)))
        .map(|o| match o {
            std::cmp::Ordering::Greater => 1.0,
            std::cmp::Ordering::Equal => 0.5,
            std::cmp::Ordering::Less => 0.0,
        })
        .sum();
    wins / (x.len() * y.len()) as f64
}

/// Cliff's delta, `2 A12 - 1`: `P(x > y) - P(x < y)`, from -1 to 1 ([`a12`]).
pub fn cliffs_delta(x: &[f64], y: &[f64]) -> f64 {
    2.0 * a12(x, y) - 1.0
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

    /// Reference values from scipy 1.17.1, `scipy.stats.mannwhitneyu(x, y,
    /// alternative='two-sided', method=...)`, copied here (the tests need no Python).
    #[test]
    fn mann_whitney_matches_scipy() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
        // Exact, no ties: 5 against 6, and 10 against 12.
        let t =
            mann_whitney_u(&[1.1, 3.4, 2.2, 5.0, 4.1], &[6.3, 2.9, 7.7, 8.0, 5.5, 9.1]).unwrap();
        assert!(
            t.exact && t.u == 3.0 && close(t.p, 0.030303030303030304),
            "{t:?}"
        );
        let x = [0.31, 0.52, 0.12, 0.77, 0.45, 0.66, 0.29, 0.91, 0.58, 0.40];
        let y = [
            0.62, 0.85, 0.49, 0.95, 0.71, 0.56, 0.88, 0.35, 0.99, 0.74, 0.81, 0.68,
        ];
        let t = mann_whitney_u(&x, &y).unwrap();
        assert!(
            t.exact && t.u == 28.0 && close(t.p, 0.03582794914064264),
            "{t:?}"
        );
        // The other way round: U is the first sample's, p the same.
        let r = mann_whitney_u(&y, &x).unwrap();
        assert!(r.u == 120.0 - 28.0 && close(r.p, t.p), "{r:?}");
        // Ties: the normal approximation with the tie and continuity corrections.
        let x = [1.0, 2.0, 2.0, 3.0, 3.0, 3.0, 4.0, 5.0];
        let y = [3.0, 4.0, 4.0, 5.0, 6.0, 6.0, 7.0];
        let t = mann_whitney_u(&x, &y).unwrap();
        assert!(
            !t.exact && t.u == 7.0 && close(t.p, 0.015984685125196244),
            "{t:?}"
        );
        // 30 seeds against 30 (numpy's default_rng(7), normal draws rounded to 6 digits): exact
        // under the bound; scipy's asymptotic p is 0.6308762921617199.
        let x = [
            0.050012, 0.052987, 0.047259, 0.041094, 0.045453, 0.040084, 0.050601, 0.063402,
            0.045078, 0.043795, 0.054898, 0.053569, 0.051054, 0.040695, 0.049707, 0.056953,
            0.036558, 0.045424, 0.030988, 0.037105, 0.031583, 0.047649, 0.037326, 0.052713,
            0.051568, 0.048131, 0.024832, 0.044613, 0.049515, 0.051133,
        ];
        let y = [
            0.029699, 0.040222, 0.035215, 0.036912, 0.055609, 0.036925, 0.044675, 0.053844,
            0.039164, 0.043883, 0.046105, 0.045638, 0.032749, 0.045761, 0.058588, 0.029529,
            0.053594, 0.046194, 0.038585, 0.065004, 0.052623, 0.033007, 0.045745, 0.050767,
            0.043112, 0.051829, 0.044335, 0.051672, 0.059385, 0.038243,
        ];
        let t = mann_whitney_u(&x, &y).unwrap();
        assert!(t.exact && t.u == 483.0, "{t:?}");
        assert!((t.p - 0.63326711133475).abs() < 1e-10, "{t:?}");
        // Beyond the bound the same samples go to the normal approximation.
        let (x2, y2): (Vec<f64>, Vec<f64>) = (x.repeat(2), y.repeat(2));
        assert!(!mann_whitney_u(&x2, &y2).unwrap().exact);
        assert!(mann_whitney_u(&[], &y).is_none());
        // Every value the same: no evidence either way.
        assert_eq!(mann_whitney_u(&[1.0; 4], &[1.0; 3]).unwrap().p, 1.0);
    }

    #[test]
    fn exact_distribution_is_a_distribution() {
        // 3 against 2: the C(5, 2) = 10 orderings give U = 0, 1, 2, 2, 3, 3, 4, 4, 5, 6.
        let d = u_distribution(3, 2);
        let want = [1.0, 1.0, 2.0, 2.0, 2.0, 1.0, 1.0].map(|c| c / 10.0);
        assert!(
            d.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15),
            "{d:?}"
        );
        let d = u_distribution(EXACT_MAX, EXACT_MAX);
        assert!((d.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn holm_steps_down_and_keeps_the_order() {
        // By hand, m = 3 sorted: 0.01 * 3 = 0.03, 0.02 * 2 = 0.04, 0.5 * 1 = 0.5.
        let adj = holm(&[0.5, 0.01, 0.02]);
        let want = [0.5, 0.03, 0.04];
        assert!(
            adj.iter().zip(want).all(|(a, w)| (a - w).abs() < 1e-15),
            "{adj:?}"
        );
        // Monotone: a later p smaller after scaling keeps the earlier one's value; capped at 1.
        assert_eq!(holm(&[0.04, 0.045]), vec![0.08, 0.08]);
        assert_eq!(holm(&[0.9, 0.6]), vec![1.0, 1.0]);
        assert!(holm(&[]).is_empty());
    }

    #[test]
    fn a12_counts_wins_and_half_ties() {
        assert_eq!(a12(&[2.0, 3.0], &[1.0]), 1.0);
        assert_eq!(a12(&[1.0], &[2.0, 3.0]), 0.0);
        assert_eq!(a12(&[1.0, 2.0], &[1.0, 2.0]), 0.5);
        assert_eq!(cliffs_delta(&[1.0], &[2.0, 3.0]), -1.0);
        // A12 is U over n_x n_y.
        let (x, y) = ([0.3, 1.2, 0.7, 2.5], [0.9, 0.1, 1.4]);
        assert_eq!(a12(&x, &y), mann_whitney_u(&x, &y).unwrap().u / 12.0);
    }
}
