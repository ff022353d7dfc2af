//! Forward and backward passes of a multi-layer perceptron over slices, and
//! a fixed-size owner of its weights.

use super::{Activation, MlpShape};
use crate::error::{check_len, check_min_len};
use crate::linalg::{column_sums, gemm_nn_bias, gemm_nn_set, gemm_tn, transpose};
use crate::{Error, Rng};

/// A network's weights, borrowed: a validated shape and parameter slice.
///
/// This is the size-erased implementation that every typed wrapper and the
/// C API call. Buffers are row-major with one row per sample.
///
/// ```
/// use rlcore::nn::{Activation::*, MlpRef, MlpShape};
/// use rlcore::Rng;
/// const SHAPE: MlpShape = MlpShape::new(2).dense(8, Tanh).dense(1, Linear);
/// let mut params = [0.0; SHAPE.param_count()];
/// SHAPE.init_params(&mut params, &mut Rng::new(1)).unwrap();
/// let net = MlpRef::new(&SHAPE, &params).unwrap();
/// let mut scratch = [0.0; SHAPE.scratch_len(3)];
/// let mut out = [0.0; 3];
/// net.predict(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6], 3, &mut out, &mut scratch).unwrap();
/// assert!(out.iter().all(|v| v.is_finite()));
/// ```
#[derive(Clone, Copy, Debug)]
pub struct MlpRef<'a> {
    shape: &'a MlpShape,
    params: &'a [f32],
}

impl MlpShape {
    /// Draws every layer's parameters with its initialiser.
    pub fn init_params(&self, params: &mut [f32], rng: &mut Rng) -> Result<(), Error> {
        self.validate()?;
        check_len("params", self.param_count(), params.len())?;
        let mut rest = params;
        for (index, layer) in self.layers().iter().enumerate() {
            let fan_in = self.layer_inputs(index);
            let (weights, tail) = rest.split_at_mut(fan_in * layer.units);
            let (biases, tail) = tail.split_at_mut(layer.units);
            layer.init.fill(fan_in, layer.units, weights, biases, rng);
            rest = tail;
        }
        Ok(())
    }
}

/// The weights and biases of layer `index` inside a parameter buffer.
fn layer_params<'p>(shape: &MlpShape, params: &'p [f32], index: usize) -> (&'p [f32], &'p [f32]) {
    let mut offset = 0;
    for i in 0..index {
        offset += (shape.layer_inputs(i) + 1) * shape.layers()[i].units;
    }
    let fan_in = shape.layer_inputs(index);
    let units = shape.layers()[index].units;
    let weights = &params[offset..offset + fan_in * units];
    let biases = &params[offset + fan_in * units..offset + (fan_in + 1) * units];
    (weights, biases)
}

impl<'a> MlpRef<'a> {
    /// Borrows `params` as the weights of `shape`, after checking both.
    pub fn new(shape: &'a MlpShape, params: &'a [f32]) -> Result<Self, Error> {
        shape.validate()?;
        check_len("params", shape.param_count(), params.len())?;
        Ok(Self { shape, params })
    }

    /// Borrows `params` as the weights of `shape` without checking them
    /// again, for callers that checked both when they were made (the C
    /// API's objects, whose shapes and parameter buffers are fixed at init):
    /// validating a shape on every call costs more than a small layer.
    pub(crate) fn trusted(shape: &'a MlpShape, params: &'a [f32]) -> Self {
        debug_assert!(shape.validate().is_ok() && params.len() == shape.param_count());
        Self { shape, params }
    }

