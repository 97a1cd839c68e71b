//! The method table: every attitude method, its metadata and how to run it.
//! The corrected preset, the CLI, the page and live capture read it; adding
//! a method is its own file and one row here.

use std::fmt;
use std::ops::Range;

use nalgebra::UnitQuaternion;

use super::{
    run_online, Complementary, ComplementarySettings, Estimate, Estimator, Madgwick, MadgwickSettings, MethodSettings, References, Series,
    SettingInfo, Smoother, SmootherSettings, Strapdown, Trapezoid, Triad, Tunable, Vqf, VqfSettings,
};
use crate::attitude::PackedQuaternion;
use crate::keyed::Keyed;

/// What every method runs over: the calibrated series and what the preset
/// has already measured of it, computed once for all the methods.
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    /// The calibrated body-frame series.
    pub body: Series<'a>,
    /// The reference frame measured at the start.
    pub references: References,
    /// The series' median sample interval, in s ([`super::median_interval_s`]).
    pub nominal_interval_s: f64,
    /// The series' rest windows ([`crate::calibration::rest_windows`]).
    pub rest_windows: &'a [Range<usize>],
}

/// What a method needs to start.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// The reference frame measured at the start.
    pub references: References,
    /// The capture's median sample interval, in s.
    pub nominal_interval_s: f64,
    /// The rest windows of the whole capture (empty when running live).
    pub rest_windows: &'a [Range<usize>],
    /// The user's setting changes.
    pub settings: &'a MethodSettings,
    /// The method's key, to look its settings up.
    pub key: &'static str,
}

impl Context<'_> {
    /// The method's settings struct with the user's changes applied.
    pub fn settings<S: Tunable>(&self) -> S {
        S::with_changes(self.key, self.settings)
    }
}

/// How a method runs.
#[derive(Clone, Copy)]
pub enum Run {
    /// Sample by sample: it can run live.
    Online(Online),
    /// Over the whole capture at once.
    Offline(fn(&Context, Series) -> Estimate),
}

/// A method that runs sample by sample.
#[derive(Clone, Copy)]
pub struct Online {
    /// A new estimator, for live capture and a sample at a time.
    pub start: fn(&Context) -> Box<dyn Estimator>,
    /// Its batch form over a series: [`run_online`] for its own type, so
    /// that each sample's update is called directly, not through the trait
    /// object (the same numbers either way).
    pub batch: fn(&Context, Series) -> Estimate,
}

/// [`Run::Online`] for an estimator made by `$make` from the context.
macro_rules! online {
    (|$context:pat_param| $make:expr) => {
        Run::Online(Online { start: |$context| Box::new($make), batch: |$context, series| run_online(&mut $make, series) })
    };
}

