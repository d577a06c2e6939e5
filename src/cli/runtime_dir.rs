//! A private `XDG_RUNTIME_DIR` for the command's life, where the environment has none.
//!
//! Without one, opening the Vulkan driver (lavapipe's Wayland probe, libwayland's
//! `wl_display_connect`) prints `error: XDG_RUNTIME_DIR is invalid or not set in the
//! environment.` twice, though the render then succeeds: a new user reads that as a failure.
//! With an empty folder of our own there, the probe finds no compositor and says nothing.

use std::path::PathBuf;

/// The folder made for this process; removed when dropped.
pub(crate) struct RuntimeDir(Option<PathBuf>);

const PREFIX: &str = "sdf-vao-runtime-";

impl RuntimeDir {
    /// Sets `XDG_RUNTIME_DIR` to a new 0700 folder unless it names a folder already. Call it
    /// first in `main`, while the process has one thread.
    pub(crate) fn ensure() -> Self {
        let set = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| PathBuf::from(d).is_dir());
        if set || !cfg!(unix) {
            return Self(None);
        }
        let temp = std::env::temp_dir();
        sweep_stale(&temp);
        let dir = temp.join(format!("{PREFIX}{}", std::process::id()));
        if create_private(&dir).is_err() {
            return Self(None);
        }
        // SAFETY: `main` calls this before it starts any thread (the only other reader or
        // writer of the environment), so no read races this write.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        Self(Some(dir))
    }
}

impl Drop for RuntimeDir {
    fn drop(&mut self) {
        if let Some(dir) = &self.0 {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}

#[cfg(unix)]
fn create_private(dir: &std::path::Path) -> std::io::Result<()> {
    use std::os::unix::fs::DirBuilderExt;
    std::fs::DirBuilder::new().mode(0o700).create(dir)
}

#[cfg(not(unix))]
fn create_private(_: &std::path::Path) -> std::io::Result<()> {
    Err(std::io::Error::other("no runtime folder off Unix"))
}

/// Removes the folders of killed runs: those of process ids that run nothing (Linux's
/// `/proc` says which; elsewhere none is touched).
fn sweep_stale(temp: &std::path::Path) {
    let Ok(entries) = std::fs::read_dir(temp) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix(PREFIX)
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        let running = !cfg!(target_os = "linux") || PathBuf::from(format!("/proc/{pid}")).exists();
        if !running {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}
