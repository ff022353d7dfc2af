//! The policy section (a network's architecture and weights) and the
//! policy-only saved object.

use super::bytes::{check_f32s, read_f32s, Reader, Writer};
use super::{
    check_room, container_len, open, section, tag, write_crc, write_header, write_section_header,
    SavedKind,
};
use crate::nn::{Activation, Dense, Init, MlpRef, MlpShape};
use crate::Error;

/// Bytes per layer in the architecture descriptor.
const LAYER_BYTES: usize = 20;

/// Bytes of the architecture descriptor of `shape`: inputs, layer count,
/// the layers.
pub(super) const fn shape_len(shape: &MlpShape) -> usize {
    8 + LAYER_BYTES * shape.depth()
}

/// Bytes of the policy section's payload for `shape`.
pub(super) const fn payload_len(shape: &MlpShape) -> usize {
    shape_len(shape) + 4 + 4 * shape.param_count()
}

/// Bytes of a saved policy of `shape` (`shape` must be valid).
///
/// ```
/// use rlcore::nn::{Activation::*, MlpShape};
/// const SHAPE: MlpShape = MlpShape::new(4).dense(64, Relu).dense(64, Relu).dense(2, Linear);
/// // header 24, section header 8, descriptor 8 + 3·20 + 4, weights, CRC 4
/// assert_eq!(rlcore::persist::policy_saved_len(&SHAPE), 24 + 8 + 72 + 4 * 4610 + 4);
/// ```
pub const fn policy_saved_len(shape: &MlpShape) -> usize {
    // A valid shape has at most 2^28 parameters: no overflow even with a
    // 32-bit usize.
    super::HEADER_LEN + super::SECTION_HEADER_LEN + payload_len(shape) + super::CRC_LEN
}

/// Writes the policy section (header and payload).
pub(super) fn write_section(w: &mut Writer<'_>, net: &MlpRef<'_>) -> Result<(), Error> {
    write_network_section(w, tag::POLICY, net)
}

/// Writes a network as a section of `tag` with the policy section's
/// payload (a PPO critic's, tag 13, too).
pub(super) fn write_network_section(
    w: &mut Writer<'_>,
    tag: u32,
    net: &MlpRef<'_>,
) -> Result<(), Error> {
    let shape = net.shape();
    write_section_header(w, tag, payload_len(shape))?;
    write_shape(w, shape)?;
    w.size(shape.param_count())?;
    w.f32s(net.params())
}

/// Writes the architecture descriptor ([`shape_len`] bytes).
pub(super) fn write_shape(w: &mut Writer<'_>, shape: &MlpShape) -> Result<(), Error> {
    w.size(shape.inputs())?;
    w.size(shape.depth())?;
    for layer in shape.layers() {
        w.size(layer.units)?;
        w.u32(layer.activation as u32)?;
        w.u32(layer.init.code())?;
        w.f32(layer.init.limit())?;
        w.f32(layer.dropout)?;
    }
    Ok(())
}

/// A parsed policy section: the architecture, and the parameters still
/// as bytes (checked finite).
pub(super) struct PolicySection<'a> {
    pub(super) shape: MlpShape,
    pub(super) params: &'a [u8],
}

/// Reads and checks the policy section at the front of `body`.
pub(super) fn read_section<'a>(body: &mut Reader<'a>) -> Result<PolicySection<'a>, Error> {
    read_network_section(body, tag::POLICY, "policy section length")
}

/// Reads and checks a section of `tag` with the policy section's payload;
/// `length` names it in the error of a wrong length.
pub(super) fn read_network_section<'a>(
    body: &mut Reader<'a>,
    tag: u32,
    length: &'static str,
) -> Result<PolicySection<'a>, Error> {
    let mut r = section(body, tag)?;
    let shape = read_shape(&mut r)?;
    if r.size()? != shape.param_count() {
        return Err(Error::Corrupt("parameter count"));
    }
    let params = r.f32_bytes(shape.param_count())?;
    r.finish(length)?;
    check_f32s(params)?;
    Ok(PolicySection { shape, params })
}

/// Reads an architecture descriptor written by [`write_shape`]; the shape
/// is valid.
pub(super) fn read_shape(r: &mut Reader<'_>) -> Result<MlpShape, Error> {
    let mut shape = MlpShape::new(r.size()?);
    let depth = r.size()?;
    if depth == 0 || depth > crate::nn::MAX_LAYERS {
        return Err(Error::Corrupt("layer count"));
    }
    for _ in 0..depth {
        let units = r.size()?;
        let activation =
            Activation::from_code(r.u32()?).ok_or(Error::Corrupt("unknown activation code"))?;
        let init_code = r.u32()?;
        let init =
            Init::from_code(init_code, r.f32()?).ok_or(Error::Corrupt("unknown init code"))?;
        let dropout = r.f32()?;
        shape.push(Dense {
            units,
            activation,
            init,
            dropout,
        })?;
    }
    shape
        .validate()
        .map_err(|_| Error::Corrupt("invalid network shape"))?;
    Ok(shape)
}

