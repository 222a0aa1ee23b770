//! The calibration parameters `theta` (docs/model.md, "Calibration from runs with known tensions"):
//! which ones a `--fit` list names, their internal coordinates, and how a value of them
//! changes a profile.
//!
//! Internal coordinates: `mu` as is, the stiffness as a scale `k` of the input profile's `E` and
//! `G`, the gravity roll in radians about the base z axis (from the input profile's gravity),
//! each gain as `ln a_j` (so that "geometric mean 1" is a linear constraint), each offset in mm
//! (N for a load cell), each encoder's cable stretch in mm/N and the tip tracker's translation
//! in mm (docs/model.md, "More sensors in the same fit").

use crate::model::{ChannelKind, Profile};
use serde::Serialize;

/// What `--fit` can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitItem {
    /// One friction coefficient for every cable.
    Mu,
    /// One friction coefficient per segment.
    MuPerSegment,
    /// A scale of `E` and `G` together.
    Stiffness,
    /// The roll of the gravity vector about the base z axis.
    GravityRoll,
    /// Every sensing channel's offset.
    Offsets,
    /// Every sensing channel's gain.
    Gains,
    /// Every motor encoder's gain.
    EncoderGains,
    /// Every motor encoder's offset.
    EncoderOffsets,
    /// The stretch of every cable with an encoder.
    Stretch,
    /// Every load cell's gain.
    LoadCellGains,
    /// Every load cell's offset.
    LoadCellOffsets,
    /// The tip tracker's translation (x, y, z).
    TrackerTranslation,
}

impl FitItem {
    /// Every item, in the order `--fit`'s messages list them.
    pub const ALL: [FitItem; 12] = [
        FitItem::Mu,
        FitItem::MuPerSegment,
        FitItem::Stiffness,
        FitItem::GravityRoll,
        FitItem::Offsets,
        FitItem::Gains,
        FitItem::EncoderGains,
        FitItem::EncoderOffsets,
        FitItem::Stretch,
        FitItem::LoadCellGains,
        FitItem::LoadCellOffsets,
        FitItem::TrackerTranslation,
    ];

    /// Whether `profile` has what the item fits: encoders, load cells, a tracker (the others
    /// every profile has).
    pub fn applies_to(self, profile: &Profile) -> bool {
        let kinds = profile.channels();
        let any = |f: fn(&ChannelKind) -> bool| kinds.iter().any(f);
        match self {
            FitItem::EncoderGains | FitItem::EncoderOffsets | FitItem::Stretch => {
                any(|k| matches!(k, ChannelKind::Encoder(_)))
            }
            FitItem::LoadCellGains | FitItem::LoadCellOffsets => {
                any(|k| matches!(k, ChannelKind::LoadCell(_)))
            }
            FitItem::TrackerTranslation => profile.tracker.is_some(),
            FitItem::Offsets | FitItem::Gains => !profile.sensing.is_empty(),
            _ => true,
        }
    }

    /// Refuses an item the profile has nothing for (`stretch` without an encoder), naming it.
    pub fn check_profile(items: &[FitItem], profile: &Profile) -> Result<(), FitListError> {
        match items.iter().find(|i| !i.applies_to(profile)) {
            None => Ok(()),
            Some(item) => {
                let what = match item {
                    FitItem::EncoderGains | FitItem::EncoderOffsets | FitItem::Stretch => {
                        "motor encoder (encoder_noise_mm in an [[actuating]] entry)"
                    }
                    FitItem::LoadCellGains | FitItem::LoadCellOffsets => {
                        "load cell (load_cell_noise_n in an [[actuating]] entry)"
                    }
                    FitItem::TrackerTranslation => "tip tracker ([tracker])",
                    _ => "sensing cable",
                };
                Err(FitListError::NotInProfile {
                    item: *item,
                    profile: profile.name.clone(),
                    what,
                })
            }
        }
    }

