//! Locating and loading the Gymnasium reference episodes.

use std::path::PathBuf;

use rlcore_harness::reference::{parse_jsonl, Episode};

/// `tests/data/gymnasium-1.4.0` in this crate (the recordings kept in the
/// repository, made by `tools/record_reference.py`), or
/// `$RLCORE_REFERENCE_DIR` to replay another recorded set. Panics, and so
/// fails the test, when it is not there: a replay test without its data must
/// not pass.
pub fn reference_dir() -> PathBuf {
    let dir = match std::env::var_os("RLCORE_REFERENCE_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/gymnasium-1.4.0"),
    };
    assert!(
        dir.is_dir(),
        "reference episodes not found at {}: set RLCORE_REFERENCE_DIR to a \
         folder recorded by std-harness/tools/record_reference.py",
        dir.display()
    );
    dir
}

/// The path of `ENV.jsonl` in the reference directory.
pub fn reference_file(env_id: &str) -> PathBuf {
    let path = reference_dir().join(format!("{env_id}.jsonl"));
    assert!(path.is_file(), "missing reference file {}", path.display());
    path
}

/// Every episode recorded for `env_id`, with its line number.
pub fn episodes(env_id: &str) -> Vec<(usize, Episode)> {
    let path = reference_file(env_id);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let episodes = parse_jsonl(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(!episodes.is_empty(), "{} has no episodes", path.display());
    for (line, episode) in &episodes {
        assert_eq!(
            episode.env,
            env_id,
            "{}:{line}: episode of another env",
            path.display()
        );
    }
    episodes
}
