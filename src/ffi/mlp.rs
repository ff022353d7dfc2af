//! `rlc_mlp`: an inference-only network (a policy) in caller memory. It
//! holds weights and an activation buffer, nothing for training, so that
//! firmware that only acts carries no training memory. Its weights come
//! from a seeded initialiser, from an array, or from saved bytes (a policy,
//! or any agent's checkpoint); it can be saved, and exported as C source.

use core::ffi::{c_char, c_void};

use super::args::{array, array_mut, read, Out};
use super::config::{
    rlc_mlp_config, RLC_ACTIVATION_LINEAR, RLC_ACTIVATION_RELU, RLC_INIT_HE_UNIFORM,
    RLC_INIT_XAVIER_UNIFORM,
};
use super::object::{self, tag, Object, RLC_MEM_ALIGN};
use super::{rlc_status, status_of};
use crate::memory::{slack, take};
use crate::nn::{MlpRef, MlpShape};
use crate::{persist, Rng};

/// An inference-only network living in caller memory (opaque; a pointer to
/// the start of that memory). Not thread-safe: one call at a time.
// Not `#[repr(C)]`: cbindgen then declares it as an incomplete type.
pub struct rlc_mlp {
    _private: [u8; 0],
}

/// The Rust side of an `rlc_mlp`.
pub(crate) struct MlpState {
    shape: MlpShape,
    params: &'static mut [f32],
    scratch: &'static mut [f32],
}

type MlpObject = Object<MlpState>;

impl MlpState {
    fn net(&self) -> Result<MlpRef<'_>, rlc_status> {
        Ok(MlpRef::new(&self.shape, self.params)?)
    }
}

/// Floats of a valid shape's arena: its parameters, then a one-row scratch
/// and the outputs, each on a cache line (at most 2^28 + 3·2^16 + 30 for
/// a valid shape).
fn arena_floats(shape: &MlpShape) -> usize {
    shape
        .param_count()
        .saturating_add(shape.scratch_len(1))
        .saturating_add(shape.outputs())
        .saturating_add(slack(2))
}

/// The object behind a handle.
///
/// # Safety
/// See [`object::get`].
unsafe fn state_of<'a>(handle: *const rlc_mlp) -> Result<&'a mut MlpState, rlc_status> {
    // Safety: forwarded contract.
    unsafe { object::get(handle.cast_mut().cast::<MlpObject>(), tag::MLP) }
}

/// The index of the first largest value, as DQN's greedy action chooses
/// (a NaN never replaces the best so far).
pub(crate) fn argmax(values: &[f32]) -> u32 {
    let mut best = (0u32, values.first().copied().unwrap_or(0.0));
    for (i, &v) in (0u32..).zip(values) {
        if v > best.1 {
            best = (i, v);
        }
    }
    best.0
}

/// Fills `*out_config` with the default policy architecture: 4 inputs,
/// 64 ReLU, 64 ReLU, 2 linear outputs (a CartPole Q-network).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`).
///
/// # Safety
/// `out_config` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_config_default(out_config: *mut rlc_mlp_config) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let out = unsafe { Out::new(out_config)? };
        let mut c = rlc_mlp_config::from_shape(&MlpShape::new(4));
        c.layer_count = 3;
        for (layer, (units, activation)) in c.layers.iter_mut().zip([
            (64, RLC_ACTIVATION_RELU),
            (64, RLC_ACTIVATION_RELU),
            (2, RLC_ACTIVATION_LINEAR),
        ]) {
            layer.units = units;
            layer.activation = activation;
            layer.init = if activation == RLC_ACTIVATION_RELU {
                RLC_INIT_HE_UNIFORM
            } else {
                RLC_INIT_XAVIER_UNIFORM
            };
        }
        out.write(c);
        Ok(())
    })())
}

