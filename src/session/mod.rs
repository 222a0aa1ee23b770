//! A session: a reading on its way to a log row (units, tare, estimate), the row and its CSV
//! format, the session log and errors log on disk, exports, and batches over CSV files.
//! Uses `model` and `estimate`; knows nothing of live sources, the terminal or the command line.

pub mod batch;
pub mod cells;
pub mod console;
pub mod errors_log;
pub mod export;
pub mod feed;
pub mod input;
pub mod log;
pub mod output;
pub mod pipeline;
pub mod reading;
pub mod recorded;
pub mod report;
pub mod row;

pub use batch::{BatchExtras, BatchSummary, run_batch};
pub use errors_log::{ErrorsLog, escape_bytes};
pub use export::{ExportFilter, export_log_file, export_rows};
pub use feed::{Feed, FeedCounts, FeedTarget};
pub use log::{SessionLog, profile_beside, profile_copy, replay_profile, write_profile_beside};
pub use output::{AtomicOutput, write_file_atomically};
pub use pipeline::{MAX_LAG, Pipeline, StreamCounts};
pub use reading::{Sample, Tare, TareKind, Units};
pub use recorded::{RecordedRow, Recording, read_recording};
pub use report::EstimateReport;
pub use row::{
    Columns, LogError, LogRow, RowMeta, RowValues, SlackMode, session_stem, timestamp_rfc3339,
};
