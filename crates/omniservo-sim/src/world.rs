//! World files (`--world FILE`, docs/worlds.md): read, checked and built into the renderer's
//! room; the reference room when none is given.

use omniservo_vision::render::{WorldError, WorldSpec};
use omniservo_vision::Room3;
use std::path::{Path, PathBuf};

/// Why a world file could not be used; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum WorldFileError {
    #[error("world file '{}': {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("world file '{}': {message}", path.display())]
    Parse { path: PathBuf, message: String },
    #[error("world file '{}': {source}", path.display())]
    World { path: PathBuf, source: WorldError },
}

/// A world as a run uses it: what the file said, and the room built from it.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub spec: WorldSpec,
    pub room: Room3,
}

impl World {
    /// The reference room (the default world).
    pub fn reference() -> Self {
        Self {
            spec: WorldSpec::reference(),
            room: Room3::default(),
        }
    }

    /// A world from the text of a world file (`path` names it in errors).
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, WorldFileError> {
        let spec: WorldSpec = toml::from_str(text).map_err(|e| WorldFileError::Parse {
            path: path.into(),
            message: e.message().to_string(),
        })?;
        let room = spec.room().map_err(|source| WorldFileError::World {
            path: path.into(),
            source,
        })?;
        Ok(Self { spec, room })
    }

    /// Reads a world file.
    pub fn load(path: &Path) -> Result<Self, WorldFileError> {
        let text = std::fs::read_to_string(path).map_err(|source| WorldFileError::Read {
            path: path.into(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// The file's world, or the reference room.
    pub fn load_or_reference(path: Option<&Path>) -> Result<Self, WorldFileError> {
        path.map_or_else(|| Ok(Self::reference()), Self::load)
    }
}
