//! The text of a driven model's steady state in `vib analyze` and of
//! `vib frf`: per-frequency amplitudes and phase lags, the magnification,
//! the particular and total responses, the sweep table, resonance peaks
//! with half-power bandwidth, and antiresonances.

use std::fmt::Write;

use crate::analysis::Named;
use crate::analysis::forced::{FrequencySweep, SteadyState};
use crate::analysis::format_number;
use crate::model::Model;

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

fn value_of(map: &Named<f64>, name: &str) -> f64 {
    map.get(name).copied().unwrap_or(f64::NAN)
}

/// `Ω = 15 rad/s (2.3873 Hz)`
fn frequency(omega: f64) -> String {
    format!(
        "{} rad/s ({} Hz)",
        format_number(omega),
        format_number(omega / std::f64::consts::TAU)
    )
}

/// A phase in radians with degrees beside it.
fn angle(radians: f64) -> String {
    format!(
        "{} rad ({}°)",
        format_number(radians),
        format_number(radians.to_degrees())
    )
}

/// The steady-state section of the analysis report.
pub fn steady_state_text(out: &mut String, state: &SteadyState, model: &Model) {
    let _ = writeln!(
        out,
        "\nsteady-state response to the harmonic forcing (linearised about equilibrium {}):",
        state.equilibrium + 1
    );
    for (k, row) in state.frequencies.iter().enumerate() {
        let _ = writeln!(out, "  Ω = {}:", frequency(row.omega));
        for c in &model.coords {
            let _ = write!(
                out,
                "    {}: amplitude {}{}, phase lag {}",
                c.name,
                format_number(value_of(&row.amplitude, &c.name)),
                unit_suffix(&c.si_unit),
                angle(value_of(&row.phase_lag, &c.name))
            );
            if let Some(m) = state.magnification.as_ref().and_then(|m| m.get(k)) {
                let _ = write!(out, ", magnification |X|·k/|F| = {}", format_number(*m));
            }
            let _ = writeln!(out);
        }
    }
    let _ = writeln!(out, "  particular solution:");
    for c in &model.coords {
        if let Some(e) = state.expressions.get(&c.name) {
            let _ = writeln!(out, "    {}(t) = {e}", c.name);
        }
    }
    if let (Some(total), Some(c)) = (&state.total, model.coords.first()) {
        let _ = writeln!(
            out,
            "  total response from init (free part from the initial state less the steady state's, plus the steady state):"
        );
        let _ = writeln!(out, "    {}(t) = {total}", c.name);
    }
}

/// The unit of a force on a coordinate of unit `unit` (energy over it).
fn force_unit(unit: &str) -> &'static str {
    match unit {
        "m" => "N",
        "rad" => "N*m",
        "" => "",
        _ => "J/unit",
    }
}

/// The SI unit of a swept parameter: a frequency in rad/s (Hz where it
/// was declared in Hz, whose SI value is the same number).
fn parameter_axis_unit(p: &crate::model::Param) -> String {
    let per_second = crate::model::resolve_unit_text("1/s").map(|u| u.dimension);
    if per_second.is_ok_and(|d| d == p.dimension) {
        return if p.unit.contains("Hz") { "Hz" } else { "rad/s" }.to_string();
    }
    crate::units::si_name(p.dimension).unwrap_or("").to_string()
}

/// The unit of an output's amplitude, by its name.
type UnitOf<'a> = Box<dyn Fn(&str) -> String + 'a>;

