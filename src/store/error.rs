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
    #[error("{path} is damaged ({why}) and no part holds a spec to rebuild it from")]
    IdentityLost {
        path: PathBuf,
        dir: PathBuf,
        why: String,
    },
    #[error("{dir} holds the results of a different spec (hash {found}, this spec {expected})")]
    SpecChanged {
        dir: PathBuf,
        found: String,
        expected: String,
    },
    #[error(
        "{dir} was written by reentry {found} (this is {expected}); results of two versions \
         must not be mixed"
    )]
    VersionChanged {
        dir: PathBuf,
        found: String,
        expected: String,
    },
    #[error("{dir} is in use by another reentry run ({what})")]
    Locked { dir: PathBuf, what: String },
    #[error("{dir} is not a complete campaign ({what})")]
    Incomplete { dir: PathBuf, what: String },
    /// A request the directory cannot answer (e.g. a split into more shards than batches).
    #[error("{0}")]
    BadRequest(String),
    #[error("{dir} is damaged: {what}")]
    Damaged { dir: PathBuf, what: String },
    /// A mission directory whose recorded files do not verify.
    #[error("{dir} is damaged: {what}")]
    MissionDamaged { dir: PathBuf, what: String },
    #[error("{what} {path}: {error}")]
    Io {
        what: &'static str,
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{path}: {why}")]
    Format { path: PathBuf, why: String },
    /// A table whose content is not what the store wrote (a missing column, a wrong type,
    /// nulls); the caller adds the file with [`Context`].
    #[error("{0}")]
    Table(String),
    #[error(transparent)]
    Parquet(#[from] parquet::errors::ParquetError),
    #[error(transparent)]
    Arrow(#[from] arrow_schema::ArrowError),
    #[error("starting the worker threads: {0}")]
    Threads(String),
    /// The run was cancelled (e.g. Ctrl-C in Python); what was flown is kept
    /// and a new run resumes from it.
    #[error("interrupted after {done} of {total} cases; the flown batches are kept, run again to resume")]
    Interrupted { done: u64, total: u64 },
    /// What the store was doing when `inner` happened. Every variant's message is whole (no
    /// `source` chain to walk), so printing a `StoreError` never loses its cause.
    #[error("{what}: {inner}")]
    Context {
        what: String,
        inner: Box<StoreError>,
    },
}

/// What the user can do about a [`StoreError`]; each front-end words it in its own terms (the
/// command line's flags, Python's keywords), so the library's messages name neither.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Remedy {
    /// Run the campaign (or mission) into `dir` again: it rebuilds what is damaged.
    Rerun { dir: PathBuf, mission: bool },
    /// Start the directory over (discarding what it holds) or write elsewhere.
    FreshOrElsewhere,
    /// Wait for the other run, or write elsewhere.
    WaitOrElsewhere,
    /// See what is missing with `status`, or summarise the verified parts only.
    StatusOrAllowIncomplete { dir: PathBuf },
}

impl StoreError {
    /// What the user can do about it, if the condition has a remedy.
    pub fn remedy(&self) -> Option<Remedy> {
        match self {
            StoreError::Context { inner, .. } => inner.remedy(),
            StoreError::IdentityLost { dir, .. } => Some(Remedy::Rerun {
                dir: dir.clone(),
                mission: false,
            }),
            StoreError::SpecChanged { .. } | StoreError::VersionChanged { .. } => {
                Some(Remedy::FreshOrElsewhere)
            }
            StoreError::Locked { .. } => Some(Remedy::WaitOrElsewhere),
            StoreError::Incomplete { dir, .. } => {
                Some(Remedy::StatusOrAllowIncomplete { dir: dir.clone() })
            }
            StoreError::MissionDamaged { dir, .. } => Some(Remedy::Rerun {
                dir: dir.clone(),
                mission: true,
            }),
            _ => None,
        }
    }

    /// The documented exit code of the condition.
    pub fn exit_code(&self) -> i32 {
        match self {
            StoreError::Context { inner, .. } => inner.exit_code(),
            StoreError::Io { .. }
            | StoreError::Format { .. }
            | StoreError::Table(_)
            | StoreError::Parquet(_)
            | StoreError::Arrow(_)
            | StoreError::Threads(_)
            | StoreError::Interrupted { .. } => EXIT_FAILURE,
            _ => EXIT_USAGE,
        }
    }

    /// The message of the innermost error, without what the store was doing.
    pub(crate) fn root_cause(&self) -> String {
        match self {
            StoreError::Context { inner, .. } => inner.root_cause(),
            e => e.to_string(),
        }
    }

    pub fn io(what: &'static str, path: &Path, source: std::io::Error) -> Self {
        StoreError::Io {
            what,
            path: path.to_path_buf(),
            error: source,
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

/// Says what the store was doing when an error happened, as `anyhow`'s `context` does, but
/// into the typed [`StoreError`].
pub trait Context<T> {
    fn with_context<S: Into<String>>(self, what: impl FnOnce() -> S) -> Result<T>;
}

impl<T, E: Into<StoreError>> Context<T> for std::result::Result<T, E> {
    fn with_context<S: Into<String>>(self, what: impl FnOnce() -> S) -> Result<T> {
        self.map_err(|e| StoreError::Context {
            what: what().into(),
            inner: Box::new(e.into()),
        })
    }
}

/// `Err(StoreError::Table(..))` unless `cond`, as `anyhow::ensure!`.
macro_rules! ensure_table {
    ($cond:expr, $($fmt:tt)+) => {
        if !$cond {
            return Err($crate::store::StoreError::Table(format!($($fmt)+)));
        }
    };
}
pub(crate) use ensure_table;

/// A [`StoreError::Table`] from a format string, as `anyhow!`.
macro_rules! table_err {
    ($($fmt:tt)+) => {
        $crate::store::StoreError::Table(format!($($fmt)+))
    };
}
pub(crate) use table_err;
