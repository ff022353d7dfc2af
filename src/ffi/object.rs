//! Objects in caller memory.
//!
//! An object's memory starts with a header (a tag naming the object's type,
//! and the address the object was made at), then the Rust object (an agent
//! or network holding slices into the rest), then its `f32` arena:
//!
//! ```text
//! | tag: u64 | home: usize | agent: *dyn | value: T | padding to 8 | arena: f32 × n |
//! ```
//!
//! `agent` is the value seen as an agent (`super::agent`'s table of verbs,
//! installed by the kind's `init`), or nothing for a network: the one
//! `rlc_agent` surface calls through it without knowing the kind.
//!
//! `init` clears the tag first and writes it last, after everything else
//! succeeded, so that a failed init never leaves a usable object behind and
//! every later call on that memory is refused with `RLC_ERR_NOT_INITIALIZED`.
//! Because the Rust object points into its own arena, the memory must not be
//! moved; a copy is detected (its address is not `home`) and refused with
//! `RLC_ERR_MOVED`.

use core::mem::{align_of, size_of, MaybeUninit};
use core::ptr::NonNull;

use super::agent::CAgent;
use super::rlc_status;

/// The alignment that object memory needs, in bytes (a `uint64_t` array,
/// or `malloc`, gives it). Stable across targets.
pub const RLC_MEM_ALIGN: usize = 8;

/// The header and the object, at the start of the caller's memory.
#[repr(C)]
pub(crate) struct Object<T> {
    tag: u64,
    home: usize,
    agent: Option<NonNull<dyn CAgent>>,
    value: MaybeUninit<T>,
}

/// The header alone: the leading fields of every `Object<T>` (`repr(C)`
/// places them alike whatever `T` is).
pub(crate) type Header = Object<()>;

/// Tags of the object types ("RLC" and a type name, as ASCII).
pub(crate) mod tag {
    pub(crate) const MLP: u64 = u64::from_le_bytes(*b"RLC_MLP\x01");
    pub(crate) const DQN: u64 = u64::from_le_bytes(*b"RLC_DQN\x01");
    pub(crate) const SARSA: u64 = u64::from_le_bytes(*b"RLC_SRS\x01");
    pub(crate) const RANDOM_DISCRETE: u64 = u64::from_le_bytes(*b"RLC_RDD\x01");
    pub(crate) const RANDOM_CONTINUOUS: u64 = u64::from_le_bytes(*b"RLC_RDC\x01");
    pub(crate) const DDPG: u64 = u64::from_le_bytes(*b"RLC_DDP\x01");
    pub(crate) const TD3: u64 = u64::from_le_bytes(*b"RLC_TD3\x01");
    pub(crate) const SAC: u64 = u64::from_le_bytes(*b"RLC_SAC\x01");
    pub(crate) const PPO: u64 = u64::from_le_bytes(*b"RLC_PPO\x01");
    /// Every tag, for [`super::header`].
    pub(crate) const ALL: [u64; 9] = [
        MLP,
        DQN,
        SARSA,
        RANDOM_DISCRETE,
        RANDOM_CONTINUOUS,
        DDPG,
        TD3,
        SAC,
        PPO,
    ];
}

/// `true` if no two of `values` are equal.
// Evaluated at compile time only (a failed check stops the build).
#[allow(clippy::indexing_slicing, clippy::arithmetic_side_effects)]
pub(crate) const fn distinct(values: &[u64]) -> bool {
    let mut i = 0;
    while i < values.len() {
        let mut j = 0;
        while j < i {
            if values[i] == values[j] {
                return false;
            }
            j += 1;
        }
        i += 1;
    }
    true
}

// No two object types share a tag.
const _: () = assert!(distinct(&tag::ALL));

impl<T> Object<T> {
    /// Bytes before the arena: the header and `T`, rounded up to
    /// [`RLC_MEM_ALIGN`].
    pub(crate) const HEAD: usize = {
        assert!(align_of::<Object<T>>() <= RLC_MEM_ALIGN);
        size_of::<Object<T>>().div_ceil(RLC_MEM_ALIGN) * RLC_MEM_ALIGN
    };

    /// Bytes of an object with an arena of `floats` floats, or `None` if
    /// that overflows what one allocation may span.
    pub(crate) fn mem_size(floats: usize) -> Option<usize> {
        let bytes = floats
            .checked_mul(size_of::<f32>())?
            .checked_add(Self::HEAD)?;
        (bytes <= isize::MAX as usize).then_some(bytes)
    }
}

/// Checks object memory given to an `init`: non-NULL, aligned. Clears the
/// tag of whatever lived there when the memory can hold a tag, so that
/// from here on only a successful init makes it an object again.
///
/// # Safety
/// `mem`, if not NULL, must be valid for writes of `mem_len` bytes.
pub(crate) unsafe fn claim(mem: *mut core::ffi::c_void, mem_len: usize) -> Result<(), rlc_status> {
    if mem.is_null() {
        return Err(rlc_status::RLC_ERR_NULL);
    }
    if !(mem as usize).is_multiple_of(RLC_MEM_ALIGN) {
        return Err(rlc_status::RLC_ERR_MISALIGNED);
    }
    if mem_len >= size_of::<u64>() {
        // Safety: aligned, non-NULL, and at least 8 writable bytes.
        unsafe { mem.cast::<u64>().write(0) };
    }
    Ok(())
}

