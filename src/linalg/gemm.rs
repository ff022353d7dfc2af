//! `C += A·B` and `C += Aᵀ·B` for small row-major matrices.
//!
//! Each element of `C` starts from its current value and receives the
//! products `A[r][k]·B[k][j]` for `k = 0, 1, …` in ascending order, each by a
//! fused multiply-add (one rounding). Blocking into register tiles only
//! changes which elements are computed together, so tile and vector widths
//! differ between targets without changing a bit of the result.
//!
//! The public functions check every slice length once; the tiles then read
//! `A` and `B` through raw pointers whose offsets those checks bound, so the
//! inner loops carry no bounds checks.

//!
//! The tiles are generic over an [`Isa`] (vector types and tile shapes);
//! the public functions run the instance of the active kernel path (see
//! [`super::simd`]).

// On hard-float Arm the products run on the row kernel of simd/arm.rs, and
// the generic tiles below are not compiled into the library.
#![cfg_attr(rlcore_arm_vfp, allow(dead_code, unused_imports, clippy::modulo_one))]

use core::marker::PhantomData;

use super::simd::{dispatch, Isa, Vector};

/// `$body` with `$name` a `const usize` equal to `$value`, which is one of
/// the listed literals (else 1): a tile shape of an [`Isa`] as a const
/// generic argument. `$value` is a constant, so only one arm is compiled.
macro_rules! with_const {
    ($value:expr, $name:ident in [$($v:literal),+] => $body:expr) => {
        match $value {
            $($v => {
                const $name: usize = $v;
                $body
            })+
            _ => {
                const $name: usize = 1;
                $body
            }
        }
    };
}

/// `C (m×n) += A (m×k) · B (k×n)`, all row-major and dense.
///
/// # Panics
/// If a slice is shorter than its dimensions require; callers validate
/// shapes first.
pub fn gemm_nn(m: usize, n: usize, k: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    let (a, b, c) = (&a[..m * k], &b[..k * n], &mut c[..m * n]);
    #[cfg(rlcore_arm_vfp)]
    if n > 0 && k > 0 {
        // Each row of C is one row of A times B (see simd/arm.rs).
        for (a_row, c_row) in a.chunks_exact(k).zip(c.chunks_exact_mut(n)) {
            super::simd::arm::gemv(n, k, a_row, b, None, c_row);
        }
    }
    #[cfg(not(rlcore_arm_vfp))]
    run(
        m,
        n,
        k,
        Strided {
            a,
            row_stride: k,
            col_stride: 1,
        },
        b,
        c,
        Start::Load,
    );
}

/// `C (m×n) = A (m×k) · B (k×n)`: every element starts from +0 and
/// receives `A·B` as [`gemm_nn`] adds it. The same bits as zeroing `C` and
/// calling [`gemm_nn`], without reading `C` (a layer's input gradient).
///
/// # Panics
/// If a slice is shorter than its dimensions require.
pub fn gemm_nn_set(m: usize, n: usize, k: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    let (a, b, c) = (&a[..m * k], &b[..k * n], &mut c[..m * n]);
    #[cfg(rlcore_arm_vfp)]
    {
        c.fill(0.0);
        gemm_nn(m, n, k, a, b, c);
    }
    #[cfg(not(rlcore_arm_vfp))]
    {
        if k == 0 {
            c.fill(0.0);
        }
        run(
            m,
            n,
            k,
            Strided {
                a,
                row_stride: k,
                col_stride: 1,
            },
            b,
            c,
            Start::Zero,
        );
    }
}

/// `C (m×n) = 1·biasᵀ + A (m×k) · B (k×n)`: every row of `C` starts from
/// `bias` (`n` values) and receives `A·B` as [`gemm_nn`] adds it. The same
/// bits as filling the rows with `bias` and calling [`gemm_nn`], which is
/// what it does except on hard-float Arm, whose kernel loads the bias into
/// its accumulators directly (a dense layer's forward pass).
///
/// # Panics
/// If a slice is shorter than its dimensions require.
pub fn gemm_nn_bias(
    m: usize,
    n: usize,
    k: usize,
    a: &[f32],
    b: &[f32],
    bias: &[f32],
    c: &mut [f32],
) {
    let (a, b, bias, c) = (&a[..m * k], &b[..k * n], &bias[..n], &mut c[..m * n]);
    #[cfg(rlcore_arm_vfp)]
    if n > 0 {
        for r in 0..m {
            let c_row = &mut c[r * n..(r + 1) * n];
            super::simd::arm::gemv(n, k, &a[r * k..(r + 1) * k], b, Some(bias), c_row);
        }
    }
    #[cfg(not(rlcore_arm_vfp))]
    {
        // The tiles start their accumulators from the bias; without
        // products there are no tiles, and the rows are the bias.
        if n > 0 && k == 0 {
            for row in c.chunks_exact_mut(n) {
                row.copy_from_slice(bias);
            }
        }
        run(
            m,
            n,
            k,
            Strided {
                a,
                row_stride: k,
                col_stride: 1,
            },
            b,
            c,
            Start::Bias(bias),
        );
    }
}

