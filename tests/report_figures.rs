//! The report's figures read as a reader of their SVG would: for each of `summary-env_steps`,
//! `intervals-env_steps`, `probability-of-improvement`, `profile-<task>`, `success-<task>`
//! and `return-<task>`, its marks are counted and where they sit is checked against values
//! computed here from the curves the test wrote, through the axis mapping read off the
//! figure's own tick labels (a log axis: pixel linear in log10 of the value).
//!
//! The hand-made study: two tasks; DDPG+HER, the GA and random search (100 env steps an
//! epoch, cap 10 epochs: 1,000 steps) beside PPO (250 steps an epoch, cap 80: 20,000) — the
//! shape of a 50-epoch method beside a 1,000-epoch one. Also the committed fixture study
//! (`tests/fixtures/report-golden/study`, a real run), copied, and a study shaped like the
//! published laptop study (set `GADRL_FIGURES_STUDY=DIR` to keep it, to look at its figures
//! with `gadrl report DIR`).

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use gadrl::report::plot::{DOT_RADIUS, GREY, PALETTE, RING_RADIUS, WHISKER_WIDTH};
use gadrl::report::write_report;
use gadrl::study::layout::{
    final_dir, report_dir, write_json, FinalCap, MethodEntry, StudyManifest, TaskEntry, TuneEntry,
    UnitFailure, STUDY_SCHEMA,
};
use gadrl_core::{EpochRecord, Hyperparams, ProgressCsv, RunConfig, StopRule, TrainerRecord};
use serde_json::json;

/// The plot's width: the legend lies right of it.
const PLOT_WIDTH: f64 = 720.0;

// ---------------------------------------------------------------------------------------
// Writing a study

/// A method of a hand-made study.
struct MethodSpec {
    name: &'static str,
    agent: &'static str,
    optimizer: Option<&'static str>,
    steps_per_epoch: u64,
    cap: u32,
}

/// What one unit is.
enum Unit {
    Curve(Vec<f64>),
    Failed,
    Missing,
}

struct StudySpec {
    methods: Vec<MethodSpec>,
    tasks: Vec<(&'static str, &'static str, StopRule)>,
    seeds: Vec<u64>,
    max_epochs: u32,
}

/// The return written beside a test success `s`: −50 at 0, 0 at 1.
fn return_of(s: f64) -> f64 {
    -50.0 * (1.0 - s)
}

/// Writes the study `spec` with the curve `unit(method, task, seed)` of every unit into
/// `dir`: `progress.csv` (epoch `e` at `e ×` the method's steps per epoch, 50 steps an
/// episode), `run.json`, or `failed.json`.
fn write_study(dir: &Path, spec: &StudySpec, unit: impl Fn(usize, usize, u64) -> Unit) {
    std::fs::create_dir_all(dir).unwrap();
    let manifest = StudyManifest {
        schema: STUDY_SCHEMA,
        gadrl_version: "0.1.0".into(),
        name: "figures".into(),
        config: json!({}),
        max_epochs: spec.max_epochs,
        final_seeds: spec.seeds.clone(),
        tasks: spec
            .tasks
            .iter()
            .map(|(name, task_type, stop)| TaskEntry {
                name: (*name).into(),
                task_type: (*task_type).into(),
                stop: *stop,
            })
            .collect(),
        methods: spec
            .methods
            .iter()
            .map(|m| MethodEntry {
                name: m.name.into(),
                agent_type: m.agent.into(),
                workers: 1,
                defaults: Hyperparams::new(),
                tune: m.optimizer.map(|o| TuneEntry {
                    optimizer: o.into(),
                    tune_on: Some(spec.tasks[0].0.into()),
                    separately: Vec::new(),
                    max_epochs: spec.max_epochs,
                    reevaluate_top: 0,
                    keys: vec!["gamma".into()],
                }),
                final_caps: if m.cap == spec.max_epochs {
                    Vec::new()
                } else {
                    spec.tasks
                        .iter()
                        .map(|_| FinalCap {
                            max_epochs: m.cap,
                            max_env_steps: Some(u64::from(m.cap) * m.steps_per_epoch),
                            steps_per_epoch: Some(m.steps_per_epoch),
                        })
                        .collect()
                },
                paper_row: None,
                agent_on: Default::default(),
                tasks: Vec::new(),
            })
            .collect(),
        sweeps: Vec::new(),
    };
    write_json(&dir.join(StudyManifest::FILE), &manifest).unwrap();
    for (mi, m) in spec.methods.iter().enumerate() {
        for (ti, (task, _, stop)) in spec.tasks.iter().enumerate() {
            for &seed in &spec.seeds {
                let run_dir = final_dir(dir, m.name, task, seed);
                std::fs::create_dir_all(&run_dir).unwrap();
                let curve = match unit(mi, ti, seed) {
                    Unit::Curve(c) => c,
                    Unit::Failed => {
                        let f = UnitFailure {
                            schema: STUDY_SCHEMA,
                            reason: "diverged".into(),
                        };
                        write_json(&run_dir.join(UnitFailure::FILE), &f).unwrap();
                        continue;
                    }
                    Unit::Missing => continue,
                };
                write_run(&run_dir, m, *stop, seed, &curve);
            }
        }
    }
}

