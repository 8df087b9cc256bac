//! No bad number in a user's file may panic, abort or hang animat: sizes above their bounds,
//! non-finite and absurd values are refused with the file, the field, its line and the value.

mod common;

use animat::driver::experiment::Experiment;
use common::*;

/// The error of `file` with `from` replaced by `to`, which must name `field` and `value` and a
/// line of the experiment file.
fn refused(file: &str, from: &str, to: &str, field: &str, value: &str) {
    refused_all(file, &[(from, to)], field, value)
}

/// As [`refused`], with several replacements.
fn refused_all(file: &str, changes: &[(&str, &str)], field: &str, value: &str) {
    let (name, loaded) = load_changed(file, changes);
    let e = match loaded {
        Ok(_) => panic!("{file}: {changes:?} accepted"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains(&name), "{file}: names the experiment file: {e}");
    assert!(e.contains(field), "{file}: names `{field}`: {e}");
    assert!(
        e.to_lowercase().contains(&value.to_lowercase()),
        "{file}: names `{value}`: {e}"
    );
    assert!(e.contains("line "), "{file}: names the line: {e}");
}

const HUGE: &str = "18446744073709551615";
const BIG: &str = "4294967297";

#[test]
fn sizes_above_their_bounds_are_refused_before_anything_is_allocated() {
    // Beyond i64, TOML itself refuses the number, at its line.
    refused(
        "onemax.toml",
        "population = 100",
        &format!("population = {HUGE}"),
        "line 13",
        HUGE,
    );
    {
        let v = BIG;
        refused(
            "onemax.toml",
            "population = 100",
            &format!("population = {v}"),
            "ga.population",
            v,
        );
        refused(
            "onemax.toml",
            "bits = 100",
            &format!("bits = {v}"),
            "problem.bits",
            v,
        );
        refused(
            "rastrigin.toml",
            "dims = 30",
            &format!("dims = {v}"),
            "problem.dims",
            v,
        );
        refused(
            "obstacle-fql.toml",
            "steps = 600",
            &format!("steps = {v}"),
            "robot.steps",
            v,
        );
        refused(
            "maze-pittsburgh.toml",
            "steps = 2000 ",
            &format!("steps = {v} "),
            "maze.robot.steps",
            v,
        );
        refused(
            "maze-michigan.toml",
            "rules = 40",
            &format!("rules = {v}"),
            "michigan.rules",
            v,
        );
    }
    // A tournament larger than the population (it used to run for ever).
    refused(
        "onemax.toml",
        "size = 3",
        &format!("size = {BIG}"),
        "ga.selection",
        BIG,
    );
    // Each bound on its own is fine, together they would need too much memory.
    refused_all(
        "onemax.toml",
        &[
            ("population = 100", "population = 1000000"),
            ("bits = 100", "bits = 100000"),
        ],
        "ga.population",
        "GiB",
    );
    refused(
        "onemax.toml",
        "seed = 1",
        "seed = 1\nthreads = 100000",
        "threads",
        "100000",
    );
}

#[test]
fn non_finite_and_absurd_values_are_refused() {
    for (from, to, field) in [
        (
            "sensor_angles = [45.0, 0.0, -45.0]",
            "sensor_angles = [45.0, nan, -45.0]",
            "robot.sensor_angles",
        ),
        (
            "sensor_angles = [45.0, 0.0, -45.0]",
            "sensor_angles = [45.0, inf, -45.0]",
            "robot.sensor_angles",
        ),
        ("speed = 0.10", "speed = 1e308", "robot.speed"),
        ("dt = 0.1", "dt = 1e308", "robot.dt"),
        (
            "sensor_range = 0.20",
            "sensor_range = 1e308",
            "robot.sensor_range",
        ),
        ("noise = 0.0", "noise = 1e308", "robot.noise"),
        ("height = 0.5", "height = 10000", "course"),
    ] {
        let value = to.split('=').nth(1).unwrap().trim();
        let value = value
            .trim_start_matches('[')
            .split(',')
            .find(|s| {
                s.contains("nan") || s.contains("inf") || s.contains('e') || s.contains("10000")
            })
            .unwrap_or(value)
            .trim();
        refused("obstacle-fql.toml", from, to, field, value);
    }
    for (from, to, field, value) in [
        ("speed = 0.1 ", "speed = 0.0 ", "maze.robot.speed", "0"),
        (
            "speed = 0.1 ",
            "speed = 1e308 ",
            "maze.robot.speed",
            "1e308",
        ),
        ("range = 5.0 ", "range = inf ", "maze.robot.range", "inf"),
        (
            "noise = 0.0 ",
            "noise = 1e308 ",
            "maze.robot.noise",
            "1e308",
        ),
        ("goal = 1.0,", "goal = 1e308,", "maze.weights.goal", "1e308"),
    ] {
        refused("maze-pittsburgh.toml", from, to, field, value);
    }
}

#[test]
fn a_circle_with_more_than_three_numbers_is_refused() {
    let text = std::fs::read_to_string(root().join("experiments/obstacle-fql.toml")).unwrap();
    let bad = text.replace("[[0.72, 0.30, 0.07]]", "[[0.72, 0.30, 0.07, 9.0]]");
    assert_ne!(bad, text);
    let e = Experiment::parse(&bad, "fql.toml").unwrap_err().to_string();
    assert!(e.contains("fql.toml") && e.contains("circles"), "{e}");
}

#[test]
fn a_defuzzifier_resolution_above_its_bound_is_refused_at_reading() {
    let fll = std::fs::read_to_string(peer_data().join("fuzzy_controller.fll")).unwrap();
    let at = fll.find("Centroid").expect("a centroid");
    let end = at + fll[at..].find('\n').unwrap();
    let bad = format!("{}Centroid 1000000000{}", &fll[..at], &fll[end..]);
    let e = animat::fuzzy::FuzzySystem::from_fll(&bad, "big.fll")
        .map(|_| ())
        .expect_err("refused")
        .to_string();
    assert!(e.contains("1000000000"), "{e}");
}

#[test]
fn pictures_of_huge_or_oddly_shaped_worlds_stay_screen_sized() {
    use animat::plot::{Shape, Track, world};
    let d = tempdir();
    let png_size = |p: &std::path::Path| {
        let b = std::fs::read(p).unwrap();
        let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        (be(16), be(20))
    };
    for (k, size) in [(1.0, 10_000.0), (10_000.0, 1.0), (1e6, 1e6), (0.01, 0.01)]
        .into_iter()
        .enumerate()
    {
        let p = d.path().join(format!("w{k}.png"));
        let pts = [(0.0, 0.0), (size.0 / 2.0, size.1 / 2.0)];
        world(
            &p,
            "a world",
            size,
            &[Shape::Rect(0.0, 0.0, size.0 / 4.0, size.1 / 4.0)],
            &[Track {
                label: "path",
                points: &pts,
                marks: &[],
                color: plotters::style::RGBColor(0, 0, 200),
            }],
        )
        .unwrap();
        let (w, h) = png_size(&p);
        assert!(
            (300..=1000).contains(&w) && (100..=1600).contains(&h),
            "{size:?}: {w} x {h}"
        );
    }
}

#[test]
fn fis_files_that_other_formats_cannot_carry_are_refused_at_reading() {
    let fis = std::fs::read_to_string(peer_data().join("fuzzy_controller.fis")).unwrap();
    animat::fuzzy::FuzzySystem::from_fis(&fis, "ok.fis").expect("the baselines' .fis reads");
    // An output without a name.
    let at = fis.find("[Output1]").unwrap();
    let name = at + fis[at..].find("Name=").unwrap();
    let end = name + fis[name..].find('\n').unwrap() + 1;
    let bad = format!("{}{}", &fis[..name], &fis[end..]);
    let e = animat::fuzzy::FuzzySystem::from_fis(&bad, "noname.fis")
        .map(|_| ())
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains("noname.fis") && e.contains("[Output1]") && e.contains("Name"),
        "{e}"
    );
    // A rule whose consequent names no output term.
    let rules = fis.find("[Rules]").unwrap();
    let first = rules + fis[rules..].find('\n').unwrap() + 1;
    let line_end = first + fis[first..].find('\n').unwrap();
    let rule = &fis[first..line_end];
    let (ante, rest) = rule.split_once(',').unwrap();
    let (_, tail) = rest.trim_start().split_once(' ').unwrap();
    let bad = format!("{}{ante}, 0 {tail}{}", &fis[..first], &fis[line_end..]);
    let e = animat::fuzzy::FuzzySystem::from_fis(&bad, "zero.fis")
        .map(|_| ())
        .expect_err("refused")
        .to_string();
    assert!(e.contains("zero.fis") && e.contains("consequent"), "{e}");
}

