//! A sagittal-plane humanoid walking with given hip parameters (the DFQL hip-gait paper, after Huang et al.
//! 2001): seven links, foot and hip trajectories by cubic splines, planar inverse kinematics, the
//! multi-link zero moment point (ZMP), and the hip-parameter task as an [`Environment`].
//!
//! Coordinates: `x` forward, `z` up, metres; the `y` axis points to the robot's left, so a
//! positive pitch `theta` about `y` tilts a link's upper end forward.
//!
//! **ZMP** (the multi-link formula, accelerations from the trajectories):
//!
//! ```text
//! x_zmp = [ sum m_i (z''_i + g) x_i - sum m_i x''_i z_i - sum I_i theta''_i ] / sum m_i (z''_i + g)
//! ```
//!
//! with `(x_i, z_i)` the centre of mass of link `i`, `I_i` its inertia about its centre of mass
//! and `theta_i` its pitch about `y`. The accelerations are central differences of the pose
//! function (step 1e-4 s), sampled every 10 ms.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{ArenaError, Environment, Step};

/// Gravity, m/s^2.
pub const GRAVITY: f64 = 9.81;

/// One link: mass, length, centre of mass and inertia.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Mass, kg.
    pub mass: f64,
    /// Length, m.
    pub length: f64,
    /// Centre of mass as a fraction of the length from the proximal end (0.5 = the middle).
    #[serde(default = "half")]
    pub com: f64,
    /// Inertia about the centre of mass, kg m^2; absent = a uniform rod, `m L^2 / 12`.
    #[serde(default)]
    pub inertia: Option<f64>,
}

fn half() -> f64 {
    0.5
}

impl Link {
    fn rod(mass: f64, length: f64) -> Self {
        Self {
            mass,
            length,
            com: 0.5,
            inertia: None,
        }
    }

    /// The inertia about the centre of mass.
    pub fn inertia(&self) -> f64 {
        self.inertia
            .unwrap_or(self.mass * self.length * self.length / 12.0)
    }
}

/// The robot: torso, two thighs, two shanks, two feet (legs alike).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanoidRobot {
    /// Torso; its centre of mass is `com * length` above the hip.
    pub torso: Link,
    /// Thigh (hip to knee).
    pub thigh: Link,
    /// Shank (knee to ankle).
    pub shank: Link,
    /// Foot; its length is heel + toe, its centre of mass midway between heel and toe at half
    /// the ankle height.
    pub foot: Link,
    /// Height of the ankle joint above the sole, m.
    pub ankle_height: f64,
    /// Heel behind the ankle, m.
    pub heel: f64,
    /// Toe ahead of the ankle, m.
    pub toe: f64,
}

impl Default for HumanoidRobot {
    /// The issue's defaults: thigh 0.40 m / 3 kg, shank 0.40 m / 2 kg, ankle height 0.10 m,
    /// foot 1 kg (heel 0.10 m, toe 0.13 m), torso 10 kg with its centre 0.20 m above the hip.
    fn default() -> Self {
        Self {
            torso: Link::rod(10.0, 0.40),
            thigh: Link::rod(3.0, 0.40),
            shank: Link::rod(2.0, 0.40),
            foot: Link::rod(1.0, 0.23),
            ankle_height: 0.10,
            heel: 0.10,
            toe: 0.13,
        }
    }
}

fn layout(file: &str, field: &str, value: f64, reason: &str) -> ArenaError {
    // `{:?}` writes 1e-300 as such, not as 300 digits.
    ArenaError::layout(file, field, format!("{value:?}"), reason)
}

/// Footsteps a terrain file may list (`heights`): every one is walked at the four corners of the
/// parameter square when the task is built.
pub const TERRAIN_STEPS: usize = 1000;

/// The shortest ZMP sampling period `gait.sample`, s (0.1 ms; at most 10^5 samples a cycle).
pub const MIN_SAMPLE: f64 = 1e-4;

impl HumanoidRobot {
    /// Reads a robot file (TOML) and checks its own fields (whether it can walk a gait is
    /// [`HipTask::new`]'s check). Errors name the file, the field, its line and the value.
    pub fn load(path: &std::path::Path) -> Result<Self, ArenaError> {
        crate::files::load_toml(path, |r: &Self, file| r.check(file))
    }

    /// Reads a robot from TOML text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ArenaError> {
        crate::files::parse_toml(text, file, |r: &Self| r.check(file))
    }

    /// Refuses non-positive or implausible masses and lengths, naming the field.
    pub fn check(&self, file: &str) -> Result<(), ArenaError> {
        for (name, l) in [
            ("torso", &self.torso),
            ("thigh", &self.thigh),
            ("shank", &self.shank),
            ("foot", &self.foot),
        ] {
            if !(l.mass > 0.0 && l.mass <= 1000.0) {
                return Err(layout(
                    file,
                    &format!("{name}.mass"),
                    l.mass,
                    "must be in (0, 1000] kg",
                ));
            }
            if !(l.length > 0.0 && l.length <= 3.0) {
                return Err(layout(
                    file,
                    &format!("{name}.length"),
                    l.length,
                    "must be in (0, 3] m",
                ));
            }
            if !(0.0..=1.0).contains(&l.com) {
                return Err(layout(
                    file,
                    &format!("{name}.com"),
                    l.com,
                    "must be in [0, 1]",
                ));
            }
            if let Some(i) = l.inertia
                && !(0.0..=1000.0).contains(&i)
            {
                return Err(layout(
                    file,
                    &format!("{name}.inertia"),
                    i,
                    "must be in [0, 1000] kg m^2",
                ));
            }
        }
        for (name, v) in [
            ("ankle_height", self.ankle_height),
            ("heel", self.heel),
            ("toe", self.toe),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(layout(file, name, v, "must be in (0, 1] m"));
            }
        }
        Ok(())
    }

    /// Whether the robot can walk `gait`: refused naming `file`'s gait field (the experiment's
    /// `[task.gait]`) and the robot's legs, the robot being `robot` (`the robot`, or its file).
    pub fn fits(&self, gait: &Gait, file: &str, robot: &str) -> Result<(), ArenaError> {
        // The farthest the hip gets from an ankle: a step length ahead of it at the highest hip.
        let need = gait.step_length.hypot(gait.h_max - self.ankle_height);
        let leg = self.thigh.length + self.shank.length;
        if leg <= need {
            return Err(layout(
                file,
                "gait.step_length",
                gait.step_length,
                &format!(
                    "the legs of {robot} (thigh.length {} m + shank.length {} m = {leg} m) are \
                     too short for the gait: the hip is up to {need:.4} m from an ankle (step \
                     length {} m, hip height h_max {} m, ankle height {} m)",
                    self.thigh.length,
                    self.shank.length,
                    gait.step_length,
                    gait.h_max,
                    self.ankle_height
                ),
            ));
        }
        if self.thigh.length + gait.h_min - self.ankle_height <= self.shank.length
            || self.shank.length + gait.h_min - self.ankle_height <= self.thigh.length
        {
            return Err(layout(
                file,
                "gait.h_min",
                gait.h_min,
                &format!(
                    "the hip cannot come that close to the ankle: the thigh.length ({} m) and \
                     shank.length ({} m) of {robot} are too different for this lowest hip height",
                    self.thigh.length, self.shank.length
                ),
            ));
        }
        Ok(())
    }
}

/// The walking pattern (Huang et al. 2001) apart from the two hip parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gait {
    /// Step length Ds, m.
    pub step_length: f64,
    /// Step period Tc, s (one walking cycle).
    pub period: f64,
    /// Double support Td, s.
    pub double_support: f64,
    /// Highest swing ankle above its rest height, m, at mid swing.
    pub swing_height: f64,
    /// Hip height in mid single support, m.
    pub h_max: f64,
    /// Hip height in mid double support, m.
    pub h_min: f64,
    /// ZMP sampling period, s.
    pub sample: f64,
    /// Toe-off angle `q_b`, rad (0 = the foot flat, the default): in double support the rear
    /// foot rotates about its toe from flat to `q_b` (heel up), after Huang et al. 2001.
    pub toe_off: f64,
    /// Heel-strike angle `q_f`, rad (0 = flat, the default): the swing foot lands on its heel
    /// with the toe `q_f` up and rotates about the heel to flat in the next double support.
    pub heel_strike: f64,
}

