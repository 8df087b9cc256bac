//! The FSR biped walker (the PGRL walker paper): an adult-sized biped balancing its single-leg stance on
//! force-sensing soles.
//!
//! **Model** (parameters in [`WalkerSpec`], "ours" where the paper gives none). Per horizontal
//! axis (x forward, y to the left) the body (mass `M - m`) is a linear inverted pendulum of
//! height `z_c = com_height` whose centre of pressure `p_b` drives its centre of mass:
//! `d'' = (g / z_c) (d - p_b) + a_swing`, with `d` the COM's deviation from the plan and `p_b`
//! the centre of pressure's from the desired ZMP:
//!
//! * the ankle's position servos hold the body on the plan: they put `p_b = K d + D d'` with
//!   `K = 1 + omega^2 z_c / g` and `D = 2 zeta omega z_c / g`, so that with nothing else acting
//!   the deviation is the trunk's compliant sway `d'' = -omega^2 d - 2 zeta omega d' + a_swing`
//!   (natural frequency `sway_hz`, damping `sway_damping`);
//! * the swinging leg (mass `leg_mass`) follows a cubic spline through start, vertex and goal;
//!   its hip acceleration `a_swing = -sway_gain * q''` pushes the body, so the disturbance grows
//!   with the step length `L`;
//! * **the posture controller acts on the body**: its output `u` per axis is the ankle's
//!   displacement; the ankle shifts the centre of pressure by `a`, a first-order lag
//!   (`servo_lag`) behind the command `-u`: `p_b = K d + D d' + a`. The controller samples the
//!   sensed ZMP in poses 2 and 3 (the single-leg stance) and its last command holds through
//!   pose 4;
//! * the whole walker's ZMP (what the soles carry) is
//!   `p = p_des + ((M - m) (p_b - a_swing z_c / g) + m q) / M`, `q` the lifted foot's offset;
//!   it cannot leave the support polygon: when the servos and the controller ask for a ZMP
//!   beyond the polygon's edge the foot rolls about that edge, the ZMP stays on it and `p_b`
//!   (hence the COM's acceleration) follows from the clamped ZMP. The plan is static: it puts
//!   the body over the stance foot as if the swinging leg stayed where it started, so the leg's
//!   travel `L` shifts the ZMP by about `m L / M`.
//!
//! The ankle alone makes the stance controllable (the centre of pressure moves the COM through
//! the pendulum, within the sole), so no hip or torso strategy is modelled. Cancelling the ZMP
//! error is not free: an ankle shift that brings the ZMP back to the desired point lowers the
//! servos' effective stiffness `K` and lets the COM drift; the controller trades the ZMP error
//! against the body's motion.
//!
//! The FSRs read each corner's force (bilinear share of the weight at the true ZMP), add
//! Gaussian noise (`fsr_noise_kg`), saturate at `fsr_max_kg` and quantise to `fsr_step_kg`; the
//! ZMP the controller sees is `(sum F_i a_i / sum F_i, sum F_i b_i / sum F_i)`.
//!
//! **Stride** (poses 1 to 4 of the paper's gait cycle; a right stride, poses 5 to 8, mirrors them
//! in y: it is simulated in its stance foot's frame mirrored, and its trace is given back in the
//! walk's frame, see [`Stride::walk_frame`]): 1 incline the
//! trunk over the stance foot (desired ZMP moves linearly from between the feet to the stance
//! foot's centre); 2 lift the swing leg and carry it along the first half of the arc, start to
//! vertex (desired ZMP at the stance foot's centre; the posture controller acts here, every
//! sample); 3 the second half of the arc, vertex to goal (desired ZMP still at the centre; the
//! controller goes on acting); 4 put the foot down and move the ZMP back between the feet. A fall is the ZMP held at
//! the support polygon's edge (the stance foot in poses 2 and 3, both feet's hull otherwise)
//! by a demand beyond it, the foot rolling, for longer than `fall_time`: the stride ends and every remaining sample counts as
//! an error of `fall_error`.
//!
//! **A walk** (consecutive strides, [`Walker::walk_stride`]): a stride may start from the state
//! the previous one ended in, [`Carry`]: the trunk's sway and its velocity carry over (y
//! mirrored, as the stance changes side); the new stance ankle starts from its neutral command.
//! After a fall the walker is set up again: the next stride starts from rest.

use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::ArenaError;

/// Gravity, m/s^2.
pub const G: f64 = 9.81;

