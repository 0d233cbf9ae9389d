//! The outputs' error type: what `report` and `plot` can meet beyond the store's own errors.

use std::path::{Path, PathBuf};

use crate::exit;
use crate::store::StoreError;

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A drawing backend's error (its type depends on the backend).
    #[error("drawing: {0}")]
    Draw(String),
    #[error("{what} {path}: {error}")]
    Io {
        what: &'static str,
        path: PathBuf,
        error: std::io::Error,
    },
    /// A directory that holds nothing a figure can show.
    #[error("{0}")]
    NothingToDraw(String),
    /// What was being drawn or read when `inner` happened; the message stays whole.
    #[error("{what}: {inner}")]
    Context {
        what: String,
        inner: Box<OutputError>,
    },
}

impl OutputError {
    /// The documented exit code of the condition.
    pub fn exit_code(&self) -> i32 {
        match self {
            OutputError::Store(e) => e.exit_code(),
            OutputError::Context { inner, .. } => inner.exit_code(),
            OutputError::NothingToDraw(_) | OutputError::Draw(_) | OutputError::Io { .. } => {
                exit::FAILURE
            }
        }
    }

    /// What the user can do about it (the store's remedy, when the store refused).
    pub fn remedy(&self) -> Option<crate::store::error::Remedy> {
        match self {
            OutputError::Store(e) => e.remedy(),
            OutputError::Context { inner, .. } => inner.remedy(),
            _ => None,
        }
    }

    pub fn io(what: &'static str, path: &Path, error: std::io::Error) -> Self {
        OutputError::Io {
            what,
            path: path.to_path_buf(),
            error,
        }
    }

    pub(crate) fn context(self, what: impl Into<String>) -> Self {
        OutputError::Context {
            what: what.into(),
            inner: Box::new(self),
        }
    }
}

pub type Result<T, E = OutputError> = std::result::Result<T, E>;

/// Turns a plotters error (whose type depends on the backend) into an [`OutputError::Draw`].
pub(crate) trait PlotResult<T> {
    fn plot(self) -> Result<T>;
}

impl<T, E: std::fmt::Display> PlotResult<T> for std::result::Result<T, E> {
    fn plot(self) -> Result<T> {
        self.map_err(|e| OutputError::Draw(e.to_string()))
    }
}
