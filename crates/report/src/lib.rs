//! Figures of the runs: line plots with labelled axes (PNG and SVG), the recorders that collect
//! the time series of a run, the quick plot of any field of an MCAP log, a sweep's table drawn
//! ([`sweep_plot`]) and the thesis report ([`thesis`]).

pub mod figure;
pub mod heatmap;
pub mod log_plot;
pub mod outcome_map;
pub mod record;
pub mod sweep_plot;
pub mod thesis;

pub use figure::{Dash, Figure, Panel, Series, draw};
pub use heatmap::{HeatMap, HeatPanel, draw_heatmap};
pub use outcome_map::{OutcomeMap, OutcomePanel, draw_outcome_map};

/// `x` for printing with `decimals` decimals: 0 when it rounds to zero, so that a component
/// computed as ±1e-15 prints as `0.000` whichever sign its last bits have (reports and tables
/// compared as text stay stable).
pub fn tidy(x: f64, decimals: i32) -> f64 {
    if x.abs() < 0.5 * 10f64.powi(-decimals) {
        0.0
    } else {
        x
    }
}
