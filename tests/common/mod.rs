//! Fixtures shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `../shared/peers/data`, beside the repository (as CI lays it out).
pub fn peer_data() -> PathBuf {
    root().join("../shared/peers/data")
}

/// The peers' fuzzy inputs: `n` rows of 5 numbers.
pub fn peer_inputs(n: usize) -> Vec<[f64; 5]> {
    let text = std::fs::read_to_string(peer_data().join("fuzzy_inputs.csv")).expect("peer inputs");
    text.lines()
        .skip(1)
        .take(n)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect()
}

/// fuzzylite's outputs for the first 1000 inputs.
pub fn peer_expected() -> Vec<f64> {
    let text = std::fs::read_to_string(peer_data().join("fuzzy_expected_fuzzylite_first1000.csv")).expect("expected");
    text.lines().skip(1).map(|l| l.trim().parse().expect("number")).collect()
}

/// A fresh temporary folder.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}
