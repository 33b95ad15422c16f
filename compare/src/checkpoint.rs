//! Checkpoint files: everything a run needs to go on from a sample time,
//! in one file written atomically (`docs/checkpoints.md`).
//!
//! Layout of `checkpoint.bin` (all integers little-endian):
//!
//! | bytes  | content                                                  |
//! |--------|----------------------------------------------------------|
//! | 0..8   | the signature [`MAGIC`], `b"CMPCKPT\n"`                  |
//! | 8..12  | format version, `u32` ([`FORMAT_VERSION`])               |
//! | 12..20 | payload length in bytes, `u64`                           |
//! | 20..28 | FNV-1a 64-bit hash of the payload, `u64`                 |
//! | 28..   | the payload: a [`CheckpointData`] encoded with `postcard` |
//!
//! The payload carries the scenario name, the resolved parameters as TOML
//! (seed included), the run options that shape the outputs, the engine's
//! own checkpoint bytes (`ed::Checkpoint::to_bytes`, exact: a resumed
//! engine makes the same events bit for bit) and the scenario's run state
//! (the observers' accumulated state and the CSV tables so far), itself
//! `postcard`-encoded. `postcard` writes every `f64` as its 8 bytes, so
//! nothing is rounded. The length and the hash tell a truncated or
//! damaged file from a complete one before anything is decoded; the
//! signature tells a foreign file, the version an older or newer format.
//! FNV-1a (Fowler, Noll and Vo; the 64-bit offset basis 0xcbf29ce484222325
//! and prime 0x100000001b3) is a check against accidents, not tampering.
//! The header is `scene::container`'s header layout, shared with the
//! engines' checkpoints.

use crate::error::CompareError;
use crate::output::write_atomic;
use scene::container::{Container, ContainerError, Layout};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The first 8 bytes of every checkpoint.
pub const MAGIC: [u8; 8] = *b"CMPCKPT\n";

/// The format version this build writes and reads.
pub const FORMAT_VERSION: u32 = 2;

/// The checkpoint's file name in a run's output folder.
pub const FILE_NAME: &str = "checkpoint.bin";

/// The container of the file: signature, version, length and checksum.
const CONTAINER: Container = Container::new(MAGIC, FORMAT_VERSION, Layout::Header);

const HEADER: usize = CONTAINER.head_len();

/// The checkpoint of a run's output folder.
pub fn path_in(dir: &Path) -> PathBuf {
    dir.join(FILE_NAME)
}

/// What a checkpoint holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointData {
    /// The scenario's name (`pipe-fall`).
    pub scenario: String,
    /// The version of `compare` that wrote it.
    pub compare_version: String,
    /// Every parameter of the run as TOML, the seed included.
    pub params_toml: String,
    /// The seed (also in `params_toml`; here for people reading the file
    /// with other tools and for a consistency check).
    pub seed: u64,
    /// Simulated time of the checkpoint, ms (a sample time).
    pub t_ms: f64,
    /// The checkpoint interval of the run, ms of simulated time (`None`:
    /// only the final checkpoint of an interrupted run).
    pub checkpoint_every_ms: Option<f64>,
    /// Whether the run writes VTK frames.
    pub vtk: bool,
    /// Whether the run writes extended-XYZ frames.
    pub dump: bool,
    /// The engine's checkpoint, as its own bytes.
    pub engine: Vec<u8>,
    /// The scenario's run state, `postcard`-encoded.
    pub state: Vec<u8>,
}

/// Encodes a value with `postcard`.
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, CompareError> {
    postcard::to_allocvec(value)
        .map_err(|e| CompareError::Inconsistent(format!("cannot encode the run state: {e}")))
}

/// Decodes a value encoded by [`encode`]; errors name `path`.
pub fn decode<T: for<'de> Deserialize<'de>>(bytes: &[u8], path: &Path) -> Result<T, CompareError> {
    postcard::from_bytes(bytes).map_err(|e| bad(path, format!("its content does not decode ({e})")))
}

fn bad(path: &Path, message: String) -> CompareError {
    CompareError::Checkpoint {
        path: path.to_path_buf(),
        message,
    }
}

/// A checkpoint file's bytes around `payload`: the header with its length
/// and checksum (module docs). What [`CheckpointData::to_bytes`] writes;
/// for tests that change a payload and need a file whose checksum holds,
/// so that what reads the payload, not the checksum, meets the change.
pub fn seal(payload: &[u8]) -> Vec<u8> {
    CONTAINER.seal(payload)
}

/// The payload of a checkpoint file's bytes (after the header), unchecked;
/// `None` if the file is shorter than the header.
pub fn payload(bytes: &[u8]) -> Option<&[u8]> {
    bytes.get(HEADER..)
}

