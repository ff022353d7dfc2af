//! The one status enum of the C API and its messages.

use core::ffi::c_char;

use crate::Error;

/// What a call returned. Values are stable: they are never renumbered or
/// reused, and new ones are only appended. Functions return it as a
/// `uint32_t` (the `rlc_status` typedef), and [`rlc_status_str`] takes a
/// `uint32_t`, so that no out-of-range value ever becomes a Rust enum.
///
/// Each function's comment names the statuses it returns ("Refused: ...").
/// Every function checks its pointers the same way: a NULL one (handle,
/// config, memory, array, output) is `RLC_ERR_NULL`, one not aligned for
/// its type `RLC_ERR_MISALIGNED` (handles and object memory to
/// `RLC_MEM_ALIGN`); an array length whose bytes would exceed
/// `PTRDIFF_MAX` is `RLC_ERR_LENGTH`. A handle "not an initialised" object
/// of the function's type points to memory whose init failed or never ran,
/// or to another type's object (`RLC_ERR_NOT_INITIALIZED`); a "moved" one
/// to a byte copy of an object (`RLC_ERR_MOVED`). A refused call writes no
/// output and changes nothing, except that a failed init leaves its memory
/// holding no object and a `_train_when_due` refused with
/// `RLC_ERR_DIVERGED` keeps the updates it made before the refused one.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum rlc_status {
    /// Success.
    RLC_OK = 0,
    /// A pointer argument is NULL (a handle, config, object memory, array
    /// even of length 0, output, export prefix).
    RLC_ERR_NULL = 1,
    /// A pointer is not aligned for its type (handles and object memory:
    /// to `RLC_MEM_ALIGN`).
    RLC_ERR_MISALIGNED = 2,
    /// A caller buffer is smaller than its size query says: init memory
    /// (`_mem_size`), saved bytes (`_saved_size`, `_policy_saved_size`),
    /// exported text (`rlc_mlp_export_c_size`).
    RLC_ERR_BUFFER_TOO_SMALL = 3,
    /// An array's length is not the one the object's shape requires, or its
    /// bytes would exceed `PTRDIFF_MAX`.
    RLC_ERR_LENGTH = 4,
    /// A network of a config cannot be built: no layers or more than
    /// `RLC_MAX_LAYERS`, zero inputs or units, too wide or too many
    /// parameters, dropout outside `[0, 1)`, a uniform initialiser's limit
    /// outside `(0, FLT_MAX/2]`, a critic whose parts do not fit together.
    RLC_ERR_INVALID_SHAPE = 5,
    /// A code (activation, initialiser, schedule, clock, optimizer, target
    /// update, loss, feature kind, trace kind, SARSA preset, critic form,
    /// noise, ε use, entropy coefficient, kernel path) is not one the
    /// library knows.
    RLC_ERR_UNKNOWN_CODE = 6,
    /// A configuration value is out of its domain (NaN or negative
    /// learning rate, capacity 0, batch larger than the capacity, …), a
    /// config flag is other than 0 or 1, the config's networks do not fit
    /// the agent, or its memory would be larger than the address space.
    RLC_ERR_INVALID_CONFIG = 7,
    /// An argument of a call (not a config) is out of its domain:
    /// `terminated` or `truncated` other than 0 or 1, an export prefix that
    /// is not a C identifier, a kernel path this build or CPU cannot run.
    RLC_ERR_INVALID_ARGUMENT = 8,
    /// An observation, reward, continuous action, parameter or saved value
    /// is NaN or infinite.
    RLC_ERR_NON_FINITE = 9,
    /// An action outside the action space.
    RLC_ERR_INVALID_ACTION = 10,
    /// An update would have produced a non-finite loss, gradient, weight or
    /// optimizer moment (or an action would not be finite); it was not
    /// made, and the object is exactly as before it.
    RLC_ERR_DIVERGED = 11,
    /// The pointer does not point to an object of this type whose init
    /// succeeded (init failed, was never called, or another type's object).
    RLC_ERR_NOT_INITIALIZED = 12,
    /// The object's memory was moved (copied) after init; objects hold
    /// pointers into their own memory and must stay where they were made.
    RLC_ERR_MOVED = 13,
    /// Saved bytes are truncated, damaged (magic, CRC) or malformed.
    RLC_ERR_CORRUPT = 14,
    /// Saved bytes have a format version this library does not read.
    RLC_ERR_VERSION = 15,
    /// Saved bytes hold an architecture (or sizes) other than the object's.
    RLC_ERR_SHAPE_MISMATCH = 16,
    /// Saved bytes hold another kind of object (a policy or another agent's
    /// checkpoint where a checkpoint is expected, a SARSA checkpoint where
    /// a network is).
    RLC_ERR_WRONG_KIND = 17,
    /// The agent's kind has no such verb: a discrete action asked of an
    /// agent over a box (or the reverse), Q-values of an actor-critic, a
    /// policy of the random agent, checkpoints of the random agent or of
    /// a library built without the `c-checkpoints` feature; or a part the
    /// library was built without (PPO's gSDE without the `sde` feature).
    /// Nothing changed.
    RLC_ERR_UNSUPPORTED = 18,
}

