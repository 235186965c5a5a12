//! `forage reproduce`: runs the paper's experiments, draws their figures, and writes
//! `REPRODUCTION.md` with each claim, the numbers behind it and a computed verdict, plus the
//! table of interpretation ablations. Each experiment is a job of the common runtime, with its
//! own unit store in `OUT/<id>/units/`, so Ctrl-C loses no finished run and `--resume` goes on.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};

use forage::experiment::builtin;
use forage::experiment::claims::{self, Assessment, ClaimError, EXPERIMENTS, Outcome};
use forage::experiment::job;
use forage::experiment::summary::Summary;
use forage::{RunResult, Scenario};

use crate::cli::args::ReproduceArgs;
use crate::cli::job::interrupt::{self, Interrupted};
use crate::cli::job::{self as runtime, guard, store};
use crate::cli::{UsageError, output};

/// The ablation is not a claim of the paper; it is run and tabulated after the experiments.
const ABLATION: &str = "ablation";

struct Done {
    id: String,
    scenario: Scenario,
    summary: Summary,
    results: Vec<Vec<RunResult>>,
}

pub fn execute_reproduce(args: &ReproduceArgs) -> Result<()> {
    let known: Vec<&str> = EXPERIMENTS.iter().map(|e| e.id).chain([ABLATION]).collect();
    for id in &args.ids {
        if !known.contains(&id.as_str()) {
            return Err(UsageError(format!(
                "no experiment is named `{id}`; the experiments are: {}",
                known.join(", ")
            ))
            .into());
        }
    }
    let ids: Vec<&str> = if args.ids.is_empty() {
        known.clone()
    } else {
        known.iter().copied().filter(|k| args.ids.iter().any(|i| i == k)).collect()
    };
    let mut ids = ids;
    // fig13's claim compares with fig3's even thresholds, so fig3 runs too.
    if ids.contains(&"fig13") && !ids.contains(&"fig3") {
        ids.insert(0, "fig3");
    }
    let mut scenarios = Vec::new();
    for id in &ids {
        let name = EXPERIMENTS.iter().find(|e| e.id == *id).map_or(*id, |e| e.scenario);
        // Invariant: every experiment names a built-in (tested in claims).
        let mut scenario = builtin::load(name).expect("experiments name built-ins")?;
        args.job.apply(&mut scenario);
        scenarios.push((id.to_string(), scenario));
    }
    let out_dir = args.job.out.clone().unwrap_or_else(|| PathBuf::from("forage-out/reproduce"));
    let threads = runtime::default_threads(args.job.threads);
    if !args.guards.force {
        for (_, scenario) in &scenarios {
            guard::check(scenario, threads, args.guards.max_output_gb, args.guards.max_memory_gb)?;
        }
    }
    std::fs::create_dir_all(&out_dir).map_err(|e| UsageError(format!("cannot create {}: {e}", out_dir.display())))?;
    // The report is rewritten only when every experiment is done.
    let report_path = out_dir.join(REPORT_FILE);
    if report_path.exists() {
        std::fs::remove_file(&report_path)?;
    }
    let pool = runtime::thread_pool(threads)?;
    let total: u64 = scenarios.iter().map(|(_, s)| s.runs * s.variants.len() as u64).sum();
    let progress = runtime::progress_bar(total, "reproduce", args.job.quiet);
    let started = Instant::now();
    let mut done = Vec::new();
    let keep_going = || !interrupt::requested();
    for (id, scenario) in scenarios {
        progress.set_message(id.clone());
        let dir = out_dir.join(&id);
        let ran = run_experiment(&id, &scenario, &dir, args, &pool, &progress, &keep_going);
        let (summary, results) = match ran {
            Ok(finished) => finished,
            Err(e) => {
                progress.finish_and_clear();
                return Err(e);
            }
        };
        done.push(Done { id, scenario, summary, results });
    }
    progress.finish_and_clear();
    // A claim that cannot be checked means a built-in and its checks disagree: a bug of forage,
    // not a verdict, so the command fails rather than print a report with a gap. The runs are
    // kept in each experiment's folder, so `--resume` after the fix reruns nothing.
    let report = report(&done)
        .with_context(|| format!("no {REPORT_FILE} was written; the runs are kept in {}", out_dir.display()))?;
    output::write_atomic(&out_dir, REPORT_FILE, |w| Ok(std::io::Write::write_all(w, report.as_bytes())?))?;
    if !args.job.quiet {
        println!("{}", verdict_lines(&done)?);
        println!(
            "ran {} experiments ({total} runs) in {:.1} s on {threads} threads; wrote {}",
            done.len(),
            started.elapsed().as_secs_f64(),
            report_path.display()
        );
    }
    Ok(())
}

/// The name of the report in the output folder.
const REPORT_FILE: &str = "REPRODUCTION.md";