#[test]
fn a_conversion_that_loses_settings_says_which() {
    let fll = animat::fuzzy::FuzzySystem::load(&peer_data().join("fuzzy_controller.fll")).unwrap();
    // Through .fis: the tolerance and the centroid's resolution and grid are not carried.
    let fis = fll.to_fis();
    let back = animat::fuzzy::FuzzySystem::from_fis(&fis, "back.fis").unwrap();
    let lost = fll.differences(&back);
    assert!(lost.iter().any(|l| l.starts_with("tolerance")), "{lost:?}");
    assert!(
        lost.iter().any(|l| l.contains("resolution: 200")),
        "{lost:?}"
    );
    assert!(
        lost.iter().any(|l| l.starts_with("outputs differ")),
        "{lost:?}"
    );
    // FLL to FLL carries everything.
    let again = animat::fuzzy::FuzzySystem::from_fll(&fll.to_fll(), "again.fll").unwrap();
    assert_eq!(fll.differences(&again), Vec::<String>::new());
}

#[test]
fn membership_function_errors_name_the_line_of_the_term() {
    let fll = std::fs::read_to_string(peer_data().join("fuzzy_controller.fll")).unwrap();
    let (k, line) = fll
        .lines()
        .enumerate()
        .find(|(_, l)| l.trim_start().starts_with("term:") && l.contains("Triangle"))
        .unwrap();
    let mut parts: Vec<&str> = line.split_whitespace().collect();
    let n = parts.len();
    parts.swap(n - 1, n - 3); // c < a: not a triangle
    let bad_line = format!("  {}", parts.join(" "));
    let bad = fll.replacen(line, &bad_line, 1);
    let e = animat::fuzzy::FuzzySystem::from_fll(&bad, "mf.fll")
        .map(|_| ())
        .expect_err("refused")
        .to_string();
    assert!(e.contains(&format!("mf.fll:{}:", k + 1)), "{e}");
    assert!(!e.contains("Triangle {"), "no debug dump: {e}");
}

