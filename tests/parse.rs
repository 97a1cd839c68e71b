//! Capture parsing: every accepted variant and every error case.
#![cfg(not(target_arch = "wasm32"))]

use approx::assert_relative_eq;
use attitude_lab::capture::{parse, to_lab_format, ParseOptions, TimeColumn};
use attitude_lab::error::{Error, Location};

const LAB: &str = "-26,-18,278,308,-8,-139,-42,39,6,5\n-25,-9,281,308,-8,-139,-41,39,7,5\n-19,-6,275,308,-8,-139,-41,41,8,32\n";

fn detect(text: &[u8]) -> attitude_lab::Result<attitude_lab::capture::Capture> {
    parse("test.csv", text, ParseOptions::default())
}

fn location_of(error: Error) -> (Location, String) {
    match error {
        Error::Parse { location, message } => (location, message),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn lab_format_reads_counts_and_running_time() {
    let capture = detect(LAB.as_bytes()).unwrap();
    assert_eq!(capture.len(), 3);
    assert_eq!(capture.samples.at(0).accelerometer.as_slice(), &[-26.0, -18.0, 278.0]);
    assert_eq!(capture.samples.at(2).magnetometer.as_slice(), &[308.0, -8.0, -139.0]);
    assert_eq!(capture.samples.at(1).gyroscope.as_slice(), &[-41.0, 39.0, 7.0]);
    // Integer counts, as the chips give them, are kept in 16 bits.
    assert!(capture.samples.is_compact());
    assert_eq!(capture.time_column, TimeColumn::Interval);
    assert_eq!(*capture.time_s, vec![0.005, 0.010, 0.042]);
    assert_eq!(capture.lines.iter().collect::<Vec<u64>>(), [1, 2, 3]);
    assert!(capture.header.is_none());
}

#[test]
fn spreadsheet_variants_read_the_same_values() {
    let variants: Vec<Vec<u8>> = vec![
        // CRLF line ends
        LAB.replace('\n', "\r\n").into_bytes(),
        // UTF-8 byte order mark
        [b"\xEF\xBB\xBF".as_slice(), LAB.as_bytes()].concat(),
        // header row
        format!("ax,ay,az,mx,my,mz,gx,gy,gz,dt\n{LAB}").into_bytes(),
        // semicolons
        LAB.replace(',', ";").into_bytes(),
        // comments and blank lines anywhere
        format!("# attitude-lab stream v1 rate=30Hz\n\n{}\n# note\n{}", &LAB[..35], &LAB[35..]).into_bytes(),
        // spaces around fields
        LAB.replace(',', " , ").into_bytes(),
    ];
    let expected = detect(LAB.as_bytes()).unwrap();
    for (i, bytes) in variants.iter().enumerate() {
        let capture = detect(bytes).unwrap_or_else(|e| panic!("variant {i}: {e}"));
        assert_eq!(capture.samples, expected.samples, "variant {i}");
        assert_eq!(capture.time_s, expected.time_s, "variant {i}");
    }
}

#[test]
fn header_and_comments_are_kept() {
    let text = "# attitude-lab stream v1 rate=30Hz\nax;ay;az;mx;my;mz;gx;gy;gz;dt\r\n1;2;3;4;5;6;7;8;9;33\r\n";
    let capture = detect(text.as_bytes()).unwrap();
    assert_eq!(capture.comments.iter().collect::<Vec<_>>(), [" attitude-lab stream v1 rate=30Hz"]);
    assert_eq!(capture.header.as_ref().unwrap()[9], "dt");
    assert_eq!(capture.lines.iter().collect::<Vec<u64>>(), [3]);
}

#[test]
fn decimal_commas_with_semicolons() {
    let capture = detect(b"0,5;-1,25;1;300;0;-100;-41,5;39;7;33,5\n").unwrap();
    assert_eq!(capture.samples.at(0).accelerometer.as_slice(), &[0.5, -1.25, 1.0]);
    assert_eq!(capture.samples.at(0).gyroscope.x, -41.5);
    assert_relative_eq!(capture.time_s[0], 0.0335);
}

#[test]
fn counts_written_otherwise_than_as_integers_are_kept_as_read() {
    // A decimal anywhere (or a "-0") keeps every value of the capture as
    // read, on the fast path and the field-by-field one (the padded line).
    for (text, compact) in [
        ("1,2,3,4,5,6,7,8,9,10\n-1,-2,-3,-4,-5,-6,-7,-8,-9,10\n", true),
        ("1,2,3,4,5,6,7,8,9,10\n1,2,3.0,4,5,6,7,8,9,10\n", true),
        ("1,2,3,4,5,6,7,8,9,10\n1,2,3.25,4,5,6,7,8,9,10\n", false),
        ("1,2,3,4,5,6,7,8,9,10\n1,2,-0,4,5,6,7,8,9,10\n", false),
        ("1,2,3,4,5,6,7,8,9,10\n1,2,\t3.5,4,5,6,7,8,9,10\n", false),
    ] {
        let capture = detect(text.as_bytes()).unwrap();
        assert_eq!(capture.samples.is_compact(), compact, "{text:?}");
        let written: Vec<&str> = text.lines().nth(1).unwrap().split(',').map(str::trim).collect();
        let expected: Vec<f64> = written.iter().map(|field| field.parse().unwrap()).collect();
        let read = capture.samples.at(1);
        let values: Vec<f64> = read.accelerometer.iter().chain(read.magnetometer.iter()).chain(read.gyroscope.iter()).copied().collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&values), bits(&expected[..9]), "{text:?}");
        assert_eq!(capture.samples.at(0).accelerometer.x, 1.0);
    }
}

