//! What a job leaves in its output folder, through the real command: a folder is cleaned of
//! forage's own earlier outputs (figures included) before a job, a folder holding files forage
//! did not write is refused unless `--force`, every run's seed is listed, and a failure while
//! writing results exits 1 while an unusable path given by the user exits 2.

use crate::cli::{SHORT, check_error, forage, read, write};

/// SHORT swept over the history length: a job that draws `fig-sweep`. It keeps SHORT's name,
/// so that SHORT run after it is the same scenario with its sweep dropped, which may replace it.
const SWEPT: &str = "name = \"short\"\nruns = 2\n[[phase]]\nsteps = 30\nred_fraction = 0.3\n[sweep]\nkey = \"history_length\"\nvalues = [2, 5]\n";

fn names(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn a_later_job_removes_every_output_of_the_earlier_one_figures_included() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "swept.toml", SWEPT);
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(tmp.path(), &["run", "swept.toml", "--out", "d", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    assert!(tmp.path().join("d/fig-sweep.png").is_file());
    let run = forage(tmp.path(), &["run", "short.toml", "--out", "d", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let left = names(&tmp.path().join("d"));
    assert!(!left.iter().any(|n| n.starts_with("fig-sweep")), "the sweep's figure outlived its job: {left:?}");
    // What is there is the second job's, and the manifest lists exactly that.
    let manifest = read(tmp.path().join("d/.forage"));
    for name in left.iter().filter(|n| n.as_str() != ".forage") {
        assert!(manifest.lines().any(|l| l == name), "{name} is not in the manifest:\n{manifest}");
    }
}

#[test]
fn a_folder_with_files_forage_did_not_write_is_refused_unless_forced() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    std::fs::create_dir(tmp.path().join("mydata")).unwrap();
    write(&tmp.path().join("mydata"), "timeseries.csv", "my own measurements\n");
    let refused = forage(tmp.path(), &["run", "short.toml", "--out", "mydata"]);
    check_error(&refused, 2, &["mydata", "timeseries.csv", "did not write", "--force"]);
    assert_eq!(read(tmp.path().join("mydata/timeseries.csv")), "my own measurements\n", "nothing was touched");
    let forced = forage(tmp.path(), &["run", "short.toml", "--out", "mydata", "--quiet", "--force"]);
    assert_eq!(forced.code(), 0, "{}", forced.stderr());
    assert!(read(tmp.path().join("mydata/timeseries.csv")).starts_with("variant,run,step,"));
    // The folder is forage's from then on: the next job needs no --force.
    let again = forage(tmp.path(), &["run", "short.toml", "--out", "mydata", "--quiet"]);
    assert_eq!(again.code(), 0, "{}", again.stderr());
}

/// A folder holding the finished job of one scenario is not taken over by another (the
/// default fig3 included) without `--force`; the same scenario rerun there replaces it as
/// before, with other runs too.
#[test]
fn run_and_merge_refuse_to_replace_another_scenarios_finished_job_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    write(tmp.path(), "other.toml", "name = \"other\"\nruns = 1\n[[phase]]\nsteps = 20\nred_fraction = 0.5\n");
    let first = forage(tmp.path(), &["run", "short.toml", "--out", "d", "--quiet"]);
    assert_eq!(first.code(), 0, "{}", first.stderr());
    let summary = read(tmp.path().join("d/summary.json"));
    for refused in [
        &["run", "other.toml", "--out", "d"][..],
        &["run", "--out", "d"],
        &["run", "other.toml", "--out", "d", "--shard", "1/1"],
    ] {
        let run = forage(tmp.path(), refused);
        let new_name = if refused.len() == 3 { "`fig3`" } else { "`other`" };
        check_error(&run, 2, &["d holds the finished job of scenario `short`", new_name, "--force"]);
        assert_eq!(read(tmp.path().join("d/summary.json")), summary, "{refused:?} touched the folder");
    }
    // A merge into the folder is refused the same way.
    let shard = forage(tmp.path(), &["run", "other.toml", "--shard", "1/1", "--out", "s", "--quiet"]);
    assert_eq!(shard.code(), 0, "{}", shard.stderr());
    check_error(
        &forage(tmp.path(), &["merge", "d", "s"]),
        2,
        &["d holds the finished job of scenario `short`", "`other`", "--force"],
    );
    assert_eq!(read(tmp.path().join("d/summary.json")), summary, "merge touched the folder");
    let again = forage(tmp.path(), &["run", "short.toml", "--out", "d", "--quiet", "--runs", "2"]);
    assert_eq!(again.code(), 0, "the same scenario reruns into its own folder: {}", again.stderr());
    let forced = forage(tmp.path(), &["run", "other.toml", "--out", "d", "--quiet", "--force"]);
    assert_eq!(forced.code(), 0, "{}", forced.stderr());
    let summary: serde_json::Value = serde_json::from_str(&read(tmp.path().join("d/summary.json"))).unwrap();
    assert_eq!(summary["scenario"], "other");
}

/// A reproduce folder holds exactly the experiments its REPRODUCTION.md reports: a later
/// reproduction of fewer experiments removes the others, gives the bytes it gives in a fresh
/// folder, and resumes to the same bytes; an experiment folder holding a file forage did not
/// write is not removed without `--force`, and with it only forage's files go.
#[test]
fn reproduce_leaves_only_the_experiments_its_report_is_about() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let reproduce = |ids: &[&str], out: &str, more: &[&str]| {
        let args: Vec<&str> = [&["reproduce"][..], ids, &["--runs", "2", "--quiet", "--out", out], more].concat();
        forage(dir, &args)
    };
    let same = |a: &str, b: &str, name: &str| {
        assert!(
            std::fs::read(dir.join(a).join(name)).unwrap() == std::fs::read(dir.join(b).join(name)).unwrap(),
            "{name}"
        )
    };
    let jobs: [(&[&str], &str, &[&str]); 4] = [
        (&["fig9", "fig12"], "r", &[]),
        (&["fig12"], "fresh", &[]),
        (&["fig12"], "r", &[]),
        // Resumed, it reads its finished experiment back and writes the same bytes again.
        (&["fig12"], "r", &["--resume"]),
    ];
    for (ids, out, more) in jobs {
        let done = reproduce(ids, out, more);
        assert_eq!(done.code(), 0, "{ids:?} into {out}: {}", done.stderr());
    }
    assert_eq!(names(&dir.join("r")), [".forage", "REPRODUCTION.md", "fig12"]);
    let manifest = read(dir.join("r/.forage"));
    assert_eq!(manifest.lines().skip(1).collect::<Vec<_>>(), ["fig12/", "REPRODUCTION.md"], "{manifest}");
    same("fresh", "r", "REPRODUCTION.md");
    for name in ["scenario.toml", "timeseries.csv", "robots.csv", "summary.json", "fig-foraging.png"] {
        same("fresh/fig12", "r/fig12", name);
    }

    let done = reproduce(&["fig9", "fig12"], "r", &[]);
    assert_eq!(done.code(), 0, "{}", done.stderr());
    write(&dir.join("r/fig9"), "notes.txt", "mine\n");
    check_error(&reproduce(&["fig12"], "r", &[]), 2, &["fig9", "earlier reproduction", "notes.txt", "--force"]);
    assert!(
        dir.join("r/REPRODUCTION.md").is_file() && dir.join("r/fig9/summary.json").is_file(),
        "nothing was removed"
    );
    let forced = reproduce(&["fig12"], "r", &["--force"]);
    assert_eq!(forced.code(), 0, "{}", forced.stderr());
    assert_eq!(names(&dir.join("r/fig9")), ["notes.txt"], "only forage's files go");
}

