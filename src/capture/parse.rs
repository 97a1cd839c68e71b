//! Parsing capture files (bytes → [`Capture`]) with the csv crate.

use nalgebra::Vector3;

use super::{Capture, RawSample, TimeColumn, FIELD_NAMES};
use crate::error::{Error, Location, Result};

/// How to read a capture file. The default detects everything.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ParseOptions {
    /// How to read the last column; `None` (the default) detects it from the data.
    pub time_column: Option<TimeColumn>,
}

const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

/// Parses a capture file.
///
/// Accepted: the lab's ten columns `ax,ay,az,mx,my,mz,gx,gy,gz,dt`; an
/// optional header row (a first line with no number in it); `,`, `;` or tab
/// separators, with decimal commas when the separator is not `,`; CRLF line
/// ends; a UTF-8 byte order mark; `#` comment lines (kept in
/// [`Capture::comments`]) and blank lines anywhere.
///
/// Every error names the file, the line and, where one field is at fault, the
/// column and its name.
///
/// ```
/// use attitude_lab::capture::{parse, ParseOptions, TimeColumn};
/// let capture = parse("bench.csv", b"-26,-18,278,308,-8,-139,-42,39,6,5\n-25,-9,281,308,-8,-139,-41,39,7,32\n", ParseOptions::default()).unwrap();
/// assert_eq!(capture.len(), 2);
/// assert_eq!(capture.time_column, TimeColumn::Interval);
/// assert_eq!(capture.time_s, vec![0.005, 0.037]);
/// ```
pub fn parse(name: &str, bytes: &[u8], options: ParseOptions) -> Result<Capture> {
    let bytes = bytes.strip_prefix(UTF8_BOM).unwrap_or(bytes);
    let comments = comment_lines(bytes);
    let delimiter = detect_delimiter(bytes);
    let decimal_comma = delimiter != b',';

    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(false)
        .flexible(true)
        // The lab format has no quoting; a stray quote must not join lines.
        .quoting(false)
        .trim(csv::Trim::All)
        .from_reader(bytes);

    // csv's own line counter skips blank lines, and a record's position is
    // where the previous one ended, before its line end: skip line ends from
    // there and count lines up to the record's first byte.
    let line_starts: Vec<usize> =
        std::iter::once(0).chain(bytes.iter().enumerate().filter(|(_, &b)| b == b'\n').map(|(i, _)| i + 1)).collect();
    let line_at = |offset: u64| {
        let mut start = offset as usize;
        while start < bytes.len() && matches!(bytes[start], b'\r' | b'\n') {
            start += 1;
        }
        line_starts.partition_point(|&line_start| line_start <= start) as u64
    };

    let mut samples = Vec::new();
    let mut lines = Vec::new();
    let mut header = None;
    let mut record = csv::ByteRecord::new();
    loop {
        let more = reader.read_byte_record(&mut record).map_err(|error| csv_error(name, &error))?;
        if !more {
            break;
        }
        let line = record.position().map_or(0, |position| line_at(position.byte()));
        // Comments are skipped here rather than by csv's own option, which
        // would stop counting them in line numbers.
        if record.iter().all(|field| field.is_empty()) || record.get(0).is_some_and(|f| f.starts_with(b"#")) {
            continue;
        }
        if samples.is_empty() && header.is_none() && is_header(&record, decimal_comma) {
            header = Some(record.iter().map(|field| String::from_utf8_lossy(field).into_owned()).collect());
            continue;
        }
        if record.len() != FIELD_NAMES.len() {
            return Err(Error::Parse {
                location: Location { file: name.to_string(), line, column: None, field: None },
                message: format!("expected {} fields ({}), found {}", FIELD_NAMES.len(), FIELD_NAMES.join(","), record.len()),
            });
        }
        let mut values = [0.0f64; 10];
        for (column, field) in record.iter().enumerate() {
            values[column] = parse_number(field, decimal_comma).map_err(|message| Error::Parse {
                location: Location { file: name.to_string(), line, column: Some(column + 1), field: Some(FIELD_NAMES[column]) },
                message,
            })?;
        }
        samples.push(RawSample {
            accelerometer: Vector3::new(values[0], values[1], values[2]),
            magnetometer: Vector3::new(values[3], values[4], values[5]),
            gyroscope: Vector3::new(values[6], values[7], values[8]),
            time_value: values[9],
        });
        lines.push(line);
    }

    if samples.is_empty() {
        return Err(Error::Capture {
            file: name.to_string(),
            message: format!("no samples found: expected lines of {} numbers ({})", FIELD_NAMES.len(), FIELD_NAMES.join(",")),
        });
    }

    let time_values: Vec<f64> = samples.iter().map(|sample| sample.time_value).collect();
    let time_column = options.time_column.unwrap_or_else(|| TimeColumn::detect(&time_values));
    let time_s = sample_times(name, &time_values, &lines, time_column)?;

    Ok(Capture { name: name.to_string(), samples, time_s, time_column, lines, header, comments })
}

