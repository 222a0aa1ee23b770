//! The bench app's own command-line options: `--max-tension-n` must be a positive number, and
//! it and `--emit` are refused before a subcommand.

use cablescope::cli::app::*;
use cablescope::cli::args::Cli;
use clap::Parser;

#[test]
fn max_tension_n_is_a_positive_number_for_the_app_only() {
    let parse = |args: &[&str]| Cli::try_parse_from(args).map(|c| c.max_tension_n);
    assert_eq!(
        parse(&["cablescope", "--max-tension-n", "12"]).unwrap(),
        Some(12.0)
    );
    assert_eq!(parse(&["cablescope"]).unwrap(), None);
    for bad in ["-3", "0", "ten", "inf"] {
        let err = parse(&["cablescope", "--max-tension-n", bad]).unwrap_err();
        assert!(
            err.to_string().contains("must be a positive number"),
            "{bad}: {err}"
        );
    }
    let cli = Cli::try_parse_from(["cablescope", "--max-tension-n", "12"]).unwrap();
    assert_eq!(refuse_app_options(&cli, false), Ok(()));
    assert_eq!(
        refuse_app_options(&cli, true).unwrap_err(),
        "--max-tension-n is the bench app's (no subcommand)"
    );
    let cli = Cli::try_parse_from(["cablescope", "--emit", "udp://127.0.0.1:9870"]).unwrap();
    assert_eq!(refuse_app_options(&cli, false), Ok(()));
    assert!(
        refuse_app_options(&cli, true)
            .unwrap_err()
            .starts_with("--emit before a subcommand is the bench app's")
    );
}
