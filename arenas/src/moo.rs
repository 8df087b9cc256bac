//! Multi-objective test problems with known Pareto fronts: ZDT1, ZDT2, ZDT3 (Zitzler, Deb and
//! Thiele 2000) and DTLZ2 (Deb, Thiele, Laumanns and Zitzler 2002), every objective minimised,
//! every variable in `[0, 1]`.

use std::f64::consts::{FRAC_PI_2, PI};

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{ArenaError, Objectives};

/// What is known of a test problem's true Pareto front: samples of it (for pictures) and, where
/// a closed form exists, its hypervolume.
pub trait KnownFront {
    /// About `samples` points of the true Pareto front (at least two), each a vector of the
    /// objectives, in increasing order of the first objective for two objectives.
    fn true_front(&self, samples: usize) -> Vec<Vec<f64>>;

    /// The hypervolume the true front dominates within the box below `reference` (every
    /// objective minimised), when it is known in closed form for that reference point; `None`
    /// otherwise.
    fn true_hypervolume(&self, reference: &[f64]) -> Option<f64>;
}

/// Which of the ZDT problems.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ZdtKind {
    /// Convex front `f2 = 1 - sqrt(f1)`.
    Zdt1,
    /// Concave front `f2 = 1 - f1^2`.
    Zdt2,
    /// Five disconnected pieces of `f2 = 1 - sqrt(f1) - f1 sin(10 pi f1)`.
    Zdt3,
}

impl ZdtKind {
    /// `"ZDT1"`, `"ZDT2"` or `"ZDT3"`.
    pub fn name(self) -> &'static str {
        match self {
            ZdtKind::Zdt1 => "ZDT1",
            ZdtKind::Zdt2 => "ZDT2",
            ZdtKind::Zdt3 => "ZDT3",
        }
    }
}

/// ZDT1, ZDT2 or ZDT3 in `variables` variables of `[0, 1]` (30 in the original): two objectives,
/// both minimised, `f1 = x1` and `f2 = g h(f1, g)` with `g = 1 + 9 (x2 + ... + xn) / (n - 1)`;
/// the Pareto front is `g = 1` (`x2 = ... = xn = 0`).
///
/// ```
/// use animat_arenas::{KnownFront, Objectives, Zdt, ZdtKind};
/// use rand::SeedableRng;
///
/// let zdt1 = Zdt::new(ZdtKind::Zdt1, 30).unwrap();
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
/// let mut f = [0.0; 2];
/// let mut x = vec![0.0; 30];
/// x[0] = 0.25;
/// zdt1.evaluate_into(&x[..], &mut rng, &mut f).unwrap();
/// assert_eq!(f, [0.25, 0.5]); // on the front: 1 - sqrt(0.25)
/// // Against (1.1, 1.1): 1.21 - 1/3.
/// let hv = zdt1.true_hypervolume(&[1.1, 1.1]).unwrap();
/// assert!((hv - 0.876_666_666_666_666_7).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Zdt {
    /// Which problem.
    pub kind: ZdtKind,
    /// Number of variables `n` (at least 2).
    pub variables: usize,
}

/// The `f1` intervals of ZDT3's five pieces of front (where `1 - sqrt(f1) - f1 sin(10 pi f1)` is
/// not dominated), as pymoo and the jMetal front files give them.
pub const ZDT3_PIECES: [(f64, f64); 5] = [
    (0.0, 0.083_001_534_9),
    (0.182_228_780, 0.257_762_363_4),
    (0.409_313_674_8, 0.453_882_104_1),
    (0.618_396_794_4, 0.652_511_703_8),
    (0.823_331_798_3, 0.851_832_865_4),
];

/// The box of every variable of the ZDT and DTLZ problems.
pub const UNIT_BOX: (f64, f64) = (0.0, 1.0);

/// Refuses a candidate of the wrong length or with a value outside `[0, 1]`.
fn in_unit_box(x: &[f64], variables: usize, what: &str) -> Result<(), ArenaError> {
    if x.len() != variables {
        return Err(ArenaError::Candidate(format!(
            "{} values for {what} with {variables} variables",
            x.len()
        )));
    }
    match x.iter().position(|v| !(0.0..=1.0).contains(v)) {
        Some(i) => Err(ArenaError::Candidate(format!(
            "{what}: variable {} = {} is outside [0, 1]",
            i + 1,
            x[i]
        ))),
        None => Ok(()),
    }
}

/// Refuses an output buffer that does not hold `count` objectives.
fn fits(out: &[f64], count: usize, what: &str) -> Result<(), ArenaError> {
    if out.len() == count {
        Ok(())
    } else {
        Err(ArenaError::Candidate(format!(
            "room for {} objectives, but {what} has {count}",
            out.len()
        )))
    }
}

