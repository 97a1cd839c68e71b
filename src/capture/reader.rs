//! Reading a capture file as its bytes come: a page reads a large file
//! from disk in chunks, and reads the lines of each chunk while the next
//! one is on its way, instead of all of them once the last has come.

use super::parse::{self, Lines};
use super::samples::HELD_BYTES_A_SAMPLE;
use super::{Capture, ParseOptions};
use crate::error::{Error, Result};

/// The bytes of a file's start that [`parse`](super::parse) looks at
/// before reading its lines (for zero bytes).
const HEAD_BYTES: usize = parse::ENCODING_HEAD_BYTES;

/// A start this long with no whole data line in it: the file is read
/// whole once it has come, as [`parse`](super::parse) reads it.
const MAX_HEAD_BYTES: usize = 1 << 20;

/// A capture file read chunk by chunk, in file order.
///
/// [`CaptureReader::finish`] answers what [`parse`](super::parse) answers
/// for the whole file: the same capture and warnings, or the same first
/// error; an error in a line comes as soon as its chunk is read. The start
/// of the file settles how it is read: once it holds the first 4096 bytes
/// and the first data line whole, every later line is read as it comes;
/// a file whose start never settles that (a short one, old Mac line ends,
/// a megabyte without a data line) is kept and read whole at the end.
///
/// ```
/// use attitude_lab::capture::{parse, CaptureReader, ParseOptions};
/// let text = b"# bench\n-26,-18,278,308,-8,-139,-42,39,6,5\n-25,-9,281,308,-8,-139,-41,39,7,32\n";
/// let mut reader = CaptureReader::new("bench.csv", ParseOptions::default(), text.len() as u64);
/// for chunk in text.chunks(7) {
///     reader.feed(chunk).unwrap();
/// }
/// assert_eq!(reader.finish().unwrap(), parse("bench.csv", text, ParseOptions::default()).unwrap());
/// ```
#[derive(Debug)]
pub struct CaptureReader {
    name: String,
    options: ParseOptions,
    /// The file's size in bytes as told (room for its samples is made
    /// once, from it and the start's lines); 0 when unknown.
    size: u64,
    /// The most memory its samples may hold, in bytes (see
    /// [`CaptureReader::with_memory_limit`]).
    memory_limit: Option<usize>,
    state: State,
}

/// `bytes` for a message: in bytes below a MiB, else in MB (MiB, as the
/// page's other memory figures), to a tenth below ten.
fn size_text(bytes: u64) -> String {
    match bytes {
        bytes @ 0..0x10_0000 => format!("{bytes} bytes"),
        bytes @ 0x10_0000..0xA0_0000 => format!("{:.1} MB", bytes as f64 / f64::from(1 << 20)),
        bytes => format!("{} MB", bytes.div_ceil(1 << 20)),
    }
}

/// The error for a file too big for the memory it may take: `what` says
/// how big, `limit` is that memory in bytes; a capture's names the command
/// that reads it instead.
pub(crate) fn too_big(name: &str, what: &str, limit: usize, capture: bool) -> Error {
    let instead = if capture {
        format!("read it with the command line, which has no such limit: `attitude-lab analyze {}`", crate::workspace::shell_word(name))
    } else {
        format!(
            "the command line scores a truth file of any size: `attitude-lab evaluate CAPTURE --truth {}`",
            crate::workspace::shell_word(name)
        )
    };
    Error::Capture {
        file: name.to_string(),
        message: format!(
            "{what}, more than the {} this page can hold for its captures (its memory ends at 4 GiB); nothing of it was added: {instead}",
            size_text(limit as u64),
        ),
    }
}

#[derive(Debug)]
enum State {
    /// The bytes so far, until they settle how the file is read.
    Start(Start),
    /// Every byte so far, to be read whole at the end.
    Whole(Vec<u8>),
    /// Read line by line.
    Lines(Box<LinesSoFar>),
    /// Read up to this error, which every later call answers.
    Failed(Error),
}

/// The start of a file, until it settles how the file is read.
#[derive(Debug, Default)]
struct Start {
    bytes: Vec<u8>,
    /// Whether its first bytes passed the encoding check.
    encoding_checked: bool,
    /// Where the first line not looked at yet begins (after a byte order
    /// mark): none before it is a data line.
    looked: usize,
    /// How far an LF was looked for from there, in vain.
    searched: usize,
}

