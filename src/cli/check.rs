//! `swarm check FILE`: errors only. `--explain` prints the conventions the engine uses.

use super::{EXIT_FAILURE, EXIT_OK, report};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The scenario file
    #[arg(required_unless_present = "explain")]
    pub file: Option<PathBuf>,
    /// Print the mass-action and time conventions and exit
    #[arg(long)]
    pub explain: bool,
}

pub const CONVENTIONS: &str = "\
Conventions of the ssa back-end
  Mass action with system size S (`size S`; 1 when unset), rate constant c:
    0 -> ...        propensity c * S
    A -> ...        propensity c * A
    A + B -> ...    propensity c * A * B / S
    2A -> ...       propensity c * A * (A - 1) / (2 S)
    in general      c * S^(1 - order) * prod_s  X_s (X_s - 1) ... (X_s - m_s + 1) / m_s!
  `propensity a` gives the propensity itself, used as written.
  Time: plain rates are per unit of model time (the second); `t` is in seconds.
  Rates that depend on t are simulated exactly: jumps (step, comparisons) are breakpoints,
  continuous changes are thinned against interval bounds valid over each window.
  Trajectories: the value at a sampling time is the state after every event up to it.
";

pub fn execute(a: CheckArgs) -> i32 {
    if a.explain {
        print!("{CONVENTIONS}");
        if a.file.is_none() {
            return EXIT_OK;
        }
    }
    let file = a.file.expect("clap requires a file unless --explain");
    let (sources, checked) = crate::check::load_and_check(&file);
    let (diagnostics, variants) = match checked {
        Ok(c) => (
            crate::experiment::check_errors(&c),
            variants_checked(&c.model),
        ),
        Err(e) => (e, String::new()),
    };
    if report(&sources, &diagnostics) {
        EXIT_FAILURE
    } else {
        println!("{}: ok{variants}", file.display());
        EXIT_OK
    }
}

/// ` (2 variants checked: strategy = 0, 1)` for a scenario that chooses imports by a
/// parameter, so the user sees that every choice was checked; empty otherwise.
fn variants_checked(model: &crate::check::Model) -> String {
    let Some(alt) = &model.alternatives else {
        return String::new();
    };
    let values: Vec<String> = alt
        .variants
        .iter()
        .map(|v| crate::diagnostic::format_number(v.value))
        .collect();
    format!(
        " ({} variants checked: {} = {})",
        values.len(),
        alt.param,
        values.join(", ")
    )
}
