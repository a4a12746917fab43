//! Reports: the text and JSON of each command, and SVG plots.
pub mod bode;
pub mod csv;
pub mod envelope;
pub mod export;
pub mod frf;
pub mod identify;
pub mod json;
pub mod plot;
pub mod svg;
pub mod sweep;
pub mod sweep_plot;
pub mod text;
