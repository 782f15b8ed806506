//! The `slurm` executor against a real one-node Slurm (`scripts/slurm-local.sh start`, which
//! `scripts/test.sh` runs and which sets `GADRL_SLURM_TESTS=1`): the same evaluations as the
//! local executor, a driver killed and resumed, a cancelled array task, bad executor configs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::records;

/// One test at a time on the two-CPU cluster (each would slow the others' tasks).
static CLUSTER: Mutex<()> = Mutex::new(());

/// The small tune's records on the local executor, computed once: what every run of it on
/// Slurm — uninterrupted, killed and resumed, interrupted and resumed — must write.
fn local_reference() -> &'static [Value] {
    static REFERENCE: OnceLock<Vec<Value>> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        assert_ok(&run_tune(
            dir.path(),
            "local.toml",
            &config(""),
            "local",
            false,
        ));
        records(&dir.path().join("local/tune"))
    })
}

/// The issue's small tune: point_reach, an 8 × 2 GA (8 + 2 × 4 evaluations).
fn config(executor: &str) -> String {
    format!(
        r#"
[tune]
name = "small"
seed = 1
optimizer = {{ type = "ga", population = 8, generations = 2, children_per_generation = 4 }}
stop = {{ rule = "first_reach", threshold = 0.5 }}
max_epochs = 5
space = "recommended"
threads = 2
{executor}

[objective]
type = "train"
n_test_episodes = 5
task = {{ type = "point_reach" }}
agent = {{ type = "ddpg_her", hidden = [64, 64], n_cycles = 8 }}
"#
    )
}

/// The small tune made smaller: a 4 + 2 GA (4 + 1 × 2 evaluations), for tests of one fault.
fn smaller(config: String) -> String {
    let text = config.replace(
        "population = 8, generations = 2, children_per_generation = 4",
        "population = 4, generations = 1, children_per_generation = 2",
    );
    assert_ne!(text, config);
    text
}

fn slurm_executor(extra: &str) -> String {
    format!(
        "executor = {{ type = \"slurm\", max_parallel = 2, poll_s = 0.3, grace_s = 1.0{extra} }}"
    )
}

/// Whether to run: `GADRL_SLURM_TESTS=1` (set by scripts/test.sh once its cluster is up)
/// requires a working Slurm; without it the test says so and passes (a plain `cargo test`
/// on a machine without Slurm).
fn slurm_wanted() -> bool {
    if std::env::var("GADRL_SLURM_TESTS").as_deref() != Ok("1") {
        eprintln!("not run: GADRL_SLURM_TESTS is not 1 (./scripts/test.sh starts a local Slurm)");
        return false;
    }
    let sinfo = Command::new("sinfo").arg("--noheader").output();
    assert!(
        sinfo.as_ref().is_ok_and(|o| o.status.success()),
        "GADRL_SLURM_TESTS=1 but sinfo fails: {sinfo:?}"
    );
    true
}

fn gadrl(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gadrl"));
    c.current_dir(dir).args(args).arg("--quiet");
    c
}

fn run_tune(dir: &Path, file: &str, text: &str, out: &str, resume: bool) -> Output {
    std::fs::write(dir.join(file), text).unwrap();
    let mut args = vec!["tune", file, "--out", out];
    if resume {
        args.push("--resume");
    }
    gadrl(dir, &args).output().unwrap()
}

fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "status {:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

/// How many times each index was evaluated, from the array tasks' output.
fn evaluations_run(tune: &Path) -> std::collections::BTreeMap<u64, usize> {
    let mut runs = std::collections::BTreeMap::new();
    for entry in std::fs::read_dir(tune.join("slurm")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "out") {
            for line in std::fs::read_to_string(&path).unwrap().lines() {
                // `gadrl evaluate`'s last line: "evaluation #I: fitness …".
                let finished = line
                    .strip_prefix("evaluation #")
                    .and_then(|rest| rest.split_once(": fitness"));
                if let Some((index, _)) = finished {
                    *runs.entry(index.parse::<u64>().unwrap()).or_insert(0) += 1;
                }
            }
        }
    }
    runs
}

/// This tune's array tasks that are running, as `<array>_<task>`.
fn running_tasks() -> Vec<String> {
    let out = Command::new("squeue")
        .args(["--me", "--noheader", "--array", "--format=%F_%K|%j|%T"])
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.contains("|gadrl-small-") && l.ends_with("|RUNNING"))
        .map(|l| l.split('|').next().unwrap().to_string())
        .collect()
}

