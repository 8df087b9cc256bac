//! The fuzzy engine's formats and defuzzifiers: per-output and per-block settings, bisector and
//! maxima against fuzzylite's own outputs (tests/data/fuzzylite/), the exact centroid's limits,
//! and `.fis` writes that refuse what MATLAB would read back differently.

mod common;

use animat::fuzzy::{
    Connective, Defuzzifier, FuzzyError, FuzzySystem, Grid, Kind, Mf, Output, OutputMethod, Rule,
    RuleBlock, SNorm, TNorm, Term, Variable,
};
use common::*;

fn data(name: &str) -> std::path::PathBuf {
    root().join("tests/data/fuzzylite").join(name)
}

/// A reference CSV written by eval_fll.cpp: header, then inputs and outputs per row.
fn reference(name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(data(name)).expect("reference CSV");
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|x| match x {
                    "nan" | "-nan" => f64::NAN,
                    x => x.parse().expect("number"),
                })
                .collect()
        })
        .collect();
    (header, rows)
}

fn load(name: &str) -> FuzzySystem {
    FuzzySystem::load(&data(name)).expect("reference FLL loads")
}

/// Evaluates `sys` on the reference rows; returns the largest difference per output.
fn max_diff_per_output(sys: &FuzzySystem, csv: &str) -> Vec<f64> {
    let (header, rows) = reference(csv);
    let (ni, no) = (sys.inputs.len(), sys.outputs.len());
    assert_eq!(header.len(), ni + no);
    for (o, out) in sys.outputs.iter().enumerate() {
        assert_eq!(header[ni + o], out.var.name);
    }
    assert!(rows.len() >= 600, "{csv}: {} rows", rows.len());
    let mut engine = sys.engine().unwrap();
    let mut y = vec![0.0; no];
    let mut worst = vec![0.0f64; no];
    for row in &rows {
        engine.eval(&row[..ni], &mut y).unwrap();
        for o in 0..no {
            let want = row[ni + o];
            assert!(want.is_finite(), "{csv}: fuzzylite gave {want} at {row:?}");
            worst[o] = worst[o].max((y[o] - want).abs());
        }
    }
    worst
}

#[test]
fn two_outputs_and_two_blocks_that_differ_agree_with_fuzzylite_to_1e9() {
    let sys = load("two_blocks_mamdani.fll");
    // Each output keeps its own aggregation and defuzzifier, the second block its operators.
    let methods: Vec<OutputMethod> = (0..5).map(|o| sys.output_method(o)).collect();
    let mid = |resolution| (resolution, Grid::Midpoint);
    assert_eq!(methods[0].aggregation, SNorm::Maximum);
    assert_eq!(methods[0].defuzzifier.sampling(), Some(mid(100)));
    assert_eq!(methods[1].aggregation, SNorm::ProbabilisticSum);
    assert!(matches!(
        methods[1].defuzzifier,
        Defuzzifier::Bisector {
            resolution: 200,
            ..
        }
    ));
    assert_eq!(methods[3].aggregation, SNorm::BoundedSum);
    assert_eq!(methods[4].aggregation, SNorm::Sum);
    assert_eq!(
        (sys.and, sys.or, sys.implication),
        (TNorm::Minimum, SNorm::Maximum, TNorm::Minimum)
    );
    assert_eq!(
        sys.blocks,
        vec![RuleBlock {
            name: "second".into(),
            start: 4,
            and: TNorm::Product,
            or: SNorm::ProbabilisticSum,
            implication: TNorm::Product,
        }]
    );
    let worst = max_diff_per_output(&sys, "two_blocks_mamdani.csv");
    eprintln!("DIFF mamdani {worst:?}");
    for (o, d) in worst.iter().enumerate() {
        assert!(
            *d < 1e-9,
            "output `{}`: max |animat - fuzzylite| = {d:e}",
            sys.outputs[o].var.name
        );
    }
}

