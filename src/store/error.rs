//! The store's error type: every condition a command can meet in an output directory, each
//! with the exit code the README documents, so that `run`, `status`, `report`, `plot` and
//! `mission` answer the same condition with the same code.

use std::path::{Path, PathBuf};

pub use crate::exit::{FAILURE as EXIT_FAILURE, USAGE as EXIT_USAGE};

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{0} does not exist")]
    NoDirectory(PathBuf),
    #[error("{0} is not a directory")]
    NotADirectory(PathBuf),
    #[error(
        "{dir} has no {file}{hint}: it is not the output directory of a reentry {what}, \
         or no shard has started yet (the first one to start writes it)"
    )]
    NotACampaign {
        dir: PathBuf,
        file: &'static str,
        what: &'static str,
        hint: String,
    },
    #[error("{path} is damaged ({why}) and no part holds a spec to rebuild it from; rerun `reentry run SPEC --output {dir}` to repair it")]
    IdentityLost {
        path: PathBuf,
        dir: PathBuf,
        why: String,
    },
    #[error(
        "{dir} holds the results of a different spec (hash {found}, this spec {expected}); \
         rerun with --fresh to discard them, or choose another --output"
    )]
    SpecChanged {
        dir: PathBuf,
        found: String,
        expected: String,
    },
    #[error(
        "{dir} was written by reentry {found} (this is {expected}); results of two versions \
         must not be mixed: use --fresh, or choose another --output"
    )]
    VersionChanged {
        dir: PathBuf,
        found: String,
        expected: String,
    },
    #[error("{dir} is in use by another reentry run ({what}); wait for it to finish or choose another --output")]
    Locked { dir: PathBuf, what: String },
    #[error("{dir} is not a complete campaign ({what}); `reentry status {dir}` names what is missing; pass --allow-incomplete to summarise the verified parts only")]
    Incomplete { dir: PathBuf, what: String },
    /// A request the directory cannot answer (e.g. a split into more shards than batches).
    #[error("{0}")]
    BadRequest(String),
    #[error("{dir} is damaged: {what}")]
    Damaged { dir: PathBuf, what: String },
    #[error("{what}: {path}: {source}")]
    Io {
        what: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {why}")]
    Format { path: PathBuf, why: String },
}

impl StoreError {
    /// The documented exit code of the condition.
    pub fn exit_code(&self) -> i32 {
        match self {
            StoreError::Io { .. } | StoreError::Format { .. } => EXIT_FAILURE,
            _ => EXIT_USAGE,
        }
    }

    pub fn io(what: &'static str, path: &Path, source: std::io::Error) -> Self {
        StoreError::Io {
            what,
            path: path.to_path_buf(),
            source,
        }
    }

    pub fn format(path: &Path, why: impl Into<String>) -> Self {
        StoreError::Format {
            path: path.to_path_buf(),
            why: why.into(),
        }
    }
}

pub type Result<T, E = StoreError> = std::result::Result<T, E>;