    /// The shape.
    pub fn shape(&self) -> &'a MlpShape {
        self.shape
    }

    /// The parameters.
    pub fn params(&self) -> &'a [f32] {
        self.params
    }

    /// Outputs for `batch` rows of `inputs`, written to `outputs`; no
    /// dropout, nothing recorded. `scratch` needs
    /// [`MlpShape::scratch_len`]`(batch)` floats.
    pub fn predict(
        &self,
        inputs: &[f32],
        batch: usize,
        outputs: &mut [f32],
        scratch: &mut [f32],
    ) -> Result<(), Error> {
        let shape = self.shape;
        check_len("inputs", batch * shape.inputs(), inputs.len())?;
        check_len("outputs", batch * shape.outputs(), outputs.len())?;
        check_min_len("scratch", shape.scratch_len(batch), scratch.len())?;
        let half = batch * shape.max_width();
        let (mut from, mut to) = scratch[..2 * half].split_at_mut(half);
        let depth = shape.depth();
        let mut rest = self.params;
        for (index, layer) in shape.layers().iter().enumerate() {
            let fan_in = shape.layer_inputs(index);
            let (weights, tail) = rest.split_at(fan_in * layer.units);
            let (biases, tail) = tail.split_at(layer.units);
            rest = tail;
            let x: &[f32] = if index == 0 {
                inputs
            } else {
                &from[..batch * fan_in]
            };
            let y: &mut [f32] = if index + 1 == depth {
                &mut *outputs
            } else {
                &mut to[..batch * layer.units]
            };
            gemm_nn_bias(batch, layer.units, fan_in, x, weights, biases, y);
            layer.activation.forward_in_place(layer.units, y);
            core::mem::swap(&mut from, &mut to);
        }
        Ok(())
    }

    /// Forward pass for training: records every layer's pre-activations
    /// and activations on `tape` ([`MlpShape::tape_len`]`(batch)` floats) and
    /// returns the outputs (`batch × outputs`, inside the tape). With
    /// `dropout` given, layers with a dropout probability draw their masks
    /// from it; with `None` dropout is off (evaluation mode).
    pub fn forward_train<'t>(
        &self,
        inputs: &[f32],
        batch: usize,
        tape: &'t mut [f32],
        mut dropout: Option<&mut Rng>,
    ) -> Result<&'t [f32], Error> {
        let shape = self.shape;
        check_len("inputs", batch * shape.inputs(), inputs.len())?;
        check_min_len("tape", shape.tape_len(batch), tape.len())?;
        let mut offset = 0;
        let mut input_offset = None;
        for (index, layer) in shape.layers().iter().enumerate() {
            let fan_in = shape.layer_inputs(index);
            let (weights, biases) = layer_params(shape, self.params, index);
            let (done, rest) = tape.split_at_mut(offset);
            let x: &[f32] = match input_offset {
                None => inputs,
                Some(start) => &done[start..start + batch * fan_in],
            };
            let n = batch * layer.units;
            let (z, rest) = rest.split_at_mut(n);
            let (a, rest) = rest.split_at_mut(n);
            gemm_nn_bias(batch, layer.units, fan_in, x, weights, biases, z);
            layer.activation.forward(layer.units, z, a);
            let mut output_offset = offset + n;
            if layer.dropout > 0.0 {
                let (mask, rest) = rest.split_at_mut(n);
                let y = &mut rest[..n];
                let keep = 1.0 - layer.dropout;
                let scale = 1.0 / keep;
                for ((m, y), &a) in mask.iter_mut().zip(y.iter_mut()).zip(a.iter()) {
                    *m = match dropout.as_deref_mut() {
                        Some(rng) => {
                            if rng.bernoulli(keep) {
                                scale
                            } else {
                                0.0
                            }
                        }
                        None => 1.0,
                    };
                    *y = a * *m;
                }
                output_offset = offset + 3 * n;
            }
            input_offset = Some(output_offset);
            offset += shape.layer_record_len(index, batch);
        }
        let start = input_offset.unwrap_or(0);
        Ok(&tape[start..start + batch * shape.outputs()])
    }

    /// Backward pass over the tape of the last [`MlpRef::forward_train`] on
    /// the same `inputs`: if `grads` is given, adds `dL/dθ` to it (so a
    /// caller zeroes it to start a batch); if `grad_inputs` is given, writes
    /// `dL/dx` to it (`batch × inputs`). `grad_outputs` is `dL/dy`
    /// (`batch × outputs`). The recorded part of the tape is left unchanged,
    /// so the pass can be repeated with other output gradients.
    pub fn backward(
        &self,
        inputs: &[f32],
        batch: usize,
        tape: &mut [f32],
        grad_outputs: &[f32],
        mut grads: Option<&mut [f32]>,
        grad_inputs: Option<&mut [f32]>,
    ) -> Result<(), Error> {
        let shape = self.shape;
        check_len("inputs", batch * shape.inputs(), inputs.len())?;
        check_min_len("tape", shape.tape_len(batch), tape.len())?;
        check_len("grad_outputs", batch * shape.outputs(), grad_outputs.len())?;
        if let Some(g) = grads.as_deref() {
            check_len("grads", shape.param_count(), g.len())?;
        }
        if let Some(g) = grad_inputs.as_deref() {
            check_len("grad_inputs", batch * shape.inputs(), g.len())?;
        }
        let record = shape.record_len(batch);
        let (recorded, work) = tape.split_at_mut(record);
        let recorded: &[f32] = recorded;
        let wide = batch * shape.max_width();
        let (delta, work) = work.split_at_mut(wide);
        let (upstream, weights_t) = work.split_at_mut(wide);

        upstream[..grad_outputs.len()].copy_from_slice(grad_outputs);
        // Offsets of each layer's record, so the loop can run backwards.
        let mut offsets = [0usize; super::MAX_LAYERS];
        let mut offset = 0;
        for (index, slot) in offsets.iter_mut().enumerate().take(shape.depth()) {
            *slot = offset;
            offset += shape.layer_record_len(index, batch);
        }
        let mut grad_offset = shape.param_count();
        for index in (0..shape.depth()).rev() {
            let layer = &shape.layers()[index];
            let fan_in = shape.layer_inputs(index);
            let n = batch * layer.units;
            let base = offsets[index];
            let z = &recorded[base..base + n];
            let a = &recorded[base + n..base + 2 * n];
            let g = &mut upstream[..n];
            if layer.dropout > 0.0 {
                let mask = &recorded[base + 2 * n..base + 3 * n];
                g.iter_mut().zip(mask).for_each(|(g, &m)| *g *= m);
            }
            let d = &mut delta[..n];
            layer.activation.backward(layer.units, z, a, g, d);

            grad_offset -= (fan_in + 1) * layer.units;
            if let Some(grads) = grads.as_deref_mut() {
                let layer_grads = &mut grads[grad_offset..grad_offset + (fan_in + 1) * layer.units];
                let (grad_w, grad_b) = layer_grads.split_at_mut(fan_in * layer.units);
                let x: &[f32] = if index == 0 {
                    inputs
                } else {
                    let prev = &shape.layers()[index - 1];
                    let prev_n = batch * prev.units;
                    let prev_base = offsets[index - 1];
                    // The layer's input is the previous layer's output: its
                    // activations, or its dropped activations with dropout.
                    let out = if prev.dropout > 0.0 { 3 } else { 1 };
                    &recorded[prev_base + out * prev_n..prev_base + (out + 1) * prev_n]
                };
                gemm_tn(fan_in, layer.units, batch, x, d, grad_w);
                column_sums(layer.units, batch, d, grad_b);
            }

            let want_input_grad = index > 0 || grad_inputs.is_some();
            if want_input_grad {
                let (weights, _) = layer_params(shape, self.params, index);
                let wt = &mut weights_t[..fan_in * layer.units];
                transpose(fan_in, layer.units, weights, wt);
                let up = &mut upstream[..batch * fan_in];
                gemm_nn_set(batch, fan_in, layer.units, d, wt, up);
            }
        }
        if let Some(g) = grad_inputs {
            g.copy_from_slice(&upstream[..batch * shape.inputs()]);
        }
        Ok(())
    }
}