/// `C (m×n) += Aᵀ · B` where `A` is stored row-major as `k×m` and `B` as
/// `k×n`. This is the weight gradient `Xᵀ·Δ` of a dense layer, summed over
/// the batch in ascending sample order.
///
/// # Panics
/// If a slice is shorter than its dimensions require.
pub fn gemm_tn(m: usize, n: usize, k: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    let (a, b, c) = (&a[..k * m], &b[..k * n], &mut c[..m * n]);
    #[cfg(rlcore_arm_vfp)]
    if n > 0 && k > 0 {
        // Row r of Aᵀ is column r of the stored A: gathered KC values of k
        // at a time into a contiguous row for the row kernel (see
        // simd/arm.rs);
        // the passes over k run in ascending order.
        let mut row = [0.0f32; KC];
        for (r, c_row) in c.chunks_exact_mut(n).enumerate() {
            let mut k0 = 0;
            while k0 < k {
                let depth = KC.min(k - k0);
                let column = a[k0 * m + r..].iter().step_by(m);
                for (v, &value) in row[..depth].iter_mut().zip(column) {
                    *v = value;
                }
                super::simd::arm::gemv(n, depth, &row[..depth], &b[k0 * n..], None, c_row);
                k0 += depth;
            }
        }
    }
    #[cfg(not(rlcore_arm_vfp))]
    run(
        m,
        n,
        k,
        Strided {
            a,
            row_stride: 1,
            col_stride: m,
        },
        b,
        c,
        Start::Load,
    );
}

/// `c[j] += b[0][j] + b[1][j] + …` for the `n` columns of the row-major
/// `k×n` matrix `b`, each sum from `c[j]` in ascending row order: a dense
/// layer's bias gradient. On the tiles this is `1ᵀ·B` (a multiply-add by
/// 1 rounds as the addition does), its chains held in registers.
///
/// # Panics
/// If a slice is shorter than its dimensions require.
pub fn column_sums(n: usize, k: usize, b: &[f32], c: &mut [f32]) {
    let (b, c) = (&b[..k * n], &mut c[..n]);
    #[cfg(rlcore_arm_vfp)]
    if n > 0 {
        for row in b.chunks_exact(n) {
            c.iter_mut().zip(row).for_each(|(c, &v)| *c += v);
        }
    }
    #[cfg(not(rlcore_arm_vfp))]
    run(
        1,
        n,
        k,
        Strided {
            a: &[1.0],
            row_stride: 0,
            col_stride: 0,
        },
        b,
        c,
        Start::Load,
    );
}

/// `A` as the kernels see it: element `(r, kk)` is
/// `a[r·row_stride + kk·col_stride]`. Row-major `m×k` has strides `(k, 1)`;
/// `Aᵀ` stored `k×m` has `(1, m)`. Either way the largest offset,
/// `(m − 1)·row_stride + (k − 1)·col_stride`, is `m·k − 1`, inside `a`.
#[derive(Clone, Copy)]
struct Strided<'a> {
    a: &'a [f32],
    row_stride: usize,
    col_stride: usize,
}

impl Strided<'_> {
    /// `panel[j·rows + r] = A[r0 + r][k0 + j]` for `r < rows`, `j < depth`.
    #[inline(always)]
    fn panel<I: Isa>(&self, r0: usize, rows: usize, k0: usize, depth: usize, panel: &mut [f32]) {
        let (a, rs, cs) = (self.a, self.row_stride, self.col_stride);
        if cs == 1 {
            // Row-major: transpose 8×8 blocks in registers, then the edges.
            let (full_rows, full_depth) = (rows / 8 * 8, depth / 8 * 8);
            for r in (0..full_rows).step_by(8) {
                for j in (0..full_depth).step_by(8) {
                    I::transpose8x8(
                        &a[(r0 + r) * rs + k0 + j..],
                        rs,
                        &mut panel[j * rows + r..],
                        rows,
                    );
                }
            }
            for r in 0..rows {
                let first = if r < full_rows { full_depth } else { 0 };
                for j in first..depth {
                    panel[j * rows + r] = a[(r0 + r) * rs + k0 + j];
                }
            }
        } else {
            // Transposed: each column of A is already contiguous.
            for j in 0..depth {
                let start = (k0 + j) * cs + r0 * rs;
                panel[j * rows..(j + 1) * rows].copy_from_slice(&a[start..start + rows]);
            }
        }
    }
}

/// Writes the transpose of the `rows×cols` matrix `src` into `dst`
/// (`cols×rows`), by 8×8 blocks (in registers where the target has vector
/// shuffles), then the ragged edges one element at a time.
///
/// # Panics
/// If a slice is shorter than `rows·cols`.
pub fn transpose(rows: usize, cols: usize, src: &[f32], dst: &mut [f32]) {
    let (src, dst) = (&src[..rows * cols], &mut dst[..rows * cols]);
    dispatch!(transpose_on(rows: usize, cols: usize, src: &[f32], dst: &mut [f32]))
}

