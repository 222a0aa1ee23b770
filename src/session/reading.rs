//! A reading on its way to the estimator: the sample as received, device units to mm, and
//! the tare in force (docs/model.md, "Zero reference").

use crate::model::{ChannelKind, Profile};
use time::OffsetDateTime;

/// One reading, in the device's units (mm, or counts when the profile says so).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// The device's own time stamp \[s\], when the line had `t=`.
    pub device_time: Option<f64>,
    /// One value per channel, in the profile's channel order ([`Profile::channels`]): the
    /// sensing cables, the encoders, the load cells \[N\], the tracker's x, y, z. A channel
    /// whose gauge is out (a sample of a gauge per channel made without it) is NaN.
    pub values: Vec<f64>,
    /// When each channel's reading was received, for a sample assembled from a gauge per
    /// channel (None: that gauge is out); empty when the sample came as one line.
    pub received_each: Vec<Option<OffsetDateTime>>,
}

impl Sample {
    /// A sample that came as one line (or one demo reading): no reception time per channel.
    pub fn of_line(device_time: Option<f64>, values: Vec<f64>) -> Sample {
        Sample {
            device_time,
            values,
            received_each: Vec::new(),
        }
    }

    /// The channels (0-based) the sample has no reading of: their gauges are out.
    pub fn missing(&self) -> Vec<usize> {
        (0..self.values.len())
            .filter(|&j| !self.values[j].is_finite())
            .collect()
    }
}

/// From device units to the readings the estimator sees (docs/model.md, "Calibration"): the
/// counts-to-mm conversion (identity, or division by a channel's `counts_per_mm`, whose sign
/// flips an encoder mounted the other way round), then the reading correction
/// `(m - offset) / gain`. A tare comes after both. Every channel of the profile has its own:
/// a sensing cable's `counts_per_mm`, `gain`, `offset_mm`; an encoder's `encoder_*`; a load
/// cell's `load_cell_gain`, `load_cell_offset_n`; the tracker none (its frame is the model's).
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    kinds: Vec<ChannelKind>,
    counts_per_mm: Vec<Option<f64>>,
    gain: Vec<f64>,
    offset_mm: Vec<f64>,
}

impl Units {
    /// The conversion and correction of every channel of `profile`, in its channel order.
    pub fn for_profile(profile: &Profile) -> Units {
        let kinds = profile.channels();
        let mut units = Units::mm(0);
        for &kind in &kinds {
            let (counts, gain, offset) = profile.channel_scale(kind);
            units.counts_per_mm.push(counts);
            units.gain.push(gain);
            units.offset_mm.push(offset);
        }
        units.kinds = kinds;
        units
    }

    /// `channels` sensing cables in mm, gain 1, offset 0: no conversion at all.
    pub fn mm(channels: usize) -> Units {
        Units {
            kinds: (0..channels).map(ChannelKind::Sensing).collect(),
            counts_per_mm: vec![None; channels],
            gain: vec![1.0; channels],
            offset_mm: vec![0.0; channels],
        }
    }

    /// What each channel reads, in order.
    pub fn kinds(&self) -> &[ChannelKind] {
        &self.kinds
    }

    /// The same correction for readings that arrive in mm already (a replayed log).
    pub fn without_counts(&self) -> Units {
        Units {
            counts_per_mm: vec![None; self.channels()],
            ..self.clone()
        }
    }

    /// Channels in all.
    pub fn channels(&self) -> usize {
        self.counts_per_mm.len()
    }

    /// Whether channel `j` (0-based) arrives in counts.
    pub fn in_counts(&self, j: usize) -> bool {
        self.counts_per_mm.get(j).is_some_and(Option::is_some)
    }

    /// Whether any channel arrives in counts.
    pub fn any_counts(&self) -> bool {
        self.counts_per_mm.iter().any(Option::is_some)
    }

    /// Whether any channel has a gain other than 1 or an offset other than 0.
    pub fn corrects(&self) -> bool {
        self.gain.iter().any(|&a| a != 1.0) || self.offset_mm.iter().any(|&o| o != 0.0)
    }

    /// The values of a sample in mm, as received (counts converted, not corrected).
    /// Values past the channels are kept as they are: the estimator refuses a reading of
    /// the wrong length rather than see part of it.
    pub fn to_mm(&self, values: &[f64]) -> Vec<f64> {
        values
            .iter()
            .enumerate()
            .map(|(j, &v)| match self.counts_per_mm.get(j) {
                Some(Some(k)) => v / k,
                _ => v,
            })
            .collect()
    }

    /// Readings in mm corrected for gain and offset: `(m - o) / a`. Values past the channels
    /// are kept as they are (see [`Units::to_mm`]).
    pub fn correct(&self, reading_mm: &[f64]) -> Vec<f64> {
        reading_mm
            .iter()
            .enumerate()
            .map(|(j, &m)| {
                if j < self.channels() {
                    self.correct_channel(j, m)
                } else {
                    m
                }
            })
            .collect()
    }

    /// One channel's reading in mm corrected (channel `j`, 0-based).
    pub fn correct_channel(&self, j: usize, reading_mm: f64) -> f64 {
        (reading_mm - self.offset_mm[j]) / self.gain[j]
    }

