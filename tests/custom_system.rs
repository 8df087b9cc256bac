//! A system defined here, outside the crate, gets what a built-in one gets through the driver's
//! registry: experiment files, a run, a resume after the run was killed between checkpoints,
//! inspect, pictures, many seeds and compare, with the digests of an uninterrupted run.

mod common;

use animat::driver::compare::{CompareOptions, Method, compare};
use animat::driver::{self, Registry, RunOptions, SeedsOptions};
use animat::prelude::*;
use animat::system::{Cost, ProblemType, Src, System};
use serde::{Deserialize, Serialize};

/// Leading ones: the number of ones before the first zero (a harder OneMax).
struct LeadingOnes {
    bits: usize,
}

impl Arena<[u64]> for LeadingOnes {
    fn evaluate<R: Rng + ?Sized>(&self, words: &[u64], _rng: &mut R) -> Result<f64, ArenaError> {
        let mut n = 0;
        for w in words {
            let ones = w.trailing_ones() as usize;
            n += ones;
            if ones < 64 {
                break;
            }
        }
        Ok(n.min(self.bits) as f64)
    }
}

/// Bit strings of a given length: random start, one-point crossover, flips at 1/length.
struct Bits(usize);

impl Breeder for Bits {
    type Genome = BitString;
    fn random<R: Rng + ?Sized>(&self, rng: &mut R) -> BitString {
        BitString::random(self.0, rng)
    }
    fn crossover<R: Rng + ?Sized>(&self, a: &mut BitString, b: &mut BitString, rng: &mut R) {
        OnePoint.crossover(a, b, rng);
    }
    fn mutate<R: Rng + ?Sized>(&self, g: &mut BitString, rng: &mut R) {
        BitFlip::new(1.0 / self.0 as f64).mutate(g, rng);
    }
}

/// `[problem] type = "leading-ones"` and `[search]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct LeadingConfig {
    problem: ProblemType,
    search: Search,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Search {
    bits: usize,
    population: usize,
}

struct LeadingOnesGa;

impl System for LeadingOnesGa {
    const KIND: &'static str = "leading-ones";
    const ABOUT: &'static str = "the GA on leading ones, [search]";
    type Config = LeadingConfig;
    type Evolver = Ga<LeadingOnes, Bits>;

    fn check(c: &LeadingConfig, src: &Src<'_>) -> animat::Result<()> {
        if !(2..=4096).contains(&c.search.bits) {
            return Err(src.field("search", "bits", c.search.bits, "from 2 to 4096"));
        }
        if !(4..=1000).contains(&c.search.population) {
            return Err(src.field(
                "search",
                "population",
                c.search.population,
                "from 4 to 1000",
            ));
        }
        Ok(())
    }

    fn cost(c: &LeadingConfig) -> animat::Result<Cost> {
        let (pop, bits) = (c.search.population as f64, c.search.bits as f64);
        Ok(Cost::of(
            &[("search.population", pop), ("search.bits", bits)],
            3.0 * pop * bits / 8.0,
        ))
    }

    fn evolver(c: &LeadingConfig) -> animat::Result<Self::Evolver> {
        let params = GaParams {
            population: c.search.population,
            ..GaParams::default()
        };
        Ga::new(
            params,
            LeadingOnes {
                bits: c.search.bits,
            },
            Bits(c.search.bits),
        )
    }
}

const TEXT: &str = r#"
name = "leading"
seed = 5
generations = 30

[problem]
type = "leading-ones"

[search]
bits = 40
population = 24

[checkpoint]
every_generations = 5
keep = 10
"#;

fn registry() -> Registry {
    Registry::builtin().with::<LeadingOnesGa>()
}

fn opts(generations: u64) -> RunOptions {
    RunOptions {
        generations: Some(generations),
        ..RunOptions::default()
    }
}

