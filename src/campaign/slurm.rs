//! Beyond one machine: the campaign as Slurm job arrays, one array per level of the job tree
//! (preparation → consolidation → tests), each level submitted with `--dependency=afterok:` on the one
//! before. A task runs `unsatdem run jobs/<job>/job.toml --out jobs/<job>` (or `unsatdem resume` where a
//! checkpoint exists), so the job folders are those of an in-process campaign and `--collect` reads both.

use super::CampaignError;
use super::estimate::Estimate;
use super::identity::{JobRecord, JobStatus, read_record, write_record};
use super::plan::Plan;
use super::schedule::{describe, job_dir};
use super::summary::PlanFile;
use crate::atomic::write_atomic;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// File name of the script in the export folder.
pub const SCRIPT: &str = "campaign.slurm";
/// Scenario file of a job in its folder.
pub const JOB_SCENARIO: &str = "job.toml";
/// Time limit of a level: its longest estimated job times this margin, at least one hour.
pub const TIME_MARGIN: f64 = 3.0;

/// `D-HH:MM:SS` (Slurm's time format), rounded up to the minute.
pub fn slurm_time(seconds: f64) -> String {
    let minutes = (seconds / 60.0).ceil().max(1.0) as u64;
    let (d, h, m) = (minutes / 1440, (minutes / 60) % 24, minutes % 60);
    format!("{d}-{h:02}:{m:02}:00")
}

/// Write `dir/plan.json`, `dir/jobs/<job>/job.toml` (+ `job.json`) and `dir/campaign.slurm`. Job folders
/// that already hold results of the same job are kept; those of another scenario are refused without
/// `force` (and emptied with it).
pub fn export_slurm(
    plan: &Plan,
    estimate: &Estimate,
    dir: &Path,
    threads: usize,
    force: bool,
) -> Result<PathBuf, CampaignError> {
    let mut conflicts = Vec::new();
    for job in &plan.jobs {
        let jd = job_dir(dir, &job.name);
        if let Ok(Some(r)) = read_record(&jd)
            && r.identity != job.identity
        {
            conflicts.push(job.name.clone());
        }
    }
    if !conflicts.is_empty() && !force {
        return Err(CampaignError::Conflict(format!(
            "{}: job folder(s) of another scenario or version: {} (use --force to replace them)",
            dir.display(),
            conflicts.join(", ")
        )));
    }
    for job in &plan.jobs {
        let jd = job_dir(dir, &job.name);
        if conflicts.contains(&job.name) {
            std::fs::remove_dir_all(&jd).map_err(CampaignError::io(&jd))?;
        }
        std::fs::create_dir_all(&jd).map_err(CampaignError::io(&jd))?;
        write_atomic(&jd.join(JOB_SCENARIO), job.toml.as_bytes())
            .map_err(CampaignError::io(&jd))?;
        if read_record(&jd).ok().flatten().is_none() {
            write_record(&jd, &JobRecord::new(plan, job, JobStatus::Exported, 0))?;
        }
    }
    PlanFile::new(plan, Some(estimate.clone())).write(dir)?;
    let path = dir.join(SCRIPT);
    write_atomic(&path, script(plan, estimate, threads).as_bytes())
        .map_err(CampaignError::io(&path))?;
    Ok(path)
}

/// The Slurm script: arrays per level, the task body, and the submission chain.
pub fn script(plan: &Plan, estimate: &Estimate, threads: usize) -> String {
    let levels = plan.levels();
    let mut s = String::new();
    script_header(&mut s, plan, threads);
    level_arrays(&mut s, plan, estimate, &levels);
    task_body(&mut s, levels.len());
    submission(&mut s, &levels);
    s
}

