//! Carving an agent's buffers out of the caller's memory, each on a cache
//! line.
//!
//! A row of a weight matrix that starts 16 bytes past a 64-byte boundary
//! makes every 64-byte vector load straddle two cache lines, which costs
//! two loads (a third of the speed of a batch-1 forward pass, a sixth of a
//! training step, on an AVX-512 machine). The caller's memory is only
//! `f32`-aligned, so each buffer starts at the first 64-byte boundary at or
//! after the end of the previous one: up to [`LINE`]` − 1` floats are
//! skipped before each. An agent's `mem_len` counts that slack, [`slack`]
//! floats for its number of buffers, whatever the alignment of the memory
//! it is given. The layout only changes where the buffers are, never a bit
//! of a result (the kernels' order of operations does not depend on it).

/// Floats in a 64-byte cache line.
pub(crate) const LINE: usize = 16;

/// Floats of slack that `blocks` calls of [`take`] may skip.
pub(crate) const fn slack(blocks: usize) -> usize {
    blocks * (LINE - 1)
}

/// Layouts are stated once, in saturating arithmetic (`saturating_mul`,
/// [`batch_len`], [`sum`]): a length that would overflow `usize` is
/// `usize::MAX`, and so is every sum it enters, which [`fitting`] then
/// refuses; a length that fits was computed exactly. So one `const fn`
/// gives both an agent's `mem_len` and the check that a configuration from
/// outside (the C API) fits in memory.
///
/// `len(batch)` of a buffer whose length is affine in the batch size,
/// `len(b) = len(0) + b·(len(1) − len(0))`, from its lengths at 0 and 1
/// rows (the networks' tapes and scratch), saturating.
pub(crate) const fn batch_len(at_0: usize, at_1: usize, batch: usize) -> usize {
    at_1.saturating_sub(at_0)
        .saturating_mul(batch)
        .saturating_add(at_0)
}

/// The saturating sum of buffer lengths.
pub(crate) const fn sum(parts: &[usize]) -> usize {
    let mut total: usize = 0;
    let mut i = 0;
    while i < parts.len() {
        total = total.saturating_add(parts[i]);
        i += 1;
    }
    total
}

/// Floats of memory for buffers of these lengths, each carved by [`take`]
/// (their sum and every buffer's [`slack`]), saturating.
pub(crate) const fn carved_len(lens: &[usize]) -> usize {
    sum(lens).saturating_add(slack(lens.len()))
}

/// [`carved_len`] counting slack only for the buffers that are not empty
/// (an empty buffer skips nothing): for a layout whose optional buffers
/// are empty when off, and whose others never are.
pub(crate) const fn carved_len_of_nonempty(lens: &[usize]) -> usize {
    let mut nonempty = 0;
    let mut i = 0;
    while i < lens.len() {
        nonempty += (lens[i] > 0) as usize;
        i += 1;
    }
    sum(lens).saturating_add(slack(nonempty))
}

/// `floats` if their bytes fit one slice (at most `isize::MAX`), the
/// layout's total being exact then.
pub(crate) const fn fitting(floats: usize) -> Option<usize> {
    if floats <= isize::MAX as usize / core::mem::size_of::<f32>() {
        Some(floats)
    } else {
        None
    }
}

/// Takes `len` floats of `*rest`, from the first 64-byte boundary unless
/// fewer than `len` floats would remain (then from the start: the buffer is
/// only slower). An empty buffer skips nothing.
///
/// # Panics
/// If `*rest` holds fewer than `len` floats. Callers size their memory
/// first, with [`slack`] for every buffer they take, so that the skips
/// before the earlier buffers leave room for the later ones.
pub(crate) fn take<'a>(rest: &mut &'a mut [f32], len: usize) -> &'a mut [f32] {
    let all = core::mem::take(rest);
    let to_line = match all
        .as_ptr()
        .align_offset(LINE * core::mem::size_of::<f32>())
    {
        // `align_offset` may decline to compute (usize::MAX); then the
        // buffer stays where it is.
        skip if skip < LINE && len > 0 => skip,
        _ => 0,
    };
    let skip = to_line.min(all.len().saturating_sub(len));
    let (head, tail) = all[skip..].split_at_mut(len);
    *rest = tail;
    head
}

/// Test support: builds with `carve` over `len` floats at every offset
/// from a cache line (offsets from a `Vec`, which is at least 16-byte
/// aligned, so every `f32` offset within a line occurs) and checks that
/// each buffer start `carve` returns lies on a line.
#[cfg(test)]
pub(crate) fn assert_carved_on_lines(
    len: usize,
    mut carve: impl FnMut(&mut [f32]) -> std::vec::Vec<*const f32>,
) {
    let mut store = std::vec![0.0f32; len + LINE];
    for offset in 0..LINE {
        for start in carve(&mut store[offset..offset + len]) {
            assert_eq!(start as usize % 64, 0, "offset {offset}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_start_on_cache_lines_within_the_slack() {
        let lens = [5, 0, 64, 1, 17, 3];
        let need: usize = lens.iter().sum::<usize>() + slack(lens.len());
        assert_carved_on_lines(need, |mut rest| {
            let mut starts = std::vec::Vec::new();
            for &len in &lens {
                let buffer = take(&mut rest, len);
                assert_eq!(buffer.len(), len);
                if len > 0 {
                    starts.push(buffer.as_ptr());
                }
            }
            starts
        });
    }

    #[test]
    fn a_buffer_without_slack_stays_where_it_is() {
        let mut store = std::vec![0.0f32; 40];
        let mut rest = &mut store[1..11];
        assert_eq!(take(&mut rest, 10).len(), 10);
        assert!(rest.is_empty());
    }

    /// Exact while the lengths fit; `usize::MAX` from the first overflow
    /// on, which `fitting` refuses.
    #[test]
    fn layout_arithmetic_saturates_and_fitting_refuses_it() {
        assert_eq!(sum(&[1, 2, 3]), 6);
        assert_eq!(sum(&[usize::MAX - 1, 1, 5]), usize::MAX);
        assert_eq!(batch_len(7, 10, 4), 19);
        assert_eq!(batch_len(7, 10, usize::MAX / 2), usize::MAX);
        let most = isize::MAX as usize / 4;
        assert_eq!(fitting(most), Some(most));
        assert_eq!(fitting(most + 1), None);
        assert_eq!(fitting(sum(&[most, batch_len(0, 3, usize::MAX)])), None);
    }
}