/// One finished run's `progress.csv` and `run.json`.
fn write_run(run_dir: &Path, m: &MethodSpec, stop: StopRule, seed: u64, curve: &[f64]) {
    let recs: Vec<EpochRecord> = curve
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let e = i as u32 + 1;
            let env_steps = u64::from(e) * m.steps_per_epoch;
            EpochRecord {
                epoch: e,
                env_steps,
                episodes: env_steps / 50,
                gradient_steps: u64::from(e) * 40,
                wall_s: f64::from(e) * 0.5,
                env_s: 0.25,
                test_success_rate: *s,
                test_mean_return: return_of(*s),
                train_success_rate: Some(*s),
                diagnostics: vec![],
            }
        })
        .collect();
    let mut csv = ProgressCsv::create(&run_dir.join(ProgressCsv::FILE), vec![]).unwrap();
    for r in &recs {
        csv.append(r).unwrap();
    }
    let target = first_target(curve, stop);
    let config = RunConfig {
        task: json!({
            "type": "t",
            "reward": if m.agent == "ddpg_her" { "sparse" } else { "dense" },
        }),
        agent: json!({"type": m.agent}),
        trainer: TrainerRecord {
            max_epochs: m.cap,
            stop,
            run_to_cap: true,
            n_test_episodes: 10,
            workers: 1,
        },
    };
    common::run_record(seed, config, &recs, target.map(|e| e as usize), 20.0)
        .write(run_dir)
        .unwrap();
}

/// The first epoch (1-based) at which a first-reach rule holds, computed here.
fn first_target(curve: &[f64], stop: StopRule) -> Option<u32> {
    let StopRule::FirstReach { threshold } = stop else {
        panic!("the hand-made studies use first-reach rules");
    };
    curve
        .iter()
        .position(|s| *s >= threshold)
        .map(|i| i as u32 + 1)
}

// ---------------------------------------------------------------------------------------
// The hand-made study

const DDPG_HER: usize = 0;
const GA: usize = 1;
const RS: usize = 2;
const PPO: usize = 3;
const SEEDS: [u64; 4] = [0, 1, 2, 3];
const REACH: usize = 0;
const DOOR: usize = 1;

fn hand_spec() -> StudySpec {
    let ddpg_her = |name, optimizer| MethodSpec {
        name,
        agent: "ddpg_her",
        optimizer,
        steps_per_epoch: 100,
        cap: 10,
    };
    StudySpec {
        methods: vec![
            ddpg_her("DDPG+HER", None),
            ddpg_her("GA+DDPG+HER", Some("ga")),
            ddpg_her("RS+DDPG+HER", Some("random_search")),
            MethodSpec {
                name: "PPO",
                agent: "ppo",
                optimizer: None,
                steps_per_epoch: 250,
                cap: 80,
            },
        ],
        tasks: vec![
            (
                "reach",
                "rapier.fetch_reach",
                StopRule::FirstReach { threshold: 0.5 },
            ),
            (
                "door",
                "rapier.door_reach",
                StopRule::FirstReach { threshold: 0.5 },
            ),
        ],
        seeds: SEEDS.to_vec(),
        max_epochs: 10,
    }
}

/// What each unit of the hand-made study is: the epoch it reaches the target at (`None`:
/// never), or a failure or nothing.
enum Plan {
    Reach(Option<u32>),
    Failed,
    Missing,
}

fn plan(m: usize, t: usize, seed: u64) -> Plan {
    let s = seed as u32;
    Plan::Reach(match (m, t) {
        (DDPG_HER, REACH) => Some(6 + s % 2),
        (DDPG_HER, DOOR) => Some(8 + s % 2),
        (GA, REACH) => Some(2 + s % 2),
        // Three of four never: the IQM is ∞.
        (GA, DOOR) => (seed == 0).then_some(4),
        (RS, REACH) => Some(3 + s / 2),
        (RS, DOOR) => match seed {
            0 => Some(3),
            1 => Some(4),
            2 => return Plan::Failed,
            _ => return Plan::Missing,
        },
        (PPO, REACH) => Some(30 + s),
        // One of four never: the IQM is finite.
        (PPO, DOOR) => (seed != 3).then_some(40 + s),
        _ => unreachable!(),
    })
}

/// A unit's curve: 0.2 before the epoch it reaches the target at, then 1.0 — PPO's
/// alternating 1.0 and 0.6 from there (a noisy curve for the smoothing to average); 0.2
/// throughout if it never does.
fn hand_unit(m: usize, t: usize, seed: u64) -> Unit {
    let cap = hand_spec().methods[m].cap;
    match plan(m, t, seed) {
        Plan::Failed => Unit::Failed,
        Plan::Missing => Unit::Missing,
        Plan::Reach(at) => Unit::Curve(
            (1..=cap)
                .map(|e| match at {
                    Some(r) if e >= r => {
                        if m == PPO && (e - r) % 2 == 1 {
                            0.6
                        } else {
                            1.0
                        }
                    }
                    _ => 0.2,
                })
                .collect(),
        ),
    }
}

/// Env steps to the target of the finished runs of (`m`, `t`): `Some(steps)` reached,
/// `None` never.
fn hand_results(m: usize, t: usize) -> Vec<Option<f64>> {
    let spe = hand_spec().methods[m].steps_per_epoch as f64;
    SEEDS
        .iter()
        .filter_map(|&seed| match plan(m, t, seed) {
            Plan::Reach(at) => Some(at.map(|e| f64::from(e) * spe)),
            _ => None,
        })
        .collect()
}

