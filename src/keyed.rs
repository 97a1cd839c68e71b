//! Enums named by short keys in files, settings and the page.

use crate::error::{Error, Result};

/// An enum whose variants have short, stable text keys.
pub trait Keyed: Copy + 'static {
    /// Every variant, in display order.
    const ALL: &'static [Self];
    /// The setting's name in error messages.
    const SETTING: &'static str;
    /// The variant's key.
    fn key(self) -> &'static str;
}

/// The variant whose key matches `text` (case and surrounding blanks ignored).
pub fn parse_key<T: Keyed>(text: &str) -> Result<T> {
    T::ALL.iter().copied().find(|v| v.key().eq_ignore_ascii_case(text.trim())).ok_or_else(|| {
        let keys: Vec<&str> = T::ALL.iter().map(|v| v.key()).collect();
        Error::setting(T::SETTING, format!("expected one of {}; found `{text}`", keys.join(", ")))
    })
}
