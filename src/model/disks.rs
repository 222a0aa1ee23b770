//! Each disk's pose in operator units: bend, bending plane and twist angles \[deg\] (from
//! [`disk_angles`]) and its origin \[mm\].

use super::kinematics::{Frames, disk_angles};
use super::robot::Robot;
use serde::Serialize;

/// One disk as shown to the operator.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DiskReport {
    /// Bend `theta` of the disk's subsegment \[deg\].
    pub bend_deg: f64,
    /// Bending plane `atan2(gamma, beta)` \[deg\].
    pub plane_deg: f64,
    /// Twist `eps` of the disk's subsegment \[deg\].
    pub twist_deg: f64,
    /// The disk's origin in the base frame, x, y and z \[mm\].
    pub origin_mm: [f64; 3],
}

/// Per-disk bend, bending plane, twist and origin of configuration `q`.
pub fn disks(robot: &Robot, q: &[f64], frames: &Frames) -> Vec<DiskReport> {
    disk_angles(q, robot.l0)
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let p = frames.p[i + 1] * 1e3;
            DiskReport {
                bend_deg: a[0].to_degrees(),
                plane_deg: a[1].to_degrees(),
                twist_deg: a[2].to_degrees(),
                origin_mm: [p[0], p[1], p[2]],
            }
        })
        .collect()
}