impl Default for Gait {
    fn default() -> Self {
        Self {
            step_length: 0.40,
            period: 0.9,
            double_support: 0.18,
            swing_height: 0.08,
            h_max: 0.70,
            h_min: 0.68,
            sample: 0.01,
            toe_off: 0.0,
            heel_strike: 0.0,
        }
    }
}

impl Gait {
    /// Checks the values; `file` names the file in errors.
    pub fn check(&self, file: &str) -> Result<(), ArenaError> {
        crate::positive_within(
            file,
            &[
                ("gait.step_length", self.step_length, 2.0, "m"),
                ("gait.period", self.period, 10.0, "s"),
                ("gait.double_support", self.double_support, 10.0, "s"),
                ("gait.swing_height", self.swing_height, 1.0, "m"),
                ("gait.h_max", self.h_max, 3.0, "m"),
                ("gait.h_min", self.h_min, 3.0, "m"),
            ],
        )?;
        if !(self.sample >= MIN_SAMPLE && self.sample.is_finite()) {
            return Err(layout(
                file,
                "gait.sample",
                self.sample,
                &format!("must be at least {MIN_SAMPLE} s"),
            ));
        }
        if self.double_support >= self.period {
            return Err(layout(
                file,
                "gait.double_support",
                self.double_support,
                "must be shorter than the period",
            ));
        }
        if self.h_min > self.h_max {
            return Err(layout(file, "gait.h_min", self.h_min, "must be <= h_max"));
        }
        for (name, v) in [
            ("gait.toe_off", self.toe_off),
            ("gait.heel_strike", self.heel_strike),
        ] {
            if !(0.0..1.0).contains(&v) {
                return Err(layout(file, name, v, "must be in [0, 1) rad"));
            }
        }
        if self.sample > self.period {
            return Err(layout(
                file,
                "gait.sample",
                self.sample,
                "must be <= period",
            ));
        }
        Ok(())
    }
}

/// A periodic cubic spline through knots `(t_k, y_k)` with period `T`: continuous value, first
/// and second derivative everywhere, the wrap from the last knot to the first included. The
/// second derivatives at the knots are solved from the cyclic system
/// `h_{k-1} M_{k-1} + 2 (h_{k-1} + h_k) M_k + h_k M_{k+1} = 6 (s_k - s_{k-1})`, `s_k` the slope of
/// interval `k`.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicSpline {
    t: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
    period: f64,
}

impl PeriodicSpline {
    /// The spline through `knots` (times strictly increasing within `[t_0, t_0 + period)`; at
    /// least two knots).
    #[allow(clippy::needless_range_loop)]
    pub fn new(knots: &[(f64, f64)], period: f64) -> Result<Self, ArenaError> {
        let n = knots.len();
        let bad = |m: &str| Err(ArenaError::Candidate(format!("spline: {m}")));
        if n < 2 {
            return bad("needs at least two knots");
        }
        let t: Vec<f64> = knots.iter().map(|k| k.0).collect();
        let y: Vec<f64> = knots.iter().map(|k| k.1).collect();
        if t.windows(2).any(|w| w[1] <= w[0]) || t[n - 1] >= t[0] + period {
            return bad("knot times must increase within one period");
        }
        let h: Vec<f64> = (0..n)
            .map(|k| {
                if k + 1 < n {
                    t[k + 1] - t[k]
                } else {
                    t[0] + period - t[k]
                }
            })
            .collect();
        let s: Vec<f64> = (0..n).map(|k| (y[(k + 1) % n] - y[k]) / h[k]).collect();
        // Dense cyclic system (a handful of knots): Gaussian elimination with partial pivoting.
        let mut a = vec![vec![0.0; n + 1]; n];
        for k in 0..n {
            let p = (k + n - 1) % n;
            a[k][p] += h[p];
            a[k][k] += 2.0 * (h[p] + h[k]);
            a[k][(k + 1) % n] += h[k];
            a[k][n] = 6.0 * (s[k] - s[p]);
        }
        for c in 0..n {
            let piv = (c..n)
                .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
                .unwrap_or(c);
            a.swap(c, piv);
            if a[c][c].abs() < 1e-300 {
                return bad("singular system");
            }
            for r in 0..n {
                if r != c {
                    let f = a[r][c] / a[c][c];
                    for k in c..=n {
                        a[r][k] -= f * a[c][k];
                    }
                }
            }
        }
        let m = (0..n).map(|k| a[k][n] / a[k][k]).collect();
        Ok(Self { t, y, m, period })
    }

    /// Value, first and second derivative at `time` (any real time; the spline repeats).
    pub fn eval(&self, time: f64) -> (f64, f64, f64) {
        let n = self.t.len();
        let u = self.t[0] + (time - self.t[0]).rem_euclid(self.period);
        let k = (0..n).rev().find(|&k| self.t[k] <= u).unwrap_or(0);
        let (t0, t1) = (
            self.t[k],
            if k + 1 < n {
                self.t[k + 1]
            } else {
                self.t[0] + self.period
            },
        );
        let (y0, y1) = (self.y[k], self.y[(k + 1) % n]);
        let (m0, m1) = (self.m[k], self.m[(k + 1) % n]);
        let h = t1 - t0;
        let (a, b) = (t1 - u, u - t0);
        let v = m0 * a * a * a / (6.0 * h)
            + m1 * b * b * b / (6.0 * h)
            + (y0 / h - m0 * h / 6.0) * a
            + (y1 / h - m1 * h / 6.0) * b;
        let d = -m0 * a * a / (2.0 * h) + m1 * b * b / (2.0 * h) - (y0 / h - m0 * h / 6.0)
            + (y1 / h - m1 * h / 6.0);
        let dd = m0 * a / h + m1 * b / h;
        (v, d, dd)
    }
}

/// One body for the ZMP: mass, inertia, centre of mass, its acceleration and pitch acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Mass, kg.
    pub mass: f64,
    /// Inertia about the centre of mass, kg m^2.
    pub inertia: f64,
    /// Centre of mass `(x, z)`.
    pub pos: (f64, f64),
    /// Its acceleration `(x'', z'')`.
    pub acc: (f64, f64),
    /// Pitch acceleration `theta''` about `y`.
    pub alpha: f64,
}

/// The multi-link ZMP (see the module docs); `None` when the bodies are in free fall or the
/// result is not finite.
pub fn zmp(bodies: &[Body]) -> Option<f64> {
    zmp_on(bodies, 0.0)
}

/// The ZMP on the horizontal plane at height `ground` (the formula with `z_i - ground`).
pub fn zmp_on(bodies: &[Body], ground: f64) -> Option<f64> {
    let (mut num, mut den) = (0.0, 0.0);
    for b in bodies {
        let w = b.mass * (b.acc.1 + GRAVITY);
        num += w * b.pos.0 - b.mass * b.acc.0 * (b.pos.1 - ground) - b.inertia * b.alpha;
        den += w;
    }
    let x = num / den;
    (den > 0.0 && x.is_finite()).then_some(x)
}

/// Planar inverse kinematics of one leg: the absolute angles `(q_thigh, q_shank)` from the
/// downward vertical (positive = the distal end forward) that put the ankle at `ankle` with the
/// hip at `hip`, knee bent forward. An error when out of reach.
pub fn leg_ik(
    hip: (f64, f64),
    ankle: (f64, f64),
    thigh: f64,
    shank: f64,
) -> Result<(f64, f64), ArenaError> {
    let (dx, dz) = (ankle.0 - hip.0, ankle.1 - hip.1);
    let d = dx.hypot(dz);
    if !(d < thigh + shank && d > (thigh - shank).abs() && d.is_finite()) {
        return Err(ArenaError::Candidate(format!(
            "pose out of reach: hip ({:.4}, {:.4}), ankle ({:.4}, {:.4}) are {d:.4} m apart, \
             the leg reaches ({:.4}, {:.4})",
            hip.0,
            hip.1,
            ankle.0,
            ankle.1,
            (thigh - shank).abs(),
            thigh + shank
        )));
    }
    let along = dx.atan2(-dz);
    let beta = ((thigh * thigh + d * d - shank * shank) / (2.0 * thigh * d))
        .clamp(-1.0, 1.0)
        .acos();
    let q1 = along + beta;
    let knee = (hip.0 + thigh * q1.sin(), hip.1 - thigh * q1.cos());
    let q2 = (ankle.0 - knee.0).atan2(-(ankle.1 - knee.1));
    Ok((q1, q2))
}

