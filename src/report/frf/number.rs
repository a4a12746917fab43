//! The numbers of the `vib frf` table: [`format::number_text`] right-aligned
//! in a column, written without allocating (the table prints 7·10⁴ of them).

use crate::format::number_text;

/// [`format_number`](crate::format::format_number) of `x` right-aligned in
/// `width` columns.
pub fn push_number(out: &mut Vec<u8>, x: f64, width: usize) {
    push_padded(out, number_text(x).as_bytes(), width);
}

/// `text` right-aligned in `width` columns (as `{:>width$}` does; the
/// numbers are ASCII).
pub fn push_padded(out: &mut Vec<u8>, text: &[u8], width: usize) {
    out.resize(out.len() + width.saturating_sub(text.len()), b' ');
    out.extend_from_slice(text);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::format_number;

    #[test]
    fn numbers_are_format_number_right_aligned() {
        for x in [
            0.0,
            -3.0,
            132.0415,
            999999.7,
            1.5e-7,
            f64::NAN,
            -f64::INFINITY,
        ] {
            let mut out = Vec::new();
            push_number(&mut out, x, 14);
            assert_eq!(
                String::from_utf8(out).unwrap_or_default(),
                format!("{:>14}", format_number(x))
            );
        }
    }
}