#[test]
fn timestamps_are_detected_and_can_be_forced() {
    let text =
        "0,0,256,300,0,-100,0,0,0,1000\n0,0,256,300,0,-100,0,0,0,1033\n0,0,256,300,0,-100,0,0,0,1066\n0,0,256,300,0,-100,0,0,0,1100\n";
    let capture = detect(text.as_bytes()).unwrap();
    assert_eq!(capture.time_column, TimeColumn::Timestamp);
    assert_eq!(*capture.time_s, vec![1.0, 1.033, 1.066, 1.1]);
    assert_relative_eq!(capture.duration_s(), 0.1, epsilon = 1e-12);

    let forced = parse("test.csv", text.as_bytes(), ParseOptions { time_column: Some(TimeColumn::Interval) }).unwrap();
    assert_eq!(forced.time_column, TimeColumn::Interval);
    assert_relative_eq!(forced.time_s[3], 4.199, epsilon = 1e-12);

    let lab_forced = parse("test.csv", LAB.as_bytes(), ParseOptions { time_column: Some(TimeColumn::Timestamp) }).unwrap();
    assert_eq!(*lab_forced.time_s, vec![0.005, 0.005, 0.032]);
}

#[test]
fn timing_diagnostics_find_gaps() {
    let mut text = String::new();
    for dt in [5, 33, 33, 34, 32, 200, 33] {
        text.push_str(&format!("0,0,256,300,0,-100,0,0,0,{dt}\n"));
    }
    let timing = detect(text.as_bytes()).unwrap().timing();
    assert_eq!(timing.samples, 7);
    assert_eq!(timing.interval_min_ms, 32.0);
    assert_eq!(timing.interval_median_ms, 33.0);
    assert_eq!(timing.interval_max_ms, 200.0);
    assert_eq!((timing.gaps.len(), timing.gap_count), (1, 1));
    assert_eq!(timing.gaps[0].line, 6);
    assert_relative_eq!(timing.mean_rate_hz, 6.0 / 0.365, epsilon = 1e-9);
    // A bursty log, every fourth interval a gap: the first thousand kept, all counted.
    let bursty: String = (0..8001).map(|i| format!("0,0,256,300,0,-100,0,0,0,{}\n", if i % 4 == 0 { 40 } else { 10 })).collect();
    let timing = detect(bursty.as_bytes()).unwrap().timing();
    assert_eq!((timing.gaps.len(), timing.gap_count), (attitude_lab::capture::MAX_GAPS_KEPT, 2000));
    assert_eq!(timing.gaps[999].line, 4001);
}

