//! Scripted experts: sanity baselines from observations alone, and the lookup by task name.

use gadrl_core::Obs;

use crate::door::DoorTask;
pub use crate::goal::straight_to_goal;
use crate::{aubo_reach, aubo_reach_dynamic, aubo_reach_random, fetch_expert, point_reach};

/// A scripted expert: the action for an observation.
pub type Expert = fn(&Obs) -> Vec<f32>;

/// The scripted expert of the task named `name`; a backend prefix (`mujoco.`, `rapier.`) is
/// ignored. `None` for a task without one.
pub fn for_task(name: &str) -> Option<Expert> {
    let bare = name.rsplit_once('.').map_or(name, |(_, task)| task);
    Some(match bare {
        "fetch_reach" => |o| fetch_expert::reach(o).to_vec(),
        "fetch_push" => |o| fetch_expert::push(o).to_vec(),
        "fetch_slide" => |o| fetch_expert::slide(o).to_vec(),
        "fetch_pick_and_place" => |o| fetch_expert::pick_and_place(o).to_vec(),
        "door_reach" => DoorTask::Reach.expert(),
        "door_open" => DoorTask::Open.expert(),
        "aubo_reach_dynamic" => aubo_reach_dynamic::expert,
        "aubo_reach" => aubo_reach::expert_action,
        "aubo_reach_random" => aubo_reach_random::expert_action,
        "point_reach" => point_reach::expert_action,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_task_family_has_an_expert_under_any_prefix() {
        for name in [
            "mujoco.fetch_push",
            "rapier.door_open",
            "aubo_reach",
            "point_reach",
        ] {
            assert!(for_task(name).is_some(), "{name}");
        }
        assert!(for_task("sphere").is_none());
        let obs = Obs {
            observation: vec![0.0; 8],
            achieved_goal: vec![0.0; 4],
            desired_goal: vec![0.01, 0.0, 0.0, 0.0],
        };
        let a = for_task("mujoco.aubo_reach_dynamic").unwrap()(&obs);
        assert!((a[0] - 0.2).abs() < 1e-6 && a[1] == 0.0, "{a:?}");
    }
}
