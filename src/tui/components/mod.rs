//! The app's components, one file each. An overlay's file holds its state, what each key
//! does to it (`key()`, looked up in its key table), the table (the help shows it) and its
//! drawing; a pane's file its drawing and the rows of the keys that act on it (among the
//! command keys, `app::commands`). A component knows nothing of the terminal or the session:
//! what a key asks for beyond the component's own state comes back as an action, which the
//! app ([`super::App`], `app/overlays.rs`) carries out.

// The overlays.
pub mod bad_lines;
pub mod calibration;
pub mod driven;
pub mod export;
pub mod fit_picker;
pub mod help;
pub mod messages;
pub mod monitor;
pub mod noise;
pub mod picker;
pub mod ports;
pub mod profile_path;
pub mod quit;
pub mod results;
pub mod send;
pub mod slack;
pub mod tare;

// The panes.
pub mod actuating;
pub mod alert_banner;
pub mod cables;
pub mod disks;
pub mod header;
pub mod history;
pub mod history_inspect;
pub mod sensing;
pub mod shape;
pub mod status;
pub mod tabs;
pub mod tension_plot;

// What they are drawn with.
pub mod widgets;
pub mod window;