/// [`transpose`] on one kernel path.
#[inline(always)]
fn transpose_on<I: Isa>(rows: usize, cols: usize, src: &[f32], dst: &mut [f32]) {
    const BLOCK: usize = 8;
    let (full_rows, full_cols) = (rows / BLOCK * BLOCK, cols / BLOCK * BLOCK);
    for r0 in (0..full_rows).step_by(BLOCK) {
        for c0 in (0..full_cols).step_by(BLOCK) {
            I::transpose8x8(
                &src[r0 * cols + c0..],
                cols,
                &mut dst[c0 * rows + r0..],
                rows,
            );
        }
    }
    // The ragged edges, writing destination rows contiguously: the columns
    // past the last full block (all rows), then the rows past the last full
    // block (the remaining columns).
    for c in full_cols..cols {
        for (r, d) in dst[c * rows..(c + 1) * rows].iter_mut().enumerate() {
            *d = src[r * cols + c];
        }
    }
    for c in 0..full_cols {
        for r in full_rows..rows {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
}

/// Depth of one pass over `k`: a panel of `B` (`KC` rows of one column tile)
/// then stays in the level-1 cache while every row block uses it. Splitting
/// `k` only stores the accumulators to `C` and reloads them, so the order
/// of the additions is unchanged.
const KC: usize = 128;

/// [`gemm`] on the active kernel path (a single row on its own kernel,
/// [`row`], compiled apart so that the tiles of the general path do not
/// share its registers and stack frame).
fn run(m: usize, n: usize, k: usize, a: Strided<'_>, b: &[f32], c: &mut [f32], start: Start<'_>) {
    run_on(super::simd::kernel_path(), m, n, k, a, b, c, start);
}

/// [`run`] on the given (available) path.
#[allow(clippy::too_many_arguments)]
fn run_on(
    path: super::KernelPath,
    m: usize,
    n: usize,
    k: usize,
    a: Strided<'_>,
    b: &[f32],
    c: &mut [f32],
    start: Start<'_>,
) {
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    if m == 1 {
        return dispatch!([path] row(
            n: usize,
            k: usize,
            a: Strided<'_>,
            b: &[f32],
            c: &mut [f32],
            start: Start<'_>,
        ));
    }
    dispatch!([path] gemm(
        m: usize,
        n: usize,
        k: usize,
        a: Strided<'_>,
        b: &[f32],
        c: &mut [f32],
        start: Start<'_>,
    ))
}

/// The blocking shared by both layouts; `a`, `b` and `c` hold exactly
/// `m·k`, `k·n` and `m·n` floats (the public functions sliced them).
#[inline(always)]
fn gemm<I: Isa>(
    m: usize,
    n: usize,
    k: usize,
    a: Strided<'_>,
    b: &[f32],
    c: &mut [f32],
    start: Start<'_>,
) {
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    // A matrix of ones is one value with strides 0.
    debug_assert!(
        (a.a.len() == m * k || (a.row_stride, a.col_stride) == (0, 0))
            && b.len() == k * n
            && c.len() == m * n
    );
    if start.kind == StartKind::Bias {
        debug_assert_eq!(start.bias.len(), n);
    }
    let mut k0 = 0;
    while k0 < k {
        let depth = KC.min(k - k0);
        let mut pass = Pass {
            rows: 0..m,
            n,
            k0,
            depth,
            a,
            b,
            // Later passes over k continue from what the first stored.
            start: if k0 == 0 { start } else { Start::Load },
            isa: PhantomData::<I>,
        };
        let lanes = I::Wide::LANES;
        let mut c0 = with_const!(I::TILE_VECTORS, NV in [2, 3, 4] => {
            pass.columns::<I::Wide, NV>(0, c)
        });
        let tail = (n - c0) % lanes;
        if tail > NARROW && lanes > 1 {
            // The last columns: whole vectors and one masked vector, in the
            // same tiles so that each value of `A` is broadcast once.
            match (n - c0) / lanes {
                0 => pass.masked_columns::<0>(c0, tail, c),
                1 => pass.masked_columns::<1>(c0, tail, c),
                2 => pass.masked_columns::<2>(c0, tail, c),
                _ => pass.masked_columns::<3>(c0, tail, c),
            }
            c0 = n;
        }
        if I::TILE_VECTORS > 2 {
            c0 = pass.columns::<I::Wide, 2>(c0, c);
        }
        c0 = pass.columns::<I::Wide, 1>(c0, c);
        let rest = n - c0;
        if rest > 0 && lanes > 1 {
            // A few columns: vectorise across rows instead.
            let grouped = m / lanes * lanes;
            pass.narrow(grouped, c0, c);
            pass.rows = grouped..m;
        }
        c0 = pass.columns::<I::Half, 1>(c0, c);
        c0 = pass.columns::<I::Lane, 4>(c0, c);
        c0 = pass.columns::<I::Lane, 2>(c0, c);
        pass.columns::<I::Lane, 1>(c0, c);
        k0 += depth;
    }
}

/// `C (1×n)` from one row of `A`: a batch-1 forward pass, a bias gradient.
///
/// A single row has no other rows to hide the latency of its chains of
/// multiply-adds behind, so its tiles take eight vectors of columns at once,
/// of the row vector's width (see [`Isa::Row`]), and the whole depth in one
/// pass (no row block reuses a panel of `B`).
#[inline(always)]
fn row<I: Isa>(n: usize, k: usize, a: Strided<'_>, b: &[f32], c: &mut [f32], start: Start<'_>) {
    let pass = Pass {
        rows: 0..1,
        n,
        k0: 0,
        depth: k,
        a,
        b,
        start,
        isa: PhantomData::<I>,
    };
    let mut c0 = pass.row_columns::<I::Row, 8>(0, c);
    c0 = pass.row_columns::<I::Row, 4>(c0, c);
    c0 = pass.row_columns::<I::Row, 2>(c0, c);
    c0 = pass.row_columns::<I::Row, 1>(c0, c);
    // Fewer columns than a row vector: one masked vector. (Without vectors
    // the row vector is one lane wide and no columns are left.)
    if c0 < n {
        pass.masked_tile::<1, 0>(0, c0, n - c0, c);
    }
}

/// Most remaining columns that go to the row-vectorised path; more go to a
/// masked column tile.
const NARROW: usize = 4;

/// The value each element of `C` starts from before its products: its
/// current value, `bias[j]` for column `j`, or +0. Starting the
/// accumulators from the bias or zero in registers gives the bits of
/// filling `C` first and loading it, without the stores and the reloads
/// (which partly overlap them and so wait for them to retire).
///
/// A struct rather than an enum with a payload: the kernels take it by
/// value through the dispatch trampolines, and an enum's `Load` and `Zero`
/// would pass the payload's registers uninitialised, which the optimised
/// code then compares (harmlessly, but Valgrind reports every such jump).
#[derive(Clone, Copy)]
struct Start<'b> {
    kind: StartKind,
    /// The bias, for [`StartKind::Bias`]; empty otherwise.
    bias: &'b [f32],
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum StartKind {
    Load,
    Bias,
    Zero,
}

#[allow(non_upper_case_globals)]
impl<'b> Start<'b> {
    /// From `C`'s current value.
    const Load: Start<'static> = Start {
        kind: StartKind::Load,
        bias: &[],
    };
    /// From +0.
    const Zero: Start<'static> = Start {
        kind: StartKind::Zero,
        bias: &[],
    };
    /// From `bias[j]` for column `j`.
    #[allow(non_snake_case)]
    const fn Bias(bias: &'b [f32]) -> Self {
        Start {
            kind: StartKind::Bias,
            bias,
        }
    }
}

