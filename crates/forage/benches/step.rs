//! Benchmarks of the step at the paper's densities (`cargo bench`): one step of a swarm of
//! 1,000 and 100,000 robots per policy, sequential and, for the large swarm, on a 2-thread
//! pool. `forage bench` prints the README's table without this harness.

use forage::experiment::builtin;
use forage::policy::BuiltinPolicy;
use forage::rng::RunSeed;
use forage::sim::Sim;

fn main() {
    divan::main();
}

/// Steps `robots` robots running `policy`, one step per iteration, sequentially or on a pool.
fn bench_step(bencher: divan::Bencher, robots: usize, policy_name: &str, pool: Option<&rayon::ThreadPool>) {
    let scenario = builtin::at_paper_density(robots, 1_000_000, policy_name, 20);
    let variant = &scenario.variants[0];
    let policy = BuiltinPolicy::for_variant(variant);
    let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(1, 0));
    sim.step();
    bencher.counter(divan::counter::ItemsCount::new(robots)).bench_local(|| match pool {
        Some(pool) => sim.step_parallel(pool),
        None => sim.step(),
    });
}

#[divan::bench(args = ["history1", "history2", "ratio", "stochastic", "fixed"])]
fn step_1k(bencher: divan::Bencher, policy: &str) {
    bench_step(bencher, 1000, policy, None);
}

#[divan::bench(args = ["history1"], sample_count = 10)]
fn step_100k(bencher: divan::Bencher, policy: &str) {
    bench_step(bencher, 100_000, policy, None);
}

#[divan::bench(args = ["history1"], sample_count = 10)]
fn step_100k_2_threads(bencher: divan::Bencher, policy: &str) {
    // Invariant: a two-thread pool can always be built.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a 2-thread pool");
    bench_step(bencher, 100_000, policy, Some(&pool));
}
