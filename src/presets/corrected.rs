//! The corrected pipeline, the default: gyroscope bias from a
//! rest capture or window, hard-iron magnetometer fit, measured reference
//! vectors, standard TRIAD, Shepperd quaternions, strapdown integration, and
//! attitude errors in degrees.

use std::ops::Range;

use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::angles;
use crate::alignment::{check_alignment, AlignmentCheck};
use crate::attitude::{Attitudes, EulerAngles, EulerSequence};
use crate::calibration::{mean_over, rest_windows_at, MagnetometerCalibration, MagnetometerFit, RestDetection};
use crate::capture::Capture;
use crate::compare::AttitudeComparison;
use crate::error::{Error, Result};
use crate::estimators::{
    far_enough_apart, handoff, median_interval_s, Estimate, Flags, Inputs, MethodSettings, References, Series, TRIAD_MIN_ANGLE_DEG,
};
use crate::sensor::{AxisMaps, BodySeries, SensorModel};

/// Settings of the corrected preset.
#[derive(Debug, Clone, PartialEq)]
pub struct CorrectedSettings {
    /// Scale factors. Default [`SensorModel::default`].
    pub sensor: SensorModel,
    /// Axis maps to the body frame. Default: accelerometer `(x, -y, -z)`, magnetometer `(-y, x, z)`.
    pub maps: AxisMaps,
    /// Sequence the Euler angles are read in. Default 3-2-1.
    pub euler_sequence: EulerSequence,
    /// Rest-window detection. Default [`RestDetection::default`].
    pub rest: RestDetection,
    /// Length of the reference window, in s, when the capture does not start
    /// at rest. Default 0.5.
    pub reference_window_s: f64,
    /// The magnetometer's hard- and soft-iron calibration. Default
    /// [`MagnetometerCalibration::default`].
    pub magnetometer: MagnetometerCalibration,
    /// Margin from ±90° pitch inside which the Euler angles are flagged as
    /// near gimbal lock, in °. Default 10.
    pub gimbal_lock_margin_deg: f64,
    /// Whether to run the alignment check (it searches 576 map pairs). Default true.
    pub check_alignment: bool,
    /// The methods' settings the user changed (by name, see
    /// [`MethodSettings`]). Default: none, every method at its defaults.
    pub methods: MethodSettings,
    /// The methods to run, in table order; empty (the default) runs every
    /// method. The first one run is the reference of the error tables.
    pub only: Vec<Method>,
}

impl Default for CorrectedSettings {
    fn default() -> Self {
        CorrectedSettings {
            sensor: SensorModel::default(),
            maps: AxisMaps::default(),
            euler_sequence: EulerSequence::default(),
            rest: RestDetection::default(),
            reference_window_s: 0.5,
            magnetometer: MagnetometerCalibration::default(),
            gimbal_lock_margin_deg: 10.0,
            check_alignment: true,
            methods: MethodSettings::default(),
            only: Vec::new(),
        }
    }
}

pub use crate::estimators::Method;

/// Where the gyroscope bias came from.
#[derive(Debug, Clone, PartialEq)]
pub enum BiasSource {
    /// A rest window of the calibration capture.
    Calibration {
        /// The calibration capture's name.
        capture: String,
        /// The samples averaged.
        window: Range<usize>,
        /// Whether they are a detected rest window (else the whole capture,
        /// which had none).
        at_rest: bool,
    },
    /// A rest window of the analysed capture itself.
    RestWindow(Range<usize>),
    /// No rest data: the bias was not removed.
    None,
}

/// The reference frame: the mean directions over a window at the start.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceVectors {
    /// Direction of the specific force ("up") in the reference frame, unit.
    pub accelerometer: Unit<Vector3<f64>>,
    /// Direction of the magnetic field in the reference frame, unit.
    pub magnetometer: Unit<Vector3<f64>>,
    /// Magnitude of the mean specific force over the window, in g.
    pub accelerometer_magnitude: f64,
    /// The samples averaged.
    pub window: Range<usize>,
    /// Whether that window is a detected rest window (else the first samples).
    pub at_rest: bool,
}

pub use crate::Shared;

/// One method's attitude series.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodResult {
    /// Which method.
    pub method: Method,
    /// Attitude body → reference at every sample; for the trapezoid, its
    /// per-axis angles (rad), which its attitudes are composed from and its
    /// charts show (the others' angles are their attitudes' Euler angles,
    /// see [`MethodResult::angles`]).
    pub attitudes: Attitudes,
    /// What the charts and tables show of its angles (extremes per block,
    /// gimbal lock) in the settings' Euler sequence.
    pub reading: angles::SequenceReading,
    /// The same in the other sequence, once [`with_sequence`] has read it.
    pub other_reading: Option<angles::SequenceReading>,
    /// Where each of the method's flags (rest, magnetic disturbance,
    /// accelerometer rejected) holds, as time spans in s, for the charts.
    /// The flags themselves are not kept a sample each (3 B a sample a
    /// method): nothing shows them but as these spans.
    pub flag_spans: std::sync::Arc<[Vec<crate::plot::TimeRange>; 3]>,
}

/// The corrected preset's analysis of one capture.
#[derive(Debug, Clone, PartialEq)]
pub struct CorrectedAnalysis {
    /// The analysed capture's name.
    pub capture_name: String,
    /// The settings used.
    pub settings: CorrectedSettings,
    /// The time of each sample, in s. The calibrated body-frame series the
    /// methods ran on (bias and hard iron removed) is not kept: nothing after
    /// the methods needs it (see [`CorrectedAnalysis::calibrated_body`]).
    /// The capture's own times, shared.
    pub time_s: Shared<f64>,
    /// The gyroscope bias removed, in rad/s, body frame.
    pub gyroscope_bias: Vector3<f64>,
    /// Where the bias came from.
    pub bias_source: BiasSource,
    /// The magnetometer calibration applied (gauss, body frame), or why there is none.
    pub magnetometer: std::result::Result<MagnetometerFit, String>,
    /// The reference vectors.
    pub reference: ReferenceVectors,
    /// Every method's attitudes, in [`Method::all`] order.
    pub methods: Vec<MethodResult>,
    /// Each other method against the reference method (the first run), in
    /// the settings' Euler sequence.
    pub comparisons: Vec<(Method, AttitudeComparison)>,
    /// The same in the other sequence, once [`with_sequence`] has read it.
    pub other_comparisons: Option<Vec<(Method, AttitudeComparison)>>,
    /// The alignment check, when enabled.
    pub alignment: Option<AlignmentCheck>,
    /// Things the user should know (fallbacks taken).
    pub notes: Vec<String>,
}

