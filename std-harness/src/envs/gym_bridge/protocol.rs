//! The bridge's wire format, both directions, on the subprocess's standard
//! input and output.
//!
//! Every frame is `tag: u8, length: u32, payload` with `length` bytes of
//! payload; numbers are little-endian; a string is `length: u32` and that
//! many UTF-8 bytes. Observations travel as `f64`, which holds every value
//! of Gymnasium's float32, float64 and integer observations exactly, so the
//! bridge adds no rounding of its own.
//!
//! | request (Rust → Python) | payload |
//! |---|---|
//! | `m` make | id: string, count: u32, then per keyword argument: key: string, value tag: u8 (0 int i64, 1 float f64, 2 bool u8, 3 string, 4 None), value |
//! | `r` reset | seeded: u8, seed: u64 (`reset(seed=seed)` if seeded, `reset()` otherwise) |
//! | `s` step | a discrete action: i64 (from 0; Python adds `Discrete.start`); a box action: its f32 values |
//! | `b` bench | steps: u64 (Python times its own random-action loop) |
//! | `q` close | none; Python closes the environment and exits |
//!
//! | reply (Python → Rust) | payload |
//! |---|---|
//! | `R` ready (to make) | version: u32, Gymnasium's id: string, observation space, action space |
//! | `O` observation (to reset) | the flattened observation: f64 each |
//! | `S` stepped (to step) | reward: f64, terminated: u8, truncated: u8, observation: f64 each |
//! | `B` benched (to bench) | seconds: f64 |
//! | `E` error (to anything) | kind: u8 ([`ErrorKind`]), message: UTF-8 to the end; Python exits after it |
//!
//! A space is `kind: u8` then, for `Discrete` (kind 0), `n: i64, start:
//! i64`; for `Box` (kind 1), `ndim: u32`, `ndim` × `u32` shape, low and high
//! as `size` × `f64` each (flattened, C order), dtype: string.

use super::spec::{GymSpec, KwValue};
use crate::envs::Space;

/// The version `gym_bridge.py` announces; the two ends ship together, so a
/// mismatch means a stale script or binary.
pub const PROTOCOL_VERSION: u32 = 1;

/// Bytes of a frame header: tag and payload length.
pub const HEADER_LEN: usize = 5;

/// Request tags.
pub mod request {
    /// Build the environment.
    pub const MAKE: u8 = b'm';
    /// `env.reset(seed=...)`.
    pub const RESET: u8 = b'r';
    /// `env.step(action)`.
    pub const STEP: u8 = b's';
    /// Time Gymnasium's own loop.
    pub const BENCH: u8 = b'b';
    /// Close and exit.
    pub const CLOSE: u8 = b'q';
}

/// Reply tags.
pub mod reply {
    /// The environment is built; its spaces follow.
    pub const READY: u8 = b'R';
    /// A reset's observation.
    pub const OBS: u8 = b'O';
    /// A step's reward, flags and observation.
    pub const STEPPED: u8 = b'S';
    /// Seconds of a bench loop.
    pub const BENCHED: u8 = b'B';
    /// Something failed on the Python side.
    pub const ERROR: u8 = b'E';
}

/// What failed on the Python side, as its error frame numbers it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// numpy, Gymnasium, or an environment's extra (Box2D, ...) is missing.
    MissingPackage,
    /// Gymnasium has no environment of that id (ale-py missing, for Atari).
    UnknownEnv,
    /// `gymnasium.make` raised.
    MakeFailed,
    /// A space other than `Discrete` or `Box`.
    UnsupportedSpace,
    /// `reset` or `step` raised.
    EnvException,
    /// A frame the other end did not expect.
    Protocol,
}

impl ErrorKind {
    fn from_wire(code: u8) -> Option<Self> {
        Some(match code {
            1 => ErrorKind::MissingPackage,
            2 => ErrorKind::UnknownEnv,
            3 => ErrorKind::MakeFailed,
            4 => ErrorKind::UnsupportedSpace,
            5 => ErrorKind::EnvException,
            6 => ErrorKind::Protocol,
            _ => return None,
        })
    }
}

/// Starts a frame in `buf` (cleared first); [`finish_frame`] fills in the
/// length once the payload is written.
pub fn begin_frame(buf: &mut Vec<u8>, tag: u8) {
    buf.clear();
    buf.push(tag);
    buf.extend_from_slice(&[0; 4]);
}

/// Writes the payload length of the frame `buf` holds into its header.
pub fn finish_frame(buf: &mut [u8]) -> Result<(), String> {
    let payload = buf.len() - HEADER_LEN;
    let length = u32::try_from(payload).map_err(|_| format!("frame of {payload} bytes"))?;
    buf[1..HEADER_LEN].copy_from_slice(&length.to_le_bytes());
    Ok(())
}

fn put_string(buf: &mut Vec<u8>, s: &str) {
    // Keys, ids and values come from a command line: far below 4 GiB.
    buf.extend_from_slice(&(s.len() as u32).to_le_bytes());
    buf.extend_from_slice(s.as_bytes());
}