/// The budget of a method: its cap's env steps.
fn hand_budget(m: usize) -> f64 {
    let s = &hand_spec().methods[m];
    f64::from(s.cap) * s.steps_per_epoch as f64
}

struct Fixture {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
}

fn hand_study() -> Fixture {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    write_study(&dir, &hand_spec(), hand_unit);
    write_report(&dir).unwrap();
    Fixture { _tmp: tmp, dir }
}

fn read_figure(fx: &Fixture, stem: &str) -> String {
    std::fs::read_to_string(report_dir(&fx.dir).join(format!("{stem}.svg")))
        .unwrap_or_else(|e| panic!("{stem}.svg: {e}"))
}

// ---------------------------------------------------------------------------------------
// Reading an SVG

/// Every `<name …>` element of an SVG: its attributes.
fn elements(svg: &str, name: &str) -> Vec<BTreeMap<String, String>> {
    svg.split(&format!("<{name} "))
        .skip(1)
        .map(|rest| {
            let tag = &rest[..rest.find('>').unwrap()];
            let mut attrs = BTreeMap::new();
            for part in tag.split('"').collect::<Vec<_>>().chunks(2) {
                if let [key, value] = part {
                    attrs.insert(
                        key.trim().trim_end_matches('=').to_string(),
                        value.to_string(),
                    );
                }
            }
            attrs
        })
        .collect()
}

/// Every `<text>`: its attributes and its text.
fn texts(svg: &str) -> Vec<(BTreeMap<String, String>, String)> {
    let attrs = elements(svg, "text");
    let bodies = svg.split("<text ").skip(1).map(|rest| {
        let body = &rest[rest.find('>').unwrap() + 1..rest.find("</text>").unwrap()];
        body.trim().to_string()
    });
    attrs.into_iter().zip(bodies).collect()
}