#[test]
fn runs_csv_lists_every_runs_seed() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(tmp.path(), &["run", "short.toml", "--out", "o", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let runs = read(tmp.path().join("o/runs.csv"));
    let rows: Vec<&str> = runs.lines().collect();
    assert_eq!(rows[0], "variant,run,seed");
    assert_eq!(rows.len(), 1 + 2 * 3, "{runs}");
    // Run r of every variant shares its seed (common random numbers), and runs differ.
    let seed = |row: &str| row.rsplit(',').next().unwrap().to_string();
    assert_eq!(seed(rows[1]), seed(rows[4]));
    assert_ne!(seed(rows[1]), seed(rows[2]));
    assert!(rows[4].starts_with("\"Ratio, always\",0,"), "{}", rows[4]);
}

#[test]
fn a_path_the_user_gave_that_cannot_be_used_exits_2_and_a_failed_write_exits_1() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    check_error(&forage(tmp.path(), &["run", "missing.toml"]), 2, &["missing.toml"]);
    write(tmp.path(), "a-file", "x");
    check_error(&forage(tmp.path(), &["run", "short.toml", "--out", "a-file"]), 2, &["a-file"]);
    // A folder forage may write into, where writing a result fails: exit 1, and no summary.
    std::fs::create_dir_all(tmp.path().join("broken/timeseries.csv")).unwrap();
    let failed = forage(tmp.path(), &["run", "short.toml", "--out", "broken", "--force", "--quiet"]);
    check_error(&failed, 1, &["timeseries.csv"]);
    assert!(!tmp.path().join("broken/summary.json").exists());
    let leftovers: Vec<String> = names(&tmp.path().join("broken")).into_iter().filter(|n| n.contains(".tmp")).collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// A figure that cannot be written (here a folder stands where its temporary file goes, as a
/// full disk would fail it) exits 1 naming the figure's file, what was kept and that --resume
/// goes on, with the operating system's words and not plotters' types; and --resume then
/// writes the job's bytes.
#[test]
fn a_figure_that_cannot_be_written_names_its_file_and_the_runs_kept() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let clean = forage(tmp.path(), &["run", "short.toml", "--out", "clean", "--quiet"]);
    assert_eq!(clean.code(), 0, "{}", clean.stderr());
    std::fs::create_dir_all(tmp.path().join("full/.fig-ratio.tmp.png")).unwrap();
    let failed = forage(tmp.path(), &["run", "short.toml", "--out", "full", "--quiet"]);
    check_error(
        &failed,
        1,
        &["cannot write full/fig-ratio.png", "all 6 runs are finished and kept in full/units", "--resume", "os error"],
    );
    assert!(!failed.stderr().contains("BackendError"), "{}", failed.stderr());
    assert!(!tmp.path().join("full/summary.json").exists());
    let kept: Vec<String> = names(&tmp.path().join("full/units")).into_iter().filter(|n| n.ends_with(".bin")).collect();
    assert_eq!(kept.len(), 6, "{kept:?}");
    std::fs::remove_dir(tmp.path().join("full/.fig-ratio.tmp.png")).unwrap();
    let resumed = forage(tmp.path(), &["run", "short.toml", "--out", "full", "--resume"]);
    assert_eq!(resumed.code(), 0, "{}", resumed.stderr());
    assert!(resumed.stderr().contains("resuming: 6 of 6 runs"), "{}", resumed.stderr());
    for name in ["timeseries.csv", "robots.csv", "summary.json", "fig-ratio.png", "fig-ratio.svg"] {
        let (a, b) =
            (std::fs::read(tmp.path().join("clean").join(name)), std::fs::read(tmp.path().join("full").join(name)));
        assert!(a.unwrap() == b.unwrap(), "{name} differs after --resume");
    }
    // reproduce says the same of the experiment it was writing (--force: the folder is new).
    std::fs::create_dir_all(tmp.path().join("rep/fig12/.fig-ratio.tmp.png")).unwrap();
    let failed = forage(tmp.path(), &["reproduce", "fig12", "--runs", "2", "--out", "rep", "--quiet", "--force"]);
    check_error(&failed, 1, &["cannot write rep/fig12/fig-ratio.png", "kept in rep/fig12/units", "--resume"]);
    assert!(!tmp.path().join("rep/REPRODUCTION.md").exists());
}

