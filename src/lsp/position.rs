//! Byte offsets of the source ↔ LSP positions (line, character), the
//! character counted in UTF-16 code units (the protocol's default) or in
//! bytes (UTF-8, when the client offers it). Lines end at `\n`; a `\r`
//! before it belongs to the line end.

use lsp_types::{Position, Range};

use crate::span::Span;

/// How the client counts characters in a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// UTF-16 code units (LSP's default).
    Utf16,
    /// Bytes.
    Utf8,
}

/// The start of every line of a source, to convert positions.
#[derive(Debug, Clone)]
pub struct LineIndex<'src> {
    source: &'src str,
    starts: Vec<usize>,
    encoding: Encoding,
}

impl<'src> LineIndex<'src> {
    /// The index of `source`, counting characters in `encoding`.
    pub fn new(source: &'src str, encoding: Encoding) -> LineIndex<'src> {
        let mut starts = vec![0];
        starts.extend(source.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex {
            source,
            starts,
            encoding,
        }
    }

    /// The position of a byte offset (clamped to the source, and back to a
    /// character boundary).
    pub fn position(&self, offset: usize) -> Position {
        let mut offset = offset.min(self.source.len());
        while !self.source.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self
            .starts
            .partition_point(|&s| s <= offset)
            .saturating_sub(1);
        let start = self.starts.get(line).copied().unwrap_or(0);
        let text = self.source.get(start..offset).unwrap_or("");
        let character = match self.encoding {
            Encoding::Utf8 => text.len(),
            Encoding::Utf16 => text.encode_utf16().count(),
        };
        Position::new(to_u32(line), to_u32(character))
    }

    /// The range of a span.
    pub fn range(&self, span: Span) -> Range {
        Range::new(
            self.position(span.start),
            self.position(span.end.max(span.start)),
        )
    }

    /// The byte offset of a position: past the line's end it is the line's
    /// end, past the last line the source's end; inside a character, its start.
    pub fn offset(&self, position: Position) -> usize {
        let Some(&start) = self.starts.get(position.line as usize) else {
            return self.source.len();
        };
        let end = self
            .starts
            .get(position.line as usize + 1)
            .map_or(self.source.len(), |next| next - 1);
        let line = self.source.get(start..end).unwrap_or("");
        let line = line.strip_suffix('\r').unwrap_or(line);
        let wanted = position.character as usize;
        let mut units = 0;
        for (index, c) in line.char_indices() {
            if units >= wanted {
                return start + index;
            }
            units += match self.encoding {
                Encoding::Utf8 => c.len_utf8(),
                Encoding::Utf16 => c.len_utf16(),
            };
            if units > wanted {
                return start + index;
            }
        }
        start + line.len()
    }

    /// The position just past the source's end.
    pub fn end(&self) -> Position {
        self.position(self.source.len())
    }
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greek_names_count_in_utf16_and_bytes() {
        let source = "coord θ rad\nkinetic 1/2*θ'^2\n";
        let theta = source.rfind('θ').unwrap_or(0);
        let utf16 = LineIndex::new(source, Encoding::Utf16);
        let utf8 = LineIndex::new(source, Encoding::Utf8);
        assert_eq!(utf16.position(theta), Position::new(1, 12));
        assert_eq!(utf8.position(theta), Position::new(1, 12));
        assert_eq!(utf16.position(theta + 2), Position::new(1, 13));
        assert_eq!(utf8.position(theta + 2), Position::new(1, 14));
        for index in [&utf16, &utf8] {
            for offset in [0, 6, 8, theta, theta + 2, source.len()] {
                assert_eq!(index.offset(index.position(offset)), offset);
            }
        }
        // Inside θ (a byte offset between its two bytes) comes back to its start.
        assert_eq!(utf8.offset(Position::new(0, 7)), 6);
        assert_eq!(utf16.offset(Position::new(0, 99)), 12);
        assert_eq!(utf16.offset(Position::new(9, 0)), source.len());
    }

    #[test]
    fn astral_characters_are_two_utf16_units() {
        let source = "# 𝜃 x\n";
        let x = source.find('x').unwrap_or(0);
        let index = LineIndex::new(source, Encoding::Utf16);
        assert_eq!(index.position(x), Position::new(0, 5));
        assert_eq!(index.offset(Position::new(0, 5)), x);
    }
}
