//! The DFQL hip-gait paper's figure 9 over seeds: per stage, the median and quartiles over seeds
//! of P at each trial's last cycle, per trial of the stage, for each method; and a CSV of every
//! seed's P at the end of its coarse stage and at its last trial.
//!
//! `cargo run --release --example hip_curves -- OUT LABEL=SEEDS_FOLDER ...`, each folder holding
//! the `seed-<s>/` runs of one method (as `animat seeds` or `animat compare` writes them); writes
//! `OUT/learning-coarse.png`, `OUT/learning-fine.png` and `OUT/hip-per-seed.csv`.

use std::path::{Path, PathBuf};

fn seeds_of(dir: &Path) -> Vec<(u64, PathBuf)> {
    let mut out: Vec<(u64, PathBuf)> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| fail(&format!("{}: {e}", dir.display())))
        .filter_map(|e| {
            let p = e.ok()?.path();
            let s = p
                .file_name()?
                .to_str()?
                .strip_prefix("seed-")?
                .parse()
                .ok()?;
            Some((s, p))
        })
        .collect();
    out.sort();
    out
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((out, methods)) = args.split_first() else {
        fail("usage: hip_curves OUT LABEL=SEEDS_FOLDER ...")
    };
    let out = Path::new(out);
    std::fs::create_dir_all(out).unwrap_or_else(|e| fail(&e.to_string()));
    let mut runs = Vec::new();
    let mut csv = String::from("method,seed,coarse_trials,p_coarse_end,p_last,margin_last\n");
    for m in methods {
        let Some((label, dir)) = m.split_once('=') else {
            fail(&format!("`{m}`: expected LABEL=SEEDS_FOLDER"))
        };
        let seeds = seeds_of(Path::new(dir));
        for (s, p) in &seeds {
            let log = animat::plot::read_log(p).unwrap_or_else(|e| fail(&e.to_string()));
            let num = |row: &serde_json::Value, k: &str| row[k].as_f64().unwrap_or(f64::NAN);
            let coarse: Vec<&serde_json::Value> =
                log.iter().filter(|r| num(r, "stage") == 1.0).collect();
            let end = coarse.last().map_or(f64::NAN, |r| num(r, "p_last"));
            let last = log.last().unwrap_or_else(|| fail("an empty log"));
            csv.push_str(&format!(
                "{label},{s},{},{end},{},{}\n",
                coarse.len(),
                num(last, "p_last"),
                num(last, "margin_last")
            ));
        }
        runs.push((label, seeds.into_iter().map(|s| s.1).collect::<Vec<_>>()));
    }
    let csv_path = out.join("hip-per-seed.csv");
    std::fs::write(&csv_path, csv).unwrap_or_else(|e| fail(&e.to_string()));
    let written =
        animat::system::hip::learning_curves(out, &runs).unwrap_or_else(|e| fail(&e.to_string()));
    for p in written.iter().chain([&csv_path]) {
        println!("wrote {}", p.display());
    }
}
