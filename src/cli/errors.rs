//! The edge where typed errors become the one-line message main prints: `?` in a subcommand
//! turns any error of the layers below into its text.

/// Implements `From<E> for String` for the layers' error types, so a subcommand's `?` gives
/// the user the error's one-line message.
macro_rules! message_of {
    ($($error:ty),* $(,)?) => {
        $(impl From<$error> for String {
            fn from(e: $error) -> String {
                e.to_string()
            }
        })*
    };
}

message_of!(
    crate::stream::SourceError,
    crate::stream::settings::SettingsError,
    crate::estimate::calibrate::FitListError,
    crate::session::console::StdoutError,
    crate::stream::fake_device::FakeDeviceError,
    crate::session::input::InputError,
    crate::session::input::FileError,
    crate::session::feed::FeedError,
    crate::estimate::EstimateError,
    crate::model::ProfileError,
    crate::tui::error::AppError,
);
