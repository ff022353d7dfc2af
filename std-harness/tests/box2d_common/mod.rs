//! Shared by the Box2D integration tests: where the reference recordings
//! are, how to read them, and the random sources that replay them.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use rlcore_harness::envs::RandomSource;
use serde_json::Value;

/// The random source that `reset(seed=seed)` installs in Gymnasium.
pub fn seeded(seed: u64) -> impl RandomSource {
    rlcore_harness::np_random::NumpyGenerator::new(seed)
}

/// `tests/data/gymnasium-1.4.0` in this crate, or `$RLCORE_REFERENCE_DIR`
/// (see `tests/common/mod.rs`). Fails the test when it is missing.
pub fn reference_dir() -> PathBuf {
    let dir = match std::env::var_os("RLCORE_REFERENCE_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => data_dir().join("gymnasium-1.4.0"),
    };
    assert!(
        dir.is_dir(),
        "reference recordings not found at {} (set RLCORE_REFERENCE_DIR to a folder \
         recorded by std-harness/tools/record_reference.py)",
        dir.display()
    );
    dir
}

/// This crate's own recordings (`tests/data/`).
pub fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// One number Gymnasium drew, as its `Tape` wrote it: `integers` as an
/// integer, `uniform` and `random` as a float.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Draw {
    Float(f64),
    Int(i64),
}

/// A recorded action.
#[derive(Clone, Debug, PartialEq)]
pub enum RecordedAction {
    Discrete(usize),
    /// Recorded as float64; Gymnasium received float32 values.
    Continuous(Vec<f32>),
}

#[derive(Clone, Debug)]
pub struct RecordedStep {
    pub action: RecordedAction,
    pub obs: Vec<f64>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub tape: Vec<Draw>,
}

#[derive(Clone, Debug)]
pub struct Episode {
    pub env: String,
    pub seed: u64,
    pub policy: String,
    pub obs0: Vec<f64>,
    pub reset_tape: Vec<Draw>,
    pub steps: Vec<RecordedStep>,
    /// `gym.make` keyword arguments (tests/data recordings only).
    pub kwargs: Value,
    /// Episodes with the same instance ran on one environment object.
    pub instance: Option<u64>,
    /// What reset built (tests/data recordings only; see the recorder).
    pub terrain: Value,
}

fn floats(v: &Value, what: &str, line: usize) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("line {line}: {what} is not a list"))
        .iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("line {line}: {what} holds {x}"))
        })
        .collect()
}

fn draws(v: &Value, line: usize) -> Vec<Draw> {
    v.as_array()
        .unwrap_or_else(|| panic!("line {line}: tape is not a list"))
        .iter()
        .map(|x| match (x.as_i64(), x.as_f64()) {
            (Some(i), _) if !x.is_f64() => Draw::Int(i),
            (_, Some(f)) => Draw::Float(f),
            _ => panic!("line {line}: tape holds {x}"),
        })
        .collect()
}

/// Reads every episode of a JSON-lines recording.
pub fn load(path: &Path) -> Vec<Episode> {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let v: Value = serde_json::from_str(line)
            .unwrap_or_else(|e| panic!("{}:{line_no}: {e}", path.display()));
        let steps = v["steps"]
            .as_array()
            .unwrap_or_else(|| panic!("line {line_no}: no steps"))
            .iter()
            .map(|s| RecordedStep {
                action: match &s["action"] {
                    Value::Array(a) => RecordedAction::Continuous(
                        a.iter()
                            .map(|x| x.as_f64().expect("action component") as f32)
                            .collect(),
                    ),
                    x => RecordedAction::Discrete(x.as_u64().expect("discrete action") as usize),
                },
                obs: floats(&s["obs"], "obs", line_no),
                reward: s["reward"].as_f64().expect("reward"),
                terminated: s["terminated"].as_bool().expect("terminated"),
                truncated: s["truncated"].as_bool().expect("truncated"),
                tape: draws(&s["tape"], line_no),
            })
            .collect();
        out.push(Episode {
            env: v["env"].as_str().expect("env").to_string(),
            seed: v["seed"].as_u64().expect("seed"),
            policy: v["policy"].as_str().unwrap_or("").to_string(),
            obs0: floats(&v["obs0"], "obs0", line_no),
            reset_tape: draws(&v["reset_tape"], line_no),
            steps,
            kwargs: v.get("kwargs").cloned().unwrap_or(Value::Null),
            instance: v.get("instance").and_then(Value::as_u64),
            terrain: v.get("terrain").cloned().unwrap_or(Value::Null),
        });
    }
    out
}

/// Hands out recorded draws in order, checking that each is of the kind
/// and in the range that the port asks for: a port that draws in another
/// order fails here, at the draw.
pub struct TapeSource<'a> {
    tape: &'a [Draw],
    next: usize,
    context: String,
}

impl<'a> TapeSource<'a> {
    pub fn new(tape: &'a [Draw], context: impl Into<String>) -> TapeSource<'a> {
        TapeSource {
            tape,
            next: 0,
            context: context.into(),
        }
    }

    fn take(&mut self) -> Draw {
        let d = *self.tape.get(self.next).unwrap_or_else(|| {
            panic!(
                "{}: the port drew more than the {} recorded numbers",
                self.context,
                self.tape.len()
            )
        });
        self.next += 1;
        d
    }

    /// Whether every recorded draw was used.
    pub fn finished(&self) -> bool {
        self.next == self.tape.len()
    }

    pub fn used(&self) -> usize {
        self.next
    }
}

impl RandomSource for TapeSource<'_> {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        match self.take() {
            Draw::Float(x) if x >= low && x <= high => x,
            d => panic!(
                "{}: draw {} is {d:?}, not a uniform({low}, {high})",
                self.context,
                self.next - 1
            ),
        }
    }

    fn integers(&mut self, low: i64, high: i64) -> i64 {
        match self.take() {
            Draw::Int(x) if x >= low && x < high => x,
            d => panic!(
                "{}: draw {} is {d:?}, not an integers({low}, {high})",
                self.context,
                self.next - 1
            ),
        }
    }

    fn random(&mut self) -> f64 {
        self.uniform(0.0, 1.0)
    }
}

/// Wraps a source and writes down what it hands out, as Gymnasium's `Tape`.
pub struct Recorder<R> {
    pub inner: R,
    pub log: Vec<Draw>,
}

impl<R: RandomSource> RandomSource for Recorder<R> {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let x = self.inner.uniform(low, high);
        self.log.push(Draw::Float(x));
        x
    }

    fn integers(&mut self, low: i64, high: i64) -> i64 {
        let x = self.inner.integers(low, high);
        self.log.push(Draw::Int(x));
        x
    }

    fn random(&mut self) -> f64 {
        let x = self.inner.random();
        self.log.push(Draw::Float(x));
        x
    }
}

/// Bits of an observation vector, for exact comparison that tells -0.0
/// from 0.0 (and NaN from NaN).
pub fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}