/// Runs one experiment into `dir` (its units kept in `dir/units/`), or, when `--resume` finds
/// it finished there already, reads it back; returns its summary and results.
fn run_experiment(
    id: &str,
    scenario: &Scenario,
    dir: &std::path::Path,
    args: &ReproduceArgs,
    pool: &rayon::ThreadPool,
    progress: &indicatif::ProgressBar,
    keep_going: &dyn Fn() -> bool,
) -> Result<(Summary, Vec<Vec<RunResult>>)> {
    if args.resume {
        if let Ok((stored, results)) = output::load::load_job(dir) {
            if store::scenario_hash(&stored) == store::scenario_hash(scenario) {
                progress.inc(results.iter().map(|r| r.len() as u64).sum());
                return Ok((forage::experiment::summary::summarise(scenario, &results), results));
            }
        }
    }
    output::prepare_dir(dir)?;
    let store = store::store_dir(dir);
    runtime::open_store(&store, scenario, args.resume, true)?;
    let units = job::units(scenario);
    let hint = "run the same command with --resume to go on";
    let (results, _) = runtime::run_units(scenario, &units, &store, pool, progress, None, hint).map_err(|e| {
        if e.is::<Interrupted>() { anyhow::Error::new(Interrupted(format!("{e} (experiment {id})"))) } else { e }
    })?;
    let results = job::by_variant(scenario, results);
    let Ok((summary, _)) = output::write_job(dir, scenario, &results, keep_going)? else {
        return Err(Interrupted(format!(
            "interrupted while writing the outputs of {id}: its runs are kept in {}; no REPRODUCTION.md was \
             written; run the same command with --resume to go on",
            store.display()
        ))
        .into());
    };
    store::clear(&store)?;
    Ok((summary, results))
}

fn outcome(d: &Done) -> Outcome<'_> {
    Outcome { scenario: &d.scenario, summary: &d.summary, results: &d.results }
}

/// The assessment of every experiment but the ablation; fig13's compares with fig3, which
/// `execute_reproduce` runs whenever fig13 runs.
fn assessments(done: &[Done]) -> Result<Vec<(&Done, Assessment)>, ClaimError> {
    let reference = done.iter().find(|d| d.id == "fig3").map(outcome);
    done.iter()
        .filter(|d| d.id != ABLATION)
        .map(|d| Ok((d, claims::assess(&d.id, &outcome(d), reference.as_ref())?)))
        .collect()
}

fn verdict_lines(done: &[Done]) -> Result<String, ClaimError> {
    let mut out = String::new();
    for (d, assessment) in assessments(done)? {
        let _ = writeln!(out, "{:<12} {}", d.id, assessment.verdict.label());
    }
    Ok(out)
}

/// Embeds figure `name` of experiment `id`, by a path relative to the report.
fn figure(out: &mut String, id: &str, name: &str, caption: &str) {
    let _ = writeln!(out, "![{caption}]({id}/{name}.png)\n");
}

/// The report. It holds no timing, so the same runs give the same text.
fn report(done: &[Done]) -> Result<String, ClaimError> {
    let mut out = String::new();
    let _ = writeln!(out, "# Reproduction of Lee & Kim (2017) with forage\n");
    let _ = writeln!(
        out,
        "Generated by `forage reproduce`. Each section states the paper's claim (SPEC.md §6), the checks computed from \
         the runs, each with its numbers (mean ± sd over runs), and a verdict by one rule: **confirmed** when every check \
         holds, **not reproduced** when none does, **partly** otherwise. Words such as \"far more\" are read as fixed \
         factors (far more: ≥ {}×; tens of times: ≥ {}×; a share \"matches\" within {}), chosen before looking at \
         results. No parameter was tuned away from SPEC.md to make a claim pass. Figures show means with ± 1 sd bands; \
         dashed vertical lines mark demand changes.\n",
        claims::FAR_MORE,
        claims::TENS_OF_TIMES,
        claims::MATCH
    );
    let rows = assessments(done)?;
    let _ = writeln!(out, "| experiment | runs | verdict |\n|---|---|---|");
    for (d, a) in &rows {
        let title = EXPERIMENTS.iter().find(|e| e.id == d.id).map_or("", |e| e.title);
        let _ = writeln!(out, "| [{}](#{}) {title} | {} | **{}** |", d.id, d.id, d.scenario.runs, a.verdict.label());
    }
    let _ = writeln!(out);
    for (d, a) in &rows {
        let Some(experiment) = EXPERIMENTS.iter().find(|e| e.id == d.id) else { continue };
        let _ = writeln!(out, "## {}\n", d.id);
        let _ = writeln!(out, "**{}.** {}\n", experiment.title, d.scenario.description);
        let _ = writeln!(out, "*The paper:* {}\n", experiment.claim);
        let _ = writeln!(out, "*Verdict:* **{}**\n", a.verdict.label());
        for c in &a.checks {
            let _ = writeln!(out, "- {} {}", if c.holds { "✔" } else { "✘" }, c.text);
        }
        let _ = writeln!(out);
        if let Some(why) = discussion(&d.id) {
            let _ = writeln!(out, "{why}\n");
        }
        figure(&mut out, &d.id, "fig-foraging", "foraging and switches over time");
        figure(&mut out, &d.id, "fig-ratio", "red-robot share over time");
        if d.id == "fig4" {
            figure(&mut out, &d.id, "fig-robots", "per-robot foraging and switches");
        }
        if d.scenario.sweeps.len() == 1 {
            figure(&mut out, &d.id, "fig-sweep", "measures against the swept value");
        }
    }
    if let Some(ablation) = done.iter().find(|d| d.id == ABLATION) {
        ablation_section(&mut out, ablation);
    }
    Ok(out)
}

