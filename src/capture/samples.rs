//! The samples of a capture, stored compactly.
//!
//! The three chips output integer counts, and every count they can output
//! fits in 16 bits (see [`super::limits`]), so a capture whose counts are all
//! integers keeps them as `i16`: 18 bytes a sample for the nine channels
//! instead of 72, which a million-row capture feels in memory and in every
//! pass over it. A capture with any other value (a count written with
//! decimals) keeps every count as `f64`, so nothing read is ever rounded.
//! The time column likewise: whole milliseconds from 0 to 2³² − 1 (every
//! value of the board's `millis()`) are kept as `u32`, anything else as
//! `f64`. Either way a sample reads back as the [`RawSample`] that was stored.

use nalgebra::Vector3;

use super::RawSample;

/// Every sample of a capture, in file order. See the module's note.
#[derive(Debug, Clone, Default)]
pub struct Samples {
    counts: Counts,
    /// The time column as written, one per sample.
    times: Times,
}

#[derive(Debug, Clone)]
enum Times {
    /// Each a whole number of ms that a `u32` holds.
    Whole(Vec<u32>),
    /// As read, where one of them is not.
    Values(Vec<f64>),
}

impl Default for Times {
    fn default() -> Self {
        Times::Whole(Vec::new())
    }
}

impl Times {
    fn len(&self) -> usize {
        match self {
            Times::Whole(all) => all.len(),
            Times::Values(all) => all.len(),
        }
    }

    fn at(&self, index: usize) -> f64 {
        match self {
            Times::Whole(all) => f64::from(all[index]),
            Times::Values(all) => all[index],
        }
    }

    /// Stores `value` at `index`, or at the end for `None`, widening
    /// every value to `f64` first when it is not whole.
    fn put(&mut self, index: Option<usize>, value: f64) {
        // The cast saturates (and NaN gives 0), so the round trip tells.
        let whole = value as u32;
        let is_whole = f64::from(whole) == value && !(value == 0.0 && value.is_sign_negative());
        if let (Times::Whole(all), false) = (&*self, is_whole) {
            let mut values = Vec::with_capacity(all.capacity());
            values.extend(all.iter().map(|&v| f64::from(v)));
            *self = Times::Values(values);
        }
        match self {
            Times::Whole(all) => place(all, index, whole),
            Times::Values(all) => place(all, index, value),
        }
    }
}

/// Writes `value` at `index`, or pushes it for `None`.
fn place<T>(all: &mut Vec<T>, index: Option<usize>, value: T) {
    match index {
        Some(index) => all[index] = value,
        None => all.push(value),
    }
}

#[derive(Debug, Clone)]
enum Counts {
    /// ax, ay, az, mx, my, mz, gx, gy, gz, each an integer count.
    Integers(Vec<[i16; 9]>),
    /// The same nine values where one of them is not an integer count.
    Values(Vec<[f64; 9]>),
}

impl Default for Counts {
    fn default() -> Self {
        Counts::Integers(Vec::new())
    }
}

/// The nine counts as integers, when every one is an integer an `i16` holds.
fn as_integers(values: &[f64; 9]) -> Option<[i16; 9]> {
    let mut counts = [0i16; 9];
    for (count, &value) in counts.iter_mut().zip(values) {
        // The cast saturates (and NaN gives 0), so the round trip tells.
        let integer = value as i16;
        if f64::from(integer) != value || (value == 0.0 && value.is_sign_negative()) {
            return None;
        }
        *count = integer;
    }
    Some(counts)
}

fn from_channels(values: [f64; 9], time_value: f64) -> RawSample {
    RawSample {
        accelerometer: Vector3::new(values[0], values[1], values[2]),
        magnetometer: Vector3::new(values[3], values[4], values[5]),
        gyroscope: Vector3::new(values[6], values[7], values[8]),
        time_value,
    }
}

/// What [`Samples::held_bytes_with_times`] counts for a sample of integer
/// counts: its counts, its time value as written and its time in s.
pub(super) const HELD_BYTES_A_SAMPLE: usize = std::mem::size_of::<[i16; 9]>() + std::mem::size_of::<u32>() + std::mem::size_of::<f64>();

