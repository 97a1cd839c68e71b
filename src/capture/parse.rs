//! Parsing capture files (bytes → [`Capture`]): one record per line, read
//! at memory speed on the common path.

use super::{limits, Capture, Comments, LineNumbers, Samples, TimeColumn, Warning, FIELD_NAMES, MAX_GAP_FACTOR, MAX_INTERVAL_S, MIN_GAP_S};
use crate::error::{Error, Location, Result};

/// How to read a capture file. The default detects everything.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ParseOptions {
    /// How to read the last column; `None` (the default) detects it from the data.
    pub time_column: Option<TimeColumn>,
}

pub(super) const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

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
/// assert_eq!(*capture.time_s, vec![0.005, 0.037]);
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
    let delimiter = detect_delimiter(bytes);
    let lines = read_lines(name, bytes, delimiter, delimiter != b',')?;
    finish(name, lines, options)
}

/// The most warnings a capture keeps, in the order found (each some 150
/// bytes); the rest are counted ([`Capture::warnings_not_kept`]). A
/// magnetometer overflowing in every row of a long capture made one a
/// sample: a million rows' took 140 MB and a third of the CLI's time.
pub const MAX_WARNINGS_KEPT: usize = 1000;

/// The warnings of a capture being read: [`MAX_WARNINGS_KEPT`] kept, the rest counted.
#[derive(Default)]
struct Warned {
    kept: Vec<Warning>,
    not_kept: usize,
}

impl Warned {
    /// A warning for `line`, its `message` made only if it is kept.
    fn add(&mut self, line: impl FnOnce() -> u64, message: impl FnOnce() -> String) {
        if self.kept.len() < MAX_WARNINGS_KEPT {
            self.kept.push(Warning { line: line(), message: message() });
        } else {
            self.not_kept += 1;
        }
    }
}

/// The capture of the records of a whole file: overflows held, the time column read.
pub(super) fn finish(name: &str, lines: Lines, options: ParseOptions) -> Result<Capture> {
    let Lines { mut samples, lines, comments, header, overflows, .. } = lines;
    let mut warnings = Warned::default();
    for i in overflows {
        // A saturated axis is no reading: hold the last good field.
        let held = i.checked_sub(1).map(|previous| samples.at(previous).magnetometer);
        let what = if held.is_some() { "the previous sample's field is used instead" } else { "no earlier field to hold: left as read" };
        warnings.add(|| lines.at(i), || format!("the HMC5883L reported an overflow (−4096 counts): {what}"));
        if let Some(held) = held {
            let mut sample = samples.at(i);
            sample.magnetometer = held;
            samples.set(i, sample);
        }
    }

    if samples.is_empty() {
        return Err(Error::Capture {
            file: name.to_string(),
            message: format!("no samples found: expected lines of {} numbers ({})", FIELD_NAMES.len(), FIELD_NAMES.join(",")),
        });
    }

    let time_column = options.time_column.unwrap_or_else(|| TimeColumn::detect(samples.time_values()));
    let time_s = sample_times(name, &samples, &lines, time_column, &mut warnings)?;

    let Warned { kept: warnings, not_kept: warnings_not_kept } = warnings;
    Ok(Capture {
        name: name.to_string(),
        samples,
        time_s: time_s.into(),
        time_column,
        lines,
        header,
        comments,
        warnings,
        warnings_not_kept,
    })
}

/// The records of a file, in file order.
#[derive(Debug, Default)]
pub(super) struct Lines {
    samples: Samples,
    lines: LineNumbers,
    comments: Comments,
    header: Option<Vec<String>>,
    /// The positions (into `samples`) of the samples with a magnetometer overflow, in order.
    overflows: Vec<usize>,
}

impl Lines {
    /// None yet, with room for `capacity` samples.
    pub(super) fn with_capacity(capacity: usize) -> Lines {
        Lines { samples: Samples::with_capacity(capacity), ..Lines::default() }
    }

