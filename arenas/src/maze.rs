//! The maze (seed 003): a square world with rectangular obstacles and a sonar robot with five
//! range sensors.

use std::path::Path;

use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::geometry::{clearance_rect, clearance_walls, ray_rect, ray_walls, steering};
use crate::{ArenaError, Environment, Step};

/// A maze layout, as written in a TOML file under `arenas/layouts/`.
///
/// ```toml
/// size = 10.0                 # the world is size x size metres
/// start = [1.0, 9.0, -90.0]   # x, y (m) and heading (degrees, 0 = +x, counterclockwise)
/// goal = [9.0, 1.0]           # optional
/// obstacles = [[3.0, 0.0, 3.5, 7.0]]   # rectangles [x0, y0, x1, y1]
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeLayout {
    /// Side of the square world, metres.
    #[serde(default = "ten")]
    pub size: f64,
    /// Start pose: x, y and heading in degrees.
    pub start: [f64; 3],
    /// Goal position, if any.
    #[serde(default)]
    pub goal: Option<[f64; 2]>,
    /// Rectangular obstacles `[x0, y0, x1, y1]`.
    #[serde(default)]
    pub obstacles: Vec<[f64; 4]>,
}

fn ten() -> f64 {
    10.0
}

/// The sonar robot (DESIGN.md "Maze").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SonarRobot {
    /// Constant forward speed, m/s.
    pub speed: f64,
    /// Turn rate at output 1, rad/s (positive output turns clockwise).
    pub max_turn: f64,
    /// Control period, s.
    pub dt: f64,
    /// Body radius, m.
    pub radius: f64,
    /// Sensor range, m.
    pub range: f64,
    /// Standard deviation of Gaussian noise on each reading, m.
    pub noise: f64,
    /// Bias added to each reading, m.
    pub bias: f64,
    /// Control steps at most per episode.
    pub steps: usize,
    /// Distance to the goal that counts as reaching it, m.
    pub goal_radius: f64,
}

impl Default for SonarRobot {
    fn default() -> Self {
        Self {
            speed: 0.1,
            max_turn: 0.5,
            dt: 0.1,
            radius: 0.15,
            range: 5.0,
            noise: 0.0,
            bias: 0.0,
            steps: 2000,
            goal_radius: 0.3,
        }
    }
}

/// The five sensors' directions relative to the heading, degrees (left positive), in the order
/// of a rule's fields: front, 45 left, 90 left, 45 right, 90 right.
pub const SONAR_ANGLES: [f64; 5] = [0.0, 45.0, 90.0, -45.0, -90.0];

/// How an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Ending {
    /// Still running.
    Running,
    /// The body touched a wall or an obstacle.
    Collision,
    /// Within `goal_radius` of the goal.
    Goal,
    /// The step limit.
    Steps,
}

/// The maze as a step-wise [`Environment`]: observation = five distances (m) from the robot's
/// centre to the nearest wall or obstacle along each sensor's ray, capped at the range, with
/// optional noise and bias; action = one number `u` in `[-1, 1]`, turn rate `u * max_turn`
/// clockwise. Reward per step: the progress towards the goal (m), or the distance travelled when
/// there is no goal. Touching a wall or obstacle ends the episode.
#[derive(Clone, Debug)]
pub struct Maze {
    layout: MazeLayout,
    robot: SonarRobot,
    pose: (f64, f64, f64),
    step: usize,
    ending: Ending,
    path_length: f64,
    trajectory: Vec<(f64, f64)>,
    record: bool,
}

