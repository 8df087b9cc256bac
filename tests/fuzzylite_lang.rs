//! fuzzylite 6's language, one controller per term type, norm, activation method, hedge and
//! variable option (`tests/data/fuzzylite/lang/`, written by `make_controllers.py` there),
//! against fuzzylite 6.0's own outputs on grids (`*.csv`, computed by `fl_grid.cpp` there with
//! the C++ library; see the folder's README). Every output agrees to 1e-12, NaN where fuzzylite
//! gives NaN. Rows are evaluated in order by one engine, as fuzzylite evaluated them.

use std::path::{Path, PathBuf};

use animat::fuzzy::{FuzzySystem, Hedge};

fn lang() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzzylite/lang")
}

fn load(name: &str) -> FuzzySystem {
    let path = lang().join(format!("{name}.fll"));
    let text = std::fs::read_to_string(&path).unwrap();
    FuzzySystem::from_fll(&text, &path.display().to_string()).unwrap()
}

fn csv(name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(lang().join(format!("{name}.csv"))).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|t| {
                    if t == "nan" {
                        f64::NAN
                    } else {
                        t.parse().unwrap()
                    }
                })
                .collect()
        })
        .collect();
    (header, rows)
}

/// The largest difference between animat and fuzzylite on `name`'s grid (infinite where one is
/// NaN and the other not), and where.
fn worst(sys: &FuzzySystem, name: &str) -> (f64, String) {
    let (header, rows) = csv(name);
    let (n_in, n_out) = (sys.inputs.len(), sys.outputs.len());
    assert_eq!(header.len(), n_in + n_out, "{name}");
    let mut e = sys.engine().unwrap();
    let mut y = vec![0.0; n_out];
    let (mut worst, mut at) = (0.0f64, String::new());
    for (k, row) in rows.iter().enumerate() {
        e.eval(&row[..n_in], &mut y).unwrap();
        for o in 0..n_out {
            let (a, b) = (y[o], row[n_in + o]);
            let d = match (a.is_nan(), b.is_nan()) {
                (true, true) => 0.0,
                (false, false) => (a - b).abs(),
                _ => f64::INFINITY,
            };
            if d > worst {
                worst = d;
                at = format!(
                    "row {} {:?}: {} animat {a}, fuzzylite {b}",
                    k + 1,
                    &row[..n_in],
                    header[n_in + o]
                );
            }
        }
    }
    (worst, at)
}

fn names() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(lang())
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "fll").then(|| p.file_stem().unwrap().to_string_lossy().into())
        })
        .collect();
    v.sort();
    v
}

