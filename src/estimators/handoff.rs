//! A method run handed to another worker, as bytes.
//!
//! A page has no threads that share memory without server headers, so its
//! second core is another worker with a memory of its own. The corrected
//! preset hands it an offline method (the smoother: the longest to run,
//! needing nothing but the calibrated series, which the worker reads from
//! the capture's counts as the analysis computed it, [`Counts::at`]) as a
//! [`job`], goes on with
//! the other methods, and reads the answer back with [`read_estimate`]. The
//! worker runs it with [`run_job`]: the same code on the same numbers, so the
//! same result, bit for bit, as running it in place.
//!
//! Both layouts are little-endian, with a first line naming them:
//!
//! ```text
//! job:      "attitude-lab method job 3\n", method key (u32 length, bytes),
//!           changed settings (u32 count, each: u32 length, name, f64),
//!           up (3 f64), field (3 f64), |up| (f64, g), nominal interval (f64, s),
//!           rest windows (u64 count, each: u64 start, u64 end),
//!           the share (u64 count of methods, each: key and changed
//!           settings as above; when there are any, the Euler sequence (its
//!           name), the gimbal-lock margin (f64, rad), the vertical (3 f64)),
//!           the sensor model (3 f64: counts per g, per gauss, per °/s),
//!           the axis maps (accelerometer, magnetometer, gyroscope: each
//!           u32 length and text, as `(x, -y, -z)`), the gyroscope bias
//!           (3 f64, rad/s), the magnetometer calibration (u64: 0 none, 1
//!           then hard iron, 3 f64, gauss, and soft iron, 9 f64 by column),
//!           the counts' form (u64: 0 integers, 1 as read), n (u64), time
//!           (n f64, s), counts (9n i16 or 9n f64: ax, ay, az, mx, my, mz,
//!           gx, gy, gz)
//! estimate: "attitude-lab estimate 5\n", n, flags count,
//!           form (u64 each; form: 0 quaternions, 1 the method's own angles),
//!           attitudes (3n i32: the words `PackedQuaternion` keeps, three
//!           components in steps of 2⁻³⁰ with a bit each of which one is
//!           left out and its sign) or own angles (3n f64: roll,
//!           pitch, yaw, rad), flags (one byte each: rest 1, magnetic
//!           disturbance 2, accelerometer rejected 4)
//! ```
//!
//! Each side checks what it reads, so a broken message is an error that
//! says what was missing, never a wrong result.
//!
//! A job may name a [`Share`] of the reading too: methods whose estimates
//! the analysis sends the worker once it has run them, and whose angles the
//! worker reads and compares with its own method's, the reference of the
//! comparisons, once it has answered, while the analysis reads the others
//! (see `presets::shared`).

use std::io::Read;
use std::ops::Range;

use nalgebra::{Matrix3, Unit, Vector3};

use super::{Estimate, Flags, Inputs, Method, MethodSettings, References, Series};
use crate::attitude::{Attitudes, EulerAngles, EulerSequence, PackedQuaternion};
use crate::capture::Samples;
use crate::error::{Error, Result};
use crate::sensor::{AxisMap, AxisMaps, SensorModel};
use crate::Shared;

const JOB: &[u8] = b"attitude-lab method job 3\n";
const ESTIMATE: &[u8] = b"attitude-lab estimate 5\n";
/// The form of an estimate's attitudes: quaternions, or the method's own angles.
const QUATERNIONS: u64 = 0;
const OWN_ANGLES: u64 = 1;

/// The methods a job's worker reads too, once it has answered: it reads
/// each one's estimate, as the analysis sends it (or runs the method on
/// the job's series when none comes: online, cheap to run again), in
/// `sequence` against the job's method, as the analysis would.
#[derive(Debug, Clone, PartialEq)]
pub struct Share {
    /// The methods, in table order.
    pub methods: Vec<Method>,
    /// The Euler sequence the angles are read in.
    pub sequence: EulerSequence,
    /// The gimbal-lock margin, rad.
    pub margin_rad: f64,
    /// The vertical the rotation errors are split about (unit, reference frame).
    pub vertical: Unit<Vector3<f64>>,
}

