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
    let text = std::fs::read_to_string(path)
        .map_err(|e| LoadError::Read(format!("cannot read scene `{}`: {e}", path.display())))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let assets = |name: &str| std::fs::read(dir.join(name)).map_err(|e| e.to_string());
    crate::scene::parse_with_assets(&path.display().to_string(), &text, &assets)
        .map_err(LoadError::Scene)
}
