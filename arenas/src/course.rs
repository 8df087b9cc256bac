//! The infrared obstacle course (the FQL obstacle-avoidance paper): a 1.0 m x 0.5 m box with obstacles of different shapes
//! and a small differential robot with three infrared range sensors.

use rand::{Rng, RngExt};
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::geometry::{
    clearance_circle, clearance_rect, clearance_walls, ray_circle, ray_rect, ray_walls, steering,
};
use crate::{ArenaError, Environment, Step};

/// The box and its obstacles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CourseLayout {
    /// Width of the box (x), metres.
    pub width: f64,
    /// Height of the box (y), metres.
    pub height: f64,
    /// Axis-aligned rectangles `[x0, y0, x1, y1]`.
    #[serde(deserialize_with = "crate::fixed::arrays")]
    pub rects: Vec<[f64; 4]>,
    /// Circles `[cx, cy, r]`.
    #[serde(deserialize_with = "crate::fixed::arrays")]
    pub circles: Vec<[f64; 3]>,
}

impl Default for CourseLayout {
    /// The paper's box (about 1 m x 0.5 m) with two obstacles of different shapes: a rectangle
    /// in the left half and a circle in the right half.
    fn default() -> Self {
        Self {
            width: 1.0,
            height: 0.5,
            rects: vec![[0.28, 0.15, 0.40, 0.30]],
            circles: vec![[0.72, 0.30, 0.07]],
        }
    }
}

/// The robot and its sensors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CourseRobot {
    /// Body radius, metres.
    pub radius: f64,
    /// Forward speed when going straight, m/s; turning at full rate halves it.
    pub speed: f64,
    /// Turn rate at action +1 (left) or -1 (right), rad/s.
    pub turn_rate: f64,
    /// Control period, seconds.
    pub dt: f64,
    /// Range at which a sensor starts to see (reads 1), metres from the body's surface.
    pub sensor_range: f64,
    /// Sensor directions relative to the heading, degrees (left positive).
    pub sensor_angles: Vec<f64>,
    /// Standard deviation of Gaussian noise added to each reading (reading units, 0 = none).
    pub noise: f64,
    /// Control steps per trial.
    pub steps: usize,
}

impl Default for CourseRobot {
    fn default() -> Self {
        Self {
            radius: 0.04,
            speed: 0.10,
            turn_rate: 2.0,
            dt: 0.1,
            sensor_range: 0.20,
            sensor_angles: vec![45.0, 0.0, -45.0],
            noise: 0.0,
            steps: 600,
        }
    }
}

/// What the course records of a trial: positions, collisions.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Robot positions, one per control step (after the step), starting at the reset pose.
    pub positions: Vec<(f64, f64)>,
    /// Where collisions happened (the robot is then put back at a free pose).
    pub collisions: Vec<(f64, f64)>,
}

/// The obstacle course as a step-wise [`Environment`].
///
/// Observation: one reading per sensor, `0..=255`: `round(255 * (1 - d / sensor_range))` for a
/// free distance `d` from the body's surface to the nearest wall or obstacle along the sensor's
/// ray, 0 beyond the range, 255 touching (a linear distance-to-reading curve). Action: one
/// number `a` in `[-1, 1]`: turn rate `a * turn_rate` (positive = left), forward speed
/// `speed * (1 - |a| / 2)`. Reward (the paper's eq. 8) from the largest reading `d_s`: -1 on a
/// collision or `d_s > 250`, 0 if `d_s > 180`, else +1. After a collision the robot is put back at
/// a free pose drawn from the episode's generator: the step is terminal for learning
/// ([`Step::terminated`]) and [`Step::restarted`], its observation the new pose's first. The
/// episode ends after `steps` steps ([`Step::truncated`], a time limit).
#[derive(Clone, Debug)]
pub struct ObstacleCourse {
    layout: CourseLayout,
    robot: CourseRobot,
    pose: (f64, f64, f64),
    step: usize,
    collisions: usize,
    trace: Trace,
    record: bool,
}

/// The actions of the paper's five singletons: turn right, rather right, forward, rather left,
/// turn left.
pub const COURSE_ACTIONS: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];

/// The most control steps of a trial.
pub const MAX_STEPS: usize = 10_000_000;

