#![no_main]
use rlcore_fuzz::{driver, subjects::actor_critic};
// The first byte picks DDPG, TD3 or SAC.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Some((&b, rest)) = data.split_first() {
        match b % 3 {
            0 => driver::run::<actor_critic::Ddpg>(rest),
            1 => driver::run::<actor_critic::Td3>(rest),
            _ => driver::run::<actor_critic::Sac>(rest),
        }
    }
});