impl Samples {
    /// No samples, with room for `capacity`.
    pub fn with_capacity(capacity: usize) -> Samples {
        Samples { counts: Counts::Integers(Vec::with_capacity(capacity)), times: Times::Whole(Vec::with_capacity(capacity)) }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// The memory these samples hold, room made for more included, and
    /// their capture's times in s (one `f64` a sample), in bytes: what a
    /// page counts against its room for captures.
    pub(super) fn held_bytes_with_times(&self) -> usize {
        self.held_bytes() + self.len() * std::mem::size_of::<f64>()
    }

    /// The memory these samples hold, room made for more included, in bytes.
    pub fn held_bytes(&self) -> usize {
        let counts = match &self.counts {
            Counts::Integers(all) => all.capacity() * std::mem::size_of::<[i16; 9]>(),
            Counts::Values(all) => all.capacity() * std::mem::size_of::<[f64; 9]>(),
        };
        let times = match &self.times {
            Times::Whole(all) => all.capacity() * std::mem::size_of::<u32>(),
            Times::Values(all) => all.capacity() * std::mem::size_of::<f64>(),
        };
        counts + times
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether the counts are kept as 16-bit integers (every one an integer).
    pub fn is_compact(&self) -> bool {
        matches!(self.counts, Counts::Integers(_))
    }

    /// The counts as kept, when they are 16-bit integers (see [`Samples::is_compact`]):
    /// `ax, ay, az, mx, my, mz, gx, gy, gz` a sample.
    pub fn integer_counts(&self) -> Option<&[[i16; 9]]> {
        match &self.counts {
            Counts::Integers(all) => Some(all),
            Counts::Values(_) => None,
        }
    }

    /// Whether the time column is kept as 32-bit whole milliseconds.
    pub fn has_whole_times(&self) -> bool {
        matches!(self.times, Times::Whole(_))
    }

    /// Sample `index`. Panics when `index >= len()`, as indexing does.
    #[inline]
    pub fn at(&self, index: usize) -> RawSample {
        let time_value = self.times.at(index);
        match &self.counts {
            Counts::Integers(counts) => from_channels(counts[index].map(f64::from), time_value),
            Counts::Values(values) => from_channels(values[index], time_value),
        }
    }

    /// Sample `index`'s nine counts, as [`Samples::at`] gives them, with
    /// the time column left at 0 (for the calibrated series, which reads the
    /// times the capture computed from it). Panics when `index >= len()`.
    #[inline(always)]
    pub fn sensors_at(&self, index: usize) -> RawSample {
        match &self.counts {
            Counts::Integers(counts) => from_channels(counts[index].map(f64::from), 0.0),
            Counts::Values(values) => from_channels(values[index], 0.0),
        }
    }

    /// The time column as written at sample `index`. Panics when `index >= len()`.
    pub fn time_value(&self, index: usize) -> f64 {
        self.times.at(index)
    }

    /// The time column as written, one value per sample.
    pub fn time_values(&self) -> impl ExactSizeIterator<Item = f64> + Clone + '_ {
        (0..self.len()).map(|index| self.times.at(index))
    }

    /// Every sample, in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = RawSample> + DoubleEndedIterator + Clone + '_ {
        (0..self.len()).map(|index| self.at(index))
    }

    /// Adds a sample at the end.
    pub fn push(&mut self, sample: RawSample) {
        self.push_values(sample.channels(), sample.time_value);
    }

    /// Adds a sample given as its nine integer counts (file order) and time value.
    pub fn push_counts(&mut self, counts: [i16; 9], time_value: f64) {
        match &mut self.counts {
            Counts::Integers(all) => all.push(counts),
            Counts::Values(all) => all.push(counts.map(f64::from)),
        }
        self.times.put(None, time_value);
    }

    /// Adds a sample given as its nine counts (file order) and time value.
    pub fn push_values(&mut self, values: [f64; 9], time_value: f64) {
        self.put(None, values);
        self.times.put(None, time_value);
    }

    /// Replaces sample `index`. Panics when `index >= len()`.
    pub fn set(&mut self, index: usize, sample: RawSample) {
        self.put(Some(index), sample.channels());
        self.times.put(Some(index), sample.time_value);
    }

    /// Stores nine counts at `index`, or at the end for `None`: as integers
    /// while they all are, else as read (every count from then on).
    fn put(&mut self, index: Option<usize>, values: [f64; 9]) {
        let integers = as_integers(&values);
        if integers.is_none() {
            self.widen();
        }
        match (&mut self.counts, integers) {
            (Counts::Integers(all), Some(integers)) => place(all, index, integers),
            (Counts::Values(all), _) => place(all, index, values),
            // Widened above.
            (Counts::Integers(_), None) => {}
        }
    }

    /// Changes every sample with `change` (its index and the sample).
    pub fn update(&mut self, mut change: impl FnMut(usize, &mut RawSample)) {
        for index in 0..self.len() {
            let mut sample = self.at(index);
            change(index, &mut sample);
            self.set(index, sample);
        }
    }

    /// Appends every sample of `other`.
    pub fn extend_from(&mut self, other: &Samples) {
        match (&mut self.counts, &other.counts) {
            (Counts::Integers(counts), Counts::Integers(more)) => counts.extend_from_slice(more),
            (Counts::Values(all), Counts::Values(more)) => all.extend_from_slice(more),
            (Counts::Values(all), Counts::Integers(more)) => all.extend(more.iter().map(|c| c.map(f64::from))),
            (Counts::Integers(_), Counts::Values(more)) => {
                self.widen();
                if let Counts::Values(all) = &mut self.counts {
                    all.extend_from_slice(more);
                }
            }
        }
        match (&mut self.times, &other.times) {
            (Times::Whole(all), Times::Whole(more)) => all.extend_from_slice(more),
            (Times::Values(all), Times::Values(more)) => all.extend_from_slice(more),
            (Times::Values(all), Times::Whole(more)) => all.extend(more.iter().map(|&v| f64::from(v))),
            (Times::Whole(_), Times::Values(more)) => more.iter().for_each(|&value| self.times.put(None, value)),
        }
    }

