//! Export of a network as C source: `const` weight arrays (which a
//! microcontroller keeps in flash) and two entry points,
//! `<prefix>_predict(obs, out)` and `<prefix>_act(obs)` (the first largest
//! output, as the library's greedy action).
//!
//! The generated file is C99 (and C++17), needs only `<math.h>` (`fmaf`,
//! and `expf`/`tanhf` for those activations; link with `-lm`), has no
//! mutable state (it is reentrant) and uses two stack arrays of the widest
//! hidden layer. Weights are written as hexadecimal float literals, which
//! are exact, in the order the kernels read them: each layer by column
//! tiles of 8 columns (then 4, 2 and 1 for the last), each tile's
//! `inputs × width` block row-major and contiguous. Each output starts from
//! its bias and receives the products in ascending input order, each by a
//! fused multiply-add rounded once, exactly as the library's kernels do, so
//! linear, ReLU and leaky-ReLU networks give the library's outputs bit for
//! bit. Tanh, sigmoid, SiLU and softmax call the C library's
//! `tanhf`/`expf`, which may differ from the library's (`libm`'s) in the
//! last bit.
//!
//! Two implementations of the layers, chosen by the preprocessor: on
//! Armv7E-M or Armv8-M/Armv8.1-M mainline with a single-precision FPU and a
//! GNU C compiler (Cortex-M4F, M7, M33, M55: `__ARM_ARCH_7EM__`,
//! `__ARM_ARCH_8M_MAIN__` or `__ARM_ARCH_8_1M_MAIN__`, `__ARM_FP & 4`,
//! `__GNUC__`), one inline-assembly
//! statement per column tile, specialised to the layer's input count: the
//! tile's accumulators (`s0…s7`) start from the biases, eight inputs at a
//! time are loaded with one `VLDM` into `s24…s31`, the tile's weights are
//! streamed by `VLDM` into `s8…s23` (two rows of eight at a time; no pointer
//! steps, since the tile is contiguous), one `VFMA.F32` per product; ReLU is
//! applied on the bits on the way out (a value stays exactly when its
//! pattern is at most +∞'s, else +0: `z > 0 ? z : 0`, NaN and −0 included).
//! About 1.2 instructions per multiply-add. Elsewhere, plain C over the
//! same layout with `fmaf` in the same order.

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
         * products in ascending input order, each by a fused multiply-add (fmaf,\n \
         * or VFMA.F32 in the Cortex-M4F/M7 assembly below), as the library does,\n \
         * so linear, relu and leaky_relu layers reproduce its outputs bit for\n \
         * bit; tanh, sigmoid, silu and softmax use the C library's tanhf and\n \
         * expf. Weights are stored by column tiles (8 columns, then 4, 2, 1),\n \
         * each tile's inputs x width block row-major. Compile with\n \
         * -ffp-contract=off; link with -lm. Reentrant: no state. */"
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

    // Weights of each layer in column tiles, each tile k-major and
    // contiguous (see `tiles`), and biases.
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
        float_rows(out, packed(weights, fan_in, layer.units))?;
        writeln!(
            out,
            "}};\nstatic const float {p}_b{index}[{}] = {{",
            biases.len()
        )?;
        float_rows(out, biases.iter().copied())?;
        writeln!(out, "}};\n")?;
    }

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
    // ReLU is fused into the Arm kernels; its C helper is the fallback's.
    for activation in [
        Activation::LeakyRelu,
        Activation::Silu,
        Activation::Tanh,
        Activation::Sigmoid,
        Activation::Softmax,
    ] {
        if uses(activation) {
            activation_helper(out, p, activation)?;
        }
    }

    writeln!(
        out,
        "#if (defined(__ARM_ARCH_7EM__) || defined(__ARM_ARCH_8M_MAIN__) || defined(__ARM_ARCH_8_1M_MAIN__)) \\\n    && defined(__ARM_FP) && (__ARM_FP & 4) && defined(__GNUC__)\n\
         /* Cortex-M4F/M7/M33/M55 (a single-precision FPU with VFMA): one column\n \
         * tile per asm statement,\n \
         * its accumulators s0-s{} start from the biases, eight inputs at a time\n \
         * in s24-s31, the weights streamed by VLDM into s8-s23, one VFMA.F32\n \
         * (fused, rounded once, as fmaf) per product, k ascending. */",
        MAX_TILE - 1
    )?;
    for (index, layer) in shape.layers().iter().enumerate() {
        arm_layer(
            out,
            p,
            index,
            shape.layer_inputs(index),
            layer.units,
            layer.activation,
        )?;
    }
    writeln!(
        out,
        "#else\n\
         /* y = b + x.W for a layer stored in column tiles, in the same order. */\n\
         static void {p}_dense(const float *x, size_t n_in, const float *w, const float *b,\n\
         \x20                     size_t n_out, float *y) {{\n\
         \x20   size_t j = 0, c, k, width;\n\
         \x20   while (j < n_out) {{\n\
         \x20       width = n_out - j >= 8 ? 8 : n_out - j >= 4 ? 4 : n_out - j >= 2 ? 2 : 1;\n\
         \x20       for (c = 0; c < width; ++c) {{\n\
         \x20           float acc = b[j + c];\n\
         \x20           for (k = 0; k < n_in; ++k) {{\n\
         \x20               acc = fmaf(x[k], w[k * width + c], acc);\n\
         \x20           }}\n\
         \x20           y[j + c] = acc;\n\
         \x20       }}\n\
         \x20       w += n_in * width;\n\
         \x20       j += width;\n\
         \x20   }}\n\
         }}\n"
    )?;
    if uses(Activation::Relu) {
        activation_helper(out, p, Activation::Relu)?;
    }
    for (index, layer) in shape.layers().iter().enumerate() {
        let fan_in = shape.layer_inputs(index);
        writeln!(
            out,
            "static void {p}_layer{index}(const float *x, float *y) {{\n    \
             {p}_dense(x, {fan_in}, {p}_w{index}, {p}_b{index}, {}, y);",
            layer.units
        )?;
        if layer.activation != Activation::Linear {
            writeln!(
                out,
                "    {p}_{}(y, {});",
                helper(layer.activation),
                layer.units
            )?;
        }
        writeln!(out, "}}\n")?;
    }
    writeln!(out, "#endif\n")?;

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
    for index in 0..depth {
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
        writeln!(out, "    {p}_layer{index}({x}, {y});")?;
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
fn float_rows<W: Write>(out: &mut W, values: impl Iterator<Item = f32>) -> fmt::Result {
    for (i, v) in values.enumerate() {
        out.write_str(if i % 8 == 0 { "   " } else { "" })?;
        out.write_char(' ')?;
        hex_float(out, v)?;
        out.write_char(',')?;
        if i % 8 == 7 {
            out.write_char('\n')?;
        }
    }
    Ok(())
}

/// Widest column tile.
const MAX_TILE: usize = 8;

/// The width of the column tile that starts with `left` columns to go:
/// 8, then 4, 2 and 1 for the last columns (the C fallback's rule too).
const fn tile_width(left: usize) -> usize {
    match left {
        MAX_TILE.. => MAX_TILE,
        4.. => 4,
        2.. => 2,
        _ => 1,
    }
}

/// The column tiles `(first column, width)` of a layer of `units` units.
fn tiles(units: usize) -> impl Iterator<Item = (usize, usize)> {
    let mut j = 0;
    core::iter::from_fn(move || {
        let width = tile_width(units.checked_sub(j).filter(|&left| left > 0)?);
        j += width;
        Some((j - width, width))
    })
}

/// The weights of a layer (`fan_in × units`, row-major) in the exported
/// order: column tile by column tile, each tile's `fan_in × width` block
/// row-major (k-major) and contiguous.
fn packed(weights: &[f32], fan_in: usize, units: usize) -> impl Iterator<Item = f32> + '_ {
    tiles(units).flat_map(move |(j, width)| {
        (0..fan_in).flat_map(move |k| {
            let row = k * units + j;
            weights.get(row..row + width).unwrap_or(&[]).iter().copied()
        })
    })
}

