//! The walker's pictures (`animat plot` of a `walker-pgrl` run):
//!
//! * `zmp-error-per-gait-cycle.png`: theta's re-evaluated cumulative ZMP error of one stride
//!   (`theta_cost`, and the iteration's policies' mean) against the gait cycles learnt at the
//!   first and the last step length of the curriculum (the paper's figure 4: 1 cm and 9 cm);
//! * `zmp-x-gait-cycles.png`, `zmp-y-gait-cycles.png`: the sensed ZMP over one gait cycle (two
//!   strides of a walk from rest, seed 1) at the last step length with the cores in force at
//!   five gait cycles of its stage (0, 20, 40, 60, 80 for the paper's 80), against the desired
//!   trajectory (the paper's figure 5);
//! * `zmp-x-untuned-tuned.png`, `zmp-y-untuned-tuned.png`: the ZMP's x and y over one gait
//!   cycle (a left and a right stride of a walk from rest, seed 1) at the last step length:
//!   desired, the untuned cores and the final (tuned) ones.
//!
//! The cores in force at gait cycle `c` of a stage are theta after `floor(c / k)` of its
//! iterations (`k` gait cycles each), read from the log's `theta0 .. theta9`; x is in the stance
//! foot's frame, y in the walk's (the midline between the feet).

use std::path::{Path, PathBuf};

use plotters::style::RGBColor;

use super::WalkerObjective;
use crate::learn::untuned_cores;
use crate::plot::{PALETTE, Series, lines, read_log};
use crate::{Error, Result, rng};

const DESIRED: RGBColor = RGBColor(20, 20, 20);

fn num(line: &serde_json::Value, key: &str) -> Option<f64> {
    line.get(key).and_then(|v| v.as_f64())
}

fn theta(line: &serde_json::Value) -> Result<Vec<f64>> {
    (0..10)
        .map(|i| {
            num(line, &format!("theta{i}")).ok_or_else(|| {
                Error::Other(format!(
                    "walker log: generation {} has no theta{i}",
                    num(line, "generation").unwrap_or(-1.0)
                ))
            })
        })
        .collect()
}

/// One stride's trace against time: sensed x, sensed y, desired x, desired y.
pub(crate) type Trace = [Vec<(f64, f64)>; 4];

/// The traces of a walk of `strides` strides from rest with `cores` (seed `seed`), one per
/// stride (a fall ends a stride's trace; the next starts from rest), against the walk's time.
pub(crate) fn walk_traces(
    o: &WalkerObjective,
    cores: &[f64],
    step: f64,
    strides: usize,
    seed: u64,
) -> Result<Vec<Trace>> {
    let w = o.walker();
    let (dt, spacing) = (w.spec().dt, w.spec().leg_spacing);
    let walk = o.walk(cores, step, strides, &mut rng::worker(seed), true)?;
    Ok(walk
        .iter()
        .enumerate()
        .map(|(j, s)| {
            let mut t: Trace = Default::default();
            for (k, (z, d)) in s.zmp.iter().zip(&s.desired).enumerate() {
                let time = (j * w.stride_samples() + k) as f64 * dt;
                let (z, d) = (s.walk_frame(*z, spacing), s.walk_frame(*d, spacing));
                t[0].push((time, z.0));
                t[1].push((time, z.1));
                t[2].push((time, d.0));
                t[3].push((time, d.1));
            }
            t
        })
        .collect())
}

/// The desired trajectory of the walk whose strides are longest (a fall cuts a trace short).
fn desired_of(walks: &[&Vec<Trace>], axis: usize) -> Vec<Vec<(f64, f64)>> {
    let len = |w: &Vec<Trace>| w.iter().map(|t| t[2].len()).sum::<usize>();
    walks
        .iter()
        .max_by_key(|w| len(w))
        .map(|w| w.iter().map(|t| t[2 + axis].clone()).collect())
        .unwrap_or_default()
}

/// Series of one walk's strides on `axis` (0 = x, 1 = y): the first named `label`.
fn strides_series<'a>(
    walk: &[Trace],
    axis: usize,
    label: &'a str,
    color: RGBColor,
) -> Vec<Series<'a>> {
    walk.iter()
        .enumerate()
        .map(|(j, t)| Series {
            label: if j == 0 { label } else { "" },
            points: t[axis].clone(),
            color,
        })
        .collect()
}

