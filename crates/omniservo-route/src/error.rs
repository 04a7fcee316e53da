use std::path::PathBuf;

/// Why a route directory could not be read or written; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum RouteFileError {
    #[error("route '{}': {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("route '{}': {message}", path.display())]
    Parse { path: PathBuf, message: String },
    #[error("route '{}': version {found}: this build reads routes of version {}", path.display(), crate::ROUTE_VERSION)]
    Version { path: PathBuf, found: u32 },
    #[error("route '{}': {message}", path.display())]
    Invalid { path: PathBuf, message: String },
}