/// Validates `config` and writes the bytes (`*out_size`) and alignment
/// (`*out_align`, always `RLC_MEM_ALIGN`) of the memory an `rlc_mlp` of
/// `config` needs.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config with an unknown activation or
/// initialiser code (`RLC_ERR_UNKNOWN_CODE`) or a network that cannot be
/// built (`RLC_ERR_INVALID_SHAPE`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `out_size` and `out_align`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_mem_size(
    config: *const rlc_mlp_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (config, size_slot, align_slot) =
            unsafe { (read(config)?, Out::new(out_size)?, Out::new(out_align)?) };
        let shape = config.to_shape()?;
        let size =
            MlpObject::mem_size(arena_floats(&shape)).ok_or(rlc_status::RLC_ERR_INVALID_SHAPE)?;
        size_slot.write(size);
        align_slot.write(RLC_MEM_ALIGN);
        Ok(())
    })())
}

/// Makes an `rlc_mlp` of `config` in `mem` (`mem_len` bytes, at least what
/// [`rlc_mlp_mem_size`] said, aligned to `RLC_MEM_ALIGN`), its weights drawn
/// with each layer's initialiser from a generator seeded by `seed`, and
/// writes its handle (`mem` itself) to `*out_mlp`.
///
/// The caller owns `mem`; it must stay valid and unmoved, and be used for
/// nothing else, while the object is in use (a `static` array works); the
/// library keeps no pointer to it outside the memory itself. On failure
/// `*out_mlp` is untouched and `mem` holds no object (calls on it are
/// refused with `RLC_ERR_NOT_INITIALIZED`).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config refused as by [`rlc_mlp_mem_size`]
/// (`RLC_ERR_UNKNOWN_CODE`, `RLC_ERR_INVALID_SHAPE`); `mem_len` below what
/// `rlc_mlp_mem_size` says (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `mem` NULL or valid for
/// reads and writes of `mem_len` bytes; `out_mlp` NULL or valid for
/// writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_init(
    config: *const rlc_mlp_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_mlp: *mut *mut rlc_mlp,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        unsafe { object::claim(mem, mem_len)? };
        // Safety: the caller's contract.
        let (config, out) = unsafe { (read(config)?, Out::new(out_mlp)?) };
        let shape = config.to_shape()?;
        let build = |mut arena: &'static mut [f32]| {
            let params = take(&mut arena, shape.param_count());
            let scratch = take(
                &mut arena,
                shape.scratch_len(1).saturating_add(shape.outputs()),
            );
            shape.init_params(params, &mut Rng::new(seed))?;
            Ok(MlpState {
                shape,
                params,
                scratch,
            })
        };
        // Safety: `mem` was checked by `claim`; its validity is the caller's
        // contract.
        let object = unsafe {
            object::build(mem, mem_len, tag::MLP, arena_floats(&shape), build, |_| {
                None
            })?
        };
        out.write(object.cast::<rlc_mlp>());
        Ok(())
    })())
}

/// Writes the network's architecture to `*out_config`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_config` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_config_of(
    mlp: *const rlc_mlp,
    out_config: *mut rlc_mlp_config,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, out) = unsafe { (state_of(mlp)?, Out::new(out_config)?) };
        out.write(rlc_mlp_config::from_shape(&m.shape));
        Ok(())
    })())
}

/// Runs the network on `obs`; returns the outputs (inside the object's
/// scratch).
fn predict<'m>(m: &'m mut MlpState, obs: &[f32]) -> Result<&'m [f32], rlc_status> {
    let shape = &m.shape;
    if obs.len() != shape.inputs() {
        return Err(rlc_status::RLC_ERR_LENGTH);
    }
    crate::error::check_finite("obs", obs)?;
    let (scratch, outputs) = m.scratch.split_at_mut(shape.scratch_len(1));
    // The shape was validated and the parameters sized by init.
    MlpRef::trusted(shape, m.params).predict(obs, 1, outputs, scratch)?;
    Ok(outputs)
}