#[test]
fn writing_the_lab_format_reads_back_the_same() {
    let capture = detect(LAB.as_bytes()).unwrap();
    assert_eq!(to_lab_format(&capture), LAB);
}

#[test]
fn a_non_number_names_line_column_and_field() {
    let text = format!("{LAB}-20,-5,27x,308,-8,-139,-41,41,8,32\n");
    let (location, message) = location_of(detect(text.as_bytes()).unwrap_err());
    assert_eq!(location, Location { file: "test.csv".into(), line: 4, column: Some(3), field: Some("az") });
    assert!(message.contains("expected a number") && message.contains("27x"), "{message}");
    let shown = detect(text.as_bytes()).unwrap_err().to_string();
    assert!(shown.starts_with("test.csv: line 4, column 3 (az): expected a number"), "{shown}");
}

#[test]
fn an_empty_field_is_an_error() {
    let (location, message) = location_of(detect(b"1,2,3,4,5,6,7,8,,33\n").unwrap_err());
    assert_eq!((location.line, location.column, location.field), (1, Some(9), Some("gz")));
    assert!(message.contains("empty"), "{message}");
}

#[test]
fn a_wrong_field_count_names_the_line() {
    let text = format!("{LAB}1,2,3,4,5,6,7,8,9\n");
    let (location, message) = location_of(detect(text.as_bytes()).unwrap_err());
    assert_eq!((location.line, location.column), (4, None));
    assert!(message.contains("expected 10 fields") && message.contains("found 9"), "{message}");
    let (location, _) = location_of(detect(b"1,2,3,4,5,6,7,8,9,10,11\n").unwrap_err());
    assert_eq!(location.line, 1);
}

#[test]
fn non_finite_values_are_refused() {
    for bad in ["inf", "NaN", "-inf"] {
        let text = format!("1,2,3,4,5,6,7,8,9,{bad}\n");
        let (location, _) = location_of(detect(text.as_bytes()).unwrap_err());
        assert_eq!(location.field, Some("dt"), "{bad}");
    }
}

#[test]
fn negative_intervals_are_refused() {
    let text = "1,2,3,4,5,6,7,8,9,33\n1,2,3,4,5,6,7,8,9,-3\n";
    let (location, message) = location_of(detect(text.as_bytes()).unwrap_err());
    assert_eq!((location.line, location.field), (2, Some("dt")));
    assert!(message.contains("-3"), "{message}");
}

#[test]
fn a_timestamp_stepping_back_is_reported_by_line_and_time_keeps_going() {
    let text = "0,0,0,1,0,0,0,0,0,100\n0,0,0,1,0,0,0,0,0,133\n0,0,0,1,0,0,0,0,0,120\n0,0,0,1,0,0,0,0,0,199\n";
    let capture = parse("t.csv", text.as_bytes(), ParseOptions { time_column: Some(TimeColumn::Timestamp) }).unwrap();
    assert_eq!(capture.warnings.len(), 1);
    assert_eq!(capture.warnings[0].line, 3);
    assert!(capture.warnings[0].message.contains("steps back by 13 ms"), "{:?}", capture.warnings);
    assert!(capture.time_s.windows(2).all(|w| w[1] >= w[0]), "{:?}", capture.time_s);
}

/// `n` lab lines at rest with `dt` from `interval(i)` (1-based line i).
fn lines_with(n: usize, interval: impl Fn(usize) -> String) -> String {
    (1..=n).map(|i| format!("-26,-18,278,308,-8,-139,-42,39,6,{}\n", interval(i))).collect()
}

