//! Filtering a stream over time (docs/model.md, "Filtering a stream over time"): per actuating
//! cable, independently, a constant-velocity Kalman filter on `x = (T, dT/dt)` fed with each
//! sample's own estimate `z = T_hat`, `R = sd(T_hat)^2`:
//!
//! ```text
//! predict:  x = F x,  P = F P F^T + Q,   F = [[1, dt], [0, 1]],
//!           Q = a^2 [[dt^4/4, dt^3/2], [dt^3/2, dt^2]]
//! update:   nu = z - x_1,  S = P_11 + R,  K = P e_1 / S,  x = x + K nu,  P = (I - K e_1^T) P
//! ```
//!
//! `a` [N/s^2] is how fast a tension's rate may change. A step is not smoothed into a ramp:
//! when `|nu| > 4 sqrt(S)` on 3 samples in a row the cable's filter restarts at the sample
//! (`x = (z, 0)`, `P = diag(R, (10 a dt)^2)`). A cable at zero (slack or pinned) is a reading
//! `z = 0` with the `R` of its last free sample (a cable never free stays at 0 with no sd); the
//! filtered tension is never below 0. A change of slack choice, a time that does not move
//! forward and a failed estimate's gap restart the filter. The filtered values go beside the
//! sample's own, never instead of them. Nothing allocates after the first sample.

use super::Estimate;

/// The filter's one setting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterSettings {
    /// `a`: how fast a tension's rate may change [N/s^2].
    pub accel_n_per_s2: f64,
}

/// The range of `a` a user may give (`--filter-accel`, `[filter] accel_n_per_s2`).
pub const ACCEL_RANGE: (f64, f64) = crate::model::profile::FILTER_ACCEL_RANGE;

/// How many samples in a row must be off by more than 4 sd of the innovation for a restart.
const OUTLIERS_FOR_RESTART: u8 = 3;

/// One cable's filter.
#[derive(Debug, Clone, Copy, Default)]
pub struct CableFilter {
    /// `(T, dT/dt)` \[N, N/s\].
    pub x: [f64; 2],
    /// The covariance of `x`, row-major.
    pub p: [f64; 4],
    /// Whether `x` holds a state (false: the next reading starts the filter).
    running: bool,
    /// The velocity's variance still to be set from the first `dt` after a start.
    fresh: bool,
    /// The `R` of the last sample the cable was free [N^2].
    r_last: Option<f64>,
    /// Samples in a row off by more than 4 sd.
    outliers: u8,
}

impl CableFilter {
    /// Starts at reading `z` with variance `r`; the velocity's variance comes with the next
    /// `dt` (`(10 a dt)^2`).
    pub fn start(&mut self, z: f64, r: f64) {
        self.x = [z, 0.0];
        self.p = [r, 0.0, 0.0, 0.0];
        self.running = true;
        self.fresh = true;
        self.outliers = 0;
    }

    /// Moves the state `dt` \[s\] on, with `a` \[N/s^2\] the rate change allowed.
    pub fn predict(&mut self, dt: f64, a: f64) {
        if self.fresh {
            self.p[3] = (10.0 * a * dt).powi(2);
            self.fresh = false;
        }
        let [p11, p12, p21, p22] = self.p;
        // F P F^T.
        let f11 = p11 + dt * (p21 + p12) + dt * dt * p22;
        let f12 = p12 + dt * p22;
        let f21 = p21 + dt * p22;
        let a2 = a * a;
        self.p = [
            f11 + a2 * dt.powi(4) / 4.0,
            f12 + a2 * dt.powi(3) / 2.0,
            f21 + a2 * dt.powi(3) / 2.0,
            p22 + a2 * dt * dt,
        ];
        self.x = [self.x[0] + dt * self.x[1], self.x[1]];
    }

    /// The update with reading `z` of variance `r`; true when the cable restarted.
    pub fn update(&mut self, z: f64, r: f64) -> bool {
        let nu = z - self.x[0];
        let s = self.p[0] + r;
        if !(s > 0.0 && s.is_finite()) {
            self.start(z, r);
            return true;
        }
        if nu.abs() > 4.0 * s.sqrt() {
            self.outliers += 1;
            if self.outliers >= OUTLIERS_FOR_RESTART {
                self.start(z, r);
                return true;
            }
        } else {
            self.outliers = 0;
        }
        let k = [self.p[0] / s, self.p[2] / s];
        self.x = [self.x[0] + k[0] * nu, self.x[1] + k[1] * nu];
        let [p11, p12, p21, p22] = self.p;
        self.p = [
            (1.0 - k[0]) * p11,
            (1.0 - k[0]) * p12,
            p21 - k[1] * p11,
            p22 - k[1] * p12,
        ];
        false
    }
}