/// Forward kinematics of one leg: knee and ankle from the hip and the absolute angles.
pub fn leg_fk(hip: (f64, f64), q: (f64, f64), thigh: f64, shank: f64) -> ((f64, f64), (f64, f64)) {
    let knee = (hip.0 + thigh * q.0.sin(), hip.1 - thigh * q.0.cos());
    let ankle = (knee.0 + shank * q.1.sin(), knee.1 - shank * q.1.cos());
    (knee, ankle)
}

/// Where the robot is at one instant: hip, ankles, support.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Hip `(x, z)`.
    pub hip: (f64, f64),
    /// Ankles of leg 0 and leg 1.
    pub ankles: [(f64, f64); 2],
    /// Pitches of the feet of leg 0 and leg 1 about `y`, rad (positive = toe down; 0 = flat).
    pub feet: [f64; 2],
}

/// The point of a foot at `(along, down)` in the foot's frame (`along` forward from the ankle,
/// `down` below it) when the ankle is at `ankle` and the foot pitched by `pitch`.
pub fn foot_point(ankle: (f64, f64), pitch: f64, along: f64, down: f64) -> (f64, f64) {
    let (s, c) = pitch.sin_cos();
    (
        ankle.0 + along * c - down * s,
        ankle.1 - along * s - down * c,
    )
}

/// The walking pattern of one pair of hip parameters: hip x and height splines, the ankles.
#[derive(Clone, Debug)]
pub struct Walk {
    gait: Gait,
    hip_x: PeriodicSpline,
    hip_z: PeriodicSpline,
    ankle_height: f64,
    heel: f64,
    toe: f64,
    ground: Vec<f64>,
}

impl Walk {
    /// The pattern for `Xed` (hip ahead of the rear ankle when double support begins) and `Xsd`
    /// (hip behind the front ankle when it ends). Hip x is `Ds t / Tc` plus a periodic cubic
    /// spline through the knots `Xed` at `0`, `Ds - Xsd - Ds Td / Tc` at `Td`: so it passes
    /// `k Ds + Xed` at `k Tc` and `(k+1) Ds - Xsd` at `k Tc + Td` and is C2 everywhere.
    pub fn new(gait: &Gait, ankle_height: f64, xed: f64, xsd: f64) -> Result<Self, ArenaError> {
        let (ds, tc, td) = (gait.step_length, gait.period, gait.double_support);
        let hip_x = PeriodicSpline::new(&[(0.0, xed), (td, ds - xsd - ds * td / tc)], tc)?;
        let hip_z = PeriodicSpline::new(
            &[(0.5 * td, gait.h_min), (td + 0.5 * (tc - td), gait.h_max)],
            tc,
        )?;
        Ok(Self {
            gait: gait.clone(),
            hip_x,
            hip_z,
            ankle_height,
            heel: 0.0,
            toe: 0.0,
            ground: Vec::new(),
        })
    }

    /// The same walk with feet reaching `heel` behind and `toe` ahead of the ankle: the points a
    /// foot rotates about at toe-off and heel-strike (see [`Gait::toe_off`]). Without it they
    /// are the point below the ankle.
    pub fn with_feet(mut self, heel: f64, toe: f64) -> Self {
        self.heel = heel;
        self.toe = toe;
        self
    }

    /// The same walk on uneven ground: footstep `k` (at `k Ds`) stands `heights[k mod n]` m
    /// high (none = flat).
    pub fn on_ground(mut self, heights: &[f64]) -> Self {
        self.ground = heights.to_vec();
        self
    }

    /// The height of footstep `k`.
    pub fn ground(&self, k: i64) -> f64 {
        if self.ground.is_empty() {
            0.0
        } else {
            self.ground[k.rem_euclid(self.ground.len() as i64) as usize]
        }
    }

    /// The hip's ground offset: in step `k` it moves from the mean height of footsteps `k` and
    /// `k + 1` to that of `k + 1` and `k + 2` by a minimum-jerk curve (C2, ours).
    fn lift(&self, t: f64) -> f64 {
        if self.ground.is_empty() {
            return 0.0;
        }
        let (k, tau) = self.step_of(t);
        let a = 0.5 * (self.ground(k) + self.ground(k + 1));
        let b = 0.5 * (self.ground(k + 1) + self.ground(k + 2));
        let s = tau / self.gait.period;
        a + (b - a) * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
    }

    /// The hip `(x, z)` at time `t`.
    pub fn hip(&self, t: f64) -> (f64, f64) {
        let g = &self.gait;
        (
            g.step_length * t / g.period + self.hip_x.eval(t).0,
            self.hip_z.eval(t).0 + self.lift(t),
        )
    }

    /// The step `k` that time `t` is in, and the time into it.
    fn step_of(&self, t: f64) -> (i64, f64) {
        let k = (t / self.gait.period).floor();
        (k as i64, t - k * self.gait.period)
    }

    /// The rear foot of step `k` at `s` in `[0, 1]` of double support: it rotates about its
    /// toe (on footstep `k`) from flat to the toe-off angle. Ankle and pitch.
    fn toe_off(&self, k: i64, s: f64) -> ((f64, f64), f64) {
        let q = self.gait.toe_off * min_jerk(s);
        if q == 0.0 {
            // Flat: exactly above the footstep (no rounding through the toe).
            let x = k as f64 * self.gait.step_length;
            return ((x, self.ankle_height + self.ground(k)), 0.0);
        }
        let toe = (k as f64 * self.gait.step_length + self.toe, self.ground(k));
        let a = foot_point((0.0, 0.0), q, self.toe, self.ankle_height);
        ((toe.0 - a.0, toe.1 - a.1), q)
    }

    /// The front foot of step `k` at `s` in `[0, 1]` of double support: it rotates about its
    /// heel (on footstep `k + 1`) from the heel-strike angle (toe up) to flat.
    fn heel_strike(&self, k: i64, s: f64) -> ((f64, f64), f64) {
        let q = -self.gait.heel_strike * (1.0 - min_jerk(s));
        if q == 0.0 {
            let x = k as f64 * self.gait.step_length + self.gait.step_length;
            return ((x, self.ankle_height + self.ground(k + 1)), 0.0);
        }
        let heel = (
            (k + 1) as f64 * self.gait.step_length - self.heel,
            self.ground(k + 1),
        );
        let a = foot_point((0.0, 0.0), q, -self.heel, self.ankle_height);
        ((heel.0 - a.0, heel.1 - a.1), q)
    }

