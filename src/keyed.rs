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

/// Implements `FromStr` by [`parse_key`] and, with `display`, `Display` as the key.
#[macro_export]
macro_rules! keyed_text {
    ($type:ty) => {
        impl std::str::FromStr for $type {
            type Err = $crate::Error;
            fn from_str(text: &str) -> $crate::Result<Self> {
                $crate::keyed::parse_key(text)
            }
        }
    };
    ($type:ty, display) => {
        $crate::keyed_text!($type);
        impl std::fmt::Display for $type {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::keyed::Keyed::key(*self))
            }
        }
    };
}

/// The variant whose key matches `text` (case and surrounding blanks ignored).
pub fn parse_key<T: Keyed>(text: &str) -> Result<T> {
    T::ALL.iter().copied().find(|v| v.key().eq_ignore_ascii_case(text.trim())).ok_or_else(|| {
        let keys: Vec<&str> = T::ALL.iter().map(|v| v.key()).collect();
        Error::setting(T::SETTING, format!("expected one of {}; found `{text}`", keys.join(", ")))
    })
}
