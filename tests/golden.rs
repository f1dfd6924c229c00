//! Harmony Search results pinned bit for bit: the intervals each case gave before the core
//! was layered (Fitness trait, termination reasons), recorded from the Python API of that
//! build. Any change of these bits changes every user's results for a seed; it must be
//! deliberate, and announced.

use hstraj::paper::paper_problem;
use hstraj::{harmony_search, ConstraintHandling, Control, HarmonyConfig, Objective, Problem, Variant};

fn bits(h: &[f64]) -> Vec<u64> {
    h.iter().map(|x| x.to_bits()).collect()
}

fn run(config: HarmonyConfig, constraints: ConstraintHandling) -> Vec<u64> {
    bits(&harmony_search(&paper_problem(), &config, constraints, &Control::default()).unwrap().intervals)
}

#[test]
fn default_search_seeds_0_to_4_are_bit_identical() {
    let expected: [[u64; 5]; 5] = [
        [0x3fe74968c49c8827, 0x4001489636c26863, 0x4007ad7f15d04136, 0x3ffcbcc7005921bf, 0x3fec624833a368f7],
        [0x3fe74968b8a4ddc7, 0x400148963dea0cd7, 0x4007ad7f10383840, 0x3ffcbcc7120560b7, 0x3fec62482edf3778],
        [0x3fe74968bd6c354f, 0x400148963925ce88, 0x4007ad7f17ccc92b, 0x3ffcbcc6fd4a612d, 0x3fec6248415aa9ca],
        [0x3fe74968c6c4c9e2, 0x40014896430e9ec0, 0x4007ad7f0317eec8, 0x3ffcbcc7248ac815, 0x3fec624811f1e5c7],
        [0x3fe74968d18982c3, 0x400148962b3308ba, 0x4007ad7f21fdc4ee, 0x3ffcbcc6fec9f192, 0x3fec62482e6da8fd],
    ];
    for (seed, want) in expected.iter().enumerate() {
        let config = HarmonyConfig { seed: seed as u64, ..HarmonyConfig::default() };
        assert_eq!(run(config, ConstraintHandling::TimeScaling), want.to_vec(), "seed {seed}");
    }
}

#[test]
fn variants_penalty_and_small_memory_are_bit_identical() {
    let short = HarmonyConfig { iterations: 20_000, ..HarmonyConfig::default() };
    let cases: [(&str, HarmonyConfig, ConstraintHandling, [u64; 5]); 4] = [
        (
            "classic",
            HarmonyConfig { variant: Variant::Classic, ..short.clone() },
            ConstraintHandling::TimeScaling,
            [0x3fe7748fdb48df1a, 0x4001434a332583fd, 0x4007ae08f977ceed, 0x3ffcbb0f47a5baf8, 0x3fec7327084a7655],
        ),
        (
            "gbest",
            HarmonyConfig { variant: Variant::GlobalBest, ..short.clone() },
            ConstraintHandling::TimeScaling,
            [0x3febcbae7cf469ea, 0x3ffd1b883ef5d4dd, 0x400a8f722d3ed316, 0x3ffd1b883ef5d4dd, 0x3febcbae7cf469ea],
        ),
        (
            "penalty",
            HarmonyConfig { lower: 0.1, upper: 5.0, ..short.clone() },
            ConstraintHandling::Penalty { weight: 1000.0 },
            [0x3fe8a64674cf98ac, 0x3fffeddb88697b76, 0x40093287c521a0e5, 0x3ffc3049d8a0ccb4, 0x3fec8163ef5cfcb5],
        ),
        (
            "hms1",
            HarmonyConfig { hms: 1, ..short.clone() },
            ConstraintHandling::TimeScaling,
            [0x3fe7494463b61c53, 0x400148bafe9afd40, 0x4007ad506b378817, 0x3ffcbd0b5c2572a4, 0x3fec621f839135cd],
        ),
    ];
    for (name, config, constraints, want) in cases {
        assert_eq!(run(config, constraints), want.to_vec(), "{name}");
    }
}

#[test]
fn position_limits_and_the_time_jerk_objective_are_bit_identical() {
    let paper = paper_problem();
    let (lower, upper): (Vec<f64>, Vec<f64>) = (0..6)
        .map(|j| {
            let w = paper.joint_waypoints(j);
            (
                w.iter().cloned().fold(f64::INFINITY, f64::min) - 5.0,
                w.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 5.0,
            )
        })
        .unzip();
    let limited = paper_problem().with_position_limits(&lower, &upper).unwrap();
    let jerk = paper_problem().with_objective(Objective { time_weight: 1.0, jerk_weight: 0.01 }).unwrap();
    let config = HarmonyConfig { iterations: 20_000, ..HarmonyConfig::default() };
    let cases: [(&str, Problem, [u64; 5]); 2] = [
        (
            "limits",
            limited,
            [0x3fe47b8b9d1268e8, 0x40047a465316173d, 0x400423272a08ce5e, 0x400149683cd1918f, 0x3fe95cfbb85702ce],
        ),
        (
            "jerk",
            jerk,
            [0x3ff81bdc2bf5bab6, 0x401359dc1e5ddaeb, 0x4014598d77061d34, 0x40125474353fe9dc, 0x3ff71145bcc4e1e8],
        ),
    ];
    for (name, problem, want) in cases {
        let r = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
        assert_eq!(bits(&r.intervals), want.to_vec(), "{name}");
    }
}