/// An activation's name for error messages and files.
impl Activation {
    /// Lower-case name (`"relu"`, `"tanh"`, …).
    pub const fn name(self) -> &'static str {
        match self {
            Activation::Linear => "linear",
            Activation::Relu => "relu",
            Activation::LeakyRelu => "leaky_relu",
            Activation::Silu => "silu",
            Activation::Tanh => "tanh",
            Activation::Sigmoid => "sigmoid",
            Activation::Softmax => "softmax",
        }
    }
}

/// A network that owns its weights in a fixed-size array: `PARAMS` must
/// equal the shape's [`MlpShape::param_count`].
///
/// This type holds weights only: training adds a gradient buffer and an
/// optimizer (see [`crate::optim`]), acting adds a scratch buffer, each
/// sized by the shape, so a policy that only acts carries neither.
///
/// ```
/// use rlcore::nn::{Activation::*, Mlp, MlpShape};
/// use rlcore::Rng;
/// const SHAPE: MlpShape = MlpShape::new(4).dense(64, Relu).dense(64, Relu).dense(2, Linear);
/// let net = Mlp::<{ SHAPE.param_count() }>::new(SHAPE, &mut Rng::new(0)).unwrap();
/// let mut scratch = [0.0; SHAPE.scratch_len(1)];
/// let mut q = [0.0; 2];
/// net.predict(&[0.0, 0.1, 0.0, -0.1], &mut q, &mut scratch).unwrap();
/// ```
///
/// The parameters come first and the type is aligned to 64 bytes, so that
/// they start on a cache line wherever the network is placed (see the
/// crate's notes on speed in the README).
#[derive(Clone, Debug)]
#[repr(C, align(64))]
pub struct Mlp<const PARAMS: usize> {
    params: [f32; PARAMS],
    shape: MlpShape,
}

