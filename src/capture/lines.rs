//! Where each sample of a capture came from in its file, kept as runs.
//!
//! Samples are almost always on consecutive lines: a header, a comment or a
//! blank line only starts a new run. So the line of every sample is kept as
//! the runs' starts, a few bytes for a whole capture instead of 8 a sample
//! (a million-row capture held 8 MB of line numbers). At worst, every
//! sample its own run, it takes 16 bytes a sample: still linear.

/// The 1-based file line of each sample, in sample order (rising).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LineNumbers {
    /// Each run's first sample and its line; a run's samples are on
    /// consecutive lines. Runs are as long as they can be, so equal
    /// sequences have equal runs.
    runs: Vec<Run>,
    len: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Run {
    first_sample: usize,
    first_line: u64,
}

impl LineNumbers {
    /// None yet.
    pub fn new() -> LineNumbers {
        LineNumbers::default()
    }

    /// The memory the runs hold, room made for more included, in bytes: a
    /// few for a capture written in one go, 16 a sample at worst (a comment
    /// between every two samples).
    pub fn held_bytes(&self) -> usize {
        self.runs.capacity() * std::mem::size_of::<Run>()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The line of the next sample.
    pub fn push(&mut self, line: u64) {
        let continues = self.runs.last().is_some_and(|run| run.first_line + (self.len - run.first_sample) as u64 == line);
        if !continues {
            self.runs.push(Run { first_sample: self.len, first_line: line });
        }
        self.len += 1;
    }

    /// The line of sample `index`, or `None` past the end.
    pub fn get(&self, index: usize) -> Option<u64> {
        if index >= self.len {
            return None;
        }
        let run = self.runs[self.runs.partition_point(|run| run.first_sample <= index) - 1];
        Some(run.first_line + (index - run.first_sample) as u64)
    }

    /// The line of sample `index`. Panics when `index >= len()`, as indexing does.
    pub fn at(&self, index: usize) -> u64 {
        match self.get(index) {
            Some(line) => line,
            None => panic!("sample {index} of {}", self.len),
        }
    }

    /// Every sample's line, in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = u64> + '_ {
        let ends = self.runs.iter().skip(1).map(|run| run.first_sample).chain(std::iter::once(self.len));
        let all = self.runs.iter().zip(ends).flat_map(|(run, end)| (0..(end - run.first_sample) as u64).map(move |k| run.first_line + k));
        Counted { inner: all, left: self.len }
    }

    /// Adds `other`'s samples after these.
    pub fn extend_from(&mut self, other: &LineNumbers) {
        for (k, run) in other.runs.iter().enumerate() {
            let end = other.runs.get(k + 1).map_or(other.len, |next| next.first_sample);
            self.push(run.first_line);
            // The rest of the run continues the one just pushed to.
            self.len += end - run.first_sample - 1;
        }
    }
}

impl FromIterator<u64> for LineNumbers {
    fn from_iter<I: IntoIterator<Item = u64>>(lines: I) -> Self {
        let mut numbers = LineNumbers::new();
        lines.into_iter().for_each(|line| numbers.push(line));
        numbers
    }
}

/// An iterator that knows how many items are left.
struct Counted<I> {
    inner: I,
    left: usize,
}

impl<I: Iterator<Item = u64>> Iterator for Counted<I> {
    type Item = u64;

    fn next(&mut self) -> Option<u64> {
        let next = self.inner.next()?;
        self.left -= 1;
        Some(next)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.left, Some(self.left))
    }
}

impl<I: Iterator<Item = u64>> ExactSizeIterator for Counted<I> {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_read_back_as_pushed_and_runs_merge() {
        let lines = [2u64, 3, 4, 6, 7, 10, 11, 12, 13, 20];
        let numbers: LineNumbers = lines.iter().copied().collect();
        assert_eq!(numbers.len(), lines.len());
        assert_eq!(numbers.runs.len(), 4);
        assert_eq!(numbers.iter().collect::<Vec<_>>(), lines);
        assert_eq!(numbers.iter().len(), lines.len());
        for (i, &line) in lines.iter().enumerate() {
            assert_eq!(numbers.get(i), Some(line));
            assert_eq!(numbers.at(i), line);
        }
        assert_eq!(numbers.get(lines.len()), None);
    }

    #[test]
    fn joined_halves_equal_the_whole() {
        let lines: Vec<u64> = (1..=40).filter(|l| l % 7 != 0).collect();
        let whole: LineNumbers = lines.iter().copied().collect();
        for split in 0..=lines.len() {
            let mut front: LineNumbers = lines[..split].iter().copied().collect();
            front.extend_from(&lines[split..].iter().copied().collect());
            assert_eq!(front, whole, "split at {split}");
        }
    }

    #[test]
    fn no_lines() {
        let numbers = LineNumbers::new();
        assert!(numbers.is_empty());
        assert_eq!(numbers.get(0), None);
        assert_eq!(numbers.iter().count(), 0);
    }
}