/// Writes the `out_len` outputs (the network's output count) for one
/// observation of `obs_len` floats (its input count) to `out`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the network's inputs or `out_len` not its outputs (`RLC_ERR_LENGTH`); a
/// NaN or infinite observation (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out` NULL or `out_len` writable floats that
/// no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_predict(
    mlp: *mut rlc_mlp,
    obs: *const f32,
    obs_len: usize,
    out: *mut f32,
    out_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, obs, out) = unsafe {
            (
                state_of(mlp)?,
                array(obs, obs_len)?,
                array_mut(out, out_len)?,
            )
        };
        if out.len() != m.shape.outputs() {
            return Err(rlc_status::RLC_ERR_LENGTH);
        }
        out.copy_from_slice(predict(m, obs)?);
        Ok(())
    })())
}

/// Writes the greedy action for one observation to `*out_action`: the
/// index of the first largest output (a bare policy does not explore).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the network's inputs (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_action` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_act(
    mlp: *mut rlc_mlp,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, obs, out) =
            unsafe { (state_of(mlp)?, array(obs, obs_len)?, Out::new(out_action)?) };
        out.write(argmax(predict(m, obs)?));
        Ok(())
    })())
}

/// Writes the number of parameters (weights and biases) to `*out_count`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_count` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_param_count(
    mlp: *const rlc_mlp,
    out_count: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, out) = unsafe { (state_of(mlp)?, Out::new(out_count)?) };
        out.write(m.params.len());
        Ok(())
    })())
}

/// Copies the parameters to `out` (`out_len` must be the parameter count),
/// layer after layer: `W` row-major (`inputs × units`), then `b`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` not
/// the parameter count (`RLC_ERR_LENGTH`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable floats that no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_params(
    mlp: *const rlc_mlp,
    out: *mut f32,
    out_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, out) = unsafe { (state_of(mlp)?, array_mut(out, out_len)?) };
        if out.len() != m.params.len() {
            return Err(rlc_status::RLC_ERR_LENGTH);
        }
        out.copy_from_slice(m.params);
        Ok(())
    })())
}

/// Replaces the parameters with `params` (`params_len` floats, the
/// parameter count; the layout of [`rlc_mlp_params`]).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `params_len` not
/// the parameter count (`RLC_ERR_LENGTH`); a NaN or infinite parameter
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `params` NULL or
/// `params_len` readable floats.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_set_params(
    mlp: *mut rlc_mlp,
    params: *const f32,
    params_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, params) = unsafe { (state_of(mlp)?, array(params, params_len)?) };
        if params.len() != m.params.len() {
            return Err(rlc_status::RLC_ERR_LENGTH);
        }
        crate::error::check_finite("params", params)?;
        m.params.copy_from_slice(params);
        Ok(())
    })())
}

/// Writes the bytes [`rlc_mlp_save`] needs to `*out_size`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_size` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_saved_size(
    mlp: *const rlc_mlp,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, out) = unsafe { (state_of(mlp)?, Out::new(out_size)?) };
        out.write(persist::policy_saved_len(&m.shape));
        Ok(())
    })())
}

/// Saves the architecture and weights (a policy, see `docs/c-api.md` for
/// the layout) to `out` (`out_len` bytes, at least [`rlc_mlp_saved_size`])
/// and writes the bytes used to `*out_written`. `out` is untouched on
/// failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); `out_len` below [`rlc_mlp_saved_size`]
/// (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable bytes that no other argument overlaps; `out_written`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_save(
    mlp: *const rlc_mlp,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, out, written) = unsafe {
            (
                state_of(mlp)?,
                array_mut(out, out_len)?,
                Out::new(out_written)?,
            )
        };
        if out.len() < persist::policy_saved_len(&m.shape) {
            return Err(rlc_status::RLC_ERR_BUFFER_TOO_SMALL);
        }
        written.write(persist::save_policy(m.net()?, out)?);
        Ok(())
    })())
}

