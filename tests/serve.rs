//! `gadrl serve`: its JSON endpoints on a finished study (the published
//! docs/results/paper-laptop-tuned), on one of its tune directories and on a study that grows
//! while it is served, the refusal of every path outside the study, that it writes nothing,
//! that a browser's held keep-alive connections are all answered, and (with a headless
//! Chromium) the page as a browser renders it.

use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use gadrl::core::DirLock;
use gadrl::serve::Server;
use serde_json::Value;

const PUBLISHED: &str = "docs/results/paper-laptop-tuned";

fn published() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(PUBLISHED)
}

/// One raw HTTP/1.0 request: (status, body). Raw, so that `..` reaches the server as sent.
fn request(addr: SocketAddr, method: &str, path: &str) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    write!(s, "{method} {path} HTTP/1.0\r\nHost: localhost\r\n\r\n").unwrap();
    let mut bytes = Vec::new();
    s.read_to_end(&mut bytes).expect("read the answer");
    let split = bytes
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a header");
    let head = String::from_utf8_lossy(&bytes[..split]).to_string();
    let status = head
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .expect("a status");
    (status, bytes[split + 4..].to_vec())
}

fn get_json(addr: SocketAddr, path: &str) -> Value {
    let (status, body) = request(addr, "GET", path);
    assert_eq!(status, 200, "{path}: {}", String::from_utf8_lossy(&body));
    serde_json::from_slice(&body).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Every file under `dir` with its length and modification time.
fn listing(dir: &Path) -> BTreeMap<PathBuf, (u64, std::time::SystemTime)> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            let m = e.metadata().unwrap();
            if m.is_dir() {
                stack.push(e.path());
            } else {
                out.insert(e.path(), (m.len(), m.modified().unwrap()));
            }
        }
    }
    out
}

fn units_by_state(study: &Value) -> BTreeMap<String, usize> {
    let mut n = BTreeMap::new();
    for t in study["tunes"].as_array().unwrap() {
        *n.entry(format!("tune {}", t["state"].as_str().unwrap()))
            .or_default() += 1;
    }
    for g in study["finals"].as_array().unwrap() {
        for r in g["runs"].as_array().unwrap() {
            *n.entry(format!("final {}", r["state"].as_str().unwrap()))
                .or_default() += 1;
        }
    }
    n
}