/// Where our simulator and the paper may part, the likely reason. Written from the model's
/// design; the numbers above are what decide the verdicts.
fn discussion(id: &str) -> Option<&'static str> {
    match id {
        "fig3" | "fig7" | "fig13" => Some(
            "*Why it may differ:* the paper's \"Ratio ≫ History1\" is the SPEC's open question. In this simulator a robot \
             approaches and grips pucks of its own colour, so the pucks it sees are biased toward its own task, and the \
             ratio model (with the SPEC's default proportional switching, probability |p̂ − r̂|) damps many switches. The \
             ablation below shows how the gap depends on the ratio model's options.",
        ),
        "fig5" => Some(
            "*Why it may differ:* convergence and overshoot are read off the mean curve over runs, after each change of \
             demand; with 20 robots the curves are noisy at the 0.05 level used to call a share matched.",
        ),
        _ => None,
    }
}

fn ablation_section(out: &mut String, d: &Done) {
    let _ = writeln!(out, "## ablation\n");
    let _ = writeln!(
        out,
        "Every place where SPEC.md had to choose, rerun on fig3's schedule ({} runs each). Switches per decision \
         normalise for options that observe more often. \"error\" is the mean over phases of |red-robot share − red \
         puck share|. The last columns say whether fig3's two switch claims hold under the option.\n",
        d.scenario.runs
    );
    let summary = &d.summary;
    let find = |name: &str| summary.variants.iter().find(|v| v.name == name);
    let per_decision =
        |name: &str| find(name).map_or(f64::NAN, |v| v.total.switches.mean / v.total.decisions.mean.max(1.0));
    let options: Vec<(&str, String)> = vec![
        ("baseline (SPEC defaults)", String::new()),
        ("vision_clock = steps", " clock=steps".into()),
        ("puck_wall_margin_m = 0", " margin=0".into()),
        ("ir_noise_sd_m = 0", " ir_noise=0".into()),
        ("turn_noise_sd_deg = 0", " turn_noise=0".into()),
    ];
    let _ = writeln!(
        out,
        "| option | switches H1 / H2 / Ratio | per decision H1 / H2 / Ratio | error H1 / H2 / Ratio | foraged H1 / H2 / Ratio | H2 < H1 | Ratio ≥ {}× H1 |\n|---|---|---|---|---|---|---|",
        claims::FAR_MORE
    );
    for (label, suffix) in &options {
        let names = ["History1", "History2", "Ratio"].map(|b| format!("{b}{suffix}"));
        let Some(vs) = names.iter().map(|n| find(n)).collect::<Option<Vec<_>>>() else { continue };
        let sw: Vec<f64> = vs.iter().map(|v| v.total.switches.mean).collect();
        let _ = writeln!(
            out,
            "| {label} | {:.0} / {:.0} / {:.0} | {:.4} / {:.4} / {:.4} | {:.3} / {:.3} / {:.3} | {:.0} / {:.0} / {:.0} | {} | {} ({:.1}×) |",
            sw[0],
            sw[1],
            sw[2],
            per_decision(&names[0]),
            per_decision(&names[1]),
            per_decision(&names[2]),
            claims::share_error(vs[0]),
            claims::share_error(vs[1]),
            claims::share_error(vs[2]),
            vs[0].total.foraged_red.mean + vs[0].total.foraged_green.mean,
            vs[1].total.foraged_red.mean + vs[1].total.foraged_green.mean,
            vs[2].total.foraged_red.mean + vs[2].total.foraged_green.mean,
            if sw[1] < sw[0] { "yes" } else { "no" },
            if sw[2] >= claims::FAR_MORE * sw[0] { "yes" } else { "no" },
            sw[2] / sw[0].max(1e-9)
        );
    }
    let _ = writeln!(out, "\nThe ratio model's options, crossed (History1 of the baseline for comparison):\n");
    let _ = writeln!(
        out,
        "| ratio_history / ratio_switch | switches | per decision | error | Ratio / History1 |\n|---|---|---|---|---|"
    );
    let h1 = find("History1").map_or(f64::NAN, |v| v.total.switches.mean);
    for (label, name) in [
        ("shared / proportional (default)", "Ratio"),
        ("shared / always", "Ratio always"),
        ("separate / proportional", "Ratio separate"),
        ("separate / always", "Ratio separate always"),
    ] {
        let Some(v) = find(name) else { continue };
        let _ = writeln!(
            out,
            "| {label} | {:.0} ± {:.0} | {:.4} | {:.3} | {:.1}× |",
            v.total.switches.mean,
            v.total.switches.sd,
            per_decision(name),
            claims::share_error(v),
            v.total.switches.mean / h1.max(1e-9)
        );
    }
    let _ = writeln!(out);
    figure(out, &d.id, "fig-foraging", "ablation: foraging and switches");
}
