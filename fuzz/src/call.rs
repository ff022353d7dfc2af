//! The arguments of one C call: input arrays and output slots, each valid,
//! NULL or misaligned, allocated to exactly the length the call is told (so
//! that AddressSanitizer sees any access beyond it). Outputs are filled with
//! a sentinel first, so that "outputs are written only on success" can be
//! checked after the call.

use core::mem::{align_of, size_of};
use core::ptr;

use crate::input::Input;

/// Which pointer a call gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PtrKind {
    /// Points to the buffer.
    Valid,
    /// NULL.
    Null,
    /// One byte past an aligned address (only for types aligned to more
    /// than a byte).
    Misaligned,
}

impl PtrKind {
    /// Mostly valid, sometimes NULL or misaligned.
    pub fn draw(inp: &mut Input<'_>, align: usize) -> Self {
        match inp.below(32) {
            30 => PtrKind::Null,
            31 if align > 1 => PtrKind::Misaligned,
            _ => PtrKind::Valid,
        }
    }
}

/// A byte buffer whose start is `offset` bytes past an 8-aligned address,
/// at the end of its allocation when `exact` (no slack after the last
/// byte, for AddressSanitizer).
struct Buffer {
    storage: Vec<u8>,
    start: usize,
}

impl Buffer {
    /// `len` bytes starting `offset` (0..8) bytes past an 8-aligned address.
    fn new(len: usize, offset: usize) -> Self {
        // Allocating `len + 7 + offset` bytes and picking the start inside
        // keeps the end of the slice near the end of the allocation.
        let mut storage = vec![0u8; len + 8 + offset];
        let base = storage.as_mut_ptr() as usize;
        let aligned = base.next_multiple_of(8);
        let start = aligned - base + offset;
        debug_assert!(start + len <= storage.len());
        Self { storage, start }
    }

    fn ptr(&mut self) -> *mut u8 {
        // Safety: `start` is within the allocation (see `new`).
        unsafe { self.storage.as_mut_ptr().add(self.start) }
    }
}

/// An output registered with a call.
struct Output {
    ptr: *const u8,
    len: usize,
    before: Vec<u8>,
}

/// The buffers of one call, alive until it is dropped.
#[derive(Default)]
pub struct Call {
    exact: Vec<Vec<u64>>,
    buffers: Vec<Buffer>,
    outputs: Vec<Output>,
}

/// Bytes the sentinel fills outputs with (a NaN as a float, a large
/// value as an integer).
pub const SENTINEL: u8 = 0xA7;

/// Lengths whose bytes exceed `isize::MAX`: the library must refuse them
/// before it makes a slice, so a valid pointer to a short buffer is safe.
pub fn overflowing_len(inp: &mut Input<'_>, elem: usize) -> usize {
    let min = (isize::MAX as usize) / elem + 1;
    match inp.below(3) {
        0 => min,
        1 => usize::MAX,
        _ => usize::MAX / elem,
    }
    .max(min)
}

impl Call {
    /// A fresh call.
    pub fn new() -> Self {
        Self::default()
    }

    /// `len` elements of `T` at an address aligned for `T` whose last byte
    /// ends its own allocation when `len > 0`: `T` must be a plain-data
    /// type (all bit patterns valid, align ≤ 8).
    fn exact<T>(&mut self, len: usize) -> *mut T {
        assert!(align_of::<T>() <= 8);
        let bytes = len * size_of::<T>();
        if bytes == 0 {
            return ptr::NonNull::<T>::dangling().as_ptr();
        }
        // Whole u64 words keep the alignment; the slice starts so that it
        // ends on the allocation's last byte when `bytes` is a multiple of
        // 8, else at most 7 bytes before it.
        let words = bytes.div_ceil(8);
        let mut storage = vec![0u64; words];
        let start = words * 8 - bytes;
        let start = start - start % align_of::<T>();
        // Safety: `start + bytes <= words * 8`.
        let p = unsafe { storage.as_mut_ptr().cast::<u8>().add(start) }.cast::<T>();
        self.exact.push(storage);
        p
    }

