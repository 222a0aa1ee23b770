//! Writing a figure: under a temporary name in the same folder, on disk, then renamed into
//! place, so a reader never sees half a file; an existing file is replaced only when asked.

use super::PlotError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The temporary name of `path` while it is written: `.NAME.tmp-PID` beside it.
fn temporary(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Writes `bytes` to `path`: whole or not at all. Without `overwrite` an existing file is
/// left alone and refused (also when it appears while writing).
pub fn write_file(path: &Path, bytes: &[u8], overwrite: bool) -> Result<(), PlotError> {
    let name = path.display();
    if !overwrite && path.exists() {
        return Err(PlotError::new(format!(
            "{name} exists (add --force to replace it)"
        )));
    }
    let tmp = temporary(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        if overwrite {
            std::fs::rename(&tmp, path)
        } else {
            // A hard link never replaces a file that exists: no race with another writer.
            std::fs::hard_link(&tmp, path).or_else(|e| {
                if e.kind() == std::io::ErrorKind::AlreadyExists || path.exists() {
                    Err(e)
                } else {
                    std::fs::rename(&tmp, path)
                }
            })
        }
    })();
    let _ = std::fs::remove_file(&tmp);
    result.map_err(|e| match e.kind() {
        std::io::ErrorKind::AlreadyExists => {
            PlotError::new(format!("{name} exists (add --force to replace it)"))
        }
        _ => PlotError::new(format!("{name}: {e}")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_are_replaced_only_when_asked_and_no_temporary_is_left() {
        let dir = std::env::temp_dir().join(format!("cablescope-plot-out-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.svg");
        write_file(&path, b"one", false).unwrap();
        let err = write_file(&path, b"two", false).unwrap_err();
        assert!(err.to_string().contains("--force"), "{err}");
        assert_eq!(std::fs::read(&path).unwrap(), b"one");
        write_file(&path, b"two", true).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