/// What a job's worker computes the calibrated series from, as the analysis
/// did: the capture's counts, scaled and mapped into the body frame by
/// `sensor` and `maps`, the gyroscope bias removed and the magnetometer
/// calibration applied (see [`crate::sensor::BodySeries::from_samples`] and
/// [`crate::calibration::calibrate`]). The same code on the same numbers gives the
/// same series, and the counts (18 bytes a sample as integers, with the
/// times' 8) are a third of the series' 80.
#[derive(Debug, Clone, Copy)]
pub struct Counts<'a> {
    /// The capture's samples.
    pub samples: &'a Samples,
    /// Counts per physical unit.
    pub sensor: &'a SensorModel,
    /// Each sensor's axes into the body frame.
    pub maps: &'a AxisMaps,
    /// The gyroscope bias, rad/s, body frame.
    pub gyroscope_bias: Vector3<f64>,
    /// The magnetometer calibration, hard iron (gauss) and soft iron, when there is one.
    pub magnetometer: Option<(Vector3<f64>, Matrix3<f64>)>,
}

impl Counts<'_> {
    /// Sample `index` of the calibrated series: specific force in g,
    /// magnetic field in gauss and angular rate in rad/s, body frame; the
    /// same arithmetic as [`crate::sensor::BodySeries::from_samples`] then
    /// [`crate::calibration::calibrate`], so the same numbers to the bit.
    #[inline(always)]
    pub fn at(&self, index: usize) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (accelerometer, magnetometer, gyroscope) = crate::sensor::body_sample(&self.samples.sensors_at(index), self.sensor, self.maps);
        let magnetometer = match &self.magnetometer {
            Some((hard, soft)) => crate::calibration::corrected_field(&magnetometer, hard, soft),
            None => magnetometer,
        };
        (accelerometer, magnetometer, gyroscope - self.gyroscope_bias)
    }
}

/// `method` over `inputs` with the user's `settings`, as a job for
/// [`run_job`], with a `share` of the reading for its worker when given.
/// The series goes as the `counts` it was computed from (with the times of
/// `inputs`' series), so `inputs.body` must be what they give. Only the
/// settings of the methods named go with it.
pub fn job(method: Method, inputs: &Inputs, counts: &Counts, settings: &MethodSettings, share: Option<&Share>) -> Vec<u8> {
    let n = inputs.body.len();
    let integers = counts.samples.integer_counts();
    let per_sample = 8 + if integers.is_some() { 18 } else { 72 };
    let mut out = Writer(Vec::with_capacity(JOB.len() + 1024 + 16 * inputs.rest_windows.len() + per_sample * n));
    out.bytes(JOB);
    out.method(method, settings);
    let References { up, field, up_magnitude_g } = inputs.references;
    out.vector(&up);
    out.vector(&field);
    out.f64(up_magnitude_g);
    out.f64(inputs.nominal_interval_s);
    out.u64(inputs.rest_windows.len() as u64);
    for window in inputs.rest_windows {
        out.u64(window.start as u64);
        out.u64(window.end as u64);
    }
    let shared = share.map_or(&[][..], |share| &share.methods);
    out.u64(shared.len() as u64);
    for &also in shared {
        out.method(also, settings);
    }
    if let (Some(share), false) = (share, shared.is_empty()) {
        out.text(share.sequence.name());
        out.f64(share.margin_rad);
        out.vector(&share.vertical);
    }
    let SensorModel { accelerometer_lsb_per_g, magnetometer_lsb_per_gauss, gyroscope_lsb_per_deg_s } = *counts.sensor;
    [accelerometer_lsb_per_g, magnetometer_lsb_per_gauss, gyroscope_lsb_per_deg_s].into_iter().for_each(|v| out.f64(v));
    for map in [&counts.maps.accelerometer, &counts.maps.magnetometer, &counts.maps.gyroscope] {
        out.text(&map.to_string());
    }
    out.vector(&counts.gyroscope_bias);
    out.u64(u64::from(counts.magnetometer.is_some()));
    if let Some((hard, soft)) = &counts.magnetometer {
        out.vector(hard);
        soft.iter().for_each(|&v| out.f64(v));
    }
    out.u64(if integers.is_some() { 0 } else { 1 });
    out.u64(n as u64);
    out.f64s(inputs.body.time_s());
    match integers {
        Some(integers) => out.fixed(integers.iter(), |counts| *counts, i16::to_le_bytes),
        None => out.fixed(counts.samples.iter(), |sample| sample.channels(), f64::to_le_bytes),
    }
    out.0
}