#[test]
fn merging_the_settings_into_one_would_disagree_with_fuzzylite() {
    // The reference is sensitive to the settings: evaluated with the first block's operators for
    // every rule (the old, merged behaviour), it no longer agrees.
    let mut merged = load("two_blocks_mamdani.fll");
    for b in &mut merged.blocks {
        (b.and, b.or, b.implication) = (merged.and, merged.or, merged.implication);
    }
    let worst = max_diff_per_output(&merged, "two_blocks_mamdani.csv");
    assert!(worst.iter().all(|d| *d > 1e-6), "{worst:?}");
    // And with every output aggregated as the last one (unbounded sum).
    let mut merged = load("two_blocks_mamdani.fll");
    let last = merged.output_method(4);
    merged.output_methods = (0..5)
        .map(|o| {
            Some(OutputMethod {
                aggregation: last.aggregation,
                ..merged.output_method(o)
            })
        })
        .collect();
    let worst = max_diff_per_output(&merged, "two_blocks_mamdani.csv");
    assert!(worst[0] > 1e-6 && worst[1] > 1e-6, "{worst:?}");
}

#[test]
fn tsk_outputs_and_blocks_that_differ_agree_with_fuzzylite_to_1e9() {
    let sys = load("two_blocks_tsk.fll");
    assert_eq!(sys.kind, Kind::Tsk);
    assert_eq!(
        sys.output_method(0).defuzzifier,
        Defuzzifier::WeightedAverage
    );
    assert_eq!(sys.output_method(1).defuzzifier, Defuzzifier::WeightedSum);
    assert_eq!(sys.blocks.len(), 1);
    let worst = max_diff_per_output(&sys, "two_blocks_tsk.csv");
    eprintln!("DIFF tsk {worst:?}");
    assert!(worst.iter().all(|d| *d < 1e-9), "{worst:?}");
}

#[test]
fn per_output_and_per_block_settings_survive_fll_and_fcl() {
    for name in ["two_blocks_mamdani.fll", "two_blocks_tsk.fll"] {
        let sys = load(name);
        let text = sys.to_fll();
        let again = FuzzySystem::from_fll(&text, "again.fll").unwrap();
        assert_eq!(again, sys, "{name}");
        assert_eq!(again.to_fll(), text, "{name}: writing is stable");
        assert!(text.contains("RuleBlock: second"), "{name}");
        let fcl = sys.to_fcl();
        assert!(
            fcl.contains("RULEBLOCK second\n  AND : PROD;\n  OR : ASUM;"),
            "{fcl}"
        );
        assert_eq!(
            fcl.matches("  RULE 1 :").count(),
            2,
            "rules numbered per block"
        );
    }
    let fcl = load("two_blocks_mamdani.fll").to_fcl();
    // The method and accumulation names fuzzylite's FCL exporter writes.
    for (method, accu) in [
        ("COG", "MAX"),
        ("COA", "ASUM"),
        ("MM", "MAX"),
        ("LM", "BSUM"),
        ("RM", "UnboundedSum"),
    ] {
        let want = format!("  METHOD : {method};\n  ACCU : {accu};\n");
        assert!(fcl.contains(&want), "missing {want:?}");
    }
}

