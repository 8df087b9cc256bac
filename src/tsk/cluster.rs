//! Subtractive clustering (Chiu 1994), as MATLAB's `subclust`.
//!
//! The points are scaled to the unit hypercube. The potential of point `i` is
//! `P_i = sum_j exp(-alpha |x_i - x_j|^2)` with `alpha = 4 / r_a^2`: **squared** Euclidean
//! distances, as Chiu and MATLAB write it (the paper's eq. 4 prints the distance unsquared
//! over `(r_a / 2)^2`, which is not a Gaussian of the distance and makes `r_a` no radius; with
//! the square, a point at distance `r_a` contributes `exp(-4)`, which is what "radius of
//! influence" means). After centre `k` is accepted every potential is revised,
//! `P_i -= P_k exp(-beta |x_i - x_k|^2)`, `beta = 4 / r_b^2`, `r_b = squash r_a`, and negative
//! potentials become 0. A candidate with `P_k > 0.5 P_1` is accepted; one with
//! `P_k < 0.15 P_1` ends the search; in between it is accepted when
//! `d_min / r_a + P_k / P_1 >= 1` (`d_min` its distance to the nearest centre), else its
//! potential is set to 0 and the next is tried.
//!
//! Memory is linear in the number of points (the `n x n` distances are never stored). The
//! potentials are computed once per pair (the kernel is symmetric), in tiles of 512 x 512 points
//! computed in parallel (rayon) and summed in a fixed order, so the result does not depend on the
//! number of threads.

use rayon::prelude::*;

use crate::{Error, Result};

/// MATLAB's accept ratio.
pub(crate) const ACCEPT: f64 = 0.5;
/// MATLAB's reject ratio.
pub(crate) const REJECT: f64 = 0.15;

/// The clusters found: centres in the data's own units and one spread per dimension.
#[derive(Clone, Debug, PartialEq)]
pub struct Clusters {
    /// The centres, each `dims` long, in the order accepted.
    pub centres: Vec<Vec<f64>>,
    /// `sigma_j = r_a (max_j - min_j) / sqrt(8)` per dimension (a constant dimension counts
    /// as range 1).
    pub sigmas: Vec<f64>,
}

/// Subtractive clustering of the `points` (row-major, `dims` per point) with radius `radius`
/// (in the unit hypercube, MATLAB's `radii`) and squash factor `squash` (`r_b = squash r_a`;
/// MATLAB's default 1.25, the paper's 1.5).
pub fn subclust(points: &[f64], dims: usize, radius: f64, squash: f64) -> Result<Clusters> {
    if dims == 0 || points.is_empty() || !points.len().is_multiple_of(dims) {
        return Err(Error::Other(format!(
            "subtractive clustering: {} values are not whole points of {dims} dimensions",
            points.len()
        )));
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(Error::param("radius", radius, "a positive number"));
    }
    if !(squash.is_finite() && squash > 0.0) {
        return Err(Error::param("squash", squash, "a positive number"));
    }
    if let Some(v) = points.iter().find(|v| !v.is_finite()) {
        return Err(Error::Other(format!(
            "subtractive clustering: the value {v} is not a finite number"
        )));
    }
    let mut lo = vec![f64::INFINITY; dims];
    let mut hi = vec![f64::NEG_INFINITY; dims];
    for p in points.chunks_exact(dims) {
        for j in 0..dims {
            lo[j] = lo[j].min(p[j]);
            hi[j] = hi[j].max(p[j]);
        }
    }
    let span: Vec<f64> = (0..dims)
        .map(|j| if hi[j] > lo[j] { hi[j] - lo[j] } else { 1.0 })
        .collect();
    let scaled: Vec<f64> = points
        .chunks_exact(dims)
        .flat_map(|p| {
            (0..dims)
                .map(|j| (p[j] - lo[j]) / span[j])
                .collect::<Vec<_>>()
        })
        .collect();
    let alpha = 4.0 / (radius * radius);
    let rb = squash * radius;
    let beta = 4.0 / (rb * rb);
    let dist2 = |a: &[f64], b: &[f64]| -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>()
    };
    let mut pot = potentials(&scaled, dims, alpha);
    let argmax = |pot: &[f64]| -> (usize, f64) {
        let mut best = (0, f64::NEG_INFINITY);
        for (i, &p) in pot.iter().enumerate() {
            if p > best.1 {
                best = (i, p);
            }
        }
        best
    };
    let (mut k, first) = argmax(&pot);
    let mut centres: Vec<usize> = Vec::new();
    let mut pk = first;
    while pk > 0.0 {
        let ratio = pk / first;
        if ratio <= REJECT {
            break;
        }
        let xk = &scaled[k * dims..(k + 1) * dims];
        if ratio <= ACCEPT {
            let dmin = centres
                .iter()
                .map(|&c| dist2(xk, &scaled[c * dims..(c + 1) * dims]))
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            if dmin / radius + ratio < 1.0 {
                pot[k] = 0.0;
                (k, pk) = argmax(&pot);
                continue;
            }
        }
        centres.push(k);
        let xk = xk.to_vec();
        pot.par_iter_mut()
            .with_min_len(256)
            .enumerate()
            .for_each(|(i, p)| {
                let d = dist2(&xk, &scaled[i * dims..(i + 1) * dims]);
                *p = (*p - pk * (-beta * d).exp()).max(0.0);
            });
        (k, pk) = argmax(&pot);
    }
    Ok(Clusters {
        centres: centres
            .iter()
            .map(|&c| points[c * dims..(c + 1) * dims].to_vec())
            .collect(),
        sigmas: span.iter().map(|s| radius * s / 8f64.sqrt()).collect(),
    })
}

