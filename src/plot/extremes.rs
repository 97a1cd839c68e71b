//! A series' lowest and highest sample per block, so that a chart of any
//! span reduces it to the screen without reading every sample.
//!
//! A line is drawn from the lowest and highest sample of each of its buckets
//! (see [`super::decimate_stream`]). When a bucket covers whole blocks of
//! [`BLOCK`] samples, its extremes are among those of its blocks: a zoom or
//! a redraw of a million-sample series reads a few thousand blocks, not the
//! samples.

use std::ops::Range;

/// Samples per block.
pub const BLOCK: usize = 64;

/// A sample chosen as a bucket's extreme: its index and value.
type Extreme = (usize, f64);

/// No finite value in the block.
const NONE: u32 = u32::MAX;

/// For each block of [`BLOCK`] samples of a series, the index and value of
/// its lowest and of its highest finite value (the values kept beside the
/// indices, so a reduction reads this summary alone, not the series).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BlockExtremes {
    blocks: Vec<Block>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Block {
    low: u32,
    high: u32,
    low_value: f64,
    high_value: f64,
}

impl BlockExtremes {
    /// The extremes of `value(i)` for `i` in `0..count`, block by block.
    pub fn new(count: usize, value: impl Fn(usize) -> f64) -> BlockExtremes {
        let [extremes] = BlockExtremes::of_channels(count, |i| [value(i)]);
        extremes
    }

    /// None yet, with room for the blocks of `count` samples (see
    /// [`BlockExtremes::extend_channels`]).
    pub fn with_room(count: usize) -> BlockExtremes {
        BlockExtremes { blocks: Vec::with_capacity(count.div_ceil(BLOCK)) }
    }

    /// The extremes of `N` series read together, `values(i)` giving sample
    /// `i` of each: one pass over the samples (a capture's nine channels
    /// are read once, not nine times).
    pub fn of_channels<const N: usize>(count: usize, values: impl FnMut(usize) -> [f64; N]) -> [BlockExtremes; N] {
        let mut all: [BlockExtremes; N] = std::array::from_fn(|_| BlockExtremes::with_room(count));
        BlockExtremes::extend_channels(&mut all, count, count, values);
        all
    }

    /// [`BlockExtremes::of_channels`] of integer channels, one row a sample
    /// (a capture's counts): the same blocks, found comparing the integers
    /// (every one finite), without a float per value (the raw sensors'
    /// chart of a million rows waited 35 to 44 ms for them in the page's
    /// module, 19 ms since).
    pub fn of_integer_channels<const N: usize>(rows: &[[i16; N]]) -> [BlockExtremes; N] {
        let mut all: [BlockExtremes; N] = std::array::from_fn(|_| BlockExtremes::with_room(rows.len()));
        for (block, chunk) in rows.chunks(BLOCK).enumerate() {
            // The first value is each channel's lowest and highest so far;
            // a later one replaces it only when strictly beyond (the earliest wins).
            let (mut low, mut high) = (chunk[0], chunk[0]);
            let (mut low_at, mut high_at) = ([0usize; N], [0usize; N]);
            for (k, row) in chunk.iter().enumerate().skip(1) {
                for c in 0..N {
                    if row[c] < low[c] {
                        (low[c], low_at[c]) = (row[c], k);
                    }
                    if row[c] > high[c] {
                        (high[c], high_at[c]) = (row[c], k);
                    }
                }
            }
            let start = block * BLOCK;
            for (c, series) in all.iter_mut().enumerate() {
                series.blocks.push(Block {
                    low: (start + low_at[c]) as u32,
                    high: (start + high_at[c]) as u32,
                    low_value: f64::from(low[c]),
                    high_value: f64::from(high[c]),
                });
            }
        }
        all
    }

    /// [`BlockExtremes::of_channels`] a run of blocks at a time: adds to
    /// `all` the blocks from where they end up to the one that holds sample
    /// `until` (whole blocks, the last of `count` samples cut short), so that
    /// a long pass can stop and go on later with the same result.
    pub fn extend_channels<const N: usize>(
        all: &mut [BlockExtremes; N],
        count: usize,
        until: usize,
        mut values: impl FnMut(usize) -> [f64; N],
    ) {
        let start = all.first().map_or(0, |e| e.blocks.len());
        for block in start..until.min(count).div_ceil(BLOCK) {
            let mut extremes = [Block { low: NONE, high: NONE, low_value: f64::INFINITY, high_value: f64::NEG_INFINITY }; N];
            for i in block * BLOCK..((block + 1) * BLOCK).min(count) {
                for (e, v) in extremes.iter_mut().zip(values(i)) {
                    if v.is_finite() {
                        if v < e.low_value {
                            (e.low, e.low_value) = (i as u32, v);
                        }
                        if v > e.high_value {
                            (e.high, e.high_value) = (i as u32, v);
                        }
                    }
                }
            }
            for (series, e) in all.iter_mut().zip(extremes) {
                series.blocks.push(e);
            }
        }
    }