/// The text of `vib frf`.
pub fn sweep_text(sweep: &FrequencySweep, model: &Model) -> String {
    let mut out = String::new();
    if let Some(title) = &model.title {
        let _ = writeln!(out, "{title}");
    }
    let unit_of = |name: &str| {
        model
            .coords
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.si_unit.clone())
            .unwrap_or_default()
    };
    let (drive, axis, amplitude_unit): (String, String, UnitOf) =
        match (&sweep.input, &sweep.parameter) {
            (Some(input), _) => {
                let per = force_unit(&unit_of(input));
                (
                    format!("a unit harmonic force on {input} (receptance)"),
                    "ω [rad/s]".to_string(),
                    Box::new(move |name: &str| {
                        let u = unit_of(name);
                        match (u.as_str(), per) {
                            ("", "") => String::new(),
                            (u, "") => u.to_string(),
                            ("", p) => format!("1/{p}"),
                            (u, p) if p.contains('*') => format!("{u}/({p})"),
                            (u, p) => format!("{u}/{p}"),
                        }
                    }),
                )
            }
            (None, Some(p)) => {
                let unit = model
                    .params
                    .iter()
                    .find(|q| q.name == *p)
                    .map(parameter_axis_unit)
                    .unwrap_or_default();
                (
                    format!("the model's harmonic forcing, {p} swept"),
                    if unit.is_empty() {
                        p.clone()
                    } else {
                        format!("{p} [{unit}]")
                    },
                    Box::new(unit_of),
                )
            }
            (None, None) => (String::new(), "ω".to_string(), Box::new(unit_of)),
        };
    let point = sweep
        .equilibrium
        .iter()
        .map(|(name, v)| format!("{name} = {}", format_number(*v)))
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(
        out,
        "frequency response to {drive}, linearised about equilibrium {} ({point})",
        sweep.equilibrium_index + 1
    );
    let mut header = format!("{axis:>14}");
    for name in sweep.outputs() {
        let unit = amplitude_unit(name);
        let amplitude = if unit.is_empty() {
            format!("|{name}|")
        } else {
            format!("|{name}| [{unit}]")
        };
        let _ = write!(
            header,
            "  {amplitude:>16}  {:>14}",
            format!("lag {name} [deg]")
        );
    }
    let _ = writeln!(out, "\n{header}");
    let rows = &sweep.rows;
    let columns: Vec<(&[f64], &[f64])> = (0..rows.outputs().len())
        .map(|j| (rows.amplitude(j), rows.phase_lag(j)))
        .collect();
    out.reserve(rows.len() * (15 + columns.len() * 34));
    for (i, &omega) in rows.omega().iter().enumerate() {
        push_number(&mut out, omega, 14);
        for (amplitude, phase_lag) in &columns {
            let a = amplitude.get(i).copied().unwrap_or(f64::NAN);
            let lag = phase_lag.get(i).copied().unwrap_or(f64::NAN);
            out.push_str("  ");
            if a.is_nan() {
                push_padded(&mut out, "inf", 16);
            } else {
                push_number(&mut out, a, 16);
            }
            out.push_str("  ");
            push_number(&mut out, lag.to_degrees(), 14);
        }
        out.push('\n');
    }
    let omega_name = if sweep.parameter.is_some() && !axis.ends_with("[rad/s]") {
        axis.split(' ').next().unwrap_or("ω").to_string()
    } else {
        "ω".to_string()
    };
    let _ = writeln!(out, "\nresonance peaks:");
    if sweep.peaks.is_empty() {
        let _ = writeln!(out, "  none in the swept range");
    }
    for p in &sweep.peaks {
        let unit = amplitude_unit(&p.output);
        let band = match (p.bandwidth, p.zeta) {
            (Some(b), Some(z)) => format!(
                ", half-power bandwidth Δω = {} rad/s, ζ ≈ Δω/(2ω) = {}",
                format_number(b),
                format_number(z)
            ),
            _ => ", half-power bandwidth not within the swept range".to_string(),
        };
        let height = if p.amplitude.is_finite() {
            format!(
                "|{}| = {}{}",
                p.output,
                format_number(p.amplitude),
                unit_suffix(&unit)
            )
        } else {
            format!("|{}| unbounded (no damping)", p.output)
        };
        let _ = writeln!(
            out,
            "  {}: {omega_name} = {}, {height}{band}",
            p.output,
            if sweep.parameter.is_some() && !axis.ends_with("[rad/s]") {
                format_number(p.omega)
            } else {
                frequency(p.omega)
            },
        );
    }
    let _ = writeln!(out, "\nantiresonances:");
    if sweep.antiresonances.is_empty() {
        let _ = writeln!(out, "  none in the swept range");
    }
    for a in &sweep.antiresonances {
        let unit = amplitude_unit(&a.output);
        let _ = writeln!(
            out,
            "  {}: {omega_name} = {}, |{}| = {}{}",
            a.output,
            if sweep.parameter.is_some() && !axis.ends_with("[rad/s]") {
                format_number(a.omega)
            } else {
                frequency(a.omega)
            },
            a.output,
            format_number(a.amplitude),
            unit_suffix(&unit)
        );
    }
    out
}

