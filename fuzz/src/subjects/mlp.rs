//! `rlc_mlp`: every entry point, export to C source included.

use core::ffi::{c_char, c_void};

use rlcore::ffi::*;

use super::{network, small};
use crate::call::{floats, read_out, Call};
use crate::driver::Subject;
use crate::input::Input;
use crate::saved;

/// The model of a live network.
pub struct Mlp {
    inputs: usize,
    outputs: usize,
    params: usize,
    saved: Vec<u8>,
}

fn params(handle: *mut rlc_mlp) -> Vec<f32> {
    let mut count = 0;
    // Safety: the live network; live buffers.
    unsafe {
        assert_eq!(rlc_mlp_param_count(handle, &mut count), rlc_status::RLC_OK);
        let mut p = vec![0.0f32; count];
        assert_eq!(
            rlc_mlp_params(handle, p.as_mut_ptr(), count),
            rlc_status::RLC_OK
        );
        p
    }
}

fn policy(handle: *mut rlc_mlp) -> Vec<u8> {
    let mut size = 0;
    // Safety: the live network; live buffers.
    unsafe {
        assert_eq!(rlc_mlp_saved_size(handle, &mut size), rlc_status::RLC_OK);
        let mut bytes = vec![0u8; size];
        let mut written = 0;
        assert_eq!(
            rlc_mlp_save(handle, bytes.as_mut_ptr(), size, &mut written),
            rlc_status::RLC_OK
        );
        assert_eq!(written, size);
        bytes
    }
}

/// A prefix for the export: mostly a short identifier, sometimes any bytes.
fn prefix(inp: &mut Input<'_>) -> Vec<u8> {
    if inp.chance(1, 4) {
        let len = inp.below(40) as usize;
        return inp.bytes(len);
    }
    let len = 1 + inp.below(8) as usize;
    (0..len)
        .map(|i| {
            let alphabet = if i == 0 {
                &b"abcxyz_"[..]
            } else {
                &b"abcxyz_019"[..]
            };
            alphabet[inp.below(alphabet.len() as u32) as usize]
        })
        .collect()
}

impl Subject for Mlp {
    type Config = rlc_mlp_config;
    type Handle = rlc_mlp;
    const IS_MLP: bool = true;

    fn config(inp: &mut Input<'_>) -> rlc_mlp_config {
        let base = unsafe {
            let mut c = core::mem::MaybeUninit::<rlc_mlp_config>::zeroed();
            // Safety: a live local.
            assert_eq!(rlc_mlp_config_default(c.as_mut_ptr()), rlc_status::RLC_OK);
            c.assume_init()
        };
        let inputs = inp.range(1, 6);
        let outputs = inp.range(1, 4);
        network(inp, base, inputs, outputs, false)
    }