    /// [`BlockExtremes::extend_channels`] for values that cost much more
    /// than a key that orders them (an angle's atan2 against a ratio):
    /// `keys(i)` gives sample `i`'s keys, `value(i, channel)` one of its
    /// values. A key that is not NaN must belong to a finite value, and two
    /// keys more than `tolerance` apart must order their values strictly the
    /// same way; a NaN key says nothing, and its value is computed. A value
    /// is computed only where a key comes within `tolerance` of a block's
    /// lowest or highest so far, and for each block's extremes once it is
    /// done, so the result is the same as that of `extend_channels` over the
    /// values, ties included (the earliest wins), for a few values a block
    /// instead of each.
    pub fn extend_channels_keyed<const N: usize>(
        all: &mut [BlockExtremes; N],
        count: usize,
        until: usize,
        tolerance: f64,
        mut keys: impl FnMut(usize) -> [f64; N],
        value: impl Fn(usize, usize) -> f64,
    ) {
        let start = all.first().map_or(0, |e| e.blocks.len());
        for block in start..until.min(count).div_ceil(BLOCK) {
            let mut extremes = [[None::<Candidate>; 2]; N];
            for i in block * BLOCK..((block + 1) * BLOCK).min(count) {
                for (channel, (pair, key)) in extremes.iter_mut().zip(keys(i)).enumerate() {
                    let [low, high] = pair;
                    Candidate::offer(low, i, key, tolerance, std::cmp::Ordering::Less, |j| value(j, channel));
                    Candidate::offer(high, i, key, tolerance, std::cmp::Ordering::Greater, |j| value(j, channel));
                }
            }
            for (channel, (series, [low, high])) in all.iter_mut().zip(extremes).enumerate() {
                let settle = |c: Option<Candidate>, none: f64| {
                    c.map_or((NONE, none), |c| (c.index as u32, c.value.unwrap_or_else(|| value(c.index, channel))))
                };
                let ((low, low_value), (high, high_value)) = (settle(low, f64::INFINITY), settle(high, f64::NEG_INFINITY));
                series.blocks.push(Block { low, high, low_value, high_value });
            }
        }
    }

    /// How many samples it summarises at most.
    pub fn capacity(&self) -> usize {
        self.blocks.len() * BLOCK
    }

    /// Each block as `(index of its lowest, index of its highest, lowest,
    /// highest)`, an index `u32::MAX` for a block with no finite value: for
    /// sending to another worker ([`BlockExtremes::from_blocks`] reads them).
    pub fn blocks(&self) -> impl ExactSizeIterator<Item = (u32, u32, f64, f64)> + '_ {
        self.blocks.iter().map(|b| (b.low, b.high, b.low_value, b.high_value))
    }

    /// The extremes of a series of `count` samples from its blocks as
    /// [`BlockExtremes::blocks`] gave them; `None` unless there is a block
    /// for each [`BLOCK`] samples and each index lies in its own block, so
    /// a chart never reads past the series.
    pub fn from_blocks(count: usize, blocks: Vec<(u32, u32, f64, f64)>) -> Option<BlockExtremes> {
        let inside = |k: usize, index: u32| index == NONE || (k * BLOCK..((k + 1) * BLOCK).min(count)).contains(&(index as usize));
        let valid = blocks.len() == count.div_ceil(BLOCK) && blocks.iter().enumerate().all(|(k, b)| inside(k, b.0) && inside(k, b.1));
        valid.then(|| BlockExtremes {
            blocks: blocks.into_iter().map(|(low, high, low_value, high_value)| Block { low, high, low_value, high_value }).collect(),
        })
    }
}

/// A block's lowest or highest so far in
/// [`BlockExtremes::extend_channels_keyed`]: the sample, its key, and its
/// value once computed.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    index: usize,
    key: f64,
    value: Option<f64>,
}

