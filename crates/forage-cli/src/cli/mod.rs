//! The imperative shell: the dispatch of each subcommand, and how an error becomes a message
//! and an exit code (0 done, 1 failed, 2 bad usage or input, 130 interrupted).

mod args;
mod bench;
mod beyond;
mod job;
mod lab;
mod merge;
mod output;
mod replay;
mod reproduce;
mod run;
mod slurm;
mod source;

use anyhow::Context as _;
pub use args::Args;
use args::Command;
pub use job::interrupt;

/// `n` and the noun for it, singular for one: "1 run", "2 runs".
pub fn count(n: impl Into<u64>, one: &str, many: &str) -> String {
    let n = n.into();
    format!("{n} {}", if n == 1 { one } else { many })
}

/// An error in what the user asked for (arguments or scenario): exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

pub fn execute(args: Args) -> anyhow::Result<()> {
    if matches!(args.command, Command::Run(_) | Command::Reproduce(_) | Command::Merge(_) | Command::Bench(_)) {
        interrupt::install();
    }
    match args.command {
        Command::Run(run_args) => run::execute_run(&run_args),
        Command::Reproduce(reproduce_args) => reproduce::execute_reproduce(&reproduce_args),
        Command::Merge(merge_args) => {
            merge::merge(&merge_args.out, &merge_args.shards, merge_args.quiet, merge_args.force, merge_args.format)
        }
        Command::Slurm(slurm_args) => slurm::execute_slurm(&slurm_args),
        Command::Scenarios => {
            for name in forage::experiment::builtin::names() {
                let description = match forage::experiment::builtin::load(name) {
                    Some(Ok(s)) => s.description,
                    _ => String::from("(does not parse)"),
                };
                println!("{name:<14} {description}");
            }
            Ok(())
        }
        Command::Plot { dir } => {
            let (scenario, results) = output::load::load_job(&dir, output::load::Phases::Optional)?;
            let summary = forage::experiment::summary::summarise(&scenario, &results);
            let mut staged = output::Staged::new(&dir);
            output::plot::draw_all(&mut staged, &scenario, &results, &summary)?;
            for path in staged.commit()? {
                println!("wrote {}", path.display());
            }
            Ok(())
        }
        Command::Show { scenario } => {
            let loaded = source::load(&scenario)?;
            print!("{}", forage::config::annotated_toml(&loaded));
            Ok(())
        }
        Command::View(view_args) => replay::view::execute_view(&view_args),
        Command::Bench(bench_args) => bench::execute_bench(&bench_args),
        Command::Lab(lab_args) => lab::execute_lab(&lab_args),
        Command::Completions { shell } => {
            let shell = match shell {
                args::Shell::Bash => clap_complete::Shell::Bash,
                args::Shell::Zsh => clap_complete::Shell::Zsh,
                args::Shell::Fish => clap_complete::Shell::Fish,
            };
            let mut command = <Args as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut command, "forage", &mut std::io::stdout().lock());
            Ok(())
        }
        Command::Man => {
            let page = clap_mangen::Man::new(<Args as clap::CommandFactory>::command());
            page.render(&mut std::io::stdout().lock()).context("writing the man page")?;
            Ok(())
        }
    }
}

/// The message printed for an error: its chain, outermost first.
pub fn describe(error: &anyhow::Error) -> String {
    let mut text = error.to_string();
    for cause in error.chain().skip(1) {
        text.push_str(&format!(": {cause}"));
    }
    text
}

pub fn exit_code(error: &anyhow::Error) -> u8 {
    if error.chain().any(|e| e.is::<interrupt::Interrupted>()) {
        return interrupt::EXIT_CODE;
    }
    let usage = error.chain().any(|e| e.is::<UsageError>() || e.is::<forage::ScenarioError>());
    if usage { 2 } else { 1 }
}