#[test]
fn every_controller_agrees_with_fuzzylite_to_1e12() {
    let names = names();
    assert!(names.len() >= 60, "{}", names.len());
    let mut bad = Vec::new();
    for name in &names {
        let sys = load(name);
        let (w, at) = worst(&sys, name);
        if w > 1e-12 {
            bad.push(format!("{name}: {w:e} at {at}"));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn every_controller_survives_fll_unchanged() {
    for name in names() {
        let sys = load(&name);
        let back = FuzzySystem::from_fll(&sys.to_fll(), "back.fll").unwrap();
        assert_eq!(back, sys, "{name}");
        // And still agrees (the same system, evaluated from its own FLL).
        let (w, at) = worst(&back, &name);
        assert!(w <= 1e-12, "{name}: {w:e} at {at}");
    }
}

#[test]
fn each_part_of_the_language_has_its_controller() {
    let names = names();
    let has = |n: &str| names.iter().any(|x| x == n);
    for t in [
        "Triangle",
        "Trapezoid",
        "Rectangle",
        "Gaussian",
        "GaussianProduct",
        "Bell",
        "Cosine",
        "Concave",
        "Ramp",
        "Sigmoid",
        "SigmoidDifference",
        "SigmoidProduct",
        "SShape",
        "ZShape",
        "PiShape",
        "Spike",
        "Binary",
        "Discrete",
        "Constant_Linear_Function",
    ] {
        assert!(has(&format!("term_{t}")), "{t}");
    }
    for t in animat::fuzzy::TNorm::ALL {
        assert!(has(&format!("tnorm_{}", t.fuzzylite_name())), "{t:?}");
    }
    for s in animat::fuzzy::SNorm::ALL {
        assert!(has(&format!("snorm_{}", s.fuzzylite_name())), "{s:?}");
    }
    for h in Hedge::ALL {
        assert!(has(&format!("hedge_{}", h.name())), "{h:?}");
    }
    for a in [
        "General",
        "First",
        "Last",
        "Highest",
        "Lowest",
        "Proportional",
        "Threshold_lt",
        "Threshold_le",
        "Threshold_eq",
        "Threshold_ne",
        "Threshold_ge",
        "Threshold_gt",
    ] {
        assert!(has(&format!("activation_{a}")), "{a}");
    }
    for o in ["default", "lock_previous", "lock_range", "enabled"] {
        assert!(has(&format!("option_{o}")), "{o}");
    }
}

#[test]
fn default_nan_gives_nan_where_no_rule_fires() {
    let sys = load("option_default");
    let mut e = sys.engine().unwrap();
    let mut y = [0.0; 3];
    // x = 0.5 lies between the two terms: no rule fires.
    e.eval(&[0.5], &mut y).unwrap();
    assert_eq!(e.fired(), 0);
    assert!(y[0].is_nan() && y[1].is_nan(), "{y:?}");
    assert_eq!(y[2], 0.25, "the output with `default: 0.25`");
    e.eval(&[0.25], &mut y).unwrap();
    assert!(y.iter().all(|v| v.is_finite()), "{y:?}");
}

#[test]
fn lock_previous_keeps_the_previous_output_across_evaluations() {
    let sys = load("option_lock_previous");
    let mut e = sys.engine().unwrap();
    let mut y = [0.0; 3];
    // Before any rule fired there is no previous value: the default (NaN).
    e.eval(&[0.5], &mut y).unwrap();
    assert!(y[0].is_nan() && y[1].is_nan());
    e.eval(&[0.25], &mut y).unwrap();
    let at_left = y;
    assert!(at_left.iter().all(|v| v.is_finite()));
    // No rule fires: the locked outputs keep their values, the other takes its default.
    e.eval(&[0.5], &mut y).unwrap();
    assert_eq!(e.fired(), 0);
    assert_eq!((y[0], y[1]), (at_left[0], at_left[1]));
    assert_eq!(y[2], 0.25);
    // A reset forgets them.
    e.reset();
    e.eval(&[0.5], &mut y).unwrap();
    assert!(y[0].is_nan() && y[1].is_nan());
}

#[test]
fn lock_range_clamps_inputs_and_outputs() {
    let sys = load("option_lock_range");
    let mut e = sys.engine().unwrap();
    let mut y = [0.0; 2];
    // The input is clamped to [0, 1]: 1.5 evaluates as 1, -3 as 0.
    let mut at_one = [0.0; 2];
    e.eval(&[1.5], &mut y).unwrap();
    e.eval(&[1.0], &mut at_one).unwrap();
    assert_eq!(y, at_one);
    // Outputs are clamped to their ranges ([0.3, 0.7] and [-0.5, 2]).
    assert!(y.iter().all(|v| v.is_finite()), "{y:?}");
    // Outputs are clamped to their ranges ([-0.5, 2] for the weighted one; the centroid
    // samples its range [0.3, 0.7], so it lies inside anyway).
    e.eval(&[-3.0], &mut y).unwrap();
    assert!((0.3..=0.7).contains(&y[0]), "{y:?}");
    assert_eq!(y[1], -0.5, "the constant -1 is clamped to -0.5");
    e.eval(&[1.0], &mut y).unwrap();
    assert!((0.3..=0.7).contains(&y[0]), "{y:?}");
    assert_eq!(y[1], 2.0, "3 x + 0.5 = 3.5, clamped to 2");
}

#[test]
fn two_terms_of_one_name_take_the_first_with_a_warning() {
    let path = lang().join("duplicate_terms.fll");
    let text = std::fs::read_to_string(&path).unwrap();
    let (sys, warnings) = FuzzySystem::from_fll_with_warnings(&text, "dup.fll").unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].starts_with("dup.fll:") && warnings[0].contains("`same`"),
        "{}",
        warnings[0]
    );
    assert_eq!(sys.rules[0].consequent[0], Some(0));
}

#[test]
fn what_fuzzylite_cannot_read_is_refused_naming_the_line() {
    let good = std::fs::read_to_string(lang().join("expressions.fll")).unwrap();
    for (from, to, says) in [
        // A hedge applies to a term, not to parentheses (fuzzylite does not load the rule).
        ("b is not low and", "not (b is low) and", "not"),
        (
            "(a is low or b is low)",
            "(a is low or b is low",
            "parentheses",
        ),
        ("a is very mid", "a is very", "term"),
        ("then y is small", "then y is tiny", "tiny"),
        ("then y is small", "then y small", "is"),
        ("h Function", "h Function", ""),
    ] {
        if says.is_empty() {
            continue;
        }
        let bad = good.replacen(from, to, 1);
        assert_ne!(bad, good, "{from}");
        let m = FuzzySystem::from_fll(&bad, "bad.fll")
            .expect_err(to)
            .to_string();
        assert!(m.starts_with("bad.fll:") && m.contains(says), "{to}: {m}");
        let line = bad.lines().position(|l| l.contains(to.trim())).unwrap() + 1;
        assert!(m.starts_with(&format!("bad.fll:{line}:")), "{to}: {m}");
    }
    // A function with what fuzzylite's functions do not have.
    let f = std::fs::read_to_string(lang().join("term_Constant_Linear_Function.fll")).unwrap();
    for (from, to, says) in [
        ("sin(c)", "sinus(c)", "sinus"),
        ("sin(c)", "sin(c", "parentheses"),
        ("~0.25", "-0.25", "operand"),
        ("x * a", "x * d", "`d`"),
    ] {
        let bad = f.replacen(from, to, 1);
        assert_ne!(bad, f, "{from}");
        let m = FuzzySystem::from_fll(&bad, "f.fll")
            .expect_err(to)
            .to_string();
        assert!(m.contains(says), "{to}: {m}");
    }
}

#[test]
fn fis_eval_keeps_the_previous_output_across_rows_and_warns_of_duplicate_terms() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("x.csv");
    std::fs::write(&csv, "x\n0.5\n0.25\n0.5\n0.75\n0.5\n").unwrap();
    let run = |fll: &str, csv: &Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_animat"))
            .args(["fis", "eval"])
            .arg(lang().join(fll))
            .arg(csv)
            .output()
            .unwrap()
    };
    let out = run("option_lock_previous.fll", &csv);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|t| t.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 5);
    assert!(rows[0][0].is_nan(), "no previous value yet: the default");
    assert_eq!(
        rows[2][0], rows[1][0],
        "x = 0.5 fires nothing: y keeps x = 0.25's"
    );
    assert_eq!(rows[4][1], rows[3][1], "w keeps x = 0.75's");
    assert_eq!(rows[4][2], 0.25, "n is not locked: its default");
    // The reader's warning reaches the user.
    let ab = dir.path().join("ab.csv");
    std::fs::write(&ab, "a,b\n0.1,0.2\n").unwrap();
    let out = run("duplicate_terms.fll", &ab);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning:") && err.contains("`same`"), "{err}");
}