/// Replaces the weights with those saved in `bytes` (`bytes_len` bytes,
/// possibly more than the saved object): a saved policy or a DQN, DDPG, TD3
/// or SAC checkpoint, whose policy (actor) it takes. The saved architecture
/// (inputs, units, activations) must be this network's. The network is
/// unchanged on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `bytes_len`
/// above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); bytes that are truncated,
/// damaged or malformed (`RLC_ERR_CORRUPT`), of another format version
/// (`RLC_ERR_VERSION`) or that hold a NaN or infinity
/// (`RLC_ERR_NON_FINITE`); an architecture other than this network's
/// (`RLC_ERR_SHAPE_MISMATCH`); a SARSA checkpoint, which holds no network
/// (`RLC_ERR_WRONG_KIND`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `bytes` NULL or
/// `bytes_len` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_load(
    mlp: *mut rlc_mlp,
    bytes: *const u8,
    bytes_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, bytes) = unsafe { (state_of(mlp)?, array(bytes, bytes_len)?) };
        Ok(persist::load_policy(bytes, &m.shape, m.params)?)
    })())
}

/// Writes bytes through a `core::fmt::Write` into a byte slice.
struct ByteSink<'a> {
    out: &'a mut [u8],
    len: usize,
}

impl core::fmt::Write for ByteSink<'_> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len.checked_add(s.len()).ok_or(core::fmt::Error)?;
        let dst = self.out.get_mut(self.len..end).ok_or(core::fmt::Error)?;
        dst.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// The prefix argument of the export functions.
///
/// # Safety
/// `prefix` NULL or `prefix_len` readable bytes.
unsafe fn prefix_arg<'a>(prefix: *const c_char, prefix_len: usize) -> Result<&'a str, rlc_status> {
    // Safety: the caller's contract; `c_char` and `u8` have one layout.
    let bytes = unsafe { array(prefix.cast::<u8>(), prefix_len)? };
    let text = core::str::from_utf8(bytes).map_err(|_| rlc_status::RLC_ERR_INVALID_ARGUMENT)?;
    persist::c_source::check_prefix(text).map_err(|_| rlc_status::RLC_ERR_INVALID_ARGUMENT)?;
    Ok(text)
}

/// Writes to `*out_size` the bytes [`rlc_mlp_export_c`] needs: the C
/// source's length plus its terminating NUL. `prefix` (`prefix_len` bytes,
/// no NUL needed) names every generated symbol.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `prefix_len`
/// above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); a prefix that is not a C
/// identifier of 1 to 32 ASCII characters (`RLC_ERR_INVALID_ARGUMENT`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `prefix` NULL or
/// `prefix_len` readable bytes; `out_size` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_export_c_size(
    mlp: *const rlc_mlp,
    prefix: *const c_char,
    prefix_len: usize,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (m, prefix, out) = unsafe {
            (
                state_of(mlp)?,
                prefix_arg(prefix, prefix_len)?,
                Out::new(out_size)?,
            )
        };
        let len = persist::c_source::c_source_len(&m.net()?, prefix)?;
        out.write(len.checked_add(1).ok_or(rlc_status::RLC_ERR_LENGTH)?);
        Ok(())
    })())
}

