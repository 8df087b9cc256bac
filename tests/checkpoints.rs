//! Damaged checkpoints are refused with a clear error, and resume falls back to the last good one.

mod common;

use std::path::{Path, PathBuf};

use animat::checkpoint::{self, CheckpointError};
use common::*;

fn newest(dir: &Path) -> PathBuf {
    checkpoint::list(&dir.join("checkpoints")).unwrap()[0]
        .1
        .clone()
}

/// Runs OneMax to 21 (checkpoints at 7, 14, 21), damages the newest with `damage`, checks the
/// error `read` gives, then checks that resume uses generation 14, keeps the damaged file and ends
/// where an undamaged run ends.
fn damaged(damage: impl Fn(&mut Vec<u8>), expect: impl Fn(&CheckpointError) -> bool, label: &str) {
    let exp = shipped("onemax.toml");
    let reference = {
        let d = tempdir();
        run_to(&exp, d.path(), 30, 1).digest
    };
    let d = tempdir();
    run_to(&exp, d.path(), 21, 2);
    let path = newest(d.path());
    let mut bytes = std::fs::read(&path).unwrap();
    damage(&mut bytes);
    std::fs::write(&path, &bytes).unwrap();

    let err = checkpoint::read(&path).unwrap_err();
    assert!(expect(&err), "{label}: unexpected error {err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains("ckpt-0000000021.bin"),
        "{label}: the message names the file: {msg}"
    );

    let s = resume_to(d.path(), 30, 2);
    assert_eq!(s.resumed_from, Some(14), "{label}");
    assert_eq!(s.skipped.len(), 1, "{label}: {:?}", s.skipped);
    assert_eq!(s.digest, reference, "{label}");
    assert!(
        path.with_extension("bin.damaged").exists(),
        "{label}: the damaged file is kept"
    );
}

#[test]
fn corrupted_checkpoint() {
    damaged(
        |b| {
            let i = b.len() / 2;
            b[i] ^= 0x40;
        },
        |e| matches!(e, CheckpointError::Corrupted { .. }),
        "corrupted",
    );
}

#[test]
fn truncated_checkpoint() {
    damaged(
        |b| b.truncate(b.len() - 100),
        |e| matches!(e, CheckpointError::Truncated { .. }),
        "truncated",
    );
}

#[test]
fn wrong_magic() {
    damaged(
        |b| b[..8].copy_from_slice(b"NOTANIMT"),
        |e| matches!(e, CheckpointError::WrongMagic { .. }),
        "magic",
    );
}

#[test]
fn future_version() {
    damaged(
        |b| b[8..12].copy_from_slice(&99u32.to_le_bytes()),
        |e| matches!(e, CheckpointError::Version { found: 99, .. }),
        "version",
    );
}

#[test]
fn empty_file() {
    damaged(
        |b| b.clear(),
        |e| matches!(e, CheckpointError::Truncated { .. }),
        "empty",
    );
}

#[test]
fn no_usable_checkpoint_is_an_error_naming_the_folder() {
    let d = tempdir();
    let exp = shipped("onemax.toml");
    run_to(&exp, d.path(), 3, 1);
    for (_, p) in checkpoint::list(&d.path().join("checkpoints")).unwrap() {
        std::fs::write(&p, b"garbage").unwrap();
    }
    let err = animat::run::resume(d.path(), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("no usable checkpoint") && err.contains("checkpoints"),
        "{err}"
    );
}

#[test]
fn keeps_the_last_k_and_writes_atomically() {
    let d = tempdir();
    let exp = shipped("onemax.toml"); // every 7, keep 3
    run_to(&exp, d.path(), 40, 1);
    let gens: Vec<u64> = checkpoint::list(&d.path().join("checkpoints"))
        .unwrap()
        .iter()
        .map(|x| x.0)
        .collect();
    assert_eq!(gens, vec![40, 35, 28]);
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(d.path().join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names
            .iter()
            .all(|n| n.starts_with("ckpt-") && n.ends_with(".bin")),
        "{names:?}"
    );
}

#[test]
fn starting_over_an_existing_run_is_refused() {
    let d = tempdir();
    let exp = shipped("onemax.toml");
    run_to(&exp, d.path(), 3, 1);
    let err = animat::run::start(&exp, d.path(), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("already holds a run") && err.contains("resume"),
        "{err}"
    );
}

#[test]
fn a_checkpoint_of_another_kind_is_refused() {
    let d = tempdir();
    run_to(&shipped("onemax.toml"), d.path(), 3, 1);
    // Put a Rastrigin experiment file in front of OneMax checkpoints.
    std::fs::copy(
        root().join("experiments/rastrigin.toml"),
        d.path().join("experiment.toml"),
    )
    .unwrap();
    let err = animat::run::resume(d.path(), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("`onemax`") || (err.contains("onemax") && err.contains("rastrigin")),
        "{err}"
    );
}
