//! The output buffer [`Out`]: every byte goes through it and reaches the writer in chunks of
//! 64 KiB. It holds the primitives both formats use: text (strings, spaces, line ends),
//! numbers as text (every `f64` in its shortest round-trip form by `ryu`, integers by their
//! digits) and numbers as their bytes in the machine's byte order (`int`, `size_t`, `double`).

use std::io::{self, Write};

/// Formats into a buffer and hands it to the writer in large chunks.
pub(super) struct Out<W: Write> {
    w: W,
    pub(super) buf: Vec<u8>,
    floats: ryu::Buffer,
}

impl<W: Write> Out<W> {
    const CHUNK: usize = 1 << 16;

    pub(super) fn new(w: W) -> Self {
        Out { w, buf: Vec::with_capacity(Self::CHUNK + 1024), floats: ryu::Buffer::new() }
    }

    pub(super) fn str(&mut self, s: &str) {
        self.buf.extend_from_slice(s.as_bytes());
    }

    pub(super) fn space(&mut self) {
        self.buf.push(b' ');
    }

    /// Ends a line, handing the buffer over once it is large.
    pub(super) fn newline(&mut self) -> io::Result<()> {
        self.buf.push(b'\n');
        if self.buf.len() >= Self::CHUNK {
            self.w.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    pub(super) fn float(&mut self, x: f64) {
        let text = self.floats.format(x);
        self.buf.extend_from_slice(text.as_bytes());
    }

    pub(super) fn uint(&mut self, mut x: u64) {
        let mut digits = [0u8; 20];
        let mut i = digits.len();
        loop {
            i -= 1;
            digits[i] = b'0' + (x % 10) as u8;
            x /= 10;
            if x == 0 {
                break;
            }
        }
        self.buf.extend_from_slice(&digits[i..]);
    }

    pub(super) fn int(&mut self, x: i64) {
        if x < 0 {
            self.buf.push(b'-');
        }
        self.uint(x.unsigned_abs());
    }

    /// A line of space-separated integers.
    pub(super) fn ints(&mut self, xs: &[i64]) -> io::Result<()> {
        for (i, &x) in xs.iter().enumerate() {
            if i > 0 {
                self.space();
            }
            self.int(x);
        }
        self.newline()
    }

    /// A line of space-separated unsigned integers (counts and tags, which may exceed
    /// `i64::MAX`: the reader reads them as `usize`).
    pub(super) fn uints(&mut self, xs: &[u64]) -> io::Result<()> {
        for (i, &x) in xs.iter().enumerate() {
            if i > 0 {
                self.space();
            }
            self.uint(x);
        }
        self.newline()
    }

    pub(super) fn finish(mut self) -> io::Result<()> {
        self.w.write_all(&self.buf)?;
        self.w.flush()
    }

    /// Hands the buffer over once it is large (binary records end with no newline).
    pub(super) fn maybe_flush(&mut self) -> io::Result<()> {
        if self.buf.len() >= Self::CHUNK {
            self.w.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    pub(super) fn bin_int(&mut self, x: i32) {
        self.buf.extend_from_slice(&x.to_ne_bytes());
    }

    pub(super) fn bin_size(&mut self, x: usize) {
        self.buf.extend_from_slice(&(x as u64).to_ne_bytes());
    }

    pub(super) fn bin_double(&mut self, x: f64) {
        self.buf.extend_from_slice(&x.to_ne_bytes());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_shortest_and_read_back_bit_exact() {
        let mut out = Out::new(Vec::new());
        for x in [0.1, 1e-300, 5e-324, -0.0, 1.7976931348623157e308, 2.0, 1e16, 1e-7] {
            out.float(x);
            out.space();
        }
        out.int(i64::MIN);
        out.space();
        out.uint(u64::MAX);
        out.space();
        out.uint(0);
        let text = String::from_utf8(out.buf).unwrap();
        assert_eq!(
            text,
            "0.1 1e-300 5e-324 -0.0 1.7976931348623157e308 2.0 1e16 1e-7 -9223372036854775808 18446744073709551615 0"
        );
        for token in text.split(' ').take(8) {
            let x: f64 = token.parse().unwrap();
            assert_eq!(ryu::Buffer::new().format(x), token);
        }
    }
}
