//! What the sections share: the tolerances of 'within 5 %' and of a valid run, the choice of
//! a default that the report's head lists, run names and the rows of failed runs.

use crate::runner::Run;

/// How close "within 5 %" is, and the share of the blocks a smashed-block count may differ by.
pub const TOLERANCE: f64 = 0.05;

/// A run whose energy balance error is larger than this is not a valid reference or
/// candidate for the defaults (its numbers are shown, marked).
pub const VALID_ENERGY_ERROR: f64 = 0.01;

/// A setting the study recommends, for the head of the report: the cheapest within 5 %.
pub struct Choice {
    pub scene: String,
    pub knob: String,
    pub default: String,
    pub chosen: String,
    /// Whether the study's choice is the pipeline's default.
    pub same: bool,
    pub why: String,
}

/// A mesh size in a run's name: micrometres.
pub(crate) fn tag(h: f64) -> String {
    format!("{:.0}um", h * 1e6)
}

/// A table row for a run that failed: the leading cells, the failure, empty cells to `width`.
pub(crate) fn failed_row(run: &Run, lead: Vec<String>, width: usize) -> Vec<String> {
    let mut r = lead;
    r.push(format!("failed: {}", run.failed.as_deref().unwrap_or("?").replace('|', "/")));
    while r.len() < width {
        r.push(String::new());
    }
    r
}

/// The cheapest entry (in the given order, coarse first) from which every entry up to the
/// last (the finest) agrees with the last.
pub(crate) fn cheapest_converged<T>(items: &[T], within: impl Fn(&T, &T) -> bool) -> Option<usize> {
    let finest = items.last()?;
    let mut best = items.len() - 1;
    for i in (0..items.len()).rev() {
        if within(&items[i], finest) {
            best = i;
        } else {
            break;
        }
    }
    Some(best)
}
