//! Why `identify` refuses a file: [`IdentifyError`] (where in the CSV) and
//! [`IdentifyProblem`] (what is wrong, with the numbers and names its
//! message needs). `Display` gives the words; `cli` adds the file name.

/// A refusal to identify, located in the CSV where possible.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", locate(*.line, .column.as_deref(), .kind))]
pub struct IdentifyError {
    /// 1-based line of the CSV text the problem is on, if it is on one.
    pub line: Option<usize>,
    /// Name of the column the problem is in, if it is in one.
    pub column: Option<String>,
    /// What is wrong.
    pub kind: IdentifyProblem,
}

impl IdentifyError {
    pub(super) fn new(line: Option<usize>, column: Option<&str>, kind: IdentifyProblem) -> Self {
        IdentifyError {
            line,
            column: column.map(str::to_owned),
            kind,
        }
    }
}

fn locate(line: Option<usize>, column: Option<&str>, kind: &IdentifyProblem) -> String {
    match (line, column) {
        (Some(line), Some(column)) => format!("line {line}, column '{column}': {kind}"),
        (Some(line), None) => format!("line {line}: {kind}"),
        (None, Some(column)) => format!("column '{column}': {kind}"),
        (None, None) => kind.to_string(),
    }
}

/// What is wrong with a free-decay CSV, or with the decay in it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyProblem {
    /// The file holds nothing but white space (or a byte-order mark).
    #[error("the file is empty")]
    Empty,
    /// The header has fewer than two columns; `semicolons` when its one
    /// column contains ';' (a ';'-separated file).
    #[error(
        "the header has {columns} column(s); need time in the first column and at \
         least one signal column{}",
        if *.semicolons {
            "; the file looks ';'-separated: vib reads comma-separated values \
             (replace ';' by ',', and a decimal comma by '.')"
        } else {
            ""
        }
    )]
    TooFewColumns {
        /// Number of columns the header has.
        columns: usize,
        /// Whether the one header field contains ';'.
        semicolons: bool,
    },
    /// The header lacks the time or the chosen signal column.
    #[error("bad header")]
    BadHeader,
    /// The time column's header names, in brackets, a unit that is not a
    /// time unit.
    #[error("the time column's unit '{unit}' is not a time unit (s, ms, us, ns, min)")]
    NotATimeUnit {
        /// The unit as written between the brackets.
        unit: String,
    },
    /// The csv reader refused the text; `detail` is the csv crate's
    /// description of the fault.
    #[error("malformed CSV: {detail}")]
    MalformedCsv {
        /// The csv crate's own description.
        detail: String,
    },
    /// A data row has another number of fields than the header.
    #[error("{fields} field(s), but the header has {header}")]
    FieldCount {
        /// Fields on the row.
        fields: usize,
        /// Columns in the header.
        header: usize,
    },
    /// A time is not after the one before it.
    #[error(
        "time {time} is not after {previous} on line {previous_line}; time must be \
         strictly increasing"
    )]
    TimeNotIncreasing {
        /// The time on this line, as written (in the column's unit).
        time: f64,
        /// The time on the line before.
        previous: f64,
        /// The 1-based line of `previous`.
        previous_line: usize,
    },
    /// The header is followed by no data row.
    #[error("the file has a header but no data rows")]
    NoDataRows,
    /// A field is empty.
    #[error("the value is missing")]
    MissingValue,
    /// A field parses as a number that is infinite or NaN; `field` is the
    /// text as written, shortened to 40 characters.
    #[error("'{field}' is not a finite number")]
    NotFinite {
        /// The field, shortened.
        field: String,
    },
    /// A field is not a number; `field` is the text, shortened.
    #[error("'{field}' is not a number")]
    NotANumber {
        /// The field, shortened.
        field: String,
    },
    /// `--column` names the time column.
    #[error("this is the time column; name a signal column")]
    TimeColumnChosen,
    /// `--column` names no column: the signal columns there are
    /// (shortened) and the closest of them, if one is close.
    #[error(
        "no such column; the signal columns are {}{}",
        quoted_list(.signal_columns),
        .suggestion.as_ref().map(|s| format!("; did you mean '{s}'?")).unwrap_or_default()
    )]
    NoSuchColumn {
        /// The header's columns after the time column, each shortened.
        signal_columns: Vec<String>,
        /// The did-you-mean.
        suggestion: Option<String>,
    },
    /// `--column` names a column the header has more than once.
    #[error("the header names this column more than once")]
    DuplicateColumn,
    /// The signal's mean or the centred signal overflows.
    #[error("the values are too large to process")]
    TooLarge,
    /// Fewer than three crests and troughs stand above the noise.
    #[error(
        "found {found} crest(s) and trough(s) standing above the noise; at least three are \
         needed (is this a free decay?)"
    )]
    TooFewPeaks {
        /// Number of crests and troughs found.
        found: usize,
    },
    /// The decrements, frequencies or spreads computed from the crests are
    /// not finite.
    #[error("the values are too large or too close together to process")]
    NotProcessable,
}

fn quoted_list(names: &[String]) -> String {
    names
        .iter()
        .map(|name| format!("'{name}'"))
        .collect::<Vec<_>>()
        .join(", ")
}
