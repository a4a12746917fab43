//! The rows of a frequency sweep as typed columns: ω, then |X| and the
//! phase lag of each output coordinate, one `Vec<f64>` per column (a sweep
//! of 10⁴ frequencies is a handful of allocations, not two name → value
//! maps per row). Serialises as the `rows` of `vib frf --json` (spec §4.1):
//! `[{"omega": ω, "amplitude": {NAME: |X|}, "phase_lag": {NAME: φ}}, …]`.

use serde::ser::{Serialize, SerializeMap, SerializeSeq, Serializer};

/// ω, |X| and φ of each output, by column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ResponseTable {
    outputs: Vec<String>,
    omega: Vec<f64>,
    amplitude: Vec<Vec<f64>>,
    phase_lag: Vec<Vec<f64>>,
}

impl ResponseTable {
    /// No rows yet, for these outputs, with room for `rows` rows.
    pub fn new(outputs: Vec<String>, rows: usize) -> ResponseTable {
        let columns = || {
            (0..outputs.len())
                .map(|_| Vec::with_capacity(rows))
                .collect()
        };
        ResponseTable {
            amplitude: columns(),
            phase_lag: columns(),
            omega: Vec::with_capacity(rows),
            outputs,
        }
    }

    /// Appends the row at `omega`: `values[j]` is (|X|, φ) of output j
    /// (−0 is kept as 0; missing outputs are NaN).
    pub fn push(&mut self, omega: f64, values: impl IntoIterator<Item = (f64, f64)>) {
        self.omega.push(omega);
        let mut values = values.into_iter();
        for (amplitude, phase_lag) in self.amplitude.iter_mut().zip(&mut self.phase_lag) {
            let (a, p) = values.next().unwrap_or((f64::NAN, f64::NAN));
            amplitude.push(a + 0.0);
            phase_lag.push(p + 0.0);
        }
    }

    /// The output coordinates, in column order.
    pub fn outputs(&self) -> &[String] {
        &self.outputs
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }

    /// ω of each row (with `frf --param`, the parameter's value in SI).
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// |X| of output `j` in each row (empty for no such output).
    pub fn amplitude(&self, j: usize) -> &[f64] {
        self.amplitude.get(j).map_or(&[], Vec::as_slice)
    }

    /// The phase lag (rad, in [0, 2π)) of output `j` in each row.
    pub fn phase_lag(&self, j: usize) -> &[f64] {
        self.phase_lag.get(j).map_or(&[], Vec::as_slice)
    }

    /// The column index of output `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o == name)
    }

    /// |X| of output `name` in row `row`.
    pub fn amplitude_of(&self, row: usize, name: &str) -> Option<f64> {
        let j = self.output_index(name)?;
        self.amplitude(j).get(row).copied()
    }

    /// The phase lag of output `name` in row `row`.
    pub fn phase_lag_of(&self, row: usize, name: &str) -> Option<f64> {
        let j = self.output_index(name)?;
        self.phase_lag(j).get(row).copied()
    }
}

/// One column of one row as a `{NAME: value}` map (`null` where not finite).
struct RowMap<'a> {
    names: &'a [String],
    columns: &'a [Vec<f64>],
    row: usize,
}

impl Serialize for RowMap<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.names.len()))?;
        for (name, column) in self.names.iter().zip(self.columns) {
            map.serialize_entry(name, &column.get(self.row).copied().unwrap_or(f64::NAN))?;
        }
        map.end()
    }
}

/// One row as `{"omega", "amplitude", "phase_lag"}`.
struct Row<'a> {
    table: &'a ResponseTable,
    row: usize,
}

impl Serialize for Row<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let table = self.table;
        let mut map = serializer.serialize_map(Some(3))?;
        map.serialize_entry("omega", &table.omega.get(self.row).copied())?;
        let column = |columns| RowMap {
            names: &table.outputs,
            columns,
            row: self.row,
        };
        map.serialize_entry("amplitude", &column(&table.amplitude))?;
        map.serialize_entry("phase_lag", &column(&table.phase_lag))?;
        map.end()
    }
}

impl Serialize for ResponseTable {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut rows = serializer.serialize_seq(Some(self.len()))?;
        for row in 0..self.len() {
            rows.serialize_element(&Row { table: self, row })?;
        }
        rows.end()
    }
}
