//! The walker's Mamdani posture controller (the PGRL walker paper): per axis (x, y) the ZMP error `e` and its
//! change `de`, each with N, Z, P triangles; the servo displacement with five triangles NB, NS,
//! Z, PS, PB; centroid. The rule table per axis is the paper's Table I:
//!
//! | e \ de | N | Z | P |
//! |---|---|---|---|
//! | N | NB | NS | Z |
//! | Z | NS | Z | PS |
//! | P | Z | PS | PB |
//!
//! The ten output cores (x's five, then y's five) are what PGRL tunes: a core's move shifts its
//! whole triangle (its half-width is kept) and the cores of an axis are kept ordered.

use crate::fuzzy::{Engine, FuzzySystem, Mf, Output, Rule, Term, Variable};
use crate::{Error, Result};

/// Ranges of the posture controller, derived from the walker's traces: with the controller's
/// output held at zero, 100 strides from rest at each step length of the curriculum (1 to 9 cm),
/// over poses 2 and 3 (where it acts), both axes pooled, the 95th percentiles of `|e|` and of
/// `|de|` (per 10 ms sample) are 22 mm and 2.8 mm: `e` spans 2 cm and `de` 3 mm, so that both
/// inputs use their three terms over the traces they see.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PostureRanges {
    /// ZMP error range `[-e, e]`, m.
    pub error: f64,
    /// Error change per sample range `[-de, de]`, m.
    pub change: f64,
    /// Servo displacement range `[-u, u]`, m: the ankle's shift of the centre of pressure (ours:
    /// 6 cm, half the sole's width; the untuned table's `u / 2` cores then leave the walker
    /// wobbling at 9 cm steps).
    pub output: f64,
}

impl Default for PostureRanges {
    fn default() -> Self {
        Self {
            error: 0.02,
            change: 0.003,
            output: 0.06,
        }
    }
}

/// The untuned cores: `[-u, -u/2, 0, u/2, u]` per axis.
pub fn untuned_cores(r: &PostureRanges) -> [f64; 10] {
    let u = r.output;
    let a = [-u, -u / 2.0, 0.0, u / 2.0, u];
    [a[0], a[1], a[2], a[3], a[4], a[0], a[1], a[2], a[3], a[4]]
}

/// Clamps cores into the output range and keeps each axis's five in order.
pub fn order_cores(cores: &mut [f64], r: &PostureRanges) {
    for axis in cores.chunks_mut(5) {
        let mut lo = -r.output;
        for c in axis.iter_mut() {
            *c = c.clamp(lo, r.output);
            lo = *c;
        }
    }
}

fn tri(name: &str, b: f64, half: f64) -> Term {
    Term {
        name: name.into(),
        mf: Mf::Triangle {
            a: b - half,
            b,
            c: b + half,
        },
    }
}

/// The posture controller with the given ten cores (inputs `ex, dex, ey, dey`; outputs `ux, uy`).
pub fn posture_system(cores: &[f64], r: &PostureRanges) -> Result<FuzzySystem> {
    if cores.len() != 10 {
        return Err(Error::Other(format!(
            "posture controller: {} cores, expected 10",
            cores.len()
        )));
    }
    let mut sys = FuzzySystem::mamdani("posture");
    let three = |name: &str, w: f64| Variable {
        name: name.into(),
        range: (-w, w),
        terms: vec![tri("N", -w, w), tri("Z", 0.0, w), tri("P", w, w)],
    };
    for axis in ["x", "y"] {
        sys.inputs.push(three(&format!("e{axis}"), r.error));
        sys.inputs.push(three(&format!("de{axis}"), r.change));
    }
    let half = r.output / 2.0;
    for (k, axis) in ["x", "y"].iter().enumerate() {
        let c = &cores[5 * k..5 * k + 5];
        let names = ["NB", "NS", "Z", "PS", "PB"];
        sys.outputs.push(Output {
            var: Variable {
                name: format!("u{axis}"),
                range: (-r.output - half, r.output + half),
                terms: names.iter().zip(c).map(|(n, &b)| tri(n, b, half)).collect(),
            },
            default: 0.0,
        });
    }
    // Table I: consequent index = e + de (N = 0, Z = 1, P = 2).
    for axis in 0..2 {
        for e in 0..3 {
            for de in 0..3 {
                let mut antecedent = vec![None; 4];
                antecedent[2 * axis] = Some(e);
                antecedent[2 * axis + 1] = Some(de);
                let mut consequent = vec![None; 2];
                consequent[axis] = Some(e + de);
                sys.rules.push(Rule {
                    antecedent,
                    consequent,
                    weight: 1.0,
                    connective: crate::fuzzy::Connective::And,
                });
            }
        }
    }
    Ok(sys)
}

