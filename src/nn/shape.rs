//! The shape of a multi-layer perceptron: sizes, activations, initialisers.

use super::{Activation, Init};
use crate::Error;

/// Most dense layers one network can have.
pub const MAX_LAYERS: usize = 8;

/// Largest number of inputs or units of one layer.
pub const MAX_WIDTH: usize = 1 << 16;

/// Largest number of parameters of one network (2²⁸, 1 GiB of `f32`).
pub const MAX_PARAMS: usize = 1 << 28;

/// One dense layer: `a = f(x·W + b)`, optionally followed by dropout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dense {
    /// Number of units (outputs).
    pub units: usize,
    /// The nonlinearity `f`.
    pub activation: Activation,
    /// How `W` and `b` are drawn.
    pub init: Init,
    /// Probability of zeroing each output during training (inverted
    /// dropout, Srivastava et al. 2014); 0 disables it.
    pub dropout: f32,
}

impl Dense {
    /// A layer with the initialiser that suits its activation (He for the
    /// ReLU family and SiLU, Xavier otherwise) and no dropout.
    pub const fn new(units: usize, activation: Activation) -> Self {
        let init = match activation {
            Activation::Relu | Activation::LeakyRelu | Activation::Silu => Init::HeUniform,
            _ => Init::XavierUniform,
        };
        Self {
            units,
            activation,
            init,
            dropout: 0.0,
        }
    }
}

const EMPTY: Dense = Dense::new(0, Activation::Linear);

/// The architecture of a multi-layer perceptron, built at compile time or
/// at run time, and every buffer size derived from it.
///
/// Parameters live in one contiguous buffer, layer after layer: the weights
/// `W` (`inputs × units`, row-major, so row `i` holds the weights leaving
/// input `i`) followed by the biases `b` (`units`).
///
/// ```
/// use rlcore::nn::{Activation::*, MlpShape};
/// const SHAPE: MlpShape = MlpShape::new(4).dense(64, Relu).dense(64, Relu).dense(2, Linear);
/// assert_eq!(SHAPE.param_count(), 4 * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2);
/// let storage = [0.0f32; SHAPE.param_count()];
/// assert_eq!(storage.len(), 4610);
/// assert!(SHAPE.validate().is_ok());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MlpShape {
    inputs: usize,
    depth: usize,
    layers: [Dense; MAX_LAYERS],
}

impl MlpShape {
    /// A network with `inputs` inputs and no layers yet.
    pub const fn new(inputs: usize) -> Self {
        Self {
            inputs,
            depth: 0,
            layers: [EMPTY; MAX_LAYERS],
        }
    }

    /// Appends a dense layer (const-friendly builder).
    ///
    /// # Panics
    /// If the network already has [`MAX_LAYERS`] layers (at compile time
    /// when used in a `const`). Use [`MlpShape::push`] for a fallible
    /// version.
    pub const fn dense(self, units: usize, activation: Activation) -> Self {
        self.layer(Dense::new(units, activation))
    }

    /// Appends a layer (const-friendly builder).
    ///
    /// # Panics
    /// If the network already has [`MAX_LAYERS`] layers.
    pub const fn layer(mut self, layer: Dense) -> Self {
        assert!(self.depth < MAX_LAYERS, "too many layers");
        self.layers[self.depth] = layer;
        self.depth += 1;
        self
    }

    /// Sets the initialiser of the last layer added.
    pub const fn init(mut self, init: Init) -> Self {
        if self.depth > 0 {
            self.layers[self.depth - 1].init = init;
        }
        self
    }

    /// Sets the dropout probability of the last layer added.
    pub const fn dropout(mut self, p: f32) -> Self {
        if self.depth > 0 {
            self.layers[self.depth - 1].dropout = p;
        }
        self
    }

    /// Appends a layer, or fails if the network already has
    /// [`MAX_LAYERS`] layers.
    pub fn push(&mut self, layer: Dense) -> Result<(), Error> {
        if self.depth >= MAX_LAYERS {
            return Err(Error::InvalidShape("more than MAX_LAYERS layers"));
        }
        self.layers[self.depth] = layer;
        self.depth += 1;
        Ok(())
    }

    /// Checks that every size is nonzero and bounded, every initialiser and
    /// dropout probability valid.
    pub fn validate(&self) -> Result<(), Error> {
        if self.inputs == 0 {
            return Err(Error::InvalidShape("zero inputs"));
        }
        if self.inputs > MAX_WIDTH {
            return Err(Error::InvalidShape("more than MAX_WIDTH inputs"));
        }
        if self.depth == 0 {
            return Err(Error::InvalidShape("no layers"));
        }
        for layer in self.layers() {
            if layer.units == 0 {
                return Err(Error::InvalidShape("a layer with zero units"));
            }
            if layer.units > MAX_WIDTH {
                return Err(Error::InvalidShape("a layer wider than MAX_WIDTH"));
            }
            if !layer.init.is_valid() {
                return Err(Error::InvalidShape(
                    "uniform init limit must be in (0, f32::MAX / 2]",
                ));
            }
            if !(0.0..1.0).contains(&layer.dropout) {
                return Err(Error::InvalidShape("dropout must be in [0, 1)"));
            }
        }
        // Counted in u64: with widths up to MAX_WIDTH one layer can have
        // more than 2^32 parameters, which `param_count` would wrap on a
        // 32-bit target before the bound is checked.
        let mut params: u64 = 0;
        for (index, layer) in self.layers().iter().enumerate() {
            params += (self.layer_inputs(index) as u64 + 1) * layer.units as u64;
        }
        if params > MAX_PARAMS as u64 {
            return Err(Error::InvalidShape("more than MAX_PARAMS parameters"));
        }
        Ok(())
    }