/// `true` if two shapes compute the same function of the same parameters:
/// inputs, units and activations agree (initialisers and dropout, which
/// only matter for training, may differ).
pub(super) fn same_architecture(a: &MlpShape, b: &MlpShape) -> bool {
    a.inputs() == b.inputs()
        && a.depth() == b.depth()
        && a.layers()
            .iter()
            .zip(b.layers())
            .all(|(x, y)| x.units == y.units && x.activation == y.activation)
}

/// Saves a network's architecture and weights to the front of `out`, which
/// needs [`policy_saved_len`] bytes; returns the bytes written. Refused,
/// with `out` untouched: a buffer too small, non-finite weights.
pub fn save_policy(net: MlpRef<'_>, out: &mut [u8]) -> Result<usize, Error> {
    let shape = net.shape();
    let total = policy_saved_len(shape);
    check_room(out, total)?;
    crate::error::check_finite("params", net.params())?;
    // Matches `policy_saved_len`; `container_len` also checks the 32 bits.
    let total = container_len(&[payload_len(shape)]).ok_or(Error::InvalidShape("too large"))?;
    let mut w = Writer::new(out);
    write_header(&mut w, SavedKind::Policy, total, 1)?;
    write_section(&mut w, &net)?;
    write_crc(&mut w)
}

/// Loads the policy of any saved object (a policy, or an agent's
/// checkpoint) into `params`, which must have `shape`'s parameter count.
/// The saved architecture must be `shape`'s (inputs, units, activations),
/// else [`Error::ShapeMismatch`]; a SARSA checkpoint, which holds no
/// network, gives [`Error::WrongKind`]. `params` is written only on success.
///
/// ```
/// use rlcore::nn::{Activation::*, MlpRef, MlpShape};
/// use rlcore::persist::{load_policy, save_policy};
/// const SHAPE: MlpShape = MlpShape::new(2).dense(3, Tanh).dense(1, Linear);
/// let params: Vec<f32> = (0..SHAPE.param_count()).map(|i| i as f32 / 7.0).collect();
/// let mut bytes = vec![0u8; rlcore::persist::policy_saved_len(&SHAPE)];
/// save_policy(MlpRef::new(&SHAPE, &params)?, &mut bytes)?;
/// let mut loaded = vec![0.0f32; SHAPE.param_count()];
/// load_policy(&bytes, &SHAPE, &mut loaded)?;
/// assert_eq!(loaded, params);
/// let other = MlpShape::new(2).dense(4, Tanh).dense(1, Linear);
/// let mut other_params = vec![0.0f32; other.param_count()];
/// assert_eq!(load_policy(&bytes, &other, &mut other_params), Err(rlcore::Error::ShapeMismatch));
/// # Ok::<(), rlcore::Error>(())
/// ```
pub fn load_policy(bytes: &[u8], shape: &MlpShape, params: &mut [f32]) -> Result<(), Error> {
    shape.validate()?;
    crate::error::check_len("params", shape.param_count(), params.len())?;
    let mut saved = open(bytes)?;
    if saved.kind == SavedKind::SarsaCheckpoint {
        return Err(Error::WrongKind); // it holds no network
    }
    let policy = read_section(&mut saved.body)?;
    // The rest of a checkpoint is covered by the CRC already; it is not
    // needed to act, so it is not parsed here.
    if !same_architecture(&policy.shape, shape) {
        return Err(Error::ShapeMismatch);
    }
    read_f32s(policy.params, params)
}

#[cfg(test)]
mod tests {
    use super::super::{inspect, FORMAT_VERSION, HEADER_LEN};
    use super::*;
    use crate::Rng;
    use std::vec;
    use std::vec::Vec;

    const SHAPE: MlpShape = MlpShape::new(3)
        .dense(5, Activation::Tanh)
        .dense(4, Activation::Relu)
        .init(Init::Uniform(0.25))
        .dropout(0.1)
        .dense(2, Activation::Linear);

    fn saved() -> (Vec<f32>, Vec<u8>) {
        let mut params = vec![0.0; SHAPE.param_count()];
        SHAPE.init_params(&mut params, &mut Rng::new(5)).unwrap();
        params[0] = -0.0;
        params[1] = f32::MIN_POSITIVE / 8.0; // a subnormal
        let mut bytes = vec![0u8; policy_saved_len(&SHAPE)];
        let n = save_policy(MlpRef::new(&SHAPE, &params).unwrap(), &mut bytes).unwrap();
        assert_eq!(n, bytes.len());
        (params, bytes)
    }

