//! `run-scenario`: the command-line front of the testbed. All logic lives in the `testbed`
//! library (this folder's `lib.rs`) so that tests can call it.

fn main() -> std::process::ExitCode {
    // Output piped into a reader that stops early (`| head`) ends the program quietly, as a
    // Unix tool does, instead of panicking in `println!` on the broken pipe.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    testbed::run(std::env::args_os())
}
