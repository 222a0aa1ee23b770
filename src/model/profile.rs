//! Robot profiles: the hand-written TOML description of one robot, its loading and checking.
//!
//! A profile is in the units a lab user measures (mm, degrees, Pa, kg); [`crate::model::Robot`]
//! turns it into the SI form the numerics use.

use super::equilibrium::{SolverOptions, rest_equilibrium};
pub use super::robot::combined_sigma_mm;
use super::robot::{CableGeometry, Robot};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One robot, as written in a profile file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Short name shown in the app and written to the logs.
    pub name: String,
    /// One line about the robot.
    #[serde(default)]
    pub description: String,
    /// The largest tension the bench applies \[N\]: the full scale of the app's tension bars
    /// (rounded up to 1, 2 or 5 times a power of ten). Optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_tension_n: Option<f64>,
    /// The disks threaded on the core.
    pub disks: Disks,
    /// The elastic core.
    pub core: Core,
    /// Gravity and friction.
    pub environment: Environment,
    /// How precise the displacement readings are (docs/model.md, "Measurement noise"). Absent: the
    /// default noise of 0.02 mm on every channel and no model error.
    #[serde(default)]
    pub measurement: Measurement,
    /// Settings of the estimator that belong to the robot (which cables count as pulling).
    #[serde(default, skip_serializing_if = "Estimation::is_default")]
    pub estimation: Estimation,
    /// A tip tracker, when the bench has one (docs/model.md, "More sensors in the same fit").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracker: Option<Tracker>,
    /// The filter of a stream's tensions over time, when it is to run (off by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter: Option<FilterKeys>,
    /// Actuating cables, numbered 1.. in file order.
    pub actuating: Vec<Cable>,
    /// Sensing (passive) cables, numbered 1.. in file order (none, when other channels give
    /// enough readings).
    #[serde(default)]
    pub sensing: Vec<SensingCable>,
    /// The text it was read from, if it was.
    #[serde(skip)]
    source_text: SourceText,
}

/// The disks threaded on the core.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disks {
    /// Number of disks above the base (the base, disk 0, is not counted).
    pub count: usize,
    /// Distance between neighbouring disks along the core, `L0`.
    pub spacing_mm: f64,
    /// Mass of one disk with its share of the core, a point mass at the disk's centre.
    pub mass_kg: f64,
}

/// The elastic core (backbone).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Core {
    /// Young's modulus `E`.
    pub youngs_modulus_pa: f64,
    /// Shear modulus `G`.
    pub shear_modulus_pa: f64,
    /// Second moment of area `I_xx` (bending).
    pub second_moment_m4: f64,
    /// Polar moment of area `J_zz` (torsion).
    pub polar_moment_m4: f64,
}

/// Gravity and friction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// Gravity vector in the base frame (z along the straight robot).
    #[serde(deserialize_with = "three_components")]
    pub gravity_mps2: [f64; 3],
    /// Capstan friction coefficient `mu` at every hole.
    pub friction_coefficient: f64,
}

/// Exactly three components (a TOML array of four loaded as its first three before).
fn three_components<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 3]>::try_from(v.as_slice()).map_err(|_| {
        serde::de::Error::custom(format!(
            "environment.gravity_mps2 must have 3 components (x, y, z in m/s^2), got {}",
            v.len()
        ))
    })
}

/// The default standard deviation of a displacement reading \[mm\], when a profile gives none.
pub const DEFAULT_NOISE_MM: f64 = 0.02;

/// The range of a reading's instrument noise \[mm\] (profile keys and `--noise-mm`): below
/// 1e-4 mm no caliper or encoder is meant, and the weights `1 / sigma^2` overflow long before
/// the smallest floating-point numbers.
pub const NOISE_MM_RANGE: (f64, f64) = (1e-4, 10.0);

/// The range of a model error \[mm\] (profile keys and `--model-error-mm`): 0 (the model is
/// exact) up to 10 mm, a third of a disk spacing.
pub const MODEL_ERROR_MM_RANGE: (f64, f64) = (0.0, 10.0);

/// The range of `[estimation] pull_threshold_chi2`: 0 (off) to 100 (a cable must lower chi2
/// by 100 to count as pulling, ten sigma).
pub const PULL_THRESHOLD_RANGE: (f64, f64) = (0.0, 100.0);

/// The range of an encoder's or a load cell's gain.
pub const GAIN_RANGE: (f64, f64) = (0.01, 100.0);
/// The range of an encoder's offset \[mm\].
pub const OFFSET_MM_RANGE: (f64, f64) = (-1000.0, 1000.0);
/// The range of a cable's stretch [mm/N].
pub const STRETCH_RANGE: (f64, f64) = (0.0, 100.0);
/// The range of a load cell's noise \[N\].
pub const LOAD_CELL_NOISE_RANGE: (f64, f64) = (1e-6, 1e3);
/// The range of a load cell's offset \[N\].
pub const LOAD_CELL_OFFSET_RANGE: (f64, f64) = (-1e4, 1e4);
/// The range of a tip tracker's noise \[mm\].
pub const TRACKER_NOISE_RANGE: (f64, f64) = (1e-4, 100.0);
/// The range of the filter's `accel_n_per_s2` [N/s^2].
pub const FILTER_ACCEL_RANGE: (f64, f64) = (1e-6, 1e6);

/// The default `[estimation] pull_threshold_chi2`: the 0.99 quantile of chi-square with one
/// degree of freedom (docs/model.md, "Which cables pull").
pub const DEFAULT_PULL_THRESHOLD_CHI2: f64 = 6.63;

/// The measurement: the noise of the readings and the model's own error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Measurement {
    /// Standard deviation of the instrument's reading \[mm\] on every sensing channel, unless
    /// the cable's own `noise_mm` says otherwise.
    #[serde(default = "default_noise_mm")]
    pub noise_mm: f64,
    /// How far the model is from this robot \[mm\] (docs/model.md, "Measurement noise"): each
    /// reading's sigma is `sqrt(noise^2 + model_error^2)`. What a calibration leaves; 0 when
    /// absent.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub model_error_mm: f64,
}