/// The vertices of a `points` attribute.
fn vertices(points: &str) -> Vec<(f64, f64)> {
    points
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

fn num(e: &BTreeMap<String, String>, key: &str) -> f64 {
    e[key].parse().unwrap()
}

/// A tick label's value: `500`, `1k`, `2.5k`, `1M`, `0.4`; `None` for other text.
fn label_value(text: &str) -> Option<f64> {
    let (digits, scale) = match text.chars().last()? {
        'k' => (&text[..text.len() - 1], 1e3),
        'M' => (&text[..text.len() - 1], 1e6),
        _ => (text, 1.0),
    };
    digits.parse::<f64>().ok().map(|v| v * scale)
}

/// Which axis: the x axis's labels are centred under the plot, the y axis's end at its left.
#[derive(Clone, Copy, PartialEq)]
enum AxisOf {
    X,
    Y,
}

/// An axis's mapping, from its tick labels: pixel = a + b · f(value), f = log10 on a log
/// axis, identity on a linear one.
struct Mapping {
    a: f64,
    b: f64,
    log: bool,
}

impl Mapping {
    /// Read off the first and last tick label of `axis`.
    fn read(svg: &str, axis: AxisOf, log: bool) -> Mapping {
        let ticks: Vec<(f64, f64)> = texts(svg)
            .into_iter()
            .filter(|(a, _)| match axis {
                AxisOf::X => {
                    a["text-anchor"] == "middle" && a["dy"] == "0.76em" && num(a, "y") > 300.0
                }
                AxisOf::Y => a["text-anchor"] == "end" && num(a, "x") < 80.0,
            })
            .filter_map(|(a, t)| {
                let v = label_value(&t)?;
                Some((v, num(&a, if axis == AxisOf::X { "x" } else { "y" })))
            })
            .collect();
        assert!(ticks.len() >= 3, "too few tick labels: {ticks:?}");
        let f = |v: f64| if log { v.log10() } else { v };
        let (v0, p0) = ticks[0];
        let (v1, p1) = ticks[ticks.len() - 1];
        let b = (p1 - p0) / (f(v1) - f(v0));
        let m = Mapping {
            a: p0 - b * f(v0),
            b,
            log,
        };
        // Every other label lies where the mapping puts it: the axis is what it says.
        for (v, p) in &ticks {
            assert!(
                (m.px(*v) - p).abs() <= 1.5,
                "tick {v} at {p}, not {}",
                m.px(*v)
            );
        }
        m
    }

    fn px(&self, v: f64) -> f64 {
        self.a + self.b * if self.log { v.log10() } else { v }
    }
}

fn assert_near(got: f64, want: f64, what: &str) {
    assert!((got - want).abs() <= 1.5, "{what}: at {got}, want {want}");
}

fn colour(m: usize) -> String {
    let c = PALETTE[m];
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

fn grey() -> String {
    format!("#{:02X}{:02X}{:02X}", GREY.0, GREY.1, GREY.2)
}

/// The series (2 px polylines): colour and vertices.
fn series(svg: &str) -> Vec<(String, Vec<(f64, f64)>)> {
    elements(svg, "polyline")
        .into_iter()
        .filter(|p| p.get("stroke-width").map(String::as_str) == Some("2"))
        .map(|p| (p["stroke"].clone(), vertices(&p["points"])))
        .collect()
}

/// The filled polygons in the plot by vertex count: (fill, centre).
fn polygons(svg: &str, n: usize) -> Vec<(String, (f64, f64))> {
    elements(svg, "polygon")
        .into_iter()
        .filter_map(|p| {
            let v = vertices(&p["points"]);
            let x = v.iter().map(|p| p.0).sum::<f64>() / v.len() as f64;
            let y = v.iter().map(|p| p.1).sum::<f64>() / v.len() as f64;
            (v.len() == n && x < PLOT_WIDTH).then(|| (p["fill"].clone(), (x, y)))
        })
        .collect()
}

/// The bands (translucent polygons) in the plot: their fill and outline (the upper edge
/// left to right, then the lower edge right to left).
fn bands(svg: &str) -> Vec<(String, Vec<(f64, f64)>)> {
    elements(svg, "polygon")
        .into_iter()
        .filter(|p| p["opacity"] != "1")
        .map(|p| (p["fill"].clone(), vertices(&p["points"])))
        .collect()
}

/// The whiskers in the plot: colour, x, top and bottom pixel.
fn whiskers(svg: &str) -> Vec<(String, f64, f64, f64)> {
    elements(svg, "polyline")
        .into_iter()
        .filter(|p| p["stroke-width"] == WHISKER_WIDTH.to_string())
        .map(|p| {
            let v = vertices(&p["points"]);
            assert_eq!(v.len(), 2);
            assert_eq!(v[0].0, v[1].0, "a whisker is vertical");
            (
                p["stroke"].clone(),
                v[0].0,
                v[0].1.min(v[1].1),
                v[0].1.max(v[1].1),
            )
        })
        .filter(|w| w.1 < PLOT_WIDTH)
        .collect()
}

/// The grey 1 px horizontal polylines in the plot: (x0, x1, y).
fn grey_levels(svg: &str) -> Vec<(f64, f64, f64)> {
    elements(svg, "polyline")
        .into_iter()
        .filter(|p| p["stroke"] == grey() && p["stroke-width"] == "1")
        .map(|p| {
            let v = vertices(&p["points"]);
            assert_eq!(v.len(), 2);
            assert_eq!(v[0].1, v[1].1, "a level is horizontal");
            (v[0].0, v[1].0, v[0].1)
        })
        .collect()
}

/// The run marks in the plot: (x, y, colour, reached). Dots are filled, rings hollow.
fn run_marks(svg: &str) -> Vec<(f64, f64, String, bool)> {
    elements(svg, "circle")
        .into_iter()
        .filter(|c| num(c, "cx") < PLOT_WIDTH)
        .map(|c| {
            let reached = match (num(&c, "r") as u32, c["fill"].as_str()) {
                (r, fill) if r == DOT_RADIUS && fill != "none" => true,
                (r, "none") if r == RING_RADIUS => false,
                other => panic!("a circle that is no run mark: {other:?}"),
            };
            let paint = if reached { &c["fill"] } else { &c["stroke"] };
            (num(&c, "cx"), num(&c, "cy"), paint.clone(), reached)
        })
        .collect()
}

/// The IQM the report computes (scipy's trim_mean(x, 0.25)), recomputed here; ∞ = never.
fn iqm(values: &[Option<f64>]) -> f64 {
    let mut s: Vec<f64> = values.iter().map(|v| v.unwrap_or(f64::INFINITY)).collect();
    s.sort_by(f64::total_cmp);
    let cut = s.len() / 4;
    let kept = &s[cut..s.len() - cut];
    kept.iter().sum::<f64>() / kept.len() as f64
}

/// The x of the separator between the two task groups (the reach group is left of it).
fn separator(svg: &str) -> f64 {
    let seps: Vec<f64> = elements(svg, "polyline")
        .into_iter()
        .filter(|p| p["stroke"] == "#C8C8C8")
        .map(|p| vertices(&p["points"])[0].0)
        .collect();
    assert_eq!(seps.len(), 1, "two task groups, one separator");
    seps[0]
}

// ---------------------------------------------------------------------------------------
// The tests

#[test]
fn the_summary_puts_every_run_at_its_env_steps_on_one_log_axis() {
    let fx = hand_study();
    let out = report_dir(&fx.dir);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("(summary-env_steps.png)") && md.contains("(summary-env_steps.svg)"));
    assert!(!out.join("summary-epochs.svg").exists() && !md.contains("summary-epochs"));
    let svg = read_figure(&fx, "summary-env_steps");
    let y = Mapping::read(&svg, AxisOf::Y, true);
    let sep = separator(&svg);
    let marks = run_marks(&svg);
    let mut finished_slots = 0;
    for t in [REACH, DOOR] {
        for m in 0..4 {
            let results = hand_results(m, t);
            if results.is_empty() {
                continue;
            }
            finished_slots += 1;
            let mine: Vec<_> = marks
                .iter()
                .filter(|r| r.2 == colour(m) && (r.0 < sep) == (t == REACH))
                .collect();
            // One mark per finished run: a dot at its env steps to the target, a ring at
            // the method's own budget (PPO's 20,000 steps, not 1,000 and not "1.0 of a cap").
            let mut want: Vec<(bool, f64)> = results
                .iter()
                .map(|r| (r.is_some(), y.px(r.unwrap_or(hand_budget(m)))))
                .collect();
            let mut got: Vec<(bool, f64)> = mine.iter().map(|r| (r.3, r.1)).collect();
            want.sort_by(|a, b| a.partial_cmp(b).unwrap());
            got.sort_by(|a, b| a.partial_cmp(b).unwrap());
            assert_eq!(got.len(), want.len(), "method {m} task {t}: {got:?}");
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(g.0, w.0, "method {m} task {t}: dot or ring");
                assert_near(g.1, w.1, &format!("a run of method {m} on task {t}"));
            }
        }
    }
    // The failed and the missing RS door units have no mark.
    assert_eq!(marks.len(), 4 * 2 * 4 - 2);
    assert_eq!(marks.iter().filter(|r| !r.3).count(), 3 + 1);
    // The IQM: a diamond per slot with a finite one, at it; GA's door IQM is ∞ (three of
    // four never): a triangle at GA's budget.
    let diamonds = polygons(&svg, 4);
    let triangles = polygons(&svg, 3);
    assert_eq!(diamonds.len(), finished_slots - 1);
    assert_eq!(triangles.len(), 1);
    assert_eq!(triangles[0].0, colour(GA));
    assert!(triangles[0].1 .0 > sep, "GA's ∞ IQM is on the door");
    assert_near(triangles[0].1 .1, y.px(hand_budget(GA)), "GA door's ∞ IQM");
    for (m, t) in [(DDPG_HER, REACH), (PPO, DOOR), (PPO, REACH), (RS, DOOR)] {
        let want = iqm(&hand_results(m, t));
        assert!(want.is_finite());
        let d = diamonds
            .iter()
            .find(|d| d.0 == colour(m) && (d.1 .0 < sep) == (t == REACH))
            .unwrap();
        assert_near(
            d.1 .1,
            y.px(want),
            &format!("the IQM of method {m} on task {t}"),
        );
    }
    assert_eq!(whiskers(&svg).len(), finished_slots);
    // A budget level per slot, at the method's budget.
    let levels = grey_levels(&svg);
    assert_eq!(levels.len(), finished_slots);
    for (x0, _, ly) in &levels {
        let near_budget = (0..4).any(|m| (ly - y.px(hand_budget(m))).abs() <= 1.5);
        assert!(near_budget, "a level at {ly} ({x0}) is no method's budget");
    }
    assert!(md.contains("IQM ∞ here: GA+DDPG+HER on door"), "{md}");
    for m in hand_spec().methods {
        assert!(svg.contains(m.name), "the legend lacks {}", m.name);
    }
}