#[test]
fn only_reruns_one_run_alone_with_the_rows_it_has_in_the_whole_job() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let whole = forage(tmp.path(), &["run", "short.toml", "--out", "whole", "--quiet"]);
    assert_eq!(whole.code(), 0, "{}", whole.stderr());
    let one = forage(tmp.path(), &["run", "short.toml", "--only", "Ratio, always:2", "--quiet"]);
    assert_eq!(one.code(), 0, "{}", one.stderr());
    let dir = tmp.path().join("forage-out/short-only-Ratio__always-2");
    let rows = |path: std::path::PathBuf, prefix: &str| -> Vec<String> {
        read(path).lines().filter(|l| l.starts_with(prefix)).map(str::to_string).collect()
    };
    let prefix = "\"Ratio, always\",2,";
    let expected = rows(tmp.path().join("whole/timeseries.csv"), prefix);
    assert_eq!(expected.len(), 81);
    assert_eq!(rows(dir.join("timeseries.csv"), prefix), expected, "the same rows as in the whole job");
    assert_eq!(rows(dir.join("robots.csv"), prefix), rows(tmp.path().join("whole/robots.csv"), prefix));
    assert_eq!(rows(dir.join("runs.csv"), prefix), rows(tmp.path().join("whole/runs.csv"), prefix));
    // Its resolved scenario is that one run (first_run = 2, runs = 1), and it repeats it.
    let resolved = read(dir.join("scenario.toml"));
    assert!(resolved.contains("first_run = 2") && resolved.contains("runs = 1"), "{resolved}");
    let again =
        forage(tmp.path(), &["run", &dir.join("scenario.toml").display().to_string(), "--out", "again", "--quiet"]);
    assert_eq!(again.code(), 0, "{}", again.stderr());
    assert_eq!(read(tmp.path().join("again/timeseries.csv")), read(dir.join("timeseries.csv")));
    check_error(
        &forage(tmp.path(), &["run", "short.toml", "--only", "History1:3"]),
        2,
        &["--only", "run 3 is out of range"],
    );
}

