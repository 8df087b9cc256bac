//! The walker-pgrl system: resume equals an uninterrupted run at 1 and 2 threads
//! (through a change of step length, in parallel and consecutive strides), the curriculum's log
//! columns, the run's pictures, PGRL lowers the error, a right stride (poses 5 to 8) mirrors a
//! left one, the GA comparison system, and bad values are refused naming the field.

mod common;

use animat::arenas::{Arena, Sense, Side, Walker, WalkerSpec};
use animat::driver::experiment::Experiment;
use animat::learn::{PostureRanges, untuned_cores};
use animat::rng;
use animat::system::walker::WalkerObjective;
use animat::system::walker_ga::WalkerCores;
use common::*;

fn text() -> String {
    std::fs::read_to_string(root().join("experiments").join("walker-pgrl.toml")).unwrap()
}

fn parse(text: &str) -> Experiment {
    Experiment::parse_in(text, "walker-pgrl.toml", Some(&root().join("experiments"))).unwrap()
}

/// A short curriculum: 3 step lengths of 16 gait cycles (2 iterations) each.
fn short(consecutive: bool) -> Experiment {
    let mut t = text()
        .replace(
            "step_lengths = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09]",
            "step_lengths = [0.01, 0.05, 0.09]",
        )
        .replace("gait_cycles = 80", "gait_cycles = 16");
    if consecutive {
        t = t.replace("# consecutive = true", "consecutive = true");
    }
    let mut exp = parse(&t);
    exp.checkpoint.every_generations = 1;
    exp
}

#[test]
fn walker_pgrl_resumes_exactly_at_one_and_two_threads_through_the_curriculum() {
    for consecutive in [false, true] {
        let exp = short(consecutive);
        let whole = tempdir();
        let reference = run_to(&exp, whole.path(), 7, 2);
        // The run draws the walker's pictures into its folder.
        for name in [
            "zmp-error-per-gait-cycle.png",
            "zmp-x-gait-cycles.png",
            "zmp-y-gait-cycles.png",
            "zmp-x-untuned-tuned.png",
            "zmp-y-untuned-tuned.png",
        ] {
            let p = whole.path().join(name);
            assert!(
                reference.pictures.contains(&p),
                "{name}: {:?}",
                reference.pictures
            );
            assert!(std::fs::metadata(&p).unwrap().len() > 1000, "{name}");
        }
        let one = tempdir();
        assert_eq!(run_to(&exp, one.path(), 7, 1).digest, reference.digest);
        let part = tempdir();
        run_to(&exp, part.path(), 3, 1);
        let rest = resume_to(part.path(), 7, 2);
        assert_eq!(rest.digest, reference.digest, "consecutive {consecutive}");
        assert_eq!(logged_generations(part.path()), (0..=7).collect::<Vec<_>>());
        let log = animat::plot::read_log(part.path()).unwrap();
        let col = |g: usize, k: &str| log[g][k].as_f64().unwrap_or(f64::NAN);
        // Step lengths 1, 1, 1, 5, 5, 9, 9, 9 cm (the last goes on), gait cycles 0, 8, 16, ...
        let steps: Vec<f64> = (0..=7).map(|g| col(g, "step_length")).collect();
        assert_eq!(steps, [0.01, 0.01, 0.01, 0.05, 0.05, 0.09, 0.09, 0.09]);
        let cycles: Vec<f64> = (0..=7).map(|g| col(g, "gait_cycle")).collect();
        assert_eq!(cycles, [0.0, 8.0, 16.0, 8.0, 16.0, 8.0, 16.0, 24.0]);
        for (g, line) in log.iter().enumerate() {
            let carried = line.get("carried_cost").is_some();
            assert_eq!(carried, g == 3 || g == 5, "generation {g}: {line:?}");
            assert!(col(g, "theta_cost") > 0.0 && col(g, "theta9").is_finite());
        }
        // That the cores carried to 5 cm are the ones learnt at 1 cm is checked exactly by
        // learn::pgrl's `the_curriculum_carries_theta_to_the_next_stage_and_the_last_goes_on`
        // (two iterations here move a core at most 2 eta: too few to tell a carry from a reset).
    }
    // Consecutive strides are another experiment: other costs.
    let (a, b) = (tempdir(), tempdir());
    assert_ne!(
        run_to(&short(false), a.path(), 2, 1).digest,
        run_to(&short(true), b.path(), 2, 1).digest
    );
}