/// One pass of `depth` values of `k` from `k0` over the given rows of `C`,
/// on the kernel path `I`.
struct Pass<'b, I> {
    rows: core::ops::Range<usize>,
    n: usize,
    k0: usize,
    depth: usize,
    a: Strided<'b>,
    b: &'b [f32],
    start: Start<'b>,
    isa: PhantomData<I>,
}

impl<I: Isa> Pass<'_, I> {
    /// The starting value of `V::LANES` columns of row `r` from `col`.
    #[inline(always)]
    fn start<V: Vector>(&self, c: &[f32], r: usize, col: usize) -> V {
        match self.start.kind {
            StartKind::Load => V::load(&c[r * self.n + col..]),
            StartKind::Bias => V::load(&self.start.bias[col..]),
            StartKind::Zero => V::splat(0.0),
        }
    }

    /// [`Pass::start`] for the first `len < I::Wide::LANES` columns.
    #[inline(always)]
    fn start_partial(&self, c: &[f32], r: usize, col: usize, len: usize) -> I::Wide {
        match self.start.kind {
            StartKind::Load => I::Wide::load_partial(&c[r * self.n + col..], len),
            StartKind::Bias => I::Wide::load_partial(&self.start.bias[col..], len),
            StartKind::Zero => I::Wide::splat(0.0),
        }
    }

    /// Column tiles of `NV` vectors of type `V` from column `c0` while
    /// they fit, each over every row; returns the first column not done.
    #[inline(always)]
    fn columns<V: Vector, const NV: usize>(&self, mut c0: usize, c: &mut [f32]) -> usize {
        let width = NV * V::LANES;
        while self.n - c0 >= width {
            let mut r0 = self.rows.start;
            while self.rows.end - r0 >= I::TILE_ROWS {
                with_const!(I::TILE_ROWS, R in [2, 3, 4, 5, 6, 7, 8] => {
                    self.tile::<V, R, NV>(r0, c0, c)
                });
                r0 += I::TILE_ROWS;
            }
            // The last rows in one tile, so that their chains of
            // multiply-adds run side by side rather than one after another.
            self.last_rows::<V, NV>(r0, c0, c);
            c0 += width;
        }
        c0
    }

    /// The rows from `r0` (fewer than `I::TILE_ROWS`) in one tile.
    #[inline(always)]
    fn last_rows<V: Vector, const NV: usize>(&self, r0: usize, c0: usize, c: &mut [f32]) {
        match self.rows.end - r0 {
            0 => {}
            1 => self.tile::<V, 1, NV>(r0, c0, c),
            2 => self.tile::<V, 2, NV>(r0, c0, c),
            3 => self.tile::<V, 3, NV>(r0, c0, c),
            4 if I::TILE_ROWS > 4 => self.tile::<V, 4, NV>(r0, c0, c),
            5 if I::TILE_ROWS > 5 => self.tile::<V, 5, NV>(r0, c0, c),
            6 if I::TILE_ROWS > 6 => self.tile::<V, 6, NV>(r0, c0, c),
            _ if I::TILE_ROWS > 7 => self.tile::<V, 7, NV>(r0, c0, c),
            _ => {}
        }
    }

    /// [`Pass::columns`] for a single row.
    #[inline(always)]
    fn row_columns<V: Vector, const NV: usize>(&self, mut c0: usize, c: &mut [f32]) -> usize {
        let width = NV * V::LANES;
        while self.n - c0 >= width {
            self.tile::<V, 1, NV>(0, c0, c);
            c0 += width;
        }
        c0
    }

    /// The last columns from `c0`, over every row: `NV` whole vectors then
    /// one masked vector of `tail < I::Wide::LANES` columns.
    #[inline(always)]
    fn masked_columns<const NV: usize>(&self, c0: usize, tail: usize, c: &mut [f32]) {
        let mut r0 = self.rows.start;
        if NV < I::NARROW_TILE_VECTORS {
            // Tiles one or two vectors wide: more rows at once fill the
            // registers (and a batch of 32 splits evenly).
            while self.rows.end - r0 >= 8 {
                self.masked_tile::<8, NV>(r0, c0, tail, c);
                r0 += 8;
            }
        }
        while self.rows.end - r0 >= I::TILE_ROWS {
            with_const!(I::TILE_ROWS, R in [2, 3, 4, 5, 6, 7, 8] => {
                self.masked_tile::<R, NV>(r0, c0, tail, c)
            });
            r0 += I::TILE_ROWS;
        }
        // The last rows in one tile (see `columns`).
        match self.rows.end - r0 {
            0 => {}
            1 => self.masked_tile::<1, NV>(r0, c0, tail, c),
            2 => self.masked_tile::<2, NV>(r0, c0, tail, c),
            3 => self.masked_tile::<3, NV>(r0, c0, tail, c),
            4 if I::TILE_ROWS > 4 => self.masked_tile::<4, NV>(r0, c0, tail, c),
            5 if I::TILE_ROWS > 5 => self.masked_tile::<5, NV>(r0, c0, tail, c),
            6 if I::TILE_ROWS > 6 => self.masked_tile::<6, NV>(r0, c0, tail, c),
            _ if I::TILE_ROWS > 7 => self.masked_tile::<7, NV>(r0, c0, tail, c),
            _ => {}
        }
    }

    /// `A[r0 + r][k0 + j]` for the tile's rows, as broadcast vectors.
    ///
    /// # Safety
    /// `r0 + R ≤ m` and `k0 + j < k`, so the offset is at most `m·k − 1`
    /// (see [`Strided`]) and in bounds.
    #[inline(always)]
    unsafe fn a_column<V: Vector, const R: usize>(&self, a: *const f32, j: usize) -> [V; R] {
        let (rs, cs) = (self.a.row_stride, self.a.col_stride);
        // Safety: guaranteed by the caller (see above).
        core::array::from_fn(|r| V::splat(unsafe { *a.add(r * rs + j * cs) }))
    }

    /// One tile of `R` rows by `NV` vectors of `C`, held in registers while
    /// the pass's `k` values run.
    #[inline(always)]
    fn tile<V: Vector, const R: usize, const NV: usize>(
        &self,
        r0: usize,
        c0: usize,
        c: &mut [f32],
    ) {
        let (n, width) = (self.n, NV * V::LANES);
        let mut acc = [[V::splat(0.0); NV]; R];
        assert!((r0 + R - 1) * n + c0 + width <= c.len());
        for (r, row) in acc.iter_mut().enumerate() {
            for (v, lane) in row.iter_mut().enumerate() {
                *lane = self.start::<V>(c, r0 + r, c0 + v * V::LANES);
            }
        }
        // The last element either pointer reaches, checked once.
        let a_last =
            (r0 + R - 1) * self.a.row_stride + (self.k0 + self.depth - 1) * self.a.col_stride;
        let b_last = (self.k0 + self.depth - 1) * n + c0 + width - 1;
        assert!(a_last < self.a.a.len() && b_last < self.b.len());
        let a = self.a.a[r0 * self.a.row_stride + self.k0 * self.a.col_stride..].as_ptr();
        let b = self.b[self.k0 * n + c0..].as_ptr();
        for j in 0..self.depth {
            // Safety: j < depth, so every offset is at most `a_last` or
            // `b_last` relative to the slices, both checked above.
            let (av, bv): ([V; R], [V; NV]) = unsafe {
                let b_row = b.add(j * n);
                (
                    self.a_column::<V, R>(a, j),
                    core::array::from_fn(|v| {
                        V::load(core::slice::from_raw_parts(
                            b_row.add(v * V::LANES),
                            V::LANES,
                        ))
                    }),
                )
            };
            for (row, a) in acc.iter_mut().zip(av.iter()) {
                for (lane, &b) in row.iter_mut().zip(bv.iter()) {
                    *lane = a.mul_add(b, *lane);
                }
            }
        }
        for (r, row) in acc.iter().enumerate() {
            let c_row = &mut c[(r0 + r) * n + c0..][..width];
            for (v, lane) in row.iter().enumerate() {
                lane.store(&mut c_row[v * V::LANES..]);
            }
        }
    }

    /// One tile of `R` rows by `NV` whole vectors and one masked vector of
    /// `tail` columns.
    #[inline(always)]
    fn masked_tile<const R: usize, const NV: usize>(
        &self,
        r0: usize,
        c0: usize,
        tail: usize,
        c: &mut [f32],
    ) {
        let lanes = I::Wide::LANES;
        let n = self.n;
        let mut acc = [[I::Wide::splat(0.0); NV]; R];
        let mut last = [I::Wide::splat(0.0); R];
        let width = NV * lanes + tail;
        assert!((r0 + R - 1) * n + c0 + width <= c.len());
        for r in 0..R {
            for (v, lane) in acc[r].iter_mut().enumerate() {
                *lane = self.start::<I::Wide>(c, r0 + r, c0 + v * lanes);
            }
            last[r] = self.start_partial(c, r0 + r, c0 + NV * lanes, tail);
        }
        let a_last =
            (r0 + R - 1) * self.a.row_stride + (self.k0 + self.depth - 1) * self.a.col_stride;
        let b_last = (self.k0 + self.depth - 1) * n + c0 + width - 1;
        assert!(a_last < self.a.a.len() && b_last < self.b.len());
        let a = self.a.a[r0 * self.a.row_stride + self.k0 * self.a.col_stride..].as_ptr();
        let b = self.b[self.k0 * n + c0..].as_ptr();
        for j in 0..self.depth {
            // Safety: as in `tile`; the masked load reads `tail` floats
            // ending at most at `b_last`.
            let (av, bv, b_tail): ([I::Wide; R], [I::Wide; NV], I::Wide) = unsafe {
                let b_row = b.add(j * n);
                (
                    self.a_column::<I::Wide, R>(a, j),
                    core::array::from_fn(|v| {
                        I::Wide::load(core::slice::from_raw_parts(b_row.add(v * lanes), lanes))
                    }),
                    I::Wide::load_partial(
                        core::slice::from_raw_parts(b_row.add(NV * lanes), tail),
                        tail,
                    ),
                )
            };
            for r in 0..R {
                for (lane, &b) in acc[r].iter_mut().zip(bv.iter()) {
                    *lane = av[r].mul_add(b, *lane);
                }
                last[r] = av[r].mul_add(b_tail, last[r]);
            }
        }
        for r in 0..R {
            let c_row = &mut c[(r0 + r) * n + c0..];
            for (v, lane) in acc[r].iter().enumerate() {
                lane.store(&mut c_row[v * lanes..]);
            }
            last[r].store_partial(&mut c_row[NV * lanes..], tail);
        }
    }

    /// Columns `c0..n` (fewer than a vector) of rows `0..grouped` (a
    /// multiple of `Wide::LANES`), with vectors over rows: each element's
    /// chain of multiply-adds is as long as `k`, so up to four groups of rows
    /// run together (as many as [`Isa::NARROW_ACCUMULATORS`] allows) to keep
    /// that many more chains in flight.
    #[inline(always)]
    fn narrow(&self, grouped: usize, c0: usize, c: &mut [f32]) {
        let lanes = I::Wide::LANES;
        let mut r0 = 0;
        // As many groups as the path's accumulators allow for these
        // columns (at most four a tile).
        let most = I::NARROW_ACCUMULATORS / (self.n - c0).min(4);
        while r0 < grouped {
            r0 = match ((grouped - r0) / lanes).min(most) {
                0 | 1 => self.narrow_columns::<1>(r0, c0, c),
                2 | 3 => self.narrow_columns::<2>(r0, c0, c),
                _ => self.narrow_columns::<4>(r0, c0, c),
            };
        }
    }

    /// [`Pass::narrow`] for `G` groups of rows from `r0`; returns the next
    /// row.
    #[inline(always)]
    fn narrow_columns<const G: usize>(&self, r0: usize, mut c0: usize, c: &mut [f32]) -> usize {
        while c0 < self.n {
            c0 = match self.n - c0 {
                1 => self.narrow_tile::<1, G>(r0, c0, c),
                2 => self.narrow_tile::<2, G>(r0, c0, c),
                3 => self.narrow_tile::<3, G>(r0, c0, c),
                _ => self.narrow_tile::<4, G>(r0, c0, c),
            };
        }
        r0 + G * I::Wide::LANES
    }

    /// `NJ` columns from `c0` of `G` groups of `Wide::LANES` rows from `r0`.
    /// A transposed `A` is read in place (its columns are contiguous); a
    /// row-major one is copied eight values of `k` at a time into panels
    /// with the rows side by side, so that each `k` is one vector load.
    #[inline(always)]
    fn narrow_tile<const NJ: usize, const G: usize>(
        &self,
        r0: usize,
        c0: usize,
        c: &mut [f32],
    ) -> usize {
        const STEP: usize = 8;
        // The widest vector any path has; the first `lanes` are used.
        const MAX_LANES: usize = 16;
        let lanes = I::Wide::LANES;
        let n = self.n;
        let mut acc = [[I::Wide::splat(0.0); NJ]; G];
        let mut buffer = [0.0f32; MAX_LANES];
        for (g, acc_g) in acc.iter_mut().enumerate() {
            for (j, acc_j) in acc_g.iter_mut().enumerate() {
                *acc_j = match self.start.kind {
                    StartKind::Load => {
                        for (r, lane) in buffer[..lanes].iter_mut().enumerate() {
                            *lane = c[(r0 + g * lanes + r) * n + c0 + j];
                        }
                        I::Wide::load(&buffer)
                    }
                    StartKind::Bias => I::Wide::splat(self.start.bias[c0 + j]),
                    StartKind::Zero => I::Wide::splat(0.0),
                };
            }
        }
        let end = self.k0 + self.depth;
        // The last element of `B` the tile reads, checked once.
        assert!((end - 1) * n + c0 + NJ <= self.b.len());
        let b = self.b.as_ptr();
        // `NJ` values of row `kk` of `B`, broadcast.
        let b_row = |kk: usize| -> [I::Wide; NJ] {
            // Safety: kk < end and c0 + j < c0 + NJ, so the offset is at
            // most the one checked above.
            core::array::from_fn(|j| I::Wide::splat(unsafe { *b.add(kk * n + c0 + j) }))
        };
        if self.a.row_stride == 1 {
            // Aᵀ stored: the tile's rows of column kk of A are contiguous.
            let cs = self.a.col_stride;
            assert!((end - 1) * cs + r0 + G * lanes <= self.a.a.len());
            let a = self.a.a.as_ptr();
            for kk in self.k0..end {
                // Safety: kk < end and the rows end at r0 + G·lanes, so
                // every vector lies within the bound checked above.
                let av: [I::Wide; G] = core::array::from_fn(|g| unsafe {
                    I::Wide::load(core::slice::from_raw_parts(
                        a.add(kk * cs + r0 + g * lanes),
                        lanes,
                    ))
                });
                let bv = b_row(kk);
                for (acc_g, a) in acc.iter_mut().zip(av.iter()) {
                    for (acc_j, &b) in acc_g.iter_mut().zip(bv.iter()) {
                        *acc_j = a.mul_add(b, *acc_j);
                    }
                }
            }
        } else {
            // Row-major A: eight values of k at a time copied into panels
            // with the rows side by side.
            let mut panels = [[0.0f32; MAX_LANES * STEP]; G];
            let mut k0 = self.k0;
            while k0 < end {
                let step = STEP.min(end - k0);
                for (g, panel) in panels.iter_mut().enumerate() {
                    self.a.panel::<I>(r0 + g * lanes, lanes, k0, step, panel);
                }
                for kk in 0..step {
                    let av: [I::Wide; G] =
                        core::array::from_fn(|g| I::Wide::load(&panels[g][kk * lanes..]));
                    let bv = b_row(k0 + kk);
                    for (acc_g, a) in acc.iter_mut().zip(av.iter()) {
                        for (acc_j, &b) in acc_g.iter_mut().zip(bv.iter()) {
                            *acc_j = a.mul_add(b, *acc_j);
                        }
                    }
                }
                k0 += step;
            }
        }
        for (g, acc_g) in acc.iter().enumerate() {
            for (j, acc_j) in acc_g.iter().enumerate() {
                acc_j.store(&mut buffer);
                for (r, &lane) in buffer[..lanes].iter().enumerate() {
                    c[(r0 + g * lanes + r) * n + c0 + j] = lane;
                }
            }
        }
        c0 + NJ
    }
}