fn default_noise_mm() -> f64 {
    DEFAULT_NOISE_MM
}

impl Default for Measurement {
    fn default() -> Self {
        Measurement {
            noise_mm: DEFAULT_NOISE_MM,
            model_error_mm: 0.0,
        }
    }
}

/// A tip tracker (an EM or optical tracker on the last disk): it reads the tip `R p + t` in
/// its own frame \[mm\].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tracker {
    /// The noise of each axis \[mm\].
    pub noise_mm: f64,
    /// The base origin in the tracker's frame \[mm\].
    #[serde(default)]
    pub translation_mm: [f64; 3],
    /// From the base frame to the tracker's: rotations about x, then y, then z \[deg\]
    /// (`R = Rz Ry Rx`).
    #[serde(default)]
    pub rotation_deg: [f64; 3],
}

impl Tracker {
    /// `R = Rz(c) Ry(b) Rx(a)` of `rotation_deg = [a, b, c]`.
    pub fn rotation(&self) -> nalgebra::Matrix3<f64> {
        let [a, b, c] = self.rotation_deg.map(f64::to_radians);
        nalgebra::Rotation3::from_euler_angles(a, b, c).into_inner()
    }
}

/// `[filter]`: the filter of a stream's tensions over time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterKeys {
    /// How fast a tension's rate may change [N/s^2].
    pub accel_n_per_s2: f64,
}

/// Settings of the estimator kept with the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Estimation {
    /// The chi2 a cable must save to count as pulling (docs/model.md, "Which cables pull"): 6.63
    /// by default, 0 turns the rule off (the lowest chi2 wins).
    #[serde(default = "default_pull_threshold")]
    pub pull_threshold_chi2: f64,
}

fn default_pull_threshold() -> f64 {
    DEFAULT_PULL_THRESHOLD_CHI2
}

impl Default for Estimation {
    fn default() -> Self {
        Estimation {
            pull_threshold_chi2: DEFAULT_PULL_THRESHOLD_CHI2,
        }
    }
}

impl Estimation {
    fn is_default(&self) -> bool {
        *self == Estimation::default()
    }
}

/// An actuating cable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cable {
    /// Distance of the cable's holes from the disk centre, `r`.
    pub radius_mm: f64,
    /// Angle of the holes in the disk plane from the disk's x axis, `kappa`.
    pub angle_deg: f64,
    /// The disk the cable is tied off at, `tau` (1..=count).
    pub end_disk: usize,
    /// This cable's capstan friction coefficient, when it differs from the environment's
    /// (a calibration with `mu-per-segment` writes one per cable of each segment).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_coefficient: Option<f64>,
    /// The noise of a motor encoder on this cable \[mm\]: present, the cable's displacement
    /// `a1..ar` is a reading (docs/model.md, "More sensors in the same fit").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_noise_mm: Option<f64>,
    /// The encoder's gain `a` (a reading `m` is corrected to `(m - o) / a`). Default 1.
    #[serde(default = "unit_gain", skip_serializing_if = "is_unit_gain")]
    pub encoder_gain: f64,
    /// The encoder's offset `o` \[mm\]. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub encoder_offset_mm: f64,
    /// Encoder counts per mm, when the encoder's readings arrive in counts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_counts_per_mm: Option<f64>,
    /// How much the cable stretches under tension [mm/N], as its encoder sees it. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub stretch_mm_per_n: f64,
    /// The noise of a load cell on this cable \[N\]: present, its tension `f1..fr` is a reading.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load_cell_noise_n: Option<f64>,
    /// The load cell's gain. Default 1.
    #[serde(default = "unit_gain", skip_serializing_if = "is_unit_gain")]
    pub load_cell_gain: f64,
    /// The load cell's offset \[N\]. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub load_cell_offset_n: f64,
}

impl Cable {
    /// The friction coefficient at this cable's holes: its own, or the environment's.
    pub fn friction(&self, environment: &Environment) -> f64 {
        self.friction_coefficient
            .unwrap_or(environment.friction_coefficient)
    }
}

/// A sensing cable: like an actuating one, plus the optional encoder scale of its reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensingCable {
    /// Distance of the cable's holes from the disk centre, `r` \[mm\].
    pub radius_mm: f64,
    /// Angle of the holes in the disk plane from the disk's x axis, `kappa` \[deg\].
    pub angle_deg: f64,
    /// The disk the cable is tied off at, `tau` (1..=count).
    pub end_disk: usize,
    /// Encoder counts per mm of displacement, when the reading arrives in counts. A negative
    /// value flips the sign (an encoder mounted the other way round).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counts_per_mm: Option<f64>,
    /// Gain `a` of the reading (docs/model.md, "Calibration"): a reading `m` in mm is corrected to
    /// `(m - offset_mm) / gain` before any tare. Default 1.
    #[serde(default = "unit_gain", skip_serializing_if = "is_unit_gain")]
    pub gain: f64,
    /// Offset `o` of the reading \[mm\]. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub offset_mm: f64,
    /// Standard deviation of this channel's reading \[mm\]; `[measurement] noise_mm` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_mm: Option<f64>,
    /// This channel's model error \[mm\]; `[measurement] model_error_mm` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_error_mm: Option<f64>,
}

fn unit_gain() -> f64 {
    1.0
}

fn is_unit_gain(g: &f64) -> bool {
    *g == 1.0
}

fn is_zero(o: &f64) -> bool {
    *o == 0.0
}

