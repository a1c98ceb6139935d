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
    std::process::exit(swarmlang::cli::execute(args));
}
