//! The robot in the SI units the numerics use, built from a checked profile
//! (`Robot::from_profile` is in `profile.rs`, so that loading can solve the unloaded robot).

use nalgebra::Vector3;

/// One cable's geometry: its hole vector `h` in every disk frame and its end disk `tau`.
#[derive(Debug, Clone, PartialEq)]
pub struct CableGeometry {
    /// `h_j = r_j (cos kappa_j, sin kappa_j, 0)` [m].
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

/// The numerical model of one robot (MODEL.md, "Geometry").
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub name: String,
    /// Number of disks `n`; the coordinates are `3 n`.
    pub n: usize,
    /// Disk spacing `L0` [m].
    pub l0: f64,
    /// Bending stiffness term `E I_xx L0` [N m^3]: `dU/dbeta = k_bend beta`.
    pub k_bend: f64,
    /// Torsion stiffness term `G J_zz / L0` [N m]: `dU/deps = k_twist eps`.
    pub k_twist: f64,
    /// Mass of each disk [kg].
    pub mass: f64,
    /// Gravity in the base frame [m/s^2].
    pub gravity: Vector3<f64>,
    /// Capstan friction coefficient `mu` of the environment.
    pub mu: f64,
    /// Friction coefficient at the holes of each actuating cable (the environment's `mu`
    /// unless the cable has its own).
    pub friction: Vec<f64>,
    pub actuating: Vec<CableGeometry>,
    pub sensing: Vec<CableGeometry>,
    /// The instrument noise of each sensing channel's reading [mm]
    /// ([`crate::model::Profile::sensing_noise_mm`]).
    pub sensing_noise_mm: Vec<f64>,
    /// The model error of each sensing channel [mm]
    /// ([`crate::model::Profile::sensing_model_error_mm`]).
    pub sensing_model_error_mm: Vec<f64>,
    /// The chi2 a cable must save to count as pulling (`[estimation] pull_threshold_chi2`).
    pub pull_threshold_chi2: f64,
    /// Actuating cable indices (0-based) grouped by end disk, proximal segment first.
    pub segments: Vec<Vec<usize>>,
}

impl Robot {
    /// The standard deviation `sqrt(noise^2 + model_error^2)` of each sensing channel's
    /// reading [mm], from the profile.
    pub fn sensing_sigma_mm(&self) -> Vec<f64> {
        combined_sigma_mm(&self.sensing_noise_mm, &self.sensing_model_error_mm)
    }

    /// Number of generalized coordinates, `3 n`.
    pub fn dof(&self) -> usize {
        3 * self.n
    }
}

/// `sqrt(noise_j^2 + model_error_j^2)` of each channel [mm].
pub fn combined_sigma_mm(noise_mm: &[f64], model_error_mm: &[f64]) -> Vec<f64> {
    noise_mm
        .iter()
        .zip(model_error_mm)
        .map(|(n, m)| n.hypot(*m))
        .collect()
}
