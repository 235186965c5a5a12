//! Shards and merge through the real CLI (the Slurm path itself is tested by
//! tests/slurm/run.sh on a real cluster): shard + merge equals the local run byte for byte, and
//! merge refuses missing, doubled and foreign shards, saying which.

use crate::cli::{SHORT, check_error, forage, read, write};

const OUTPUTS: [&str; 6] =
    ["scenario.toml", "timeseries.csv", "robots.csv", "summary.json", "fig-foraging.svg", "fig-ratio.png"];

#[test]
fn shards_merged_equal_the_local_run_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    assert_eq!(forage(tmp.path(), &["run", "short.toml", "--out", "local", "-q"]).code(), 0);
    for i in 1..=3 {
        let run =
            forage(tmp.path(), &["run", "short.toml", "--shard", &format!("{i}/3"), "--out", &format!("s/{i}"), "-q"]);
        assert_eq!(run.code(), 0, "{}", run.stderr());
    }
    let merge = forage(tmp.path(), &["merge", "merged", "s/3", "s/1", "s/2", "-q"]);
    assert_eq!(merge.code(), 0, "{}", merge.stderr());
    for file in OUTPUTS {
        let local = std::fs::read(tmp.path().join("local").join(file)).unwrap();
        let merged = std::fs::read(tmp.path().join("merged").join(file)).unwrap();
        assert!(local == merged, "{file} differs after merge");
    }
}

#[test]
fn merge_names_missing_doubled_and_foreign_shards() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    for i in 1..=2 {
        assert_eq!(
            forage(tmp.path(), &["run", "short.toml", "--shard", &format!("{i}/2"), "--out", &format!("s/{i}"), "-q"])
                .code(),
            0
        );
    }
    // Missing: shard 2 not given.
    check_error(&forage(tmp.path(), &["merge", "m", "s/1"]), 2, &["missing", "shard 2/2"]);
    // Doubled: shard 1 given twice under two names.
    std::fs::create_dir_all(tmp.path().join("copy")).unwrap();
    for entry in std::fs::read_dir(tmp.path().join("s/1")).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), tmp.path().join("copy").join(entry.file_name())).unwrap();
    }
    check_error(&forage(tmp.path(), &["merge", "m", "s/1", "s/2", "copy"]), 2, &["doubled"]);
    // Foreign: a shard of another seed.
    let run = forage(tmp.path(), &["run", "short.toml", "--seed", "99", "--shard", "1/2", "--out", "other", "-q"]);
    assert_eq!(run.code(), 0);
    check_error(&forage(tmp.path(), &["merge", "m", "s/1", "other"]), 2, &["another job", "hash"]);
    // Not a shard at all, and bad shard specs.
    check_error(&forage(tmp.path(), &["merge", "m", "short.toml"]), 2, &["not a shard folder"]);
    for bad in ["0/2", "3/2", "x"] {
        check_error(&forage(tmp.path(), &["run", "short.toml", "--shard", bad]), 2, &["--shard"]);
    }
    assert!(!tmp.path().join("m/summary.json").exists(), "a refused merge writes no summary");
}

#[test]
fn slurm_writes_commented_array_and_merge_scripts() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(
        tmp.path(),
        &[
            "slurm",
            "short.toml",
            "--tasks",
            "4",
            "--partition",
            "batch",
            "--time",
            "00:10:00",
            "--cpus-per-task",
            "2",
            "--out",
            "c",
        ],
    );
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let array = read(tmp.path().join("c/slurm/array.sbatch"));
    for words in [
        "#SBATCH --array=1-4",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --partition=batch",
        "#SBATCH --time=00:10:00",
        "--shard \"$SLURM_ARRAY_TASK_ID/4\"",
        "SLURM_CPUS_PER_TASK",
        "shard-%a.log",
        "# ",
    ] {
        assert!(array.contains(words), "array.sbatch lacks {words:?}:\n{array}");
    }
    let merge = read(tmp.path().join("c/slurm/merge.sbatch"));
    assert!(merge.contains(" merge ") && merge.contains("slurm/shards'/*"), "{merge}");
    assert!(run.stdout().contains("afterok"), "the submit commands are printed: {}", run.stdout());
    check_error(&forage(tmp.path(), &["slurm", "short.toml", "--tasks", "7"]), 2, &["--tasks 7", "6 runs"]);
}

#[test]
fn a_reused_shard_folder_drops_the_old_jobs_units() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    assert_eq!(forage(tmp.path(), &["run", "short.toml", "--shard", "1/2", "--out", "s1", "-q"]).code(), 0);
    assert_eq!(forage(tmp.path(), &["run", "short.toml", "--shard", "2/2", "--out", "s2", "-q"]).code(), 0);
    // Shard 2 again, for another seed: its folder must not keep seed 11's units.
    assert_eq!(
        forage(tmp.path(), &["run", "short.toml", "--seed", "5", "--shard", "2/2", "--out", "s2", "-q"]).code(),
        0
    );
    check_error(&forage(tmp.path(), &["merge", "m", "s1", "s2"]), 2, &["another job"]);
    // Rerun for the right seed, the folder merges again.
    assert_eq!(forage(tmp.path(), &["run", "short.toml", "--shard", "2/2", "--out", "s2", "-q"]).code(), 0);
    assert_eq!(forage(tmp.path(), &["merge", "m", "s1", "s2", "-q"]).code(), 0);
}
