//! Small descriptive statistics over `f64` slices.

/// Arithmetic mean; 0 for an empty slice.
pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        0.0
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

/// Population standard deviation; 0 for an empty slice.
pub fn standard_deviation(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mean = mean(values);
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64).sqrt()
}

/// The `p`-th percentile (0–100) by linear interpolation between closest
/// ranks; 0 for an empty slice. Reorders `values`; O(n) by selection, not a
/// sort, so a million samples cost a few milliseconds. NaN ranks last.
pub fn percentile_in_place(values: &mut [f64], p: f64) -> f64 {
    match values.len() {
        0 => 0.0,
        1 => values[0],
        n => match few_distinct(values.iter().copied()) {
            Some(counted) => percentile_of_counted(&counted, n, p),
            None => interpolated(n, p, |below| adjacent_ranks(values, below)),
        },
    }
}

/// The `k`-th and `k + 1`-th smallest of `values` (the `k`-th twice when it
/// is the last), by selection; reorders `values`. `k` must be a position in it.
pub(crate) fn adjacent_ranks(values: &mut [f64], k: usize) -> (f64, f64) {
    let (_, &mut low, above) = values.select_nth_unstable_by(k, f64::total_cmp);
    // The next rank is the least of what selection put above.
    (low, above.iter().copied().min_by(f64::total_cmp).unwrap_or(low))
}

/// The `p`-th percentile of `n ≥ 2` values by linear interpolation between
/// closest ranks, `ranks(k)` giving the `k`-th and `k + 1`-th smallest.
pub(crate) fn interpolated(n: usize, p: f64, ranks: impl FnOnce(usize) -> (f64, f64)) -> f64 {
    let rank = (p / 100.0).clamp(0.0, 1.0) * (n - 1) as f64;
    let below = rank.floor() as usize;
    let fraction = rank - below as f64;
    let (low, high) = ranks(below);
    if fraction == 0.0 {
        low
    } else {
        low + (high - low) * fraction
    }
}

/// [`interpolated`] over the `n ≥ 2` values [`few_distinct`] counted.
fn percentile_of_counted(counted: &[(f64, usize)], n: usize, p: f64) -> f64 {
    interpolated(n, p, |below| (ranked(counted, below), ranked(counted, (below + 1).min(n - 1))))
}

/// Several percentiles of `values` at once, each as [`percentile_in_place`]
/// gives it, for `ps` in increasing order: each selection works only on
/// what the one before left above it (the median and the 95th percentile of
/// a million samples select among 1.5 million values, not 2 million).
/// The values may be kept in single precision (half the memory of a long
/// series kept only for its quantiles); they are interpolated in double.
pub fn percentiles_in_place<T: Ranked, const N: usize>(values: &mut [T], ps: [f64; N]) -> [f64; N] {
    let mut from = 0;
    ps.map(|p| {
        let n = values.len();
        match n {
            0 => return 0.0,
            1 => return values[0].into(),
            _ => {}
        }
        let rank = (p / 100.0).clamp(0.0, 1.0) * (n - 1) as f64;
        let below = (rank.floor() as usize).max(from);
        let (_, &mut low, above) = values[from..].select_nth_unstable_by(below - from, T::order);
        let (low, fraction) = (low.into(), rank - below as f64);
        let value = if fraction <= 0.0 {
            low
        } else {
            let high = above.iter().copied().min_by(T::order).map_or(low, Into::into);
            low + (high - low) * fraction
        };
        from = below;
        value
    })
}

/// A float that selection can rank: `f64`, or `f32` where a series is kept
/// in half the memory.
pub trait Ranked: Copy + Into<f64> {
    /// The total order (NaN last), as `total_cmp` gives it.
    fn order(&self, other: &Self) -> std::cmp::Ordering;
}

impl Ranked for f64 {
    fn order(&self, other: &Self) -> std::cmp::Ordering {
        self.total_cmp(other)
    }
}

impl Ranked for f32 {
    fn order(&self, other: &Self) -> std::cmp::Ordering {
        self.total_cmp(other)
    }
}

