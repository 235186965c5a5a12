//! Messages a user meets on the command line say what was expected in plain words: numbers
//! out of range name the range (not clap's tip about hyphens, not Rust's integer limits), and a
//! file given where a folder is meant names the folder.

use crate::cli::{SHORT, check_error, forage, write};

#[test]
fn numbers_out_of_range_name_the_range_in_plain_words() {
    let tmp = tempfile::tempdir().unwrap();
    for (args, words) in [
        (&["run", "--runs", "-1"][..], &["--runs", "whole number from 1 to 1000000", "`-1`"][..]),
        (&["run", "--runs", "0"], &["whole number from 1 to 1000000", "`0`"]),
        (&["run", "--threads", "two"], &["--threads", "whole number from 1 to 1024", "`two`"]),
        (&["view", ".", "--stride", "0"], &["--stride", "whole number from 1 up", "`0`"]),
        (&["run", "--seed", "-5"], &["--seed", "whole number from 0 to", "`-5`"]),
    ] {
        let run = forage(tmp.path(), args);
        check_error(&run, 2, words);
        let stderr = run.stderr();
        assert!(!stderr.contains("-- -1") && !stderr.contains("18446744073709551615"), "{stderr}");
    }
}

#[test]
fn a_file_given_for_a_folder_names_the_folder() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(tmp.path(), &["run", "short.toml", "--out", "o", "--quiet", "--record"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    check_error(&forage(tmp.path(), &["plot", "o/summary.json"]), 2, &["is a file", "forage plot o"]);
    check_error(&forage(tmp.path(), &["view", "o/recording.json"]), 2, &["is a file", "forage view o"]);
}

#[test]
fn a_job_estimated_above_max_hours_is_refused_before_it_starts() {
    let tmp = tempfile::tempdir().unwrap();
    // The memory guard, which fifty runs of a million robots' tallies would also trip, is raised
    // out of the way: this is the hours guard's test.
    let run = forage(
        tmp.path(),
        &["run", "scale-1m", "--runs", "50", "--max-hours", "0.01", "--max-memory-gb", "64", "--out", "big"],
    );
    check_error(&run, 2, &["refusing to start", "scale-1m", "--max-hours 0.01", "--force"]);
    assert!(!tmp.path().join("big").exists(), "nothing is written for a refused job");
    check_error(&forage(tmp.path(), &["run", "--max-hours", "0"]), 2, &["hours above 0"]);
}

#[test]
fn a_run_too_large_for_a_recording_is_refused_before_it_runs() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "long.toml", "[[phase]]\nsteps = 10\nred_fraction = 0.3\n[[variant]]\nhistory_length = 70000\n");
    let run = forage(tmp.path(), &["run", "long.toml", "--out", "o", "--record"]);
    check_error(&run, 2, &["--record", "history_length = 70000", "at most 65535"]);
    assert!(!tmp.path().join("o/summary.json").exists());
}

/// A name from a fixed list is called by what its key takes, never a "variant": in forage a
/// variant is an arm of the experiment, which is what serde's word would suggest.
#[test]
fn a_name_from_a_fixed_list_is_called_by_its_key() {
    let tmp = tempfile::tempdir().unwrap();
    for (text, words) in [
        ("[[variant]]\npolicy = \"histroy1\"\n", &["unknown policy `histroy1`", "did you mean `history1`?"][..]),
        ("[[variant]]\nthresholds = \"randm\"\n", &["unknown threshold scheme `randm`", "did you mean `random`?"]),
        ("[[variant]]\nweights = \"newer\"\n", &["unknown weighting `newer`", "`uniform`, `newest`, `oldest`"]),
        ("[[variant]]\nchoice = \"cumulativ\"\n", &["unknown choice `cumulativ`", "did you mean `cumulative`?"]),
        ("[[variant]]\nresponse = \"sigmoidd\"\n", &["unknown response `sigmoidd`", "did you mean `sigmoid`?"]),
        ("[[variant]]\nstimulus = \"demands\"\n", &["unknown stimulus `demands`", "did you mean `demand`?"]),
        ("[[variant]]\npolicy = \"ratio\"\nratio_switch = \"alway\"\n", &["unknown ratio switch `alway`"]),
        ("[[variant]]\npolicy = \"ratio\"\nratio_history = \"shard\"\n", &["unknown ratio history `shard`"]),
        ("[robot]\nvision_clock = \"step\"\n", &["unknown vision clock `step`", "did you mean `steps`?"]),
        ("[robot]\nvision_clock = 8\n", &["invalid type", "the name of a vision clock in quotes, `moving` or `steps`"]),
        (
            "[sweep]\nkey = \"choice\"\nvalues = [\"argmax\", \"cumulativ\"]\n",
            &["unknown choice `cumulativ`", "did you mean `cumulative`?"],
        ),
    ] {
        write(tmp.path(), "bad.toml", text);
        let run = forage(tmp.path(), &["run", "bad.toml", "--quiet", "--out", "o"]);
        check_error(&run, 2, words);
        let stderr = run.stderr();
        assert!(!stderr.contains("variant `") && !stderr.contains("wanted string"), "{text:?}: {stderr}");
    }
}