impl<const PARAMS: usize> Mlp<PARAMS> {
    /// A network of `shape` initialised from `rng`; fails if the shape is
    /// invalid or has other than `PARAMS` parameters.
    pub fn new(shape: MlpShape, rng: &mut Rng) -> Result<Self, Error> {
        let mut params = [0.0; PARAMS];
        shape.init_params(&mut params, rng)?;
        Ok(Self { shape, params })
    }

    /// A network of `shape` with the given parameters.
    pub fn from_params(shape: MlpShape, params: [f32; PARAMS]) -> Result<Self, Error> {
        MlpRef::new(&shape, &params)?;
        Ok(Self { shape, params })
    }

    /// The size-erased view that the algorithms use.
    pub fn view(&self) -> MlpRef<'_> {
        MlpRef {
            shape: &self.shape,
            params: &self.params,
        }
    }

    /// The shape.
    pub fn shape(&self) -> &MlpShape {
        &self.shape
    }

    /// The parameters.
    pub fn params(&self) -> &[f32; PARAMS] {
        &self.params
    }

    /// The parameters, for an optimizer step or a target-network update.
    pub fn params_mut(&mut self) -> &mut [f32; PARAMS] {
        &mut self.params
    }

    /// Outputs for one input row (see [`MlpRef::predict`]).
    pub fn predict(
        &self,
        input: &[f32],
        output: &mut [f32],
        scratch: &mut [f32],
    ) -> Result<(), Error> {
        self.view().predict(input, 1, output, scratch)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Dense, Init};
    use super::*;
    use std::vec;
    use std::vec::Vec;

    /// Forward pass in f64 straight from the definition, for checking.
    fn reference_forward(shape: &MlpShape, params: &[f32], x: &[f32]) -> Vec<f64> {
        let mut v: Vec<f64> = x.iter().map(|&x| f64::from(x)).collect();
        let mut offset = 0;
        for (index, layer) in shape.layers().iter().enumerate() {
            let fan_in = shape.layer_inputs(index);
            let w = &params[offset..offset + fan_in * layer.units];
            let b = &params[offset + fan_in * layer.units..offset + (fan_in + 1) * layer.units];
            offset += (fan_in + 1) * layer.units;
            let mut z: Vec<f64> = (0..layer.units)
                .map(|j| {
                    f64::from(b[j])
                        + (0..fan_in)
                            .map(|i| v[i] * f64::from(w[i * layer.units + j]))
                            .sum::<f64>()
                })
                .collect();
            match layer.activation {
                Activation::Relu => z.iter_mut().for_each(|z| *z = z.max(0.0)),
                Activation::Tanh => z.iter_mut().for_each(|z| *z = z.tanh()),
                Activation::Linear => {}
                Activation::Sigmoid => z.iter_mut().for_each(|z| *z = 1.0 / (1.0 + (-*z).exp())),
                other => panic!("reference lacks {other:?}"),
            }
            v = z;
        }
        v
    }

    const SHAPE3: MlpShape = MlpShape::new(3)
        .dense(7, Activation::Tanh)
        .dense(5, Activation::Silu)
        .dense(4, Activation::Sigmoid);

    #[test]
    fn predict_matches_definition_and_batches_agree() {
        const SHAPE: MlpShape = MlpShape::new(4)
            .dense(64, Activation::Relu)
            .dense(24, Activation::Tanh)
            .dense(2, Activation::Linear);
        let mut rng = Rng::new(3);
        let mut params = vec![0.0; SHAPE.param_count()];
        SHAPE.init_params(&mut params, &mut rng).unwrap();
        let net = MlpRef::new(&SHAPE, &params).unwrap();
        let batch = 9;
        let x: Vec<f32> = (0..batch * 4).map(|_| rng.uniform_in(-2.0, 2.0)).collect();
        let mut out = vec![0.0; batch * 2];
        let mut scratch = vec![0.0; SHAPE.scratch_len(batch)];
        net.predict(&x, batch, &mut out, &mut scratch).unwrap();
        let mut tape = vec![0.0; SHAPE.tape_len(batch)];
        let recorded = net
            .forward_train(&x, batch, &mut tape, None)
            .unwrap()
            .to_vec();
        for s in 0..batch {
            let want = reference_forward(&SHAPE, &params, &x[s * 4..s * 4 + 4]);
            let mut one = [0.0; 2];
            let mut scratch1 = vec![0.0; SHAPE.scratch_len(1)];
            net.predict(&x[s * 4..s * 4 + 4], 1, &mut one, &mut scratch1)
                .unwrap();
            for j in 0..2 {
                assert!((f64::from(out[s * 2 + j]) - want[j]).abs() < 1e-5);
                // One row alone and the same row inside a batch: same bits.
                assert_eq!(one[j].to_bits(), out[s * 2 + j].to_bits());
                assert_eq!(recorded[s * 2 + j].to_bits(), out[s * 2 + j].to_bits());
            }
        }
    }

    /// Finite-difference check of every parameter gradient and the input
    /// gradient of a 3-layer network (tanh, silu, sigmoid) under the loss
    /// `L = Σ c_k y_k` with fixed random coefficients, over a batch of 3.
    #[test]
    fn backward_matches_finite_differences() {
        const DENSE_ONLY: MlpShape = MlpShape::new(5).dense(3, Activation::Linear);
        check_gradients(&DENSE_ONLY, 13);
        const TWO: MlpShape = MlpShape::new(3)
            .dense(4, Activation::Linear)
            .dense(2, Activation::Linear);
        check_gradients(&TWO, 14);
        check_gradients(&SHAPE3, 11);
        const WITH_SOFTMAX: MlpShape = MlpShape::new(2)
            .dense(6, Activation::LeakyRelu)
            .dense(3, Activation::Softmax);
        check_gradients(&WITH_SOFTMAX, 12);
    }

    fn check_gradients(shape: &MlpShape, seed: u64) {
        let batch = 3;
        let mut rng = Rng::new(seed);
        let mut params = vec![0.0; shape.param_count()];
        shape.init_params(&mut params, &mut rng).unwrap();
        let x: Vec<f32> = (0..batch * shape.inputs())
            .map(|_| rng.uniform_in(-1.0, 1.0))
            .collect();
        let c: Vec<f32> = (0..batch * shape.outputs())
            .map(|_| rng.uniform_in(-1.0, 1.0))
            .collect();
        let loss = |params: &[f32], x: &[f32]| -> f64 {
            let net = MlpRef::new(shape, params).unwrap();
            let mut out = vec![0.0; batch * shape.outputs()];
            let mut scratch = vec![0.0; shape.scratch_len(batch)];
            net.predict(x, batch, &mut out, &mut scratch).unwrap();
            out.iter()
                .zip(&c)
                .map(|(&y, &c)| f64::from(y) * f64::from(c))
                .sum()
        };
        let net = MlpRef::new(shape, &params).unwrap();
        let mut tape = vec![0.0; shape.tape_len(batch)];
        net.forward_train(&x, batch, &mut tape, None).unwrap();
        let mut grads = vec![0.0; shape.param_count()];
        let mut grad_x = vec![0.0; x.len()];
        net.backward(
            &x,
            batch,
            &mut tape,
            &c,
            Some(&mut grads),
            Some(&mut grad_x),
        )
        .unwrap();
        let h = 1e-3f32;
        let close = |analytic: f32, numeric: f64| {
            (f64::from(analytic) - numeric).abs() < 1e-3 + 1e-2 * numeric.abs()
        };
        for i in 0..params.len() {
            let (mut p, mut m) = (params.clone(), params.clone());
            p[i] += h;
            m[i] -= h;
            let numeric = (loss(&p, &x) - loss(&m, &x)) / f64::from(2.0 * h);
            assert!(
                close(grads[i], numeric),
                "param {i}: {} vs {numeric}",
                grads[i]
            );
        }
        for i in 0..x.len() {
            let (mut p, mut m) = (x.clone(), x.clone());
            p[i] += h;
            m[i] -= h;
            let numeric = (loss(&params, &p) - loss(&params, &m)) / f64::from(2.0 * h);
            assert!(
                close(grad_x[i], numeric),
                "input {i}: {} vs {numeric}",
                grad_x[i]
            );
        }
    }

    #[test]
    fn gradients_accumulate_and_tape_is_reusable() {
        let batch = 2;
        let mut rng = Rng::new(5);
        let mut params = vec![0.0; SHAPE3.param_count()];
        SHAPE3.init_params(&mut params, &mut rng).unwrap();
        let net = MlpRef::new(&SHAPE3, &params).unwrap();
        let x = [0.1, -0.2, 0.3, 0.5, 0.0, -0.7];
        let g = [1.0; 8];
        let mut tape = vec![0.0; SHAPE3.tape_len(batch)];
        net.forward_train(&x, batch, &mut tape, None).unwrap();
        let mut once = vec![0.0; SHAPE3.param_count()];
        net.backward(&x, batch, &mut tape, &g, Some(&mut once), None)
            .unwrap();
        let mut twice = vec![0.0; SHAPE3.param_count()];
        net.backward(&x, batch, &mut tape, &g, Some(&mut twice), None)
            .unwrap();
        net.backward(&x, batch, &mut tape, &g, Some(&mut twice), None)
            .unwrap();
        for (a, b) in once.iter().zip(&twice) {
            assert!((2.0 * a - b).abs() <= 1e-6 * (1.0 + b.abs()));
        }
    }

    #[test]
    fn dropout_masks_scale_and_backward_respects_them() {
        const DROP: MlpShape = MlpShape::new(4)
            .dense(200, Activation::Relu)
            .dropout(0.25)
            .dense(1, Activation::Linear);
        let batch = 2;
        let mut rng = Rng::new(8);
        let mut params = vec![0.0; DROP.param_count()];
        DROP.init_params(&mut params, &mut rng).unwrap();
        let net = MlpRef::new(&DROP, &params).unwrap();
        let x = [0.3, -0.1, 0.8, 0.2, -0.5, 0.4, 0.1, 0.9];
        let mut tape = vec![0.0; DROP.tape_len(batch)];
        let mut drop_rng = Rng::new(99);
        net.forward_train(&x, batch, &mut tape, Some(&mut drop_rng))
            .unwrap();
        let n = batch * 200;
        let mask = &tape[2 * n..3 * n];
        let dropped = mask.iter().filter(|&&m| m == 0.0).count();
        assert!(mask.iter().all(|&m| m == 0.0 || m == 1.0 / 0.75));
        assert!((60..140).contains(&dropped), "dropped {dropped} of {n}");
        // Gradients reach only the kept units' incoming weights.
        let mut grads = vec![0.0; DROP.param_count()];
        net.backward(&x, batch, &mut tape, &[1.0, 1.0], Some(&mut grads), None)
            .unwrap();
        let (a, mask) = (&tape[n..2 * n], &tape[2 * n..3 * n]);
        for unit in 0..200 {
            let live = (0..batch).any(|s| mask[s * 200 + unit] != 0.0 && a[s * 200 + unit] > 0.0);
            let bias_grad = grads[4 * 200 + unit];
            assert_eq!(bias_grad != 0.0, live, "unit {unit}");
        }
        // Without a generator dropout is off: the output equals predict's.
        let mut out = [0.0; 2];
        let mut scratch = vec![0.0; DROP.scratch_len(batch)];
        net.predict(&x, batch, &mut out, &mut scratch).unwrap();
        let eval = net.forward_train(&x, batch, &mut tape, None).unwrap();
        assert_eq!(eval, &out[..]);
    }

    #[test]
    fn wrong_sizes_are_refused() {
        let params = vec![0.0; SHAPE3.param_count()];
        assert!(matches!(
            MlpRef::new(&SHAPE3, &params[1..]),
            Err(Error::BufferSize { what: "params", .. })
        ));
        let net = MlpRef::new(&SHAPE3, &params).unwrap();
        let mut out = [0.0; 4];
        let mut scratch = vec![0.0; SHAPE3.scratch_len(1)];
        assert!(net.predict(&[0.0; 2], 1, &mut out, &mut scratch).is_err());
        assert!(net
            .predict(&[0.0; 3], 1, &mut out[..3], &mut scratch)
            .is_err());
        assert!(net
            .predict(&[0.0; 3], 1, &mut out, &mut scratch[1..])
            .is_err());
        let mut tape = vec![0.0; SHAPE3.tape_len(1) - 1];
        assert!(net.forward_train(&[0.0; 3], 1, &mut tape, None).is_err());
        assert_eq!(
            MlpShape::new(3).validate(),
            Err(Error::InvalidShape("no layers"))
        );
        assert!(MlpShape::new(0)
            .dense(1, Activation::Relu)
            .validate()
            .is_err());
        assert!(MlpShape::new(2)
            .dense(0, Activation::Relu)
            .validate()
            .is_err());
        assert!(MlpShape::new(2)
            .dense(3, Activation::Relu)
            .dropout(1.0)
            .validate()
            .is_err());
        assert!(MlpShape::new(2)
            .dense(3, Activation::Relu)
            .init(Init::Uniform(f32::NAN))
            .validate()
            .is_err());
        let mut shape = MlpShape::new(1);
        for _ in 0..super::super::MAX_LAYERS {
            shape.push(Dense::new(2, Activation::Relu)).unwrap();
        }
        assert!(shape.push(Dense::new(2, Activation::Relu)).is_err());
    }

    #[test]
    fn initialisers_respect_their_limits() {
        const S: MlpShape = MlpShape::new(10)
            .dense(20, Activation::Relu)
            .dense(30, Activation::Tanh)
            .dense(2, Activation::Linear)
            .init(Init::DDPG_OUTPUT);
        let mut params = vec![0.0; S.param_count()];
        S.init_params(&mut params, &mut Rng::new(1)).unwrap();
        let he = libm::sqrtf(6.0 / 10.0);
        let w1 = &params[..200];
        assert!(w1.iter().all(|w| w.abs() <= he) && w1.iter().any(|w| w.abs() > 0.9 * he));
        assert!(params[200..220].iter().all(|&b| b == 0.0));
        let xavier = libm::sqrtf(6.0 / 50.0);
        let w2 = &params[220..820];
        assert!(w2.iter().all(|w| w.abs() <= xavier) && w2.iter().any(|w| w.abs() > 0.9 * xavier));
        let out = &params[850..];
        assert_eq!(out.len(), 62);
        assert!(out.iter().all(|w| w.abs() <= 3e-3) && out.iter().any(|&w| w != 0.0));
    }

    /// A uniform limit whose interval 2·limit overflows f32 is refused (it
    /// was accepted, and `init_params` then drew for ever: every draw was
    /// infinite and rejected). The largest allowed limit draws finite
    /// weights.
    #[test]
    fn uniform_limits_whose_width_overflows_are_refused() {
        for limit in [f32::MAX, f32::MAX / 1.5, f32::INFINITY, f32::NAN, 0.0, -1.0] {
            let shape = MlpShape::new(2)
                .dense(3, Activation::Linear)
                .init(Init::Uniform(limit));
            assert!(
                matches!(shape.validate(), Err(Error::InvalidShape(_))),
                "{limit}"
            );
            let mut params = vec![0.0; shape.param_count()];
            assert!(shape.init_params(&mut params, &mut Rng::new(1)).is_err());
        }
        let widest = MlpShape::new(2)
            .dense(3, Activation::Linear)
            .init(Init::Uniform(f32::MAX / 2.0));
        let mut params = vec![0.0; widest.param_count()];
        widest.init_params(&mut params, &mut Rng::new(1)).unwrap();
        assert!(params.iter().all(|p| p.is_finite()));
    }
}
