//! The byte container the workspace's checkpoint files share
//! (docs/checkpoints.md, "The container"): an 8-byte signature, a
//! little-endian `u32` format version and an FNV-1a 64-bit checksum around
//! a payload that each format encodes its own way.
//!
//! Two layouts are in use, and a [`Container`] names which one a format
//! writes, so that sealing and opening are shared while every format keeps
//! its bytes:
//!
//! ```text
//! Layout::Header  : magic | version u32 | payload length u64 | FNV-1a(payload) u64 | payload
//! Layout::Trailer : magic | version u32 | payload | FNV-1a(everything before it) u64
//! ```
//!
//! [`Container::open`] checks, in this order, the signature (as far as the
//! bytes go), the length of the fixed part, the version, the announced
//! length (header layout) and the checksum, and returns the payload or the
//! first [`ContainerError`]; it never panics, whatever the bytes.
//!
//! ```
//! use scene::container::{Container, ContainerError, Layout};
//!
//! const FORMAT: Container = Container::new(*b"EXAMPLE\n", 3, Layout::Header);
//! let bytes = FORMAT.seal(b"state");
//! assert_eq!(FORMAT.open(&bytes), Ok(&b"state"[..]));
//! assert_eq!(FORMAT.open(b"GIF89a.."), Err(ContainerError::Foreign));
//! ```

/// Where a format keeps its checksum (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// After the version: the payload's length (`u64`) and the FNV-1a of
    /// the payload (`u64`), then the payload.
    Header,
    /// After the payload: the FNV-1a of everything before it, signature
    /// and version included (`u64`); no length.
    Trailer,
}

/// One checkpoint format's container: its signature, the version it
/// writes and reads, and its [`Layout`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Container {
    /// The first 8 bytes of every file of the format.
    pub magic: [u8; 8],
    /// The format version written, and the only one read.
    pub version: u32,
    /// Where the checksum goes.
    pub layout: Layout,
}

/// Why [`Container::open`] refused bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ContainerError {
    /// The bytes do not start with the signature (bytes shorter than the
    /// signature that agree with its start are [`ContainerError::Truncated`]).
    #[error("the bytes do not start with the format's signature")]
    Foreign,
    /// Fewer bytes than the fixed part of the container.
    #[error("{len} bytes, expected at least {needed}")]
    Truncated {
        /// Bytes given.
        len: usize,
        /// Bytes of the fixed part ([`Container::fixed_len`]).
        needed: usize,
    },
    /// Another format version.
    #[error("format version {found}, expected version {expected}")]
    Version {
        /// The version in the bytes.
        found: u32,
        /// The version this container reads.
        expected: u32,
    },
    /// The payload is not as long as the header announces (header layout).
    #[error("a payload of {found} bytes, expected the {announced} the header announces")]
    Length {
        /// Payload bytes announced by the header.
        announced: u64,
        /// Payload bytes present.
        found: u64,
    },
    /// The checksum does not match the bytes.
    #[error("the checksum does not match the bytes")]
    Checksum,
}

impl Container {
    /// A container of signature `magic`, version `version`, layout `layout`.
    pub const fn new(magic: [u8; 8], version: u32, layout: Layout) -> Container {
        Container {
            magic,
            version,
            layout,
        }
    }

    /// Bytes before the payload: 28 for [`Layout::Header`], 12 for
    /// [`Layout::Trailer`].
    pub const fn head_len(&self) -> usize {
        match self.layout {
            Layout::Header => 8 + 4 + 8 + 8,
            Layout::Trailer => 8 + 4,
        }
    }

    /// Bytes of a container around an empty payload: 28 for
    /// [`Layout::Header`], 20 for [`Layout::Trailer`].
    pub const fn fixed_len(&self) -> usize {
        match self.layout {
            Layout::Header => self.head_len(),
            Layout::Trailer => self.head_len() + 8,
        }
    }