    /// A pointer of `kind` to `len` values written by `fill`.
    fn place<T: Copy>(&mut self, kind: PtrKind, len: usize, fill: impl Fn(usize) -> T) -> *mut T {
        match kind {
            PtrKind::Null => ptr::null_mut(),
            PtrKind::Valid => {
                let p = self.exact::<T>(len);
                for i in 0..len {
                    // Safety: `len` values fit at `p` (see `exact`).
                    unsafe { p.add(i).write(fill(i)) };
                }
                p
            }
            PtrKind::Misaligned => {
                let mut buffer = Buffer::new(len * size_of::<T>(), 1);
                let p = buffer.ptr().cast::<T>();
                for i in 0..len {
                    // Safety: in bounds; unaligned writes are allowed.
                    unsafe { p.add(i).write_unaligned(fill(i)) };
                }
                self.buffers.push(buffer);
                p
            }
        }
    }

    /// An input array: `values`, or NULL or misaligned; the length the call
    /// is told is `values.len()`, except, rarely, one whose bytes overflow.
    pub fn input<T: Copy>(&mut self, inp: &mut Input<'_>, values: &[T]) -> (*const T, usize) {
        let kind = PtrKind::draw(inp, align_of::<T>());
        let p = self.place(kind, values.len(), |i| values[i]);
        let len = if inp.chance(1, 64) {
            overflowing_len(inp, size_of::<T>().max(1))
        } else {
            values.len()
        };
        (p.cast_const(), len)
    }

    /// An input array of floats drawn with [`Input::float`]-like values
    /// (`finite` of them valid, the rest anything), about `expected` long.
    pub fn floats(&mut self, inp: &mut Input<'_>, expected: usize) -> (*const f32, usize) {
        let len = inp.len_near(expected);
        let values = floats(inp, len);
        self.input(inp, &values)
    }

    /// An output slot for one `T` (plain data), filled with the sentinel.
    pub fn out<T: Copy>(&mut self, inp: &mut Input<'_>) -> *mut T {
        let kind = PtrKind::draw(inp, align_of::<T>());
        self.out_array::<T>(kind, 1).0
    }

    /// An output array of `len` values of `T` (plain data) of `kind`,
    /// filled with the sentinel.
    pub fn out_array<T: Copy>(&mut self, kind: PtrKind, len: usize) -> (*mut T, usize) {
        let bytes = len * size_of::<T>();
        let p: *mut T = match kind {
            PtrKind::Null => return (ptr::null_mut(), len),
            PtrKind::Valid => self.exact::<T>(len),
            PtrKind::Misaligned => {
                let mut buffer = Buffer::new(bytes, 1);
                let p = buffer.ptr().cast::<T>();
                self.buffers.push(buffer);
                p
            }
        };
        // Safety: `bytes` bytes are writable at `p`.
        unsafe { ptr::write_bytes(p.cast::<u8>(), SENTINEL, bytes) };
        self.outputs.push(Output {
            ptr: p.cast::<u8>().cast_const(),
            len: bytes,
            before: vec![SENTINEL; bytes],
        });
        (p, len)
    }

    /// An output array about `expected` long, mostly valid.
    pub fn out_near<T: Copy>(&mut self, inp: &mut Input<'_>, expected: usize) -> (*mut T, usize) {
        let kind = PtrKind::draw(inp, align_of::<T>());
        let len = inp.len_near(expected);
        let (p, len) = self.out_array::<T>(kind, len);
        if kind == PtrKind::Valid && inp.chance(1, 64) {
            return (p, overflowing_len(inp, size_of::<T>().max(1)));
        }
        (p, len)
    }

    /// `true` if no output changed since it was registered.
    pub fn outputs_unchanged(&self) -> bool {
        self.outputs.iter().all(|o| {
            // Safety: the buffer is alive (owned by `self`), `len` bytes.
            let now = unsafe { core::slice::from_raw_parts(o.ptr, o.len) };
            now == o.before.as_slice()
        })
    }
}

/// Reads a value written to an output slot, if the slot is a valid one.
///
/// # Safety
/// `p` must be NULL or a slot from [`Call::out`] of the live call.
pub unsafe fn read_out<T: Copy>(p: *const T) -> Option<T> {
    if p.is_null() || !(p as usize).is_multiple_of(align_of::<T>()) {
        return None;
    }
    // Safety: the caller's contract.
    Some(unsafe { p.read() })
}

/// `len` floats: nine in ten moderate, the rest any [`Input::float`].
pub fn floats(inp: &mut Input<'_>, len: usize) -> Vec<f32> {
    let special = inp.chance(1, 8);
    (0..len)
        .map(|_| {
            if special {
                inp.float()
            } else {
                inp.finite_in(-2.0, 2.0)
            }
        })
        .collect()
}
