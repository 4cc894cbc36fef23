//! Files on disk (native only): atomic writes, so that a failure never leaves a half-written file,
//! and size-limited reads, so that nothing is allocated from a file larger than it may be. Errors
//! name the path ([`Error::Io`]).

use std::io::Write;
use std::path::Path;

use crate::error::Error;

/// Writes `bytes` to `path` through a temporary file beside it and a rename.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| Error::io("write", path, &e))
}

/// Creates a folder and its parents.
pub fn create_dir_all(path: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(path).map_err(|e| Error::io("create", path, &e))
}

/// Reads a UTF-8 text file of at most `limit` bytes (`what` names it in the error).
pub fn read_text(path: &Path, limit: usize, what: &'static str) -> Result<String, Error> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io("read", path, &e))?;
    if meta.len() > limit as u64 {
        return Err(Error::Parse {
            what,
            message: format!("{}: {} bytes, above the limit of {limit}", path.display(), meta.len()),
        });
    }
    std::fs::read_to_string(path).map_err(|e| Error::io("read", path, &e))
}