/// A sum the file did not write is shown as the file would write it, not with the binary
/// fraction's last digits.
#[test]
fn a_sum_of_shares_reads_as_a_decimal() {
    let tmp = tempfile::tempdir().unwrap();
    let tasks = "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n";
    for (shares, sum) in [("[0.7, 0.2, 0.2]", "1.1"), ("[0.1, 0.2, 0.6]", "0.9"), ("[0.5, 0.5, 0.000001]", "1.000001")]
    {
        write(tmp.path(), "bad.toml", &format!("{tasks}[[phase]]\nsteps = 5\nshares = {shares}\n"));
        let run = forage(tmp.path(), &["run", "bad.toml", "--quiet", "--out", "o"]);
        check_error(&run, 2, &[&format!("`phase[0].shares`: the shares sum to {sum}; expected them to sum to 1")]);
    }
}

/// Whether `text` counts one of something in the plural: " 1 runs", not "21 runs".
fn one_in_the_plural(text: &str) -> Option<String> {
    let nouns = [
        "runs",
        "threads",
        "shards",
        "shares",
        "tasks",
        "robots",
        "workers",
        "cores",
        "variants",
        "steps",
        "experiments",
    ];
    text.match_indices("1 ").find_map(|(i, _)| {
        let after_a_digit = text[..i].chars().next_back().is_some_and(|c| c.is_ascii_digit() || c == '.');
        let rest = &text[i + 2..];
        nouns.iter().find(|n| !after_a_digit && rest.starts_with(*n)).map(|n| format!("1 {n}"))
    })
}

/// One of a thing is singular in every message and line of output that counts it.
#[test]
fn one_of_a_thing_is_singular() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write(dir, "one.toml", "runs = 1\n[[phase]]\nsteps = 5\nred_fraction = 0.5\n[[variant]]\nname = \"H\"\n");
    write(dir, "one-share.toml", "[[phase]]\nsteps = 5\nshares = [1.0]\n");
    write(dir, "crowd.toml", "[world]\narena_area_m2 = 0.25\nrobots = 2\n");
    write(
        dir,
        "huge-memory.toml",
        "runs = 1\n[world]\narena_area_m2 = 1e12\nrobots = 100000000\n[[phase]]\nsteps = 1\nred_fraction = 0.5\n",
    );
    let shard = forage(dir, &["run", "one.toml", "--shard", "1/1", "--out", "shard", "--quiet"]);
    assert_eq!(shard.code(), 0, "{}", shard.stderr());
    let merged = forage(dir, &["merge", "merged", "shard"]);
    assert_eq!(merged.code(), 0, "{}", merged.stderr());
    let bench_args =
        ["bench", "--sizes", "20", "--steps", "1", "--policies", "history1", "--threads", "1", "--no-fig3"];
    let bench = forage(dir, &[&bench_args[..], &["--repeat", "1", "--memory-robots", "1"]].concat());
    assert_eq!(bench.code(), 0, "{}", bench.stderr());
    let run = forage(dir, &["run", "one.toml", "--threads", "1", "--out", "single"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let refused = |args: &[&str]| forage(dir, args).stderr();
    for (what, text, words) in [
        ("run", run.stdout(), &["one: 1 variant × 1 run × 5 steps, seed", " on 1 thread)"][..]),
        ("merge", merged.stdout(), &["merged 1 shard of"][..]),
        ("bench", bench.stdout(), &["1 thread for the parallel columns", "at 1 robot, L = 20"]),
        ("slurm", refused(&["slurm", "one.toml", "--tasks", "2"]), &["--tasks 2 is more than the job's 1 run ("]),
        (
            "memory",
            refused(&["run", "huge-memory.toml", "--threads", "1", "--max-output-gb", "1000"]),
            &["the one worker holds a simulation"],
        ),
        ("shares", refused(&["run", "one-share.toml"]), &["1 share is too few for the 2 tasks"]),
        ("crowd", refused(&["run", "crowd.toml"]), &["at most 1 fits"]),
    ] {
        for word in words {
            assert!(text.contains(word), "{what}: lacks {word:?}:\n{text}");
        }
        assert_eq!(one_in_the_plural(&text), None, "{what}:\n{text}");
    }
    // The Slurm scripts of a one-task array say so in the singular too.
    let slurm = forage(dir, &["slurm", "one.toml", "--tasks", "1", "--out", "cluster"]);
    assert_eq!(slurm.code(), 0, "{}", slurm.stderr());
    for script in ["array.sbatch", "merge.sbatch"] {
        let text = crate::cli::read(dir.join("cluster/slurm").join(script));
        assert_eq!(one_in_the_plural(&text), None, "{script}:\n{text}");
        assert!(text.contains("array of 1 task.") || text.contains("merges the 1 shard of"), "{script}:\n{text}");
    }
}

#[test]
fn the_plural_check_can_fail() {
    assert_eq!(one_in_the_plural("on 1 threads"), Some("1 threads".into()));
    assert_eq!(one_in_the_plural("1 runs"), Some("1 runs".into()));
    assert_eq!(one_in_the_plural("21 runs, 0.1 shares, 1 run"), None);
}
