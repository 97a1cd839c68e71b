//! A live stream from the board: framing, a rolling window for the live
//! plots, the live attitude (TRIAD and any online method of the table), and
//! recording captures. Pure: the page feeds it bytes and the time.

use std::collections::VecDeque;

use nalgebra::{Unit, UnitQuaternion, Vector3};

use crate::attitude::triad;
use crate::capture::{parse, Capture, ParseOptions, RawSample, TimeColumn, MAX_INTERVAL_S};
use crate::error::Result;
use crate::estimators::{Estimator, Method, MethodSettings, References, Sample};
use crate::sensor::{body_sample, AxisMaps, SensorModel};
use crate::serial::{Frame, FrameCounts, FramerSettings, LineFramer};

/// Settings of a live stream.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveSettings {
    /// Length of the rolling window the live plots show, in s. Default 10.
    pub window_s: f64,
    /// Samples after connecting (the board held still) averaged for the
    /// reference vectors and the gyroscope bias. Default 30 (1 s at 30 Hz).
    pub settle_samples: usize,
    /// Scale factors. Default [`SensorModel::default`].
    pub sensor: SensorModel,
    /// Axis maps. Default [`AxisMaps::default`] (the corrected ones).
    pub maps: AxisMaps,
    /// Line framing limits. Default [`FramerSettings::default`].
    pub framer: FramerSettings,
    /// The online method drawn beside TRIAD. Default: the first online
    /// method of the table (VQF).
    pub method: Method,
    /// The methods' settings the user changed. Default: none.
    pub methods: MethodSettings,
}

impl Default for LiveSettings {
    fn default() -> Self {
        LiveSettings {
            window_s: 10.0,
            settle_samples: 30,
            sensor: SensorModel::default(),
            maps: AxisMaps::default(),
            framer: FramerSettings::default(),
            method: default_live_method(),
            methods: MethodSettings::default(),
        }
    }
}

/// The first online method of the table.
pub fn default_live_method() -> Method {
    Method::all().iter().copied().find(|m| m.is_online()).unwrap_or_else(Method::triad)
}

/// One sample in the rolling window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LivePoint {
    /// Time since the stream started, in s: the running sum of the
    /// samples' intervals (of their timestamps' steps, when the column holds
    /// those).
    pub time_s: f64,
    /// The raw counts.
    pub raw: RawSample,
    /// TRIAD attitude, once settled (and when the vectors are not parallel).
    pub triad: Option<UnitQuaternion<f64>>,
    /// The live method's attitude, once settled.
    pub estimate: Option<UnitQuaternion<f64>>,
}

/// The reference frame and bias measured while settling.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Reference {
    up: Unit<Vector3<f64>>,
    field: Unit<Vector3<f64>>,
    gyroscope_bias: Vector3<f64>,
}

/// A recording in progress: the sample lines as received.
#[derive(Debug, Clone, PartialEq)]
struct Recording {
    target: Option<usize>,
    /// Sample lines, and a comment line where the board restarted.
    lines: Vec<String>,
    samples: usize,
}

/// No bytes for this long, in ms, and the panel says the stream stalled.
pub const STALL_MS: f64 = 3000.0;

/// The first samples whose last column tells whether it holds intervals
/// (this project's sketch: milliseconds since the previous sample) or
/// timestamps (another sketch's `millis()`), as a file's values tell
/// ([`TimeColumn::detect`]). Until then the column is read as intervals;
/// found to be timestamps, the samples so far are read again as such.
pub const TIME_COLUMN_SAMPLES: usize = 8;

/// The samples the sample rate is measured over (the latest ones).
const RATE_SAMPLES: usize = 30;

