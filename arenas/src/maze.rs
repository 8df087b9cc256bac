//! The maze (Pipe and Carse): a square world with rectangular obstacles and a sonar robot with five
//! range sensors.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::path::Path;
use std::sync::Arc;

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
    #[serde(deserialize_with = "crate::fixed::array")]
    pub start: [f64; 3],
    /// Goal position, if any.
    #[serde(default, deserialize_with = "crate::fixed::option")]
    pub goal: Option<[f64; 2]>,
    /// Rectangular obstacles `[x0, y0, x1, y1]`.
    #[serde(default, deserialize_with = "crate::fixed::arrays")]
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

/// Which distance to the goal an episode's score measures ([`Maze::proximity_distance`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Proximity {
    /// The shortest free path for the robot's body (a disc of its radius), read from a
    /// [`DistanceField`] computed once per maze: walls are gone round, not through.
    #[default]
    Geodesic,
    /// The straight line, through walls and obstacles (deceptive where a wall stands between
    /// the robot and the goal).
    Straight,
}

/// Largest grid cell of a [`DistanceField`], m.
pub const FIELD_CELL: f64 = 0.05;

/// Largest number of cells per side of a [`DistanceField`] (a world of at most 100 m).
const FIELD_MAX_CELLS: usize = 2000;

/// The geodesic distance to the goal for a robot of a given radius, on a square grid over the
/// world with cells of at most [`FIELD_CELL`] (200 x 200 cells for the 10 m world).
///
/// A cell is free when the robot centred on it touches nothing (clearance at least the radius,
/// the same test as a collision). The free cells that see the goal within `goal_radius` plus a
/// cell start at their straight-line distance to it; distances spread from them by Dijkstra
/// over 16 neighbours (steps of 1, sqrt 2 and sqrt 5 cells; a step is taken only when the cells
/// it crosses are free), which overestimates a free straight line by at most 2.7 % (8
/// neighbours: 8.2 %). A point is read as the least `D(c) + |p - c|` over the free cells `c`
/// of the smallest square of cells around it that holds one (at most the radius and a cell
/// out); +inf when none is near or none is connected to the goal. Built once per maze and shared (`Arc`) by its clones.
#[derive(Clone)]
pub struct DistanceField {
    n: usize,
    cell: f64,
    /// How many cells out [`DistanceField::at`] looks for a free cell (the robot's radius and one).
    reach: isize,
    /// Row-major (`j * n + i`, `i` along x), +inf for blocked or unconnected cells.
    dist: Vec<f64>,
}

impl std::fmt::Debug for DistanceField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let free = self.dist.iter().filter(|d| d.is_finite()).count();
        write!(
            f,
            "DistanceField {{ {n} x {n} cells of {c} m, {free} connected to the goal }}",
            n = self.n,
            c = self.cell
        )
    }
}

/// A heap entry ordered by distance, then cell (so the order of equal distances is fixed).
#[derive(PartialEq)]
struct Entry(f64, usize);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

