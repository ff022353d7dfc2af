//! `rlc_features`: the feature constructor x(s) of a linear agent (SARSA),
//! radial basis functions or tile coding over a box of observations, and
//! its conversion to the core's [`Features`].

use super::rlc_status;
use crate::features::{Features, Rbf, StateBox, TileCoder, MAX_DIMS, MAX_RBF_PER_DIM, MAX_TILINGS};

/// Most observation dimensions of a feature constructor (the length of
/// `rlc_features.low` and `.high`).
pub const RLC_MAX_OBS_DIMS: usize = 8;
const _: () = assert!(RLC_MAX_OBS_DIMS == MAX_DIMS);

/// Most RBF centres per dimension.
pub const RLC_MAX_RBF_PER_DIM: u32 = 32;
/// Most tilings of a tile coder.
pub const RLC_MAX_TILINGS: u32 = 64;
const _: () = assert!(
    RLC_MAX_RBF_PER_DIM as usize == MAX_RBF_PER_DIM && RLC_MAX_TILINGS as usize == MAX_TILINGS
);

/// Features: Gaussian radial basis functions on a grid of centres (dense).
pub const RLC_FEATURES_RBF: u32 = 0;
/// Features: tile coding (sparse, one active tile per tiling).
pub const RLC_FEATURES_TILES: u32 = 1;

/// A feature constructor over the box `[low, high]` of observations, which
/// are normalised into the unit box and clipped to it. `kind` selects which
/// of the two groups of parameters is used; the other group is ignored.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_features {
    /// `RLC_FEATURES_RBF` or `RLC_FEATURES_TILES`.
    pub kind: u32,
    /// Observation dimensions d, 1 to `RLC_MAX_OBS_DIMS` (the observation
    /// length every call takes).
    pub dims: u32,
    /// Lower bounds, `low[0 .. dims]` (the rest is ignored); finite.
    pub low: [f32; RLC_MAX_OBS_DIMS],
    /// Upper bounds, each finite and above its lower bound.
    pub high: [f32; RLC_MAX_OBS_DIMS],
    /// RBF: centres per dimension n, 2 to `RLC_MAX_RBF_PER_DIM` (nᵈ
    /// features, at most 2²⁴).
    pub rbf_per_dim: u32,
    /// RBF: the Gaussians' variance σ² in units of the normalised box,
    /// finite and > 0; 0 selects the seed's 2/(n−1).
    pub rbf_variance: f32,
    /// Tiles: tilings k, 1 to `RLC_MAX_TILINGS`.
    pub tilings: u32,
    /// Tiles: tiles per dimension T ≥ 1 (each tiling has (T+1)ᵈ tiles;
    /// k·(T+1)ᵈ at most 2²⁴ unless hashed).
    pub tiles_per_dim: u32,
    /// Tiles: size of the hash table the tiles are hashed into, 1 to 2²⁴;
    /// 0 indexes them directly.
    pub tile_table: u32,
}

fn word(value: usize) -> u32 {
    u32::try_from(value).unwrap_or(u32::MAX)
}

impl rlc_features {
    /// The C form of (valid) core features.
    pub(crate) fn from_core(features: &Features) -> Self {
        let bounds = features.bounds();
        let mut c = Self {
            kind: RLC_FEATURES_RBF,
            dims: word(bounds.dims()),
            low: [0.0; RLC_MAX_OBS_DIMS],
            high: [0.0; RLC_MAX_OBS_DIMS],
            rbf_per_dim: 0,
            rbf_variance: 0.0,
            tilings: 0,
            tiles_per_dim: 0,
            tile_table: 0,
        };
        for (slot, &v) in c.low.iter_mut().zip(bounds.low()) {
            *slot = v;
        }
        for (slot, &v) in c.high.iter_mut().zip(bounds.high()) {
            *slot = v;
        }
        match features {
            Features::Rbf(r) => {
                c.rbf_per_dim = word(r.per_dim());
                let default = Rbf::new(*bounds, r.per_dim()).map(|d| d.variance());
                if default != Ok(r.variance()) {
                    c.rbf_variance = r.variance();
                }
            }
            Features::Tiles(t) => {
                c.kind = RLC_FEATURES_TILES;
                c.tilings = word(t.tilings());
                c.tiles_per_dim = word(t.tiles_per_dim());
                c.tile_table = word(t.table().unwrap_or(0));
            }
        }
        c
    }

    /// The core features, validated: an unknown kind gives
    /// `RLC_ERR_UNKNOWN_CODE`, every value out of its domain (dims, bounds,
    /// centres, variance, tilings, tiles, table) `RLC_ERR_INVALID_CONFIG`.
    pub(crate) fn to_core(self) -> Result<Features, rlc_status> {
        if self.kind != RLC_FEATURES_RBF && self.kind != RLC_FEATURES_TILES {
            return Err(rlc_status::RLC_ERR_UNKNOWN_CODE);
        }
        let dims = self.dims as usize;
        let (low, high) = match (self.low.get(..dims), self.high.get(..dims)) {
            (Some(low), Some(high)) => (low, high),
            _ => return Err(rlc_status::RLC_ERR_INVALID_CONFIG),
        };
        let bounds = StateBox::new(low, high)?;
        Ok(if self.kind == RLC_FEATURES_RBF {
            let rbf = Rbf::new(bounds, self.rbf_per_dim as usize)?;
            if self.rbf_variance == 0.0 {
                Features::Rbf(rbf)
            } else {
                Features::Rbf(rbf.with_variance(self.rbf_variance)?)
            }
        } else {
            let (tilings, tiles) = (self.tilings as usize, self.tiles_per_dim as usize);
            Features::Tiles(match self.tile_table {
                0 => TileCoder::new(bounds, tilings, tiles)?,
                table => TileCoder::hashed(bounds, tilings, tiles, table as usize)?,
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::sarsa::SarsaConfig;

    /// C form and back gives the same features, for the presets and for an
    /// explicit RBF variance and a hashed tile coder; the default variance
    /// is written as 0.
    #[test]
    fn features_round_trip() {
        let narrow = Rbf::new(StateBox::MOUNTAIN_CAR, 10)
            .unwrap()
            .with_variance(0.01)
            .unwrap();
        let hashed = TileCoder::hashed(StateBox::CARTPOLE, 8, 6, 4096).unwrap();
        for features in [
            SarsaConfig::SEED_MOUNTAIN_CAR.features,
            SarsaConfig::SEED_CARTPOLE.features,
            SarsaConfig::MOUNTAIN_CAR_TILES.features,
            SarsaConfig::CARTPOLE_TILES.features,
            Features::Rbf(narrow),
            Features::Tiles(hashed),
        ] {
            let c = rlc_features::from_core(&features);
            assert_eq!(c.to_core(), Ok(features));
        }
        let seed = rlc_features::from_core(&SarsaConfig::SEED_MOUNTAIN_CAR.features);
        assert_eq!((seed.rbf_per_dim, seed.rbf_variance), (6, 0.0));
        assert_eq!(
            rlc_features::from_core(&Features::Rbf(narrow)).rbf_variance,
            0.01
        );
        assert_eq!(
            rlc_features::from_core(&Features::Tiles(hashed)).tile_table,
            4096
        );
        let bad_kind = rlc_features { kind: 2, ..seed };
        assert_eq!(bad_kind.to_core(), Err(rlc_status::RLC_ERR_UNKNOWN_CODE));
        for dims in [0, 9, u32::MAX] {
            let bad = rlc_features { dims, ..seed };
            assert_eq!(bad.to_core(), Err(rlc_status::RLC_ERR_INVALID_CONFIG));
        }
    }
}
