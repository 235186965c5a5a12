//! `forage reproduce`: runs the paper's experiments, draws their figures, and writes
//! `REPRODUCTION.md` with each claim, the numbers behind it and a computed verdict, plus the
//! table of interpretation ablations and the experiments beyond the paper (`cli::beyond`). Each experiment is a job of the common runtime, with its
//! own unit store in `OUT/<id>/units/`, so Ctrl-C loses no finished run and `--resume` goes on;
//! a run that an earlier experiment already made is taken from it (`job::shared`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};

use forage::experiment::builtin;
use forage::experiment::claims::{self, Assessment, ClaimError, EXPERIMENTS, Estimate, Finding, Outcome};
use forage::experiment::job;
use forage::experiment::summary::{Stat, Summary};
use forage::{RunResult, Scenario};

use crate::cli::args::ReproduceArgs;
use crate::cli::beyond::{self, BEYOND};
use crate::cli::job::interrupt::{self, Interrupted};
use crate::cli::job::shared::SharedRuns;
use crate::cli::job::{self as runtime, guard, store};
use crate::cli::output::figure;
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
    let known: Vec<&str> =
        EXPERIMENTS.iter().map(|e| e.id).chain([ABLATION]).chain(BEYOND.iter().map(|(id, _)| *id)).collect();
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
        args.job.apply(&mut scenario)?;
        scenarios.push((id.to_string(), scenario));
    }
    let out_dir = args.job.out.clone().unwrap_or_else(|| PathBuf::from("forage-out/reproduce"));
    let threads = runtime::default_threads(args.job.threads);
    if !args.guards.force {
        for (_, scenario) in &scenarios {
            guard::check(scenario, threads, args.guards.max_output_gb, args.guards.max_memory_gb)?;
        }
    }
    announce_time(args, &scenarios, threads)?;
    // The folder holds the report and one subfolder per experiment, which stay forage's
    // (listed in its manifest) from the start, so that an interrupted reproduction resumes.
    // It holds exactly the experiments its report is about: those of an earlier reproduction
    // that this one does not run go (checked before anything is removed).
    let entries: Vec<String> = scenarios.iter().map(|(id, _)| format!("{id}/")).collect();
    let stale = stale_experiments(&out_dir, &entries, args.guards.force)?;
    let mut owned = output::prepare_dir(&out_dir, args.guards.force)?;
    for dir in &stale {
        remove_experiment(dir)?;
    }
    owned.retain(|entry| entries.contains(entry));
    for entry in entries {
        if !owned.contains(&entry) {
            owned.push(entry);
        }
    }
    output::write_manifest(&out_dir, &owned)?;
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
    let mut shared = SharedRuns::plan(scenarios.iter().map(|(_, s)| s));
    for (id, scenario) in scenarios {
        progress.set_message(id.clone());
        let dir = out_dir.join(&id);
        let ran = run_experiment(&id, &scenario, &dir, args, &pool, &progress, &shared);
        let (summary, results) = match ran {
            Ok(finished) => finished,
            Err(e) => {
                progress.finish_and_clear();
                return Err(e);
            }
        };
        shared.finished(&scenario, &results);
        done.push(Done { id, scenario, summary, results });
    }
    progress.finish_and_clear();
    // A claim that cannot be checked means a built-in and its checks disagree: a bug of forage,
    // not a verdict, so the command fails rather than print a report with a gap. The runs are
    // kept in each experiment's folder, so `--resume` after the fix reruns nothing.
    // On the job's pool: the specialisation section runs its experiment's runs again, spread over it.
    let report = pool
        .install(|| report(&done, &Provenance::of(args)))
        .with_context(|| format!("no {REPORT_FILE} was written; the runs are kept in {}", out_dir.display()))?;
    owned.push(REPORT_FILE.to_string());
    output::write_manifest(&out_dir, &owned)?;
    output::write_atomic(&out_dir, REPORT_FILE, |w| Ok(std::io::Write::write_all(w, report.as_bytes())?))?;
    if !args.job.quiet {
        println!("{}", verdict_lines(&done)?);
        println!(
            "ran {} ({}) in {:.1} s on {}; wrote {}",
            crate::cli::count(done.len() as u64, "experiment", "experiments"),
            crate::cli::count(total, "run", "runs"),
            started.elapsed().as_secs_f64(),
            crate::cli::count(threads as u64, "thread", "threads"),
            report_path.display()
        );
    }
    Ok(())
}

