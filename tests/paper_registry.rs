//! The paper's data file names, for each of its tasks, our tasks that stand for it: each is a
//! task the plugin registry knows (the study crate cannot see the registry; the root crate
//! does).

use std::collections::BTreeSet;

use gadrl::registry::{plugins, PluginKind};
use gadrl::study::paper::{sehgal2022, PaperData, PaperTask};

fn paper() -> PaperData {
    match sehgal2022() {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn our_task_types_are_registered() {
    let p = paper();
    let registered: BTreeSet<String> = plugins()
        .into_iter()
        .filter(|i| i.kind == PluginKind::Task)
        .map(|i| i.name)
        .collect();
    for task in PaperTask::ALL {
        for ours in &p.task(task).ours {
            if ours.starts_with("mujoco.") && !cfg!(feature = "mujoco") {
                continue;
            }
            assert!(registered.contains(ours), "{ours} is not a registered task");
        }
    }
    assert_eq!(
        p.paper_task_of("rapier.fetch_push"),
        Some(PaperTask::FetchPush)
    );
    assert_eq!(
        p.paper_task_of("mujoco.fetch_reach"),
        Some(PaperTask::FetchReach)
    );
    assert_eq!(
        p.paper_task_of("rapier.door_reach"),
        Some(PaperTask::DoorOpening)
    );
    assert_eq!(p.paper_task_of("aubo_reach"), None);
}
