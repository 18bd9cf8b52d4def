//! Atomic file output: write a temporary file beside the target, then rename it over the
//! target, so a reader never sees a half-written file and a failure leaves no partial output.

use std::io::Write;
use std::path::Path;

/// Write `contents` to `path` atomically (same-directory temporary file + rename).
pub fn write_atomic(path: &Path, contents: &str) -> std::io::Result<()> {
    write_atomic_with(path, |w| w.write_all(contents.as_bytes()))
}

/// Bytes buffered between the writer given to [`write_atomic_with`] and the file: a
/// serialiser writes token by token, and the file takes a few large writes.
const WRITE_BUFFER: usize = 1 << 20;

/// Write to `path` atomically what `write` writes (through a buffer, a concrete type so that
/// a serialiser's many small writes are inlined) to the temporary file: a large output is
/// streamed, not first built as one string. The file is synced before the
/// rename, so the new contents, not an empty file, survive a crash after it.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "output path has no file name",
        )
    })?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut w = std::io::BufWriter::with_capacity(WRITE_BUFFER, std::fs::File::create(&tmp)?);
        write(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = std::env::temp_dir().join(format!("tubesynth-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a directory");
        let path = dir.join("set.json");
        write_atomic(&path, "old\n").expect("the first write");
        // more than the buffer holds is written before the failure, so some of it reached
        // the temporary file
        let failed = write_atomic_with(&path, |w| {
            w.write_all(&vec![b'x'; 3 * WRITE_BUFFER])?;
            Err(std::io::Error::other("the serialiser failed"))
        });
        assert!(failed.is_err());
        assert_eq!(
            std::fs::read_to_string(&path).expect("the old file"),
            "old\n"
        );
        let left: Vec<_> = std::fs::read_dir(&dir)
            .expect("the directory")
            .map(|e| e.expect("an entry").file_name())
            .collect();
        assert_eq!(left.len(), 1, "{left:?}");
        write_atomic_with(&path, |w| w.write_all(b"new\n")).expect("a streamed write");
        assert_eq!(
            std::fs::read_to_string(&path).expect("the new file"),
            "new\n"
        );
        std::fs::remove_dir_all(&dir).expect("cleaned up");
    }
}
