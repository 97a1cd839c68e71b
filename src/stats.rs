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

/// Median of an already sorted slice; 0 for an empty slice.
pub fn median_of_sorted(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => sorted[n / 2],
        _ => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// The `p`-th percentile (0–100) by linear interpolation between closest
/// ranks, of an already sorted slice; 0 for an empty slice.
pub fn percentile_of_sorted(sorted: &[f64], p: f64) -> f64 {
    match sorted.len() {
        0 => 0.0,
        1 => sorted[0],
        n => {
            let rank = (p / 100.0).clamp(0.0, 1.0) * (n - 1) as f64;
            let below = rank.floor() as usize;
            let above = rank.ceil() as usize;
            sorted[below] + (sorted[above] - sorted[below]) * (rank - below as f64)
        }
    }
}

/// A sorted copy (NaN sorts last).
pub fn sorted(values: &[f64]) -> Vec<f64> {
    let mut copy = values.to_vec();
    copy.sort_by(f64::total_cmp);
    copy
}

/// MATLAB's `mode`: the most frequent value; among equally frequent values
/// the smallest. `None` for an empty slice.
pub fn matlab_mode(values: &[f64]) -> Option<f64> {
    let sorted = sorted(values);
    let mut best: Option<(f64, usize)> = None;
    let mut i = 0;
    while i < sorted.len() {
        let value = sorted[i];
        let mut j = i + 1;
        while j < sorted.len() && sorted[j] == value {
            j += 1;
        }
        let count = j - i;
        // Strictly greater: on a tie the earlier (smaller) value stays.
        if best.is_none_or(|(_, best_count)| count > best_count) {
            best = Some((value, count));
        }
        i = j;
    }
    best.map(|(value, _)| value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mode_prefers_the_most_frequent_value() {
        assert_eq!(matlab_mode(&[3.0, 1.0, 3.0, 2.0]), Some(3.0));
    }

    #[test]
    fn mode_breaks_ties_towards_the_smallest() {
        assert_eq!(matlab_mode(&[5.0, 2.0, 9.0, 4.0]), Some(2.0));
        assert_eq!(matlab_mode(&[7.0, 7.0, -1.0, -1.0, 3.0]), Some(-1.0));
    }

    #[test]
    fn mode_of_nothing_is_none() {
        assert_eq!(matlab_mode(&[]), None);
    }

    #[test]
    fn percentiles_interpolate() {
        let data = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile_of_sorted(&data, 50.0), 3.0);
        assert_eq!(percentile_of_sorted(&data, 95.0), 4.8);
        assert_eq!(median_of_sorted(&[1.0, 2.0, 3.0, 4.0]), 2.5);
    }

    #[test]
    fn standard_deviation_is_the_population_one() {
        approx::assert_relative_eq!(standard_deviation(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]), 2.0);
    }
}