/// Draws the walker's pictures of the run folder `dir`.
pub(crate) fn pgrl_pictures(dir: &Path, o: &WalkerObjective) -> Result<Vec<PathBuf>> {
    let log = read_log(dir)?;
    let steps = o.steps();
    let mut out = Vec::new();
    let stage_of = |l: &serde_json::Value| num(l, "stage").unwrap_or(0.0) as usize;
    let reached = log.iter().map(stage_of).max().unwrap_or(0);
    // Figure 4: the first and the last stage reached.
    let mut series = Vec::new();
    let mut labels = Vec::new();
    for stage in [0, reached] {
        if stage == 0 && reached == 0 && !series.is_empty() {
            break;
        }
        let lines_of: Vec<&serde_json::Value> =
            log.iter().filter(|l| stage_of(l) == stage).collect();
        let mut theta_pts = Vec::new();
        if stage > 0
            && let Some(c) = lines_of.first().and_then(|l| num(l, "carried_cost"))
        {
            theta_pts.push((0.0, c));
        }
        let mut mean_pts = Vec::new();
        for l in &lines_of {
            if let (Some(g), Some(t)) = (num(l, "gait_cycle"), num(l, "theta_cost")) {
                theta_pts.push((g, t));
                if let Some(m) = num(l, "policies_mean") {
                    mean_pts.push((g, m));
                }
            }
        }
        let cm = steps[stage.min(steps.len() - 1)] * 100.0;
        labels.push(format!("theta at {cm:.0} cm"));
        labels.push(format!("policies' mean at {cm:.0} cm"));
        series.push(theta_pts);
        series.push(mean_pts);
    }
    let colors = [
        PALETTE[0],
        RGBColor(150, 180, 230),
        PALETTE[1],
        RGBColor(235, 160, 160),
    ];
    let drawn: Vec<Series<'_>> = series
        .iter()
        .zip(&labels)
        .enumerate()
        .map(|(k, (pts, label))| Series {
            label,
            points: pts.clone(),
            color: colors[k % 4],
        })
        .collect();
    let p = dir.join("zmp-error-per-gait-cycle.png");
    lines(
        &p,
        "cumulative ZMP error of one stride",
        "gait cycles learnt at the step length",
        "m (sum over the stride's samples)",
        &drawn,
    )?;
    out.push(p);

    // Figure 5: the last stage reached, five gait cycles.
    let last: Vec<&serde_json::Value> = log.iter().filter(|l| stage_of(l) == reached).collect();
    let start = if reached == 0 {
        log.first()
    } else {
        log.iter().rev().find(|l| stage_of(l) < reached)
    };
    let Some(start) = start else {
        return Ok(out);
    };
    let step = steps[reached.min(steps.len() - 1)];
    let done = last
        .iter()
        .filter_map(|l| num(l, "gait_cycle"))
        .fold(0.0, f64::max);
    let per = last
        .iter()
        .filter_map(|l| num(l, "gait_cycle"))
        .filter(|g| *g > 0.0)
        .fold(f64::INFINITY, f64::min);
    let cores_at = |c: f64| -> Result<Vec<f64>> {
        if c < per || !per.is_finite() {
            return theta(start);
        }
        let want = (c / per).floor() * per;
        match last.iter().find(|l| num(l, "gait_cycle") == Some(want)) {
            Some(l) => theta(l),
            None => theta(start),
        }
    };
    let cycles: Vec<f64> = (0..5).map(|k| (done * k as f64 / 4.0).round()).collect();
    let mut walks = Vec::new();
    for &c in &cycles {
        walks.push((
            format!("gait cycle {c:.0}"),
            walk_traces(o, &cores_at(c)?, step, 2, 1)?,
        ));
    }
    let cm = step * 100.0;
    for (axis, name) in ["x", "y"].iter().enumerate() {
        let all: Vec<&Vec<Trace>> = walks.iter().map(|(_, w)| w).collect();
        let mut s = Vec::new();
        for (j, d) in desired_of(&all, axis).into_iter().enumerate() {
            s.push(Series {
                label: if j == 0 { "desired" } else { "" },
                points: d,
                color: DESIRED,
            });
        }
        for (k, (label, w)) in walks.iter().enumerate() {
            s.extend(strides_series(w, axis, label, PALETTE[k % PALETTE.len()]));
        }
        let p = dir.join(format!("zmp-{name}-gait-cycles.png"));
        lines(
            &p,
            &format!(
                "sensed ZMP {name} over one gait cycle at {cm:.0} cm, cores in force at each cycle"
            ),
            "s",
            "m",
            &s,
        )?;
        out.push(p);
    }

    // The untuned controller against the final one.
    let final_cores = match log.last() {
        Some(l) => theta(l)?,
        None => return Ok(out),
    };
    let untuned = untuned_cores(&o.ranges()).to_vec();
    let untuned_walk = walk_traces(o, &untuned, step, 2, 1)?;
    let tuned_walk = walk_traces(o, &final_cores, step, 2, 1)?;
    for (axis, name) in ["x", "y"].iter().enumerate() {
        let mut s = Vec::new();
        for (j, d) in desired_of(&[&tuned_walk, &untuned_walk], axis)
            .into_iter()
            .enumerate()
        {
            s.push(Series {
                label: if j == 0 { "desired" } else { "" },
                points: d,
                color: DESIRED,
            });
        }
        s.extend(strides_series(
            &tuned_walk,
            axis,
            "tuned (the run's last cores)",
            PALETTE[0],
        ));
        s.extend(strides_series(
            &untuned_walk,
            axis,
            "untuned (a fall ends a stride)",
            PALETTE[1],
        ));
        let p = dir.join(format!("zmp-{name}-untuned-tuned.png"));
        lines(
            &p,
            &format!("ZMP {name} over one gait cycle at {cm:.0} cm: desired, untuned, tuned"),
            "s",
            "m",
            &s,
        )?;
        out.push(p);
    }
    Ok(out)
}
