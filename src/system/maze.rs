//! The maze of the fuzzy classifier systems: the `[maze]` table shared by Pittsburgh and
//! Michigan, the task it builds and the picture of the best controller's path.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use animat_arenas::{Maze, Proximity, SonarRobot};

use animat_genomes::{RuleSetShape, RuleShape};
use serde::{Deserialize, Serialize};

use crate::config::Src;
use crate::fcs::{FitnessWeights, Generality, MazeTask};
use crate::{Error, Result};

/// The `[maze]` table: the layout, the rule sets and the fitness of the Pittsburgh system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeSpec {
    /// The layout file (relative to the experiment file).
    pub layout: String,
    /// Whether input fields may be "don't care".
    #[serde(default = "yes")]
    pub dont_care: bool,
    /// Smallest rule set.
    #[serde(default = "two")]
    pub min_rules: usize,
    /// Largest rule set.
    #[serde(default = "forty")]
    pub max_rules: usize,
    /// Rules of a random rule set.
    #[serde(default = "twelve")]
    pub initial_rules: usize,
    /// Rules below this strength do not act (straight ahead when none does).
    #[serde(default)]
    pub min_firing: f64,
    /// Pittsburgh: order each parent's rules by their credit in an episode before crossover, so
    /// strong rules stay together (Grefenstette). Off by default.
    #[serde(default)]
    pub gather_strong_rules: bool,
    /// The distance to the goal that the fitness's proximity and route terms measure:
    /// `"geodesic"` (the default: the shortest free path for the robot's body, from a
    /// distance field on a grid of 5 cm cells computed once per layout, so a wall between the
    /// robot and the goal is gone round, not through) or `"straight"` (the straight line, as
    /// before; deceptive where a wall blocks it). The per-step reward (the Michigan system's
    /// credit) stays the straight-line progress. A goal the robot cannot reach from the start
    /// is refused with geodesic proximity.
    #[serde(default)]
    pub proximity: animat_arenas::Proximity,
    /// The robot.
    #[serde(default)]
    pub robot: animat_arenas::SonarRobot,
    /// The fitness weights.
    #[serde(default)]
    pub weights: FitnessWeights,
    /// What the generality term counts: `"held"` (`1 - rules / max_rules`, the default) or
    /// `"fired"` (`1 - rules that fired / rules`, the earlier form, which rewards bloat).
    #[serde(default)]
    pub generality: Generality,
    /// The maze built from this table (its distance field included), shared by the table's
    /// copies: not part of the configuration.
    #[serde(skip)]
    pub built: BuiltMaze,
}

/// The [`animat_arenas::Maze`] a [`MazeSpec`] built, with the layout file, robot and proximity
/// it was built from. Set the first time [`MazeSpec::task`] runs (at parse, when the layout is
/// resolved) and shared by every copy of the table after, so that a run's tasks (the evolver's,
/// the pictures') share one geodesic distance field instead of each computing it again. A
/// table changed after (its fields are public) builds afresh. Equal to any other: a cache, not
/// configuration.
#[derive(Clone, Default)]
pub struct BuiltMaze(OnceLock<(String, SonarRobot, Proximity, Maze)>);

impl PartialEq for BuiltMaze {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for BuiltMaze {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.get().is_some() {
            "BuiltMaze(built)"
        } else {
            "BuiltMaze(not yet)"
        })
    }
}

fn yes() -> bool {
    true
}
fn two() -> usize {
    2
}
fn forty() -> usize {
    40
}
fn twelve() -> usize {
    12
}

impl MazeSpec {
    /// The rule-set shape.
    pub fn shape(&self) -> RuleSetShape {
        RuleSetShape {
            rule: RuleShape::maze(self.dont_care),
            min_rules: self.min_rules,
            max_rules: self.max_rules,
            initial_rules: self.initial_rules,
        }
    }
}