/// What the page shows about the stream.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveStatus {
    /// Framing counts.
    pub counts: FrameCounts,
    /// Lines received per second over the last second of arrival time.
    pub lines_per_second: f64,
    /// Sample rate over the last samples' times, in Hz.
    pub sample_rate_hz: f64,
    /// How the last column is read: `None` until [`TIME_COLUMN_SAMPLES`]
    /// samples have come (read as intervals meanwhile).
    pub time_column: Option<TimeColumn>,
    /// The stream's `# attitude-lab stream …` header, when one came.
    pub header: Option<String>,
    /// Samples recorded so far, when recording.
    pub recorded: Option<usize>,
    /// The recording's target (`None`: until stopped).
    pub record_target: Option<usize>,
    /// Whether the live attitude has its reference yet.
    pub settled: bool,
    /// Why the last invalid line was skipped.
    pub last_invalid: Option<String>,
    /// Stream segments: 1, plus one for each board reset seen.
    pub segments: usize,
}

/// A settling sample: accelerometer (g), magnetometer (gauss), gyroscope (rad/s), interval (s).
type SettlingSample = (Vector3<f64>, Vector3<f64>, Vector3<f64>, f64);

/// The live method's estimator.
struct LiveEstimator(Box<dyn Estimator>);

impl std::fmt::Debug for LiveEstimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("LiveEstimator")
    }
}

/// A live stream.
#[derive(Debug)]
pub struct LiveStream {
    settings: LiveSettings,
    framer: LineFramer,
    frames: Vec<Frame>,
    window: VecDeque<LivePoint>,
    time_s: f64,
    header: Option<String>,
    settling: Vec<SettlingSample>,
    reference: Option<Reference>,
    estimator: Option<LiveEstimator>,
    recording: Option<Recording>,
    last_bytes_ms: Option<f64>,
    segments: usize,
    arrivals: VecDeque<(f64, u64)>,
    last_invalid: Option<String>,
    /// How the last column is read, once found (see [`TIME_COLUMN_SAMPLES`]).
    time_column: Option<TimeColumn>,
    /// The first samples' last column, until the kind is found.
    first_time_values: Vec<f64>,
    /// The last sample's last column (timestamps: the next interval is from it).
    previous_time_value: Option<f64>,
}

impl LiveStream {
    /// The reference directions measured while settling, in the reference
    /// frame: the specific force ("up") and the magnetic field; `None` until settled.
    pub fn reference_directions(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.reference.map(|r| (r.up.into_inner(), r.field.into_inner()))
    }

    /// A stream that has received nothing yet.
    pub fn new(settings: LiveSettings) -> Self {
        LiveStream {
            framer: LineFramer::new(settings.framer),
            frames: Vec::new(),
            window: VecDeque::new(),
            time_s: 0.0,
            header: None,
            settling: Vec::new(),
            reference: None,
            estimator: None,
            recording: None,
            last_bytes_ms: None,
            segments: 1,
            arrivals: VecDeque::new(),
            last_invalid: None,
            time_column: None,
            first_time_values: Vec::new(),
            previous_time_value: None,
            settings,
        }
    }

    /// Feeds one chunk of bytes received at `now_ms` (any monotonic clock,
    /// in ms). Returns the sample lines of a recording that reached its target.
    pub fn feed(&mut self, chunk: &[u8], now_ms: f64) -> Option<Vec<String>> {
        if !chunk.is_empty() || self.last_bytes_ms.is_none() {
            self.last_bytes_ms = Some(now_ms);
        }
        let mut frames = std::mem::take(&mut self.frames);
        self.framer.push(chunk, &mut frames);
        let mut finished = None;
        for frame in frames.drain(..) {
            match frame {
                Frame::Sample { sample, text } => {
                    if let Some(lines) = self.accept(sample, text) {
                        finished = Some(lines);
                    }
                }
                Frame::Comment(comment) => {
                    if comment.trim_start().starts_with("attitude-lab stream") {
                        if self.header.is_some() {
                            self.board_reset();
                        } else {
                            self.header = Some(comment.trim().to_string());
                        }
                    }
                }
                Frame::Invalid(reason) => self.last_invalid = Some(reason),
            }
        }
        self.frames = frames;
        self.arrivals.push_back((now_ms, self.framer.counts().lines));
        while self.arrivals.len() > 2 && self.arrivals.front().is_some_and(|(t, _)| now_ms - t > 1000.0) {
            self.arrivals.pop_front();
        }
        finished
    }