#[test]
fn a_finished_study_answers_its_units_states_and_curves_and_nothing_is_written() {
    let dir = published();
    let before = listing(&dir);
    let server = Server::bind(&dir, "127.0.0.1:0").unwrap().spawn();
    let addr = server.local_addr();

    let study = get_json(addr, "/api/study");
    assert_eq!(study["kind"], "study");
    assert_eq!(study["name"], "paper-laptop-tuned");
    assert_eq!(study["live"], false);
    // 4 tuned methods × 3 tasks tuned on, 6 methods × 4 tasks × 10 seeds.
    assert_eq!(
        units_by_state(&study),
        BTreeMap::from([
            ("tune done".to_string(), 12),
            ("final done".to_string(), 240)
        ])
    );
    assert_eq!(study["units_finished"], 252);
    assert_eq!(study["left_s"], Value::Null);
    let spent = study["spent_s"].as_f64().unwrap();
    assert!((spent - 1777.45).abs() < 0.01, "{spent}");

    let tunes = study["tunes"].as_array().unwrap();
    let ga_door = tunes
        .iter()
        .find(|t| t["method"] == "GA+DDPG+HER" && t["task"] == "rapier.door_reach")
        .expect("the GA's door tune");
    assert_eq!(ga_door["evaluations"], 50);
    assert_eq!(ga_door["budget"], 50, "the plan gives the budget");
    assert_eq!(ga_door["reevaluations"], serde_json::json!([9, 9]));

    // The tune's curve: every record in ask order, the best so far never falling, the
    // chosen set the one chosen.json names.
    let id = ga_door["id"].as_u64().unwrap();
    let tune = get_json(addr, &format!("/api/tune/{id}"));
    let evals = tune["evaluations"].as_array().unwrap();
    assert_eq!(evals.len(), 50);
    let indices: Vec<u64> = evals.iter().map(|e| e["index"].as_u64().unwrap()).collect();
    assert_eq!(indices, (0..50).collect::<Vec<_>>());
    let best: Vec<f64> = evals
        .iter()
        .filter_map(|e| e["best_so_far"].as_f64())
        .collect();
    assert!(best.windows(2).all(|w| w[1] >= w[0]));
    let chosen: Value = serde_json::from_slice(
        &std::fs::read(dir.join("GA+DDPG+HER/rapier.door_reach/tune/chosen.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(tune["chosen"], chosen["index"]);
    let shares: f64 = tune["importances"]
        .as_array()
        .expect("importances")
        .iter()
        .map(|i| i["importance"].as_f64().unwrap())
        .sum();
    assert!((shares - 1.0).abs() < 1e-9, "{shares}");

    // A final-run group's curves: one per seed, as long as its progress.csv.
    let finals = study["finals"].as_array().unwrap();
    let g = finals
        .iter()
        .find(|g| g["method"] == "GA+DDPG+HER" && g["task"] == "aubo_reach_random")
        .unwrap();
    let curves = get_json(addr, &format!("/api/finals/{}", g["id"]));
    let runs = curves["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 10);
    for r in runs {
        let csv = std::fs::read_to_string(dir.join(format!(
            "GA+DDPG+HER/aubo_reach_random/seed-{}/progress.csv",
            r["seed"]
        )))
        .unwrap();
        assert_eq!(
            r["env_steps"].as_array().unwrap().len(),
            csv.lines().count() - 1
        );
    }

    // Charts are SVG; the report's files are served by name.
    for path in [
        format!("/svg/tune/{id}"),
        format!("/svg/slice/{id}"),
        format!("/svg/parallel/{id}"),
        format!("/svg/finals/{}", g["id"]),
        "/report/summary-env_steps.svg".into(),
    ] {
        let (status, body) = request(addr, "GET", &path);
        assert_eq!(status, 200, "{path}");
        assert!(String::from_utf8_lossy(&body).contains("<svg"), "{path}");
    }
    let (status, body) = request(addr, "GET", "/report/report.md");
    assert_eq!(status, 200);
    assert_eq!(body, std::fs::read(dir.join("report/report.md")).unwrap());
    let (status, page) = request(addr, "GET", "/");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&page).contains("/api/study"));
    // Unknown units are not found.
    assert_eq!(request(addr, "GET", "/api/tune/99").0, 404);
    assert_eq!(request(addr, "GET", "/svg/finals/x").0, 404);

    drop(server);
    assert_eq!(listing(&dir), before, "serving wrote into the study");
}

#[test]
fn no_request_reaches_a_file_outside_the_study() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    std::fs::create_dir_all(dir.join("report")).unwrap();
    std::fs::copy(
        published().join("experiment.json"),
        dir.join("experiment.json"),
    )
    .unwrap();
    std::fs::write(dir.join("report/report.md"), "# ok\n").unwrap();
    std::fs::write(tmp.path().join("secret.txt"), "secret").unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(tmp.path().join("secret.txt"), dir.join("report/link.md")).unwrap();
    let server = Server::bind(&dir, "127.0.0.1:0").unwrap().spawn();
    let addr = server.local_addr();
    assert_eq!(request(addr, "GET", "/report/report.md").0, 200);
    for path in [
        "/report/../experiment.json",
        "/report/..%2Fexperiment.json",
        "/report/%2e%2e%2f%2e%2e%2fsecret.txt",
        "/report/..%5c..%5csecret.txt",
        "/report/.hidden",
        "/report/sub/report.md",
    ] {
        let (status, body) = request(addr, "GET", path);
        assert_eq!(status, 403, "{path}: {}", String::from_utf8_lossy(&body));
    }
    for path in [
        "/../secret.txt",
        "/experiment.json",
        "/report/link.md",
        "/report/nothing.md",
    ] {
        let (status, body) = request(addr, "GET", path);
        assert_eq!(status, 404, "{path}");
        assert!(!String::from_utf8_lossy(&body).contains("secret"), "{path}");
    }
    // Read-only: nothing but GET and HEAD.
    assert_eq!(request(addr, "POST", "/api/study").0, 405);
    assert_eq!(request(addr, "DELETE", "/report/report.md").0, 405);
}

/// Copies the published study's `rel` (a file) into `dir`.
fn copy(dir: &Path, rel: &str) {
    let to = dir.join(rel);
    std::fs::create_dir_all(to.parent().unwrap()).unwrap();
    std::fs::copy(published().join(rel), to).unwrap();
}

#[test]
fn a_study_that_grows_while_served_shows_its_units_progress_without_a_restart() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    std::fs::create_dir_all(&dir).unwrap();
    copy(&dir, "experiment.json");
    let server = Server::bind(&dir, "127.0.0.1:0").unwrap().spawn();
    let addr = server.local_addr();

    let study = get_json(addr, "/api/study");
    assert_eq!(
        units_by_state(&study),
        BTreeMap::from([
            ("tune missing".to_string(), 12),
            ("final missing".to_string(), 240)
        ])
    );
    assert_eq!(study["live"], false);
    let state_of = |study: &Value, method: &str, task: &str, seed: u64| -> String {
        let g = study["finals"]
            .as_array()
            .unwrap()
            .iter()
            .find(|g| g["method"] == method && g["task"] == task)
            .unwrap();
        let r = g["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["seed"] == seed)
            .unwrap();
        r["state"].as_str().unwrap().to_string()
    };
    let tune_of = |study: &Value, method: &str, task: &str| -> Value {
        study["tunes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["method"] == method && t["task"] == task)
            .unwrap()
            .clone()
    };

    // A gadrl process takes the study (its lock, heartbeat and all): units with files become
    // running, not stopped.
    let lock = DirLock::acquire(&dir).unwrap();
    let run = "DDPG+HER/rapier.fetch_reach/seed-3";
    let progress = std::fs::read_to_string(published().join(run).join("progress.csv")).unwrap();
    let header_and_one: String = progress.lines().take(2).map(|l| format!("{l}\n")).collect();
    std::fs::create_dir_all(dir.join(run)).unwrap();
    std::fs::write(dir.join(run).join("progress.csv"), &header_and_one).unwrap();
    let tune = "GA+DDPG+HER/rapier.door_reach/tune";
    let log = std::fs::read_to_string(published().join(tune).join("evaluations.jsonl")).unwrap();
    let first_ten: String = log.lines().take(10).map(|l| format!("{l}\n")).collect();
    std::fs::create_dir_all(dir.join(tune)).unwrap();
    std::fs::write(dir.join(tune).join("evaluations.jsonl"), &first_ten).unwrap();

    let study = get_json(addr, "/api/study");
    assert_eq!(study["live"], true);
    assert_eq!(
        state_of(&study, "DDPG+HER", "rapier.fetch_reach", 3),
        "running"
    );
    let t = tune_of(&study, "GA+DDPG+HER", "rapier.door_reach");
    assert_eq!(t["state"], "tuning");
    assert_eq!(t["evaluations"], 10);
    let v1 = t["version"].clone();
    assert!(study["left_s"]["high"].as_f64().unwrap() > 0.0, "{study}");
    let curve = get_json(addr, &format!("/api/tune/{}", t["id"]));
    assert_eq!(curve["evaluations"].as_array().unwrap().len(), 10);
    // A unit with nothing run yet is priced at the pace of runs alike (the same agent and
    // workers on the same task), and left out, counted, where nothing alike has run.
    let manifest: Value =
        serde_json::from_slice(&std::fs::read(dir.join("experiment.json")).unwrap()).unwrap();
    let agent = |method: &str| {
        let m = manifest["methods"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["name"] == method)
            .unwrap();
        format!("{}×{}", m["agent_type"], m["workers"])
    };
    let ran = [
        (agent("DDPG+HER"), "rapier.fetch_reach"),
        (agent("GA+DDPG+HER"), "rapier.door_reach"),
    ];
    let alike = |u: &Value| {
        ran.contains(&(
            agent(u["method"].as_str().unwrap()),
            u["task"].as_str().unwrap(),
        ))
    };
    let unpriced_runs: usize = study["finals"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|g| !alike(g))
        .map(|g| g["runs"].as_array().unwrap().len())
        .sum();
    let unpriced_tunes = study["tunes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| !alike(t))
        .count();
    let priced_without_runs = study["finals"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|g| alike(g))
        .count();
    assert!(
        priced_without_runs > 2,
        "the study has groups alike to price from"
    );
    assert_eq!(
        study["unpriced"].as_u64().unwrap() as usize,
        unpriced_runs + unpriced_tunes,
        "{}",
        study["left_basis"]
    );
    assert!(study["left_basis"].as_str().unwrap().contains("runs alike"));

    // The run finishes and the tune goes on: the same server sees both.
    std::fs::write(dir.join(run).join("progress.csv"), &progress).unwrap();
    copy(&dir, &format!("{run}/run.json"));
    std::fs::write(dir.join(tune).join("evaluations.jsonl"), &log).unwrap();
    let study = get_json(addr, "/api/study");
    assert_eq!(
        state_of(&study, "DDPG+HER", "rapier.fetch_reach", 3),
        "done"
    );
    let t = tune_of(&study, "GA+DDPG+HER", "rapier.door_reach");
    assert_eq!(t["evaluations"], 50);
    assert_ne!(t["version"], v1, "a grown log changes the tune's version");
    let curve = get_json(addr, &format!("/api/tune/{}", t["id"]));
    assert_eq!(curve["evaluations"].as_array().unwrap().len(), 50);

    // The search ends (re-evaluating), then the tune chooses (done).
    copy(&dir, &format!("{tune}/best.json"));
    let study = get_json(addr, "/api/study");
    assert_eq!(
        tune_of(&study, "GA+DDPG+HER", "rapier.door_reach")["state"],
        "re-evaluating"
    );
    copy(&dir, &format!("{tune}/chosen.json"));
    let study = get_json(addr, "/api/study");
    assert_eq!(
        tune_of(&study, "GA+DDPG+HER", "rapier.door_reach")["state"],
        "done"
    );

    // The process goes: a run with files but no run.json is stopped (a resume continues it).
    let other = "DDPG+HER/rapier.fetch_reach/seed-4";
    std::fs::create_dir_all(dir.join(other)).unwrap();
    std::fs::write(dir.join(other).join("progress.csv"), &header_and_one).unwrap();
    drop(lock);
    let study = get_json(addr, "/api/study");
    assert_eq!(study["live"], false);
    assert_eq!(
        state_of(&study, "DDPG+HER", "rapier.fetch_reach", 4),
        "stopped"
    );
    // A failed run says why.
    let failed = "DDPG+HER/rapier.fetch_reach/seed-5";
    std::fs::create_dir_all(dir.join(failed)).unwrap();
    std::fs::write(
        dir.join(failed).join("failed.json"),
        r#"{"schema":1,"reason":"the critic diverged"}"#,
    )
    .unwrap();
    let study = get_json(addr, "/api/study");
    assert_eq!(
        state_of(&study, "DDPG+HER", "rapier.fetch_reach", 5),
        "failed"
    );
}

#[test]
fn serving_a_directory_that_holds_no_study_is_an_input_error() {
    let tmp = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_gadrl"))
        .args(["serve", "--port", "0"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("neither a study directory"), "{err}");
}

/// The headless browser: Debian's `chromium-headless-shell` or `chromium`. With
/// `GADRL_BROWSER_TESTS=1` (scripts/test.sh installs it and sets that) one must be there;
/// without, a machine lacking both says so and the test passes.
fn browser() -> Option<&'static str> {
    let found = ["chromium-headless-shell", "chromium"]
        .into_iter()
        .find(|b| {
            Command::new(b)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    if found.is_none() {
        assert_ne!(
            std::env::var("GADRL_BROWSER_TESTS").as_deref(),
            Ok("1"),
            "GADRL_BROWSER_TESTS=1 but neither chromium-headless-shell nor chromium runs"
        );
        eprintln!("not run: no headless Chromium (./scripts/test.sh installs one)");
    }
    found
}

fn chromium(browser: &str, args: &[&str], url: &str) -> std::process::Output {
    // A browser that hangs fails the test instead of holding the suite (coreutils' timeout).
    Command::new("timeout")
        .args(["60", browser])
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            // The page polls; virtual time lets its fetches finish, then ends the load.
            "--virtual-time-budget=20000",
        ])
        .args(args)
        .arg(url)
        .output()
        .expect("the browser runs")
}

#[test]
fn a_browser_renders_every_unit_and_a_chart_per_tune() {
    let Some(browser) = browser() else {
        return;
    };
    let dir = published();
    let server = Server::bind(&dir, "127.0.0.1:0").unwrap().spawn();
    let url = format!("http://{}/", server.local_addr());
    let out = chromium(browser, &["--dump-dom"], &url);
    assert!(out.status.success(), "{out:?}");
    let dom = String::from_utf8_lossy(&out.stdout);

    let manifest: Value =
        serde_json::from_slice(&std::fs::read(dir.join("experiment.json")).unwrap()).unwrap();
    let mut tunes = 0;
    for m in manifest["methods"].as_array().unwrap() {
        let method = m["name"].as_str().unwrap();
        for t in manifest["tasks"].as_array().unwrap() {
            let task = t["name"].as_str().unwrap();
            for seed in manifest["final_seeds"].as_array().unwrap() {
                let unit = format!("data-unit=\"final:{method}/{task}/seed-{seed}\"");
                assert!(dom.contains(&unit), "the DOM lacks {unit}");
            }
            if dir.join(method).join(task).join("tune").is_dir() {
                let unit = format!("data-unit=\"tune:{method}/{task}\"");
                assert!(dom.contains(&unit), "the DOM lacks {unit}");
                tunes += 1;
            }
        }
    }
    assert_eq!(tunes, 12);
    // Each tune's section holds its drawn chart: an <svg> inside its tune slot.
    for id in 0..tunes {
        let at = dom
            .find(&format!("id=\"tune-{id}\""))
            .unwrap_or_else(|| panic!("no section for tune {id}"));
        let slot = dom[at..]
            .find("data-chart=\"tune\"")
            .map(|i| at + i)
            .unwrap();
        let next = dom[slot..].find("</div>").map_or(dom.len(), |i| slot + i);
        assert!(
            dom[slot..next].contains("<svg"),
            "tune {id}'s chart was not drawn"
        );
    }
    assert!(dom.contains("252 of 252 units finished"));

    let shots = Path::new(env!("CARGO_TARGET_TMPDIR")).join("serve");
    std::fs::create_dir_all(&shots).unwrap();
    let shot = shots.join("finished.png");
    let _ = std::fs::remove_file(&shot);
    let arg = format!("--screenshot={}", shot.display());
    let out = chromium(browser, &["--window-size=1400,2400", &arg], &url);
    assert!(out.status.success(), "{out:?}");
    let png = std::fs::read(&shot).expect("a screenshot");
    assert_eq!(&png[1..4], b"PNG");
    eprintln!("screenshot: {}", shot.display());
}

/// One keep-alive HTTP/1.1 request on `s`, left open afterwards as a browser leaves it: the
/// status, or why no answer came.
fn keep_alive_get(s: &mut TcpStream, path: &str) -> Result<u16, String> {
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: localhost\r\nConnection: keep-alive\r\n\r\n"
    )
    .map_err(|e| e.to_string())?;
    let mut bytes = Vec::new();
    let mut buf = [0u8; 65536];
    loop {
        if let Some(split) = bytes.windows(4).position(|w| w == b"\r\n\r\n") {
            let head = String::from_utf8_lossy(&bytes[..split]).to_ascii_lowercase();
            let length: usize = head
                .lines()
                .find_map(|l| l.strip_prefix("content-length:"))
                .and_then(|v| v.trim().parse().ok())
                .ok_or("no content-length")?;
            if bytes.len() >= split + 4 + length {
                let status = head.split_whitespace().nth(1).and_then(|c| c.parse().ok());
                return status.ok_or_else(|| "no status".into());
            }
        }
        let n = s.read(&mut buf).map_err(|e| format!("no answer: {e}"))?;
        if n == 0 {
            return Err("closed before the answer".into());
        }
        bytes.extend_from_slice(&buf[..n]);
    }
}

#[test]
fn every_one_of_a_browsers_keep_alive_connections_is_answered() {
    // A browser opens about six connections at once and keeps them open between requests; a
    // server whose connection threads wait on idle ones must still read every new one.
    let server = Server::bind(&published(), "127.0.0.1:0").unwrap().spawn();
    let addr = server.local_addr();
    for round in 0..12 {
        let clients: Vec<_> = (0..8)
            .map(|_| {
                std::thread::spawn(move || {
                    let mut s = TcpStream::connect(addr).map_err(|e| e.to_string())?;
                    // Generous for a loaded machine; a lost connection never answers at all.
                    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
                    let status = keep_alive_get(&mut s, "/api/study")?;
                    let again = keep_alive_get(&mut s, "/api/study")?;
                    Ok::<_, String>((status, again, s))
                })
            })
            .collect();
        let open: Vec<_> = clients
            .into_iter()
            .map(|c| c.join().unwrap())
            .collect::<Result<_, _>>()
            .unwrap_or_else(|e| panic!("round {round}: a connection was not answered: {e}"));
        for (status, again, _) in &open {
            assert_eq!((*status, *again), (200, 200));
        }
        // The connections stay open until all are answered, then close together.
        drop(open);
    }
}

#[test]
fn a_tune_directory_is_served_as_one_unit() {
    let dir = published().join("GA+DDPG+HER/rapier.door_reach/tune");
    let server = Server::bind(&dir, "127.0.0.1:0").unwrap().spawn();
    let addr = server.local_addr();
    let study = get_json(addr, "/api/study");
    assert_eq!(study["kind"], "tune");
    assert_eq!(
        (
            study["units_finished"].as_u64(),
            study["units_total"].as_u64()
        ),
        (Some(1), Some(1))
    );
    let t = &study["tunes"][0];
    assert_eq!(
        (t["state"].as_str(), t["evaluations"].as_u64()),
        (Some("done"), Some(50))
    );
    let lines = std::fs::read_to_string(dir.join("evaluations.jsonl")).unwrap();
    let curve = get_json(addr, "/api/tune/0");
    assert_eq!(
        curve["evaluations"].as_array().unwrap().len(),
        lines.lines().count()
    );
    for chart in ["/svg/tune/0", "/svg/slice/0", "/svg/parallel/0"] {
        let (status, body) = request(addr, "GET", chart);
        assert_eq!(status, 200, "{chart}");
        assert!(String::from_utf8_lossy(&body).contains("<svg"), "{chart}");
    }
    // Its parent (`gadrl tune --out`) is a tune directory too.
    let parent = tempfile::tempdir().unwrap();
    let tune = parent.path().join("tune");
    std::fs::create_dir_all(&tune).unwrap();
    for f in ["evaluations.jsonl", "best.json"] {
        std::fs::copy(dir.join(f), tune.join(f)).unwrap();
    }
    let server = Server::bind(parent.path(), "127.0.0.1:0").unwrap().spawn();
    assert_eq!(
        get_json(server.local_addr(), "/api/study")["tunes"][0]["evaluations"],
        50
    );
}
