//! TSK identification: clustering, least squares, measures, premise gradient, saved models.

use std::path::{Path, PathBuf};

use animat::fuzzy::FuzzySystem;
use animat::tsk::{
    Dataset, Hybrid, HybridParams, MfShape, Premise, TskModel, measure, ndei, rmse, subclust, vaf,
};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tsk")
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn mackey_glass(file: &str) -> Dataset {
    Dataset::load(
        &data_dir().join(file),
        &names(&["x_t18", "x_t12", "x_t6", "x_t"]),
        &names(&["y"]),
        0,
    )
    .unwrap()
}

#[test]
fn clustering_finds_the_centres_of_separated_blobs() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let centres = [
        [0.0, 0.0],
        [10.0, 0.0],
        [0.0, 10.0],
        [10.0, 10.0],
        [5.0, 5.0],
    ];
    let mut pts = Vec::new();
    for c in &centres {
        for _ in 0..60 {
            pts.push(c[0] + rng.random_range(-0.4..0.4));
            pts.push(c[1] + rng.random_range(-0.4..0.4));
        }
    }
    let cl = subclust(&pts, 2, 0.3, 1.5).unwrap();
    assert_eq!(cl.centres.len(), 5, "{:?}", cl.centres);
    for c in &centres {
        let near = cl
            .centres
            .iter()
            .map(|f| ((f[0] - c[0]).powi(2) + (f[1] - c[1]).powi(2)).sqrt())
            .fold(f64::INFINITY, f64::min);
        assert!(near < 0.4, "no centre near {c:?}: {:?}", cl.centres);
    }
    // sigma_j = r_a (max_j - min_j) / sqrt(8).
    let span = 10.8;
    assert!((cl.sigmas[0] - 0.3 * span / 8f64.sqrt()).abs() < 0.3 * 0.8 / 8f64.sqrt());
    // A larger radius merges: fewer centres.
    let wide = subclust(&pts, 2, 1.0, 1.5).unwrap();
    assert!(wide.centres.len() < 5, "{:?}", wide.centres);
}

#[test]
fn clustering_refuses_bad_parameters() {
    let pts = [0.0, 1.0, 2.0, 3.0];
    assert!(subclust(&pts, 2, 0.0, 1.5).is_err());
    assert!(subclust(&pts, 2, 0.5, f64::NAN).is_err());
    assert!(subclust(&pts, 3, 0.5, 1.5).is_err());
    assert!(subclust(&[0.0, f64::NAN], 2, 0.5, 1.5).is_err());
}

/// A known first-order TSK model (2 inputs, 2 outputs, a 2 x 2 grid of bells) generates the
/// data; least squares with the true premises recovers its consequents.
#[test]
fn least_squares_recovers_a_known_linear_tsk() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let mut x = Vec::new();
    for _ in 0..300 {
        x.push(rng.random_range(-1.0..1.0));
        x.push(rng.random_range(0.0..2.0));
    }
    let y0 = vec![0.0; 600];
    let shape = Dataset::new(names(&["a", "b"]), names(&["u", "v"]), x.clone(), y0).unwrap();
    let mut truth = TskModel::grid(&shape, 2, MfShape::Bell).unwrap();
    for (k, c) in truth.consequents.iter_mut().enumerate() {
        *c = ((k * 37 % 11) as f64 - 5.0) * 0.3;
    }
    let y = truth.predict(&x);
    let data = Dataset::new(names(&["a", "b"]), names(&["u", "v"]), x, y).unwrap();
    let mut fit = TskModel::grid(&data, 2, MfShape::Bell).unwrap();
    fit.fit_consequents(&data, 0.0).unwrap();
    for (a, b) in fit.consequents.iter().zip(&truth.consequents) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    let f = measure(&fit, &data).unwrap();
    assert!(f.rmse.iter().all(|r| *r < 1e-10), "{f:?}");
    // With MATLAB's ridge the coefficients move, but by little.
    fit.fit_consequents(&data, 1e-6).unwrap();
    for (a, b) in fit.consequents.iter().zip(&truth.consequents) {
        assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    }
}

