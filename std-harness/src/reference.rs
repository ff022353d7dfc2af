//! The reference-episode format recorded from Gymnasium.
//!
//! One JSON object per line (written by `tools/record_reference.py`, whose
//! documentation describes every field; the tests replay the set in
//! `tests/data/gymnasium-1.4.0`): the environment id and reset seed, the
//! initial observation (and, for classic control, `env.unwrapped.state`),
//! every number `reset` drew from `np_random`, then each step's action,
//! observation, reward, flags and draws. Numbers are float64; observations
//! are Gymnasium's float32 values widened exactly.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::envs::Action;

/// One recorded episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// Gymnasium id, e.g. `CartPole-v1`.
    pub env: String,
    /// The seed given to `reset()`.
    pub seed: u64,
    /// How actions were chosen (`random`, `balance`, `heuristic`).
    pub policy: String,
    /// The observation `reset` returned.
    pub obs0: Vec<f64>,
    /// Every number `reset` drew from `np_random`, in order.
    pub reset_tape: Vec<f64>,
    /// The steps, up to the first `terminated` or `truncated`.
    pub steps: Vec<Step>,
    /// `env.unwrapped.state` right after reset (classic control only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub state0: Option<Vec<f64>>,
}

/// One recorded step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// The action taken.
    pub action: RecordedAction,
    /// The observation `step` returned.
    pub obs: Vec<f64>,
    /// The reward `step` returned.
    pub reward: f64,
    /// `terminated` as `step` returned it.
    pub terminated: bool,
    /// `truncated` as `step` returned it.
    pub truncated: bool,
    /// Numbers drawn from `np_random` inside the step.
    #[serde(default)]
    pub tape: Vec<f64>,
}

/// An action as recorded: an integer for discrete spaces, a list for boxes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RecordedAction {
    /// A discrete action.
    Discrete(u64),
    /// A box action, float32 values widened to float64.
    Continuous(Vec<f64>),
}

impl RecordedAction {
    /// Converts to the environment's action, writing a continuous action's
    /// float32 values into `buffer` (exact: they were float32 to begin with).
    pub fn to_action<'a>(&self, buffer: &'a mut Vec<f32>) -> Action<'a> {
        match self {
            RecordedAction::Discrete(a) => {
                Action::Discrete(usize::try_from(*a).unwrap_or(usize::MAX))
            }
            RecordedAction::Continuous(values) => {
                buffer.clear();
                buffer.extend(values.iter().map(|&v| v as f32));
                Action::Continuous(buffer)
            }
        }
    }
}

/// A line of a JSONL file that is not an episode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    /// 1-based line number.
    pub line: usize,
    /// What was wrong.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for ParseError {}

/// Parses JSONL text into `(line number, episode)` pairs; blank lines are
/// skipped.
pub fn parse_jsonl(text: &str) -> Result<Vec<(usize, Episode)>, ParseError> {
    let mut episodes = Vec::new();
    for (index, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let episode = serde_json::from_str(line).map_err(|e| ParseError {
            line: index + 1,
            message: format!("not a reference episode: {e}"),
        })?;
        episodes.push((index + 1, episode));
    }
    Ok(episodes)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINE: &str = r#"{"env": "Pendulum-v1", "seed": 3, "policy": "random", "obs0": [1.0, 0.0, 0.5], "reset_tape": [0.1, 0.5], "steps": [{"action": [0.25], "obs": [1.0, 0.0, 0.4], "reward": -0.5, "terminated": false, "truncated": true, "tape": []}], "state0": [0.1, 0.5]}"#;

    #[test]
    fn parses_and_writes_back_the_same_episode() {
        let episodes = parse_jsonl(&format!("\n{LINE}\n")).unwrap();
        assert_eq!(episodes.len(), 1);
        let (line, episode) = &episodes[0];
        assert_eq!(*line, 2);
        assert_eq!(
            episode.steps[0].action,
            RecordedAction::Continuous(vec![0.25])
        );
        assert!(episode.steps[0].truncated);
        let again: Episode =
            serde_json::from_str(&serde_json::to_string(episode).unwrap()).unwrap();
        assert_eq!(&again, episode);
    }

    #[test]
    fn bad_lines_are_reported_by_number() {
        let text = format!("{LINE}\n{{\"env\": 3}}\n");
        let err = parse_jsonl(&text).unwrap_err();
        assert_eq!(err.line, 2);
        assert!(err.message.contains("not a reference episode"), "{err}");
    }
}