impl Candidate {
    /// Offers sample `index` with `key` to `best`, kept when its value is
    /// strictly `beyond` (less, for the lowest; greater, for the highest)
    /// the best's, as `extend_channels` keeps it; `value` computes a
    /// sample's value where the keys cannot tell.
    fn offer(
        best: &mut Option<Candidate>,
        index: usize,
        key: f64,
        tolerance: f64,
        beyond: std::cmp::Ordering,
        value: impl Fn(usize) -> f64,
    ) {
        let Some(current) = best else {
            if !key.is_nan() {
                *best = Some(Candidate { index, key, value: None });
            } else {
                let v = value(index);
                *best = v.is_finite().then_some(Candidate { index, key, value: Some(v) });
            }
            return;
        };
        // How far `key` is beyond the best's, in the direction that keeps it.
        let ahead = if beyond == std::cmp::Ordering::Greater { key - current.key } else { current.key - key };
        if ahead > tolerance {
            *best = Some(Candidate { index, key, value: None });
        } else if ahead < -tolerance {
            // Certainly not beyond it.
        } else {
            // Too close to tell by the keys, or a NaN key: the values decide.
            let v = value(index);
            let held = *current.value.get_or_insert_with(|| value(current.index));
            if v.is_finite() && v.partial_cmp(&held) == Some(beyond) {
                *best = Some(Candidate { index, key, value: Some(v) });
            }
        }
    }
}

/// Whether [`reduce_with`] reads every sample of `range`, so that a caller
/// drawing several lines of the same samples can read each sample once:
/// when it has no more than `max_points` samples, when its blocks would be
/// coarser than two of the `max_points / 2` columns it is reduced to (fewer
/// than `max_points / 4` blocks), or when it reaches beyond `extremes`.
pub fn reads_every_sample(range: &Range<usize>, extremes: &BlockExtremes, max_points: usize) -> bool {
    let count = range.len();
    count <= max_points.max(2) || count < BLOCK * (max_points / 4).max(1) || range.end > extremes.capacity()
}