#[test]
fn interval_estimates_are_the_env_steps_iqms_with_their_intervals() {
    let fx = hand_study();
    let svg = read_figure(&fx, "intervals-env_steps");
    let y = Mapping::read(&svg, AxisOf::Y, true);
    let sep = separator(&svg);
    let diamonds = polygons(&svg, 4);
    let triangles = polygons(&svg, 3);
    // 8 slots with finished runs: 7 finite IQMs and GA's ∞ on the door.
    assert_eq!((diamonds.len(), triangles.len()), (7, 1));
    assert_eq!(
        run_marks(&svg).len(),
        0,
        "no runs on the interval estimates"
    );
    let ws = whiskers(&svg);
    assert_eq!(ws.len(), 8);
    let csv = std::fs::read_to_string(report_dir(&fx.dir).join("measure-env_steps.csv")).unwrap();
    for (t, task) in [(REACH, "reach"), (DOOR, "door")] {
        for m in 0..4 {
            let want = iqm(&hand_results(m, t));
            let mark = if want.is_finite() {
                diamonds.iter()
            } else {
                triangles.iter()
            }
            .find(|d| d.0 == colour(m) && (d.1 .0 < sep) == (t == REACH))
            .unwrap();
            let at = if want.is_finite() {
                want
            } else {
                hand_budget(m)
            };
            assert_near(mark.1 .1, y.px(at), &format!("IQM of {m} on {task}"));
            // The whisker is the table's interval, at the mark's x.
            let w = ws
                .iter()
                .find(|w| w.0 == colour(m) && (w.1 - mark.1 .0).abs() < 1.5);
            let w = w.unwrap_or_else(|| panic!("no whisker under the IQM of {m} on {task}"));
            let name = hand_spec().methods[m].name;
            let row = csv
                .lines()
                .find(|l| l.starts_with(&format!("{task},{name},")))
                .unwrap();
            let cols: Vec<&str> = row.split(',').collect();
            let end = |s: &str| -> f64 {
                let v: f64 = s.parse().unwrap();
                if v.is_finite() {
                    v
                } else {
                    hand_budget(m)
                }
            };
            let (lo, hi) = (end(cols[10]), end(cols[11]));
            assert_near(w.3, y.px(lo), &format!("the lower end of {m} on {task}"));
            assert_near(w.2, y.px(hi), &format!("the upper end of {m} on {task}"));
        }
    }
}

