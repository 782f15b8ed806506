//! The tables as Markdown (for `report.md`) and CSV (one file each, full precision).

use crate::format::{sig3, whole};
use crate::measures::Measure;

mod measure;
mod methods;
mod runs;
mod tuning;

pub use measure::measure_table;
pub use methods::{aggregate_table, improvement_table};
pub use runs::runs_table;
pub use tuning::{choice_table, cost_table, hyperparam_table, reevaluation_table};

/// One table in both forms.
#[derive(Debug, Clone, PartialEq)]
pub struct TableText {
    /// The CSV file's stem inside `report/`.
    pub stem: String,
    /// The Markdown table (no heading).
    pub markdown: String,
    /// The CSV file's text.
    pub csv: String,
}

/// A count that may be a mean: whole when it is one, else three significant digits.
pub(crate) fn value_fine(measure: Measure, x: f64) -> String {
    if measure.is_count() && x.fract() == 0.0 {
        whole(x)
    } else {
        sig3(x)
    }
}