/// The walker file (TOML under `arenas/robots/`); every field has the paper's or our default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkerSpec {
    /// Height, m (the paper: 0.90).
    pub height: f64,
    /// Mass, kg (the paper: 10).
    pub mass: f64,
    /// Sole length (x), m (the paper: 0.205).
    pub foot_length: f64,
    /// Sole width (y), m (the paper: 0.12).
    pub foot_width: f64,
    /// Foot mass, kg (the paper: 0.11).
    pub foot_mass: f64,
    /// Distance between the legs' centres, m (the paper: 0.21).
    pub leg_spacing: f64,
    /// FSRs' distance from the sole's edges, m (ours: 0.01).
    pub fsr_inset: f64,
    /// FSR saturation, kg (the paper: 11.3).
    pub fsr_max_kg: f64,
    /// FSR resolution, kg (the paper: 0.01).
    pub fsr_step_kg: f64,
    /// FSR Gaussian noise, standard deviation in kg (ours: 0.02).
    pub fsr_noise_kg: f64,
    /// COM height above the soles, m (ours: 0.45, half the height).
    pub com_height: f64,
    /// Swinging leg's mass, kg (ours: 1.5).
    pub leg_mass: f64,
    /// Servo time constant, s (ours: 0.05).
    pub servo_lag: f64,
    /// Trunk sway natural frequency, Hz (ours: 2.0).
    pub sway_hz: f64,
    /// Trunk sway damping ratio (ours: 0.1).
    pub sway_damping: f64,
    /// How strongly the swing's acceleration pushes the body (ours: 0.75).
    pub sway_gain: f64,
    /// Outward bulge of the arc in y, as a fraction of the step length (ours: 0.5).
    pub arc_bulge: f64,
    /// Standard deviation of the sway velocity at the start of a stride, m/s (ours: 0.01).
    pub start_noise: f64,
    /// Durations of poses 1 to 4, s (ours: 0.4, 0.6, 0.4, 0.4).
    #[serde(deserialize_with = "crate::fixed::array")]
    pub poses: [f64; 4],
    /// Sampling and control period, s (ours: 0.01).
    pub dt: f64,
    /// A fall: the ZMP outside the support polygon longer than this, s (ours: 0.05).
    pub fall_time: f64,
    /// Error counted per sample left after a fall, m (ours: 0.1).
    pub fall_error: f64,
}

impl Default for WalkerSpec {
    fn default() -> Self {
        Self {
            height: 0.90,
            mass: 10.0,
            foot_length: 0.205,
            foot_width: 0.12,
            foot_mass: 0.11,
            leg_spacing: 0.21,
            fsr_inset: 0.01,
            fsr_max_kg: 11.3,
            fsr_step_kg: 0.01,
            fsr_noise_kg: 0.02,
            com_height: 0.45,
            leg_mass: 1.5,
            servo_lag: 0.05,
            sway_hz: 2.0,
            sway_damping: 0.1,
            sway_gain: 0.75,
            arc_bulge: 0.5,
            start_noise: 0.01,
            poses: [0.4, 0.6, 0.4, 0.4],
            dt: 0.01,
            fall_time: 0.05,
            fall_error: 0.1,
        }
    }
}

fn bad(file: &str, field: &str, value: f64, reason: &str) -> ArenaError {
    // `{:?}` writes 1e-300 as such, not as 300 digits.
    ArenaError::layout(file, field, format!("{value:?}"), reason)
}

/// The shortest sampling and control period `dt` of a walker file, s (0.1 ms).
pub const MIN_DT: f64 = 1e-4;

impl WalkerSpec {
    /// Reads a walker file's text (`file` names it in errors) and checks it.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ArenaError> {
        crate::files::parse_toml(text, file, |s: &Self| s.check(file))
    }

    /// Checks every field against its plausible range (a walker of a few kilograms to a tonne,
    /// centimetres to metres); the error names `file`, the field and its value.
    pub fn check(&self, file: &str) -> Result<(), ArenaError> {
        crate::positive_within(
            file,
            &[
                ("height", self.height, 5.0, "m"),
                ("mass", self.mass, 1000.0, "kg"),
                ("foot_length", self.foot_length, 2.0, "m"),
                ("foot_width", self.foot_width, 2.0, "m"),
                ("foot_mass", self.foot_mass, 100.0, "kg"),
                ("leg_spacing", self.leg_spacing, 2.0, "m"),
                ("fsr_max_kg", self.fsr_max_kg, 10_000.0, "kg"),
                ("fsr_step_kg", self.fsr_step_kg, 100.0, "kg"),
                ("com_height", self.com_height, 5.0, "m"),
                ("leg_mass", self.leg_mass, 500.0, "kg"),
                ("servo_lag", self.servo_lag, 10.0, "s"),
                ("sway_hz", self.sway_hz, 100.0, "Hz"),
                ("dt", self.dt, 0.1, "s"),
                ("fall_time", self.fall_time, 10.0, "s"),
                ("fall_error", self.fall_error, 10.0, "m"),
            ],
        )?;
        if self.dt < MIN_DT {
            return Err(bad(
                file,
                "dt",
                self.dt,
                &format!("must be at least {MIN_DT} s"),
            ));
        }
        let non_negative: [(&str, f64, f64); 6] = [
            ("fsr_inset", self.fsr_inset, 1.0),
            ("fsr_noise_kg", self.fsr_noise_kg, 100.0),
            ("sway_damping", self.sway_damping, 100.0),
            ("sway_gain", self.sway_gain, 100.0),
            ("arc_bulge", self.arc_bulge, 10.0),
            ("start_noise", self.start_noise, 10.0),
        ];
        for (field, v, max) in non_negative {
            if !(0.0..=max).contains(&v) {
                return Err(bad(file, field, v, &format!("must be in [0, {max}]")));
            }
        }
        for (k, &d) in self.poses.iter().enumerate() {
            if !(d >= self.dt && d <= 60.0) {
                return Err(bad(
                    file,
                    &format!("poses[{k}]"),
                    d,
                    &format!(
                        "a pose lasts at least one period dt = {} s and at most 60 s",
                        self.dt
                    ),
                ));
            }
        }
        if 2.0 * self.fsr_inset >= self.foot_width.min(self.foot_length) {
            return Err(bad(
                file,
                "foot_width",
                self.foot_width.min(self.foot_length),
                &format!(
                    "the foot is smaller than its sensor layout (FSRs {} m inside each edge)",
                    self.fsr_inset
                ),
            ));
        }
        if self.leg_mass + 2.0 * self.foot_mass >= self.mass {
            return Err(bad(
                file,
                "leg_mass",
                self.leg_mass,
                &format!("must be less than the walker's mass {} kg", self.mass),
            ));
        }
        if self.com_height >= self.height {
            return Err(bad(
                file,
                "com_height",
                self.com_height,
                &format!("must be below the walker's height {} m", self.height),
            ));
        }
        if self.leg_spacing < self.foot_width {
            return Err(bad(
                file,
                "leg_spacing",
                self.leg_spacing,
                &format!("the feet ({} m wide) would overlap", self.foot_width),
            ));
        }
        if self.fsr_max_kg < self.fsr_step_kg {
            return Err(bad(
                file,
                "fsr_max_kg",
                self.fsr_max_kg,
                "must be at least one resolution step",
            ));
        }
        Ok(())
    }

    /// Samples in poses 1 to 4 (each pose at least one).
    pub fn pose_samples(&self) -> [usize; 4] {
        self.poses.map(|d| ((d / self.dt).round() as usize).max(1))
    }

    /// FSR corner positions of a sole `[(a, b); 4]` relative to its centre, m.
    pub fn fsr_layout(&self) -> [(f64, f64); 4] {
        let a = self.foot_length / 2.0 - self.fsr_inset;
        let b = self.foot_width / 2.0 - self.fsr_inset;
        [(a, b), (a, -b), (-a, b), (-a, -b)]
    }
}