fn wait_for(what: &str, limit: Duration, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn lines(path: &PathBuf) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count())
}

#[test]
fn the_slurm_executor_writes_the_local_executors_evaluations() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let slurm = config(&slurm_executor(""));
    assert_ok(&run_tune(dir.path(), "slurm.toml", &slurm, "slurm", false));
    let (local, on_slurm) = (local_reference(), records(&dir.path().join("slurm/tune")));
    assert_eq!(on_slurm.len(), 16);
    assert_eq!(local, on_slurm);
    // Some candidates reached the target, some did not: the GA had something to select.
    let fitness: std::collections::BTreeSet<String> =
        local.iter().map(|r| r["fitness"].to_string()).collect();
    assert!(fitness.len() > 1, "{fitness:?}");
    // Every evaluation ran once, as an array task.
    let runs = evaluations_run(&dir.path().join("slurm/tune"));
    assert_eq!(runs.len(), 16);
    assert!(runs.values().all(|n| *n == 1), "{runs:?}");
    // One array per batch: the population, then each generation's children.
    let tune = dir.path().join("slurm/tune/slurm");
    for n in 0..3 {
        assert!(tune.join(format!("submit-{n}.sh")).exists());
    }
    assert!(!tune.join("submit-3.sh").exists());
}

#[test]
fn a_killed_driver_resumes_its_running_array_tasks() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let text = config(&slurm_executor(""));
    std::fs::write(dir.path().join("t.toml"), &text).unwrap();

    let mut child = gadrl(dir.path(), &["tune", "t.toml", "--out", "killed"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let log = dir.path().join("killed/tune/evaluations.jsonl");
    // Mid-generation: the first children's array submitted, some of the batch recorded,
    // tasks running.
    wait_for("the first generation", Duration::from_secs(120), || {
        dir.path().join("killed/tune/slurm/submit-1.json").exists()
            && lines(&log) >= 9
            && !running_tasks().is_empty()
    });
    child.kill().unwrap();
    child.wait().unwrap();
    let killed_at = lines(&log);
    assert!(killed_at < 16, "the tune finished before the kill");
    let state: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("killed/tune/state.json")).unwrap(),
    )
    .unwrap();
    assert!(
        state["running"].as_array().is_some_and(|r| !r.is_empty()),
        "state.json keeps the running tasks' job ids: {state}"
    );

    assert_ok(&run_tune(dir.path(), "t.toml", &text, "killed", true));
    let tune = dir.path().join("killed/tune");
    assert_eq!(records(&tune), local_reference());
    let runs = evaluations_run(&tune);
    assert_eq!(runs.len(), 16);
    assert!(
        runs.values().all(|n| *n == 1),
        "an index was evaluated twice: {runs:?}"
    );
}

/// Runs the small tune with `retries`, cancels one running array task with `scancel`, and
/// returns the record of that task's candidate and the directory.
fn cancel_one_task(retries: u32) -> (Output, u64, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    // A smaller GA (4 + 2 evaluations): the cancelled task is what is tested here.
    let text = smaller(config(&slurm_executor(&format!(", retries = {retries}"))));
    assert!(text.contains("population = 4"));
    std::fs::write(dir.path().join("t.toml"), &text).unwrap();
    let child = gadrl(dir.path(), &["tune", "t.toml", "--out", "o"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let tune = dir.path().join("o/tune");
    // A running task and its candidate, from the job ids the driver keeps in state.json.
    let mut victim = None;
    wait_for("a running array task", Duration::from_secs(120), || {
        let Ok(text) = std::fs::read_to_string(tune.join("state.json")) else {
            return false;
        };
        let state: Value = serde_json::from_str(&text).unwrap();
        let running = running_tasks();
        victim = state["running"].as_array().and_then(|handles| {
            handles.iter().find_map(|h| {
                let job = h["job"].as_str()?.to_string();
                running
                    .contains(&job)
                    .then(|| (job, h["index"].as_u64().unwrap()))
            })
        });
        victim.is_some()
    });
    let (job, index) = victim.unwrap();
    assert!(Command::new("scancel")
        .arg(&job)
        .status()
        .unwrap()
        .success());
    (child.wait_with_output().unwrap(), index, dir)
}

#[test]
fn a_cancelled_array_task_is_retried_then_lost_and_run_again_on_resume() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    // With a retry, the cancelled evaluation runs again and succeeds.
    let (out, index, dir) = cancel_one_task(1);
    assert_ok(&out);
    let tune = dir.path().join("o/tune");
    let all = records(&tune);
    assert_eq!(all.len(), 6, "the tune ended with every record");
    let record = all
        .iter()
        .find(|r| r["index"].as_u64() == Some(index))
        .unwrap();
    assert_eq!(record["status"]["kind"], "ok", "{record}");
    let runs = evaluations_run(&tune);
    assert_eq!(runs.get(&index), Some(&1), "{runs:?}");
    // Without one, it is lost — the cluster's failure, not the candidate's: the tune stops
    // (exit 1, Slurm's reason), nothing of it is recorded, and a resume runs it.
    let (out, index, dir) = cancel_one_task(0);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("evaluation #{index} ended without a result"))
            && err.contains("CANCELLED"),
        "{err}"
    );
    let tune = dir.path().join("o/tune");
    assert!(
        records(&tune)
            .iter()
            .all(|r| r["index"].as_u64() != Some(index)),
        "the lost evaluation was recorded"
    );
    let text = std::fs::read_to_string(dir.path().join("t.toml")).unwrap();
    let out = run_tune(dir.path(), "t.toml", &text, "o", true);
    assert_ok(&out);
    let all = records(&tune);
    assert_eq!(all.len(), 6, "{all:?}");
    let record = all
        .iter()
        .find(|r| r["index"].as_u64() == Some(index))
        .unwrap();
    assert_eq!(record["status"]["kind"], "ok", "{record}");
    assert!(
        all.iter().all(|r| r["status"]["kind"] != "failed"),
        "{all:?}"
    );
}

