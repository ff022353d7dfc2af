//! `gym:ID[,key=value...]`: which Gymnasium environment to bridge, and the
//! keyword arguments of its `gymnasium.make`.

use std::fmt;

/// The prefix that selects the bridge in [`crate::envs::make`].
pub const GYM_PREFIX: &str = "gym:";

/// One keyword argument's value, typed as Python will receive it.
#[derive(Clone, Debug, PartialEq)]
pub enum KwValue {
    /// `int`.
    Int(i64),
    /// `float`.
    Float(f64),
    /// `bool`.
    Bool(bool),
    /// `str`.
    Str(String),
    /// `None`.
    None,
}

impl KwValue {
    /// Reads a value as the command line writes it: `true`/`false` (or
    /// `True`/`False`) are booleans, `None`/`none` is `None`, an integer
    /// literal is an `int`, a number with a digit in it (`0.25`, `1e-3`) is
    /// a `float`, a quoted text (`"4"`, `'ram'`) is that text, and anything
    /// else is a string as written.
    pub fn parse(text: &str) -> KwValue {
        let quoted = |q: char| text.len() >= 2 && text.starts_with(q) && text.ends_with(q);
        if quoted('"') || quoted('\'') {
            return KwValue::Str(text[1..text.len() - 1].to_string());
        }
        match text {
            "true" | "True" => return KwValue::Bool(true),
            "false" | "False" => return KwValue::Bool(false),
            "None" | "none" => return KwValue::None,
            _ => {}
        }
        if let Ok(v) = text.parse::<i64>() {
            return KwValue::Int(v);
        }
        // Rust also reads `inf` and `nan` as floats; a mode named `nan`
        // should stay a string, so a float needs a digit.
        if text.bytes().any(|b| b.is_ascii_digit()) {
            if let Ok(v) = text.parse::<f64>() {
                return KwValue::Float(v);
            }
        }
        KwValue::Str(text.to_string())
    }
}

impl fmt::Display for KwValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KwValue::Int(v) => write!(f, "{v}"),
            KwValue::Float(v) => write!(f, "{v:?}"),
            KwValue::Bool(true) => f.write_str("True"),
            KwValue::Bool(false) => f.write_str("False"),
            KwValue::Str(s) => write!(f, "{s:?}"),
            KwValue::None => f.write_str("None"),
        }
    }
}

/// A parsed `gym:` environment spec.
///
/// ```
/// use rlcore_harness::envs::gym_bridge::{GymSpec, KwValue};
/// let spec = GymSpec::parse("gym:Breakout-v0,obs_type=ram,frameskip=4").unwrap();
/// assert_eq!(spec.id, "Breakout-v0");
/// assert_eq!(spec.kwargs[0], ("obs_type".to_string(), KwValue::Str("ram".into())));
/// assert_eq!(spec.kwargs[1], ("frameskip".to_string(), KwValue::Int(4)));
/// assert!(GymSpec::parse("gym:").is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct GymSpec {
    /// Gymnasium's id, as `gymnasium.make` takes it (`Breakout-v0`,
    /// `ALE/Pong-v5`, `module:Env-v0`).
    pub id: String,
    /// Keyword arguments of `gymnasium.make`, in the order given.
    pub kwargs: Vec<(String, KwValue)>,
}

impl GymSpec {
    /// Parses `gym:ID[,key=value...]`. Values cannot contain commas (no
    /// tuples such as `frameskip=(2,5)`).
    pub fn parse(text: &str) -> Result<GymSpec, String> {
        let rest = text
            .strip_prefix(GYM_PREFIX)
            .ok_or_else(|| format!("`{text}` does not start with `{GYM_PREFIX}`"))?;
        let mut parts = rest.split(',');
        let id = parts.next().unwrap_or_default().trim();
        if id.is_empty() {
            return Err(format!(
                "`{text}` names no environment; write `gym:ID[,key=value...]`, e.g. `gym:Breakout-v0,obs_type=ram`"
            ));
        }
        let mut kwargs: Vec<(String, KwValue)> = Vec::new();
        for part in parts {
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| format!("`{part}` in `{text}` is not key=value"))?;
            let key = key.trim();
            let is_identifier = key
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !is_identifier {
                return Err(format!(
                    "`{key}` in `{text}` is not a Python keyword argument name"
                ));
            }
            if kwargs.iter().any(|(k, _)| k == key) {
                return Err(format!("`{key}` given twice in `{text}`"));
            }
            let value = value.trim();
            if value.is_empty() {
                return Err(format!("`{key}` has no value in `{text}`"));
            }
            kwargs.push((key.to_string(), KwValue::parse(value)));
        }
        Ok(GymSpec {
            id: id.to_string(),
            kwargs,
        })
    }
}

impl fmt::Display for GymSpec {
    /// The call the bridge makes: `gymnasium.make('ID', key=value, ...)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "gymnasium.make({:?}", self.id)?;
        for (k, v) in &self.kwargs {
            write!(f, ", {k}={v}")?;
        }
        f.write_str(")")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_typed_as_python_would_read_them() {
        assert_eq!(KwValue::parse("4"), KwValue::Int(4));
        assert_eq!(KwValue::parse("-3"), KwValue::Int(-3));
        assert_eq!(KwValue::parse("0.25"), KwValue::Float(0.25));
        assert_eq!(KwValue::parse("1e-3"), KwValue::Float(1e-3));
        assert_eq!(KwValue::parse("True"), KwValue::Bool(true));
        assert_eq!(KwValue::parse("false"), KwValue::Bool(false));
        assert_eq!(KwValue::parse("None"), KwValue::None);
        assert_eq!(KwValue::parse("ram"), KwValue::Str("ram".into()));
        assert_eq!(KwValue::parse("nan"), KwValue::Str("nan".into()));
        assert_eq!(KwValue::parse("\"4\""), KwValue::Str("4".into()));
        assert_eq!(KwValue::parse("'true'"), KwValue::Str("true".into()));
    }

    #[test]
    fn specs_parse_and_malformed_ones_are_refused() {
        let spec = GymSpec::parse("gym:LunarLander-v3,continuous=true,gravity=-9.5").unwrap();
        assert_eq!(spec.id, "LunarLander-v3");
        assert_eq!(
            spec.to_string(),
            "gymnasium.make(\"LunarLander-v3\", continuous=True, gravity=-9.5)"
        );
        assert_eq!(GymSpec::parse("gym:CartPole-v1").unwrap().kwargs, vec![]);
        for bad in [
            "CartPole-v1",
            "gym:",
            "gym:,a=1",
            "gym:X-v0,a",
            "gym:X-v0,=1",
            "gym:X-v0,1a=1",
            "gym:X-v0,a=",
            "gym:X-v0,a=1,a=2",
            "gym:X-v0,frameskip=(2,5)",
        ] {
            assert!(GymSpec::parse(bad).is_err(), "{bad} was accepted");
        }
    }
}