/// One row of the table.
pub struct MethodInfo {
    /// Short stable key: CSV column prefix, setting prefix, chart key.
    pub key: &'static str,
    /// Name for tables and legends.
    pub label: &'static str,
    /// One sentence on what it does.
    pub description: &'static str,
    /// Its equations in a line of plain text, for the lab report.
    pub formula: &'static str,
    /// Colour in comparison charts, RGB.
    pub color: (u8, u8, u8),
    /// Drawn dashed in comparisons (it may lie on top of another method).
    pub dashed: bool,
    /// Names of its three angles in its chart (its Euler angles, or the
    /// trapezoid's per-axis integrals).
    pub angle_names: [&'static str; 3],
    /// Its settings, with their defaults and ranges.
    pub settings: fn() -> Vec<SettingInfo>,
    /// How it runs.
    pub run: Run,
    /// Another method whose attitudes it equals exactly (the same estimator,
    /// shown another way): the preset copies that result when both run.
    pub same_as: Option<&'static str>,
}

fn no_settings() -> Vec<SettingInfo> {
    Vec::new()
}

/// The angle names of a method read as Euler angles.
pub const EULER: [&str; 3] = ["roll", "pitch", "yaw"];

/// The table, in the order results list the methods: the best estimate
/// first; it is also the reference of the error tables.
static TABLE: [MethodInfo; 8] = [
    MethodInfo {
        key: "smoother",
        label: "Smoother (offline)",
        description: "error-state Kalman filter with gyroscope-bias states, run forward, then smoothed backward over the whole capture",
        formula: "error state δx = (δθ, δb): predict q ← q ⊗ exp(½(ω − b)Δt), P ← F P Fᵀ + Q; update with a/|a| against q⁻¹·up (noise growing with ||a| − 1 g| and |ω|, outliers gated), with m/|m| against q⁻¹·field where |m| and the dip stay near their medians, and with ω − b = 0 at rest; then backwards δx_k ← C_k (δx_k+1 + K_k+1 ν_k+1), C_k = P_k Fᵀ P_pred,k+1⁻¹ (Rauch–Tung–Striebel)",
        color: (214, 39, 40),
        dashed: false,
        angle_names: EULER,
        settings: SmootherSettings::describe,
        run: Run::Offline(|context, body| Smoother::new(context.settings(), context.references).run(body, context.rest_windows)),
        same_as: None,
    },
    MethodInfo {
        key: "vqf",
        label: "VQF",
        description:
            "the authors' VQF: inclination and heading corrections with rest detection, bias estimation and magnetic-disturbance rejection",
        formula: "strapdown integration in an almost-inertial frame; inclination from the low-pass filtered accelerometer in that frame (time constant τ_acc); heading from the magnetometer's horizontal direction (τ_mag) with disturbance rejection; gyroscope bias from rest phases and motion",
        color: (23, 190, 207),
        dashed: false,
        angle_names: EULER,
        settings: VqfSettings::describe,
        run: online!(|context| Vqf::new(context.settings(), context.references, context.nominal_interval_s)),
        same_as: None,
    },
    MethodInfo {
        key: "madgwick",
        label: "Madgwick",
        description: "Madgwick's gradient-descent filter, MARG form",
        formula: "q ← q ⊗ exp(½ (ω − 2β v/|v|) Δt), v = Σ p × s over gravity (p = q⁻¹ z) and the field (p = q⁻¹ b, b = (√(h_x² + h_y²), 0, h_z), h = q m), s the measured unit vectors",
        color: (188, 189, 34),
        dashed: false,
        angle_names: EULER,
        settings: MadgwickSettings::describe,
        run: online!(|context| Madgwick::new(context.settings(), context.references)),
        same_as: None,
    },
    MethodInfo {
        key: "complementary",
        label: "Complementary filter",
        description: "Mahony's explicit complementary filter on SO(3), heading-only magnetometer, accelerometer rejection",
        formula: "q ← q ⊗ exp(½ (ω − b) Δt) ⊗ exp(k e Δt), b ← b − k_b e Δt, e = s × (q⁻¹ up) + w ((m_h × p_h) · u) u, u = q⁻¹ up, m_h and p_h the horizontal parts of the measured and predicted field, s = a/|a| only where ||a| − 1 g| is within the rejection margin",
        color: (148, 103, 189),
        dashed: false,
        angle_names: EULER,
        settings: ComplementarySettings::describe,
        run: online!(|context| Complementary::new(
            context.settings::<ComplementarySettings>(),
            context.references,
            UnitQuaternion::identity()
        )),
        same_as: None,
    },
    MethodInfo {
        key: "strapdown",
        label: "Strapdown",
        description: "strapdown quaternion integration of the gyroscope with the trapezoid-average rate",
        formula: "q_k+1 = q_k ⊗ exp(½ ω̄ Δt), ω̄ = ½ (ω_k + ω_k+1), from q_0 = identity",
        color: (40, 40, 40),
        dashed: false,
        angle_names: EULER,
        settings: no_settings,
        run: online!(|_| Strapdown::new(UnitQuaternion::identity())),
        same_as: None,
    },
    MethodInfo {
        key: "triad",
        label: "TRIAD",
        description: "TRIAD from the accelerometer and the magnetometer, each sample on its own",
        formula: "t₁ = a/|a|, t₂ = (a × m)/|a × m|, t₃ = t₁ × t₂ (body); r₁, r₂, r₃ the same from the reference vectors; R = [r₁ r₂ r₃][t₁ t₂ t₃]ᵀ",
        color: (31, 119, 180),
        dashed: false,
        angle_names: EULER,
        settings: no_settings,
        run: online!(|context| Triad::new(context.references)),
        same_as: None,
    },
    MethodInfo {
        key: "quat",
        label: "Quaternion (from TRIAD)",
        description: "the TRIAD matrix as a unit quaternion (Shepperd's method)",
        formula: "Shepperd: of 1 + tr R, 1 + 2R₁₁ − tr R, 1 + 2R₂₂ − tr R, 1 + 2R₃₃ − tr R take the largest, its component = ½√(that), the others from the sums and differences of R's off-diagonal pairs over 4× it",
        color: (44, 160, 44),
        dashed: true,
        angle_names: EULER,
        settings: no_settings,
        run: online!(|context| Triad::new(context.references)),
        same_as: Some("triad"),
    },
    MethodInfo {
        key: "trapz",
        label: "Trapezoid (per axis)",
        description: "the report's per-axis trapezoid integration: a small-angle approximation",
        formula: "θ_i,k = θ_i,k−1 + ½ (ω_i,k + ω_i,k−1) Δt_k for each axis i, read as roll, pitch and yaw (small angles only)",
        color: (255, 127, 14),
        dashed: false,
        angle_names: ["∫ωx (roll)", "∫ωy (pitch)", "∫ωz (yaw)"],
        settings: no_settings,
        run: online!(|_| Trapezoid::default()),
        same_as: None,
    },
];

static ALL: [Method; 8] = {
    let mut all = [Method(&TABLE[0]); 8];
    let mut i = 1;
    while i < 8 {
        all[i] = Method(&TABLE[i]);
        i += 1;
    }
    all
};

/// A method: a row of the table.
#[derive(Clone, Copy)]
pub struct Method(&'static MethodInfo);

impl Method {
    /// Every method, in the table's order.
    pub fn all() -> &'static [Method] {
        &ALL
    }

    /// The best estimate: the first row, shown first and the reference of
    /// the error tables when no truth is loaded.
    pub fn best() -> Method {
        ALL[0]
    }

    /// The method with this key.
    pub fn from_key(key: &str) -> Option<Method> {
        ALL.iter().copied().find(|m| m.key() == key)
    }

    /// TRIAD, which the interference study and live capture use for its own sake.
    pub fn triad() -> Method {
        Method::named("triad")
    }

    /// Strapdown, which the alignment check compares TRIAD with.
    pub fn strapdown() -> Method {
        Method::named("strapdown")
    }

    fn named(key: &str) -> Method {
        Method::from_key(key).unwrap_or(ALL[0])
    }

    /// Its row.
    pub fn info(self) -> &'static MethodInfo {
        self.0
    }