#[test]
fn michigan_accuracy_parameters_must_be_finite_and_plausible() {
    for (from, to) in [
        ("nu = 5.0", "nu = inf"),
        ("nu = 5.0", "nu = 1e308"),
        ("e0 = 0.001", "e0 = inf"),
        ("beta = 0.2", "beta = nan"),
    ] {
        refused(
            "maze-michigan-accuracy.toml",
            from,
            to,
            "michigan.accuracy",
            to.split("= ").nth(1).unwrap(),
        );
    }
}

#[test]
fn two_variables_of_one_name_are_refused() {
    // Found by the long fuzzing run: a `.fis` whose third input was renamed `in1` was read, and
    // its conversion to FLL could not be read back.
    let fis = std::fs::read_to_string(peer_data().join("fuzzy_controller.fis")).unwrap();
    let bad = fis.replacen("Name='in3'", "Name='in1'", 1);
    assert_ne!(bad, fis);
    let e = animat::fuzzy::FuzzySystem::from_fis(&bad, "twice.fis")
        .map(|_| ())
        .expect_err("refused")
        .to_string();
    assert!(e.contains("twice.fis") && e.contains("`in1`"), "{e}");
}

#[test]
fn names_that_a_format_cannot_carry_are_refused() {
    // Found by the long fuzzing run: a `.fis` term named `lo w` was read, and its FLL (where a
    // space ends the name) could not be read back.
    let fis = std::fs::read_to_string(peer_data().join("fuzzy_controller.fis")).unwrap();
    let bad = fis.replacen("MF1='low'", "MF1='lo w'", 1);
    assert_ne!(bad, fis);
    let e = animat::fuzzy::FuzzySystem::from_fis(&bad, "space.fis")
        .map(|_| ())
        .expect_err("refused")
        .to_string();
    assert!(e.contains("space.fis") && e.contains("`lo w`"), "{e}");
}

#[test]
fn a_seed_the_run_folder_cannot_store_is_refused_before_the_run() {
    let mut exp = shipped("onemax.toml");
    exp.seed = u64::MAX;
    let d = tempdir();
    let e = animat::driver::run::start(&exp, d.path(), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("18446744073709551615"), "{e}");
    assert!(!d.path().join("experiment.toml").exists());
    // The largest storable seed runs and resumes.
    exp.seed = i64::MAX as u64;
    run_to(&exp, d.path(), 2, 1);
    assert_eq!(resume_to(d.path(), 3, 1).generation, 3);
}