/// A compiled posture controller: `([ex, ey], [dex, dey]) -> [ux, uy]`.
pub struct Posture {
    engine: Engine,
    range: PostureRanges,
}

impl Posture {
    /// Compiles the controller with `cores`.
    pub fn new(cores: &[f64], range: PostureRanges) -> Result<Self> {
        let engine = Engine::new(posture_system(cores, &range)?)
            .map_err(|e| Error::Other(format!("posture controller: {e}")))?;
        Ok(Self { engine, range })
    }

    /// The servo displacement for errors `e` and changes `de` (clamped into the input ranges).
    pub fn act(&mut self, e: [f64; 2], de: [f64; 2]) -> Result<[f64; 2]> {
        let (w, d) = (self.range.error, self.range.change);
        let inputs = [
            e[0].clamp(-w, w),
            de[0].clamp(-d, d),
            e[1].clamp(-w, w),
            de[1].clamp(-d, d),
        ];
        let mut out = [0.0; 2];
        self.engine
            .eval(&inputs, &mut out)
            .map_err(|e| Error::Other(format!("posture controller: {e}")))?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_error_gives_zero_output_and_a_moved_core_changes_it() {
        let r = PostureRanges::default();
        let mut p = Posture::new(&untuned_cores(&r), r).unwrap();
        let u = p.act([0.0; 2], [0.0; 2]).unwrap();
        assert!(u[0].abs() < 1e-12 && u[1].abs() < 1e-12, "{u:?}");
        let (e, de) = ([r.error, -r.error], [r.change, -r.change]);
        let big = p.act(e, de).unwrap();
        assert!(
            big[0] > 0.5 * r.output && big[1] < -0.5 * r.output,
            "{big:?}"
        );
        let mut cores = untuned_cores(&r);
        cores[4] = 0.5 * r.output;
        let mut q = Posture::new(&cores, r).unwrap();
        let less = q.act(e, de).unwrap();
        assert!(less[0] < big[0] - 1e-4 && (less[1] - big[1]).abs() < 1e-12);
    }

    #[test]
    fn cores_stay_ordered_and_in_range() {
        let r = PostureRanges::default();
        let mut c = [0.01, -0.001, -0.002, 0.0, 0.001, 0.0, 0.0, 0.0, 0.0, -1.0];
        order_cores(&mut c, &r);
        for axis in c.chunks(5) {
            assert!(axis.windows(2).all(|w| w[0] <= w[1]), "{c:?}");
            assert!(axis.iter().all(|x| x.abs() <= r.output));
        }
    }
}

#[cfg(test)]
mod walker_tests {
    use super::*;
    use animat_arenas::{Walker, WalkerSpec};
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus as X;

    /// Mean error, falls and median wobble (m, over the strides with one) of 50 strides of 9 cm.
    fn strides(f: &mut dyn FnMut([f64; 2], [f64; 2]) -> [f64; 2]) -> (f64, usize, f64) {
        let w = Walker::new(WalkerSpec::default(), "t").unwrap();
        let mut r = X::seed_from_u64(9);
        let (mut total, mut falls, mut wobble) = (0.0, 0, Vec::new());
        for _ in 0..50 {
            let s = w.stride(0.09, |(e, de)| f(e, de), &mut r, false).unwrap();
            total += s.error;
            falls += usize::from(s.fell);
            wobble.extend(s.wobble);
        }
        (total / 50.0, falls, crate::stats::median(wobble))
    }

    #[test]
    fn at_9_cm_the_untuned_table_does_worse_than_no_output_and_a_gain_steadies_the_body() {
        let zero = strides(&mut |_, _| [0.0; 2]);
        let r = PostureRanges::default();
        let mut p = Posture::new(&untuned_cores(&r), r).unwrap();
        let untuned = strides(&mut |e, de| p.act(e, de).unwrap());
        // A hand-set proportional gain on the error: the ankle moves the body.
        let hand = strides(&mut |e, _| [e[0], e[1]]);
        // The untuned table's gain on de (half the output range per 3 mm of change)
        // fights the servos: more error than the output held at zero: something to tune.
        assert!(
            untuned.0 > 1.05 * zero.0 && untuned.1 == 0,
            "untuned {untuned:?}, zero {zero:?}"
        );
        assert!(
            hand.2 < 0.9 * zero.2 && hand.1 == 0,
            "hand {hand:?}, zero {zero:?}"
        );
    }
}
