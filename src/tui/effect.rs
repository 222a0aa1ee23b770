//! What handling an event asks of the main loop: the work that needs a thread of its own or
//! ends the app. [`App::handle`](super::App::handle) returns it (the app keeps no request for
//! the loop to look for); [`run_loop`](super::run_loop) carries each effect out, in order, as
//! soon as the event that asked for it is handled. A test carries them out by hand, or only
//! looks at them.

use super::calibration_job::CalibrationRequest;
use super::live::LiveSpec;

/// One thing for the main loop to do.
#[derive(Debug)]
pub enum Effect {
    /// Start the source thread of this spec (a running one stops first). The app already
    /// shows the stream; a failure comes back as [`Event::SourceFailed`](super::Event).
    StartSource(LiveSpec),
    /// Stop the source: hand the app what it still had, then [`App::stop_source`](super::App).
    StopSource,
    /// Hand `command` to port `port` of the running source (its outcome comes back as a
    /// source event; a refusal as [`Event::CommandRefused`](super::Event)).
    PortCommand {
        /// The port's number among the source's.
        port: usize,
        /// What it is to do.
        command: crate::stream::control::PortCommand,
    },
    /// Run this calibration on a thread; its reports go to `App::calibration_report`.
    RunCalibration(Box<CalibrationRequest>),
    /// End the loop (what is still queued is logged first).
    Quit,
}

/// The effects of one event, in the order they were asked for.
#[derive(Debug, Default)]
pub struct Effects(Vec<Effect>);

impl Effects {
    /// No effect.
    pub fn none() -> Effects {
        Effects(Vec::new())
    }

    /// One effect.
    pub fn one(effect: Effect) -> Effects {
        Effects(vec![effect])
    }

    /// Adds `effect` after the others.
    pub fn push(&mut self, effect: Effect) {
        self.0.push(effect);
    }

    /// These effects, then `more`.
    pub fn and(mut self, more: Effects) -> Effects {
        self.0.extend(more.0);
        self
    }

    /// Whether there is no effect.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Effects in all.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// The effects in the order they were asked for.
    pub fn iter(&self) -> impl Iterator<Item = &Effect> {
        self.0.iter()
    }

    /// The source to start, when one is asked for (the last one).
    pub fn source(&self) -> Option<&LiveSpec> {
        self.0.iter().rev().find_map(|e| match e {
            Effect::StartSource(spec) => Some(spec),
            _ => None,
        })
    }

    /// Whether the source is to stop.
    pub fn stops_source(&self) -> bool {
        self.0.iter().any(|e| matches!(e, Effect::StopSource))
    }

    /// Whether the app is to end.
    pub fn quits(&self) -> bool {
        self.0.iter().any(|e| matches!(e, Effect::Quit))
    }

    /// Takes the calibration to run, when one is asked for (a test runs it in place).
    pub fn take_calibration(&mut self) -> Option<CalibrationRequest> {
        let k = self
            .0
            .iter()
            .position(|e| matches!(e, Effect::RunCalibration(_)))?;
        match self.0.remove(k) {
            Effect::RunCalibration(request) => Some(*request),
            _ => None,
        }
    }
}

impl IntoIterator for Effects {
    type Item = Effect;
    type IntoIter = std::vec::IntoIter<Effect>;

    fn into_iter(self) -> Self::IntoIter {
        self.0.into_iter()
    }
}

impl From<Effect> for Effects {
    fn from(effect: Effect) -> Effects {
        Effects::one(effect)
    }
}