    /// The item as `--fit` names it: `mu-per-segment`.
    pub fn name(self) -> &'static str {
        match self {
            FitItem::Mu => "mu",
            FitItem::MuPerSegment => "mu-per-segment",
            FitItem::Stiffness => "stiffness",
            FitItem::GravityRoll => "gravity-roll",
            FitItem::Offsets => "offsets",
            FitItem::Gains => "gains",
            FitItem::EncoderGains => "encoder-gains",
            FitItem::EncoderOffsets => "encoder-offsets",
            FitItem::Stretch => "stretch",
            FitItem::LoadCellGains => "load-cell-gains",
            FitItem::LoadCellOffsets => "load-cell-offsets",
            FitItem::TrackerTranslation => "tracker-translation",
        }
    }

    /// Parses `mu,stiffness,offsets`, naming a word it does not know; `none` is no parameter
    /// at all (the calibration then finds the model error alone).
    pub fn parse_list(text: &str) -> Result<Vec<FitItem>, FitListError> {
        if text.trim().eq_ignore_ascii_case("none") {
            return Ok(Vec::new());
        }
        let mut items = Vec::new();
        for word in text.split(',').map(str::trim) {
            let item = FitItem::ALL
                .into_iter()
                .find(|i| i.name() == word)
                .ok_or_else(|| FitListError::Unknown(word.to_string()))?;
            if !items.contains(&item) {
                items.push(item);
            }
        }
        if items.contains(&FitItem::Mu) && items.contains(&FitItem::MuPerSegment) {
            return Err(FitListError::BothMu);
        }
        Ok(items)
    }
}

/// A `--fit` list the calibration cannot use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitListError {
    /// A word that names no parameter.
    #[error("--fit: unknown parameter '{0}' (known: {known}; or none)", known = known_items())]
    Unknown(String),
    /// `mu` and `mu-per-segment` together.
    #[error("--fit: give mu or mu-per-segment, not both")]
    BothMu,
    /// An item the profile has nothing for.
    #[error("--fit {}: the profile {profile} has no {what}", item.name())]
    NotInProfile {
        /// The item.
        item: FitItem,
        /// The profile's name.
        profile: String,
        /// What the item needs, for the message.
        what: &'static str,
    },
}

/// Every item's `--fit` name, comma-separated.
fn known_items() -> String {
    let known: Vec<&str> = FitItem::ALL.iter().map(|i| i.name()).collect();
    known.join(", ")
}

/// One scalar parameter of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// The friction coefficient of every cable (`None`) or of segment `s` (0-based).
    Mu(Option<usize>),
    /// The stiffness scale `k` of the input profile's `E` and `G`.
    Stiffness,
    /// The roll of gravity about the base z axis \[rad\].
    GravityRoll,
    /// `ln a` of a channel's gain (a sensing cable, an encoder, a load cell).
    Gain(ChannelKind),
    /// `o` [mm, N for a load cell] of a channel's offset.
    Offset(ChannelKind),
    /// `c_j` [mm/N]: the stretch of actuating cable `j` (0-based) its encoder sees.
    Stretch(usize),
    /// The tracker's translation along axis 0 (x), 1 (y) or 2 (z) \[mm\].
    TrackerShift(usize),
}

impl Param {
    /// Whether the parameter changes the equilibrium (and so needs `dq/dtheta`).
    pub fn is_physical(self) -> bool {
        matches!(self, Param::Mu(_) | Param::Stiffness | Param::GravityRoll)
    }

    /// A short key for JSON and tables: `mu`, `mu_segment_2`, `stiffness_scale`,
    /// `gravity_roll_deg`, `gain_3`, `offset_mm_1`, `encoder_gain_1`, `encoder_offset_mm_2`,
    /// `stretch_mm_per_n_1`, `load_cell_gain_1`, `load_cell_offset_n_1`, `tracker_x_mm`.
    pub fn key(self) -> String {
        match self {
            Param::Mu(None) => "mu".into(),
            Param::Mu(Some(s)) => format!("mu_segment_{}", s + 1),
            Param::Stiffness => "stiffness_scale".into(),
            Param::GravityRoll => "gravity_roll_deg".into(),
            Param::Gain(ChannelKind::Sensing(j)) => format!("gain_{}", j + 1),
            Param::Offset(ChannelKind::Sensing(j)) => format!("offset_mm_{}", j + 1),
            Param::Gain(ChannelKind::Encoder(j)) => format!("encoder_gain_{}", j + 1),
            Param::Offset(ChannelKind::Encoder(j)) => format!("encoder_offset_mm_{}", j + 1),
            Param::Gain(ChannelKind::LoadCell(j)) => format!("load_cell_gain_{}", j + 1),
            Param::Offset(ChannelKind::LoadCell(j)) => format!("load_cell_offset_n_{}", j + 1),
            Param::Stretch(j) => format!("stretch_mm_per_n_{}", j + 1),
            Param::TrackerShift(a)
            | Param::Gain(ChannelKind::Tracker(a))
            | Param::Offset(ChannelKind::Tracker(a)) => {
                format!("tracker_{}_mm", ["x", "y", "z"][a.min(2)])
            }
        }
    }

