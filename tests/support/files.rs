//! Temporary folders (`tempfile`) and what the tests read back: session logs, CSV rows, JSON
//! numbers.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A fresh folder under the system temp dir (`cablescope-TAG-...`), removed when dropped.
pub struct TempDir(tempfile::TempDir);

impl TempDir {
    pub fn new(tag: &str) -> TempDir {
        TempDir(
            tempfile::Builder::new()
                .prefix(&format!("cablescope-{tag}-"))
                .tempdir()
                .unwrap(),
        )
    }

    pub fn path(&self) -> &Path {
        self.0.path()
    }

    /// The names of the files in the folder, sorted.
    pub fn files(&self) -> Vec<String> {
        file_names(self.path())
    }
}

/// The names of the files in `dir`, sorted.
pub fn file_names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A path as the `&str` a command line takes.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// profiles/single-3-sensors.toml of this checkout: single-3 with encoders on every cable, a
/// load cell on cable 1 and a tip tracker.
pub fn sensors_profile() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/single-3-sensors.toml")
}

/// single-3 with the filter over time on (`[filter]`, 10 N/s^2).
pub fn filtered_profile() -> cablescope::model::Profile {
    let mut p = cablescope::model::Profile::builtin("single-3").unwrap();
    p.filter = Some(cablescope::model::profile::FilterKeys {
        accel_n_per_s2: 10.0,
    });
    p
}

/// The session log files in `dir`, sorted.
pub fn logs_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.retain(|p| p.extension().is_some_and(|x| x == "csv"));
    v.sort();
    v
}

/// The rows of a CSV file as maps from column name to cell.
pub fn read_csv(path: &Path) -> Vec<HashMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect()
}

/// The data rows of the CSV text at `path` so far (0 while it does not exist).
pub fn csv_rows(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

/// A JSON array of numbers.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}