/// Why a profile could not be loaded. Every message names the file; checks name the key.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ProfileError {
    /// The file could not be read.
    #[error("{path}: cannot read the profile: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why it could not be read.
        reason: String,
    },
    /// The text is not TOML, or not a profile's keys and types.
    #[error("{path}: {message}")]
    Parse {
        /// Where the text came from: the file, or `built-in NAME`.
        path: String,
        /// The parser's message, with the line it is about.
        message: String,
    },
    /// A key has a value the model cannot use.
    #[error("{path}: {key}: {message}")]
    Invalid {
        /// Where the text came from: the file, or `built-in NAME`.
        path: String,
        /// The key, dotted and 1-based as in the file (`disks.count`, `sensing[1].noise_mm`).
        key: String,
        /// What is wrong with the value.
        message: String,
    },
    /// Neither a file nor a built-in profile has this name.
    #[error(
        "no profile file or built-in profile named '{0}' (built-ins: single-3, single-4, two-6)"
    )]
    UnknownName(String),
    /// A log with no profile copy beside it and no `--profile`: which robot is unknown.
    #[error("{log}: which robot is unknown: no profile copy {beside} beside it; add {hint}")]
    Unknown {
        /// The log.
        log: String,
        /// The profile copy it would have beside it.
        beside: String,
        /// The `--profile` to add.
        hint: String,
    },
}

impl ProfileError {
    /// The key the error is about, when it is about one key.
    pub fn key(&self) -> Option<&str> {
        match self {
            ProfileError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

/// The most disks a profile may have. Measured (docs/files.md, "Robot profiles"): an estimate of the
/// model's own displacements takes 0.03 s at 8 disks, 0.16-0.22 s at 64, 0.52 s at 100 and
/// 0.85 s at 160 (single-3 without gravity, one core of a shared machine), and two segments
/// try three times the slack choices; 64 keeps every estimate well under a second.
pub const MAX_DISKS: usize = 64;

/// The most segments a profile may have (actuating cables ending at one disk form one).
pub const MAX_SEGMENTS: usize = 3;

/// The most actuating cables one segment may have: 4 in a robot of one segment, 3 in a robot
/// of more ([`MAX_CABLES_PER_SEGMENT_OF_MANY`]).
pub const MAX_CABLES_PER_SEGMENT: usize = 4;

/// The most actuating cables a segment may have when the robot has more than one: measured,
/// 64 disks with segments of four and two cables took 7-15 s an estimate (debug build), with
/// two of three 0.3-0.4 s.
pub const MAX_CABLES_PER_SEGMENT_OF_MANY: usize = 3;

/// The most slack choices (the product of the segments' cable counts: one slack cable per
/// segment) a profile may have: 27, three segments of three (`profiles/three-9.toml`). An
/// estimate fits every choice; measured (docs/files.md, "Robot profiles", debug build), a robot of 64
/// disks with two segments of four cables (16 choices) took 3 s to over 30 s an estimate.
pub const MAX_SLACK_CHOICES: usize = 27;

/// The most sensing cables a profile may have.
pub const MAX_SENSING: usize = 12;

/// The largest product of the disk count and the slack choices: an estimate's cost grows
/// with both (each choice is a fit of the whole robot). 192 is single-3 at 64 disks
/// ([`MAX_DISKS`]), two-6 at 21, three segments of two at 24. Measured in a release build,
/// the slowest of 25 noisy random readings at this bound took 0.01-0.16 s; two-6 at 36 disks
/// (324) took 4.2 s and found no fit at 1 N, at 64 disks (576) up to 0.83 s. A robot of at
/// most [`SHORT_ROBOT_DISKS`] disks is exempt.
pub const MAX_DISK_CHOICES: usize = 192;

/// Disks at most of a robot exempt from [`MAX_DISK_CHOICES`]: three-9 (12 disks, 27 choices)
/// estimated the slowest of 25 noisy random readings in 0.03 s (release build).
pub const SHORT_ROBOT_DISKS: usize = 12;

/// The most disks of a robot with a segment of 4 cables (one of them slack leaves three
/// free tensions for two bending directions, a fit the estimator converges on slowly):
/// measured in a release build, the slowest of 25 noisy random readings took 0.26 s at 16
/// disks, 1.0-1.3 s at 24 and 32, 4-7 s at 64.
pub const MAX_DISKS_WITH_FOUR_CABLES: usize = 16;

/// The longest `name` \[characters\] (it is in every log row and the app's header).
pub const MAX_NAME_CHARS: usize = 64;

/// The longest `description` \[characters\].
pub const MAX_DESCRIPTION_CHARS: usize = 1000;

/// The largest profile file read \[bytes\]: the built-ins are 2 kB.
pub const MAX_PROFILE_BYTES: u64 = 1 << 20;

/// Bounds of the numbers a profile may hold (outside them no bench robot is meant, and the
/// numerics are not tried): `(key, low, high)`.
const BOUNDS: [(&str, f64, f64); 13] = [
    ("gain", 1e-2, 1e2),
    ("offset_mm", -1e3, 1e3),
    ("noise_mm", NOISE_MM_RANGE.0, NOISE_MM_RANGE.1),
    ("max_tension_n", 1e-3, 1e5),
    ("disks.spacing_mm", 0.1, 1000.0),
    ("disks.mass_kg", 0.0, 10.0),
    ("core.youngs_modulus_pa", 1e3, 1e13),
    ("core.shear_modulus_pa", 1e3, 1e13),
    ("core.second_moment_m4", 1e-24, 1e-3),
    ("core.polar_moment_m4", 1e-24, 1e-3),
    ("environment.gravity_mps2", -100.0, 100.0),
    ("radius_mm", 0.01, 500.0),
    ("angle_deg", -3600.0, 3600.0),
];

/// The bounds of `key` in [`BOUNDS`] (cable keys by their last part).
fn bounds(key: &str) -> (f64, f64) {
    let last = key.rsplit('.').next().unwrap_or(key);
    BOUNDS
        .iter()
        .find(|(k, _, _)| *k == key || *k == last)
        .map_or((f64::MIN, f64::MAX), |&(_, lo, hi)| (lo, hi))
}

/// The closest two cable holes may be, centre to centre [mm]: closer, they are one hole (a
/// duplicated cable) or overlap, and the estimator cannot tell their tensions apart.
const MIN_HOLE_SPACING_MM: f64 = 1.0;

/// The text a profile was read from: kept for the profile copy beside logs, which is the
/// file's bytes as read. Not part of the profile's value (profiles compare equal without it).
#[derive(Clone, Default)]
pub struct SourceText(Option<std::sync::Arc<str>>);

impl std::fmt::Debug for SourceText {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            Some(t) => write!(f, "SourceText({} bytes)", t.len()),
            None => write!(f, "SourceText(none)"),
        }
    }
}

impl PartialEq for SourceText {
    fn eq(&self, _: &SourceText) -> bool {
        true
    }
}

/// The profiles shipped inside the binary: `(name, TOML text)`.
pub const BUILTIN_PROFILES: [(&str, &str); 3] = [
    ("single-3", include_str!("../../profiles/single-3.toml")),
    ("single-4", include_str!("../../profiles/single-4.toml")),
    ("two-6", include_str!("../../profiles/two-6.toml")),
];

impl Profile {
    /// Parses and checks a profile. `origin` names the file in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Profile, ProfileError> {
        let mut profile: Profile = toml::from_str(text).map_err(|e| ProfileError::Parse {
            path: origin.to_string(),
            message: parse_message(text, &e),
        })?;
        profile.validate(origin)?;
        profile.check_solvable(origin)?;
        profile.source_text = SourceText(Some(text.into()));
        Ok(profile)
    }

