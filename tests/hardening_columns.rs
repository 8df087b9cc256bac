//! A TSK identification's columns: a column given twice (as an input twice, or as an input and an
//! output, by name or by number), columns chosen by number whose header names repeat or are no
//! variable names, and a data row with more cells than the header are refused, naming the option
//! or the file, the row and the column.

mod common;

use std::process::Command;

use animat::tsk::data::Dataset;
use common::*;

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The error output of `animat identify` of the Mackey-Glass training data with these columns;
/// it must fail and write no run folder.
fn identify(inputs: &str, outputs: &str) -> String {
    let t = tempdir();
    let out = t.path().join("out");
    let data = root().join("tests/data/tsk/mg_train.csv");
    let o = Command::new(env!("CARGO_BIN_EXE_animat"))
        .args(["identify", data.to_str().unwrap(), "--inputs", inputs])
        .args(["--outputs", outputs, "--out", out.to_str().unwrap()])
        .output()
        .expect("animat runs");
    assert!(
        !o.status.success(),
        "--inputs {inputs} --outputs {outputs} accepted"
    );
    assert!(!out.exists(), "nothing written");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn identify_refuses_a_column_given_twice() {
    let e = identify("x_t18,x_t12,x_t18", "y");
    assert!(e.contains("`--inputs`") && e.contains("x_t18"), "{e}");
    let e = identify("x_t18,y", "y");
    assert!(e.contains("`--outputs`") && e.contains("= y"), "{e}");
    // Once by name and once by number: the file's header tells.
    let e = identify("x_t18,1", "y");
    assert!(
        e.contains("mg_train.csv") && e.contains("row 1") && e.contains("`x_t18`"),
        "{e}"
    );
    assert!(e.contains("input `x_t18` and input `1`"), "{e}");
    let e = identify("1,2", "x_t12");
    assert!(e.contains("row 1") && e.contains("output `x_t12`"), "{e}");
}

#[test]
fn an_experiment_naming_a_column_twice_is_refused() {
    let path = root().join("experiments/mackey-glass.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    for (from, to, field, value) in [
        (
            "inputs = [\"x_t18\", \"x_t12\", \"x_t6\", \"x_t\"]",
            "inputs = [\"x_t18\", \"x_t12\", \"x_t6\", \"x_t12\"]",
            "data.inputs",
            "x_t12",
        ),
        (
            "outputs = [\"y\"]",
            "outputs = [\"x_t\"]",
            "data.outputs",
            "x_t",
        ),
    ] {
        let line = text.lines().position(|l| l == from).unwrap() + 1;
        let (name, loaded) = load_changed("mackey-glass.toml", &[(from, to)]);
        let e = loaded.unwrap_err().to_string();
        assert!(e.contains(&name), "{e}");
        assert!(e.contains(&format!("`{field}` (line {line})")), "{e}");
        assert!(e.contains(value), "{e}");
    }
}

#[test]
fn a_row_with_more_cells_than_the_header_is_refused() {
    let dir = tempdir();
    let p = dir.path().join("extra.csv");
    std::fs::write(&p, "a,b,y\n1,2,3\n4,5,6,7\n7,8,9\n1,1,1\n").unwrap();
    let e = Dataset::load(&p, &strings(&["a", "b"]), &strings(&["y"]), 0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("extra.csv")
            && e.contains("row 3")
            && e.contains("column 4")
            && e.contains("`7`"),
        "{e}"
    );
    // A trailing comma (an empty cell) is no value.
    std::fs::write(&p, "a,b,y\n1,2,3\n4,5,6,\n7,8,9\n1,1,1\n").unwrap();
    let d = Dataset::load(&p, &strings(&["a", "b"]), &strings(&["y"]), 0).unwrap();
    assert_eq!(d.len(), 4);
}

/// The model's variables take the header's names: columns chosen by number whose names repeat,
/// or a name no controller format carries, are refused at the header (the model saved would
/// not read back), naming the file, the row, the columns and the name; `identify` writes nothing.
#[test]
fn columns_whose_header_names_cannot_name_the_model_are_refused() {
    let dir = tempdir();
    let p = dir.path().join("names.csv");
    let rows = "1,2,3,4\n2,3,4,5\n3,5,7,9\n4,4,1,2\n5,1,2,8\n";
    std::fs::write(&p, format!("a,a,b,y\n{rows}")).unwrap();
    let load = |inputs: &[&str], outputs: &[&str]| {
        Dataset::load(&p, &strings(inputs), &strings(outputs), 0)
            .unwrap_err()
            .to_string()
    };
    let e = load(&["1", "2"], &["y"]);
    assert!(
        e.contains("names.csv: row 1: columns 1 (input `1`) and 2 (input `2`) are both named `a`"),
        "{e}"
    );
    std::fs::write(&p, format!("a,time (s),,y\n{rows}")).unwrap();
    let e = load(&["1", "2"], &["y"]);
    assert!(
        e.contains("row 1: input column 2 (`2`) is named `time (s)`"),
        "{e}"
    );
    let e = load(&["1"], &["3"]);
    assert!(e.contains("output column 3 (`3`) is named ``"), "{e}");
    // The columns not chosen may be named anyhow.
    assert_eq!(
        Dataset::load(&p, &strings(&["a"]), &strings(&["y"]), 0)
            .unwrap()
            .len(),
        5
    );
    // The command line refuses before it writes anything.
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_animat"))
        .args(["identify", p.to_str().unwrap(), "--inputs", "1,2"])
        .args(["--outputs", "4", "--out", out.to_str().unwrap()])
        .output()
        .expect("animat runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("`time (s)`"), "{err}");
    assert!(!out.exists(), "nothing written");
}
