//! `uavplan`: the command-line tool over the `uavplan` library.
//!
//! The binary parses arguments, loads and validates input, calls the library and writes
//! output files; see `uavplan --help`.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