impl DistanceField {
    /// The field of `maze`'s goal for its robot; `None` without a goal or when the world needs
    /// more than 2000 cells a side.
    fn build(maze: &Maze) -> Option<Self> {
        let [gx, gy] = maze.layout.goal?;
        let size = maze.layout.size;
        let n = (size / FIELD_CELL - 1e-9).ceil().max(1.0) as usize;
        if n > FIELD_MAX_CELLS {
            return None;
        }
        let cell = size / n as f64;
        let r = maze.robot.radius;
        let centre = |k: usize| (k as f64 + 0.5) * cell;
        let mut free = vec![false; n * n];
        for j in 0..n {
            for i in 0..n {
                free[j * n + i] = maze.clearance(centre(i), centre(j)) >= r;
            }
        }
        let mut dist = vec![f64::INFINITY; n * n];
        let mut heap = BinaryHeap::new();
        // Seeds: free cells that see the goal from within the goal radius plus a cell.
        let reach = maze.robot.goal_radius + cell;
        let span = (reach / cell).ceil() as isize + 1;
        let (gi, gj) = ((gx / cell) as isize, (gy / cell) as isize);
        for j in gj - span..=gj + span {
            for i in gi - span..=gi + span {
                if i < 0 || j < 0 || i >= n as isize || j >= n as isize {
                    continue;
                }
                let k = j as usize * n + i as usize;
                let (cx, cy) = (centre(i as usize), centre(j as usize));
                let d = (cx - gx).hypot(cy - gy);
                if !free[k] || d > reach {
                    continue;
                }
                if d > 0.0 && maze.ray(cx, cy, (gy - cy).atan2(gx - cx)) < d {
                    continue;
                }
                dist[k] = d;
                heap.push(Reverse(Entry(d, k)));
            }
        }
        // 16 neighbours: (di, dj) with the cells the step crosses besides its ends.
        let mut steps: Vec<(isize, isize, f64)> = Vec::new();
        for (a, b) in [(1isize, 0isize), (1, 1), (2, 1), (1, 2)] {
            for (sa, sb) in [(1, 1), (-1, 1), (1, -1), (-1, -1)] {
                let s = (a * sa, b * sb);
                if !steps.iter().any(|&(x, y, _)| (x, y) == s) {
                    steps.push((s.0, s.1, ((a * a + b * b) as f64).sqrt() * cell));
                }
                let t = (b * sb, a * sa);
                if !steps.iter().any(|&(x, y, _)| (x, y) == t) {
                    steps.push((t.0, t.1, ((a * a + b * b) as f64).sqrt() * cell));
                }
            }
        }
        let ok = |i: isize, j: isize| {
            i >= 0
                && j >= 0
                && i < n as isize
                && j < n as isize
                && free[j as usize * n + i as usize]
        };
        while let Some(Reverse(Entry(d, k))) = heap.pop() {
            if d > dist[k] {
                continue;
            }
            let (i, j) = ((k % n) as isize, (k / n) as isize);
            for &(di, dj, len) in &steps {
                let (ni, nj) = (i + di, j + dj);
                if !ok(ni, nj) {
                    continue;
                }
                // The cells a step crosses: both orthogonal neighbours of a diagonal step, the
                // two cells beside a knight's step.
                let clear = match (di.abs(), dj.abs()) {
                    (1, 1) => ok(i + di, j) && ok(i, j + dj),
                    (2, 1) => ok(i + di.signum(), j) && ok(i + di.signum(), j + dj),
                    (1, 2) => ok(i, j + dj.signum()) && ok(i + di, j + dj.signum()),
                    _ => true,
                };
                if !clear {
                    continue;
                }
                let nk = nj as usize * n + ni as usize;
                let nd = d + len;
                if nd < dist[nk] {
                    dist[nk] = nd;
                    heap.push(Reverse(Entry(nd, nk)));
                }
            }
        }
        let reach = (r / cell).ceil() as isize + 1;
        Some(Self {
            n,
            cell,
            reach,
            dist,
        })
    }

    /// Cells per side.
    pub fn cells(&self) -> usize {
        self.n
    }

    /// Side of a cell, m.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// The distance of cell `(i, j)` (`i` along x; +inf when blocked or unconnected, NaN
    /// outside the grid).
    pub fn cell_distance(&self, i: usize, j: usize) -> f64 {
        if i < self.n && j < self.n {
            self.dist[j * self.n + i]
        } else {
            f64::NAN
        }
    }

    /// The geodesic distance from `(x, y)` to the goal: the least `D(c) + |p - c|` over the
    /// connected cells of the smallest square around the point that holds one, up to the
    /// robot's radius and a cell out (so never across a wall); +inf when there is none (deeper
    /// in an obstacle's margin than a collision ends, or cut off from the goal).
    pub fn at(&self, x: f64, y: f64) -> f64 {
        if !(x.is_finite() && y.is_finite()) {
            return f64::INFINITY;
        }
        let n = self.n as isize;
        let i0 = ((x / self.cell).floor() as isize).clamp(0, n - 1);
        let j0 = ((y / self.cell).floor() as isize).clamp(0, n - 1);
        for k in 1..=self.reach {
            let mut best = f64::INFINITY;
            for j in (j0 - k).max(0)..=(j0 + k).min(n - 1) {
                for i in (i0 - k).max(0)..=(i0 + k).min(n - 1) {
                    let d = self.dist[j as usize * self.n + i as usize];
                    if d.is_finite() {
                        let (cx, cy) = ((i as f64 + 0.5) * self.cell, (j as f64 + 0.5) * self.cell);
                        best = best.min(d + (x - cx).hypot(y - cy));
                    }
                }
            }
            if best.is_finite() {
                return best;
            }
        }
        f64::INFINITY
    }
}