impl ObstacleCourse {
    /// A course, checked: every obstacle inside the box, positive sizes, a robot that fits.
    pub fn new(layout: CourseLayout, robot: CourseRobot, file: &str) -> Result<Self, ArenaError> {
        let bad = |field: &str, value: String, reason: &str| {
            Err(ArenaError::layout(file, field, value, reason))
        };
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !pos(layout.width) || !pos(layout.height) {
            return bad(
                "course.width/height",
                format!("{} x {}", layout.width, layout.height),
                "must be positive",
            );
        }
        if layout.width > 100.0 || layout.height > 100.0 {
            return bad(
                "course.width/height",
                format!("{} x {}", layout.width, layout.height),
                "at most 100 m (the course is a tabletop box)",
            );
        }
        for (k, r) in layout.rects.iter().enumerate() {
            if !(r.iter().all(|v| v.is_finite()) && r[0] < r[2] && r[1] < r[3]) {
                return bad(
                    &format!("course.rects[{k}]"),
                    format!("{r:?}"),
                    "needs x0 < x1 and y0 < y1",
                );
            }
            if r[0] < 0.0 || r[1] < 0.0 || r[2] > layout.width || r[3] > layout.height {
                return bad(
                    &format!("course.rects[{k}]"),
                    format!("{r:?}"),
                    "lies outside the box",
                );
            }
        }
        for (k, c) in layout.circles.iter().enumerate() {
            if !(c.iter().all(|v| v.is_finite()) && c[2] > 0.0) {
                return bad(
                    &format!("course.circles[{k}]"),
                    format!("{c:?}"),
                    "needs a positive radius",
                );
            }
            if c[0] - c[2] < 0.0
                || c[1] - c[2] < 0.0
                || c[0] + c[2] > layout.width
                || c[1] + c[2] > layout.height
            {
                return bad(
                    &format!("course.circles[{k}]"),
                    format!("{c:?}"),
                    "lies outside the box",
                );
            }
        }
        // Positive, and below a bound no robot of this arena comes near (so no product of them
        // overflows and no trial is absurd).
        for (f, v, max, unit) in [
            ("robot.radius", robot.radius, 10.0, "m"),
            ("robot.speed", robot.speed, 100.0, "m/s"),
            ("robot.turn_rate", robot.turn_rate, 1000.0, "rad/s"),
            ("robot.dt", robot.dt, 10.0, "s"),
            ("robot.sensor_range", robot.sensor_range, 1000.0, "m"),
        ] {
            if !pos(v) {
                return bad(f, format!("{v:?}"), "must be a positive number");
            }
            if v > max {
                return bad(f, format!("{v:?}"), &format!("at most {max} {unit}"));
            }
        }
        if !(robot.noise.is_finite() && (0.0..=255.0).contains(&robot.noise)) {
            return bad(
                "robot.noise",
                format!("{:?}", robot.noise),
                "a standard deviation from 0 to 255 (sensor units)",
            );
        }
        if let Some(a) = robot
            .sensor_angles
            .iter()
            .find(|a| !(a.is_finite() && (-360.0..=360.0).contains(*a)))
        {
            return bad(
                "robot.sensor_angles",
                format!("{:?}", robot.sensor_angles),
                &format!("angles in degrees from -360 to 360 ({a} is not)"),
            );
        }
        if robot.steps > MAX_STEPS {
            return bad(
                "robot.steps",
                robot.steps.to_string(),
                &format!("at most {MAX_STEPS}"),
            );
        }
        if robot.steps == 0 || robot.sensor_angles.is_empty() {
            return bad(
                "robot.steps/sensor_angles",
                format!("{} / {:?}", robot.steps, robot.sensor_angles),
                "need at least one",
            );
        }
        if 2.0 * robot.radius >= layout.width.min(layout.height) {
            return bad(
                "robot.radius",
                robot.radius.to_string(),
                "the robot does not fit in the box",
            );
        }
        Ok(Self {
            layout,
            robot,
            pose: (0.0, 0.0, 0.0),
            step: 0,
            collisions: 0,
            trace: Trace::default(),
            record: true,
        })
    }

    /// The layout.
    pub fn layout(&self) -> &CourseLayout {
        &self.layout
    }

    /// The robot's parameters.
    pub fn robot(&self) -> &CourseRobot {
        &self.robot
    }

    /// The pose `(x, y, heading)`.
    pub fn pose(&self) -> (f64, f64, f64) {
        self.pose
    }

    /// Puts the robot at `pose` (for tests and scripted starts).
    pub fn set_pose(&mut self, pose: (f64, f64, f64)) {
        self.pose = pose;
    }

    /// Collisions so far in this episode.
    pub fn collisions(&self) -> usize {
        self.collisions
    }

    /// What this episode recorded.
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// Turns recording of positions on or off (on by default).
    pub fn set_recording(&mut self, on: bool) {
        self.record = on;
    }

