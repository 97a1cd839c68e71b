//! The reading of the angles shared between a page's two workers.
//!
//! Every comparison is against the reference method, the smoother, which
//! the second worker runs (see [`crate::estimators::handoff`]). Once it has
//! answered, that worker is idle while the analysis reads every method's
//! angles, so the job names a share of them ([`crate::estimators::handoff::Share`]): the
//! analysis sends the second worker those methods' estimates, which it has
//! run already ([`write_estimates`]); that worker reads them against its own
//! estimate as the analysis would (the same code on the same numbers, so the
//! same readings, to the bit), and sends the readings back, while the
//! analysis reads the others. Estimates that do not come, or that cannot be
//! read, it runs again on the job's series: the same estimates, later.
//!
//! The estimates' layout, little-endian, after the line
//! `attitude-lab share estimates 1`: count (u64), then each method: key (u32
//! length, bytes) and its estimate as an answer lays it out (from its own
//! first line). The readings' layout, after the line `attitude-lab readings 1`:
//!
//! ```text
//! n (u64, samples), count (u64), then each method: key (u32 length,
//! bytes); its three angles' block extremes (each: u64 count, then per
//! block u32 index of the lowest, u32 index of the highest, f64 lowest,
//! f64 highest, °); gimbal-lock spans (u64 count, each f64 start, f64 end,
//! s); samples near gimbal lock (u64); a comparison (u64, 1) or none (0),
//! then three per-axis errors (f64 mean absolute, RMSE, largest, °) and
//! three angle statistics, total, heading and inclination (f64 mean, RMS,
//! median, 95th percentile, largest, °)
//! ```

use std::sync::Arc;

use super::angles::SequenceReading;
use super::corrected::{method_result, Reading};
use crate::compare::{AngleStats, AttitudeComparison, AxisError};
use crate::error::Result;
use crate::estimators::handoff::{estimate_length, f64_at, read_estimate_from, write_estimate, Job, Message, Reader, Writer};
use crate::estimators::{Estimate, Method};
use crate::plot::BlockExtremes;

const READINGS: &[u8] = b"attitude-lab readings 1\n";
const ESTIMATES: &[u8] = b"attitude-lab share estimates 1\n";

/// One method's reading in the settings' sequence, and its comparison
/// with the reference.
pub type MethodReading = (SequenceReading, Option<AttitudeComparison>);

/// The share `job` names, read against `estimate` (its method's, as
/// answered), as bytes for [`read_readings`]; no methods, no readings. The
/// share's estimates are `given` as [`write_estimates`] wrote them, or run
/// here when none are given or they cannot be read (the same estimates).
pub fn read_share(job: &Job, estimate: &Estimate, given: Option<Message>) -> Vec<u8> {
    let Some(share) = &job.share else { return readings_bytes(job.len(), &[]) };
    let time_s = &job.time_s;
    let inputs = job.inputs();
    let estimates = given
        .and_then(|message| read_estimates(message, &share.methods, job.len()).ok())
        .unwrap_or_else(|| share.methods.iter().map(|&m| m.run(&inputs, &job.settings)).collect());
    // The reference first, as in the analysis; then each method of the share.
    let mut methods = vec![method_result(job.method, estimate.clone(), time_s)];
    methods.extend(share.methods.iter().zip(estimates).map(|(&m, estimate)| method_result(m, estimate, time_s)));
    let read: Vec<(Method, MethodReading)> = match Reading::new(share.sequence, &methods) {
        Some(reading) => (1..methods.len())
            .map(|i| (methods[i].method, reading.one(i, &methods, time_s, share.margin_rad, Some(&share.vertical), false)))
            .collect(),
        None => Vec::new(),
    };
    readings_bytes(job.len(), &read)
}

/// How many bytes [`write_estimates`] writes for `estimates`.
pub fn estimates_length(estimates: &[(Method, &Estimate)]) -> usize {
    ESTIMATES.len() + 8 + estimates.iter().map(|(m, e)| 4 + m.key().len() + estimate_length(e)).sum::<usize>()
}

/// The share's `estimates` (each method's, in the share's order) for the
/// second worker's [`read_share`], handed to `out` a block of at most about
/// 64 KiB at a time (a page copies them straight into a message).
pub fn write_estimates(estimates: &[(Method, &Estimate)], out: &mut dyn FnMut(&[u8])) {
    let mut head = Writer(Vec::new());
    head.bytes(ESTIMATES);
    head.u64(estimates.len() as u64);
    out(&head.0);
    for (method, estimate) in estimates {
        let mut key = Writer(Vec::new());
        key.text(method.key());
        out(&key.0);
        write_estimate(estimate, out);
    }
}

