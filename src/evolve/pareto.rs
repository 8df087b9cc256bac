//! Pareto tools: dominance, fast non-dominated sorting, crowding distance and hypervolume.
//!
//! A set of `n` points of `m` objectives is a flat slice of `n * m` numbers, point `i` being
//! `points[i * m..(i + 1) * m]`; `minimize[k]` says whether objective `k` is a cost (smaller is
//! better) or a fitness (larger is better). Values are finite (an evolver refuses the others
//! before it sorts); with NaN the results are meaningless but nothing panics.
//!
//! ```
//! use animat::evolve::pareto;
//!
//! // Four points of two costs: (1, 4), (2, 2) and (4, 1) do not dominate each other; (3, 3)
//! // is dominated by (2, 2).
//! let points = [1.0, 4.0, 3.0, 3.0, 2.0, 2.0, 4.0, 1.0];
//! let costs = [true, true];
//! assert_eq!(pareto::non_dominated_sort(&points, 2, &costs), vec![vec![0, 2, 3], vec![1]]);
//! // The first front's boundary points are infinitely far from the others; (2, 2) lies
//! // between (1, 4) and (4, 1): (4 - 1) / 3 + (4 - 1) / 3.
//! let crowding = pareto::crowding_distance(&points, 2, &[0, 2, 3]);
//! assert_eq!(crowding, vec![f64::INFINITY, 2.0, f64::INFINITY]);
//! // Against (5, 5), the staircase of the three: 4 x 1 + 3 x 2 + 1 x 1.
//! let hv = pareto::hypervolume(&points, 2, &[5.0, 5.0], &costs);
//! assert_eq!(hv, 11.0);
//! ```

use std::cmp::Ordering;

/// True when `a` dominates `b`: at least as good in every objective and better in one
/// (`minimize[k]` says which way objective `k` is better).
pub fn dominates(a: &[f64], b: &[f64], minimize: &[bool]) -> bool {
    let mut better = false;
    for ((&x, &y), &min) in a.iter().zip(b).zip(minimize) {
        let (x, y) = if min { (x, y) } else { (-x, -y) };
        if x > y {
            return false;
        }
        better |= x < y;
    }
    better
}

/// The points as costs: each objective to maximise negated, into `out` (cleared first). A zero
/// is made `+0` (`x + 0.0`), so that the order of [`f64::total_cmp`] is the order of `<` on the
/// costs.
fn as_costs(points: &[f64], m: usize, minimize: &[bool], out: &mut Vec<f64>) {
    out.clear();
    out.extend(points.chunks_exact(m.max(1)).flat_map(|p| {
        p.iter()
            .zip(minimize)
            .map(|(&v, &min)| if min { v + 0.0 } else { -v + 0.0 })
    }));
}

/// Fast non-dominated sorting with its buffers kept from one sort to the next (an evolver sorts
/// every generation and allocates nothing once they have grown).
///
/// The points are first put in lexicographic order of their costs (ties by index), in which no
/// point can dominate one before it. Then, for any number of objectives, Deb's fast
/// non-dominated sort (Deb, Pratap, Agarwal and Meyarivan 2002; [`Sorter::sort_by_counts`]):
/// each pair is compared once, `O(m n^2)` comparisons, the dominated sets are rows of a bit
/// matrix, and the fronts are peeled off by counting down how many points dominate each one. For
/// two objectives [`Sorter::sort`] takes a sweep of `O(n log n)` instead, which gives the same
/// fronts (Jensen 2003): in lexicographic order each front is a staircase whose last member so
/// far dominates a new point exactly when some member does, and a point dominated by a member of
/// front `k` is dominated by one of every front before `k`, so its front is found by a binary
/// search over the fronts' last members.
#[derive(Clone, Debug, Default)]
pub struct Sorter {
    costs: Vec<f64>,
    order: Vec<usize>,
    /// The costs in sorted order.
    sorted_costs: Vec<f64>,
    /// Row `i`: the (sorted) positions the point at sorted position `i` dominates.
    bits: Vec<u64>,
    count: Vec<u32>,
    members: Vec<usize>,
    starts: Vec<usize>,
    /// The sweep's last member of each front, then each front's next free place.
    last: Vec<usize>,
}