/// `text` right-aligned in `width` columns (as `{:>width$}` does).
fn push_padded(out: &mut String, text: &str, width: usize) {
    for _ in text.chars().count()..width {
        out.push(' ');
    }
    out.push_str(text);
}

/// A fixed buffer for one formatted number (no allocation).
struct NumberBuffer {
    bytes: [u8; 48],
    len: usize,
}

impl NumberBuffer {
    fn new() -> NumberBuffer {
        NumberBuffer {
            bytes: [0; 48],
            len: 0,
        }
    }

    fn push(&mut self, bytes: &[u8]) {
        let end = self.len + bytes.len();
        if let Some(slot) = self.bytes.get_mut(self.len..end) {
            slot.copy_from_slice(bytes);
            self.len = end;
        }
    }

    fn zeros(&mut self, count: usize) {
        for _ in 0..count {
            self.push(b"0");
        }
    }

    fn text(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

impl Write for NumberBuffer {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let before = self.len;
        self.push(s.as_bytes());
        if self.len == before + s.len() {
            Ok(())
        } else {
            Err(std::fmt::Error)
        }
    }
}

/// [`format_number`] of `x` right-aligned in `width` columns, written
/// without allocating (the table of `vib frf` prints tens of thousands).
fn push_number(out: &mut String, x: f64, width: usize) {
    let mut scientific = NumberBuffer::new();
    let written = x.is_finite() && x != 0.0 && write!(scientific, "{x:.4e}").is_ok();
    let parts = scientific
        .text()
        .split_once('e')
        .filter(|_| written)
        .and_then(|(mantissa, exponent)| Some((mantissa, exponent.parse::<i32>().ok()?)));
    let Some((mantissa, exponent)) = parts else {
        push_padded(out, &format_number(x), width);
        return;
    };
    let mantissa = mantissa.as_bytes();
    let (negative, unsigned) = match mantissa.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, mantissa),
    };
    let mut body = NumberBuffer::new();
    if negative {
        body.push(b"-");
    }
    let plain = (-4..=5).contains(&exponent);
    if plain {
        // The significant digits (the mantissa less its point), then the point.
        let mut digits = [0u8; 24];
        let mut count = 0;
        for &d in unsigned.iter().filter(|d| d.is_ascii_digit()) {
            if let Some(slot) = digits.get_mut(count) {
                *slot = d;
                count += 1;
            }
        }
        let digits = &digits[..count];
        match usize::try_from(exponent + 1) {
            Ok(point) if point >= digits.len() => {
                body.push(digits);
                body.zeros(point - digits.len());
            }
            Ok(point) if point > 0 => {
                let (whole, fraction) = digits.split_at(point);
                body.push(whole);
                body.push(b".");
                body.push(fraction);
            }
            _ => {
                body.push(b"0.");
                body.zeros(usize::try_from(-exponent - 1).unwrap_or(0));
                body.push(digits);
            }
        }
    } else {
        body.push(unsigned);
    }
    if body.bytes[..body.len].contains(&b'.') {
        while body.len > 0 && body.bytes[body.len - 1] == b'0' {
            body.len -= 1;
        }
        if body.len > 0 && body.bytes[body.len - 1] == b'.' {
            body.len -= 1;
        }
    }
    if !plain {
        let _ = write!(body, "e{exponent}");
    }
    push_padded(out, body.text(), width);
}

