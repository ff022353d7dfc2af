//! Tile coding (Sutton & Barto 2018, §9.5.4).

use super::{StateBox, MAX_FEATURES};
use crate::error::check_len;
use crate::Error;

/// Most tilings of a [`TileCoder`].
pub const MAX_TILINGS: usize = 64;

/// `k` tilings of the normalised box, each a grid of `T` tiles per
/// dimension, offset from one another asymmetrically; an observation
/// activates exactly one tile in each tiling, so its feature vector is `k`
/// indices (binary features), and a linear update touches `k` weights.
///
/// Offsets follow Sutton & Barto's recommendation and Sutton's `tiles3`
/// reference code: tiling `t` is displaced by `t·(1, 3, 5, …)/k` of a tile
/// width (modulo one tile), so that in every dimension the `k` tilings'
/// boundaries fall `1/k` of a tile apart, and tilings are not all displaced
/// along the diagonal (which uniform offsets do, giving diagonal artefacts).
/// For that, `k` should be a power of two and at least `4d` (Sutton &
/// Barto); other values are accepted. A displaced grid needs `T + 1` tiles
/// per dimension to cover the box, so a tiling has `(T + 1)ᵈ` tiles.
///
/// Without hashing, tiling `t` owns indices `t·(T+1)ᵈ` to `(t+1)·(T+1)ᵈ − 1`
/// (the last dimension varies fastest within it), so the `k` active
/// indices are distinct. With [`TileCoder::hashed`], the tile's tiling and
/// coordinates are hashed (MurmurHash3's 32-bit mixing, Appleby 2011) into
/// a table of a fixed size, which bounds the memory when `k·(T+1)ᵈ` is
/// large; distinct tiles may then share an index.
///
/// ```
/// use rlcore::features::{StateBox, TileCoder};
/// // Sutton & Barto's Mountain Car coder: 8 tilings of 8 × 8 tiles.
/// let tiles = TileCoder::new(StateBox::MOUNTAIN_CAR, 8, 8).unwrap();
/// assert_eq!(tiles.feature_count(), 8 * 9 * 9);
/// let mut active = [0u32; 8];
/// tiles.active(&[-0.5, 0.0], &mut active).unwrap();
/// for (t, &i) in active.iter().enumerate() {
///     assert_eq!(i as usize / 81, t); // one tile in each tiling's block
/// }
/// let hashed = TileCoder::hashed(StateBox::CARTPOLE, 8, 8, 4096).unwrap();
/// hashed.active(&[0.0, 0.1, -0.02, 0.3], &mut active).unwrap();
/// assert!(active.iter().all(|&i| i < 4096));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TileCoder {
    bounds: StateBox,
    tilings: usize,
    tiles_per_dim: usize,
    /// Hash table size, or 0 for direct indexing.
    table: usize,
    count: usize,
}

impl TileCoder {
    /// `tilings` tilings of `tiles_per_dim` tiles per dimension over
    /// `bounds`, indexed directly. Fails unless `1 ≤ tilings ≤
    /// MAX_TILINGS`, `tiles_per_dim ≥ 1`, `tilings · tiles_per_dim < 2²⁴`
    /// (quantisation is exact in `f32` below that) and `tilings ·
    /// (tiles_per_dim + 1)ᵈ ≤ MAX_FEATURES` (else hash).
    pub const fn new(
        bounds: StateBox,
        tilings: usize,
        tiles_per_dim: usize,
    ) -> Result<Self, Error> {
        match Self::check(tilings, tiles_per_dim) {
            Ok(()) => {}
            Err(e) => return Err(e),
        }
        let mut count = tilings;
        let mut j = 0;
        while j < bounds.dims() {
            count = count.saturating_mul(tiles_per_dim + 1);
            j += 1;
        }
        if count > MAX_FEATURES {
            return Err(Error::InvalidConfig {
                field: "tiles_per_dim",
                reason: "tilings·(tiles_per_dim+1)^dims exceeds MAX_FEATURES: use hashing",
            });
        }
        Ok(Self {
            bounds,
            tilings,
            tiles_per_dim,
            table: 0,
            count,
        })
    }