impl Sorter {
    /// A sorter with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sorts `points` (of `m` objectives) into fronts, stopping once at least `enough` points
    /// are in fronts (`points.len() / m` or more sorts them all). The fronts are then
    /// [`Sorter::front`]`(0)`, `(1)`, ..., [`Sorter::fronts`] of them; each lists its points'
    /// indices in lexicographic order of their costs. Two objectives take the sweep, more Deb's
    /// counting (see the type); the fronts are the same.
    pub fn sort(&mut self, points: &[f64], m: usize, minimize: &[bool], enough: usize) {
        if m == 2 {
            self.order_costs(points, 2, minimize);
            self.sweep(enough);
        } else {
            self.sort_by_counts(points, m, minimize, enough);
        }
    }

    /// [`Sorter::sort`] by Deb's counting of dominators, for any number of objectives.
    pub fn sort_by_counts(&mut self, points: &[f64], m: usize, minimize: &[bool], enough: usize) {
        let m = m.max(1);
        self.order_costs(points, m, minimize);
        let n = self.order.len();
        let words = n.div_ceil(64);
        self.bits.clear();
        self.bits.resize(n * words, 0);
        self.count.clear();
        self.count.resize(n, 0);
        let mut sorted = std::mem::take(&mut self.members);
        sorted.clear();
        let (bits, count) = (&mut self.bits[..], &mut self.count[..]);
        match m {
            1 => dominance::<1>(&self.sorted_costs, words, bits, count),
            2 => dominance::<2>(&self.sorted_costs, words, bits, count),
            3 => dominance::<3>(&self.sorted_costs, words, bits, count),
            4 => dominance::<4>(&self.sorted_costs, words, bits, count),
            _ => dominance_of(&self.sorted_costs, m, words, bits, count),
        }
        sorted.extend((0..n).filter(|&j| self.count[j] == 0));
        self.starts.clear();
        self.starts.push(0);
        let mut done = 0;
        while done < sorted.len() && done < enough.min(n) {
            let end = sorted.len();
            for k in done..end {
                let p = sorted[k];
                for w in 0..words {
                    let mut row = self.bits[p * words + w];
                    while row != 0 {
                        let j = w * 64 + row.trailing_zeros() as usize;
                        row &= row - 1;
                        self.count[j] -= 1;
                        if self.count[j] == 0 {
                            sorted.push(j);
                        }
                    }
                }
            }
            done = end;
            self.starts.push(end);
        }
        // Each front in lexicographic order (its sorted positions in increasing order).
        sorted.truncate(done);
        for w in self.starts.windows(2) {
            sorted[w[0]..w[1]].sort_unstable();
        }
        self.members = sorted;
        self.positions_to_indices();
    }

    /// The costs of `points` in `self.costs`, the points' indices in lexicographic order of
    /// their costs (ties by index) in `self.order`, and the costs in that order in
    /// `self.sorted_costs`.
    fn order_costs(&mut self, points: &[f64], m: usize, minimize: &[bool]) {
        let n = points.len() / m;
        as_costs(points, m, minimize, &mut self.costs);
        let costs = &self.costs;
        self.order.clear();
        self.order.extend(0..n);
        if m == 2 {
            let (rows, _) = costs.as_chunks::<2>();
            self.order.sort_unstable_by(|&a, &b| {
                let (pa, pb) = (&rows[a], &rows[b]);
                pa[0]
                    .total_cmp(&pb[0])
                    .then(pa[1].total_cmp(&pb[1]))
                    .then(a.cmp(&b))
            });
        } else {
            self.order.sort_unstable_by(|&a, &b| {
                let (pa, pb) = (&costs[a * m..(a + 1) * m], &costs[b * m..(b + 1) * m]);
                pa.iter()
                    .zip(pb)
                    .map(|(x, y)| x.total_cmp(y))
                    .find(|o| *o != Ordering::Equal)
                    .unwrap_or(Ordering::Equal)
                    .then(a.cmp(&b))
            });
        }
        // In sorted order, so that the pairs' loop reads memory in sequence.
        self.sorted_costs.clear();
        self.sorted_costs.extend(
            self.order
                .iter()
                .flat_map(|&i| costs[i * m..(i + 1) * m].iter().copied()),
        );
    }