/// Writes the C helper `<prefix>_<name>(y, n)` of an activation.
fn activation_helper<W: Write>(out: &mut W, p: &str, activation: Activation) -> fmt::Result {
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
        return writeln!(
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
        );
    }
    writeln!(out, "    size_t i;\n    for (i = 0; i < n; ++i) {{")?;
    out.write_str("        ")?;
    // The placeholders keep the bodies above readable.
    for piece in Pieces(body) {
        match piece {
            Piece::Text(t) => out.write_str(t)?,
            Piece::Prefix => out.write_str(p)?,
            Piece::Slope => hex_float(out, LEAKY_SLOPE)?,
        }
    }
    writeln!(out, "\n    }}\n}}\n")
}

/// A register list of `count` single-precision registers from `s{first}`.
struct Regs(usize, usize);

impl fmt::Display for Regs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.1 {
            1 => write!(f, "{{s{}}}", self.0),
            n => write!(f, "{{s{}-s{}}}", self.0, self.0 + n - 1),
        }
    }
}

/// One line of an asm template.
fn asm_line<W: Write>(out: &mut W, text: fmt::Arguments<'_>) -> fmt::Result {
    writeln!(out, "            \"{text}\\n\\t\"")
}

/// The weights' registers: s8 on, rows of `width` (at most 16 registers
/// and 8 rows, so that a block of eight inputs takes whole loads).
const fn weight_rows(width: usize) -> usize {
    let rows = 16 / width;
    if rows > 8 {
        8
    } else {
        rows
    }
}