#[derive(Debug)]
struct LinesSoFar {
    delimiter: u8,
    decimal_comma: bool,
    lines: Lines,
    /// The number of the last line read.
    line: u64,
    /// The start of a line whose end has not come yet.
    partial: Vec<u8>,
}

impl CaptureReader {
    /// A reader for the file `name` of `size` bytes (0 when unknown: then
    /// the samples' room grows as they come).
    pub fn new(name: &str, options: ParseOptions, size: u64) -> CaptureReader {
        CaptureReader { name: name.to_string(), options, size, memory_limit: None, state: State::Start(Start::default()) }
    }

    /// The same reader, refusing a file whose samples would hold more than
    /// `bytes` of memory: at once when its size and its start's lines say
    /// so (a page then reads no more of it), else at the chunk where they
    /// pass it. A page's memory ends at 4 GiB, and running out is no error
    /// it can recover from: it would lose every capture it holds.
    pub fn with_memory_limit(mut self, bytes: usize) -> CaptureReader {
        self.memory_limit = Some(bytes);
        self
    }

    /// Reads the next `chunk` of the file. An error is the first the file
    /// has, as [`parse`](super::parse) would name it; once one came, the
    /// reader reads nothing more.
    pub fn feed(&mut self, chunk: &[u8]) -> Result<()> {
        let read = match &mut self.state {
            State::Failed(error) => return Err(error.clone()),
            State::Whole(bytes) => {
                bytes.extend_from_slice(chunk);
                check_bytes(&self.name, bytes.len(), self.memory_limit, true)
            }
            State::Lines(so_far) => so_far.read(&self.name, chunk).and_then(|()| so_far.check(&self.name, self.memory_limit)),
            State::Start(start) => {
                start.bytes.extend_from_slice(chunk);
                match start.settle(&self.name) {
                    Settled::NotYet => check_bytes(&self.name, start.bytes.len(), self.memory_limit, true),
                    Settled::Whole => {
                        let read = check_bytes(&self.name, start.bytes.len(), self.memory_limit, true);
                        let mut bytes = std::mem::take(&mut start.bytes);
                        reserve_told_size(&mut bytes, self.size, self.memory_limit);
                        self.state = State::Whole(bytes);
                        read
                    }
                    Settled::Failed(error) => Err(error),
                    Settled::Lines { delimiter } => {
                        let start = std::mem::take(&mut start.bytes);
                        let body = start.strip_prefix(parse::UTF8_BOM).unwrap_or(&start);
                        let expected = expected_samples(body, self.size);
                        let room = match self.memory_limit {
                            Some(limit) if expected.saturating_mul(HELD_BYTES_A_SAMPLE) > limit => {
                                let what = format!(
                                    "its {} hold about {expected} samples, which would take about {}",
                                    size_text(self.size),
                                    size_text(expected as u64 * HELD_BYTES_A_SAMPLE as u64)
                                );
                                let error = too_big(&self.name, &what, limit, true);
                                self.state = State::Failed(error.clone());
                                return Err(error);
                            }
                            Some(limit) => expected.min(limit / HELD_BYTES_A_SAMPLE),
                            None => expected,
                        };
                        let mut so_far = Box::new(LinesSoFar {
                            delimiter,
                            decimal_comma: delimiter != b',',
                            lines: Lines::with_capacity(room),
                            line: 0,
                            partial: Vec::new(),
                        });
                        let read = so_far.read(&self.name, body).and_then(|()| so_far.check(&self.name, self.memory_limit));
                        self.state = State::Lines(so_far);
                        read
                    }
                }
            }
        };
        read.inspect_err(|error| self.state = State::Failed(error.clone()))
    }

    /// The capture, once every chunk is read: what
    /// [`parse`](super::parse) answers for the whole file.
    pub fn finish(self) -> Result<Capture> {
        match self.state {
            State::Failed(error) => Err(error),
            State::Start(Start { bytes, .. }) | State::Whole(bytes) => super::parse(&self.name, &bytes, self.options),
            State::Lines(mut so_far) => {
                // The last line, when no LF ends it.
                let last = std::mem::take(&mut so_far.partial);
                if !last.is_empty() {
                    so_far.read_lines(&self.name, &last)?;
                }
                parse::finish(&self.name, so_far.lines, self.options)
            }
        }
    }
}