#[test]
fn vaf_of_equal_signals_is_100_and_of_a_constant_prediction_0() {
    let y: Vec<f64> = (0..50).map(|k| (k as f64 * 0.3).sin()).collect();
    assert!((vaf(&y, &y).unwrap() - 100.0).abs() < 1e-12);
    let c = vec![0.7; y.len()];
    assert!(vaf(&y, &c).unwrap().abs() < 1e-12);
    let half: Vec<f64> = y.iter().map(|v| 0.5 * v).collect();
    assert!((vaf(&y, &half).unwrap() - 75.0).abs() < 1e-9);
    assert_eq!(vaf(&[1.0, 1.0], &[1.0, 2.0]), None);
    assert_eq!(rmse(&[1.0, 3.0], &[2.0, 2.0]), 1.0);
    assert!((ndei(&[1.0, 3.0], &[2.0, 2.0]).unwrap() - 1.0).abs() < 1e-12);
}

fn sse(model: &TskModel, data: &Dataset) -> f64 {
    let yhat = model.predict(&data.x);
    data.y.iter().zip(&yhat).map(|(a, b)| (a - b).powi(2)).sum()
}

fn check_gradient(model: &TskModel, data: &Dataset) {
    let (e, g) = model.premise_gradient(data);
    assert!((e - sse(model, data)).abs() < 1e-9 * e.max(1.0));
    let p0 = model.premise_params();
    assert_eq!(g.len(), p0.len());
    let mut m = model.clone();
    for j in 0..p0.len() {
        let h = 1e-6 * p0[j].abs().max(1e-2);
        let mut p = p0.clone();
        p[j] = p0[j] + h;
        m.set_premise_params(&p);
        let up = sse(&m, data);
        p[j] = p0[j] - h;
        m.set_premise_params(&p);
        let down = sse(&m, data);
        let fd = (up - down) / (2.0 * h);
        let scale = g.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(
            (fd - g[j]).abs() < 1e-5 * scale.max(1e-6),
            "parameter {j}: finite difference {fd}, gradient {}",
            g[j]
        );
    }
}

#[test]
fn premise_gradient_agrees_with_finite_differences() {
    let train = mackey_glass("mg_train.csv");
    let small = Dataset::new(
        train.inputs.clone(),
        train.outputs.clone(),
        train.x[..4 * 120].to_vec(),
        train.y[..120].to_vec(),
    )
    .unwrap();
    // Bells on a grid (shared MFs, 3 parameters each).
    let mut grid = TskModel::grid(&small, 2, MfShape::Bell).unwrap();
    grid.fit_consequents(&small, 1e-6).unwrap();
    // Move off the symmetric start so every parameter matters.
    let mut p = grid.premise_params();
    for (k, v) in p.iter_mut().enumerate() {
        *v *= 1.0 + 0.01 * ((k % 5) as f64 - 2.0);
    }
    grid.set_premise_params(&p);
    check_gradient(&grid, &small);
    // Gaussians from clustering (one MF per rule), two outputs.
    let two = Dataset::new(
        small.inputs.clone(),
        names(&["y", "z"]),
        small.x.clone(),
        small.y.iter().flat_map(|v| [*v, v * v]).collect(),
    )
    .unwrap();
    let mut cl = TskModel::from_clusters(&two, 0.5, 1.5, MfShape::Gauss).unwrap();
    assert!(cl.n_rules() >= 2);
    cl.fit_consequents(&two, 1e-6).unwrap();
    check_gradient(&cl, &two);
}

#[test]
fn saved_model_reads_back_to_the_same_outputs() {
    let train = mackey_glass("mg_train.csv");
    let check = mackey_glass("mg_check.csv");
    let params = HybridParams::default();
    let model = TskModel::from_clusters(&train, 0.5, 1.5, MfShape::Gauss).unwrap();
    let mut h = Hybrid::start(model, &train, &params).unwrap();
    h.epoch(&train, &params).unwrap();
    let model = h.model;
    let dir = tempfile::tempdir().unwrap();
    let fis = dir.path().join("model.fis");
    model.to_system().save(&fis).unwrap();
    let back = FuzzySystem::load(&fis).unwrap();
    let mut engine = back.engine().unwrap();
    let json = serde_json::to_string(&model).unwrap();
    let again: TskModel = serde_json::from_str(&json).unwrap();
    // serde_json reads floats to within an ulp (no `float_roundtrip`): same to 1e-12.
    let ours = model.predict(&check.x);
    for (a, b) in again.predict(&check.x).iter().zip(&ours) {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1.0),
            "JSON {a} vs model {b}"
        );
    }
    assert_eq!(again.rules, model.rules);
    let mut out = [0.0];
    for (k, want) in ours.iter().enumerate() {
        engine.eval(check.xs(k), &mut out).unwrap();
        assert!(
            (out[0] - want).abs() <= 1e-12 * want.abs().max(1.0),
            "sample {k}: .fis {} vs model {want}",
            out[0]
        );
    }
    // Far outside the data no rule fires noticeably: both give the same value.
    let far = [10.0, -10.0, 10.0, -10.0];
    let mut s = Default::default();
    let mut y = [0.0];
    model.eval(&far, &mut y, &mut s);
    engine.eval(&far, &mut out).unwrap();
    assert!((y[0] - out[0]).abs() < 1e-9, "{} vs {}", y[0], out[0]);
}

