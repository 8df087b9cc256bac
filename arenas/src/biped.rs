//! A kinematic 12-joint biped (six joints per leg) with a static force model: the data of the
//! TSK identification relations of Wongsuwarn and Laowattana (joint angles, foot positions, force
//! positions).
//!
//! Frame: x forward, y left, z up, origin at the pelvis. Each leg has hip yaw, hip roll, hip
//! pitch, knee pitch, ankle pitch and ankle roll (`theta1..6` left, `theta7..12` right), a thigh
//! and a shank of 0.3 m and a sole 0.05 m below the ankle; the hips are 0.1 m left and right of
//! the pelvis. The foot positions are the soles' by forward kinematics. The force positions
//! (centres of pressure in each foot's frame, what a foot force/torque sensor gives) come from a
//! static model: the load is shared between the feet by the lever rule about the pelvis
//! projection (a lifted foot carries none), and each loaded foot's centre of pressure moves
//! towards the body's projection and with the foot's tilt, within the sole (0.1 m half-length,
//! 0.05 m half-width). An unloaded foot reads 0.
//!
//! The motions are those the paper recorded: standing, inclining left, right, forward and
//! backward, squatting and lifting either leg, each a smooth transition to a posture of random
//! amplitude held for a while, in random order. Every reading gets Gaussian noise.

use rand::{Rng, RngExt};
use rand_distr::{Distribution, Normal};

/// Thigh length (m).
pub const THIGH: f64 = 0.3;
/// Shank length (m).
pub const SHANK: f64 = 0.3;
/// Ankle height above the sole (m).
pub const ANKLE: f64 = 0.05;
/// Half the distance between the hips (m).
pub const HIP: f64 = 0.1;

/// One reading of the biped.
#[derive(Clone, Debug, PartialEq)]
pub struct BipedSample {
    /// Joint angles (rad): left hip yaw, roll, pitch, knee, ankle pitch, roll; then the right's.
    pub joints: [f64; 12],
    /// Sole positions (m): left x, y, z, right x, y, z.
    pub feet: [f64; 6],
    /// Force positions (m, in each foot's frame): right x, y, left x, y (the paper's RFP_x,
    /// RFP_y, LFP_x, LFP_y).
    pub forces: [f64; 4],
}

/// The column names of [`BipedSample`] as [`biped_csv`] writes them.
pub const BIPED_COLUMNS: [&str; 22] = [
    "theta1", "theta2", "theta3", "theta4", "theta5", "theta6", "theta7", "theta8", "theta9",
    "theta10", "theta11", "theta12", "LF_x", "LF_y", "LF_z", "RF_x", "RF_y", "RF_z", "RFP_x",
    "RFP_y", "LFP_x", "LFP_y",
];

fn rot_x(a: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]]
}
fn rot_y(a: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]]
}
fn rot_z(a: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]
}
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// The sole position of a leg whose hip is at `(0, side * HIP, 0)`, for its six joint angles.
pub fn sole(q: &[f64], side: f64) -> [f64; 3] {
    let foot = rot_y(q[4], rot_x(q[5], [0.0, 0.0, -ANKLE]));
    let shank = rot_y(q[3], add([0.0, 0.0, -SHANK], foot));
    let leg = rot_z(
        q[0],
        rot_x(q[1], rot_y(q[2], add([0.0, 0.0, -THIGH], shank))),
    );
    add([0.0, side * HIP, 0.0], leg)
}

/// The static force model: the force positions (right x, y, left x, y) for the joint angles
/// and sole positions.
pub fn forces(joints: &[f64; 12], feet: &[f64; 6]) -> [f64; 4] {
    let (l, r) = (&feet[0..3], &feet[3..6]);
    // The lower foot is on the ground; a foot 1 cm or more above it carries no load.
    let ground = l[2].min(r[2]);
    let on = |f: &[f64]| ((0.01 - (f[2] - ground)) / 0.01).clamp(0.0, 1.0);
    let lever = ((0.0 - r[1]) / (l[1] - r[1])).clamp(0.0, 1.0);
    let (mut wl, mut wr) = (lever * on(l), (1.0 - lever) * on(r));
    let total = wl + wr;
    if total > 0.0 {
        wl /= total;
        wr /= total;
    }
    let cop = |f: &[f64], q: &[f64], w: f64| -> [f64; 2] {
        if w <= 0.0 {
            return [0.0, 0.0];
        }
        // The foot's pitch and roll against the ground shift the pressure to the toe or heel.
        let pitch = q[2] + q[3] + q[4];
        let roll = q[1] + q[5];
        let x = (0.6 * (0.0 - f[0]) + 0.08 * (4.0 * pitch).tanh()) * (0.5 + 0.5 * w);
        let y = (0.4 * (0.0 - f[1]) * (1.0 - w) + 0.04 * (6.0 * roll).tanh()) * (0.5 + 0.5 * w);
        [x.clamp(-0.1, 0.1), y.clamp(-0.05, 0.05)]
    };
    let cr = cop(r, &joints[6..12], wr);
    let cl = cop(l, &joints[0..6], wl);
    [cr[0], cr[1], cl[0], cl[1]]
}

/// A posture: the latent motion variables.
#[derive(Clone, Copy, Debug, Default)]
struct Posture {
    /// Inclination left (+) / right (-), rad.
    side: f64,
    /// Inclination forward (+) / backward (-), rad.
    front: f64,
    /// Squat depth, rad of knee.
    squat: f64,
    /// Left and right leg lift, rad of hip pitch.
    lift: [f64; 2],
    /// Hip yaw, rad.
    yaw: f64,
}

