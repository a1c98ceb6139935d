//! The `swarm` binary: parse arguments, hand them to the library, exit with its code.

use clap::Parser;

fn main() {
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