/// The make request for `spec`.
pub fn make_request(buf: &mut Vec<u8>, spec: &GymSpec) -> Result<(), String> {
    begin_frame(buf, request::MAKE);
    put_string(buf, &spec.id);
    buf.extend_from_slice(&(spec.kwargs.len() as u32).to_le_bytes());
    for (key, value) in &spec.kwargs {
        put_string(buf, key);
        match value {
            KwValue::Int(v) => {
                buf.push(0);
                buf.extend_from_slice(&v.to_le_bytes());
            }
            KwValue::Float(v) => {
                buf.push(1);
                buf.extend_from_slice(&v.to_le_bytes());
            }
            KwValue::Bool(v) => {
                buf.push(2);
                buf.push(u8::from(*v));
            }
            KwValue::Str(v) => {
                buf.push(3);
                put_string(buf, v);
            }
            KwValue::None => buf.push(4),
        }
    }
    finish_frame(buf)
}

/// The reset request.
pub fn reset_request(buf: &mut Vec<u8>, seed: Option<u64>) -> Result<(), String> {
    begin_frame(buf, request::RESET);
    buf.push(u8::from(seed.is_some()));
    buf.extend_from_slice(&seed.unwrap_or(0).to_le_bytes());
    finish_frame(buf)
}

/// The step request for a discrete action.
pub fn discrete_step_request(buf: &mut Vec<u8>, action: usize) -> Result<(), String> {
    begin_frame(buf, request::STEP);
    buf.extend_from_slice(&(action as i64).to_le_bytes());
    finish_frame(buf)
}

/// The step request for a box action.
pub fn continuous_step_request(buf: &mut Vec<u8>, action: &[f32]) -> Result<(), String> {
    begin_frame(buf, request::STEP);
    for a in action {
        buf.extend_from_slice(&a.to_le_bytes());
    }
    finish_frame(buf)
}

/// The bench request.
pub fn bench_request(buf: &mut Vec<u8>, steps: u64) -> Result<(), String> {
    begin_frame(buf, request::BENCH);
    buf.extend_from_slice(&steps.to_le_bytes());
    finish_frame(buf)
}

/// The close request.
pub fn close_request(buf: &mut Vec<u8>) -> Result<(), String> {
    begin_frame(buf, request::CLOSE);
    finish_frame(buf)
}

/// Reads little-endian values off a payload, failing on a short one.
pub struct Cursor<'a> {
    bytes: &'a [u8],
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Cursor { bytes }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.bytes.len() < n {
            return Err(format!(
                "payload ends early: {n} bytes wanted, {} left",
                self.bytes.len()
            ));
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut out = [0; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }

    /// One byte.
    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.array::<1>()?[0])
    }

    /// A u32.
    pub fn u32(&mut self) -> Result<u32, String> {
        self.array().map(u32::from_le_bytes)
    }

    /// An i64.
    pub fn i64(&mut self) -> Result<i64, String> {
        self.array().map(i64::from_le_bytes)
    }

    /// An f64.
    pub fn f64(&mut self) -> Result<f64, String> {
        self.array().map(f64::from_le_bytes)
    }

    /// A length-prefixed UTF-8 string.
    pub fn string(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|e| format!("string: {e}"))
    }

    /// Fills `out` with f64s and requires the payload to end there.
    pub fn f64s_to_end(&mut self, out: &mut [f64]) -> Result<(), String> {
        if self.bytes.len() != out.len() * 8 {
            return Err(format!(
                "observation of {} bytes, {} values expected",
                self.bytes.len(),
                out.len()
            ));
        }
        for (o, chunk) in out.iter_mut().zip(self.bytes.chunks_exact(8)) {
            let mut b = [0; 8];
            b.copy_from_slice(chunk);
            *o = f64::from_le_bytes(b);
        }
        self.bytes = &[];
        Ok(())
    }
}

/// A space as the ready frame describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct WireSpace {
    /// The space, flattened to [`Space`]'s vector form.
    pub space: Space,
    /// Gymnasium's shape (empty for `Discrete`).
    pub shape: Vec<usize>,
    /// numpy's dtype name (`int64` for `Discrete`).
    pub dtype: String,
}

fn space(cursor: &mut Cursor<'_>) -> Result<WireSpace, String> {
    match cursor.u8()? {
        0 => {
            let n = cursor.i64()?;
            let _start = cursor.i64()?;
            let n = usize::try_from(n).map_err(|_| format!("Discrete({n})"))?;
            Ok(WireSpace {
                space: Space::Discrete { n },
                shape: Vec::new(),
                dtype: "int64".into(),
            })
        }
        1 => {
            let ndim = cursor.u32()? as usize;
            let mut shape = Vec::with_capacity(ndim);
            for _ in 0..ndim {
                shape.push(cursor.u32()? as usize);
            }
            let size: usize = shape.iter().product();
            let mut low = vec![0.0; size];
            let mut high = vec![0.0; size];
            for v in low.iter_mut().chain(high.iter_mut()) {
                *v = cursor.f64()?;
            }
            let dtype = cursor.string()?;
            Ok(WireSpace {
                space: Space::Box { low, high },
                shape,
                dtype,
            })
        }
        kind => Err(format!("unknown space kind {kind}")),
    }
}

