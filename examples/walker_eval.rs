//! Scores the FSR walker's posture controllers on many strides (issue 10's measurements).
//!
//! ```text
//! cargo run --release --example walker_eval -- STEP STRIDES DIR...
//! ```
//!
//! For each run folder DIR (of `walker-pgrl`: the log's last `theta0 .. theta9`; of `walker-ga`:
//! `best.json`'s individual, its cores ordered as the GA decodes them) and for the untuned cores,
//! walks STRIDES strides of STEP m, each from rest (generator seed 7, the same strides for every
//! controller), with the default walker and posture ranges, and prints the mean cumulative ZMP
//! error per stride and the falls per 100 strides. `gains` as DIR scores the linear controllers
//! `u = a de + b e` of a few hand-set gains instead.

use std::path::Path;

use animat::arenas::{Side, Stride, Walker, WalkerSpec};
use animat::learn::{Posture, PostureRanges, order_cores, untuned_cores};
use animat::rng;
use animat::system::walker::posture_stride;

fn cores_of(dir: &Path) -> Result<Vec<f64>, String> {
    let log = animat::plot::read_log(dir).map_err(|e| e.to_string())?;
    let last = log.last().ok_or("empty log")?;
    if last.get("theta0").is_some() {
        return (0..10)
            .map(|i| {
                last[format!("theta{i}")]
                    .as_f64()
                    .ok_or_else(|| format!("theta{i}"))
            })
            .collect();
    }
    let best: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("best.json")).map_err(|e| e.to_string())?,
    )
    .map_err(|e| e.to_string())?;
    let mut c: Vec<f64> = best["individual"]["values"]
        .as_array()
        .or_else(|| best["individual"].as_array())
        .ok_or("best.json: no individual")?
        .iter()
        .map(|v| v.as_f64().unwrap_or(f64::NAN))
        .collect();
    order_cores(&mut c, &PostureRanges::default());
    Ok(c)
}

/// Mean error per stride and falls per 100 strides of `n` strides from rest, each stride walked
/// by `stride` with the shared generator.
fn score(
    n: usize,
    mut stride: impl FnMut(&mut rng::WorkerRng) -> animat::Result<Stride>,
) -> Result<(f64, f64), String> {
    let mut r = rng::worker(7);
    let (mut err, mut falls) = (0.0, 0usize);
    for _ in 0..n {
        let s = stride(&mut r).map_err(|e| e.to_string())?;
        err += s.error;
        falls += usize::from(s.fell);
    }
    Ok((err / n as f64, 100.0 * falls as f64 / n as f64))
}

fn main() {
    if let Err(e) = run() {
        eprintln!("walker_eval: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        return Err("usage: walker_eval STEP STRIDES DIR... (or `gains`)".into());
    }
    let step: f64 = args[0]
        .parse()
        .ok()
        .filter(|l: &f64| (0.0..=0.2).contains(l))
        .ok_or_else(|| format!("STEP `{}`: a step length from 0 to 0.2 m", args[0]))?;
    let n: usize = args[1]
        .parse()
        .ok()
        .filter(|n| *n > 0)
        .ok_or_else(|| format!("STRIDES `{}`: a positive whole number", args[1]))?;
    let w = Walker::new(WalkerSpec::default(), "default walker").map_err(|e| e.to_string())?;
    let r = PostureRanges::default();
    let fuzzy = |cores: &[f64]| -> Result<(f64, f64), String> {
        let mut p = Posture::new(cores, r).map_err(|e| e.to_string())?;
        score(n, |rng| {
            posture_stride(&w, &mut p, step, Side::Left, None, rng, false)
        })
    };
    let (e, f) = fuzzy(&untuned_cores(&r))?;
    println!("untuned\terror {e:.3}\tfalls/100 {f:.1}");
    for dir in &args[2..] {
        if dir == "gains" {
            for (a, b) in [
                (0.0, 0.0),
                (1.0, 0.0),
                (0.5, 0.0),
                (2.0, 0.0),
                (1.0, 0.005),
                (1.0, 0.01),
                (1.0, 0.02),
                (1.0, 0.05),
                (1.0, -0.01),
                (0.8, 0.13),
            ] {
                let (e, f) = score(n, |rng| {
                    let ctl = |(e, de): ([f64; 2], [f64; 2])| {
                        [a * de[0] + b * e[0], a * de[1] + b * e[1]]
                    };
                    Ok(w.stride(step, ctl, rng, false)?)
                })?;
                println!("u = {a} de + {b} e\terror {e:.3}\tfalls/100 {f:.1}");
            }
            continue;
        }
        match cores_of(Path::new(dir)).and_then(|c| fuzzy(&c)) {
            Ok((e, f)) => println!("{dir}\terror {e:.3}\tfalls/100 {f:.1}"),
            Err(e) => println!("{dir}\t{e}"),
        }
    }
    Ok(())
}