/// One FSR's reading of the true force `kg`: noise, saturation at `max`, quantisation to `step`.
pub fn fsr_read<R: Rng + ?Sized>(kg: f64, noise: f64, max: f64, step: f64, rng: &mut R) -> f64 {
    let noisy = if noise > 0.0 {
        kg + Normal::new(0.0, noise)
            .expect("noise >= 0, checked")
            .sample(rng)
    } else {
        kg
    };
    let clipped = noisy.clamp(0.0, max);
    (clipped / step).round() * step
}

/// The ZMP of forces `f` at positions `at`: `(sum F a / sum F, sum F b / sum F)`; `None` when no
/// force is measured.
pub fn fsr_zmp(f: &[f64], at: &[(f64, f64)]) -> Option<(f64, f64)> {
    let total: f64 = f.iter().sum();
    if total <= 0.0 {
        return None;
    }
    let x = f.iter().zip(at).map(|(f, p)| f * p.0).sum::<f64>() / total;
    let y = f.iter().zip(at).map(|(f, p)| f * p.1).sum::<f64>() / total;
    Some((x, y))
}

/// Which leg stands: a left stride (poses 1 to 4) stands on the left foot and swings the right.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Side {
    /// Poses 1 to 4: stance on the left foot.
    Left,
    /// Poses 5 to 8: stance on the right foot (y mirrored).
    Right,
}

/// What the posture controller gets each sample of poses 2 and 3: the sensed ZMP error and its change
/// per axis `[x, y]` (y in the stance frame: positive towards the swing leg's side is negative
/// for a left stance; the walker mirrors it so that both strides look alike).
pub type Sense = ([f64; 2], [f64; 2]);

impl Side {
    /// The other leg.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

/// What a stride hands on to the next one of a walk: the trunk's sway and its velocity per axis,
/// in the frame of the stride that ended (y mirrored into the next one's by
/// [`Walker::walk_stride`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Carry {
    /// Sway per axis `[x, y]`, m.
    pub sway: [f64; 2],
    /// Sway velocity per axis, m/s.
    pub sway_v: [f64; 2],
}

/// One stride's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Stride {
    /// Sum over the stride's samples of `|ZMP_sensed - desired|` (Euclidean), m.
    pub error: f64,
    /// Whether the walker fell.
    pub fell: bool,
    /// Sensed ZMP per sample, stance-foot frame (y mirrored for a right stride).
    pub zmp: Vec<(f64, f64)>,
    /// Desired ZMP per sample.
    pub desired: Vec<(f64, f64)>,
    /// The stance leg (a right stride's trace is mirrored: see [`Stride::walk_frame`]).
    pub side: Side,
    /// The state the next stride of a walk starts from (`None` after a fall).
    pub end: Option<Carry>,
    /// The wobble: the RMS deviation of the sensed ZMP error (sensed minus desired, both axes)
    /// from its mean over poses 2 and 3, the single-leg stance (the controller acts in pose 2,
    /// its command holds through pose 3), m (`sqrt(var_x + var_y)`; the leg's steady offset is
    /// not wobble). `None` when the stride fell before pose 3 ended.
    pub wobble: Option<f64>,
    /// The body's COM per sample as its deviation from the plan, stance-foot frame (y mirrored
    /// for a right stride), m; traced with the ZMP.
    pub com: Vec<(f64, f64)>,
}