#[test]
fn timestamps_are_detected_despite_a_step_back_or_repeats() {
    // One step back in 400.
    let stepped = lines_with(400, |i| if i == 200 { "6000".into() } else { (33 * i).to_string() });
    let capture = detect(stepped.as_bytes()).unwrap();
    assert_eq!(capture.time_column, TimeColumn::Timestamp);
    assert_eq!(capture.warnings.len(), 1, "{:?}", capture.warnings);
    assert_eq!(capture.warnings[0].line, 200);
    // The glitch costs at most its own size (0.6 s), never the capture's scale.
    assert!((capture.duration_s() - 399.0 * 0.033).abs() < 0.7, "{}", capture.duration_s());
    // A 30 Hz loop read by a 40 Hz millisecond clock: a quarter of the steps repeat.
    let repeated = lines_with(400, |i| (33 * (i - i / 4)).to_string());
    assert_eq!(detect(repeated.as_bytes()).unwrap().time_column, TimeColumn::Timestamp);
}

#[test]
fn a_capture_whose_time_never_advances_is_refused() {
    let error = detect(lines_with(50, |_| "0".into()).as_bytes()).unwrap_err().to_string();
    assert!(error.contains("test.csv") && error.contains("no usable time"), "{error}");
}

#[test]
fn an_absurd_interval_is_a_break_reported_by_line_not_a_stretch_of_time() {
    for absurd in ["1e23", "600000"] {
        let text = lines_with(1000, |i| if i == 501 { absurd.into() } else { "33".into() });
        let capture = detect(text.as_bytes()).unwrap();
        assert_eq!(capture.warnings.len(), 1, "{absurd}");
        assert_eq!(capture.warnings[0].line, 501);
        assert!(capture.warnings[0].message.contains("break"), "{}", capture.warnings[0].message);
        assert_relative_eq!(capture.duration_s(), 999.0 * 0.033, epsilon = 1e-6);
        // Every later interval is still 33 ms.
        assert!(capture.time_s.windows(2).all(|w| ((w[1] - w[0]) - 0.033).abs() < 1e-9));
    }
}

#[test]
fn counts_no_chip_can_output_are_refused_where_they_are() {
    for (column, value, chip) in [(2, "2147483648", "ADXL345"), (2, "1e308", "ADXL345"), (4, "2048", "HMC5883L"), (7, "40000", "ITG-3200")]
    {
        let mut text = lines_with(600, |_| "33".into());
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut fields: Vec<String> = lines[500].split(',').map(str::to_string).collect();
        fields[column - 1] = value.to_string();
        lines[500] = fields.join(",");
        text = lines.join("\n");
        let (location, message) = location_of(detect(text.as_bytes()).unwrap_err());
        assert_eq!((location.line, location.column), (501, Some(column)), "{value}");
        assert!(message.contains(chip), "{message}");
    }
}

#[test]
fn a_magnetometer_overflow_is_a_flagged_sample_not_data() {
    let text = "-26,-18,278,308,-8,-139,-42,39,6,33\n-26,-18,278,-4096,-8,-139,-42,39,6,33\n";
    let capture = detect(text.as_bytes()).unwrap();
    assert_eq!(capture.samples.at(1).magnetometer, capture.samples.at(0).magnetometer);
    assert_eq!(capture.warnings.len(), 1);
    assert_eq!(capture.warnings[0].line, 2);
    assert!(capture.warnings[0].message.contains("overflow"));
}

#[test]
fn a_capture_keeps_its_first_thousand_warnings_and_counts_the_rest() {
    // A magnetometer overflowing in every row, and a timestamp that steps back once, last.
    let mut text: String = (1..=3000).map(|i| format!("-26,-18,278,-4096,-8,-139,-42,39,6,{}\n", 1000 + 33 * i)).collect();
    text.push_str("-26,-18,278,308,-8,-139,-42,39,6,1000\n");
    let capture = parse("magnet.csv", text.as_bytes(), ParseOptions { time_column: Some(TimeColumn::Timestamp) }).unwrap();
    assert_eq!(capture.len(), 3001);
    assert_eq!(capture.warnings.len(), attitude_lab::capture::MAX_WARNINGS_KEPT);
    assert_eq!(capture.warnings_not_kept, 3000 + 1 - 1000);
    // The first ones found, each naming its line.
    assert_eq!(capture.warnings.iter().map(|w| w.line).collect::<Vec<_>>(), (1..=1000).collect::<Vec<u64>>());
    let shown = capture.warning_lines(5);
    assert_eq!(shown.len(), 6);
    assert_eq!(shown[5], "magnet.csv: 2996 more warnings like these");
}