/// Runs a [`job`] and answers its estimate, as [`read_estimate`] reads it.
pub fn run_job(bytes: &[u8]) -> Result<Vec<u8>> {
    Ok(estimate_bytes(&Job::read(bytes)?.run()))
}

/// A [`job`] read back: what its worker runs, and the share it reads after.
#[derive(Debug)]
pub struct Job {
    /// The method to run.
    pub method: Method,
    /// The settings of it and of the share's methods (the others' defaults).
    pub settings: MethodSettings,
    /// The capture's counts, which the calibrated series is computed from
    /// as the methods read it ([`Job::counts`]): 18 bytes a sample held
    /// rather than the series' 72.
    pub samples: Samples,
    /// The time of each sample, s.
    pub time_s: Vec<f64>,
    /// Counts per physical unit.
    pub sensor: SensorModel,
    /// Each sensor's axes into the body frame.
    pub maps: AxisMaps,
    /// The gyroscope bias, rad/s, body frame.
    pub gyroscope_bias: Vector3<f64>,
    /// The magnetometer calibration, hard iron (gauss) and soft iron, when there is one.
    pub magnetometer: Option<(Vector3<f64>, Matrix3<f64>)>,
    /// The reference frame.
    pub references: References,
    /// The nominal sample interval, s.
    pub nominal_interval_s: f64,
    /// The rest windows, sample ranges.
    pub rest_windows: Vec<Range<usize>>,
    /// The share of the reading, when the job names one.
    pub share: Option<Share>,
}