impl Stride {
    /// A traced point `(x, y)` of this stride in the walk's frame: x from the stance foot's
    /// centre, y from the midline between the feet (the left foot at `+spacing / 2`, the right
    /// at `-spacing / 2`), where a right stride's mirrored y is turned back.
    pub fn walk_frame(&self, p: (f64, f64), spacing: f64) -> (f64, f64) {
        let y = p.1 + spacing / 2.0;
        match self.side {
            Side::Right => (p.0, -y),
            Side::Left => (p.0, y),
        }
    }
}

/// The walker arena: a checked [`WalkerSpec`].
#[derive(Clone, Debug, PartialEq)]
pub struct Walker {
    spec: WalkerSpec,
}

/// Running sums of the ZMP error over the wobble window (see [`Stride::wobble`]).
#[derive(Default)]
struct Wobble {
    n: usize,
    sum: [f64; 2],
    sq: [f64; 2],
}

impl Wobble {
    fn add(&mut self, err: [f64; 2]) {
        self.n += 1;
        for (a, e) in err.into_iter().enumerate() {
            self.sum[a] += e;
            self.sq[a] += e * e;
        }
    }

    /// `sqrt(var_x + var_y)` of the added errors (0 for none).
    fn rms(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let n = self.n as f64;
        (0..2)
            .map(|a| (self.sq[a] / n - (self.sum[a] / n).powi(2)).max(0.0))
            .sum::<f64>()
            .sqrt()
    }
}

/// Cubic Hermite through start 0, vertex `v` at t = 1/2 and goal `g` at t = 1 with zero end
/// velocities and the vertex velocity of the chord: position and second derivative (per unit
/// time squared) at `t` in [0, 1].
fn arc(t: f64, v: f64, g: f64, vertex_speed: f64) -> (f64, f64) {
    let (p0, p1, m0, m1, u) = if t < 0.5 {
        (0.0, v, 0.0, vertex_speed, t * 2.0)
    } else {
        (v, g, vertex_speed, 0.0, t * 2.0 - 1.0)
    };
    // Segment of length 1/2: tangents scaled by 1/2, second derivative by 4.
    let (m0, m1) = (m0 * 0.5, m1 * 0.5);
    let h00 = 2.0 * u.powi(3) - 3.0 * u * u + 1.0;
    let h10 = u.powi(3) - 2.0 * u * u + u;
    let h01 = -2.0 * u.powi(3) + 3.0 * u * u;
    let h11 = u.powi(3) - u * u;
    let pos = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;
    let d00 = 12.0 * u - 6.0;
    let d10 = 6.0 * u - 4.0;
    let d01 = -12.0 * u + 6.0;
    let d11 = 6.0 * u - 2.0;
    let acc = 4.0 * (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1);
    (pos, acc)
}

impl Walker {
    /// A walker from a spec, checked (`file` names it in errors).
    pub fn new(spec: WalkerSpec, file: &str) -> Result<Self, ArenaError> {
        spec.check(file)?;
        Ok(Self { spec })
    }

    /// The spec.
    pub fn spec(&self) -> &WalkerSpec {
        &self.spec
    }

    /// Samples per stride.
    pub fn stride_samples(&self) -> usize {
        self.spec.pose_samples().iter().sum()
    }

    /// The four corner forces (kg) of a sole carrying `kg` with its centre of pressure at
    /// `(x, y)` from the sole's centre: bilinear shares, clamped to the sensor rectangle.
    pub fn corner_forces(&self, kg: f64, x: f64, y: f64) -> [f64; 4] {
        let lay = self.spec.fsr_layout();
        let (a, b) = lay[0];
        let u = (0.5 + x / (2.0 * a)).clamp(0.0, 1.0);
        let v = (0.5 + y / (2.0 * b)).clamp(0.0, 1.0);
        [
            kg * u * v,
            kg * u * (1.0 - v),
            kg * (1.0 - u) * v,
            kg * (1.0 - u) * (1.0 - v),
        ]
    }

    /// The sensed ZMP of a sole carrying `kg` at `(x, y)`: noisy, saturated, quantised FSRs.
    pub fn sense_foot<R: Rng + ?Sized>(
        &self,
        kg: f64,
        x: f64,
        y: f64,
        rng: &mut R,
    ) -> Option<(f64, f64)> {
        let s = &self.spec;
        let f = self
            .corner_forces(kg, x, y)
            .map(|f| fsr_read(f, s.fsr_noise_kg, s.fsr_max_kg, s.fsr_step_kg, rng));
        fsr_zmp(&f, &s.fsr_layout())
    }

    /// Runs one stride of step length `step` (m) with the posture `controller` acting in poses 2
    /// and 3 (it returns the ankle servos' displacement per axis, m; the centre of pressure moves
    /// against it, one servo lag later, and the body with it; pose 4 holds the last command).
    /// Coordinates: the stance foot's centre is the origin, the swing foot starts at
    /// `(0, -leg_spacing)`; a right stride is simulated mirrored, so it differs from a left one
    /// only in what its generator draws.
    pub fn stride<R: Rng + ?Sized>(
        &self,
        step: f64,
        controller: impl FnMut(Sense) -> [f64; 2],
        rng: &mut R,
        keep_trace: bool,
    ) -> Result<Stride, ArenaError> {
        self.walk_stride(step, Side::Left, None, controller, rng, keep_trace)
    }

