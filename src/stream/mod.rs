//! Live sources: the line protocol and its framer, the source thread and its channel, and the
//! sources themselves (serial port, demo generator, fake device, the pacing of a replayed log).
//! Uses `model` and `session` (a sample is a `session::Sample`); knows nothing of the terminal.

pub mod control;
pub mod demo;
pub mod fake_device;
pub mod formats;
pub mod gauges;
pub mod ports;
pub mod protocol;
pub mod replay;
pub mod serial;
pub mod settings;
pub mod source;
pub mod source_error;
pub mod spec;

pub use source::{SourceEvent, SourceHandle};
pub use source_error::SourceError;
pub use spec::SourceSpec;
