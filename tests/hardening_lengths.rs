//! A field of a fixed number of numbers (a range, a reward's peaks, a pose, an obstacle) given
//! with more or fewer is refused, naming the file, the line, the field and both lengths, rather
//! than cut to its length.

mod common;

use common::*;

/// The error of the shipped experiment `file` with `from` replaced by `to`, written beside it, and
/// the name it was written under.
fn load_error(file: &str, from: &str, to: &str) -> (String, String) {
    match load_changed(file, &[(from, to)]) {
        (_, Ok(_)) => panic!("{file}: `{to}` accepted"),
        (name, Err(e)) => (name, format!("{e:#}")),
    }
}

/// `e` names `file`, `line`, `field`, the given and the expected length.
fn names(e: &str, file: &str, line: usize, field: &str, given: usize, expected: usize) {
    assert!(e.contains(file), "names the file {file}: {e}");
    assert!(
        e.contains(&format!("line {line}")),
        "names line {line}: {e}"
    );
    assert!(e.contains(field), "names `{field}`: {e}");
    assert!(
        e.contains(&format!(
            "invalid length {given}, expected an array of exactly {expected} numbers"
        )),
        "names both lengths: {e}"
    );
}

#[test]
fn a_range_of_three_numbers_is_refused() {
    for (to, given) in [("[0.1, 0.9, 5.0]", 3), ("[0.1]", 1)] {
        let (name, e) = load_error(
            "hip-ga-dfql.toml",
            "completeness = [0.1, 0.9]",
            &format!("completeness = {to}"),
        );
        names(&e, &name, 15, "completeness", given, 2);
    }
}

#[test]
fn reward_peaks_of_another_length_are_refused() {
    let text = std::fs::read_to_string(root().join("experiments/hip-dfql.toml")).unwrap();
    let line = text.lines().position(|l| l == "cycles = 40").unwrap() + 2;
    let (name, e) = load_error(
        "hip-dfql.toml",
        "\ncycles = 40\n",
        "\ncycles = 40\nreward = { p = [0.0, 0.05, 0.1, 0.3] }\n",
    );
    names(&e, &name, line, "reward", 4, 3);
}

/// A copy of `shipped` (under `arenas/`) with `from` replaced by `to`, and the shipped experiment
/// `file` pointing at it instead: the error of loading that.
fn with_arena_file(file: &str, shipped: &str, from: &str, to: &str) -> (String, String) {
    let text = std::fs::read_to_string(root().join("arenas").join(shipped)).unwrap();
    let bad = text.replacen(from, to, 1);
    assert_ne!(bad, text, "{shipped}: `{from}` not found");
    let t = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    std::fs::write(t.path(), &bad).unwrap();
    let arena = t.path().display().to_string();
    let (_, e) = load_error(
        file,
        &format!("\"../arenas/{shipped}\""),
        &format!("{arena:?}"),
    );
    let name = t.path().file_name().unwrap().to_string_lossy().into_owned();
    (name, e)
}

#[test]
fn a_walker_with_five_pose_durations_is_refused() {
    let text = std::fs::read_to_string(root().join("arenas/robots/walker.toml")).unwrap();
    let line = text.lines().position(|l| l.starts_with("poses")).unwrap() + 1;
    let (name, e) = with_arena_file(
        "walker-pgrl.toml",
        "robots/walker.toml",
        "poses = [0.4, 0.6, 0.4, 0.4]",
        "poses = [0.4, 0.6, 0.4, 0.4, 0.4]",
    );
    names(&e, &name, line, "poses", 5, 4);
}

#[test]
fn maze_poses_goals_and_obstacles_of_another_length_are_refused() {
    let text = std::fs::read_to_string(root().join("arenas/layouts/cluttered.toml")).unwrap();
    let at = |p: &str| text.lines().position(|l| l.starts_with(p)).unwrap() + 1;
    let cases = [
        (
            "start = [1.0, 9.0, -90.0]",
            "start = [1.0, 9.0, -90.0, 0.0]",
            at("start"),
            "start",
            4,
            3,
        ),
        (
            "goal = [9.0, 1.0]",
            "goal = [9.0, 1.0, 0.0]",
            at("goal"),
            "goal",
            3,
            2,
        ),
        (
            "[2.5, 3.0, 3.0, 10.0]",
            "[2.5, 3.0, 3.0, 10.0, 1.0]",
            at("  [2.5"),
            "entry 0",
            5,
            4,
        ),
    ];
    for (from, to, line, field, given, expected) in cases {
        let (name, e) = with_arena_file("maze-pittsburgh.toml", "layouts/cluttered.toml", from, to);
        names(&e, &name, line, field, given, expected);
    }
}

#[test]
fn checkpoints_of_fixed_size_fields_still_decode() {
    // The fields are read as serde writes `[f64; N]`: binary round trips are unchanged.
    let r = animat_arenas::humanoid::HipReward::default();
    let bytes = bincode::serde::encode_to_vec(&r, bincode::config::standard()).unwrap();
    let (back, _): (animat_arenas::humanoid::HipReward, _) =
        bincode::serde::decode_from_slice(&bytes, bincode::config::standard()).unwrap();
    assert_eq!(back, r);
}