    unsafe fn mem_size(
        c: *const rlc_mlp_config,
        size: *mut usize,
        align: *mut usize,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_mlp_mem_size(c, size, align) }
    }

    unsafe fn init(
        c: *const rlc_mlp_config,
        seed: u64,
        mem: *mut c_void,
        len: usize,
        out: *mut *mut rlc_mlp,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_mlp_init(c, seed, mem, len, out) }
    }

    fn new(c: &rlc_mlp_config) -> Self {
        let count = (c.layer_count as usize).clamp(1, RLC_MAX_LAYERS);
        let mut fan_in = small(c.inputs);
        let mut params = 0;
        for layer in &c.layers[..count] {
            let units = small(layer.units);
            params += fan_in * units + units;
            fan_in = units;
        }
        // A live network fits in `driver::MAX_MEM` bytes.
        let params = params.min(crate::driver::MAX_MEM / 4);
        Self {
            inputs: small(c.inputs),
            outputs: fan_in,
            params,
            saved: Vec::new(),
        }
    }

    const OPS: u32 = 11;

    fn mutates(op: u32) -> bool {
        matches!(op, 4 | 7)
    }

    unsafe fn op(
        &mut self,
        op: u32,
        h: *mut rlc_mlp,
        real: bool,
        inp: &mut Input<'_>,
        call: &mut Call,
    ) -> rlc_status {
        // Safety (every call below): the handle is the driver's, each
        // pointer from `call` is NULL, misaligned or valid for its length.
        unsafe {
            match op {
                0 => {
                    let (obs, len) = call.floats(inp, self.inputs);
                    let (out, out_len) = call.out_near::<f32>(inp, self.outputs);
                    rlc_mlp_predict(h, obs, len, out, out_len)
                }
                1 => {
                    let (obs, len) = call.floats(inp, self.inputs);
                    let out = call.out::<u32>(inp);
                    let s = rlc_mlp_act(h, obs, len, out);
                    if real && s == rlc_status::RLC_OK {
                        if let Some(a) = read_out(out) {
                            assert!(
                                (a as usize) < self.outputs,
                                "action {a} of {} outputs",
                                self.outputs
                            );
                        }
                    }
                    s
                }
                2 => rlc_mlp_param_count(h, call.out(inp)),
                3 => {
                    let (out, len) = call.out_near::<f32>(inp, self.params);
                    rlc_mlp_params(h, out, len)
                }
                4 => {
                    let len = inp.len_near(self.params);
                    // Weights of any magnitude: near f32::MAX the outputs
                    // overflow, which `predict` must survive.
                    let values = floats(inp, len);
                    let (p, len) = call.input(inp, &values);
                    rlc_mlp_set_params(h, p, len)
                }
                5 => rlc_mlp_config_of(h, call.out(inp)),
                6 => rlc_mlp_saved_size(h, call.out(inp)),
                7 => {
                    let (bytes, must_fail) = saved::damaged(inp, &self.saved, &[]);
                    let (p, len) = call.input(inp, &bytes);
                    let s = rlc_mlp_load(h, p, len);
                    if real && must_fail {
                        assert_ne!(s, rlc_status::RLC_OK, "damaged policy loaded");
                    }
                    s
                }
                8 => {
                    let expected = if real { policy(h).len() } else { 64 };
                    let (out, out_len) = call.out_near::<u8>(inp, expected);
                    let written = call.out::<usize>(inp);
                    let s = rlc_mlp_save(h, out, out_len, written);
                    if real && s == rlc_status::RLC_OK {
                        let n = read_out(written).expect("valid on success");
                        let bytes = core::slice::from_raw_parts(out, n).to_vec();
                        saved::assert_valid(&bytes, RLC_SAVED_POLICY);
                        self.saved = bytes;
                    }
                    s
                }
                9 => {
                    let text = prefix(inp);
                    let (p, len) = call.input(inp, &text);
                    rlc_mlp_export_c_size(h, p.cast::<c_char>(), len, call.out(inp))
                }
                _ => {
                    let text = prefix(inp);
                    let (p, len) = call.input(inp, &text);
                    let mut size = 0usize;
                    let expected = if real
                        && rlc_mlp_export_c_size(h, p.cast(), len, &mut size) == rlc_status::RLC_OK
                    {
                        size
                    } else {
                        256
                    };
                    let (out, out_len) = call.out_near::<u8>(inp, expected);
                    let written = call.out::<usize>(inp);
                    let s = rlc_mlp_export_c(h, p.cast(), len, out.cast(), out_len, written);
                    if real && s == rlc_status::RLC_OK {
                        let n = read_out(written).expect("valid on success");
                        assert_eq!(n + 1, expected, "export wrote other than its size");
                        assert_eq!(*out.add(n), 0, "no NUL after the source");
                    }
                    s
                }
            }
        }
    }

    unsafe fn state(&mut self, h: *mut rlc_mlp) -> Vec<u8> {
        params(h).iter().flat_map(|p| p.to_le_bytes()).collect()
    }

    unsafe fn check(&mut self, h: *mut rlc_mlp) {
        assert!(params(h).iter().all(|p| p.is_finite()));
        saved::assert_valid(&policy(h), RLC_SAVED_POLICY);
    }
}