    /// The container's bytes around `payload` (module docs).
    pub fn seal(&self, payload: &[u8]) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.fixed_len() + payload.len());
        out.extend_from_slice(&self.magic);
        out.extend_from_slice(&self.version.to_le_bytes());
        match self.layout {
            Layout::Header => {
                out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
                out.extend_from_slice(&fnv1a(payload).to_le_bytes());
                out.extend_from_slice(payload);
            }
            Layout::Trailer => {
                out.extend_from_slice(payload);
                let sum = fnv1a(&out);
                out.extend_from_slice(&sum.to_le_bytes());
            }
        }
        out
    }

    /// The payload of bytes [`Container::seal`] wrote, after checking them
    /// (module docs for the order of the checks).
    pub fn open<'a>(&self, bytes: &'a [u8]) -> Result<&'a [u8], ContainerError> {
        let sig = bytes.len().min(self.magic.len());
        if bytes[..sig] != self.magic[..sig] {
            return Err(ContainerError::Foreign);
        }
        if bytes.len() < self.fixed_len() {
            return Err(ContainerError::Truncated {
                len: bytes.len(),
                needed: self.fixed_len(),
            });
        }
        let found = u32::from_le_bytes(word(bytes, 8));
        if found != self.version {
            return Err(ContainerError::Version {
                found,
                expected: self.version,
            });
        }
        match self.layout {
            Layout::Header => {
                let announced = u64::from_le_bytes(word(bytes, 12));
                let payload = &bytes[self.head_len()..];
                if announced != payload.len() as u64 {
                    return Err(ContainerError::Length {
                        announced,
                        found: payload.len() as u64,
                    });
                }
                checked(payload, u64::from_le_bytes(word(bytes, 20)))
            }
            Layout::Trailer => {
                let (sealed, sum) = bytes.split_at(bytes.len() - 8);
                checked(sealed, u64::from_le_bytes(word(sum, 0)))?;
                Ok(&sealed[self.head_len()..])
            }
        }
    }
}

/// `bytes` if their FNV-1a is `sum`.
fn checked(bytes: &[u8], sum: u64) -> Result<&[u8], ContainerError> {
    if fnv1a(bytes) == sum {
        Ok(bytes)
    } else {
        Err(ContainerError::Checksum)
    }
}

/// The `K` bytes at `at`; the caller has checked the length.
fn word<const K: usize>(bytes: &[u8], at: usize) -> [u8; K] {
    let mut w = [0; K];
    w.copy_from_slice(&bytes[at..at + K]);
    w
}