#[test]
fn old_mac_line_ends_count_lines() {
    let mut text = lines_with(25, |_| "33".into()).replace('\n', "\r");
    text = text.replacen("-26,-18,278,308,-8,-139,-42,39,6,33\r", "", 0);
    let mut lines: Vec<&str> = text.split('\r').collect();
    lines[20] = "1,2,3,4,5,6,7,8,nine,33";
    let text = lines.join("\r");
    let (location, _) = location_of(detect(text.as_bytes()).unwrap_err());
    assert_eq!(location.line, 21);
}

#[test]
fn utf16_and_binary_files_are_named_for_what_they_are() {
    let utf16: Vec<u8> = LAB.encode_utf16().flat_map(|u| u.to_le_bytes()).collect();
    for bytes in [[b"\xFF\xFE".as_slice(), &utf16].concat(), utf16.clone()] {
        let message = detect(&bytes).unwrap_err().to_string();
        assert!(message.contains("UTF-16") && !message.contains('\0'), "{message}");
    }
    let binary: Vec<u8> = (0..=255u8).cycle().take(3000).collect();
    let message = detect(&binary).unwrap_err().to_string();
    assert!(message.contains("binary") && !message.contains('\0'), "{message}");
}

#[test]
fn a_huge_field_is_quoted_short() {
    // As long as a line may be (64 KB).
    let text = format!("1,2,3,4,5,6,7,8,{},33\n", "9".repeat(60_000));
    let message = detect(text.as_bytes()).unwrap_err().to_string();
    assert!(message.len() < 300, "{} bytes", message.len());
    assert!(message.contains("60000 characters"), "{message}");
}