#[cfg(test)]
mod tests {
    use super::super::simd::fmaf;
    use super::super::KernelPath;
    use super::*;
    use crate::Rng;

    /// The definition, in the documented order: start from C, add k fused
    /// terms in ascending order.
    fn naive(
        m: usize,
        n: usize,
        k: usize,
        a: impl Fn(usize, usize) -> f32,
        b: &[f32],
        c: &mut [f32],
    ) {
        for r in 0..m {
            for j in 0..n {
                let mut acc = c[r * n + j];
                for kk in 0..k {
                    acc = libm::fmaf(a(r, kk), b[kk * n + j], acc);
                }
                c[r * n + j] = acc;
            }
        }
    }

    fn random(rng: &mut Rng, len: usize) -> std::vec::Vec<f32> {
        (0..len).map(|_| rng.uniform_in(-1.0, 1.0)).collect()
    }

    /// The kernel paths this build runs on this CPU (each is tested
    /// directly, whatever `force_kernel_path` is set to meanwhile).
    fn paths() -> std::vec::Vec<KernelPath> {
        KernelPath::ALL
            .into_iter()
            .filter(|p| p.is_available() && *p != KernelPath::ArmVfp)
            .collect()
    }

    /// `C += A·B` (row-major `A`) on one path, from the given start.
    fn nn_on(
        path: KernelPath,
        (m, n, k): (usize, usize, usize),
        a: &[f32],
        b: &[f32],
        c: &mut [f32],
        start: Start<'_>,
    ) {
        let a = Strided {
            a,
            row_stride: k,
            col_stride: 1,
        };
        run_on(path, m, n, k, a, b, c, start);
    }

