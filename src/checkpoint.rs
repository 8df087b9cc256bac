//! Checkpoint files: magic, format version, header, bincode 2 payload, checksum.
//!
//! Layout (all integers little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `ANIMATCK` |
//! | 4 | format version ([`FORMAT_VERSION`]) |
//! | 4 | state layout version ([`STATE_VERSION`]; not in format 1, whose layout is 1) |
//! | 2 + k | kind: length, then UTF-8 text (which evolver wrote it, e.g. `ga/onemax`) |
//! | 8 | generation |
//! | 8 | best score so far (f64 bits; NaN when none) |
//! | 8 + n | payload: length, then the [`State`](crate::State) encoded by bincode 2 (serde, standard config) |
//! | 32 | BLAKE3 hash of every byte before it |
//!
//! A file is written to a temporary name in the same folder, fsynced, renamed into place, and the
//! folder is fsynced; a crash leaves either the old set of checkpoints or the new one, never a
//! half-written file under a checkpoint's name. The digest of a state ([`digest`]) is the BLAKE3
//! hash of its payload, so two runs can be compared from the shell.
//!
//! The header of any format this build knows (1 or 2) can be read without decoding the state,
//! so `animat inspect` shows every such checkpoint; decoding a state written by another layout
//! is refused with [`CheckpointError::StateLayout`] ("written by state layout N, this build
//! reads M"), never a decoder's message.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

/// The most memory a checkpoint's payload may claim while it is decoded (8 GiB): a damaged or
/// crafted length field is refused instead of allocating without bound.
pub(crate) const DECODE_LIMIT: usize = 8 << 30;

/// The 8 bytes every checkpoint starts with.
pub(crate) const MAGIC: &[u8; 8] = b"ANIMATCK";
/// The format version this build writes (it reads this one and format 1).
pub const FORMAT_VERSION: u32 = 2;

/// The layout of the [`State`](crate::State) this build writes and reads: bump it whenever the
/// encoding of a state changes (a field of `State`, or of an evolver's state).
///
/// Layout 1 held the whole statistics history; layout 2 holds only the newest generation's
/// record, so a checkpoint's size does not depend on the generation. Layout 4: PGRL's state holds
/// its curriculum stage and the iterations done in it.
pub const STATE_VERSION: u32 = 4;

/// The oldest format version this build reads.
const OLDEST_FORMAT: u32 = 1;

/// Why a checkpoint was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// The file does not start with the magic bytes.
    #[error("{}: not an animat checkpoint (wrong magic bytes)", path.display())]
    WrongMagic {
        /// The file.
        path: PathBuf,
    },
    /// The file was written by a newer (or unknown) format version.
    #[error("{}: checkpoint format version {found}, this build reads versions {OLDEST_FORMAT} to {FORMAT_VERSION}", path.display())]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        found: u32,
    },
    /// The state was written in another layout than this build's ([`STATE_VERSION`]).
    #[error("{}: written by state layout {found}, this build reads {STATE_VERSION}", path.display())]
    StateLayout {
        /// The file.
        path: PathBuf,
        /// The layout version in its header.
        found: u32,
    },
    /// The file ends before its declared contents.
    #[error("{}: truncated checkpoint ({len} bytes, {needed} needed)", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Its length.
        len: usize,
        /// The length its header declares.
        needed: usize,
    },
    /// The checksum does not match: the file is corrupted.
    #[error("{}: corrupted checkpoint (checksum mismatch)", path.display())]
    Corrupted {
        /// The file.
        path: PathBuf,
    },
    /// The checkpoint is of another kind of run.
    #[error("{}: checkpoint of a `{found}` run, expected `{expected}`", path.display())]
    Kind {
        /// The file.
        path: PathBuf,
        /// The kind in the file.
        found: String,
        /// The kind asked for.
        expected: String,
    },
    /// The payload does not decode into the expected state.
    #[error("{}: checkpoint payload does not decode: {message}", path.display())]
    Decode {
        /// The file.
        path: PathBuf,
        /// The decoder's message.
        message: String,
    },
    /// A run folder holds no usable checkpoint.
    #[error("{}: no usable checkpoint{}", dir.display(), if skipped.is_empty() { String::new() } else { format!(" ({})", skipped.join("; ")) })]
    NoneUsable {
        /// The folder searched.
        dir: PathBuf,
        /// Why each file found was skipped.
        skipped: Vec<String>,
    },
    /// Reading or writing failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// The header of a checkpoint, readable without knowing the state's type.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// The format version.
    pub version: u32,
    /// The layout version of the state in the payload (1 for a format 1 file).
    pub state_version: u32,
    /// The kind of run.
    pub kind: String,
    /// The generation the state is at.
    pub generation: u64,
    /// The best score so far (NaN when none).
    pub best: f64,
}

/// A verified checkpoint: its header and its payload bytes.
#[derive(Clone, Debug)]
pub struct Verified {
    /// The header.
    pub header: Header,
    /// The bincode payload.
    pub payload: Vec<u8>,
}

