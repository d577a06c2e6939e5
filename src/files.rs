//! Scene files on disk, for the command line and the regression suite: the scene's text and
//! the files it names (height maps, environment maps), read relative to the scene's folder.
//! The scene model itself takes text and bytes only (`scene::parse_with_assets`).

use std::path::Path;

use crate::scene::{Scene, SceneError};

/// Why a scene file could not be loaded.
#[derive(Debug)]
pub enum LoadError {
    /// The scene file itself could not be read.
    Read(String),
    /// The scene is invalid (this includes files it names that cannot be read).
    Scene(SceneError),
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Read(m) => f.write_str(m),
            LoadError::Scene(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for LoadError {}

/// Reads and parses the scene at `path`; the files it names are read relative to its folder.
pub fn load_scene(path: &Path) -> Result<Scene, LoadError> {
    load_scene_with_progress(path, &crate::scene::NoProgress)
}

/// [`load_scene`], telling `progress` of the height maps it bakes.
pub fn load_scene_with_progress(
    path: &Path,
    progress: &dyn crate::scene::BakeProgress,
) -> Result<Scene, LoadError> {
    let bytes = read_regular(path)
        .map_err(|e| LoadError::Read(format!("cannot read scene `{}`: {e}", path.display())))?;
    let file = path.display().to_string();
    let text = utf8(&file, bytes).map_err(LoadError::Scene)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let assets = |name: &str| read_regular(&dir.join(name));
    crate::scene::parse_with_progress(&file, &text, &assets, progress).map_err(LoadError::Scene)
}

/// The bytes of the regular file at `path`. Anything else is refused before it is opened: a
/// FIFO or a terminal would block the read, and a device like `/dev/zero` never ends.
pub fn read_regular(path: &Path) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        let kind = if meta.is_dir() {
            "a directory"
        } else {
            "not a regular file (a FIFO, a socket or a device)"
        };
        return Err(format!("it is {kind}"));
    }
    std::fs::read(path).map_err(|e| e.to_string())
}

/// The text of `file`, or an error located at its first byte that is not UTF-8.
pub fn utf8(file: &str, bytes: Vec<u8>) -> Result<String, SceneError> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bad = e.as_bytes().get(at).copied().unwrap_or(0);
        let text = String::from_utf8_lossy(e.as_bytes());
        SceneError::at(
            file,
            &text,
            at..at + 1,
            format!("the file is not UTF-8 text: byte 0x{bad:02X} at offset {at}"),
        )
    })
}