#[test]
fn fis_carries_matlabs_membership_functions_and_refuses_the_others() {
    let fll = "Engine: m
InputVariable: x
  range: 0 1
  term: s SShape 0.1 0.6
  term: z ZShape 0.3 0.9
  term: p PiShape 0.1 0.3 0.5 0.8
  term: g GaussianProduct 0.3 0.1 0.6 0.2
  term: sg Sigmoid 0.5 12
  term: d SigmoidDifference 0.2 20 20 0.6
  term: pr SigmoidProduct 0.2 20 -20 0.6
OutputVariable: y
  range: 0 1
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: nan
  term: lo Triangle 0 0.2 0.5
  term: hi Triangle 0.5 0.8 1
RuleBlock: r
  conjunction: Minimum
  implication: Minimum
  rule: if x is s then y is hi
  rule: if x is z then y is lo
  rule: if x is p then y is hi
  rule: if x is g then y is lo
  rule: if x is sg then y is hi
  rule: if x is d then y is lo
  rule: if x is pr then y is hi
";
    let sys = FuzzySystem::from_fll(fll, "m.fll").unwrap();
    let fis = sys.try_to_fis().unwrap();
    for name in [
        "smf", "zmf", "pimf", "gauss2mf", "sigmf", "dsigmf", "psigmf",
    ] {
        assert!(fis.contains(&format!("'{name}'")), "{name}: {fis}");
    }
    let back = FuzzySystem::from_fis(&fis, "m.fis").unwrap();
    assert_eq!(back.inputs, sys.inputs);
    // What MATLAB has no function for is refused, naming the term.
    for (from, to, says) in [
        ("s SShape 0.1 0.6", "s Ramp 0.1 0.6", "`x.s` is a Ramp"),
        ("s SShape 0.1 0.6", "s SShape 0.1 0.6 0.5", "with a height"),
        ("x is s then", "x is very s then", "language"),
    ] {
        let other = FuzzySystem::from_fll(&fll.replacen(from, to, 1), "o.fll").unwrap();
        let m = other.try_to_fis().unwrap_err().to_string();
        assert!(m.contains(says), "{to}: {m}");
    }
}
