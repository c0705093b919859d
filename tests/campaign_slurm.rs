//! The Slurm export (issue 8): one valid scenario per job (each passes `unsatdem check` once its parent
//! ran), a script whose job arrays follow the job tree (checked by parsing it and by submitting it to a stand-in `sbatch`), tasks
//! that run the jobs, and `--collect` building the same summary as the in-process campaign.

mod campaign_support;

use campaign_support::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// LEVEL_k=(...) arrays of the script, in order.
fn levels(script: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for line in script.lines() {
        if let Some(rest) = line.strip_prefix("LEVEL_") {
            let (k, list) = rest.split_once("=(").expect("LEVEL_k=(...)");
            assert_eq!(
                k.parse::<usize>().unwrap(),
                out.len() + 1,
                "levels in order"
            );
            let list = list.strip_suffix(')').expect("one line per level");
            out.push(list.split_whitespace().map(str::to_string).collect());
        }
    }
    out
}

/// The `sbatch` lines of the submission part: (level, array size, dependency).
fn submissions(script: &str) -> Vec<(usize, usize, Option<String>)> {
    script
        .lines()
        .filter(|l| l.contains("$(sbatch "))
        .map(|l| {
            let level: usize = l[1..l.find('=').unwrap()].parse().unwrap();
            let arg = |name: &str| {
                l.split_whitespace()
                    .find_map(|w| w.strip_prefix(name))
                    .map(|v| v.trim_end_matches(')').to_string())
            };
            let array = arg("--array=0-").unwrap().parse::<usize>().unwrap() + 1;
            assert_eq!(
                arg("--export=ALL,CAMPAIGN_LEVEL=").as_deref(),
                Some(level.to_string().as_str()),
                "{l}"
            );
            (level, array, arg("--dependency="))
        })
        .collect()
}

#[test]
fn export_writes_valid_scenarios_and_a_script_in_dependency_order() {
    let root = tmp("slurm");
    let dir = root.join("export");
    let o = ok(bin()
        .args(["campaign", TINY, "--export", "slurm"])
        .arg(&dir)
        .output()
        .unwrap());
    assert!(stderr(&o).contains("campaign.slurm"));
    let plan: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    let jobs = plan["jobs"].as_array().unwrap();
    assert_eq!(
        jobs.iter()
            .map(|j| j["name"].as_str().unwrap())
            .collect::<Vec<_>>(),
        TINY_JOBS
    );
    // Every job scenario is valid on its own and already resolved (check prints it unchanged); a job that
    // branches from another is refused by check, naming only its `sample.from`, until that one has run.
    for job in TINY_JOBS {
        let file = dir.join("jobs").join(job).join("job.toml");
        let checked = bin().arg("check").arg(&file).output().unwrap();
        if job == TINY_JOBS[0] {
            assert_eq!(
                String::from_utf8_lossy(&ok(checked).stdout),
                std::fs::read_to_string(&file).unwrap(),
                "{job}"
            );
        } else {
            let msg = stderr(&checked);
            assert_eq!(checked.status.code(), Some(2), "{job}: {msg}");
            assert!(
                msg.contains("sample.from") && msg.contains("no finished run"),
                "{job}: {msg}"
            );
            assert_eq!(
                msg.matches("field `").count(),
                1,
                "{job}: one error only: {msg}"
            );
        }
    }

    let script = std::fs::read_to_string(dir.join("campaign.slurm")).unwrap();
    let lv = script_in_dependency_order(&script, jobs);
    submissions_wait_on_their_previous_level(&root, &dir, &lv);
}

/// The script runs every job once, each after its parent's level, and level k depends on level k − 1;
/// returns the jobs of each level.
fn script_in_dependency_order(script: &str, jobs: &[Value]) -> Vec<Vec<String>> {
    let lv = levels(script);
    let level_of: BTreeMap<String, usize> = lv
        .iter()
        .enumerate()
        .flat_map(|(k, l)| l.iter().map(move |j| (j.clone(), k + 1)))
        .collect();
    assert_eq!(level_of.len(), TINY_JOBS.len());
    assert_eq!(lv.iter().map(Vec::len).sum::<usize>(), TINY_JOBS.len());
    for j in jobs {
        let name = j["name"].as_str().unwrap();
        if let Some(parent) = j["parent"].as_str() {
            assert!(
                level_of[parent] < level_of[name],
                "{parent} must run before {name}"
            );
        }
    }
    let subs = submissions(script);
    assert_eq!(subs.len(), lv.len());
    for (k, (level, size, dep)) in subs.iter().enumerate() {
        assert_eq!(*level, k + 1, "levels submitted in order");
        assert_eq!(*size, lv[k].len());
        let want = (k > 0).then(|| format!("afterok:$L{k}"));
        assert_eq!(dep, &want, "level {level}");
    }

    lv
}