#[test]
fn the_probability_of_improvement_is_drawn_at_improvement_csv() {
    let fx = hand_study();
    let svg = read_figure(&fx, "probability-of-improvement");
    let y = Mapping::read(&svg, AxisOf::Y, false);
    // By hand, GA over RS (epochs, never = ∞, ties half): reach GA {2,3,2,3} against RS
    // {3,3,4,4}: 14 of 16; door GA {4,∞,∞,∞} against RS's finished {3,4}: ½ of 8.
    let want = (14.0 / 16.0 + 0.5 / 8.0) / 2.0;
    let csv = std::fs::read_to_string(report_dir(&fx.dir).join("improvement.csv")).unwrap();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(&row[..3], &["GA+DDPG+HER", "RS+DDPG+HER", "2"]);
    assert_eq!(row[3].parse::<f64>().unwrap(), want);
    let diamonds = polygons(&svg, 4);
    assert_eq!(diamonds.len(), 1, "one pair of tuned methods");
    assert_eq!(diamonds[0].0, colour(GA), "in X's colour");
    assert_near(diamonds[0].1 .1, y.px(want), "P(GA > RS)");
    let ws = whiskers(&svg);
    assert_eq!(ws.len(), 1);
    assert_near(
        ws[0].3,
        y.px(row[4].parse().unwrap()),
        "the interval's lower end",
    );
    assert_near(
        ws[0].2,
        y.px(row[5].parse().unwrap()),
        "the interval's upper end",
    );
    let reference = grey_levels(&svg);
    assert_eq!(reference.len(), 1);
    assert_near(reference[0].2, y.px(0.5), "the line of no difference");
    assert!(
        svg.contains("GA &gt; RS") || svg.contains("GA > RS"),
        "the pair's label"
    );
}

#[test]
fn performance_profiles_step_up_at_each_run_and_stop_at_the_budget() {
    let fx = hand_study();
    for (t, task) in [(REACH, "reach"), (DOOR, "door")] {
        let svg = read_figure(&fx, &format!("profile-{task}"));
        let x = Mapping::read(&svg, AxisOf::X, true);
        let y = Mapping::read(&svg, AxisOf::Y, false);
        let found = series(&svg);
        assert_eq!(found.len(), 4, "{task}: a profile per method");
        assert!(bands(&svg).is_empty(), "{task}: no bands on a profile");
        for m in 0..4 {
            let results = hand_results(m, t);
            let mut reached: Vec<f64> = results.iter().flatten().copied().collect();
            reached.sort_by(f64::total_cmp);
            let n = results.len() as f64;
            let (_, v) = found.iter().find(|s| s.0 == colour(m)).unwrap();
            // (start, 0), two vertices per distinct value, (budget, final fraction).
            let mut distinct = reached.clone();
            distinct.dedup();
            assert_eq!(v.len(), 2 + 2 * distinct.len(), "{task} method {m}");
            // Every curve starts at 0 after the task's first epoch: DDPG+HER's 100 steps.
            assert_eq!(v[0].1, y.px(0.0).round(), "{task} method {m} starts at 0");
            assert_near(v[0].0, x.px(100.0), "the curve starts at the first epoch");
            let last = v.last().unwrap();
            assert_near(
                last.0,
                x.px(hand_budget(m)),
                "the curve stops at the budget",
            );
            assert_near(
                last.1,
                y.px(reached.len() as f64 / n),
                "the fraction reached",
            );
            for (i, d) in distinct.iter().enumerate() {
                let (rise_lo, rise_hi) = (v[1 + 2 * i], v[2 + 2 * i]);
                assert_near(rise_lo.0, x.px(*d), "a step at a run's env steps");
                assert_eq!(rise_lo.0, rise_hi.0, "a step is vertical");
                let after = reached.iter().filter(|r| *r <= d).count() as f64 / n;
                assert_near(rise_hi.1, y.px(after), "the fraction after a step");
            }
        }
    }
}

/// The moving mean the report documents, recomputed: epoch e over the run's epochs within
/// ±⌊e/10⌋ of it.
fn smooth(curve: &[f64]) -> Vec<f64> {
    let n = curve.len();
    (1..=n)
        .map(|e| {
            let h = e / 10;
            let (lo, hi) = (e.saturating_sub(h).max(1), (e + h).min(n));
            curve[lo - 1..hi].iter().sum::<f64>() / (hi - lo + 1) as f64
        })
        .collect()
}

/// numpy's default quantile (linear between order statistics).
fn quantile(x: &[f64], p: f64) -> f64 {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let h = (s.len() - 1) as f64 * p;
    let k = h.floor() as usize;
    if k + 1 >= s.len() {
        return s[k];
    }
    s[k] + (h - k as f64) * (s[k + 1] - s[k])
}

