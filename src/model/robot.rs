//! The robot in the SI units the numerics use, built from a checked profile
//! (`Robot::from_profile` is in `profile.rs`, so that loading can solve the unloaded robot).

use nalgebra::{Matrix3, Vector3};

/// One cable's geometry: its hole vector `h` in every disk frame and its end disk `tau`.
#[derive(Debug, Clone, PartialEq)]
pub struct CableGeometry {
    /// `h_j = r_j (cos kappa_j, sin kappa_j, 0)` \[m\].
    pub h: Vector3<f64>,
    /// The disk the cable is tied off at (1-based).
    pub tau: usize,
}

impl CableGeometry {
    pub(crate) fn new(radius_mm: f64, angle_deg: f64, tau: usize) -> Self {
        let (s, c) = angle_deg.to_radians().sin_cos();
        CableGeometry {
            h: Vector3::new(c, s, 0.0) * (radius_mm * 1e-3),
            tau,
        }
    }
}

/// The numerical model of one robot (docs/model.md, "Geometry").
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The profile's name.
    pub name: String,
    /// Number of disks `n`; the coordinates are `3 n`.
    pub n: usize,
    /// Disk spacing `L0` \[m\].
    pub l0: f64,
    /// Bending stiffness term `E I_xx L0` [N m^3]: `dU/dbeta = k_bend beta`.
    pub k_bend: f64,
    /// Torsion stiffness term `G J_zz / L0` [N m]: `dU/deps = k_twist eps`.
    pub k_twist: f64,
    /// Mass of each disk \[kg\].
    pub mass: f64,
    /// Gravity in the base frame [m/s^2].
    pub gravity: Vector3<f64>,
    /// Capstan friction coefficient `mu` of the environment.
    pub mu: f64,
    /// Friction coefficient at the holes of each actuating cable (the environment's `mu`
    /// unless the cable has its own).
    pub friction: Vec<f64>,
    /// The actuating cables, in profile order.
    pub actuating: Vec<CableGeometry>,
    /// The sensing cables, in profile order.
    pub sensing: Vec<CableGeometry>,
    /// The instrument noise of each sensing channel's reading \[mm\]
    /// ([`crate::model::Profile::sensing_noise_mm`]).
    pub sensing_noise_mm: Vec<f64>,
    /// The model error of each sensing channel \[mm\]
    /// ([`crate::model::Profile::sensing_model_error_mm`]).
    pub sensing_model_error_mm: Vec<f64>,
    /// The chi2 a cable must save to count as pulling (`[estimation] pull_threshold_chi2`).
    pub pull_threshold_chi2: f64,
    /// Actuating cable indices (0-based) grouped by end disk, proximal segment first.
    pub segments: Vec<Vec<usize>>,
    /// The motor encoders on actuating cables, in cable order (docs/model.md, "More sensors in the same fit").
    pub encoders: Vec<EncoderChannel>,
    /// The load cells on actuating cables, in cable order.
    pub load_cells: Vec<LoadCellChannel>,
    /// The tip tracker, if the bench has one.
    pub tracker: Option<TrackerChannel>,
}

/// A motor encoder on an actuating cable: it reads the cable's displacement `lambda` and the
/// cable's stretch, `lambda + c T` \[mm\] (its gain and offset are corrected before the fit).
#[derive(Debug, Clone, PartialEq)]
pub struct EncoderChannel {
    /// The actuating cable (0-based).
    pub cable: usize,
    /// The stretch `c` [mm/N].
    pub stretch_mm_per_n: f64,
    /// The encoder's noise \[mm\].
    pub noise_mm: f64,
}

/// A load cell on an actuating cable: it reads the tension at the base \[N\] (its gain and
/// offset are corrected before the fit).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadCellChannel {
    /// The actuating cable (0-based).
    pub cable: usize,
    /// The load cell's noise \[N\].
    pub noise_n: f64,
}

/// A tip tracker: it reads the tip `R p_tip + t` in its own frame \[mm\], x, y and z.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerChannel {
    /// From the base frame to the tracker's.
    pub rotation: Matrix3<f64>,
    /// The base origin in the tracker's frame \[mm\].
    pub translation_mm: Vector3<f64>,
    /// The noise of each axis \[mm\].
    pub noise_mm: f64,
}