    /// The reading in mm that corrects to `displacement_mm`: `a d + o`.
    pub fn uncorrect(&self, displacement_mm: &[f64]) -> Vec<f64> {
        displacement_mm
            .iter()
            .zip(self.gain.iter().zip(&self.offset_mm))
            .map(|(&d, (&a, &o))| a * d + o)
            .collect()
    }

    /// The displacements of a sample: counts to mm, then corrected.
    pub fn displacements(&self, values: &[f64]) -> Vec<f64> {
        self.correct(&self.to_mm(values))
    }

    /// Displacements \[mm\] to device units (what a device with this gain and offset would
    /// send), counts rounded to whole numbers.
    pub fn from_mm(&self, mm: &[f64]) -> Vec<f64> {
        self.uncorrect(mm)
            .iter()
            .zip(&self.counts_per_mm)
            .map(|(&d, k)| k.map_or(d, |k| (d * k).round()))
            .collect()
    }
}

/// Which zero a tare sets (docs/model.md, "Zero reference").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TareKind {
    /// The robot hangs unloaded: the reading stands for the model's zero-tension displacement
    /// `delta(T = 0)`, which is added back.
    Unloaded,
    /// The robot is held straight: the reading stands for zero.
    Straight,
}

impl TareKind {
    /// `tare unloaded` or `tare straight`, for notes and messages.
    pub fn label(self) -> &'static str {
        match self {
            TareKind::Unloaded => "tare unloaded",
            TareKind::Straight => "tare straight",
        }
    }
}

/// A tare in force: `d = reading - tared + base` on the channels it zeroes, the others as
/// read.
#[derive(Debug, Clone, PartialEq)]
pub struct Tare {
    /// Unloaded or straight.
    pub kind: TareKind,
    /// The reading taken as the zero [mm; N for a load cell] (0 on a channel not tared).
    pub tared_mm: Vec<f64>,
    /// What that reading stands for: `delta(0)` when unloaded, zeros when straight.
    pub base_mm: Vec<f64>,
    /// The names of the channels tared (`d1`, `a2`, `f1`), for the note; None when every
    /// channel is a sensing cable's (the note of a sensing-only robot stays as it was).
    names: Option<Vec<(usize, String)>>,
}

impl Tare {
    /// A tare of `reading_mm`, every channel a sensing cable. `rest_mm` is the model's
    /// zero-tension reading (`Estimator::rest().eval.readings`).
    pub fn new(kind: TareKind, reading_mm: &[f64], rest_mm: &[f64]) -> Tare {
        let base_mm = match kind {
            TareKind::Unloaded => rest_mm.to_vec(),
            TareKind::Straight => vec![0.0; reading_mm.len()],
        };
        Tare {
            kind,
            tared_mm: reading_mm.to_vec(),
            base_mm,
            names: None,
        }
    }

    /// A tare of a reading of channels `kinds`: only the channels a tare zeroes
    /// ([`ChannelKind::tared`]) are moved; a tracker's point and, held straight, a load cell
    /// are read as they are.
    pub fn of_channels(
        kind: TareKind,
        reading_mm: &[f64],
        rest_mm: &[f64],
        kinds: &[ChannelKind],
    ) -> Tare {
        let mut tare = Tare::new(kind, reading_mm, rest_mm);
        if kinds.iter().all(|k| matches!(k, ChannelKind::Sensing(_))) {
            return tare;
        }
        let unloaded = kind == TareKind::Unloaded;
        let mut names = Vec::new();
        for (j, k) in kinds.iter().enumerate() {
            if j >= tare.tared_mm.len() {
                break;
            }
            if k.tared(unloaded) {
                names.push((j, k.name()));
            } else {
                tare.tared_mm[j] = 0.0;
                tare.base_mm[j] = 0.0;
            }
        }
        tare.names = Some(names);
        tare
    }

    /// The readings `reading_mm` with the tare applied: `reading - tared + base` per channel.
    pub fn apply(&self, reading_mm: &[f64]) -> Vec<f64> {
        reading_mm
            .iter()
            .enumerate()
            .map(
                |(j, &r)| match (self.tared_mm.get(j), self.base_mm.get(j)) {
                    (Some(t), Some(b)) => r - t + b,
                    _ => r,
                },
            )
            .collect()
    }

    /// One line for the log's note: `tare unloaded: reading 1.2;3.4;5.6 mm taken as
    /// 0.1;...` (with other channels than sensing cables, each tared one named:
    /// `tare unloaded: d1 1.2 as 0.1, a1 0.4 as 0, ...`).
    pub fn note(&self) -> String {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.6}"))
                .collect::<Vec<_>>()
                .join(";")
        };
        match &self.names {
            None => format!(
                "{}: reading {} mm taken as {} mm",
                self.kind.label(),
                list(&self.tared_mm),
                list(&self.base_mm)
            ),
            Some(names) => {
                let parts: Vec<String> = names
                    .iter()
                    .map(|(j, name)| {
                        format!("{name} {:.6} as {:.6}", self.tared_mm[*j], self.base_mm[*j])
                    })
                    .collect();
                format!("{}: {}", self.kind.label(), parts.join(", "))
            }
        }
    }
}