/// The number of status values (one more than the largest).
pub const RLC_STATUS_COUNT: u32 = 19;

impl From<Error> for rlc_status {
    fn from(e: Error) -> Self {
        match e {
            Error::BufferSize { .. } => rlc_status::RLC_ERR_LENGTH,
            Error::InvalidShape(_) => rlc_status::RLC_ERR_INVALID_SHAPE,
            Error::InvalidConfig { .. } => rlc_status::RLC_ERR_INVALID_CONFIG,
            Error::NonFinite(_) => rlc_status::RLC_ERR_NON_FINITE,
            Error::InvalidAction => rlc_status::RLC_ERR_INVALID_ACTION,
            Error::Diverged => rlc_status::RLC_ERR_DIVERGED,
            Error::Corrupt(_) => rlc_status::RLC_ERR_CORRUPT,
            Error::ShapeMismatch => rlc_status::RLC_ERR_SHAPE_MISMATCH,
            Error::Version => rlc_status::RLC_ERR_VERSION,
            Error::WrongKind => rlc_status::RLC_ERR_WRONG_KIND,
        }
    }
}

/// Collapses a result into the status returned to C.
pub(crate) fn status_of(result: Result<(), rlc_status>) -> rlc_status {
    match result {
        Ok(()) => rlc_status::RLC_OK,
        Err(status) => status,
    }
}

/// A static, NUL-terminated English description of a status code;
/// `"unknown status"` for a value that is not one. Never NULL.
#[no_mangle]
pub extern "C" fn rlc_status_str(code: u32) -> *const c_char {
    let text: &'static core::ffi::CStr = match code {
        0 => c"ok",
        1 => c"a required pointer is NULL",
        2 => c"a pointer is misaligned",
        3 => c"a buffer is smaller than the size query said",
        4 => c"an array length does not match the object's shape",
        5 => c"invalid network shape",
        6 => c"unknown code (activation, initialiser, schedule, optimizer, ...)",
        7 => c"a configuration value is out of its domain",
        8 => c"an argument is out of its domain",
        9 => c"NaN or infinite value",
        10 => c"action outside the action space",
        11 => c"an update produced a non-finite value; state kept",
        12 => c"not an initialised object of this type",
        13 => c"the object's memory was moved after init",
        14 => c"saved bytes are truncated or corrupt",
        15 => c"saved bytes have an unsupported format version",
        16 => c"saved bytes have another shape",
        17 => c"saved bytes hold another kind of object",
        18 => c"this kind of agent has no such operation",
        _ => c"unknown status",
    };
    text.as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::ffi::CStr;

    #[test]
    fn every_status_has_its_own_message() {
        let message = |code| {
            // Safety: rlc_status_str returns a pointer to a static C string.
            unsafe { CStr::from_ptr(rlc_status_str(code)) }
        };
        let unknown = message(RLC_STATUS_COUNT);
        assert_eq!(unknown, c"unknown status");
        assert_eq!(message(u32::MAX), unknown);
        for a in 0..RLC_STATUS_COUNT {
            assert_ne!(message(a), unknown, "{a}");
            for b in 0..a {
                assert_ne!(message(a), message(b));
            }
        }
        assert_eq!(rlc_status::RLC_ERR_UNSUPPORTED as u32 + 1, RLC_STATUS_COUNT);
    }
}
