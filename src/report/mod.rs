//! Reports: the text and JSON of each command, and SVG plots.
pub mod svg;
pub mod text;