#[test]
fn mackey_glass_grid_hybrid_improves_on_least_squares_alone() {
    let train = mackey_glass("mg_train.csv");
    let check = mackey_glass("mg_check.csv");
    let params = HybridParams::default();
    let model = TskModel::grid(&train, 2, MfShape::Bell).unwrap();
    assert_eq!(model.n_rules(), 16);
    let mut h = Hybrid::start(model, &train, &params).unwrap();
    let first = h.error();
    assert_eq!(h.epochs, 1);
    // The baselines' reference: genfis1 + least squares with the 1e-6 ridge gives 0.003079.
    assert!((first - 0.003079).abs() < 2e-5, "{first}");
    for _ in 1..10 {
        h.epoch(&train, &params).unwrap();
    }
    let last = h.error();
    assert!(last < first * 0.95, "{first} -> {last}");
    assert_eq!(h.epochs, 10);
    assert_eq!(h.recent.len(), 5);
    // MATLAB's rule grew the step twice in ten steadily decreasing epochs (after epochs 5 and 9).
    assert!(
        (h.step_size - 0.01 * 1.1 * 1.1).abs() < 1e-15,
        "{}",
        h.step_size
    );
    let fit = measure(&h.model, &check).unwrap();
    assert!(fit.rmse[0] < 0.0032, "{fit:?}");
    assert!(fit.vaf[0].unwrap() > 99.9);
    let rules = h.model.rules_text();
    assert_eq!(rules.len(), 16);
    assert!(
        rules[0].starts_with("if x_t18 is NB and x_t12 is NB"),
        "{}",
        rules[0]
    );
}

#[test]
fn premises_keep_positive_widths() {
    let train = mackey_glass("mg_train.csv");
    let params = HybridParams {
        step_size: 5.0,
        ..HybridParams::default()
    };
    let model = TskModel::grid(&train, 2, MfShape::Gauss).unwrap();
    let mut h = Hybrid::start(model, &train, &params).unwrap();
    for _ in 0..3 {
        h.epoch(&train, &params).unwrap();
    }
    for p in h.model.mfs.iter().flatten() {
        match *p {
            Premise::Gauss { sigma, .. } => assert!(sigma > 0.0),
            Premise::Bell { a, .. } => assert!(a > 0.0),
        }
    }
    h.model.to_system().check().unwrap();
}

#[test]
fn csv_errors_name_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let ins = names(&["a", "b"]);
    let outs = names(&["y"]);
    let p = write("missing.csv", "a,b,y\n1,2,3\n4,,6\n7,8,9\n1,1,1\n");
    let e = Dataset::load(&p, &ins, &outs, 0).unwrap_err().to_string();
    assert!(
        e.contains("row 3") && e.contains("`b`") && e.contains("missing"),
        "{e}"
    );
    let p = write("short.csv", "a,b,y\n1,2,3\n4,5\n7,8,9\n1,1,1\n");
    let e = Dataset::load(&p, &ins, &outs, 0).unwrap_err().to_string();
    assert!(
        e.contains("row 3") && e.contains("`y`") && e.contains("missing"),
        "{e}"
    );
    let p = write("text.csv", "a,b,y\n1,2,3\n4,5,6\n7,x8,9\n1,1,1\n");
    let e = Dataset::load(&p, &ins, &outs, 0).unwrap_err().to_string();
    assert!(
        e.contains("row 4") && e.contains("`b`") && e.contains("x8"),
        "{e}"
    );
    let p = write("ok.csv", "a,b,y\n1,2,3\n4,5,6\n7,8,9\n1,1,1\n");
    let e = Dataset::load(&p, &names(&["a", "c"]), &outs, 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("row 1") && e.contains("`c`"), "{e}");
    let e = Dataset::load(&p, &ins, &outs, 2).unwrap_err().to_string();
    assert!(e.contains("fewer than the 2 inputs"), "{e}");
    let d = Dataset::load(&p, &ins, &outs, 1).unwrap();
    assert_eq!(d.len(), 3);
    assert_eq!(d.xs(0), &[1.0, 2.0]);
    assert_eq!(d.ys(0), &[6.0]);
    // Columns by number.
    let d = Dataset::load(&p, &names(&["1", "2"]), &names(&["3"]), 0).unwrap();
    assert_eq!(d.inputs, ins);
}