impl MazeSpec {
    /// Checks the table.
    pub(crate) fn check(&self, src: &Src<'_>) -> Result<()> {
        self.shape()
            .check()
            .map_err(|e| src.param("maze", e.into()))?;
        if !(self.min_firing.is_finite() && (0.0..1.0).contains(&self.min_firing)) {
            return Err(src.field(
                "maze",
                "min_firing",
                self.min_firing,
                "a strength in [0, 1)",
            ));
        }
        let rules = crate::limits::RULES as u64;
        src.count("maze", "max_rules", self.max_rules as u64, 0, rules)?;
        let w = self.weights;
        for (k, v) in [
            ("weights.goal", w.goal),
            ("weights.route", w.route),
            ("weights.generality", w.generality),
        ] {
            if !(v.is_finite() && v.abs() <= 1e6) {
                return Err(src.field(
                    "maze",
                    k,
                    format!("{v:?}"),
                    "a finite number of at most 1e6 in size",
                ));
            }
        }
        // The robot's fields are checked here, against the experiment file and its lines
        // (the maze checks them again against the layout).
        let r = &self.robot;
        for (k, v, lo, hi, unit) in [
            ("speed", r.speed, 0.0, 100.0, "m/s"),
            ("max_turn", r.max_turn, 0.0, 1000.0, "rad/s"),
            ("dt", r.dt, 0.0, 10.0, "s"),
            ("radius", r.radius, 0.0, 10.0, "m"),
            ("range", r.range, 0.0, 1000.0, "m"),
            ("goal_radius", r.goal_radius, 0.0, 1000.0, "m"),
        ] {
            if !(v.is_finite() && v > lo && v <= hi) {
                return Err(src.field(
                    "maze.robot",
                    k,
                    format!("{v:?}"),
                    &format!("a number above {lo} and at most {hi} {unit}"),
                ));
            }
        }
        for (k, v) in [("noise", r.noise), ("bias", r.bias)] {
            if !(v.is_finite() && v.abs() <= 1000.0) {
                return Err(src.field(
                    "maze.robot",
                    k,
                    format!("{v:?}"),
                    "a number of metres of at most 1000 in size",
                ));
            }
        }
        if r.noise < 0.0 {
            return Err(src.field("maze.robot", "noise", r.noise, "a standard deviation >= 0"));
        }
        src.count(
            "maze.robot",
            "steps",
            r.steps as u64,
            1,
            crate::limits::STEPS as u64,
        )
    }

    /// Makes the layout path absolute (relative to `base`) and loads the layout with the robot,
    /// so a bad layout is refused now rather than at the first generation.
    pub(crate) fn resolve(&mut self, base: &Path, src: &Src<'_>) -> Result<()> {
        self.layout = src.resolve(base, &self.layout, "maze", "layout")?;
        self.task()?;
        Ok(())
    }

    /// The layout file.
    pub(crate) fn files(&self) -> Vec<PathBuf> {
        vec![PathBuf::from(&self.layout)]
    }

    /// The task: the maze with its robot, the controller template and the fitness weights.
    pub fn task(&self) -> Result<MazeTask> {
        Ok(MazeTask::new(
            self.maze()?,
            crate::fcs::maze_controller(self.robot.range, self.min_firing),
            self.weights,
        )
        .with_generality(self.generality, self.max_rules))
    }

    /// The maze with its robot and proximity: the one built before (see [`BuiltMaze`]) when
    /// the layout file, robot and proximity are those it was built from, else built now.
    pub(crate) fn maze(&self) -> Result<Maze> {
        if let Some((layout, robot, proximity, maze)) = self.built.0.get()
            && (layout, robot, proximity) == (&self.layout, &self.robot, &self.proximity)
        {
            return Ok(maze.clone());
        }
        let layout = animat_arenas::MazeLayout::load(Path::new(&self.layout))?;
        let maze = Maze::new(layout, self.robot.clone(), &self.layout)?
            .with_proximity(self.proximity, &self.layout)?;
        // Only the first build is kept: a table changed after builds afresh each time.
        let _ = self.built.0.set((
            self.layout.clone(),
            self.robot.clone(),
            self.proximity,
            maze.clone(),
        ));
        Ok(maze)
    }
}

