//! Exact checkpoints of the spring-dashpot engine (docs/dem.md,
//! "Checkpoints").
//!
//! A [`Checkpoint`] holds the engine's whole state as bytes: every disk's
//! position, velocity and spin, the forces and the intermediate velocities
//! velocity Verlet carries from one step to the next, the Verlet list with
//! every contact's history (tangential spring, edge forces, running impulse
//! and work), the displacements since the last detection (which decide when
//! the next one runs), the walls and wall disks, the materials in force,
//! time, counters and parameters. A run resumed from it takes the same steps
//! bit for bit as the uninterrupted run.
//!
//! rapier's collision world is not saved: it only ever answers "which pairs
//! are closer than the skin", a geometric question whose answer does not
//! depend on its history, and the engine sorts that answer into a canonical
//! order before it reaches the forces. A resumed engine builds a fresh
//! rapier world; the next detection returns the same touching pairs.
//!
//! Format (version 2; version 1 lacked the tangential mapping among the
//! parameters): the magic `GRDEMCKP`, the format version as a
//! little-endian `u32`, the payload, and an FNV-1a 64-bit hash of everything
//! before it (little-endian `u64`). Integers are little-endian, `f64` values
//! their raw IEEE bits, booleans one byte (0 or 1), lengths `u64`, strings
//! UTF-8 after their length. Decoding checks every length against the bytes
//! left, every index against what it indexes, and returns
//! [`DemError::Checkpoint`] on any mismatch; it never panics.

use crate::DemError;
use scene::container::{Container, ContainerError, Layout};
use scene::Vec2;
use serde::{Deserialize, Serialize};

/// The container: magic `GRDEMCKP`, format version 2 (the one this crate
/// writes and reads), the payload and the trailing hash
/// (`scene::container`, trailer layout).
const CONTAINER: Container = Container::new(*b"GRDEMCKP", 2, Layout::Trailer);

/// The complete state of a spring-dashpot [`crate::Engine`], from
/// [`crate::Engine::checkpoint`]; [`crate::Engine::from_checkpoint`] resumes
/// it. Opaque: its only views are its bytes ([`Checkpoint::to_bytes`]) and
/// its time. A `Checkpoint` always holds bytes that decode: every way to
/// build one ([`Checkpoint::from_bytes`], serde) checks them first.
#[derive(Clone, Serialize, Deserialize)]
#[serde(try_from = "Vec<u8>", into = "Vec<u8>")]
pub struct Checkpoint {
    bytes: Vec<u8>,
    /// The saved time, s (read from the bytes).
    time: f64,
}

/// Two checkpoints are equal when their bytes are.
impl PartialEq for Checkpoint {
    fn eq(&self, other: &Self) -> bool {
        self.bytes == other.bytes
    }
}

impl Eq for Checkpoint {}

impl std::fmt::Debug for Checkpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Checkpoint")
            .field("bytes", &self.bytes.len())
            .field("time", &self.time)
            .finish()
    }
}

impl Checkpoint {
    /// Wraps bytes the engine has just written.
    pub(crate) fn from_encoded(bytes: Vec<u8>, time: f64) -> Self {
        Self { bytes, time }
    }

    /// The bytes, to be written to a file.
    pub fn to_bytes(&self) -> Vec<u8> {
        self.bytes.clone()
    }

    /// Reads bytes written by [`Checkpoint::to_bytes`]. Checks the header,
    /// the format version, the hash and the whole payload (it is decoded
    /// once); anything else is a [`DemError::Checkpoint`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, DemError> {
        let engine = crate::Engine::decode(bytes)?;
        Ok(Self {
            bytes: bytes.to_vec(),
            time: engine.time(),
        })
    }

    /// Simulated time of the saved state, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The bytes, borrowed.
    pub(crate) fn bytes(&self) -> &[u8] {
        &self.bytes
    }
}

impl TryFrom<Vec<u8>> for Checkpoint {
    type Error = DemError;
    fn try_from(bytes: Vec<u8>) -> Result<Self, DemError> {
        Checkpoint::from_bytes(&bytes)
    }
}