    /// The sweep of two objectives over `self.sorted_costs` (see the type), keeping the fronts
    /// until at least `enough` points are in them.
    fn sweep(&mut self, enough: usize) {
        let (rows, _) = self.sorted_costs.as_chunks::<2>();
        let n = rows.len();
        // Per position its front (in `count`), and per front its last member so far.
        let last = &mut self.last;
        last.clear();
        self.count.clear();
        for (p, b) in rows.iter().enumerate() {
            // The last member `a` (before `b` in lexicographic order, so `a[0] <= b[0]`)
            // dominates `b` exactly when `a[1] <= b[1]` and the two differ.
            let k = last.partition_point(|&q| {
                let a = &rows[q];
                a[1] <= b[1] && a != b
            });
            if k == last.len() {
                last.push(p);
            } else {
                last[k] = p;
            }
            self.count.push(k as u32);
        }
        // The fronts' sizes, then their starts until enough points are in them.
        let sizes = last;
        sizes.iter_mut().for_each(|s| *s = 0);
        for &k in &self.count {
            sizes[k as usize] += 1;
        }
        self.starts.clear();
        self.starts.push(0);
        let mut kept = 0;
        for &size in sizes.iter() {
            if kept >= enough.min(n) {
                break;
            }
            kept += size;
            self.starts.push(kept);
        }
        // Each front in increasing position (lexicographic order): `sizes` becomes the fronts'
        // next free places.
        let fronts = self.starts.len() - 1;
        sizes.truncate(fronts);
        sizes.copy_from_slice(&self.starts[..fronts]);
        self.members.clear();
        self.members.resize(kept, 0);
        for (p, &k) in self.count.iter().enumerate() {
            if let Some(at) = sizes.get_mut(k as usize) {
                self.members[*at] = p;
                *at += 1;
            }
        }
        self.positions_to_indices();
    }

    /// The members' sorted positions back to the points' indices.
    fn positions_to_indices(&mut self) {
        for p in self.members.iter_mut() {
            *p = self.order[*p];
        }
    }

    /// How many fronts the last sort made.
    pub fn fronts(&self) -> usize {
        self.starts.len() - 1
    }

    /// Front `k` of the last sort (0 is the non-dominated points), as indices of the points.
    pub fn front(&self, k: usize) -> &[usize] {
        &self.members[self.starts[k]..self.starts[k + 1]]
    }
}

/// Marks in `bits` (rows of `words` words) which later row of `costs` (rows of `M`, in
/// lexicographic order) each row dominates, and counts in `count` how many rows dominate each:
/// a row dominates a later one exactly when none of its costs is greater and the two differ.
/// The number of objectives is known here, so the pairs' loop has no inner loop to run.
fn dominance<const M: usize>(costs: &[f64], words: usize, bits: &mut [u64], count: &mut [u32]) {
    let (rows, _) = costs.as_chunks::<M>();
    let n = rows.len();
    for (i, a) in rows.iter().enumerate() {
        // A word of the row at a time, built in a register (an update of the word in memory per
        // pair made every pair wait for the one before).
        for w in (i + 1) / 64..words {
            let (lo, hi) = ((w * 64).max(i + 1), (w * 64 + 64).min(n));
            let mut mask = 0u64;
            for (j, b) in rows[lo..hi].iter().enumerate() {
                let mut worse = false;
                let mut differ = false;
                for k in 0..M {
                    worse |= a[k] > b[k];
                    differ |= a[k] != b[k];
                }
                let d = !worse & differ;
                mask |= u64::from(d) << ((lo + j) % 64);
                count[lo + j] += u32::from(d);
            }
            bits[i * words + w] = mask;
        }
    }
}