impl MethodResult {
    /// Its angles at sample `index`, in rad: its own where it has them,
    /// else its attitude's Euler angles in `sequence`. `None` past the end.
    pub fn angles(&self, index: usize, sequence: EulerSequence) -> Option<EulerAngles> {
        match self.attitudes.own_angles() {
            Some(own) => own.get(index).copied(),
            None => self.attitudes.get(index).map(|q| EulerAngles::from_quaternion(&q, sequence)),
        }
    }
}

impl CorrectedAnalysis {
    /// The result of one method, if it was run.
    pub fn try_method(&self, method: Method) -> Option<&MethodResult> {
        self.methods.iter().find(|m| m.method == method)
    }

    /// The result of one method (the reference method's if it was not run).
    pub fn method(&self, method: Method) -> &MethodResult {
        // At least one method always runs.
        self.try_method(method).unwrap_or(&self.methods[0])
    }

    /// The method the error tables compare the others with: the first
    /// one run, the best of those chosen.
    pub fn reference_method(&self) -> Method {
        self.methods.first().map_or_else(Method::best, |m| m.method)
    }

    /// The calibrated body-frame series the methods ran on, computed again
    /// from `capture` (the capture analysed) with the bias and the
    /// magnetometer calibration the analysis found: the same numbers, for
    /// a benchmark or a test that runs a method on its own.
    pub fn calibrated_body(&self, capture: &Capture) -> Result<BodySeries> {
        calibrated_body(capture, &self.settings, &self.gyroscope_bias, &self.magnetometer)
    }

    /// What that series is computed from, sample by sample ([`handoff::Counts`]):
    /// `capture`'s counts with this analysis's scale factors, maps and calibration.
    pub fn counts<'a>(&'a self, capture: &'a Capture) -> handoff::Counts<'a> {
        counts(capture, &self.settings, self.gyroscope_bias, &self.magnetometer)
    }

    /// The reference frame the methods share.
    pub fn references(&self) -> References {
        self.reference.references()
    }
}

impl ReferenceVectors {
    /// The reference frame these vectors give the methods.
    pub fn references(&self) -> References {
        References { up: self.accelerometer, field: self.magnetometer, up_magnitude_g: self.accelerometer_magnitude }
    }
}

/// Runs the corrected pipeline on `capture`, taking the gyroscope bias from
/// `calibration` (a rest capture) when given, else from a rest window of the
/// capture itself.
pub fn analyze(capture: &Capture, calibration: Option<&Capture>, settings: &CorrectedSettings) -> Result<CorrectedAnalysis> {
    analyze_with_progress(capture, calibration, settings, &mut |_, _| {})
}