    /// The text the profile was read from (a file's bytes, or a built-in's), if it was.
    pub fn source_text(&self) -> Option<&str> {
        self.source_text.0.as_deref()
    }

    /// Refuses a robot whose unloaded shape does not solve: a core too soft (or disks too
    /// heavy, or too many) to carry their own weight, found by the zero-tension solve.
    pub fn check_solvable(&self, origin: &str) -> Result<(), ProfileError> {
        let robot = Robot::from_profile(self);
        rest_equilibrium(&robot, &SolverOptions::default())
            .map(|_| ())
            .map_err(|e| ProfileError::Invalid {
                path: origin.to_string(),
                key: "core".into(),
                message: format!(
                    "the robot cannot hold its own shape unloaded (the core is too soft for \
                     the weight and length of {} disks of {} kg at {} mm): {e}",
                    self.disks.count, self.disks.mass_kg, self.disks.spacing_mm
                ),
            })
    }

    /// Reads and checks a profile file.
    pub fn from_file(path: &Path) -> Result<Profile, ProfileError> {
        let origin = path.display().to_string();
        let text = read_profile_file(path).map_err(|e| ProfileError::Read {
            path: origin.clone(),
            reason: e.to_string(),
        })?;
        Profile::from_toml_str(&text, &origin)
    }