#[test]
fn an_unknown_partition_exits_2_before_anything_is_written() {
    if !slurm_wanted() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let text = config(&slurm_executor(", partition = \"no-such-partition\""));
    let out = run_tune(dir.path(), "t.toml", &text, "o", false);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("tune.executor.partition") && err.contains("no-such-partition"),
        "{err}"
    );
    assert!(!dir.path().join("o").exists());
}

#[test]
fn a_missing_sbatch_exits_2_before_anything_is_written() {
    // No Slurm needed: PATH holds no Slurm command.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("t.toml"), config(&slurm_executor(""))).unwrap();
    let out = gadrl(dir.path(), &["tune", "t.toml", "--out", "o"])
        .env("PATH", dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`sbatch`") && err.contains("PATH"), "{err}");
    assert!(!dir.path().join("o").exists());
}

/// Starts the tune `text` in `dir/<out>` and waits until one of its array tasks runs.
fn start_until_running(dir: &Path, text: &str, out: &str) -> std::process::Child {
    std::fs::write(dir.join("t.toml"), text).unwrap();
    let child = gadrl(dir, &["tune", "t.toml", "--out", out])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for("a running array task", Duration::from_secs(120), || {
        !running_tasks().is_empty() && dir.join(out).join("tune/state.json").exists()
    });
    child
}

#[test]
fn ctrl_c_cancels_the_arrays_and_leaves_a_resumable_directory() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let text = config(&slurm_executor(""));
    let child = start_until_running(dir.path(), &text, "o");
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("--resume"), "{err}");
    // scancel'd: none of the tune's tasks is left queued or running.
    wait_for(
        "the cancelled tasks to leave the queue",
        Duration::from_secs(30),
        || running_tasks().is_empty(),
    );
    let tune = dir.path().join("o/tune");
    let before = lines(&tune.join("evaluations.jsonl"));
    assert!(before < 16);
    assert_ok(&run_tune(dir.path(), "t.toml", &text, "o", true));
    let after = records(&tune);
    assert_eq!(after.len(), 16);
    assert!(
        after.iter().all(|r| r["status"]["kind"] != "failed"),
        "{after:?}"
    );
    assert_eq!(after, local_reference());
}

#[test]
fn the_asynchronous_scheme_on_slurm_survives_a_kill() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let text = config(&slurm_executor("")).replace(
        "type = \"ga\",",
        "type = \"ga\", scheme = \"steady_state_async\",",
    );
    assert!(text.contains("steady_state_async"));
    let mut child = start_until_running(dir.path(), &text, "o");
    let tune = dir.path().join("o/tune");
    wait_for("some records", Duration::from_secs(120), || {
        lines(&tune.join("evaluations.jsonl")) >= 6 && !running_tasks().is_empty()
    });
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(lines(&tune.join("evaluations.jsonl")) < 16);
    assert_ok(&run_tune(dir.path(), "t.toml", &text, "o", true));
    let records = records(&tune);
    let indices: Vec<u64> = records
        .iter()
        .map(|r| r["index"].as_u64().unwrap())
        .collect();
    assert_eq!(indices, (0..16).collect::<Vec<_>>());
    let runs = evaluations_run(&tune);
    assert!(
        runs.values().all(|n| *n == 1),
        "an index was evaluated twice: {runs:?}"
    );
    // Every candidate ran on the cluster, one submission per freed slot or more at once.
    assert_eq!(runs.len(), 16);
}

