//! CSV rows of `vib simulate`, written as they come: numbers in the
//! shortest form that reads back exactly (ryu's digits, laid out as Rust's
//! `{}` lays them out: no exponent, no `.0`, `0` for −0), and the `t`
//! column of a run with `--every` printed as the exact multiple of the
//! interval's decimal text (`0.3`, not `0.30000000000000004`).

use std::io::{self, Write};

/// Writes a header and rows to `W`, one reused line buffer, no allocation per row.
pub struct CsvWriter<W: Write> {
    out: W,
    line: Vec<u8>,
    numbers: ryu::Buffer,
    times: Option<MultipleFormat>,
}

impl<W: Write> CsvWriter<W> {
    /// A writer whose first column is the time; `every` is the row interval
    /// of the run, if it has one.
    pub fn new(out: W, every: Option<f64>) -> Self {
        CsvWriter {
            out,
            line: Vec::with_capacity(512),
            numbers: ryu::Buffer::new(),
            times: every.and_then(MultipleFormat::new),
        }
    }

    /// The header line.
    pub fn header(&mut self, columns: &[String]) -> io::Result<()> {
        self.line.clear();
        for (i, name) in columns.iter().enumerate() {
            if i > 0 {
                self.line.push(b',');
            }
            self.line.extend_from_slice(name.as_bytes());
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    /// One row; the first value is the time.
    pub fn row(&mut self, values: &[f64]) -> io::Result<()> {
        self.line.clear();
        for (i, &value) in values.iter().enumerate() {
            if i > 0 {
                self.line.push(b',');
            }
            let exact_time = match (i, &self.times) {
                (0, Some(times)) => times.write(value, &mut self.line),
                _ => false,
            };
            if !exact_time {
                push_shortest(&mut self.numbers, value, &mut self.line);
            }
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Appends `value` as Rust's `{}` prints it (with −0 printed as `0`).
///
/// ryu and Rust both print the shortest digits that read back exactly, but
/// when two such digit strings are equally near (the value lies exactly
/// halfway) ryu takes the even one and Rust the one further from zero. A tie
/// needs a value whose exact decimal expansion is short, which
/// [`has_short_expansion`] detects; those few go through Rust's formatter.
pub fn push_shortest(numbers: &mut ryu::Buffer, value: f64, line: &mut Vec<u8>) {
    let value = if value == 0.0 { 0.0 } else { value };
    if !value.is_finite() || has_short_expansion(value) {
        // Writing into a Vec cannot fail.
        let _ = write!(line, "{value}");
        return;
    }
    let text = numbers.format_finite(value).as_bytes();
    if !text.contains(&b'e') {
        // `1.0` → `1`; every other plain form is Rust's already.
        line.extend_from_slice(text.strip_suffix(&b".0"[..]).unwrap_or(text));
        return;
    }
    push_plain(text, line);
}

/// True when the exact value m·2^e (m odd) has fewer than about 38
/// significant decimal digits: m·2^e or m·5^(−e) below 2^127. A tie between
/// two shortest 17-digit forms needs an exact expansion of at most 18 digits.
fn has_short_expansion(value: f64) -> bool {
    let bits = value.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (mantissa, exponent) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    if mantissa == 0 {
        return true;
    }
    let zeros = mantissa.trailing_zeros();
    let (mantissa, exponent) = (mantissa >> zeros, exponent + zeros as i32);
    let mantissa_bits = f64::from(64 - mantissa.leading_zeros());
    if exponent >= 0 {
        mantissa_bits + f64::from(exponent) < 127.0
    } else {
        mantissa_bits + f64::from(-exponent) * (std::f64::consts::LOG2_10 - 1.0) < 127.0 // log2 5
    }
}

/// Lays out ryu's exponent form (`1.5e-7`, `1e21`) in plain digits.
fn push_plain(text: &[u8], line: &mut Vec<u8>) {
    let (negative, text) = match text.strip_prefix(b"-") {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let split = text.iter().position(|&b| b == b'e').unwrap_or(text.len());
    let (mantissa, exponent) = text.split_at(split);
    let exponent: i64 = std::str::from_utf8(exponent.get(1..).unwrap_or(&[]))
        .ok()
        .and_then(|e| e.parse().ok())
        .unwrap_or(0);
    let mut digits: Vec<u8> = Vec::with_capacity(mantissa.len());
    let mut integer_digits = 0i64;
    let mut seen_point = false;
    for &b in mantissa {
        if b == b'.' {
            seen_point = true;
        } else {
            digits.push(b);
            if !seen_point {
                integer_digits += 1;
            }
        }
    }
    let leading = digits.iter().take_while(|&&d| d == b'0').count();
    digits.drain(..leading);
    integer_digits -= leading as i64;
    while digits.last() == Some(&b'0') {
        digits.pop();
    }
    if digits.is_empty() {
        line.push(b'0');
        return;
    }
    if negative {
        line.push(b'-');
    }
    let point = integer_digits + exponent;
    let count = digits.len() as i64;
    if point <= 0 {
        line.extend_from_slice(b"0.");
        line.extend(std::iter::repeat_n(b'0', (-point) as usize));
        line.extend_from_slice(&digits);
    } else if point >= count {
        line.extend_from_slice(&digits);
        line.extend(std::iter::repeat_n(b'0', (point - count) as usize));
    } else {
        let (whole, fraction) = digits.split_at(point as usize);
        line.extend_from_slice(whole);
        line.push(b'.');
        line.extend_from_slice(fraction);
    }
}

/// The interval's shortest decimal, `mantissa × 10^exponent`, to print
/// k·every exactly.
#[derive(Debug, Clone, Copy)]
struct MultipleFormat {
    every: f64,
    mantissa: u128,
    exponent: i32,
}

impl MultipleFormat {
    fn new(every: f64) -> Option<Self> {
        if !(every.is_finite() && every > 0.0) {
            return None;
        }
        let mut numbers = ryu::Buffer::new();
        let mut plain = Vec::new();
        push_shortest(&mut numbers, every, &mut plain);
        let point = plain.iter().position(|&b| b == b'.');
        let exponent = match point {
            Some(p) => -i32::try_from(plain.len() - p - 1).ok()?,
            None => 0,
        };
        let mut mantissa: u128 = 0;
        for &b in plain.iter().filter(|&&b| b != b'.') {
            mantissa = mantissa
                .checked_mul(10)?
                .checked_add(u128::from(b.checked_sub(b'0')?))?;
        }
        Some(MultipleFormat {
            every,
            mantissa,
            exponent,
        })
    }

    /// Writes `t` as k·every when it is the schedule's k-th multiple
    /// (`k as f64 * every`, bit for bit); false when it is not (the final
    /// row at `--t-end`) or the digits would not fit.
    fn write(&self, t: f64, line: &mut Vec<u8>) -> bool {
        let k = (t / self.every).round();
        if !(0.0..1e18).contains(&k) || k * self.every != t {
            return false;
        }
        let Some(scaled) = (k as u128).checked_mul(self.mantissa) else {
            return false;
        };
        let mut digits = itoa_u128(scaled);
        if self.exponent >= 0 {
            if scaled != 0 {
                digits.extend(std::iter::repeat_n(b'0', self.exponent as usize));
            }
            line.extend_from_slice(&digits);
            return true;
        }
        let fraction_len = (-self.exponent) as usize;
        if digits.len() <= fraction_len {
            let mut padded = vec![b'0'; fraction_len + 1 - digits.len()];
            padded.extend_from_slice(&digits);
            digits = padded;
        }
        let point = digits.len() - fraction_len;
        let (whole, fraction) = digits.split_at(point);
        let kept = fraction.len() - fraction.iter().rev().take_while(|&&d| d == b'0').count();
        line.extend_from_slice(whole);
        if kept > 0 {
            line.push(b'.');
            line.extend_from_slice(&fraction[..kept]);
        }
        true
    }
}

fn itoa_u128(mut value: u128) -> Vec<u8> {
    let mut digits = Vec::with_capacity(40);
    loop {
        // The remainder is a single decimal digit.
        digits.push(b'0' + (value % 10) as u8);
        value /= 10;
        if value == 0 {
            break;
        }
    }
    digits.reverse();
    digits
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn shortest(value: f64) -> String {
        let mut line = Vec::new();
        push_shortest(&mut ryu::Buffer::new(), value, &mut line);
        String::from_utf8(line).unwrap_or_default()
    }

    fn rust_display(value: f64) -> String {
        let value = if value == 0.0 { 0.0 } else { value };
        format!("{value}")
    }

    fn times(every: f64, values: &[f64]) -> String {
        let mut writer = CsvWriter::new(Vec::new(), Some(every));
        for &t in values {
            let _ = writer.row(&[t]);
        }
        String::from_utf8(writer.finish().unwrap_or_default()).unwrap_or_default()
    }

    #[test]
    fn numbers_read_as_rust_prints_them() {
        for value in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-7,
            -1.5e-7,
            1e16,
            1e21,
            1.2345e22,
            123456.0,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.30000000000000004,
            // Exactly halfway between two 16-digit forms: ryu alone prints …62.
            -685329995306461.0 / 8.0,
        ] {
            assert_eq!(shortest(value), rust_display(value), "{value:e}");
        }
    }

    #[test]
    fn multiples_of_every_print_as_its_decimal_multiples() {
        let every = 0.1;
        let rows: Vec<f64> = (0..=12).map(|k| k as f64 * every).collect();
        assert_eq!(
            rows[3], 0.30000000000000004,
            "the float multiple is inexact"
        );
        assert_eq!(
            times(every, &rows),
            "0\n0.1\n0.2\n0.3\n0.4\n0.5\n0.6\n0.7\n0.8\n0.9\n1\n1.1\n1.2\n"
        );
        assert_eq!(times(2.5, &[0.0, 2.5, 5.0, 7.5]), "0\n2.5\n5\n7.5\n");
        assert_eq!(times(20.0, &[0.0, 20.0, 40.0]), "0\n20\n40\n");
        assert_eq!(times(1e-5, &[3.0 * 1e-5]), "0.00003\n");
        // Not a multiple (the final row at t_end): the plain shortest form.
        assert_eq!(times(0.1, &[0.25, 0.30000000000000004]), "0.25\n0.3\n");
    }

    #[test]
    fn header_and_rows_are_comma_separated_lines() {
        let mut writer = CsvWriter::new(Vec::new(), None);
        let header = ["t", "x", "x'"].map(String::from);
        assert!(writer.header(&header).is_ok());
        assert!(writer.row(&[0.30000000000000004, -0.0, 2.0]).is_ok());
        let text = String::from_utf8(writer.finish().unwrap_or_default()).unwrap_or_default();
        assert_eq!(text, "t,x,x'\n0.30000000000000004,0,2\n");
    }

    proptest! {
        #[test]
        fn any_float_reads_as_rust_prints_it(bits in any::<u64>()) {
            let value = f64::from_bits(bits);
            prop_assert_eq!(shortest(value), rust_display(value));
        }

        #[test]
        fn any_decimal_scale_reads_as_rust_prints_it(m in -1e6f64..1e6, e in -320i32..300) {
            let value = m * 10f64.powi(e);
            prop_assert_eq!(shortest(value), rust_display(value));
        }

        #[test]
        fn halfway_values_read_as_rust_prints_them(m in any::<i64>(), k in 0i32..12) {
            // Few fraction bits: exact expansions short enough for ties.
            let value = m as f64 / f64::from(1u32 << k);
            prop_assert_eq!(shortest(value), rust_display(value));
        }

        #[test]
        fn exact_multiples_read_back_as_the_scheduled_time(
            digits in 1u32..100_000, scale in 0i32..8, k in 0u64..1_000_000,
        ) {
            let every: f64 = format!("{digits}e-{scale}").parse().unwrap_or(1.0);
            let t = k as f64 * every;
            let text = times(every, &[t]);
            let printed: f64 = text.trim_end().parse().unwrap_or(f64::NAN);
            // The decimal k·every rounds to within one ulp of the float product.
            prop_assert!((printed - t).abs() <= 2.0 * f64::EPSILON * t.abs(), "{} vs {}", text, t);
            // And it is the exact decimal: k * digits shifted by scale.
            let exact = (u128::from(k) * u128::from(digits)).to_string();
            let reparsed: f64 = format!("{exact}e-{scale}").parse().unwrap_or(f64::NAN);
            prop_assert_eq!(printed, reparsed);
        }
    }
}
