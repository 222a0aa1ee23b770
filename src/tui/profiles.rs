//! Where the profile in use came from, and the profiles `p` offers: the TOML files of the
//! profiles folder, then the built-in ones.

use super::components::picker::Picker;
use crate::model::profile::BUILTIN_PROFILES;
use crate::model::{Profile, ProfileError};
use std::path::{Path, PathBuf};

/// Where the profile in use came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ProfileSource {
    /// A profile file.
    File(PathBuf),
    /// A built-in profile, by name.
    BuiltIn(String),
}

impl ProfileSource {
    /// The path, or `built-in NAME`.
    pub fn label(&self) -> String {
        match self {
            ProfileSource::File(p) => p.display().to_string(),
            ProfileSource::BuiltIn(name) => format!("built-in {name}"),
        }
    }

    /// Reads the profile again.
    pub fn load(&self) -> Result<Profile, ProfileError> {
        match self {
            ProfileSource::File(p) => Profile::from_file(p),
            ProfileSource::BuiltIn(name) => {
                Profile::builtin(name).ok_or_else(|| ProfileError::UnknownName(name.clone()))
            }
        }
    }
}

/// The picker of `p`: the `.toml` files in `dir` (sorted), then the built-in profiles, with
/// `current` highlighted.
pub fn profile_picker(dir: &Path, current: &ProfileSource) -> Picker<ProfileSource> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|dir| {
            dir.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml") && p.is_file())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    let items: Vec<(String, ProfileSource)> = files
        .into_iter()
        .map(ProfileSource::File)
        .chain(
            BUILTIN_PROFILES
                .iter()
                .map(|(name, _)| ProfileSource::BuiltIn(name.to_string())),
        )
        .map(|s| (s.label(), s))
        .collect();
    Picker::new("Profile", items, current)
}