    /// Its key (see [`MethodInfo::key`]).
    pub fn key(self) -> &'static str {
        self.0.key
    }

    /// Its label (see [`MethodInfo::label`]).
    pub fn label(self) -> &'static str {
        self.0.label
    }

    /// Whether it runs sample by sample (and so live).
    pub fn is_online(self) -> bool {
        matches!(self.0.run, Run::Online(_))
    }

    /// Its settings with their defaults and ranges.
    pub fn settings(self) -> Vec<SettingInfo> {
        (self.0.settings)()
    }

    /// A per-sample estimator, for online methods.
    pub fn start(self, references: References, nominal_interval_s: f64, settings: &MethodSettings) -> Option<Box<dyn Estimator>> {
        let context = Context { references, nominal_interval_s, rest_windows: &[], settings, key: self.key() };
        match self.0.run {
            Run::Online(online) => Some((online.start)(&context)),
            Run::Offline(_) => None,
        }
    }

    /// Runs it over a whole series, keeping only its attitudes at `samples`
    /// (indices in rising order): the same attitudes as [`Method::run`]'s
    /// there, without holding one per sample. An offline method runs whole.
    pub fn run_keeping(self, inputs: &Inputs, settings: &MethodSettings, samples: &[usize]) -> Vec<UnitQuaternion<f64>> {
        let context = self.context(inputs, settings);
        let Run::Online(Online { start, .. }) = self.0.run else {
            let attitudes = self.run(inputs, settings).attitudes;
            return samples.iter().filter_map(|&i| attitudes.get(i)).collect();
        };
        let mut estimator = start(&context);
        let mut wanted = samples.iter().peekable();
        let mut kept = Vec::with_capacity(samples.len());
        for (i, sample) in super::samples(inputs.body).enumerate() {
            if wanted.peek().is_none() {
                break;
            }
            estimator.update(&sample);
            while wanted.next_if(|&&w| w == i).is_some() {
                // As the whole run keeps it: composed from the method's own
                // angles when it has them, else packed (see `Attitudes`).
                let attitude = estimator.attitude();
                kept.push(if estimator.angles().is_some() { attitude } else { PackedQuaternion::new(&attitude).unpack() });
            }
        }
        kept
    }

    /// What it starts from over `inputs`.
    fn context<'a>(self, inputs: &Inputs<'a>, settings: &'a MethodSettings) -> Context<'a> {
        Context {
            references: inputs.references,
            nominal_interval_s: inputs.nominal_interval_s,
            rest_windows: inputs.rest_windows,
            settings,
            key: self.key(),
        }
    }

    /// Runs it over a whole series.
    pub fn run(self, inputs: &Inputs, settings: &MethodSettings) -> Estimate {
        let context = self.context(inputs, settings);
        match self.0.run {
            Run::Online(online) => (online.batch)(&context, inputs.body),
            Run::Offline(run) => run(&context, inputs.body),
        }
    }
}

impl PartialEq for Method {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self.0, other.0)
    }
}

impl Eq for Method {}

impl std::hash::Hash for Method {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.0.key.hash(state);
    }
}

impl fmt::Debug for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Method({})", self.0.key)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

impl Keyed for Method {
    const ALL: &'static [Method] = &ALL;
    const SETTING: &'static str = "method";

    fn key(self) -> &'static str {
        self.0.key
    }
}

crate::keyed_text!(Method);

impl MethodSettings {
    /// Sets `<method>.<setting>` from text (a number; `,` read as a decimal
    /// point): the one path the CLI's `--set` and the page share.
    pub fn set_by_name(&mut self, name: &str, value: &str) -> crate::Result<()> {
        let (key, setting) = name
            .split_once('.')
            .ok_or_else(|| crate::Error::setting(name, "expected METHOD.SETTING, for example vqf.tau_accelerometer_s"))?;
        let method: Method = key.parse()?;
        let number: f64 = value
            .trim()
            .replace(',', ".")
            .parse()
            .map_err(|_| crate::Error::setting(name, format!("expected a number, found `{value}`")))?;
        self.set(method.key(), &method.settings(), setting, number)
    }
}