    /// One stride of a walk: standing on `side`, from the state `from` the previous stride ended
    /// in (its sway, mirrored in y into this stride's frame) or from rest (`None`: the sway
    /// velocity drawn with `start_noise`, as [`Walker::stride`]). The result's `end` is what the
    /// next stride starts from.
    pub fn walk_stride<R: Rng + ?Sized>(
        &self,
        step: f64,
        side: Side,
        from: Option<Carry>,
        mut controller: impl FnMut(Sense) -> [f64; 2],
        rng: &mut R,
        keep_trace: bool,
    ) -> Result<Stride, ArenaError> {
        let s = &self.spec;
        if !(step.is_finite() && step >= 0.0) {
            return Err(ArenaError::Candidate(format!(
                "step length {step} m is not a number >= 0"
            )));
        }
        let n = s.pose_samples();
        let total = self.stride_samples();
        let m_all = s.mass;
        let m_leg = s.leg_mass;
        let m_body = m_all - m_leg;
        let h = s.com_height;
        let dt = s.dt;
        let omega = 2.0 * std::f64::consts::PI * s.sway_hz;
        let mid_y = -s.leg_spacing / 2.0;
        let (half_x, half_y) = (s.foot_length / 2.0, s.foot_width / 2.0);
        let normal = Normal::new(0.0, s.start_noise.max(0.0)).expect("checked");
        // The pendulum: omega0^2 = g / z_c; the ankle's position servos, holding the body on
        // the plan, place the body's centre of pressure at `stiff * d + damp * d'` (d the COM's
        // deviation from the plan), which makes the deviation the trunk's compliant sway
        // (`d'' = -omega^2 d - 2 zeta omega d' + a_swing` while nothing else acts).
        let w0sq = G / h;
        let stiff = 1.0 + omega * omega / w0sq;
        let damp = 2.0 * s.sway_damping * omega / w0sq;
        // Per axis: ankle's centre-of-pressure shift, commanded shift, the COM's deviation from
        // the plan and its velocity.
        let mut ankle = [0.0f64; 2];
        let mut cmd = [0.0f64; 2];
        let (mut sway, mut sway_v) = match from {
            // The stance changes side: y is mirrored.
            Some(c) => ([c.sway[0], -c.sway[1]], [c.sway_v[0], -c.sway_v[1]]),
            None => {
                let mut draw = || {
                    if s.start_noise > 0.0 {
                        normal.sample(rng)
                    } else {
                        0.0
                    }
                };
                ([0.0f64; 2], [draw(), draw()])
            }
        };
        let mut prev_err = [0.0f64; 2];
        let mut out = Stride {
            error: 0.0,
            fell: false,
            zmp: Vec::new(),
            desired: Vec::new(),
            side,
            end: None,
            wobble: None,
            com: Vec::new(),
        };
        let mut outside = 0.0;
        let mut window = Wobble::default();
        let swing_t = (n[1] + n[2]) as f64 * dt;
        for k in 0..total {
            let (pose, i) = if k < n[0] {
                (1, k)
            } else if k < n[0] + n[1] {
                (2, k - n[0])
            } else if k < n[0] + n[1] + n[2] {
                (3, k - n[0] - n[1])
            } else {
                (4, k - n[0] - n[1] - n[2])
            };
            let frac = (i as f64 + 1.0) / n[pose - 1] as f64;
            // Desired ZMP and the swing foot.
            let (des, foot, foot_acc, lifted) = match pose {
                1 => (
                    (0.0, mid_y * (1.0 - frac)),
                    (0.0, -s.leg_spacing),
                    (0.0, 0.0),
                    false,
                ),
                2 | 3 => {
                    let t = (k - n[0]) as f64 * dt / swing_t;
                    let vs = 1.5 * step;
                    let (x, ax) = arc(t, step / 2.0, step, vs);
                    let bulge = s.arc_bulge * step;
                    let (yb, ayb) = arc(t, -bulge, 0.0, 0.0);
                    let sc = 1.0 / (swing_t * swing_t);
                    (
                        (0.0, 0.0),
                        (x, -s.leg_spacing + yb),
                        (ax * sc, ayb * sc),
                        true,
                    )
                }
                _ => (
                    (step / 2.0 * frac, mid_y * frac),
                    (step, -s.leg_spacing),
                    (0.0, 0.0),
                    false,
                ),
            };
            // The plan (a cart-table pattern for the desired ZMP that ignores the swinging
            // leg) is dynamically consistent; what moves the ZMP off it is the body's deviation
            // from the plan (the pendulum under the ankle's servos and the controller's shift)
            // and the leg's travel while lifted.
            let leg = if lifted {
                (foot.0, foot.1 + s.leg_spacing)
            } else {
                (0.0, 0.0)
            };
            let leg = [leg.0, leg.1];
            let des_a = [des.0, des.1];
            let fx = foot.0;
            // Support polygon: the stance foot when lifted, else the hull of both feet.
            let bounds = if lifted {
                [(-half_x, half_x), (-half_y, half_y)]
            } else {
                [
                    ((-half_x).min(fx - half_x), half_x.max(fx + half_x)),
                    (-s.leg_spacing - half_y, half_y),
                ]
            };
            let mut zmp_a = [0.0f64; 2];
            let mut inside = true;
            for a in 0..2 {
                // The ankle servo's lag behind its command.
                ankle[a] += (cmd[a] - ankle[a]) * (dt / s.servo_lag).min(1.0);
                let acc_in = if a == 0 { foot_acc.0 } else { foot_acc.1 };
                // The swinging leg's reaction on the body.
                let push = -s.sway_gain * acc_in;
                // The body's centre of pressure the servos and the controller ask for, and the
                // whole walker's ZMP it gives: (m_body (p_b - push / omega0^2) + m_leg q) / M.
                let p_b = stiff * sway[a] + damp * sway_v[a] + ankle[a];
                let demand = des_a[a] + (m_body * (p_b - push / w0sq) + m_leg * leg[a]) / m_all;
                // The ground's centre of pressure cannot leave the support polygon: beyond it
                // the foot rolls about its edge and the ZMP stays there.
                let (lo, hi) = bounds[a];
                let z = demand.clamp(lo, hi);
                inside &= z == demand;
                zmp_a[a] = z;
                let p_b = ((z - des_a[a]) * m_all - m_leg * leg[a]) / m_body + push / w0sq;
                // The linear inverted pendulum: d'' = omega0^2 (d - p_b) + push.
                let acc = w0sq * (sway[a] - p_b) + push;
                sway_v[a] += acc * dt;
                sway[a] += sway_v[a] * dt;
            }
            let zmp = (zmp_a[0], zmp_a[1]);
            if !(zmp.0.is_finite() && zmp.1.is_finite() && sway.iter().all(|x| x.is_finite())) {
                return Err(ArenaError::Diverged(format!(
                    "ZMP ({}, {}) at sample {k}",
                    zmp.0, zmp.1
                )));
            }
            outside = if inside { 0.0 } else { outside + dt };
            // The sensed ZMP: one foot, or the weight shared between both feet.
            let kg = m_all - if lifted { m_leg + s.foot_mass } else { 0.0 };
            let sensed = if lifted {
                self.sense_foot(kg, zmp.0, zmp.1, rng)
            } else {
                let share = (zmp.1 / -s.leg_spacing).clamp(0.0, 1.0);
                let stance = self.sense_foot(kg * (1.0 - share), zmp.0, 0.0, rng);
                let swing = self.sense_foot(kg * share, zmp.0 - foot.0, 0.0, rng);
                match (stance, swing) {
                    (Some(a), Some(b)) => {
                        let (wa, wb) = (1.0 - share, share);
                        Some((
                            (wa * a.0 + wb * (b.0 + foot.0)) / (wa + wb),
                            (wa * a.1 + wb * (b.1 + foot.1)) / (wa + wb),
                        ))
                    }
                    (a, b) => a.or(b.map(|b| (b.0 + foot.0, b.1 + foot.1))),
                }
            };
            let sensed = sensed.unwrap_or((0.0, 0.0));
            let err = [sensed.0 - des.0, sensed.1 - des.1];
            out.error += err[0].hypot(err[1]);
            if pose == 2 || pose == 3 {
                window.add(err);
            }
            if keep_trace {
                out.zmp.push(sensed);
                out.desired.push(des);
                out.com.push((sway[0], sway[1]));
            }
            if outside > s.fall_time + 1e-12 {
                out.fell = true;
                out.error += (total - k - 1) as f64 * s.fall_error;
                break;
            }
            if pose == 2 || pose == 3 {
                let de = [err[0] - prev_err[0], err[1] - prev_err[1]];
                let u = controller((err, de));
                for a in 0..2 {
                    if !u[a].is_finite() {
                        return Err(ArenaError::Candidate(format!(
                            "controller output {} on axis {a} is not finite",
                            u[a]
                        )));
                    }
                    cmd[a] = -u[a];
                }
            }
            prev_err = err;
        }
        if !out.fell {
            out.end = Some(Carry { sway, sway_v });
        }
        out.wobble = (window.n == n[1] + n[2]).then(|| window.rms());
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus as X;

    fn walker() -> Walker {
        Walker::new(WalkerSpec::default(), "test").unwrap()
    }

    #[test]
    fn zmp_of_symmetric_forces_is_the_sole_centre_and_of_known_forces_their_mean() {
        let w = walker();
        let lay = w.spec().fsr_layout();
        assert_eq!(fsr_zmp(&[2.0; 4], &lay), Some((0.0, 0.0)));
        // All on the front-left corner, then 3:1 front:back.
        let (x, y) = fsr_zmp(&[4.0, 0.0, 0.0, 0.0], &lay).unwrap();
        assert!((x - lay[0].0).abs() < 1e-12 && (y - lay[0].1).abs() < 1e-12);
        let (x, y) = fsr_zmp(&[3.0, 3.0, 1.0, 1.0], &lay).unwrap();
        assert!(
            (x - 0.5 * lay[0].0).abs() < 1e-12 && y.abs() < 1e-12,
            "{x} {y}"
        );
        assert_eq!(fsr_zmp(&[0.0; 4], &lay), None);
        // The bilinear corner forces reproduce a ZMP inside the sensors.
        let f = w.corner_forces(9.0, 0.03, -0.02);
        let (x, y) = fsr_zmp(&f, &lay).unwrap();
        assert!((x - 0.03).abs() < 1e-12 && (y + 0.02).abs() < 1e-12);
    }

    #[test]
    fn fsr_saturates_and_quantises() {
        let mut r = X::seed_from_u64(1);
        assert_eq!(fsr_read(20.0, 0.0, 11.3, 0.01, &mut r), 11.3);
        assert_eq!(fsr_read(-1.0, 0.0, 11.3, 0.01, &mut r), 0.0);
        let q = fsr_read(1.234_9, 0.0, 11.3, 0.01, &mut r);
        assert!((q - 1.23).abs() < 1e-12, "{q}");
        // Noisy readings are multiples of 10 g and spread.
        let v: Vec<f64> = (0..200)
            .map(|_| fsr_read(2.0, 0.02, 11.3, 0.01, &mut r))
            .collect();
        assert!(
            v.iter()
                .all(|x| ((x / 0.01).round() * 0.01 - x).abs() < 1e-9)
        );
        assert!(v.iter().any(|&x| x != v[0]));
    }

    #[test]
    fn bad_walker_files_are_refused_naming_the_field() {
        let e = WalkerSpec::from_toml("mass = -1.0", "w.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("w.toml") && e.contains("`mass`") && e.contains("-1"),
            "{e}"
        );
        let e = WalkerSpec::from_toml("foot_width = 0.015", "w.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("foot_width") && e.contains("smaller than its sensor layout"),
            "{e}"
        );
        let e = WalkerSpec::from_toml("wings = 2", "w.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("wings"), "{e}");
        assert!(WalkerSpec::from_toml("", "w.toml").is_ok());
        // Implausible and vanishing values are refused on their line, before any simulation.
        let e = WalkerSpec::from_toml("height = 0.9\nmass = 1e308\n", "w.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`mass` (line 2) = 1e308") && e.contains("1000] kg"),
            "{e}"
        );
        let e = WalkerSpec::from_toml("dt = 1e-300", "w.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`dt` (line 1)") && e.contains("at least 0.0001 s"),
            "{e}"
        );
    }