#[test]
fn grid_and_exact_notes_are_kept_per_output() {
    let mut sys = load("two_blocks_mamdani.fll");
    sys.output_methods = vec![
        None,
        Some(OutputMethod {
            aggregation: SNorm::Maximum,
            defuzzifier: Defuzzifier::Bisector {
                resolution: 51,
                grid: Grid::Endpoints,
            },
        }),
        None,
        None,
        None,
    ];
    sys.defuzzifier = Defuzzifier::ExactCentroid;
    // The exact centroid would refuse the Gaussian of `bis`, but `bis` has its own method; the
    // other outputs share the system's.
    sys.outputs[2].var.terms.truncate(2);
    for o in [2, 3, 4] {
        sys.outputs[o].var.terms = sys.outputs[0].var.terms.clone();
        sys.output_methods[o] = Some(OutputMethod {
            aggregation: SNorm::Maximum,
            defuzzifier: Defuzzifier::Centroid {
                resolution: 100,
                grid: Grid::Midpoint,
            },
        });
    }
    sys.rules
        .retain(|r| r.consequent[2..].iter().all(Option::is_none));
    sys.blocks.clear();
    sys.check().unwrap();
    let text = sys.to_fll();
    let again = FuzzySystem::from_fll(&text, "notes.fll").unwrap();
    // Outputs equal to the first's are stored without an own method after reading.
    for o in 0..5 {
        assert_eq!(again.output_method(o), sys.output_method(o), "output {o}");
    }
    assert_eq!(again.to_fll(), text);
}

fn one_input(terms: Vec<Mf>, range: (f64, f64), defuzzifier: Defuzzifier) -> FuzzySystem {
    let mut sys = FuzzySystem::mamdani("one");
    sys.inputs = vec![Variable {
        name: "x".into(),
        range: (0.0, 1.0),
        terms: vec![Term {
            name: "all".into(),
            mf: Mf::Trapezoid {
                a: -1.0,
                b: 0.0,
                c: 1.0,
                d: 2.0,
            },
        }],
    }];
    let n = terms.len();
    sys.outputs = vec![Output {
        var: Variable {
            name: "y".into(),
            range,
            terms: terms
                .into_iter()
                .enumerate()
                .map(|(k, mf)| Term {
                    name: format!("t{k}"),
                    mf,
                })
                .collect(),
        },
        default: 0.5 * (range.0 + range.1),
    }];
    sys.rules = (0..n)
        .map(|k| Rule {
            antecedent: vec![Some(0)],
            consequent: vec![Some(k)],
            weight: 1.0,
            connective: Connective::And,
        })
        .collect();
    sys.defuzzifier = defuzzifier;
    sys
}

#[test]
fn maxima_and_bisector_follow_matlab_on_the_endpoint_grid() {
    // Samples -1, -0.5, 0, 0.5, 1: the aggregate is 1, 1, 0.25, 0, 0.
    let plateau = Mf::Trapezoid {
        a: -1.5,
        b: -1.0,
        c: -0.3,
        d: 0.1,
    };
    let eval = |d: fn(usize, Grid) -> Defuzzifier, grid| {
        let sys = one_input(vec![plateau.clone()], (-1.0, 1.0), d(5, grid));
        sys.engine().unwrap().eval1(&[0.5]).unwrap()
    };
    let mom = |resolution, grid| Defuzzifier::MeanOfMaximum { resolution, grid };
    let som = |resolution, grid| Defuzzifier::SmallestOfMaximum { resolution, grid };
    let lom = |resolution, grid| Defuzzifier::LargestOfMaximum { resolution, grid };
    let bis = |resolution, grid| Defuzzifier::Bisector { resolution, grid };
    assert_eq!(eval(mom, Grid::Endpoints), -0.75);
    // MATLAB's som / lom pick the maximiser of smallest / largest magnitude.
    assert_eq!(eval(som, Grid::Endpoints), -0.5);
    assert_eq!(eval(lom, Grid::Endpoints), -1.0);
    // MATLAB's bisector: the first sample where the running sum (1, 2, ...) reaches half the
    // total (2.25 / 2).
    assert_eq!(eval(bis, Grid::Endpoints), -0.5);
    // Midpoints -0.8, -0.4, 0, 0.4, 0.8: the aggregate is 1, 1, 0.25, 0, 0; fuzzylite's smallest
    // and largest are by position.
    assert!((eval(som, Grid::Midpoint) - -0.8).abs() < 1e-15);
    assert!((eval(lom, Grid::Midpoint) - -0.4).abs() < 1e-15);
    assert!((eval(mom, Grid::Midpoint) - -0.6).abs() < 1e-15);
}