    /// A built-in profile by name (`single-3`, `single-4`, `two-6`).
    pub fn builtin(name: &str) -> Option<Profile> {
        BUILTIN_PROFILES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, text)| {
                Profile::from_toml_str(text, &format!("built-in {n}"))
                    .expect("built-in profiles are checked by the tests")
            })
    }

    /// The default profile: the built-in single-3.
    pub fn default_builtin() -> Profile {
        Profile::builtin("single-3").expect("single-3 is built in")
    }

    /// Resolves a command-line `--profile` value: an existing file path, or else a built-in
    /// name (also looked up as `profiles/NAME.toml`).
    pub fn resolve(spec: &str) -> Result<(Profile, Option<PathBuf>), ProfileError> {
        let path = Path::new(spec);
        if path.is_file() {
            return Profile::from_file(path).map(|p| (p, Some(path.to_path_buf())));
        }
        if spec.ends_with(".toml") || spec.contains('/') {
            return Err(ProfileError::Read {
                path: spec.to_string(),
                reason: if path.exists() {
                    "not a regular file (a folder, a FIFO or a device)"
                } else {
                    "no such file"
                }
                .to_string(),
            });
        }
        let local = Path::new("profiles").join(format!("{spec}.toml"));
        if local.is_file() {
            return Profile::from_file(&local).map(|p| (p, Some(local)));
        }
        Profile::builtin(spec)
            .map(|p| (p, None))
            .ok_or_else(|| ProfileError::UnknownName(spec.to_string()))
    }

    /// The instrument noise of each sensing channel's reading \[mm\], in cable order: the
    /// cable's own `noise_mm`, else `[measurement] noise_mm` (0.02 mm when absent).
    pub fn sensing_noise_mm(&self) -> Vec<f64> {
        self.sensing
            .iter()
            .map(|c| c.noise_mm.unwrap_or(self.measurement.noise_mm))
            .collect()
    }

    /// The model error of each sensing channel \[mm\], in cable order: the cable's own
    /// `model_error_mm`, else `[measurement] model_error_mm` (0 when absent).
    pub fn sensing_model_error_mm(&self) -> Vec<f64> {
        self.sensing
            .iter()
            .map(|c| c.model_error_mm.unwrap_or(self.measurement.model_error_mm))
            .collect()
    }

    /// The standard deviation `sigma_j = sqrt(noise_j^2 + model_error_j^2)` of each sensing
    /// channel's reading \[mm\], in cable order (docs/model.md, "Measurement noise").
    pub fn sensing_sigma_mm(&self) -> Vec<f64> {
        combined_sigma_mm(&self.sensing_noise_mm(), &self.sensing_model_error_mm())
    }

    /// The profile as TOML, for writing beside a session log.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Refuses a robot too large to estimate within a second (docs/files.md, "Robot profiles"):
    /// more than [`MAX_SEGMENTS`] segments, [`MAX_CABLES_PER_SEGMENT`] cables in one
    /// ([`MAX_CABLES_PER_SEGMENT_OF_MANY`] when there are more segments),
    /// [`MAX_SLACK_CHOICES`] slack choices or [`MAX_SENSING`] sensing cables, more disks
    /// than [`MAX_DISK_CHOICES`] and [`MAX_DISKS_WITH_FOUR_CABLES`] allow. The cables' end
    /// disks must be valid.
    fn check_size(&self, origin: &str) -> Result<(), ProfileError> {
        let bad = |key: &str, message: String| {
            Err(ProfileError::Invalid {
                path: origin.to_string(),
                key: key.to_string(),
                message,
            })
        };
        let m = self.sensing.len();
        if m > MAX_SENSING {
            return bad(
                "sensing",
                format!("at most {MAX_SENSING} sensing cables (got {m})"),
            );
        }
        let mut ends: Vec<usize> = self.actuating.iter().map(|c| c.end_disk).collect();
        ends.sort_unstable();
        ends.dedup();
        if ends.len() > MAX_SEGMENTS {
            return bad(
                "actuating",
                format!(
                    "at most {MAX_SEGMENTS} segments (actuating cables ending at one disk), got \
                     {} (ending at disks {})",
                    ends.len(),
                    ends.iter()
                        .map(usize::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        }
        let mut choices = 1usize;
        let (most, robot) = if ends.len() > 1 {
            (
                MAX_CABLES_PER_SEGMENT_OF_MANY,
                " in a robot of more than one segment",
            )
        } else {
            (MAX_CABLES_PER_SEGMENT, "")
        };
        for end in &ends {
            let count = self.actuating.iter().filter(|c| c.end_disk == *end).count();
            if count > most {
                return bad(
                    "actuating",
                    format!(
                        "the segment ending at disk {end} has {count} actuating cables; at \
                         most {most}{robot}"
                    ),
                );
            }
            choices *= count;
        }
        if choices > MAX_SLACK_CHOICES {
            return bad(
                "actuating",
                format!(
                    "{choices} slack choices (the product of the segments' cable counts), at \
                     most {MAX_SLACK_CHOICES}: every estimate fits each of them"
                ),
            );
        }
        let n = self.disks.count;
        if n * choices > MAX_DISK_CHOICES && n > SHORT_ROBOT_DISKS {
            return bad(
                "disks.count",
                format!(
                    "{n} disks with {choices} slack choices: at most {MAX_DISK_CHOICES} disks \
                     times slack choices (an estimate fits the whole robot for each), here at \
                     most {} disks",
                    (MAX_DISK_CHOICES / choices).max(SHORT_ROBOT_DISKS)
                ),
            );
        }
        let four = ends
            .iter()
            .any(|end| self.actuating.iter().filter(|c| c.end_disk == *end).count() >= 4);
        if four && n > MAX_DISKS_WITH_FOUR_CABLES {
            return bad(
                "disks.count",
                format!(
                    "{n} disks with a segment of 4 actuating cables: at most \
                     {MAX_DISKS_WITH_FOUR_CABLES} (its estimates converge slowly)"
                ),
            );
        }
        Ok(())
    }

    /// Checks every value a TOML parser cannot: finiteness, signs, cable end disks.
    pub fn validate(&self, origin: &str) -> Result<(), ProfileError> {
        let bad = |key: String, message: String| {
            Err(ProfileError::Invalid {
                path: origin.to_string(),
                key,
                message,
            })
        };
        let positive = |key: &str, v: f64| -> Result<(), ProfileError> {
            if !v.is_finite() {
                bad(
                    key.to_string(),
                    format!("must be a finite number (got {})", short_number(v)),
                )
            } else if v <= 0.0 {
                bad(
                    key.to_string(),
                    format!("must be greater than 0 (got {})", short_number(v)),
                )
            } else {
                Ok(())
            }
        };
        if self.name.trim().is_empty() {
            return bad("name".into(), "must not be empty".into());
        }
        // A name is in every log row and on the screen: one short line of text.
        for (key, text, most) in [
            ("name", &self.name, MAX_NAME_CHARS),
            ("description", &self.description, MAX_DESCRIPTION_CHARS),
        ] {
            if text.chars().any(char::is_control) {
                return bad(
                    key.into(),
                    "must be one line of text, without control characters (a line break, a \
                     tab, an escape sequence)"
                        .into(),
                );
            }
            let chars = text.chars().count();
            if chars > most {
                return bad(
                    key.into(),
                    format!("must be at most {most} characters (got {chars})"),
                );
            }
        }
        let n = self.disks.count;
        if n == 0 {
            return bad("disks.count".into(), "must be at least 1".into());
        }
        if n > MAX_DISKS {
            return bad(
                "disks.count".into(),
                format!("must be at most {MAX_DISKS}, what the solver handles (got {n})"),
            );
        }
        let within = |key: &str, v: f64| -> Result<(), ProfileError> {
            let (lo, hi) = bounds(key);
            if !v.is_finite() {
                bad(
                    key.to_string(),
                    format!("must be a finite number (got {v})"),
                )
            } else if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                bad(
                    key.to_string(),
                    format!("must be from {lo:e} to {hi:e} (got {})", short_number(v)),
                )
            }
        };
        if let Some(t) = self.max_tension_n {
            positive("max_tension_n", t)?;
            within("max_tension_n", t)?;
        }
        positive("disks.spacing_mm", self.disks.spacing_mm)?;
        let m = self.disks.mass_kg;
        if !m.is_finite() || m < 0.0 {
            return bad(
                "disks.mass_kg".into(),
                format!("must be a finite number >= 0 (got {m})"),
            );
        }
        positive("core.youngs_modulus_pa", self.core.youngs_modulus_pa)?;
        positive("core.shear_modulus_pa", self.core.shear_modulus_pa)?;
        positive("core.second_moment_m4", self.core.second_moment_m4)?;
        positive("core.polar_moment_m4", self.core.polar_moment_m4)?;
        within("disks.spacing_mm", self.disks.spacing_mm)?;
        within("disks.mass_kg", self.disks.mass_kg)?;
        within("core.youngs_modulus_pa", self.core.youngs_modulus_pa)?;
        within("core.shear_modulus_pa", self.core.shear_modulus_pa)?;
        within("core.second_moment_m4", self.core.second_moment_m4)?;
        within("core.polar_moment_m4", self.core.polar_moment_m4)?;
        for g in self.environment.gravity_mps2 {
            within("environment.gravity_mps2", g)?;
        }
        if let Some(g) = self
            .environment
            .gravity_mps2
            .iter()
            .find(|g| !g.is_finite())
        {
            return bad(
                "environment.gravity_mps2".into(),
                format!("must be finite (got {g})"),
            );
        }
        let mu = self.environment.friction_coefficient;
        if !mu.is_finite() || !(0.0..=5.0).contains(&mu) {
            return bad(
                "environment.friction_coefficient".into(),
                format!("must be between 0 and 5 (got {mu})"),
            );
        }
        if self.actuating.is_empty() {
            return bad(
                "actuating".into(),
                "at least one actuating cable is needed".into(),
            );
        }
        let cables = self
            .actuating
            .iter()
            .map(|c| ("actuating", c.radius_mm, c.angle_deg, c.end_disk))
            .enumerate()
            .chain(
                self.sensing
                    .iter()
                    .map(|c| ("sensing", c.radius_mm, c.angle_deg, c.end_disk))
                    .enumerate(),
            );
        for (i, (kind, radius, angle, end)) in cables {
            let key = |field: &str| format!("{kind}[{}].{field}", i + 1);
            positive(&key("radius_mm"), radius)?;
            within(&key("radius_mm"), radius)?;
            if !angle.is_finite() {
                return bad(
                    key("angle_deg"),
                    format!("must be a finite number (got {angle})"),
                );
            }
            within(&key("angle_deg"), angle)?;
            if end == 0 || end > n {
                return bad(
                    key("end_disk"),
                    format!("must be a disk from 1 to {n} (got {end})"),
                );
            }
        }
        self.check_size(origin)?;
        positive("measurement.noise_mm", self.measurement.noise_mm)?;
        within("measurement.noise_mm", self.measurement.noise_mm)?;
        let ranged = |key: String, v: f64, range: (f64, f64)| match check_range(v, range, "") {
            Ok(()) => Ok(()),
            Err(message) => bad(key, message.to_string()),
        };
        ranged(
            "measurement.model_error_mm".into(),
            self.measurement.model_error_mm,
            MODEL_ERROR_MM_RANGE,
        )?;
        ranged(
            "estimation.pull_threshold_chi2".into(),
            self.estimation.pull_threshold_chi2,
            PULL_THRESHOLD_RANGE,
        )?;
        for (i, c) in self.sensing.iter().enumerate() {
            if let Some(s) = c.noise_mm {
                positive(&format!("sensing[{}].noise_mm", i + 1), s)?;
                within(&format!("sensing[{}].noise_mm", i + 1), s)?;
            }
            if let Some(m) = c.model_error_mm {
                ranged(
                    format!("sensing[{}].model_error_mm", i + 1),
                    m,
                    MODEL_ERROR_MM_RANGE,
                )?;
            }
        }
        for (i, c) in self.sensing.iter().enumerate() {
            if let Some(k) = c.counts_per_mm
                && (!k.is_finite() || !(1e-6..=1e9).contains(&k.abs()))
            {
                return bad(
                    format!("sensing[{}].counts_per_mm", i + 1),
                    format!(
                        "must be a finite non-zero number, |counts_per_mm| from 1e-6 to 1e9 (got {k})"
                    ),
                );
            }
            let key = |field: &str| format!("sensing[{}].{field}", i + 1);
            positive(&key("gain"), c.gain)?;
            within(&key("gain"), c.gain)?;
            if !c.offset_mm.is_finite() {
                return bad(
                    key("offset_mm"),
                    format!(
                        "must be a finite number (got {})",
                        short_number(c.offset_mm)
                    ),
                );
            }
            within(&key("offset_mm"), c.offset_mm)?;
        }
        // Every segment (the actuating cables ending at one disk) needs two cables at least:
        // the estimator takes one of each segment as slack.
        let mut ends: Vec<usize> = self.actuating.iter().map(|c| c.end_disk).collect();
        ends.sort_unstable();
        ends.dedup();
        for end in ends {
            let members: Vec<usize> = (0..self.actuating.len())
                .filter(|&j| self.actuating[j].end_disk == end)
                .collect();
            if members.len() < 2 {
                return bad(
                    format!("actuating[{}].end_disk", members[0] + 1),
                    format!(
                        "the segment ending at disk {end} has one actuating cable; a segment \
                         needs two at least (one of them is taken as slack)"
                    ),
                );
            }
        }
        // No two cables in one hole: every cable passes through disk 1.
        let holes: Vec<(String, f64, f64)> = self
            .actuating
            .iter()
            .enumerate()
            .map(|(i, c)| (format!("actuating[{}]", i + 1), c.radius_mm, c.angle_deg))
            .chain(
                self.sensing
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (format!("sensing[{}]", i + 1), c.radius_mm, c.angle_deg)),
            )
            .collect();
        let at = |r: f64, a: f64| {
            let a = a.to_radians();
            (r * a.cos(), r * a.sin())
        };
        for (k, (name, r, a)) in holes.iter().enumerate() {
            let (x, y) = at(*r, *a);
            if let Some((other, ..)) = holes[..k].iter().find(|(_, r2, a2)| {
                let (x2, y2) = at(*r2, *a2);
                (x - x2).hypot(y - y2) < MIN_HOLE_SPACING_MM
            }) {
                return bad(
                    name.clone(),
                    format!(
                        "is in the same hole as {other} or closer than {MIN_HOLE_SPACING_MM} mm to \
                         it (radius {r} mm, angle {a} deg): a duplicated cable, or two cables \
                         in one hole"
                    ),
                );
            }
        }
        for (i, c) in self.actuating.iter().enumerate() {
            if let Some(mu) = c.friction_coefficient
                && (!mu.is_finite() || !(0.0..=5.0).contains(&mu))
            {
                return bad(
                    format!("actuating[{}].friction_coefficient", i + 1),
                    format!("must be between 0 and 5 (got {mu})"),
                );
            }
        }
        // The other channels' keys (docs/model.md, "More sensors in the same fit").
        for (i, c) in self.actuating.iter().enumerate() {
            let key = |field: &str| format!("actuating[{}].{field}", i + 1);
            let checks = [
                (
                    "encoder_noise_mm",
                    c.encoder_noise_mm,
                    NOISE_MM_RANGE,
                    " mm",
                ),
                ("encoder_gain", Some(c.encoder_gain), GAIN_RANGE, ""),
                (
                    "encoder_offset_mm",
                    Some(c.encoder_offset_mm),
                    OFFSET_MM_RANGE,
                    " mm",
                ),
                (
                    "stretch_mm_per_n",
                    Some(c.stretch_mm_per_n),
                    STRETCH_RANGE,
                    " mm/N",
                ),
                (
                    "load_cell_noise_n",
                    c.load_cell_noise_n,
                    LOAD_CELL_NOISE_RANGE,
                    " N",
                ),
                ("load_cell_gain", Some(c.load_cell_gain), GAIN_RANGE, ""),
                (
                    "load_cell_offset_n",
                    Some(c.load_cell_offset_n),
                    LOAD_CELL_OFFSET_RANGE,
                    " N",
                ),
            ];
            for (field, value, range, unit) in checks {
                if let Some(v) = value
                    && let Err(m) = check_range(v, range, unit)
                {
                    return bad(key(field), m.to_string());
                }
            }
            if let Some(k) = c.encoder_counts_per_mm
                && (!k.is_finite() || !(1e-6..=1e9).contains(&k.abs()))
            {
                return bad(
                    key("encoder_counts_per_mm"),
                    format!(
                        "must be a finite non-zero number, |counts_per_mm| from 1e-6 to 1e9 (got {})",
                        short_number(k)
                    ),
                );
            }
        }
        if let Some(t) = &self.tracker {
            if let Err(m) = check_range(t.noise_mm, TRACKER_NOISE_RANGE, " mm") {
                return bad("tracker.noise_mm".into(), m.to_string());
            }
            for v in t.translation_mm {
                if let Err(m) = check_range(v, (-1e4, 1e4), " mm") {
                    return bad("tracker.translation_mm".into(), m.to_string());
                }
            }
            for v in t.rotation_deg {
                if let Err(m) = check_range(v, (-360.0, 360.0), " deg") {
                    return bad("tracker.rotation_deg".into(), m.to_string());
                }
            }
        }
        if let Some(f) = &self.filter
            && let Err(m) = check_range(f.accel_n_per_s2, FILTER_ACCEL_RANGE, " N/s^2")
        {
            return bad("filter.accel_n_per_s2".into(), m.to_string());
        }
        // Every segment holds one cable at zero; the others are fitted. The readings of a
        // sample must outnumber them, or every reading fits and nothing is tested (docs/model.md,
        // "More sensors in the same fit").
        let segments = {
            let mut e: Vec<usize> = self.actuating.iter().map(|c| c.end_disk).collect();
            e.sort_unstable();
            e.dedup();
            e.len()
        };
        let free = self.actuating.len() - segments;
        let readings = self.sensing.len()
            + self
                .actuating
                .iter()
                .filter(|c| c.encoder_noise_mm.is_some())
                .count()
            + self
                .actuating
                .iter()
                .filter(|c| c.load_cell_noise_n.is_some())
                .count()
            + if self.tracker.is_some() { 3 } else { 0 };
        if readings <= free {
            return bad(
                "sensing".into(),
                format!(
                    "{readings} readings for {free} free tensions (the actuating cables less one \
                     per segment): a robot needs more readings than free tensions, here at least \
                     {} (sensing cables, encoders, load cells, a tracker's three)",
                    free + 1
                ),
            );
        }
        Ok(())
    }
}