    /// Mean error, falls and median wobble of a walk of 50 consecutive strides of `step` m with
    /// the ankle gain `k` on the error.
    fn walk_with(w: &Walker, step: f64, k: f64) -> (f64, usize, f64) {
        let mut r = X::seed_from_u64(21);
        let (mut err, mut falls, mut wobble) = (0.0, 0, Vec::new());
        let mut at = (Side::Left, None);
        for _ in 0..50 {
            let s = w
                .walk_stride(
                    step,
                    at.0,
                    at.1,
                    |(e, _)| [k * e[0], k * e[1]],
                    &mut r,
                    false,
                )
                .unwrap();
            at = (at.0.other(), s.end);
            err += s.error;
            falls += usize::from(s.fell);
            wobble.extend(s.wobble);
        }
        wobble.sort_by(f64::total_cmp);
        let median = wobble.get(wobble.len() / 2).copied().unwrap_or(f64::NAN);
        (err / 50.0, falls, median)
    }

    #[test]
    fn the_swings_push_grows_with_the_step_length() {
        let w = walker();
        let (short, long) = (walk_with(&w, 0.01, 0.0), walk_with(&w, 0.09, 0.0));
        assert!(
            long.0 > 3.0 * short.0 && long.2 > 3.0 * short.2,
            "1 cm {short:?}, 9 cm {long:?}"
        );
    }