    /// Keeps every count as `f64` from now on.
    fn widen(&mut self) {
        if let Counts::Integers(counts) = &self.counts {
            let mut values = Vec::with_capacity(counts.capacity());
            values.extend(counts.iter().map(|c| c.map(f64::from)));
            self.counts = Counts::Values(values);
        }
    }
}

impl PartialEq for Samples {
    /// Equal when every sample reads back the same, however stored.
    fn eq(&self, other: &Samples) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}

impl FromIterator<RawSample> for Samples {
    fn from_iter<I: IntoIterator<Item = RawSample>>(iter: I) -> Samples {
        let iter = iter.into_iter();
        let mut samples = Samples::with_capacity(iter.size_hint().0);
        for sample in iter {
            samples.push(sample);
        }
        samples
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(values: [f64; 9], time_value: f64) -> RawSample {
        from_channels(values, time_value)
    }

    #[test]
    fn integer_counts_are_kept_compact_and_read_back_exactly() {
        let a = sample([-4096.0, 0.0, 4096.0, -4096.0, 2047.0, -2048.0, -32768.0, 32767.0, 1.0], 5.0);
        let b = sample([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1.7e12);
        let samples: Samples = [a, b].into_iter().collect();
        assert!(samples.is_compact());
        assert_eq!(samples.at(0), a);
        assert_eq!(samples.at(1), b);
        assert_eq!(samples.time_values().collect::<Vec<_>>(), [5.0, 1.7e12]);
        // 1.7e12 ms does not fit 32 bits.
        assert!(!samples.has_whole_times());
    }

    #[test]
    fn whole_millisecond_times_are_kept_compact_and_any_other_keeps_every_time_as_read() {
        let at = |time_value| sample([1.0; 9], time_value);
        let whole: Samples = [at(0.0), at(5.0), at(4_294_967_295.0)].into_iter().collect();
        assert!(whole.has_whole_times());
        assert_eq!(whole.time_values().collect::<Vec<_>>(), [0.0, 5.0, 4_294_967_295.0]);
        for odd in [4_294_967_296.0, -1.0, 2.5, -0.0, f64::NAN, f64::INFINITY] {
            let mut samples = whole.clone();
            samples.push(at(odd));
            assert!(!samples.has_whole_times(), "{odd}");
            assert_eq!(samples.time_value(3).to_bits(), odd.to_bits());
            assert_eq!(samples.time_values().take(3).collect::<Vec<_>>(), [0.0, 5.0, 4_294_967_295.0]);
            let mut set = whole.clone();
            set.set(1, at(odd));
            assert_eq!(set.time_value(1).to_bits(), odd.to_bits());
            let mut joined = whole.clone();
            joined.extend_from(&[at(odd)].into_iter().collect());
            let bits = |samples: &Samples| samples.time_values().map(f64::to_bits).collect::<Vec<_>>();
            assert_eq!(bits(&joined), bits(&samples));
        }
    }

    #[test]
    fn a_value_that_is_not_an_integer_count_keeps_every_value_as_read() {
        let a = sample([1.0; 9], 5.0);
        let fractional = sample([1.0, 2.5, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 32.0);
        let large = sample([40000.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 32.0);
        let negative_zero = sample([-0.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 32.0);
        for odd in [fractional, large, negative_zero] {
            let mut samples: Samples = [a].into_iter().collect();
            samples.push(odd);
            assert!(!samples.is_compact());
            assert_eq!(samples.iter().collect::<Vec<_>>(), vec![a, odd]);
            assert_eq!(samples.at(1).accelerometer.x.to_bits(), odd.accelerometer.x.to_bits());
        }
        let mut samples: Samples = [a, a].into_iter().collect();
        samples.set(1, fractional);
        assert_eq!(samples.iter().collect::<Vec<_>>(), vec![a, fractional]);
    }

    #[test]
    fn joining_and_comparing_do_not_depend_on_the_storage() {
        let a = sample([1.0; 9], 5.0);
        let fractional = sample([0.5; 9], 6.0);
        let compact: Samples = [a].into_iter().collect();
        let wide: Samples = [fractional].into_iter().collect();
        let mut joined = compact.clone();
        joined.extend_from(&wide);
        assert_eq!(joined.iter().collect::<Vec<_>>(), vec![a, fractional]);
        let mut other = wide.clone();
        other.extend_from(&compact);
        assert_eq!(other.iter().collect::<Vec<_>>(), vec![fractional, a]);
        let mut widened = compact.clone();
        widened.widen();
        assert!(!widened.is_compact());
        assert_eq!(widened, compact);
    }
}
