//! The JSON of `vib frf --json` (spec §4.1): the bytes of
//! `serde_json::to_string_pretty` of the sweep, written by hand as they are
//! made (no `Value` tree per row; each map key with its indent prepared
//! once; handed to the writer in chunks of whole rows).

use std::io::{self, Write};

use crate::analysis::forced::FrequencySweep;

/// Bytes gathered before they are handed to the writer.
const CHUNK: usize = 1 << 16;

/// The JSON of `vib frf --json`, with its final newline.
pub fn sweep_json(sweep: &FrequencySweep) -> String {
    let names: usize = sweep.outputs().iter().map(|n| n.len()).sum();
    let per_row = 96 + sweep.outputs().len() * 2 * 36 + 2 * names;
    let mut bytes = Vec::with_capacity(1024 + sweep.rows.len() * per_row);
    // Writing into a Vec cannot fail.
    let _ = write_sweep_json(&mut bytes, sweep);
    String::from_utf8(bytes).unwrap_or_default()
}

/// Writes the JSON of `vib frf --json` to `sink` as it is made.
pub fn write_sweep_json(sink: &mut dyn Write, sweep: &FrequencySweep) -> io::Result<()> {
    let mut out = JsonWriter {
        bytes: Vec::with_capacity(CHUNK + 4096),
        sink,
    };
    out.raw("{\n  \"equilibrium\": ");
    let names: Vec<&str> = sweep.equilibrium.iter().map(|(name, _)| name).collect();
    let values: Vec<f64> = sweep.equilibrium.values().copied().collect();
    out.scalar_map(&map_keys(&names, 2), |k| values.get(k).copied());
    out.raw(",\n  \"input\": ");
    out.optional_string(sweep.input.as_deref());
    out.raw(",\n  \"parameter\": ");
    out.optional_string(sweep.parameter.as_deref());
    out.raw(",\n  \"rows\": ");
    let rows = &sweep.rows;
    let outputs: Vec<&str> = rows.outputs().iter().map(String::as_str).collect();
    let keys = map_keys(&outputs, 6);
    // What goes between the numbers of a row, each piece written at once:
    // `"amplitude": {` and its first key, the next keys, the close of the
    // amplitudes with `"phase_lag": {` and its first key, and so on.
    let amplitude = [
        ",\n      \"amplitude\": ".as_bytes(),
        keys.entries.first().map_or(&keys.close, |e| e),
    ]
    .concat();
    let phase_lag = [
        keys.entries.first().map_or(&[][..], |_| &keys.close[..]),
        b",\n      \"phase_lag\": ",
        keys.entries.first().map_or(&keys.close, |e| e),
    ]
    .concat();
    let columns: Vec<(&[f64], &[f64])> = (0..outputs.len())
        .map(|j| (rows.amplitude(j), rows.phase_lag(j)))
        .collect();
    let last = keys.entries.first().map_or(&[][..], |_| &keys.close[..]);
    out.array(rows.omega(), |out, i, &omega| {
        out.raw("{\n      \"omega\": ");
        out.number(omega);
        out.bytes.extend_from_slice(&amplitude);
        for (k, (a, _)) in columns.iter().enumerate() {
            if let Some(key) = keys.entries.get(k).filter(|_| k > 0) {
                out.bytes.extend_from_slice(key);
            }
            out.optional_number(a.get(i).copied());
        }
        out.bytes.extend_from_slice(&phase_lag);
        for (k, (_, p)) in columns.iter().enumerate() {
            if let Some(key) = keys.entries.get(k).filter(|_| k > 0) {
                out.bytes.extend_from_slice(key);
            }
            out.optional_number(p.get(i).copied());
        }
        out.bytes.extend_from_slice(last);
        out.raw("\n    }");
        out.flush_chunk()
    })?;
    out.raw(",\n  \"peaks\": ");
    out.array(&sweep.peaks, |out, _, peak| {
        out.extremum(&peak.output, peak.omega, peak.amplitude);
        out.raw(",\n      \"bandwidth\": ");
        out.optional_number(peak.bandwidth);
        out.raw(",\n      \"zeta\": ");
        out.optional_number(peak.zeta);
        out.raw("\n    }");
        Ok(())
    })?;
    out.raw(",\n  \"antiresonances\": ");
    out.array(&sweep.antiresonances, |out, _, a| {
        out.extremum(&a.output, a.omega, a.amplitude);
        out.raw("\n    }");
        Ok(())
    })?;
    out.raw("\n}\n");
    out.sink.write_all(&out.bytes)
}