#[test]
fn pgrl_lowers_the_walkers_zmp_error_at_9_cm_on_consecutive_strides() {
    let exp = Experiment::load(&root().join("experiments").join("walker-pgrl-9cm.toml")).unwrap();
    let dir = tempdir();
    run_to(&exp, dir.path(), 90, 2);
    let log = animat::plot::read_log(dir.path()).unwrap();
    let cost = |range: std::ops::Range<usize>| {
        let n = range.len() as f64;
        range
            .map(|g| log[g]["theta_cost"].as_f64().unwrap())
            .sum::<f64>()
            / n
    };
    let (first, last) = (cost(0..3), cost(log.len() - 5..log.len()));
    assert!(last < 0.95 * first, "theta_cost first {first}, last {last}");
    assert_eq!(log[30]["gait_cycle"].as_f64(), Some(240.0));
    // The final cores' error is below the untuned ones' on the same walk of 40 consecutive
    // strides (the body's state carried from one to the next).
    let cores: Vec<f64> = (0..10)
        .map(|i| log[90][format!("theta{i}")].as_f64().unwrap())
        .collect();
    let w = Walker::new(WalkerSpec::default(), "default walker").unwrap();
    let r = PostureRanges::default();
    let o = WalkerObjective::single(w, r, 0.09, 1);
    let error = |c: &[f64]| {
        let walk = o.walk(c, 0.09, 40, &mut rng::worker(3), false).unwrap();
        walk.iter().map(|s| s.error).sum::<f64>() / 40.0
    };
    let (untuned, tuned) = (error(&untuned_cores(&r)), error(&cores));
    assert!(
        tuned < 0.95 * untuned,
        "error untuned {untuned}, tuned {tuned}"
    );
}

