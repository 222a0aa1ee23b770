//! Every command the README and docs/ show in a `sh` block runs, and exits 0 (issue 23: "every
//! command in the docs runs in a test"). Blocks marked `text` or `console` are synopses or
//! start the app, and are not run. Each block runs as a bash script in a fresh folder holding
//! the project's `profiles/` and `tests/fixtures/`, with `cablescope` the binary under test;
//! a line ending in `&` runs in the background and is stopped when the block ends. And the
//! README's test command is the one `.ci/run` runs.

use crate::support::{TempDir, spawn, wait_child};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The `sh` blocks of a Markdown text, with the line each starts on.
fn sh_blocks(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        match &mut current {
            None if trimmed == "```sh" => current = Some((i + 1, String::new())),
            Some(_) if trimmed == "```" => out.extend(current.take()),
            Some((_, body)) => {
                body.push_str(trimmed);
                body.push('\n');
            }
            None => {}
        }
    }
    out
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

fn docs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    pages.sort();
    files.extend(pages);
    files
}

#[test]
fn every_sh_block_of_the_readme_and_docs_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_cablescope"))
        .parent()
        .unwrap();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    // The blocks run side by side (most of their time is the demo's 50 samples a second),
    // each in its own folder; each has 120 s from the start.
    let mut running = Vec::new();
    for file in docs() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (line, block) in sh_blocks(&text) {
            let dir = TempDir::new("docs");
            copy_dir(&root.join("profiles"), &dir.path().join("profiles"));
            copy_dir(
                &root.join("tests/fixtures"),
                &dir.path().join("tests/fixtures"),
            );
            // Background jobs end with the block; a hang is caught by the deadline.
            let script = format!("set -e\n{block}\nkill $(jobs -p) 2>/dev/null || true\n");
            let child = spawn(
                Command::new("bash")
                    .arg("-c")
                    .arg(&script)
                    .current_dir(dir.path())
                    .env("PATH", &path)
                    .stdout(std::process::Stdio::piped())
                    .stderr(std::process::Stdio::piped()),
            );
            running.push((file.clone(), line, block, dir, child));
        }
    }
    let deadline = Instant::now() + Duration::from_secs(120);
    let ran = running.len();
    for (file, line, block, _dir, mut child) in running {
        let left = deadline.saturating_duration_since(Instant::now());
        let status = wait_child(&mut child, left, Duration::from_millis(20));
        let Some(status) = status else {
            panic!(
                "{}:{line}: still running after 120 s:\n{block}",
                file.display()
            );
        };
        let out = child.wait_with_output().unwrap();
        assert!(
            status.success(),
            "{}:{line}: {status}\n{block}\nstdout: {}\nstderr: {}",
            file.display(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(ran >= 3, "{ran} blocks");
}

#[test]
fn the_readme_s_test_command_is_the_one_ci_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let command = readme
        .lines()
        .find_map(|l| l.strip_suffix("# run the tests"))
        .expect("the README's quick start names the test command")
        .trim();
    let ci = std::fs::read_to_string(root.join(".ci/run")).unwrap();
    assert!(
        ci.lines().any(|l| l.trim() == command),
        "the README runs the tests with `{command}`, .ci/run does not:\n{ci}"
    );
}