/// Builds an object in `mem` (already checked by [`claim`]): zeroes the
/// arena of `floats` floats after the header, lets `build` make the value
/// over it, then writes the header, tag last; `erase` gives the value's
/// place as an agent (or `None`).
///
/// # Safety
/// `mem` must be valid for reads and writes of `mem_len` bytes, aligned to
/// [`RLC_MEM_ALIGN`], and must stay valid, unmoved and otherwise unused for
/// as long as the returned object is used (the C caller's contract).
pub(crate) unsafe fn build<T>(
    mem: *mut core::ffi::c_void,
    mem_len: usize,
    tag: u64,
    floats: usize,
    build: impl FnOnce(&'static mut [f32]) -> Result<T, rlc_status>,
    erase: impl FnOnce(NonNull<T>) -> Option<NonNull<dyn CAgent>>,
) -> Result<*mut Object<T>, rlc_status> {
    let needed = Object::<T>::mem_size(floats).ok_or(rlc_status::RLC_ERR_INVALID_CONFIG)?;
    if mem_len < needed {
        return Err(rlc_status::RLC_ERR_BUFFER_TOO_SMALL);
    }
    let object = mem.cast::<Object<T>>();
    // Safety: `needed` bytes are in bounds, so the arena at offset HEAD
    // holds `floats` floats; HEAD is a multiple of 8, so they are aligned.
    // Zeroing makes every float initialised before a slice is made.
    let arena = unsafe {
        let start = mem.cast::<u8>().add(Object::<T>::HEAD).cast::<f32>();
        core::ptr::write_bytes(start, 0, floats);
        core::slice::from_raw_parts_mut(start, floats)
    };
    let value = build(arena)?;
    // Safety: `object` is aligned (checked by `claim`) and its bytes are in
    // bounds; the fields are written one by one through raw pointers, as
    // the memory may be uninitialised.
    unsafe {
        let slot = core::ptr::addr_of_mut!((*object).value);
        slot.write(MaybeUninit::new(value));
        let place = NonNull::new_unchecked(slot.cast::<T>());
        core::ptr::addr_of_mut!((*object).agent).write(erase(place));
        core::ptr::addr_of_mut!((*object).home).write(object as usize);
        core::ptr::addr_of_mut!((*object).tag).write(tag);
    }
    Ok(object)
}

/// The tag and verbs behind a handle, if it is an agent (of any kind) made
/// here and not moved; a network, or memory holding no object, is
/// `RLC_ERR_NOT_INITIALIZED`.
///
/// # Safety
/// `handle`, if not NULL and aligned, must be valid for reads of 8 bytes,
/// and, if its tag is one of [`tag`]'s, be an object built by [`build`]
/// whose memory is still valid and used by no one else during the call.
pub(crate) unsafe fn header(
    handle: *mut Header,
) -> Result<(u64, Option<NonNull<dyn CAgent>>), rlc_status> {
    if handle.is_null() {
        return Err(rlc_status::RLC_ERR_NULL);
    }
    if !(handle as usize).is_multiple_of(RLC_MEM_ALIGN) {
        return Err(rlc_status::RLC_ERR_MISALIGNED);
    }
    // Safety: non-NULL, aligned, 8 readable bytes (the caller's contract).
    let found = unsafe { core::ptr::addr_of!((*handle).tag).read() };
    if !tag::ALL.contains(&found) {
        return Err(rlc_status::RLC_ERR_NOT_INITIALIZED);
    }
    // Safety: a known tag, so `build` wrote the whole header.
    let (home, agent) = unsafe {
        (
            core::ptr::addr_of!((*handle).home).read(),
            core::ptr::addr_of!((*handle).agent).read(),
        )
    };
    // An object that is not an agent (a network) is "not an initialised
    // agent" whether or not it was moved, as a kind's own entry points
    // answer for another type's object.
    if agent.is_none() {
        return Err(rlc_status::RLC_ERR_NOT_INITIALIZED);
    }
    if home != handle as usize {
        return Err(rlc_status::RLC_ERR_MOVED);
    }
    Ok((found, agent))
}

/// The object behind a handle, if it is one of this type, made here.
///
/// # Safety
/// `handle`, if not NULL and aligned, must be valid for reads of 8 bytes,
/// and, if its tag matches, be an object built by [`build`] whose memory
/// is still valid and used by no one else during the call.
pub(crate) unsafe fn get<'a, T>(handle: *mut Object<T>, tag: u64) -> Result<&'a mut T, rlc_status> {
    if handle.is_null() {
        return Err(rlc_status::RLC_ERR_NULL);
    }
    if !(handle as usize).is_multiple_of(RLC_MEM_ALIGN) {
        return Err(rlc_status::RLC_ERR_MISALIGNED);
    }
    // Safety: non-NULL, aligned, 8 readable bytes (the caller's contract).
    let found = unsafe { core::ptr::addr_of!((*handle).tag).read() };
    if found != tag {
        return Err(rlc_status::RLC_ERR_NOT_INITIALIZED);
    }
    // Safety: the tag matches, so `build` wrote the whole header and value.
    let home = unsafe { core::ptr::addr_of!((*handle).home).read() };
    if home != handle as usize {
        return Err(rlc_status::RLC_ERR_MOVED);
    }
    // Safety: a complete object made here and not moved; exclusive access
    // for the call is the caller's contract (objects are not thread-safe).
    Ok(unsafe { (*handle).value.assume_init_mut() })
}
