//! Issue 27, "re-processing 4 logs of 100 000 rows": `replay --headless --output-dir` over
//! four demo logs, one at a time (`--jobs 1`) and at once on two cores (`--jobs 2`); the
//! target is `--jobs 2` at >= 1.8 times the rate of `--jobs 1`. The logs here have
//! `CABLESCOPE_BENCH_ROWS` rows each (default 20 000, to keep a sample short).
//!   CABLESCOPE_BENCH=many_logs cargo bench --bench speed

use cablescope::cli::run_args;
use criterion::{Criterion, Throughput, criterion_group};
use std::path::{Path, PathBuf};

/// Four demo logs of `rows` rows in `dir`, each with its profile copy, named apart.
fn logs(dir: &Path, rows: usize) -> Vec<PathBuf> {
    (1..=4)
        .map(|k| {
            let logs = dir.join(format!("logs{k}"));
            let samples = rows.to_string();
            let log_dir = logs.display().to_string();
            run_args([
                "cablescope",
                "stream",
                "--demo",
                "--rate",
                "10000",
                "--samples",
                &samples,
                "--log-dir",
                &log_dir,
            ])
            .expect("the demo log");
            let csv = std::fs::read_dir(&logs)
                .unwrap()
                .map(|e| e.unwrap().path())
                .find(|p| p.extension().is_some_and(|e| e == "csv"))
                .unwrap();
            let named = dir.join(format!("log{k}.csv"));
            std::fs::rename(&csv, &named).unwrap();
            std::fs::rename(
                csv.with_extension("profile.toml"),
                named.with_extension("profile.toml"),
            )
            .unwrap();
            named
        })
        .collect()
}

fn many_logs(c: &mut Criterion) {
    let rows: usize = std::env::var("CABLESCOPE_BENCH_ROWS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(20_000);
    let dir = tempfile::tempdir().unwrap();
    let inputs = logs(dir.path(), rows);
    let mut group = c.benchmark_group("replay 4 logs");
    group.sample_size(10);
    group.throughput(Throughput::Elements(4 * rows as u64));
    for jobs in ["1", "2"] {
        group.bench_function(format!("{rows} rows each, --jobs {jobs}"), |b| {
            b.iter(|| {
                let out = dir.path().join(format!("out{jobs}"));
                let _ = std::fs::remove_dir_all(&out);
                let out_text = out.display().to_string();
                let mut args = vec!["cablescope".to_string(), "replay".into()];
                args.extend(inputs.iter().map(|p| p.display().to_string()));
                args.extend(
                    ["--headless", "--output-dir", &out_text, "--jobs", jobs].map(String::from),
                );
                run_args(args).expect("the replay")
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = many_logs
}