/// The message for what the container refused; `path` names the file.
fn container_fault(e: ContainerError, path: &Path) -> CompareError {
    let truncated = |what: String| {
        bad(
            path,
            format!("the file is truncated ({what}); expected a complete checkpoint"),
        )
    };
    let whole = |payload: u64| payload.saturating_add(HEADER as u64);
    match e {
        ContainerError::Truncated { len, .. } => truncated(format!(
            "{len} bytes, shorter than the {HEADER}-byte header"
        )),
        ContainerError::Foreign => bad(
            path,
            "not a checkpoint of compare (it does not start with the checkpoint signature); expected a checkpoint.bin written by compare run --checkpoint-every or by an interrupted run".into(),
        ),
        ContainerError::Version { found, expected } => bad(
            path,
            format!(
                "checkpoint format version {found}, but this compare reads version {expected}; resume it with the compare that wrote it"
            ),
        ),
        ContainerError::Length { announced, found } if found < announced => {
            truncated(format!("{} of {} bytes", whole(found), whole(announced)))
        }
        ContainerError::Length { announced, found } => bad(
            path,
            format!(
                "the file has {} bytes after its end ({} bytes announced); expected a checkpoint as it was written",
                found - announced,
                whole(announced)
            ),
        ),
        ContainerError::Checksum => bad(
            path,
            "the file is damaged (its checksum does not match); expected a checkpoint as it was written".into(),
        ),
    }
}

impl CheckpointData {
    /// The file's bytes: header and payload (module docs).
    pub fn to_bytes(&self) -> Result<Vec<u8>, CompareError> {
        Ok(seal(&encode(self)?))
    }

    /// Reads the bytes of a checkpoint file; `path` names it in messages.
    /// Refuses, each with its own message, a foreign file, another format
    /// version, a truncated or overlong file and a damaged payload.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, CompareError> {
        let payload = CONTAINER
            .open(bytes)
            .map_err(|e| container_fault(e, path))?;
        decode(payload, path)
    }

    /// Writes the checkpoint into `dir` ([`FILE_NAME`]), atomically.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, CompareError> {
        let path = path_in(dir);
        write_atomic(&path, &self.to_bytes()?)?;
        Ok(path)
    }

    /// Reads the checkpoint of the output folder `dir`.
    pub fn read(dir: &Path) -> Result<Self, CompareError> {
        let path = path_in(dir);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(bad(
                    dir,
                    format!(
                        "no checkpoint {} (a run of pipe-fall, short-fall or cooling keeps one while it runs, at every --checkpoint-every T, and a final one when interrupted; a run that completed removes it)",
                        path.display()
                    ),
                ));
            }
            Err(e) => return Err(bad(&path, format!("cannot read it ({e})"))),
        };
        Self::from_bytes(&bytes, &path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> CheckpointData {
        CheckpointData {
            scenario: "pipe-fall".into(),
            compare_version: "0.1.0".into(),
            params_toml: "n = 200\nseed = 7\n".into(),
            seed: 7,
            t_ms: 1.5,
            checkpoint_every_ms: Some(0.5),
            vtk: true,
            dump: false,
            engine: vec![1, 2, 3, 255],
            // An f64 that decimal text would round: postcard keeps its bits.
            state: encode(&(0.1f64 + 0.2, f64::NAN.to_bits())).unwrap(),
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let c = sample();
        let b = c.to_bytes().unwrap();
        assert_eq!(&b[..8], b"CMPCKPT\n");
        let back = CheckpointData::from_bytes(&b, Path::new("c.bin")).unwrap();
        assert_eq!(back, c);
        let (x, nan): (f64, u64) = decode(&back.state, Path::new("c.bin")).unwrap();
        assert_eq!(x.to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(nan, f64::NAN.to_bits());
    }

    #[test]
    fn bad_files_are_refused_with_their_reason() {
        let b = sample().to_bytes().unwrap();
        let p = Path::new("run/checkpoint.bin");
        let msg = |bytes: &[u8]| {
            let e = CheckpointData::from_bytes(bytes, p).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{e}");
            e.to_string()
        };
        assert!(msg(&b[..b.len() - 1]).contains("truncated"));
        assert!(msg(&b[..20]).contains("truncated"));
        assert!(msg(b"PNG\x89 not ours").contains("not a checkpoint of compare"));
        assert!(msg(b"PNG").contains("not a checkpoint of compare"));
        assert!(msg(b"").contains("truncated (0 bytes"));
        assert!(msg(b"CMPCK").contains("truncated (5 bytes"));
        let mut longer = b.clone();
        longer.push(0);
        assert!(msg(&longer).contains("1 bytes after its end"));
        let mut flipped = b.clone();
        let last = flipped.len() - 1;
        flipped[last] ^= 1;
        assert!(msg(&flipped).contains("damaged"));
        let mut v3 = b.clone();
        v3[8] = 3;
        assert_eq!(
            msg(&v3),
            "cannot resume from run/checkpoint.bin: checkpoint format version 3, but this compare reads version 2; resume it with the compare that wrote it"
        );
    }

    #[test]
    fn missing_checkpoint_says_how_one_is_made() {
        let dir = tempfile::tempdir().unwrap();
        let e = CheckpointData::read(dir.path()).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("--checkpoint-every"), "{e}");
        sample().write(dir.path()).unwrap();
        assert_eq!(CheckpointData::read(dir.path()).unwrap(), sample());
        // A file given as the folder: bad input too, not a failed run.
        let e = CheckpointData::read(&path_in(dir.path())).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("cannot read it"), "{e}");
    }
}
