//! The one error type of the core.

use core::fmt;

/// Why a call into the core was refused.
///
/// Every fallible function of the crate returns this type; the C API maps
/// each variant to a stable status code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Error {
    /// A buffer's length is not what the shape or configuration requires.
    BufferSize {
        /// Which buffer.
        what: &'static str,
        /// The length that was required (in elements of the buffer's type).
        expected: usize,
        /// The length that was given.
        got: usize,
    },
    /// A network shape cannot be built: zero layers or units, too many
    /// layers, a size too large, an invalid dropout probability.
    InvalidShape(&'static str),
    /// A configuration value is out of its domain.
    InvalidConfig {
        /// The configuration field.
        field: &'static str,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// An input contained NaN or an infinity.
    NonFinite(&'static str),
    /// An action outside the action space.
    InvalidAction,
    /// A computation produced NaN or an infinity; the object keeps its last
    /// good state.
    Diverged,
    /// Saved bytes could not be loaded.
    Corrupt(&'static str),
    /// Saved bytes have a shape other than the object's.
    ShapeMismatch,
    /// Saved bytes have a format version this library does not read.
    Version,
    /// Saved bytes hold another kind of object (a policy where an agent's
    /// checkpoint is expected).
    WrongKind,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::BufferSize {
                what,
                expected,
                got,
            } => write!(f, "{what}: expected length {expected}, got {got}"),
            Error::InvalidShape(why) => write!(f, "invalid network shape: {why}"),
            Error::InvalidConfig { field, reason } => {
                write!(f, "invalid configuration: `{field}` {reason}")
            }
            Error::NonFinite(what) => write!(f, "{what} contains NaN or infinity"),
            Error::InvalidAction => write!(f, "action outside the action space"),
            Error::Diverged => write!(f, "update produced a non-finite value; state kept"),
            Error::Corrupt(why) => write!(f, "corrupt saved bytes: {why}"),
            Error::ShapeMismatch => write!(f, "saved bytes have another shape"),
            Error::Version => write!(f, "saved bytes have an unsupported format version"),
            Error::WrongKind => write!(f, "saved bytes hold another kind of object"),
        }
    }
}

impl core::error::Error for Error {}

/// Returns `Err(BufferSize)` unless `got == expected`.
#[inline]
pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), Error> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::BufferSize {
            what,
            expected,
            got,
        })
    }
}

/// Returns `Err(BufferSize)` unless `got >= expected`.
#[inline]
pub(crate) fn check_min_len(what: &'static str, expected: usize, got: usize) -> Result<(), Error> {
    if got >= expected {
        Ok(())
    } else {
        Err(Error::BufferSize {
            what,
            expected,
            got,
        })
    }
}

/// Returns `Err(NonFinite)` if any value is NaN or infinite.
#[inline]
pub(crate) fn check_finite(what: &'static str, values: &[f32]) -> Result<(), Error> {
    if crate::linalg::all_finite(values) {
        Ok(())
    } else {
        Err(Error::NonFinite(what))
    }
}