    /// Rewrites the CRC after a deliberate edit, so that the check under
    /// test (not the CRC) is what refuses the bytes.
    fn reseal(bytes: &mut [u8]) {
        let n = bytes.len();
        let crc = super::super::crc32(&bytes[..n - 4]);
        bytes[n - 4..].copy_from_slice(&crc.to_le_bytes());
    }

    #[test]
    fn round_trip_is_bit_exact_and_layout_is_as_documented() {
        let (params, bytes) = saved();
        let mut loaded = vec![1.0; SHAPE.param_count()];
        load_policy(&bytes, &SHAPE, &mut loaded).unwrap();
        assert!(params
            .iter()
            .zip(&loaded)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!(&bytes[..8], b"RLCSAVE\x1a");
        let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        assert_eq!(word(8), FORMAT_VERSION);
        assert_eq!(word(12), 1);
        assert_eq!(word(16) as usize, bytes.len());
        assert_eq!(word(20), 1);
        assert_eq!(word(24), 1); // policy tag
        assert_eq!(word(28) as usize, payload_len(&SHAPE));
        assert_eq!(word(32), 3); // inputs
        assert_eq!(word(36), 3); // layers
        assert_eq!((word(40), word(44), word(48)), (5, 4, 0)); // tanh, Xavier
        assert_eq!((word(60), word(64), word(68)), (4, 1, 2)); // relu, uniform
        assert_eq!(f32::from_bits(word(72)), 0.25);
        assert_eq!(f32::from_bits(word(76)), 0.1);
        let params_at = HEADER_LEN + 8 + 8 + 60 + 4;
        assert_eq!(word(params_at - 4) as usize, SHAPE.param_count());
        assert_eq!(f32::from_bits(word(params_at + 4)), params[1]);
        // The Rust shape comes back whole, initialisers and dropout included.
        assert_eq!(inspect(&bytes).unwrap().shape, SHAPE);
    }

    #[test]
    fn every_fault_is_refused_and_the_destination_untouched() {
        let (_, bytes) = saved();
        let untouched = vec![7.0f32; SHAPE.param_count()];
        let mut out = untouched.clone();
        let mut try_load = |b: &[u8]| {
            let r = load_policy(b, &SHAPE, &mut out);
            assert_eq!(out, untouched);
            r
        };
        // Truncated anywhere.
        for len in [0, 10, HEADER_LEN + 3, bytes.len() / 2, bytes.len() - 1] {
            assert_eq!(try_load(&bytes[..len]), Err(Error::Corrupt("truncated")));
        }
        // Every single bit flipped, one at a time, is caught.
        for bit in 0..bytes.len() * 8 {
            let mut b = bytes.clone();
            b[bit / 8] ^= 1 << (bit % 8);
            assert!(try_load(&b).is_err(), "bit {bit}");
        }
        // Another version, resealed: refused as a version, not as corrupt.
        let mut b = bytes.clone();
        b[8] = 2;
        reseal(&mut b);
        assert_eq!(try_load(&b), Err(Error::Version));
        // A NaN weight with a valid CRC.
        let mut b = bytes.clone();
        let at = b.len() - 8;
        b[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        reseal(&mut b);
        assert_eq!(try_load(&b), Err(Error::NonFinite("saved values")));
        // An unknown activation code with a valid CRC.
        let mut b = bytes.clone();
        b[44] = 9;
        reseal(&mut b);
        assert_eq!(try_load(&b), Err(Error::Corrupt("unknown activation code")));
        // Another architecture.
        let other = MlpShape::new(3)
            .dense(5, Activation::Tanh)
            .dense(4, Activation::Tanh)
            .dense(2, Activation::Linear);
        let mut other_params = vec![0.0; other.param_count()];
        assert_eq!(
            load_policy(&bytes, &other, &mut other_params),
            Err(Error::ShapeMismatch)
        );
        // Trailing bytes (a larger flash region) are fine.
        let mut longer = bytes.clone();
        longer.extend_from_slice(&[0xff; 16]);
        let mut loaded = vec![0.0; SHAPE.param_count()];
        assert_eq!(load_policy(&longer, &SHAPE, &mut loaded), Ok(()));
    }

    #[test]
    fn save_refuses_small_buffers_and_non_finite_weights() {
        let (mut params, bytes) = saved();
        let mut out = vec![0u8; bytes.len() - 1];
        let net = MlpRef::new(&SHAPE, &params).unwrap();
        assert!(matches!(
            save_policy(net, &mut out),
            Err(Error::BufferSize { .. })
        ));
        assert!(out.iter().all(|&b| b == 0));
        params[3] = f32::INFINITY;
        let mut out = vec![0u8; bytes.len()];
        let net = MlpRef::new(&SHAPE, &params).unwrap();
        assert_eq!(save_policy(net, &mut out), Err(Error::NonFinite("params")));
    }
}