/// The time guard and the estimate of the whole reproduction, as the arguments ask: every
/// experiment's runs, one after the other.
fn announce_time(args: &ReproduceArgs, scenarios: &[(String, Scenario)], threads: usize) -> Result<()> {
    let units: Vec<Vec<job::Unit>> = scenarios.iter().map(|(_, s)| job::units(s)).collect();
    let parts: Vec<guard::JobPart<'_>> = scenarios.iter().zip(&units).map(|((_, s), u)| (s, &u[..])).collect();
    let what = format!("{} experiments", scenarios.len());
    let (max_hours, announce) = (args.guards.max_hours_in_force(), args.guards.announces(args.job.quiet));
    if let Some(notice) = guard::time_notice(&parts, "reproduce", &what, threads, max_hours, announce)? {
        eprintln!("{notice}");
    }
    Ok(())
}

/// The folders of the experiments an earlier reproduction left in `out_dir` (the subfolders its
/// manifest lists) that are not among `entries` (`id/`, this reproduction's). One that holds
/// files forage did not write is refused unless `force`, since removing it would remove them.
fn stale_experiments(out_dir: &Path, entries: &[String], force: bool) -> Result<Vec<PathBuf>> {
    let mut stale = Vec::new();
    for entry in output::read_manifest(out_dir).into_iter().filter(|l| l.ends_with('/') && !entries.contains(l)) {
        let dir = out_dir.join(entry.trim_end_matches('/'));
        if !dir.is_dir() {
            continue;
        }
        let foreign = output::foreign_files(&dir, &|_| false)?;
        if !foreign.is_empty() && !force {
            return Err(UsageError(format!(
                "{} is an experiment of an earlier reproduction that this one does not run, so it would be removed, but \
                 it holds files forage did not write ({}); move them, choose another --out, or pass --force to \
                 remove only forage's files there",
                dir.display(),
                output::some_names(&foreign)
            ))
            .into());
        }
        stale.push(dir);
    }
    Ok(stale)
}

/// Removes the folder of a stale experiment: its outputs (as its manifest lists them), its unit
/// store, temporary files and manifest, and then the folder, unless files forage did not write
/// are left in it (with `--force`; the folder is then no longer forage's).
fn remove_experiment(dir: &Path) -> Result<()> {
    output::remove_job_files(dir, &output::read_manifest(dir))?;
    store::clear(&store::store_dir(dir))?;
    for entry in std::fs::read_dir(dir)?.filter_map(|e| e.ok()) {
        let name = entry.file_name().to_string_lossy().into_owned();
        if (output::is_temporary(&name) || name == output::MANIFEST_FILE) && entry.path().is_file() {
            std::fs::remove_file(entry.path()).with_context(|| format!("cannot remove {}", entry.path().display()))?;
        }
    }
    let _ = std::fs::remove_dir(dir);
    Ok(())
}

/// The name of the report in the output folder.
const REPORT_FILE: &str = "REPRODUCTION.md";