/// Submitted to a stand-in sbatch, each level waits on the job id the previous submission returned.
fn submissions_wait_on_their_previous_level(root: &Path, dir: &Path, lv: &[Vec<String>]) {
    let stub = root.join("bin");
    std::fs::create_dir_all(&stub).unwrap();
    let log = root.join("sbatch.log");
    std::fs::write(
        stub.join("sbatch"),
        "#!/bin/bash\necho \"$@\" >> \"$SBATCH_LOG\"\nn=$(wc -l < \"$SBATCH_LOG\")\necho \"$((4000 + n));cluster\"\n",
    )
    .unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(stub.join("sbatch"), std::fs::Permissions::from_mode(0o755))
            .unwrap();
    }
    let path = format!(
        "{}:{}",
        stub.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    ok(std::process::Command::new("bash")
        .arg(dir.join("campaign.slurm"))
        .current_dir(root)
        .env("PATH", path)
        .env("SBATCH_LOG", &log)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap());
    let calls: Vec<String> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect();
    assert_eq!(calls.len(), lv.len());
    for (k, call) in calls.iter().enumerate() {
        assert!(
            call.contains(&format!("--array=0-{}", lv[k].len() - 1)),
            "{call}"
        );
        assert!(
            call.contains(&format!("CAMPAIGN_LEVEL={}", k + 1)),
            "{call}"
        );
        if k > 0 {
            assert!(
                call.contains(&format!("--dependency=afterok:{}", 4000 + k)),
                "{call}"
            );
        } else {
            assert!(!call.contains("--dependency"), "{call}");
        }
    }
}

/// Run the script's tasks as Slurm would (level by level), collect, and compare with the in-process
/// campaign: the same files bit for bit and the same summary.
#[test]
fn exported_jobs_run_as_tasks_and_collect_like_the_in_process_campaign() {
    let root = tmp("slurm-run");
    let dir = root.join("export");
    ok(bin()
        .args(["campaign", TINY, "--export", "slurm"])
        .arg(&dir)
        .output()
        .unwrap());
    let script = std::fs::read_to_string(dir.join("campaign.slurm")).unwrap();
    for (k, level) in levels(&script).iter().enumerate() {
        for task in 0..level.len() {
            ok(std::process::Command::new("bash")
                .arg(dir.join("campaign.slurm"))
                .current_dir(&root)
                .env("SLURM_ARRAY_TASK_ID", task.to_string())
                .env("CAMPAIGN_LEVEL", (k + 1).to_string())
                .env("SLURM_SUBMIT_DIR", &dir)
                .env("SLURM_CPUS_PER_TASK", "1")
                .env("UNSATDEM", env!("CARGO_BIN_EXE_unsatdem"))
                .output()
                .unwrap());
        }
    }
    let o = ok(bin()
        .args(["campaign", "--collect"])
        .arg(&dir)
        .output()
        .unwrap());
    assert!(!stderr(&o).contains("not finished"), "{}", stderr(&o));
    let local = root.join("local");
    ok(campaign(TINY, &local, &[]));
    assert_same_results(&local, &dir, &TINY_JOBS);
    assert_eq!(
        std::fs::read(local.join("campaign.csv")).unwrap(),
        std::fs::read(dir.join("campaign.csv")).unwrap()
    );
    let (_, rows) = read_csv(&dir.join("campaign.csv"));
    assert_eq!(rows.len(), 2);
    assert!(Path::new(&dir.join("report.html")).is_file());

    // A job folder that holds another scenario is not counted as finished.
    let scenario = dir.join("jobs").join(TINY_JOBS[3]).join("scenario.toml");
    let text = std::fs::read_to_string(&scenario).unwrap();
    std::fs::write(&scenario, text.replace("seed = 3", "seed = 4")).unwrap();
    ok(bin()
        .args(["campaign", "--collect"])
        .arg(&dir)
        .output()
        .unwrap());
    let (header, rows) = read_csv(&dir.join("campaign.csv"));
    let status = header.iter().position(|h| h == "status").unwrap();
    assert_eq!(rows[1][status], "changed");
}
