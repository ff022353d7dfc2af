//! The renderer draws the Box2D environments and writes PNG strips and GIFs
//! that decode back to what was drawn.

#[path = "box2d_common/mod.rs"]
mod common;

use rlcore_harness::envs::bipedal_walker::{BipedalWalker, WalkerHeuristic};
use rlcore_harness::envs::lunar_lander::{
    heuristic, HeuristicAction, LunarLander, LunarLanderConfig,
};
use rlcore_harness::render::{record_episode, save_frames, Frame, OwnedAction, Render};

fn count(frame: &Frame, rgb: [u8; 3]) -> usize {
    frame.rgb().chunks_exact(3).filter(|px| *px == rgb).count()
}

fn out_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rlcore-render-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn lunar_lander_frames_show_the_lander_and_save_as_png_and_gif() {
    let mut env = LunarLander::new(LunarLanderConfig::discrete()).expect("default config");
    let (frames, _) = record_episode(&mut env, &mut common::seeded(3), 60, |obs| match heuristic(
        false, obs,
    ) {
        HeuristicAction::Discrete(a) => OwnedAction::Discrete(a),
        HeuristicAction::Continuous(a) => OwnedAction::Continuous(a.to_vec()),
    });
    assert_eq!(frames.len(), 61, "the reset frame and one per step");
    let first = &frames[0];
    assert_eq!((first.width(), first.height()), env.frame_size());
    // The lander's body colour, the black sky at the top left, the white
    // moon at the bottom.
    assert!(count(first, [128, 102, 230]) > 200, "lander pixels");
    assert_eq!(first.pixel(0, 0), [0, 0, 0]);
    assert_eq!(first.pixel(300, 399), [255, 255, 255]);
    assert_ne!(frames[0], frames[60], "the lander moves");

    let dir = out_dir("lander");
    let png = dir.join("episode.png");
    save_frames(&frames, &png, 50).expect("png strip");
    let strip = tiny_skia::Pixmap::load_png(&png).expect("the strip decodes");
    // Ten half-size frames, five to a row with 4-pixel gaps.
    assert_eq!(
        (strip.width(), strip.height()),
        (5 * 300 + 4 * 4, 2 * 200 + 4)
    );

    let gif_path = dir.join("episode.gif");
    save_frames(&frames, &gif_path, 50).expect("gif");
    let file = std::fs::File::open(&gif_path).expect("gif written");
    let mut decoder = gif::DecodeOptions::new()
        .read_info(file)
        .expect("gif header");
    assert_eq!((decoder.width(), decoder.height()), (600, 400));
    let mut n = 0;
    while decoder.read_next_frame().expect("gif frame").is_some() {
        n += 1;
    }
    assert_eq!(n, frames.len());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bipedal_walker_frames_follow_the_hull() {
    let mut env = BipedalWalker::new(false);
    let mut controller = WalkerHeuristic::new();
    let (frames, _) = record_episode(&mut env, &mut common::seeded(0), 150, |obs| {
        OwnedAction::Continuous(controller.act(obs).to_vec())
    });
    let hull = [127, 51, 229];
    for f in [&frames[0], &frames[frames.len() - 1]] {
        assert!(count(f, hull) > 300, "the hull is in view");
    }
    // Sky between the terrain and the clouds, right of the walker.
    assert_eq!(frames[0].pixel(599, 220), [215, 215, 255]);
    // The camera scrolls with the walker, so the start flag leaves the view.
    let flag = [230, 51, 0];
    assert!(count(&frames[0], flag) > 20);
    assert_eq!(count(&frames[frames.len() - 1], flag), 0);
}