    #[test]
    fn an_ankle_gain_on_the_error_trades_zmp_error_for_a_steadier_body_and_the_wrong_sign_falls() {
        let w = walker();
        let (zero, gain, wrong) = (
            walk_with(&w, 0.09, 0.0),
            walk_with(&w, 0.09, 1.0),
            walk_with(&w, 0.09, -1.0),
        );
        // Shifting the centre of pressure against the error lowers the servos' effective
        // stiffness: the ZMP sways less about its mean (wobble) but the body drifts, so the
        // summed error is not lower than with the output at zero.
        assert!(gain.1 == 0 && zero.1 == 0, "{gain:?} {zero:?}");
        assert!(gain.2 < 0.9 * zero.2, "{gain:?} {zero:?}");
        assert!(gain.0 > zero.0, "{gain:?} {zero:?}");
        // The sign matters: the same gain the wrong way round throws the walker over.
        assert!(wrong.1 > 10 && wrong.0 > 1.5 * zero.0, "{wrong:?} {zero:?}");
    }

    #[test]
    fn the_controllers_output_moves_the_com_through_the_pendulum() {
        let w = walker();
        let n = w.spec().pose_samples();
        let run = |u: f64| {
            let mut r = X::seed_from_u64(6);
            w.stride(0.03, |_| [u, u], &mut r, true).unwrap()
        };
        let (zero, held) = (run(0.0), run(0.01));
        // The same draws, so the disturbance is the same: only the ankle differs.
        assert_eq!(zero.com[..n[0]], held.com[..n[0]]);
        assert_ne!(zero.com, held.com);
        // A constant output u shifts the centre of pressure by -u (behind the body's COM), so
        // the pendulum accelerates the COM towards +u in both axes from pose 2 on.
        let k = n[0] + n[1] - 1;
        let (dx, dy) = (held.com[k].0 - zero.com[k].0, held.com[k].1 - zero.com[k].1);
        assert!(dx > 1e-4 && dy > 1e-4, "{dx} {dy}");
        // And the sensed ZMP follows from the forces: it differs too.
        assert_ne!(zero.zmp[k], held.zmp[k]);
    }

