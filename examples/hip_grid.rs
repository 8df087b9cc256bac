//! A grid search of the hip parameters of the default humanoid: P and the stability
//! margin of one walking cycle at every `Xed, Xsd` in `[0, Ds/2]` on a 1 cm grid; prints the
//! starting point's scores (0.10, 0.10), the best P, the widest margin and how many points keep
//! every sample inside the stable region.
//!
//! `cargo run --release --example hip_grid -- [TOE_OFF HEEL_STRIKE]` (foot angles in rad,
//! default 0 0: flat feet).

use animat::arenas::humanoid::{Gait, HumanoidRobot, evaluate_cycle};

fn main() {
    let arg = |k: usize| -> f64 {
        std::env::args().nth(k).map_or(0.0, |a| {
            a.parse().unwrap_or_else(|_| {
                eprintln!("error: argument {k}: `{a}` is not an angle in rad");
                std::process::exit(2)
            })
        })
    };
    let gait = Gait {
        toe_off: arg(1),
        heel_strike: arg(2),
        ..Gait::default()
    };
    let robot = HumanoidRobot::default();
    let n = (0.5 * gait.step_length / 0.01).round() as usize;
    let (mut best_p, mut best_m) = ((f64::INFINITY, 0.0, 0.0), (f64::NEG_INFINITY, 0.0, 0.0));
    let mut inside = 0;
    for i in 0..=n {
        for j in 0..=n {
            let (xed, xsd) = (i as f64 * 0.01, j as f64 * 0.01);
            let c = match evaluate_cycle(&robot, &gait, xed, xsd) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("error: Xed = {xed}, Xsd = {xsd}: {e}");
                    std::process::exit(1)
                }
            };
            if c.p < best_p.0 {
                best_p = (c.p, xed, xsd);
            }
            if c.margin > best_m.0 {
                best_m = (c.margin, xed, xsd);
            }
            inside += usize::from(c.margin >= 0.0);
        }
    }
    println!(
        "toe_off {} rad, heel_strike {} rad, {} points",
        gait.toe_off,
        gait.heel_strike,
        (n + 1) * (n + 1)
    );
    match evaluate_cycle(&robot, &gait, 0.10, 0.10) {
        Ok(c) => println!(
            "start (0.10, 0.10): P {:.4} m, margin {:.4} m, {:.0} % of samples outside",
            c.p,
            c.margin,
            100.0 * c.outside
        ),
        Err(e) => eprintln!("error: the start (0.10, 0.10): {e}"),
    }
    println!(
        "best P {:.4} m at ({:.2}, {:.2})",
        best_p.0, best_p.1, best_p.2
    );
    println!(
        "widest margin {:.4} m at ({:.2}, {:.2})",
        best_m.0, best_m.1, best_m.2
    );
    println!("points with every sample inside: {inside}");
}
