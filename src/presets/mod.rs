//! The two pipelines: the lab report's, exactly, and the corrected default.

pub mod angles;
pub mod corrected;
pub mod report;
pub mod shared;

use crate::keyed::Keyed;

/// Which pipeline to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Preset {
    /// The corrected pipeline. The default.
    #[default]
    Corrected,
    /// The lab report's pipeline, mistakes included.
    Report,
}

impl Keyed for Preset {
    const ALL: &'static [Preset] = &[Preset::Corrected, Preset::Report];
    const SETTING: &'static str = "preset";

    /// `corrected` or `report`.
    fn key(self) -> &'static str {
        match self {
            Preset::Corrected => "corrected",
            Preset::Report => "report",
        }
    }
}

impl Preset {
    /// `corrected` or `report` (see [`Keyed::key`]).
    pub fn name(self) -> &'static str {
        self.key()
    }
}

crate::keyed_text!(Preset, display);
