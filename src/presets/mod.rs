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

/// `here` and `there`: natively at once, `there` on a thread of its own
/// (the machine's other core), in wasm one after the other. Their results,
/// in that order.
pub(crate) fn beside<A, B: Send>(here: impl FnOnce() -> A, there: impl FnOnce() -> B + Send) -> (A, B) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::thread::scope(|scope| {
            let there = scope.spawn(there);
            let here = here();
            // A panic there is a bug; it surfaces as one here.
            (here, there.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
        })
    }
    #[cfg(target_arch = "wasm32")]
    {
        let here = here();
        (here, there())
    }
}