impl MazeLayout {
    /// Reads and checks a layout file; errors name the file, the field and the value.
    pub fn load(path: &Path) -> Result<Self, ArenaError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ArenaError::Layout {
            file: file.clone(),
            field: "-".into(),
            value: "-".into(),
            reason: e.to_string(),
        })?;
        let layout: MazeLayout = toml::from_str(&text).map_err(|e| ArenaError::Layout {
            file: file.clone(),
            field: "-".into(),
            value: "-".into(),
            reason: e.to_string().trim_end().to_string(),
        })?;
        layout.check(&file, &SonarRobot::default())?;
        Ok(layout)
    }

    /// Checks the layout against `robot`: positive size, obstacles inside the world, a start
    /// and goal inside it and clear of obstacles.
    pub fn check(&self, file: &str, robot: &SonarRobot) -> Result<(), ArenaError> {
        let bad = |field: String, value: String, reason: &str| {
            Err(ArenaError::Layout {
                file: file.into(),
                field,
                value,
                reason: reason.into(),
            })
        };
        if !(self.size.is_finite() && self.size > 0.0) {
            return bad(
                "size".into(),
                self.size.to_string(),
                "must be a positive number of metres",
            );
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            if !(o.iter().all(|v| v.is_finite()) && o[0] < o[2] && o[1] < o[3]) {
                return bad(
                    format!("obstacles[{k}]"),
                    format!("{o:?}"),
                    "needs x0 < x1 and y0 < y1 (a positive size)",
                );
            }
            if o[0] < 0.0 || o[1] < 0.0 || o[2] > self.size || o[3] > self.size {
                return bad(
                    format!("obstacles[{k}]"),
                    format!("{o:?}"),
                    "lies outside the world",
                );
            }
        }
        let maze = Maze {
            layout: self.clone(),
            robot: robot.clone(),
            pose: (0.0, 0.0, 0.0),
            step: 0,
            ending: Ending::Running,
            path_length: 0.0,
            trajectory: Vec::new(),
            record: false,
        };
        let [x, y, h] = self.start;
        if !(x.is_finite() && y.is_finite() && h.is_finite()) {
            return bad(
                "start".into(),
                format!("{:?}", self.start),
                "must be numbers",
            );
        }
        if maze.clearance(x, y) < robot.radius {
            return bad(
                "start".into(),
                format!("{:?}", self.start),
                "the robot would start inside (or touching) a wall or an obstacle",
            );
        }
        if let Some([gx, gy]) = self.goal
            && (maze.clearance(gx, gy) < 0.0 || !(gx.is_finite() && gy.is_finite()))
        {
            return bad(
                "goal".into(),
                format!("{:?}", self.goal),
                "lies inside an obstacle or outside the world",
            );
        }
        Ok(())
    }
}

impl Maze {
    /// A maze; the layout is checked against the robot (`file` names it in errors).
    pub fn new(layout: MazeLayout, robot: SonarRobot, file: &str) -> Result<Self, ArenaError> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        for (f, v) in [
            ("speed", robot.speed),
            ("max_turn", robot.max_turn),
            ("dt", robot.dt),
            ("radius", robot.radius),
            ("range", robot.range),
            ("goal_radius", robot.goal_radius),
        ] {
            if !pos(v) {
                return Err(ArenaError::Layout {
                    file: file.into(),
                    field: format!("robot.{f}"),
                    value: v.to_string(),
                    reason: "must be a positive number".into(),
                });
            }
        }
        if !(robot.noise.is_finite() && robot.noise >= 0.0 && robot.bias.is_finite())
            || robot.steps == 0
        {
            return Err(ArenaError::Layout {
                file: file.into(),
                field: "robot.noise/bias/steps".into(),
                value: format!("{} / {} / {}", robot.noise, robot.bias, robot.steps),
                reason: "noise >= 0, a finite bias and at least one step".into(),
            });
        }
        layout.check(file, &robot)?;
        let [x, y, h] = layout.start;
        Ok(Self {
            layout,
            robot,
            pose: (x, y, h.to_radians()),
            step: 0,
            ending: Ending::Running,
            path_length: 0.0,
            trajectory: Vec::new(),
            record: true,
        })
    }

    /// The layout.
    pub fn layout(&self) -> &MazeLayout {
        &self.layout
    }
    /// The robot.
    pub fn robot(&self) -> &SonarRobot {
        &self.robot
    }
    /// The pose `(x, y, heading in radians)`.
    pub fn pose(&self) -> (f64, f64, f64) {
        self.pose
    }
    /// Puts the robot at `pose`.
    pub fn set_pose(&mut self, pose: (f64, f64, f64)) {
        self.pose = pose;
    }
    /// How the episode ended so far.
    pub fn ending(&self) -> Ending {
        self.ending
    }
    /// Distance travelled in this episode, m.
    pub fn path_length(&self) -> f64 {
        self.path_length
    }
    /// Positions of this episode.
    pub fn trajectory(&self) -> &[(f64, f64)] {
        &self.trajectory
    }
    /// Records positions or not (on by default).
    pub fn set_recording(&mut self, on: bool) {
        self.record = on;
    }
    /// Distance from `(x, y)` to the goal (NaN without a goal).
    pub fn goal_distance(&self, x: f64, y: f64) -> f64 {
        self.layout
            .goal
            .map_or(f64::NAN, |[gx, gy]| (x - gx).hypot(y - gy))
    }

    /// Distance from `(x, y)` to the nearest wall or obstacle (negative inside an obstacle).
    pub fn clearance(&self, x: f64, y: f64) -> f64 {
        let s = self.layout.size;
        self.layout
            .obstacles
            .iter()
            .fold(clearance_walls(x, y, s, s), |d, r| {
                d.min(clearance_rect(x, y, r))
            })
    }

    /// Exact distance along the ray from `(x, y)` in direction `phi` to the first wall or
    /// obstacle.
    pub fn ray(&self, x: f64, y: f64, phi: f64) -> f64 {
        let (dx, dy) = (phi.cos(), phi.sin());
        let s = self.layout.size;
        self.layout
            .obstacles
            .iter()
            .fold(ray_walls(x, y, dx, dy, s, s), |t, r| {
                t.min(ray_rect(x, y, dx, dy, r))
            })
            .max(0.0)
    }

    /// The five noiseless readings at the current pose (m, capped at the range).
    pub fn readings(&self, out: &mut [f64]) {
        let (x, y, th) = self.pose;
        for (o, deg) in out.iter_mut().zip(SONAR_ANGLES) {
            *o = self.ray(x, y, th + deg.to_radians()).min(self.robot.range);
        }
    }

    fn observe<R: Rng + ?Sized>(&self, rng: &mut R, out: &mut [f64]) {
        self.readings(out);
        let rb = &self.robot;
        if rb.noise > 0.0 || rb.bias != 0.0 {
            let n = Normal::new(0.0, rb.noise.max(0.0)).expect("noise >= 0, checked");
            for o in out.iter_mut() {
                let e = if rb.noise > 0.0 { n.sample(rng) } else { 0.0 };
                *o = (*o + rb.bias + e).clamp(0.0, rb.range);
            }
        }
    }
}

