//! Library side of the `waterfall` command: scenes, runs, outputs, pictures and charts.

pub mod charts;
pub mod render;