#[test]
fn a_users_system_runs_resumes_after_a_kill_inspects_and_plots() {
    let registry = registry();
    let t = common::tempdir();
    let exp = registry.parse(TEXT, "leading.toml", None).unwrap();
    assert_eq!(exp.kind(), "leading-ones");

    let whole = driver::start(&exp, &t.path().join("whole"), &opts(30)).unwrap();
    assert_eq!(whole.generation, 30);

    // Killed after generation 17: the checkpoints of 5, 10 and 15 are on disk, the log ran on
    // past the last of them, and the end-of-run checkpoint was never written.
    let killed = t.path().join("killed");
    driver::start(&exp, &killed, &opts(17)).unwrap();
    let ckpts = killed.join("checkpoints");
    std::fs::remove_file(ckpts.join(animat::checkpoint::file_name(17))).unwrap();
    let resumed = driver::resume(&registry, &killed, &opts(30)).unwrap();
    assert_eq!(resumed.resumed_from, Some(15));
    assert_eq!(resumed.digest, whole.digest, "resumed = uninterrupted");
    assert_eq!(
        common::log_without_seconds(&killed),
        common::log_without_seconds(&t.path().join("whole")),
        "the same log, line for line"
    );
    assert_eq!(
        std::fs::read_to_string(killed.join("best.json")).unwrap(),
        std::fs::read_to_string(t.path().join("whole/best.json")).unwrap()
    );

    let seen = driver::inspect(&registry, &killed).unwrap();
    assert_eq!(seen.digest, whole.digest);
    assert_eq!(seen.header.kind, "leading-ones");
    assert!(seen.decoded, "inspect decoded it as the system's state");

    let pictures = driver::pictures(&registry, &killed).unwrap();
    assert!(pictures.iter().any(|p| p.ends_with("fitness.png")));
    assert!(pictures.iter().all(|p| p.is_file()));

    // A registry without the system says which kind it does not know, and loses nothing.
    let e = driver::resume(&Registry::builtin(), &killed, &opts(40))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("leading-ones") && e.contains("unknown problem type"),
        "{e}"
    );
    assert_eq!(
        driver::inspect(&registry, &killed).unwrap().digest,
        whole.digest
    );

    // A second start into the folder is refused as a variant a caller can match.
    let again = driver::start(&exp, &killed, &opts(30));
    assert!(matches!(
        again,
        Err(animat::Error::RunFolderOccupied { .. })
    ));
}

#[test]
fn a_users_system_runs_over_seeds_and_compares() {
    let registry = registry();
    let t = common::tempdir();
    let file = t.path().join("leading.toml");
    std::fs::write(&file, TEXT).unwrap();
    let exp = registry.load(&file).unwrap();
    let seeds = driver::seeds(
        &exp,
        &t.path().join("seeds"),
        &SeedsOptions {
            seeds: vec![1, 2, 3],
            generations: Some(12),
            ..SeedsOptions::default()
        },
    )
    .unwrap();
    assert_eq!(seeds.runs.len(), 3);
    assert!(t.path().join("seeds/summary.csv").is_file());
    // Each seed's run is the run of that seed alone.
    let mut one = exp.clone();
    one.seed = 2;
    let alone = driver::start(&one, &t.path().join("alone"), &opts(12)).unwrap();
    let (_, of_2) = seeds.runs.iter().find(|(s, _)| *s == 2).unwrap();
    assert_eq!(of_2.digest, alone.digest);

    // compare reads the experiment file through the registry and runs it over the seeds.
    let method = Method::parse(&registry, &format!("mine={}", file.display())).unwrap();
    let out = t.path().join("compare");
    let c = compare(
        &registry,
        &[method],
        &CompareOptions {
            metrics: vec!["best".into()],
            x_scale: 1.0,
            x_label: "generation".into(),
            title: None,
            per_step: false,
            at: Vec::new(),
            each_end: false,
            runs: SeedsOptions {
                seeds: vec![1, 2],
                generations: Some(8),
                ..SeedsOptions::default()
            },
        },
        &out,
        |_| {},
    )
    .unwrap();
    assert!(c.files.iter().any(|f| f.ends_with("compare-best.png")));
    assert_eq!(c.rows.len(), 1);
    assert_eq!(c.rows[0].2.len(), 9, "generations 0 to 8");
    // Without the system in the registry, the file is refused naming its kind.
    let e = Method::parse(&Registry::builtin(), &file.display().to_string()).unwrap_err();
    assert!(e.to_string().contains("leading-ones"), "{e}");
}

#[test]
fn a_users_system_is_checked_like_a_built_in_one() {
    let bad = TEXT.replace("bits = 40", "bits = 1");
    let e = registry().parse(&bad, "leading.toml", None).unwrap_err();
    match &e {
        animat::Error::Config {
            file,
            field,
            line,
            value,
            ..
        } => {
            assert_eq!(file, "leading.toml");
            assert_eq!(field.as_deref(), Some("search.bits"));
            assert_eq!(*line, Some(10));
            assert_eq!(value.as_deref(), Some("1"));
        }
        other => panic!("not a configuration error: {other}"),
    }
    let unknown = TEXT.replace("[search]", "[search]\nspeed = 3");
    let e = registry()
        .parse(&unknown, "leading.toml", None)
        .unwrap_err();
    assert!(e.to_string().contains("speed"), "{e}");
    let e = registry()
        .parse(
            &format!("{TEXT}\n[islands]\ncount = 2\nevery = 1\nmigrants = 1\n"),
            "leading.toml",
            None,
        )
        .unwrap_err();
    assert!(e.to_string().contains("cannot run as islands"), "{e}");
}