/// [`dominance`] for any number `m` of objectives.
fn dominance_of(costs: &[f64], m: usize, words: usize, bits: &mut [u64], count: &mut [u32]) {
    let rows: Vec<&[f64]> = costs.chunks_exact(m).collect();
    for (i, a) in rows.iter().enumerate() {
        for (j, b) in rows.iter().enumerate().skip(i + 1) {
            let worse = a.iter().zip(*b).any(|(x, y)| x > y);
            if !worse && a != b {
                bits[i * words + j / 64] |= 1 << (j % 64);
                count[j] += 1;
            }
        }
    }
}

/// Deb's fast non-dominated sort of `points` (`m` objectives each): the fronts, each a list of
/// indices, the first being the non-dominated points, every point in exactly one front (within
/// a front, in lexicographic order of the costs).
pub fn non_dominated_sort(points: &[f64], m: usize, minimize: &[bool]) -> Vec<Vec<usize>> {
    let mut s = Sorter::new();
    s.sort(points, m, minimize, usize::MAX);
    (0..s.fronts()).map(|k| s.front(k).to_vec()).collect()
}

/// The crowding distance of each point of `front` (indices into `points`, `m` objectives each),
/// in the order of `front`: for every objective whose values on the front are not all equal,
/// the points are ordered by it, the two extremes get infinity and every other point adds the
/// gap between its two neighbours divided by the objective's range on the front. A front of one
/// or two points is all infinite. Ties in an objective are ordered by their place in `front`.
/// The objectives' directions do not matter.
pub fn crowding_distance(points: &[f64], m: usize, front: &[usize]) -> Vec<f64> {
    let mut out = vec![0.0; front.len()];
    crowding_into(points, m, front, &mut Vec::new(), &mut out);
    out
}

/// [`crowding_distance`] into `out` (one per point of `front`), with `order` as a buffer.
pub(crate) fn crowding_into(
    points: &[f64],
    m: usize,
    front: &[usize],
    order: &mut Vec<usize>,
    out: &mut [f64],
) {
    let f = front.len();
    if f <= 2 {
        out.fill(f64::INFINITY);
        return;
    }
    out.fill(0.0);
    for k in 0..m {
        let v = |j: usize| points[front[j] * m + k];
        order.clear();
        order.extend(0..f);
        order.sort_unstable_by(|&a, &b| v(a).total_cmp(&v(b)).then(a.cmp(&b)));
        let (lo, hi) = (v(order[0]), v(order[f - 1]));
        let range = hi - lo;
        if range.is_nan() || range <= 0.0 {
            continue;
        }
        out[order[0]] = f64::INFINITY;
        out[order[f - 1]] = f64::INFINITY;
        for w in 1..f - 1 {
            out[order[w]] += (v(order[w + 1]) - v(order[w - 1])) / range;
        }
    }
}

