//! `reset` and `step` of every port run without touching the heap: the
//! observation goes into the caller's slice.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use rlcore_harness::envs::{make, Action, REGISTRY};
use rlcore_harness::np_random::NumpyGenerator;

/// The system allocator, counting allocations.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// Safety: forwards every call to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // Safety: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // Safety: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The Box2D ports build their world (C++ `new`) at reset, as Gymnasium
/// does, and their contact-event list reaches its capacity during the first
/// episode; after that warm-up their steps must not allocate.
const BUILDS_AT_RESET: [&str; 4] = [
    "LunarLander-v3",
    "LunarLanderContinuous-v3",
    "BipedalWalker-v3",
    "BipedalWalkerHardcore-v3",
];

#[test]
fn reset_and_step_do_not_allocate() {
    for registration in REGISTRY {
        let resets_allocate = BUILDS_AT_RESET.contains(&registration.id);
        let mut env = make(registration.id).unwrap();
        let mut obs = vec![0.0; env.observation_space().dim()];
        let discrete = matches!(
            env.action_space(),
            rlcore_harness::envs::Space::Discrete { .. }
        );
        let mut rng = NumpyGenerator::new(1);
        let torque = [0.5f32; 4];
        let dims = env.action_space().dim();
        let mut before = ALLOCATIONS.load(Ordering::Relaxed);
        env.reset(&mut rng, &mut obs);
        if resets_allocate {
            for i in 0..3_000usize {
                let action = if discrete {
                    Action::Discrete(i % 4)
                } else {
                    Action::Continuous(&torque[..dims])
                };
                let r = env.step(action, &mut rng, &mut obs);
                if r.terminated || r.truncated {
                    env.reset(&mut rng, &mut obs);
                }
            }
            before = ALLOCATIONS.load(Ordering::Relaxed);
        }
        let mut reset_allocations = 0;
        for i in 0..2_000usize {
            let action = if discrete {
                Action::Discrete(i % 2)
            } else {
                Action::Continuous(&torque[..dims])
            };
            let result = env.step(action, &mut rng, &mut obs);
            if result.terminated || result.truncated {
                let start = ALLOCATIONS.load(Ordering::Relaxed);
                env.reset(&mut rng, &mut obs);
                if resets_allocate {
                    reset_allocations += ALLOCATIONS.load(Ordering::Relaxed) - start;
                }
            }
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed) - reset_allocations;
        assert_eq!(
            after - before,
            0,
            "{} allocated while stepping",
            registration.id
        );
    }
}