/// [`analyze`], telling `progress` what it computes next and what fraction
/// of the work is done (0 to 1), so that a page can show it.
pub fn analyze_with_progress(
    capture: &Capture,
    calibration: Option<&Capture>,
    settings: &CorrectedSettings,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<CorrectedAnalysis> {
    start(capture, calibration, settings, None, progress)?.finish(capture, None, progress)
}

/// Where [`start`] may run an offline method meanwhile: given the method and
/// its job (see [`crate::estimators::handoff`]), it answers whether it took it.
pub type HandOff<'a> = &'a mut dyn FnMut(Method, Vec<u8>) -> bool;

/// Where an analysis sends the estimates of the share of the reading that
/// the other worker does (see [`crate::presets::shared`]), each method's in
/// the share's order, once they have run: that worker reads them rather
/// than run those methods again.
pub type ShareOut<'a> = &'a mut dyn FnMut(&[(Method, &Estimate)]);

/// What calibration found, which each later stage of an analysis carries.
#[derive(Debug, Clone)]
struct Calibrated {
    capture_name: String,
    settings: CorrectedSettings,
    interval_s: f64,
    windows: Vec<Range<usize>>,
    gyroscope_bias: Vector3<f64>,
    bias_source: BiasSource,
    magnetometer: std::result::Result<MagnetometerFit, String>,
    reference: ReferenceVectors,
    notes: Vec<String>,
}

impl Calibrated {
    /// The analysis of `methods` over `time_s` with these findings.
    fn analysis(
        self,
        time_s: Shared<f64>,
        methods: Vec<MethodResult>,
        comparisons: Vec<(Method, AttitudeComparison)>,
        alignment: Option<AlignmentCheck>,
    ) -> CorrectedAnalysis {
        CorrectedAnalysis {
            capture_name: self.capture_name,
            settings: self.settings,
            time_s,
            gyroscope_bias: self.gyroscope_bias,
            bias_source: self.bias_source,
            magnetometer: self.magnetometer,
            reference: self.reference,
            methods,
            comparisons,
            other_comparisons: None,
            alignment,
            notes: self.notes,
        }
    }

    /// The calibrated series as the methods read it: `held`, or else from
    /// `capture`'s counts (with its times, `time_s`), sample by sample.
    fn series<'a>(&'a self, capture: &'a Capture, time_s: &'a [f64], held: Option<&'a BodySeries>) -> Series<'a> {
        match held {
            Some(body) => Series::Held(body),
            None => Series::FromCounts { counts: self.counts(capture), time_s },
        }
    }

    /// What the calibrated series is computed from, for a job (see [`handoff::Counts`]).
    fn counts<'a>(&'a self, capture: &'a Capture) -> handoff::Counts<'a> {
        counts(capture, &self.settings, self.gyroscope_bias, &self.magnetometer)
    }

    /// What the methods run on: `body` with these findings.
    fn inputs<'a>(&'a self, body: Series<'a>) -> Inputs<'a> {
        Inputs { body, references: self.reference.references(), nominal_interval_s: self.interval_s, rest_windows: &self.windows }
    }
}

/// The corrected analysis, all but what [`Waiting::finish`] adds: the
/// estimate of a method handed off (if one was), every method's angles and
/// the comparisons, which need the reference method's attitudes.
#[derive(Debug)]
pub struct Waiting {
    calibrated: Calibrated,
    /// The time of each sample, in s (the capture's, shared).
    time_s: Shared<f64>,
    /// The methods chosen, in table order.
    chosen: Vec<Method>,
    /// The methods run (a twin shares its method's result), with their
    /// estimates; `None` for the one handed off.
    estimates: Vec<(Method, Option<Estimate>)>,
    /// The methods whose reading the other worker does, after its answer.
    shared: Vec<Method>,
    alignment: Option<AlignmentCheck>,
}

/// [`analyze_with_progress`] up to [`Waiting::finish`]: calibration, the
/// reference frame, every chosen method and the alignment check. With
/// `hand_off`, the first offline method (the smoother) is offered to it
/// before the others run; taken, it runs there meanwhile and its estimate is
/// given to [`Waiting::finish`].
pub fn start(
    capture: &Capture,
    calibration: Option<&Capture>,
    settings: &CorrectedSettings,
    hand_off: Option<HandOff>,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<Waiting> {
    begin(capture, calibration, settings, hand_off, None, progress)?.go_on(capture, None, progress)
}

/// The corrected analysis begun (see [`begin`]): calibrated, the reference
/// frame found, the offline method handed off if it was, and a first
/// method run, whose chart a page can show before the others have run.
#[derive(Debug)]
pub struct Begun {
    calibrated: Calibrated,
    /// The time of each sample, in s (the capture's, shared).
    time_s: Shared<f64>,
    /// The calibrated series, when the methods read it held rather than
    /// from the capture's counts (see [`begin`]).
    held: Option<BodySeries>,
    /// The largest rotation rate, in °/s, for the alignment check.
    peak_rate_deg_s: f64,
    /// The methods chosen, in table order.
    chosen: Vec<Method>,
    /// Those that run (a twin shares its method's result), in table order.
    to_run: Vec<Method>,
    /// The one handed off, if one was.
    handed: Option<Method>,
    /// The methods whose reading the other worker does (see [`share_for`]).
    shared: Vec<Method>,
    /// The first method's estimate, when one was asked for and runs here.
    first: Option<(Method, Estimate)>,
}

/// [`start`] up to the methods: calibration, the reference frame and the
/// hand-off, then `first` alone (when it is chosen, runs and is not
/// handed off), for a page to show its chart while [`Begun::go_on`] runs
/// the others. The result is the same either way.
pub fn begin(
    capture: &Capture,
    calibration: Option<&Capture>,
    settings: &CorrectedSettings,
    hand_off: Option<HandOff>,
    first: Option<Method>,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<Begun> {
    progress("calibration", 0.0);
    let mut notes = Vec::new();
    let mut body = BodySeries::from_capture(capture, &settings.sensor, &settings.maps)?;
    // The median sample interval, once: for the rest windows, the
    // calibration capture's check and the filters' nominal rate. The
    // magnetometer's fit needs neither (natively, beside them).
    let ((interval_s, windows), magnetometer) = super::beside(
        || {
            let interval_s = median_interval_s(&body);
            (interval_s, rest_windows_at(&body, &settings.rest, interval_s))
        },
        || settings.magnetometer.fit(&body.magnetometer),
    );

    let (gyroscope_bias, bias_source) = gyroscope_bias(&body, interval_s, &windows, calibration, settings, &mut notes)?;
    calibrate(&mut body, &gyroscope_bias, &magnetometer);

    let reference = reference_vectors(capture, &body, &windows, settings, &mut notes)?;

    let mut calibrated = Calibrated {
        capture_name: capture.name.clone(),
        settings: settings.clone(),
        interval_s,
        windows,
        gyroscope_bias,
        bias_source,
        magnetometer,
        reference,
        notes,
    };
    let time_s = body.time_s.clone();
    let chosen: Vec<Method> = Method::all().iter().copied().filter(|m| settings.only.is_empty() || settings.only.contains(m)).collect();
    if chosen.is_empty() {
        return Err(Error::setting("methods", "choose at least one method"));
    }
    // A method equal to one chosen before it (the quaternion view of TRIAD)
    // shares that one's result instead of running again.
    let to_run: Vec<Method> =
        chosen.iter().enumerate().filter(|&(i, &m)| twin_among(chosen[..i].iter().copied(), m).is_none()).map(|(_, &m)| m).collect();
    // The offline method goes first, as soon as calibration has found what
    // it needs: in a page, the other worker runs it meanwhile, and it is
    // what that page waits for last.
    let handed = hand_off.and_then(|hand_off| {
        let method = to_run.iter().copied().find(|m| !m.is_online())?;
        let share = share_for(method, &chosen, &to_run, settings, &calibrated.reference.accelerometer);
        let inputs = calibrated.inputs(Series::Held(&body));
        hand_off(method, handoff::job(method, &inputs, &calibrated.counts(capture), &settings.methods, share.as_ref()))
            .then(|| (method, share.map(|share| share.methods).unwrap_or_default()))
    });
    let (handed, shared) = handed.map_or((None, Vec::new()), |(method, shared)| (Some(method), shared));

    // TRIAD needs two directions well apart: flag the samples where they
    // are not, and say where (TRIAD holds its last good attitude there).
    let degenerate: Vec<usize> = (0..body.len()).filter(|&i| !far_enough_apart(&body.accelerometer[i], &body.magnetometer[i])).collect();
    if let Some(&first) = degenerate.first() {
        calibrated.notes.push(format!(
            "{} samples, the first on line {}, have the accelerometer within {}° of the magnetometer (or one of them zero): TRIAD cannot separate the two directions there and holds its last good attitude.",
            degenerate.len(),
            capture.lines.at(first),
            TRIAD_MIN_ANGLE_DEG
        ));
    }

    // Natively the methods read the series from the counts, so its sensor
    // data (72 bytes a sample, most of what the analysis held while they
    // ran) is done with here: every method at a million rows peaked at
    // 201 instead of 265 MiB, the three of `--methods triad,quat,trapz` at
    // 113 instead of 137, each method reading a sample in 9 ns rather than
    // 3 (a few per cent of the CLI's time). The page's worker has the room
    // (it stays within its memory at a million rows) and not the time to
    // spare: there the series is held until the methods have run (it is
    // freed as `Begun::go_on` returns).
    let peak_rate_deg_s = crate::alignment::peak_rate_deg_s(&body.gyroscope);
    let held = cfg!(target_arch = "wasm32").then_some(body);
    let inputs = calibrated.inputs(calibrated.series(capture, &time_s, held.as_ref()));
    let first = first.filter(|m| to_run.contains(m) && Some(*m) != handed).map(|method| {
        progress(method.label(), 0.1);
        (method, method.run(&inputs, &settings.methods))
    });
    Ok(Begun { calibrated, time_s, held, peak_rate_deg_s, chosen, to_run, handed, shared, first })
}

/// The estimates of the `shared` methods, in order, as `estimate` finds
/// them: none unless every one is found.
fn share_estimates<'a>(shared: &[Method], estimate: impl Fn(Method) -> Option<&'a Estimate>) -> Vec<(Method, &'a Estimate)> {
    shared.iter().map(|&method| estimate(method).map(|e| (method, e))).collect::<Option<Vec<_>>>().unwrap_or_default()
}

/// What the other worker reads of the angles after answering for `handed`:
/// when `handed` is the reference of the comparisons (the first chosen),
/// the online methods but the first third of them (the simpler ones,
/// whose estimates it is sent once they have run), so that both workers
/// end about together: the analysis worker runs the other methods and the
/// report preset meanwhile. (With the later half, three of the six run
/// beside the smoother by default, everything was drawn 0.05 s later at a
/// million rows in the page, in eight alternating pairs on 2026-12-24,
/// once the smoother had become faster: the second worker sat idle.)
fn share_for(
    handed: Method,
    chosen: &[Method],
    to_run: &[Method],
    settings: &CorrectedSettings,
    vertical: &Unit<Vector3<f64>>,
) -> Option<handoff::Share> {
    if chosen.first() != Some(&handed) {
        return None;
    }
    let online: Vec<Method> = to_run.iter().copied().filter(|m| m.is_online()).collect();
    let methods = online[online.len() / 3..].to_vec();
    (!methods.is_empty()).then(|| handoff::Share {
        methods,
        sequence: settings.euler_sequence,
        margin_rad: settings.gimbal_lock_margin_deg.to_radians(),
        vertical: *vertical,
    })
}

impl Begun {
    /// The method handed off, if one was.
    pub fn handed_off(&self) -> Option<Method> {
        self.handed
    }

    /// The first method's result alone (and its twin's, when chosen), read
    /// in the settings' Euler sequence, as an analysis without comparisons
    /// or alignment check: its chart is the one the whole analysis draws.
    /// `None` when no first method ran.
    pub fn preview(&self) -> Option<CorrectedAnalysis> {
        let (method, estimate) = self.first.as_ref()?;
        let time_s = &self.time_s;
        let settings = &self.calibrated.settings;
        let mut result = method_result(*method, estimate.clone(), time_s);
        let mut pass = angles::Pass::new(result.attitudes.len(), None, result.attitudes.own_angles().cloned());
        let margin = settings.gimbal_lock_margin_deg.to_radians();
        pass.read(usize::MAX, &result.attitudes, settings.euler_sequence, margin, None, false);
        result.reading = pass.finish(time_s).0;
        let mut methods = vec![result];
        for &twin in self.chosen.iter().filter(|&&m| twin_among([*method], m).is_some()) {
            methods.push(MethodResult { method: twin, ..methods[0].clone() });
        }
        Some(self.calibrated.clone().analysis(time_s.clone(), methods, Vec::new(), None))
    }

    /// The other methods and the alignment check (`capture` the one
    /// [`begin`] was given): what [`Waiting::finish`] completes. The share
    /// of the reading the other worker does runs first, and its estimates
    /// go to `share` before the rest run (see [`Waiting::shared_estimates`]).
    pub fn go_on(mut self, capture: &Capture, share: Option<ShareOut>, progress: &mut dyn FnMut(&str, f64)) -> Result<Waiting> {
        let settings = &self.calibrated.settings;
        let handed = self.handed;
        let inputs = self.calibrated.inputs(self.calibrated.series(capture, &self.time_s, self.held.as_ref()));
        let ran_first = self.first.as_ref().map(|(m, _)| *m);
        let here: Vec<Method> = self.to_run.iter().copied().filter(|&m| Some(m) != handed && Some(m) != ran_first).collect();
        // The alignment check compares TRIAD with strapdown at the samples
        // it scores: strapdown's attitudes there, from its run or, when it
        // was not chosen, from a run that keeps only those (natively beside
        // the methods, as it needs nothing they give).
        let check = |strapdown: Option<&Estimate>| {
            settings.check_alignment.then(|| {
                let scored = crate::alignment::scored_samples(inputs.body.len());
                let strapdown_attitudes: Vec<UnitQuaternion<f64>> = match strapdown {
                    Some(estimate) => scored.iter().map(|&i| estimate.attitudes.at(i)).collect(),
                    None => Method::strapdown().run_keeping(&inputs, &settings.methods, &scored),
                };
                check_alignment(
                    capture,
                    &settings.sensor,
                    &settings.maps,
                    self.calibrated.magnetometer.as_ref().ok().map(|fit| fit.hard_iron),
                    &strapdown_attitudes,
                    self.peak_rate_deg_s,
                    self.calibrated.reference.window.clone(),
                )
            })
        };
        let alone = cfg!(not(target_arch = "wasm32")) && !self.to_run.contains(&Method::strapdown());
        // The share's methods first, so that the other worker has their
        // estimates once it has answered, rather than waiting for the rest
        // (the page's helper sat idle 0.19 s at a million rows).
        let (early, late): (Vec<Method>, Vec<Method>) = here.iter().partition(|m| self.shared.contains(m));
        let (shared, first) = (&self.shared, &self.first);
        let (ran, checked) = super::beside(
            || {
                let run = |&method: &Method| method.run(&inputs, &settings.methods);
                let fraction = |done: usize| 0.1 + 0.7 * done as f64 / here.len() as f64;
                let mut ran: Vec<(Method, Estimate)> =
                    early.iter().copied().zip(each(&early, run, &mut |done, method| progress(method.label(), fraction(done)))).collect();
                if let Some(share) = share {
                    let estimates = share_estimates(shared, |method| {
                        first.iter().chain(&ran).find(|(m, _)| *m == method).map(|(_, estimate)| estimate)
                    });
                    if !estimates.is_empty() {
                        share(&estimates);
                    }
                }
                let later = each(&late, run, &mut |done, method| progress(method.label(), fraction(early.len() + done)));
                ran.extend(late.iter().copied().zip(later));
                ran
            },
            || alone.then(|| check(None)),
        );
        let mut ran: Vec<(Method, Option<Estimate>)> = ran.into_iter().map(|(m, e)| (m, Some(e))).collect();
        let mut first = self.first.take().map(|(_, e)| e);
        let estimates: Vec<(Method, Option<Estimate>)> = self
            .to_run
            .iter()
            .map(|&m| {
                let estimate = if Some(m) == handed {
                    None
                } else if Some(m) == ran_first {
                    first.take()
                } else {
                    ran.iter_mut().find(|(k, _)| *k == m).and_then(|(_, e)| e.take())
                };
                (m, estimate)
            })
            .collect();

        let alignment = checked.unwrap_or_else(|| {
            if settings.check_alignment {
                progress("alignment check", 0.8);
            }
            check(estimates.iter().find(|(m, _)| *m == Method::strapdown()).and_then(|(_, e)| e.as_ref()))
        });

        Ok(Waiting { calibrated: self.calibrated, time_s: self.time_s, chosen: self.chosen, estimates, shared: self.shared, alignment })
    }
}

impl Waiting {
    /// The method handed off, if one was.
    pub fn handed_off(&self) -> Option<Method> {
        self.estimates.iter().find(|(_, e)| e.is_none()).map(|(m, _)| *m)
    }

    /// The estimates of the share of the reading the other worker does
    /// (see [`crate::presets::shared`]), in its order, for it to read rather
    /// than run again; none when there is no share.
    pub fn shared_estimates(&self) -> Vec<(Method, &Estimate)> {
        share_estimates(&self.shared, |method| self.estimates.iter().find(|(m, _)| *m == method).and_then(|(_, e)| e.as_ref()))
    }

    /// The whole analysis of `capture` (the capture [`start`] was given),
    /// with `answer` the handed-off method's estimate as the other worker
    /// gave it back; every method read here (see [`Waiting::finish_here`]).
    pub fn finish(
        self,
        capture: &Capture,
        answer: Option<handoff::Message>,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Result<CorrectedAnalysis> {
        self.finish_here(capture, answer, progress)?.complete(None, progress)
    }

    /// The analysis of `capture` but for the share of the reading the other
    /// worker does: [`Finishing::complete`] takes its readings. With
    /// `answer` the handed-off method's estimate as the other worker gave it
    /// back. Without an answer (the other worker failed), or with one that
    /// cannot be read (then a note says so), the method runs here on the
    /// calibrated series read again from `capture`, and every method is
    /// read here: the same result either way.
    pub fn finish_here(
        mut self,
        capture: &Capture,
        mut answer: Option<handoff::Message>,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Result<Finishing> {
        let calibrated = &mut self.calibrated;
        let samples = self.time_s.len();
        let mut answered = false;
        for (method, estimate) in self.estimates.iter_mut().filter(|(_, e)| e.is_none()) {
            let read = answer.take().map(|message| handoff::read_estimate(message, samples));
            *estimate = Some(match read {
                Some(Ok(estimate)) => {
                    answered = true;
                    estimate
                }
                unread => {
                    if let Some(Err(error)) = unread {
                        calibrated.notes.push(format!("{error}; {} ran in this one instead.", method.label()));
                    }
                    progress(method.label(), 0.9);
                    let body = calibrated_body(capture, &calibrated.settings, &calibrated.gyroscope_bias, &calibrated.magnetometer)?;
                    method.run(&calibrated.inputs((&body).into()), &calibrated.settings.methods)
                }
            });
        }
        let time_s = self.time_s;

        // The results in the order chosen; a twin shares its method's series.
        let mut methods: Vec<MethodResult> = Vec::with_capacity(self.chosen.len());
        let mut estimates = self.estimates.into_iter().filter_map(|(_, e)| e);
        for &method in &self.chosen {
            if let Some(position) = twin_among(methods.iter().map(|m| m.method), method) {
                methods.push(MethodResult { method, ..methods[position].clone() });
                continue;
            }
            let Some(estimate) = estimates.next() else { break };
            methods.push(method_result(method, estimate, &time_s));
        }

        // The other worker reads its share only once it has answered.
        let elsewhere: Vec<Method> = if answered { self.shared } else { Vec::new() };
        let settings = &self.calibrated.settings;
        let (sequence, margin) = (settings.euler_sequence, settings.gimbal_lock_margin_deg.to_radians());
        let vertical = self.calibrated.reference.accelerometer;
        let reading = Reading::new(sequence, &methods);
        let here: Vec<usize> =
            reading.iter().flat_map(|r| r.distinct.iter().copied()).filter(|&i| !elsewhere.contains(&methods[i].method)).collect();
        let read = match &reading {
            Some(reading) => {
                reading.read(&here, &methods, &time_s, margin, Some(&vertical), &mut |stage, done| progress(stage, 0.9 + 0.1 * done))
            }
            None => Vec::new(),
        };
        Ok(Finishing {
            calibrated: self.calibrated,
            time_s,
            alignment: self.alignment,
            methods,
            reading,
            read: here.into_iter().zip(read).collect(),
            elsewhere,
        })
    }
}

/// The corrected analysis read but for the share the other worker reads
/// (see [`Waiting::finish_here`]); [`Finishing::complete`] adds it.
#[derive(Debug)]
pub struct Finishing {
    calibrated: Calibrated,
    time_s: Shared<f64>,
    alignment: Option<AlignmentCheck>,
    methods: Vec<MethodResult>,
    /// What the reading shares: the reference's angles, the distinct methods.
    reading: Option<Reading>,
    /// The readings made here, by the method's position.
    read: Vec<(usize, (angles::SequenceReading, Option<AttitudeComparison>))>,
    /// The methods the other worker reads, in table order.
    elsewhere: Vec<Method>,
}

impl Finishing {
    /// Whether the other worker reads a share (then give its readings to
    /// [`Finishing::complete`]).
    pub fn awaits_readings(&self) -> bool {
        !self.elsewhere.is_empty()
    }

    /// The whole analysis, with `readings` those the other worker sent for
    /// its share (see [`crate::presets::shared`]). Without them (it failed),
    /// or with readings that cannot be read (then a note says so), its share
    /// is read here: the same result either way.
    pub fn complete(mut self, readings: Option<handoff::Message>, progress: &mut dyn FnMut(&str, f64)) -> Result<CorrectedAnalysis> {
        let Some(reading) = self.reading.take() else {
            return Ok(self.calibrated.analysis(self.time_s, self.methods, Vec::new(), self.alignment));
        };
        let settings = &self.calibrated.settings;
        let margin = settings.gimbal_lock_margin_deg.to_radians();
        let vertical = self.calibrated.reference.accelerometer;
        let missing: Vec<usize> = reading.distinct.iter().copied().filter(|i| !self.read.iter().any(|(j, _)| j == i)).collect();
        // Its readings are checked to hold the other worker's share, in
        // order: those missing here (anything else is read here).
        let sent = match readings.filter(|_| !missing.is_empty()) {
            Some(message) => match super::shared::read_readings(message, &self.elsewhere, self.time_s.len()) {
                Ok(sent) if sent.iter().map(|(m, _)| *m).eq(missing.iter().map(|&i| self.methods[i].method)) => {
                    Some(sent.into_iter().map(|(_, one)| one).collect())
                }
                Ok(_) => None,
                Err(error) => {
                    self.calibrated.notes.push(format!("{error}; its methods' angles were read in this one instead."));
                    None
                }
            },
            None => None,
        };
        let got = sent.unwrap_or_else(|| {
            reading
                .read(&missing, &self.methods, &self.time_s, margin, Some(&vertical), &mut |stage, done| progress(stage, 0.9 + 0.1 * done))
        });
        self.read.extend(missing.into_iter().zip(got));
        crate::stats::sort_few_by(&mut self.read, |a, b| a.0 < b.0);
        let (readings, comparisons) = reading.assemble(std::mem::take(&mut self.read).into_iter().map(|(_, one)| one).collect(), None);
        for (result, reading) in self.methods.iter_mut().zip(readings) {
            result.reading = reading;
        }
        Ok(self.calibrated.analysis(self.time_s, self.methods, comparisons, self.alignment))
    }
}

/// `capture`'s body-frame series calibrated with the bias and the
/// magnetometer calibration an analysis found.
fn calibrated_body(
    capture: &Capture,
    settings: &CorrectedSettings,
    gyroscope_bias: &Vector3<f64>,
    magnetometer: &std::result::Result<MagnetometerFit, String>,
) -> Result<BodySeries> {
    let mut body = BodySeries::from_capture(capture, &settings.sensor, &settings.maps)?;
    calibrate(&mut body, gyroscope_bias, magnetometer);
    Ok(body)
}

/// What `capture`'s calibrated series is computed from with the bias and
/// the magnetometer calibration found (see [`handoff::Counts`]).
fn counts<'a>(
    capture: &'a Capture,
    settings: &'a CorrectedSettings,
    gyroscope_bias: Vector3<f64>,
    magnetometer: &std::result::Result<MagnetometerFit, String>,
) -> handoff::Counts<'a> {
    handoff::Counts {
        samples: &capture.samples,
        sensor: &settings.sensor,
        maps: &settings.maps,
        gyroscope_bias,
        magnetometer: magnetometer.as_ref().ok().map(|fit| (fit.hard_iron, fit.soft_iron)),
    }
}

/// Removes the gyroscope bias (rad/s) from `body` and applies the
/// magnetometer calibration, when there is one: the calibrated series.
fn calibrate(body: &mut BodySeries, gyroscope_bias: &Vector3<f64>, magnetometer: &std::result::Result<MagnetometerFit, String>) {
    crate::calibration::calibrate(body, gyroscope_bias, magnetometer.as_ref().ok().map(|fit| (&fit.hard_iron, &fit.soft_iron)));
}

/// The position among `earlier` (the methods before it, in order) of the
/// one whose result `method` shares (a twin, such as the quaternion view of
/// TRIAD), if there is one.
fn twin_among(earlier: impl IntoIterator<Item = Method>, method: Method) -> Option<usize> {
    let key = method.info().same_as?;
    earlier.into_iter().position(|m| m.key() == key)
}

/// `method`'s result from its `estimate` over `time_s`, not yet read as angles.
pub(super) fn method_result(method: Method, estimate: Estimate, time_s: &[f64]) -> MethodResult {
    MethodResult {
        method,
        attitudes: estimate.attitudes,
        reading: angles::SequenceReading::default(),
        other_reading: None,
        flag_spans: flag_spans(time_s, &estimate.flags),
    }
}

/// The time spans (s) of each flag a method raised: rest, magnetic
/// disturbance, accelerometer rejected.
fn flag_spans(time_s: &[f64], flags: &[Flags]) -> std::sync::Arc<[Vec<crate::plot::TimeRange>; 3]> {
    let picks: [fn(&Flags) -> bool; 3] = [|f| f.rest, |f| f.magnetic_disturbance, |f| f.accelerometer_rejected];
    std::sync::Arc::new(picks.map(|pick| crate::plot::spans(time_s, flags.iter().map(pick))))
}

/// Every method's angles read in `sequence` (in the order of `methods`; a
/// twin shares its method's reading) and every method after the first
/// compared with the first in it. A twin of the first shares its series:
/// its errors are all zero ([`AttitudeComparison::identical`]). The comparisons'
/// rotation errors (about `vertical`) are taken from `known` comparisons
/// (in another sequence) when given, else computed. `progress` hears each
/// method's stage before it, with the fraction of them done.
fn read_in(
    sequence: EulerSequence,
    methods: &[MethodResult],
    time_s: &[f64],
    margin_rad: f64,
    vertical: &Unit<Vector3<f64>>,
    known: Option<&[(Method, AttitudeComparison)]>,
    progress: &mut dyn FnMut(&str, f64),
) -> (Vec<angles::SequenceReading>, Vec<(Method, AttitudeComparison)>) {
    let Some(reading) = Reading::new(sequence, methods) else { return (Vec::new(), Vec::new()) };
    let about = known.is_none().then_some(vertical);
    let read = reading.read(&reading.distinct, methods, time_s, margin_rad, about, progress);
    reading.assemble(read, known)
}

/// What reading every method's angles in one sequence shares: the
/// reference method's angles, and which methods are read (a twin is not).
#[derive(Debug)]
pub(super) struct Reading {
    keys: Vec<Method>,
    /// The methods read, by position: those that are no twin.
    distinct: Vec<usize>,
    reference: angles::Reference,
}

impl Reading {
    pub(super) fn new(sequence: EulerSequence, methods: &[MethodResult]) -> Option<Reading> {
        let mut reading = Reading::begin(sequence, methods)?;
        reading.reference.extend(usize::MAX);
        Some(reading)
    }

    /// [`Reading::new`] with none of the reference's angles read yet.
    fn begin(sequence: EulerSequence, methods: &[MethodResult]) -> Option<Reading> {
        let first = methods.first()?;
        let keys: Vec<Method> = methods.iter().map(|m| m.method).collect();
        let twin = |i: usize| twin_among(keys[..i].iter().copied(), keys[i]);
        let distinct = (0..methods.len()).filter(|&i| twin(i).is_none()).collect();
        let reference = angles::Reference::begin(first.attitudes.clone(), sequence);
        Some(Reading { keys, distinct, reference })
    }

    fn twin(&self, i: usize) -> Option<usize> {
        twin_among(self.keys[..i].iter().copied(), self.keys[i])
    }

    /// Methods `indices`' readings, each as [`Reading::one`] gives it (on
    /// threads natively), `progress` hearing each method's stage before it
    /// with the fraction of them done.
    pub(super) fn read(
        &self,
        indices: &[usize],
        methods: &[MethodResult],
        time_s: &[f64],
        margin_rad: f64,
        about: Option<&Unit<Vector3<f64>>>,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Vec<(angles::SequenceReading, Option<AttitudeComparison>)> {
        // Fewer passes than cores beside the reference's own (which only
        // reads the angles it has): each spreads over two.
        let others = indices.iter().filter(|&&i| i != 0).count();
        let spread = others > 0 && others < cores();
        each(indices, |&i| self.one(i, methods, time_s, margin_rad, about, spread), &mut |done, &i| {
            progress(&format!("angles and comparisons: {}", methods[i].method.label()), done as f64 / indices.len() as f64)
        })
    }

    /// Method `i`'s reading, and its comparison with the first (computing
    /// the rotation errors about `about` when given; `spread`: see
    /// [`angles::Pass::read`]).
    pub(super) fn one(
        &self,
        i: usize,
        methods: &[MethodResult],
        time_s: &[f64],
        margin_rad: f64,
        about: Option<&Unit<Vector3<f64>>>,
        spread: bool,
    ) -> (angles::SequenceReading, Option<AttitudeComparison>) {
        let mut pass = self.pass(i, methods, about);
        self.advance(&mut pass, i, methods, usize::MAX, margin_rad, spread);
        pass.finish(time_s)
    }

    /// Method `i`'s pass, not begun (see [`Reading::one`]).
    fn pass(&self, i: usize, methods: &[MethodResult], about: Option<&Unit<Vector3<f64>>>) -> angles::Pass {
        let own = methods[i].attitudes.own_angles().cloned();
        if i == 0 {
            angles::Pass::itself(&self.reference, own)
        } else {
            angles::Pass::new(methods[i].attitudes.len(), Some((&self.reference, about)), own)
        }
    }

    /// Method `i`'s pass read up to the block that holds sample `until`.
    fn advance(&self, pass: &mut angles::Pass, i: usize, methods: &[MethodResult], until: usize, margin_rad: f64, spread: bool) {
        if i == 0 {
            // Its angles are read already.
            pass.read_itself(until, &self.reference, margin_rad);
        } else {
            pass.read(until, &methods[i].attitudes, self.reference.sequence(), margin_rad, Some(&self.reference), spread);
        }
    }

    /// Every method's reading and the comparisons, from the distinct
    /// methods' (in order), the rotation errors taken from `known` when given.
    fn assemble(
        &self,
        read: Vec<(angles::SequenceReading, Option<AttitudeComparison>)>,
        known: Option<&[(Method, AttitudeComparison)]>,
    ) -> (Vec<angles::SequenceReading>, Vec<(Method, AttitudeComparison)>) {
        let mut read = read.into_iter();
        let mut readings: Vec<angles::SequenceReading> = Vec::with_capacity(self.keys.len());
        let mut compared: Vec<Option<AttitudeComparison>> = Vec::with_capacity(self.keys.len());
        for i in 0..self.keys.len() {
            if let Some(t) = self.twin(i) {
                readings.push(readings[t].clone());
                compared.push(if t == 0 { Some(AttitudeComparison::identical()) } else { compared[t].clone() });
                continue;
            }
            let Some((reading, comparison)) = read.next() else { break };
            readings.push(reading);
            compared.push(comparison);
        }
        let mut comparisons: Vec<(Method, AttitudeComparison)> =
            self.keys.iter().zip(compared).skip(1).filter_map(|(&method, c)| Some((method, c?))).collect();
        for (method, comparison) in &mut comparisons {
            if let Some((_, other)) = known.unwrap_or_default().iter().find(|(m, _)| m == method) {
                (comparison.total, comparison.heading, comparison.inclination) = (other.total, other.heading, other.inclination);
            }
        }
        (readings, comparisons)
    }
}

/// The other Euler sequence read ahead while the page is idle, a run of
/// samples at a time: once done, switching to it costs only the drawing. See
/// [`CorrectedAnalysis::read_ahead`].
#[derive(Debug)]
pub struct ReadAhead {
    reading: Reading,
    /// The distinct methods read, in order.
    read: Vec<(angles::SequenceReading, Option<AttitudeComparison>)>,
    /// The next one's pass, under way.
    current: Option<angles::Pass>,
}

/// Samples a step of [`CorrectedAnalysis::read_ahead`] reads in a page:
/// about 10 ms of its time, so that an input waits for no longer.
pub const READ_AHEAD_SAMPLES: usize = 1 << 17;

impl CorrectedAnalysis {
    /// Reads a little more of the analysis in the other Euler sequence (the
    /// one not in the settings), as [`with_sequence`] would read it: the
    /// reference's angles, then each method's, `step` samples at a time (in
    /// whole blocks; a page takes [`READ_AHEAD_SAMPLES`]), keeping the work
    /// so far in `ahead`. The last step stores the other sequence's readings
    /// and comparisons, so [`with_sequence`] only swaps them in. Answers
    /// whether there is more to read. `ahead` must be this analysis's (the
    /// workspace forgets it with the analysis).
    pub fn read_ahead(&mut self, ahead: &mut Option<ReadAhead>, step: usize) -> bool {
        if self.other_comparisons.is_some() {
            *ahead = None;
            return false;
        }
        let sequence = self.settings.euler_sequence.other();
        // Begun for the other sequence (this one, before a switch): begun again.
        if ahead.as_ref().is_some_and(|a| a.reading.reference.sequence() != sequence) {
            *ahead = None;
        }
        if ahead.is_none() {
            let Some(reading) = Reading::begin(sequence, &self.methods) else { return false };
            *ahead = Some(ReadAhead { reading, read: Vec::new(), current: None });
        }
        let Some(state) = ahead.as_mut() else { return false };
        let ReadAhead { reading, read, current } = state;
        let margin = self.settings.gimbal_lock_margin_deg.to_radians();
        if !reading.reference.is_complete() {
            reading.reference.extend(reading.reference.read_so_far() + step.max(1));
            return true;
        }
        if let Some(&i) = reading.distinct.get(read.len()) {
            let pass = current.get_or_insert_with(|| reading.pass(i, &self.methods, None));
            reading.advance(pass, i, &self.methods, pass.read_so_far() + step.max(1), margin, false);
            if !pass.is_complete() {
                return true;
            }
            if let Some(pass) = current.take() {
                read.push(pass.finish(&self.time_s));
            }
        }
        if read.len() < reading.distinct.len() {
            return true;
        }
        let Some(state) = ahead.take() else { return false };
        let (readings, comparisons) = state.reading.assemble(state.read, Some(&self.comparisons));
        for (result, reading) in self.methods.iter_mut().zip(readings) {
            result.other_reading = Some(reading);
        }
        self.other_comparisons = Some(comparisons);
        false
    }
}

/// The same analysis read in another Euler sequence: everything else stays
/// as it is (nothing else depends on how attitudes are written as angles).
/// The first time `sequence` is asked for, each method's angles are read in
/// it from the attitudes already computed (their charts' summaries, gimbal
/// lock, comparisons), exactly as [`analyze`] reads them; both readings are
/// then kept, so going back costs nothing.
pub fn with_sequence(mut analysis: CorrectedAnalysis, sequence: EulerSequence, progress: &mut dyn FnMut(&str, f64)) -> CorrectedAnalysis {
    let current = analysis.settings.euler_sequence;
    if sequence == current {
        return analysis;
    }
    // The other sequence's readings and comparisons, kept or read now (they
    // are kept and read together).
    let (readings, comparisons): (Vec<angles::SequenceReading>, _) = match analysis.other_comparisons.take() {
        Some(comparisons) => (analysis.methods.iter_mut().map(|m| m.other_reading.take().unwrap_or_default()).collect(), comparisons),
        None => read_in(
            sequence,
            &analysis.methods,
            &analysis.time_s,
            analysis.settings.gimbal_lock_margin_deg.to_radians(),
            &analysis.reference.accelerometer,
            Some(&analysis.comparisons),
            progress,
        ),
    };
    for (result, reading) in analysis.methods.iter_mut().zip(readings) {
        result.other_reading = Some(std::mem::replace(&mut result.reading, reading));
    }
    analysis.other_comparisons = Some(std::mem::replace(&mut analysis.comparisons, comparisons));
    analysis.settings.euler_sequence = sequence;
    analysis
}

/// The cores work is spread over: natively the machine's, in wasm one.
fn cores() -> usize {
    #[cfg(not(target_arch = "wasm32"))]
    return std::thread::available_parallelism().map_or(2, |n| n.get());
    #[cfg(target_arch = "wasm32")]
    return 1;
}

/// `work` on every item, the results in order of the items: natively on a
/// thread a core, each thread taking the next item not yet taken (the first
/// items first: the table puts the longest method first), in wasm one after
/// the other, telling `progress` before each. As many threads as cores, not
/// one an item: with every method at a million rows the CLI took 0.89 of
/// the time (fewer switches between threads on the same core).
fn each<T: Sync, R: Send>(items: &[T], work: impl Fn(&T) -> R + Sync, progress: &mut dyn FnMut(usize, &T)) -> Vec<R> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use std::sync::atomic::{AtomicUsize, Ordering};
        if let Some(first) = items.first() {
            progress(0, first);
        }
        let threads = cores().min(items.len());
        let next = AtomicUsize::new(0);
        let mut done: Vec<(usize, R)> = std::thread::scope(|scope| {
            let (work, next) = (&work, &next);
            let running: Vec<_> = (0..threads)
                .map(|_| {
                    scope.spawn(move || {
                        let mut mine = Vec::new();
                        loop {
                            let index = next.fetch_add(1, Ordering::Relaxed);
                            let Some(item) = items.get(index) else { break mine };
                            mine.push((index, work(item)));
                        }
                    })
                })
                .collect();
            // A panic in a method is a bug; it surfaces as one here.
            running.into_iter().flat_map(|thread| thread.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))).collect()
        });
        done.sort_by_key(|&(index, _)| index);
        done.into_iter().map(|(_, result)| result).collect()
    }
    #[cfg(target_arch = "wasm32")]
    {
        items
            .iter()
            .enumerate()
            .map(|(done, item)| {
                progress(done, item);
                work(item)
            })
            .collect()
    }
}

