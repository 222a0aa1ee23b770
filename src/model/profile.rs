//! Robot profiles: the hand-written TOML description of one robot, its loading and checking.
//!
//! A profile is in the units a lab user measures (mm, degrees, Pa, kg); [`crate::model::Robot`]
//! turns it into the SI form the numerics use.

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
    pub disks: Disks,
    pub core: Core,
    pub environment: Environment,
    /// How precise the displacement readings are (MODEL.md, "Measurement noise"). Absent: the
    /// default noise of 0.02 mm on every channel.
    #[serde(default)]
    pub measurement: Measurement,
    /// Actuating cables, numbered 1.. in file order.
    pub actuating: Vec<Cable>,
    /// Sensing (passive) cables, numbered 1.. in file order.
    pub sensing: Vec<SensingCable>,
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
    pub gravity_mps2: [f64; 3],
    /// Capstan friction coefficient `mu` at every hole.
    pub friction_coefficient: f64,
}

/// The default standard deviation of a displacement reading [mm], when a profile gives none.
pub const DEFAULT_NOISE_MM: f64 = 0.02;

/// The measurement: the noise of the readings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Measurement {
    /// Standard deviation `sigma` of every sensing channel's reading [mm], unless the cable's
    /// own `noise_mm` says otherwise.
    #[serde(default = "default_noise_mm")]
    pub noise_mm: f64,
}

fn default_noise_mm() -> f64 {
    DEFAULT_NOISE_MM
}

impl Default for Measurement {
    fn default() -> Self {
        Measurement {
            noise_mm: DEFAULT_NOISE_MM,
        }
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
    pub radius_mm: f64,
    pub angle_deg: f64,
    pub end_disk: usize,
    /// Encoder counts per mm of displacement, when the reading arrives in counts. A negative
    /// value flips the sign (an encoder mounted the other way round).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counts_per_mm: Option<f64>,
    /// Gain `a` of the reading (MODEL.md, "Calibration"): a reading `m` in mm is corrected to
    /// `(m - offset_mm) / gain` before any tare. Default 1.
    #[serde(default = "unit_gain", skip_serializing_if = "is_unit_gain")]
    pub gain: f64,
    /// Offset `o` of the reading [mm]. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub offset_mm: f64,
    /// Standard deviation of this channel's reading [mm]; `[measurement] noise_mm` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_mm: Option<f64>,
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
    #[error("{path}: cannot read the profile: {reason}")]
    Read { path: String, reason: String },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{path}: {key}: {message}")]
    Invalid {
        path: String,
        key: String,
        message: String,
    },
    #[error(
        "no profile file or built-in profile named '{0}' (built-ins: single-3, single-4, two-6)"
    )]
    UnknownName(String),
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

/// The profiles shipped inside the binary: `(name, TOML text)`.
pub const BUILTIN_PROFILES: [(&str, &str); 3] = [
    ("single-3", include_str!("../../profiles/single-3.toml")),
    ("single-4", include_str!("../../profiles/single-4.toml")),
    ("two-6", include_str!("../../profiles/two-6.toml")),
];

impl Profile {
    /// Parses and checks a profile. `origin` names the file in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Profile, ProfileError> {
        let profile: Profile = toml::from_str(text).map_err(|e| ProfileError::Parse {
            path: origin.to_string(),
            message: parse_message(text, &e),
        })?;
        profile.validate(origin)?;
        Ok(profile)
    }

    /// Reads and checks a profile file.
    pub fn from_file(path: &Path) -> Result<Profile, ProfileError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ProfileError::Read {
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
                reason: "no such file".to_string(),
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

    /// The standard deviation `sigma_j` of each sensing channel's reading [mm], in cable order:
    /// the cable's own `noise_mm`, else `[measurement] noise_mm` (0.02 mm when absent).
    pub fn sensing_sigma_mm(&self) -> Vec<f64> {
        self.sensing
            .iter()
            .map(|c| c.noise_mm.unwrap_or(self.measurement.noise_mm))
            .collect()
    }

    /// The profile as TOML, for writing beside a session log.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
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
                    format!("must be a finite number (got {v})"),
                )
            } else if v <= 0.0 {
                bad(key.to_string(), format!("must be greater than 0 (got {v})"))
            } else {
                Ok(())
            }
        };
        if self.name.trim().is_empty() {
            return bad("name".into(), "must not be empty".into());
        }
        let n = self.disks.count;
        if n == 0 {
            return bad("disks.count".into(), "must be at least 1".into());
        }
        if n > 200 {
            return bad(
                "disks.count".into(),
                format!("must be at most 200 (got {n})"),
            );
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
        if self.sensing.is_empty() {
            return bad(
                "sensing".into(),
                "at least one sensing cable is needed".into(),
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
            if !angle.is_finite() {
                return bad(
                    key("angle_deg"),
                    format!("must be a finite number (got {angle})"),
                );
            }
            if end == 0 || end > n {
                return bad(
                    key("end_disk"),
                    format!("must be a disk from 1 to {n} (got {end})"),
                );
            }
        }
        positive("measurement.noise_mm", self.measurement.noise_mm)?;
        for (i, c) in self.sensing.iter().enumerate() {
            if let Some(s) = c.noise_mm {
                positive(&format!("sensing[{}].noise_mm", i + 1), s)?;
            }
        }
        for (i, c) in self.sensing.iter().enumerate() {
            if let Some(k) = c.counts_per_mm
                && (!k.is_finite() || k == 0.0)
            {
                return bad(
                    format!("sensing[{}].counts_per_mm", i + 1),
                    format!("must be a finite non-zero number (got {k})"),
                );
            }
            let key = |field: &str| format!("sensing[{}].{field}", i + 1);
            positive(&key("gain"), c.gain)?;
            if !c.offset_mm.is_finite() {
                return bad(
                    key("offset_mm"),
                    format!("must be a finite number (got {})", c.offset_mm),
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
        Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load_and_match_model_md() {
        for (name, _) in BUILTIN_PROFILES {
            let p = Profile::builtin(name).unwrap();
            assert_eq!(p.name, name);
            assert_eq!(p.disks.count, 8);
            assert_eq!(p.disks.spacing_mm, 30.0);
            assert_eq!(p.environment.gravity_mps2, [-9.81, 0.0, 0.0]);
            assert_eq!(p.environment.friction_coefficient, 0.15);
            assert!(p.actuating.iter().all(|c| c.radius_mm == 12.5));
            assert!(p.sensing.iter().all(|c| c.radius_mm == 8.5));
        }
        let two = Profile::builtin("two-6").unwrap();
        let ends: Vec<usize> = two.actuating.iter().map(|c| c.end_disk).collect();
        assert_eq!(ends, [4, 4, 4, 8, 8, 8]);
        assert_eq!(Profile::builtin("single-4").unwrap().sensing.len(), 4);
    }

    #[test]
    fn round_trips_through_toml() {
        let p = Profile::default_builtin();
        let again = Profile::from_toml_str(&p.to_toml_string(), "copy").unwrap();
        assert_eq!(p, again);
    }
}