    /// Number of inputs.
    pub const fn inputs(&self) -> usize {
        self.inputs
    }

    /// Number of outputs (units of the last layer; 0 without layers).
    pub const fn outputs(&self) -> usize {
        if self.depth == 0 {
            0
        } else {
            self.layers[self.depth - 1].units
        }
    }

    /// Number of layers.
    pub const fn depth(&self) -> usize {
        self.depth
    }

    /// The layers, first to last.
    pub fn layers(&self) -> &[Dense] {
        &self.layers[..self.depth]
    }

    /// Inputs of layer `index` (the network's inputs for layer 0).
    pub const fn layer_inputs(&self, index: usize) -> usize {
        if index == 0 {
            self.inputs
        } else {
            self.layers[index - 1].units
        }
    }

    /// Total number of parameters (weights and biases).
    pub const fn param_count(&self) -> usize {
        let mut total = 0;
        let mut i = 0;
        while i < self.depth {
            let units = self.layers[i].units;
            total += (self.layer_inputs(i) + 1) * units;
            i += 1;
        }
        total
    }

    /// Widest vector in the network (inputs included).
    pub const fn max_width(&self) -> usize {
        let mut widest = self.inputs;
        let mut i = 0;
        while i < self.depth {
            if self.layers[i].units > widest {
                widest = self.layers[i].units;
            }
            i += 1;
        }
        widest
    }

    /// Largest weight matrix (`inputs × units`) of one layer.
    pub const fn max_weights(&self) -> usize {
        let mut largest = 0;
        let mut i = 0;
        while i < self.depth {
            let w = self.layer_inputs(i) * self.layers[i].units;
            if w > largest {
                largest = w;
            }
            i += 1;
        }
        largest
    }

    /// Length of the scratch buffer [`MlpRef::predict`](super::MlpRef::predict)
    /// needs for `batch` rows: two activation buffers used in turn.
    pub const fn scratch_len(&self, batch: usize) -> usize {
        2 * batch * self.max_width()
    }

    /// Length of the tape that [`MlpRef::forward_train`](super::MlpRef::forward_train)
    /// records and [`MlpRef::backward`](super::MlpRef::backward) reads for
    /// `batch` rows: for each layer its pre-activations and activations
    /// (and, with dropout, the mask and the dropped activations), then the
    /// backward pass's working space.
    pub const fn tape_len(&self, batch: usize) -> usize {
        self.record_len(batch) + 2 * batch * self.max_width() + self.max_weights()
    }

    /// The part of [`MlpShape::tape_len`] written by the forward pass.
    pub(crate) const fn record_len(&self, batch: usize) -> usize {
        let mut total = 0;
        let mut i = 0;
        while i < self.depth {
            total += self.layer_record_len(i, batch);
            i += 1;
        }
        total
    }

    /// Units of layer `index`.
    pub(crate) const fn units_of(&self, index: usize) -> usize {
        self.layers[index].units
    }

    /// Where the output of hidden layer `index` (after its dropout, the
    /// next layer's input) lies on the tape of a
    /// [`MlpRef::forward_train`](super::MlpRef::forward_train) over `batch`
    /// rows (`batch × units` floats from the start returned).
    pub(crate) const fn tape_output_start(&self, index: usize, batch: usize) -> usize {
        let mut offset = 0;
        let mut i = 0;
        while i < index {
            offset += self.layer_record_len(i, batch);
            i += 1;
        }
        let n = batch * self.layers[index].units;
        if self.layers[index].dropout > 0.0 {
            offset + 3 * n
        } else {
            offset + n
        }
    }

    /// Where the output of hidden layer `index` (not the last) lies in the
    /// scratch of a [`MlpRef::predict`](super::MlpRef::predict) over
    /// `batch` rows: the two halves are used in turn, the first layer
    /// writing the second.
    pub(crate) const fn scratch_output_start(&self, index: usize, batch: usize) -> usize {
        if index.is_multiple_of(2) {
            batch * self.max_width()
        } else {
            0
        }
    }

    /// Floats recorded for layer `index` over `batch` rows.
    pub(crate) const fn layer_record_len(&self, index: usize, batch: usize) -> usize {
        let layer = &self.layers[index];
        let per_buffer = batch * layer.units;
        if layer.dropout > 0.0 {
            4 * per_buffer
        } else {
            2 * per_buffer
        }
    }
}