/// An `f32` kept as the unsigned integer that orders as `f32::total_cmp`
/// orders the floats: selection then compares integers, where `total_cmp`
/// turns both floats into such integers at every comparison (a median and
/// a 95th percentile of a million took 2.8 instead of 4.1 ms natively).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OrderedF32(u32);

/// The sign bit of an `f32`.
const SIGN: u32 = 1 << 31;

impl From<f32> for OrderedF32 {
    fn from(value: f32) -> Self {
        let bits = value.to_bits();
        // A negative value's other bits are reversed (its size counts
        // downwards), then the sign bit set for a positive one.
        OrderedF32(bits ^ ((((bits as i32) >> 31) as u32) >> 1) ^ SIGN)
    }
}

impl From<OrderedF32> for f32 {
    fn from(OrderedF32(key): OrderedF32) -> Self {
        let bits = key ^ SIGN;
        f32::from_bits(bits ^ ((((bits as i32) >> 31) as u32) >> 1))
    }
}

impl From<OrderedF32> for f64 {
    fn from(key: OrderedF32) -> Self {
        f64::from(f32::from(key))
    }
}

impl Ranked for OrderedF32 {
    fn order(&self, other: &Self) -> std::cmp::Ordering {
        self.0.cmp(&other.0)
    }
}

/// Sorts a few values (a few dozen at most: it takes time growing as the
/// square of their count) by `less`, stably, by insertion: each type the
/// standard library's sorts are given adds their 3 to 6 KB to the page's
/// module, for these a handful of values each.
pub fn sort_few_by<T>(values: &mut [T], less: impl Fn(&T, &T) -> bool) {
    for i in 1..values.len() {
        let mut j = i;
        while j > 0 && less(&values[j], &values[j - 1]) {
            values.swap(j, j - 1);
            j -= 1;
        }
    }
}

/// The median (the mean of the middle two for an even count); 0 for an
/// empty slice. Reorders `values`; O(n).
pub fn median_in_place(values: &mut [f64]) -> f64 {
    percentile_in_place(values, 50.0)
}

/// The median of a copy of `values` (none is made when they hold at most
/// 16 distinct values, as sample intervals do); O(n).
pub fn median(values: &[f64]) -> f64 {
    match few_distinct(values.iter().copied()) {
        Some(counted) if values.len() > 1 => percentile_of_counted(&counted, values.len(), 50.0),
        _ => median_in_place(&mut values.to_vec()),
    }
}

/// The lower median: of the middle two, the smaller; 0 for an empty slice.
/// Reorders `values`; O(n).
pub fn lower_median_in_place(values: &mut [f64]) -> f64 {
    match few_distinct(values.iter().copied()) {
        Some(counted) => lower_median_of_counted(&counted),
        None => lower_median_by_selection(values),
    }
}

/// [`lower_median_in_place`] of `values` as they come: counted as they
/// come when they hold at most 16 distinct values (as sample intervals
/// do), with none kept; else kept and selected.
pub fn lower_median_of(values: impl Iterator<Item = f64> + Clone) -> f64 {
    match few_distinct(values.clone()) {
        Some(counted) => lower_median_of_counted(&counted),
        None => lower_median_by_selection(&mut values.collect::<Vec<f64>>()),
    }
}

/// The lower median of the values [`few_distinct`] counted; 0 for none.
fn lower_median_of_counted(counted: &[(f64, usize)]) -> f64 {
    match counted.iter().map(|&(_, count)| count).sum::<usize>() {
        0 => 0.0,
        n => ranked(counted, (n - 1) / 2),
    }
}

/// The lower median of `values` (at least one) by selection; reorders them.
fn lower_median_by_selection(values: &mut [f64]) -> f64 {
    *values.select_nth_unstable_by((values.len() - 1) / 2, f64::total_cmp).1
}