/// Runs one experiment into `dir` (its units kept in `dir/units/`), taking from `shared` the
/// runs an earlier experiment made, or, when `--resume` finds it finished there already, reads
/// it back; returns its summary and results.
fn run_experiment(
    id: &str,
    scenario: &Scenario,
    dir: &std::path::Path,
    args: &ReproduceArgs,
    pool: &rayon::ThreadPool,
    progress: &indicatif::ProgressBar,
    shared: &SharedRuns,
) -> Result<(Summary, Vec<Vec<RunResult>>)> {
    if args.resume
        && let Ok((stored, results)) = output::load::load_job(dir, output::load::Phases::Required)
        && store::scenario_hash(&stored) == store::scenario_hash(scenario)
    {
        progress.inc(results.iter().map(|r| r.len() as u64).sum());
        return Ok((forage::experiment::summary::summarise(scenario, &results), results));
    }
    output::prepare_dir(dir, args.guards.force)?;
    let store = store::store_dir(dir);
    runtime::open_store(&store, scenario, args.resume, true)?;
    let units = job::units(scenario);
    let hint = "run the same command with --resume to go on";
    let made_elsewhere = |unit| shared.get(scenario, unit);
    let ran = runtime::run_units(scenario, &units, &store, pool, progress, None, hint, Some(&made_elsewhere));
    let (results, _) = ran.map_err(|e| {
        if e.is::<Interrupted>() { anyhow::Error::new(Interrupted(format!("{e} (experiment {id})"))) } else { e }
    })?;
    let results = job::by_variant(scenario, results);
    // On the job's pool, which draws the figures at once.
    let written = pool
        .install(|| output::write_job(dir, scenario, &results, output::Formats::CSV, &[], &interrupt::keep_going))
        .with_context(|| {
            format!(
                "the outputs of {id} were not written: its runs are kept in {}, and the experiments before it in \
                 their folders; no REPRODUCTION.md was written; fix the cause that follows (a full disk: free some \
                 space) and run the same command with --resume to go on",
                store.display()
            )
        })?;
    let Ok((summary, _)) = written else {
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
        .filter(|d| d.id != ABLATION && !beyond::is_beyond(&d.id))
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

/// Where the report came from: the command that made it, as rebuilt from its arguments, and
/// the build of forage that ran it.
struct Provenance {
    command: String,
    version: &'static str,
    commit: &'static str,
}

impl Provenance {
    fn of(args: &ReproduceArgs) -> Provenance {
        Provenance { command: command_line(args), version: env!("CARGO_PKG_VERSION"), commit: env!("FORAGE_COMMIT") }
    }
}

/// `forage reproduce [ids] [--runs N] [--seed S]` as given. Only the arguments that change the
/// results are kept: the output folder, the threads, `--resume`, `--quiet` and the guards do not,
/// and leaving them out keeps a resumed job's report identical to a clean one's.
fn command_line(args: &ReproduceArgs) -> String {
    let mut words = vec!["forage".to_string(), "reproduce".to_string()];
    words.extend(args.ids.iter().cloned());
    if let Some(runs) = args.job.runs {
        words.push(format!("--runs {runs}"));
    }
    if let Some(seed) = args.job.seed {
        words.push(format!("--seed {seed}"));
    }
    words.join(" ")
}

/// One line of the report's table: an experiment, its runs per variant and seed, and its
/// verdict (`None` for the ablation, which checks no claim).
struct Row<'a> {
    id: &'a str,
    title: &'a str,
    runs: u64,
    seed: u64,
    verdict: Option<&'a str>,
}

/// The report's head: provenance, the warning about few runs, how the verdicts are reached and
/// the numbers written, and the table of experiments.
fn header(provenance: &Provenance, rows: &[Row<'_>]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# Reproduction of Lee & Kim (2017) with forage\n");
    let dirty =
        if provenance.commit.ends_with("-dirty") { " (built from sources that differ from that commit)" } else { "" };
    let _ = writeln!(
        out,
        "Made by `{}` with forage {}, commit `{}`{dirty}. Each experiment's runs per variant and seed are in the table \
         below; the output folder, the threads and `--resume` are left out of the command because they do not change \
         the results.\n",
        provenance.command, provenance.version, provenance.commit
    );
    let few: Vec<&str> = rows.iter().filter(|r| r.runs < claims::PAPER_RUNS).map(|r| r.id).collect();
    if !few.is_empty() {
        let least = rows.iter().map(|r| r.runs).min().unwrap_or(0);
        let which = if few.len() == rows.len() { "Every experiment".to_string() } else { few.join(", ") };
        let paper = claims::PAPER_RUNS;
        let _ = writeln!(
            out,
            "> **Warning: fewer runs than the paper.** {which} ran with fewer than {paper} runs per variant (as few as \
             {least}); the paper averages {paper} independent runs. With so few runs the standard errors are large, and \
             a verdict that rests on a difference of a few standard errors may flip with the seed or the number of \
             runs. Rerun without `--runs` (the built-ins run {paper}) before reading anything into such a verdict.\n"
        );
    }
    let _ = writeln!(
        out,
        "**How the verdicts are reached.** Each section states the paper's claim, the checks computed from the runs, \
         and a verdict. Every check computes a *margin*, how far the measured numbers lie in the direction the paper \
         claims, with its standard error, and has one of three outcomes: ✔ it **holds** when the margin exceeds {} \
         standard errors, ✘ it **fails** when it lies below −{} standard errors, and ? it is **inconclusive** in \
         between, where these runs cannot tell the claim from its opposite (its line says about how many runs per \
         variant would decide it, if the spread stayed as observed). A check of several comparisons (at every red \
         share, for both models) holds when every one holds and fails when any fails; its line names the comparison \
         that decides it. The verdict: **confirmed** when every check holds, **inconclusive** when every check is, \
         **not reproduced** when none holds and one fails, **partly** otherwise. Words are read as fixed factors, chosen before looking at \
         results: \"far more\" and \"≫\" mean at least {}×; \"tens of times\" at least {}×; a share \"matches\" within \
         {}. Where a check's condition is not plain from its text, its section states the rule. No parameter was tuned \
         away from forage's documented defaults (docs/model.md) to make a claim pass; where the paper leaves a choice \
         open, forage's choice and its reason are in docs/model.md, \"Choices the paper leaves open\", and the \
         ablation at the end reruns fig3 under the alternatives.\n",
        claims::DECIDING_SE,
        claims::DECIDING_SE,
        claims::FAR_MORE,
        claims::TENS_OF_TIMES,
        claims::MATCH
    );
    let _ = writeln!(
        out,
        "**How the numbers are written.** A mean over runs is written `mean ± sd` (the sample sd over runs). Where a \
         check compares two means, the difference follows with its standard error, Welch's √(sd_a²/n_a + sd_b²/n_b) \
         (\"difference −83.6 ± 2.8 se\": A lies 83.6 below B, give or take 2.8); where it asks for a factor (A ≥ k × B), \
         its margin is A − k × B with Welch's standard error; a ratio of two means carries its delta-method standard \
         error. A *share error* is the mean over phases of |red-robot share − red puck share| (the red-robot share of \
         each phase's second half), computed from the mean shares over runs (docs/model.md, \"Over runs\"): it is a \
         function of means, so it has no sd. Convergence, overshoot, half-way and settling times are read off the mean \
         curve over runs (the red-robot share averaged over runs at each step) and have no sd either. The standard \
         error of such a number, and of a share pooled over runs or a spread over robots, is the bootstrap's: the \
         number recomputed on {} resamples of the runs (drawn with replacement, from a generator seeded by the \
         experiment's seed), whose sd it is. Figures show means with ± 1 sd bands; dashed vertical lines mark demand \
         changes.\n",
        claims::RESAMPLES
    );
    let _ = writeln!(out, "| experiment | runs | seed | verdict |\n|---|---|---|---|");
    for r in rows {
        let (anchor, no_claim) = if beyond::is_beyond(r.id) {
            (format!("{}-beyond-the-paper", r.id), "(beyond the paper)")
        } else {
            (r.id.to_string(), "(no claim)")
        };
        let verdict = r.verdict.map_or_else(|| no_claim.to_string(), |v| format!("**{v}**"));
        let _ = writeln!(out, "| [{}](#{anchor}) {} | {} | {} | {verdict} |", r.id, r.title, r.runs, r.seed);
    }
    let _ = writeln!(out);
    out
}

/// The report. It holds no timing, so the same runs give the same text.
fn report(done: &[Done], provenance: &Provenance) -> Result<String, ClaimError> {
    let rows = assessments(done)?;
    let mut table: Vec<Row<'_>> = rows
        .iter()
        .map(|(d, a)| Row {
            id: &d.id,
            title: EXPERIMENTS.iter().find(|e| e.id == d.id).map_or("", |e| e.title),
            runs: d.scenario.runs,
            seed: d.scenario.seed,
            verdict: Some(a.verdict.label()),
        })
        .collect();
    let ablation = done.iter().find(|d| d.id == ABLATION);
    if let Some(d) = ablation {
        let title = "Interpretation ablations";
        table.push(Row { id: ABLATION, title, runs: d.scenario.runs, seed: d.scenario.seed, verdict: None });
    }
    let beyond: Vec<&Done> = done.iter().filter(|d| beyond::is_beyond(&d.id)).collect();
    for d in &beyond {
        let title = BEYOND.iter().find(|(id, _)| *id == d.id).map_or("", |(_, t)| t);
        table.push(Row { id: &d.id, title, runs: d.scenario.runs, seed: d.scenario.seed, verdict: None });
    }
    let mut out = header(provenance, &table);
    for (d, a) in &rows {
        let Some(experiment) = EXPERIMENTS.iter().find(|e| e.id == d.id) else { continue };
        let _ = writeln!(out, "## {}\n", d.id);
        let _ = writeln!(out, "**{}.** {}\n", experiment.title, d.scenario.description);
        let _ = writeln!(out, "*The paper:* {}\n", experiment.claim);
        let (verdict, runs, seed) = (a.verdict.label(), d.scenario.runs, d.scenario.seed);
        let runs_per_variant = crate::cli::count(runs, "run", "runs");
        let _ = writeln!(out, "*Verdict:* **{verdict}** ({runs_per_variant} per variant, seed {seed})\n");
        if let Some(rules) = claims::rules(&d.id) {
            let _ = writeln!(out, "*Rules:* {rules}\n");
        }
        for c in &a.checks {
            let _ = writeln!(out, "- {}", check_line(c, runs));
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
    if let Some(d) = ablation {
        ablation_section(&mut out, d);
    }
    for d in beyond {
        beyond::section(&mut out, &d.id, &d.scenario, &d.summary, &d.results);
    }
    Ok(out)
}

/// A check as the report lists it: its finding, its text, and the margin that decides it (for
/// a check of several comparisons, which one); for an inconclusive check, about how many runs
/// per variant would decide it.
fn check_line(c: &claims::Check, runs: u64) -> String {
    let finding = c.finding();
    let deciding = c.deciding();
    let of = match c.parts.len() {
        1 if deciding.what.is_empty() => String::new(),
        1 => format!(" ({})", deciding.what),
        n => {
            let which = if finding == Finding::Holds { "tightest" } else { "weakest" };
            format!(" ({which} of {n} comparisons: {})", deciding.what)
        }
    };
    let mut line =
        format!("{} **{}**: {} — margin {} se{of}", finding.mark(), finding.label(), c.text, deciding.margin.text());
    if finding == Finding::Inconclusive {
        match c.runs_to_decide(runs) {
            Some(n) => {
                let _ = write!(line, "; about {} runs per variant would decide it at this spread", about(n));
            }
            None => line.push_str("; a margin of exactly 0, which no number of runs decides"),
        }
    }
    line
}

/// `n` rounded up to two significant digits, with thousands separated: "80", "1,300".
fn about(n: u64) -> String {
    let digits = n.max(1).ilog10();
    let unit = if digits >= 2 { 10u64.pow(digits - 1) } else { 1 };
    let text = (n.div_ceil(unit) * unit).to_string();
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i > 0 && (text.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Where our simulator and the paper may part, the likely reason. Written from the model's
/// design; the numbers above are what decide the verdicts.
fn discussion(id: &str) -> Option<&'static str> {
    match id {
        "fig3" | "fig7" | "fig13" => Some(
            "*Why it may differ:* the paper describes the ratio model in one paragraph, so how it keeps its history and \
             how it switches are forage's choices (docs/model.md, \"The ratio model's history and switching\"), and the \
             paper's \"Ratio ≫ History1\" depends on them. In this simulator a robot approaches and grips pucks of its \
             own colour, so the pucks it sees are biased toward its own task, and the ratio model with forage's default \
             proportional switching (probability |p̂ − r̂|, docs/model.md §4.6) damps many switches. The ablation below \
             shows how the gap depends on the ratio model's options.",
        ),
        "fig5" => Some(
            "*Why it may differ:* convergence and overshoot are read off the mean curve over runs, after each change of \
             demand; with 20 robots the curve is noisy at the 0.05 level used to call a share matched, and the \
             fewer the runs the noisier it is.",
        ),
        _ => None,
    }
}

/// `mean ± sd` rounded to whole numbers, for the ablation's tables.
fn pm0(s: Stat) -> String {
    format!("{:.0} ± {:.0}", s.mean, s.sd)
}

fn ablation_section(out: &mut String, d: &Done) {
    let _ = writeln!(out, "## ablation\n");
    let _ = writeln!(
        out,
        "The choices forage made where the paper leaves one open (docs/model.md, \"Choices the paper leaves open\"), \
         each undone in turn and rerun on fig3's schedule ({} per variant, seed {}). Switches and foraged pucks \
         are mean ± sd over runs. Switches per decision (mean switches ÷ mean decisions) normalise for options that \
         observe more often. \"error\" is the share error of the mean shares, as in the sections above. The last \
         columns say whether fig3's two switch claims hold under the option, by the same rule as fig3's checks \
         (holds, fails or inconclusive by 2 standard errors of the margin).\n",
        crate::cli::count(d.scenario.runs, "run", "runs"),
        d.scenario.seed
    );
    let summary = &d.summary;
    let find = |name: &str| summary.variants.iter().find(|v| v.name == name);
    let per_decision =
        |name: &str| find(name).map_or(f64::NAN, |v| v.total.switches.mean / v.total.decisions.mean.max(1.0));
    let options: Vec<(&str, String)> = vec![
        ("baseline (forage's defaults)", String::new()),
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
        let sw_text: Vec<String> = vs.iter().map(|v| pm0(v.total.switches)).collect();
        // The sd of a run's total pucks needs the runs, which the summary keeps only by colour.
        let foraged_text: Vec<String> = names
            .iter()
            .map(|n| {
                let idx = summary.variants.iter().position(|v| &v.name == n).unwrap_or(0);
                pm0(Stat::of(d.results[idx].iter().map(|r| r.last().foraged_total() as f64)))
            })
            .collect();
        let _ = writeln!(
            out,
            "| {label} | {} | {:.4} / {:.4} / {:.4} | {:.3} / {:.3} / {:.3} | {} | {} | {} ({:.1}×) |",
            sw_text.join(" / "),
            per_decision(&names[0]),
            per_decision(&names[1]),
            per_decision(&names[2]),
            claims::share_error(vs[0]),
            claims::share_error(vs[1]),
            claims::share_error(vs[2]),
            foraged_text.join(" / "),
            Estimate::mean(vs[0].total.switches).minus(Estimate::mean(vs[1].total.switches)).finding().label(),
            Estimate::mean(vs[2].total.switches)
                .minus(Estimate::mean(vs[0].total.switches).times(claims::FAR_MORE))
                .finding()
                .label(),
            sw[2] / sw[0].max(1e-9)
        );
    }
    let _ = writeln!(
        out,
        "\nThe ratio model's options, crossed (docs/model.md, \"The ratio model's history and switching\"; History1 of \
         the baseline for comparison; switches mean ± sd over runs, the last column the ratio of the means):\n"
    );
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::args::{Args, Command};
    use clap::Parser;

    fn reproduce_args(words: &[&str]) -> ReproduceArgs {
        let argv = ["forage", "reproduce"].iter().chain(words).copied();
        match Args::try_parse_from(argv).unwrap().command {
            Command::Reproduce(args) => args,
            other => panic!("parsed as {other:?}"),
        }
    }

    fn rows(runs: u64) -> Vec<Row<'static>> {
        vec![
            Row { id: "fig9", title: "History length", runs, seed: 7, verdict: Some("confirmed") },
            Row { id: ABLATION, title: "Interpretation ablations", runs: 20, seed: 1, verdict: None },
        ]
    }

    fn provenance(command: &str) -> Provenance {
        Provenance { command: command.to_string(), version: "0.1.0", commit: "0123456789ab" }
    }

    /// The command is rebuilt from what was given, in the order ids, runs, seed; the arguments
    /// that do not change the results are left out, so a resumed job reports the same command.
    #[test]
    fn the_command_line_is_rebuilt_as_given() {
        assert_eq!(command_line(&reproduce_args(&[])), "forage reproduce");
        let args = reproduce_args(&["fig9", "fig10", "--seed", "5", "--runs", "3", "--out", "x", "--threads", "2"]);
        assert_eq!(command_line(&args), "forage reproduce fig9 fig10 --runs 3 --seed 5");
        let resumed = reproduce_args(&["fig9", "fig10", "--runs", "3", "--seed", "5", "--resume", "--quiet"]);
        assert_eq!(command_line(&resumed), command_line(&args));
    }

    #[test]
    fn the_header_warns_when_an_experiment_ran_fewer_runs_than_the_paper() {
        let few = header(&provenance("forage reproduce fig9 --runs 3"), &rows(3));
        assert!(
            few.contains("Made by `forage reproduce fig9 --runs 3` with forage 0.1.0, commit `0123456789ab`"),
            "{few}"
        );
        assert!(few.contains("**Warning: fewer runs than the paper.** fig9 ran with fewer than 20 runs"), "{few}");
        assert!(few.contains("| [fig9](#fig9) History length | 3 | 7 | **confirmed** |"), "{few}");
        assert!(few.contains("| [ablation](#ablation) Interpretation ablations | 20 | 1 | (no claim) |"), "{few}");
        let mut all_few = rows(3);
        all_few[1].runs = 3;
        let all = header(&provenance("forage reproduce --runs 3"), &all_few);
        assert!(
            all.contains("**Warning: fewer runs than the paper.** Every experiment ran with fewer than 20"),
            "{all}"
        );
        let full = header(&provenance("forage reproduce fig9"), &rows(20));
        assert!(!full.contains("Warning"), "{full}");
        for text in [&few, &full] {
            assert!(text.contains("docs/model.md, \"Choices the paper leaves open\""), "{text}");
            assert!(text.contains("far more") && text.contains("at least 5×") && text.contains("within 0.05"));
        }
    }

    /// The build stamps a commit: an id, an id with `-dirty`, or `unknown` without git.
    #[test]
    fn the_commit_is_stamped() {
        let commit = Provenance::of(&reproduce_args(&[])).commit;
        assert!(!commit.is_empty());
        let id = commit.strip_suffix("-dirty").unwrap_or(commit);
        assert!(id == "unknown" || id.chars().all(|c| c.is_ascii_hexdigit()), "{commit}");
    }

    /// A dirty build says so in words, not only by the suffix.
    #[test]
    fn a_dirty_build_is_named_as_such() {
        let mut p = provenance("forage reproduce");
        p.commit = "0123456789ab-dirty";
        assert!(header(&p, &rows(20)).contains("(built from sources that differ from that commit)"));
    }
}
