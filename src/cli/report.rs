//! What the command line prints: results in operator units (mm, degrees, N), as text tables
//! or as JSON objects.

use crate::model::{DiskReport, disks};
use crate::model::{Equilibrium, Robot};
use crate::session::BatchSummary;
pub use crate::session::EstimateReport;
use serde::Serialize;
use std::fmt::Write;

/// `q` as `[beta, gamma, eps]` per subsegment.
pub fn q_triples(q: &[f64]) -> Vec<[f64; 3]> {
    q.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}

/// The result of `cablescope simulate`.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationReport {
    /// The profile's name.
    pub profile: String,
    /// The tensions solved for \[N\].
    pub tensions_n: Vec<f64>,
    /// Each sensing cable's displacement \[mm\].
    pub sensing_mm: Vec<f64>,
    /// Each actuating cable's displacement \[mm\].
    pub actuation_mm: Vec<f64>,
    /// The tip position in the base frame, x, y, z \[mm\].
    pub tip_mm: [f64; 3],
    /// Each disk's bend, bending plane, twist and origin.
    pub disks: Vec<DiskReport>,
    /// `[beta, gamma, eps]` of each subsegment (1/m, 1/m, rad).
    pub q: Vec<[f64; 3]>,
    /// Newton iterations taken.
    pub iterations: usize,
    /// `max |Q_k|` at the solution.
    pub residual: f64,
}

impl SimulationReport {
    /// The report of equilibrium `eq` of `robot`.
    pub fn new(robot: &Robot, eq: &Equilibrium) -> Self {
        let tip = eq.eval.frames.tip() * 1e3;
        SimulationReport {
            profile: robot.name.clone(),
            tensions_n: eq.tensions.clone(),
            sensing_mm: eq.eval.sensing_mm(),
            actuation_mm: eq.eval.actuation.iter().map(|d| d * 1e3).collect(),
            tip_mm: [tip[0], tip[1], tip[2]],
            disks: disks(robot, eq.q.as_slice(), &eq.eval.frames),
            q: q_triples(eq.q.as_slice()),
            iterations: eq.iterations,
            residual: eq.residual,
        }
    }

    /// A plain-text table for the terminal.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "profile {}, tensions {} N",
            self.profile,
            join(&self.tensions_n, 3)
        );
        let _ = writeln!(
            s,
            "equilibrium: {} Newton iterations, residual {:.2e}",
            self.iterations, self.residual
        );
        let _ = writeln!(
            s,
            "sensing displacement (mm):   {}",
            join(&self.sensing_mm, 4)
        );
        let _ = writeln!(
            s,
            "actuation displacement (mm): {}",
            join(&self.actuation_mm, 4)
        );
        let _ = writeln!(s, "tip (mm): {}", join(&self.tip_mm, 3));
        s.push_str(&disk_table(&self.disks));
        s
    }
}