#[test]
fn summary_json_gives_se_and_a_t_interval_and_the_table_shows_what_interval_asks() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(tmp.path(), &["run", "short.toml", "--out", "o", "--interval", "ci95"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    assert!(run.stdout().contains("± is half the 95 % confidence interval of the mean"), "{}", run.stdout());
    let summary: serde_json::Value = serde_json::from_str(&read(tmp.path().join("o/summary.json"))).unwrap();
    let switches = &summary["variants"][0]["total"]["switches"];
    let (mean, sd, se) =
        (switches["mean"].as_f64().unwrap(), switches["sd"].as_f64().unwrap(), switches["se"].as_f64().unwrap());
    // Three runs: se = sd/√3, and the interval is mean ± t(0.975, 2) se with t = 4.3027.
    assert!((se - sd / 3f64.sqrt()).abs() < 1e-12, "{switches}");
    let lo = switches["ci95"][0].as_f64().unwrap();
    let hi = switches["ci95"][1].as_f64().unwrap();
    assert!((hi - mean - 4.3027 * se).abs() < 1e-3 && (mean - lo - 4.3027 * se).abs() < 1e-3, "{switches}");
}

/// One run has no 95 % interval (summary.json writes `null`): the table says `n/a` there and
/// explains it below, instead of printing ± 0; two runs have one, and no `n/a`.
#[test]
fn a_single_runs_undefined_interval_is_printed_as_n_a() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let check = |runs: &str, undefined: bool| {
        let run = forage(tmp.path(), &["run", "short.toml", "--out", runs, "--runs", runs, "--interval", "ci95"]);
        assert_eq!(run.code(), 0, "{}", run.stderr());
        let summary: serde_json::Value =
            serde_json::from_str(&read(tmp.path().join(runs).join("summary.json"))).unwrap();
        assert_eq!(summary["variants"][0]["total"]["switches"]["ci95"].is_null(), undefined, "{runs} runs");
        let table = run.stdout();
        let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("History1 ")).collect();
        assert_eq!(rows.len(), 3, "{table}");
        for row in rows {
            // A phase's row has four cells `mean ± half` (robots, foraged red and green,
            // switches), the total row three.
            let cells = if row.contains("total") { 3 } else { 4 };
            assert_eq!(row.matches(" ± n/a").count(), if undefined { cells } else { 0 }, "{row}");
        }
        let note = "n/a: a single run has no 95 % interval (null in summary.json).";
        assert_eq!(table.contains(note), undefined, "{table}");
        assert!(!undefined || !table.contains("± 0."), "an undefined interval printed as 0: {table}");
    };
    check("1", true);
    check("2", false);
}