#[test]
fn a_header_only_or_empty_file_has_no_samples() {
    for text in ["", "\n\n", "# only a comment\n", "ax,ay,az,mx,my,mz,gx,gy,gz,dt\n"] {
        match detect(text.as_bytes()) {
            Err(Error::Capture { file, message }) => {
                assert_eq!(file, "test.csv");
                assert!(message.contains("no samples"), "{message}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
}

#[test]
fn a_second_header_is_an_error_not_skipped() {
    let text = format!("{LAB}ax,ay,az,mx,my,mz,gx,gy,gz,dt\n");
    let (location, _) = location_of(detect(text.as_bytes()).unwrap_err());
    assert_eq!((location.line, location.column), (4, Some(1)));
}

#[test]
fn bytes_that_are_not_text_are_an_error() {
    let (location, message) = location_of(detect(b"1,2,3,4,5,6,7,8,9,\xff\xfe\n").unwrap_err());
    assert_eq!(location.field, Some("dt"));
    assert!(message.contains("UTF-8"), "{message}");
}

#[test]
fn real_captures_parse_as_intervals() {
    for file in ["data_parada.txt", "data_cel.txt", "data_palmas.txt", "data_mov.txt"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ufabc-lab4").join(file);
        let Ok(bytes) = std::fs::read(&path) else {
            eprintln!("SKIPPED: {} is absent", path.display());
            return;
        };
        let capture = parse(file, &bytes, ParseOptions::default()).unwrap();
        assert_eq!(capture.len(), 1000, "{file}");
        assert_eq!(capture.time_column, TimeColumn::Interval, "{file}");
        let timing = capture.timing();
        assert!((28.0..31.0).contains(&timing.mean_rate_hz), "{file}: {}", timing.mean_rate_hz);
    }
}

#[test]
fn line_numbers_count_comments_blank_lines_and_crlf() {
    let text = "# stream v1\r\n\r\n1,2,3,4,5,6,7,8,9,33\r\n# again\r\n\r\n1,2,3,4,5,6,7,oops,9,33\r\n";
    let (location, _) = location_of(detect(text.as_bytes()).unwrap_err());
    assert_eq!((location.line, location.field), (6, Some("gy")));
}

#[test]
fn a_stray_quote_does_not_join_lines() {
    let text = "1,2,3,4,5,6,7,8,9,33\n1,\"2,3,4,5,6,7,8,9,33\n1,2,3,4,5,6,7,8,9,33\n";
    let (location, message) = location_of(detect(text.as_bytes()).unwrap_err());
    assert_eq!((location.line, location.field), (2, Some("ay")), "{message}");
}

#[test]
fn a_stray_carriage_return_inside_a_line_does_not_split_it() {
    // Found by fuzzing: a lone CR in a file of LF lines made two records of
    // one line, both named after it.
    let text = "-1;2;3;4;5;6;7;8;9;33\n1;2;3,5;4;5;6;7;8;9;33\n0,1;2;3;4;5;6;7;8;9;33\r1;2;3,5;4;5;6;7;8;9;33\n";
    let (location, message) = location_of(detect(text.as_bytes()).unwrap_err());
    assert_eq!(location.line, 3);
    assert!(message.contains("expected 10 fields"), "{message}");
    // CRLF files still read.
    assert_eq!(detect(LAB.replace('\n', "\r\n").as_bytes()).unwrap().len(), 3);
}

#[test]
fn an_absurd_interval_in_a_tiny_capture_is_a_break_too() {
    // Found by fuzzing: with two steps the median was their mean, so a
    // 10^60 ms interval set its own scale and reached the estimators.
    let text = format!(
        "-26,-36,278,308,-8,-139,-42,39,6,5\n-25,18,556,308,-8,-139,-42,39,7,532\n-196,2,-22,308,-8,-139,-441,1,8,3{}\n",
        "5".repeat(60)
    );
    let capture = detect(text.as_bytes()).unwrap();
    assert_eq!(capture.warnings.len(), 1);
    assert_eq!(capture.warnings[0].line, 3);
    assert!(capture.duration_s() < 1.1, "{}", capture.duration_s());
}

#[test]
fn a_capture_whose_only_interval_is_absurd_has_no_usable_time() {
    // Found by fuzzing: two rows, the second 10^90 ms after the first.
    let text = format!("-26,-72,278,308,-8,-139,-42,39,6,5\n-25,18,556,307,-8,-139,-44,39,7,5{}\n", "5".repeat(90));
    let message = detect(text.as_bytes()).unwrap_err().to_string();
    assert!(message.contains("no usable time"), "{message}");
}

#[test]
fn the_fast_reader_gives_the_standard_parsers_values_and_long_numbers_still_read() {
    // Fields of every shape the fast path takes (signs, decimals, decimal
    // places up to the 15-digit limit) and some it leaves to the field-by-field
    // reading (16+ digits, exponents), each against `str::parse::<f64>`.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut lines = Vec::new();
    let mut expected = Vec::new();
    for row in 0..2000 {
        let mut fields = Vec::new();
        for column in 0..10 {
            let limit = match column {
                0..=2 => 4000,
                3..=5 => 2000,
                6..=8 => 30000,
                _ => 99_999,
            };
            let whole = (next() % limit) as i64 * if column < 9 && next() % 2 == 0 { -1 } else { 1 };
            let text = match (row + column) % 5 {
                0 => whole.to_string(),
                1 => format!("{whole}.{}", next() % 1000),
                2 => format!("{}.{:0>9}", whole, next() % 1_000_000_000),
                3 if column == 9 => format!("{:0>18}", whole),
                3 => format!("{}e0", whole),
                _ => format!(" {whole}.5 "),
            };
            fields.push(text);
        }
        expected.push(fields.iter().map(|f| f.trim().parse::<f64>().unwrap()).collect::<Vec<f64>>());
        lines.push(fields.join(","));
    }
    let capture = parse("shapes.csv", lines.join("\n").as_bytes(), ParseOptions { time_column: Some(TimeColumn::Interval) }).unwrap();
    assert_eq!(capture.len(), 2000);
    for (sample, values) in capture.samples.iter().zip(&expected) {
        let read: Vec<f64> =
            sample.accelerometer.iter().chain(&sample.magnetometer).chain(&sample.gyroscope).copied().chain([sample.time_value]).collect();
        assert_eq!(&read, values);
    }
}