impl Verified {
    /// The digest of the payload (hex BLAKE3).
    pub fn digest(&self) -> String {
        blake3::hash(&self.payload).to_hex().to_string()
    }

    /// Decodes the payload into a state, after checking that its layout is this build's.
    pub fn decode<S: DeserializeOwned>(&self, path: &Path) -> Result<S, CheckpointError> {
        if self.header.state_version != STATE_VERSION {
            return Err(CheckpointError::StateLayout {
                path: path.to_owned(),
                found: self.header.state_version,
            });
        }
        let (s, used) = bincode::serde::decode_from_slice(
            &self.payload,
            bincode::config::standard().with_limit::<DECODE_LIMIT>(),
        )
        .map_err(|e| CheckpointError::Decode {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        if used != self.payload.len() {
            return Err(CheckpointError::Decode {
                path: path.to_owned(),
                message: format!("{} trailing bytes", self.payload.len() - used),
            });
        }
        Ok(s)
    }
}

/// Encodes a state into its payload bytes.
pub fn encode<S: Serialize>(state: &S) -> Vec<u8> {
    bincode::serde::encode_to_vec(state, bincode::config::standard())
        .expect("serde state encodes into bincode")
}

/// The digest of a state: hex BLAKE3 of its bincode encoding.
pub fn digest<S: Serialize>(state: &S) -> String {
    blake3::hash(&encode(state)).to_hex().to_string()
}

/// The complete bytes of a checkpoint file, in the format `header.version` says (1 has no
/// state layout field).
pub fn to_bytes(header: &Header, payload: &[u8]) -> Vec<u8> {
    let kind = header.kind.as_bytes();
    let mut b = Vec::with_capacity(8 + 8 + 2 + kind.len() + 24 + payload.len() + 32);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&header.version.to_le_bytes());
    if header.version >= 2 {
        b.extend_from_slice(&header.state_version.to_le_bytes());
    }
    b.extend_from_slice(&(kind.len() as u16).to_le_bytes());
    b.extend_from_slice(kind);
    b.extend_from_slice(&header.generation.to_le_bytes());
    b.extend_from_slice(&header.best.to_bits().to_le_bytes());
    b.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    b.extend_from_slice(payload);
    let h = blake3::hash(&b);
    b.extend_from_slice(h.as_bytes());
    b
}

/// Parses and verifies the bytes of a checkpoint file (`path` is for messages only).
pub fn from_bytes(path: &Path, b: &[u8]) -> Result<Verified, CheckpointError> {
    let p = || path.to_owned();
    let truncated = |needed: usize| CheckpointError::Truncated {
        path: p(),
        len: b.len(),
        needed,
    };
    if b.len() < 8 || &b[..8] != MAGIC {
        if b.len() < 8 && MAGIC.starts_with(b) {
            return Err(truncated(8));
        }
        return Err(CheckpointError::WrongMagic { path: p() });
    }
    let mut at = 8;
    let take = |at: &mut usize, n: usize| -> Result<&[u8], CheckpointError> {
        let s = b.get(*at..*at + n).ok_or_else(|| truncated(*at + n))?;
        *at += n;
        Ok(s)
    };
    let version = u32::from_le_bytes(take(&mut at, 4)?.try_into().expect("4 bytes"));
    if !(OLDEST_FORMAT..=FORMAT_VERSION).contains(&version) {
        return Err(CheckpointError::Version {
            path: p(),
            found: version,
        });
    }
    let state_version = if version >= 2 {
        u32::from_le_bytes(take(&mut at, 4)?.try_into().expect("4 bytes"))
    } else {
        1
    };
    let klen = u16::from_le_bytes(take(&mut at, 2)?.try_into().expect("2 bytes")) as usize;
    let kind = take(&mut at, klen)?.to_vec();
    let generation = u64::from_le_bytes(take(&mut at, 8)?.try_into().expect("8 bytes"));
    let best = f64::from_bits(u64::from_le_bytes(
        take(&mut at, 8)?.try_into().expect("8 bytes"),
    ));
    let plen = u64::from_le_bytes(take(&mut at, 8)?.try_into().expect("8 bytes"));
    let plen = usize::try_from(plen).map_err(|_| truncated(usize::MAX))?;
    let needed = at
        .checked_add(plen)
        .and_then(|x| x.checked_add(32))
        .ok_or_else(|| truncated(usize::MAX))?;
    if b.len() < needed {
        return Err(truncated(needed));
    }
    let payload = b[at..at + plen].to_vec();
    let sum = &b[at + plen..needed];
    if blake3::hash(&b[..at + plen]).as_bytes() != sum || b.len() != needed {
        return Err(CheckpointError::Corrupted { path: p() });
    }
    let kind = String::from_utf8(kind).map_err(|_| CheckpointError::Corrupted { path: p() })?;
    Ok(Verified {
        header: Header {
            version,
            state_version,
            kind,
            generation,
            best,
        },
        payload,
    })
}

/// Reads and verifies a checkpoint file.
pub fn read(path: &Path) -> Result<Verified, CheckpointError> {
    let b = fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_owned(),
        source,
    })?;
    from_bytes(path, &b)
}