    /// The pose at time `t`. In step `k` (from `k Tc`), the rear foot (leg `k mod 2`) stands at
    /// `k Ds` and the front foot at `(k+1) Ds`. In double support the rear foot rotates about
    /// its toe to the toe-off angle and the front foot about its heel from the heel-strike angle
    /// to flat (both by a minimum-jerk curve in the angle; flat when the angles are 0, the
    /// default). After double support the rear foot swings from its toe-off pose to its
    /// heel-strike pose at `(k+2) Ds`: ankle x, z and the pitch by a minimum-jerk curve, plus
    /// `64 s^3 (1-s)^3` times the swing height in z (zero velocity and acceleration at lift-off
    /// and touch-down).
    pub fn pose(&self, t: f64) -> Pose {
        let g = &self.gait;
        let (k, tau) = self.step_of(t);
        let td = g.double_support;
        let (swing, swing_pitch) = if tau <= td {
            self.toe_off(k, tau / td)
        } else {
            let s = (tau - td) / (g.period - td);
            let mj = min_jerk(s);
            let lift = 64.0 * (s * (1.0 - s)).powi(3);
            let (a, qa) = self.toe_off(k, 1.0);
            let (b, qb) = self.heel_strike(k + 1, 0.0);
            if qa == 0.0 && qb == 0.0 {
                // Flat feet: the same numbers as before the foot angles existed.
                let (g0, g2) = (self.ground(k), self.ground(k + 2));
                let (rear, za) = (k as f64 * g.step_length, self.ankle_height);
                (
                    (
                        rear + 2.0 * g.step_length * mj,
                        za + g0 + (g2 - g0) * mj + g.swing_height * lift,
                    ),
                    0.0,
                )
            } else {
                (
                    (
                        a.0 + (b.0 - a.0) * mj,
                        a.1 + (b.1 - a.1) * mj + g.swing_height * lift,
                    ),
                    qa + (qb - qa) * mj,
                )
            }
        };
        let (stance, stance_pitch) = self.heel_strike(k, (tau / td).min(1.0));
        let rear_leg = k.rem_euclid(2) as usize;
        let mut ankles = [(0.0, 0.0); 2];
        let mut feet = [0.0; 2];
        ankles[rear_leg] = swing;
        feet[rear_leg] = swing_pitch;
        ankles[1 - rear_leg] = stance;
        feet[1 - rear_leg] = stance_pitch;
        Pose {
            hip: self.hip(t),
            ankles,
            feet,
        }
    }
}

/// The minimum-jerk curve `10 s^3 - 15 s^4 + 6 s^5` from 0 to 1 (zero velocity and acceleration
/// at both ends).
fn min_jerk(s: f64) -> f64 {
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// The scores of one walking cycle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cycle {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// ZMP x per sample.
    pub zmp: Vec<f64>,
    /// Ideal ZMP x per sample.
    pub ideal: Vec<f64>,
    /// Rear and front edges of the stable region per sample.
    pub region: Vec<(f64, f64)>,
    /// Performance index P: mean |x_zmp - x_ideal|, m.
    pub p: f64,
    /// Smallest signed distance of the ZMP to the stable region's edge (negative outside), m.
    pub margin: f64,
    /// Fraction of samples outside the stable region.
    pub outside: f64,
}

/// The link bodies of the robot at time `t` of `walk` (accelerations by central differences).
pub fn bodies(robot: &HumanoidRobot, walk: &Walk, t: f64) -> Result<Vec<Body>, ArenaError> {
    Ok(bodies_and_pose(robot, walk, t)?.0)
}

/// [`bodies`] and the pose at `t` they were taken from (the middle one of the three poses
/// the differences need).
pub fn bodies_and_pose(
    robot: &HumanoidRobot,
    walk: &Walk,
    t: f64,
) -> Result<(Vec<Body>, Pose), ArenaError> {
    const H: f64 = 1e-4;
    let now = walk.pose(t);
    let at = [
        links(robot, &walk.pose(t - H))?,
        links(robot, &now)?,
        links(robot, &walk.pose(t + H))?,
    ];
    let specs = [
        &robot.torso,
        &robot.thigh,
        &robot.thigh,
        &robot.shank,
        &robot.shank,
        &robot.foot,
        &robot.foot,
    ];
    let bodies = (0..7)
        .map(|i| {
            let d2 = |f: fn(&(f64, f64, f64)) -> f64| {
                (f(&at[2][i]) - 2.0 * f(&at[1][i]) + f(&at[0][i])) / (H * H)
            };
            Body {
                mass: specs[i].mass,
                inertia: specs[i].inertia(),
                pos: (at[1][i].0, at[1][i].1),
                acc: (d2(|l| l.0), d2(|l| l.1)),
                alpha: d2(|l| l.2),
            }
        })
        .collect();
    Ok((bodies, now))
}

/// The seven links' centres `(x, z)` and pitches: torso, thighs, shanks, feet.
fn links(robot: &HumanoidRobot, pose: &Pose) -> Result<[(f64, f64, f64); 7], ArenaError> {
    let (l1, l2) = (robot.thigh.length, robot.shank.length);
    let mut out = [(0.0, 0.0, 0.0); 7];
    let h = pose.hip;
    out[0] = (h.0, h.1 + robot.torso.com * robot.torso.length, 0.0);
    for leg in 0..2 {
        let q = leg_ik(h, pose.ankles[leg], l1, l2)?;
        let (knee, ankle) = leg_fk(h, q, l1, l2);
        let c1 = robot.thigh.com;
        let c2 = robot.shank.com;
        // A leg link pointing down at angle q from the vertical has pitch -q about y.
        out[1 + leg] = (h.0 + c1 * (knee.0 - h.0), h.1 + c1 * (knee.1 - h.1), -q.0);
        out[3 + leg] = (
            knee.0 + c2 * (ankle.0 - knee.0),
            knee.1 + c2 * (ankle.1 - knee.1),
            -q.1,
        );
        let q = pose.feet[leg];
        let c = foot_point(
            ankle,
            q,
            0.5 * (robot.toe - robot.heel),
            0.5 * robot.ankle_height,
        );
        out[5 + leg] = (c.0, c.1, q);
    }
    Ok(out)
}

/// Evaluates one walking cycle (step 0, `[0, Tc)`, every `gait.sample` s) of hip parameters
/// `(xed, xsd)`: the ZMP, the ideal ZMP, the stable region and the scores.
///
/// Ideal ZMP: in double support it moves linearly from the rear foot's toe to the front foot's
/// heel; in single support from the support foot's heel to its toe. Stable region: both feet and
/// the ground between them in double support, the support foot in single support; a foot
/// rotating about its toe (toe-off) or heel (heel-strike) supports only at that point.
pub fn evaluate_cycle(
    robot: &HumanoidRobot,
    gait: &Gait,
    xed: f64,
    xsd: f64,
) -> Result<Cycle, ArenaError> {
    evaluate_step(robot, gait, &[], 0, xed, xsd)
}

/// Evaluates step `k` of the walk on the ground `heights` (see [`Walk::on_ground`]), times and
/// positions relative to the step's start (`k Tc`, the rear ankle at `k Ds`). The ZMP is taken
/// on the plane of the support foot in single support and of the mean of both feet in double
/// support (ours); on flat ground this is [`evaluate_cycle`].
pub fn evaluate_step(
    robot: &HumanoidRobot,
    gait: &Gait,
    heights: &[f64],
    k: i64,
    xed: f64,
    xsd: f64,
) -> Result<Cycle, ArenaError> {
    let walk = Walk::new(gait, robot.ankle_height, xed, xsd)?
        .with_feet(robot.heel, robot.toe)
        .on_ground(heights);
    let (t0, x0) = (k as f64 * gait.period, k as f64 * gait.step_length);
    let n = (gait.period / gait.sample).round().max(1.0) as usize;
    let ds = gait.step_length;
    let mut c = Cycle {
        margin: f64::INFINITY,
        ..Cycle::default()
    };
    let mut err = 0.0;
    let mut out = 0usize;
    for s in 0..n {
        let t = s as f64 * gait.sample;
        let plane = if t <= gait.double_support {
            0.5 * (walk.ground(k) + walk.ground(k + 1))
        } else {
            walk.ground(k + 1)
        };
        let (b, pose) = bodies_and_pose(robot, &walk, t0 + t)?;
        let x = zmp_on(&b, plane).ok_or_else(|| {
            ArenaError::Diverged(format!("ZMP at t = {t} s of Xed = {xed}, Xsd = {xsd}"))
        })? - x0;
        let (ideal, lo, hi) = if t <= gait.double_support {
            let f = t / gait.double_support;
            let (a, b) = (robot.toe, ds - robot.heel);
            // A foot rotating about its toe or heel touches the ground at that point only.
            let feet = pose.feet;
            let rear = k.rem_euclid(2) as usize;
            let lo = if feet[rear] == 0.0 { -robot.heel } else { a };
            let hi = if feet[1 - rear] == 0.0 {
                ds + robot.toe
            } else {
                b
            };
            (a + f * (b - a), lo, hi)
        } else {
            let f = (t - gait.double_support) / (gait.period - gait.double_support);
            let (a, b) = (ds - robot.heel, ds + robot.toe);
            (a + f * (b - a), a, b)
        };
        let m = (x - lo).min(hi - x);
        c.margin = c.margin.min(m);
        if m < 0.0 {
            out += 1;
        }
        err += (x - ideal).abs();
        c.t.push(t);
        c.zmp.push(x);
        c.ideal.push(ideal);
        c.region.push((lo, hi));
    }
    c.p = err / n as f64;
    c.outside = out as f64 / n as f64;
    Ok(c)
}