    /// The memory what was read so far holds (and the samples' times will),
    /// in bytes, as [`super::Capture::held_bytes`] counts it.
    pub(super) fn held_bytes(&self) -> usize {
        self.samples.held_bytes_with_times()
            + self.lines.held_bytes()
            + self.comments.held_bytes()
            + self.overflows.capacity() * std::mem::size_of::<usize>()
    }

    /// Whether a header may still come: before the first sample, and once.
    fn header_may_come(&self) -> bool {
        self.samples.is_empty() && self.header.is_none()
    }
}

/// The fewest bytes a sample's line takes: ten one-digit numbers, nine
/// separators and its line end.
const MIN_SAMPLE_LINE_BYTES: usize = 20;

/// Room for the samples of `bytes`, made once: one a line, but no more
/// than lines of [`MIN_SAMPLE_LINE_BYTES`] could hold (a file of 300 MB of
/// blank lines made room for 300 million samples, 6.6 GB, and ran a page's
/// memory out).
fn sample_room(bytes: &[u8]) -> usize {
    room_for_lines(memchr::memchr_iter(b'\n', bytes).count(), bytes.len())
}

/// [`sample_room`] of bytes holding `line_ends` LFs in `bytes` bytes.
fn room_for_lines(line_ends: usize, bytes: usize) -> usize {
    (line_ends + 1).min(bytes / MIN_SAMPLE_LINE_BYTES + 1)
}

/// Files larger than this are read in two halves at once where threads exist.
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_BYTES: usize = 1 << 22;