/// Writes `bytes` to `path` atomically: temporary file, fsync, rename, fsync of the folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let io = |source| CheckpointError::Io {
        path: path.to_owned(),
        source,
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp"));
    {
        let mut f = File::create(&tmp).map_err(io)?;
        f.write_all(bytes).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    fs::rename(&tmp, path).map_err(io)?;
    if let Ok(d) = File::open(dir) {
        // Not every platform can fsync a folder; the rename itself is what matters most.
        let _ = d.sync_all();
    }
    Ok(())
}

/// The file name of the checkpoint at `generation`.
pub fn file_name(generation: u64) -> String {
    format!("ckpt-{generation:010}.bin")
}

/// The checkpoint files in `dir`, newest (highest generation) first.
pub fn list(dir: &Path) -> Result<Vec<(u64, PathBuf)>, CheckpointError> {
    let rd = match fs::read_dir(dir) {
        Ok(rd) => rd,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(source) => {
            return Err(CheckpointError::Io {
                path: dir.to_owned(),
                source,
            });
        }
    };
    let mut out = Vec::new();
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some(g) = name
            .strip_prefix("ckpt-")
            .and_then(|s| s.strip_suffix(".bin"))
            .and_then(|s| s.parse::<u64>().ok())
        {
            out.push((g, e.path()));
        }
    }
    out.sort_by(|a, b| b.cmp(a));
    Ok(out)
}

/// The newest checkpoint in `dir` that verifies, with a message for each newer one skipped.
///
/// Damaged files are reported, never deleted.
pub fn newest_good(dir: &Path) -> Result<(PathBuf, Verified, Vec<String>), CheckpointError> {
    newest_with(dir, read)
}

/// The newest checkpoint in `dir` that `open` accepts, with what `open` made of it (a verified
/// file, a decoded state) and the reason `open` gave for each newer one skipped.
pub(crate) fn newest_with<T, E: std::fmt::Display>(
    dir: &Path,
    mut open: impl FnMut(&Path) -> Result<T, E>,
) -> Result<(PathBuf, T, Vec<String>), CheckpointError> {
    let mut skipped = Vec::new();
    for (_, path) in list(dir)? {
        match open(&path) {
            Ok(v) => return Ok((path, v, skipped)),
            Err(e) => skipped.push(e.to_string()),
        }
    }
    Err(CheckpointError::NoneUsable {
        dir: dir.to_owned(),
        skipped,
    })
}

/// When a run writes checkpoints (besides at its end and on the stop signal, which it always does).
///
/// With neither `every_generations` nor `every_seconds` set, checkpoints come as often as the
/// overhead budget allows: the next is written once the time since the last is at least its
/// cost divided by `max_overhead` (1.5 % by default; measured on OneMax N = 1000 this keeps the
/// whole cost of checkpoints, page-cache effects included, under 5 % of the run), however cheap
/// its generations are.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointPolicy {
    /// Write one every this many generations (0 = not by count).
    #[serde(default)]
    pub every_generations: u64,
    /// Write one when this many seconds have passed since the last (none = not by time).
    #[serde(default)]
    pub every_seconds: Option<f64>,
    /// With no explicit interval: the largest share of the run's time checkpoints may take
    /// (0 = only at the end and on the stop signal).
    #[serde(default = "default_overhead")]
    pub max_overhead: f64,
    /// How many of the newest checkpoints to keep (at least 1).
    #[serde(default = "default_keep")]
    pub keep: usize,
}

fn default_overhead() -> f64 {
    0.015
}
fn default_keep() -> usize {
    3
}

impl Default for CheckpointPolicy {
    fn default() -> Self {
        Self {
            every_generations: 0,
            every_seconds: None,
            max_overhead: default_overhead(),
            keep: default_keep(),
        }
    }
}

impl CheckpointPolicy {
    /// Every `n` generations (and at the end), keeping `keep`.
    pub fn every(n: u64, keep: usize) -> Self {
        Self {
            every_generations: n,
            keep,
            ..Self::default()
        }
    }

    /// Whether a checkpoint is due, `generations` and `seconds` after the last one, whose
    /// writing took `last_cost` seconds (`None` before the first of this session).
    pub fn due(&self, generations: u64, seconds: f64, last_cost: Option<f64>) -> bool {
        let explicit = self.every_generations > 0 || self.every_seconds.is_some();
        if explicit {
            (self.every_generations > 0 && generations >= self.every_generations)
                || self.every_seconds.is_some_and(|s| seconds >= s)
        } else if self.max_overhead > 0.0 && generations > 0 {
            // Before the first write, assume a slow disk (10 ms).
            seconds >= last_cost.unwrap_or(0.01) / self.max_overhead
        } else {
            false
        }
    }
}

/// Deletes all but the `keep` newest checkpoints in `dir` (never the one just written).
pub(crate) fn prune(dir: &Path, keep: usize) -> Result<(), CheckpointError> {
    for (_, path) in list(dir)?.into_iter().skip(keep.max(1)) {
        fs::remove_file(&path).map_err(|source| CheckpointError::Io { path, source })?;
    }
    Ok(())
}
