//! Little-endian reading and writing over byte slices, with every bound
//! checked (saved bytes come from outside).

use crate::Error;

/// Reads little-endian values from the front of a byte slice.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reader<'a> {
    rest: &'a [u8],
}

impl<'a> Reader<'a> {
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Self { rest: bytes }
    }

    /// Bytes not yet read.
    pub(crate) fn remaining(&self) -> usize {
        self.rest.len()
    }

    /// The next `len` bytes.
    pub(crate) fn take(&mut self, len: usize) -> Result<&'a [u8], Error> {
        if len > self.rest.len() {
            return Err(Error::Corrupt("truncated"));
        }
        let (head, tail) = self.rest.split_at(len);
        self.rest = tail;
        Ok(head)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], Error> {
        let mut out = [0u8; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }

    pub(crate) fn u32(&mut self) -> Result<u32, Error> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    pub(crate) fn u64(&mut self) -> Result<u64, Error> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    pub(crate) fn f32(&mut self) -> Result<f32, Error> {
        Ok(f32::from_le_bytes(self.array()?))
    }

    /// A `u32` count or size as `usize` (refused if it does not fit, which
    /// can only happen on a 16-bit target).
    pub(crate) fn size(&mut self) -> Result<usize, Error> {
        usize::try_from(self.u32()?).map_err(|_| Error::Corrupt("size does not fit usize"))
    }

    /// `count` floats as a byte slice (converted by [`read_f32s`]).
    pub(crate) fn f32_bytes(&mut self, count: usize) -> Result<&'a [u8], Error> {
        let len = count
            .checked_mul(4)
            .ok_or(Error::Corrupt("size overflows"))?;
        self.take(len)
    }

    /// Fails unless every byte was read.
    pub(crate) fn finish(&self, what: &'static str) -> Result<(), Error> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(Error::Corrupt(what))
        }
    }
}

/// Decodes little-endian floats from `bytes` (4 per float) into `out`; the
/// lengths must agree. Refuses NaN and infinities: no writer saves them.
/// `out` is written only if every check passes.
pub(crate) fn read_f32s(bytes: &[u8], out: &mut [f32]) -> Result<(), Error> {
    if bytes.len() / 4 != out.len() || !bytes.len().is_multiple_of(4) {
        return Err(Error::Corrupt("float count"));
    }
    check_f32s(bytes)?;
    for (value, chunk) in out.iter_mut().zip(bytes.chunks_exact(4)) {
        let mut word = [0u8; 4];
        word.copy_from_slice(chunk);
        *value = f32::from_le_bytes(word);
    }
    Ok(())
}

/// Checks that `bytes` decode to finite floats, without storing them.
pub(crate) fn check_f32s(bytes: &[u8]) -> Result<(), Error> {
    for chunk in bytes.chunks_exact(4) {
        let mut word = [0u8; 4];
        word.copy_from_slice(chunk);
        if !f32::from_le_bytes(word).is_finite() {
            return Err(Error::NonFinite("saved values"));
        }
    }
    Ok(())
}

/// Writes little-endian values to the front of a byte slice.
#[derive(Debug)]
pub(crate) struct Writer<'a> {
    buf: &'a mut [u8],
    pos: usize,
}

impl<'a> Writer<'a> {
    pub(crate) fn new(buf: &'a mut [u8]) -> Self {
        Self { buf, pos: 0 }
    }

    /// Bytes written so far.
    pub(crate) fn position(&self) -> usize {
        self.pos
    }

    /// The bytes written so far.
    pub(crate) fn written(&self) -> &[u8] {
        self.buf.get(..self.pos).unwrap_or(&[])
    }

    pub(crate) fn bytes(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let end = self
            .pos
            .checked_add(bytes.len())
            .ok_or(Error::Corrupt("size overflows"))?;
        let available = self.buf.len();
        let dst = self.buf.get_mut(self.pos..end).ok_or(Error::BufferSize {
            what: "output bytes",
            expected: end,
            got: available,
        })?;
        dst.copy_from_slice(bytes);
        self.pos = end;
        Ok(())
    }

    pub(crate) fn u32(&mut self, v: u32) -> Result<(), Error> {
        self.bytes(&v.to_le_bytes())
    }

    pub(crate) fn u64(&mut self, v: u64) -> Result<(), Error> {
        self.bytes(&v.to_le_bytes())
    }

    pub(crate) fn f32(&mut self, v: f32) -> Result<(), Error> {
        self.bytes(&v.to_le_bytes())
    }

    /// A `usize` that the format stores as `u32`.
    pub(crate) fn size(&mut self, v: usize) -> Result<(), Error> {
        let v = u32::try_from(v).map_err(|_| Error::InvalidConfig {
            field: "saved size",
            reason: "a count exceeds the format's 32 bits",
        })?;
        self.u32(v)
    }

    pub(crate) fn f32s(&mut self, values: &[f32]) -> Result<(), Error> {
        for &v in values {
            self.f32(v)?;
        }
        Ok(())
    }
}