    /// As [`TileCoder::new`], with tiles hashed into `table` indices
    /// (`1 ≤ table ≤ MAX_FEATURES`).
    pub const fn hashed(
        bounds: StateBox,
        tilings: usize,
        tiles_per_dim: usize,
        table: usize,
    ) -> Result<Self, Error> {
        match Self::check(tilings, tiles_per_dim) {
            Ok(()) => {}
            Err(e) => return Err(e),
        }
        if table == 0 || table > MAX_FEATURES {
            return Err(Error::InvalidConfig {
                field: "table",
                reason: "must be in 1..=MAX_FEATURES",
            });
        }
        Ok(Self {
            bounds,
            tilings,
            tiles_per_dim,
            table,
            count: table,
        })
    }

    const fn check(tilings: usize, tiles_per_dim: usize) -> Result<(), Error> {
        if tilings == 0 || tilings > MAX_TILINGS {
            return Err(Error::InvalidConfig {
                field: "tilings",
                reason: "must be in 1..=MAX_TILINGS",
            });
        }
        if tiles_per_dim == 0 || tiles_per_dim.saturating_mul(tilings) >= 1 << 24 {
            return Err(Error::InvalidConfig {
                field: "tiles_per_dim",
                reason: "must be at least 1, with tilings·tiles_per_dim < 2^24",
            });
        }
        Ok(())
    }

    /// The box observations are normalised from.
    pub const fn bounds(&self) -> &StateBox {
        &self.bounds
    }

    /// Number of tilings k (active features per observation).
    pub const fn tilings(&self) -> usize {
        self.tilings
    }

    /// Tiles per dimension T across the box (each tiling has `T + 1`).
    pub const fn tiles_per_dim(&self) -> usize {
        self.tiles_per_dim
    }

    /// The hash table size, if hashed.
    pub const fn table(&self) -> Option<usize> {
        if self.table == 0 {
            None
        } else {
            Some(self.table)
        }
    }

    /// Number of features (the range of the indices).
    pub const fn feature_count(&self) -> usize {
        self.count
    }

    /// Writes the `k` active feature indices of `obs`, tiling by tiling,
    /// into `out`; `obs` must have `dims` finite values and `out`
    /// [`TileCoder::tilings`] elements.
    pub fn active(&self, obs: &[f32], out: &mut [u32]) -> Result<(), Error> {
        self.bounds.check_obs("observation", obs)?;
        check_len("active tiles", self.tilings, out.len())?;
        self.write(obs, out);
        Ok(())
    }

    /// [`TileCoder::active`] without the checks (callers have made them).
    pub(crate) fn write(&self, obs: &[f32], out: &mut [u32]) {
        let k = self.tilings as u32;
        let dims = obs.len();
        // Position in units of 1/k of a tile, as `tiles3` quantises: an
        // integer in [0, T·k], exact because T·k < 2²⁴.
        let mut quantised = [0u32; super::MAX_DIMS];
        let resolution = (self.tiles_per_dim * self.tilings) as f32;
        for (dim, q) in quantised[..dims].iter_mut().enumerate() {
            *q = (self.bounds.unit(dim, obs[dim]) * resolution) as u32;
        }
        let side = self.tiles_per_dim as u32 + 1;
        let tiles_per_tiling = self.count / self.tilings.max(1);
        for (t, slot) in out.iter_mut().enumerate() {
            let t = t as u32;
            let mut coords = [0u32; super::MAX_DIMS];
            for (dim, (c, &q)) in coords[..dims].iter_mut().zip(&quantised).enumerate() {
                let offset = (t * (2 * dim as u32 + 1)) % k;
                *c = (q + offset) / k;
            }
            *slot = if self.table == 0 {
                let mut index = 0u32;
                for &c in &coords[..dims] {
                    index = index * side + c;
                }
                t * tiles_per_tiling as u32 + index
            } else {
                murmur3_words(t, &coords[..dims]) % self.table as u32
            };
        }
    }
}