/// Reads every line of `bytes`: on two threads for a large file (natively),
/// the second half starting at a line end and counting lines on from the
/// first; the first error in file order wins.
fn read_lines(name: &str, bytes: &[u8], delimiter: u8, decimal_comma: bool) -> Result<Lines> {
    #[cfg(not(target_arch = "wasm32"))]
    if bytes.len() > PARALLEL_BYTES {
        if let Some(middle) = memchr::memchr(b'\n', &bytes[bytes.len() / 2..]).map(|at| bytes.len() / 2 + at + 1) {
            let (front, back) = bytes.split_at(middle);
            let front_lines = memchr::memchr_iter(b'\n', front).count();
            let back_lines = sample_room(back);
            let (front, back) = std::thread::scope(|scope| {
                let back = scope.spawn(|| {
                    let mut lines = Lines::with_capacity(back_lines);
                    read_chunk(name, back, front_lines as u64 + 1, false, delimiter, decimal_comma, &mut lines).map(|_| lines)
                });
                // Room for both halves, so joining them copies the second once.
                let mut lines = Lines::with_capacity(room_for_lines(front_lines, front.len()) + back_lines);
                let front = read_chunk(name, front, 1, true, delimiter, decimal_comma, &mut lines).map(|_| lines);
                // A panic in the reader is a bug; it surfaces as one here.
                (front, back.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
            });
            let mut front = front?;
            // A header may only come before the first sample: if the first
            // half had none, read the whole file in order instead.
            if !front.samples.is_empty() {
                let back = back?;
                let offset = front.samples.len();
                front.overflows.extend(back.overflows.iter().map(|&i| offset + i));
                front.samples.extend_from(&back.samples);
                front.lines.extend_from(&back.lines);
                front.comments.append(&back.comments);
                return Ok(front);
            }
        }
    }
    let mut lines = Lines::with_capacity(sample_room(bytes));
    read_chunk(name, bytes, 1, true, delimiter, decimal_comma, &mut lines)?;
    Ok(lines)
}

/// Reads the lines of `bytes`, the first of them line `first_line` of the
/// file. One record per line, no quoting (the lab format has none, and a
/// stray quote must not join lines). Lines end at LF; a CR before it, or
/// stray inside a field's padding, is trimmed with the field, so line
/// numbers count LFs only. Most lines take the fast path; any line it does
/// not accept is read field by field, which gives the same values or names
/// the field at fault. A header is looked for only when `header_allowed`,
/// and then only before `into`'s first sample. The records go to the end of
/// `into`; answers the number of the last line read (`first_line − 1` for
/// none): the lines of `bytes` that end in an LF, and one more if the last
/// does not.
pub(super) fn read_chunk(
    name: &str,
    bytes: &[u8],
    first_line: u64,
    header_allowed: bool,
    delimiter: u8,
    decimal_comma: bool,
    into: &mut Lines,
) -> Result<u64> {
    let mut start = 0;
    let mut line = first_line - 1;
    while start < bytes.len() {
        line += 1;
        // A blank line, at once (as the field-by-field reading below would skip it).
        if bytes[start] == b'\n' {
            start += 1;
            continue;
        }
        let record = integer_record(bytes, start, delimiter).or_else(|| fast_record(bytes, start, delimiter, decimal_comma));
        let (values, counts) = match record {
            Some(FastRecord { values, counts, next }) => {
                // Only padding makes a line this long; the check is the same
                // as below. (`next` is one past the end for a last line with no LF.)
                let end = next.min(bytes.len());
                check_line_length(name, line, end - start - usize::from(bytes[end - 1] == b'\n'))?;
                start = next;
                (values, counts)
            }
            None => {
                let end = memchr::memchr(b'\n', &bytes[start..]).map_or(bytes.len(), |at| start + at);
                check_line_length(name, line, end - start)?;
                let text = &bytes[start..end];
                start = end + 1;
                let fields: Vec<&[u8]> = text.split(|&b| b == delimiter).map(<[u8]>::trim_ascii).collect();
                if fields.iter().all(|field| field.is_empty()) {
                    continue;
                }
                if let Some(comment) = fields[0].strip_prefix(b"#") {
                    // The comment is the whole line after its `#`, separators and all.
                    let whole = text.trim_ascii_start().strip_prefix(b"#").unwrap_or(comment);
                    into.comments.push(String::from_utf8_lossy(whole).trim_end_matches('\r'));
                    continue;
                }
                if header_allowed && into.header_may_come() && fields.iter().all(|field| parse_number(field, decimal_comma).is_err()) {
                    into.header = Some(fields.iter().map(|field| String::from_utf8_lossy(field).into_owned()).collect());
                    continue;
                }
                (slow_record(name, line, &fields, decimal_comma)?, None)
            }
        };
        if values[3..6].contains(&limits::MAGNETOMETER_OVERFLOW) {
            into.overflows.push(into.samples.len());
        }
        let [ax, ay, az, mx, my, mz, gx, gy, gz, time_value] = values;
        match counts {
            Some(counts) => into.samples.push_counts(counts, time_value),
            None => into.samples.push_values([ax, ay, az, mx, my, mz, gx, gy, gz], time_value),
        }
        into.lines.push(line);
    }
    Ok(line)
}

/// The most bytes a line may take before its LF, in a capture or a truth
/// file: a capture's line of ten numbers takes under 300, a header or a
/// comment this long is no capture's. A longer line is refused before it is
/// split into fields: a 300 MB line of commas made 300 million fields (4.8
/// GB) and ran a page's memory out.
pub(crate) const MAX_LINE_BYTES: usize = 64 << 10;

/// Refuses line `line` of `name` when its `bytes` (before its LF) are more than [`MAX_LINE_BYTES`].
pub(crate) fn check_line_length(name: &str, line: u64, bytes: usize) -> Result<()> {
    if bytes <= MAX_LINE_BYTES {
        return Ok(());
    }
    Err(Error::Parse {
        location: Location { file: name.to_string(), line, column: None, field: None },
        // No length: a file read as it comes is refused before the line's end.
        message: format!(
            "the line is longer than the {} KB a line may take (ten numbers take under 300 bytes): are its line ends missing?",
            MAX_LINE_BYTES >> 10
        ),
    })
}

/// What the fast path read of one line.
struct FastRecord {
    /// The ten values, in file order.
    values: [f64; 10],
    /// The nine sensor counts, when each was written as a plain integer
    /// (no decimal point, not `-0`); every accepted count fits in 16 bits.
    counts: Option<[i16; 9]>,
    /// Where the next line starts.
    next: usize,
}

/// [`fast_record`] for the commonest line, as the board writes it: ten
/// plain integers (an optional sign, 1 to 15 digits, not `-0`), with no
/// spaces, ending in LF, CRLF or the end of the file, every count one its
/// chip can output. The same values, in about half the work: no decimals,
/// padding or sign of zero to look for. `None` for anything else, which
/// [`fast_record`] then reads.
fn integer_record(bytes: &[u8], start: usize, delimiter: u8) -> Option<FastRecord> {
    let line = &bytes[start..];
    let mut integers = [0i64; 10];
    let mut at = 0;
    for (column, integer) in integers.iter_mut().enumerate() {
        let sign = *line.get(at)?;
        let negative = sign == b'-';
        at += usize::from(negative || sign == b'+');
        let first = at;
        let mut magnitude = 0i64;
        while let Some(digit) = line.get(at).map(|c| c.wrapping_sub(b'0')).filter(|&d| d <= 9) {
            magnitude = magnitude * 10 + i64::from(digit);
            at += 1;
            // More than 15 digits could overflow, and are not exact in f64.
            if at - first > 15 {
                return None;
            }
        }
        if at == first || (negative && magnitude == 0) {
            return None;
        }
        *integer = if negative { -magnitude } else { magnitude };
        let next = line.get(at).copied();
        if column < 9 {
            if next != Some(delimiter) {
                return None;
            }
            at += 1;
        } else {
            at += usize::from(next == Some(b'\r'));
            // The end of the file counts as the line's end, one past it as
            // for an LF (where the next line would start).
            match line.get(at) {
                Some(b'\n') => at += 1,
                None if next.is_none() => at += 1,
                _ => return None,
            }
        }
    }
    // Exact in f64: under 10¹⁵.
    let values = integers.map(|integer| integer as f64);
    in_range(&values)?;
    // In range, every count fits in 16 bits.
    let counts = std::array::from_fn(|column| integers[column] as i16);
    Some(FastRecord { values, counts: Some(counts), next: start + at })
}

/// `Some` when the nine counts of `values` are each one its chip can output
/// (a magnetometer's overflow included).
fn in_range(values: &[f64; 10]) -> Option<()> {
    let within = |range: std::ops::Range<usize>, low: f64, high: f64| values[range].iter().all(|&v| (low..=high).contains(&v));
    let magnetometer_ok = values[3..6]
        .iter()
        .all(|&v| (limits::MAGNETOMETER_MIN..=limits::MAGNETOMETER_MAX).contains(&v) || v == limits::MAGNETOMETER_OVERFLOW);
    (within(0..3, -limits::ACCELEROMETER, limits::ACCELEROMETER)
        && magnetometer_ok
        && within(6..9, limits::GYROSCOPE_MIN, limits::GYROSCOPE_MAX))
    .then_some(())
}

/// The ten values of the line starting at `start`, and where the next line
/// starts, when the fast path accepts it: ten plain decimal numbers
/// (optional sign, at most 15 digits, at most one decimal point, a decimal
/// comma when the separator is not `,`), optionally padded with spaces,
/// ending in LF, CRLF or the end of the file, every one a count its chip can
/// output. `None` for anything else, which the field-by-field reading then
/// handles.
///
/// The value is exact: a mantissa under 2⁵³ divided by a power of ten up
/// to 10¹⁵, both exact in `f64`, is one correctly rounded division, which is
/// what the standard parser returns for the same text.
fn fast_record(bytes: &[u8], start: usize, delimiter: u8, decimal_comma: bool) -> Option<FastRecord> {
    const POWERS: [f64; 16] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15];
    let decimal = if decimal_comma { b',' } else { b'.' };
    let line = &bytes[start..];
    let mut values = [0.0f64; 10];
    let mut counts = [0i16; 9];
    let mut integers = true;
    let mut i = 0;
    // Past the end reads as a line end, so the last line needs no LF.
    let at = |i: usize| line.get(i).copied().unwrap_or(b'\n');
    // Digits from `i` on, into `mantissa`: how many there were.
    let digits_into = |i: &mut usize, mantissa: &mut u64| {
        let first = *i;
        while let Some(digit) = line.get(*i).map(|c| c.wrapping_sub(b'0')).filter(|&d| d <= 9) {
            // Wrapping: a field of over 15 digits is refused below anyway.
            *mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(digit));
            *i += 1;
        }
        *i - first
    };
    for (column, value) in values.iter_mut().enumerate() {
        while at(i) == b' ' {
            i += 1;
        }
        let sign = at(i);
        let negative = sign == b'-';
        i += usize::from(negative || sign == b'+');
        // At most 15 digits in all: more could overflow the mantissa and
        // would not be exact in f64; the field-by-field reading takes them.
        let mut mantissa = 0u64;
        let mut digits = digits_into(&mut i, &mut mantissa);
        let mut decimals = 0;
        if at(i) == b'.' || at(i) == decimal {
            i += 1;
            decimals = digits_into(&mut i, &mut mantissa);
            digits += decimals;
        }
        if digits == 0 || digits > 15 {
            return None;
        }
        // Through i64: exact either way (under 10¹⁵), and one instruction
        // rather than the several an unsigned conversion takes on x86-64.
        let mantissa_value = mantissa as i64 as f64;
        let magnitude = if decimals == 0 { mantissa_value } else { mantissa_value / POWERS[decimals] };
        *value = if negative { -magnitude } else { magnitude };
        if column < 9 {
            integers &= decimals == 0 && !(negative && mantissa == 0);
            // In range (checked below) means it fits; out of range is refused.
            counts[column] = if negative { (mantissa as i64).wrapping_neg() as i16 } else { mantissa as i16 };
        }
        while at(i) == b' ' {
            i += 1;
        }
        let next = at(i);
        if column < 9 {
            if next != delimiter {
                return None;
            }
            i += 1;
        } else {
            if next == b'\r' {
                i += 1;
            }
            if at(i) != b'\n' {
                return None;
            }
            i += 1;
        }
    }
    in_range(&values)?;
    Some(FastRecord { values, counts: integers.then_some(counts), next: start + i })
}

