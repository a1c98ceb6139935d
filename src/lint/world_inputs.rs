//! SW110 input-without-world.
//!
//! **What it does.** Reports a read of a kilobot input whose world part the experiment does
//! not declare: `pheromone_sectors` without a `field`, `carrying` or `best_quality` without
//! `items`.
//!
//! **Why is this bad.** The input is then 0 at every step, so a rule that waits for it
//! never fires and a probability that reads it never changes, without a word.
//!
//! **Example.** `transition follow: RW -> FP when pheromone_sectors > 0` in a scenario with
//! no `field pheromone { ... }`.
//!
//! Only scenarios are checked (a module's world may come from the file importing it).

use super::Context;
use crate::diagnostic::Diagnostic;

pub fn check(linted: &Context) -> Vec<Diagnostic> {
    let m = &linted.checked.model;
    let x = &m.experiment;
    if x.span.is_none() {
        return vec![];
    }
    linted
        .checked
        .inputs_read
        .iter()
        .filter_map(|(name, span)| {
            let (missing, declare) = match name.as_str() {
                "pheromone_sectors" if x.world.fields.is_empty() => {
                    ("no `field`", "a field (`field pheromone { ... }`) and a `deposit`")
                }
                "carrying" | "best_quality" if x.world.items.is_none() => {
                    ("no `items`", "`items from SOURCE to DEPOT`")
                }
                _ => return None,
            };
            Some(
                Diagnostic::warning(
                    "SW110",
                    format!(
                        "`{name}` is read, but the experiment declares {missing}: it is 0 at every step"
                    ),
                )
                .at(*span, "always 0 here")
                .help(format!("declare {declare}, or remove what reads it")),
            )
        })
        .collect()
}
