//! The two pipelines: the lab report's, exactly, and the corrected default.

pub mod corrected;
pub mod report;

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};

/// Which pipeline to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Preset {
    /// METHOD.md §3: the corrected pipeline. The default.
    #[default]
    Corrected,
    /// METHOD.md §2: the lab report's pipeline, mistakes included.
    Report,
}

impl Preset {
    /// `corrected` or `report`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Corrected => "corrected",
            Preset::Report => "report",
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = Error;
    fn from_str(text: &str) -> Result<Self> {
        match text.trim().to_ascii_lowercase().as_str() {
            "corrected" => Ok(Preset::Corrected),
            "report" => Ok(Preset::Report),
            other => Err(Error::setting("preset", format!("expected `corrected` or `report`, found `{other}`"))),
        }
    }
}
