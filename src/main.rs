//! The `cablescope` command: hands the command line to the library (`cli::exit_code`). Every
//! refusal, clap's included, is one `cablescope: ...` line on stderr and exit status 2;
//! `--help` and `--version` print and exit 0; output that cannot be written is never a panic.

use std::process::ExitCode;

fn main() -> ExitCode {
    cablescope::cli::catch_print_failures();
    ExitCode::from(cablescope::cli::exit_code(std::env::args_os()))
}