impl Zdt {
    /// The problem `kind` in `variables` variables; refuses fewer than 2.
    pub fn new(kind: ZdtKind, variables: usize) -> Result<Self, ArenaError> {
        if variables < 2 {
            return Err(ArenaError::Candidate(format!(
                "{} needs at least 2 variables, not {variables}",
                kind.name()
            )));
        }
        Ok(Self { kind, variables })
    }

    /// `h(f1, g)`, so that `f2 = g h`.
    #[inline]
    fn h(&self, f1: f64, g: f64) -> f64 {
        let r = f1 / g;
        match self.kind {
            ZdtKind::Zdt1 => 1.0 - r.sqrt(),
            ZdtKind::Zdt2 => 1.0 - r * r,
            ZdtKind::Zdt3 => 1.0 - r.sqrt() - r * (10.0 * PI * f1).sin(),
        }
    }
}

impl Objectives<[f64]> for Zdt {
    fn count(&self) -> usize {
        2
    }

    fn label(&self) -> String {
        format!("{} with {} variables", self.kind.name(), self.variables)
    }

    #[inline]
    fn evaluate_into<R: Rng + ?Sized>(
        &self,
        x: &[f64],
        _rng: &mut R,
        out: &mut [f64],
    ) -> Result<(), ArenaError> {
        fits(out, 2, "ZDT")?;
        in_unit_box(x, self.variables, "ZDT")?;
        let f1 = x[0];
        let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (self.variables - 1) as f64;
        out[0] = f1;
        out[1] = g * self.h(f1, g);
        Ok(())
    }
}

impl KnownFront for Zdt {
    fn true_front(&self, samples: usize) -> Vec<Vec<f64>> {
        let samples = samples.max(2);
        let on = |f1: f64| vec![f1, self.h(f1, 1.0)];
        match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt2 => (0..samples)
                .map(|i| on(i as f64 / (samples - 1) as f64))
                .collect(),
            ZdtKind::Zdt3 => {
                let each = samples.div_ceil(ZDT3_PIECES.len()).max(2);
                ZDT3_PIECES
                    .iter()
                    .flat_map(|&(a, b)| {
                        (0..each).map(move |i| a + (b - a) * i as f64 / (each - 1) as f64)
                    })
                    .map(on)
                    .collect()
            }
        }
    }

    fn true_hypervolume(&self, r: &[f64]) -> Option<f64> {
        // The front spans f1 in [0, 1] and f2 in [0, 1]: for r >= (1, 1) the dominated area is
        // the box less the area under the front, the integral of h from 0 to 1.
        let [r1, r2] = *r else { return None };
        let under = match self.kind {
            ZdtKind::Zdt1 => 1.0 / 3.0, // int 1 - sqrt(x) = 1 - 2/3
            ZdtKind::Zdt2 => 2.0 / 3.0, // int 1 - x^2 = 1 - 1/3
            ZdtKind::Zdt3 => return None,
        };
        (r1 >= 1.0 && r2 >= 1.0).then_some(r1 * r2 - under)
    }
}

/// DTLZ2 in `variables` variables of `[0, 1]` with `objectives` objectives `M`, all minimised:
/// with `g = sum over i >= M of (x_i - 0.5)^2` and `t_i = x_i pi / 2`,
/// `f_1 = (1 + g) cos t_1 ... cos t_{M-1}`, `f_m = (1 + g) cos t_1 ... cos t_{M-m} sin t_{M-m+1}`.
/// The Pareto front is the part of the unit sphere in the positive orthant (`g = 0`); the usual
/// size is `M + 9` variables.
///
/// ```
/// use animat_arenas::{Dtlz2, KnownFront};
///
/// let d = Dtlz2::new(12, 3).unwrap();
/// // Against (1.1, 1.1, 1.1): the box less an eighth of the unit ball.
/// let hv = d.true_hypervolume(&[1.1, 1.1, 1.1]).unwrap();
/// assert!((hv - (1.331 - std::f64::consts::PI / 6.0)).abs() < 1e-12);
/// for p in d.true_front(50) {
///     assert!((p.iter().map(|f| f * f).sum::<f64>() - 1.0).abs() < 1e-12);
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dtlz2 {
    /// Number of variables `n` (at least `objectives`).
    pub variables: usize,
    /// Number of objectives `M` (at least 2).
    pub objectives: usize,
}

impl Dtlz2 {
    /// DTLZ2 with `variables` variables and `objectives` objectives; refuses fewer than 2
    /// objectives or fewer variables than objectives.
    pub fn new(variables: usize, objectives: usize) -> Result<Self, ArenaError> {
        if objectives < 2 || variables < objectives {
            return Err(ArenaError::Candidate(format!(
                "DTLZ2 needs at least 2 objectives and as many variables: {variables} variables, \
                 {objectives} objectives"
            )));
        }
        Ok(Self {
            variables,
            objectives,
        })
    }
}