impl From<Checkpoint> for Vec<u8> {
    fn from(c: Checkpoint) -> Vec<u8> {
        c.bytes
    }
}

fn bad(problem: impl Into<String>, expected: &'static str) -> DemError {
    DemError::Checkpoint {
        problem: problem.into(),
        expected,
    }
}

/// The message for what the container refused; bytes shorter than the
/// magic cannot show it, so they are foreign too.
fn container_fault(e: ContainerError) -> DemError {
    match e {
        ContainerError::Foreign | ContainerError::Truncated { len: 0..=7, .. } => bad(
            "the bytes do not start with the magic header",
            "a DEM checkpoint written by Checkpoint::to_bytes (header GRDEMCKP)",
        ),
        ContainerError::Truncated { len, .. } => bad(
            format!("only {len} bytes"),
            "at least a header, a version and a hash (20 bytes)",
        ),
        ContainerError::Version { found, .. } => bad(
            format!("format version {found}"),
            "format version 2 (the one this build reads)",
        ),
        // The trailer layout has no length field: a wrong length shows as
        // a wrong hash.
        ContainerError::Length { .. } | ContainerError::Checksum => bad(
            "the hash does not match the contents (truncated or corrupted bytes)",
            "the bytes exactly as Checkpoint::to_bytes wrote them",
        ),
    }
}

/// Little-endian writer of the payload.
pub(crate) struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    /// An empty payload.
    pub(crate) fn new() -> Self {
        Self {
            buf: Vec::with_capacity(4096),
        }
    }

    /// The payload sealed in its container (header and hash).
    pub(crate) fn finish(self) -> Vec<u8> {
        CONTAINER.seal(&self.buf)
    }

    pub(crate) fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    pub(crate) fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub(crate) fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub(crate) fn usize(&mut self, v: usize) {
        self.u64(v as u64);
    }

    pub(crate) fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }

    pub(crate) fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }

    pub(crate) fn vec2(&mut self, v: Vec2) {
        self.f64(v.x);
        self.f64(v.y);
    }

    pub(crate) fn str(&mut self, s: &str) {
        self.usize(s.len());
        self.buf.extend_from_slice(s.as_bytes());
    }

    pub(crate) fn f64s(&mut self, v: &[f64]) {
        self.usize(v.len());
        for &x in v {
            self.f64(x);
        }
    }
}

