//! Figures of the runs: line plots with labelled axes (PNG and SVG), the recorders that collect
//! the time series of a run, and the quick plot of any field of an MCAP log.

pub mod figure;
pub mod heatmap;
pub mod log_plot;
pub mod record;

pub use figure::{Dash, Figure, Panel, Series, draw};
pub use heatmap::{HeatMap, HeatPanel, draw_heatmap};