#[test]
fn bad_walker_values_are_refused_naming_the_field() {
    let text = text()
        .replace("0.03, 0.04", "-0.03, 0.04")
        .replace("../arenas/robots/walker.toml", "/nonexistent/walker.toml");
    let e = Experiment::parse(&text, "w.toml").unwrap_err().to_string();
    assert!(
        e.contains("w.toml") && e.contains("walk.step_lengths") && e.contains("-0.03"),
        "{e}"
    );
    let t = text.replace("-0.03, 0.04", "0.03, 0.04");
    let e = Experiment::parse(&t.replace("gait_cycles = 80", "gait_cycles = 81"), "w.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("walk.gait_cycles") && e.contains("81"), "{e}");
    let e = Experiment::parse(&t.replace("eps = [0.006]", "eps = [-0.006]"), "w.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("eps") && e.contains("positive"), "{e}");
    let e = Experiment::parse_in(&t, "w.toml", Some(&root().join("experiments")))
        .unwrap_err()
        .to_string();
    assert!(e.contains("robot.file") && e.contains("nonexistent"), "{e}");
}

/// A controller that is not symmetric in e (so a mirror that forgot the sense would show).
fn lopsided((e, de): Sense) -> [f64; 2] {
    [
        0.8 * de[0] + 0.02 * e[0],
        0.8 * de[1] + 0.05 * e[1].max(0.0),
    ]
}

#[test]
fn a_right_stride_poses_5_to_8_is_the_mirror_image_of_a_left_one() {
    let w = Walker::new(WalkerSpec::default(), "default walker").unwrap();
    let spacing = w.spec().leg_spacing;
    let left = w
        .walk_stride(0.05, Side::Left, None, lopsided, &mut rng::worker(4), true)
        .unwrap();
    let right = w
        .walk_stride(0.05, Side::Right, None, lopsided, &mut rng::worker(4), true)
        .unwrap();
    assert_eq!((left.side, right.side), (Side::Left, Side::Right));
    assert_eq!(left.error, right.error);
    assert_eq!(left.zmp.len(), w.stride_samples());
    // In the walk's frame: the same x, y mirrored about the midline, sensed and desired.
    for (trace_l, trace_r) in [(&left.zmp, &right.zmp), (&left.desired, &right.desired)] {
        for (a, b) in trace_l.iter().zip(trace_r.iter()) {
            let (a, b) = (left.walk_frame(*a, spacing), right.walk_frame(*b, spacing));
            assert!(
                (a.0 - b.0).abs() < 1e-15 && (a.1 + b.1).abs() < 1e-15,
                "{a:?} {b:?}"
            );
        }
    }
    // Pose 6 stands on the right foot: the desired ZMP there is the right sole's centre.
    let n = w.spec().pose_samples();
    let d = right.walk_frame(right.desired[n[0]], spacing);
    assert!(
        d.0.abs() < 1e-12 && (d.1 + spacing / 2.0).abs() < 1e-12,
        "{d:?}"
    );
    // And the sensed ZMP of the right stance lies on the right of the midline in its pose 2.
    let mid = n[0] + n[1] / 2;
    assert!(right.walk_frame(right.zmp[mid], spacing).1 < 0.0);
    assert!(left.walk_frame(left.zmp[mid], spacing).1 > 0.0);
}

#[test]
fn a_walk_alternates_left_and_right_strides_each_starting_where_the_last_ended() {
    let w = Walker::new(WalkerSpec::default(), "default walker").unwrap();
    let spacing = w.spec().leg_spacing;
    let r = PostureRanges::default();
    let n0 = w.spec().pose_samples()[0];
    let o = WalkerObjective::single(w, r, 0.03, 1);
    let walk = o
        .walk(&untuned_cores(&r), 0.03, 4, &mut rng::worker(2), true)
        .unwrap();
    let sides: Vec<_> = walk.iter().map(|s| s.side).collect();
    assert_eq!(sides, [Side::Left, Side::Right, Side::Left, Side::Right]);
    for pair in walk.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        assert!(!a.fell, "the untuned cores at 3 cm");
        // Sideways the desired ZMP goes on where the last stride left it (between the feet),
        // one sample of pose 1's move to the new stance foot later; the feet start each stride
        // side by side (x is from the stance foot), so forward it starts at 0.
        let end = a.walk_frame(*a.desired.last().unwrap(), spacing);
        let start = b.walk_frame(b.desired[0], spacing);
        assert!(
            end.1.abs() < 1e-12 && (end.0 - 0.015).abs() < 1e-12,
            "{end:?}"
        );
        let one_sample = spacing / 2.0 / n0 as f64;
        let toward = if b.side == Side::Left { 1.0 } else { -1.0 };
        assert!((start.1 - toward * one_sample).abs() < 1e-12, "{start:?}");
        assert_eq!(start.0, 0.0);
    }
    // Without a fall every stride hands its state on.
    assert!(walk.iter().all(|s| s.end.is_some()));
}

fn ga_text() -> String {
    std::fs::read_to_string(root().join("experiments").join("walker-ga.toml")).unwrap()
}

#[test]
fn walker_ga_resumes_exactly_at_one_and_two_threads_and_scores_ordered_cores() {
    let mut exp = Experiment::parse_in(
        &ga_text(),
        "walker-ga.toml",
        Some(&root().join("experiments")),
    )
    .unwrap();
    exp.checkpoint.every_generations = 1;
    let whole = tempdir();
    let reference = run_to(&exp, whole.path(), 4, 2);
    let one = tempdir();
    assert_eq!(run_to(&exp, one.path(), 4, 1).digest, reference.digest);
    let part = tempdir();
    run_to(&exp, part.path(), 2, 1);
    assert_eq!(resume_to(part.path(), 4, 2).digest, reference.digest);
    // 16 strides at the start, 15 per generation (one elite): the budget the file states.
    let log = animat::plot::read_log(whole.path()).unwrap();
    let evals: Vec<f64> = log
        .iter()
        .map(|l| l["evaluations"].as_f64().unwrap())
        .collect();
    assert_eq!(evals, [16.0, 31.0, 46.0, 61.0, 76.0]);
    // The arena orders the cores as PGRL projects them before they act.
    let w = Walker::new(WalkerSpec::default(), "default walker").unwrap();
    let r = PostureRanges::default();
    let arena = WalkerCores::new(WalkerObjective::single(w, r, 0.09, 1));
    let messy = [
        0.003, -0.001, 0.0, 0.002, -0.004, -0.002, 0.001, 0.0, 0.003, 0.001,
    ];
    let ordered = WalkerCores::cores(&messy, &r);
    let a = arena.evaluate(&messy[..], &mut rng::worker(5)).unwrap();
    let b = arena
        .objective()
        .stride_cost(&ordered, 0, &mut rng::worker(5))
        .unwrap();
    assert_eq!(a, b);
    assert!(a > 0.0 && a.is_finite());
    assert!(arena.lower_is_better());
}

#[test]
fn bad_walker_ga_values_are_refused_naming_the_field() {
    let e = Experiment::parse(
        &ga_text().replace("step_length = 0.09", "step_length = -0.09"),
        "g.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("g.toml") && e.contains("walk.step_length") && e.contains("-0.09"),
        "{e}"
    );
    let e = Experiment::parse(
        &ga_text().replace("output = 0.06", "output = 0.0"),
        "g.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("posture.output"), "{e}");
    let e = Experiment::parse(
        &ga_text().replace("type = \"gaussian\"", "type = \"bit-flip\""),
        "g.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("mutation"), "{e}");
}
