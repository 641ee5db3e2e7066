//! `run-scenario`: the command-line front of the testbed. All logic lives in the `testbed`
//! library (this folder's `lib.rs`) so that tests can call it.

fn main() -> std::process::ExitCode {
    testbed::run(std::env::args_os())
}