/// Triangles on sorted peaks, the first and the last a shoulder: the memberships of `x`.
fn shouldered<const N: usize>(peaks: &[f64; N], x: f64) -> [f64; N] {
    let mut mu = [0.0; N];
    if x <= peaks[0] {
        mu[0] = 1.0;
    } else if x >= peaks[N - 1] {
        mu[N - 1] = 1.0;
    } else {
        let k = (0..N - 1).find(|&k| x < peaks[k + 1]).unwrap_or(N - 2);
        let f = (x - peaks[k]) / (peaks[k + 1] - peaks[k]);
        mu[k] = 1.0 - f;
        mu[k + 1] = f;
    }
    mu
}

/// The two fuzzy rewards of the paper's section 4: small rule bases with triangular terms on the given
/// peaks (shoulders at the ends), min for AND and the weighted average of the rules' outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HipReward {
    /// Peaks of P's terms S, M, B, m (ours).
    #[serde(deserialize_with = "crate::fixed::array")]
    pub p: [f64; 3],
    /// Peaks of dP's terms NB, NS, ZE, PS, PB, m (ours).
    #[serde(deserialize_with = "crate::fixed::array")]
    pub dp: [f64; 5],
    /// Peaks of the stability margin's terms NB, N, Z, P, PB, m (ours).
    #[serde(deserialize_with = "crate::fixed::array")]
    pub margin: [f64; 5],
}

impl Default for HipReward {
    fn default() -> Self {
        Self {
            p: [0.02, 0.08, 0.16],
            dp: [-0.02, -0.01, 0.0, 0.01, 0.02],
            margin: [-0.10, -0.05, 0.0, 0.025, 0.05],
        }
    }
}

/// The coarse stage's rule table (the paper's Table 1): rows dP = NB, NS, ZE, PS, PB; columns
/// P = S, M, B; VG = 1, G = 0.5, B = -0.5, VB = -1.
const COARSE: [[f64; 3]; 5] = [
    [-0.5, -1.0, -1.0],
    [-0.5, -0.5, -1.0],
    [0.5, -0.5, -0.5],
    [1.0, 0.5, 0.5],
    [1.0, 1.0, 0.5],
];

impl HipReward {
    /// Checks that every list of peaks increases strictly.
    pub fn check(&self, file: &str) -> Result<(), ArenaError> {
        for (name, v) in [
            ("reward.p", &self.p[..]),
            ("reward.dp", &self.dp[..]),
            ("reward.margin", &self.margin[..]),
        ] {
            if v.iter().any(|x| !x.is_finite()) || v.windows(2).any(|w| w[1] <= w[0]) {
                return Err(ArenaError::layout(
                    file,
                    name,
                    format!("{v:?}"),
                    "peaks must be finite and strictly increasing",
                ));
            }
        }
        Ok(())
    }

    /// The coarse stage's reward for index `p` and its improvement `dp`, in `[-1, 1]`.
    pub fn coarse(&self, p: f64, dp: f64) -> f64 {
        let (mp, md) = (shouldered(&self.p, p), shouldered(&self.dp, dp));
        let (mut num, mut den) = (0.0, 0.0);
        for (r, row) in COARSE.iter().enumerate() {
            for (c, &out) in row.iter().enumerate() {
                let w = md[r].min(mp[c]);
                num += w * out;
                den += w;
            }
        }
        num / den
    }

    /// The fine stage's reward for the cycle's smallest stability margin, in `[-1, 1]`.
    pub fn fine(&self, margin: f64) -> f64 {
        let mu = shouldered(&self.margin, margin);
        let out = [-1.0, -0.5, 0.0, 0.5, 1.0];
        mu.iter().zip(out).map(|(m, o)| m * o).sum::<f64>() / mu.iter().sum::<f64>()
    }
}

/// The stage a trial of the hip task belongs to (the DFQL hip-gait paper's section 5): every
/// cycle of a trial is rewarded and stepped alike.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HipStage {
    /// Adjustments of `coarse_step`, the reward on P and its improvement (the paper's Table 1).
    #[default]
    Coarse,
    /// Adjustments of `fine_step`, the reward on the cycle's smallest stability margin.
    Fine,
}

/// The hip-parameter task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HipTaskConfig {
    /// The walking pattern.
    pub gait: Gait,
    /// Starting `Xed`, m.
    pub xed: f64,
    /// Starting `Xsd`, m.
    pub xsd: f64,
    /// Walking cycles per trial.
    pub cycles: usize,
    /// The coarse stage's budget of trials: it ends after this many at the latest.
    pub coarse_trials: u64,
    /// The coarse stage's patience: it ends when P at a trial's last cycle has not fallen below
    /// its lowest value so far for this many trials in a row.
    pub patience: u64,
    /// Adjustment `d` of a full action in the coarse stage, m.
    pub coarse_step: f64,
    /// Adjustment `d` of a full action in the fine stage, m.
    pub fine_step: f64,
    /// The fuzzy rewards.
    pub reward: HipReward,
}

impl Default for HipTaskConfig {
    fn default() -> Self {
        Self {
            gait: Gait::default(),
            xed: 0.10,
            xsd: 0.10,
            cycles: 40,
            coarse_trials: 30,
            patience: 5,
            coarse_step: 0.02,
            fine_step: 0.005,
            reward: HipReward::default(),
        }
    }
}

impl HipTaskConfig {
    /// Checks the values apart from the robot; `file` names the file in errors.
    pub fn check(&self, file: &str) -> Result<(), ArenaError> {
        let config = self;
        config.gait.check(file)?;
        config.reward.check(file)?;
        let half = 0.5 * config.gait.step_length;
        for (name, v) in [("task.xed", config.xed), ("task.xsd", config.xsd)] {
            if !(0.0..=half).contains(&v) {
                return Err(layout(
                    file,
                    name,
                    v,
                    &format!("must be in [0, Ds/2 = {half}]"),
                ));
            }
        }
        for (name, v) in [
            ("task.coarse_step", config.coarse_step),
            ("task.fine_step", config.fine_step),
        ] {
            if !(v > 0.0 && v <= half) {
                return Err(layout(file, name, v, &format!("must be in (0, {half}]")));
            }
        }
        if config.cycles == 0 {
            return Err(layout(file, "task.cycles", 0.0, "must be at least 1"));
        }
        for (name, v) in [
            ("task.coarse_trials", config.coarse_trials),
            ("task.patience", config.patience),
        ] {
            if v == 0 {
                return Err(layout(file, name, 0.0, "must be at least 1"));
            }
        }
        Ok(())
    }
}

/// Uneven ground: the height of each footstep, repeating (a terrain file, TOML:
/// `heights = [...]`, metres).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Terrain {
    /// Footstep `k` stands `heights[k mod n]` m high; empty = flat.
    pub heights: Vec<f64>,
}

impl Terrain {
    /// Reads and checks a terrain file; errors name the file, the field, its line and the value.
    pub fn load(path: &std::path::Path) -> Result<Self, ArenaError> {
        crate::files::load_toml(path, |t: &Self, file| t.check(file))
    }

    /// Reads terrain TOML text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ArenaError> {
        crate::files::parse_toml(text, file, |t: &Self| t.check(file))
    }

    /// Heights must be finite and within 0.1 m of the ground (ours), at most [`TERRAIN_STEPS`].
    pub fn check(&self, file: &str) -> Result<(), ArenaError> {
        if self.heights.len() > TERRAIN_STEPS {
            return Err(layout(
                file,
                "heights",
                self.heights.len() as f64,
                &format!("at most {TERRAIN_STEPS} footsteps (the terrain repeats)"),
            ));
        }
        for (k, &h) in self.heights.iter().enumerate() {
            if !(h.is_finite() && h.abs() <= 0.1) {
                return Err(layout(
                    file,
                    &format!("heights[{k}]"),
                    h,
                    "a footstep height must be a number within [-0.1, 0.1] m",
                ));
            }
        }
        Ok(())
    }
}