/// The maze as a step-wise [`Environment`]: observation = five distances (m) from the robot's
/// centre to the nearest wall or obstacle along each sensor's ray, capped at the range, with
/// optional noise and bias; action = one number `u` in `[-1, 1]`, turn rate `u * max_turn`
/// clockwise. Reward per step: the progress towards the goal along the straight line (m), or
/// the distance travelled when there is no goal. Touching a wall or obstacle ends the episode.
///
/// The score of an episode reads the distance to the goal by [`Maze::proximity_distance`]:
/// the straight line unless [`Maze::with_proximity`] asked for the geodesic distance.
#[derive(Clone, Debug)]
pub struct Maze {
    layout: MazeLayout,
    robot: SonarRobot,
    proximity: Proximity,
    /// The geodesic field and the start's distance in it (geodesic proximity with a goal).
    field: Option<(Arc<DistanceField>, f64)>,
    pose: (f64, f64, f64),
    step: usize,
    ending: Ending,
    path_length: f64,
    trajectory: Vec<(f64, f64)>,
    record: bool,
}

impl MazeLayout {
    /// Reads and checks a layout file; errors name the file, the field, its line and the value.
    pub fn load(path: &Path) -> Result<Self, ArenaError> {
        crate::files::load_toml(path, |l: &Self, file| l.check(file, &SonarRobot::default()))
    }

