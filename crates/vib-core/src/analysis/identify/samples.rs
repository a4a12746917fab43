//! Reading a free-decay CSV: the time column in its declared unit, the
//! signal column chosen by name (with a did-you-mean), every value checked.

use super::{IdentifyError, IdentifyProblem};

/// The two columns that matter, parsed and checked; time in seconds.
pub(super) struct Samples {
    pub(super) column: String,
    pub(super) time_unit: String,
    pub(super) time: Vec<f64>,
    pub(super) signal: Vec<f64>,
}

pub(super) fn read_samples(csv_text: &str, column: Option<&str>) -> Result<Samples, IdentifyError> {
    let text = csv_text.strip_prefix('\u{feff}').unwrap_or(csv_text);
    if text.trim().is_empty() {
        return Err(IdentifyError::new(None, None, IdentifyProblem::Empty));
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(csv_error)?
        .iter()
        .map(str::to_owned)
        .collect();
    let header_line = 1;
    if header.len() < 2 {
        let semicolons = header.first().is_some_and(|h| h.contains(';'));
        return Err(IdentifyError::new(
            Some(header_line),
            None,
            IdentifyProblem::TooFewColumns {
                columns: header.len(),
                semicolons,
            },
        ));
    }
    let signal_index = select_column(&header, column)?;
    let (time_name, signal_name) = match (header.first(), header.get(signal_index)) {
        (Some(t), Some(x)) => (t.clone(), x.clone()),
        _ => {
            return Err(IdentifyError::new(
                Some(header_line),
                None,
                IdentifyProblem::BadHeader,
            ));
        }
    };

    let (time_unit, time_scale) = time_unit_of(&time_name)
        .map_err(|kind| IdentifyError::new(Some(header_line), Some(&time_name), kind))?;
    let mut time = Vec::new();
    let mut signal = Vec::new();
    let mut previous_time: Option<(f64, usize)> = None;
    for record in reader.records() {
        let record = record.map_err(csv_error)?;
        let line = record_line(&record);
        if record.len() != header.len() {
            return Err(IdentifyError::new(
                line,
                None,
                IdentifyProblem::FieldCount {
                    fields: record.len(),
                    header: header.len(),
                },
            ));
        }
        let t = parse_value(record.get(0), line, &time_name)?;
        let x = parse_value(record.get(signal_index), line, &signal_name)?;
        if let Some((t_prev, line_prev)) = previous_time
            && t <= t_prev
        {
            return Err(IdentifyError::new(
                line,
                Some(&time_name),
                IdentifyProblem::TimeNotIncreasing {
                    time: t,
                    previous: t_prev,
                    previous_line: line_prev,
                },
            ));
        }
        previous_time = Some((t, line.unwrap_or(0)));
        time.push(t * time_scale);
        signal.push(x);
    }
    if time.is_empty() {
        return Err(IdentifyError::new(None, None, IdentifyProblem::NoDataRows));
    }
    Ok(Samples {
        column: signal_name,
        time_unit,
        time,
        signal,
    })
}

/// Time units a header may name, with their factor to seconds.
const TIME_UNITS: [(&str, f64); 8] = [
    ("s", 1.0),
    ("sec", 1.0),
    ("ms", 1e-3),
    ("us", 1e-6),
    ("µs", 1e-6),
    ("μs", 1e-6),
    ("ns", 1e-9),
    ("min", 60.0),
];

/// The unit a time column's header names, and its factor to seconds:
/// `time [ms]`, `t (ms)`, `t/ms`, `t_ms`, `t in ms`; seconds when it names
/// none. A bracketed unit that is no time unit is an error; a suffix that is
/// none is part of the name (`t_sample`).
pub(super) fn time_unit_of(header: &str) -> Result<(String, f64), IdentifyProblem> {
    let header = header.trim();
    let known = |unit: &str| {
        TIME_UNITS
            .iter()
            .find(|(name, _)| *name == unit)
            .map(|(name, scale)| ((*name).to_string(), *scale))
    };
    let bracketed = [('[', ']'), ('(', ')')].iter().find_map(|(open, close)| {
        let inner = header.strip_suffix(*close)?;
        let at = inner.rfind(*open)?;
        Some(inner[at + open.len_utf8()..].trim())
    });
    if let Some(unit) = bracketed {
        return known(unit).ok_or_else(|| IdentifyProblem::NotATimeUnit {
            unit: unit.to_owned(),
        });
    }
    let suffix = header
        .rfind(['_', '/', ' '])
        .map(|at| header[at + 1..].trim());
    Ok(suffix
        .and_then(known)
        .unwrap_or_else(|| ("s".to_string(), 1.0)))
}

fn csv_error(error: csv::Error) -> IdentifyError {
    let line = error
        .position()
        .and_then(|p| usize::try_from(p.line()).ok());
    IdentifyError::new(
        line,
        None,
        IdentifyProblem::MalformedCsv {
            detail: error.to_string(),
        },
    )
}

fn record_line(record: &csv::StringRecord) -> Option<usize> {
    record
        .position()
        .and_then(|p| usize::try_from(p.line()).ok())
}

fn parse_value(
    field: Option<&str>,
    line: Option<usize>,
    column: &str,
) -> Result<f64, IdentifyError> {
    let field = field.unwrap_or("");
    if field.is_empty() {
        return Err(IdentifyError::new(
            line,
            Some(column),
            IdentifyProblem::MissingValue,
        ));
    }
    match field.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(IdentifyError::new(
            line,
            Some(column),
            IdentifyProblem::NotFinite {
                field: shorten(field),
            },
        )),
        Err(_) => Err(IdentifyError::new(
            line,
            Some(column),
            IdentifyProblem::NotANumber {
                field: shorten(field),
            },
        )),
    }
}

/// Keeps error messages readable when a field is enormous.
fn shorten(text: &str) -> String {
    const MAX_CHARS: usize = 40;
    if text.chars().count() <= MAX_CHARS {
        text.to_owned()
    } else {
        let head: String = text.chars().take(MAX_CHARS).collect();
        format!("{head}…")
    }
}

/// Index of the signal column: the named one, or the second.
fn select_column(header: &[String], column: Option<&str>) -> Result<usize, IdentifyError> {
    let Some(name) = column else {
        return Ok(1);
    };
    let matches: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.as_str() == name)
        .map(|(i, _)| i)
        .collect();
    match matches.as_slice() {
        [0] => Err(IdentifyError::new(
            Some(1),
            Some(name),
            IdentifyProblem::TimeColumnChosen,
        )),
        [index] => Ok(*index),
        [] => {
            let signal_columns = header.iter().skip(1).map(|h| shorten(h)).collect();
            let columns = header.get(1..).unwrap_or(&[]).iter().map(String::as_str);
            let suggestion = crate::diagnostics::suggest(name, columns);
            Err(IdentifyError::new(
                None,
                Some(&shorten(name)),
                IdentifyProblem::NoSuchColumn {
                    signal_columns,
                    suggestion,
                },
            ))
        }
        _ => Err(IdentifyError::new(
            Some(1),
            Some(name),
            IdentifyProblem::DuplicateColumn,
        )),
    }
}
