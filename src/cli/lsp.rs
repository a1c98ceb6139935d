//! `swarm lsp`: the language server ([`crate::lsp`]) on standard input and output, for an
//! editor to start.

use super::{EXIT_FAILURE, EXIT_OK};

#[derive(clap::Args, Debug)]
pub struct LspArgs {
    /// Accepted for editors that pass it (the server always speaks over stdio)
    #[arg(long)]
    pub stdio: bool,
}

pub fn execute(_: LspArgs) -> i32 {
    match crate::lsp::serve_stdio() {
        Ok(()) => EXIT_OK,
        Err(e) => {
            eprintln!("error: language server: {e}");
            EXIT_FAILURE
        }
    }
}
