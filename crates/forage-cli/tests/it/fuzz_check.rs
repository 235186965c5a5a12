//! The property the scenario fuzz target checks (`fuzz/fuzz_targets/scenario.rs` includes
//! this file), and the regression test that replays the committed corpus and every crash found
//! (`fuzz/corpus/scenario/`, `fuzz/regressions/`) in the normal test suite.

use forage::policy::BuiltinPolicy;
use forage::rng::RunSeed;
use forage::{Sim, config};

/// Steps run per variant: enough to sense, act and observe, few enough for a fuzzer.
const STEPS: u64 = 5;
/// Larger worlds are only parsed, not run: the fuzzer looks for panics, not for slow inputs.
const MAX_ROBOTS: usize = 2_000;
const MAX_PUCKS: usize = 5_000;
const MAX_HISTORY_ENTRIES: usize = 1_000_000;

/// Panics when `text` breaks a property: a refused scenario must say where; an accepted one
/// must round-trip through `to_toml` and run without panicking, its measures sane.
pub fn check(text: &str) {
    let scenario = match config::parse(text, "fuzz") {
        Ok(s) => s,
        Err(e) => {
            assert!(e.origin == "fuzz" && !e.message.is_empty(), "an error says what is wrong: {e:?}");
            return;
        }
    };
    let written = config::to_toml(&scenario);
    let again =
        config::parse(&written, "fuzz").unwrap_or_else(|e| panic!("the resolved file must parse: {e}\n{written}"));
    assert!(again == scenario, "the resolved file must give the same scenario:\n{written}");
    for variant in scenario.variants.iter().take(4) {
        let world = &variant.world;
        if world.robots > MAX_ROBOTS
            || world.pucks > MAX_PUCKS
            || world.robots.saturating_mul(variant.history_length) > MAX_HISTORY_ENTRIES
        {
            continue;
        }
        let policy = BuiltinPolicy::for_variant(variant);
        let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(scenario.seed, 0));
        for _ in 0..variant.total_steps().min(STEPS) {
            sim.step();
            let m = sim.measures();
            assert!(m.puck_share[0].is_finite() && m.task_robots[0] as usize <= world.robots);
            assert!(sim.robot_positions().iter().all(|p| p.is_finite()));
        }
    }
}

#[test]
fn the_fuzz_corpus_and_regressions_pass_the_fuzz_property() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut checked = 0;
    for folder in ["corpus/scenario", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(folder)) else { continue };
        let mut paths: Vec<_> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
        paths.sort();
        for path in paths {
            let bytes = std::fs::read(&path).unwrap();
            if let Ok(text) = std::str::from_utf8(&bytes) {
                let outcome = std::panic::catch_unwind(|| check(text));
                assert!(outcome.is_ok(), "{} breaks the fuzz property", path.display());
            }
            checked += 1;
        }
    }
    assert!(checked >= 15, "the committed corpus is there ({checked} files)");
}