/// The estimates [`write_estimates`] wrote, checked to be of `methods` (in
/// order) over `samples` samples.
pub fn read_estimates(message: Message, methods: &[Method], samples: usize) -> Result<Vec<Estimate>> {
    let mut input = Reader::new(message.source, message.length, "share estimates");
    input.magic(ESTIMATES)?;
    let count = input.count("the methods count", 4)?;
    if count != methods.len() {
        return Err(input.error(&format!("they hold {count} methods for {}", methods.len())));
    }
    let mut estimates = Vec::with_capacity(count);
    for &method in methods {
        method_named(&mut input, method)?;
        estimates.push(read_estimate_from(&mut input, samples)?);
    }
    input.end()?;
    Ok(estimates)
}

fn readings_bytes(samples: usize, read: &[(Method, MethodReading)]) -> Vec<u8> {
    let mut out = Writer(Vec::new());
    out.bytes(READINGS);
    out.u64(samples as u64);
    out.u64(read.len() as u64);
    for (method, (reading, comparison)) in read {
        out.text(method.key());
        for extremes in reading.extremes.iter() {
            out.u64(extremes.blocks().len() as u64);
            for (low, high, low_value, high_value) in extremes.blocks() {
                out.u32(low);
                out.u32(high);
                out.f64(low_value);
                out.f64(high_value);
            }
        }
        out.u64(reading.gimbal_spans.len() as u64);
        for &(start, end) in reading.gimbal_spans.iter() {
            out.f64(start);
            out.f64(end);
        }
        out.u64(reading.gimbal_samples as u64);
        out.u64(u64::from(comparison.is_some()));
        if let Some(c) = comparison {
            for axis in &c.axes {
                [axis.mean_absolute_deg, axis.rmse_deg, axis.max_deg].into_iter().for_each(|v| out.f64(v));
            }
            for stats in [&c.total, &c.heading, &c.inclination] {
                [stats.mean_deg, stats.rms_deg, stats.median_deg, stats.p95_deg, stats.max_deg].into_iter().for_each(|v| out.f64(v));
            }
        }
    }
    out.0
}

/// The readings [`read_share`] sent, checked to be of `methods` (in order)
/// over `samples` samples, each part where it belongs.
pub fn read_readings(message: Message, methods: &[Method], samples: usize) -> Result<Vec<(Method, MethodReading)>> {
    let mut input = Reader::new(message.source, message.length, "readings");
    input.magic(READINGS)?;
    let n = input.index("the sample count")?;
    let count = input.count("the methods count", 4)?;
    if n != samples || count != methods.len() {
        return Err(input.error(&format!("they hold {count} methods over {n} samples for {} over {samples}", methods.len())));
    }
    let mut read = Vec::with_capacity(count);
    for &method in methods {
        method_named(&mut input, method)?;
        let mut channels = Vec::with_capacity(3);
        for _ in 0..3 {
            let blocks = input.count("the blocks count", 24)?;
            let mut all = Vec::with_capacity(blocks);
            input.each::<24>(blocks, "the blocks", |b| {
                let at = |k: usize| u32::from_le_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
                all.push((at(0), at(4), f64_at(b, 8), f64_at(b, 16)));
            })?;
            let extremes =
                BlockExtremes::from_blocks(samples, all).ok_or_else(|| input.error("their block extremes do not fit the samples"))?;
            channels.push(extremes);
        }
        let spans = input.count("the gimbal-lock spans count", 16)?;
        let mut gimbal_spans = Vec::with_capacity(spans);
        for _ in 0..spans {
            gimbal_spans.push((input.f64("a span's start")?, input.f64("a span's end")?));
        }
        let gimbal_samples = input.index("the samples near gimbal lock")?;
        if gimbal_samples > samples {
            return Err(input.error(&format!("{gimbal_samples} samples near gimbal lock of {samples}")));
        }
        let comparison = match input.u64("whether a comparison follows")? {
            0 => None,
            1 => {
                let mut axes = [AxisError::default(); 3];
                for axis in &mut axes {
                    let mut f = || input.f64("an axis error");
                    *axis = AxisError { mean_absolute_deg: f()?, rmse_deg: f()?, max_deg: f()? };
                }
                let mut stats = [AngleStats::default(); 3];
                for s in &mut stats {
                    let mut f = || input.f64("an angle statistic");
                    *s = AngleStats { mean_deg: f()?, rms_deg: f()?, median_deg: f()?, p95_deg: f()?, max_deg: f()? };
                }
                let [total, heading, inclination] = stats;
                Some(AttitudeComparison { axes, total, heading, inclination })
            }
            other => return Err(input.error(&format!("`{other}` where 0 or 1 (a comparison) was expected"))),
        };
        let [a, b, c]: [BlockExtremes; 3] = channels.try_into().map_err(|_| input.error("three angles were expected"))?;
        let reading = SequenceReading { extremes: Arc::new([a, b, c]), gimbal_spans: Arc::new(gimbal_spans), gimbal_samples };
        read.push((method, (reading, comparison)));
    }
    input.end()?;
    Ok(read)
}

/// Reads a method's key, checked to be `method`'s.
fn method_named(input: &mut Reader, method: Method) -> Result<()> {
    let key = input.text("the method")?;
    if key != method.key() {
        return Err(input.error(&format!("they hold `{key}` where `{}` was asked for", method.key())));
    }
    Ok(())
}
