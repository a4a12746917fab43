//! Reports: the text and JSON of each command, and SVG plots.
pub mod bode;
pub mod constrained;
pub mod csv;
pub mod envelope;
pub mod export;
pub mod floquet;
pub mod frf;
pub mod identify;
pub mod json;
pub mod map;
pub mod periodic;
pub mod periodic_plot;
pub mod plot;
pub mod sample;
pub mod study_plot;
pub mod sweep;
pub mod sweep_plot;
pub mod text;

use crate::model::Model;

/// The SI unit of the coordinate `name` ("" for none or an unknown name):
/// what amplitudes in frf tables and Bode plots are given in.
pub(crate) fn coordinate_si_unit(model: &Model, name: &str) -> String {
    model
        .coords
        .iter()
        .find(|c| c.name == name)
        .map(|c| c.si_unit.clone())
        .unwrap_or_default()
}