    /// What a person calls it: `the friction coefficient of segment 2`.
    pub fn label(self) -> String {
        match self {
            Param::Mu(None) => "the friction coefficient mu".into(),
            Param::Mu(Some(s)) => format!("the friction coefficient of segment {}", s + 1),
            Param::Stiffness => "the stiffness scale".into(),
            Param::GravityRoll => "the gravity roll".into(),
            Param::Gain(ChannelKind::Sensing(j)) => format!("the gain of sensing cable {}", j + 1),
            Param::Offset(ChannelKind::Sensing(j)) => {
                format!("the offset of sensing cable {}", j + 1)
            }
            Param::Gain(ChannelKind::Encoder(j)) => format!("the gain of encoder {}", j + 1),
            Param::Offset(ChannelKind::Encoder(j)) => format!("the offset of encoder {}", j + 1),
            Param::Gain(ChannelKind::LoadCell(j)) => {
                format!("the gain of the load cell on cable {}", j + 1)
            }
            Param::Offset(ChannelKind::LoadCell(j)) => {
                format!("the offset of the load cell on cable {}", j + 1)
            }
            Param::Stretch(j) => format!("the stretch of cable {}", j + 1),
            Param::TrackerShift(a)
            | Param::Gain(ChannelKind::Tracker(a))
            | Param::Offset(ChannelKind::Tracker(a)) => {
                format!("the tracker's translation in {}", ["x", "y", "z"][a.min(2)])
            }
        }
    }

    /// The internal coordinate in the unit people read: `exp` of a log-gain, degrees of the
    /// roll, the others as they are.
    pub fn shown(self, x: f64) -> f64 {
        match self {
            Param::Gain(_) => x.exp(),
            Param::GravityRoll => x.to_degrees(),
            _ => x,
        }
    }

    /// The 1-sigma in the shown unit, from the sd of the internal coordinate at `x`.
    pub fn shown_sd(self, x: f64, sd: f64) -> f64 {
        match self {
            Param::Gain(_) => x.exp() * sd,
            Param::GravityRoll => sd.to_degrees(),
            _ => sd,
        }
    }

    /// Whether a 1-sigma `sd` (internal) at `x` leaves the parameter undetermined: above 10 %
    /// of its value, an offset above 0.01 mm, the roll above 1 degree (its value is near 0,
    /// where 10 % means nothing).
    pub fn undetermined(self, x: f64, sd: f64) -> bool {
        if !sd.is_finite() {
            return true;
        }
        match self {
            Param::Offset(_) => sd > 0.01,
            Param::GravityRoll => sd > 1f64.to_radians(),
            // sd of ln a is the relative sd of a.
            Param::Gain(_) => sd > 0.1,
            // A stretch is often near 0, where 10 % means nothing: at most 1 um/N either way.
            Param::Stretch(_) => sd > (0.1 * x.abs()).max(1e-3),
            Param::TrackerShift(_) => sd > 0.1,
            _ => sd > 0.1 * x.abs(),
        }
    }

    /// The smallest and largest internal value the fit may take.
    pub fn bounds(self) -> (f64, f64) {
        match self {
            Param::Mu(_) => (0.0, 5.0),
            Param::Stiffness => (0.05, 20.0),
            Param::GravityRoll => (-std::f64::consts::PI, std::f64::consts::PI),
            Param::Gain(_) => (-3.0, 3.0),
            Param::Offset(ChannelKind::LoadCell(_)) => {
                crate::model::profile::LOAD_CELL_OFFSET_RANGE
            }
            Param::Offset(_) => (-1e3, 1e3),
            Param::Stretch(_) => crate::model::profile::STRETCH_RANGE,
            Param::TrackerShift(_) => (-1e4, 1e4),
        }
    }
}

/// The parameters of a model, their values in internal coordinates and which are fitted.
#[derive(Debug, Clone)]
pub struct ParamSet {
    /// Every parameter of the profile, in a fixed order (`values` and `fitted` follow it).
    pub params: Vec<Param>,
    /// Internal values, one per parameter.
    pub values: Vec<f64>,
    /// Which parameters the fit may change.
    pub fitted: Vec<bool>,
    /// Gains and the stiffness both fitted: the gains' geometric mean is held at 1.
    pub relative_gains: bool,
    /// Actuating cables (0-based) of each segment, proximal first.
    pub segments: Vec<Vec<usize>>,
    /// Every reading of a row, in the profile's channel order.
    pub channels: Vec<ChannelKind>,
}

