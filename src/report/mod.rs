//! Layer 9: the experiment's human-readable outputs: the Table II comparison
//! in Markdown, SVG plots, and the executed trajectory as JSON.

mod plots;
mod table;
mod trajectory;

pub use plots::{constraint_series, write_constraint_plot, write_plots, ConstraintSeries};
pub use table::{table_markdown, PAPER_TABLE_II};
pub use trajectory::trajectory_json;
