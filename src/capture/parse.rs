//! Parsing capture files (bytes → [`Capture`]) with the csv crate.

use nalgebra::Vector3;

use super::{limits, Capture, RawSample, TimeColumn, Warning, FIELD_NAMES, MAX_GAP_FACTOR, MAX_INTERVAL_S, MIN_GAP_S};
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
    check_encoding(name, bytes)?;
    // Old Mac line ends (CR only): read each CR as a line end, so line numbers count.
    let converted;
    let bytes = if !bytes.contains(&b'\n') && bytes.contains(&b'\r') {
        converted = bytes.iter().map(|&b| if b == b'\r' { b'\n' } else { b }).collect::<Vec<u8>>();
        converted.as_slice()
    } else {
        bytes
    };
    let comments = comment_lines(bytes);
    let delimiter = detect_delimiter(bytes);
    let decimal_comma = delimiter != b',';

    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(false)
        .flexible(true)
        // The lab format has no quoting; a stray quote must not join lines.
        .quoting(false)
        // Lines end at LF only (CRLF's CR is trimmed with the field): a stray
        // CR inside a line must not split it, or line numbers would repeat.
        .terminator(csv::Terminator::Any(b'\n'))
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
    let mut warnings = Vec::new();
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
            let at = |message| Error::Parse {
                location: Location { file: name.to_string(), line, column: Some(column + 1), field: Some(FIELD_NAMES[column]) },
                message,
            };
            values[column] = parse_number(field, decimal_comma).map_err(at)?;
            check_range(column, values[column], &String::from_utf8_lossy(field)).map_err(at)?;
        }
        let mut magnetometer = Vector3::new(values[3], values[4], values[5]);
        if magnetometer.iter().any(|&v| v == limits::MAGNETOMETER_OVERFLOW) {
            // A saturated axis is no reading: hold the last good field.
            let held = samples.last().map(|s: &RawSample| s.magnetometer);
            let what =
                if held.is_some() { "the previous sample's field is used instead" } else { "no earlier field to hold: left as read" };
            warnings.push(Warning { line, message: format!("the HMC5883L reported an overflow (−4096 counts): {what}") });
            magnetometer = held.unwrap_or(magnetometer);
        }
        samples.push(RawSample {
            accelerometer: Vector3::new(values[0], values[1], values[2]),
            magnetometer,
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
    let time_s = sample_times(name, &time_values, &lines, time_column, &mut warnings)?;

    Ok(Capture { name: name.to_string(), samples, time_s, time_column, lines, header, comments, warnings })
}

/// Refuses text that is not ASCII or UTF-8, saying what it is.
fn check_encoding(name: &str, bytes: &[u8]) -> Result<()> {
    let refuse = |message: &str| Err(Error::Capture { file: name.to_string(), message: message.to_string() });
    if bytes.starts_with(b"\xFF\xFE") || bytes.starts_with(b"\xFE\xFF") {
        return refuse("the file is UTF-16 text (it starts with a UTF-16 byte order mark): save it as UTF-8 or ASCII and load it again");
    }
    let head = &bytes[..bytes.len().min(4096)];
    let zeros = head.iter().filter(|&&b| b == 0).count();
    if zeros > 0 {
        // UTF-16 text without a mark has a zero byte beside each ASCII character.
        let (even, odd) = head
            .iter()
            .enumerate()
            .filter(|(_, &b)| b == 0)
            .fold((0, 0), |(e, o), (i, _)| if i % 2 == 0 { (e + 1, o) } else { (e, o + 1) });
        if zeros * 3 >= head.len() && (even * 10 < odd || odd * 10 < even) {
            return refuse(
                "the file looks like UTF-16 text (a zero byte beside every character): save it as UTF-8 or ASCII and load it again",
            );
        }
        return refuse("the file holds binary data (zero bytes), not a text capture");
    }
    Ok(())
}

/// Checks a count against what its chip can output.
pub(crate) fn check_range(column: usize, value: f64, written: &str) -> std::result::Result<(), String> {
    let (low, high, chip, what) = match column {
        0..=2 => (-limits::ACCELEROMETER, limits::ACCELEROMETER, "ADXL345", "±4096 counts at full resolution"),
        3..=5 if value == limits::MAGNETOMETER_OVERFLOW => return Ok(()),
        3..=5 => (limits::MAGNETOMETER_MIN, limits::MAGNETOMETER_MAX, "HMC5883L", "−2048 to 2047 counts, −4096 for an overflow"),
        6..=8 => (limits::GYROSCOPE_MIN, limits::GYROSCOPE_MAX, "ITG-3200", "−32768 to 32767 counts"),
        _ => return Ok(()),
    };
    if value < low || value > high {
        return Err(format!("{} is not a reading the {chip} can output ({what})", quote(written)));
    }
    Ok(())
}

/// Sample times in s from the time column.
///
/// Intervals must not be negative. A step back in a timestamp column, and
/// an interval longer than [`MAX_GAP_FACTOR`] median intervals (and
/// [`MIN_GAP_S`]), or than [`MAX_INTERVAL_S`] in any case, are breaks in the log, not time that passed with the board
/// unobserved: each is read as one median interval and reported by line, so
/// that one bad value cannot stretch the capture or empty the windows
/// around it. A capture whose time never advances is refused.
fn sample_times(name: &str, values: &[f64], lines: &[u64], kind: TimeColumn, warnings: &mut Vec<Warning>) -> Result<Vec<f64>> {
    let location = |i: usize| Location { file: name.to_string(), line: lines[i], column: Some(10), field: Some("dt") };
    // Intervals in ms, the first sample's own (its dt, or 0 for a timestamp).
    let mut intervals = Vec::with_capacity(values.len());
    match kind {
        TimeColumn::Interval => {
            for (i, &interval) in values.iter().enumerate() {
                if interval < 0.0 {
                    return Err(Error::Parse {
                        location: location(i),
                        message: format!("expected an interval of 0 ms or more since the previous sample, found {interval}"),
                    });
                }
                intervals.push(interval);
            }
        }
        TimeColumn::Timestamp => {
            intervals.push(0.0);
            intervals.extend(values.windows(2).map(|w| w[1] - w[0]));
        }
    }
    let steps: Vec<f64> = intervals.iter().skip(1).copied().filter(|d| *d > 0.0).collect();
    if steps.is_empty() && values.len() > 1 {
        return Err(Error::Capture {
            file: name.to_string(),
            message: format!("no usable time: the {} column never advances (every interval is 0 ms)", kind.name()),
        });
    }
    // The lower median: of two steps, the smaller, so one absurd value
    // cannot set the scale it is judged by.
    let sorted = crate::stats::sorted(&steps);
    let median = sorted.get(sorted.len().saturating_sub(1) / 2).copied().unwrap_or(0.0);
    let limit_ms = (MAX_GAP_FACTOR * median).clamp(MIN_GAP_S * 1000.0, MAX_INTERVAL_S * 1000.0);
    if median > limit_ms {
        return Err(Error::Capture {
            file: name.to_string(),
            message: format!(
                "no usable time: the median interval is {} ms, more than an hour between samples",
                quote(&short_number(median))
            ),
        });
    }
    let mut times = Vec::with_capacity(values.len());
    let mut elapsed_ms = if kind == TimeColumn::Timestamp { values[0] } else { 0.0 };
    for (i, &interval) in intervals.iter().enumerate() {
        let read = if i > 0 && interval < 0.0 {
            warnings.push(Warning {
                line: lines[i],
                message: format!("the timestamp steps back by {} ms: read as one median interval ({median} ms)", -interval),
            });
            median
        } else if interval > limit_ms {
            warnings.push(Warning {
                line: lines[i],
                message: format!(
                    "an interval of {} ms, {} times the median ({median} ms): read as a break in the log, one median interval long",
                    quote(&short_number(interval)),
                    short_number((interval / median.max(f64::MIN_POSITIVE)).round())
                ),
            });
            median
        } else {
            interval
        };
        elapsed_ms += read;
        times.push(elapsed_ms / 1000.0);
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
        _ => Err(format!("expected a number, found {}", quote(&String::from_utf8_lossy(field)))),
    }
}

/// A number for a message: in full up to ten million, in `1e23` form beyond.
fn short_number(value: f64) -> String {
    if value.abs() >= 1e7 {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

/// A value quoted for a message: at most about 40 characters of it.
pub(crate) fn quote(text: &str) -> String {
    let count = text.chars().count();
    if count <= 40 {
        format!("`{text}`")
    } else {
        format!("`{}…` ({count} characters)", text.chars().take(40).collect::<String>())
    }
}

fn csv_error(name: &str, error: &csv::Error) -> Error {
    let line = error.position().map_or(0, |position| position.line());
    Error::Parse {
        location: Location { file: name.to_string(), line, column: None, field: None },
        message: format!("could not read the line: {error}"),
    }
}