/// The JSON of `vib frf --json` (spec §4.1), with its final newline: the
/// bytes of `serde_json::to_string_pretty` of the sweep, written straight
/// into one buffer (no `Value` tree per row; keys escaped once).
pub fn sweep_json(sweep: &FrequencySweep) -> String {
    let mut out = JsonWriter {
        bytes: Vec::with_capacity(1024 + sweep.rows.len() * row_json_size(sweep)),
    };
    sweep_json_into(&mut out, sweep);
    String::from_utf8(out.bytes).unwrap_or_default()
}

/// Bytes per row, about, for the buffer's capacity.
fn row_json_size(sweep: &FrequencySweep) -> usize {
    let names: usize = sweep.outputs().iter().map(|n| n.len()).sum();
    96 + sweep.outputs().len() * 2 * 36 + 2 * names
}

fn sweep_json_into(out: &mut JsonWriter, sweep: &FrequencySweep) {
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
    let columns: Vec<(&[f64], &[f64])> = (0..outputs.len())
        .map(|j| (rows.amplitude(j), rows.phase_lag(j)))
        .collect();
    out.array(rows.omega(), |out, i, &omega| {
        out.raw("{\n      \"omega\": ");
        out.number(omega);
        out.raw(",\n      \"amplitude\": ");
        out.scalar_map(&keys, |k| columns.get(k).and_then(|c| c.0.get(i)).copied());
        out.raw(",\n      \"phase_lag\": ");
        out.scalar_map(&keys, |k| columns.get(k).and_then(|c| c.1.get(i)).copied());
        out.raw("\n    }");
    });
    out.raw(",\n  \"peaks\": ");
    out.array(&sweep.peaks, |out, _, peak| {
        out.extremum(&peak.output, peak.omega, peak.amplitude);
        out.raw(",\n      \"bandwidth\": ");
        out.optional_number(peak.bandwidth);
        out.raw(",\n      \"zeta\": ");
        out.optional_number(peak.zeta);
        out.raw("\n    }");
    });
    out.raw(",\n  \"antiresonances\": ");
    out.array(&sweep.antiresonances, |out, _, a| {
        out.extremum(&a.output, a.omega, a.amplitude);
        out.raw("\n    }");
    });
    out.raw("\n}\n");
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
struct JsonWriter {
    bytes: Vec<u8>,
}

impl JsonWriter {
    fn raw(&mut self, text: &str) {
        self.bytes.extend_from_slice(text.as_bytes());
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
    fn array<T>(&mut self, items: &[T], mut item: impl FnMut(&mut Self, usize, &T)) {
        if items.is_empty() {
            self.raw("[]");
            return;
        }
        self.raw("[");
        for (k, x) in items.iter().enumerate() {
            self.raw(if k == 0 { "\n    " } else { ",\n    " });
            item(self, k, x);
        }
        self.raw("\n  ]");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn pushed(x: f64, width: usize) -> String {
        let mut out = String::new();
        push_number(&mut out, x, width);
        out
    }

    #[test]
    fn push_number_is_format_number_padded() {
        let cases = [
            0.0,
            -0.0,
            1.0,
            -3.0,
            132.0415,
            999999.7,
            99999.95,
            1e-4,
            9.99995e-5,
            1.5e-7,
            -2.5e21,
            1e6,
            123456.0,
            0.1,
            0.68774,
            0.00012345,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            f64::MIN_POSITIVE,
            f64::MAX,
            5e-324,
        ];
        for x in cases {
            assert_eq!(pushed(x, 14), format!("{:>14}", format_number(x)), "{x}");
        }
    }

    proptest! {
        #[test]
        fn push_number_matches_format_number(bits in any::<u64>(), scale in -12i32..12, m in -1e6f64..1e6) {
            let x = f64::from_bits(bits);
            prop_assert_eq!(pushed(x, 16), format!("{:>16}", format_number(x)));
            let y = m * 10f64.powi(scale);
            prop_assert_eq!(pushed(y, 0), format_number(y));
        }
    }
}
