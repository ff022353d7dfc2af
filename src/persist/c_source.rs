//! Export of a network as C source: `const` weight arrays (which a
//! microcontroller keeps in flash) and two entry points,
//! `<prefix>_predict(obs, out)` and `<prefix>_act(obs)` (the first largest
//! output, as the library's greedy action).
//!
//! The generated file is C99 (and C++17), needs only `<math.h>` (`fmaf`,
//! and `expf`/`tanhf` for those activations; link with `-lm`), has no
//! mutable state (it is reentrant) and uses two stack arrays of the widest
//! hidden layer. Weights are written as hexadecimal float literals, which
//! are exact. Each output starts from its bias and receives the products in
//! ascending input order, each by `fmaf`, exactly as the library's kernels
//! do, so linear, ReLU and leaky-ReLU networks give the library's outputs
//! bit for bit. Tanh, sigmoid, SiLU and softmax call the C library's
//! `tanhf`/`expf`, which may differ from the library's (`libm`'s) in the
//! last bit.

use core::fmt::{self, Write};

use crate::nn::{Activation, MlpRef, LEAKY_SLOPE};
use crate::Error;

/// Longest accepted prefix.
pub const MAX_PREFIX_LEN: usize = 32;

/// Checks that `prefix` is a C identifier of at most [`MAX_PREFIX_LEN`]
/// ASCII characters (a letter or `_`, then letters, digits or `_`).
pub fn check_prefix(prefix: &str) -> Result<(), Error> {
    let bytes = prefix.as_bytes();
    let first_ok = bytes
        .first()
        .is_some_and(|&c| c.is_ascii_alphabetic() || c == b'_');
    let rest_ok = bytes
        .iter()
        .all(|&c| c.is_ascii_alphanumeric() || c == b'_');
    if first_ok && rest_ok && bytes.len() <= MAX_PREFIX_LEN {
        Ok(())
    } else {
        Err(Error::InvalidConfig {
            field: "prefix",
            reason: "must be a C identifier of 1 to 32 ASCII characters",
        })
    }
}

/// Counts the bytes written to it.
struct Counter(usize);

impl Write for Counter {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.0 = self.0.checked_add(s.len()).ok_or(fmt::Error)?;
        Ok(())
    }
}

/// Bytes of the C source [`write_c_source`] writes for `net` and `prefix`.
pub fn c_source_len(net: &MlpRef<'_>, prefix: &str) -> Result<usize, Error> {
    let mut counter = Counter(0);
    write_c_source(net, prefix, &mut counter)?;
    Ok(counter.0)
}

/// Writes `v` as an exact C hexadecimal float literal (`0x1.8p+1f`).
fn hex_float<W: Write>(out: &mut W, v: f32) -> fmt::Result {
    let bits = v.to_bits();
    let sign = if bits >> 31 == 1 { "-" } else { "" };
    let exponent = (bits >> 23) & 0xff;
    // 23 mantissa bits, shifted to fill six hexadecimal digits.
    let mantissa = (bits & 0x7f_ffff) << 1;
    match exponent {
        0 if mantissa == 0 => write!(out, "{sign}0x0p+0f"),
        0 => write!(out, "{sign}0x0.{mantissa:06x}p-126f"),
        _ => {
            let e = exponent as i32 - 127;
            write!(out, "{sign}0x1.{mantissa:06x}p{e:+}f")
        }
    }
}

/// The generated C name of an activation's helper.
const fn helper(activation: Activation) -> &'static str {
    activation.name()
}

/// Writes the C source for `net` with every symbol prefixed by `prefix`
/// (see the [module documentation](self)). Refused: an invalid prefix,
/// non-finite parameters; an error of `out` is reported as
/// [`Error::BufferSize`].
///
/// ```
/// use rlcore::nn::{Activation::*, MlpRef, MlpShape};
/// const SHAPE: MlpShape = MlpShape::new(2).dense(3, Relu).dense(2, Linear);
/// let params = [0.5f32; SHAPE.param_count()];
/// let mut c = String::new();
/// rlcore::persist::c_source::write_c_source(&MlpRef::new(&SHAPE, &params)?, "policy", &mut c)?;
/// assert!(c.contains("uint32_t policy_act(const float *obs)"));
/// assert!(c.contains("0x1.000000p-1f")); // 0.5, exactly
/// # Ok::<(), rlcore::Error>(())
/// ```
pub fn write_c_source<W: Write>(net: &MlpRef<'_>, prefix: &str, out: &mut W) -> Result<(), Error> {
    check_prefix(prefix)?;
    crate::error::check_finite("params", net.params())?;
    write_all(net, prefix, out).map_err(|_| Error::BufferSize {
        what: "C source output",
        expected: 0,
        got: 0,
    })
}