#[test]
fn a_study_runs_its_tunes_on_slurm_with_the_local_results() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    // A one-task, one-method study: the GA's tune (4 + 2 evaluations), then a final run.
    let study = |executor: &str| {
        format!(
            r#"
[experiment]
name = "tiny-slurm"
seeds = 1
max_epochs = 3
n_test_episodes = 5
stop = {{ rule = "first_reach", threshold = 0.3 }}
{executor}

[[task]]
env = {{ type = "point_reach" }}

[[method]]
name = "GA+DDPG+HER"
agent = {{ type = "ddpg_her", hidden = [64, 64], polyak = 0.8, n_cycles = 5 }}
tune = {{ optimizer = {{ type = "ga", population = 4, generations = 1, children_per_generation = 2 }}, space = [{{ key = "gamma", low = 0.9, high = 0.99, resolution = 0.01 }}], max_epochs = 4 }}
"#
        )
    };
    let fixture = study("");
    let on_slurm = study("executor = { type = \"slurm\", max_parallel = 2, poll_s = 0.3 }");
    for (file, text) in [("local.toml", &fixture), ("slurm.toml", &on_slurm)] {
        std::fs::write(dir.path().join(file), text).unwrap();
        let out = gadrl(
            dir.path(),
            &[
                "run",
                file,
                "--out",
                file.trim_end_matches(".toml"),
                "--jobs",
                "2",
            ],
        )
        .output()
        .unwrap();
        assert_ok(&out);
    }
    let method = "GA+DDPG+HER";
    let tune = |root: &str| dir.path().join(root).join(method).join("point_reach/tune");
    assert_eq!(records(&tune("slurm")).len(), 6);
    assert_eq!(records(&tune("slurm")), records(&tune("local")), "{method}");
    assert!(tune("slurm").join("slurm/submissions.jsonl").exists());
    assert!(!tune("local").join("slurm").exists());
    // The executor is not part of what the study is: the same experiment.json config.
    let config = |root: &str| -> Value {
        let text = std::fs::read_to_string(dir.path().join(root).join("experiment.json")).unwrap();
        serde_json::from_str::<Value>(&text).unwrap()["config"].clone()
    };
    assert_eq!(config("slurm"), config("local"));
    assert!(dir.path().join("slurm/report/report.md").exists());
}

#[test]
fn a_controller_that_stops_answering_for_a_while_costs_nothing() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    // An `squeue` that fails while `down` exists, and is the real one otherwise.
    let bin = dir.path().join("bin");
    let down = dir.path().join("down");
    wrapper(
        &bin,
        "squeue",
        &format!(
            "if [ -e '{}' ]; then echo 'squeue: error: Socket timed out' >&2; exit 1; fi\nexec {} \"$@\"",
            down.display(),
            real("squeue")
        ),
    );
    let text = smaller(config(&slurm_executor("")));
    std::fs::write(dir.path().join("t.toml"), &text).unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    std::fs::write(&down, "").unwrap();
    let child = gadrl(dir.path(), &["tune", "t.toml", "--out", "o"])
        .env("PATH", &path)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Down for the first seconds of the tune: tasks are submitted and run meanwhile.
    std::thread::sleep(Duration::from_secs(4));
    std::fs::remove_file(&down).unwrap();
    let out = child.wait_with_output().unwrap();
    assert_ok(&out);
    let records = records(&dir.path().join("o/tune"));
    assert_eq!(records.len(), 6);
    assert!(
        records.iter().all(|r| r["status"]["kind"] != "failed"),
        "{records:?}"
    );
}

/// `bin/<name>`: an executable shell script (the fault wrappers put before the real commands).
fn wrapper(bin: &Path, name: &str, body: &str) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::create_dir_all(bin).unwrap();
    let path = bin.join(name);
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
}

/// Where the real `program` is.
fn real(program: &str) -> String {
    let out = Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output()
        .unwrap();
    String::from_utf8(out.stdout).unwrap().trim().to_string()
}