/// The comment on how to submit and collect, and the `#SBATCH` settings.
fn script_header(s: &mut String, plan: &Plan, threads: usize) {
    let _ = writeln!(s, "#!/bin/bash");
    let _ = writeln!(
        s,
        "# unsatdem campaign \"{}\" ({}), exported by unsatdem {}.",
        plan.name,
        describe(plan),
        crate::VERSION
    );
    s.push_str(
        "# Submit with `bash campaign.slurm` (from any folder): one Slurm job array per level of the job tree,\n\
         # each level submitted with --dependency=afterok on the level before it. A task runs one job:\n\
         # `unsatdem run jobs/<job>/job.toml --out jobs/<job>`, or `unsatdem resume jobs/<job>` where a\n\
         # checkpoint exists (a resubmitted campaign continues interrupted jobs; finished ones return at once).\n\
         # Set UNSATDEM to the program's path if it is not on PATH. Time limits come from the estimate on the\n\
         # exporting machine (x3, at least 1 h): edit TIME_<level> for your cluster.\n\
         # Then, with the job folders in ./jobs: `unsatdem campaign --collect <this folder>`.\n",
    );
    let _ = writeln!(
        s,
        "#SBATCH --job-name=unsatdem-{}",
        plan.name.replace(|c: char| !c.is_ascii_alphanumeric(), "_")
    );
    let _ = writeln!(s, "#SBATCH --cpus-per-task={}", threads.max(1));
    let _ = writeln!(s, "#SBATCH --output=logs/%x-%A_%a.out");
    s.push_str("set -euo pipefail\n\nUNSATDEM=\"${UNSATDEM:-unsatdem}\"\n\n");
}

/// Per level, its job names and its time limit.
fn level_arrays(s: &mut String, plan: &Plan, estimate: &Estimate, levels: &[Vec<usize>]) {
    let names = ["preparation", "consolidation", "tests"];
    for (l, jobs) in levels.iter().enumerate() {
        let level = l + 1;
        let _ = writeln!(
            s,
            "# Level {level}: {}.",
            names[super::plan::level(plan.jobs[jobs[0]].kind) - 1]
        );
        let _ = writeln!(
            s,
            "LEVEL_{level}=({})",
            jobs.iter()
                .map(|&k| plan.jobs[k].name.as_str())
                .collect::<Vec<_>>()
                .join(" ")
        );
        let longest = jobs
            .iter()
            .map(|&k| estimate.jobs.get(k).map_or(0.0, |e| e.2))
            .fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "TIME_{level}={}",
            slurm_time((longest * TIME_MARGIN).max(3600.0))
        );
    }
}

/// What an array task does: run or resume its job.
fn task_body(s: &mut String, levels: usize) {
    s.push_str(
        "\nrun_job() {\n\
         \x20 local dir=\"jobs/$1\"\n\
         \x20 local threads=\"${SLURM_CPUS_PER_TASK:-1}\"\n\
         \x20 if [ -f \"$dir/checkpoint.bin\" ]; then\n\
         \x20   \"$UNSATDEM\" --threads \"$threads\" resume \"$dir\"\n\
         \x20 else\n\
         \x20   \"$UNSATDEM\" --threads \"$threads\" run \"$dir/job.toml\" --out \"$dir\"\n\
         \x20 fi\n\
         }\n\n\
         if [ -n \"${SLURM_ARRAY_TASK_ID:-}\" ]; then\n\
         \x20 cd \"${SLURM_SUBMIT_DIR:?}\"\n\
         \x20 case \"${CAMPAIGN_LEVEL:?}\" in\n",
    );
    for l in 1..=levels {
        let _ = writeln!(s, "    {l}) jobs=(\"${{LEVEL_{l}[@]}}\") ;;");
    }
    s.push_str(
        "    *) echo \"unknown CAMPAIGN_LEVEL $CAMPAIGN_LEVEL\" >&2; exit 2 ;;\n\
         \x20 esac\n\
         \x20 run_job \"${jobs[$SLURM_ARRAY_TASK_ID]}\"\n\
         \x20 exit\n\
         fi\n\n\
         cd \"$(dirname \"$0\")\"\n\
         mkdir -p logs\n",
    );
}

/// The chain of `sbatch` calls, each level after the one before.
fn submission(s: &mut String, levels: &[Vec<usize>]) {
    for (l, jobs) in levels.iter().enumerate() {
        let level = l + 1;
        let dep = if level > 1 {
            format!(" --dependency=afterok:${}", format_args!("L{}", level - 1))
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "L{level}=$(sbatch --parsable --array=0-{} --time=\"$TIME_{level}\"{dep} --export=ALL,CAMPAIGN_LEVEL={level} {SCRIPT})",
            jobs.len() - 1
        );
        let _ = writeln!(s, "L{level}=${{L{level}%%;*}}");
    }
    let _ = writeln!(
        s,
        "echo \"submitted: {}\"",
        (1..=levels.len())
            .map(|l| format!("level {l} = job $L{l}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
}