/// What the start of a file settles.
enum Settled {
    /// Nothing yet: more bytes are needed.
    NotYet,
    /// It is to be read whole at the end.
    Whole,
    /// Its lines can be read as they come, with this separator.
    Lines { delimiter: u8 },
    /// It is refused, as [`parse`](super::parse) refuses it.
    Failed(Error),
}

impl Start {
    /// What these first bytes of a file settle: its lines can be read as
    /// they come once [`parse`](super::parse)'s checks of the whole file
    /// have their answer in them — the encoding (the first 4096 bytes after
    /// a byte order mark), the line ends (an LF anywhere means no old Mac
    /// ones) and the separator (from the first data line, whole). Each byte
    /// is looked at once however small the chunks.
    fn settle(&mut self, name: &str) -> Settled {
        let body = self.bytes.strip_prefix(parse::UTF8_BOM).unwrap_or(&self.bytes);
        if body.len() < HEAD_BYTES {
            return Settled::NotYet;
        }
        if !self.encoding_checked {
            if let Err(error) = parse::check_encoding(name, body) {
                return Settled::Failed(error);
            }
            self.encoding_checked = true;
        }
        loop {
            let from = self.searched.max(self.looked);
            let Some(end) = memchr::memchr(b'\n', &body[from..]).map(|at| from + at) else { break };
            // The first data line: the one `parse` reads the separator from.
            let line = &body[self.looked..end];
            if parse::is_data_line(line) {
                return Settled::Lines { delimiter: parse::delimiter_of(line) };
            }
            self.looked = end + 1;
        }
        self.searched = body.len();
        // The first data line too long for a line: refused now, as the
        // whole file would be at that line, not once it has all come. (With
        // a CR in it, CRs may turn out to be its line ends: see `parse`.)
        let unfinished = &body[self.looked..];
        if unfinished.len() > parse::MAX_LINE_BYTES && !unfinished.contains(&b'\r') {
            let line = memchr::memchr_iter(b'\n', &body[..self.looked]).count() as u64 + 1;
            if let Err(error) = parse::check_line_length(name, line, unfinished.len()) {
                return Settled::Failed(error);
            }
        }
        if body.len() > MAX_HEAD_BYTES {
            Settled::Whole
        } else {
            Settled::NotYet
        }
    }
}

/// How many samples a file of `size` bytes starting with `body` will
/// likely hold: its lines at the start's bytes a line, and a thirty-second
/// more (room only; the samples grow past it if they must).
fn expected_samples(body: &[u8], size: u64) -> usize {
    let lines = memchr::memchr_iter(b'\n', body).count().max(1);
    let expected = size as f64 * lines as f64 / body.len().max(1) as f64;
    (expected * (1.0 + 1.0 / 32.0)) as usize + 16
}

/// Makes room in `bytes`, the start of a file kept whole, for the whole
/// file at once, as its `size` was told (within `limit`): grown by
/// doubling, it held twice its size a while (a 900 MB truth took 2 GB).
pub(crate) fn reserve_told_size(bytes: &mut Vec<u8>, size: u64, limit: Option<usize>) {
    let told = usize::try_from(size).unwrap_or(usize::MAX).min(limit.unwrap_or(usize::MAX));
    let _ = bytes.try_reserve_exact(told.saturating_sub(bytes.len()));
}

/// Refuses a file kept whole (to be read at its end) past `limit` bytes.
pub(crate) fn check_bytes(name: &str, bytes: usize, limit: Option<usize>, capture: bool) -> Result<()> {
    match limit {
        Some(limit) if bytes > limit => {
            let what = format!("kept whole to be read at its end, its first {} take as much memory", size_text(bytes as u64));
            Err(too_big(name, &what, limit, capture))
        }
        _ => Ok(()),
    }
}

impl LinesSoFar {
    /// Refuses the samples read so far once they hold more than `limit` bytes.
    fn check(&self, name: &str, limit: Option<usize>) -> Result<()> {
        match limit {
            Some(limit) if self.lines.held_bytes() > limit => {
                let what = format!("line {}: what it holds up to this line takes {}", self.line, size_text(self.lines.held_bytes() as u64));
                Err(too_big(name, &what, limit, true))
            }
            _ => Ok(()),
        }
    }

