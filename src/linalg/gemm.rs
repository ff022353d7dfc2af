//! `C += A·B` and `C += Aᵀ·B` for small row-major matrices.
//!
//! Each element of `C` starts from its current value and receives the
//! products `A[r][k]·B[k][j]` for `k = 0, 1, …` in ascending order, one
//! rounding per multiply and per add. Blocking into register tiles only
//! changes which elements are computed together, so tile sizes may differ
//! between targets without changing a bit of the result.

/// Rows of `C` computed together by one tile when `m > 1`.
const ROWS: usize = 4;

/// Widths (in `f32`) of column tiles, widest first. The widest tile of four
/// rows should fit the register file: 4 × 64 floats is 16 AVX-512 registers.
#[cfg(target_feature = "avx512f")]
const WIDE: usize = 64;
#[cfg(all(target_feature = "avx", not(target_feature = "avx512f")))]
const WIDE: usize = 32;
#[cfg(not(any(target_feature = "avx", target_feature = "avx512f")))]
const WIDE: usize = 16;

/// `C (m×n) += A (m×k) · B (k×n)`, all row-major and dense.
///
/// # Panics
/// If a slice is shorter than its dimensions require; callers validate
/// shapes first.
pub fn gemm_nn(m: usize, n: usize, k: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    let (a, b, c) = (&a[..m * k], &b[..k * n], &mut c[..m * n]);
    gemm(m, n, k, b, c, |r0, kk, out: &mut [f32]| {
        for (r, o) in out.iter_mut().enumerate() {
            *o = a[(r0 + r) * k + kk];
        }
    });
}

/// `C (m×n) += Aᵀ · B` where `A` is stored row-major as `k×m` and `B` as
/// `k×n`. This is the weight gradient `Xᵀ·Δ` of a dense layer, summed over
/// the batch in ascending sample order.
///
/// # Panics
/// If a slice is shorter than its dimensions require.
pub fn gemm_tn(m: usize, n: usize, k: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    let (a, b, c) = (&a[..k * m], &b[..k * n], &mut c[..m * n]);
    gemm(m, n, k, b, c, |r0, kk, out: &mut [f32]| {
        let len = out.len();
        out.copy_from_slice(&a[kk * m + r0..][..len]);
    });
}

/// Writes the transpose of the `rows×cols` matrix `src` into `dst`
/// (`cols×rows`).
///
/// # Panics
/// If a slice is shorter than `rows·cols`.
pub fn transpose(rows: usize, cols: usize, src: &[f32], dst: &mut [f32]) {
    let (src, dst) = (&src[..rows * cols], &mut dst[..rows * cols]);
    for (r, row) in src.chunks_exact(cols).enumerate() {
        for (c, &v) in row.iter().enumerate() {
            dst[c * rows + r] = v;
        }
    }
}

/// The blocking shared by both layouts. `load_a(r0, kk, out)` writes
/// `A[r0 + r][kk]` into `out[r]` for `r < out.len()`.
#[inline(always)]
fn gemm<F: Fn(usize, usize, &mut [f32]) + Copy>(
    m: usize,
    n: usize,
    k: usize,
    b: &[f32],
    c: &mut [f32],
    load_a: F,
) {
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    let mut r0 = 0;
    while m - r0 >= ROWS {
        row_block::<ROWS, F>(r0, n, k, b, c, load_a);
        r0 += ROWS;
    }
    while r0 < m {
        // A single row has no other rows to hide the add latency behind, so
        // it takes the widest tiles.
        row_block::<1, F>(r0, n, k, b, c, load_a);
        r0 += 1;
    }
}

