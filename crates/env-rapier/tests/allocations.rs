//! Heap allocations per Fetch step after warm-up. Our step code allocates nothing; rapier's
//! pipeline allocates a few small vectors per physics step (a bare world with one resting box
//! 4, the Fetch worlds 7: 28 per control step of 4 physics steps, 33 with PickAndPlace's
//! jointed fingers). The bound catches a buffer allocated per physics step on our side.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use gadrl_core::{Env, RewardKind, Step};
use gadrl_env_rapier::RapierFetchEnv;
use gadrl_tasks::FetchKind;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is global: tests counting allocations must not run at the same time (the
/// harness runs tests in parallel), or each counts the other's.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn alone() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

#[test]
fn fetch_steps_allocate_little_after_warm_up() {
    let _alone = alone();
    for kind in FetchKind::ALL {
        let mut env = RapierFetchEnv::new(kind, RewardKind::Sparse, 0);
        let mut out = Step::default();
        env.reset(Some(0)).unwrap();
        let a = [0.3, -0.2, -0.5, 0.5];
        for _ in 0..40 {
            env.step_into(&a, &mut out).unwrap();
        }
        let before = ALLOCS.load(Ordering::Relaxed);
        for _ in 0..9 {
            env.step_into(&a, &mut out).unwrap();
        }
        let per_step = (ALLOCS.load(Ordering::Relaxed) - before) as f64 / 9.0;
        println!("{kind:?}: {per_step:.1} allocations per step");
        assert!(
            per_step <= 9.0 * 4.0,
            "{kind:?}: {per_step} allocations per step"
        );
    }
}

#[test]
fn a_bare_rapier_step_allocates_as_much() {
    let _alone = alone();
    use gadrl_env_rapier::{tag, Physics};
    use rapier3d::prelude::*;
    let mut p = Physics::new(0.04, 4);
    p.fixed_box([0.0, 0.0, -0.5], [1.0, 1.0, 0.5], 1.0, tag::NONE);
    let body = p.world.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.0, 0.0, 0.5))
            .can_sleep(false),
    );
    p.world
        .insert_collider(ColliderBuilder::cuboid(0.1, 0.1, 0.1).build(), Some(body));
    for _ in 0..40 {
        p.step();
    }
    let before = ALLOCS.load(Ordering::Relaxed);
    for _ in 0..36 {
        p.step();
    }
    let per = (ALLOCS.load(Ordering::Relaxed) - before) as f64 / 36.0;
    println!("bare rapier: {per:.1} allocations per physics step");
    assert!(per <= 9.0, "{per}");
}