    /// Distance from the centre `(x, y)` to the nearest surface (negative inside an obstacle).
    pub fn clearance(&self, x: f64, y: f64) -> f64 {
        let l = &self.layout;
        let d = l
            .rects
            .iter()
            .fold(clearance_walls(x, y, l.width, l.height), |d, r| {
                d.min(clearance_rect(x, y, r))
            });
        l.circles
            .iter()
            .fold(d, |d, c| d.min(clearance_circle(x, y, c)))
    }

    /// Distance along the ray from `(x, y)` in direction `phi` to the first wall or obstacle.
    pub fn ray(&self, x: f64, y: f64, phi: f64) -> f64 {
        let (dx, dy) = (phi.cos(), phi.sin());
        let l = &self.layout;
        let t = l
            .rects
            .iter()
            .fold(ray_walls(x, y, dx, dy, l.width, l.height), |t, r| {
                t.min(ray_rect(x, y, dx, dy, r))
            });
        l.circles
            .iter()
            .fold(t, |t, c| t.min(ray_circle(x, y, dx, dy, c)))
            .max(0.0)
    }

    /// The readings of every sensor at the current pose (without noise).
    pub fn readings(&self, out: &mut [f64]) {
        let (x, y, th) = self.pose;
        let r = self.robot.radius;
        for (o, &deg) in out.iter_mut().zip(&self.robot.sensor_angles) {
            let phi = th + deg.to_radians();
            let (sx, sy) = (x + r * phi.cos(), y + r * phi.sin());
            let d = self.ray(sx, sy, phi);
            *o = (255.0 * (1.0 - d / self.robot.sensor_range))
                .clamp(0.0, 255.0)
                .round();
        }
    }

    fn observe<R: Rng + ?Sized>(&self, rng: &mut R, out: &mut [f64]) {
        self.readings(out);
        if self.robot.noise > 0.0 {
            let n = Normal::new(0.0, self.robot.noise).expect("noise >= 0, checked");
            for o in out.iter_mut() {
                *o = (*o + n.sample(rng)).clamp(0.0, 255.0).round();
            }
        }
    }

    fn free_pose<R: Rng + ?Sized>(&self, rng: &mut R) -> (f64, f64, f64) {
        let margin = self.robot.radius + 0.02;
        let l = &self.layout;
        for _ in 0..10_000 {
            let x = rng.random_range(0.0..l.width);
            let y = rng.random_range(0.0..l.height);
            if self.clearance(x, y) >= margin {
                let th = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                return (x, y, th);
            }
        }
        // The layout leaves no room: the centre of the box is the best that can be done.
        (l.width / 2.0, l.height / 2.0, 0.0)
    }
}

impl Environment for ObstacleCourse {
    fn observation_size(&self) -> usize {
        self.robot.sensor_angles.len()
    }

    fn action_size(&self) -> usize {
        1
    }

    fn reset<R: Rng + ?Sized>(&mut self, rng: &mut R, observation: &mut [f64]) {
        self.pose = self.free_pose(rng);
        self.step = 0;
        self.collisions = 0;
        self.trace = Trace::default();
        if self.record {
            self.trace.positions.push((self.pose.0, self.pose.1));
        }
        self.observe(rng, observation);
    }

    fn step<R: Rng + ?Sized>(
        &mut self,
        action: &[f64],
        rng: &mut R,
        observation: &mut [f64],
    ) -> Result<Step, ArenaError> {
        let a = steering(action)?;
        let rb = &self.robot;
        let (x, y, th) = self.pose;
        let th = th + a * rb.turn_rate * rb.dt;
        let v = rb.speed * (1.0 - 0.5 * a.abs());
        let (nx, ny) = (x + v * th.cos() * rb.dt, y + v * th.sin() * rb.dt);
        self.step += 1;
        let collided = self.clearance(nx, ny) < rb.radius;
        let reward = if collided {
            self.collisions += 1;
            if self.record {
                self.trace.collisions.push((nx, ny));
            }
            self.pose = self.free_pose(rng);
            self.observe(rng, observation);
            -1.0
        } else {
            self.pose = (nx, ny, th);
            self.observe(rng, observation);
            let ds = observation.iter().copied().fold(0.0, f64::max);
            if ds > 250.0 {
                -1.0
            } else if ds > 180.0 {
                0.0
            } else {
                1.0
            }
        };
        if self.record {
            self.trace.positions.push((self.pose.0, self.pose.1));
        }
        Ok(Step {
            reward,
            // A collision ends a life: terminal for learning, and the observation is already
            // the new pose's. The trial itself goes on to its step limit.
            terminated: collided,
            truncated: self.step >= self.robot.steps,
            restarted: collided,
        })
    }