impl Environment for Maze {
    fn observation_size(&self) -> usize {
        SONAR_ANGLES.len()
    }
    fn action_size(&self) -> usize {
        1
    }
    fn reset<R: Rng + ?Sized>(&mut self, rng: &mut R, observation: &mut [f64]) {
        let [x, y, h] = self.layout.start;
        self.pose = (x, y, h.to_radians());
        self.step = 0;
        self.ending = Ending::Running;
        self.path_length = 0.0;
        self.trajectory.clear();
        if self.record {
            self.trajectory.push((x, y));
        }
        self.observe(rng, observation);
    }

    fn step<R: Rng + ?Sized>(
        &mut self,
        action: &[f64],
        rng: &mut R,
        observation: &mut [f64],
    ) -> Result<Step, ArenaError> {
        let u = steering(action)?;
        if self.ending != Ending::Running {
            return Ok(Step {
                reward: 0.0,
                terminated: self.ending != Ending::Steps,
                truncated: self.ending == Ending::Steps,
                restarted: false,
            });
        }
        let rb = &self.robot;
        let (x, y, th) = self.pose;
        // Positive output turns clockwise.
        let th = th - u * rb.max_turn * rb.dt;
        let (nx, ny) = (
            x + rb.speed * rb.dt * th.cos(),
            y + rb.speed * rb.dt * th.sin(),
        );
        let before = self.goal_distance(x, y);
        self.pose = (nx, ny, th);
        self.step += 1;
        self.path_length += rb.speed * rb.dt;
        if self.record {
            self.trajectory.push((nx, ny));
        }
        let after = self.goal_distance(nx, ny);
        let reward = if before.is_nan() {
            rb.speed * rb.dt
        } else {
            before - after
        };
        if self.clearance(nx, ny) < rb.radius {
            self.ending = Ending::Collision;
        } else if after <= rb.goal_radius {
            self.ending = Ending::Goal;
        } else if self.step >= rb.steps {
            self.ending = Ending::Steps;
        }
        self.observe(rng, observation);
        Ok(Step {
            reward,
            // A collision or the goal ends the task; the step limit only cuts it short.
            terminated: matches!(self.ending, Ending::Collision | Ending::Goal),
            truncated: self.ending == Ending::Steps,
            restarted: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn open() -> Maze {
        Maze::new(
            MazeLayout {
                size: 10.0,
                start: [5.0, 5.0, 0.0],
                goal: None,
                obstacles: vec![],
            },
            SonarRobot::default(),
            "t",
        )
        .unwrap()
    }

    #[test]
    fn facing_a_wall_at_known_distance_reads_that_distance() {
        let mut m = open();
        m.set_pose((7.0, 5.0, 0.0));
        let mut r = [0.0; 5];
        m.readings(&mut r);
        assert!((r[0] - 3.0).abs() < 1e-12, "front {}", r[0]);
        // 90 left looks at y = 10 from y = 5: 5 m, the range.
        assert!((r[2] - 5.0).abs() < 1e-12);
        // 45 right: the ray meets x = 10 after 3 / cos 45 = 4.243 m (before y = 0 at 7.07 m).
        assert!(
            (r[3] - 3.0 * std::f64::consts::SQRT_2).abs() < 1e-12,
            "{}",
            r[3]
        );
        // Beyond the range it reads the range.
        m.set_pose((2.0, 5.0, 0.0));
        m.readings(&mut r);
        assert_eq!(r[0], 5.0);
    }

    #[test]
    fn a_full_turn_at_the_maximum_rate_takes_two_pi_over_half_a_radian_per_second() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
        let mut obs = [0.0; 5];
        let steps = (std::f64::consts::TAU / 0.5 / 0.1).round() as usize; // 12.57 s -> 126 steps
        let mut m2 = Maze::new(
            MazeLayout {
                size: 10.0,
                start: [5.0, 5.0, 0.0],
                goal: None,
                obstacles: vec![],
            },
            SonarRobot {
                steps: 5000,
                ..SonarRobot::default()
            },
            "t",
        )
        .unwrap();
        m2.reset(&mut rng, &mut obs);
        for _ in 0..steps {
            m2.step(&[1.0], &mut rng, &mut obs).unwrap();
        }
        // Clockwise by 2 pi (to within one step's turn of 0.05 rad).
        let th = m2.pose().2;
        assert!(
            (th + std::f64::consts::TAU).abs() <= 0.05 + 1e-9,
            "heading {th}"
        );
        // Going round the circle of radius v / w = 0.2 m brings it back near the start.
        let (x, y, _) = m2.pose();
        assert!((x - 5.0).hypot(y - 5.0) < 0.02, "{x} {y}");
    }

    #[test]
    fn touching_an_obstacle_ends_the_episode() {
        let mut m = Maze::new(
            MazeLayout {
                size: 10.0,
                start: [5.0, 5.0, 0.0],
                goal: Some([9.0, 5.0]),
                obstacles: vec![[5.5, 4.0, 6.0, 6.0]],
            },
            SonarRobot::default(),
            "t",
        )
        .unwrap();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
        let mut obs = [0.0; 5];
        m.reset(&mut rng, &mut obs);
        assert!((obs[0] - 0.5).abs() < 1e-12);
        let mut n = 0;
        let last = loop {
            let s = m.step(&[0.0], &mut rng, &mut obs).unwrap();
            if s.done() {
                break s;
            }
            n += 1;
        };
        assert_eq!(m.ending(), Ending::Collision);
        assert!(
            last.terminated && !last.truncated && !last.restarted,
            "{last:?}"
        );
        assert_eq!(n + 1, 36, "0.35 m at 1 cm a step");
    }

    #[test]
    fn bad_layouts_name_file_field_and_value() {
        let robot = SonarRobot::default();
        let base = MazeLayout {
            size: 10.0,
            start: [1.0, 1.0, 0.0],
            goal: Some([9.0, 9.0]),
            obstacles: vec![],
        };
        let cases = [
            (
                MazeLayout {
                    obstacles: vec![[8.0, 8.0, 11.0, 9.0]],
                    ..base.clone()
                },
                "obstacles[0]",
                "outside",
            ),
            (
                MazeLayout {
                    obstacles: vec![[0.5, 0.5, 2.0, 2.0]],
                    ..base.clone()
                },
                "start",
                "inside",
            ),
            (
                MazeLayout {
                    size: -3.0,
                    ..base.clone()
                },
                "size",
                "-3",
            ),
            (
                MazeLayout {
                    obstacles: vec![[5.0, 5.0, 4.0, 6.0]],
                    ..base.clone()
                },
                "obstacles[0]",
                "positive size",
            ),
        ];
        for (layout, field, word) in cases {
            let e = layout.check("maze.toml", &robot).unwrap_err().to_string();
            assert!(
                e.contains("maze.toml") && e.contains(field) && e.contains(word),
                "{e}"
            );
        }
    }
}

#[cfg(test)]
mod layout_files {
    use super::*;

    #[test]
    fn shipped_layouts_load() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("layouts");
        for f in ["open.toml", "t-junction.toml", "cluttered.toml"] {
            MazeLayout::load(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        }
    }

    #[test]
    fn a_malformed_field_names_the_file_and_the_value() {
        let dir = std::env::temp_dir().join(format!("animat-maze-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("bad.toml");
        std::fs::write(&f, "size = 10.0\nstart = [1.0, \"up\", 0.0]\n").unwrap();
        let e = MazeLayout::load(&f).unwrap_err().to_string();
        assert!(
            e.contains("bad.toml") && e.contains("up") && e.contains("line 2"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