/// A finite cell of 1e160 once made the least squares' SVD loop for ever: cells beyond
/// `limits::TSK_VALUE` are refused naming the file, row and column, and a cell at the bound is
/// identified to the end.
#[test]
fn a_cell_beyond_the_magnitude_bound_is_refused_and_one_at_it_is_identified() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(data_dir().join("mg_train.csv")).unwrap();
    let with_cell = |v: &str| {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut cells: Vec<&str> = lines[10].split(',').collect();
        cells[1] = v;
        lines[10] = cells.join(",");
        let p = dir.path().join(format!("mg-{v}.csv"));
        std::fs::write(&p, lines.join("\n") + "\n").unwrap();
        p
    };
    let ins = names(&["x_t18", "x_t12", "x_t6", "x_t"]);
    let outs = names(&["y"]);
    let p = with_cell("1e160");
    let e = Dataset::load(&p, &ins, &outs, 0).unwrap_err().to_string();
    assert!(
        e.contains("mg-1e160.csv")
            && e.contains("row 11")
            && e.contains("`x_t12`")
            && e.contains("1e160")
            && e.contains("1e100"),
        "{e}"
    );
    assert_eq!(animat::limits::TSK_VALUE, 1e100);
    let e = Dataset::new(
        names(&["a"]),
        names(&["y"]),
        vec![1.0, -1e101],
        vec![0.0, 1.0],
    );
    assert!(e.unwrap_err().to_string().contains("magnitude"));
    // At the bound: the fit is poor (one sample a googol away) but it ends, with finite errors.
    let data = Dataset::load(&with_cell("-1e100"), &ins, &outs, 0).unwrap();
    for model in [
        TskModel::grid(&data, 2, MfShape::Bell).unwrap(),
        TskModel::from_clusters(&data, 0.5, 1.5, MfShape::Gauss).unwrap(),
    ] {
        let params = HybridParams::default();
        let mut h = Hybrid::start(model, &data, &params).unwrap();
        for _ in 0..2 {
            assert!(h.epoch(&data, &params).unwrap().is_finite());
        }
    }
}

/// Subtractive clustering + least squares against the baselines' numpy port of MATLAB's `subclust`
/// (joint input-output data, squash 1.25, Gaussian premises; `results.md`): the same rule counts
/// and training RMSE.
#[test]
fn clustering_matches_the_numpy_subclust_reference() {
    let train = mackey_glass("mg_train.csv");
    let check = mackey_glass("mg_check.csv");
    for (radius, rules, train_rmse, check_rmse) in [
        (0.5, 10, 0.008054, 0.009097),
        (0.4, 15, 0.005509, 0.006277),
        (0.3, 28, 0.002532, 0.003693),
    ] {
        let mut m = TskModel::from_clusters(&train, radius, 1.25, MfShape::Gauss).unwrap();
        let sse = m.fit_consequents(&train, 0.0).unwrap();
        let t = (sse / train.len() as f64).sqrt();
        let c = measure(&m, &check).unwrap().rmse[0];
        println!(
            "radius {radius}: {} rules, train {t:.6}, check {c:.6}",
            m.n_rules()
        );
        assert_eq!(m.n_rules(), rules, "radius {radius}");
        assert!((t - train_rmse).abs() < 2e-6, "radius {radius}: train {t}");
        assert!((c - check_rmse).abs() < 2e-5, "radius {radius}: check {c}");
    }
}