/// The hypervolume of `points` (`m` objectives each) against `reference`: the measure of the
/// region of objective space that some point dominates and that dominates the reference point,
/// in the objectives' directions. Points that do not strictly dominate the reference in every
/// objective contribute nothing.
///
/// Exact for any number of objectives: a sweep of the sorted points for two (`O(n log n)`),
/// and for more the slicing of Hypervolume by Slicing Objectives (While, Hingston, Barone and
/// Huband 2006): slabs between consecutive values of the last objective, each the hypervolume of
/// one objective fewer of the points below it (`O(n^2 log n)` for three).
pub fn hypervolume(points: &[f64], m: usize, reference: &[f64], minimize: &[bool]) -> f64 {
    if m == 0 || reference.len() != m {
        return 0.0;
    }
    let mut costs = Vec::new();
    as_costs(points, m, minimize, &mut costs);
    let r: Vec<f64> = reference
        .iter()
        .zip(minimize)
        .map(|(&v, &min)| if min { v } else { -v })
        .collect();
    let mut inside: Vec<f64> = costs
        .chunks_exact(m)
        .filter(|p| p.iter().zip(&r).all(|(x, y)| x < y))
        .flatten()
        .copied()
        .collect();
    volume(&mut inside, m, &r)
}

/// The hypervolume of the costs `points` (rows of `d`, each strictly below `r`) against `r`;
/// reorders the rows.
fn volume(points: &mut [f64], d: usize, r: &[f64]) -> f64 {
    let n = points.len() / d;
    if n == 0 {
        return 0.0;
    }
    match d {
        1 => r[0] - points.iter().copied().fold(f64::INFINITY, f64::min),
        2 => {
            let mut rows: Vec<[f64; 2]> = points.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
            rows.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
            // The staircase from the left: each point lower than every one before it adds the
            // strip from its x to the reference, between its y and the lowest y so far.
            let mut low = r[1];
            let mut area = 0.0;
            for [x, y] in rows {
                if y < low {
                    area += (r[0] - x) * (low - y);
                    low = y;
                }
            }
            area
        }
        _ => {
            let last = d - 1;
            let mut rows: Vec<&[f64]> = points.chunks_exact(d).collect();
            rows.sort_unstable_by(|a, b| a[last].total_cmp(&b[last]));
            let mut below: Vec<f64> = Vec::with_capacity(n * last);
            let mut vol = 0.0;
            for (i, p) in rows.iter().enumerate() {
                below.extend_from_slice(&p[..last]);
                let top = rows.get(i + 1).map_or(r[last], |q| q[last]);
                if top > p[last] {
                    let mut slab = below.clone();
                    vol += (top - p[last]) * volume(&mut slab, last, &r[..last]);
                }
            }
            vol
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    const COSTS: [bool; 2] = [true, true];

    /// The fronts of Deb's counting, for any number of objectives.
    fn by_counts(points: &[f64], m: usize, minimize: &[bool]) -> Vec<Vec<usize>> {
        let mut s = Sorter::new();
        s.sort_by_counts(points, m, minimize, usize::MAX);
        (0..s.fronts()).map(|k| s.front(k).to_vec()).collect()
    }

    #[test]
    fn dominance_respects_directions() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0], &COSTS));
        assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0], &COSTS));
        assert!(!dominates(&[1.0, 4.0], &[2.0, 3.0], &COSTS));
        // Maximising the second objective turns it round.
        assert!(dominates(&[1.0, 3.0], &[1.0, 2.0], &[true, false]));
        assert!(!dominates(&[1.0, 2.0], &[1.0, 3.0], &[true, false]));
    }

    /// A hand-made population of ten points of two costs, its fronts and crowding worked out on
    /// paper.
    #[test]
    fn sorting_and_crowding_of_a_hand_made_population() {
        #[rustfmt::skip]
        let p = [
            1.0, 9.0, // 0: front 0
            2.0, 7.0, // 1: front 0
            4.0, 4.0, // 2: front 0
            7.0, 2.0, // 3: front 0
            9.0, 1.0, // 4: front 0
            3.0, 8.0, // 5: dominated by 1 -> front 1
            5.0, 5.0, // 6: dominated by 2 -> front 1
            8.0, 3.0, // 7: dominated by 3 -> front 1
            6.0, 6.0, // 8: dominated by 6 -> front 2
            9.0, 9.0, // 9: dominated by 8 -> front 3
        ];
        let fronts = non_dominated_sort(&p, 2, &COSTS);
        assert_eq!(
            fronts,
            vec![vec![0, 1, 2, 3, 4], vec![5, 6, 7], vec![8], vec![9]]
        );
        assert_eq!(by_counts(&p, 2, &COSTS), fronts);
        // Front 0 by f1: 1 2 4 7 9 (range 8); by f2: 1 2 4 7 9 for points 4 3 2 1 0 (range 8).
        // Point 1: (4 - 1) / 8 + (9 - 4) / 8 = 1; point 2: (7 - 2) / 8 + (7 - 2) / 8 = 1.25;
        // point 3: (9 - 4) / 8 + (4 - 1) / 8 = 1; points 0 and 4 are the extremes.
        let c = crowding_distance(&p, 2, &fronts[0]);
        assert_eq!(c, vec![f64::INFINITY, 1.0, 1.25, 1.0, f64::INFINITY]);
        // Front 1: 5 (3, 8), 6 (5, 5), 7 (8, 3): point 6 gets (8 - 3) / 5 + (8 - 3) / 5 = 2.
        let c = crowding_distance(&p, 2, &fronts[1]);
        assert_eq!(c, vec![f64::INFINITY, 2.0, f64::INFINITY]);
        assert_eq!(crowding_distance(&p, 2, &fronts[2]), vec![f64::INFINITY]);
        // Maximising both objectives, (9, 9) dominates every other point.
        let fronts = non_dominated_sort(&p, 2, &[false, false]);
        assert_eq!(fronts[0], vec![9]);
        assert_eq!(fronts[1], vec![4, 7, 8, 5, 0]);
        assert_eq!(by_counts(&p, 2, &[false, false]), fronts);
        // A sort stopped once 6 points are ranked keeps the first two fronts only, by either
        // method.
        let mut s = Sorter::new();
        s.sort(&p, 2, &COSTS, 6);
        assert_eq!(s.fronts(), 2);
        assert_eq!(s.front(1), &[5, 6, 7]);
        s.sort_by_counts(&p, 2, &COSTS, 6);
        assert_eq!(s.fronts(), 2);
        assert_eq!(s.front(1), &[5, 6, 7]);
    }

    #[test]
    fn duplicates_and_equal_objectives() {
        // Two equal points do not dominate each other; an objective equal on the whole front
        // adds nothing to the crowding.
        let p = [1.0, 5.0, 1.0, 5.0, 2.0, 5.0, 3.0, 5.0];
        let fronts = non_dominated_sort(&p, 2, &COSTS);
        assert_eq!(fronts, vec![vec![0, 1], vec![2], vec![3]]);
        assert_eq!(by_counts(&p, 2, &COSTS), fronts);
        // Zeros of either sign are one value (a maximised 0 is a cost of -0).
        let z = [-0.0, 3.0, -0.0, 5.0, 0.0, 3.0];
        assert_eq!(non_dominated_sort(&z, 2, &COSTS), vec![vec![0, 2], vec![1]]);
        assert_eq!(
            non_dominated_sort(&z, 2, &[false, true]),
            vec![vec![0, 2], vec![1]]
        );
        assert_eq!(
            non_dominated_sort(&z, 2, &[true, false]),
            vec![vec![1], vec![0, 2]]
        );
        let q = [1.0, 5.0, 2.0, 5.0, 4.0, 5.0];
        assert_eq!(
            crowding_distance(&q, 2, &[0, 1, 2]),
            vec![f64::INFINITY, 1.0, f64::INFINITY]
        );
    }

    /// Deb's sort agrees with the definition (a point's front is one more than the highest front
    /// of the points dominating it) on random populations, of 2 and 3 objectives, with ties.
    #[test]
    fn sorting_matches_the_definition_on_random_points() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        for (m, n) in [(2, 150), (3, 90), (1, 20), (4, 70), (5, 60)] {
            for _ in 0..10 {
                let p: Vec<f64> = (0..n * m)
                    .map(|_| f64::from(rng.random_range(0..12u8)))
                    .collect();
                let min: Vec<bool> = (0..m).map(|_| rng.random_bool(0.5)).collect();
                let fronts = non_dominated_sort(&p, m, &min);
                assert_eq!(by_counts(&p, m, &min), fronts, "{m} objectives");
                let mut rank = vec![usize::MAX; n];
                for (k, f) in fronts.iter().enumerate() {
                    for &i in f {
                        assert_eq!(rank[i], usize::MAX, "{i} in two fronts");
                        rank[i] = k;
                    }
                }
                let row = |i: usize| &p[i * m..(i + 1) * m];
                // Each front in lexicographic order of the costs, ties by index.
                let cost = |i: usize| -> Vec<f64> {
                    row(i)
                        .iter()
                        .zip(&min)
                        .map(|(&v, &lo)| if lo { v } else { -v })
                        .collect()
                };
                for f in &fronts {
                    for w in f.windows(2) {
                        let (a, b) = (cost(w[0]), cost(w[1]));
                        assert!(a < b || (a == b && w[0] < w[1]), "{a:?} then {b:?}");
                    }
                }
                for i in 0..n {
                    let above = (0..n)
                        .filter(|&j| dominates(row(j), row(i), &min))
                        .map(|j| rank[j] + 1)
                        .max()
                        .unwrap_or(0);
                    assert_eq!(rank[i], above, "point {i} of {n} in {m} objectives");
                }
            }
        }
    }

    #[test]
    fn hypervolume_of_known_shapes() {
        // One point: its box.
        assert_eq!(hypervolume(&[1.0, 2.0], 2, &[3.0, 5.0], &COSTS), 6.0);
        // A box of points: the grid {0, 1, 2}^2 against (3, 3) dominates all of [0, 3]^2.
        let grid: Vec<f64> = (0..3)
            .flat_map(|a| (0..3).flat_map(move |b| [a as f64, b as f64]))
            .collect();
        assert_eq!(hypervolume(&grid, 2, &[3.0, 3.0], &COSTS), 9.0);
        // A front on the line x + y = 1: n points (i/(n-1), 1 - i/(n-1)) against (1, 1) leave
        // the staircase below the line: (1 - 1/(n-1)) / 2 ... exactly sum_i (1/(n-1)) (i/(n-1)).
        let n = 101;
        let line: Vec<f64> = (0..n)
            .flat_map(|i| {
                let x = i as f64 / (n - 1) as f64;
                [x, 1.0 - x]
            })
            .collect();
        let hv = hypervolume(&line, 2, &[1.0, 1.0], &COSTS);
        let h = 1.0 / (n - 1) as f64;
        assert!((hv - (0.5 - h / 2.0)).abs() < 1e-12, "{hv}");
        // Points on or beyond the reference in one objective contribute nothing.
        assert_eq!(
            hypervolume(&[1.0, 3.0, 3.0, 1.0], 2, &[3.0, 3.0], &COSTS),
            0.0
        );
        assert_eq!(hypervolume(&[4.0, 0.0], 2, &[3.0, 3.0], &COSTS), 0.0);
        // Directions: maximising both, against (0, 0).
        assert_eq!(
            hypervolume(&[2.0, 1.0, 1.0, 2.0], 2, &[0.0, 0.0], &[false, false]),
            3.0
        );
        // Dominated points change nothing.
        assert_eq!(
            hypervolume(&[1.0, 2.0, 2.0, 3.0], 2, &[3.0, 5.0], &COSTS),
            6.0
        );
        // Three objectives: two boxes that overlap, 2 * 2 * 1 + 1 * 1 * 3 - 1 * 1 * 1.
        let hv = hypervolume(
            &[1.0, 1.0, 2.0, 2.0, 2.0, 0.0],
            3,
            &[3.0, 3.0, 3.0],
            &[true; 3],
        );
        assert_eq!(hv, 4.0 + 3.0 - 1.0);
        // The grid {0, 1}^3 against (2, 2, 2): the whole box.
        let cube: Vec<f64> = (0..8)
            .flat_map(|b| [(b & 1) as f64, (b >> 1 & 1) as f64, (b >> 2) as f64])
            .collect();
        assert_eq!(hypervolume(&cube, 3, &[2.0, 2.0, 2.0], &[true; 3]), 8.0);
        // Four objectives, one point: its box.
        assert_eq!(
            hypervolume(&[0.5; 4], 4, &[1.0; 4], &[true; 4]),
            0.5f64.powi(4)
        );
    }

    /// The hypervolume of dense samples of the true fronts approaches the closed forms: ZDT1's
    /// 1.21 - 1/3 against (1.1, 1.1), DTLZ2's 1.331 - pi/6 against (1.1, 1.1, 1.1).
    #[test]
    fn hypervolume_of_true_fronts_approaches_the_closed_forms() {
        use animat_arenas::{Dtlz2, KnownFront, Zdt, ZdtKind};
        let z = Zdt::new(ZdtKind::Zdt1, 30).unwrap();
        let exact = z.true_hypervolume(&[1.1, 1.1]).unwrap();
        assert!((exact - 0.876_666_666_666_666_7).abs() < 1e-15);
        let flat = |f: Vec<Vec<f64>>| f.into_iter().flatten().collect::<Vec<f64>>();
        let mut last = 0.0;
        for n in [100, 1000, 10_000] {
            let hv = hypervolume(&flat(z.true_front(n)), 2, &[1.1, 1.1], &COSTS);
            // From below, and closer with more points.
            assert!(hv < exact && hv > last, "{n}: {hv}");
            last = hv;
        }
        assert!(exact - last < 1e-4, "{last}");
        let d = Dtlz2::new(12, 3).unwrap();
        let exact = d.true_hypervolume(&[1.1; 3]).unwrap();
        assert!((exact - (1.331 - std::f64::consts::PI / 6.0)).abs() < 1e-15);
        let hv = hypervolume(&flat(d.true_front(5000)), 3, &[1.1; 3], &[true; 3]);
        assert!(hv < exact && exact - hv < 0.01, "{hv} vs {exact}");
        // ZDT2 likewise; and a maximised copy of ZDT1's front (negated) gives the same volume.
        let z2 = Zdt::new(ZdtKind::Zdt2, 30).unwrap();
        let hv = hypervolume(&flat(z2.true_front(10_000)), 2, &[1.1, 1.1], &COSTS);
        assert!((z2.true_hypervolume(&[1.1, 1.1]).unwrap() - hv).abs() < 1e-4);
        let neg: Vec<f64> = flat(z.true_front(1000)).iter().map(|v| -v).collect();
        let a = hypervolume(&neg, 2, &[-1.1, -1.1], &[false, false]);
        let b = hypervolume(&flat(z.true_front(1000)), 2, &[1.1, 1.1], &COSTS);
        assert_eq!(a, b);
    }

    /// The slicing agrees with counting the cells of a grid that some point dominates.
    #[test]
    fn hypervolume_matches_a_grid_count_in_three_objectives() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        for _ in 0..20 {
            let n = rng.random_range(1..15);
            let p: Vec<f64> = (0..3 * n)
                .map(|_| f64::from(rng.random_range(0..6u8)))
                .collect();
            let r = [6.0; 3];
            let mut cells = 0;
            for a in 0..6 {
                for b in 0..6 {
                    for c in 0..6 {
                        let cell = [a as f64, b as f64, c as f64];
                        if p.chunks_exact(3)
                            .any(|q| q.iter().zip(&cell).all(|(x, y)| x <= y))
                        {
                            cells += 1;
                        }
                    }
                }
            }
            assert_eq!(hypervolume(&p, 3, &r, &[true; 3]), f64::from(cells));
        }
    }
}