/// A profile file's text: a regular file (opened without blocking, so a FIFO is refused,
/// not waited on) of at most [`MAX_PROFILE_BYTES`]. The error's message is the reason alone
/// (the caller names the file).
fn read_profile_file(path: &Path) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind, Read};
    use std::os::unix::fs::OpenOptionsExt;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)?;
    if !file.metadata()?.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "not a regular file (a folder, a FIFO or a device)",
        ));
    }
    let mut bytes = Vec::new();
    file.take(MAX_PROFILE_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_PROFILE_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidData,
            format!("over {MAX_PROFILE_BYTES} bytes: not a profile"),
        ));
    }
    String::from_utf8(bytes).map_err(|_| Error::new(ErrorKind::InvalidData, "not UTF-8 text"))
}

/// A number for a message: as written when short, else in exponent form (`1e-320`, not 320
/// digits).
pub fn short_number(v: f64) -> String {
    let plain = format!("{v}");
    if plain.len() <= 16 {
        plain
    } else {
        format!("{v:e}")
    }
}

/// A number a user gave outside the range it must be in: the message says what it must be
/// (`must be from 0.0001 to 10 mm (got 1e-320)`), for the caller to prefix with the key or
/// flag.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct OutOfRange {
    /// The value given.
    pub value: f64,
    /// The range it must be in (inclusive).
    pub range: (f64, f64),
    /// The unit of the range (` mm`, or empty).
    pub unit: &'static str,
}