/// The points of `range` reduced to at most about `max_points`: the lowest
/// and highest sample of each bucket, in time order. Buckets are whole
/// groups of blocks, read from `extremes`, but for the partial blocks at the
/// two ends, read sample by sample; a span too short for that is read whole
/// (see [`super::decimate_stream`]).
pub fn reduce_with(
    range: Range<usize>,
    time: &impl Fn(usize) -> f64,
    value: &impl Fn(usize) -> f64,
    extremes: &BlockExtremes,
    max_points: usize,
) -> Vec<(f64, f64)> {
    let count = range.len();
    let buckets = (max_points / 2).max(1);
    let size = count.div_ceil(buckets);
    if reads_every_sample(&range, extremes, max_points) {
        let points = range.map(|i| (time(i), value(i))).filter(|(t, v)| t.is_finite() && v.is_finite());
        return super::decimate_stream(points, count, max_points);
    }
    let blocks_per_bucket = size.div_ceil(BLOCK);
    let mut kept = Vec::with_capacity(2 * buckets + 4);
    // Keeps a bucket's lowest and highest sample, (index, value), in time order.
    let mut keep = |low: Option<Extreme>, high: Option<Extreme>| {
        let (Some(low), Some(high)) = (low, high) else { return };
        for (i, v) in if low.0 <= high.0 { [low, high] } else { [high, low] } {
            let point = (time(i), v);
            if point.0.is_finite() && kept.last() != Some(&point) {
                kept.push(point);
            }
        }
    };
    // The lowest and highest of a span read sample by sample; the earliest wins a tie.
    let samples = |span: Range<usize>| {
        let (mut low, mut high): (Option<Extreme>, Option<Extreme>) = (None, None);
        for i in span {
            let v = value(i);
            if !v.is_finite() {
                continue;
            }
            if low.is_none_or(|(_, l)| v < l) {
                low = Some((i, v));
            }
            if high.is_none_or(|(_, h)| v > h) {
                high = Some((i, v));
            }
        }
        (low, high)
    };
    let first_block = range.start.div_ceil(BLOCK);
    let last_block = range.end / BLOCK;
    let (low, high) = samples(range.start..(first_block * BLOCK).min(range.end));
    keep(low, high);
    let mut block = first_block;
    while block < last_block {
        let end = (block + blocks_per_bucket).min(last_block);
        let (mut low, mut high): (Option<Extreme>, Option<Extreme>) = (None, None);
        for b in &extremes.blocks[block..end] {
            if b.low == NONE {
                continue;
            }
            if low.is_none_or(|(_, v)| b.low_value < v) {
                low = Some((b.low as usize, b.low_value));
            }
            if high.is_none_or(|(_, v)| b.high_value > v) {
                high = Some((b.high as usize, b.high_value));
            }
        }
        keep(low, high);
        block = end;
    }
    let (low, high) = samples((last_block * BLOCK).max(range.start)..range.end);
    keep(low, high);
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_channels_give_the_blocks_their_values_give() {
        // Rows with ties (a channel held still, another of few values),
        // both ends of i16, and a last block cut short; and no rows.
        let mut state = 7u32;
        let rows: Vec<[i16; 4]> = (0..3 * BLOCK + 17)
            .map(|i| {
                state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let ends = [i16::MIN, i16::MAX, 0][i % 3];
                [(state >> 16) as i16, 5, ((state >> 8) % 3) as i16 - 1, if i % 7 == 0 { ends } else { (i as i16) % 40 - 20 }]
            })
            .collect();
        for rows in [&rows[..], &rows[..BLOCK], &rows[..1], &[]] {
            let by_values = BlockExtremes::of_channels(rows.len(), |i| rows[i].map(f64::from));
            assert_eq!(BlockExtremes::of_integer_channels(rows), by_values, "{} rows", rows.len());
        }
        // The ties went to the earliest sample, as for the values.
        let [_, held, ..] = BlockExtremes::of_integer_channels(&rows);
        assert!(held.blocks().enumerate().all(|(k, (low, high, _, _))| low as usize == k * BLOCK && high as usize == k * BLOCK));
    }

    #[test]
    fn blocks_sent_elsewhere_come_back_the_same_and_nothing_out_of_place_is_taken() {
        // 150 samples: two whole blocks and one of 22, a gap of no finite value in the first.
        let values: Vec<f64> = (0..150).map(|i| if i < 10 { f64::NAN } else { ((i * 37) % 101) as f64 - 50.0 }).collect();
        let extremes = BlockExtremes::new(values.len(), |i| values[i]);
        let blocks: Vec<_> = extremes.blocks().collect();
        assert_eq!(blocks.len(), 3);
        assert_eq!(BlockExtremes::from_blocks(150, blocks.clone()), Some(extremes.clone()));
        // A block too many or too few, or an index outside its own block, is refused.
        assert_eq!(BlockExtremes::from_blocks(100, blocks.clone()), None);
        assert_eq!(BlockExtremes::from_blocks(150, blocks[..2].to_vec()), None);
        let mut outside = blocks.clone();
        outside[2].1 = 150;
        assert_eq!(BlockExtremes::from_blocks(150, outside), None);
        let mut elsewhere = blocks;
        elsewhere[0].0 = 64;
        assert_eq!(BlockExtremes::from_blocks(150, elsewhere), None);
        let empty = BlockExtremes::new(64, |_| f64::NAN);
        assert_eq!(empty.blocks().next(), Some((NONE, NONE, f64::INFINITY, f64::NEG_INFINITY)));
        assert_eq!(BlockExtremes::from_blocks(64, empty.blocks().collect()), Some(empty));
    }

    #[test]
    fn extremes_by_keys_are_those_of_every_value_ties_and_gaps_included() {
        // Values with runs of ties, NaN and infinite gaps; keys that order
        // them only to within 1 (whole numbers below the values), or say
        // nothing (NaN) now and then.
        let values: Vec<f64> = (0..1000)
            .map(|i| match i % 97 {
                0..=4 => f64::NAN,
                5 => f64::INFINITY,
                _ if (300..340).contains(&i) => 2.5,
                _ => ((i * 7919) % 200) as f64 * 0.25 - 20.0,
            })
            .collect();
        let key = |i: usize| match values[i] {
            v if !v.is_finite() || i % 11 == 0 => f64::NAN,
            v => v.floor(),
        };
        let plain = BlockExtremes::new(values.len(), |i| values[i]);
        for tolerance in [1.0, 3.0, 1e9] {
            // In one run, and in runs that stop part-way through a block.
            for until in [values.len(), 100, 640] {
                let mut keyed = [BlockExtremes::with_room(values.len())];
                let computed = std::cell::Cell::new(0);
                let value = |i: usize, _| {
                    computed.set(computed.get() + 1);
                    values[i]
                };
                BlockExtremes::extend_channels_keyed(&mut keyed, values.len(), until, tolerance, |i| [key(i)], value);
                BlockExtremes::extend_channels_keyed(&mut keyed, values.len(), values.len(), tolerance, |i| [key(i)], value);
                assert_eq!(keyed[0], plain, "tolerance {tolerance}, until {until}");
                // Coarse as the keys are, fewer values are computed than
                // there are samples (each offered as a lowest and a highest).
                if tolerance == 1.0 {
                    assert!(computed.get() < values.len(), "{} values computed", computed.get());
                }
            }
        }
    }

    /// The same reduction by reading every sample of each bucket.
    fn by_samples(range: Range<usize>, values: &[f64], max_points: usize) -> Vec<(f64, f64)> {
        let size = range.len().div_ceil(max_points / 2).div_ceil(BLOCK) * BLOCK;
        let mut edges = vec![range.start];
        let mut at = range.start.div_ceil(BLOCK) * BLOCK;
        while at < range.end / BLOCK * BLOCK {
            edges.push(at);
            at = (at + size).min(range.end / BLOCK * BLOCK);
        }
        edges.extend([range.end / BLOCK * BLOCK, range.end]);
        edges.dedup();
        let mut kept: Vec<(f64, f64)> = Vec::new();
        for pair in edges.windows(2) {
            let finite: Vec<usize> = (pair[0]..pair[1]).filter(|&i| values[i].is_finite()).collect();
            let Some(&low) = finite.iter().min_by(|&&a, &&b| values[a].total_cmp(&values[b]).then(a.cmp(&b))) else { continue };
            let high = *finite.iter().max_by(|&&a, &&b| values[a].total_cmp(&values[b]).then(b.cmp(&a))).unwrap();
            for i in [low.min(high), low.max(high)] {
                let point = (i as f64 * 0.01, values[i]);
                if kept.last() != Some(&point) {
                    kept.push(point);
                }
            }
        }
        kept
    }

    #[test]
    fn whole_blocks_give_the_extremes_every_sample_gives() {
        // A wavy series with spikes and gaps (NaN), a million samples long.
        let values: Vec<f64> = (0..1_000_003)
            .map(|i| match i {
                _ if i % 99_991 == 7 => f64::NAN,
                _ if i % 77_777 == 3 => 50.0 + i as f64 * 1e-6,
                _ => (i as f64 * 1e-4).sin() + ((i as u64 * 7919) % 13) as f64 * 1e-3,
            })
            .collect();
        let extremes = BlockExtremes::new(values.len(), |i| values[i]);
        let (time, value) = (|i: usize| i as f64 * 0.01, |i: usize| values[i]);
        // Spans of one, two and more blocks a bucket, and of whole and cut blocks.
        let spans = [0..values.len(), 12_345..987_654, 500_001..500_001 + 300_000, 64..64 + 2 * 64 * 2000, 3..2 * 64 * 4000 + 5];
        for range in spans.into_iter().chain([1000..1000 + 4000 * 50, 7..7 + 64 * 1000, 64..64 + 100_000, 5..5 + 64 * 2000 + 63]) {
            let reduced = reduce_with(range.clone(), &time, &value, &extremes, 4000);
            assert_eq!(reduced, by_samples(range.clone(), &values, 4000), "{range:?}");
            assert!(reduced.len() <= 4000 + 4, "{range:?}: {} points", reduced.len());
            assert!(reduced.windows(2).all(|w| w[0].0 < w[1].0));
            // Every spike in the range survives.
            for spike in range.clone().filter(|i| i % 77_777 == 3) {
                assert!(reduced.contains(&(time(spike), values[spike])), "{range:?}: spike at {spike}");
            }
        }
        // A span too short for blocks of two columns at most is read sample by sample.
        let short = 1000..1000 + 64 * 1000 - 1;
        assert!(reads_every_sample(&short, &extremes, 4000) && !reads_every_sample(&(1000..1000 + 64 * 1000), &extremes, 4000));
        let points = short.clone().map(|i| (time(i), values[i])).filter(|p| p.1.is_finite());
        assert_eq!(reduce_with(short.clone(), &time, &value, &extremes, 4000), super::super::decimate_stream(points, short.len(), 4000));
    }
}