/// Checked reader of the payload.
pub(crate) struct Reader<'a> {
    buf: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// Checks magic, version and hash; the reader then stands at the
    /// payload's start.
    pub(crate) fn new(bytes: &'a [u8]) -> Result<Self, DemError> {
        let buf = CONTAINER.open(bytes).map_err(container_fault)?;
        Ok(Self { buf, at: 0 })
    }

    /// Checks that the whole payload was read.
    pub(crate) fn end(&self) -> Result<(), DemError> {
        if self.at == self.buf.len() {
            Ok(())
        } else {
            Err(bad(
                format!("{} bytes left after the state", self.buf.len() - self.at),
                "nothing after the state",
            ))
        }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], DemError> {
        if self.buf.len() - self.at < n {
            return Err(bad(
                format!("the payload ends inside {what}"),
                "a complete state",
            ));
        }
        let s = &self.buf[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }

    pub(crate) fn u8(&mut self, what: &str) -> Result<u8, DemError> {
        Ok(self.take(1, what)?[0])
    }

    pub(crate) fn u32(&mut self, what: &str) -> Result<u32, DemError> {
        let mut b = [0u8; 4];
        b.copy_from_slice(self.take(4, what)?);
        Ok(u32::from_le_bytes(b))
    }

    pub(crate) fn u64(&mut self, what: &str) -> Result<u64, DemError> {
        let mut b = [0u8; 8];
        b.copy_from_slice(self.take(8, what)?);
        Ok(u64::from_le_bytes(b))
    }

    pub(crate) fn f64(&mut self, what: &str) -> Result<f64, DemError> {
        Ok(f64::from_bits(self.u64(what)?))
    }

    pub(crate) fn bool(&mut self, what: &str) -> Result<bool, DemError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(bad(format!("{what} is the byte {b}"), "a boolean (0 or 1)")),
        }
    }

    pub(crate) fn vec2(&mut self, what: &str) -> Result<Vec2, DemError> {
        Ok(Vec2::new(self.f64(what)?, self.f64(what)?))
    }

    /// An index below `count`.
    pub(crate) fn index(&mut self, count: usize, what: &str) -> Result<usize, DemError> {
        let v = self.u64(what)?;
        if v >= count as u64 {
            return Err(bad(
                format!("{what} is {v}, with only {count} of them"),
                "an index in range",
            ));
        }
        Ok(v as usize)
    }

    /// A length whose elements take at least `elem` bytes each: checked
    /// against the bytes left before anything is allocated.
    pub(crate) fn len(&mut self, elem: usize, what: &str) -> Result<usize, DemError> {
        let v = self.u64(what)?;
        let left = (self.buf.len() - self.at) as u64;
        if v.saturating_mul(elem.max(1) as u64) > left {
            return Err(bad(
                format!("{what} gives {v} entries but only {left} bytes are left"),
                "a length that fits in the payload",
            ));
        }
        Ok(v as usize)
    }

    /// A length that must equal `n`.
    pub(crate) fn len_eq(&mut self, n: usize, elem: usize, what: &str) -> Result<(), DemError> {
        let v = self.len(elem, what)?;
        if v != n {
            return Err(bad(
                format!("{what} has {v} entries, not {n}"),
                "one entry per disk (or per wall)",
            ));
        }
        Ok(())
    }

    pub(crate) fn str(&mut self, what: &str) -> Result<String, DemError> {
        let n = self.len(1, what)?;
        let b = self.take(n, what)?;
        String::from_utf8(b.to_vec()).map_err(|_| bad(format!("{what} is not UTF-8"), "UTF-8 text"))
    }

    pub(crate) fn f64s(&mut self, n: usize, what: &str) -> Result<Vec<f64>, DemError> {
        self.len_eq(n, 8, what)?;
        (0..n).map(|_| self.f64(what)).collect()
    }

    pub(crate) fn vec2s(&mut self, n: usize, what: &str) -> Result<Vec<Vec2>, DemError> {
        self.len_eq(n, 16, what)?;
        (0..n).map(|_| self.vec2(what)).collect()
    }
}

/// The error for a decoded value that cannot be right.
pub(crate) fn invalid(problem: impl Into<String>, expected: &'static str) -> DemError {
    bad(problem, expected)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writer_and_reader_agree() {
        let mut w = Writer::new();
        w.u8(7);
        w.u32(0xdead_beef);
        w.f64(-0.0);
        w.f64(f64::from_bits(0x7ff8_0000_0000_0001));
        w.bool(true);
        w.vec2(Vec2::new(1.5, -2.25));
        w.str("left wall");
        w.f64s(&[1.0, 2.0]);
        let bytes = w.finish();
        let mut r = Reader::new(&bytes).unwrap();
        assert_eq!(r.u8("a").unwrap(), 7);
        assert_eq!(r.u32("b").unwrap(), 0xdead_beef);
        assert_eq!(r.f64("c").unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.f64("d").unwrap().to_bits(), 0x7ff8_0000_0000_0001);
        assert!(r.bool("e").unwrap());
        assert_eq!(r.vec2("f").unwrap(), Vec2::new(1.5, -2.25));
        assert_eq!(r.str("g").unwrap(), "left wall");
        assert_eq!(r.f64s(2, "h").unwrap(), vec![1.0, 2.0]);
        r.end().unwrap();
    }

    #[test]
    fn huge_lengths_are_refused_before_allocating() {
        let mut w = Writer::new();
        w.u64(u64::MAX);
        let bytes = w.finish();
        let mut r = Reader::new(&bytes).unwrap();
        let e = r.len(8, "the disk count").unwrap_err();
        assert!(e.to_string().contains("the disk count gives"), "{e}");
    }
}