/// Tile side of the potential computation.
const TILE: usize = 512;

/// `P_i = sum_j exp(-alpha |x_i - x_j|^2)` over the `points` (row-major, `dims` each), each pair
/// once: the tiles `(I, J)`, `J >= I`, of a tile row in parallel, each giving its rows' and its
/// columns' sums, added in tile order. Memory: two values per point per tile row.
pub(crate) fn potentials(points: &[f64], dims: usize, alpha: f64) -> Vec<f64> {
    let n = points.len() / dims;
    let tiles = n.div_ceil(TILE);
    let span = |b: usize| (b * TILE, ((b + 1) * TILE).min(n));
    let mut pot = vec![1.0; n]; // exp(0): each point's own term
    for bi in 0..tiles {
        let (i0, i1) = span(bi);
        let sums: Vec<(Vec<f64>, Vec<f64>)> = (bi..tiles)
            .into_par_iter()
            .map(|bj| {
                let (j0, j1) = span(bj);
                let mut rows = vec![0.0; i1 - i0];
                let mut cols = vec![0.0; j1 - j0];
                for i in i0..i1 {
                    let xi = &points[i * dims..(i + 1) * dims];
                    let from = if bi == bj { i + 1 } else { j0 };
                    let mut acc = 0.0;
                    for j in from..j1 {
                        let xj = &points[j * dims..(j + 1) * dims];
                        let d: f64 = xi.iter().zip(xj).map(|(a, b)| (a - b) * (a - b)).sum();
                        let e = (-alpha * d).exp();
                        acc += e;
                        cols[j - j0] += e;
                    }
                    rows[i - i0] = acc;
                }
                (rows, cols)
            })
            .collect();
        for (k, (rows, cols)) in sums.into_iter().enumerate() {
            let (j0, _) = span(bi + k);
            for (p, r) in pot[i0..].iter_mut().zip(rows) {
                *p += r;
            }
            for (p, c) in pot[j0..].iter_mut().zip(cols) {
                *p += c;
            }
        }
    }
    pot
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn tiled_potentials_equal_the_direct_sums() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        for (n, dims) in [(1, 2), (700, 3), (1300, 2)] {
            let pts: Vec<f64> = (0..n * dims).map(|_| rng.random::<f64>()).collect();
            let fast = potentials(&pts, dims, 16.0);
            for i in 0..n {
                let xi = &pts[i * dims..(i + 1) * dims];
                let direct: f64 = pts
                    .chunks_exact(dims)
                    .map(|xj| {
                        let d: f64 = xi.iter().zip(xj).map(|(a, b)| (a - b) * (a - b)).sum();
                        (-16.0 * d).exp()
                    })
                    .sum();
                assert!(
                    (fast[i] - direct).abs() < 1e-12 * direct,
                    "{n} {i}: {} vs {direct}",
                    fast[i]
                );
            }
        }
    }
}