fn longest(windows: &[Range<usize>]) -> Option<Range<usize>> {
    windows.iter().max_by_key(|w| w.len()).cloned()
}

fn gyroscope_bias(
    body: &BodySeries,
    interval_s: f64,
    windows: &[Range<usize>],
    calibration: Option<&Capture>,
    settings: &CorrectedSettings,
    notes: &mut Vec<String>,
) -> Result<(Vector3<f64>, BiasSource)> {
    if let Some(calibration) = calibration {
        let rest = BodySeries::from_capture(calibration, &settings.sensor, &settings.maps)?;
        // Another board's rest capture would bring another board's bias.
        let (ours, theirs) = (interval_s, median_interval_s(&rest));
        if (ours / theirs - 1.0).abs() > 0.1 {
            notes.push(format!(
                "The calibration capture {} samples every {:.1} ms and this one every {:.1} ms: if they come from different boards or sketches, its gyroscope bias does not apply here; choose a rest capture of this board, or none.",
                calibration.name,
                theirs * 1000.0,
                ours * 1000.0
            ));
        }
        let found = longest(&rest_windows_at(&rest, &settings.rest, theirs));
        if found.is_none() {
            notes.push(format!(
                "{} has no stretch at rest by the rest-detection thresholds; its whole mean was taken as the gyroscope bias.",
                calibration.name
            ));
        }
        let at_rest = found.is_some();
        let window = found.unwrap_or(0..rest.len());
        let bias = mean_over(&rest.gyroscope, window.clone());
        return Ok((bias, BiasSource::Calibration { capture: calibration.name.clone(), window, at_rest }));
    }
    match longest(windows) {
        Some(window) => Ok((mean_over(&body.gyroscope, window.clone()), BiasSource::RestWindow(window))),
        None => {
            notes.push(
                "No rest window found and no calibration capture given: the gyroscope bias was not removed. Give a rest capture as calibration."
                    .to_string(),
            );
            Ok((Vector3::zeros(), BiasSource::None))
        }
    }
}