    fn accept(&mut self, raw: RawSample, text: String) -> Option<Vec<String>> {
        let (accelerometer, magnetometer, rate) = body_sample(&raw, &self.settings.sensor, &self.settings.maps);
        let interval_s = self.interval_s(raw.time_value);
        self.time_s += interval_s;

        let (mut triad_attitude, mut estimate) = (None, None);
        match self.reference {
            None => {
                self.settling.push((accelerometer, magnetometer, rate, interval_s));
                if self.settling.len() >= self.settings.settle_samples.max(1) {
                    self.reference = self.settle();
                }
            }
            Some(reference) => {
                let sample = Sample { gyroscope: rate - reference.gyroscope_bias, accelerometer, magnetometer, interval_s };
                if let Some(estimator) = self.estimator.as_mut() {
                    estimator.0.update(&sample);
                    estimate = Some(estimator.0.attitude());
                }
                triad_attitude =
                    triad(&accelerometer, &magnetometer, &reference.up, &reference.field).map(|r| UnitQuaternion::from_rotation_matrix(&r));
            }
        }
        self.window.push_back(LivePoint { time_s: self.time_s, raw, triad: triad_attitude, estimate });
        if self.time_column.is_none() {
            self.first_time_values.push(raw.time_value);
            if self.first_time_values.len() >= TIME_COLUMN_SAMPLES {
                self.find_time_column();
            }
        }
        while self.window.front().is_some_and(|p| self.time_s - p.time_s > self.settings.window_s) {
            self.window.pop_front();
        }

        let recording = self.recording.as_mut()?;
        recording.lines.push(text);
        recording.samples += 1;
        if recording.target.is_some_and(|target| recording.samples >= target) {
            return self.recording.take().map(|r| r.lines);
        }
        None
    }

    /// The time in s from the previous sample to the one whose last column
    /// holds `value`. A step over an hour is a break in the stream, not time
    /// the estimators should integrate over; so is a timestamp that goes
    /// back (the board restarted its clock).
    fn interval_s(&mut self, value: f64) -> f64 {
        let interval_ms = match self.time_column {
            Some(TimeColumn::Timestamp) => self.previous_time_value.map_or(0.0, |previous| value - previous),
            _ => value,
        };
        self.previous_time_value = Some(value);
        let interval_s = interval_ms / 1000.0;
        let backwards = self.time_column == Some(TimeColumn::Timestamp) && interval_s < 0.0;
        if interval_s > MAX_INTERVAL_S || backwards {
            0.0
        } else {
            interval_s
        }
    }

    /// Decides how the last column is read from the first samples'; found
    /// to be timestamps, the samples read so far (as intervals) are read
    /// again: the window's times, the settling samples' intervals, and a
    /// reference already settled on them is measured again.
    fn find_time_column(&mut self) {
        let values = std::mem::take(&mut self.first_time_values);
        let kind = TimeColumn::detect(values.iter().copied());
        self.time_column = Some(kind);
        if kind == TimeColumn::Interval {
            return;
        }
        self.previous_time_value = None;
        let intervals: Vec<f64> = values.iter().map(|&value| self.interval_s(value)).collect();
        // The window holds the last of these samples (the earlier ones, read
        // as intervals, may have left it), as do the settling samples.
        let mut time_s = 0.0;
        let times: Vec<f64> = intervals
            .iter()
            .map(|interval| {
                time_s += interval;
                time_s
            })
            .collect();
        for (point, &time) in self.window.iter_mut().rev().zip(times.iter().rev()) {
            point.time_s = time;
        }
        self.time_s = time_s;
        for (sample, &interval) in self.settling.iter_mut().rev().zip(intervals.iter().rev()) {
            sample.3 = interval;
        }
        if self.reference.is_some() {
            self.rezero();
        }
    }