/// Writes the network as C source (`const` weight arrays,
/// `<prefix>_predict` and `<prefix>_act`; see `docs/c-api.md`), followed
/// by a NUL, to `out` (`out_len` bytes, at least [`rlc_mlp_export_c_size`]);
/// writes the source's length (without the NUL) to `*out_written`. `out`
/// is untouched on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `mlp` not an initialised `rlc_mlp`
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `prefix_len` or
/// `out_len` above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); a prefix that is not a
/// C identifier of 1 to 32 ASCII characters (`RLC_ERR_INVALID_ARGUMENT`);
/// `out_len` below [`rlc_mlp_export_c_size`] (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `mlp` must be NULL or a handle from [`rlc_mlp_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `prefix` NULL or
/// `prefix_len` readable bytes; `out` NULL or `out_len` writable bytes that
/// no other argument overlaps; `out_written` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_mlp_export_c(
    mlp: *const rlc_mlp,
    prefix: *const c_char,
    prefix_len: usize,
    out: *mut c_char,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract; `c_char` and `u8` have one layout.
        let (m, prefix, out, written) = unsafe {
            (
                state_of(mlp)?,
                prefix_arg(prefix, prefix_len)?,
                array_mut(out.cast::<u8>(), out_len)?,
                Out::new(out_written)?,
            )
        };
        let net = m.net()?;
        let len = persist::c_source::c_source_len(&net, prefix)?;
        if out.len() <= len {
            return Err(rlc_status::RLC_ERR_BUFFER_TOO_SMALL);
        }
        let mut sink = ByteSink { out, len: 0 };
        persist::c_source::write_c_source(&net, prefix, &mut sink)?;
        let ByteSink { out, len } = sink;
        *out.get_mut(len)
            .ok_or(rlc_status::RLC_ERR_BUFFER_TOO_SMALL)? = 0;
        written.write(len);
        Ok(())
    })())
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::ptr;
    use std::vec;

    /// The object protocol from Rust (so that Miri can check the pointer
    /// handling): a failed init leaves memory that is refused, a good one
    /// acts, a copy is detected as moved, another type's tag is refused.
    #[test]
    fn object_life_cycle() {
        let mut config = rlc_mlp_config::from_shape(&MlpShape::new(1));
        // Safety (all calls below): every pointer is to a live local or
        // to `mem`, which outlives the handle and is not otherwise used.
        unsafe {
            assert_eq!(rlc_mlp_config_default(&mut config), rlc_status::RLC_OK);
            let (mut size, mut align) = (0usize, 0usize);
            assert_eq!(
                rlc_mlp_mem_size(&config, &mut size, &mut align),
                rlc_status::RLC_OK
            );
            assert_eq!(align, 8);
            let mut mem = vec![u64::MAX; size.div_ceil(8) + 1];
            let base = mem.as_mut_ptr().cast::<c_void>();
            let mut handle: *mut rlc_mlp = ptr::null_mut();
            assert_eq!(
                rlc_mlp_init(&config, 1, base, size - 1, &mut handle),
                rlc_status::RLC_ERR_BUFFER_TOO_SMALL
            );
            assert!(handle.is_null());
            let obs = [0.1f32, 0.2, 0.3, 0.4];
            let mut action = 7u32;
            assert_eq!(
                rlc_mlp_act(base.cast(), obs.as_ptr(), 4, &mut action),
                rlc_status::RLC_ERR_NOT_INITIALIZED
            );
            assert_eq!(
                rlc_mlp_init(&config, 1, base, size, &mut handle),
                rlc_status::RLC_OK
            );
            assert_eq!(handle.cast::<c_void>(), base);
            assert_eq!(
                rlc_mlp_act(handle, obs.as_ptr(), 4, &mut action),
                rlc_status::RLC_OK
            );
            assert!(action < 2);
            let mut q = [0.0f32; 2];
            assert_eq!(
                rlc_mlp_predict(handle, obs.as_ptr(), 4, q.as_mut_ptr(), 2),
                rlc_status::RLC_OK
            );
            assert_eq!(action, argmax(&q));

            let mut copy = vec![0u64; mem.len()];
            ptr::copy_nonoverlapping(mem.as_ptr(), copy.as_mut_ptr(), mem.len());
            assert_eq!(
                rlc_mlp_act(copy.as_mut_ptr().cast(), obs.as_ptr(), 4, &mut action),
                rlc_status::RLC_ERR_MOVED
            );
            let dqn_like = [u64::from_le_bytes(*b"RLC_DQN\x01"), 0, 0, 0];
            assert_eq!(
                rlc_mlp_act(
                    dqn_like.as_ptr().cast_mut().cast(),
                    obs.as_ptr(),
                    4,
                    &mut action
                ),
                rlc_status::RLC_ERR_NOT_INITIALIZED
            );
        }
    }

    #[test]
    fn argmax_takes_the_first_largest_and_skips_nan() {
        assert_eq!(argmax(&[1.0, 3.0, 3.0]), 1);
        assert_eq!(argmax(&[1.0, f32::NAN, 2.0]), 2);
        assert_eq!(argmax(&[f32::NAN, 5.0]), 0); // as DQN's: the first stays
        assert_eq!(argmax(&[]), 0);
    }
}
