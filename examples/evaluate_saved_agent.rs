//! Test a saved agent greedily on any task — e.g. a policy trained on rapier, on MuJoCo.
//!
//! `cargo run --release --features mujoco --example evaluate_saved_agent -- \
//!     results/ddpg_her/rapier.fetch_reach/seed-0/agent.json mujoco.fetch_reach 50`
//!
//! Arguments: the `agent.json` of `gadrl train`, a task type, and the number of test
//! episodes (default 50, seeds 0, 1, …). Prints the success rate (success at the last step).

use gadrl::core::{ActMode, EnvConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [file, task, rest @ ..] = args.as_slice() else {
        return Err("usage: evaluate_saved_agent AGENT_JSON TASK [EPISODES]".into());
    };
    let episodes: u64 = rest.first().map_or(Ok(50), |n| n.parse())?;
    let config: Box<dyn EnvConfig> = serde_json::from_value(serde_json::json!({ "type": task }))?;
    let mut env = config.build(0)?;
    let mut agent = gadrl::saved_agent::load(std::path::Path::new(file), env.spec())?;
    let mut action = vec![0.0f32; env.spec().action_dim];
    let mut successes = 0;
    for seed in 0..episodes {
        let mut obs = env.reset(Some(seed))?;
        let success = loop {
            agent.act(&obs, ActMode::Greedy, &mut action)?;
            let step = env.step(&action)?;
            if step.truncated || step.terminated {
                break step.is_success;
            }
            obs = step.obs;
        };
        successes += u64::from(success);
    }
    println!(
        "{task}: success {successes}/{episodes} ({:.2}) with {file}",
        successes as f64 / episodes as f64
    );
    Ok(())
}