/// Values joined with spaces at `digits` decimals.
/// Numbers at `digits` decimals; `-` for a number that is not one (a failed fit's), never
/// `NaN`.
pub fn join(values: &[f64], digits: usize) -> String {
    values
        .iter()
        .map(|v| {
            if v.is_finite() {
                format!("{v:.digits$}")
            } else {
                "-".to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The per-disk table shared by `simulate` and `estimate`.
pub fn disk_table(disks: &[DiskReport]) -> String {
    let mut s =
        String::from("disk  bend(deg)  plane(deg)  twist(deg)     x(mm)     y(mm)     z(mm)\n");
    for (i, d) in disks.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:>4} {:>10.3} {:>11.3} {:>11.4} {:>9.3} {:>9.3} {:>9.3}",
            i + 1,
            d.bend_deg,
            d.plane_deg,
            d.twist_deg,
            d.origin_mm[0],
            d.origin_mm[1],
            d.origin_mm[2]
        );
    }
    s
}

impl EstimateReport {
    /// A plain-text table for the terminal.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "profile {}: {}", self.profile, self.status);
        if let Some(r) = &self.reason {
            let _ = writeln!(s, "  {r}");
        }
        let _ = writeln!(
            s,
            "tensions (N):      {}",
            with_sd(&self.tensions_n, &self.tensions_sd_n, 3)
        );
        let numbers = |v: &[usize]| {
            let v: Vec<String> = v.iter().map(|c| c.to_string()).collect();
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(", ")
            }
        };
        let _ = writeln!(s, "slack cables:      {}", numbers(&self.slack));
        let _ = writeln!(s, "pinned at zero:    {}", numbers(&self.pinned));
        let _ = writeln!(
            s,
            "readings:          {}",
            crate::estimate::readings_label(&self.noise_mm, &self.model_error_mm)
        );
        let _ = writeln!(s, "measured (mm):     {}", join(&self.measured_mm, 4));
        let _ = writeln!(s, "model (mm):        {}", join(&self.model_mm, 4));
        let _ = writeln!(s, "residual (mm):     {}", join(&self.residual_mm, 4));
        let _ = writeln!(
            s,
            "rms {} mm, {} Gauss-Newton iterations, {} us",
            join(&[self.rms_mm], 4),
            self.iterations,
            self.solve_us
        );
        let _ = writeln!(
            s,
            "fit test: chi2 {:.2} for {} dof, p {}; condition {:.1}, smallest singular value \
             {:.3} /N",
            self.chi2,
            self.dof,
            self.p_value
                .map_or_else(|| "none (0 dof)".to_string(), |p| format!("{p:.3e}")),
            self.condition,
            self.min_singular_value
        );
        let tip_sd: Vec<Option<f64>> = self.tip_sd_mm.iter().map(|&x| Some(x)).collect();
        let _ = writeln!(s, "tip (mm): {}", with_sd(&self.tip_mm, &tip_sd, 3));
        if !self.disks.is_empty() {
            s.push_str(&disk_table(&self.disks));
            let bend: Vec<String> = self.bend_sd_deg.iter().map(|b| format!("{b:.3}")).collect();
            let _ = writeln!(s, "bend sd (deg): {}", bend.join(" "));
        }
        s
    }
}

/// `4.973 +- 0.031` per value (just the value where it has no sd), separated by two spaces.
pub fn with_sd(values: &[f64], sd: &[Option<f64>], digits: usize) -> String {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| match sd.get(i).copied().flatten() {
            // A failed fit's value is no number: `-`, never `NaN`.
            _ if !v.is_finite() => "-".to_string(),
            Some(s) if s.is_finite() => format!("{v:.digits$} +- {s:.digits$}"),
            Some(s) if s.is_infinite() => format!("{v:.digits$} +- inf"),
            _ => format!("{v:.digits$}"),
        })
        .collect::<Vec<_>>()
        .join("  ")
}
/// A few lines for the terminal after a batch or a headless replay.
pub fn batch_summary_text(summary: &BatchSummary) -> String {
    let mut s = format!(
        "{} rows in {:.2} s ({:.0} rows/s): {} converged, {} poor fit, {} failed, {} unreadable\n",
        summary.rows,
        summary.seconds,
        summary.rows as f64 / summary.seconds.max(1e-9),
        summary.converged,
        summary.poor,
        summary.failed,
        summary.bad_rows.len()
    );
    if let Some(a) = &summary.applied {
        s.push_str(&format!(
            "tension error against applied_T* over {} rows (N):\n",
            a.rows
        ));
        s.push_str("cable  mean|err|   max|err|   rms\n");
        for j in 0..a.mean_abs_n.len() {
            s.push_str(&format!(
                "T{:<4} {:>9.4} {:>10.4} {:>8.4}\n",
                j + 1,
                a.mean_abs_n[j],
                a.max_abs_n[j],
                a.rms_n[j]
            ));
        }
        s.push_str(&format!(
            "rows with a driven cable taken as slack: {}\n",
            a.driven_as_slack
        ));
    }
    s
}
