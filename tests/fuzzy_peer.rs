//! The fuzzy engine against fuzzylite's own outputs for the baselines' controller, and the file formats.

mod common;

use animat::fuzzy::{Defuzzifier, FUZZYLITE_TOLERANCE, FuzzySystem, Grid, Mf};
use common::*;

fn peer_fll() -> FuzzySystem {
    FuzzySystem::load(&peer_data().join("fuzzy_controller.fll")).expect("the baselines' FLL loads")
}

fn max_diff(sys: &FuzzySystem, inputs: &[[f64; 5]], expected: &[f64]) -> f64 {
    let mut e = sys.engine().unwrap();
    inputs
        .iter()
        .zip(expected)
        .map(|(x, y)| (e.eval1(x).unwrap() - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn agrees_with_fuzzylite_to_1e12_in_compatibility_mode() {
    let sys = peer_fll();
    assert_eq!(
        sys.tolerance, FUZZYLITE_TOLERANCE,
        "FLL is read with fuzzylite's tolerance"
    );
    assert_eq!(sys.rules.len(), 50);
    let d = max_diff(&sys, &peer_inputs(1000), &peer_expected());
    assert!(d < 1e-12, "max |animat - fuzzylite| = {d:e}");
}

#[test]
fn plain_comparisons_differ_from_fuzzylite_only_by_its_tolerance() {
    let mut sys = peer_fll();
    sys.tolerance = 0.0;
    let d = max_diff(&sys, &peer_inputs(1000), &peer_expected());
    // The baselines' README: with plain IEEE comparisons the largest difference is about 1.7e-7.
    assert!(d > 1e-12 && d < 1e-6, "max diff {d:e}");
}

#[test]
fn exact_centroid_is_close_to_a_fine_numeric_one() {
    let mut sys = peer_fll();
    sys.tolerance = 0.0;
    let inputs = peer_inputs(200);
    let mut exact = sys.clone();
    exact.defuzzifier = Defuzzifier::ExactCentroid;
    sys.defuzzifier = Defuzzifier::Centroid {
        resolution: 200_000,
        grid: Grid::Midpoint,
    };
    let (mut a, mut b) = (exact.engine().unwrap(), sys.engine().unwrap());
    for x in &inputs {
        let (ya, yb) = (a.eval1(x).unwrap(), b.eval1(x).unwrap());
        assert!((ya - yb).abs() < 1e-6, "{x:?}: exact {ya}, numeric {yb}");
    }
}

#[test]
fn fis_import_matches_fll_on_the_same_grid() {
    let fis = FuzzySystem::load(&peer_data().join("fuzzy_controller.fis"))
        .expect("the baselines' .fis loads");
    // MATLAB's defaults: 101 points including both ends, plain comparisons.
    assert_eq!(
        fis.defuzzifier,
        Defuzzifier::Centroid {
            resolution: 101,
            grid: Grid::Endpoints
        }
    );
    assert_eq!(fis.tolerance, 0.0);
    let mut fll = peer_fll();
    fll.tolerance = 0.0;
    fll.defuzzifier = fis.defuzzifier;
    fll.outputs[0].default = fis.outputs[0].default;
    assert_eq!(fis.rules, fll.rules);
    assert_eq!(fis.inputs, fll.inputs);
    let (mut a, mut b) = (fis.engine().unwrap(), fll.engine().unwrap());
    for x in peer_inputs(300) {
        assert_eq!(
            a.eval1(&x).unwrap().to_bits(),
            b.eval1(&x).unwrap().to_bits()
        );
    }
}

fn same_outputs(a: &FuzzySystem, b: &FuzzySystem, inputs: &[[f64; 5]]) {
    let (mut ea, mut eb) = (a.engine().unwrap(), b.engine().unwrap());
    for x in inputs {
        assert_eq!(
            ea.eval1(x).unwrap().to_bits(),
            eb.eval1(x).unwrap().to_bits(),
            "at {x:?}"
        );
    }
}

#[test]
fn round_trips_keep_every_output() {
    let inputs = peer_inputs(500);
    let fis = FuzzySystem::load(&peer_data().join("fuzzy_controller.fis")).unwrap();
    let again = FuzzySystem::from_fis(&fis.to_fis(), "round.fis").unwrap();
    assert_eq!(fis, again);
    same_outputs(&fis, &again, &inputs);

    let fll = peer_fll();
    let again = FuzzySystem::from_fll(&fll.to_fll(), "round.fll").unwrap();
    assert_eq!(fll, again);
    same_outputs(&fll, &again, &inputs);

    // A system with settings FLL cannot say keeps them through its comments.
    let mut odd = fll.clone();
    odd.tolerance = 0.0;
    odd.defuzzifier = Defuzzifier::Centroid {
        resolution: 77,
        grid: Grid::Endpoints,
    };
    odd.min_firing = 0.01;
    let again = FuzzySystem::from_fll(&odd.to_fll(), "odd.fll").unwrap();
    assert_eq!(odd, again);
}

/// Lines with every number replaced by its value, so `2.500` and `2.5` compare equal.
fn normalise(text: &str) -> Vec<String> {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#') && !l.starts_with("//"))
        .map(|l| {
            l.split(|c: char| c.is_whitespace() || "[](),;".contains(c))
                .filter(|t| !t.is_empty())
                .map(|t| match t.parse::<f64>() {
                    Ok(x) if x.is_nan() => "nan".to_string(),
                    Ok(x) => format!("{x}"),
                    Err(_) => t.to_string(),
                })
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect()
}

#[test]
fn exports_match_fuzzylites_own_exports_up_to_number_format() {
    let sys = peer_fll();
    let peer = |f: &str| std::fs::read_to_string(peer_data().join(f)).unwrap();
    // The only differences allowed: animat never writes a NaN default, and writes its own
    // .fis version and name of the default.
    let fix = |lines: Vec<String>| -> Vec<String> {
        lines
            .into_iter()
            .map(|l| {
                l.replace("default: 0", "default: nan")
                    .replace("DEFAULT := 0", "DEFAULT := nan")
                    .replace("Version=2.0", "Version=6.0")
            })
            .collect()
    };
    for (ours, theirs) in [
        (sys.to_fll(), "fuzzy_controller.fll"),
        (sys.to_fcl(), "fuzzy_controller.fcl"),
        (sys.to_fis(), "fuzzy_controller.fis"),
    ] {
        let (a, b) = (fix(normalise(&ours)), normalise(&peer(theirs)));
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert_eq!(x, y, "{theirs}: line {i} differs");
        }
        assert_eq!(a.len(), b.len(), "{theirs}: line counts differ");
    }
}

#[test]
fn no_rule_fires_gives_the_default() {
    let mut sys = peer_fll();
    sys.outputs[0].default = 0.25;
    // Keep only rules that need in2 = high; at in2 = 0 none of them fires.
    sys.rules.retain(|r| r.antecedent[1] == Some(2));
    assert!(!sys.rules.is_empty());
    let mut e = sys.engine().unwrap();
    let y = e.eval1(&[1.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
    assert_eq!(e.fired(), 0);
    assert_eq!(y, 0.25);
    // A minimum firing strength above every rule's strength gives the default too: the file's
    // `default: nan` (NaN, as fuzzylite), or a number.
    let mut sys = peer_fll();
    sys.min_firing = 1.1;
    assert!(sys.outputs[0].default.is_nan());
    assert!(sys.engine().unwrap().eval1(&[1.0; 5]).unwrap().is_nan());
    sys.outputs[0].default = 0.25;
    assert_eq!(sys.engine().unwrap().eval1(&[1.0; 5]).unwrap(), 0.25);
    // NaN inputs are refused, not propagated.
    let err = peer_fll()
        .engine()
        .unwrap()
        .eval1(&[f64::NAN, 1.0, 1.0, 1.0, 1.0])
        .unwrap_err();
    assert!(err.to_string().contains("in1"), "{err}");
}

#[test]
fn membership_functions() {
    let t = Mf::Triangle {
        a: 0.0,
        b: 1.0,
        c: 3.0,
    };
    assert_eq!(t.membership(0.5, 0.0), 0.5);
    assert_eq!(t.membership(2.0, 0.0), 0.5);
    assert_eq!(t.membership(3.5, 0.0), 0.0);
    let shoulder = Mf::Triangle {
        a: 0.0,
        b: 0.0,
        c: 2.0,
    };
    assert_eq!(shoulder.membership(0.0, 0.0), 1.0);
    let tz = Mf::Trapezoid {
        a: 0.0,
        b: 1.0,
        c: 2.0,
        d: 4.0,
    };
    assert_eq!(tz.membership(1.5, 0.0), 1.0);
    assert_eq!(tz.membership(3.0, 0.0), 0.5);
    let g = Mf::Gaussian {
        mean: 1.0,
        sigma: 2.0,
    };
    assert!((g.membership(3.0, 0.0) - (-0.5f64).exp()).abs() < 1e-15);
    let b = Mf::Bell {
        a: 2.0,
        b: 1.0,
        c: 0.0,
    };
    assert_eq!(b.membership(2.0, 0.0), 0.5);
    // fuzzylite's tolerance: within 1e-6 of the peak counts as the peak.
    assert_eq!(t.membership(1.0 + 5e-7, 1e-6), 1.0);
    assert!(t.membership(1.0 + 5e-7, 0.0) < 1.0);
}

#[test]
fn bad_files_name_file_line_and_value() {
    let bad = "Engine: e\nInputVariable: x\n  range: 0 one\n";
    let e = FuzzySystem::from_fll(bad, "bad.fll")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.fll:3") && e.contains("one"), "{e}");
    let fis = std::fs::read_to_string(peer_data().join("fuzzy_controller.fis")).unwrap();
    let broken = fis.replace("MF2='mid':'trimf'", "MF2='mid':'wavymf'");
    let e = FuzzySystem::from_fis(&broken, "bad.fis")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.fis:") && e.contains("wavymf"), "{e}");
    let rule = fis.replace(
        "1.000 0.000 1.000 3.000 2.000 , 8.000",
        "1.000 0.000 1.000 3.000 2.000 , 18.000",
    );
    let e = FuzzySystem::from_fis(&rule, "bad.fis")
        .unwrap_err()
        .to_string();
    assert!(e.contains("18"), "{e}");
}
