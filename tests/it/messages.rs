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
    let run = forage(tmp.path(), &["run", "scale-1m", "--runs", "50", "--max-hours", "0.01", "--out", "big"]);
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