/// `path-best.png`: the best rule set's episode in the maze, replayed (an episode is a pure
/// function of the rule set and its generator, and the maze's episodes draw nothing unless the
/// sonar is noisy, in which case the replay is one more noisy episode).
pub(crate) fn maze_picture(
    dir: &Path,
    ckpt: &Path,
    task: &crate::fcs::MazeTask,
    best: Option<&crate::executor::Best<animat_genomes::RuleSet>>,
) -> Result<PathBuf> {
    let best =
        best.ok_or_else(|| Error::Other(format!("{}: no best individual yet", ckpt.display())))?;
    let out = dir.join("path-best.png");
    path_picture(
        &out,
        task,
        &best.individual,
        &format!("generation {}: fitness {:.3}", best.generation, best.score),
        "best controller",
    )?;
    Ok(out)
}

/// Draws the path of one episode of `rules` in `task`'s maze (noise-free generator 0) into
/// `out`, titled `heading` and the episode's rules, firing and ending, the path labelled
/// `label`.
pub(crate) fn path_picture(
    out: &Path,
    task: &crate::fcs::MazeTask,
    rules: &animat_genomes::RuleSet,
    heading: &str,
    label: &str,
) -> Result<()> {
    use crate::plot::{Shape, Track, world};
    use plotters::style::RGBColor;
    let ep = task.episode(rules, &mut crate::rng::worker(0), true)?;
    let layout = task.maze().layout();
    let shapes: Vec<Shape> = layout
        .obstacles
        .iter()
        .map(|o| Shape::Rect(o[0], o[1], o[2], o[3]))
        .collect();
    let crash: Vec<(f64, f64)> = if ep.ending == animat_arenas::Ending::Collision {
        ep.positions.last().copied().into_iter().collect()
    } else {
        Vec::new()
    };
    let goal: Vec<(f64, f64)> = layout.goal.map(|[x, y]| vec![(x, y)]).unwrap_or_default();
    let mut tracks = vec![Track {
        label,
        points: &ep.positions,
        marks: &crash,
        color: RGBColor(0, 90, 200),
    }];
    if !goal.is_empty() {
        tracks.push(Track {
            label: "goal",
            points: &goal,
            marks: &[],
            color: RGBColor(0, 160, 60),
        });
    }
    let active = ep.fired.iter().filter(|&&n| n > 0).count();
    let title = format!(
        "{heading}, {} rules ({} fired), {:?} after {} steps",
        rules.rules.len(),
        active,
        ep.ending,
        ep.steps
    );
    world(out, &title, (layout.size, layout.size), &shapes, &tracks)
}

#[cfg(test)]
mod tests {

    use super::{BuiltMaze, MazeSpec};
    use crate::system::pittsburgh::MazePittsburgh;

    fn spec() -> MazeSpec {
        crate::system::shipped::<MazePittsburgh>("experiments/maze-pittsburgh.toml").maze
    }

    #[test]
    fn copies_of_a_table_share_the_maze_it_built_at_parse() {
        let parsed = spec();
        let copy = parsed.clone();
        let (a, b) = (parsed.task().unwrap(), copy.task().unwrap());
        let field = |t: &crate::fcs::MazeTask| {
            t.maze().distance_field().expect("geodesic proximity") as *const _
        };
        assert_eq!(field(&a), field(&b), "one distance field");
        // The shared maze is the one a fresh build makes, to the bit.
        let fresh = MazeSpec {
            built: BuiltMaze::default(),
            ..parsed.clone()
        }
        .maze()
        .unwrap();
        let (f, g) = (
            fresh.distance_field().unwrap(),
            a.maze().distance_field().unwrap(),
        );
        assert_eq!(f.cells(), g.cells());
        let n = f.cells();
        for i in 0..n {
            for j in 0..n {
                let (x, y) = (f.cell_distance(i, j), g.cell_distance(i, j));
                assert!(x.to_bits() == y.to_bits(), "cell ({i}, {j}): {x} vs {y}");
            }
        }
        // A table changed after it built its maze builds afresh, with the change.
        let mut changed = parsed.clone();
        changed.robot.steps = 200;
        let m = changed.maze().unwrap();
        assert_eq!(m.robot().steps, 200);
        assert_ne!(m.distance_field().unwrap() as *const _, field(&a));
        assert_eq!(parsed.maze().unwrap().robot().steps, parsed.robot.steps);
    }
}
