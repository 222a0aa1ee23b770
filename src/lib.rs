//! cablescope: shape and tension estimation for cable-driven continuum robots from passive
//! sensing-cable displacements (Rone and Ben-Tzvi), with a bench terminal app.

pub mod batch;
pub mod cli;
pub mod estimate;
pub mod io;
pub mod model;
pub mod report;
pub mod tui;