impl OutOfRange {
    fn describe(&self) -> String {
        let value_text = short_number(self.value);
        if !self.value.is_finite() {
            format!("must be a finite number (got {value_text})")
        } else {
            format!(
                "must be from {} to {}{} (got {value_text})",
                short_number(self.range.0),
                short_number(self.range.1),
                self.unit
            )
        }
    }
}

/// Checks a number a user gives against `range` (inclusive) in `unit` (` mm`, or empty).
pub fn check_range(value: f64, range: (f64, f64), unit: &'static str) -> Result<(), OutOfRange> {
    if value.is_finite() && (range.0..=range.1).contains(&value) {
        Ok(())
    } else {
        Err(OutOfRange { value, range, unit })
    }
}

impl Profile {
    /// Every reading of one sample, in the order [`Robot::channels`] gives for the robot of
    /// this profile: the sensing cables, the encoders, the load cells, the tracker's x, y, z.
    pub fn channels(&self) -> Vec<super::robot::ChannelKind> {
        use super::robot::ChannelKind;
        let mut out: Vec<ChannelKind> = (0..self.sensing.len()).map(ChannelKind::Sensing).collect();
        let with = |has: fn(&Cable) -> bool| {
            self.actuating
                .iter()
                .enumerate()
                .filter(move |(_, c)| has(c))
                .map(|(j, _)| j)
        };
        out.extend(with(|c| c.encoder_noise_mm.is_some()).map(ChannelKind::Encoder));
        out.extend(with(|c| c.load_cell_noise_n.is_some()).map(ChannelKind::LoadCell));
        if self.tracker.is_some() {
            out.extend((0..3).map(ChannelKind::Tracker));
        }
        out
    }

