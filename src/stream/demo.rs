//! The demo stream: the readings the model computes (displacements, and the encoders, load
//! cells and tracker a profile declares) for tensions sweeping the bending direction around
//! all sectors (as in the paper's Fig. 3), with Gaussian noise, paced at a rate; as a source
//! thread and as the generator `fake-device` writes.

use super::source::{Outlet, SourceEvent, SourceHandle};
use crate::model::{Equilibrium, Robot, SolverOptions, solve_equilibrium};
use crate::session::Sample;
use std::time::{Duration, Instant};
use time::OffsetDateTime;

/// The rates a demo or a fake device may run at \[Hz\]: below, a reading would take hours;
/// above, more than the estimator and the log keep up with (docs/streams.md).
pub const RATE_RANGE_HZ: (f64, f64) = (0.01, 10_000.0);

/// Default `--rate` \[Hz\].
pub const DEFAULT_RATE: f64 = 50.0;
/// Standard deviation of the noise added to every displacement \[mm\].
pub const NOISE_MM: f64 = 0.02;
/// Largest tension of the sweep \[N\].
pub const SWEEP_TENSION_N: f64 = 3.0;
/// Time of one turn of the bending direction \[s\].
pub const SWEEP_PERIOD_S: f64 = 60.0;

/// A small seeded generator (SplitMix64) with Box-Muller Gaussian samples.
#[derive(Debug, Clone)]
pub struct Noise {
    state: u64,
    spare: Option<f64>,
}

impl Noise {
    /// A generator started from `seed` (the same seed, the same samples).
    pub fn new(seed: u64) -> Noise {
        Noise {
            state: seed,
            spare: None,
        }
    }

    /// Uniform in (0, 1].
    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A standard normal sample.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let a = std::f64::consts::TAU * self.uniform();
        self.spare = Some(r * a.sin());
        r * a.cos()
    }
}

/// The sweep: at time `t` the bending direction is `phi = 2 pi t / period`; each cable pulls
/// `T_max max(0, cos(phi - kappa_j))` (kappa its angle), the distal segment at two thirds of
/// the proximal one's tension, so every sector of every segment is visited in one period.
pub fn sweep_tensions(robot: &Robot, t: f64) -> Vec<f64> {
    let phi = std::f64::consts::TAU * t / SWEEP_PERIOD_S;
    let mut tensions = vec![0.0; robot.actuating.len()];
    for (s, cables) in robot.segments.iter().enumerate() {
        let scale = SWEEP_TENSION_N * (2.0f64 / 3.0).powi(s as i32);
        for &j in cables {
            let h = &robot.actuating[j].h;
            let kappa = h.y.atan2(h.x);
            tensions[j] = scale * (phi - kappa).cos().max(0.0);
        }
    }
    tensions
}

/// Model displacements of the sweep, with noise; warm-started from the previous sample.
pub struct DemoGenerator {
    robot: Robot,
    noise: Noise,
    /// Each channel's noise ([`Robot::reading_noise`]).
    noise_of: Vec<f64>,
    last: Option<Equilibrium>,
    solver: SolverOptions,
}

/// One demo reading.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoReading {
    /// The time of the reading \[s\].
    pub t: f64,
    /// Noisy readings of every channel, in the robot's channel order [mm; N for a load
    /// cell].
    pub measured_mm: Vec<f64>,
    /// The tensions that produced them \[N\].
    pub tensions_n: Vec<f64>,
}

impl DemoGenerator {
    /// The demo of `robot`, its noise started from `seed`.
    pub fn new(robot: Robot, seed: u64) -> DemoGenerator {
        DemoGenerator {
            noise_of: robot.reading_noise(),
            robot,
            noise: Noise::new(seed),
            last: None,
            solver: SolverOptions::default(),
        }
    }

    /// The robot the readings are of.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The reading at time `t` \[s\]. When the model cannot be solved (it always can for the
    /// sweep's tensions) the previous shape is kept.
    pub fn reading(&mut self, t: f64) -> DemoReading {
        let tensions_n = sweep_tensions(&self.robot, t);
        if let Ok(eq) =
            solve_equilibrium(&self.robot, &tensions_n, self.last.as_ref(), &self.solver)
        {
            self.last = Some(eq);
        }
        // Every channel's reading: the sensing cables with the demo's noise, the encoders,
        // load cells and tracker with their own (drawn after the sensing cables', so a
        // sensing-only profile's stream is what it always was).
        let sensing = self.robot.sensing.len();
        let noise = &self.noise_of;
        let measured_mm = match self.last.as_ref() {
            Some(eq) => eq
                .eval
                .readings
                .iter()
                .enumerate()
                .map(|(j, d)| {
                    let sd = if j < sensing { NOISE_MM } else { noise[j] };
                    d + sd * self.noise.gaussian()
                })
                .collect(),
            None => vec![0.0; self.robot.reading_count()],
        };
        DemoReading {
            t,
            measured_mm,
            tensions_n,
        }
    }
}

/// Keeps a steady rate: the k-th tick is at `start + k / rate`; a late tick does not sleep,
/// so the average rate holds.
pub struct Pacer {
    start: Instant,
    rate: f64,
    ticks: u64,
}

impl Pacer {
    /// A rate outside [`RATE_RANGE_HZ`] (the command line refuses those) is
    /// held at its bound here, so a tick's time always exists.
    pub fn new(rate_hz: f64) -> Pacer {
        let (lo, hi) = RATE_RANGE_HZ;
        let rate = if rate_hz.is_finite() {
            rate_hz.clamp(lo, hi)
        } else {
            DEFAULT_RATE
        };
        Pacer {
            start: Instant::now(),
            rate,
            ticks: 0,
        }
    }

    /// Waits for the next tick; returns its time since the start \[s\], or None when a stop
    /// of `outlet` came while waiting.
    pub fn tick(&mut self, outlet: Option<&Outlet>) -> Option<f64> {
        let due = Duration::try_from_secs_f64(self.ticks as f64 / self.rate)
            .unwrap_or(Duration::from_secs(u32::MAX.into()));
        self.ticks += 1;
        let wait = (self.start + due).saturating_duration_since(Instant::now());
        if !wait.is_zero() {
            match outlet {
                Some(o) if !o.sleep(wait) => return None,
                Some(_) => {}
                None => std::thread::sleep(wait),
            }
        }
        Some(due.as_secs_f64())
    }
}

/// Starts the demo source: `rate_hz` readings a second, in the device units `to_device`
/// gives (mm, or counts when the profile's sensing cables have `counts_per_mm`).
pub fn spawn_demo(
    generator: DemoGenerator,
    rate_hz: f64,
    to_device: impl Fn(&[f64]) -> Vec<f64> + Send + 'static,
) -> std::io::Result<SourceHandle> {
    SourceHandle::spawn("demo", move |outlet| {
        let mut generator = generator;
        if !outlet.send(SourceEvent::Connected("demo".into())) {
            return;
        }
        let mut pacer = Pacer::new(rate_hz);
        let mut line_no = 0;
        while let Some(t) = pacer.tick(Some(&outlet)) {
            let r = generator.reading(t);
            line_no += 1;
            let event = SourceEvent::Sample {
                received: OffsetDateTime::now_utc(),
                line_no,
                sample: Sample {
                    device_time: Some(t),
                    values: to_device(&r.measured_mm),
                    received_each: Vec::new(),
                },
                applied_n: Some(r.tensions_n),
            };
            if !outlet.send(event) {
                return;
            }
        }
    })
}
