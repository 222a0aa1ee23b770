//! Files cablescope writes: the per-session CSV logs with their profile copies, and exports.

pub mod commands;
pub mod demo;
pub mod errors_log;
pub mod fake_device;
pub mod headless;
pub mod log;
pub mod protocol;
pub mod replay;
pub mod serial;
pub mod source;

pub use log::{
    Columns, ExportFilter, LogError, LogRow, RowMeta, RowValues, SessionLog, export_log_file,
    export_rows, session_stem,
};