    #[test]
    fn the_wobble_is_the_spread_of_the_error_about_its_mean_and_none_after_an_early_fall() {
        let mut steady = Wobble::default();
        let mut swing = Wobble::default();
        for k in 0..10 {
            steady.add([0.02, -0.01]);
            let s = if k % 2 == 0 { 0.01 } else { -0.01 };
            swing.add([0.03 + s, 0.0]);
        }
        assert!(steady.rms() < 1e-8, "{}", steady.rms());
        assert!((swing.rms() - 0.01).abs() < 1e-9, "{}", swing.rms());
        let w = walker();
        let mut r = X::seed_from_u64(2);
        // A wrong-signed gain throws the walker over in pose 2: no wobble to measure.
        let fell = w
            .stride(0.09, |(e, _)| [-3.0 * e[0], -3.0 * e[1]], &mut r, false)
            .unwrap();
        assert!(fell.fell && fell.wobble.is_none(), "{fell:?}");
        let stood = w.stride(0.03, |_| [0.0; 2], &mut r, false).unwrap();
        assert!(!stood.fell && stood.wobble.is_some_and(|x| x > 0.0));
    }

    #[test]
    fn a_stride_is_a_function_of_the_seed() {
        let w = walker();
        let ctl = |(e, de): Sense| [0.002 * e[0] + 0.01 * de[0], 0.002 * e[1] + 0.01 * de[1]];
        let a = w.stride(0.05, ctl, &mut X::seed_from_u64(3), true).unwrap();
        let b = w.stride(0.05, ctl, &mut X::seed_from_u64(3), true).unwrap();
        let c = w.stride(0.05, ctl, &mut X::seed_from_u64(4), true).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.error, c.error);
        assert!(!a.fell);
        assert_eq!(a.zmp.len(), w.stride_samples());
    }

    #[test]
    fn a_walk_alternates_sides_carries_the_sway_and_mirrors_the_right_strides_trace() {
        let w = walker();
        let spacing = w.spec().leg_spacing;
        let mut r = X::seed_from_u64(8);
        let left = w
            .walk_stride(0.03, Side::Left, None, |_| [0.0; 2], &mut r, true)
            .unwrap();
        let end = left.end.expect("no fall at 3 cm");
        assert!(end.sway_v.iter().any(|v| *v != 0.0));
        let mut r2 = X::seed_from_u64(9);
        let right = w
            .walk_stride(0.03, Side::Right, Some(end), |_| [0.0; 2], &mut r2, true)
            .unwrap();
        // The same generator and a still trunk give another stride: the carried sway acts
        // (a still carry draws no start noise, so only the sway differs).
        let still = w
            .walk_stride(
                0.03,
                Side::Right,
                Some(Carry::default()),
                |_| [0.0; 2],
                &mut X::seed_from_u64(9),
                true,
            )
            .unwrap();
        assert_ne!(right.zmp, still.zmp);
        // In the walk's frame the left stride's desired ZMP ends between the feet and moves to
        // the left foot (+spacing/2) in its pose 2; the right one's to the right foot.
        let n = w.spec().pose_samples();
        let at = |st: &Stride, k: usize| st.walk_frame(st.desired[k], spacing);
        assert!((at(&left, n[0]).1 - spacing / 2.0).abs() < 1e-12);
        assert!((at(&right, n[0]).1 + spacing / 2.0).abs() < 1e-12);
        let last = w.stride_samples() - 1;
        assert!(at(&left, last).1.abs() < 1e-12 && at(&right, last).1.abs() < 1e-12);
        // A fall hands nothing on.
        let mut fell = None;
        let mut r = X::seed_from_u64(1);
        for _ in 0..50 {
            let s = w
                .walk_stride(
                    0.09,
                    Side::Left,
                    None,
                    |(e, _)| [-2.0 * e[0], -2.0 * e[1]],
                    &mut r,
                    false,
                )
                .unwrap();
            if s.fell {
                fell = Some(s);
                break;
            }
        }
        assert_eq!(fell.expect("a wrong-signed gain falls").end, None);
    }
}

#[cfg(test)]
mod file_tests {
    use super::*;

    #[test]
    fn the_shipped_walker_file_is_the_default() {
        let text = include_str!("../robots/walker.toml");
        assert_eq!(
            WalkerSpec::from_toml(text, "walker.toml").unwrap(),
            WalkerSpec::default()
        );
    }
}