impl Job {
    /// Reads a job, checking each part.
    pub fn read(bytes: &[u8]) -> Result<Job> {
        let mut source = bytes;
        let mut input = Reader::new(&mut source, bytes.len(), "method job");
        input.magic(JOB)?;
        let mut settings = MethodSettings::default();
        let method = input.method(&mut settings)?;
        let up = input.unit("the up direction")?;
        let field = input.unit("the field direction")?;
        let references = References { up, field, up_magnitude_g: input.f64("|up|")? };
        let nominal_interval_s = input.f64("the nominal interval")?;
        let windows = input.count("the rest windows count", 16)?;
        let mut rest_windows: Vec<Range<usize>> = Vec::with_capacity(windows);
        for _ in 0..windows {
            rest_windows.push(input.index("a rest window")?..input.index("a rest window")?);
        }
        let shared = input.count("the share's methods count", 4)?;
        let mut methods = Vec::with_capacity(shared);
        for _ in 0..shared {
            let also = input.method(&mut settings)?;
            if !also.is_online() {
                return Err(input.error(&format!("the share's method `{}` does not run sample by sample", also.key())));
            }
            methods.push(also);
        }
        let share = if methods.is_empty() {
            None
        } else {
            let sequence: EulerSequence = input.text("the Euler sequence")?.parse()?;
            let margin_rad = input.f64("the gimbal-lock margin")?;
            Some(Share { methods, sequence, margin_rad, vertical: input.unit("the vertical")? })
        };
        let mut f = || input.f64("the sensor model");
        let sensor = SensorModel { accelerometer_lsb_per_g: f()?, magnetometer_lsb_per_gauss: f()?, gyroscope_lsb_per_deg_s: f()? };
        let mut maps = [AxisMap::IDENTITY; 3];
        for map in &mut maps {
            *map = input.text("an axis map")?.parse()?;
        }
        let [accelerometer, magnetometer, gyroscope] = maps;
        let maps = AxisMaps { accelerometer, magnetometer, gyroscope };
        let gyroscope_bias = input.vector("the gyroscope bias")?;
        let magnetometer = match input.u64("whether a magnetometer calibration follows")? {
            0 => None,
            1 => {
                let hard = input.vector("the hard iron")?;
                let mut soft = [0.0; 9];
                for v in &mut soft {
                    *v = input.f64("the soft iron")?;
                }
                Some((hard, Matrix3::from_column_slice(&soft)))
            }
            other => return Err(input.error(&format!("`{other}` where 0 or 1 (a magnetometer calibration) was expected"))),
        };
        let integers = match input.u64("the counts' form")? {
            0 => true,
            1 => false,
            other => return Err(input.error(&format!("the counts' form ({other}) is neither integers (0) nor as read (1)"))),
        };
        let n = input.count("the sample count", if integers { 26 } else { 80 })?;
        let mut time_s = Vec::with_capacity(n);
        input.each::<8>(n, "the times", |c| time_s.push(f64::from_le_bytes(*c)))?;
        let mut samples = Samples::with_capacity(n);
        // The time column is not needed: the series has the times.
        if integers {
            input.each::<18>(n, "the counts", |c| {
                samples.push_counts(std::array::from_fn(|k| i16::from_le_bytes([c[2 * k], c[2 * k + 1]])), 0.0)
            })?;
        } else {
            input.each::<72>(n, "the counts", |c| samples.push_values(std::array::from_fn(|k| f64_at(c, 8 * k)), 0.0))?;
        }
        input.end()?;
        if let Some(window) = rest_windows.iter().find(|w| w.start > w.end || w.end > n) {
            return Err(input.error(&format!("rest window {}..{} is outside the {n} samples", window.start, window.end)));
        }
        sensor.validate()?;
        Ok(Job {
            method,
            settings,
            samples,
            time_s,
            sensor,
            maps,
            gyroscope_bias,
            magnetometer,
            references,
            nominal_interval_s,
            rest_windows,
            share,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// What its calibrated series is computed from.
    pub fn counts(&self) -> Counts<'_> {
        Counts {
            samples: &self.samples,
            sensor: &self.sensor,
            maps: &self.maps,
            gyroscope_bias: self.gyroscope_bias,
            magnetometer: self.magnetometer,
        }
    }

    /// What its methods run on: the series read from the counts.
    pub fn inputs(&self) -> Inputs<'_> {
        Inputs {
            body: Series::FromCounts { counts: self.counts(), time_s: &self.time_s },
            references: self.references,
            nominal_interval_s: self.nominal_interval_s,
            rest_windows: &self.rest_windows,
        }
    }

    /// Its method's estimate.
    pub fn run(&self) -> Estimate {
        self.method.run(&self.inputs(), &self.settings)
    }
}

/// An estimate as bytes (see the module's layout), as [`run_job`] answers it.
pub fn estimate_bytes(estimate: &Estimate) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(estimate_length(estimate));
    write_estimate(estimate, &mut |block| bytes.extend_from_slice(block));
    bytes
}

/// How many bytes [`estimate_bytes`] gives for `estimate`.
pub(crate) fn estimate_length(estimate: &Estimate) -> usize {
    let per_sample = match &estimate.attitudes {
        Attitudes::Quaternions(_) => PackedQuaternion::BYTES,
        Attitudes::FromAngles(_) => 24,
    };
    ESTIMATE.len() + 24 + per_sample * estimate.attitudes.len() + estimate.flags.len()
}

