//! Output files, written atomically: a temporary file in the same
//! directory, renamed over the target, so a reader never sees half a file.
//! The temporary file in progress is known, so that an interrupt can remove
//! it ([`remove_unfinished`]).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

static UNFINISHED: Mutex<Option<PathBuf>> = Mutex::new(None);

pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
    set_unfinished(Some(tmp.path().to_path_buf()));
    let result = (|| {
        tmp.write_all(bytes)?;
        // tempfile creates files readable by the owner only; outputs are shared.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            tmp.as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644))?;
        }
        tmp.as_file().sync_all()?;
        tmp.persist(path).map_err(|e| e.error)?;
        Ok(())
    })();
    set_unfinished(None);
    result
}

fn set_unfinished(path: Option<PathBuf>) {
    if let Ok(mut u) = UNFINISHED.lock() {
        *u = path;
    }
}

/// Removes the temporary file of a write in progress, if any: for a signal
/// handler that then ends the process. After the rename the temporary name
/// is gone, so a late call removes nothing.
pub fn remove_unfinished() {
    if let Ok(u) = UNFINISHED.lock() {
        if let Some(p) = u.as_ref() {
            let _ = std::fs::remove_file(p);
        }
    }
}