#[test]
fn learning_curves_are_smoothed_on_a_log_axis_of_env_steps() {
    let fx = hand_study();
    for (t, task) in [(REACH, "reach"), (DOOR, "door")] {
        for (kind, value) in [
            ("success", (|s| s) as fn(f64) -> f64),
            ("return", return_of),
        ] {
            let stem = format!("{kind}-{task}");
            let svg = read_figure(&fx, &stem);
            let x = Mapping::read(&svg, AxisOf::X, true);
            let found = series(&svg);
            assert_eq!(found.len(), 4, "{stem}: a series per method");
            let found_bands = bands(&svg);
            let mut fills: Vec<String> = found_bands.iter().map(|b| b.0.clone()).collect();
            fills.sort();
            let mut want: Vec<String> = (0..4).map(colour).collect();
            want.sort();
            assert_eq!(fills, want, "{stem}: a band per method");
            let y = Mapping::read(&svg, AxisOf::Y, false);
            for m in 0..4 {
                let spec = &hand_spec().methods[m];
                let (_, v) = found.iter().find(|s| s.0 == colour(m)).unwrap();
                assert_eq!(v.len(), spec.cap as usize, "{stem}: a vertex per epoch");
                let curves: Vec<Vec<f64>> = SEEDS
                    .iter()
                    .filter_map(|&seed| match hand_unit(m, t, seed) {
                        Unit::Curve(c) => {
                            Some(smooth(&c.into_iter().map(value).collect::<Vec<_>>()))
                        }
                        _ => None,
                    })
                    .collect();
                let (_, band) = found_bands.iter().find(|b| b.0 == colour(m)).unwrap();
                let n = v.len();
                assert_eq!(band.len(), 2 * n, "{stem} {m}: the band's outline");
                for (i, (px, py)) in v.iter().enumerate() {
                    let steps = (i as u64 + 1) * spec.steps_per_epoch;
                    let what = format!("{stem} {m}: epoch {}", i + 1);
                    assert_near(*px, x.px(steps as f64), &what);
                    let at: Vec<f64> = curves.iter().map(|c| c[i]).collect();
                    assert_near(*py, y.px(quantile(&at, 0.5)), &what);
                    // The band: the 25 % and 75 % quantiles over the runs at that epoch.
                    let (upper, lower) = (band[i], band[2 * n - 1 - i]);
                    assert!(upper.0 == *px && lower.0 == *px, "{what}: the band's x");
                    assert_near(upper.1, y.px(quantile(&at, 0.75)), &format!("{what}, 75 %"));
                    assert_near(lower.1, y.px(quantile(&at, 0.25)), &format!("{what}, 25 %"));
                }
            }
            // A 10-epoch method beside an 80-epoch one of longer epochs is no sliver: its
            // curve spans at least a third of the plot (on a linear axis, a twentieth).
            let span = |m: usize| {
                let (_, v) = found.iter().find(|s| s.0 == colour(m)).unwrap();
                v.last().unwrap().0 - v[0].0
            };
            assert!(
                span(DDPG_HER) >= span(PPO) / 3.0,
                "{stem}: {} vs {}",
                span(DDPG_HER),
                span(PPO)
            );
        }
    }
    // PPO's alternating 1.0 / 0.6 tail is smoothed: at its last epoch on reach every run
    // averages ±8 epochs (clipped at 80: epochs 72–80), never the raw 0.6 or 1.0.
    let svg = read_figure(&fx, "success-reach");
    let y = Mapping::read(&svg, AxisOf::Y, false);
    let (_, v) = series(&svg)
        .into_iter()
        .find(|s| s.0 == colour(PPO))
        .unwrap();
    let last = v.last().unwrap().1;
    assert!(
        (last - y.px(1.0)).abs() > 5.0 && (last - y.px(0.6)).abs() > 5.0,
        "{last}"
    );
}

/// A PNG's size, and whether it is more than blank.
fn png_info(path: &Path) -> ((u32, u32), bool) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let pixels = &buf[..info.buffer_size()];
    let white = pixels.iter().filter(|b| **b == 255).count();
    ((info.width, info.height), white < pixels.len() * 99 / 100)
}

#[test]
fn the_committed_study_draws_and_links_every_new_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    common::copy_dir(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/report-golden/study"),
        &dir,
    );
    let summary = write_report(&dir).unwrap();
    let out = report_dir(&dir);
    let md = std::fs::read_to_string(&summary.markdown).unwrap();
    let stems = [
        "summary-env_steps",
        "intervals-env_steps",
        "probability-of-improvement",
        "profile-point_reach",
        "profile-aubo_reach_random",
        "success-point_reach",
        "return-aubo_reach_random",
    ];
    for stem in stems {
        for ext in ["png", "svg"] {
            assert!(
                md.contains(&format!("({stem}.{ext})")),
                "report.md lacks {stem}.{ext}"
            );
            assert!(summary.figures.contains(&out.join(format!("{stem}.{ext}"))));
        }
        let (size, drawn) = png_info(&out.join(format!("{stem}.png")));
        assert!(drawn && size.0 >= 720 && size.1 >= 400, "{stem}: {size:?}");
    }
    // 3 methods × 2 tasks × 2 seeds: point_reach every run reached (dots), aubo_reach_random
    // none (rings, and an ∞ IQM per method: triangles at the budget).
    let svg = std::fs::read_to_string(out.join("summary-env_steps.svg")).unwrap();
    let marks = run_marks(&svg);
    assert_eq!(marks.len(), 12);
    assert_eq!(marks.iter().filter(|m| m.3).count(), 6);
    assert_eq!((polygons(&svg, 4).len(), polygons(&svg, 3).len()), (3, 3));
    let y = Mapping::read(&svg, AxisOf::Y, true);
    // Every ring at its run's own budget: the env steps of its last progress.csv row.
    for m in ["DDPG+HER", "GA+DDPG+HER", "RS+DDPG+HER"] {
        let csv =
            std::fs::read_to_string(dir.join(m).join("aubo_reach_random/seed-0/progress.csv"))
                .unwrap();
        let last: f64 = csv
            .lines()
            .last()
            .unwrap()
            .split(',')
            .nth(1)
            .unwrap()
            .parse()
            .unwrap();
        for r in marks.iter().filter(|r| !r.3) {
            assert_near(r.1, y.px(last), "a never-reached run at its budget");
        }
    }
}

