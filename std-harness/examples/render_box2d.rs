//! Renders one heuristic episode of LunarLander-v3 and of BipedalWalker-v3
//! and saves each as a PNG strip and an animated GIF.
//!
//!     cargo run --release -p rlcore-harness --example render_box2d -- OUT_DIR
//!
//! The draws come from a small splitmix64 source: any `RandomSource` will
//! do for a picture (Gymnasium's own seeding is numpy's PCG64).

use std::path::PathBuf;

use rlcore_harness::envs::bipedal_walker::{BipedalWalker, WalkerHeuristic};
use rlcore_harness::envs::lunar_lander::{
    heuristic, HeuristicAction, LunarLander, LunarLanderConfig,
};
use rlcore_harness::envs::RandomSource;
use rlcore_harness::render::{record_episode, save_frames, OwnedAction};

struct SplitMix(u64);

impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

impl RandomSource for SplitMix {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.next_f64()
    }
    fn integers(&mut self, low: i64, high: i64) -> i64 {
        low + ((high - low) as f64 * self.next_f64()) as i64
    }
}

fn main() -> std::io::Result<()> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".to_string()));
    std::fs::create_dir_all(&out)?;

    let mut lander =
        LunarLander::new(LunarLanderConfig::discrete()).expect("default config is valid");
    let (frames, ret) =
        record_episode(&mut lander, &mut SplitMix(1), 1000, |obs| {
            match heuristic(false, obs) {
                HeuristicAction::Discrete(a) => OwnedAction::Discrete(a),
                HeuristicAction::Continuous(a) => OwnedAction::Continuous(a.to_vec()),
            }
        });
    save_frames(&frames, &out.join("lunar_lander.png"), 50)?;
    save_frames(&frames, &out.join("lunar_lander.gif"), 50)?;
    println!("LunarLander-v3: {} frames, return {ret:.2}", frames.len());

    let mut walker = BipedalWalker::new(false);
    let mut controller = WalkerHeuristic::new();
    let (frames, ret) = record_episode(&mut walker, &mut SplitMix(2), 400, |obs| {
        OwnedAction::Continuous(controller.act(obs).to_vec())
    });
    save_frames(&frames, &out.join("bipedal_walker.png"), 50)?;
    save_frames(&frames, &out.join("bipedal_walker.gif"), 50)?;
    println!("BipedalWalker-v3: {} frames, return {ret:.2}", frames.len());
    Ok(())
}
