//! fuzzylite's own example controllers (the `examples/` folder of fuzzylite 6.0, by Juan
//! Rada-Vilela) against the datasets fuzzylite ships with them (`.fld`: the inputs on a grid and
//! fuzzylite's outputs, 9 decimals): every one reads and agrees to 1e-6, NaN where fuzzylite
//! gives NaN. Rows are evaluated in order by one engine (as fuzzylite wrote them), so that
//! `lock-previous` sees the previous row.

use std::path::{Path, PathBuf};

use animat::fuzzy::FuzzySystem;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzzylite/examples")
}

fn find(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            find(&p, out);
        } else if p.extension().is_some_and(|e| e == "fll") {
            out.push(p);
        }
    }
}

/// The dataset: the header's names, then rows of numbers.
fn dataset(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(String::from)
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|t| match t {
                    "nan" | "-nan" => f64::NAN,
                    "inf" => f64::INFINITY,
                    "-inf" => f64::NEG_INFINITY,
                    _ => t.parse().unwrap(),
                })
                .collect()
        })
        .collect();
    (header, rows)
}

/// The largest difference from the dataset over its rows (infinite where one is NaN and the
/// other not), and the number of rows.
fn worst(fll: &Path) -> Result<(f64, usize, String), String> {
    let text = std::fs::read_to_string(fll).unwrap();
    let sys =
        FuzzySystem::from_fll(&text, &fll.display().to_string()).map_err(|e| e.to_string())?;
    let (header, rows) = dataset(&fll.with_extension("fld"));
    let (n_in, n_out) = (sys.inputs.len(), sys.outputs.len());
    assert_eq!(header.len(), n_in + n_out, "{}", fll.display());
    for (i, v) in sys.inputs.iter().enumerate() {
        assert_eq!(header[i], v.name);
    }
    let mut engine = sys.engine().map_err(|e| e.to_string())?;
    let mut y = vec![0.0; n_out];
    let mut worst: f64 = 0.0;
    let mut at = String::new();
    for (k, row) in rows.iter().enumerate() {
        engine
            .eval(&row[..n_in], &mut y)
            .map_err(|e| e.to_string())?;
        for o in 0..n_out {
            let (ours, theirs) = (y[o], row[n_in + o]);
            let d = if ours.is_nan() || theirs.is_nan() {
                if ours.is_nan() && theirs.is_nan() {
                    0.0
                } else {
                    f64::INFINITY
                }
            } else {
                (ours - theirs).abs()
            };
            if d > worst {
                worst = d;
                at = format!(
                    "row {} inputs {:?}: {} = {ours}, fuzzylite {theirs}",
                    k + 1,
                    &row[..n_in],
                    sys.outputs[o].var.name
                );
            }
        }
    }
    Ok((worst, rows.len(), at))
}

#[test]
fn every_example_agrees_with_its_dataset() {
    let mut files = Vec::new();
    find(&examples(), &mut files);
    assert_eq!(
        files.len(),
        39,
        "fuzzylite 6.0 ships 39 examples with datasets"
    );
    let mut failures = Vec::new();
    let mut largest: f64 = 0.0;
    let mut rows = 0;
    for f in &files {
        let name = f.strip_prefix(examples()).unwrap().display().to_string();
        match worst(f) {
            Ok((w, n, at)) => {
                rows += n;
                largest = largest.max(w);
                eprintln!("{name}: {n} rows, largest difference {w:.3e}");
                if w > 1e-6 {
                    failures.push(format!("{name}: {w:e} at {at}"));
                }
            }
            Err(e) => failures.push(format!("{name}: {e}")),
        }
    }
    eprintln!(
        "{} of {} examples agree to 1e-6 over {rows} rows; largest difference {largest:.3e}",
        files.len() - failures.len(),
        files.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
