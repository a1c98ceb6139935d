//! The `swarm` binary: parse arguments, hand them to the library, exit with its code.

use clap::Parser;

fn main() {
    die_quietly_on_a_closed_pipe();
    let args = match swarmlang::cli::Args::try_parse() {
        Ok(a) => a,
        Err(e) => {
            let code = if e.use_stderr() {
                swarmlang::cli::EXIT_USAGE
            } else {
                swarmlang::cli::EXIT_OK
            };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    // Parsing and checking recurse over the input; a large stack keeps pathological files
    // (thousands of nested operators) a diagnostic instead of a stack overflow.
    let worker = std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(move || swarmlang::cli::execute(args));
    let code = match worker.map(|w| w.join()) {
        Ok(Ok(code)) => code,
        _ => swarmlang::cli::EXIT_FAILURE,
    };
    std::process::exit(code);
}

/// `swarm run ... | head` closes the pipe early: end as Unix tools do (by SIGPIPE, no
/// message) instead of Rust's default of ignoring the signal and panicking in `println!`.
fn die_quietly_on_a_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any thread starts; restoring a signal's
    // default disposition has no other effect on the process.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
