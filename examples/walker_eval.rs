//! Scores the FSR walker's posture controllers on many strides (the measurements of the walker's documentation page).
//!
//! ```text
//! cargo run --release --example walker_eval -- [--walker FILE] [--ranges E,DE,U] [--seed S] STEP STRIDES DIR...
//! ```
//!
//! For each run folder DIR (of `walker-pgrl`: the log's last `theta0 .. theta9`; of `walker-ga`:
//! `best.json`'s individual, its cores ordered as the GA decodes them) and for the untuned cores,
//! walks STRIDES consecutive strides of STEP m, one walk from rest (left, right, left, ...; the
//! body's state carried from one stride to the next, a fall setting the walker up again;
//! generator seed S, by default 7, the same draws for every controller), with the default walker
//! and posture ranges (or the walker file and ranges given), and prints the mean cumulative ZMP
//! error per stride, the falls per 100 strides and the median wobble (`Stride::wobble`: the RMS
//! spread of the ZMP error over poses 2 and 3, over the strides that did not fall before its
//! end). `gains` as DIR scores the linear
//! controllers `u = a de + b e` (the ankle's displacement, unclipped) of a few hand-set gains.

use std::path::Path;

use animat::arenas::{Carry, Side, Stride, Walker, WalkerSpec};
use animat::learn::{Posture, PostureRanges, untuned_cores};
use animat::rng;
use animat::system::walker::posture_stride;
use animat::system::walker_ga::WalkerCores;

fn cores_of(dir: &Path, ranges: &PostureRanges) -> Result<Vec<f64>, String> {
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
    let genes: Vec<f64> = best["individual"]["values"]
        .as_array()
        .or_else(|| best["individual"].as_array())
        .ok_or("best.json: no individual")?
        .iter()
        .enumerate()
        .map(|(i, v)| {
            v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                format!(
                    "{}: gene {i} = {v}: not a finite number",
                    dir.join("best.json").display()
                )
            })
        })
        .collect::<Result<_, String>>()?;
    Ok(WalkerCores::cores(&genes, ranges))
}

/// Mean error per stride, falls per 100 strides and the median wobble (mm, over the strides
/// that did not fall in the wobble window; NaN if all did) of a walk of `n` consecutive strides
/// from rest, each walked by `stride` (its side and start) with the shared generator of `seed`.
fn score(
    n: usize,
    seed: u64,
    mut stride: impl FnMut(Side, Option<Carry>, &mut rng::WorkerRng) -> animat::Result<Stride>,
) -> Result<Score, String> {
    let mut r = rng::worker(seed);
    let mut walk = (Side::Left, None);
    let (mut err, mut falls) = (0.0, 0usize);
    let mut wobble = Vec::new();
    for _ in 0..n {
        let s = stride(walk.0, walk.1, &mut r).map_err(|e| e.to_string())?;
        walk = (walk.0.other(), s.end);
        err += s.error;
        falls += usize::from(s.fell);
        wobble.extend(s.wobble);
    }
    let median = animat::stats::median(wobble);
    Ok(Score {
        error: err / n as f64,
        falls: 100.0 * falls as f64 / n as f64,
        wobble_mm: 1000.0 * median,
    })
}

/// What [`score`] measures.
struct Score {
    error: f64,
    falls: f64,
    wobble_mm: f64,
}

impl std::fmt::Display for Score {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "error {:.3}\tfalls/100 {:.1}\twobble {:.1} mm",
            self.error, self.falls, self.wobble_mm
        )
    }
}

fn main() {
    if let Err(e) = run() {
        eprintln!("walker_eval: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut spec = WalkerSpec::default();
    let mut r = PostureRanges::default();
    let mut seed = 7u64;
    // Leading options: another walker file, other posture ranges.
    while args.len() >= 2 && args[0].starts_with("--") {
        let (flag, value) = (args.remove(0), args.remove(0));
        match flag.as_str() {
            "--walker" => {
                let text = animat::config::read(std::path::Path::new(&value))
                    .map_err(|e| e.to_string())?;
                spec = WalkerSpec::from_toml(&text, &value).map_err(|e| e.to_string())?;
            }
            "--ranges" => {
                let v: Vec<f64> = value
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .ok()
                    .filter(|v: &Vec<f64>| v.len() == 3 && v.iter().all(|x| *x > 0.0))
                    .ok_or_else(|| {
                        format!("--ranges `{value}`: three positive numbers E,DE,U (m)")
                    })?;
                r = PostureRanges {
                    error: v[0],
                    change: v[1],
                    output: v[2],
                };
            }
            "--seed" => {
                seed = value
                    .parse()
                    .map_err(|_| format!("--seed `{value}`: a whole number"))?;
            }
            _ => {
                return Err(format!(
                    "unknown option `{flag}` (--walker FILE, --ranges E,DE,U, --seed S)"
                ));
            }
        }
    }
    if args.len() < 3 {
        return Err(
            "usage: walker_eval [--walker FILE] [--ranges E,DE,U] [--seed S] STEP STRIDES DIR... (or `gains`)"
                .into(),
        );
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
    let w = Walker::new(spec, "walker").map_err(|e| e.to_string())?;
    let fuzzy = |cores: &[f64]| -> Result<Score, String> {
        let mut p = Posture::new(cores, r).map_err(|e| e.to_string())?;
        score(n, seed, |side, from, rng| {
            posture_stride(&w, &mut p, step, side, from, rng, false)
        })
    };
    println!("untuned\t{}", fuzzy(&untuned_cores(&r))?);
    for dir in &args[2..] {
        if dir == "gains" {
            for (a, b) in [
                (0.0, 0.0),
                (0.0, 1.0),
                (0.0, 2.0),
                (0.0, 3.0),
                (0.0, 4.0),
                (1.0, 3.0),
                (2.0, 3.0),
                (-1.0, 3.0),
            ] {
                let sc = score(n, seed, |side, from, rng| {
                    let ctl = |(e, de): ([f64; 2], [f64; 2])| {
                        [a * de[0] + b * e[0], a * de[1] + b * e[1]]
                    };
                    Ok(w.walk_stride(step, side, from, ctl, rng, false)?)
                })?;
                println!("u = {a} de + {b} e\t{sc}");
            }
            continue;
        }
        match cores_of(Path::new(dir), &r).and_then(|c| fuzzy(&c)) {
            Ok(sc) => println!("{dir}\t{sc}"),
            Err(e) => println!("{dir}\t{e}"),
        }
    }
    Ok(())
}
