//! What every panel draws from: the rows in range, the profile, the chosen cables and the
//! reference values (declared noise, the rest shape's tip).

use super::data::SessionData;
use super::stats::{StatusCounts, finite_range};
use crate::model::{Profile, Robot, SolverOptions, rest_equilibrium};

/// One log, ready to draw.
pub struct Figure<'a> {
    /// The rows in range.
    pub data: &'a SessionData,
    /// The profile the log is plotted with.
    pub profile: &'a Profile,
    /// The actuating cables to draw (0-based).
    pub cables: Vec<usize>,
    /// The declared measurement noise \[mm\].
    pub noise_mm: f64,
    /// The tip of the rest shape (zero tensions) \[mm\], when the model finds it.
    pub rest_tip_mm: Option<[f64; 3]>,
    /// The log's file name, for titles.
    pub log_name: String,
    /// Rows of the whole log (before `--from`/`--to`).
    pub total_rows: usize,
    /// The `--from`/`--to` range asked for.
    pub range: (Option<f64>, Option<f64>),
}

impl Figure<'_> {
    /// The time axis's extent: the rows in range, or the range asked for when it has none.
    pub fn x_range(&self) -> (f64, f64) {
        let found = finite_range(self.data.t.iter().copied());
        let (lo, hi) = match (found, self.range) {
            (Some(r), _) => r,
            (None, (Some(f), Some(t))) => (f, t),
            (None, (Some(f), None)) => (f, f + 1.0),
            (None, (None, Some(t))) => (t - 1.0, t),
            (None, (None, None)) => (0.0, 1.0),
        };
        if hi > lo {
            (lo, hi)
        } else {
            super::panels::padded(Some((lo, hi)), 0.0)
        }
    }

    /// The x axis title: `elapsed time [s]` or `row`.
    pub fn time_label(&self) -> &'static str {
        self.data.time_axis().label()
    }

    /// How many rows in range had each status.
    pub fn counts(&self) -> StatusCounts {
        StatusCounts::of(self.data)
    }

    /// Whether row `i` has a fit.
    pub fn fit(&self, i: usize) -> bool {
        self.data.status[i].has_fit()
    }

    /// Cable `j`'s estimates, NaN on rows without a fit.
    pub fn estimates(&self, j: usize) -> Vec<f64> {
        self.data.tension[j]
            .iter()
            .zip(&self.data.status)
            .map(|(&t, s)| if s.has_fit() { t } else { f64::NAN })
            .collect()
    }
}

/// The tip of `profile`'s rest shape (the robot under gravity alone) \[mm\].
pub fn rest_tip_mm(profile: &Profile) -> Option<[f64; 3]> {
    let robot = Robot::from_profile(profile);
    let eq = rest_equilibrium(&robot, &SolverOptions::default()).ok()?;
    let tip = eq.eval.frames.tip() * 1e3;
    Some([tip[0], tip[1], tip[2]])
}