fn reference_vectors(
    capture: &Capture,
    body: &BodySeries,
    windows: &[Range<usize>],
    settings: &CorrectedSettings,
    notes: &mut Vec<String>,
) -> Result<ReferenceVectors> {
    let (window, at_rest) = match windows.first() {
        Some(first) if first.start == 0 => (first.clone(), true),
        _ => {
            let rate = capture.timing().mean_rate_hz;
            let count = ((settings.reference_window_s * rate).round() as usize).clamp(1, body.len());
            notes.push(format!(
                "The capture does not start at rest: the reference vectors are the means of its first {count} samples ({:.2} s).",
                settings.reference_window_s
            ));
            (0..count, false)
        }
    };
    let degenerate = |sensor: &str| {
        Error::Analysis(format!(
            "{}: the mean {sensor} over samples {}–{} is zero, so it cannot define a reference direction",
            capture.name,
            window.start + 1,
            window.end
        ))
    };
    let mean_force = mean_over(&body.accelerometer, window.clone());
    let accelerometer = Unit::try_new(mean_force, 1e-12).ok_or_else(|| degenerate("accelerometer"))?;
    let magnetometer = Unit::try_new(mean_over(&body.magnetometer, window.clone()), 1e-12).ok_or_else(|| degenerate("magnetometer"))?;
    Ok(ReferenceVectors { accelerometer, magnetometer, accelerometer_magnitude: mean_force.norm(), window, at_rest })
}
