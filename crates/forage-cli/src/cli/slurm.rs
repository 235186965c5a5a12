//! `forage slurm`: writes the sbatch scripts that run a job as a Slurm job array, one shard
//! per array task, and a merge job that waits for the array (`afterok`); with `--submit`
//! it submits both and prints their ids. Slurm does the scheduling; forage only slices the
//! job (`run --shard`) and puts it back together (`merge`).

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

use forage::{Scenario, config};

use crate::cli::args::SlurmArgs;
use crate::cli::output::{safe_name, write_atomic};
use crate::cli::{UsageError, count, source};

/// The folder, inside the output folder, that holds the scripts, shards and logs.
pub const SLURM_DIR: &str = "slurm";

pub fn execute_slurm(args: &SlurmArgs) -> Result<()> {
    let mut scenario = source::load(&args.scenario)?;
    args.job.apply(&mut scenario)?;
    let units = scenario.runs * scenario.variants.len() as u64;
    if args.tasks > units {
        return Err(UsageError(format!(
            "--tasks {} is more than the job's {} (variants × runs); use at most {units}",
            args.tasks,
            count(units, "run", "runs")
        ))
        .into());
    }
    let out = args.job.out.clone().unwrap_or_else(|| PathBuf::from("forage-out").join(&scenario.name));
    let out = absolute(&out)?;
    let dir = out.join(SLURM_DIR);
    // The scripts describe a new job: shards of an earlier one must not be merged into it.
    let shards = dir.join("shards");
    if shards.exists() {
        std::fs::remove_dir_all(&shards).with_context(|| format!("cannot clear {}", shards.display()))?;
    }
    for (flag, value) in [("--partition", &args.partition), ("--time", &args.time)] {
        if let Some(v) = value
            && (v.is_empty() || !v.chars().all(|c| c.is_ascii_alphanumeric() || "-_:.,".contains(c)))
        {
            return Err(UsageError(format!("{flag} `{v}` is not a Slurm value (letters, digits and -_:.,)")).into());
        }
    }
    std::fs::create_dir_all(dir.join("logs"))
        .map_err(|e| UsageError(format!("cannot create {}: {e}", dir.join("logs").display())))?;
    let write =
        |name: &str, text: &str| write_atomic(&dir, name, |w| Ok(std::io::Write::write_all(w, text.as_bytes())?));
    write("scenario.toml", &config::to_toml(&scenario))?;
    let forage = std::env::current_exe().context("cannot find the forage binary's own path")?;
    let scripts = Scripts::new(&scenario, args, &forage, &out);
    let array_path = dir.join("array.sbatch");
    let merge_path = dir.join("merge.sbatch");
    write("array.sbatch", &scripts.array)?;
    write("merge.sbatch", &scripts.merge)?;
    if !args.job.quiet {
        println!("wrote {}", array_path.display());
        println!("wrote {}", merge_path.display());
    }
    if !args.submit {
        if args.job.quiet {
            return Ok(());
        }
        println!("\nsubmit with:");
        println!("  jid=$(sbatch --parsable {})", array_path.display());
        println!("  sbatch --dependency=afterok:$jid {}", merge_path.display());
        return Ok(());
    }
    let array_id = sbatch(&[array_path.as_os_str().to_string_lossy().as_ref()])?;
    let merge_id =
        sbatch(&[&format!("--dependency=afterok:{array_id}"), merge_path.as_os_str().to_string_lossy().as_ref()])?;
    println!("array job: {array_id}");
    println!("merge job: {merge_id}");
    if !args.job.quiet {
        println!("watch with: squeue -j {array_id},{merge_id}");
        println!("results: {} (when the merge job has finished)", out.display());
    }
    Ok(())
}

fn absolute(path: &Path) -> Result<PathBuf> {
    if path.is_absolute() {
        return Ok(path.to_path_buf());
    }
    Ok(std::env::current_dir().context("cannot read the current folder")?.join(path))
}