#[test]
fn an_aggregate_of_zero_gives_the_default() {
    // The only term lies outside the output range: the rule fires, the aggregate is 0.
    let outside = Mf::Triangle {
        a: 5.0,
        b: 6.0,
        c: 7.0,
    };
    for d in [
        Defuzzifier::Bisector {
            resolution: 10,
            grid: Grid::Midpoint,
        },
        Defuzzifier::MeanOfMaximum {
            resolution: 10,
            grid: Grid::Midpoint,
        },
        Defuzzifier::SmallestOfMaximum {
            resolution: 10,
            grid: Grid::Endpoints,
        },
        Defuzzifier::LargestOfMaximum {
            resolution: 10,
            grid: Grid::Midpoint,
        },
    ] {
        let mut sys = one_input(vec![outside.clone()], (-1.0, 1.0), d);
        sys.outputs[0].default = 0.125;
        assert_eq!(sys.engine().unwrap().eval1(&[0.5]).unwrap(), 0.125, "{d:?}");
    }
}

#[test]
fn the_exact_centroid_refuses_curved_and_singleton_terms() {
    let triangle = Mf::Triangle {
        a: -1.0,
        b: 0.0,
        c: 1.0,
    };
    let ok = one_input(
        vec![triangle.clone()],
        (-1.0, 1.0),
        Defuzzifier::ExactCentroid,
    );
    assert!(ok.engine().unwrap().eval1(&[0.5]).unwrap().abs() < 1e-12);
    for (mf, kind) in [
        (
            Mf::Gaussian {
                mean: 0.3,
                sigma: 0.2,
            },
            "Gaussian",
        ),
        (
            Mf::Bell {
                a: 0.2,
                b: 2.0,
                c: 0.3,
            },
            "Bell",
        ),
        (Mf::Singleton { x: 0.3 }, "Singleton"),
    ] {
        let sys = one_input(
            vec![triangle.clone(), mf],
            (-1.0, 1.0),
            Defuzzifier::ExactCentroid,
        );
        let e = sys.check().expect_err("refused");
        let m = e.to_string();
        assert!(
            m.contains("`t1`") && m.contains(kind) && m.contains("output `y`"),
            "{m}"
        );
        assert!(sys.engine().is_err());
        // Read from a file, the refusal names the file.
        let e = FuzzySystem::from_fll(&sys.to_fll(), "curved.fll").expect_err("refused");
        assert!(e.to_string().starts_with("curved.fll:"), "{e}");
    }
    // A non-piecewise-linear aggregation is refused too.
    let mut sys = ok.clone();
    sys.aggregation = SNorm::ProbabilisticSum;
    let m = sys.check().expect_err("refused").to_string();
    assert!(m.contains("ProbabilisticSum"), "{m}");
}

fn fis_refusal(sys: &FuzzySystem) -> String {
    let e = sys.try_to_fis().expect_err("refused");
    let m = e.to_string();
    // to_fis gives a text that reads back as the same refusal, never as another system.
    let back = FuzzySystem::from_fis(&sys.to_fis(), "refused.fis").expect_err("no system");
    assert!(
        matches!(&back, FuzzyError::Parse { line: 1, message, .. } if message.contains(&m)),
        "{back}"
    );
    m
}

