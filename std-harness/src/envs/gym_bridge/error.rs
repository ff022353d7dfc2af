//! What can go wrong with a bridged environment, and what to do about it.

use std::fmt;

use super::protocol::ErrorKind;

/// The pip command that installs what the bridge needs.
pub const INSTALL_COMMAND: &str = "python3 -m pip install \"gymnasium==1.4.0\" \"ale-py==0.12.1\"";

/// Which kind of failure a [`BridgeError`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BridgeErrorKind {
    /// The `gym:` spec is malformed.
    InvalidSpec,
    /// The Python interpreter could not be started.
    PythonNotFound,
    /// numpy, Gymnasium or an environment's extra is not installed.
    MissingPackage,
    /// Gymnasium has no such environment (for Atari ids: ale-py missing).
    UnknownEnv,
    /// `gymnasium.make` raised.
    MakeFailed,
    /// The environment has a space other than `Discrete` or `Box`.
    UnsupportedSpace,
    /// `reset` or `step` raised in Python.
    EnvException,
    /// The subprocess exited (or closed its pipes) unasked.
    Exited,
    /// The subprocess did not answer within the timeout and was killed.
    TimedOut,
    /// The two ends disagree about the protocol.
    Protocol,
    /// The caller passed an action or buffer that does not fit the spaces.
    InvalidCall,
    /// A previous failure ended the subprocess; the bridge is unusable.
    Closed,
}

/// A failure of a bridged environment, with what the user can do about it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BridgeError {
    /// The spec the environment was made from (`gym:...`).
    pub env: String,
    /// Which failure.
    pub kind: BridgeErrorKind,
    /// What happened, with Python's message or traceback, the end of its
    /// standard error, or the install command, as applicable.
    pub detail: String,
}

impl BridgeError {
    pub(super) fn new(env: &str, kind: BridgeErrorKind, detail: impl Into<String>) -> Self {
        BridgeError {
            env: env.to_string(),
            kind,
            detail: detail.into(),
        }
    }

    /// The error the Python side reported in its error frame.
    pub(super) fn from_python(env: &str, kind: Option<ErrorKind>, message: String) -> Self {
        let kind = match kind {
            Some(ErrorKind::MissingPackage) => BridgeErrorKind::MissingPackage,
            Some(ErrorKind::UnknownEnv) => BridgeErrorKind::UnknownEnv,
            Some(ErrorKind::MakeFailed) => BridgeErrorKind::MakeFailed,
            Some(ErrorKind::UnsupportedSpace) => BridgeErrorKind::UnsupportedSpace,
            Some(ErrorKind::EnvException) => BridgeErrorKind::EnvException,
            Some(ErrorKind::Protocol) | None => BridgeErrorKind::Protocol,
        };
        BridgeError::new(env, kind, message)
    }
}

impl fmt::Display for BridgeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Gymnasium bridge `{}`: {}", self.env, self.detail)
    }
}

impl std::error::Error for BridgeError {}