/// An `squeue` that lists nothing (as the user's `SQUEUE_*` filters, another cluster or a
/// lagging controller make it): before, every task pending or running longer than `grace_s`
/// was recorded as failed and submitted again; now Slurm's own state (`scontrol`) decides,
/// and the tune writes what the local executor writes, every evaluation run once.
#[test]
fn a_task_squeue_does_not_list_is_not_taken_as_ended() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("bin");
    wrapper(&bin, "squeue", "exit 0");
    std::fs::write(dir.path().join("t.toml"), config(&slurm_executor(""))).unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    let out = gadrl(dir.path(), &["tune", "t.toml", "--out", "hidden"])
        .env("PATH", &path)
        .env("SQUEUE_USERS", "nobody-else")
        .output()
        .unwrap();
    assert_ok(&out);
    let tune = dir.path().join("hidden/tune");
    assert_eq!(records(&tune), local_reference());
    let runs = evaluations_run(&tune);
    assert_eq!(runs.len(), 16);
    assert!(runs.values().all(|n| *n == 1), "{runs:?}");
    assert!(!tune.join("slurm/submit-3.json").exists(), "resubmitted");
}

/// An `sbatch` that accepts the job and then reports "Socket timed out" (as a slow
/// controller can): before, the driver tried again and the batch ran twice; now it looks the
/// job up by name first, and every evaluation runs once.
#[test]
fn an_sbatch_that_times_out_after_accepting_submits_once() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("bin");
    let calls = dir.path().join("sbatch-calls");
    let once = dir.path().join("timed-out-once");
    wrapper(
        &bin,
        "sbatch",
        &format!(
            "out=$({} \"$@\") || exit $?\necho \"$out\" >> '{}'\n\
             if [ ! -e '{}' ]; then touch '{}'; echo 'sbatch: error: Batch job submission failed: Socket timed out on send/recv operation' >&2; exit 1; fi\n\
             echo \"$out\"",
            real("sbatch"),
            calls.display(),
            once.display(),
            once.display()
        ),
    );
    let text = smaller(config(&slurm_executor("")));
    std::fs::write(dir.path().join("t.toml"), &text).unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    let out = gadrl(dir.path(), &["tune", "t.toml", "--out", "o"])
        .env("PATH", &path)
        .output()
        .unwrap();
    assert_ok(&out);
    let tune = dir.path().join("o/tune");
    assert!(once.exists(), "the wrapper never timed out");
    // One real submission per batch (the population, one generation), each task run once.
    assert_eq!(
        lines(&calls),
        2,
        "{}",
        std::fs::read_to_string(&calls).unwrap()
    );
    assert_eq!(lines(&tune.join("slurm/submissions.jsonl")), 2);
    let runs = evaluations_run(&tune);
    assert_eq!(runs.len(), 6);
    assert!(runs.values().all(|n| *n == 1), "{runs:?}");
    let records = records(&tune);
    assert!(
        records.iter().all(|r| r["status"]["kind"] != "failed"),
        "{records:?}"
    );
}

/// Every job held (an `sbatch` that adds `--hold`, as a QOS limit or a `time` above the
/// partition's would keep it): before, the driver polled for ever in silence; now the progress
/// line says why the tasks wait, and after a few looks the tune cancels its tasks and stops
/// (exit 1, the reason named). Without the wrapper, a resume finishes the tune.
#[test]
fn a_task_pending_for_a_reason_that_never_clears_stops_the_tune() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("bin");
    wrapper(
        &bin,
        "sbatch",
        &format!("exec {} --hold \"$@\"", real("sbatch")),
    );
    let text = smaller(config(&slurm_executor("")));
    std::fs::write(dir.path().join("t.toml"), &text).unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .current_dir(dir.path())
        .args(["tune", "t.toml", "--out", "o"])
        .env("PATH", &path)
        .output()
        .unwrap();
    assert!(
        start.elapsed() < Duration::from_secs(60),
        "{:?}",
        start.elapsed()
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("pending (JobHeldUser") && err.contains("does not clear by itself"),
        "{err}"
    );
    // Its tasks were cancelled: none of them is left queued.
    let queued = Command::new("squeue")
        .args(["--me", "--noheader", "--format=%j"])
        .output()
        .unwrap();
    let queued = String::from_utf8_lossy(&queued.stdout);
    assert!(!queued.contains("gadrl-"), "{queued}");
    let out = run_tune(dir.path(), "t.toml", &text, "o", true);
    assert_ok(&out);
    assert_eq!(records(&dir.path().join("o/tune")).len(), 6);
}