#[test]
fn fis_refuses_a_bounded_sum_and_keeps_the_unbounded_sum() {
    let tri = Mf::Triangle {
        a: -1.0,
        b: 0.0,
        c: 1.0,
    };
    let cen = Defuzzifier::Centroid {
        resolution: 101,
        grid: Grid::Endpoints,
    };
    let mut sys = one_input(vec![tri.clone()], (-1.0, 1.0), cen);
    sys.aggregation = SNorm::BoundedSum;
    let m = fis_refusal(&sys);
    assert!(m.contains("AggMethod") && m.contains("bounded sum"), "{m}");
    sys.aggregation = SNorm::Maximum;
    sys.or = SNorm::BoundedSum;
    let m = fis_refusal(&sys);
    assert!(m.contains("OrMethod") && m.contains("bounded sum"), "{m}");
    // Saving names the file.
    let t = tempdir();
    let path = t.path().join("bsum.fis");
    let e = sys.save(&path).expect_err("refused").to_string();
    assert!(e.contains("bsum.fis") && e.contains("OrMethod"), "{e}");
    assert!(!path.exists());
    // The unbounded sum reads back as itself.
    sys.or = SNorm::Sum;
    sys.aggregation = SNorm::Sum;
    let back = FuzzySystem::from_fis(&sys.try_to_fis().unwrap(), "sum.fis").unwrap();
    assert_eq!(back, sys);
}

#[test]
fn fis_refuses_singletons_and_weighted_mamdani_systems() {
    let sys = one_input(
        vec![Mf::Singleton { x: 0.5 }, Mf::Singleton { x: -0.5 }],
        (-1.0, 1.0),
        Defuzzifier::WeightedAverage,
    );
    sys.check().unwrap();
    let m = fis_refusal(&sys);
    assert!(m.contains("wtaver") && m.contains("Sugeno"), "{m}");
    let mut centroid = sys.clone();
    centroid.defuzzifier = Defuzzifier::Centroid {
        resolution: 101,
        grid: Grid::Endpoints,
    };
    let m = fis_refusal(&centroid);
    assert!(m.contains("`y.t0`") && m.contains("singleton"), "{m}");
    // The TSK equivalent with constant terms is written and reads back as itself.
    let mut tsk = sys.clone();
    tsk.kind = Kind::Tsk;
    for (t, v) in tsk.outputs[0].var.terms.iter_mut().zip([0.5, -0.5]) {
        t.mf = Mf::Constant { value: v };
    }
    let back = FuzzySystem::from_fis(&tsk.try_to_fis().unwrap(), "tsk.fis").unwrap();
    assert_eq!(back, tsk);
    let (mut a, mut b) = (sys.engine().unwrap(), back.engine().unwrap());
    for x in [0.1, 0.5, 0.9] {
        assert_eq!(a.eval1(&[x]).unwrap(), b.eval1(&[x]).unwrap());
    }
}

#[test]
fn fis_refuses_settings_of_their_own_and_min_firing() {
    let sys = load("two_blocks_mamdani.fll");
    let m = fis_refusal(&sys);
    assert!(m.contains("output `bis`") && m.contains("AggMethod"), "{m}");
    let mut one = load("two_blocks_mamdani.fll");
    one.output_methods.clear();
    one.outputs[1].var.terms[0].mf = Mf::Triangle {
        a: -2.0,
        b: -1.0,
        c: 0.0,
    };
    let m = fis_refusal(&one);
    assert!(
        m.contains("rule block `second`") && m.contains("ImpMethod"),
        "{m}"
    );
    // Blocks with the system's operators are one block to MATLAB: written, same outputs.
    for b in &mut one.blocks {
        (b.and, b.or, b.implication) = (one.and, one.or, one.implication);
    }
    let back = FuzzySystem::from_fis(&one.try_to_fis().unwrap(), "one.fis").unwrap();
    assert_eq!(back.rules, one.rules);
    assert!(back.blocks.is_empty());
    let mut min_firing = back.clone();
    min_firing.min_firing = 0.1;
    let m = fis_refusal(&min_firing);
    assert!(m.contains("min_firing"), "{m}");
    let mut default = back.clone();
    default.outputs[0].default = 0.75;
    let m = fis_refusal(&default);
    assert!(m.contains("output `c` has default 0.75"), "{m}");
}