/// MurmurHash3 x86_32 (Appleby 2011) of the words `first, rest…`, seed 0:
/// a fixed, well-mixed hash that gives the same index on every target.
fn murmur3_words(first: u32, rest: &[u32]) -> u32 {
    const C1: u32 = 0xcc9e_2d51;
    const C2: u32 = 0x1b87_3593;
    let mut h = 0u32;
    let mut mix = |word: u32| {
        let k = word.wrapping_mul(C1).rotate_left(15).wrapping_mul(C2);
        h = (h ^ k)
            .rotate_left(13)
            .wrapping_mul(5)
            .wrapping_add(0xe654_6b64);
    };
    mix(first);
    for &w in rest {
        mix(w);
    }
    h ^= 4 * (1 + rest.len() as u32);
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rng;
    use std::collections::BTreeSet;
    use std::vec;
    use std::vec::Vec;

    fn random_obs(rng: &mut Rng, b: &StateBox) -> Vec<f32> {
        (0..b.dims())
            .map(|j| rng.uniform_in(b.low()[j], b.high()[j]))
            .collect()
    }

    fn shared(a: &[u32], b: &[u32]) -> usize {
        a.iter().zip(b).filter(|(x, y)| x == y).count()
    }

    /// Indices worked out by hand for k = 4 tilings of T = 2 tiles over the
    /// unit square. u = (0.3, 0.6) quantises to q = (⌊0.3·8⌋, ⌊0.6·8⌋) =
    /// (2, 4); tiling t adds offsets (t mod 4, 3t mod 4) = (0,0), (1,3),
    /// (2,2), (3,1); coordinates ⌊(q + offset)/4⌋ = (0,1), (0,1), (1,1),
    /// (1,1); index t·9 + 3·c₀ + c₁ = 1, 10, 22, 31.
    #[test]
    fn indices_by_hand() {
        let unit = StateBox::new(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
        let tiles = TileCoder::new(unit, 4, 2).unwrap();
        assert_eq!(tiles.feature_count(), 36);
        let mut out = [0u32; 4];
        tiles.active(&[0.3, 0.6], &mut out).unwrap();
        assert_eq!(out, [1, 10, 22, 31]);
        // The corner (1, 1): q = (8, 8), every coordinate ⌊(8 + o)/4⌋ = 2.
        tiles.active(&[1.0, 1.0], &mut out).unwrap();
        assert_eq!(out, [8, 17, 26, 35]);
    }

    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn every_point_activates_exactly_k_distinct_tiles() {
        let mut rng = Rng::new(1);
        for (bounds, k, t) in [
            (StateBox::MOUNTAIN_CAR, 8, 8),
            (StateBox::CARTPOLE, 16, 4),
            (StateBox::new(&[0.0], &[1.0]).unwrap(), 1, 1),
        ] {
            let tiles = TileCoder::new(bounds, k, t).unwrap();
            let per_tiling = tiles.feature_count() / k;
            let mut out = vec![0u32; k];
            for _ in 0..2000 {
                let mut obs = random_obs(&mut rng, &bounds);
                // Some points outside the box, which are clipped.
                if rng.bernoulli(0.2) {
                    obs[0] = bounds.high()[0] * 10.0;
                }
                tiles.active(&obs, &mut out).unwrap();
                for (tiling, &i) in out.iter().enumerate() {
                    assert_eq!(i as usize / per_tiling, tiling, "{obs:?}");
                }
                let distinct: BTreeSet<u32> = out.iter().copied().collect();
                assert_eq!(distinct.len(), k);
            }
        }
    }

    /// Moving by δ tiles along one dimension crosses either ⌊δk⌋ or ⌈δk⌉ of
    /// the k tilings' boundaries, because the asymmetric offsets put them
    /// 1/k apart: so nearby points share almost every tile and points more
    /// than a tile apart share none. (A coder that forgot the offsets, or
    /// whose offsets repeated modulo k, would share all or none.) The
    /// asymmetric pattern itself is pinned by `indices_by_hand`.
    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn nearby_points_share_tiles_distant_ones_do_not() {
        let k = 8;
        let t = 8;
        let tiles = TileCoder::new(StateBox::CARTPOLE, k, t).unwrap();
        let b = StateBox::CARTPOLE;
        let mut rng = Rng::new(2);
        let (mut a, mut c) = (vec![0u32; k], vec![0u32; k]);
        for _ in 0..2000 {
            let obs = random_obs(&mut rng, &b);
            let dim = rng.index(4);
            let delta_tiles = rng.uniform_in(0.0, 1.5);
            let width = (b.high()[dim] - b.low()[dim]) / t as f32;
            let mut moved = obs.clone();
            moved[dim] += delta_tiles * width;
            if moved[dim] >= b.high()[dim] {
                continue;
            }
            tiles.active(&obs, &mut a).unwrap();
            tiles.active(&moved, &mut c).unwrap();
            let s = shared(&a, &c);
            let crossings = delta_tiles * k as f32;
            if delta_tiles >= 1.0 + 1e-3 {
                assert_eq!(s, 0, "{delta_tiles} tiles apart share {s}");
            } else {
                // Rounding of the quantisation allows one crossing either way.
                let lo = (k as f32 - crossings.ceil() - 1.0).max(0.0) as usize;
                let hi = (k as f32 - crossings.floor() + 1.0).min(k as f32) as usize;
                assert!((lo..=hi).contains(&s), "δ {delta_tiles}: shared {s}");
            }
        }
        // A tiny step shares all but at most one tile.
        let obs = [0.1f32, 0.2, 0.01, -0.3];
        tiles.active(&obs, &mut a).unwrap();
        tiles.active(&[0.1, 0.2, 0.01, -0.299], &mut c).unwrap();
        assert!(shared(&a, &c) >= k - 1);
    }

    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn hashing_stays_in_range_and_spreads() {
        let table = 4096;
        let tiles = TileCoder::hashed(StateBox::MOUNTAIN_CAR, 8, 8, table).unwrap();
        assert_eq!(tiles.feature_count(), table);
        assert_eq!(tiles.table(), Some(table));
        let direct = TileCoder::new(StateBox::MOUNTAIN_CAR, 8, 8).unwrap();
        let (mut h, mut d) = ([0u32; 8], [0u32; 8]);
        let mut pairs = BTreeSet::new();
        // One point in each cell of the quantisation grid (T·k = 64 per
        // dimension), plus the far faces: every tile of every tiling.
        let b = StateBox::MOUNTAIN_CAR;
        let at = |j: usize, q: usize| {
            let u = if q == 64 {
                1.0
            } else {
                (q as f32 + 0.5) / 64.0
            };
            b.low()[j] + u * (b.high()[j] - b.low()[j])
        };
        for q0 in 0..=64 {
            for q1 in 0..=64 {
                let obs = [at(0, q0), at(1, q1)];
                tiles.active(&obs, &mut h).unwrap();
                direct.active(&obs, &mut d).unwrap();
                assert!(h.iter().all(|&i| (i as usize) < table));
                pairs.extend(d.iter().zip(&h).map(|(&x, &y)| (x, y)));
            }
        }
        // A tile hashes to one index whatever point activated it.
        let tiles_seen: BTreeSet<u32> = pairs.iter().map(|p| p.0).collect();
        assert_eq!(tiles_seen.len(), pairs.len());
        // 648 tiles into 4096 slots: a uniform hash leaves 4096·(1 −
        // e^(−648/4096)) ≈ 599 distinct slots (σ ≈ 6); a poor one far fewer.
        assert_eq!(tiles_seen.len(), 648);
        let slots: BTreeSet<u32> = pairs.iter().map(|p| p.1).collect();
        assert!((575..=625).contains(&slots.len()), "{} slots", slots.len());
        // A table of one slot is valid and maps everything to 0.
        let one = TileCoder::hashed(StateBox::MOUNTAIN_CAR, 8, 8, 1).unwrap();
        one.active(&[0.0, 0.0], &mut h).unwrap();
        assert_eq!(h, [0; 8]);
    }

    #[test]
    fn refuses_bad_inputs_and_sizes() {
        let tiles = TileCoder::new(StateBox::MOUNTAIN_CAR, 8, 8).unwrap();
        let mut out = [u32::MAX; 8];
        assert_eq!(
            tiles.active(&[f32::INFINITY, 0.0], &mut out),
            Err(Error::NonFinite("observation"))
        );
        assert!(matches!(
            tiles.active(&[0.0, 0.0, 0.0], &mut out),
            Err(Error::BufferSize { .. })
        ));
        assert!(matches!(
            tiles.active(&[0.0, 0.0], &mut out[..7]),
            Err(Error::BufferSize { .. })
        ));
        assert_eq!(out, [u32::MAX; 8], "refused calls wrote indices");

        let b = StateBox::MOUNTAIN_CAR;
        assert!(TileCoder::new(b, 0, 8).is_err());
        assert!(TileCoder::new(b, MAX_TILINGS + 1, 8).is_err());
        assert!(TileCoder::new(b, 8, 0).is_err());
        assert!(TileCoder::new(b, 64, 1 << 18).is_err());
        let eight = StateBox::new(&[0.0; 8], &[1.0; 8]).unwrap();
        assert!(TileCoder::new(eight, 8, 9).is_err()); // 8·10⁸ tiles
        assert!(TileCoder::hashed(eight, 8, 9, 1 << 16).is_ok());
        assert!(TileCoder::hashed(b, 8, 8, 0).is_err());
        assert!(TileCoder::hashed(b, 8, 8, MAX_FEATURES + 1).is_err());
    }
}
