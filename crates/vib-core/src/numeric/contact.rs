//! A Coulomb contact as the integrators see it: its relative velocity
//! w = direction·q' + offset. Which `sign(·)` terms are contacts is decided
//! above, in `mechanics::contacts`; this plain type keeps the integrators
//! free of the symbolic layers.

/// A contact's relative velocity w = direction·q' + offset (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// The coefficient of each velocity (one per coordinate, constant).
    pub direction: Vec<f64>,
    /// The constant part of the relative velocity (e.g. −v0 for a belt).
    pub offset: f64,
    /// The relative velocity as printed (`x1' - x2'`), for reports.
    pub label: String,
}

impl Contact {
    /// The relative velocity w at the velocities `v`.
    pub fn velocity(&self, v: &[f64]) -> f64 {
        self.direction
            .iter()
            .zip(v)
            .map(|(c, v)| c * v)
            .sum::<f64>()
            + self.offset
    }

    /// The coordinate this contact moves alone (`direction` = α·e_i), if any:
    /// such a contact holds q_i' exactly at −offset/α while stuck.
    pub fn single_coordinate(&self) -> Option<usize> {
        let mut found = None;
        for (i, &c) in self.direction.iter().enumerate() {
            if c != 0.0 {
                if found.is_some() {
                    return None;
                }
                found = Some(i);
            }
        }
        found
    }
}