/// Runs `sbatch --parsable ARGS` and returns the job id it prints.
fn sbatch(args: &[&str]) -> Result<String> {
    let output = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .map_err(|e| UsageError(format!("cannot run sbatch (is Slurm installed and on PATH?): {e}")))?;
    if !output.status.success() {
        bail!("sbatch {} failed: {}", args.join(" "), String::from_utf8_lossy(&output.stderr).trim());
    }
    let text = String::from_utf8_lossy(&output.stdout);
    // `--parsable` prints "jobid" or "jobid;cluster".
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!("sbatch printed no job id: {text:?}");
    }
    Ok(id)
}

/// Quotes a path for a bash script.
fn quote(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', r"'\''"))
}

struct Scripts {
    array: String,
    merge: String,
}

impl Scripts {
    fn new(scenario: &Scenario, args: &SlurmArgs, forage: &Path, out: &Path) -> Scripts {
        let dir = out.join(SLURM_DIR);
        let mut options = String::new();
        if let Some(partition) = &args.partition {
            options.push_str(&format!("#SBATCH --partition={partition}\n"));
        }
        if let Some(time) = &args.time {
            options.push_str(&format!("#SBATCH --time={time}\n"));
        }
        let n = args.tasks;
        // The scenario's name may hold anything; scripts get a safe job name and a quoted copy.
        let job = safe_name(&scenario.name);
        let label = quote(Path::new(&scenario.name.replace(['\n', '\r'], " ")));
        let array = format!(
            r#"#!/bin/bash
# forage: scenario {job} as a Slurm job array of {tasks}. Generated by `forage slurm`; edit
# it freely. Each array task runs one shard (a fixed, cost-balanced slice of the job's
# variant × run units) into its own folder; the merge job (merge.sbatch, submitted with
# --dependency=afterok on this array) puts the shards together into the usual outputs.
# To rerun failed tasks only:  sbatch --array=3,7 {array_path}
# then merge again:            sbatch {merge_path}   (or run its last line by hand)
#SBATCH --job-name=forage-{job}
#SBATCH --array=1-{n}
#SBATCH --cpus-per-task={cpus}
#SBATCH --output={logs}/shard-%a.log
{options}set -euo pipefail

FORAGE={forage}
SCENARIO={scenario}
SHARD_DIR={shards}/"$SLURM_ARRAY_TASK_ID"
NAME={label}

# The merge names this log when it finds the shard incomplete.
export FORAGE_SHARD_LOG={logs}/shard-"$SLURM_ARRAY_TASK_ID".log
echo "forage shard $SLURM_ARRAY_TASK_ID/{n} of $NAME on $(hostname), ${{SLURM_CPUS_PER_TASK:-1}} cpus"
"$FORAGE" run "$SCENARIO" --shard "$SLURM_ARRAY_TASK_ID/{n}" --threads {threads} --out "$SHARD_DIR" --quiet
"#,
            tasks = count(n, "task", "tasks"),
            cpus = args.cpus_per_task,
            threads =
                args.job.threads.map_or_else(|| String::from(r#""${SLURM_CPUS_PER_TASK:-1}""#), |t| t.to_string()),
            logs = quote(&dir.join("logs")),
            forage = quote(forage),
            scenario = quote(&dir.join("scenario.toml")),
            shards = quote(&dir.join("shards")),
            array_path = dir.join("array.sbatch").display(),
            merge_path = dir.join("merge.sbatch").display(),
        );
        let merge = format!(
            r#"#!/bin/bash
# forage: merges the {n_shards} of scenario {job} into its output folder. Generated by `forage slurm`.
# `forage merge` checks that every shard belongs to the same scenario and that every unit is
# there exactly once, names what is missing (with the shard's log), and writes the outputs
# and figures, byte-identical to `forage run` on one machine.
#SBATCH --job-name=forage-{job}-merge
#SBATCH --cpus-per-task=1
#SBATCH --output={logs}/merge.log
{options}set -euo pipefail

{forage} merge {out} {shards}/*
"#,
            n_shards = count(n, "shard", "shards"),
            out = quote(out),
            logs = quote(&dir.join("logs")),
            forage = quote(forage),
            shards = quote(&dir.join("shards")),
        );
        Scripts { array, merge }
    }
}