    /// How channel `kind` is read: its counts per mm (None: it sends mm, or N), its gain `a`
    /// and its offset `o` (a reading `m` is corrected to `(m - o) / a`; the tracker has
    /// neither: its translation is part of its model).
    pub fn channel_scale(&self, kind: super::robot::ChannelKind) -> (Option<f64>, f64, f64) {
        use super::robot::ChannelKind;
        match kind {
            ChannelKind::Sensing(j) => {
                let c = &self.sensing[j];
                (c.counts_per_mm, c.gain, c.offset_mm)
            }
            ChannelKind::Encoder(j) => {
                let c = &self.actuating[j];
                (c.encoder_counts_per_mm, c.encoder_gain, c.encoder_offset_mm)
            }
            ChannelKind::LoadCell(j) => {
                let c = &self.actuating[j];
                (None, c.load_cell_gain, c.load_cell_offset_n)
            }
            ChannelKind::Tracker(_) => (None, 1.0, 0.0),
        }
    }

    /// Readings as received (in mm, N for a load cell; counts already converted) corrected
    /// for each channel's gain and offset, in [`Profile::channels`] order; values past the
    /// channels are kept as they are.
    pub fn corrected_readings(&self, readings: &[f64]) -> Vec<f64> {
        let kinds = self.channels();
        readings
            .iter()
            .enumerate()
            .map(|(k, &m)| match kinds.get(k) {
                Some(&kind) => {
                    let (_, a, o) = self.channel_scale(kind);
                    (m - o) / a
                }
                None => m,
            })
            .collect()
    }
}

impl Robot {
    /// Builds the model from a profile that has passed [`Profile::validate`].
    pub fn from_profile(p: &Profile) -> Robot {
        let l0 = p.disks.spacing_mm * 1e-3;
        let actuating: Vec<CableGeometry> = p
            .actuating
            .iter()
            .map(|c| CableGeometry::new(c.radius_mm, c.angle_deg, c.end_disk))
            .collect();
        let mut ends: Vec<usize> = actuating.iter().map(|c| c.tau).collect();
        ends.sort_unstable();
        ends.dedup();
        let segments = ends
            .iter()
            .map(|&tau| {
                (0..actuating.len())
                    .filter(|&j| actuating[j].tau == tau)
                    .collect()
            })
            .collect();
        Robot {
            name: p.name.clone(),
            n: p.disks.count,
            l0,
            k_bend: p.core.youngs_modulus_pa * p.core.second_moment_m4 * l0,
            k_twist: p.core.shear_modulus_pa * p.core.polar_moment_m4 / l0,
            mass: p.disks.mass_kg,
            gravity: nalgebra::Vector3::from(p.environment.gravity_mps2),
            mu: p.environment.friction_coefficient,
            friction: p
                .actuating
                .iter()
                .map(|c| c.friction(&p.environment))
                .collect(),
            actuating,
            sensing: p
                .sensing
                .iter()
                .map(|c| CableGeometry::new(c.radius_mm, c.angle_deg, c.end_disk))
                .collect(),
            sensing_noise_mm: p.sensing_noise_mm(),
            sensing_model_error_mm: p.sensing_model_error_mm(),
            pull_threshold_chi2: p.estimation.pull_threshold_chi2,
            segments,
            encoders: p
                .actuating
                .iter()
                .enumerate()
                .filter_map(|(j, c)| {
                    c.encoder_noise_mm
                        .map(|noise_mm| super::robot::EncoderChannel {
                            cable: j,
                            stretch_mm_per_n: c.stretch_mm_per_n,
                            noise_mm,
                        })
                })
                .collect(),
            load_cells: p
                .actuating
                .iter()
                .enumerate()
                .filter_map(|(j, c)| {
                    c.load_cell_noise_n
                        .map(|noise_n| super::robot::LoadCellChannel { cable: j, noise_n })
                })
                .collect(),
            tracker: p.tracker.as_ref().map(|t| super::robot::TrackerChannel {
                rotation: t.rotation(),
                translation_mm: nalgebra::Vector3::from(t.translation_mm),
                noise_mm: t.noise_mm,
            }),
        }
    }
}

/// The TOML parser's message, with the line number and, where the error points into a
/// `key = value` line, the full key (`disks.spacing_mm`, `actuating[2].radius_mm`).
fn parse_message(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().to_string();
    let Some(span) = e.span() else {
        return msg;
    };
    let start = span.start.min(text.len());
    let line = text[..start].matches('\n').count() + 1;
    let this_line = text.lines().nth(line - 1).unwrap_or("");
    match key_of_line(text, line, this_line) {
        Some(key) if !msg.contains(&format!("`{}`", key.rsplit('.').next().unwrap_or(""))) => {
            format!("line {line}: {key}: {msg}")
        }
        _ => format!("line {line}: {msg}"),
    }
}

/// The dotted key assigned on line `line` (1-based), qualified by the table it is in.
fn key_of_line(text: &str, line: usize, this_line: &str) -> Option<String> {
    let (name, _) = this_line.split_once('=')?;
    let name = name.trim();
    if name.is_empty() || name.starts_with('#') || name.starts_with('[') {
        return None;
    }
    let mut table = String::new();
    let mut counts: std::collections::HashMap<String, usize> = Default::default();
    for l in text.lines().take(line - 1) {
        let l = l.trim();
        if let Some(inner) = l.strip_prefix("[[").and_then(|r| r.split_once("]]")) {
            let n = counts.entry(inner.0.trim().to_string()).or_default();
            *n += 1;
            table = format!("{}[{n}]", inner.0.trim());
        } else if let Some(inner) = l.strip_prefix('[').and_then(|r| r.split_once(']')) {
            table = inner.0.trim().to_string();
        }
    }
    Some(if table.is_empty() {
        name.to_string()
    } else {
        format!("{table}.{name}")
    })
}
