//! The decision logic alone (the non-spatial reference, docs/model.md §7.2): every observation is one puck
//! colour drawn independently with the true red share, no arena. Prints the red-robot share,
//! its spread and the switch rate of History1, History2 and the stochastic policy, beside
//! the mean-field prediction. `cargo run --release --example nonspatial`.

use forage::experiment::meanfield::history1_red_share;
use forage::experiment::nonspatial::{self, NonSpatial};
use forage::model::scenario::{Rule, ThresholdScheme, Weights};
use forage::policy::{History1, History2, Policy, Stochastic};
use forage::rng::RunSeed;

fn row<P: Policy>(name: &str, policy: &P, p: f64) {
    let settings = NonSpatial {
        n_robots: 20,
        history_length: 20,
        thresholds: ThresholdScheme::Even,
        rule: Rule::default(),
        shares: vec![p, 1.0 - p],
        warmup: 200,
        observations: 50_000,
    };
    let stats = nonspatial::run(&settings, policy, RunSeed(1));
    println!(
        "{name:<11} {p:>4.1}  {:>9.4}  {:>9.4}  {:>8.4}  {:>10.4}",
        stats.red_share_mean(),
        history1_red_share(p, 20, 20),
        stats.red_share_sd(),
        stats.switches_per_observation
    );
}

fn main() {
    println!("M = L = 20, even thresholds, 50,000 observations per robot after 200 of warm-up");
    println!("policy         p  red share  mean-field  sd share  switches/obs");
    let rule = Rule::default();
    let h1 = History1 { weights: Weights::Uniform, rule };
    let h2 = History2 { weights: Weights::Uniform, estimate_weights: Weights::Uniform, rule };
    for p in [0.1, 0.3, 0.5, 0.8] {
        row("History1", &h1, p);
        row("History2", &h2, p);
        row("Stochastic", &Stochastic, p);
    }
}
