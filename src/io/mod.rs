//! Files cablescope writes: the per-session CSV logs with their profile copies, and exports.

pub mod log;

pub use log::{
    Columns, ExportFilter, LogError, LogRow, RowMeta, RowValues, SessionLog, export_rows,
    session_stem,
};
