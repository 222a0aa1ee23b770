//! A reading on its way to the estimator: the sample as received, device units to mm, and
//! the tare in force (MODEL.md, "Zero reference").

use crate::model::Profile;

/// One reading, in the device's units (mm, or counts when the profile says so).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// The device's own time stamp [s], when the line had `t=`.
    pub device_time: Option<f64>,
    /// One value per sensing cable, in cable order.
    pub values: Vec<f64>,
}

/// Why a line is not a sample.
/// Device units to mm: identity, or division by each cable's `counts_per_mm` (its sign flips
/// an encoder mounted the other way round).
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    counts_per_mm: Vec<Option<f64>>,
}

impl Units {
    pub fn for_profile(profile: &Profile) -> Units {
        Units {
            counts_per_mm: profile.sensing.iter().map(|c| c.counts_per_mm).collect(),
        }
    }

    /// Every channel in mm.
    pub fn mm(channels: usize) -> Units {
        Units {
            counts_per_mm: vec![None; channels],
        }
    }

    pub fn channels(&self) -> usize {
        self.counts_per_mm.len()
    }

    /// Whether any channel arrives in counts.
    pub fn any_counts(&self) -> bool {
        self.counts_per_mm.iter().any(Option::is_some)
    }

    /// The values of a sample in mm.
    pub fn to_mm(&self, values: &[f64]) -> Vec<f64> {
        values
            .iter()
            .zip(&self.counts_per_mm)
            .map(|(&v, k)| k.map_or(v, |k| v / k))
            .collect()
    }

    /// mm to device units (what a device would send), counts rounded to whole numbers.
    pub fn from_mm(&self, mm: &[f64]) -> Vec<f64> {
        mm.iter()
            .zip(&self.counts_per_mm)
            .map(|(&d, k)| k.map_or(d, |k| (d * k).round()))
            .collect()
    }
}

/// Which zero a tare sets (MODEL.md, "tare").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TareKind {
    /// The robot hangs unloaded: the reading stands for the model's zero-tension displacement
    /// `delta(T = 0)`, which is added back.
    Unloaded,
    /// The robot is held straight: the reading stands for zero.
    Straight,
}

impl TareKind {
    pub fn label(self) -> &'static str {
        match self {
            TareKind::Unloaded => "tare unloaded",
            TareKind::Straight => "tare straight",
        }
    }
}

/// A tare in force: `d = reading - tared + base`.
#[derive(Debug, Clone, PartialEq)]
pub struct Tare {
    pub kind: TareKind,
    /// The reading taken as the zero [mm].
    pub tared_mm: Vec<f64>,
    /// What that reading stands for [mm]: `delta(0)` when unloaded, zeros when straight.
    pub base_mm: Vec<f64>,
}

impl Tare {
    /// A tare of `reading_mm`. `rest_mm` is the model's zero-tension sensing displacement
    /// (`Estimator::rest().eval.sensing`, converted to mm).
    pub fn new(kind: TareKind, reading_mm: &[f64], rest_mm: &[f64]) -> Tare {
        let base_mm = match kind {
            TareKind::Unloaded => rest_mm.to_vec(),
            TareKind::Straight => vec![0.0; reading_mm.len()],
        };
        Tare {
            kind,
            tared_mm: reading_mm.to_vec(),
            base_mm,
        }
    }

    pub fn apply(&self, reading_mm: &[f64]) -> Vec<f64> {
        reading_mm
            .iter()
            .zip(&self.tared_mm)
            .zip(&self.base_mm)
            .map(|((r, t), b)| r - t + b)
            .collect()
    }

    /// One line for the log's note: `tare unloaded: reading 1.2;3.4;5.6 mm = 0.1;...`.
    pub fn note(&self) -> String {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.6}"))
                .collect::<Vec<_>>()
                .join(";")
        };
        format!(
            "{}: reading {} mm taken as {} mm",
            self.kind.label(),
            list(&self.tared_mm),
            list(&self.base_mm)
        )
    }
}