    /// Checks the layout against `robot`: positive size, obstacles inside the world, a start
    /// and goal inside it and clear of obstacles.
    pub fn check(&self, file: &str, robot: &SonarRobot) -> Result<(), ArenaError> {
        let bad = |field: String, value: String, reason: &str| {
            Err(ArenaError::layout(file, &field, value, reason))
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
            proximity: Proximity::Straight,
            field: None,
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
                return Err(ArenaError::layout(
                    file,
                    &format!("robot.{f}"),
                    v,
                    "must be a positive number",
                ));
            }
        }
        if !(robot.noise.is_finite() && robot.noise >= 0.0 && robot.bias.is_finite())
            || robot.steps == 0
        {
            return Err(ArenaError::layout(
                file,
                "robot.noise/bias/steps",
                format!("{} / {} / {}", robot.noise, robot.bias, robot.steps),
                "noise >= 0, a finite bias and at least one step",
            ));
        }
        layout.check(file, &robot)?;
        let [x, y, h] = layout.start;
        Ok(Self {
            layout,
            robot,
            proximity: Proximity::Straight,
            field: None,
            pose: (x, y, h.to_radians()),
            step: 0,
            ending: Ending::Running,
            path_length: 0.0,
            trajectory: Vec::new(),
            record: true,
        })
    }

    /// The same maze scored with `proximity`. Geodesic proximity builds the [`DistanceField`]
    /// of the goal (once; clones share it) and refuses, naming `file`, a goal the robot cannot
    /// reach from the start, or a world too large for the grid. Without a goal nothing changes
    /// (investigative mode has no proximity).
    pub fn with_proximity(mut self, proximity: Proximity, file: &str) -> Result<Self, ArenaError> {
        self.proximity = proximity;
        self.field = None;
        if proximity == Proximity::Straight || self.layout.goal.is_none() {
            return Ok(self);
        }
        let field = DistanceField::build(&self).ok_or_else(|| ArenaError::layout(file, "size", self.layout.size, format!(
                "geodesic proximity needs a grid of at most {FIELD_MAX_CELLS} cells of {FIELD_CELL} m a side; \
                 use proximity = \"straight\" for a larger world"
            )))?;
        let [x, y, _] = self.layout.start;
        let d0 = field.at(x, y);
        if !d0.is_finite() {
            return Err(ArenaError::layout(
                file,
                "goal",
                format!("{:?}", self.layout.goal),
                format!(
                    "no free path from the start for a robot of radius {} m (on a grid of {} m); \
                     widen the passage or use proximity = \"straight\"",
                    self.robot.radius,
                    field.cell()
                ),
            ));
        }
        self.field = Some((Arc::new(field), d0));
        Ok(self)
    }

    /// The proximity this maze is scored with.
    pub fn proximity(&self) -> Proximity {
        self.proximity
    }

    /// The geodesic distance field (geodesic proximity with a goal only).
    pub fn distance_field(&self) -> Option<&DistanceField> {
        self.field.as_ref().map(|(f, _)| &**f)
    }

    /// The distance to the goal an episode is scored by: the geodesic distance with geodesic
    /// proximity (a point cut off from the goal, possible only where a collision ended an
    /// episode deep in an obstacle's margin, reads as the start's distance, so it scores no
    /// progress), else the straight line; NaN without a goal.
    pub fn proximity_distance(&self, x: f64, y: f64) -> f64 {
        match &self.field {
            Some((f, d0)) => {
                let d = f.at(x, y);
                if d.is_finite() { d } else { *d0 }
            }
            None => self.goal_distance(x, y),
        }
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
    /// Straight-line distance from `(x, y)` to the goal (NaN without a goal).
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
mod geodesic {
    use super::*;

    fn maze(goal: [f64; 2], obstacles: Vec<[f64; 4]>) -> Maze {
        Maze::new(
            MazeLayout {
                size: 10.0,
                start: [2.0, 2.0, 0.0],
                goal: Some(goal),
                obstacles,
            },
            SonarRobot::default(),
            "t",
        )
        .unwrap()
    }

    #[test]
    fn in_the_open_the_geodesic_distance_is_the_straight_line_within_three_percent() {
        let m = maze([8.0, 7.0], vec![])
            .with_proximity(Proximity::Geodesic, "t")
            .unwrap();
        let f = m.distance_field().unwrap();
        assert_eq!((f.cells(), f.cell()), (200, 0.05));
        for (x, y) in [(2.0, 2.0), (5.0, 1.0), (1.3, 8.7), (8.0, 5.0), (7.9, 7.1)] {
            let (g, s) = (m.proximity_distance(x, y), m.goal_distance(x, y));
            assert!(
                g >= s - 1e-9 && g <= 1.03 * s + 0.02,
                "({x}, {y}): {g} vs {s}"
            );
        }
    }

    #[test]
    fn a_wall_between_start_and_goal_is_gone_round_not_through() {
        // A wall up from the bottom to y = 8 between (2, 2) and (8, 2): 6 m straight, and round
        // the wall's end for a robot of radius 0.15 two tangents of sqrt(2.75^2 + 6^2) - a bit,
        // 0.5 m across the top and a turn of radius 0.15 m at each corner: 14.05 m.
        let wall = vec![[4.75, 0.0, 5.25, 8.0]];
        let straight = maze([8.0, 2.0], wall.clone());
        assert_eq!(straight.proximity_distance(2.0, 2.0), 6.0);
        let m = maze([8.0, 2.0], wall)
            .with_proximity(Proximity::Geodesic, "t")
            .unwrap();
        let t = (2.75f64.powi(2) + 6.0f64.powi(2) - 0.15f64.powi(2)).sqrt();
        // Each corner turns from the tangent's heading to horizontal.
        let turn = 6.0f64.atan2(2.75) + (0.15 / (2.75f64.hypot(6.0))).asin();
        let exact = 2.0 * t + 0.5 + 2.0 * 0.15 * turn;
        let g = m.proximity_distance(2.0, 2.0);
        assert!(g >= exact - 0.05 && g <= exact * 1.03, "{g} vs {exact}");
        // Straight through the wall, the point right of it is 0.6 m from the point left of it;
        // geodesically the left point is a whole detour further from the goal.
        let (l, r) = (
            m.proximity_distance(4.5, 1.0),
            m.proximity_distance(5.5, 1.0),
        );
        assert!(l - r > 12.0, "{l} {r}");
        // Progress along the route: at the top of the wall the distance is about half.
        let top = m.proximity_distance(5.0, 8.3);
        assert!((top - exact / 2.0).abs() < 0.3, "{top} vs {}", exact / 2.0);
    }

    #[test]
    fn a_gap_narrower_than_the_robot_is_closed_and_an_unreachable_goal_is_refused() {
        // A wall across the world with a gap of 0.25 m: the 0.3 m robot cannot pass.
        let narrow = vec![[4.75, 0.0, 5.25, 4.0], [4.75, 4.25, 5.25, 10.0]];
        let e = maze([8.0, 2.0], narrow)
            .with_proximity(Proximity::Geodesic, "maze.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("maze.toml") && e.contains("goal") && e.contains("radius 0.15"),
            "{e}"
        );
        // A 0.5 m gap lets it through: about the straight line via the gap.
        let wide = vec![[4.75, 0.0, 5.25, 4.0], [4.75, 4.5, 5.25, 10.0]];
        let m = maze([8.0, 2.0], wide)
            .with_proximity(Proximity::Geodesic, "t")
            .unwrap();
        let via = 2.0 * (3.0f64.powi(2) + 2.25f64.powi(2)).sqrt();
        let g = m.proximity_distance(2.0, 2.0);
        assert!(g >= via - 0.1 && g <= via * 1.03, "{g} vs {via}");
        // Straight proximity never refuses.
        maze(
            [8.0, 2.0],
            vec![[4.75, 0.0, 5.25, 4.0], [4.75, 4.25, 5.25, 10.0]],
        )
        .with_proximity(Proximity::Straight, "t")
        .unwrap();
    }

    #[test]
    fn clones_share_one_field_and_without_a_goal_there_is_none() {
        let m = maze([8.0, 2.0], vec![[4.75, 0.0, 5.25, 8.0]])
            .with_proximity(Proximity::Geodesic, "t")
            .unwrap();
        let c = m.clone();
        assert!(std::ptr::eq(
            m.distance_field().unwrap(),
            c.distance_field().unwrap()
        ));
        assert_eq!(c.proximity(), Proximity::Geodesic);
        // Investigative mode: no goal, no field, NaN distance.
        let mut layout = m.layout().clone();
        layout.goal = None;
        let free = Maze::new(layout, SonarRobot::default(), "t")
            .unwrap()
            .with_proximity(Proximity::Geodesic, "t")
            .unwrap();
        assert!(free.distance_field().is_none());
        assert!(free.proximity_distance(2.0, 2.0).is_nan());
    }

    #[test]
    fn a_collision_pose_reads_a_finite_distance_near_the_last_free_one() {
        let m = maze([8.0, 2.0], vec![[4.75, 0.0, 5.25, 8.0]])
            .with_proximity(Proximity::Geodesic, "t")
            .unwrap();
        // 0.14 m from the wall's face (inside the robot's margin, as a collision ends).
        let (hit, before) = (
            m.proximity_distance(4.61, 3.0),
            m.proximity_distance(4.59, 3.0),
        );
        assert!(
            hit.is_finite() && (hit - before).abs() < 0.1,
            "{hit} {before}"
        );
        // Deep inside the wall: nothing is near, read as the start's distance.
        assert_eq!(
            m.proximity_distance(5.0, 3.0),
            m.proximity_distance(2.0, 2.0)
        );
        assert!(m.distance_field().unwrap().at(5.0, 3.0).is_infinite());
    }
}

#[cfg(test)]
mod layout_files {
    use super::*;

    #[test]
    fn shipped_layouts_load() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("layouts");
        for f in [
            "open.toml",
            "t-junction.toml",
            "cluttered.toml",
            "u-turn.toml",
            "s-corridor.toml",
        ] {
            MazeLayout::load(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        }
    }

    #[test]
    fn the_blocked_layouts_route_round_their_walls_as_their_comments_say() {
        // (file, straight-line distance, shortest free path in the comment, steps it asks for)
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("layouts");
        for (f, route, steps) in [("u-turn.toml", 14.9, 3500), ("s-corridor.toml", 21.2, 5000)] {
            let layout = MazeLayout::load(&dir.join(f)).unwrap();
            let [x, y, _] = layout.start;
            let m = Maze::new(layout, SonarRobot::default(), f)
                .unwrap()
                .with_proximity(Proximity::Geodesic, f)
                .unwrap();
            let (g, s) = (m.proximity_distance(x, y), m.goal_distance(x, y));
            assert!((g - route).abs() < 0.3, "{f}: {g} m, comment says {route}");
            assert!(g > 1.8 * s, "{f}: geodesic {g} against straight {s}");
            // The steps asked for cover the shortest path more than twice at 1 cm a step.
            assert!(steps as f64 * 0.01 > 2.0 * g, "{f}");
            // The wall is in the way: the straight line from the start hits it before the goal.
            let [gx, gy] = m.layout().goal.unwrap();
            assert!(m.ray(x, y, (gy - y).atan2(gx - x)) < s, "{f}");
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