impl ParamSet {
    /// Every parameter of `profile`, at the profile's values, with `items` fitted.
    pub fn new(profile: &Profile, items: &[FitItem]) -> ParamSet {
        let robot = crate::model::Robot::from_profile(profile);
        let segments = robot.segments.clone();
        let per_segment = items.contains(&FitItem::MuPerSegment);
        let mut params = Vec::new();
        let mut values = Vec::new();
        let mut fitted = Vec::new();
        if per_segment {
            for (s, cables) in segments.iter().enumerate() {
                params.push(Param::Mu(Some(s)));
                values.push(robot.friction[cables[0]]);
                fitted.push(true);
            }
        } else {
            params.push(Param::Mu(None));
            values.push(profile.environment.friction_coefficient);
            fitted.push(items.contains(&FitItem::Mu));
        }
        params.push(Param::Stiffness);
        values.push(1.0);
        fitted.push(items.contains(&FitItem::Stiffness));
        params.push(Param::GravityRoll);
        values.push(0.0);
        fitted.push(items.contains(&FitItem::GravityRoll));
        let gains = items.contains(&FitItem::Gains);
        let relative_gains = gains && items.contains(&FitItem::Stiffness);
        let mut log_gains: Vec<f64> = profile.sensing.iter().map(|c| c.gain.ln()).collect();
        if relative_gains && !log_gains.is_empty() {
            let mean = log_gains.iter().sum::<f64>() / log_gains.len() as f64;
            log_gains.iter_mut().for_each(|g| *g -= mean);
        }
        for (j, g) in log_gains.into_iter().enumerate() {
            params.push(Param::Gain(ChannelKind::Sensing(j)));
            values.push(g);
            fitted.push(gains);
        }
        for (j, c) in profile.sensing.iter().enumerate() {
            params.push(Param::Offset(ChannelKind::Sensing(j)));
            values.push(c.offset_mm);
            fitted.push(items.contains(&FitItem::Offsets));
        }
        // The other channels' own parameters, after the sensing cables' (so that a profile
        // of sensing cables alone has the parameters it always had, in their order).
        let mut push = |param: Param, value: f64, item: FitItem| {
            params.push(param);
            values.push(value);
            fitted.push(items.contains(&item));
        };
        for kind in profile.channels() {
            match kind {
                ChannelKind::Encoder(j) => {
                    let c = &profile.actuating[j];
                    push(
                        Param::Gain(kind),
                        c.encoder_gain.ln(),
                        FitItem::EncoderGains,
                    );
                    push(
                        Param::Offset(kind),
                        c.encoder_offset_mm,
                        FitItem::EncoderOffsets,
                    );
                    push(Param::Stretch(j), c.stretch_mm_per_n, FitItem::Stretch);
                }
                ChannelKind::LoadCell(j) => {
                    let c = &profile.actuating[j];
                    push(
                        Param::Gain(kind),
                        c.load_cell_gain.ln(),
                        FitItem::LoadCellGains,
                    );
                    push(
                        Param::Offset(kind),
                        c.load_cell_offset_n,
                        FitItem::LoadCellOffsets,
                    );
                }
                ChannelKind::Tracker(a) => {
                    let t = profile
                        .tracker
                        .as_ref()
                        .map_or(0.0, |t| t.translation_mm[a]);
                    push(Param::TrackerShift(a), t, FitItem::TrackerTranslation);
                }
                ChannelKind::Sensing(_) => {}
            }
        }
        ParamSet {
            params,
            values,
            fitted,
            relative_gains,
            segments,
            channels: profile.channels(),
        }
    }

    /// The friction coefficient of every actuating cable at `values`, when one is fitted.
    fn friction(&self, values: &[f64], cables: usize) -> Option<Vec<Option<f64>>> {
        let mut out: Option<Vec<Option<f64>>> = None;
        for (p, &v) in self.params.iter().zip(values) {
            if let Param::Mu(Some(s)) = p {
                let o = out.get_or_insert_with(|| vec![None; cables]);
                for &c in &self.segments[*s] {
                    o[c] = Some(v);
                }
            }
        }
        out
    }