/// `count` (1 to 8) values of `k` for a tile of `width` columns: one VLDM
/// of the inputs into s24…, then VLDMs of whole weight rows into s8… and
/// one VFMA per product, `k` ascending.
fn k_steps<W: Write>(out: &mut W, width: usize, count: usize) -> fmt::Result {
    let rows = weight_rows(width);
    asm_line(out, format_args!("vldmia %[x]!, {}", Regs(24, count)))?;
    let mut first = 0;
    while first < count {
        let group = rows.min(count - first);
        asm_line(
            out,
            format_args!("vldmia %[w]!, {}", Regs(8, group * width)),
        )?;
        for r in 0..group {
            for c in 0..width {
                let (x, w) = (24 + first + r, 8 + r * width + c);
                asm_line(out, format_args!("vfma.f32 s{c}, s{x}, s{w}"))?;
            }
        }
        first += group;
    }
    Ok(())
}

/// One asm statement: a column tile of `width` columns and `fan_in`
/// inputs, from the biases at `b` to the outputs at `y` (ReLU fused on
/// the bits: a value stays when its pattern is at most +inf's, else +0, as
/// `z > 0 ? z : 0`), advancing `w`, `b` and `y`.
fn arm_tile<W: Write>(out: &mut W, width: usize, fan_in: usize, relu: bool) -> fmt::Result {
    let blocks = fan_in / 8;
    writeln!(out, "        const float *xp = x;")?;
    if blocks > 1 {
        writeln!(out, "        uint32_t n = {blocks}u;")?;
    }
    writeln!(out, "        __asm__ volatile(")?;
    asm_line(out, format_args!("vldmia %[b]!, {}", Regs(0, width)))?;
    match blocks {
        0 => {}
        1 => k_steps(out, width, 8)?,
        _ => {
            writeln!(out, "            \"1:\\n\\t\"")?;
            k_steps(out, width, 8)?;
            asm_line(out, format_args!("subs %[n], %[n], #1"))?;
            asm_line(out, format_args!("bne 1b"))?;
        }
    }
    if !fan_in.is_multiple_of(8) {
        k_steps(out, width, fan_in % 8)?;
    }
    if relu {
        for group in (0..width).step_by(4) {
            let count = (width - group).min(4);
            if count == 1 {
                asm_line(out, format_args!("vmov r0, s{group}"))?;
            }
            for pair in (0..count / 2).map(|i| 2 * i) {
                let s = group + pair;
                asm_line(
                    out,
                    format_args!("vmov r{pair}, r{}, s{s}, s{}", pair + 1, s + 1),
                )?;
            }
            for r in 0..count {
                asm_line(out, format_args!("cmp r{r}, #0x7f800000"))?;
                asm_line(out, format_args!("it hi"))?;
                asm_line(out, format_args!("movhi r{r}, #0"))?;
            }
            if count == 1 {
                asm_line(out, format_args!("str r0, [%[y]], #4"))?;
            } else {
                asm_line(out, format_args!("stmia %[y]!, {{r0-r{}}}", count - 1))?;
            }
        }
    } else {
        asm_line(out, format_args!("vstmia %[y]!, {}", Regs(0, width)))?;
    }
    write!(
        out,
        "            : [x] \"+r\"(xp), [w] \"+r\"(w), [b] \"+r\"(b), [y] \"+r\"(yp)"
    )?;
    if blocks > 1 {
        write!(out, ", [n] \"+r\"(n)")?;
    }
    write!(out, "\n            :\n            : \"cc\", \"memory\"")?;
    if relu {
        for r in 0..width.min(4) {
            write!(out, ", \"r{r}\"")?;
        }
    }
    let mut clobbered = [false; 32];
    let weights = weight_rows(width) * width;
    for (i, slot) in clobbered.iter_mut().enumerate() {
        *slot = i < width || (8..8 + weights).contains(&i) || (24..24 + fan_in.min(8)).contains(&i);
    }
    for (i, _) in clobbered.iter().enumerate().filter(|(_, &c)| c) {
        write!(out, ", \"s{i}\"")?;
    }
    writeln!(out, ");")
}