impl Objectives<[f64]> for Dtlz2 {
    fn count(&self) -> usize {
        self.objectives
    }

    fn label(&self) -> String {
        format!(
            "DTLZ2 with {} variables and {} objectives",
            self.variables, self.objectives
        )
    }

    fn evaluate_into<R: Rng + ?Sized>(
        &self,
        x: &[f64],
        _rng: &mut R,
        out: &mut [f64],
    ) -> Result<(), ArenaError> {
        let m = self.objectives;
        fits(out, m, "DTLZ2")?;
        in_unit_box(x, self.variables, "DTLZ2")?;
        let g: f64 = x[m - 1..].iter().map(|v| (v - 0.5) * (v - 0.5)).sum();
        // f_k (0-based) = (1 + g) cos t_0 ... cos t_{m-2-k}, times sin t_{m-1-k} unless k = 0.
        for (k, o) in out.iter_mut().enumerate() {
            let cosines = m - 1 - k;
            let mut f = 1.0 + g;
            for &v in &x[..cosines] {
                f *= (v * FRAC_PI_2).cos();
            }
            if k > 0 {
                f *= (x[cosines] * FRAC_PI_2).sin();
            }
            *o = f;
        }
        Ok(())
    }
}

/// The volume of the part of the unit ball of `m` dimensions in the positive orthant:
/// `pi^(m/2) / Gamma(m/2 + 1) / 2^m` (`pi / 4` in the plane, `pi / 6` in space).
pub fn unit_ball_orthant(m: usize) -> f64 {
    // V_0 = 1, V_1 = 2, V_n = V_{n-2} 2 pi / n.
    let mut v = [1.0, 2.0];
    for n in 2..=m {
        v[n % 2] *= 2.0 * PI / n as f64;
    }
    v[m % 2] / 2f64.powi(m as i32)
}

impl KnownFront for Dtlz2 {
    /// The points of the simplex lattice of `M` objectives and `p` divisions (`p` the least
    /// giving at least `samples` points), projected onto the unit sphere.
    fn true_front(&self, samples: usize) -> Vec<Vec<f64>> {
        let m = self.objectives;
        let lattice = |p: usize| {
            let mut out = Vec::new();
            let mut point = vec![0usize; m];
            simplex(&mut point, 0, p, &mut out);
            out
        };
        let mut p = 1;
        while lattice(p).len() < samples.max(2) {
            p += 1;
        }
        lattice(p)
            .into_iter()
            .map(|w| {
                let norm = w.iter().map(|&a| (a * a) as f64).sum::<f64>().sqrt();
                w.iter().map(|&a| a as f64 / norm).collect()
            })
            .collect()
    }

    fn true_hypervolume(&self, r: &[f64]) -> Option<f64> {
        // For a reference point at or beyond 1 in every objective, a point of the box is
        // dominated exactly when it lies outside the open unit ball.
        (r.len() == self.objectives && r.iter().all(|&v| v >= 1.0))
            .then(|| r.iter().product::<f64>() - unit_ball_orthant(self.objectives))
    }
}