/// [`estimate_bytes`] handed to `out` a block of at most about 64 KiB at
/// a time, so that no copy of the whole is made where it goes elsewhere.
pub(crate) fn write_estimate(estimate: &Estimate, out: &mut dyn FnMut(&[u8])) {
    let mut block = Writer(Vec::with_capacity(BLOCK + 64));
    block.bytes(ESTIMATE);
    block.u64(estimate.attitudes.len() as u64);
    block.u64(estimate.flags.len() as u64);
    let mut emit = |block: &mut Writer| {
        out(&block.0);
        block.0.clear();
    };
    match &estimate.attitudes {
        Attitudes::Quaternions(quaternions) => {
            block.u64(QUATERNIONS);
            emit(&mut block);
            for chunk in quaternions.chunks(BLOCK / PackedQuaternion::BYTES) {
                block.packed(chunk);
                emit(&mut block);
            }
        }
        Attitudes::FromAngles(angles) => {
            block.u64(OWN_ANGLES);
            emit(&mut block);
            for chunk in angles.chunks(BLOCK / 24) {
                block.items(chunk, |a| [a.roll, a.pitch, a.yaw]);
                emit(&mut block);
            }
        }
    }
    for chunk in estimate.flags.chunks(BLOCK) {
        block.0.extend(
            chunk.iter().map(|f| u8::from(f.rest) | u8::from(f.magnetic_disturbance) << 1 | u8::from(f.accelerometer_rejected) << 2),
        );
        emit(&mut block);
    }
}

/// A message to read: where its bytes come from, and how many there are.
/// A page reads the other worker's answer straight from its message, a
/// block at a time, rather than copying it whole into its memory first.
pub struct Message<'a> {
    /// Its bytes, in order.
    pub source: &'a mut dyn Read,
    /// How many.
    pub length: usize,
}

/// The estimate [`run_job`] answered for a job of `samples` samples.
pub fn read_estimate(message: Message, samples: usize) -> Result<Estimate> {
    let mut input = Reader::new(message.source, message.length, "estimate");
    let estimate = read_estimate_from(&mut input, samples)?;
    input.end()?;
    Ok(estimate)
}

/// An estimate of `samples` samples, from its first line on, as
/// [`estimate_bytes`] lays it out, read from `input`.
pub(crate) fn read_estimate_from(input: &mut Reader, samples: usize) -> Result<Estimate> {
    input.magic(ESTIMATE)?;
    let n = input.count("the attitude count", PackedQuaternion::BYTES)?;
    let flag_count = input.count("the flag count", 1)?;
    let form = input.u64("the attitudes' form")?;
    if n != samples || (flag_count != 0 && flag_count != n) {
        return Err(input.error(&format!("it holds {n} attitudes, {flag_count} flags for {samples} samples")));
    }
    let attitudes = match form {
        QUATERNIONS => {
            let mut attitudes = Vec::with_capacity(n);
            input.each::<{ PackedQuaternion::BYTES }>(n, "the attitudes", |c| {
                let integers = [0, 4, 8].map(|at| i32::from_le_bytes([c[at], c[at + 1], c[at + 2], c[at + 3]]));
                // As kept: the same integers, so the same attitudes read back.
                attitudes.push(PackedQuaternion::from_integers(integers));
            })?;
            Attitudes::from(attitudes)
        }
        OWN_ANGLES => {
            let mut angles = Vec::with_capacity(n);
            input.each::<24>(n, "the angles", |c| {
                angles.push(EulerAngles { roll: f64_at(c, 0), pitch: f64_at(c, 8), yaw: f64_at(c, 16) })
            })?;
            Attitudes::FromAngles(Shared::new(angles))
        }
        other => return Err(input.error(&format!("its attitudes' form ({other}) is neither quaternions (0) nor angles (1)"))),
    };
    let mut flags = Vec::with_capacity(flag_count);
    input.each::<1>(flag_count, "the flags", |&[b]| {
        flags.push(Flags { rest: b & 1 != 0, magnetic_disturbance: b & 2 != 0, accelerometer_rejected: b & 4 != 0 });
    })?;
    Ok(Estimate { attitudes, flags })
}

