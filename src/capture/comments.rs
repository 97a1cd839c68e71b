//! A capture's comment lines, kept as one text: each one a `String` of its
//! own, a file of nothing but `#` lines held a `String` (12 bytes in the
//! page, 24 natively) for every two bytes of it, and 300 MB of them ran the
//! page's memory out.

/// Comment lines (starting with `#`), each without its `#` and line end,
/// in file order.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Comments {
    /// Each comment followed by an LF (none holds one: lines end there).
    text: String,
    len: usize,
}

impl Comments {
    /// None yet.
    pub fn new() -> Comments {
        Comments::default()
    }

    /// Adds `comment` (one line: an LF in it would end it there).
    pub fn push(&mut self, comment: &str) {
        debug_assert!(!comment.contains('\n'), "a comment is one line");
        self.text.push_str(comment);
        self.text.push('\n');
        self.len += 1;
    }

    /// Adds `other`'s comments after these.
    pub fn append(&mut self, other: &Comments) {
        self.text.push_str(&other.text);
        self.len += other.len;
    }

    /// How many there are.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Each comment, in file order.
    pub fn iter(&self) -> impl Iterator<Item = &str> {
        self.text.split_terminator('\n')
    }

    /// The bytes the comments take written back, `#` and LF included.
    pub fn written_bytes(&self) -> usize {
        self.text.len() + self.len
    }

    /// The memory they hold, room made for more included, in bytes.
    pub fn held_bytes(&self) -> usize {
        self.text.capacity()
    }
}

impl<'a> FromIterator<&'a str> for Comments {
    fn from_iter<I: IntoIterator<Item = &'a str>>(comments: I) -> Comments {
        let mut all = Comments::new();
        for comment in comments {
            all.push(comment);
        }
        all
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_come_back_as_pushed_empty_ones_included() {
        let pushed = ["", " attitude-lab stream v1", "", "  a note;  with , separators\r"];
        let comments: Comments = pushed.into_iter().collect();
        assert_eq!(comments.iter().collect::<Vec<_>>(), pushed);
        assert_eq!(comments.len(), 4);
        assert_eq!(comments.written_bytes(), pushed.iter().map(|c| c.len() + 2).sum::<usize>());
        let mut both = comments.clone();
        both.append(&comments);
        assert_eq!(both.iter().count(), 8);
        assert!(Comments::new().is_empty() && Comments::new().iter().next().is_none());
    }
}