    /// The reference from the settling samples; `None` (settle again) when
    /// their mean accelerometer or magnetometer is zero.
    fn settle(&mut self) -> Option<Reference> {
        let n = self.settling.len() as f64;
        let sum = self
            .settling
            .iter()
            .fold((Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), 0.0), |s, v| (s.0 + v.0, s.1 + v.1, s.2 + v.2, s.3 + v.3));
        self.settling.clear();
        let up = Unit::try_new(sum.0 / n, 1e-9)?;
        let references = References { up, field: Unit::try_new(sum.1 / n, 1e-9)?, up_magnitude_g: (sum.0 / n).norm() };
        let interval_s = if sum.3 > 0.0 { sum.3 / n } else { 0.033 };
        self.estimator = self.settings.method.start(references, interval_s, &self.settings.methods).map(LiveEstimator);
        Some(Reference { up, field: references.field, gyroscope_bias: sum.2 / n })
    }

    /// Runs `method` (an online one) from the next settled samples.
    pub fn set_method(&mut self, method: Method) {
        self.settings.method = method;
        self.rezero();
    }

    /// The board restarted (its header came again): a new segment, a new
    /// reference from the next samples, and a note in the recording.
    fn board_reset(&mut self) {
        self.segments += 1;
        self.rezero();
        // Its clock starts again too.
        self.previous_time_value = None;
        if let Some(recording) = self.recording.as_mut() {
            recording
                .lines
                .push(format!("# board reset after {} recorded samples: stream segment {} begins here", recording.samples, self.segments));
        }
    }

    /// How long no bytes have come, in s, when that is at least [`STALL_MS`]
    /// (`now_ms` on the clock `feed` is given).
    pub fn stalled_for_s(&self, now_ms: f64) -> Option<f64> {
        let last = self.last_bytes_ms?;
        (now_ms - last >= STALL_MS).then(|| (now_ms - last) / 1000.0)
    }

    /// Measures the reference and bias again from the next samples (hold the board still).
    pub fn rezero(&mut self) {
        self.reference = None;
        self.settling.clear();
    }

    /// Starts recording at the next sample, until `target` samples (or until stopped).
    pub fn start_recording(&mut self, target: Option<usize>) {
        self.recording = Some(Recording { target: target.filter(|&t| t > 0), lines: Vec::new(), samples: 0 });
    }

    /// Stops recording; returns the lines recorded so far (none when not recording).
    pub fn stop_recording(&mut self) -> Option<Vec<String>> {
        self.recording.take().map(|r| r.lines)
    }

    /// The samples in the rolling window, oldest first.
    pub fn points(&self) -> impl Iterator<Item = &LivePoint> {
        self.window.iter()
    }

    /// The settings.
    pub fn settings(&self) -> &LiveSettings {
        &self.settings
    }

    /// Counters and rates for the page.
    pub fn status(&self) -> LiveStatus {
        let lines_per_second = match (self.arrivals.front(), self.arrivals.back()) {
            (Some(&(t0, n0)), Some(&(t1, n1))) if t1 > t0 => (n1 - n0) as f64 * 1000.0 / (t1 - t0),
            _ => 0.0,
        };
        // Samples a second over the span of the latest ones' times.
        let count = self.window.len().min(RATE_SAMPLES);
        let sample_rate_hz = match (self.window.back(), self.window.get(self.window.len() - count)) {
            (Some(newest), Some(oldest)) if newest.time_s > oldest.time_s => (count - 1) as f64 / (newest.time_s - oldest.time_s),
            _ => 0.0,
        };
        LiveStatus {
            counts: self.framer.counts(),
            lines_per_second,
            sample_rate_hz,
            time_column: self.time_column,
            header: self.header.clone(),
            recorded: self.recording.as_ref().map(|r| r.samples),
            record_target: self.recording.as_ref().and_then(|r| r.target),
            settled: self.reference.is_some(),
            last_invalid: self.last_invalid.clone(),
            segments: self.segments,
        }
    }

    /// A recording's lines as a capture in the lab's format, with the
    /// stream's header as its comment.
    pub fn to_capture(&self, name: &str, lines: &[String]) -> Result<Capture> {
        let mut text = String::new();
        if let Some(header) = &self.header {
            text.push_str("# ");
            text.push_str(header);
            text.push('\n');
        }
        for line in lines {
            text.push_str(line);
            text.push('\n');
        }
        // Its last column detected from all its samples, as a file's is.
        parse(name, text.as_bytes(), ParseOptions::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::{simulate, Scenario, SimulatorSettings};
    use approx::assert_relative_eq;

    #[test]
    fn a_streamed_simulation_records_line_for_line_and_tracks_the_motion() {
        let simulated = simulate(Scenario::Motion, 3, &SimulatorSettings::default());
        let text = format!("# attitude-lab stream v1 rate_hz=30\n{}", simulated.lab_format());
        let mut live = LiveStream::new(LiveSettings::default());
        live.start_recording(Some(600));
        let mut finished = None;
        for (i, chunk) in text.as_bytes().chunks(37).enumerate() {
            if let Some(lines) = live.feed(chunk, i as f64) {
                finished = Some(lines);
            }
        }
        let lines = finished.expect("the recording reached its target");
        let source_text = simulated.lab_format();
        let source: Vec<&str> = source_text.lines().take(600).collect();
        assert_eq!(lines, source);
        let capture = live.to_capture("live.csv", &lines).unwrap();
        assert_eq!(capture.len(), 600);
        assert_eq!(capture.comments.iter().collect::<Vec<_>>(), [" attitude-lab stream v1 rate_hz=30"]);
        let status = live.status();
        assert_eq!(status.header.as_deref(), Some("attitude-lab stream v1 rate_hz=30"));
        assert!(status.settled);
        assert!((status.sample_rate_hz - 30.3).abs() < 1.5, "{}", status.sample_rate_hz);
        assert_eq!(status.counts.samples, 1000);
        // At the end the board is back at rest: the live method near the start attitude.
        let last = live.points().last().unwrap();
        assert!(last.estimate.unwrap().angle().to_degrees() < 3.0);
        assert!(live.points().count() < 400, "the window holds the last 10 s");
    }

    #[test]
    fn a_board_reset_starts_a_new_segment_and_the_recording_keeps_going_with_a_note() {
        let simulated = simulate(Scenario::Motion, 3, &SimulatorSettings::default());
        let source = simulated.lab_format();
        let lines: Vec<&str> = source.lines().collect();
        let header = "# attitude-lab stream v1 rate_hz=30\n";
        let text = format!("{header}{}\n{header}{}\n", lines[..100].join("\n"), lines[100..250].join("\n"));
        let mut live = LiveStream::new(LiveSettings::default());
        live.start_recording(None);
        assert_eq!(live.feed(text.as_bytes(), 0.0), None);
        let status = live.status();
        assert_eq!(status.segments, 2);
        assert_eq!(status.recorded, Some(250));
        // The reset re-settles: not enough samples after it yet for a new reference… then there are.
        assert!(status.settled);
        let recorded = live.stop_recording().unwrap();
        assert_eq!(recorded.len(), 251);
        assert!(recorded[100].starts_with("# board reset after 100 recorded samples"), "{}", recorded[100]);
        let capture = live.to_capture("live.csv", &recorded).unwrap();
        assert_eq!(capture.len(), 250);
        assert!(capture.comments.iter().any(|c| c.contains("board reset")));
    }

    /// `lab`'s lines with the last column, intervals, made the running sum
    /// from `start_ms`: the same samples as another sketch's `millis()` would send them.
    fn as_timestamps(lab: &str, start_ms: i64) -> Vec<String> {
        let mut time_ms = start_ms;
        lab.lines()
            .map(|line| {
                let (counts, interval) = line.rsplit_once(',').unwrap();
                time_ms += interval.trim().parse::<i64>().unwrap();
                format!("{counts},{time_ms}")
            })
            .collect()
    }

    #[test]
    fn a_stream_of_timestamps_is_read_as_one_and_tracks_as_the_same_samples_in_intervals_do() {
        let simulated = simulate(Scenario::Motion, 3, &SimulatorSettings::default());
        let lab = simulated.lab_format();
        let first_interval_s = lab.lines().next().unwrap().rsplit_once(',').unwrap().1.trim().parse::<f64>().unwrap() / 1000.0;
        let stamped = as_timestamps(&lab, 123_456);
        for settle_samples in [30, 2] {
            let settings = LiveSettings { settle_samples, ..LiveSettings::default() };
            let (mut intervals, mut timestamps) = (LiveStream::new(settings.clone()), LiveStream::new(settings));
            intervals.feed(format!("{lab}\n").as_bytes(), 0.0);
            for (i, line) in stamped.iter().enumerate() {
                timestamps.feed(format!("{line}\n").as_bytes(), i as f64);
                let expected = (i + 1 >= TIME_COLUMN_SAMPLES).then_some(TimeColumn::Timestamp);
                assert_eq!(timestamps.status().time_column, expected, "after {} samples", i + 1);
            }
            assert_eq!(intervals.status().time_column, Some(TimeColumn::Interval));
            let (a, b) = (intervals.status(), timestamps.status());
            assert_relative_eq!(a.sample_rate_hz, b.sample_rate_hz, max_relative = 1e-9);
            assert!((b.sample_rate_hz - 30.3).abs() < 1.5, "{}", b.sample_rate_hz);
            // The same samples, each at the same time but for the first
            // interval (a timestamp has no previous one)…
            assert_eq!(intervals.points().count(), timestamps.points().count());
            for (a, b) in intervals.points().zip(timestamps.points()) {
                assert_relative_eq!(a.time_s - first_interval_s, b.time_s, epsilon = 1e-9);
            }
            // …and the same motion tracked, to the board at rest at the end
            // (settled on two samples, read as intervals before the kind
            // was known, the reference is measured again after: from other
            // samples, so only about the same).
            assert!(b.settled);
            let (a, b) = (intervals.points().last().unwrap(), timestamps.points().last().unwrap());
            let (a, b) = (a.estimate.unwrap(), b.estimate.unwrap());
            if settle_samples >= TIME_COLUMN_SAMPLES {
                assert!(a.angle_to(&b).to_degrees() < 0.5, "{}", a.angle_to(&b).to_degrees());
            }
            assert!(b.angle().to_degrees() < 3.0, "{settle_samples}: {}", b.angle().to_degrees());
        }
    }

    #[test]
    fn a_board_that_restarts_its_clock_adds_no_time_going_back() {
        let simulated = simulate(Scenario::Motion, 3, &SimulatorSettings::default());
        let lab = simulated.lab_format();
        let lines: Vec<&str> = lab.lines().collect();
        let header = "# attitude-lab stream v1 rate_hz=30";
        let before = as_timestamps(&lines[..100].join("\n"), 50_000);
        let after = as_timestamps(&lines[100..250].join("\n"), 0);
        let text = format!("{header}\n{}\n{header}\n{}\n", before.join("\n"), after.join("\n"));
        let mut live = LiveStream::new(LiveSettings::default());
        live.feed(text.as_bytes(), 0.0);
        assert_eq!(live.status().time_column, Some(TimeColumn::Timestamp));
        let times: Vec<f64> = live.points().map(|p| p.time_s).collect();
        assert!(times.windows(2).all(|pair| pair[1] >= pair[0]), "time went back");
        // The samples' own steps, with none across the restart.
        let steps_s: f64 = lines[1..250].iter().map(|line| line.rsplit_once(',').unwrap().1.trim().parse::<f64>().unwrap() / 1000.0).sum();
        let first_after_s = lines[100].rsplit_once(',').unwrap().1.trim().parse::<f64>().unwrap() / 1000.0;
        assert_relative_eq!(live.points().last().unwrap().time_s, steps_s - first_after_s, epsilon = 1e-9);
    }

    #[test]
    fn a_stream_that_goes_quiet_is_reported_after_three_seconds() {
        let mut live = LiveStream::new(LiveSettings::default());
        assert_eq!(live.stalled_for_s(10_000.0), None, "nothing expected before the first bytes");
        live.feed(b"1,2,250,300,0,-100,0,0,0,33\n", 1000.0);
        assert_eq!(live.stalled_for_s(3999.0), None);
        assert_eq!(live.stalled_for_s(5000.0), Some(4.0));
        live.feed(b"1,2,250,300,0,-100,0,0,0,33\n", 5000.0);
        assert_eq!(live.stalled_for_s(5500.0), None);
    }
}