/// The little-endian f64 at byte `at` of `bytes`.
pub(crate) fn f64_at<const N: usize>(bytes: &[u8; N], at: usize) -> f64 {
    let mut b = [0; 8];
    b.copy_from_slice(&bytes[at..at + 8]);
    f64::from_le_bytes(b)
}

/// Bytes written in the layouts' little-endian form.
pub(crate) struct Writer(pub(crate) Vec<u8>);

impl Writer {
    pub(crate) fn bytes(&mut self, bytes: &[u8]) {
        self.0.extend_from_slice(bytes);
    }
    pub(crate) fn u32(&mut self, value: u32) {
        self.bytes(&value.to_le_bytes());
    }
    pub(crate) fn u64(&mut self, value: u64) {
        self.bytes(&value.to_le_bytes());
    }
    pub(crate) fn f64(&mut self, value: f64) {
        self.bytes(&value.to_le_bytes());
    }
    pub(crate) fn text(&mut self, text: &str) {
        self.u32(text.len() as u32);
        self.bytes(text.as_bytes());
    }
    /// A method's key and its changed settings.
    fn method(&mut self, method: Method, settings: &MethodSettings) {
        self.text(method.key());
        let own: Vec<(&str, f64)> = settings.changes().filter(|&(key, _, _)| key == method.key()).map(|(_, name, v)| (name, v)).collect();
        self.u32(own.len() as u32);
        for (name, value) in own {
            self.text(name);
            self.f64(value);
        }
    }
    fn vector(&mut self, v: &Vector3<f64>) {
        [v.x, v.y, v.z].into_iter().for_each(|c| self.f64(c));
    }
    /// `N` values of each item, each value's `W` little-endian bytes from
    /// `bytes`: the room for all made at once, then each value written in
    /// place rather than appended one at a time.
    fn fixed<T, V, const N: usize, const W: usize>(
        &mut self,
        items: impl ExactSizeIterator<Item = T>,
        values: impl Fn(T) -> [V; N],
        bytes: impl Fn(V) -> [u8; W],
    ) {
        let start = self.0.len();
        self.0.resize(start + W * N * items.len(), 0);
        for (slot, item) in self.0[start..].chunks_exact_mut(W * N).zip(items) {
            for (place, value) in slot.chunks_exact_mut(W).zip(values(item)) {
                place.copy_from_slice(&bytes(value));
            }
        }
    }
    /// `N` values of each item, as `f64`.
    fn items<T, const N: usize>(&mut self, items: &[T], values: impl Fn(&T) -> [f64; N]) {
        self.fixed(items.iter(), values, f64::to_le_bytes);
    }
    /// Packed quaternions, their integers as they are kept.
    fn packed(&mut self, quaternions: &[PackedQuaternion]) {
        self.fixed(quaternions.iter(), |q| q.to_integers(), i32::to_le_bytes);
    }
    fn f64s(&mut self, values: &[f64]) {
        self.items(values, |&v| [v]);
    }
}

/// Reads a message of `length` bytes from `source`, checking each part.
pub(crate) struct Reader<'a> {
    source: &'a mut dyn Read,
    length: usize,
    at: usize,
    kind: &'static str,
}

/// Bytes read from the source at a time, for the per-sample blocks.
const BLOCK: usize = 1 << 16;

impl<'a> Reader<'a> {
    pub(crate) fn new(source: &'a mut dyn Read, length: usize, kind: &'static str) -> Self {
        Reader { source, length, at: 0, kind }
    }

    pub(crate) fn error(&self, message: &str) -> Error {
        Error::Analysis(format!("the second worker's {} is unreadable at byte {}: {message}", self.kind, self.at))
    }