    /// `base` with the parameters at `values` (internal coordinates). The stiffness scales the
    /// base's `E` and `G`; the roll turns the base's gravity about z.
    pub fn apply(&self, base: &Profile, values: &[f64]) -> Profile {
        let mut p = base.clone();
        for (param, &v) in self.params.iter().zip(values) {
            match *param {
                Param::Mu(None) => {
                    if self.fitted_param(*param) {
                        p.environment.friction_coefficient = v;
                        p.actuating
                            .iter_mut()
                            .for_each(|c| c.friction_coefficient = None);
                    }
                }
                Param::Mu(Some(_)) => {}
                Param::Stiffness => {
                    p.core.youngs_modulus_pa = base.core.youngs_modulus_pa * v;
                    p.core.shear_modulus_pa = base.core.shear_modulus_pa * v;
                }
                Param::GravityRoll => {
                    let [gx, gy, gz] = base.environment.gravity_mps2;
                    let (s, c) = v.sin_cos();
                    p.environment.gravity_mps2 = [c * gx - s * gy, s * gx + c * gy, gz];
                }
                Param::Gain(ChannelKind::Sensing(j)) => p.sensing[j].gain = v.exp(),
                Param::Offset(ChannelKind::Sensing(j)) => p.sensing[j].offset_mm = v,
                Param::Gain(ChannelKind::Encoder(j)) => p.actuating[j].encoder_gain = v.exp(),
                Param::Offset(ChannelKind::Encoder(j)) => p.actuating[j].encoder_offset_mm = v,
                Param::Gain(ChannelKind::LoadCell(j)) => p.actuating[j].load_cell_gain = v.exp(),
                Param::Offset(ChannelKind::LoadCell(j)) => p.actuating[j].load_cell_offset_n = v,
                Param::Stretch(j) => p.actuating[j].stretch_mm_per_n = v,
                Param::TrackerShift(a) => {
                    if let Some(t) = &mut p.tracker {
                        t.translation_mm[a] = v;
                    }
                }
                Param::Gain(ChannelKind::Tracker(_)) | Param::Offset(ChannelKind::Tracker(_)) => {}
            }
        }
        if let Some(friction) = self.friction(values, p.actuating.len()) {
            for (c, mu) in p.actuating.iter_mut().zip(friction) {
                c.friction_coefficient = mu;
            }
        }
        p
    }

    fn fitted_param(&self, param: Param) -> bool {
        self.params
            .iter()
            .zip(&self.fitted)
            .any(|(p, &f)| *p == param && f)
    }

    /// Indices of the fitted parameters.
    pub fn fitted_indices(&self) -> Vec<usize> {
        (0..self.params.len()).filter(|&i| self.fitted[i]).collect()
    }

    /// Indices of the fitted parameters that change the equilibrium.
    pub fn physical_indices(&self) -> Vec<usize> {
        self.fitted_indices()
            .into_iter()
            .filter(|&i| self.params[i].is_physical())
            .collect()
    }

    /// Where `param` is, when the set has it (every channel but the tracker's has a gain and
    /// an offset; every encoder's cable a stretch; the tracker a translation).
    pub fn index_of(&self, param: Param) -> Option<usize> {
        self.params.iter().position(|p| *p == param)
    }

    /// The free coordinates: `values = start + basis * z`. A fitted parameter is one column,
    /// except the gains when relative: an orthonormal basis of the log-gain vectors that sum
    /// to zero (`N - 1` columns).
    pub fn basis(&self) -> nalgebra::DMatrix<f64> {
        let p = self.params.len();
        let mut cols: Vec<nalgebra::DVector<f64>> = Vec::new();
        let gains: Vec<usize> = (0..p)
            .filter(|&i| {
                matches!(self.params[i], Param::Gain(ChannelKind::Sensing(_))) && self.fitted[i]
            })
            .collect();
        for i in self.fitted_indices() {
            if self.relative_gains && gains.contains(&i) {
                continue;
            }
            let mut c = nalgebra::DVector::zeros(p);
            c[i] = 1.0;
            cols.push(c);
        }
        if self.relative_gains {
            // Helmert contrasts: column k compares gain k+1 with the mean of gains 0..=k.
            let n = gains.len();
            for k in 1..n {
                let mut c = nalgebra::DVector::zeros(p);
                let scale = ((k * (k + 1)) as f64).sqrt();
                for &g in &gains[..k] {
                    c[g] = 1.0 / scale;
                }
                c[gains[k]] = -(k as f64) / scale;
                cols.push(c);
            }
        }
        if cols.is_empty() {
            return nalgebra::DMatrix::zeros(p, 0);
        }
        nalgebra::DMatrix::from_columns(&cols)
    }
}
