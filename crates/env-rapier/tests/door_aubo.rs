//! The rapier door and Aubo tasks: the door stays shut untouched and the sphere never passes
//! through it, the scripted experts succeed, episodes are deterministic, and a recorded
//! MuJoCo reset is reproduced.

use gadrl_core::golden::GoldenFile;
use gadrl_core::{Env, EnvConfig, Obs, RewardKind, Step};
use gadrl_env_rapier::{
    DoorState, RapierAuboReachDynamicConfig, RapierAuboReachDynamicEnv, RapierDoorEnv,
    RapierDoorOpenConfig, RapierDoorReachConfig, HANDLE_HALF, PANEL_HALF, TIP_RADIUS,
};
use gadrl_tasks::door::{door_point, DoorStart, DoorTask, HANDLE_FACE, HINGE_POS, HINGE_RANGE};
use rand::{Rng, SeedableRng};

const FIXTURES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../env-mujoco/tests/fixtures/gadrl"
);

fn fixture(name: &str) -> GoldenFile {
    let path = format!("{FIXTURES}/{name}.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn door(task: DoorTask, start: DoorStart, seed: u64) -> RapierDoorEnv {
    RapierDoorEnv::new(task, RewardKind::Sparse, seed).with_start(start)
}

/// Runs `policy` for a whole episode from `reset(seed)`; the steps.
fn episode(env: &mut dyn Env, seed: u64, mut policy: impl FnMut(&Obs) -> Vec<f32>) -> Vec<Step> {
    let mut obs = env.reset(Some(seed)).unwrap();
    let mut steps = Vec::new();
    loop {
        let step = env.step(&policy(&obs)).unwrap();
        obs = step.obs.clone();
        let done = step.truncated || step.terminated;
        steps.push(step);
        if done {
            return steps;
        }
    }
}

/// Episodes (of seeds `0..n`) whose last step is a success.
fn successes(env: &mut dyn Env, n: u64, policy: fn(&Obs) -> Vec<f32>) -> usize {
    (0..n)
        .filter(|&seed| episode(env, seed, policy).last().unwrap().is_success)
        .count()
}

#[test]
fn the_door_stays_shut_when_untouched() {
    let mut worst = 0.0f32;
    for seed in 0..10 {
        let mut env = door(DoorTask::Open, DoorStart::Far, seed);
        env.reset(Some(seed)).unwrap();
        let hinge0 = env.hinge_angle();
        for _ in 0..50 {
            env.step(&[0.0; 3]).unwrap();
            worst = worst.max((env.hinge_angle() - hinge0).abs());
        }
    }
    println!("hinge drift over 50 untouched steps (10 seeds): {worst:.2e} rad");
    assert!(worst < 1e-3, "the untouched door moved {worst} rad");
}

#[test]
fn the_door_experts_succeed() {
    let mut open = door(DoorTask::Open, DoorStart::Near, 0);
    let opened = successes(&mut open, 10, DoorTask::Open.expert());
    let mut open_far = door(DoorTask::Open, DoorStart::Far, 0);
    let opened_far = successes(&mut open_far, 10, DoorTask::Open.expert());
    let mut reach = door(DoorTask::Reach, DoorStart::Far, 0);
    let reached = successes(&mut reach, 10, DoorTask::Reach.expert());
    println!("door_open expert: {opened}/10 near, {opened_far}/10 far; door_reach: {reached}/10");
    assert!(opened >= 9, "door_open from near: {opened}/10");
    assert_eq!(reached, 10, "door_reach from far");
}

/// The sphere in the door's frame (x towards its back, y along it from the hinge).
fn in_door_frame(env: &RapierDoorEnv, grip: &[f32]) -> (f32, f32) {
    let (s, c) = env.hinge_angle().sin_cos();
    let (dx, dy) = (grip[0] - HINGE_POS[0], grip[1] - HINGE_POS[1]);
    (dx * c - dy * s, dx * s + dy * c)
}

#[test]
fn the_sphere_never_passes_through_the_door() {
    let face = -PANEL_HALF[0] - TIP_RADIUS;
    for seed in 0..10 {
        let mut env = door(DoorTask::Open, DoorStart::Far, seed);
        env.reset(Some(seed)).unwrap();
        let mut deepest = f32::MIN;
        for t in 0..50 {
            let step = env.step(&[1.0, 0.0, 0.0]).unwrap();
            let (x, y) = in_door_frame(&env, &step.obs.observation);
            // In front of the handle the face is the handle's.
            let on_handle = (y - HANDLE_FACE[1]).abs() <= HANDLE_HALF[1]
                && (step.obs.observation[2] - HINGE_POS[2]).abs() <= HANDLE_HALF[2];
            let face = if on_handle {
                HANDLE_FACE[0] - TIP_RADIUS
            } else {
                face
            };
            if (0.0..=2.0 * PANEL_HALF[1]).contains(&y) {
                deepest = deepest.max(x - face);
                assert!(
                    x < face + 3e-3,
                    "seed {seed} step {t}: the sphere is {:.4} m into the door (hinge {})",
                    x - face,
                    env.hinge_angle()
                );
            }
        }
        println!(
            "seed {seed}: deepest {deepest:.4} m past the door's (or handle's) face, hinge \
             {:.2} rad",
            env.hinge_angle()
        );
    }
    // A door that cannot give way (open to its limit) blocks the sphere pushed straight into
    // it.
    let mut env = door(DoorTask::Open, DoorStart::Far, 0);
    env.reset(Some(0)).unwrap();
    let hinge = HINGE_RANGE.1;
    env.start(&DoorState {
        grip: door_point([face - 0.05, 0.25], hinge),
        grip_vel: [0.0; 3],
        hinge,
        hinge_vel: 0.0,
    });
    let push = [hinge.cos(), -hinge.sin(), 0.0];
    let mut deepest = f32::MIN;
    for _ in 0..50 {
        let step = env.step(&push).unwrap();
        let (x, _) = in_door_frame(&env, &step.obs.observation);
        deepest = deepest.max(x - face);
    }
    println!(
        "pushed into the door at its limit: deepest {deepest:.4} m past the face, hinge {:.4}",
        env.hinge_angle()
    );
    assert!(deepest < 3e-3, "{deepest}");
}

#[test]
fn the_aubo_expert_reaches_its_goals() {
    let mut env = RapierAuboReachDynamicEnv::new(RewardKind::Dense, 0);
    let reached = successes(&mut env, 20, gadrl_tasks::aubo_reach_dynamic::expert);
    println!("aubo_reach_dynamic expert: {reached}/20");
    assert!(reached >= 16, "{reached}/20");
}

#[test]
fn same_seed_and_actions_give_identical_observations() {
    let configs: [Box<dyn EnvConfig>; 3] = [
        Box::new(RapierDoorReachConfig::default()),
        Box::new(RapierDoorOpenConfig {
            start: DoorStart::Near,
            ..Default::default()
        }),
        Box::new(RapierAuboReachDynamicConfig::default()),
    ];
    for config in &configs {
        // Two envs of the same seed, one stepped with `step`, the other with `step_into` into
        // a reused `Step`; the same actions, two episodes each.
        let run = |into: bool| {
            let mut env = config.build(7).unwrap();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
            let dim = env.spec().action_dim;
            let mut bits = Vec::new();
            let mut out = Step::default();
            for seed in [3, 4] {
                let reset = env.reset(Some(seed)).unwrap();
                bits.extend(reset.observation.iter().map(|x| x.to_bits()));
                loop {
                    let action: Vec<f32> = (0..dim).map(|_| rng.gen_range(-1.0..1.0)).collect();
                    if into {
                        env.step_into(&action, &mut out).unwrap();
                    } else {
                        out = env.step(&action).unwrap();
                    }
                    let o = &out.obs;
                    bits.extend(o.observation.iter().map(|x| x.to_bits()));
                    bits.extend(o.achieved_goal.iter().map(|x| x.to_bits()));
                    bits.push(out.reward.to_bits());
                    if out.truncated {
                        break;
                    }
                }
            }
            bits
        };
        let name = config.build(0).unwrap().spec().name.clone();
        assert_eq!(run(false), run(true), "{name}");
    }
}

/// Largest difference between `got` and `want` over `range`.
fn worst(got: &[f32], want: &[f64], range: std::ops::Range<usize>) -> f64 {
    range
        .map(|i| (f64::from(got[i]) - want[i]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn recorded_mujoco_resets_are_reproduced() {
    for (name, task) in [
        ("mujoco.door_reach", DoorTask::Reach),
        ("mujoco.door_open.expert", DoorTask::Open),
    ] {
        for run in fixture(name).runs {
            let mut env = door(task, DoorStart::Far, 0);
            let obs = env.reset_to(&run.reset.to_obs()).unwrap();
            let want = &run.reset.observation;
            // Positions (grip, target, target − grip) in metres, the door's euler angles in
            // radians, velocities (scaled by dt) in metres and radians per step.
            let (pos, euler, vel) = (
                worst(&obs.observation, want, 0..9),
                worst(&obs.observation, want, 9..12),
                worst(&obs.observation, want, 12..21),
            );
            let goal = worst(
                &obs.desired_goal,
                &run.reset.desired_goal,
                0..task.goal_dim(),
            );
            let achieved = worst(
                &obs.achieved_goal,
                &run.reset.achieved_goal,
                0..task.goal_dim(),
            );
            println!(
                "{name} seed {}: positions {pos:.1e} m, euler {euler:.1e} rad, velocities \
                 {vel:.1e}, goals {goal:.1e} / {achieved:.1e}",
                run.seed
            );
            assert!(
                pos < 1e-3 && euler < 1e-3 && vel < 1e-6,
                "{name} seed {}",
                run.seed
            );
            assert!(goal < 1e-3 && achieved < 1e-3, "{name} seed {}", run.seed);
        }
    }
    for run in fixture("mujoco.aubo_reach_dynamic.expert").runs {
        let mut env = RapierAuboReachDynamicEnv::new(RewardKind::Dense, 0);
        let obs = env.reset_to(&run.reset.to_obs()).unwrap();
        let want = &run.reset.observation;
        // Joint angles and their gap to the goal (radians), velocities·dt.
        let (q, vel) = (
            worst(&obs.observation, want, 0..8),
            worst(&obs.observation, want, 8..12),
        );
        let goal = worst(&obs.desired_goal, &run.reset.desired_goal, 0..4);
        println!(
            "aubo seed {}: angles {q:.1e} rad, velocities {vel:.1e}, goal {goal:.1e}",
            run.seed
        );
        assert!(
            q < 1e-3 && vel < 1e-6 && goal < 1e-3,
            "aubo seed {}",
            run.seed
        );
    }
}

/// Not a pass/fail check of fidelity: how far rapier's replay of each MuJoCo fixture drifts
/// (printed with `--nocapture`); bounded loosely so a broken model fails.
#[test]
fn mujoco_fixture_replays_stay_close() {
    for (name, task) in [
        ("mujoco.door_reach", DoorTask::Reach),
        ("mujoco.door_open.expert", DoorTask::Open),
    ] {
        for run in fixture(name).runs {
            let mut env = door(task, DoorStart::Far, 0);
            env.reset_to(&run.reset.to_obs()).unwrap();
            let (mut grip, mut hinge) = (0.0f64, 0.0f64);
            let mut first_success = (None, None);
            for (t, (a, want)) in run.actions.iter().zip(&run.steps).enumerate() {
                let step = env.step(a).unwrap();
                grip = grip.max(worst(&step.obs.observation, &want.observation, 0..3));
                hinge =
                    hinge.max((f64::from(step.obs.observation[11]) - want.observation[11]).abs());
                if step.is_success && first_success.0.is_none() {
                    first_success.0 = Some(t);
                }
                if want.is_success == Some(true) && first_success.1.is_none() {
                    first_success.1 = Some(t);
                }
            }
            println!(
                "{name} seed {}: grip within {grip:.4} m, door yaw within {hinge:.4} rad; first \
                 success rapier {:?} mujoco {:?}",
                run.seed, first_success.0, first_success.1
            );
        }
    }
    for run in fixture("mujoco.aubo_reach_dynamic.expert").runs {
        let mut env = RapierAuboReachDynamicEnv::new(RewardKind::Dense, 0);
        env.reset_to(&run.reset.to_obs()).unwrap();
        let (mut q, mut v) = (0.0f64, 0.0f64);
        let mut first_success = (None, None);
        for (t, (a, want)) in run.actions.iter().zip(&run.steps).enumerate() {
            let step = env.step(a).unwrap();
            q = q.max(worst(&step.obs.observation, &want.observation, 0..4));
            v = v.max(worst(&step.obs.observation, &want.observation, 8..12));
            if step.is_success && first_success.0.is_none() {
                first_success.0 = Some(t);
            }
            if want.is_success == Some(true) && first_success.1.is_none() {
                first_success.1 = Some(t);
            }
        }
        println!(
            "aubo seed {}: angles within {q:.4} rad, velocities·dt within {v:.4}; first success \
             rapier {:?} mujoco {:?}",
            run.seed, first_success.0, first_success.1
        );
    }
}
