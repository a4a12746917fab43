//! The JSON of `vib analyze`: the analysis as serde writes it, with its
//! notes worded by the caller's naming of the settings (`cli` passes its
//! flags, so a note says `--at` where the library says `at`).

use crate::analysis::Analysis;
use crate::setting::Naming;

/// The pretty-printed JSON of an analysis, its notes spelled with `naming`.
pub fn analysis(analysis: &Analysis, naming: Naming) -> Result<String, serde_json::Error> {
    let mut value = serde_json::to_value(analysis)?;
    if let Some(object) = value.as_object_mut() {
        let notes = analysis
            .notes
            .iter()
            .map(|note| serde_json::Value::String(note.describe(naming)))
            .collect();
        // The map keeps its order (`preserve_order`): the notes stay in place.
        object.insert("notes".to_string(), serde_json::Value::Array(notes));
    }
    serde_json::to_string_pretty(&value)
}
