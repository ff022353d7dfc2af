//! Checked conversions of C arguments: every pointer is checked for NULL
//! and alignment, every array length for overflow, before a reference is
//! made from it.

use core::mem::{align_of, size_of};

use super::rlc_status;

/// Refuses NULL and misaligned pointers.
fn check_ptr<T>(ptr: *const T) -> Result<(), rlc_status> {
    if ptr.is_null() {
        Err(rlc_status::RLC_ERR_NULL)
    } else if !(ptr as usize).is_multiple_of(align_of::<T>()) {
        Err(rlc_status::RLC_ERR_MISALIGNED)
    } else {
        Ok(())
    }
}

/// Refuses lengths whose bytes exceed what a slice may span.
fn check_span<T>(len: usize) -> Result<(), rlc_status> {
    match len.checked_mul(size_of::<T>()) {
        Some(bytes) if bytes <= isize::MAX as usize => Ok(()),
        _ => Err(rlc_status::RLC_ERR_LENGTH),
    }
}

/// A read-only input array.
///
/// # Safety
/// If `ptr` is not NULL, it must point to `len` readable values of `T`
/// that no one writes while the returned slice lives.
pub(crate) unsafe fn array<'a, T>(ptr: *const T, len: usize) -> Result<&'a [T], rlc_status> {
    check_ptr(ptr)?;
    check_span::<T>(len)?;
    // Safety: non-NULL and aligned (checked), `len` values readable and
    // not written meanwhile (the caller's contract), span ≤ isize::MAX.
    Ok(unsafe { core::slice::from_raw_parts(ptr, len) })
}

/// A writable output array.
///
/// # Safety
/// If `ptr` is not NULL, it must point to `len` writable values of `T`
/// (any bits: only `u8` and `f32` are used, for which all bits are valid)
/// that nothing else accesses while the returned slice lives.
pub(crate) unsafe fn array_mut<'a, T: Copy>(
    ptr: *mut T,
    len: usize,
) -> Result<&'a mut [T], rlc_status> {
    check_ptr(ptr)?;
    check_span::<T>(len)?;
    // Safety: as in `array`, with exclusive access the caller's contract.
    Ok(unsafe { core::slice::from_raw_parts_mut(ptr, len) })
}

/// A read-only input struct, copied out.
///
/// # Safety
/// If `ptr` is not NULL, it must point to a readable `T`. `T` is one of the
/// `#[repr(C)]` structs of integers and floats, for which all bits are valid.
pub(crate) unsafe fn read<T: Copy>(ptr: *const T) -> Result<T, rlc_status> {
    check_ptr(ptr)?;
    // Safety: non-NULL, aligned, readable; every bit pattern is a `T`.
    Ok(unsafe { ptr.read() })
}

/// An output slot, checked now and written only on success.
#[derive(Debug)]
pub(crate) struct Out<T>(*mut T);

impl<T> Out<T> {
    /// Checks an output pointer.
    ///
    /// # Safety
    /// If `ptr` is not NULL, it must be valid for writing a `T` whenever
    /// [`Out::write`] is called.
    pub(crate) unsafe fn new(ptr: *mut T) -> Result<Self, rlc_status> {
        check_ptr(ptr)?;
        Ok(Self(ptr))
    }

    /// Stores the value (a plain write: the old contents are not read, so
    /// the slot may be uninitialised).
    pub(crate) fn write(self, value: T) {
        // Safety: non-NULL and aligned (checked in `new`), writable (the
        // contract of `new`).
        unsafe { self.0.write(value) }
    }
}

/// A C boolean flag: 0 or 1, anything else refused.
pub(crate) fn flag(value: u32) -> Result<bool, rlc_status> {
    match value {
        0 => Ok(false),
        1 => Ok(true),
        _ => Err(rlc_status::RLC_ERR_INVALID_ARGUMENT),
    }
}
