//! The hip pictures beyond one run's curves: the comparison of methods over seeds
//! (the paper's figure 9, `animat compare`) and the hip trajectory of a run.

mod common;

use animat::driver::SeedsOptions;
use animat::driver::compare::{CompareOptions, Method, compare};
use animat::plot::{Series, lines};
use common::*;

/// The size of a PNG with the same frame as a picture but no data: a picture must be clearly
/// bigger than that to hold its curves.
fn empty_size(dir: &std::path::Path, title: &str, x: &str, y: &str) -> usize {
    let p = dir.join("empty.png");
    let none: [Series<'_>; 0] = [];
    lines(&p, title, x, y, &none).unwrap();
    std::fs::read(&p).unwrap().len()
}

fn png(path: &std::path::Path) -> Vec<u8> {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    b
}

/// How many pixels of two PNGs of one size differ.
fn pixels_apart(a: &[u8], b: &[u8]) -> usize {
    let decode = |bytes: &[u8]| {
        let mut reader = png::Decoder::new(bytes).read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        (info.width, info.height, info.color_type.samples(), buf)
    };
    let (a, b) = (decode(a), decode(b));
    assert_eq!((a.0, a.1, a.2), (b.0, b.1, b.2), "pictures of one size");
    a.3.chunks(a.2)
        .zip(b.3.chunks(b.2))
        .filter(|(p, q)| p != q)
        .count()
}

#[test]
fn compare_runs_the_methods_over_seeds_and_draws_their_medians() {
    let out = tempdir();
    let methods = [
        "hip-dfql.toml",
        "DFQL-oracle=hip-dfql-oracle.toml",
        "hip-fql-random.toml",
    ]
    .map(|m| {
        let (label, file) = m.split_once('=').map_or(("", m), |(l, f)| (l, f));
        let path = root().join("experiments").join(file);
        let arg = if label.is_empty() {
            path.display().to_string()
        } else {
            format!("{label}={}", path.display())
        };
        Method::parse(&animat::driver::Registry::builtin(), &arg).unwrap()
    });
    assert_eq!(methods[0].label, "hip-dfql");
    assert_eq!(methods[1].label, "DFQL-oracle");
    let opts = CompareOptions {
        metrics: vec!["p_last".into(), "margin_last".into()],
        x_scale: 40.0,
        x_label: "walking cycles".into(),
        title: None,
        per_step: false,
        at: Vec::new(),
        each_end: false,
        runs: SeedsOptions {
            seeds: vec![1, 2, 3],
            generations: Some(3),
            threads: 2,
            threshold: None,
        },
    };
    let mut said = Vec::new();
    let c = compare(
        &animat::driver::Registry::builtin(),
        &methods,
        &opts,
        out.path(),
        |m| said.push(m.to_string()),
    )
    .unwrap();
    assert_eq!(said.len(), 3, "progress per method: {said:?}");
    // Each method ran over the seeds in its own folder.
    for label in ["hip-dfql", "DFQL-oracle", "hip-fql-random"] {
        for s in 1..=3 {
            let d = out.path().join(label).join(format!("seed-{s}"));
            assert_eq!(logged_generations(&d), vec![1, 2, 3], "{label}");
        }
    }
    // The medians drawn are the medians of the seeds' logs.
    for (label, metric, rows) in &c.rows {
        assert_eq!(rows.len(), 3);
        for (g, q) in rows {
            let mut v: Vec<f64> = (1..=3)
                .map(|s| {
                    let d = out.path().join(label).join(format!("seed-{s}"));
                    animat::plot::read_log(&d).unwrap()[*g as usize - 1][metric]
                        .as_f64()
                        .unwrap()
                })
                .collect();
            v.sort_by(f64::total_cmp);
            assert_eq!(q[1], v[1], "{label} {metric} {g}");
            assert!(q[0] <= q[1] && q[1] <= q[2]);
        }
    }
    let csv = std::fs::read_to_string(out.path().join("compare.csv")).unwrap();
    // The quartiles of 3 methods, 2 metrics and 3 trials, then the 3 pairs of each metric at the
    // last trial, with their p-values.
    assert_eq!(csv.lines().count(), 1 + 3 * 2 * 3 + 3 * 2, "{csv}");
    assert_eq!(c.pairs.len(), 3 * 2);
    assert!(c.pairs.iter().all(|p| p.generation == 3 && p.n == (3, 3)));
    assert!(csv.contains(",p,p_holm,a12,"), "{csv}");
    let empty = empty_size(
        out.path(),
        "p last: median (thick) and quartiles (light) over seeds",
        "walking cycles",
        "p_last",
    );
    for metric in ["p_last", "margin_last"] {
        let b = png(&out.path().join(format!("compare-{metric}.png")));
        assert!(
            b.len() > empty + 5_000,
            "{metric}: {} bytes, an empty frame {empty}",
            b.len()
        );
    }
    // Per walking cycle (the paper's figure 9): every cycle of every trial, medians of the logs.
    let steps = CompareOptions {
        metrics: vec!["p".into(), "ed_rules".into()],
        per_step: true,
        ..opts.clone()
    };
    let folders: Vec<Method> = ["hip-dfql", "DFQL-oracle", "hip-fql-random"]
        .iter()
        .map(|l| {
            Method::parse(
                &animat::driver::Registry::builtin(),
                &out.path().join(l).display().to_string(),
            )
            .unwrap()
        })
        .collect();
    let per = tempdir();
    let s = compare(
        &animat::driver::Registry::builtin(),
        &folders,
        &steps,
        per.path(),
        |_| {},
    )
    .unwrap();
    // FQL makes no rules: its rule count is left out, the others drawn.
    assert_eq!(s.rows.len(), 3 + 2);
    assert_eq!(s.skipped.len(), 1);
    for (label, metric, rows) in &s.rows {
        assert_eq!(rows.len(), 3 * 40, "{label} {metric}");
        for (x, q) in rows {
            let (g, k) = ((*x as usize - 1) / 40, (*x as usize - 1) % 40 + 1);
            let mut v: Vec<f64> = (1..=3)
                .map(|seed| {
                    let d = out.path().join(label).join(format!("seed-{seed}"));
                    animat::plot::read_log(&d).unwrap()[g][format!("{metric}.{k}")]
                        .as_f64()
                        .unwrap()
                })
                .collect();
            v.sort_by(f64::total_cmp);
            assert_eq!(q[1], v[1], "{label} {metric} cycle {x}");
        }
    }
    let p_rows = &s
        .rows
        .iter()
        .find(|r| r.0 == "hip-dfql" && r.1 == "p")
        .unwrap()
        .2;
    assert!(
        p_rows.iter().any(|r| r.1[1] != p_rows[0].1[1]),
        "P changes over the cycles"
    );
    for metric in ["p", "ed_rules"] {
        let b = png(&per.path().join(format!("compare-{metric}-per-step.png")));
        assert!(b.len() > empty + 5_000, "{metric}: {} bytes", b.len());
    }
    // A second comparison reads the seeds folders without running anything again.
    let folders: Vec<Method> = ["hip-dfql", "DFQL-oracle"]
        .iter()
        .map(|l| {
            Method::parse(
                &animat::driver::Registry::builtin(),
                &out.path().join(l).display().to_string(),
            )
            .unwrap()
        })
        .collect();
    let again = tempdir();
    let mut said = Vec::new();
    let d = compare(
        &animat::driver::Registry::builtin(),
        &folders,
        &opts,
        again.path(),
        |m| said.push(m.to_string()),
    )
    .unwrap();
    assert!(said.is_empty(), "{said:?}");
    assert_eq!(d.rows[..2], c.rows[..2]);
}

#[test]
fn a_run_draws_its_hip_trajectory() {
    use animat::system::hip::{HipDfql, HipFql, trajectory_pictures};
    // The trajectory pictures of the run folder `dir`, drawn from its log's last line.
    let draw = |exp: &animat::driver::experiment::Experiment, dir: &std::path::Path| {
        let (task, robot) = match exp.config::<HipDfql>() {
            Some(c) => (&c.task, &c.robot),
            None => {
                let c = exp.config::<HipFql>().unwrap();
                (&c.task, &c.robot)
            }
        };
        trajectory_pictures(dir, task, robot).unwrap();
        ["hip-x.png", "hip-z.png"].map(|f| png(&dir.join(f)))
    };
    for name in ["hip-dfql-oracle.toml", "hip-fql-expert.toml"] {
        let mut exp = shipped(name);
        exp.checkpoint.every_generations = 1;
        let d = tempdir();
        run_to(&exp, d.path(), 3, 1);
        let log = animat::plot::read_log(d.path()).unwrap();
        let end = (
            log[2]["xed_last"].as_f64().unwrap(),
            log[2]["xsd_last"].as_f64().unwrap(),
        );
        assert_ne!(end, (0.10, 0.10), "{name}: the parameters were tuned");
        let empty = empty_size(d.path(), "hip x", "time in the cycle (s)", "hip x (m)");
        let drawn = ["hip-x.png", "hip-z.png"].map(|f| png(&d.path().join(f)));
        for (f, b) in ["hip-x.png", "hip-z.png"].iter().zip(&drawn) {
            assert!(
                b.len() > empty + 5_000,
                "{name} {f}: {} bytes, an empty frame {empty}",
                b.len()
            );
        }
        // The pictures are drawn from the log's hips: the same log draws the same bytes, a
        // last trial that ended at the starting hips (0.10, 0.10) draws another hip x.
        let same = tempdir();
        std::fs::copy(d.path().join("log.jsonl"), same.path().join("log.jsonl")).unwrap();
        assert_eq!(draw(&exp, same.path()), drawn, "{name}");
        let mut last = log[2].clone();
        last["xed_last"] = serde_json::json!(0.10);
        last["xsd_last"] = serde_json::json!(0.10);
        let other = tempdir();
        std::fs::write(other.path().join("log.jsonl"), format!("{last}\n")).unwrap();
        let redrawn = draw(&exp, other.path());
        // The legends say other hips in both pictures; hip height does not depend on them, hip
        // x does: its curve and knots move, so many more of its pixels change.
        let (x, z) = (
            pixels_apart(&drawn[0], &redrawn[0]),
            pixels_apart(&drawn[1], &redrawn[1]),
        );
        eprintln!("{name}: pixels changed: hip x {x}, hip z {z}");
        assert!(
            x > 2 * z + 500,
            "{name}: hip x {x} pixels changed, hip z {z}"
        );
    }
}

#[test]
fn compare_from_the_command_line_writes_into_the_out_folder() {
    let out = tempdir();
    let exe = env!("CARGO_BIN_EXE_animat");
    let o = std::process::Command::new(exe)
        .args([
            "compare",
            root()
                .join("experiments/hip-fql-expert.toml")
                .to_str()
                .unwrap(),
            "--metric",
            "p_last",
            "--seeds",
            "2",
            "--generations",
            "2",
            "--x-scale",
            "40",
            "--out",
            out.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        text.contains("hip-fql-expert") && text.contains("compare-p_last.png"),
        "{text}"
    );
    png(&out.path().join("compare-p_last.png"));
    // Per walking cycle from the seeds folder just written.
    let o = std::process::Command::new(exe)
        .args([
            "compare",
            out.path().join("hip-fql-expert").to_str().unwrap(),
            "--metric",
            "p",
            "--per-step",
            "--out",
            out.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}");
    assert!(
        text.contains("step 1:") && text.contains("step 80:"),
        "{text}"
    );
    png(&out.path().join("compare-p-per-step.png"));
    // A metric no run logged is refused naming the summary and what it holds.
    let o = std::process::Command::new(exe)
        .args([
            "compare",
            out.path().join("hip-fql-expert").to_str().unwrap(),
            "--metric",
            "q_last",
            "--out",
            out.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(e.contains("summary.csv") && e.contains("p_last"), "{e}");
}
