//! The criterion benchmarks, one binary of modules (they were one binary each; one link and one
//! build of criterion's generic code instead of seven): `cargo bench --bench speed` runs them
//! all. `CABLESCOPE_BENCH=sweeps,estimate cargo bench --bench speed` runs those modules only,
//! and criterion's own filter still picks benchmarks by name (`-- 'three-9'`). Each module's
//! doc comment says what it measures; docs/benchmarks.md has the targets and medians.

#[path = "../common/mod.rs"]
mod common;
// The tests' seeded generator and bending sweep, so that the sweeps measure the tests' rows.
#[path = "../../tests/support/rng.rs"]
mod rng;
#[allow(dead_code)]
#[path = "../../tests/support/estimate.rs"]
mod sweep_model;
use rng::Rng;

mod app_keys;
mod equilibrium;
mod estimate;
mod many_logs;
mod poor_fit;
mod profile_limits;
mod sweeps;

use criterion::Criterion;

/// Every module's benchmarks, by the name `CABLESCOPE_BENCH` picks them with.
const MODULES: [(&str, fn()); 7] = [
    ("app_keys", app_keys::benches),
    ("equilibrium", equilibrium::benches),
    ("estimate", estimate::benches),
    ("many_logs", many_logs::benches),
    ("poor_fit", poor_fit::benches),
    ("profile_limits", profile_limits::benches),
    ("sweeps", sweeps::benches),
];

fn main() {
    let chosen = std::env::var("CABLESCOPE_BENCH").unwrap_or_default();
    let chosen: Vec<&str> = chosen.split(',').filter(|s| !s.is_empty()).collect();
    if let Some(unknown) = chosen
        .iter()
        .find(|name| !MODULES.iter().any(|(m, _)| m == *name))
    {
        let names: Vec<&str> = MODULES.iter().map(|(m, _)| *m).collect();
        eprintln!(
            "CABLESCOPE_BENCH: no module {unknown:?} (the modules: {})",
            names.join(", ")
        );
        std::process::exit(2);
    }
    for (name, run) in MODULES {
        if chosen.is_empty() || chosen.contains(&name) {
            run();
        }
    }
    Criterion::default().configure_from_args().final_summary();
}