    fn counters(&self) -> Vec<(&'static str, f64)> {
        vec![("collisions", self.collisions as f64)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn course() -> ObstacleCourse {
        ObstacleCourse::new(
            CourseLayout {
                rects: vec![],
                circles: vec![],
                ..CourseLayout::default()
            },
            CourseRobot::default(),
            "test",
        )
        .unwrap()
    }

    #[test]
    fn facing_a_wall_at_known_distance_reads_it() {
        let mut c = course();
        // Centre at x = 0.85, facing +x: the front sensor sits at 0.89, the wall at 1.0.
        c.set_pose((0.85, 0.25, 0.0));
        let mut r = [0.0; 3];
        c.readings(&mut r);
        let d: f64 = 1.0 - 0.89;
        assert_eq!(r[1], (255.0 * (1.0 - d / 0.2)).round());
        // The 45-degree sensors see the wall at d / cos(45) (further along the slanted ray).
        let s = 0.85 + 0.04 * std::f64::consts::FRAC_1_SQRT_2;
        let d45 = (1.0 - s) * std::f64::consts::SQRT_2;
        assert_eq!(r[0], (255.0 * (1.0 - d45 / 0.2)).round());
        assert_eq!(r[0], r[2]);
        // Far from everything: 0.
        c.set_pose((0.5, 0.25, 0.0));
        c.readings(&mut r);
        assert_eq!(r, [0.0; 3]);
    }

    #[test]
    fn rays_hit_rectangles_and_circles() {
        let c = ObstacleCourse::new(
            CourseLayout {
                width: 1.0,
                height: 0.5,
                rects: vec![[0.5, 0.2, 0.6, 0.3]],
                circles: vec![[0.2, 0.25, 0.05]],
            },
            CourseRobot::default(),
            "t",
        )
        .unwrap();
        assert!((c.ray(0.3, 0.25, 0.0) - 0.2).abs() < 1e-12);
        assert!((c.ray(0.4, 0.25, std::f64::consts::PI) - 0.15).abs() < 1e-12);
        assert!((c.ray(0.55, 0.1, std::f64::consts::FRAC_PI_2) - 0.1).abs() < 1e-12);
        assert!((c.clearance(0.3, 0.25) - 0.05).abs() < 1e-12);
        assert!(c.clearance(0.55, 0.25) < 0.0);
    }

    #[test]
    fn collision_costs_minus_one_and_respawns_free() {
        let mut c = course();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let mut obs = [0.0; 3];
        c.reset(&mut rng, &mut obs);
        c.set_pose((0.955, 0.25, 0.0));
        let s = c.step(&[0.0], &mut rng, &mut obs).unwrap();
        assert_eq!(s.reward, -1.0);
        // Terminal for learning, but the trial goes on from the new pose.
        assert!(
            s.terminated && s.restarted && !s.truncated && !s.done(),
            "{s:?}"
        );
        let mut fresh = [0.0; 3];
        c.readings(&mut fresh);
        assert_eq!(obs, fresh, "the observation is the new pose's");
        assert_eq!(c.collisions(), 1);
        let (x, y, _) = c.pose();
        assert!(c.clearance(x, y) >= 0.06 - 1e-12);
        assert_eq!(c.trace().collisions.len(), 1);
    }

    #[test]
    fn the_step_limit_truncates_and_a_free_step_runs_on() {
        let mut c = ObstacleCourse::new(
            CourseLayout {
                rects: vec![],
                circles: vec![],
                ..CourseLayout::default()
            },
            CourseRobot {
                steps: 3,
                ..CourseRobot::default()
            },
            "test",
        )
        .unwrap();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let mut obs = [0.0; 3];
        c.reset(&mut rng, &mut obs);
        // Circling on the spot in the middle of the empty box never touches a wall.
        c.set_pose((0.5, 0.25, 0.0));
        let steps: Vec<Step> = (0..3)
            .map(|_| c.step(&[1.0], &mut rng, &mut obs).unwrap())
            .collect();
        assert_eq!(steps[0], Step::running(1.0));
        assert_eq!(steps[1], Step::running(1.0));
        assert!(steps[2].truncated && !steps[2].terminated && steps[2].done());
    }

    #[test]
    fn bad_layouts_are_refused() {
        let e = ObstacleCourse::new(
            CourseLayout {
                circles: vec![[0.98, 0.25, 0.05]],
                ..CourseLayout::default()
            },
            CourseRobot::default(),
            "course.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("course.toml") && e.contains("circles[0]") && e.contains("outside"),
            "{e}"
        );
    }
}