#[test]
fn fis_reads_and_writes_bisector_and_maxima() {
    let tri = Mf::Triangle {
        a: -1.0,
        b: 0.0,
        c: 1.0,
    };
    for (name, d) in [
        (
            "bisector",
            Defuzzifier::Bisector {
                resolution: 101,
                grid: Grid::Endpoints,
            },
        ),
        (
            "mom",
            Defuzzifier::MeanOfMaximum {
                resolution: 101,
                grid: Grid::Endpoints,
            },
        ),
        (
            "som",
            Defuzzifier::SmallestOfMaximum {
                resolution: 101,
                grid: Grid::Endpoints,
            },
        ),
        (
            "lom",
            Defuzzifier::LargestOfMaximum {
                resolution: 101,
                grid: Grid::Endpoints,
            },
        ),
    ] {
        let sys = one_input(vec![tri.clone()], (-1.0, 1.0), d);
        let text = sys.try_to_fis().unwrap();
        assert!(text.contains(&format!("DefuzzMethod='{name}'")), "{text}");
        let back = FuzzySystem::from_fis(&text, "d.fis").unwrap();
        assert_eq!(back, sys, "{name}");
    }
}

#[test]
fn shipped_controllers_round_trip_unchanged() {
    let mut files: Vec<_> = std::fs::read_dir(root().join("experiments/fuzzy"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "fll"))
        .collect();
    files.sort();
    files.push(peer_data().join("fuzzy_controller.fll"));
    assert!(files.len() >= 3);
    for path in &files {
        let sys = FuzzySystem::load(path).unwrap();
        assert!(sys.output_methods.is_empty() && sys.blocks.is_empty());
        let fll = sys.to_fll();
        assert_eq!(FuzzySystem::from_fll(&fll, "again.fll").unwrap(), sys);
        let fis = sys.try_to_fis().unwrap();
        let back = FuzzySystem::from_fis(&fis, "again.fis").unwrap();
        assert_eq!(back.try_to_fis().unwrap(), fis, "{}", path.display());
    }
    let fis = FuzzySystem::load(&peer_data().join("fuzzy_controller.fis")).unwrap();
    assert_eq!(
        FuzzySystem::from_fis(&fis.try_to_fis().unwrap(), "again.fis").unwrap(),
        fis
    );
}

#[test]
fn fll_settings_the_engine_cannot_honour_are_refused_not_ignored() {
    let good = std::fs::read_to_string(data("two_blocks_mamdani.fll")).unwrap();
    // fuzzylite's activation methods and variable options are read (and kept).
    for (from, to) in [
        ("activation: General", "activation: Highest 2"),
        ("lock-previous: false", "lock-previous: true"),
        ("  lock-range: false", "  lock-range: true"),
        ("  enabled: true", "  enabled: false"),
    ] {
        let sys = FuzzySystem::from_fll(&good.replacen(from, to, 1), "ok.fll").expect(to);
        assert!(sys.language.is_some(), "{to}");
        assert!(sys.to_fll().contains(to.trim()), "{to}");
    }
    for (from, to, says) in [
        ("activation: General", "activation: Highest two", "two"),
        ("activation: General", "activation: Threshold ~ 0.5", "~"),
        ("lock-previous: false", "lock-previous: maybe", "maybe"),
        ("  lock-range: false", "  lock-range: 1", "lock-range"),
        ("Centroid 100", "Centroid many", "many"),
        ("Bisector 200", "Tsukamoto 200", "Tsukamoto"),
        ("Triangle 0 0 5", "Triangle 0 0 5 1 2", "optional height"),
        ("Triangle 0 0 5", "Wedge 0 0 5", "Wedge"),
        (
            "conjunction: Minimum",
            "conjunction: none",
            "conjunction: none",
        ),
        ("conjunction: Minimum", "conjunction: Smallest", "Smallest"),
    ] {
        let bad = good.replacen(from, to, 1);
        let e = FuzzySystem::from_fll(&bad, "bad.fll").expect_err(to);
        let m = e.to_string();
        assert!(m.starts_with("bad.fll:") && m.contains(says), "{to}: {m}");
    }
    assert!(FuzzySystem::from_fll(&good, "good.fll").is_ok());
}