/// The Arm function `<prefix>_layer<index>(x, y)` of one layer.
fn arm_layer<W: Write>(
    out: &mut W,
    p: &str,
    index: usize,
    fan_in: usize,
    units: usize,
    activation: Activation,
) -> fmt::Result {
    writeln!(
        out,
        "static void {p}_layer{index}(const float *x, float *y) {{\n\
         \x20   const float *w = {p}_w{index};\n\
         \x20   const float *b = {p}_b{index};\n\
         \x20   float *yp = y;"
    )?;
    let relu = activation == Activation::Relu;
    let full = units / MAX_TILE;
    if full > 1 {
        writeln!(out, "    unsigned t;\n    for (t = 0; t < {full}u; ++t) {{")?;
        arm_tile(out, MAX_TILE, fan_in, relu)?;
        writeln!(out, "    }}")?;
    }
    for (j, width) in tiles(units) {
        if width == MAX_TILE && full > 1 {
            continue;
        }
        writeln!(out, "    {{ /* columns {j} to {} */", j + width - 1)?;
        arm_tile(out, width, fan_in, relu)?;
        writeln!(out, "    }}")?;
    }
    if !relu && activation != Activation::Linear {
        writeln!(out, "    {p}_{}(y, {units});", helper(activation))?;
    }
    writeln!(out, "}}\n")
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

    fn export(shape: &crate::nn::MlpShape, params: &[f32]) -> String {
        let mut c = String::new();
        write_c_source(&MlpRef::new(shape, params).unwrap(), "p", &mut c).unwrap();
        assert_eq!(
            c_source_len(&MlpRef::new(shape, params).unwrap(), "p").unwrap(),
            c.len()
        );
        c
    }

    /// The literals of the array `name` in `c`, without white space.
    fn literals<'a>(c: &'a str, name: &str) -> &'a str {
        let start = c.find(name).unwrap();
        let body = &c[start..];
        let open = body.find('{').unwrap();
        let close = body.find("};").unwrap();
        &body[open + 1..close]
    }

    #[test]
    fn weights_are_written_tile_by_tile_k_major() {
        use crate::nn::{Activation::Linear, MlpShape};
        const SHAPE: MlpShape = MlpShape::new(3).dense(11, Linear);
        // w[k][j] = 100k + j, biases 1000 + j: every value exact.
        let mut params = std::vec::Vec::new();
        for k in 0..3 {
            params.extend((0..11).map(|j| (100 * k + j) as f32));
        }
        params.extend((0..11).map(|j| (1000 + j) as f32));
        let c = export(&SHAPE, &params);
        let mut want = String::new();
        for (first, width) in [(0, 8), (8, 2), (10, 1)] {
            for k in 0..3 {
                for j in first..first + width {
                    hex_float(&mut want, (100 * k + j) as f32).unwrap();
                    want.push(',');
                }
            }
        }
        let got: String = literals(&c, "p_w0[33]").split_whitespace().collect();
        assert_eq!(got, want);
        assert_eq!(
            tiles(11).collect::<std::vec::Vec<_>>(),
            [(0, 8), (8, 2), (10, 1)]
        );
        assert_eq!(tiles(64).count(), 8);
        assert_eq!(
            tiles(15).map(|t| t.1).collect::<std::vec::Vec<_>>(),
            [8, 4, 2, 1]
        );
    }

    #[test]
    fn arm_kernels_and_portable_fallback() {
        use crate::nn::{Activation::*, MlpShape};
        // Layer 0: 20 inputs (a loop of two blocks of eight, four left),
        // tiles 8, 4, 2, 1; layer 1: 15 inputs (one block, seven left),
        // tiles 2, 1; layer 2: a loop of two 8-column tiles.
        const SHAPE: MlpShape = MlpShape::new(20)
            .dense(15, Relu)
            .dense(3, LeakyRelu)
            .dense(16, Linear);
        let params = [0.25f32; SHAPE.param_count()];
        let c = export(&SHAPE, &params);
        let arm = c.find("#if (defined(__ARM_ARCH_7EM__) || defined(__ARM_ARCH_8M_MAIN__)");
        let (arm, fallback) = (arm.unwrap(), c.find("#else").unwrap());
        let end = c.find("#endif").unwrap();
        assert!(arm < fallback && fallback < end);
        let (arm_part, c_part) = (&c[arm..fallback], &c[fallback..end]);
        assert_eq!(arm_part.matches("__asm__ volatile(").count(), 4 + 2 + 1);
        // Each statement's block body once, then what is left: the VFMAs
        // written are (8 + 4)·15 + (8 + 7)·3 + (3)·8.
        assert_eq!(
            arm_part.matches("vfma.f32").count(),
            12 * 15 + 15 * 3 + 3 * 8
        );
        assert_eq!(arm_part.matches("bne 1b").count(), 4);
        assert!(arm_part.contains("for (t = 0; t < 2u; ++t) {"));
        assert!(arm_part.contains("vldmia %[w]!, {s8-s23}"));
        assert!(arm_part.contains("vldmia %[x]!, {s24-s27}"));
        // ReLU fused on the bits in layer 0 only (r0 once per group of up
        // to four: 2 + 1 + 1 + 1); leaky ReLU by its helper.
        assert_eq!(arm_part.matches("movhi r0, #0").count(), 5);
        assert_eq!(arm_part.matches("movhi r").count(), 15);
        assert!(arm_part.contains("p_leaky_relu(y, 3);"));
        assert!(!arm_part.contains("fmaf("));
        assert!(c_part.contains("acc = fmaf(x[k], w[k * width + c], acc);"));
        assert!(c_part.contains("static void p_relu(float *y, size_t n)"));
        assert!(c_part.contains("p_dense(x, 20, p_w0, p_b0, 15, y);\n    p_relu(y, 15);"));
        assert!(
            c[end..].contains("    p_layer0(obs, a);\n    p_layer1(a, b);\n    p_layer2(b, out);")
        );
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