/// What the filter gives for a sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Filtered {
    /// The filtered tensions \[N\], never below 0 (0 for a cable never free).
    pub tensions_n: Vec<f64>,
    /// Their 1-sigma `sqrt(P_11)` \[N\] (None for a cable never free).
    pub sd_n: Vec<Option<f64>>,
    /// The cables (0-based) whose filter started again at this sample: a step, a new slack
    /// choice, a gap in time.
    pub restarted: Vec<usize>,
}

/// The filter of a stream's tensions.
#[derive(Debug, Clone)]
pub struct TensionFilter {
    settings: FilterSettings,
    cables: Vec<CableFilter>,
    /// The slack cables of the last sample filtered.
    slack: Vec<usize>,
    /// The time of the last sample filtered [s].
    last_t_s: Option<f64>,
}

impl TensionFilter {
    /// A filter for `r` actuating cables.
    pub fn new(r: usize, settings: FilterSettings) -> TensionFilter {
        TensionFilter {
            settings,
            cables: vec![CableFilter::default(); r],
            slack: Vec::with_capacity(r),
            last_t_s: None,
        }
    }

    /// The settings of a profile's `[filter]`, when it has one.
    pub fn settings_of(profile: &crate::model::Profile) -> Option<FilterSettings> {
        profile.filter.as_ref().map(|f| FilterSettings {
            accel_n_per_s2: f.accel_n_per_s2,
        })
    }

    /// The settings the filter runs with.
    pub fn settings(&self) -> FilterSettings {
        self.settings
    }

    /// Forgets everything: the next sample starts the filter.
    pub fn reset(&mut self) {
        for c in &mut self.cables {
            *c = CableFilter::default();
        }
        self.slack.clear();
        self.last_t_s = None;
    }

    /// [`TensionFilter::update`], returning the row's own copy of what it gave (None when the
    /// estimate failed and the filter restarted).
    pub fn update_row(&mut self, t_s: f64, e: &Estimate, out: &mut Filtered) -> Option<Filtered> {
        self.update(t_s, e, out);
        (!out.tensions_n.is_empty()).then(|| out.clone())
    }

    /// Filters the sample estimated as `e` at time `t_s` \[s\] into `out` (its storage reused).
    /// A failed estimate leaves the filter as it was and `out` without values (the next
    /// sample restarts it: its gap is not filtered over).
    pub fn update(&mut self, t_s: f64, e: &Estimate, out: &mut Filtered) {
        let r = self.cables.len();
        out.tensions_n.clear();
        out.sd_n.clear();
        out.restarted.clear();
        if !e.converged() || e.tensions_n.len() != r {
            self.reset();
            return;
        }
        let dt = self.last_t_s.map(|last| t_s - last);
        let restart_all = e.slack != self.slack || !dt.is_some_and(|d| d > 0.0 && d.is_finite());
        self.slack.clear();
        self.slack.extend_from_slice(&e.slack);
        self.last_t_s = Some(t_s);
        let a = self.settings.accel_n_per_s2;
        for (j, c) in self.cables.iter_mut().enumerate() {
            let free = e.tensions_sd_n[j].filter(|s| s.is_finite() && *s > 0.0);
            if let Some(sd) = free {
                c.r_last = Some(sd * sd);
            }
            // A cable at zero reads 0 with the R of its last free sample.
            let reading = match free {
                Some(sd) => Some((e.tensions_n[j], sd * sd)),
                None => c.r_last.map(|r| (0.0, r)),
            };
            match reading {
                Some((z, rz)) if restart_all || !c.running => {
                    c.start(z, rz);
                    out.restarted.push(j);
                }
                Some((z, rz)) => {
                    c.predict(dt.unwrap_or(0.0), a);
                    if c.update(z, rz) {
                        out.restarted.push(j);
                    }
                }
                None => *c = CableFilter::default(),
            }
            if c.running {
                out.tensions_n.push(c.x[0].max(0.0));
                out.sd_n.push(Some(c.p[0].max(0.0).sqrt()));
            } else {
                out.tensions_n.push(0.0);
                out.sd_n.push(None);
            }
        }
    }
}