/// A `time` above the partition's limit would pend for ever (PartitionTimeLimit): refused
/// before anything is written (exit 2, the key named), read from `sinfo` (here a wrapper
/// reporting a one-hour limit).
#[test]
fn a_time_above_the_partitions_limit_exits_2() {
    if !slurm_wanted() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("bin");
    wrapper(
        &bin,
        "sinfo",
        &format!(
            "case \"$*\" in *%l*) echo 'debug*|1:00:00' ;; *) exec {} \"$@\" ;; esac",
            real("sinfo")
        ),
    );
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    for (time, code) in [("\"02:00:00\"", Some(2)), ("\"0-00:30:00\"", Some(0))] {
        let text = smaller(config(&slurm_executor(&format!(", time = {time}"))));
        std::fs::write(dir.path().join("t.toml"), &text).unwrap();
        let out_dir = format!("o{}", code.unwrap());
        let out = gadrl(dir.path(), &["tune", "t.toml", "--out", &out_dir])
            .env("PATH", &path)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), code, "{time}: {err}");
        if code == Some(2) {
            assert!(
                err.contains("tune.executor.time") && err.contains("3600 s"),
                "{err}"
            );
            assert!(!dir.path().join(&out_dir).exists());
        }
    }
}

/// Modelled epochs above which the synthetic objective fails: 3 of the 8 initial members of
/// the tune below (seed 3) need more.
const FAIL_ABOVE: f64 = 50.0;

/// A GA whose initial population has failed members (a diverging run): its children must beat
/// −∞, the bound their pending jobs carry. Before, that bound was written as null, so a driver
/// killed while the children ran did not know its own tasks on resume and submitted them
/// again. Now no index is submitted twice (`submissions.jsonl`) or run twice (the tasks'
/// output), and the records are those of an uninterrupted local run.
#[test]
fn a_driver_killed_after_a_failed_member_submits_nothing_twice() {
    if !slurm_wanted() {
        return;
    }
    let _cluster = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let tune = |executor: &str| {
        format!(
            r#"
[tune]
name = "small"
seed = 3
optimizer = {{ type = "ga", population = 8, generations = 2, children_per_generation = 4 }}
max_epochs = 30
space = "paper6"
threads = 2
{executor}

[objective]
type = "synthetic_epochs"
epoch_ms = 60
fail_above = {FAIL_ABOVE}
"#
        )
    };
    let local = run_tune(dir.path(), "local.toml", &tune(""), "local", false);
    assert_ok(&local);
    let reference = records(&dir.path().join("local/tune"));
    let failed = reference
        .iter()
        .filter(|r| r["status"]["kind"] == "failed" && r["batch"] == 0)
        .count();
    assert!(
        (1..8).contains(&failed),
        "the initial population must hold failed and measured members: {failed} failed"
    );

    let text = tune(&slurm_executor(""));
    std::fs::write(dir.path().join("t.toml"), &text).unwrap();
    let mut child = gadrl(dir.path(), &["tune", "t.toml", "--out", "killed"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let out = dir.path().join("killed/tune");
    // The first children's array submitted and running.
    wait_for("the children running", Duration::from_secs(120), || {
        out.join("slurm/submit-1.json").exists() && !running_tasks().is_empty()
    });
    child.kill().unwrap();
    child.wait().unwrap();
    let pending = std::fs::read_dir(out.join("pending"))
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect::<Vec<_>>();
    assert!(
        pending.iter().any(|p| p.contains("\"-inf\"")),
        "no child carries the bound −∞: {pending:?}"
    );
    assert_ok(&run_tune(dir.path(), "t.toml", &text, "killed", true));
    assert_eq!(records(&out), reference);
    let submitted: Vec<u64> = std::fs::read_to_string(out.join("slurm/submissions.jsonl"))
        .unwrap()
        .lines()
        .flat_map(|l| {
            let v: Value = serde_json::from_str(l).unwrap();
            v["indices"]
                .as_array()
                .unwrap()
                .iter()
                .map(|i| i.as_u64().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    let mut unique = submitted.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(
        unique.len(),
        submitted.len(),
        "submitted twice: {submitted:?}"
    );
    let runs = evaluations_run(&out);
    assert!(runs.values().all(|n| *n == 1), "run twice: {runs:?}");
}