/// What the ready frame says.
#[derive(Clone, Debug, PartialEq)]
pub struct Ready {
    /// Gymnasium's id of the environment made (`env.spec.id`).
    pub gym_id: String,
    /// The observation space.
    pub observation: WireSpace,
    /// The action space.
    pub action: WireSpace,
}

/// Parses a ready payload.
pub fn parse_ready(payload: &[u8]) -> Result<Ready, String> {
    let mut cursor = Cursor::new(payload);
    let version = cursor.u32()?;
    if version != PROTOCOL_VERSION {
        return Err(format!(
            "gym_bridge.py speaks protocol {version}, this binary {PROTOCOL_VERSION}"
        ));
    }
    Ok(Ready {
        gym_id: cursor.string()?,
        observation: space(&mut cursor)?,
        action: space(&mut cursor)?,
    })
}

/// Parses an error payload into its kind and message.
pub fn parse_error(payload: &[u8]) -> (Option<ErrorKind>, String) {
    match payload.split_first() {
        Some((&code, message)) => (
            ErrorKind::from_wire(code),
            String::from_utf8_lossy(message).trim_end().to_string(),
        ),
        None => (None, String::new()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_carry_their_payload_length() {
        let mut buf = Vec::new();
        reset_request(&mut buf, Some(7)).unwrap();
        assert_eq!(buf[0], request::RESET);
        assert_eq!(u32::from_le_bytes([buf[1], buf[2], buf[3], buf[4]]), 9);
        assert_eq!(&buf[5..], &[1, 7, 0, 0, 0, 0, 0, 0, 0]);
        discrete_step_request(&mut buf, 3).unwrap();
        assert_eq!(buf.len(), HEADER_LEN + 8);
        assert_eq!(buf[0], request::STEP);
    }

    #[test]
    fn make_request_encodes_every_value_kind() {
        let spec = GymSpec::parse("gym:X-v0,a=1,b=2.5,c=true,d=ram,e=None").unwrap();
        let mut buf = Vec::new();
        make_request(&mut buf, &spec).unwrap();
        let mut c = Cursor::new(&buf[HEADER_LEN..]);
        assert_eq!(c.string().unwrap(), "X-v0");
        assert_eq!(c.u32().unwrap(), 5);
        assert_eq!((c.string().unwrap(), c.u8().unwrap()), ("a".into(), 0));
        assert_eq!(c.i64().unwrap(), 1);
        assert_eq!((c.string().unwrap(), c.u8().unwrap()), ("b".into(), 1));
        assert_eq!(c.f64().unwrap(), 2.5);
        assert_eq!((c.string().unwrap(), c.u8().unwrap()), ("c".into(), 2));
        assert_eq!(c.u8().unwrap(), 1);
        assert_eq!((c.string().unwrap(), c.u8().unwrap()), ("d".into(), 3));
        assert_eq!(c.string().unwrap(), "ram");
        assert_eq!((c.string().unwrap(), c.u8().unwrap()), ("e".into(), 4));
        assert!(c.u8().is_err(), "nothing after the last value");
    }

    #[test]
    fn ready_frames_parse_and_short_ones_fail() {
        let mut p = Vec::new();
        p.extend_from_slice(&PROTOCOL_VERSION.to_le_bytes());
        put_string(&mut p, "Breakout-v0");
        p.push(1);
        p.extend_from_slice(&1u32.to_le_bytes());
        p.extend_from_slice(&2u32.to_le_bytes());
        for v in [0.0f64, 0.0, 255.0, 255.0] {
            p.extend_from_slice(&v.to_le_bytes());
        }
        put_string(&mut p, "uint8");
        p.push(0);
        p.extend_from_slice(&4i64.to_le_bytes());
        p.extend_from_slice(&0i64.to_le_bytes());
        let ready = parse_ready(&p).unwrap();
        assert_eq!(ready.gym_id, "Breakout-v0");
        assert_eq!(
            ready.observation.space,
            Space::Box {
                low: vec![0.0; 2],
                high: vec![255.0; 2]
            }
        );
        assert_eq!(ready.observation.dtype, "uint8");
        assert_eq!(ready.action.space, Space::Discrete { n: 4 });
        assert!(parse_ready(&p[..p.len() - 1]).is_err());
        p[0] = 9;
        assert!(parse_ready(&p).unwrap_err().contains("protocol 9"));
    }

    #[test]
    fn error_payloads_name_their_kind() {
        let (kind, message) = parse_error(b"\x02no such env\n");
        assert_eq!(kind, Some(ErrorKind::UnknownEnv));
        assert_eq!(message, "no such env");
        assert_eq!(parse_error(b"\x63?").0, None);
    }
}