/// What kind of quantity a reading is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelKind {
    /// Sensing cable `j` (0-based): its displacement \[mm\].
    Sensing(usize),
    /// The encoder of actuating cable `j`: its displacement and stretch \[mm\].
    Encoder(usize),
    /// The load cell of actuating cable `j` \[N\].
    LoadCell(usize),
    /// The tracker's tip coordinate (0: x, 1: y, 2: z) \[mm\].
    Tracker(usize),
}

impl ChannelKind {
    /// The reading's name in streams, files and logs: `d2`, `a1`, `f3`, `px`.
    pub fn name(self) -> String {
        match self {
            ChannelKind::Sensing(j) => format!("d{}", j + 1),
            ChannelKind::Encoder(j) => format!("a{}", j + 1),
            ChannelKind::LoadCell(j) => format!("f{}", j + 1),
            ChannelKind::Tracker(k) => ["px", "py", "pz"][k.min(2)].to_string(),
        }
    }

    /// The reading's column in logs, exports and batch inputs: the stream name for a cable's
    /// reading (`d2`, `a1`, `f3`); `tracker_x_mm`, `tracker_y_mm`, `tracker_z_mm` for the
    /// tracker, a measured tip in the tracker's frame that no one can take for the estimated
    /// `tip_x_mm` (in the base frame).
    pub fn column(self) -> String {
        match self {
            ChannelKind::Tracker(k) => format!("tracker_{}_mm", ["x", "y", "z"][k.min(2)]),
            other => other.name(),
        }
    }

    /// Whether a tare sets this reading's zero (docs/model.md, "Zero reference"): a cable's
    /// displacement, sensing or encoder, always; a load cell only when the robot hangs
    /// unloaded (`unloaded`, it then reads zero tension); a tracker never (it reads the tip
    /// where it is).
    pub fn tared(self, unloaded: bool) -> bool {
        match self {
            ChannelKind::Sensing(_) | ChannelKind::Encoder(_) => true,
            ChannelKind::LoadCell(_) => unloaded,
            ChannelKind::Tracker(_) => false,
        }
    }

    /// `mm` or `N`.
    pub fn unit(self) -> &'static str {
        match self {
            ChannelKind::LoadCell(_) => "N",
            _ => "mm",
        }
    }
}

impl Robot {
    /// The standard deviation `sqrt(noise^2 + model_error^2)` of each sensing channel's
    /// reading \[mm\], from the profile.
    pub fn sensing_sigma_mm(&self) -> Vec<f64> {
        combined_sigma_mm(&self.sensing_noise_mm, &self.sensing_model_error_mm)
    }

    /// Number of generalized coordinates, `3 n`.
    pub fn coordinate_count(&self) -> usize {
        3 * self.n
    }

    /// Every reading of one sample, in order: the sensing cables, the encoders, the load
    /// cells, the tracker's x, y and z.
    pub fn channels(&self) -> Vec<ChannelKind> {
        let mut out: Vec<ChannelKind> = (0..self.sensing.len()).map(ChannelKind::Sensing).collect();
        out.extend(self.encoders.iter().map(|e| ChannelKind::Encoder(e.cable)));
        out.extend(
            self.load_cells
                .iter()
                .map(|l| ChannelKind::LoadCell(l.cable)),
        );
        if self.tracker.is_some() {
            out.extend((0..3).map(ChannelKind::Tracker));
        }
        out
    }

    /// How many readings one sample has.
    pub fn reading_count(&self) -> usize {
        self.sensing.len()
            + self.encoders.len()
            + self.load_cells.len()
            + if self.tracker.is_some() { 3 } else { 0 }
    }

    /// The instrument noise of every reading, in [`Robot::channels`] order [mm, or N for a
    /// load cell].
    pub fn reading_noise(&self) -> Vec<f64> {
        let mut out = self.sensing_noise_mm.clone();
        out.extend(self.encoders.iter().map(|e| e.noise_mm));
        out.extend(self.load_cells.iter().map(|l| l.noise_n));
        if let Some(t) = &self.tracker {
            out.extend([t.noise_mm; 3]);
        }
        out
    }
}

/// `sqrt(noise_j^2 + model_error_j^2)` of each channel \[mm\].
pub fn combined_sigma_mm(noise_mm: &[f64], model_error_mm: &[f64]) -> Vec<f64> {
    noise_mm
        .iter()
        .zip(model_error_mm)
        .map(|(n, m)| n.hypot(*m))
        .collect()
}
