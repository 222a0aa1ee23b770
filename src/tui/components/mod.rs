//! The app's components, one file each: the overlays (their state, what each key does to
//! it, their keys for the help and their drawing) and the panes of the main screen (their
//! drawing and the keys that act on them). A component knows nothing of the terminal; the
//! app ([`super::App`]) carries out what a component's key asks for.

pub mod cables;
pub mod disks;
pub mod driven;
pub mod export;
pub mod fit_picker;
pub mod header;
pub mod history;
pub mod noise;
pub mod overlay;
pub mod picker;
pub mod ports;
pub mod shape;
pub mod status;
pub mod widgets;