#[test]
fn the_experiment_runs_checkpoints_and_resumes_to_the_same_state() {
    use animat::driver::experiment::Experiment;
    use animat::driver::run::{self, RunOptions};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let exp = Experiment::load(&root.join("experiments/mackey-glass.toml")).unwrap();
    assert_eq!(exp.kind(), "tsk-identify");
    let dir = tempfile::tempdir().unwrap();
    let full = run::start(&exp, &dir.path().join("full"), &RunOptions::default()).unwrap();
    assert_eq!(full.generation, 9);
    // The check RMSE of MATLAB's ten epochs on the 16-rule grid (numpy reference: 0.002886).
    assert!(full.best < 0.0029 && full.best > 0.0027, "{}", full.best);
    let log = std::fs::read_to_string(dir.path().join("full/log.jsonl")).unwrap();
    assert_eq!(log.lines().count(), 10);
    assert!(log.contains("check_rmse") && log.contains("step_size"));
    // Stop after 4 epochs, resume to 9: the same final state.
    let part = dir.path().join("part");
    let opts = RunOptions {
        generations: Some(4),
        ..RunOptions::default()
    };
    run::start(&exp, &part, &opts).unwrap();
    let resumed = run::resume(
        &animat::driver::Registry::builtin(),
        &part,
        &RunOptions {
            generations: Some(9),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert_eq!(resumed.digest, full.digest);
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(part.join("best.json")).unwrap()).unwrap();
    let model: TskModel = serde_json::from_value(best["individual"].clone()).unwrap();
    assert_eq!(model.n_rules(), 16);
}

#[test]
fn bad_experiment_fields_are_refused() {
    use animat::driver::experiment::Experiment;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let text = std::fs::read_to_string(root.join("mackey-glass.toml")).unwrap();
    let parse = |t: &str| {
        Experiment::parse_in(t, "mg.toml", Some(&root))
            .unwrap_err()
            .to_string()
    };
    let e = parse(&text.replace("step_size = 0.01", "step_size = -1"));
    assert!(
        e.contains("mg.toml") && e.contains("tsk.step_size") && e.contains("-1"),
        "{e}"
    );
    let e = parse(&text.replace("mg_check.csv", "nope.csv"));
    assert!(e.contains("data.check") && e.contains("nope.csv"), "{e}");
    let e = parse(&text.replace("mg_test.csv", "nope.csv"));
    assert!(e.contains("data.test") && e.contains("nope.csv"), "{e}");
    let e = parse(&text.replace("\"x_t\"]", "\"x_t0\"]"));
    assert!(e.contains("x_t0") && e.contains("row 1"), "{e}");
    let e = parse(&text.replace("mfs = 2", "mfs = 2\nmfss = 3"));
    assert!(e.contains("mfss"), "{e}");
}

#[test]
fn a_run_draws_its_pictures_and_measures_a_test_set_it_never_chose_on() {
    use animat::driver::experiment::Experiment;
    use animat::driver::run::{self, RunOptions};
    use animat::plot::{column, read_log};
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let text = std::fs::read_to_string(root.join("mackey-glass.toml")).unwrap();
    assert!(text.contains("test = \"../tests/data/tsk/mg_test.csv\""));
    let dir = tempfile::tempdir().unwrap();
    let run = |text: &str, name: &str| {
        let exp = Experiment::parse_in(text, "mg.toml", Some(&root)).unwrap();
        let out = dir.path().join(name);
        let s = run::start(&exp, &out, &RunOptions::default()).unwrap();
        (out, s)
    };
    let (with, s) = run(&text, "with");
    let without_text: String = text
        .lines()
        .filter(|l| !l.starts_with("test ="))
        .map(|l| format!("{l}\n"))
        .collect();
    let (without, t) = run(&without_text, "without");
    // The test data change nothing the run chose or logged.
    assert_eq!(s.best, t.best);
    let (a, b) = (read_log(&with).unwrap(), read_log(&without).unwrap());
    for field in ["train_rmse", "check_rmse", "step_size", "best"] {
        assert_eq!(column(&a, field), column(&b, field), "{field}");
    }
    assert!(a.iter().all(|v| v.get("test_rmse").is_none()));
    // Three pictures, each with its curves drawn (well above an empty frame's size).
    for p in ["mfs.png", "model-check.png", "rmse.png"] {
        let bytes = std::fs::read(with.join(p)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{p}");
        assert!(bytes.len() > 20_000, "{p}: {} bytes", bytes.len());
        assert!(s.pictures.iter().any(|f| f.ends_with(p)), "{p}");
    }
    // fit.csv: the chosen epoch's model on the three sets; the test row is that model measured
    // on the test data.
    let fit = std::fs::read_to_string(with.join("fit.csv")).unwrap();
    let rows: Vec<Vec<&str>> = fit
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(
        rows.iter().map(|r| r[0]).collect::<Vec<_>>(),
        ["train", "check", "test"],
        "{fit}"
    );
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(with.join("best.json")).unwrap()).unwrap();
    let model: TskModel = serde_json::from_value(best["individual"].clone()).unwrap();
    let epoch = best["generation"].as_u64().unwrap() + 1;
    let test = measure(&model, &mackey_glass("mg_test.csv")).unwrap();
    assert_eq!(rows[2][2], epoch.to_string());
    // (best.json's numbers come back through JSON: equal to the last bits.)
    let near = |cell: &str, want: f64| (cell.parse::<f64>().unwrap() - want).abs() < 1e-15;
    assert!(near(rows[2][4], test.rmse[0]), "{fit}");
    assert!(
        near(rows[1][4], s.best),
        "the check row is the score: {fit}"
    );
    // MATLAB's settings, chosen before any error was seen: test RMSE 0.0028.
    assert!(test.rmse[0] > 0.0026 && test.rmse[0] < 0.0029, "{fit}");
    // Without test data there is no test row.
    let fit = std::fs::read_to_string(without.join("fit.csv")).unwrap();
    assert_eq!(fit.lines().count(), 3, "{fit}");
}

fn animat(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_animat"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("animat runs")
}

#[test]
fn identify_prints_rules_and_measures_and_the_saved_model_evaluates() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mg");
    let o = animat(&[
        "identify",
        "tests/data/tsk/mg_train.csv",
        "--inputs",
        "x_t18,x_t12,x_t6,x_t",
        "--outputs",
        "y",
        "--check",
        "tests/data/tsk/mg_check.csv",
        "--test",
        "tests/data/tsk/mg_test.csv",
        "--grid",
        "2",
        "--epochs",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("if ")).count(),
        16,
        "{stdout}"
    );
    let train = stdout
        .lines()
        .find(|l| l.starts_with("train: VAF ["))
        .unwrap();
    let check = stdout
        .lines()
        .find(|l| l.starts_with("check: VAF ["))
        .unwrap();
    let test = stdout
        .lines()
        .find(|l| l.starts_with("test:  VAF ["))
        .unwrap();
    assert!(
        train.contains("RMSE [0.00") && check.contains("RMSE [0.00") && test.contains("RMSE [0.00"),
        "{stdout}"
    );
    for f in ["fit.csv", "mfs.png", "model-check.png", "rmse.png"] {
        assert!(
            stdout.contains(&format!("wrote {}", out.join(f).display())),
            "{stdout}"
        );
    }
    // The saved model on the check CSV (its output column is ignored).
    let fis = out.join("model.fis");
    let e = animat(&[
        "fis",
        "eval",
        fis.to_str().unwrap(),
        "tests/data/tsk/mg_check.csv",
    ]);
    assert!(e.status.success(), "{}", String::from_utf8_lossy(&e.stderr));
    let text = String::from_utf8(e.stdout).unwrap();
    let got: Vec<f64> = text.lines().skip(1).map(|l| l.parse().unwrap()).collect();
    let json = std::fs::read_to_string(out.join("model.json")).unwrap();
    let model: TskModel = serde_json::from_str(&json).unwrap();
    let data = mackey_glass("mg_check.csv");
    let want = model.predict(&data.x);
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-12, "{g} vs {w}");
    }
    assert_eq!(text.lines().next(), Some("y"));
    // A second identify into the same folder is refused (it holds a run).
    let again = animat(&[
        "identify",
        "tests/data/tsk/mg_train.csv",
        "--inputs",
        "x_t18,x_t12,x_t6,x_t",
        "--outputs",
        "y",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!again.status.success());
}