/// The hip-parameter task as an [`Environment`]: one step is one walking cycle.
///
/// Observation: `[Xed, Xsd, P]`, P the performance index of the last cycle (of the starting
/// parameters after `reset`). Action: `[a_ed, a_sd]` in units of the stage's `d` (the
/// controllers' actions are `{-1, -1/2, 0, 1/2, 1}`): the parameters move by `a d` and are
/// clamped to `[0, Ds/2]`, then a cycle is walked. Reward: in the coarse stage
/// ([`HipTask::with_stage`]; the default) the fuzzy reward on `(P, P_previous - P)` with `d =
/// coarse_step`, in the fine stage the one on the cycle's smallest stability margin with `d =
/// fine_step`, for every cycle of the trial. The
/// task never terminates; the learner's step limit ends a trial. Counters (the log's numbers of
/// a trial): `cycles`, `p_last`, `p_mean` (the mean P of the trial's cycles), `margin_last`,
/// `outside_last`, `xed_last`, `xsd_last`.
#[derive(Clone, Debug)]
pub struct HipTask {
    config: HipTaskConfig,
    robot: HumanoidRobot,
    xed: f64,
    xsd: f64,
    p: f64,
    cycle: usize,
    stage: HipStage,
    /// Per cycle: P, margin, outside fraction, Xed, Xsd, reward.
    log: [Vec<f64>; 6],
    first: Option<Cycle>,
    last: Option<Cycle>,
    terrain: Vec<f64>,
}

/// Names of the per-cycle series of [`HipTask::series`].
pub const HIP_SERIES: [&str; 6] = ["p", "margin", "outside", "xed", "xsd", "reward"];

impl HipTask {
    /// The task for `robot`; checks the configuration (`file` names it in errors).
    pub fn new(
        config: HipTaskConfig,
        robot: HumanoidRobot,
        file: &str,
    ) -> Result<Self, ArenaError> {
        config.check(file)?;
        robot.fits(&config.gait, file, "the robot")?;
        let half = 0.5 * config.gait.step_length;
        // The corners of the parameter square must be walkable.
        for (a, b) in [(0.0, 0.0), (0.0, half), (half, 0.0), (half, half)] {
            evaluate_cycle(&robot, &config.gait, a, b).map_err(|e| {
                layout(
                    file,
                    "robot",
                    a,
                    &format!("cannot walk Xed = {a}, Xsd = {b}: {e}"),
                )
            })?;
        }
        Ok(Self {
            xed: config.xed,
            xsd: config.xsd,
            config,
            robot,
            p: 0.0,
            cycle: 0,
            stage: HipStage::Coarse,
            log: Default::default(),
            first: None,
            last: None,
            terrain: Vec::new(),
        })
    }

    /// The task on uneven ground: cycle `c` of a trial walks footsteps `c` to `c + 2` of
    /// `terrain` (the starting parameters' cycle after `reset` is step 0). Refused when a corner
    /// of the parameter square cannot walk a step of it.
    pub fn with_terrain(mut self, terrain: &Terrain, file: &str) -> Result<Self, ArenaError> {
        terrain.check(file)?;
        let half = 0.5 * self.config.gait.step_length;
        for k in 0..terrain.heights.len() as i64 {
            for (a, b) in [(0.0, 0.0), (0.0, half), (half, 0.0), (half, half)] {
                evaluate_step(&self.robot, &self.config.gait, &terrain.heights, k, a, b).map_err(
                    |e| {
                        layout(
                            file,
                            "heights",
                            k as f64,
                            &format!("step {k} cannot be walked with Xed = {a}, Xsd = {b}: {e}"),
                        )
                    },
                )?;
            }
        }
        self.terrain = terrain.heights.clone();
        Ok(self)
    }

    fn walk_cycle(&self, k: usize) -> Result<Cycle, ArenaError> {
        evaluate_step(
            &self.robot,
            &self.config.gait,
            &self.terrain,
            k as i64,
            self.xed,
            self.xsd,
        )
    }

    /// The task in `stage` (every cycle of every trial).
    pub fn with_stage(mut self, stage: HipStage) -> Self {
        self.stage = stage;
        self
    }

    /// The stage of its trials.
    pub fn stage(&self) -> HipStage {
        self.stage
    }

    /// The configuration.
    pub fn config(&self) -> &HipTaskConfig {
        &self.config
    }

    /// The robot.
    pub fn robot(&self) -> &HumanoidRobot {
        &self.robot
    }

    /// The current hip parameters `(Xed, Xsd)`.
    pub fn params(&self) -> (f64, f64) {
        (self.xed, self.xsd)
    }

    /// The per-cycle series of this episode, named by [`HIP_SERIES`].
    pub fn series(&self) -> &[Vec<f64>; 6] {
        &self.log
    }

    /// The cycle of the starting parameters (after `reset`) and the latest cycle.
    pub fn cycles(&self) -> (Option<&Cycle>, Option<&Cycle>) {
        (self.first.as_ref(), self.last.as_ref())
    }

    fn observe(&self, obs: &mut [f64]) {
        obs[0] = self.xed;
        obs[1] = self.xsd;
        obs[2] = self.p;
    }
}

impl Environment for HipTask {
    fn observation_size(&self) -> usize {
        3
    }

    fn action_size(&self) -> usize {
        2
    }

    fn reset<R: Rng + ?Sized>(&mut self, _rng: &mut R, observation: &mut [f64]) {
        self.xed = self.config.xed;
        self.xsd = self.config.xsd;
        self.cycle = 0;
        self.log = Default::default();
        // Checked in `new`: the starting parameters walk.
        let c = self.walk_cycle(0).ok();
        self.p = c.as_ref().map_or(0.0, |c| c.p);
        self.first = c;
        self.last = None;
        self.observe(observation);
    }

    fn step<R: Rng + ?Sized>(
        &mut self,
        action: &[f64],
        _rng: &mut R,
        observation: &mut [f64],
    ) -> Result<Step, ArenaError> {
        if action.len() != 2 || action.iter().any(|a| !a.is_finite()) {
            return Err(ArenaError::Candidate(format!(
                "hip task: action {action:?}, expected two finite adjustments"
            )));
        }
        let coarse = self.stage == HipStage::Coarse;
        let d = if coarse {
            self.config.coarse_step
        } else {
            self.config.fine_step
        };
        let half = 0.5 * self.config.gait.step_length;
        self.xed = (self.xed + action[0] * d).clamp(0.0, half);
        self.xsd = (self.xsd + action[1] * d).clamp(0.0, half);
        let c = self.walk_cycle(self.cycle + 1)?;
        let reward = if coarse {
            self.config.reward.coarse(c.p, self.p - c.p)
        } else {
            self.config.reward.fine(c.margin)
        };
        self.p = c.p;
        self.cycle += 1;
        for (s, v) in self
            .log
            .iter_mut()
            .zip([c.p, c.margin, c.outside, self.xed, self.xsd, reward])
        {
            s.push(v);
        }
        self.last = Some(c);
        self.observe(observation);
        Ok(Step::running(reward))
    }