/// The distinct values of `values` with how often each occurs, in
/// `f64::total_cmp`'s order, when there are at most 16 of them (a capture's
/// sample intervals in ms, say); `None` as soon as a 17th turns up (for
/// readings that vary, within the first few dozen values).
fn few_distinct(values: impl IntoIterator<Item = f64>) -> Option<Vec<(f64, usize)>> {
    const MOST: usize = 16;
    let mut distinct: Vec<(f64, usize)> = Vec::with_capacity(MOST);
    let mut last = 0;
    for value in values {
        // Most values repeat the one before: look there first.
        let same = |&(seen, _): &(f64, usize)| seen.to_bits() == value.to_bits();
        if distinct.get(last).is_some_and(same) {
            distinct[last].1 += 1;
        } else if let Some(at) = distinct.iter().position(same) {
            distinct[at].1 += 1;
            last = at;
        } else if distinct.len() < MOST {
            distinct.push((value, 1));
            last = distinct.len() - 1;
        } else {
            return None;
        }
    }
    sort_few_by(&mut distinct, |a, b| a.0.total_cmp(&b.0).is_lt());
    Some(distinct)
}

/// The `k`-th smallest (from 0) of the values [`few_distinct`] counted.
fn ranked(counted: &[(f64, usize)], k: usize) -> f64 {
    let mut below = 0;
    counted
        .iter()
        .find(|&&(_, count)| {
            below += count;
            below > k
        })
        .map_or(f64::NAN, |&(value, _)| value)
}

/// Smallest and largest value (NaN ignored); `(0, 0)` for an empty slice.
pub fn min_max(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), &v| (low.min(v), high.max(v)))
}

/// MATLAB's `mode`: the most frequent value; among equally frequent values
/// the smallest. `None` for an empty slice. −0 and 0 count as one value, as
/// in MATLAB; a NaN is never equal to anything, so it is never the mode
/// unless every value occurs once (then the smallest in IEEE total order
/// is, as MATLAB's sort would have it). O(n) (see [`matlab_mode_in_place`]).
pub fn matlab_mode(values: &[f64]) -> Option<f64> {
    matlab_mode_in_place(&mut values.to_vec())
}

/// [`matlab_mode`] reordering `values` themselves rather than a copy.
///
/// Only a value that occurs twice can be the mode unless none does, and
/// the relative errors it is asked for are nearly all distinct: so a first
/// pass marks each value's bucket in a table of bits (16 buckets a value),
/// a second gathers the values whose bucket was hit twice or more (every
/// copy of a repeated value, and the few that merely share a bucket), and
/// only those are sorted, by radix, and scanned for their runs. With no
/// run longer than one, the smallest value is the mode. Beyond about a
/// million values the table stays at 2²⁴ bits: more values then
/// share a bucket and are sorted, which costs less than a table too large
/// for the processor's caches (five million values: 80 instead of 240 ms a
/// pass natively, 30 ms more sorting).
pub fn matlab_mode_in_place(values: &mut [f64]) -> Option<f64> {
    if values.len() <= DIRECT_MODE {
        return mode_of_sorted_runs(values);
    }
    // The table's size in bits, a power of two.
    let bits =
        values.len().saturating_mul(16).checked_next_power_of_two().map_or(MODE_TABLE_BITS, usize::trailing_zeros).min(MODE_TABLE_BITS);
    let bucket = |value: f64| {
        // −0 and 0 are one value: they must share a bucket.
        let key = if value == 0.0 { 0 } else { value.to_bits() };
        (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - bits)) as usize
    };
    let words = (1usize << bits) / 64;
    let (mut seen, mut again) = (vec![0u64; words], vec![0u64; words]);
    for &value in values.iter() {
        let at = bucket(value);
        let (word, bit) = (at / 64, 1u64 << (at % 64));
        again[word] |= seen[word] & bit;
        seen[word] |= bit;
    }
    let mut smallest = values[0];
    let mut kept = 0;
    for i in 0..values.len() {
        let value = values[i];
        if value.total_cmp(&smallest).is_lt() {
            smallest = value;
        }
        let at = bucket(value);
        if again[at / 64] & (1u64 << (at % 64)) != 0 {
            values.swap(kept, i);
            kept += 1;
        }
    }
    match most_frequent_run(&mut values[..kept]) {
        Some((value, count)) if count > 1 => Some(value),
        _ => Some(if smallest == 0.0 { 0.0 } else { smallest }),
    }
}