/// The keys of a map whose entries sit at `depth` spaces less two, each
/// written once with what goes before it: `{` or `,`, the newline, the
/// indent, the quoted name and `: `; then the map's closing.
struct MapKeys {
    entries: Vec<Vec<u8>>,
    close: Vec<u8>,
}

fn map_keys(names: &[&str], depth: usize) -> MapKeys {
    let indent = " ".repeat(depth + 2);
    let entries = names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let quoted = serde_json::to_string(name).unwrap_or_else(|_| "null".to_string());
            let open = if k == 0 { "{\n" } else { ",\n" };
            format!("{open}{indent}{quoted}: ").into_bytes()
        })
        .collect();
    let close = if names.is_empty() {
        b"{}".to_vec()
    } else {
        format!("\n{}}}", " ".repeat(depth)).into_bytes()
    };
    MapKeys { entries, close }
}

/// A pretty-printed JSON document in the making (serde_json's layout:
/// two-space indents, `"key": value`, `[]` and `{}` when empty).
struct JsonWriter<'a> {
    bytes: Vec<u8>,
    sink: &'a mut dyn Write,
}

impl JsonWriter<'_> {
    fn raw(&mut self, text: &str) {
        self.bytes.extend_from_slice(text.as_bytes());
    }

    /// Hands the bytes so far to the sink once they fill a chunk.
    fn flush_chunk(&mut self) -> io::Result<()> {
        if self.bytes.len() >= CHUNK {
            self.sink.write_all(&self.bytes)?;
            self.bytes.clear();
        }
        Ok(())
    }

    /// A number as serde_json writes an `f64` (`null` when not finite).
    fn number(&mut self, x: f64) {
        if serde_json::to_writer(&mut self.bytes, &x).is_err() {
            self.raw("null");
        }
    }

    /// The opening of a peak or antiresonance object: output, omega, amplitude.
    fn extremum(&mut self, output: &str, omega: f64, amplitude: f64) {
        self.raw("{\n      \"output\": ");
        self.string(output);
        self.raw(",\n      \"omega\": ");
        self.number(omega);
        self.raw(",\n      \"amplitude\": ");
        self.number(amplitude);
    }

    fn optional_number(&mut self, x: Option<f64>) {
        match x {
            Some(x) => self.number(x),
            None => self.raw("null"),
        }
    }

    fn string(&mut self, text: &str) {
        if serde_json::to_writer(&mut self.bytes, text).is_err() {
            self.raw("null");
        }
    }

    fn optional_string(&mut self, text: Option<&str>) {
        match text {
            Some(text) => self.string(text),
            None => self.raw("null"),
        }
    }

    /// A map of scalars with these keys, entry k being `value(k)` (`null`
    /// when missing or not finite).
    fn scalar_map(&mut self, keys: &MapKeys, value: impl Fn(usize) -> Option<f64>) {
        for (k, entry) in keys.entries.iter().enumerate() {
            self.bytes.extend_from_slice(entry);
            self.optional_number(value(k));
        }
        self.bytes.extend_from_slice(&keys.close);
    }

    /// A top-level array field's items (each at four spaces, written by
    /// `item` with its index).
    fn array<T>(
        &mut self,
        items: &[T],
        mut item: impl FnMut(&mut Self, usize, &T) -> io::Result<()>,
    ) -> io::Result<()> {
        if items.is_empty() {
            self.raw("[]");
            return Ok(());
        }
        self.raw("[");
        for (k, x) in items.iter().enumerate() {
            self.raw(if k == 0 { "\n    " } else { ",\n    " });
            item(self, k, x)?;
        }
        self.raw("\n  ]");
        Ok(())
    }
}
