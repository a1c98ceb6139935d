//! `runs.log`: finished runs, one record each, appended in the order they finish. A record
//! is its payload's length (8 bytes, little-endian), the first 8 bytes of the payload's
//! SHA-256, and the payload: `shard::encode_job`'s bytes (the condition, the replicate and
//! the run, floats as their exact bits). Each record names its own job, so their order does
//! not matter. A record cut short (the process killed while writing it) or damaged on disk
//! fails its length or hash check; it and everything after it are dropped, and those jobs
//! run again.

use std::fs::File;
use std::io::{BufReader, Read, Write};
use std::path::Path;

/// The file name.
pub const FILE: &str = "runs.log";

const HEADER: usize = 16;

/// The records of a log are longer than any run could be (a run is at most a few GB).
const MAX_RECORD: u64 = 1 << 40;

/// `payload` as one record.
pub fn frame(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&digest(payload));
    out.extend_from_slice(payload);
    out
}

fn digest(payload: &[u8]) -> [u8; 8] {
    use sha2::{Digest, Sha256};
    let full = Sha256::digest(payload);
    let mut out = [0; 8];
    out.copy_from_slice(&full[..8]);
    out
}

/// Hand every intact record's payload of the log at `path` to `each`, in file order; the
/// length of the intact part (where appending continues). A missing file is an empty log.
pub fn read(path: &Path, mut each: impl FnMut(&[u8]) -> Result<(), String>) -> Result<u64, String> {
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(format!("cannot read `{}`: {e}", path.display())),
    };
    let mut reader = BufReader::new(file);
    let mut intact = 0u64;
    while let Some(payload) = next_record(&mut reader) {
        each(&payload)?;
        intact += (HEADER + payload.len()) as u64;
    }
    Ok(intact)
}

/// The next record's payload, or None at the end or at a cut or damaged record.
fn next_record(reader: &mut impl Read) -> Option<Vec<u8>> {
    let mut header = [0u8; HEADER];
    reader.read_exact(&mut header).ok()?;
    let len = u64::from_le_bytes(header[..8].try_into().ok()?);
    if len > MAX_RECORD {
        return None;
    }
    let mut payload = Vec::new();
    reader.take(len).read_to_end(&mut payload).ok()?;
    (payload.len() as u64 == len && digest(&payload) == header[8..]).then_some(payload)
}

/// The log at `path` opened for appending after its first `intact` bytes (what follows
/// them, a cut record, is removed).
pub fn open_for_append(path: &Path, intact: u64) -> Result<File, String> {
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    file.set_len(intact)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    Ok(file)
}

/// Append one record in a single write, so that it is on its way to disk (in the
/// system's cache, which outlives the process) as soon as the run finished.
pub fn append(file: &mut File, payload: &[u8]) -> std::io::Result<()> {
    file.write_all(&frame(payload))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("swarm-log-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn payloads(path: &Path) -> (Vec<Vec<u8>>, u64) {
        let mut out = vec![];
        let intact = read(path, |p| {
            out.push(p.to_vec());
            Ok(())
        })
        .unwrap();
        (out, intact)
    }

    /// A record cut short or damaged ends the log there; appending continues after the
    /// last intact record.
    #[test]
    fn a_cut_or_damaged_record_ends_the_log() {
        let dir = scratch("cut");
        let path = dir.join(FILE);
        let mut f = open_for_append(&path, 0).unwrap();
        append(&mut f, b"first").unwrap();
        append(&mut f, b"second").unwrap();
        drop(f);
        let whole = std::fs::read(&path).unwrap();
        assert_eq!(payloads(&path).0, [b"first".to_vec(), b"second".to_vec()]);
        // Cut inside the second record.
        std::fs::write(&path, &whole[..whole.len() - 2]).unwrap();
        let (found, intact) = payloads(&path);
        assert_eq!((found.len(), intact), (1, (HEADER + 5) as u64));
        let mut f = open_for_append(&path, intact).unwrap();
        append(&mut f, b"third").unwrap();
        drop(f);
        assert_eq!(payloads(&path).0, [b"first".to_vec(), b"third".to_vec()]);
        // A flipped byte in the first record's payload.
        let mut damaged = std::fs::read(&path).unwrap();
        damaged[HEADER] ^= 1;
        std::fs::write(&path, &damaged).unwrap();
        assert_eq!(payloads(&path), (vec![], 0));
        assert_eq!(payloads(&dir.join("none")), (vec![], 0));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