fn write_all<W: Write>(net: &MlpRef<'_>, p: &str, out: &mut W) -> fmt::Result {
    let shape = net.shape();
    let upper = UpperCase(p);
    let (inputs, outputs, depth) = (shape.inputs(), shape.outputs(), shape.depth());

    writeln!(
        out,
        "/* A policy network exported by rlcore {}.",
        crate::VERSION
    )?;
    write!(out, " * Architecture: {inputs}")?;
    for layer in shape.layers() {
        write!(out, " -> {} ({})", layer.units, layer.activation.name())?;
    }
    writeln!(out, ".")?;
    writeln!(
        out,
        " * Generated; do not edit. Each output starts from its bias and adds the\n \
         * products in ascending input order with fmaf, as the library does, so\n \
         * linear, relu and leaky_relu layers reproduce its outputs bit for bit;\n \
         * tanh, sigmoid, silu and softmax use the C library's tanhf and expf.\n \
         * Compile with -ffp-contract=off; link with -lm. Reentrant: no state. */"
    )?;
    writeln!(
        out,
        "#include <math.h>\n#include <stddef.h>\n#include <stdint.h>\n"
    )?;
    writeln!(out, "#define {upper}_INPUTS {inputs}u")?;
    writeln!(out, "#define {upper}_OUTPUTS {outputs}u\n")?;
    writeln!(
        out,
        "/* Writes the {outputs} outputs for one observation of {inputs} floats. */"
    )?;
    writeln!(out, "void {p}_predict(const float *obs, float *out);")?;
    writeln!(
        out,
        "/* The index of the first largest output (the greedy action). */"
    )?;
    writeln!(out, "uint32_t {p}_act(const float *obs);\n")?;

    // Weights (inputs × units, row-major) and biases of each layer.
    let mut rest = net.params();
    for (index, layer) in shape.layers().iter().enumerate() {
        let fan_in = shape.layer_inputs(index);
        let (weights, tail) = rest.split_at(fan_in * layer.units);
        let (biases, tail) = tail.split_at(layer.units);
        rest = tail;
        writeln!(
            out,
            "static const float {p}_w{index}[{}] = {{",
            weights.len()
        )?;
        float_rows(out, weights)?;
        writeln!(
            out,
            "}};\nstatic const float {p}_b{index}[{}] = {{",
            biases.len()
        )?;
        float_rows(out, biases)?;
        writeln!(out, "}};\n")?;
    }

    writeln!(
        out,
        "static void {p}_dense(const float *x, size_t n_in, const float *w, const float *b,\n\
         \x20                     size_t n_out, float *y) {{\n\
         \x20   size_t j, k;\n\
         \x20   for (j = 0; j < n_out; ++j) {{\n\
         \x20       float acc = b[j];\n\
         \x20       for (k = 0; k < n_in; ++k) {{\n\
         \x20           acc = fmaf(x[k], w[k * n_out + j], acc);\n\
         \x20       }}\n\
         \x20       y[j] = acc;\n\
         \x20   }}\n\
         }}\n"
    )?;
    let mut used = [false; 7];
    for layer in shape.layers() {
        if let Some(slot) = used.get_mut(layer.activation as usize) {
            *slot = true;
        }
    }
    let uses = |a: Activation| used.get(a as usize).copied().unwrap_or(false);
    if uses(Activation::Sigmoid) || uses(Activation::Silu) {
        writeln!(
            out,
            "static float {p}_sigmoid1(float z) {{\n\
             \x20   float e;\n\
             \x20   if (z >= 0.0f) {{\n\
             \x20       return 1.0f / (1.0f + expf(-z));\n\
             \x20   }}\n\
             \x20   e = expf(z);\n\
             \x20   return e / (1.0f + e);\n\
             }}\n"
        )?;
    }
    for activation in [
        Activation::Relu,
        Activation::LeakyRelu,
        Activation::Silu,
        Activation::Tanh,
        Activation::Sigmoid,
        Activation::Softmax,
    ] {
        if !uses(activation) {
            continue;
        }
        let body = match activation {
            Activation::Relu => "y[i] = y[i] > 0.0f ? y[i] : 0.0f;",
            Activation::LeakyRelu => "if (y[i] <= 0.0f) {\n            y[i] *= SLOPE;\n        }",
            Activation::Silu => "y[i] *= PREFIX_sigmoid1(y[i]);",
            Activation::Tanh => "y[i] = tanhf(y[i]);",
            Activation::Sigmoid => "y[i] = PREFIX_sigmoid1(y[i]);",
            _ => "",
        };
        writeln!(
            out,
            "static void {p}_{}(float *y, size_t n) {{",
            helper(activation)
        )?;
        if activation == Activation::Softmax {
            // Shifted by the maximum so that no exponential overflows.
            writeln!(
                out,
                "    size_t i;\n\
                 \x20   float max = -HUGE_VALF, total = 0.0f, inv;\n\
                 \x20   for (i = 0; i < n; ++i) {{\n\
                 \x20       max = y[i] > max ? y[i] : max;\n\
                 \x20   }}\n\
                 \x20   for (i = 0; i < n; ++i) {{\n\
                 \x20       y[i] = expf(y[i] - max);\n\
                 \x20       total += y[i];\n\
                 \x20   }}\n\
                 \x20   inv = 1.0f / total;\n\
                 \x20   for (i = 0; i < n; ++i) {{\n\
                 \x20       y[i] *= inv;\n\
                 \x20   }}\n\
                 }}\n"
            )?;
            continue;
        }
        writeln!(out, "    size_t i;\n    for (i = 0; i < n; ++i) {{")?;
        // The placeholders keep the bodies above readable.
        for piece in Pieces(body) {
            match piece {
                Piece::Text(t) => out.write_str(t)?,
                Piece::Prefix => out.write_str(p)?,
                Piece::Slope => hex_float(out, LEAKY_SLOPE)?,
            }
        }
        writeln!(out, "\n    }}\n}}\n")?;
    }

    writeln!(out, "void {p}_predict(const float *obs, float *out) {{")?;
    let hidden_width = shape
        .layers()
        .iter()
        .take(depth - 1)
        .map(|l| l.units)
        .max()
        .unwrap_or(0);
    let buffers = ["a", "b"];
    for name in buffers.iter().take((depth - 1).min(2)) {
        writeln!(out, "    float {name}[{hidden_width}];")?;
    }
    for (index, layer) in shape.layers().iter().enumerate() {
        let x = if index == 0 {
            "obs"
        } else {
            buffers.get((index - 1) % 2).copied().unwrap_or("a")
        };
        let y = if index + 1 == depth {
            "out"
        } else {
            buffers.get(index % 2).copied().unwrap_or("a")
        };
        let fan_in = shape.layer_inputs(index);
        writeln!(
            out,
            "    {p}_dense({x}, {fan_in}, {p}_w{index}, {p}_b{index}, {}, {y});",
            layer.units
        )?;
        if layer.activation != Activation::Linear {
            writeln!(
                out,
                "    {p}_{}({y}, {});",
                helper(layer.activation),
                layer.units
            )?;
        }
    }
    writeln!(out, "}}\n")?;
    writeln!(
        out,
        "uint32_t {p}_act(const float *obs) {{\n\
         \x20   float q[{outputs}];\n\
         \x20   size_t i;\n\
         \x20   uint32_t best = 0;\n\
         \x20   {p}_predict(obs, q);\n\
         \x20   for (i = 1; i < {outputs}; ++i) {{\n\
         \x20       if (q[i] > q[best]) {{\n\
         \x20           best = (uint32_t)i;\n\
         \x20       }}\n\
         \x20   }}\n\
         \x20   return best;\n\
         }}"
    )
}

