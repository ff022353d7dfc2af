//! Values drawn from the fuzzer's bytes, biased towards what the library
//! must refuse (NaN, infinities, lengths off by one, NULL and misaligned
//! pointers) while keeping most of them valid, so that call sequences get
//! deep into the agents (training, saving) instead of stopping at the first
//! check.

use arbitrary::Unstructured;

/// The fuzzer's bytes. Every draw has a default once the bytes run out
/// (zero, the lower bound), so a target never fails to decode an input;
/// the callers make that default the valid choice.
pub struct Input<'a> {
    u: Unstructured<'a>,
    /// Whether [`Input::u32_in`] and [`Input::float_in`] may leave their
    /// range (see [`Input::begin_config`]).
    wild: bool,
}

impl<'a> Input<'a> {
    /// Draws from `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Self {
            u: Unstructured::new(data),
            wild: true,
        }
    }

    /// Starts drawing a config: one in four is "wild" (any field may take
    /// any value), the others keep every field in its range, so that most
    /// configs are valid and the calls after `init` get deep.
    pub fn begin_config(&mut self) {
        self.wild = self.chance(1, 4);
    }

    /// Ends a config: call arguments may again leave their ranges.
    pub fn end_config(&mut self) {
        self.wild = true;
    }

    /// `true` once every byte was used.
    pub fn is_empty(&self) -> bool {
        self.u.is_empty()
    }

    /// A value in `0..n` (`n > 0`).
    pub fn below(&mut self, n: u32) -> u32 {
        debug_assert!(n > 0);
        self.u.int_in_range(0..=n - 1).unwrap_or(0)
    }

    /// A value in `lo..=hi`.
    pub fn range(&mut self, lo: u32, hi: u32) -> u32 {
        self.u.int_in_range(lo..=hi).unwrap_or(lo)
    }

    /// `true` with probability about `num / den`; `false` when exhausted.
    pub fn chance(&mut self, num: u8, den: u8) -> bool {
        self.u.ratio(num, den).unwrap_or(false)
    }

    /// Any `u32`.
    pub fn u32(&mut self) -> u32 {
        self.u.arbitrary().unwrap_or(0)
    }

    /// Any `u64`.
    pub fn u64(&mut self) -> u64 {
        self.u.arbitrary().unwrap_or(0)
    }

    /// `len` bytes (fewer once exhausted).
    pub fn bytes(&mut self, len: usize) -> Vec<u8> {
        let len = len.min(self.u.len());
        self.u.bytes(len).map(<[u8]>::to_vec).unwrap_or_default()
    }

    /// A float: mostly moderate values, otherwise zeros of both signs, NaNs
    /// (quiet and signalling, with payloads), infinities, values near
    /// `f32::MAX`, subnormals or any bit pattern.
    pub fn float(&mut self) -> f32 {
        match self.below(32) {
            0 => 0.0,
            1 => -0.0,
            2 => f32::NAN,
            3 => f32::from_bits(0x7f80_0001 | (self.u32() & 0x003f_ffff)), // signalling NaN
            4 => f32::from_bits(0xffc0_0000 | (self.u32() & 0x003f_ffff)), // negative NaN
            5 => f32::INFINITY,
            6 => f32::NEG_INFINITY,
            7 => f32::MAX,
            8 => -f32::MAX,
            9 => f32::MAX / (1 + self.below(8)) as f32,
            10 => f32::from_bits(self.u32() & 0x807f_ffff), // subnormal or zero
            11 => f32::from_bits(self.u32()),
            12 => 1e18 * (self.below(2001) as f32 - 1000.0), // squares overflow
            _ => {
                let raw: i16 = self.u.arbitrary().unwrap_or(0);
                f32::from(raw) / 1024.0
            }
        }
    }

    /// A float in `[lo, hi]` most of the time, else any [`Input::float`].
    pub fn float_in(&mut self, lo: f32, hi: f32) -> f32 {
        if self.wild && self.chance(1, 16) {
            return self.float();
        }
        let t = self.below(1025) as f32 / 1024.0;
        lo + (hi - lo) * t
    }

    /// A finite float in `[lo, hi]` (no NaN or infinity).
    pub fn finite_in(&mut self, lo: f32, hi: f32) -> f32 {
        let t = self.below(1025) as f32 / 1024.0;
        lo + (hi - lo) * t
    }

    /// An integer in `lo..=hi` most of the time, else any `u32`.
    pub fn u32_in(&mut self, lo: u32, hi: u32) -> u32 {
        if self.wild && self.chance(1, 16) {
            self.u32()
        } else {
            self.range(lo, hi)
        }
    }

    /// A count that sets how much work one call does (updates per
    /// training round): in `lo..=hi` most of the time, else 0 or one past
    /// `hi`. Never any `u32`, which [`Input::u32_in`] would give: a valid
    /// count of a billion updates makes one call run for hours, and a
    /// timeout is not a finding.
    pub fn count_in(&mut self, lo: u32, hi: u32) -> u32 {
        if self.wild && self.chance(1, 16) {
            if self.chance(1, 2) {
                0
            } else {
                hi + 1
            }
        } else {
            self.range(lo, hi)
        }
    }

    /// A C flag: 0 or 1 most of the time, else any `u32`.
    pub fn flag(&mut self) -> u32 {
        if self.wild && self.chance(1, 32) {
            self.u32()
        } else {
            self.below(2)
        }
    }

    /// A length: `expected` most of the time (and once the bytes run
    /// out), else one off, zero or small.
    pub fn len_near(&mut self, expected: usize) -> usize {
        match self.below(16) {
            12 => expected.saturating_sub(1),
            13 => expected + 1,
            14 => 0,
            15 => self.below(65) as usize,
            _ => expected,
        }
    }
}
