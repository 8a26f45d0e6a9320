//! The `granet` command line (see `granet::cli`).

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(granet::cli::main(
        std::env::args_os(),
        &granet::cli::Host::binary(),
    ))
}