    /// Reads the lines `chunk` ends, keeping the start of one it does not.
    fn read(&mut self, name: &str, chunk: &[u8]) -> Result<()> {
        let mut rest = chunk;
        if !self.partial.is_empty() {
            let Some(end) = memchr::memchr(b'\n', chunk) else {
                self.partial.extend_from_slice(chunk);
                // Refused as it grows, not once its end has come.
                return parse::check_line_length(name, self.line + 1, self.partial.len());
            };
            let mut line = std::mem::take(&mut self.partial);
            line.extend_from_slice(&chunk[..=end]);
            self.read_lines(name, &line)?;
            // Its room serves the next line begun.
            line.clear();
            self.partial = line;
            rest = &chunk[end + 1..];
        }
        let ended = memchr::memrchr(b'\n', rest).map_or(0, |end| end + 1);
        self.read_lines(name, &rest[..ended])?;
        self.partial.extend_from_slice(&rest[ended..]);
        parse::check_line_length(name, self.line + 1, self.partial.len())
    }

    /// Reads `bytes`, whole lines but for the file's last.
    fn read_lines(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        if !bytes.is_empty() {
            self.line = parse::read_chunk(name, bytes, self.line + 1, true, self.delimiter, self.decimal_comma, &mut self.lines)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capture::parse;

    /// `text` read by a reader in chunks of the sizes `sizes` gives in turn.
    fn read_in_chunks(text: &[u8], mut sizes: impl FnMut() -> usize) -> Result<Capture> {
        let mut reader = CaptureReader::new("chunks.csv", ParseOptions::default(), text.len() as u64);
        let mut at = 0;
        while at < text.len() {
            let end = (at + sizes().max(1)).min(text.len());
            if let Err(error) = reader.feed(&text[at..end]) {
                // Every later call answers the same error.
                assert_eq!(reader.feed(b"1,2,3\n").unwrap_err(), error);
                assert_eq!(reader.finish().unwrap_err(), error);
                return Err(error);
            }
            at = end;
        }
        reader.finish()
    }

    /// A long capture with the lab's quirks in it: a byte order mark,
    /// comments, blank lines, a header, CRLF ends, decimals, padding, an
    /// overflow, and whatever `change` makes of line `k`.
    fn capture_text(rows: usize, delimiter: char, change: impl Fn(usize, String) -> String) -> Vec<u8> {
        let mut text = String::from("\u{feff}# a capture\n\n");
        text += &["ax", "ay", "az", "mx", "my", "mz", "gx", "gy", "gz", "dt"].join(&delimiter.to_string());
        text += "\r\n";
        for k in 0..rows {
            let fields: Vec<String> = (0..10)
                .map(|c| match (c, k % 97) {
                    (3, 50) => "-4096".to_string(),
                    (9, _) => {
                        if k % 13 == 0 {
                            "10".to_string()
                        } else {
                            "5".to_string()
                        }
                    }
                    (_, 7) if delimiter == ';' => format!("{},5", (k * 7 + c) % 200),
                    (_, 8) => format!(" {} ", (k * 3 + c) % 300),
                    _ => format!("{}", ((k * 31 + c * 17) % 401) as i64 - 200),
                })
                .collect();
            text += &change(k, fields.join(&delimiter.to_string()));
            text += if k % 5 == 0 { "\r\n" } else { "\n" };
            if k % 1000 == 999 {
                text += "# a note\n\n";
            }
        }
        text.into_bytes()
    }

    fn sizes(seed: u64, largest: usize) -> impl FnMut() -> usize {
        let mut state = seed;
        move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as usize % largest + 1
        }
    }

    #[test]
    fn chunks_of_any_size_read_what_the_whole_file_reads() {
        let plain = capture_text(5000, ',', |_, line| line);
        let semicolons = capture_text(3000, ';', |_, line| line);
        let no_final_end = capture_text(2000, '\t', |_, line| line).strip_suffix(b"\n").unwrap().to_vec();
        // Comments longer than the bytes the start is checked over, before the header.
        let notes: String = (0..200).map(|k| format!("# note {k}: {}\n", "-".repeat(40))).collect();
        let long_start = [notes.as_bytes(), plain.strip_prefix("\u{feff}".as_bytes()).unwrap()].concat();
        for text in [&plain, &semicolons, &no_final_end, &long_start] {
            let whole = parse("chunks.csv", text, ParseOptions::default()).unwrap();
            assert!(whole.len() > 1000 && whole.header.is_some() && !whole.comments.is_empty() && !whole.warnings.is_empty());
            for (seed, largest) in [(1, 1), (2, 3), (3, 50), (4, 4096), (5, 70_000), (6, usize::MAX >> 1)] {
                assert_eq!(read_in_chunks(text, sizes(seed, largest)).unwrap(), whole, "chunks up to {largest} bytes");
            }
        }
    }

    #[test]
    fn an_error_comes_with_its_chunk_and_names_what_the_whole_file_names() {
        // A bad field late in the file, a header after the first sample, a
        // field too many, and a time that steps back in an interval column.
        type Change = Box<dyn Fn(usize, String) -> String>;
        let cases: [(&str, Change); 4] = [
            ("a bad field", Box::new(|k, line| if k == 3500 { line.replacen('5', "x", 1) } else { line })),
            ("a late header", Box::new(|k, line| if k == 2000 { "ax,ay,az,mx,my,mz,gx,gy,gz,dt".to_string() } else { line })),
            ("a field too many", Box::new(|k, line| if k == 4100 { line + ",7" } else { line })),
            (
                "a negative interval",
                Box::new(|k, line| if k == 3999 { line.rsplit_once(',').unwrap().0.to_string() + ",-5" } else { line }),
            ),
        ];
        for (what, change) in cases {
            let text = capture_text(5000, ',', change);
            let whole = parse("chunks.csv", &text, ParseOptions::default()).unwrap_err();
            for (seed, largest) in [(7, 2), (8, 999), (9, 65_536)] {
                assert_eq!(read_in_chunks(&text, sizes(seed, largest)).unwrap_err(), whole, "{what}, chunks up to {largest} bytes");
            }
        }
    }

    #[test]
    fn a_start_that_does_not_settle_how_to_read_is_read_whole() {
        let rows: String = (0..400).map(|k| format!("{k},1,2,3,4,5,6,7,8,5\r")).collect();
        let long_comment = format!("# {}\n1,2,3,4,5,6,7,8,9,5\n2,2,3,4,5,6,7,8,9,5\n", "x".repeat(MAX_HEAD_BYTES + 10));
        let binary = [b"1,2,3\n".as_slice(), &[0u8; 5000]].concat();
        let short = b"1,2,3,4,5,6,7,8,9,5\n".to_vec();
        for text in [rows.into_bytes(), long_comment.into_bytes(), binary, short, Vec::new()] {
            let whole = parse("chunks.csv", &text, ParseOptions::default());
            for largest in [1, 1000, 1 << 21] {
                assert_eq!(read_in_chunks(&text, sizes(10, largest)), whole);
            }
        }
    }

    #[test]
    fn room_is_made_for_about_the_samples_a_file_holds() {
        let text = capture_text(20_000, ',', |_, line| line);
        let body = &text[..8192];
        let expected = expected_samples(body, text.len() as u64);
        assert!((20_000..21_500).contains(&expected), "{expected}");
    }

    #[test]
    fn a_file_whose_samples_would_pass_the_memory_limit_is_refused_early_and_one_within_it_read_as_whole() {
        let text = capture_text(20_000, ',', |_, line| line);
        let whole = parse("big.csv", &text, ParseOptions::default()).unwrap();
        let held = whole.held_bytes();
        assert!((20_000 * HELD_BYTES_A_SAMPLE..=21_000 * HELD_BYTES_A_SAMPLE).contains(&held), "{held}");
        let read = |size: usize, limit: usize| {
            let mut reader = CaptureReader::new("big.csv", ParseOptions::default(), size as u64).with_memory_limit(limit);
            let mut fed = 0;
            for chunk in text.chunks(4096) {
                fed += chunk.len();
                if let Err(error) = reader.feed(chunk) {
                    return Err((error.to_string(), fed));
                }
            }
            reader.finish().map_err(|error| (error.to_string(), fed))
        };
        // Room enough: the same capture as without a limit.
        assert_eq!(read(text.len(), held + (1 << 16)).unwrap(), whole);
        // Its size known: refused once its start tells how many samples it holds.
        let (error, fed) = read(text.len(), held / 2).unwrap_err();
        assert_eq!(fed, 8192, "{error}");
        let size = size_text(text.len() as u64);
        assert!(error.starts_with(&format!("big.csv: its {size} hold about 2")), "{error}");
        let limit = format!("more than the {} bytes this page can hold", held / 2);
        assert!(error.contains(&limit) && error.ends_with("`attitude-lab analyze big.csv`"), "{error}");
        // Its size not told: refused at the chunk whose samples pass the limit.
        let (error, fed) = read(0, held / 2).unwrap_err();
        assert!(fed > text.len() / 3 && fed < text.len() * 2 / 3, "{fed} of {}: {error}", text.len());
        let line: u64 = error.strip_prefix("big.csv: line ").and_then(|rest| rest.split(':').next()).unwrap().parse().unwrap();
        let lines_fed = text[..fed].iter().filter(|&&b| b == b'\n').count() as u64;
        assert_eq!(line, lines_fed, "{error}");
        assert!(error.contains(": what it holds up to this line takes "), "{error}");
    }

    #[test]
    fn a_line_that_passes_what_a_line_may_take_is_refused_before_its_end_comes() {
        use crate::capture::parse::MAX_LINE_BYTES;
        let mut text = b"-26,-18,278,308,-8,-139,-42,39,6,5\n-25,-9,281,308,-8,-139,-41,39,7,32\n".repeat(100);
        // Line 201 never ends: 4 MB of commas.
        text.extend(std::iter::repeat_n(b',', 4 << 20));
        // Refused once the line passed the limit, with `parse`'s own error, not at the file's end.
        let refused_early = |text: &[u8], line: usize| {
            let whole = parse("chunks.csv", text, ParseOptions::default()).unwrap_err();
            assert!(whole.to_string().contains(&format!("line {line}: the line is longer than the 64 KB")), "{whole}");
            let mut fed = 0;
            let error = read_in_chunks(text, || {
                fed += 4096;
                4096
            })
            .unwrap_err();
            assert_eq!(error, whole);
            assert!(fed < (1 << 20), "{fed} bytes fed");
        };
        refused_early(&text, 201);
        // The same for a first data line that never ends, after comments or first.
        for (start, line) in [(&b"# a comment\n\n"[..], 3), (b"# a comment\r\n", 2), (b"", 1)] {
            let mut text = start.to_vec();
            text.extend(b"1,".repeat(2 << 20));
            refused_early(&text, line);
        }
        // One with CRs in it (which may be its line ends) is read whole, as `parse` reads it.
        let mut old_mac = b"-26,-18,278,308,-8,-139,-42,39,6,5\r".repeat(40_000);
        old_mac.extend(b"1,".repeat(MAX_LINE_BYTES));
        let whole = parse("chunks.csv", &old_mac, ParseOptions::default()).unwrap_err();
        assert!(whole.to_string().contains("line 40001: the line is longer"), "{whole}");
        assert_eq!(read_in_chunks(&old_mac, || 4096).unwrap_err(), whole);
    }

    #[test]
    fn comments_count_against_the_memory_limit() {
        let limit = 8 << 20;
        let feed = |text: &[u8]| {
            // Of a size not told: no estimate from its start, only what it holds as it comes.
            let mut reader = CaptureReader::new("notes.csv", ParseOptions::default(), 0).with_memory_limit(limit);
            let mut fed = 0;
            for chunk in text.chunks(1 << 16) {
                fed += chunk.len();
                if let Err(error) = reader.feed(chunk) {
                    return Err((error.to_string(), fed));
                }
            }
            reader.finish().map(|capture| (capture, fed)).map_err(|error| (error.to_string(), fed))
        };
        // Samples, then three million comments: 24 MB of them.
        let mut notes = b"-26,-18,278,308,-8,-139,-42,39,6,5\n".repeat(20_000);
        notes.extend(b"# a note\n".repeat(3_000_000));
        let (error, fed) = feed(&notes).unwrap_err();
        assert!(error.contains("what it holds up to this line takes") && error.contains("more than the 8.0 MB"), "{error}");
        assert!(fed < notes.len(), "{fed}");
        // Fewer of them fit, and the capture counts them as the reader did;
        // a million empty ones are a megabyte.
        let mut few = b"-26,-18,278,308,-8,-139,-42,39,6,5\n".to_vec();
        few.extend(b"# a note\n".repeat(10_000));
        few.extend(b"#\n".repeat(1_000_000));
        let (capture, _) = feed(&few).unwrap();
        assert_eq!(capture.comments.len(), 1_010_000);
        let held = capture.held_bytes();
        assert!((10_000 * 8 + 1_000_000..3 << 20).contains(&held), "{held}");
    }
}