/// The laptop study's shape: 7 methods, 10 seeds, DDPG+HER's 50 epochs beside PPO's 1,000
/// and A2C's 600 noisy ones (1,000 env steps an epoch on the door, as there), and a task
/// where the tuned method never reaches the target.
fn laptop_spec() -> StudySpec {
    let m = |name, agent, optimizer, steps_per_epoch, cap| MethodSpec {
        name,
        agent,
        optimizer,
        steps_per_epoch,
        cap,
    };
    StudySpec {
        methods: vec![
            m("DDPG+HER", "ddpg_her", None, 1000, 50),
            m("GA+DDPG+HER", "ddpg_her", Some("ga"), 1000, 50),
            m("RS+DDPG+HER", "ddpg_her", Some("random_search"), 1000, 50),
            m("TPE+DDPG+HER", "ddpg_her", Some("tpe"), 1000, 50),
            m("PPO", "ppo", None, 1000, 1000),
            m("A2C", "a2c", None, 1000, 600),
            m("DDPG", "ddpg", None, 1000, 100),
        ],
        tasks: vec![
            (
                "rapier.door_reach",
                "rapier.door_reach",
                StopRule::FirstReach { threshold: 0.85 },
            ),
            (
                "aubo_reach_random",
                "aubo_reach_random",
                StopRule::FirstReach { threshold: 0.85 },
            ),
        ],
        seeds: (0..10).collect(),
        max_epochs: 50,
    }
}

/// A deterministic uniform number in [0, 1) from its arguments.
fn noise(a: u64, b: u64, c: u64) -> f64 {
    let mut z = a
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(b.wrapping_mul(0xBF58_476D_1CE4_E5B9))
        .wrapping_add(c.wrapping_mul(0x94D0_49BB_1331_11EB));
    z ^= z >> 31;
    z = z.wrapping_mul(0xD6E8_FEB8_6659_FD93);
    z ^= z >> 29;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

fn laptop_unit(m: usize, t: usize, seed: u64) -> Unit {
    let spec = laptop_spec();
    let cap = spec.methods[m].cap;
    // Epochs to the target (the laptop study's, roughly), none: never.
    let r = noise(m as u64, t as u64, seed);
    let at: Option<f64> = match (spec.methods[m].name, t) {
        ("DDPG+HER", 0) => Some(18.0 + 9.0 * r),
        ("DDPG+HER", _) => Some(13.0 + 5.0 * r),
        ("GA+DDPG+HER", 0) => Some(2.0 + 1.5 * r),
        ("GA+DDPG+HER", _) => None,
        ("PPO", 0) => Some(25.0 + 5.0 * r),
        ("PPO", _) => Some(50.0 + 40.0 * r),
        ("A2C", 0) => Some(8.0 + 12.0 * r),
        ("A2C", _) => (seed % 4 != 0).then_some(40.0 + 80.0 * r),
        ("DDPG", _) => Some(2.0 + 3.0 * r),
        _ => Some(2.0 + 3.0 * r),
    };
    let noisy = spec.methods[m].name == "A2C";
    Unit::Curve(
        (1..=cap)
            .map(|e| {
                let e = f64::from(e);
                let rise = match at {
                    Some(a) => 1.0 / (1.0 + (-(e - a) * 3.0 / a.max(1.0) * 3.0).exp()),
                    None => 0.3 * (1.0 - (-e / 20.0).exp()),
                };
                let jitter = noise(seed, e as u64, m as u64 + 17) - 0.5;
                let v = if noisy && at.is_some_and(|a| e > a + 5.0) {
                    0.5 + 0.5 * (e / 7.0 + seed as f64).sin() + 0.6 * jitter
                } else {
                    rise + 0.1 * jitter
                };
                (v.clamp(0.0, 1.0) * 20.0).round() / 20.0
            })
            .collect(),
    )
}

#[test]
fn a_laptop_shaped_study_draws_every_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    write_study(&dir, &laptop_spec(), laptop_unit);
    if let Some(keep) = std::env::var_os("GADRL_FIGURES_STUDY") {
        write_study(Path::new(&keep), &laptop_spec(), laptop_unit);
    }
    let summary = write_report(&dir).unwrap();
    let out = report_dir(&dir);
    let svg = std::fs::read_to_string(out.join("summary-env_steps.svg")).unwrap();
    assert_eq!(run_marks(&svg).len(), 7 * 2 * 10);
    let svg = std::fs::read_to_string(out.join("success-rapier.door_reach.svg")).unwrap();
    let x = Mapping::read(&svg, AxisOf::X, true);
    // DDPG+HER's 50 epochs (50k steps) against PPO's 1,000 (1M): over half the axis.
    let found = series(&svg);
    let ddpg_her = &found.iter().find(|s| s.0 == colour(0)).unwrap().1;
    assert_near(
        ddpg_her.last().unwrap().0,
        x.px(50_000.0),
        "DDPG+HER's last epoch",
    );
    assert!(x.px(50_000.0) - x.px(1000.0) > 0.5 * (x.px(1e6) - x.px(1000.0)));
    assert!(summary
        .figures
        .iter()
        .any(|p| p.ends_with("profile-aubo_reach_random.png")));
    assert!(summary
        .figures
        .iter()
        .any(|p| p.ends_with("probability-of-improvement.png")));
}
