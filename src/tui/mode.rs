//! What the keys currently go to: the fields or commands, or one of the overlays (with its
//! state, each overlay's own: `tui::components`).

use super::components::driven::DrivenPrompt;
use super::components::export::ExportPrompt;
use super::components::fit_picker::FitPicker;
use super::components::noise::NoisePrompt;
use super::components::picker::Picker;
use super::components::ports::PortPrompt;
use super::components::profile_path::ProfilePathPrompt;
use super::components::send::SendPrompt;
use super::profiles::ProfileChoice;
use crate::estimate::SlackChoice;

/// What the keys currently go to.
#[derive(Debug, Clone, PartialEq)]
pub enum Mode {
    /// The fields or the command keys.
    Normal,
    /// `?`: the help overlay.
    Help,
    /// `p`: the profiles to pick from.
    Profiles(Picker<ProfileChoice>),
    /// `p`, then the last item: the path of a profile file to load.
    ProfilePath(ProfilePathPrompt),
    /// `a`: the slack choices to pick from.
    Slack(Picker<SlackChoice>),
    /// `e`: where to export, and which rows.
    Export(ExportPrompt),
    /// `s`: choose a serial port and baud rate.
    Ports(PortPrompt),
    /// `S`: text to send to a port of the stream, and its DTR and RTS.
    Send(SendPrompt),
    /// `w`: the last bad lines of the stream.
    BadLines,
    /// `m`: the message log, scrolled up by this many messages.
    Messages(usize),
    /// `L`: the line monitor, scrolled up by this many lines.
    Monitor(usize),
    /// `q` with rows that reached no file: quit anyway, export first, or stay.
    ConfirmQuit,
    /// `n`: the noise of the readings \[mm\].
    Noise(NoisePrompt),
    /// `d`: the driven cables.
    Driven(DrivenPrompt),
    /// `k` before a calibration: which parameters to fit.
    CalibrateSetup(FitPicker),
    /// `k`: the calibration of the session (held by the app), before and after.
    Calibration,
    /// `r`: the session's rows, newest first; the highlighted one (0: the newest).
    Results(usize),
    /// `z` or `Z` far from rest: tare anyway, or keep the zero; why it is far.
    ConfirmTare(crate::session::TareKind, String),
}
