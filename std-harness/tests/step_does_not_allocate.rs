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

#[test]
fn reset_and_step_do_not_allocate() {
    for registration in REGISTRY {
        let mut env = make(registration.id).unwrap();
        let mut obs = vec![0.0; env.observation_space().dim()];
        let discrete = matches!(
            env.action_space(),
            rlcore_harness::envs::Space::Discrete { .. }
        );
        let mut rng = NumpyGenerator::new(1);
        let torque = [0.5f32];
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        env.reset(&mut rng, &mut obs);
        for i in 0..2_000usize {
            let action = if discrete {
                Action::Discrete(i % 2)
            } else {
                Action::Continuous(&torque)
            };
            let result = env.step(action, &mut rng, &mut obs);
            if result.terminated || result.truncated {
                env.reset(&mut rng, &mut obs);
            }
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        assert_eq!(
            after - before,
            0,
            "{} allocated while stepping",
            registration.id
        );
    }
}
