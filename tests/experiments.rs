//! Bad experiment files are refused with a message naming the file, the field, the line and the value.

mod common;

use animat::driver::experiment::Experiment;

fn error_of(text: &str) -> String {
    Experiment::parse(text, "bad.toml").unwrap_err().to_string()
}

const GOOD: &str = include_str!("../experiments/onemax.toml");

#[test]
fn shipped_experiments_parse_and_build() {
    let dir = common::root().join("experiments");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let exp = Experiment::load(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            exp.system
                .objective()
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            // What the run folder stores reads back to the same experiment.
            let again = Experiment::parse(&exp.to_toml(), "again.toml")
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert_eq!(again, exp, "{}", p.display());
            n += 1;
        }
    }
    assert!(n >= 13, "{n} experiment files");
}

#[test]
fn unknown_field() {
    let e = error_of(&GOOD.replace("elitism = 1", "elitism = 1\nelitisim = 2"));
    assert!(
        e.contains("bad.toml") && e.contains("elitisim") && e.contains("line 15"),
        "{e}"
    );
}

#[test]
fn wrong_type() {
    let e = error_of(&GOOD.replace("bits = 100", "bits = \"many\""));
    assert!(
        e.contains("bad.toml") && e.contains("many") && e.contains("line 10"),
        "{e}"
    );
}

#[test]
fn out_of_range_values() {
    for (from, to, field, value, line) in [
        (
            "population = 100",
            "population = 1",
            "ga.population",
            "1",
            13,
        ),
        (
            "crossover_rate = 0.9",
            "crossover_rate = 1.5",
            "ga.crossover_rate",
            "1.5",
            15,
        ),
        ("elitism = 1", "elitism = 100", "ga.elitism", "100", 14),
        (
            "{ type = \"tournament\", size = 3 }",
            "{ type = \"tournament\", size = 0 }",
            "ga.selection",
            "size: 0",
            17,
        ),
        (
            "rate = 0.01",
            "rate = -0.01",
            "ga.mutation.rate",
            "-0.01",
            19,
        ),
        ("keep = 3", "keep = 0", "checkpoint.keep", "0", 25),
        (
            "max_overhead = 0.015",
            "max_overhead = 2.0",
            "checkpoint.max_overhead",
            "2",
            24,
        ),
        ("bits = 100", "bits = 1", "problem.bits", "1", 10),
    ] {
        let text = GOOD.replace(from, to);
        assert_ne!(text, GOOD, "{from} not found");
        let e = error_of(&text);
        assert!(e.contains("bad.toml"), "{e}");
        assert!(e.contains(field), "{field}: {e}");
        assert!(e.contains(value), "{field}: {e}");
        assert!(e.contains(&format!("line {line}")), "{field}: {e}");
    }
}

#[test]
fn wrong_type_inside_a_tagged_table() {
    let e = error_of(&GOOD.replace("rate = 0.01", "rate = \"often\""));
    assert!(
        e.contains("line 19") && e.contains("often") && e.contains("f64"),
        "{e}"
    );
    let e = error_of(&GOOD.replace("size = 3", "size = 3, pressure = 1.5"));
    assert!(e.contains("line 17") && e.contains("pressure"), "{e}");
    let e = error_of(&GOOD.replace("type = \"onemax\"", "type = \"twomax\""));
    assert!(e.contains("twomax") && e.contains("line 9"), "{e}");
}

#[test]
fn operators_must_fit_the_problem() {
    let e = error_of(&GOOD.replace("{ type = \"one-point\" }", "{ type = \"sbx\", eta = 20.0 }"));
    assert!(
        e.contains("ga.crossover.type") && e.contains("real-valued"),
        "{e}"
    );
}

#[test]
fn missing_file_names_it() {
    let e = Experiment::load(std::path::Path::new("no/such/experiment.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no/such/experiment.toml"), "{e}");
}
