//! Where the profile in use came from, and the profiles `p` offers: the TOML files of the
//! profiles folder, then the built-in ones, then a path to type (`components/profile_path`).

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

/// An item of `p`: a profile to load, or the prompt for a path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ProfileChoice {
    /// Load this profile.
    Load(ProfileSource),
    /// Type the path of a profile file.
    TypePath,
}

/// The last item of `p`.
pub const TYPE_PATH_LABEL: &str = "another file: type its path...";

/// The picker of `p`: the `.toml` files in `dir` (sorted), the built-in profiles, then a path
/// to type, with `current` highlighted.
pub fn profile_picker(dir: &Path, current: &ProfileSource) -> Picker<ProfileChoice> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|dir| {
            dir.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml") && p.is_file())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    let items: Vec<(String, ProfileChoice)> = files
        .into_iter()
        .map(ProfileSource::File)
        .chain(
            BUILTIN_PROFILES
                .iter()
                .map(|(name, _)| ProfileSource::BuiltIn(name.to_string())),
        )
        .map(|s| (s.label(), ProfileChoice::Load(s)))
        .chain([(TYPE_PATH_LABEL.to_string(), ProfileChoice::TypePath)])
        .collect();
    Picker::new("Profile", items, &ProfileChoice::Load(current.clone()))
}