#[inline(always)]
fn row_block<const R: usize, F: Fn(usize, usize, &mut [f32]) + Copy>(
    r0: usize,
    n: usize,
    k: usize,
    b: &[f32],
    c: &mut [f32],
    load_a: F,
) {
    let mut c0 = 0;
    if R == 1 {
        while n - c0 >= 2 * WIDE {
            tile::<R, { 2 * WIDE }, F>(r0, c0, n, k, b, c, load_a);
            c0 += 2 * WIDE;
        }
    }
    while n - c0 >= WIDE {
        tile::<R, WIDE, F>(r0, c0, n, k, b, c, load_a);
        c0 += WIDE;
    }
    if n - c0 >= 32 && WIDE > 32 {
        tile::<R, 32, F>(r0, c0, n, k, b, c, load_a);
        c0 += 32;
    }
    if n - c0 >= 16 && WIDE > 16 {
        tile::<R, 16, F>(r0, c0, n, k, b, c, load_a);
        c0 += 16;
    }
    if n - c0 >= 8 {
        tile::<R, 8, F>(r0, c0, n, k, b, c, load_a);
        c0 += 8;
    }
    if n - c0 >= 4 {
        tile::<R, 4, F>(r0, c0, n, k, b, c, load_a);
        c0 += 4;
    }
    if n - c0 >= 2 {
        tile::<R, 2, F>(r0, c0, n, k, b, c, load_a);
        c0 += 2;
    }
    if n - c0 == 1 {
        tile::<R, 1, F>(r0, c0, n, k, b, c, load_a);
    }
}

/// One `R×W` tile of `C` held in registers while `k` runs.
#[inline(always)]
fn tile<const R: usize, const W: usize, F: Fn(usize, usize, &mut [f32])>(
    r0: usize,
    c0: usize,
    n: usize,
    k: usize,
    b: &[f32],
    c: &mut [f32],
    load_a: F,
) {
    let mut acc = [[0.0f32; W]; R];
    for (r, row) in acc.iter_mut().enumerate() {
        row.copy_from_slice(&c[(r0 + r) * n + c0..][..W]);
    }
    let mut a_col = [0.0f32; R];
    for (kk, b_row) in b.chunks_exact(n).take(k).enumerate() {
        load_a(r0, kk, &mut a_col);
        let b_tile: &[f32; W] = match b_row[c0..].first_chunk::<W>() {
            Some(t) => t,
            None => return,
        };
        for (row, &a) in acc.iter_mut().zip(a_col.iter()) {
            for (acc_j, &b_j) in row.iter_mut().zip(b_tile.iter()) {
                *acc_j += a * b_j;
            }
        }
    }
    for (r, row) in acc.iter().enumerate() {
        c[(r0 + r) * n + c0..][..W].copy_from_slice(row);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rng;

    /// The definition, in the documented order: start from C, add k terms
    /// in ascending order.
    fn naive(m: usize, n: usize, k: usize, a: impl Fn(usize, usize) -> f32, b: &[f32], c: &mut [f32]) {
        for r in 0..m {
            for j in 0..n {
                let mut acc = c[r * n + j];
                for kk in 0..k {
                    acc += a(r, kk) * b[kk * n + j];
                }
                c[r * n + j] = acc;
            }
        }
    }

    fn random(rng: &mut Rng, len: usize) -> std::vec::Vec<f32> {
        (0..len).map(|_| rng.uniform_in(-1.0, 1.0)).collect()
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
        ] {
            let a = random(&mut rng, m * k);
            let b = random(&mut rng, k * n);
            let c0 = random(&mut rng, m * n);
            let mut want = c0.clone();
            naive(m, n, k, |r, kk| a[r * k + kk], &b, &mut want);
            let mut got = c0.clone();
            gemm_nn(m, n, k, &a, &b, &mut got);
            assert!(
                want.iter().zip(&got).all(|(x, y)| x.to_bits() == y.to_bits()),
                "gemm_nn {m}x{n}x{k}"
            );

            let mut at = std::vec![0.0; m * k];
            transpose(m, k, &a, &mut at);
            let mut got = c0.clone();
            gemm_tn(m, n, k, &at, &b, &mut got);
            assert!(
                want.iter().zip(&got).all(|(x, y)| x.to_bits() == y.to_bits()),
                "gemm_tn {m}x{n}x{k}"
            );
        }
    }

    #[test]
    fn transpose_round_trip() {
        let src: std::vec::Vec<f32> = (0..12).map(|i| i as f32).collect();
        let mut t = [0.0; 12];
        transpose(3, 4, &src, &mut t);
        assert_eq!(t[1], 4.0); // element (0, 1) of the 4×3 result is src (1, 0)
        let mut back = [0.0; 12];
        transpose(4, 3, &t, &mut back);
        assert_eq!(&back[..], &src[..]);
    }
}