    fn counters(&self) -> Vec<(&'static str, f64)> {
        let last = |k: usize| self.log[k].last().copied().unwrap_or(f64::NAN);
        let p = &self.log[0];
        let p_mean = if p.is_empty() {
            f64::NAN
        } else {
            p.iter().sum::<f64>() / p.len() as f64
        };
        vec![
            ("cycles", self.cycle as f64),
            ("p_last", last(0)),
            ("p_mean", p_mean),
            ("margin_last", last(1)),
            ("outside_last", last(2)),
            ("xed_last", last(3)),
            ("xsd_last", last(4)),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_passes_knots_and_is_c2_with_the_wrap() {
        let s = PeriodicSpline::new(&[(0.0, 0.1), (0.18, 0.22), (0.5, -0.05)], 0.9).unwrap();
        let e = 1e-7;
        for &(t, y) in &[(0.0, 0.1), (0.18, 0.22), (0.5, -0.05), (0.9, 0.1)] {
            let (v, _, _) = s.eval(t);
            assert!((v - y).abs() < 1e-12, "knot {t}: {v} != {y}");
            let (l, r) = (s.eval(t - e), s.eval(t + e));
            assert!((l.0 - r.0).abs() < 1e-6, "value jumps at {t}");
            assert!(
                (l.1 - r.1).abs() < 1e-5,
                "slope jumps at {t}: {} {}",
                l.1,
                r.1
            );
            assert!(
                (l.2 - r.2).abs() < 1e-4,
                "curvature jumps at {t}: {} {}",
                l.2,
                r.2
            );
        }
        // The second derivative is not trivially continuous: it is not zero everywhere.
        assert!(s.eval(0.0).2.abs() > 0.1);
        // Derivatives agree with differences.
        let h = 1e-5;
        for t in [0.05, 0.3, 0.7] {
            let fd = (s.eval(t + h).0 - s.eval(t - h).0) / (2.0 * h);
            assert!((fd - s.eval(t).1).abs() < 1e-6);
        }
    }

    #[test]
    fn hip_passes_huang_knots() {
        let g = Gait::default();
        let w = Walk::new(&g, 0.1, 0.12, 0.07).unwrap();
        for k in 0..3 {
            let k = k as f64;
            let x0 = w.hip(k * g.period).0;
            let x1 = w.hip(k * g.period + g.double_support).0;
            assert!((x0 - (k * 0.4 + 0.12)).abs() < 1e-12);
            assert!((x1 - ((k + 1.0) * 0.4 - 0.07)).abs() < 1e-12);
        }
    }

    #[test]
    fn ik_round_trip() {
        for (hip, ankle) in [
            ((0.1, 0.7), (0.0, 0.1)),
            ((0.0, 0.68), (0.4, 0.1)),
            ((0.4, 0.68), (0.0, 0.1)),
            ((0.2, 0.7), (0.35, 0.16)),
        ] {
            let q = leg_ik(hip, ankle, 0.4, 0.4).unwrap();
            let (knee, a) = leg_fk(hip, q, 0.4, 0.4);
            assert!((a.0 - ankle.0).abs() < 1e-9 && (a.1 - ankle.1).abs() < 1e-9);
            // Knee bent forward: ahead of the line from hip to ankle.
            let cross = (ankle.0 - hip.0) * (knee.1 - hip.1) - (ankle.1 - hip.1) * (knee.0 - hip.0);
            assert!(cross > 0.0, "knee bent backwards at {hip:?} {ankle:?}");
        }
        assert!(leg_ik((0.0, 0.9), (0.0, 0.0), 0.4, 0.4).is_err());
    }

    #[test]
    fn foot_angles_rotate_the_feet_about_toe_and_heel() {
        let g = Gait {
            toe_off: 0.3,
            heel_strike: 0.2,
            ..Gait::default()
        };
        let r = HumanoidRobot::default();
        let heights = [0.0, 0.02, 0.0, -0.02];
        let w = Walk::new(&g, r.ankle_height, 0.1, 0.15)
            .unwrap()
            .with_feet(r.heel, r.toe)
            .on_ground(&heights);
        let (ds, tc, td) = (g.step_length, g.period, g.double_support);
        let (l1, l2) = (r.thigh.length, r.shank.length);
        let mut tilted = 0;
        for k in 0..4i64 {
            let rear = k.rem_euclid(2) as usize;
            for i in 0..90 {
                let t = k as f64 * tc + (i as f64 + 0.5) * tc / 90.0;
                let p = w.pose(t);
                let tau = t - k as f64 * tc;
                // FK of the IK's angles gives back hip and ankle to 1e-9, for both legs.
                for leg in 0..2 {
                    let q = leg_ik(p.hip, p.ankles[leg], l1, l2).unwrap();
                    let (_, a) = leg_fk(p.hip, q, l1, l2);
                    assert!((a.0 - p.ankles[leg].0).abs() < 1e-9);
                    assert!((a.1 - p.ankles[leg].1).abs() < 1e-9);
                }
                if tau <= td {
                    // The rear toe and the front heel stay on their footsteps.
                    let toe = foot_point(p.ankles[rear], p.feet[rear], r.toe, r.ankle_height);
                    assert!((toe.0 - (k as f64 * ds + r.toe)).abs() < 1e-12, "{k} {tau}");
                    assert!((toe.1 - w.ground(k)).abs() < 1e-12);
                    let f = 1 - rear;
                    let heel = foot_point(p.ankles[f], p.feet[f], -r.heel, r.ankle_height);
                    assert!((heel.0 - ((k + 1) as f64 * ds - r.heel)).abs() < 1e-12);
                    assert!((heel.1 - w.ground(k + 1)).abs() < 1e-12);
                    // The rear foot tilts toe down, the front one toe up.
                    assert!(p.feet[rear] >= 0.0 && p.feet[f] <= 0.0);
                    if p.feet[rear] > 0.01 {
                        tilted += 1;
                    }
                } else {
                    // Single support: the stance foot is flat; the swing foot's toe stays
                    // above the ground.
                    assert_eq!(p.feet[1 - rear], 0.0);
                    let toe = foot_point(p.ankles[rear], p.feet[rear], r.toe, r.ankle_height);
                    let heel = foot_point(p.ankles[rear], p.feet[rear], -r.heel, r.ankle_height);
                    assert!(toe.1 > -0.02 - 1e-9 && heel.1 > -0.02 - 1e-9, "{k} {tau}");
                }
            }
            // Touch-down: the swing foot lands at its heel-strike angle on footstep k + 2.
            let end = w.pose((k + 1) as f64 * tc - 1e-12);
            assert!((end.feet[rear] + 0.2).abs() < 1e-9);
            let heel = foot_point(end.ankles[rear], end.feet[rear], -r.heel, r.ankle_height);
            assert!((heel.0 - ((k + 2) as f64 * ds - r.heel)).abs() < 1e-9);
            assert!((heel.1 - w.ground(k + 2)).abs() < 1e-9);
            // Lift-off: at the end of double support the rear foot is at the toe-off angle.
            assert!((w.pose(k as f64 * tc + td).feet[rear] - 0.3).abs() < 1e-12);
        }
        assert!(tilted > 10);
        // The ankles move smoothly (C1) across the phase boundaries, the wrap included.
        let h = 1e-6;
        for t in [td, tc, tc + td, 2.0 * tc] {
            let (a, b, c) = (w.pose(t - h), w.pose(t), w.pose(t + h));
            for leg in 0..2 {
                let v0 = (b.ankles[leg].1 - a.ankles[leg].1) / h;
                let v1 = (c.ankles[leg].1 - b.ankles[leg].1) / h;
                assert!((v0 - v1).abs() < 1e-3, "ankle z kinks at {t}: {v0} {v1}");
                let w0 = (b.feet[leg] - a.feet[leg]) / h;
                let w1 = (c.feet[leg] - b.feet[leg]) / h;
                assert!((w0 - w1).abs() < 1e-3, "foot pitch kinks at {t}");
            }
        }
        // Flat by default: the old walk.
        let flat = Walk::new(&Gait::default(), r.ankle_height, 0.1, 0.15)
            .unwrap()
            .with_feet(r.heel, r.toe);
        assert_eq!(flat.pose(0.1).feet, [0.0, 0.0]);
        assert_eq!(flat.pose(0.5).ankles[1], (0.4, r.ankle_height));
        // The cycle's scores change with the angles and stay finite; a bad angle is refused.
        let c0 = evaluate_cycle(&r, &Gait::default(), 0.1, 0.15).unwrap();
        let c1 = evaluate_cycle(&r, &g, 0.1, 0.15).unwrap();
        assert!(
            c1.p.is_finite() && (c1.p - c0.p).abs() > 1e-4,
            "{} {}",
            c0.p,
            c1.p
        );
        // In double support the region is between the rear toe and the front heel.
        assert!((c1.region[5].0 - r.toe).abs() < 1e-12);
        assert!((c1.region[5].1 - (ds - r.heel)).abs() < 1e-12);
        let e = Gait {
            toe_off: -0.1,
            ..Gait::default()
        }
        .check("g.toml")
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("g.toml") && e.contains("gait.toe_off") && e.contains("-0.1"),
            "{e}"
        );
    }

    #[test]
    fn zmp_of_static_pose_is_com_projection() {
        let b = |m: f64, x: f64, z: f64| Body {
            mass: m,
            inertia: 0.3,
            pos: (x, z),
            acc: (0.0, 0.0),
            alpha: 0.0,
        };
        let bodies = [b(10.0, 0.1, 0.9), b(3.0, -0.05, 0.5), b(2.0, 0.3, 0.2)];
        let com = (10.0 * 0.1 + 3.0 * -0.05 + 2.0 * 0.3) / 15.0;
        assert!((zmp(&bodies).unwrap() - com).abs() < 1e-12);
    }

    #[test]
    fn zmp_of_point_mass_is_cart_table() {
        let (x, z, a) = (0.05, 0.8, 1.5);
        let one = [Body {
            mass: 4.0,
            inertia: 0.0,
            pos: (x, z),
            acc: (a, 0.0),
            alpha: 0.0,
        }];
        assert!((zmp(&one).unwrap() - (x - z * a / GRAVITY)).abs() < 1e-12);
        // Pitching forward moves the ZMP back.
        let spin = [Body {
            inertia: 0.5,
            alpha: 2.0,
            acc: (0.0, 0.0),
            ..one[0]
        }];
        assert!(zmp(&spin).unwrap() < x);
    }

    #[test]
    fn robot_files_are_checked() {
        let g = Gait::default();
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/humanoid.toml"))
                .unwrap();
        assert_eq!(
            HumanoidRobot::parse(&text, "h.toml").unwrap(),
            HumanoidRobot::default()
        );
        let bad = text.replace("mass = 3.0", "mass = -3.0");
        let line = 1 + text[..text.find("mass = 3.0").unwrap()]
            .matches('\n')
            .count();
        let e = HumanoidRobot::parse(&bad, "h.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("h.toml")
                && e.contains("thigh.mass")
                && e.contains(&format!("(line {line})"))
                && e.contains("-3"),
            "{e}"
        );
        let e = HumanoidRobot::parse(&text.replace("mass = 3.0", "mass = 1e308"), "h.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("thigh.mass") && e.contains("1000"), "{e}");
        // Legs too short for the gait: the experiment's gait is named, with the robot's legs.
        let short = HumanoidRobot::parse(
            &text.replace("length = 0.40 # thigh", "length = 0.2 # thigh"),
            "h.toml",
        )
        .unwrap();
        let e = short
            .fits(&g, "exp.toml", "h.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("exp.toml")
                && e.contains("gait.step_length")
                && e.contains("h.toml (thigh.length 0.2 m")
                && e.contains("too short"),
            "{e}"
        );
        let e = HumanoidRobot::parse("torso = 3", "h.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("h.toml") && e.contains("`torso` (line 1) = 3"),
            "{e}"
        );
    }

    #[test]
    fn fuzzy_rewards_follow_the_tables() {
        let r = HipReward::default();
        assert_eq!(r.coarse(0.0, 0.05), 1.0);
        assert_eq!(r.coarse(0.3, -0.05), -1.0);
        assert_eq!(r.coarse(0.08, 0.0), -0.5);
        assert!(r.coarse(0.02, 0.0) > r.coarse(0.16, 0.0));
        assert_eq!(r.fine(-1.0), -1.0);
        assert_eq!(r.fine(0.0), 0.0);
        assert_eq!(r.fine(0.1), 1.0);
        assert!((r.fine(0.0125) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn task_walks_cycles_and_moves_parameters() {
        use rand::SeedableRng;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let mut t = HipTask::new(HipTaskConfig::default(), HumanoidRobot::default(), "x").unwrap();
        let mut obs = [0.0; 3];
        t.reset(&mut rng, &mut obs);
        assert_eq!(&obs[..2], &[0.10, 0.10]);
        let p0 = obs[2];
        // Towards the good diagonal (more Xsd): P falls and the coarse reward is positive.
        let s = t.step(&[0.0, 1.0], &mut rng, &mut obs).unwrap();
        assert!(
            (obs[1] - 0.12).abs() < 1e-12 && obs[2] < p0 && s.reward > 0.0,
            "{obs:?} {s:?}"
        );
        let s = t.step(&[0.0, -1.0], &mut rng, &mut obs).unwrap();
        assert!(s.reward < 0.0);
        assert_eq!(t.series()[0].len(), 2);
        // The fine stage: every cycle moves by fine_step and is rewarded by the margin.
        let mut f = HipTask::new(HipTaskConfig::default(), HumanoidRobot::default(), "x")
            .unwrap()
            .with_stage(HipStage::Fine);
        assert_eq!(f.stage(), HipStage::Fine);
        f.reset(&mut rng, &mut obs);
        for k in 1..=3 {
            let s = f.step(&[0.0, 1.0], &mut rng, &mut obs).unwrap();
            assert!(
                (obs[1] - (0.10 + 0.005 * k as f64)).abs() < 1e-12,
                "{obs:?}"
            );
            let margin = *f.series()[1].last().unwrap();
            assert_eq!(s.reward, f.config().reward.fine(margin));
        }
        let bad = HipTaskConfig {
            xed: 0.3,
            ..HipTaskConfig::default()
        };
        let e = HipTask::new(bad, HumanoidRobot::default(), "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("task.xed") && e.contains("0.3"), "{e}");
    }

    #[test]
    fn terrain_moves_the_feet_and_the_zmp() {
        let (r, g) = (HumanoidRobot::default(), Gait::default());
        let flat = evaluate_cycle(&r, &g, 0.1, 0.15).unwrap();
        let zero = evaluate_step(&r, &g, &[0.0, 0.0], 3, 0.1, 0.15).unwrap();
        for (a, b) in flat.zmp.iter().zip(&zero.zmp) {
            assert!((a - b).abs() < 1e-6, "{a} {b}");
        }
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/terrains/steps.toml"))
                .unwrap();
        let t = Terrain::parse(&text, "steps.toml").unwrap();
        assert!(t.heights.iter().any(|&h| h > 0.0) && t.heights.iter().any(|&h| h < 0.0));
        let up = evaluate_step(&r, &g, &t.heights, 2, 0.1, 0.15).unwrap();
        eprintln!("flat P {} uneven P {}", flat.p, up.p);
        assert!((up.p - flat.p).abs() > 1e-4);
        let w = Walk::new(&g, 0.1, 0.1, 0.15).unwrap().on_ground(&t.heights);
        let p = w.pose(g.period * 0.1);
        assert!((p.ankles[1].1 - 0.1 - t.heights[1]).abs() < 1e-12);
        let e = Terrain::parse("heights = [0.0, 0.5]", "t.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.toml") && e.contains("heights[1]") && e.contains("0.5"),
            "{e}"
        );
    }

    #[test]
    fn a_good_gait_scores_better_than_a_bad_one() {
        let (r, g) = (HumanoidRobot::default(), Gait::default());
        let start = evaluate_cycle(&r, &g, 0.10, 0.10).unwrap();
        let bad = evaluate_cycle(&r, &g, 0.0, 0.20).unwrap();
        assert_eq!(start.zmp.len(), 90);
        assert!(start.p.is_finite() && bad.p.is_finite());
        eprintln!(
            "start P {} margin {} out {}; bad P {} margin {} out {}",
            start.p, start.margin, start.outside, bad.p, bad.margin, bad.outside
        );
        let mut best = (f64::INFINITY, 0.0, 0.0);
        for i in 0..=20 {
            for j in 0..=20 {
                let (a, b) = (i as f64 * 0.01, j as f64 * 0.01);
                let c = evaluate_cycle(&r, &g, a, b).unwrap();
                if c.p < best.0 {
                    best = (c.p, a, b);
                }
            }
        }
        eprintln!("best {best:?}");
        let good = evaluate_cycle(&r, &g, best.1, best.2).unwrap();
        assert!(good.p < bad.p && good.margin > bad.margin);
    }
}