impl Posture {
    fn lerp(a: &Self, b: &Self, s: f64) -> Self {
        let m = |x: f64, y: f64| x + (y - x) * s;
        Self {
            side: m(a.side, b.side),
            front: m(a.front, b.front),
            squat: m(a.squat, b.squat),
            lift: [m(a.lift[0], b.lift[0]), m(a.lift[1], b.lift[1])],
            yaw: m(a.yaw, b.yaw),
        }
    }

    fn joints(&self) -> [f64; 12] {
        let mut q = [0.0; 12];
        for (leg, lift) in self.lift.iter().enumerate() {
            let k = &mut q[leg * 6..leg * 6 + 6];
            let bend = self.squat + 2.0 * lift;
            k[0] = if leg == 0 { self.yaw } else { -self.yaw };
            k[1] = self.side;
            k[2] = -0.5 * self.squat - lift - self.front;
            k[3] = bend;
            k[4] = -0.5 * self.squat - lift + self.front * 0.8;
            k[5] = -self.side * 0.9;
        }
        q
    }
}

/// `n` readings of the biped going through random motions, with Gaussian noise of standard
/// deviation `noise` rad on the angles and `noise / 10` m on the positions.
pub fn biped_data<R: Rng>(n: usize, noise: f64, rng: &mut R) -> Vec<BipedSample> {
    let ang = Normal::new(0.0, noise.max(0.0)).expect("a finite standard deviation");
    let pos = Normal::new(0.0, noise.max(0.0) / 10.0).expect("a finite standard deviation");
    let mut out = Vec::with_capacity(n);
    let mut from = Posture::default();
    while out.len() < n {
        let amp: f64 = rng.random_range(0.3..1.0);
        let mut to = Posture {
            yaw: rng.random_range(-0.05..0.05),
            ..Posture::default()
        };
        match rng.random_range(0..8) {
            0 => {}
            1 => to.side = 0.15 * amp,
            2 => to.side = -0.15 * amp,
            3 => to.front = 0.2 * amp,
            4 => to.front = -0.15 * amp,
            5 => to.squat = 0.8 * amp,
            6 => {
                to.side = 0.12 * amp;
                to.lift[1] = 0.4 * amp;
            }
            _ => {
                to.side = -0.12 * amp;
                to.lift[0] = 0.4 * amp;
            }
        }
        let moving = rng.random_range(30..90);
        let holding = rng.random_range(10..40);
        for k in 0..moving + holding {
            if out.len() == n {
                break;
            }
            let s = (k as f64 / moving as f64).min(1.0);
            let p = Posture::lerp(&from, &to, 0.5 - 0.5 * (std::f64::consts::PI * s).cos());
            let q = p.joints();
            let l = sole(&q[0..6], 1.0);
            let r = sole(&q[6..12], -1.0);
            let feet = [l[0], l[1], l[2], r[0], r[1], r[2]];
            let f = forces(&q, &feet);
            let mut joints = q;
            joints.iter_mut().for_each(|v| *v += ang.sample(rng));
            let mut feet = feet;
            feet.iter_mut().for_each(|v| *v += pos.sample(rng));
            let mut forces = f;
            forces.iter_mut().for_each(|v| *v += pos.sample(rng) * 0.5);
            out.push(BipedSample {
                joints,
                feet,
                forces,
            });
        }
        from = to;
    }
    out
}

/// The readings as CSV text with the header [`BIPED_COLUMNS`], six decimals (micro-radians and
/// micrometres, below the noise).
pub fn biped_csv(samples: &[BipedSample]) -> String {
    let mut s = BIPED_COLUMNS.join(",");
    s.push('\n');
    for b in samples {
        let row: Vec<String> = b
            .joints
            .iter()
            .chain(&b.feet)
            .chain(&b.forces)
            .map(|v| format!("{v:.6}"))
            .collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn standing_straight_puts_the_soles_below_the_hips() {
        let l = sole(&[0.0; 6], 1.0);
        assert!((l[0]).abs() < 1e-12 && (l[1] - HIP).abs() < 1e-12);
        assert!((l[2] + THIGH + SHANK + ANKLE).abs() < 1e-12);
        // Knee bent 90 degrees: the shank points backwards.
        let b = sole(
            &[0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0],
            -1.0,
        );
        assert!(
            (b[0] + SHANK + ANKLE).abs() < 1e-9 && (b[2] + THIGH).abs() < 1e-9,
            "{b:?}"
        );
    }

    #[test]
    fn a_lifted_foot_carries_no_load_and_data_are_reproducible() {
        let mut p = Posture::default();
        p.lift[0] = 0.4;
        let q = p.joints();
        let l = sole(&q[0..6], 1.0);
        let r = sole(&q[6..12], -1.0);
        assert!(l[2] > r[2] + 0.01);
        let f = forces(&q, &[l[0], l[1], l[2], r[0], r[1], r[2]]);
        assert_eq!((f[2], f[3]), (0.0, 0.0));
        let a = biped_data(
            500,
            0.005,
            &mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1),
        );
        let b = biped_data(
            500,
            0.005,
            &mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1),
        );
        assert_eq!(a, b);
        assert_eq!(a.len(), 500);
    }
}