#[test]
fn a_grid_of_two_sweeps_runs_every_combination() {
    let tmp = tempfile::tempdir().unwrap();
    write(
        tmp.path(),
        "grid.toml",
        "runs = 1\n[[phase]]\nsteps = 20\nred_fraction = 0.3\n[[variant]]\nname = \"H\"\n[[variant]]\nname = \"S\"\n\
         policy = \"stochastic\"\n[[sweep]]\nkey = \"history_length\"\nlabel = \"L\"\nvalues = [2, 5]\n[[sweep]]\n\
         key = \"robot.vision_period_steps\"\nlabel = \"period\"\nvalues = [3, 4]\n",
    );
    let run = forage(tmp.path(), &["run", "grid.toml", "--out", "g", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let summary: serde_json::Value = serde_json::from_str(&read(tmp.path().join("g/summary.json"))).unwrap();
    let names: Vec<&str> =
        summary["variants"].as_array().unwrap().iter().map(|v| v["name"].as_str().unwrap()).collect();
    // The stochastic policy has no history length: only the period sweeps it.
    assert_eq!(
        names,
        ["H L=2 period=3", "H L=2 period=4", "H L=5 period=3", "H L=5 period=4", "S period=3", "S period=4"]
    );
    assert_eq!(summary["sweeps"].as_array().unwrap().len(), 2);
    let header = read(tmp.path().join("g/timeseries.csv")).lines().next().unwrap().to_string();
    // The sweep columns, then the columns that came with events.
    assert!(header.ends_with(",base_variant,sweep_value,sweep_value_1,active_robots"), "{header}");
}

#[test]
fn show_writes_a_sweep_as_a_sweep_and_a_variant_as_written() {
    let tmp = tempfile::tempdir().unwrap();
    let shown = forage(tmp.path(), &["show", "fig8"]);
    assert_eq!(shown.code(), 0, "{}", shown.stderr());
    let text = shown.stdout();
    assert!(text.contains("[sweep]") && text.contains("values = [1, 2, 5, 10, 20, 30, 40]"), "{text}");
    assert!(
        !text.contains("history_length = 1\n"),
        "the first swept value must not be written into a variant:\n{text}"
    );
    // Without its sweep the copy runs the base variants as written: L = 20.
    let unswept: String = text.split("[sweep]").next().unwrap().to_string();
    write(tmp.path(), "fig8-copy.toml", &unswept);
    let run = forage(tmp.path(), &["run", "fig8-copy.toml", "--runs", "1", "--out", "c", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    assert!(read(tmp.path().join("c/scenario.toml")).contains("history_length = 20"));
}

#[test]
fn format_parquet_writes_the_tables_as_parquet_or_says_how_to_build_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write(dir, "s.toml", "runs = 2\n[world]\nrobots = 6\npucks = 9\n[[phase]]\nsteps = 20\nred_fraction = 0.4\n");
    let run = forage(dir, &["run", "s.toml", "--format", "parquet", "--out", "pq", "--quiet"]);
    if cfg!(feature = "parquet") {
        assert_eq!(run.code(), 0, "{}", run.stderr());
        let files = names(&dir.join("pq"));
        for name in ["timeseries.parquet", "robots.parquet", "summary.json", "runs.csv"] {
            assert!(files.contains(&name.to_string()), "{name} in {files:?}");
        }
        assert!(!files.contains(&"timeseries.csv".to_string()), "parquet alone replaces the CSV tables");
        // A parquet file starts and ends with its magic.
        let bytes = std::fs::read(dir.join("pq").join("timeseries.parquet")).unwrap();
        assert!(bytes.starts_with(b"PAR1") && bytes.ends_with(b"PAR1"));
        let plot = forage(dir, &["plot", "pq"]);
        assert_eq!(plot.code(), 2);
        assert!(plot.stderr().contains("--format csv,parquet"), "{}", plot.stderr());
        let both = forage(dir, &["run", "s.toml", "--format", "csv,parquet", "--out", "both", "--quiet"]);
        assert_eq!(both.code(), 0, "{}", both.stderr());
        let csv = forage(dir, &["run", "s.toml", "--out", "csv", "--quiet"]);
        assert_eq!(csv.code(), 0);
        for name in ["timeseries.csv", "robots.csv", "summary.json"] {
            assert_eq!(
                std::fs::read(dir.join("both").join(name)).unwrap(),
                std::fs::read(dir.join("csv").join(name)).unwrap()
            );
        }
    } else {
        assert_eq!(run.code(), 2);
        assert!(run.stderr().contains("built without Parquet output"), "{}", run.stderr());
        assert!(run.stderr().contains("--features parquet"), "{}", run.stderr());
    }
}
