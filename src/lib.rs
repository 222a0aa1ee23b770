//! cablescope: shape and tension estimation for cable-driven continuum robots from passive
//! sensing-cable displacements (Rone and Ben-Tzvi), with a bench terminal app.
//!
//! Layers, each using only those before it: `model` <- `estimate` <- `session` <- `stream`,
//! with `cli` and `tui` on top.

#![warn(missing_docs)]

pub mod cli;
pub mod estimate;
pub mod model;
pub mod plot;
pub mod session;
pub mod stream;
pub mod tui;
