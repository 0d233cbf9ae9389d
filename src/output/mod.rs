//! Output layer: the campaign tables as Parquet part files.
//!
//! - [`schema`]: the Arrow schemas of the `cases` and `trajectories` tables, with a table of
//!   every column (name, type, unit, meaning). Column names are the contract with readers.
//! - [`parquet`]: writers that build Arrow arrays straight from row slices and write one
//!   finished part file atomically (temporary name → footer → fsync → rename → fsync of the
//!   directory), so a reader globbing `DIR/cases/*.parquet` never sees a half-written part;
//!   and small readers (footer only, or whole parts as record batches).
//!
//! The files read as they are in DuckDB (`SELECT … FROM 'DIR/cases/*.parquet'`), pyarrow and
//! pandas (`pd.read_parquet('DIR/cases')`); `tests/python/check_cases.py` checks that.

pub mod fonts;
pub mod mission_plots;
pub mod parquet;
pub mod plot;
pub mod report;
pub mod schema;
pub mod tables;
