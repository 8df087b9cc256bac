//! Writes the biped identification data of `tests/data/tsk/`: `biped_train.csv` (2 000 readings,
//! seed 1) and `biped_check.csv` (1 000 readings, seed 2), noise 0.005 rad / 0.5 mm.
//!
//! `cargo run --example biped_data -- tests/data/tsk`

use std::path::PathBuf;

use animat::arenas::biped::{biped_csv, biped_data};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The files and how they are made: (name, readings, seed).
const FILES: [(&str, usize, u64); 2] =
    [("biped_train.csv", 10000, 1), ("biped_check.csv", 3000, 2)];

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    for (name, n, seed) in FILES {
        let data = biped_data(n, 0.005, &mut Xoshiro256PlusPlus::seed_from_u64(seed));
        let path = dir.join(name);
        if let Err(e) = std::fs::write(&path, biped_csv(&data)) {
            eprintln!("error: {}: {e}", path.display());
            std::process::exit(1);
        }
        println!("wrote {}", path.display());
    }
}