/// FNV-1a, 64 bits (Fowler, Noll and Vo; offset basis 0xcbf29ce484222325,
/// prime 0x100000001b3): a check against accidents, not tampering.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    const HEAD: Container = Container::new(*b"TESTHDR\n", 7, Layout::Header);
    const TAIL: Container = Container::new(*b"TESTTAIL", 2, Layout::Trailer);

    #[test]
    fn fnv1a_matches_the_published_vectors() {
        // The FNV test suite's values for "" and "a".
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn layouts_are_the_documented_bytes() {
        let h = HEAD.seal(b"xyz");
        assert_eq!(&h[..8], b"TESTHDR\n");
        assert_eq!(h[8..12], 7u32.to_le_bytes());
        assert_eq!(h[12..20], 3u64.to_le_bytes());
        assert_eq!(h[20..28], fnv1a(b"xyz").to_le_bytes());
        assert_eq!(&h[28..], b"xyz");
        let t = TAIL.seal(b"xyz");
        assert_eq!(&t[..8], b"TESTTAIL");
        assert_eq!(t[8..12], 2u32.to_le_bytes());
        assert_eq!(&t[12..15], b"xyz");
        assert_eq!(t[15..], fnv1a(&t[..15]).to_le_bytes());
        assert_eq!(t.len(), TAIL.fixed_len() + 3);
    }

    #[test]
    fn round_trips_in_both_layouts() {
        for c in [HEAD, TAIL] {
            for payload in [&b""[..], b"a", &[0u8, 255, 7, 0, 0, 0, 0, 0, 0, 1]] {
                assert_eq!(c.open(&c.seal(payload)), Ok(payload), "{c:?}");
            }
        }
    }

    #[test]
    fn each_fault_has_its_kind() {
        for c in [HEAD, TAIL] {
            let b = c.seal(b"payload");
            assert_eq!(
                c.open(b"PNG\x89 not ours, long enough"),
                Err(ContainerError::Foreign)
            );
            assert_eq!(c.open(b"X"), Err(ContainerError::Foreign));
            let need = c.fixed_len();
            for len in [0, 3, 8, need - 1] {
                let e = ContainerError::Truncated { len, needed: need };
                assert_eq!(c.open(&b[..len]), Err(e), "{c:?} {len}");
            }
            let mut v = b.clone();
            v[8] = 9;
            let e = ContainerError::Version {
                found: 9,
                expected: c.version,
            };
            assert_eq!(c.open(&v), Err(e));
            let mut flipped = b.clone();
            let last = flipped.len() - 1;
            flipped[last] ^= 1;
            assert_eq!(c.open(&flipped), Err(ContainerError::Checksum));
        }
        let b = HEAD.seal(b"payload");
        let short = ContainerError::Length {
            announced: 7,
            found: 6,
        };
        assert_eq!(HEAD.open(&b[..b.len() - 1]), Err(short));
        let mut long = b.clone();
        long.push(0);
        let long_e = ContainerError::Length {
            announced: 7,
            found: 8,
        };
        assert_eq!(HEAD.open(&long), Err(long_e));
        // The trailer layout has no length: a cut file fails its checksum.
        let t = TAIL.seal(b"payload");
        assert_eq!(TAIL.open(&t[..t.len() - 1]), Err(ContainerError::Checksum));
    }

    /// Every cut and every single-bit flip of a sealed file is refused (a
    /// flip in the fixed part or the payload changes the signature, the
    /// version, the length or the checksummed bytes; FNV-1a changes with
    /// any one-byte change, its multiply being odd), and nothing panics.
    #[test]
    fn every_cut_and_bit_flip_is_refused() {
        for c in [HEAD, TAIL] {
            let b = c.seal(b"a payload of some bytes");
            for len in 0..b.len() {
                assert!(c.open(&b[..len]).is_err(), "{c:?} cut at {len}");
            }
            for at in 0..b.len() {
                for bit in 0..8 {
                    let mut m = b.clone();
                    m[at] ^= 1 << bit;
                    assert!(c.open(&m).is_err(), "{c:?} byte {at} bit {bit}");
                }
            }
        }
    }

    /// Random mutations (overwritten, inserted and removed bytes, random
    /// cuts, wholly random buffers): `open` never panics, and what it
    /// accepts is a sealed file whose payload seals back to the same bytes.
    #[test]
    fn mutated_bytes_never_panic() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(0x5eed);
        // 20000 cases of at most ~80 bytes: well under a second, and every
        // kind of fault above is met thousands of times.
        for case in 0..20_000 {
            let c = if case % 2 == 0 { HEAD } else { TAIL };
            let payload: Vec<u8> = (0..rng.random_range(0..40)).map(|_| rng.random()).collect();
            let mut b = c.seal(&payload);
            match rng.random_range(0..5) {
                0 => {
                    let at = rng.random_range(0..b.len());
                    b[at] = rng.random();
                }
                1 => b.insert(rng.random_range(0..=b.len()), rng.random()),
                2 => {
                    b.remove(rng.random_range(0..b.len()));
                }
                3 => b.truncate(rng.random_range(0..=b.len())),
                _ => b = (0..rng.random_range(0..80)).map(|_| rng.random()).collect(),
            }
            if let Ok(p) = c.open(&b) {
                assert_eq!(c.seal(p), b, "case {case}");
            }
        }
    }
}