#[test]
fn identify_refuses_bad_data_naming_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "a,b,y\n1,2,3\n4,5,6\n7,oops,9\n1,1,1\n").unwrap();
    let o = animat(&[
        "identify",
        bad.to_str().unwrap(),
        "--inputs",
        "a,b",
        "--outputs",
        "y",
        "--out",
        dir.path().join("run").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.csv")
            && err.contains("row 4")
            && err.contains("`b`")
            && err.contains("oops"),
        "{err}"
    );
    let o = animat(&[
        "identify",
        bad.to_str().unwrap(),
        "--inputs",
        "a,c",
        "--outputs",
        "y",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("`c`"), "{err}");
}

#[test]
fn rank_labels_are_the_seeds_and_distinct() {
    use animat::tsk::rank_labels;
    assert_eq!(
        rank_labels(7),
        names(&["NB", "NM", "NS", "Z", "PS", "PM", "PB"])
    );
    assert_eq!(rank_labels(2), names(&["NB", "PB"]));
    for k in 1..30 {
        let l = rank_labels(k);
        assert_eq!(l.len(), k);
        let mut u = l.clone();
        u.sort();
        u.dedup();
        assert_eq!(u.len(), k, "{l:?}");
        assert!(l[0].starts_with(if k == 1 { "Z" } else { "NB" }), "{l:?}");
    }
    assert_eq!(rank_labels(8)[7], "PB");
}

/// The paper's relations on the kinematic biped, one step ahead (`lag = 1`): the forward ones,
/// (a) foot positions and (c) joint angles to force positions, are identified on check data;
/// the inverse (b) recovers the foot positions' x.
#[test]
fn biped_relations_are_identified_one_step_ahead() {
    use animat::arenas::biped::{biped_csv, biped_data};
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, n: usize, seed: u64| {
        let data = biped_data(n, 0.005, &mut Xoshiro256PlusPlus::seed_from_u64(seed));
        let p = dir.path().join(name);
        std::fs::write(&p, biped_csv(&data)).unwrap();
        p
    };
    let (train, check) = (write("train.csv", 4000, 1), write("check.csv", 1500, 2));
    let joints: Vec<String> = (1..=12).map(|i| format!("theta{i}")).collect();
    let feet = names(&["LF_x", "LF_y", "LF_z", "RF_x", "RF_y", "RF_z"]);
    let forces = names(&["RFP_x", "RFP_y", "LFP_x", "LFP_y"]);
    let params = HybridParams::default();
    let vaf_of = |ins: &[String], outs: &[String]| -> Vec<f64> {
        let tr = Dataset::load(&train, ins, outs, 1).unwrap();
        let ck = Dataset::load(&check, ins, outs, 1).unwrap();
        let model = TskModel::from_clusters(&tr, 0.5, 1.5, MfShape::Gauss).unwrap();
        let mut h = Hybrid::start(model, &tr, &params).unwrap();
        h.epoch(&tr, &params).unwrap();
        measure(&h.model, &ck)
            .unwrap()
            .vaf
            .iter()
            .map(|v| v.unwrap())
            .collect()
    };
    let a = vaf_of(&feet, &forces);
    let b = vaf_of(&forces, &feet);
    let c = vaf_of(&joints, &forces);
    println!("VAF1 (a) = {a:.2?}\nVAF2 (b) = {b:.2?}\nVAF3 (c) = {c:.2?}");
    // Fore-aft force positions follow the feet and joints closely, lateral ones less (they
    // switch with the load between the feet); measured 99.7 78.1 99.6 75.9 and 98.8 74.0 98.8
    // 91.7.
    for v in [&a, &c] {
        assert!(v[0] > 95.0 && v[2] > 95.0, "{v:?}");
        assert!(v[1] > 60.0 && v[3] > 60.0, "{v:?}");
    }
    // The inverse recovers the feet's x well, their y partly, their height (lift) hardly.
    assert!(
        b[0] > 95.0 && b[3] > 95.0 && b[1] > 40.0 && b[4] > 40.0,
        "(b) {b:?}"
    );
}

#[test]
fn identify_stops_at_the_error_goal() {
    let dir = tempfile::tempdir().unwrap();
    let o = animat(&[
        "identify",
        "tests/data/tsk/mg_train.csv",
        "--inputs",
        "x_t18,x_t12,x_t6,x_t",
        "--outputs",
        "y",
        "--check",
        "tests/data/tsk/mg_check.csv",
        "--grid",
        "2",
        "--goal",
        "0.003",
        "--out",
        dir.path().join("g").to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}");
    let line = stdout.lines().find(|l| l.starts_with("rules: 16")).unwrap();
    assert!(line.contains("error goal reached"), "{line}");
    let epochs: u64 = line
        .split(" of ")
        .nth(1)
        .unwrap()
        .split(';')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(epochs < 10, "{line}");
    let check = stdout.lines().find(|l| l.starts_with("check:")).unwrap();
    let rmse: f64 = check
        .split("RMSE [")
        .nth(1)
        .unwrap()
        .trim_end_matches(']')
        .parse()
        .unwrap();
    assert!(rmse <= 0.003, "{check}");
}