    /// `C += Aᵀ·B` (`A` stored `k×m`) on one path.
    fn tn_on(
        path: KernelPath,
        (m, n, k): (usize, usize, usize),
        a: &[f32],
        b: &[f32],
        c: &mut [f32],
    ) {
        let a = Strided {
            a,
            row_stride: 1,
            col_stride: m,
        };
        run_on(path, m, n, k, a, b, c, Start::Load);
    }

    fn same_bits(x: &[f32], y: &[f32]) -> bool {
        x.len() == y.len() && x.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits())
    }

    /// Bit-exact against the definition for every tile path: widths that
    /// exercise each tail, single rows and row blocks.
    #[test]
    fn gemm_matches_definition_bit_for_bit() {
        let mut rng = Rng::new(1);
        for &(m, n, k) in &[
            (1, 1, 1),
            (1, 2, 64),
            (1, 64, 64),
            (1, 200, 7),
            (3, 5, 4),
            (4, 64, 64),
            (5, 131, 9),
            (32, 24, 12),
            (9, 300, 3),
            (6, 27, 33),
            (5, 70, 300),
            (1, 40, 260),
            (32, 2, 64),
            (37, 7, 150),
            (64, 3, 32),
            (17, 21, 5),
            (32, 12, 4),
            (32, 24, 12),
            (3, 13, 7),
            (20, 5, 9),
            (20, 4, 9),
            (9, 40, 6),
            (9, 61, 6),
            (13, 64, 70),
            (100, 64, 3),
            (64, 2, 32),
            (80, 3, 17),
            (48, 1, 40),
            (7, 37, 129),
            (1, 57, 20),
            (5, 9, 140),
            (2, 13, 5),
            (8, 12, 4),
            (10, 24, 7),
            (11, 12, 6),
            (14, 28, 3),
            (15, 40, 5),
            (4, 12, 32),
            (12, 24, 32),
            (16, 2, 24),
            (1, 13, 9),
            (1, 255, 4),
        ] {
            // Under Miri, the shapes small enough to interpret in minutes:
            // every tile path (single row, row blocks and their tails,
            // narrow and wide outputs, transposed panels) and a depth
            // beyond two passes over k.
            if cfg!(miri) && m * n * k > 6_500 && (m, n, k) != (1, 40, 260) {
                continue;
            }
            let a = random(&mut rng, m * k);
            let b = random(&mut rng, k * n);
            let c0 = random(&mut rng, m * n);
            let mut want = c0.clone();
            naive(m, n, k, |r, kk| a[r * k + kk], &b, &mut want);
            let mut got = c0.clone();
            gemm_nn(m, n, k, &a, &b, &mut got);
            assert!(same_bits(&want, &got), "gemm_nn {m}x{n}x{k}");

            let mut at = std::vec![0.0; m * k];
            transpose(m, k, &a, &mut at);
            let mut got = c0.clone();
            gemm_tn(m, n, k, &at, &b, &mut got);
            assert!(same_bits(&want, &got), "gemm_tn {m}x{n}x{k}");

            for path in paths() {
                let mut got = c0.clone();
                nn_on(path, (m, n, k), &a, &b, &mut got, Start::Load);
                assert!(same_bits(&want, &got), "{} nn {m}x{n}x{k}", path.name());
                let mut got = c0.clone();
                tn_on(path, (m, n, k), &at, &b, &mut got);
                assert!(same_bits(&want, &got), "{} tn {m}x{n}x{k}", path.name());
            }
        }
        assert_eq!(fmaf(2.0, 3.0, 1.0), 7.0);
    }

    /// `column_sums` adds the rows in ascending order with plain additions.
    #[test]
    fn column_sums_are_ascending_additions() {
        let mut rng = Rng::new(5);
        for &(n, k) in &[
            (1, 1),
            (2, 32),
            (12, 32),
            (24, 32),
            (64, 32),
            (200, 7),
            (5, 0),
        ] {
            let b = random(&mut rng, k * n);
            let c0 = random(&mut rng, n);
            let mut want = c0.clone();
            for row in b.chunks_exact(n) {
                want.iter_mut().zip(row).for_each(|(c, &v)| *c += v);
            }
            let mut got = c0.clone();
            column_sums(n, k, &b, &mut got);
            assert!(same_bits(&want, &got), "column_sums {n}x{k}");
            for path in paths() {
                let mut got = c0.clone();
                let ones = Strided {
                    a: &[1.0],
                    row_stride: 0,
                    col_stride: 0,
                };
                run_on(path, 1, n, k, ones, &b, &mut got, Start::Load);
                assert!(
                    same_bits(&want, &got),
                    "{} column_sums {n}x{k}",
                    path.name()
                );
            }
        }
    }

    /// `gemm_nn_set` is zeroing `C`, then `gemm_nn`.
    #[test]
    fn gemm_set_is_zero_then_gemm() {
        let mut rng = Rng::new(4);
        for &(m, n, k) in &[
            (1, 64, 4),
            (32, 2, 24),
            (32, 12, 24),
            (32, 24, 2),
            (3, 17, 9),
            (37, 7, 150),
            (2, 5, 0),
        ] {
            if cfg!(miri) && m * n * k > 6_500 {
                continue;
            }
            let a = random(&mut rng, m * k);
            let b = random(&mut rng, k * n);
            let mut want = std::vec![0.0; m * n];
            gemm_nn(m, n, k, &a, &b, &mut want);
            let mut got = std::vec![f32::NAN; m * n];
            gemm_nn_set(m, n, k, &a, &b, &mut got);
            assert!(same_bits(&want, &got), "gemm_nn_set {m}x{n}x{k}");
            for path in paths().into_iter().filter(|_| k > 0) {
                let mut got = std::vec![f32::NAN; m * n];
                nn_on(path, (m, n, k), &a, &b, &mut got, Start::Zero);
                assert!(same_bits(&want, &got), "{} set {m}x{n}x{k}", path.name());
            }
        }
    }

    /// `gemm_nn_bias` is filling each row with the bias, then `gemm_nn`.
    #[test]
    fn gemm_with_bias_is_fill_then_gemm() {
        let mut rng = Rng::new(3);
        for &(m, n, k) in &[
            (1, 64, 4),
            (1, 2, 64),
            (3, 17, 9),
            (32, 32, 32),
            (2, 5, 0),
            (32, 12, 4),
            (32, 24, 12),
            (32, 2, 24),
            (5, 70, 300),
            (37, 7, 150),
        ] {
            if cfg!(miri) && m * n * k > 6_500 && (m, n, k) != (32, 32, 32) {
                continue;
            }
            let a = random(&mut rng, m * k);
            let b = random(&mut rng, k * n);
            let bias = random(&mut rng, n);
            let mut want: std::vec::Vec<f32> = bias.iter().copied().cycle().take(m * n).collect();
            gemm_nn(m, n, k, &a, &b, &mut want);
            let mut got = std::vec![f32::NAN; m * n];
            gemm_nn_bias(m, n, k, &a, &b, &bias, &mut got);
            assert!(same_bits(&want, &got), "gemm_nn_bias {m}x{n}x{k}");
            for path in paths().into_iter().filter(|_| k > 0) {
                let mut got = std::vec![f32::NAN; m * n];
                nn_on(path, (m, n, k), &a, &b, &mut got, Start::Bias(&bias));
                assert!(same_bits(&want, &got), "{} bias {m}x{n}x{k}", path.name());
            }
        }
    }

    #[test]
    fn transpose_round_trip() {
        for (rows, cols) in [(3, 4), (9, 17), (16, 8), (1, 5), (64, 64), (24, 40), (8, 8)] {
            let src: std::vec::Vec<f32> = (0..rows * cols).map(|i| i as f32).collect();
            let mut t = std::vec![0.0; rows * cols];
            transpose(rows, cols, &src, &mut t);
            for r in 0..rows {
                for c in 0..cols {
                    assert_eq!(t[c * rows + r], src[r * cols + c]);
                }
            }
            let mut back = std::vec![0.0; rows * cols];
            transpose(cols, rows, &t, &mut back);
            assert_eq!(back, src);
        }
    }
}