/// Eight literals per line.
fn float_rows<W: Write>(out: &mut W, values: &[f32]) -> fmt::Result {
    for row in values.chunks(8) {
        out.write_str("   ")?;
        for &v in row {
            out.write_char(' ')?;
            hex_float(out, v)?;
            out.write_char(',')?;
        }
        out.write_char('\n')?;
    }
    Ok(())
}

/// Displays an ASCII identifier in upper case.
struct UpperCase<'a>(&'a str);

impl fmt::Display for UpperCase<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in self.0.chars() {
            f.write_char(c.to_ascii_uppercase())?;
        }
        Ok(())
    }
}

/// A piece of an activation body: text, or a placeholder.
enum Piece<'a> {
    Text(&'a str),
    Prefix,
    Slope,
}

/// Splits a body at its `PREFIX` and `SLOPE` placeholders.
struct Pieces<'a>(&'a str);

impl<'a> Iterator for Pieces<'a> {
    type Item = Piece<'a>;

    fn next(&mut self) -> Option<Piece<'a>> {
        const MARKS: [(&str, Piece<'static>); 2] =
            [("PREFIX", Piece::Prefix), ("SLOPE", Piece::Slope)];
        if self.0.is_empty() {
            return None;
        }
        for (mark, piece) in MARKS {
            if let Some(rest) = self.0.strip_prefix(mark) {
                self.0 = rest;
                return Some(piece);
            }
        }
        let end = ["PREFIX", "SLOPE"]
            .iter()
            .filter_map(|m| self.0.find(m))
            .min()
            .unwrap_or(self.0.len());
        let (text, rest) = self.0.split_at(end);
        self.0 = rest;
        Some(Piece::Text(text))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::String;

    #[test]
    fn hex_floats_are_exact() {
        let cases = [
            (0.5f32, "0x1.000000p-1f"),
            (-3.0, "-0x1.800000p+1f"),
            (0.0, "0x0p+0f"),
            (-0.0, "-0x0p+0f"),
            (f32::MIN_POSITIVE, "0x1.000000p-126f"),
            (f32::from_bits(1), "0x0.000002p-126f"),
            (f32::MAX, "0x1.fffffep+127f"),
            (0.01, "0x1.47ae14p-7f"),
        ];
        for (v, want) in cases {
            let mut s = String::new();
            hex_float(&mut s, v).unwrap();
            assert_eq!(s, want);
        }
    }

    #[test]
    fn prefixes_are_c_identifiers() {
        for ok in ["policy", "_p", "p2", "A_b_9"] {
            assert!(check_prefix(ok).is_ok(), "{ok}");
        }
        for bad in ["", "2p", "a-b", "a b", "é", &"x".repeat(33)] {
            assert!(check_prefix(bad).is_err(), "{bad}");
        }
    }
}
