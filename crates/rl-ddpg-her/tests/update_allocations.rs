//! A DDPG update allocates nothing once its scratch buffers (and the matrix kernels' own
//! per-thread packing buffers) have grown, in either update order: the Fetch shapes, on a
//! one-thread pool, counted by a counting allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use gadrl_ddpg_her::update::{Networks, Scratch, UpdateSettings};
use gadrl_ddpg_her::UpdateOrder;
use gadrl_nn::{Activation, Device, Mlp, Normalizer};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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

const OBS: usize = 25;
const GOAL: usize = 3;
const ACT: usize = 4;
const BATCH: usize = 256;

#[test]
fn updates_allocate_nothing_after_warm_up() {
    // One test, so no other test's allocations run beside the count.
    for order in [UpdateOrder::Simultaneous, UpdateOrder::CriticFirst] {
        let allocated = allocations_after_warm_up(order);
        assert_eq!(
            allocated, 0,
            "{order:?}: allocations in 5 updates after warm-up"
        );
    }
}

fn allocations_after_warm_up(order: UpdateOrder) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let dev = Device::default();
    let net = |sizes: &[usize], rng: &mut ChaCha8Rng| Mlp::new(&dev, sizes, Activation::Relu, rng);
    let actor = net(&[OBS + GOAL, 256, 256, 256, ACT], &mut rng);
    let critic = net(&[ACT + OBS + GOAL, 256, 256, 256, 1], &mut rng);
    let mut nets = Networks::new(
        actor,
        critic,
        (1e-3, 1e-3),
        Normalizer::new(OBS, 0.01, 200.0, 5.0),
        Normalizer::new(GOAL, 0.01, 200.0, 5.0),
    );
    let settings = UpdateSettings {
        gamma: 0.98,
        clip_target: true,
        clip_return: 50.0,
        max_u: 1.0,
        action_l2: 1.0,
        order,
    };
    let mut random = |n: usize| -> Vec<f32> { (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect() };
    let (o, o2, g, u) = (
        random(BATCH * OBS),
        random(BATCH * OBS),
        random(BATCH * GOAL),
        random(BATCH * ACT),
    );
    let r: Vec<f32> = (0..BATCH).map(|i| -((i % 2) as f32)).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let mut scratch = Scratch::default();
    pool.install(|| {
        for _ in 0..2 {
            nets.update(&settings, &o, &o2, &g, &u, &r, &mut scratch)
                .expect("finite");
            nets.update_targets(0.95);
        }
        let before = ALLOCS.load(Ordering::Relaxed);
        for _ in 0..5 {
            nets.update(&settings, &o, &o2, &g, &u, &r, &mut scratch)
                .expect("finite");
            nets.update_targets(0.95);
        }
        ALLOCS.load(Ordering::Relaxed) - before
    })
}
