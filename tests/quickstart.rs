//! The main command's config, `configs/quickstart.toml`, end to end in a shortened form: the
//! same tasks and methods with smaller budgets (fewer seeds, epochs, evaluations and steps),
//! run by the `gadrl` binary; its report must open with "What this run found", one finding
//! per task, each naming as fastest the method the epochs table's IQMs make fastest.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use toml::Value;

/// The quickstart with every budget cut down; tasks, methods and their kinds unchanged.
fn shortened() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/quickstart.toml");
    let mut v: Value = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let x = v["experiment"].as_table_mut().unwrap();
    x.insert("name".into(), "quickstart-short".into());
    x.insert("seeds".into(), Value::Integer(2));
    x.insert("max_epochs".into(), Value::Integer(3));
    x.insert("n_test_episodes".into(), Value::Integer(4));
    for m in v["method"].as_array_mut().unwrap() {
        let m = m.as_table_mut().unwrap();
        if m.contains_key("max_env_steps") {
            m.insert("max_env_steps".into(), Value::Integer(2_000));
        }
        if let Some(tune) = m.get_mut("tune").and_then(Value::as_table_mut) {
            tune.insert("max_epochs".into(), Value::Integer(2));
            tune.insert("reevaluate_top".into(), Value::Integer(2));
            tune.insert("reevaluate_seeds".into(), Value::Integer(1));
            let opt = tune["optimizer"].as_table_mut().unwrap();
            if opt["type"].as_str() == Some("ga") {
                opt.insert("population".into(), Value::Integer(4));
                opt.insert("generations".into(), Value::Integer(1));
            } else {
                opt.insert("evaluations".into(), Value::Integer(6));
                opt.insert("batch".into(), Value::Integer(3));
            }
        }
    }
    for s in v["sweep"].as_array_mut().unwrap() {
        let s = s.as_table_mut().unwrap();
        s.insert("points".into(), Value::Integer(2));
        s.insert("max_epochs".into(), Value::Integer(2));
    }
    toml::to_string(&v).unwrap()
}

/// `measure-epochs.csv` as (task, method) → IQM (None when empty; `inf` when never).
fn epoch_iqms(path: &Path) -> BTreeMap<(String, String), Option<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (task, method, iqm) = (col("task"), col("method"), col("iqm"));
    lines
        .map(|l| {
            // No field of these columns is quoted: task and method names hold no comma.
            let cells: Vec<&str> = l.split(',').collect();
            let v = match cells[iqm] {
                "" => None,
                "inf" => Some(f64::INFINITY),
                x => Some(x.parse().unwrap()),
            };
            ((cells[task].to_string(), cells[method].to_string()), v)
        })
        .collect()
}

#[test]
fn the_shortened_quickstart_runs_and_its_findings_follow_from_its_tables() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("quickstart-short.toml");
    std::fs::write(&config, shortened()).unwrap();
    let out = tmp.path().join("study");
    let o = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args([
            "run",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = out.join("report");
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    let start = md
        .find("## What this run found")
        .expect("the findings section");
    let end = md.find("## How to read this").unwrap();
    let findings = &md[start..end];
    let iqms = epoch_iqms(&report.join("measure-epochs.csv"));
    let tasks: Vec<String> = {
        let mut t: Vec<String> = iqms.keys().map(|k| k.0.clone()).collect();
        t.dedup();
        t
    };
    assert_eq!(tasks.len(), 2, "{tasks:?}");
    for task in &tasks {
        let line = findings
            .lines()
            .find(|l| l.starts_with(&format!("- On {task},")))
            .unwrap_or_else(|| panic!("no finding for {task}:\n{findings}"));
        let of_task: Vec<(&String, f64)> = iqms
            .iter()
            .filter(|(k, _)| &k.0 == task)
            .filter_map(|(k, v)| v.map(|v| (&k.1, v)))
            .collect();
        let best = of_task.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        if line.contains("separates nothing") {
            // Every method at epoch 1 on every seed: a tie the finding names as such.
            assert!(of_task.iter().all(|(_, v)| *v == 1.0), "{line}");
        } else if best.is_finite() {
            // The method(s) with the lowest IQM are named first, as fastest or tied.
            let head = line.split(". ").next().unwrap();
            for (method, v) in &of_task {
                if *v == best {
                    assert!(
                        head.contains(method.as_str()),
                        "{method} not named in {head}"
                    );
                }
            }
            assert!(head.contains("fewest epochs"), "{head}");
        } else {
            assert!(
                line.contains("no method reached the target")
                    || line.contains("no method has a finite IQM"),
                "{line}"
            );
        }
    }
    assert!(findings.contains("Over all tasks"), "{findings}");
    // Every method of the quickstart has its row in the paper-unit table.
    let paper = std::fs::read_to_string(report.join("paper-epochs.csv")).unwrap();
    assert_eq!(paper.lines().count(), 1 + iqms.len());
}