    fn fill(&mut self, buffer: &mut [u8], what: &str) -> Result<()> {
        if buffer.len() > self.length - self.at {
            return Err(self.error(&format!("it ends before {what}")));
        }
        self.source.read_exact(buffer).map_err(|e| self.error(&format!("{what}: {e}")))?;
        self.at += buffer.len();
        Ok(())
    }

    pub(crate) fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N]> {
        let mut array = [0; N];
        self.fill(&mut array, what)?;
        Ok(array)
    }

    /// `count` items of `N` bytes each, a block at a time.
    pub(crate) fn each<const N: usize>(&mut self, count: usize, what: &str, mut item: impl FnMut(&[u8; N])) -> Result<()> {
        let per_block = (BLOCK / N).max(1);
        let mut block = vec![0; per_block.min(count) * N];
        let mut left = count;
        while left > 0 {
            let taking = left.min(per_block);
            let bytes = &mut block[..taking * N];
            self.fill(bytes, what)?;
            bytes.chunks_exact(N).filter_map(|c| c.first_chunk::<N>()).for_each(&mut item);
            left -= taking;
        }
        Ok(())
    }

    pub(crate) fn magic(&mut self, magic: &[u8]) -> Result<()> {
        let expected = || format!("it does not start with {:?}", String::from_utf8_lossy(magic).trim_end());
        let mut start = vec![0; magic.len()];
        if self.fill(&mut start, "its first line").is_err() || start != magic {
            return Err(self.error(&expected()));
        }
        Ok(())
    }

    pub(crate) fn u32(&mut self, what: &str) -> Result<u32> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    pub(crate) fn u64(&mut self, what: &str) -> Result<u64> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    pub(crate) fn f64(&mut self, what: &str) -> Result<f64> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }

    pub(crate) fn index(&mut self, what: &str) -> Result<usize> {
        let value = self.u64(what)?;
        usize::try_from(value).map_err(|_| self.error(&format!("{what} ({value}) is too large")))
    }

    /// A count of items of `size` bytes each, checked against what is left
    /// before anything is allocated for them.
    pub(crate) fn count(&mut self, what: &str, size: usize) -> Result<usize> {
        let count = self.index(what)?;
        if count.checked_mul(size).is_none_or(|bytes| bytes > self.length - self.at) {
            return Err(self.error(&format!("{what} ({count}) is more than it holds")));
        }
        Ok(count)
    }

    /// A method's key and its changed settings, set in `settings` through
    /// the one path that sets a setting by name, with its checks.
    fn method(&mut self, settings: &mut MethodSettings) -> Result<Method> {
        let key = self.text("the method")?;
        let method = Method::from_key(&key).ok_or_else(|| self.error(&format!("no method `{key}`")))?;
        for _ in 0..self.u32("the settings count")? {
            let name = self.text("a setting's name")?;
            let value = self.f64("a setting's value")?;
            settings.set(method.key(), &method.settings(), &name, value)?;
        }
        Ok(method)
    }

    pub(crate) fn text(&mut self, what: &str) -> Result<String> {
        let length = self.u32(what)? as usize;
        if length > self.length - self.at {
            return Err(self.error(&format!("it ends before {what}")));
        }
        let mut bytes = vec![0; length];
        self.fill(&mut bytes, what)?;
        String::from_utf8(bytes).map_err(|_| self.error(&format!("{what} is not UTF-8")))
    }

    fn vector(&mut self, what: &str) -> Result<Vector3<f64>> {
        let bytes = self.array::<24>(what)?;
        Ok(Vector3::new(f64_at(&bytes, 0), f64_at(&bytes, 8), f64_at(&bytes, 16)))
    }

    fn unit(&mut self, what: &str) -> Result<Unit<Vector3<f64>>> {
        // As sent: already unit, so not normalized again.
        Ok(Unit::new_unchecked(self.vector(what)?))
    }

    pub(crate) fn end(&self) -> Result<()> {
        if self.at == self.length {
            Ok(())
        } else {
            Err(self.error(&format!("{} bytes follow its end", self.length - self.at)))
        }
    }
}