/// Every way of writing `left` as the sum of the coordinates `at..` of `point`, into `out`.
fn simplex(point: &mut Vec<usize>, at: usize, left: usize, out: &mut Vec<Vec<usize>>) {
    if at + 1 == point.len() {
        point[at] = left;
        out.push(point.clone());
        return;
    }
    for a in 0..=left {
        point[at] = a;
        simplex(point, at + 1, left - a, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn rng() -> rand_xoshiro::Xoshiro256PlusPlus {
        rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3)
    }

    #[test]
    fn zdt_values_by_hand() {
        let mut f = [0.0; 2];
        let mut x = vec![0.0; 11];
        x[0] = 0.36;
        x[1] = 1.0; // g = 1 + 9 / 10 = 1.9
        let z1 = Zdt::new(ZdtKind::Zdt1, 11).unwrap();
        z1.evaluate_into(&x[..], &mut rng(), &mut f).unwrap();
        assert_eq!(f[0], 0.36);
        assert!((f[1] - 1.9 * (1.0 - (0.36f64 / 1.9).sqrt())).abs() < 1e-15);
        let z2 = Zdt::new(ZdtKind::Zdt2, 11).unwrap();
        z2.evaluate_into(&x[..], &mut rng(), &mut f).unwrap();
        assert!((f[1] - 1.9 * (1.0 - (0.36f64 / 1.9).powi(2))).abs() < 1e-15);
        let z3 = Zdt::new(ZdtKind::Zdt3, 11).unwrap();
        z3.evaluate_into(&x[..], &mut rng(), &mut f).unwrap();
        let r = 0.36 / 1.9;
        let want = 1.9 * (1.0 - f64::sqrt(r) - r * (10.0 * PI * 0.36).sin());
        assert!((f[1] - want).abs() < 1e-14);
        // Outside the box, of the wrong length, or with no room for two objectives: refused.
        x[3] = 1.5;
        let e = z1.evaluate_into(&x[..], &mut rng(), &mut f).unwrap_err();
        assert!(e.to_string().contains("variable 4 = 1.5"), "{e}");
        assert!(z1.evaluate_into(&x[..5], &mut rng(), &mut f).is_err());
        assert!(z1.evaluate_into(&x[..], &mut rng(), &mut [0.0; 3]).is_err());
        assert!(Zdt::new(ZdtKind::Zdt1, 1).is_err());
        assert_eq!(z1.label(), "ZDT1 with 11 variables");
    }

    #[test]
    fn zdt_fronts_are_what_g_equal_one_gives() {
        for kind in [ZdtKind::Zdt1, ZdtKind::Zdt2, ZdtKind::Zdt3] {
            let z = Zdt::new(kind, 30).unwrap();
            let front = z.true_front(100);
            assert!(front.len() >= 100, "{kind:?}");
            let mut x = vec![0.0; 30];
            let mut f = [0.0; 2];
            for p in &front {
                x[0] = p[0];
                z.evaluate_into(&x[..], &mut rng(), &mut f).unwrap();
                assert!((f[1] - p[1]).abs() < 1e-15, "{kind:?} at {p:?}");
            }
            // In increasing f1 and decreasing f2: mutually non-dominated (ZDT3's pieces begin
            // where the previous one ends, to the 1e-10 its rounded bounds give).
            for w in front.windows(2) {
                assert!(
                    w[0][0] < w[1][0] && w[0][1] > w[1][1] - 1e-9,
                    "{kind:?}: {w:?}"
                );
            }
        }
        let hv = Zdt::new(ZdtKind::Zdt2, 30)
            .unwrap()
            .true_hypervolume(&[1.1, 1.1])
            .unwrap();
        assert!((hv - (1.21 - 2.0 / 3.0)).abs() < 1e-15, "{hv}");
        assert_eq!(
            Zdt::new(ZdtKind::Zdt3, 30)
                .unwrap()
                .true_hypervolume(&[1.1, 1.1]),
            None
        );
        assert_eq!(
            Zdt::new(ZdtKind::Zdt1, 30)
                .unwrap()
                .true_hypervolume(&[0.9, 1.1]),
            None
        );
    }

    #[test]
    fn dtlz2_values_by_hand() {
        let d = Dtlz2::new(5, 3).unwrap();
        let x = [0.5, 1.0 / 3.0, 0.5, 0.5, 1.0]; // g = 0.25
        let mut f = [0.0; 3];
        d.evaluate_into(&x[..], &mut rng(), &mut f).unwrap();
        let (t0, t1) = (0.5 * FRAC_PI_2, 1.0 / 3.0 * FRAC_PI_2);
        let want = [
            1.25 * t0.cos() * t1.cos(),
            1.25 * t0.cos() * t1.sin(),
            1.25 * t0.sin(),
        ];
        for k in 0..3 {
            assert!((f[k] - want[k]).abs() < 1e-15, "{f:?} vs {want:?}");
        }
        // The front (g = 0) lies on the unit sphere.
        let x = [0.2, 0.7, 0.5, 0.5, 0.5];
        d.evaluate_into(&x[..], &mut rng(), &mut f).unwrap();
        assert!((f.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-15);
        assert!(Dtlz2::new(2, 3).is_err());
        assert!(Dtlz2::new(5, 1).is_err());
        assert!(d.evaluate_into(&x[..], &mut rng(), &mut [0.0; 2]).is_err());
    }

    #[test]
    fn orthant_volumes_and_lattices() {
        assert!((unit_ball_orthant(2) - PI / 4.0).abs() < 1e-15);
        assert!((unit_ball_orthant(3) - PI / 6.0).abs() < 1e-15);
        assert!((unit_ball_orthant(4) - PI * PI / 32.0).abs() < 1e-15);
        assert_eq!(unit_ball_orthant(1), 1.0);
        // p = 12 divisions of 3 objectives: C(14, 2) = 91 points.
        assert_eq!(Dtlz2::new(12, 3).unwrap().true_front(91).len(), 91);
        assert_eq!(Dtlz2::new(12, 3).unwrap().true_front(92).len(), 105);
        let hv = Dtlz2::new(12, 2)
            .unwrap()
            .true_hypervolume(&[2.0, 1.5])
            .unwrap();
        assert!((hv - (3.0 - PI / 4.0)).abs() < 1e-15, "{hv}");
    }
}