/// The largest table of buckets [`matlab_mode_in_place`] marks, in bits
/// (two of 2 MiB): 16 buckets a value up to 2²⁰ values.
const MODE_TABLE_BITS: u32 = 24;

/// At most this many values are sorted whole for their mode.
const DIRECT_MODE: usize = 1024;

/// The mode by sorting every value and scanning its runs.
fn mode_of_sorted_runs(values: &mut [f64]) -> Option<f64> {
    most_frequent_run(values).map(|(value, _)| value)
}

/// Sorts `values` (IEEE total order) and returns the first of its longest
/// runs of equal values (−0 as 0) with its length.
fn most_frequent_run(values: &mut [f64]) -> Option<(f64, usize)> {
    radsort::sort(values);
    let mut best: Option<(f64, usize)> = None;
    let mut i = 0;
    while i < values.len() {
        let value = values[i];
        let mut j = i + 1;
        while j < values.len() && values[j] == value {
            j += 1;
        }
        // Strictly greater: on a tie the earlier (smaller) value stays.
        if best.is_none_or(|(_, count)| j - i > count) {
            best = Some((if value == 0.0 { 0.0 } else { value }, j - i));
        }
        i = j;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_at_once_equal_one_at_a_time() {
        let values: Vec<f64> =
            (0..10_001).map(|i| if i % 997 == 0 { f64::NAN } else { ((i * 7919) % 1009) as f64 * 0.5 - 100.0 }).collect();
        for count in [0, 1, 2, 3, 10, 1000, 10_001] {
            let ps = [0.0, 12.5, 50.0, 95.0, 99.9, 100.0];
            let at_once = percentiles_in_place(&mut values[..count].to_vec(), ps);
            for (p, got) in ps.iter().zip(at_once) {
                let alone = percentile_in_place(&mut values[..count].to_vec(), *p);
                assert!(got == alone || (got.is_nan() && alone.is_nan()), "{count} values, p{p}: {got} against {alone}");
            }
        }
    }

    #[test]
    fn percentiles_of_single_precision_values_are_those_of_the_same_values_in_double() {
        let single: Vec<f32> = (0..5_001).map(|i| ((i * 7919) % 1013) as f32 * 0.37 - 20.0).collect();
        let double: Vec<f64> = single.iter().map(|&v| f64::from(v)).collect();
        let ps = [0.0, 50.0, 95.0, 100.0];
        assert_eq!(percentiles_in_place(&mut single.clone(), ps), percentiles_in_place(&mut double.clone(), ps));
        assert_eq!(percentiles_in_place(&mut [2.5f32], [50.0]), [2.5]);
        assert_eq!(percentiles_in_place(&mut Vec::<f32>::new(), [50.0]), [0.0]);
    }

    #[test]
    fn a_few_sorted_by_insertion_are_as_a_stable_sort_leaves_them() {
        // Pairs of a key with many equals and their first position, so
        // that stability shows; NaN and the zeros among the keys.
        let keys = [3.0, -0.0, 1.0, f64::NAN, 0.0, 3.0, -2.0, 1.0, 1.0, f64::INFINITY, -2.0, 0.0];
        for count in 0..=keys.len() {
            let mut few: Vec<(f64, usize)> = keys[..count].iter().copied().zip(0..).collect();
            let mut stable = few.clone();
            stable.sort_by(|a, b| a.0.total_cmp(&b.0));
            sort_few_by(&mut few, |a, b| a.0.total_cmp(&b.0).is_lt());
            let bits = |v: &[(f64, usize)]| v.iter().map(|(k, i)| (k.to_bits(), *i)).collect::<Vec<_>>();
            assert_eq!(bits(&few), bits(&stable), "{count} values");
        }
    }

    #[test]
    fn single_precision_by_integer_keys_ranks_as_total_cmp() {
        let specials = [0.0f32, -0.0, f32::NAN, -f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MIN_POSITIVE, -1e-45, f32::MAX, f32::MIN];
        let mut values: Vec<f32> = (0..20_001).map(|i| ((i * 7919) % 2003) as f32 * 0.37 - 300.0).collect();
        values.extend(specials);
        for &v in &values {
            assert_eq!(f32::from(OrderedF32::from(v)).to_bits(), v.to_bits(), "{v} back from its key");
        }
        // Neighbours, and every pair of the special values.
        let pairs = values.windows(2).map(|w| (w[0], w[1])).chain(specials.iter().flat_map(|&a| specials.map(|b| (a, b))));
        for (a, b) in pairs {
            assert_eq!(OrderedF32::from(a).order(&OrderedF32::from(b)), a.total_cmp(&b), "{a} against {b}");
        }
        let ps = [0.0, 50.0, 95.0, 100.0];
        let by_float = percentiles_in_place(&mut values.clone(), ps);
        let by_key = percentiles_in_place(&mut values.iter().map(|&v| OrderedF32::from(v)).collect::<Vec<_>>(), ps);
        assert_eq!(by_key.map(f64::to_bits), by_float.map(f64::to_bits));
    }

    #[test]
    fn mode_prefers_the_most_frequent_value() {
        assert_eq!(matlab_mode(&[3.0, 1.0, 3.0, 2.0]), Some(3.0));
    }

    #[test]
    fn mode_breaks_ties_towards_the_smallest() {
        assert_eq!(matlab_mode(&[5.0, 2.0, 9.0, 4.0]), Some(2.0));
        assert_eq!(matlab_mode(&[7.0, 7.0, -1.0, -1.0, 3.0]), Some(-1.0));
        // −0 and 0 are one value, as MATLAB compares them.
        assert_eq!(matlab_mode(&[1.0, -0.0, 1.0, 0.0, 2.0]), Some(0.0));
    }

    #[test]
    fn mode_by_candidates_is_the_mode_of_every_value_sorted() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
        let specials = [0.0, -0.0, f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e-300, -2.5];
        for size in [DIRECT_MODE + 1, 3000, 20_000, 200_000] {
            // From every value distinct to a few values many times, with
            // the special values mixed in or not.
            for distinct in [usize::MAX, size, size / 2, 50, 3, 1] {
                for special_share in [0.0, 0.001, 0.3] {
                    let values: Vec<f64> = (0..size)
                        .map(|_| {
                            if rng.random::<f64>() < special_share {
                                specials[rng.random_range(0..specials.len())]
                            } else if distinct == usize::MAX {
                                rng.random::<f64>() * 4.0 - 1.0
                            } else {
                                (rng.random_range(0..distinct) as f64 - 1.0) * 0.37
                            }
                        })
                        .collect();
                    let by_candidates = matlab_mode(&values).unwrap();
                    let by_sorting = mode_of_sorted_runs(&mut values.clone()).unwrap();
                    assert_eq!(
                        by_candidates.to_bits(),
                        by_sorting.to_bits(),
                        "{size} values, {distinct} distinct, {special_share} special: {by_candidates} against {by_sorting}"
                    );
                }
            }
        }
        // A value that occurs twice among a million distinct ones, and its tie.
        let mut values: Vec<f64> = (0..1_000_000).map(|i| 1.0 + i as f64 * 1e-7).collect();
        values[999_999] = values[400_000];
        assert_eq!(matlab_mode(&values), Some(values[400_000]));
        values[0] = values[500_000];
        assert_eq!(matlab_mode(&values), Some(values[400_000]));
        values[1] = -0.0;
        values[2] = 0.0;
        assert_eq!(matlab_mode(&values).map(f64::to_bits), Some(0.0f64.to_bits()));
        // Past the table's largest size (fewer buckets than 16 a value): a
        // pair among three million distinct values, then none, then a triple.
        let size = 3 << 20;
        assert!(size * 16 > 1 << MODE_TABLE_BITS);
        let mut values: Vec<f64> = (0..size).map(|i| 2.0 - i as f64 * 1e-7).collect();
        values[17] = values[size - 5];
        assert_eq!(matlab_mode(&values), Some(values[17]));
        values[17] = 3.0;
        assert_eq!(matlab_mode(&values), Some(values[size - 1]));
        let mut shuffled = values.clone();
        for i in (1..size).rev() {
            shuffled.swap(i, rng.random_range(0..=i));
        }
        (shuffled[10], shuffled[20], shuffled[30]) = (0.5, 0.5, 0.5);
        assert_eq!(matlab_mode(&shuffled), mode_of_sorted_runs(&mut shuffled.clone()));
        assert_eq!(matlab_mode(&shuffled), Some(0.5));
    }

    #[test]
    fn mode_of_nothing_is_none() {
        assert_eq!(matlab_mode(&[]), None);
    }

    #[test]
    fn percentiles_interpolate() {
        let data = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile_in_place(&mut data.clone(), 50.0), 3.0);
        assert_eq!(percentile_in_place(&mut [5.0, 1.0, 4.0, 2.0, 3.0], 95.0), 4.8);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(lower_median_in_place(&mut [4.0, 1.0, 3.0, 2.0]), 2.0);
        assert_eq!(min_max(&[3.0, -1.0, 7.0]), (-1.0, 7.0));
    }

    #[test]
    fn selection_gives_the_sorted_ranks() {
        // A fixed pseudo-random series with repeats, against a full sort.
        let values: Vec<f64> = (0..1001u64).map(|i| ((i * 7919 + 13) % 257) as f64 * 0.5 - 40.0).collect();
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        for p in [0.0f64, 1.0, 25.0, 50.0, 95.0, 99.9, 100.0] {
            let rank = p / 100.0 * 1000.0;
            let (below, above) = (rank.floor() as usize, rank.ceil() as usize);
            let expected = sorted[below] + (sorted[above] - sorted[below]) * (rank - below as f64);
            assert_eq!(percentile_in_place(&mut values.clone(), p), expected, "p = {p}");
        }
        let even = &values[..1000];
        let mut sorted = even.to_vec();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(median(even), 0.5 * (sorted[499] + sorted[500]));
        assert_eq!(lower_median_in_place(&mut even.to_vec()), sorted[499]);
    }

    #[test]
    fn quantiles_of_few_distinct_values_are_the_sorted_ones() {
        assert_eq!(lower_median_of(std::iter::empty()), 0.0);
        // Sample intervals in ms: a few values (and -0, 0, NaN), many times
        // each, against a full sort; then 17 distinct values (selection).
        for distinct in [1u64, 3, 16, 17] {
            for n in [1usize, 2, 999, 1000] {
                let values: Vec<f64> = (0..n as u64)
                    .map(|i| match (i * 7919 + 13) % distinct {
                        0 if distinct > 3 => -0.0,
                        1 if distinct > 3 => f64::NAN,
                        v => 10.0 + v as f64 - distinct as f64 / 2.0,
                    })
                    .collect();
                let mut sorted = values.clone();
                sorted.sort_by(f64::total_cmp);
                let median = lower_median_in_place(&mut values.clone());
                assert_eq!(median.to_bits(), sorted[(n - 1) / 2].to_bits(), "{distinct} values, n = {n}");
                // The same from the values as they come, kept or not.
                assert_eq!(lower_median_of(values.iter().copied()).to_bits(), median.to_bits(), "{distinct} values, n = {n}");
                // Percentiles and the median, interpolated between the sorted ranks.
                let finite: Vec<f64> = values.iter().copied().filter(|v| !v.is_nan()).collect();
                let mut sorted = finite.clone();
                sorted.sort_by(f64::total_cmp);
                let m = finite.len();
                for p in [0.0, 25.0, 50.0, 95.0, 100.0] {
                    if m == 0 {
                        break;
                    }
                    let rank = p / 100.0 * (m - 1) as f64;
                    let (below, above) = (rank.floor() as usize, rank.ceil() as usize);
                    let expected = sorted[below] + (sorted[above] - sorted[below]) * (rank - below as f64);
                    assert_eq!(percentile_in_place(&mut finite.clone(), p), expected, "{distinct} values, n = {n}, p = {p}");
                    if p == 50.0 {
                        assert_eq!(self::median(&finite), expected, "{distinct} values, n = {n}");
                    }
                }
            }
        }
    }

    #[test]
    fn standard_deviation_is_the_population_one() {
        approx::assert_relative_eq!(standard_deviation(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]), 2.0);
    }
}
