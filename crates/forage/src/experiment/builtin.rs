//! The scenarios compiled into the binary, by name. Their sources live in `scenarios/`.

use crate::config::{self, ScenarioError};
use crate::model::scenario::Scenario;

/// (name, TOML source) of every built-in scenario, in the order `forage scenarios` lists them.
pub const BUILTINS: &[(&str, &str)] = &[
    ("fig3", include_str!("../../scenarios/fig3.toml")),
    ("fig4", include_str!("../../scenarios/fig4.toml")),
    ("fig5", include_str!("../../scenarios/fig5.toml")),
    ("fig6", include_str!("../../scenarios/fig6.toml")),
    ("fig7", include_str!("../../scenarios/fig7.toml")),
    ("fig8", include_str!("../../scenarios/fig8.toml")),
    ("fig9", include_str!("../../scenarios/fig9.toml")),
    ("fig10", include_str!("../../scenarios/fig10.toml")),
    ("fig11", include_str!("../../scenarios/fig11.toml")),
    ("fig12", include_str!("../../scenarios/fig12.toml")),
    ("fig13", include_str!("../../scenarios/fig13.toml")),
    ("fig14", include_str!("../../scenarios/fig14.toml")),
    ("fig15", include_str!("../../scenarios/fig15.toml")),
    ("switch-cost", include_str!("../../scenarios/switch-cost.toml")),
    ("ablation", include_str!("../../scenarios/ablation.toml")),
    ("tasks3", include_str!("../../scenarios/tasks3.toml")),
    ("response", include_str!("../../scenarios/response.toml")),
    ("specialisation", include_str!("../../scenarios/specialisation.toml")),
    ("removal", include_str!("../../scenarios/removal.toml")),
    ("scale-10k", include_str!("../../scenarios/scale-10k.toml")),
    ("scale-100k", include_str!("../../scenarios/scale-100k.toml")),
    ("scale-1m", include_str!("../../scenarios/scale-1m.toml")),
];

/// A one-variant, one-phase scenario of `robots` robots at the paper's densities (20 robots
/// and 50 pucks per 315 m², the arena's area scaled with the robot count), running `policy`
/// (a policy name of the scenario format) with L = `history_length` for `steps` steps: the
/// workload of `forage bench` and of the benchmarks. The stochastic and fixed policies keep no
/// history, so a scenario may not give them a length: theirs is the default, 20. Invariant:
/// robots ≥ 1, steps ≥ 1, and `policy` is a built-in policy's name.
pub fn at_paper_density(robots: usize, steps: u64, policy: &str, history_length: usize) -> Scenario {
    let area_m2 = 315.0 * robots as f64 / 20.0;
    let pucks = (50 * robots).div_ceil(20);
    let history = match policy {
        "stochastic" | "fixed" => String::new(),
        _ => format!("history_length = {history_length}\n"),
    };
    let text = format!(
        "name = \"density-{robots}\"\ndescription = \"{robots} robots at the paper's densities\"\nruns = 1\n\
         [world]\narena_area_m2 = {area_m2:?}\nrobots = {robots}\npucks = {pucks}\n\
         [[phase]]\nsteps = {steps}\nred_fraction = 0.3\n\
         [[variant]]\nname = \"{policy}\"\npolicy = \"{policy}\"\n{history}"
    );
    config::parse(&text, "paper density").unwrap_or_else(|e| panic!("a paper-density scenario must be valid: {e}"))
}

/// The names of the built-ins.
pub fn names() -> impl Iterator<Item = &'static str> {
    BUILTINS.iter().map(|(name, _)| *name)
}

/// The TOML source of built-in `name`.
pub fn source(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}

/// Built-in `name`, parsed; `None` when there is no such built-in.
pub fn load(name: &str) -> Option<Result<Scenario, ScenarioError>> {
    source(name).map(|text| config::parse(text, &format!("built-in {name}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_parses_and_is_named_after_itself() {
        for (name, _) in BUILTINS {
            let scenario = load(name).unwrap().unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(&scenario.name, name);
            assert!(!scenario.description.is_empty(), "{name} needs a description");
        }
    }

    #[test]
    fn paper_density_scales_the_arena_with_the_swarm() {
        let s = at_paper_density(1000, 5, "history2", 20);
        assert_eq!((s.world.robots, s.world.pucks, s.world.arena_area_m2), (1000, 2500, 15750.0));
        assert_eq!(s.variants.len(), 1);
        assert_eq!(s.variants[0].history_length, 20);
    }

    #[test]
    fn fig3_is_the_papers_main_experiment() {
        let s = load("fig3").unwrap().unwrap();
        let names: Vec<&str> = s.variants.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["History1", "History2", "Ratio"]);
        assert_eq!(s.runs, 20);
        let schedule: Vec<(u64, f64)> = s.phases.iter().map(|p| (p.steps, p.red_fraction())).collect();
        assert_eq!(schedule, [(1000, 0.3), (1000, 0.8), (1000, 0.5)]);
    }
}