/// Reads a data line field by field, naming the field at fault.
fn slow_record(name: &str, line: u64, fields: &[&[u8]], decimal_comma: bool) -> Result<[f64; 10]> {
    if fields.len() != FIELD_NAMES.len() {
        return Err(Error::Parse {
            location: Location { file: name.to_string(), line, column: None, field: None },
            message: format!("expected {} fields ({}), found {}", FIELD_NAMES.len(), FIELD_NAMES.join(","), fields.len()),
        });
    }
    let mut values = [0.0f64; 10];
    for (column, field) in fields.iter().enumerate() {
        let at = |message| Error::Parse {
            location: Location { file: name.to_string(), line, column: Some(column + 1), field: Some(FIELD_NAMES[column]) },
            message,
        };
        values[column] = parse_number(field, decimal_comma).map_err(at)?;
        check_range(column, values[column], &String::from_utf8_lossy(field)).map_err(at)?;
    }
    Ok(values)
}

/// The bytes of a file's start that [`check_encoding`] looks at.
pub(super) const ENCODING_HEAD_BYTES: usize = 4096;

/// Refuses text that is not ASCII or UTF-8, saying what it is (from its
/// first [`ENCODING_HEAD_BYTES`]).
pub(super) fn check_encoding(name: &str, bytes: &[u8]) -> Result<()> {
    let refuse = |message: &str| Err(Error::Capture { file: name.to_string(), message: message.to_string() });
    if bytes.starts_with(b"\xFF\xFE") || bytes.starts_with(b"\xFE\xFF") {
        return refuse("the file is UTF-16 text (it starts with a UTF-16 byte order mark): save it as UTF-8 or ASCII and load it again");
    }
    let head = &bytes[..bytes.len().min(ENCODING_HEAD_BYTES)];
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
fn sample_times(name: &str, samples: &Samples, lines: &LineNumbers, kind: TimeColumn, warnings: &mut Warned) -> Result<Vec<f64>> {
    let value = |i: usize| samples.time_value(i);
    let location = |i: usize| Location { file: name.to_string(), line: lines.at(i), column: Some(10), field: Some("dt") };
    // Intervals in ms, the first sample's own (its dt, or 0 for a timestamp).
    if kind == TimeColumn::Interval {
        if let Some(i) = samples.time_values().position(|interval| interval < 0.0) {
            return Err(Error::Parse {
                location: location(i),
                message: format!("expected an interval of 0 ms or more since the previous sample, found {}", value(i)),
            });
        }
    }
    let interval = |i: usize| match kind {
        TimeColumn::Interval => value(i),
        TimeColumn::Timestamp if i == 0 => 0.0,
        TimeColumn::Timestamp => value(i) - value(i - 1),
    };
    // The positive steps, read as they come (not kept, when they take a
    // few values, as they do).
    let steps = (1..samples.len()).map(interval).filter(|d| *d > 0.0);
    if steps.clone().next().is_none() && samples.len() > 1 {
        return Err(Error::Capture {
            file: name.to_string(),
            message: format!("no usable time: the {} column never advances (every interval is 0 ms)", kind.name()),
        });
    }
    // The lower median: of two steps, the smaller, so one absurd value
    // cannot set the scale it is judged by.
    let median = crate::stats::lower_median_of(steps);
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
    let mut times = Vec::with_capacity(samples.len());
    let mut elapsed_ms = if kind == TimeColumn::Timestamp { value(0) } else { 0.0 };
    // A sample's line is looked up only for a warning: walking the lines
    // beside the samples cost more than the rest of this loop.
    for i in 0..samples.len().min(lines.len()) {
        let interval = interval(i);
        let read = if i > 0 && interval < 0.0 {
            warnings
                .add(|| lines.at(i), || format!("the timestamp steps back by {} ms: read as one median interval ({median} ms)", -interval));
            median
        } else if interval > limit_ms {
            warnings.add(
                || lines.at(i),
                || {
                    format!(
                        "an interval of {} ms, {} times the median ({median} ms): read as a break in the log, one median interval long",
                        quote(&short_number(interval)),
                        short_number((interval / median.max(f64::MIN_POSITIVE)).round())
                    )
                },
            );
            median
        } else {
            interval
        };
        elapsed_ms += read;
        times.push(elapsed_ms / 1000.0);
    }
    Ok(times)
}

/// `;` or tab when the first data line has one, else `,`.
fn detect_delimiter(bytes: &[u8]) -> u8 {
    delimiter_of(bytes.split(|&b| b == b'\n').find(|line| is_data_line(line)).unwrap_or(&[]))
}

/// Whether a line (without its LF) is neither a comment nor blank.
pub(super) fn is_data_line(line: &[u8]) -> bool {
    !line.starts_with(b"#") && line.iter().any(|b| !b.is_ascii_whitespace())
}

/// The separator a file's first data line says: `;` or tab when it has
/// one (a tab only without a comma), else `,`.
pub(super) fn delimiter_of(first_data_line: &[u8]) -> u8 {
    if first_data_line.contains(&b';') {
        b';'
    } else if first_data_line.contains(&b'\t') && !first_data_line.contains(&b',') {
        b'\t'
    } else {
        b','
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The line of `fields` joined by `delimiter`, with `ending` after it.
    fn line(fields: &[&str], delimiter: u8, ending: &str) -> Vec<u8> {
        let mut bytes = fields.join(&(delimiter as char).to_string()).into_bytes();
        bytes.extend_from_slice(ending.as_bytes());
        bytes
    }

    #[test]
    fn the_integer_path_reads_what_the_general_fast_path_reads_or_leaves_the_line_to_it() {
        // Fields a board writes, and ones only the general path (or the
        // field-by-field reading) takes: a sign of zero, decimals, padding,
        // too many digits, out of a chip's range, empty.
        let choices = [
            "0",
            "7",
            "-7",
            "+7",
            "255",
            "-255",
            "007",
            "-0",
            "+0",
            "1.5",
            "-2.25",
            " 3",
            "4 ",
            "",
            "-",
            "+",
            "512",
            "-4096",
            "2047",
            "-2048",
            "32767",
            "40000",
            "123456789012345",
            "1234567890123456",
            "4817",
            "-32768",
        ];
        let endings = ["\n", "\r\n", "", "\r", "\n\n", "x"];
        let mut state = 12345u64;
        let mut next = |n: usize| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as usize % n
        };
        let (mut integer_lines, mut general_only) = (0, 0);
        for round in 0..20_000 {
            let delimiter = [b',', b';', b'\t'][round % 3];
            // Mostly plain integers, as a capture is; the other choices now and then.
            let fields: Vec<&str> = (0..10).map(|_| if next(4) > 0 { choices[next(6)] } else { choices[next(choices.len())] }).collect();
            let bytes = line(&fields, delimiter, endings[next(endings.len())]);
            let general = fast_record(&bytes, 0, delimiter, false);
            match integer_record(&bytes, 0, delimiter) {
                Some(record) => {
                    integer_lines += 1;
                    let general = general.unwrap_or_else(|| panic!("{:?}", String::from_utf8_lossy(&bytes)));
                    assert_eq!(record.values.map(f64::to_bits), general.values.map(f64::to_bits));
                    assert_eq!((record.counts, record.next), (general.counts, general.next), "{:?}", String::from_utf8_lossy(&bytes));
                }
                None => general_only += usize::from(general.is_some()),
            }
        }
        assert!(integer_lines > 2000 && general_only > 500, "{integer_lines} integer lines, {general_only} for the general path only");
    }

    #[test]
    fn a_line_longer_than_a_line_may_take_is_refused_by_its_number_before_it_is_split() {
        let row = "-26,-18,278,308,-8,-139,-42,39,6,5\n";
        let at_limit = format!("#{}", "x".repeat(MAX_LINE_BYTES - 1));
        let read = parse("long.csv", format!("{row}{at_limit}\n{row}").as_bytes(), ParseOptions::default()).unwrap();
        assert_eq!(read.comments.iter().next().unwrap().len(), MAX_LINE_BYTES - 1);
        let refused = |text: String| parse("long.csv", text.as_bytes(), ParseOptions::default()).unwrap_err().to_string();
        let expected = "long.csv: line 2: the line is longer than the 64 KB a line may take (ten numbers take under 300 bytes): are its line ends missing?";
        // One byte more (a CR before its LF counts as one).
        assert_eq!(refused(format!("{row}{at_limit}x\n{row}")), expected);
        assert!(parse("long.csv", format!("{row}{at_limit}\r\n{row}").as_bytes(), ParseOptions::default()).is_err());
        // Commas (each a field), the last line with no LF, and a sample the fast path would read but for its padding.
        assert_eq!(refused(format!("{row}{}", ",".repeat(10 * MAX_LINE_BYTES))), expected);
        assert_eq!(refused(format!("{row}-26,{}-18,278,308,-8,-139,-42,39,6,5\n", " ".repeat(MAX_LINE_BYTES))), expected);
        // A file of one such line: line 1.
        assert_eq!(refused("1,".repeat(MAX_LINE_BYTES)), expected.replace("line 2", "line 1"));
    }

    #[test]
    fn room_for_samples_is_a_line_each_and_no_more_than_the_bytes_could_hold() {
        let row = "-26,-18,278,308,-8,-139,-42,39,6,5\n";
        assert_eq!(sample_room(row.repeat(1000).as_bytes()), 1001);
        assert_eq!(sample_room("0,0,0,0,0,0,0,0,0,0\n".repeat(1000).as_bytes()), 1001);
        assert_eq!(sample_room(&vec![b'\n'; 1_000_000]), 1_000_000 / MIN_SAMPLE_LINE_BYTES + 1);
        // The same capture either way.
        let blank = format!("{}{row}", "\n".repeat(100_000));
        let capture = parse("blank.csv", blank.as_bytes(), ParseOptions::default()).unwrap();
        assert_eq!((capture.len(), capture.lines.at(0)), (1, 100_001));
    }
}