/// Sample times in s from the time column, checking that time never runs back.
fn sample_times(name: &str, values: &[f64], lines: &[u64], kind: TimeColumn) -> Result<Vec<f64>> {
    let location = |i: usize| Location { file: name.to_string(), line: lines[i], column: Some(10), field: Some("dt") };
    let mut times = Vec::with_capacity(values.len());
    match kind {
        TimeColumn::Interval => {
            let mut elapsed_ms = 0.0;
            for (i, &interval) in values.iter().enumerate() {
                if interval < 0.0 {
                    return Err(Error::Parse {
                        location: location(i),
                        message: format!("expected an interval of 0 ms or more since the previous sample, found {interval}"),
                    });
                }
                elapsed_ms += interval;
                times.push(elapsed_ms / 1000.0);
            }
        }
        TimeColumn::Timestamp => {
            for (i, &timestamp) in values.iter().enumerate() {
                if let Some(&previous) = times.last() {
                    if timestamp / 1000.0 < previous {
                        return Err(Error::Parse {
                            location: location(i),
                            message: format!(
                                "expected a timestamp not before the previous one ({} ms), found {timestamp} ms",
                                previous * 1000.0
                            ),
                        });
                    }
                }
                times.push(timestamp / 1000.0);
            }
        }
    }
    Ok(times)
}

fn comment_lines(bytes: &[u8]) -> Vec<String> {
    bytes
        .split(|&b| b == b'\n')
        .filter_map(|line| line.trim_ascii_start().strip_prefix(b"#"))
        .map(|comment| String::from_utf8_lossy(comment).trim_end_matches('\r').to_string())
        .collect()
}

/// `;` or tab when the first data line has one, else `,`.
fn detect_delimiter(bytes: &[u8]) -> u8 {
    let first_data_line =
        bytes.split(|&b| b == b'\n').find(|line| !line.starts_with(b"#") && line.iter().any(|b| !b.is_ascii_whitespace())).unwrap_or(&[]);
    if first_data_line.contains(&b';') {
        b';'
    } else if first_data_line.contains(&b'\t') && !first_data_line.contains(&b',') {
        b'\t'
    } else {
        b','
    }
}

/// A header row has no field that reads as a number.
fn is_header(record: &csv::ByteRecord, decimal_comma: bool) -> bool {
    record.iter().all(|field| parse_number(field, decimal_comma).is_err())
}

pub(crate) fn parse_number(field: &[u8], decimal_comma: bool) -> std::result::Result<f64, String> {
    let text = std::str::from_utf8(field).map_err(|_| "expected a number, found bytes that are not UTF-8 text".to_string())?;
    if text.is_empty() {
        return Err("expected a number, found an empty field".to_string());
    }
    let normalised;
    let text = if decimal_comma && text.contains(',') {
        normalised = text.replace(',', ".");
        normalised.as_str()
    } else {
        text
    };
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        _ => Err(format!("expected a number, found `{}`", String::from_utf8_lossy(field))),
    }
}

fn csv_error(name: &str, error: &csv::Error) -> Error {
    let line = error.position().map_or(0, |position| position.line());
    Error::Parse {
        location: Location { file: name.to_string(), line, column: None, field: None },
        message: format!("could not read the line: {error}"),
    }
}
