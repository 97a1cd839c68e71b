//! The state of an interactive session: loaded captures with their roles,
//! the settings, which capture is analysed against which calibration, and
//! the cached analysis. The page's `Session` is a thin wrapper around it.

use std::str::FromStr;

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};

use crate::alignment::MIN_PEAK_RATE_DEG_S;
use crate::analysis::{self, Analysis, Settings};
use crate::attitude::EulerSequence;
use crate::capture::{Capture, CaptureReader, ParseOptions, TimingDiagnostics};
use crate::error::{Error, Result};
use crate::keyed::Keyed;
use crate::live::{LiveSettings, LiveStream};
use crate::plot::{self, ChartStyle, Panel, PanelFrame, Reading, ReportMethod, TimeRange};
use crate::presets::corrected::Method;
use crate::presets::Preset;
use crate::sensor::SensorModel;
use crate::tables::{self, Table};
use crate::truth::{Score, Truth};

/// What a capture is for in the lab.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// At rest: calibrates the others.
    Rest,
    /// At rest with a disturbance (phone, clapping).
    Interference,
    /// The board turned: attitude is analysed on it.
    Motion,
}

impl Keyed for Role {
    const ALL: &'static [Role] = &[Role::Rest, Role::Interference, Role::Motion];
    const SETTING: &'static str = "role";

    /// `rest`, `interference` or `motion`.
    fn key(self) -> &'static str {
        match self {
            Role::Rest => "rest",
            Role::Interference => "interference",
            Role::Motion => "motion",
        }
    }
}

impl Role {
    /// `rest`, `interference` or `motion` (see [`Keyed::key`]).
    pub fn key(self) -> &'static str {
        Keyed::key(self)
    }
}

crate::keyed_text!(Role, display);

/// Guesses a capture's role: motion when the gyroscope turns faster than
/// [`MIN_PEAK_RATE_DEG_S`] about its median; else interference when its name
/// says phone or clapping (`cel`, `phone`, `palm`, `clap`); else rest.
pub fn guess_role(capture: &Capture, model: &SensorModel) -> Role {
    // The rate at rest is the median of at most 100 000 evenly spaced
    // samples: enough for a guess, and a large capture loads sooner.
    // (Reading the picked samples alone, the three axes in one pass: a
    // sample iterator stepped by `step_by` would read every one it skips.)
    let step = capture.len().div_ceil(100_000).max(1);
    let gyroscope = |i: usize| capture.samples.sensors_at(i).gyroscope;
    let mut axes: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(capture.len().div_ceil(step)));
    for i in (0..capture.len()).step_by(step) {
        let rate = gyroscope(i);
        axes.iter_mut().zip(rate.iter()).for_each(|(values, &value)| values.push(value));
    }
    let medians = nalgebra::Vector3::from(axes.map(|mut values| crate::stats::median_in_place(&mut values)));
    // Moving as soon as one sample turns fast enough: a motion capture is
    // told from its first turn, not from a pass over all of it.
    let moving = (0..capture.len()).any(|i| (gyroscope(i) - medians).norm() / model.gyroscope_lsb_per_deg_s >= MIN_PEAK_RATE_DEG_S);
    if moving {
        return Role::Motion;
    }
    let name = capture.name.to_ascii_lowercase();
    if ["cel", "phone", "palm", "clap"].iter().any(|word| name.contains(word)) {
        Role::Interference
    } else {
        Role::Rest
    }
}

/// Which capture calibrates the analysed one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CalibrationChoice {
    /// The most recently added rest capture other than the analysed one
    /// and from the same source (the default): the simulated sample's rest
    /// capture calibrates only the sample's captures, since it is another
    /// board's, and captures dropped after the sample calibrate each other.
    /// With none, the analysed capture calibrates itself.
    #[default]
    Auto,
    /// None: the analysed capture itself (the report's own practice).
    Itself,
    /// This capture.
    Capture(usize),
}

/// A capture with its role.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedCapture {
    /// The capture.
    pub capture: Capture,
    /// Its role, guessed on load and changeable.
    pub role: Role,
    /// Ground truth attached to it, one row per capture row.
    pub truth: Option<Truth>,
    /// One of the simulated sample's captures ([`Workspace::load_sample`]).
    sample: bool,
    /// Its nine raw channels' extremes per block (accelerometer, magnetometer,
    /// gyroscope; x, y, z each), computed when its sensors are first drawn.
    sensor_extremes: std::sync::OnceLock<std::sync::Arc<[plot::BlockExtremes; 9]>>,
    /// Its timing diagnostics, computed when first asked for.
    timing: std::sync::OnceLock<TimingDiagnostics>,
}

impl LoadedCapture {
    /// Whether it is one of the simulated sample's captures, which an
    /// automatic calibration pairs only with each other.
    pub fn is_sample(&self) -> bool {
        self.sample
    }

    /// The memory it and its truth hold, in bytes (what a page counts
    /// against its room for captures).
    pub fn held_bytes(&self) -> usize {
        self.capture.held_bytes() + self.truth.as_ref().map_or(0, Truth::held_bytes)
    }

    /// Its sampling diagnostics ([`Capture::timing`]), computed once: the
    /// page lists them for every capture at every refresh.
    pub fn timing(&self) -> &TimingDiagnostics {
        self.timing.get_or_init(|| self.capture.timing())
    }

    /// The per-block extremes of its nine raw channels (the same samples are
    /// the extremes once scaled: every scale factor is positive).
    fn sensor_extremes(&self) -> &[plot::BlockExtremes; 9] {
        self.sensor_extremes.get_or_init(|| {
            let samples = &self.capture.samples;
            std::sync::Arc::new(match samples.integer_counts() {
                Some(counts) => plot::BlockExtremes::of_integer_channels(counts),
                None => plot::BlockExtremes::of_channels(samples.len(), |i| samples.at(i).channels()),
            })
        })
    }
}

/// What a file added to the workspace became.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Added {
    /// A capture, at this index.
    Capture(usize),
    /// A saved workspace, which replaced everything.
    Workspace,
    /// A truth file, attached to the capture at this index.
    Truth(usize),
}

/// A file being added as its bytes come, in file order (a page reads a
/// large file from disk in chunks): a capture's lines are read as they come
/// (see [`CaptureReader`]); a saved workspace or a truth file, told apart by
/// its first 4096 bytes as [`Workspace::add_file`] tells them, is kept and
/// read whole at the end. [`Workspace::add_incoming`] then adds it, with
/// the same outcome as [`Workspace::add_file`] of the whole file.
#[derive(Debug)]
pub struct IncomingFile {
    name: String,
    options: ParseOptions,
    size: u64,
    /// The most memory the file may take, in bytes (see [`IncomingFile::with_memory_limit`]).
    memory_limit: Option<usize>,
    state: Incoming,
}

/// The first bytes of an [`IncomingFile`] that tell what it is: as many
/// as [`is_capture`] looks at.
const KIND_BYTES: usize = crate::truth::TRUTH_HEAD_BYTES;

/// Whether a file starting with `start` is read as a capture: it is
/// neither a saved workspace (told by its first line) nor a truth file
/// (told by its first [`crate::truth::TRUTH_HEAD_BYTES`]).
fn is_capture(start: &[u8]) -> bool {
    !crate::saved::looks_like_workspace(start) && !crate::truth::looks_like_truth(start)
}

#[derive(Debug)]
enum Incoming {
    /// The bytes so far, until they tell what the file is.
    Start(Vec<u8>),
    /// Every byte so far: not a capture.
    Whole(Vec<u8>),
    /// A capture, read as it comes.
    Capture(CaptureReader),
}

impl IncomingFile {
    /// The file `name`, of `size` bytes (0 when unknown), about to come.
    pub fn new(name: &str, options: ParseOptions, size: u64) -> IncomingFile {
        IncomingFile { name: name.to_string(), options, size, memory_limit: None, state: Incoming::Start(Vec::new()) }
    }

    /// The same file, refused once it would take more than `bytes` of
    /// memory: a capture as [`CaptureReader::with_memory_limit`] refuses it,
    /// any other file (kept whole until it is added) past `bytes` of it.
    pub fn with_memory_limit(mut self, bytes: usize) -> IncomingFile {
        self.memory_limit = Some(bytes);
        self
    }

    /// Reads the next `chunk`. A capture's error comes as soon as its
    /// chunk is read (then nothing more is read); any other file's, once
    /// the file is added.
    pub fn feed(&mut self, chunk: &[u8]) -> Result<()> {
        match &mut self.state {
            Incoming::Capture(reader) => reader.feed(chunk),
            Incoming::Whole(bytes) => {
                bytes.extend_from_slice(chunk);
                crate::capture::check_bytes(&self.name, bytes.len(), self.memory_limit, false)
            }
            Incoming::Start(bytes) => {
                bytes.extend_from_slice(chunk);
                if bytes.len() < KIND_BYTES {
                    return Ok(());
                }
                let mut start = std::mem::take(bytes);
                if !is_capture(&start) {
                    crate::capture::reserve_told_size(&mut start, self.size, self.memory_limit);
                    let kept = crate::capture::check_bytes(&self.name, start.len(), self.memory_limit, false);
                    self.state = Incoming::Whole(start);
                    return kept;
                }
                let reader = CaptureReader::new(&self.name, self.options, self.size);
                let mut reader = match self.memory_limit {
                    Some(limit) => reader.with_memory_limit(limit),
                    None => reader,
                };
                let read = reader.feed(&start);
                self.state = Incoming::Capture(reader);
                read
            }
        }
    }
}

/// The most captures a workspace takes from files (a live recording is
/// always kept): far more than a lab session has, few enough to list.
pub const MAX_CAPTURES: usize = 1000;

/// Rows of the results file in each of [`Workspace::results_csv_part`]'s
/// parts: a few MB of text each, even with every method.
pub const RESULTS_PART_ROWS: usize = 1 << 14;

/// What a setting changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Only what the charts show (the methods shown, the time range, the
    /// cursor, the board's methods, the live method): nothing is recomputed,
    /// and only the charts whose stamps changed need drawing again.
    Display,
    /// The angles only (another Euler sequence, with an analysis at hand):
    /// the attitudes stand, the angles and what follows from them are read
    /// again when next asked for (or were read ahead), and the tables and
    /// the charts whose stamps changed need showing again; nothing else does.
    Angles,
    /// The analysis: what follows from the setting is computed again when
    /// next asked for.
    Analysis,
}

/// The charts a workspace can draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Chart {
    /// The analysed capture's raw sensors.
    Sensors,
    /// One method of the corrected preset.
    Method(Method),
    /// One method of the report preset.
    ReportMethod(ReportMethod),
    /// Every method overlaid, per axis.
    Comparison,
    /// One method's error against the analysed capture's truth.
    TruthErrors(Method),
    /// The board in 3D at the cursor's time, by one or two methods.
    Board,
    /// Rest and interference captures side by side.
    Interference,
    /// The Allan deviation of the rest capture in effect.
    Allan,
}

impl Chart {
    /// A stable key: `sensors`, `method-triad`, `report-quaternion`, `comparison`, `interference`, …
    pub fn key(self) -> String {
        match self {
            Chart::Sensors => "sensors".to_string(),
            Chart::Method(method) => format!("method-{}", method.key()),
            Chart::ReportMethod(ReportMethod::Triad) => "report-triad".to_string(),
            Chart::ReportMethod(ReportMethod::Trapezoid) => "report-trapz".to_string(),
            Chart::ReportMethod(ReportMethod::Quaternion) => "report-quat".to_string(),
            Chart::Comparison => "comparison".to_string(),
            Chart::TruthErrors(method) => format!("truth-{}", method.key()),
            Chart::Board => "board".to_string(),
            Chart::Interference => "interference".to_string(),
            Chart::Allan => "allan".to_string(),
        }
    }

    /// Whether it stacks several panels (the page gives it a tall canvas).
    pub fn tall(self) -> bool {
        matches!(self, Chart::Sensors | Chart::Comparison | Chart::Interference | Chart::Allan)
    }

    /// Whether its x axis is the analysed capture's time: such charts share
    /// one time range ([`Workspace::view`]) and a cursor.
    pub fn is_time(self) -> bool {
        matches!(self, Chart::Sensors | Chart::Method(_) | Chart::ReportMethod(_) | Chart::Comparison | Chart::TruthErrors(_))
    }

    /// The key of the page section it belongs to (see [`crate::tables::SECTIONS`]).
    pub fn section(self) -> &'static str {
        match self {
            Chart::Sensors => "sensors",
            Chart::Method(_) | Chart::ReportMethod(_) => "methods",
            Chart::Comparison | Chart::TruthErrors(_) => "comparison",
            Chart::Board => "board",
            Chart::Interference => "interference",
            Chart::Allan => "allan",
        }
    }

    /// A heading for the page.
    pub fn title(self) -> String {
        match self {
            Chart::Sensors => "Raw sensors".to_string(),
            Chart::Method(method) => method.label().to_string(),
            Chart::ReportMethod(ReportMethod::Triad) => "TRIAD (report)".to_string(),
            Chart::ReportMethod(ReportMethod::Trapezoid) => "Trapezoid (report)".to_string(),
            Chart::ReportMethod(ReportMethod::Quaternion) => "Quaternion (report)".to_string(),
            Chart::Comparison => "Comparison".to_string(),
            Chart::TruthErrors(method) => format!("{} against the truth", method.label()),
            Chart::Board => "The board at the cursor".to_string(),
            Chart::Interference => "Interference study".to_string(),
            Chart::Allan => "Allan deviation of the rest capture".to_string(),
        }
    }
}

impl FromStr for Chart {
    type Err = Error;
    fn from_str(text: &str) -> Result<Self> {
        let all = [
            Chart::Sensors,
            Chart::Comparison,
            Chart::Board,
            Chart::Interference,
            Chart::Allan,
            Chart::ReportMethod(ReportMethod::Triad),
            Chart::ReportMethod(ReportMethod::Trapezoid),
            Chart::ReportMethod(ReportMethod::Quaternion),
        ]
        .into_iter()
        .chain(Method::all().iter().copied().map(Chart::Method))
        .chain(Method::all().iter().copied().map(Chart::TruthErrors));
        all.into_iter().find(|c| c.key() == text).ok_or_else(|| Error::setting("chart", format!("no chart `{text}`")))
    }
}

/// Reads a time range `start..end` in s (both finite, `start < end`), or
/// `all` (or nothing) for the whole capture.
fn parse_time_range(text: &str) -> Result<Option<TimeRange>> {
    let text = text.trim();
    if text.is_empty() || text == "all" {
        return Ok(None);
    }
    let refuse = |why: &str| Error::setting("view", format!("{why}, in `{text}`: give `start..end` in s, or `all`"));
    let (start, end) = text.split_once("..").ok_or_else(|| refuse("no `..` between the start and the end"))?;
    let number = |part: &str| part.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let (Some(start), Some(end)) = (number(start), number(end)) else {
        return Err(refuse("the start and the end must be numbers"));
    };
    if end <= start {
        return Err(refuse("the end must come after the start"));
    }
    Ok(Some((start, end)))
}

/// Captures, roles, settings and the cached analysis.
#[derive(Debug, Default)]
pub struct Workspace {
    captures: Vec<LoadedCapture>,
    settings: Settings,
    calibration: CalibrationChoice,
    selected: Option<usize>,
    hidden_methods: Vec<Method>,
    live_method: Option<Method>,
    cached: Option<Analysis>,
    cached_scores: Option<Vec<(Method, Score)>>,
    cached_allan: Option<Vec<crate::allan::AllanPoint>>,
    live: Option<LiveStream>,
    live_role: Option<Role>,
    recordings: usize,
    /// Changes with everything a chart shows but the display settings (see
    /// [`Effect::Display`]) and the Euler sequence, which the stamps add
    /// themselves (only the charts that show angles change with the
    /// sequence; the same revision and sequence show the same angles, so a
    /// chart can be drawn in the other sequence ahead, see
    /// [`Workspace::draw_ahead`]).
    revision: u64,
    /// The time span the time charts show (`None`: the whole capture).
    view: Option<TimeRange>,
    /// The cursor's time, in s, where the board view shows the attitude
    /// (`None`: the capture's start).
    cursor: Option<f64>,
    /// The methods the board view shows (empty: the best estimate and TRIAD).
    board_methods: Vec<Method>,
    /// The most memory, in bytes, an analysis may take (see
    /// [`analysis::estimated_bytes`]); `None`: no limit.
    memory_budget: Option<usize>,
    /// The cached analysis awaits its angles in the settings' Euler sequence.
    reangle: bool,
    /// The analysis started with a method handed off, until its answer
    /// comes and then, if the other worker reads a share of the angles,
    /// until its readings come.
    waiting: Option<Pending>,
    /// The analysis begun with TRIAD alone (see [`Workspace::begin_analysis`]),
    /// until [`Workspace::start_analysis`] goes on with it.
    begun: Option<analysis::Begun>,
    /// TRIAD's result from `begun`, for its charts meanwhile.
    preview: Option<crate::presets::corrected::CorrectedAnalysis>,
    /// The cached analysis's other Euler sequence, as far as it is read ahead.
    ahead: Option<crate::presets::corrected::ReadAhead>,
}

/// Revisions are unique across every workspace of the process, so one that
/// replaces another (a saved workspace loaded) never repeats a stamp.
static REVISIONS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn next_revision() -> u64 {
    REVISIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1
}

/// What an analysis handed off in part waits for.
#[derive(Debug)]
enum Pending {
    /// The handed-off method's estimate.
    Answer(analysis::Waiting),
    /// The other worker's readings of its share of the angles.
    Readings(analysis::Finishing),
}

impl Workspace {
    /// An empty workspace with default settings.
    pub fn new() -> Self {
        Workspace { revision: next_revision(), ..Workspace::default() }
    }

    /// A stamp of what chart `chart` shows: it changes whenever the chart
    /// would draw differently at the same size, so a page can skip redrawing
    /// a chart whose stamp it already shows (a display-only change such as
    /// the methods shown redraws only the charts that show them).
    pub fn chart_stamp(&self, chart: Chart) -> String {
        self.chart_stamp_in(chart, self.settings.corrected.euler_sequence)
    }

    /// [`Workspace::chart_stamp`] as it would be in Euler sequence `sequence`.
    fn chart_stamp_in(&self, chart: Chart, sequence: EulerSequence) -> String {
        let view = match (chart.is_time(), self.view) {
            (true, Some((start, end))) => format!("@{start}..{end}"),
            _ => String::new(),
        };
        // The raw sensors, the report preset's own angles, the interference
        // study, the Allan deviation and a method's error against the truth
        // (a rotation angle) do not depend on the Euler sequence.
        let revision = match chart {
            Chart::Sensors | Chart::ReportMethod(_) | Chart::Interference | Chart::Allan | Chart::TruthErrors(_) => {
                self.revision.to_string()
            }
            _ => format!("{}.{sequence}", self.revision),
        };
        if chart == Chart::Board {
            let methods: Vec<&str> = self.board_methods().iter().map(|m| m.key()).collect();
            return format!("{revision}:{}@{:?}", methods.join(","), self.cursor);
        }
        match chart {
            // One method's error against the truth shows that method alone.
            Chart::Comparison => {
                let shown: Vec<&str> = self.shown_methods().iter().map(|m| m.key()).collect();
                format!("{revision}:{}{view}", shown.join(","))
            }
            _ => format!("{revision}{view}"),
        }
    }

    /// The time span the time charts show, in s (`None`: the whole capture).
    pub fn view(&self) -> Option<TimeRange> {
        self.view
    }

    /// The analysed capture's first and last time, in s.
    pub fn time_span(&self) -> Option<TimeRange> {
        // A capture's time never steps back (see `capture::parse`).
        let time = &self.selected_capture().ok()?.time_s;
        let (low, high) = (*time.first()?, *time.last()?);
        (high > low).then_some((low, high))
    }

    /// Limits the memory an analysis may take, in bytes (`None`: no limit):
    /// a larger one is refused before it starts, with the reason.
    pub fn set_memory_budget(&mut self, bytes: Option<usize>) {
        self.memory_budget = bytes;
    }

    /// The cursor's time, in s (`None`: not placed).
    pub fn cursor(&self) -> Option<f64> {
        self.cursor
    }

    /// The methods the board view shows: those chosen, else the best
    /// estimate and TRIAD.
    pub fn board_methods(&self) -> Vec<Method> {
        if !self.board_methods.is_empty() {
            return self.board_methods.clone();
        }
        let mut methods = vec![Method::best()];
        if Method::triad() != Method::best() {
            methods.push(Method::triad());
        }
        methods
    }

    /// Chooses the analysed capture by index, forgetting the time range
    /// and the cursor when it is another capture (they were of that one).
    fn choose(&mut self, index: Option<usize>) {
        if index != self.selected {
            self.view = None;
            self.cursor = None;
        }
        self.selected = index;
    }

    /// [`Workspace::add`] of a file's capture, refused once the workspace
    /// holds [`MAX_CAPTURES`]: a saved workspace of a million one-row
    /// captures loaded, then took 18 s to list, every time the page showed it.
    pub fn try_add(&mut self, capture: Capture) -> Result<usize> {
        if self.captures.len() >= MAX_CAPTURES {
            return Err(Error::Capture {
                file: capture.name,
                message: format!("not added: the workspace holds {MAX_CAPTURES} captures, as many as it may; remove some first"),
            });
        }
        Ok(self.add(capture))
    }

    /// Adds a capture of the user's with a guessed role; returns its index.
    /// A motion capture, the first capture, or the user's first beside the
    /// sample becomes the analysed one.
    pub fn add(&mut self, capture: Capture) -> usize {
        self.add_from(capture, false)
    }

    /// Adds the simulator's four lab captures (rest, phone, clap, motion)
    /// for `seed` as the sample; returns the index of the first.
    pub fn load_sample(&mut self, seed: u64) -> usize {
        let first = self.captures.len();
        for simulated in crate::simulate::simulate_lab(seed, &crate::simulate::SimulatorSettings::default()) {
            self.add_from(simulated.capture, true);
        }
        first
    }

    /// Marks capture `index` as one of the simulated sample's (a saved
    /// workspace says which were).
    pub(crate) fn mark_sample(&mut self, index: usize) -> Result<()> {
        self.check(index)?;
        self.captures[index].sample = true;
        self.invalidate();
        Ok(())
    }

    fn add_from(&mut self, capture: Capture, sample: bool) -> usize {
        let role = guess_role(&capture, &self.settings.corrected.sensor);
        // The user's first capture replaces the sample as the analysed one,
        // whatever its role: it is what they came to see.
        let over_sample = !sample && self.selected.and_then(|s| self.captures.get(s)).is_some_and(LoadedCapture::is_sample);
        self.captures.push(LoadedCapture {
            capture,
            role,
            truth: None,
            sample,
            sensor_extremes: Default::default(),
            timing: Default::default(),
        });
        let index = self.captures.len() - 1;
        if self.selected.is_none() || role == Role::Motion || over_sample {
            self.choose(Some(index));
        }
        self.invalidate();
        index
    }

    /// The loaded captures.
    pub fn captures(&self) -> &[LoadedCapture] {
        &self.captures
    }

    fn check(&self, index: usize) -> Result<()> {
        if index < self.captures.len() {
            Ok(())
        } else {
            Err(Error::setting("capture", format!("no capture {index}: {} are loaded", self.captures.len())))
        }
    }

    /// Removes a capture; the analysed and calibration choices follow.
    pub fn remove(&mut self, index: usize) -> Result<()> {
        self.check(index)?;
        self.captures.remove(index);
        let shift = |i: usize| if i > index { i - 1 } else { i };
        match self.selected {
            Some(s) if s == index => {
                // The range and the cursor were spans of the capture removed.
                self.view = None;
                self.cursor = None;
                self.selected =
                    self.captures.iter().position(|c| c.role == Role::Motion).or(if self.captures.is_empty() { None } else { Some(0) });
            }
            other => self.selected = other.map(shift),
        }
        self.calibration = match self.calibration {
            CalibrationChoice::Capture(c) if c == index => CalibrationChoice::Auto,
            CalibrationChoice::Capture(c) => CalibrationChoice::Capture(shift(c)),
            other => other,
        };
        self.invalidate();
        Ok(())
    }

    /// Changes a capture's role.
    pub fn set_role(&mut self, index: usize, role: Role) -> Result<()> {
        self.check(index)?;
        self.captures[index].role = role;
        self.invalidate();
        Ok(())
    }

    /// Chooses the analysed capture.
    pub fn select(&mut self, index: usize) -> Result<()> {
        self.check(index)?;
        self.choose(Some(index));
        self.invalidate();
        Ok(())
    }

    /// The analysed capture's index.
    pub fn selected(&self) -> Option<usize> {
        self.selected
    }

    /// Chooses the calibration capture.
    pub fn set_calibration(&mut self, choice: CalibrationChoice) -> Result<()> {
        if let CalibrationChoice::Capture(index) = choice {
            self.check(index)?;
        }
        self.calibration = choice;
        self.invalidate();
        Ok(())
    }

    /// The calibration choice as set.
    pub fn calibration_choice(&self) -> CalibrationChoice {
        self.calibration
    }

    /// The calibration capture in effect, if any.
    pub fn calibration(&self) -> Option<usize> {
        match self.calibration {
            CalibrationChoice::Itself => None,
            CalibrationChoice::Capture(index) => Some(index),
            CalibrationChoice::Auto => {
                self.captures.iter().enumerate().rposition(|(i, c)| c.role == Role::Rest && Some(i) != self.selected && self.same_source(c))
            }
        }
    }

    /// Whether `capture` comes from the analysed capture's source (the
    /// sample, or the user's files), or nothing is analysed: the sample's
    /// board is not the user's, so its rest and interference captures
    /// describe only the sample's captures, and the user's only the user's.
    fn same_source(&self, capture: &LoadedCapture) -> bool {
        match self.selected.and_then(|s| self.captures.get(s)) {
            Some(analysed) => analysed.sample == capture.sample,
            None => true,
        }
    }

    /// The capture of [`Workspace::calibration`], if any.
    fn calibration_capture(&self) -> Option<&Capture> {
        self.calibration().and_then(|i| self.captures.get(i)).map(|c| &c.capture)
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Sets one setting from text, as the page's controls give it: an
    /// analysis setting by [`Settings::set`] (the CLI's `--set` path), or
    /// one of the page's own: `show-<method>` (true | false), `live-method`
    /// (an online method's key), `view` (the time charts' span,
    /// `start..end` in s, or `all`), `cursor` (a time in s, or `none`),
    /// `board` (one or two method keys, comma-separated, for the board
    /// view). Nothing changes when the value is refused. Says whether the
    /// change was to the display only.
    pub fn set_setting(&mut self, name: &str, value: &str) -> Result<Effect> {
        crate::analysis::check_setting_text(name, value)?;
        let mut settings = self.settings.clone();
        match name {
            _ if crate::analysis::SETTING_NAMES.contains(&name) || name.contains('.') => settings.set(name, value)?,
            "live-method" => {
                let method: Method = value.parse()?;
                if !method.is_online() {
                    return Err(Error::setting(name, format!("{} needs the whole capture, so it cannot run live", method.label())));
                }
                self.live_method = Some(method);
                if let Some(live) = self.live.as_mut() {
                    live.set_method(method);
                }
                return Ok(Effect::Display);
            }
            "view" => {
                self.view = parse_time_range(value)?;
                return Ok(Effect::Display);
            }
            "cursor" => {
                self.cursor = match value.trim() {
                    "" | "none" => None,
                    text => Some(
                        text.parse::<f64>()
                            .ok()
                            .filter(|t| t.is_finite())
                            .ok_or_else(|| Error::setting(name, format!("expected a time in s or `none`, found `{value}`")))?,
                    ),
                };
                return Ok(Effect::Display);
            }
            "board" => {
                let methods = value
                    .split(',')
                    .map(|key| key.trim().parse::<Method>())
                    .collect::<Result<Vec<Method>>>()
                    .map_err(|e| Error::setting(name, e.to_string()))?;
                if methods.is_empty() || methods.len() > 2 {
                    return Err(Error::setting(name, "the board view shows one or two methods"));
                }
                self.board_methods = methods;
                return Ok(Effect::Display);
            }
            _ => {
                if let Some(method) = name.strip_prefix("show-") {
                    let method: Method = method.parse()?;
                    let shown: bool =
                        value.trim().parse().map_err(|_| Error::setting(name, format!("expected true or false, found `{value}`")))?;
                    self.hidden_methods.retain(|m| *m != method);
                    if !shown {
                        self.hidden_methods.push(method);
                    }
                    return Ok(Effect::Display);
                }
                return Err(Error::setting(name, "no such setting"));
            }
        }
        // Only the Euler sequence changed and an analysis is at hand: its
        // attitudes stand, and only their angles and what follows from them
        // are computed again, when next asked for.
        let mut same = settings.clone();
        same.corrected.euler_sequence = self.settings.corrected.euler_sequence;
        if same == self.settings && self.cached.is_some() {
            if settings == self.settings {
                return Ok(Effect::Display);
            }
            self.settings = settings;
            self.reangle = true;
            return Ok(Effect::Angles);
        }
        self.settings = settings;
        self.invalidate();
        Ok(Effect::Analysis)
    }

    /// Every setting as `(name, value)` pairs that [`Workspace::set_setting`]
    /// takes back, in an order that restores them: both presets' axis maps
    /// (each under its preset), the scales, the Euler sequence, the method
    /// settings changed, the methods hidden, the live method, and last the
    /// preset in effect. A saved workspace and the page's address keep these.
    pub fn setting_pairs(&self) -> Vec<(String, String)> {
        let s = &self.settings;
        let mut pairs = Vec::new();
        let mut push = |name: &str, value: String| pairs.push((name.to_string(), value));
        for (preset, maps) in [(Preset::Report, &s.report.maps), (Preset::Corrected, &s.corrected.maps)] {
            push("preset", preset.name().to_string());
            push("accelerometer-map", maps.accelerometer.to_string());
            push("magnetometer-map", maps.magnetometer.to_string());
            push("gyroscope-map", maps.gyroscope.to_string());
        }
        let sensor = &s.corrected.sensor;
        push("accelerometer-scale", sensor.accelerometer_lsb_per_g.to_string());
        push("magnetometer-scale", sensor.magnetometer_lsb_per_gauss.to_string());
        push("gyroscope-scale", sensor.gyroscope_lsb_per_deg_s.to_string());
        push("euler", s.corrected.euler_sequence.name().to_string());
        for (method, name, value) in s.corrected.methods.changes() {
            push(&format!("{method}.{name}"), value.to_string());
        }
        for method in &self.hidden_methods {
            push(&format!("show-{}", method.key()), "false".to_string());
        }
        if let Some(method) = self.live_method {
            push("live-method", method.key().to_string());
        }
        push("preset", s.preset.name().to_string());
        // After the preset: a change of preset keeps the range, but the
        // range names a span of the capture analysed, so it comes last.
        if let Some((start, end)) = self.view {
            push("view", format!("{start}..{end}"));
        }
        if let Some(cursor) = self.cursor {
            push("cursor", cursor.to_string());
        }
        if !self.board_methods.is_empty() {
            push("board", self.board_methods.iter().map(|m| m.key()).collect::<Vec<_>>().join(","));
        }
        pairs
    }

    /// The online method live capture runs beside TRIAD.
    pub fn live_method(&self) -> Method {
        self.live_method.unwrap_or_else(crate::live::default_live_method)
    }

    /// The methods shown in the comparison chart.
    pub fn shown_methods(&self) -> Vec<Method> {
        Method::all().iter().copied().filter(|m| !self.hidden_methods.contains(m)).collect()
    }

    /// Adds a file: a truth file (its header names `qw,qx,qy,qz`) is
    /// attached to the capture it is named after (`X.truth.csv` to `X.csv`
    /// or `X.txt`), else to the analysed capture; anything else is parsed as
    /// a capture.
    pub fn add_file(&mut self, name: &str, bytes: &[u8], options: crate::capture::ParseOptions) -> Result<Added> {
        self.add_file_within(name, bytes, options, None)
    }

    /// [`Workspace::add_file`], a truth file refused as
    /// [`Workspace::attach_truth_within`] refuses it past `memory_limit`.
    fn add_file_within(
        &mut self,
        name: &str,
        bytes: &[u8],
        options: crate::capture::ParseOptions,
        memory_limit: Option<usize>,
    ) -> Result<Added> {
        if crate::saved::looks_like_workspace(bytes) {
            // Read whole before anything is replaced: a bad file changes nothing.
            // The memory budget is the page's, not the file's: it stays (the
            // page moves its workspace into a fresh worker this way, and
            // without it a capture too big to analyse ran the module out of memory).
            let loaded = crate::saved::load(name, bytes)?;
            let budget = self.memory_budget;
            // The board stays connected, and a recording in progress goes
            // on into the workspace opened (it was lost with the stream).
            let (live, live_role, recordings) = (self.live.take(), self.live_role, self.recordings);
            *self = loaded;
            self.memory_budget = budget;
            (self.live, self.live_role, self.recordings) = (live, live_role, recordings);
            return Ok(Added::Workspace);
        }
        if is_capture(bytes) {
            let capture = crate::capture::parse(name, bytes, options)?;
            return Ok(Added::Capture(self.try_add(capture)?));
        }
        let stem = |n: &str| n.rsplit_once('.').map_or(n.to_string(), |(s, _)| s.to_string());
        let truth_stem = name.strip_suffix(".csv").and_then(|n| n.strip_suffix(".truth")).map(str::to_string).unwrap_or_else(|| stem(name));
        let index = self
            .captures
            .iter()
            .rposition(|c| stem(&c.capture.name) == truth_stem)
            .or(self.selected)
            .ok_or_else(|| Error::Analysis(format!("{name} is a truth file: load its capture first, then the truth")))?;
        self.attach_truth_within(index, name, bytes, memory_limit)?;
        Ok(Added::Truth(index))
    }

    /// Adds a file that came in chunks: what [`Workspace::add_file`] of the
    /// whole file does.
    pub fn add_incoming(&mut self, file: IncomingFile) -> Result<Added> {
        match file.state {
            Incoming::Start(bytes) | Incoming::Whole(bytes) => self.add_file_within(&file.name, &bytes, file.options, file.memory_limit),
            Incoming::Capture(reader) => {
                let capture = reader.finish()?;
                Ok(Added::Capture(self.try_add(capture)?))
            }
        }
    }

    /// Attaches a truth file to capture `index`; it needs one row per capture row.
    pub fn attach_truth(&mut self, index: usize, name: &str, bytes: &[u8]) -> Result<()> {
        self.attach_truth_within(index, name, bytes, None)
    }

    /// [`Workspace::attach_truth`], refused before it is read when its
    /// bytes and what reading them holds (a truth for each capture row)
    /// would take more than `memory_limit` bytes.
    pub fn attach_truth_within(&mut self, index: usize, name: &str, bytes: &[u8], memory_limit: Option<usize>) -> Result<()> {
        self.check(index)?;
        let rows = self.captures[index].capture.len();
        let needed = rows.saturating_mul(crate::truth::TRUTH_BYTES_A_ROW).saturating_add(bytes.len());
        if let Some(limit) = memory_limit.filter(|&limit| needed > limit) {
            let what = format!("a truth for {rows} rows, read from {} MB, would take about {} MB", bytes.len() >> 20, needed >> 20);
            return Err(crate::capture::too_big(name, &what, limit, false));
        }
        let truth = crate::truth::parse_truth_rows(name, bytes, Some(rows))?;
        let capture = &self.captures[index].capture;
        if truth.attitudes.len() != capture.len() {
            return Err(Error::Analysis(format!(
                "{name}: {} truth rows for the {} rows of {}; a truth file needs one row per capture row",
                truth.attitudes.len(),
                capture.len(),
                capture.name
            )));
        }
        if truth.attitudes.iter().all(Option::is_none) {
            return Err(Error::Analysis(format!("{name}: no row has a finite truth quaternion")));
        }
        self.captures[index].truth = Some(truth);
        self.invalidate();
        Ok(())
    }

    /// Removes the truth attached to capture `index`.
    pub fn remove_truth(&mut self, index: usize) -> Result<()> {
        self.check(index)?;
        self.captures[index].truth = None;
        self.invalidate();
        Ok(())
    }

    /// Forgets the cached analysis and scores after a change.
    fn invalidate(&mut self) {
        self.revision = next_revision();
        self.reangle = false;
        self.cached = None;
        self.waiting = None;
        self.begun = None;
        self.preview = None;
        self.ahead = None;
        self.cached_scores = None;
        self.cached_allan = None;
    }

    fn selected_truth(&self) -> Option<&Truth> {
        self.selected.and_then(|i| self.captures.get(i)).and_then(|c| c.truth.as_ref())
    }

    /// Every method's score against the analysed capture's truth, if it has
    /// one (corrected preset), computed once per change.
    pub fn truth_scores(&mut self) -> Result<Option<&[(Method, Score)]>> {
        if self.selected_truth().is_none() || self.settings.preset != Preset::Corrected {
            return Ok(None);
        }
        if self.cached_scores.is_none() {
            self.analysis()?;
            let (Some(analysis), Some(truth)) = (self.cached.as_ref(), self.selected_truth()) else {
                return Ok(None);
            };
            self.cached_scores = Some(crate::truth::score_methods(&analysis.corrected, truth)?);
        }
        Ok(self.cached_scores.as_deref())
    }

    fn selected_capture(&self) -> Result<&Capture> {
        self.selected_loaded().map(|c| &c.capture)
    }

    fn selected_loaded(&self) -> Result<&LoadedCapture> {
        self.selected
            .and_then(|i| self.captures.get(i))
            .ok_or_else(|| Error::Analysis("no capture loaded: drop a capture file or load the sample".to_string()))
    }

    /// The analysis of the selected capture, computed once per change.
    pub fn analysis(&mut self) -> Result<&Analysis> {
        self.analysis_with_progress(&mut |_, _| {})
    }

    /// [`Workspace::analysis`], telling `progress` what it computes when it
    /// has to (see [`analysis::analyze_with_progress`]). An analysis waiting
    /// for a method handed off (see [`Workspace::start_analysis`]) is
    /// finished here, that method run here.
    pub fn analysis_with_progress(&mut self, progress: &mut dyn FnMut(&str, f64)) -> Result<&Analysis> {
        if self.begun.is_some() {
            // Begun already: go on with it (a method handed off then runs here).
            self.start_analysis(&mut |_, _| false, &mut |_| {}, progress)?;
        }
        if self.waiting.is_some() {
            // Nothing more comes from the other worker: the rest is done here.
            if self.finish_analysis(None, progress)? {
                self.complete_analysis(None, progress)?;
            }
        }
        self.reangle_cached(progress);
        if self.cached.is_none() {
            let capture = self.selected_capture()?;
            self.check_budget(capture)?;
            let calibration = self.calibration_capture();
            self.cached = Some(analysis::analyze_with_progress(capture, calibration, &self.settings, progress)?);
        }
        self.cached.as_ref().ok_or_else(|| Error::Analysis("the analysis is unavailable".to_string()))
    }

    /// Starts the analysis if a change needs it, as
    /// [`Workspace::analysis_with_progress`] does, but offering the
    /// corrected preset's offline method to `hand_off` (a page's second
    /// worker; see [`analysis::start`]), and sending that worker the
    /// estimates of its share of the reading through `share` once they
    /// have run. Answers whether the analysis now
    /// waits for that method: then [`Workspace::finish_analysis`] takes its
    /// answer; until then, anything that needs the analysis finishes it here.
    pub fn start_analysis(
        &mut self,
        hand_off: crate::presets::corrected::HandOff,
        share: crate::presets::corrected::ShareOut,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Result<bool> {
        if self.waiting.is_some() {
            return Ok(true);
        }
        self.reangle_cached(progress);
        if self.cached.is_some() {
            return Ok(false);
        }
        let begun = self.begun.take();
        self.preview = None;
        let capture = self.selected_capture()?;
        self.check_budget(capture)?;
        let calibration = self.calibration_capture();
        let waiting = match begun {
            // Its method was handed off when it began (if one was).
            Some(begun) => begun.go_on(capture, calibration, share, progress)?,
            None => analysis::start(capture, calibration, &self.settings, hand_off, share, progress)?,
        };
        if waiting.handed_off().is_some() {
            self.waiting = Some(Pending::Answer(waiting));
            return Ok(true);
        }
        self.cached = Some(waiting.finish(capture, None, progress)?);
        Ok(false)
    }

    /// Begins the analysis if a change needs it, for a page to show TRIAD's
    /// charts (its own and its twin's) before the other methods have run:
    /// calibration, the offline method offered to `hand_off` (see
    /// [`Workspace::start_analysis`]), and TRIAD alone, which takes a
    /// fraction of the time the others do. [`Workspace::start_analysis`]
    /// then goes on with the rest; the result is the same as without this
    /// step. Answers the charts that can be drawn now: none when an analysis
    /// is at hand or under way, or TRIAD is not chosen, or not charted.
    pub fn begin_analysis(
        &mut self,
        hand_off: crate::presets::corrected::HandOff,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Result<Vec<Chart>> {
        if self.cached.is_some() || self.waiting.is_some() {
            return Ok(Vec::new());
        }
        if self.begun.is_none() {
            let capture = self.selected_capture()?;
            self.check_budget(capture)?;
            let calibration = self.calibration_capture();
            let begun = analysis::begin(capture, calibration, &self.settings, hand_off, Some(Method::triad()), progress)?;
            self.preview = begun.preview();
            self.begun = Some(begun);
        }
        let charted = self.charts();
        let early = self.preview.iter().flat_map(|preview| preview.methods.iter().map(|m| Chart::Method(m.method)));
        Ok(early.filter(|chart| charted.contains(chart)).collect())
    }

    /// Finishes the analysis [`Workspace::start_analysis`] left waiting, with
    /// `answer` the handed-off method's estimate from the other worker (none
    /// when it failed: the method then runs here), but for the share of the
    /// reading that worker does once it has answered: answers whether its
    /// readings are awaited (then [`Workspace::complete_analysis`] takes
    /// them). Nothing waiting (a change since forgot it), nothing happens.
    pub fn finish_analysis(
        &mut self,
        answer: Option<crate::estimators::handoff::Message>,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Result<bool> {
        let waiting = match self.waiting.take() {
            Some(Pending::Answer(waiting)) => waiting,
            // Answered already (its readings awaited), or nothing waiting.
            other => {
                self.waiting = other;
                return Ok(self.waiting.is_some());
            }
        };
        let finishing = waiting.finish_here(self.selected_capture()?, answer, progress)?;
        if finishing.awaits_readings() {
            self.waiting = Some(Pending::Readings(finishing));
            return Ok(true);
        }
        self.cached = Some(finishing.complete(None, progress)?);
        Ok(false)
    }

    /// Completes the analysis [`Workspace::finish_analysis`] left awaiting
    /// the other worker's readings, with `readings` the bytes it sent (none
    /// when it failed: its share is read here). Nothing awaiting them,
    /// nothing happens.
    pub fn complete_analysis(
        &mut self,
        readings: Option<crate::estimators::handoff::Message>,
        progress: &mut dyn FnMut(&str, f64),
    ) -> Result<()> {
        match self.waiting.take() {
            Some(Pending::Readings(finishing)) => self.cached = Some(finishing.complete(readings, progress)?),
            other => self.waiting = other,
        }
        Ok(())
    }

    /// Reads a little more of the analysis in the other Euler sequence, for
    /// a page to call while it is idle: each call reads a run of samples of
    /// one method's angles (see
    /// [`crate::presets::corrected::CorrectedAnalysis::read_ahead`]),
    /// so that switching to it later costs only the drawing. Answers whether
    /// there is more to read; with no analysis at hand there is none.
    pub fn read_ahead(&mut self) -> bool {
        if self.reangle || self.waiting.is_some() {
            return false;
        }
        match self.cached.as_mut() {
            Some(analysis) => analysis.corrected.read_ahead(&mut self.ahead, crate::presets::corrected::READ_AHEAD_SAMPLES),
            None => false,
        }
    }

    /// The cached analysis read in the settings' Euler sequence, if only
    /// that changed since.
    fn reangle_cached(&mut self, progress: &mut dyn FnMut(&str, f64)) {
        if std::mem::take(&mut self.reangle) {
            self.ahead = None;
            if let Some(cached) = self.cached.take() {
                let sequence = self.settings.corrected.euler_sequence;
                let corrected = crate::presets::corrected::with_sequence(cached.corrected, sequence, progress);
                self.cached = Some(Analysis { settings: self.settings.clone(), corrected, ..cached });
            }
        }
    }

    /// Refuses an analysis of `capture` bigger than the memory budget before
    /// it starts, with the reason, rather than running out of memory
    /// half-way (which a page cannot recover from).
    fn check_budget(&self, capture: &Capture) -> Result<()> {
        // The calibration capture's series is read too: a long rest capture
        // as calibration would otherwise pass the budget.
        let rest = self.calibration_capture().filter(|rest| !std::ptr::eq(*rest, capture));
        let rest_bytes = rest.map_or(0, |rest| analysis::estimated_calibration_bytes(rest.len()));
        let own_bytes = analysis::estimated_bytes(capture.len(), &self.settings);
        let needed = own_bytes + rest_bytes;
        let Some(budget) = self.memory_budget.map(|budget| budget as u64).filter(|&budget| needed > budget) else { return Ok(()) };
        let mb = |bytes: u64| bytes.div_ceil(1 << 20);
        let of_rest = match rest {
            // Named when it is a good share of the total, not for a short one.
            Some(rest) if rest_bytes * 10 >= needed => {
                format!(" ({} MB of them for the calibration capture {}, of {} samples)", mb(rest_bytes), rest.name, rest.len())
            }
            _ => String::new(),
        };
        let per_sample = (own_bytes / capture.len().max(1) as u64).max(1);
        let parts = budget.saturating_sub(rest_bytes) / per_sample;
        let instead = if parts > 0 {
            format!("or in parts of at most {parts} samples")
        } else {
            "or with a shorter rest capture as its calibration".to_string()
        };
        Err(Error::Analysis(format!(
            "{} has {} samples: analysing it needs about {} MB{of_rest}, more than the {} MB this page can use. \
             The capture stays loaded (its sensors chart and its export still work); analyse it with the command line, \
             which has no such limit (`{}`, with the calibration capture and settings chosen here), {instead}",
            capture.name,
            capture.len(),
            mb(needed),
            mb(budget),
            self.results_command()?,
        )))
    }

    /// The report preset's analysis of the selected capture.
    fn report(&mut self) -> Result<&crate::presets::report::ReportAnalysis> {
        self.analysis()?.report.as_ref().ok_or_else(|| Error::Analysis("the report preset was not run".to_string()))
    }

    /// The Allan deviation of the rest capture in effect, computed once per
    /// change for its chart and its tables.
    fn allan(&mut self) -> Result<()> {
        if self.cached_allan.is_none() {
            if let Some(capture) = self.rest_capture() {
                self.cached_allan = Some(crate::allan::allan_deviation(capture, &self.settings.corrected.sensor)?);
            }
        }
        Ok(())
    }

    /// The rest capture in effect: the calibration capture, else the latest
    /// capture whose role is rest from the analysed capture's source (the
    /// analysed one itself, when it is at rest).
    pub fn rest_capture(&self) -> Option<&Capture> {
        let index = self.calibration().or_else(|| self.captures.iter().rposition(|c| c.role == Role::Rest && self.same_source(c)))?;
        self.captures.get(index).map(|c| &c.capture)
    }

    /// The rest capture in effect and the two most recent interference
    /// captures (the lab's phone and clapping) from the analysed capture's
    /// source, in load order, for the interference study.
    pub fn interference_captures(&self) -> Vec<&Capture> {
        let mut captures: Vec<&Capture> = self.rest_capture().into_iter().collect();
        let interference: Vec<&Capture> =
            self.captures.iter().filter(|c| c.role == Role::Interference && self.same_source(c)).map(|c| &c.capture).collect();
        captures.extend(&interference[interference.len().saturating_sub(2)..]);
        captures
    }

    /// The charts of the current preset, in page order.
    pub fn charts(&self) -> Vec<Chart> {
        let mut charts = vec![Chart::Sensors];
        match self.settings.preset {
            Preset::Corrected => charts.extend(Method::all().iter().copied().map(Chart::Method)),
            Preset::Report => {
                charts.extend([ReportMethod::Triad, ReportMethod::Trapezoid, ReportMethod::Quaternion].map(Chart::ReportMethod))
            }
        }
        charts.push(Chart::Comparison);
        // The report's quaternions are not rotations: no board view of them.
        if self.settings.preset == Preset::Corrected {
            charts.push(Chart::Board);
        }
        if self.settings.preset == Preset::Corrected && self.selected_truth().is_some() {
            charts.extend(self.shown_methods().into_iter().map(Chart::TruthErrors));
        }
        if !self.interference_captures().is_empty() {
            charts.push(Chart::Interference);
        }
        if self.rest_capture().is_some() {
            charts.push(Chart::Allan);
        }
        charts
    }

    /// Draws a chart of the selected capture on any plotters area; a time
    /// chart over the workspace's time range ([`Workspace::view`]). Returns
    /// where its panels lie and the times they span.
    pub fn draw<DB: DrawingBackend>(&mut self, chart: Chart, area: &DrawingArea<DB, Shift>, style: &ChartStyle) -> Result<Vec<PanelFrame>> {
        let model = self.settings.corrected.sensor;
        match chart {
            Chart::Interference => plot::draw_interference(area, &self.interference_captures(), &model, style),
            Chart::Allan => {
                self.allan()?;
                let (Some(capture), Some(points)) = (self.rest_capture(), self.cached_allan.as_deref()) else {
                    return Err(Error::Analysis("no rest capture: mark one capture's role as rest".to_string()));
                };
                plot::draw_allan(area, &capture.name, points, style).map(|()| Vec::new())
            }
            Chart::Board => {
                let (poses, camera) = self.board_poses()?;
                let mount = plot::board_mount(&self.settings.corrected.maps.accelerometer);
                plot::draw_board(area, &poses, &camera, &mount, style).map(|()| Vec::new())
            }
            _ => {
                let panels = self.panels(chart, self.view)?;
                plot::draw_stacked(area, &panels, style)
            }
        }
    }

    /// Draws `chart` as it would be drawn in the other Euler sequence, for a
    /// page to draw while idle what a switch would show: its stamp then
    /// (see [`Workspace::chart_stamp`]) and where its panels lie, as
    /// [`Workspace::draw`] answers them. Nothing is drawn (`None`) unless
    /// the analysis has the other sequence read already (see
    /// [`Workspace::read_ahead`]) and the chart shows angles (a method, the
    /// comparison, the board view). The workspace is left as it was.
    pub fn draw_ahead<DB: DrawingBackend>(
        &mut self,
        chart: Chart,
        area: &DrawingArea<DB, Shift>,
        style: &ChartStyle,
    ) -> Result<Option<(String, Vec<PanelFrame>)>> {
        let Some(stamp) = self.stamp_ahead(chart) else { return Ok(None) };
        let sequence = self.settings.corrected.euler_sequence;
        self.swap_sequence(sequence.other());
        let drawn = self.draw(chart, area, style);
        self.swap_sequence(sequence);
        Ok(Some((stamp, drawn?)))
    }

    /// The stamp [`Workspace::draw_ahead`] would draw `chart` with, if it
    /// would draw it: a page that holds that drawing already need not ask
    /// for it again.
    pub fn stamp_ahead(&self, chart: Chart) -> Option<String> {
        let read = self.cached.as_ref().is_some_and(|cached| cached.corrected.other_comparisons.is_some());
        let angles = matches!(chart, Chart::Method(_) | Chart::Comparison | Chart::Board);
        (read && angles && !self.reangle && self.waiting.is_none())
            .then(|| self.chart_stamp_in(chart, self.settings.corrected.euler_sequence.other()))
    }

    /// The cached analysis and the settings in `sequence`, as a switch
    /// leaves them once read: its readings swapped in (both sequences' are
    /// at hand: see [`Workspace::draw_ahead`]), nothing read.
    fn swap_sequence(&mut self, sequence: EulerSequence) {
        self.settings.corrected.euler_sequence = sequence;
        self.reangle = true;
        self.reangle_cached(&mut |_, _| {});
    }

    /// The panels of time chart `chart` over `range` (`None`: the whole
    /// capture), each line at full detail within the range.
    pub fn panels(&mut self, chart: Chart, range: Option<TimeRange>) -> Result<Vec<Panel>> {
        let model = self.settings.corrected.sensor;
        Ok(match chart {
            Chart::Sensors => {
                let loaded = self.selected_loaded()?;
                plot::sensor_panels(&loaded.capture, &model, range, Some(loaded.sensor_extremes())).to_vec()
            }
            Chart::Method(method) => {
                // Before the analysis, TRIAD's chart from what it began with.
                let early =
                    self.preview.as_ref().filter(|p| self.cached.is_none() && self.waiting.is_none() && p.try_method(method).is_some());
                match early {
                    Some(preview) => vec![plot::method_panel(preview, method, range)],
                    None => vec![plot::method_panel(&self.analysis()?.corrected, method, range)],
                }
            }
            Chart::ReportMethod(method) => vec![plot::report_method_panel(self.report()?, method, range)],
            Chart::Comparison => {
                let shown = self.shown_methods();
                match self.settings.preset {
                    Preset::Corrected => plot::comparison_panels(&self.analysis()?.corrected, &shown, range),
                    Preset::Report => plot::report_comparison_panels(self.report()?, range),
                }
            }
            Chart::TruthErrors(method) => {
                if self.truth_scores()?.is_none() {
                    return Err(Error::Analysis("the analysed capture has no truth attached".to_string()));
                }
                let (Some(analysis), Some(scores)) = (self.cached.as_ref(), self.cached_scores.as_deref()) else {
                    return Err(Error::Analysis("the analysis is unavailable".to_string()));
                };
                let (_, score) =
                    scores.iter().find(|(m, _)| *m == method).ok_or_else(|| Error::Analysis(format!("no score for {}", method.label())))?;
                vec![plot::truth_error_panel(&analysis.corrected, method, score, range)]
            }
            Chart::Board | Chart::Interference | Chart::Allan => {
                return Err(Error::Analysis(format!("the {} chart is not a chart over the analysed capture's time", chart.title())))
            }
        })
    }

    /// The board view's poses at the cursor (the capture's start when it
    /// has none), and the camera of the analysis' reference frame.
    fn board_poses(&mut self) -> Result<(Vec<plot::BoardPose>, plot::BoardCamera)> {
        let methods = self.board_methods();
        let cursor = self.cursor;
        let corrected = &self.analysis()?.corrected;
        let t = &corrected.time_s;
        let time_s = cursor.or_else(|| t.first().copied()).unwrap_or(0.0);
        let near = plot::indices_in(t.len(), |i| t[i], Some((time_s, time_s)));
        let index = near.min_by(|&a, &b| (t[a] - time_s).abs().total_cmp(&(t[b] - time_s).abs()));
        let camera = plot::BoardCamera::new(corrected.reference.accelerometer.into_inner(), corrected.reference.magnetometer.into_inner());
        let Some(index) = index else { return Ok((Vec::new(), camera)) };
        let poses = methods
            .iter()
            .filter_map(|&method| {
                let result = corrected.try_method(method)?;
                let attitude = result.attitudes.get(index)?;
                let angles = result.angles(index, corrected.settings.euler_sequence)?.degrees();
                let names = method.info().angle_names;
                let detail = format!(
                    "t = {:.2} s: {} {:.1}°, {} {:.1}°, {} {:.1}°",
                    t[index], names[0], angles[0], names[1], angles[1], names[2], angles[2]
                );
                Some(plot::BoardPose { label: method.label().to_string(), attitude, detail })
            })
            .collect();
        Ok((poses, camera))
    }

    /// What time chart `chart` plots at `time_s`: each series' value at the
    /// sample nearest that time, read from the full data (not from what the
    /// screen shows), with its unit.
    pub fn readout(&mut self, chart: Chart, time_s: f64) -> Result<Vec<Reading>> {
        if !time_s.is_finite() {
            return Err(Error::setting("time", "the readout's time must be a number"));
        }
        let panels = self.panels(chart, Some((time_s, time_s)))?;
        Ok(plot::readings(&panels, time_s))
    }

    /// Every table: timing of all captures, the report's tables, the
    /// corrected calibration, alignment check and metrics, the interference study.
    pub fn tables(&mut self) -> Result<Vec<Table>> {
        let model = self.settings.corrected.sensor;
        let corrected_settings = self.settings.corrected.clone();
        let all: Vec<(&Capture, &TimingDiagnostics)> = self.captures.iter().map(|c| (&c.capture, c.timing())).collect();
        let mut result = vec![tables::timing_table(&all)];
        // No study without its captures (none from the analysed capture's source).
        let study = self.interference_captures();
        let interference = (!study.is_empty()).then(|| tables::interference_tables(&study, &model, &corrected_settings));
        let analysis = self.analysis()?;
        if let Some(report) = &analysis.report {
            result.extend(tables::report_error_tables(report));
            result.push(tables::report_offsets_table(report));
        }
        result.push(tables::calibration_table(&analysis.corrected));
        if let Some(check) = &analysis.corrected.alignment {
            result.push(tables::alignment_table(check, &analysis.corrected));
        }
        let metrics = tables::metrics_table(&analysis.corrected);
        let name = self.selected_truth().map(|t| t.name.clone()).unwrap_or_default();
        if let Some(scores) = self.truth_scores()? {
            result.push(tables::score_table(&name, scores));
        }
        result.push(metrics);
        if self.allan().is_ok() {
            if let (Some(capture), Some(points)) = (self.rest_capture(), self.cached_allan.as_deref()) {
                result.extend(tables::allan_tables(&capture.name, points));
            }
        }
        result.extend(interference.into_iter().flatten());
        Ok(result)
    }

    /// The text summary of the selected capture, as the CLI prints it.
    pub fn summary(&mut self) -> Result<String> {
        self.analysis()?;
        let capture = self.selected_capture()?;
        let calibration = self.calibration_capture();
        let analysis = self.cached.as_ref().ok_or_else(|| Error::Analysis("the analysis is unavailable".to_string()))?;
        Ok(analysis.summary(capture, calibration))
    }

    /// The selected capture's per-sample results of the current preset, as
    /// CSV, and a file name for them.
    pub fn results_csv(&mut self) -> Result<(String, String)> {
        Ok((self.results_name()?, self.analysis()?.results_csv()))
    }

    /// A file name for the selected capture's results of the current preset.
    pub fn results_name(&self) -> Result<String> {
        let name = &self.selected_capture()?.name;
        let stem = name.rsplit_once('.').map_or(name.as_str(), |(stem, _)| stem);
        Ok(format!("{stem}_{}_results.csv", self.settings.preset))
    }

    /// The command that writes this workspace's results file (named as
    /// [`Workspace::results_name`] names it) from the capture files
    /// themselves, for a file too big for a page: the capture analysed, its
    /// calibration capture, the preset, and `--set NAME=VALUE` for each
    /// setting changed from its default (the preset's axis maps, the scales,
    /// the Euler sequence, the methods' settings).
    pub fn results_command(&self) -> Result<String> {
        let capture = self.selected_capture()?;
        let s = &self.settings;
        let mut words = vec!["attitude-lab".to_string(), "analyze".to_string(), shell_word(&capture.name)];
        if let Some(calibration) = self.calibration().filter(|&i| Some(i) != self.selected).and_then(|i| self.captures.get(i)) {
            words.extend(["--calibration".to_string(), shell_word(&calibration.capture.name)]);
        }
        if s.preset != Preset::default() {
            words.extend(["--preset".to_string(), s.preset.name().to_string()]);
        }
        let defaults = Settings { preset: s.preset, ..Settings::default() };
        let sets = analysis::SETTING_NAMES.iter().filter(|&&name| name != "preset").filter_map(|&name| {
            let value = s.value(name)?;
            (defaults.value(name).as_ref() != Some(&value)).then(|| format!("{name}={value}"))
        });
        let method_sets = s.corrected.methods.changes().map(|(method, name, value)| format!("{method}.{name}={value}"));
        for set in sets.chain(method_sets) {
            words.extend(["--set".to_string(), shell_word(&set)]);
        }
        words.extend(["--out".to_string(), shell_word(&self.results_name()?)]);
        Ok(words.join(" "))
    }

    /// How many parts [`Workspace::results_csv_part`] gives (for a page's
    /// progress while it gathers them).
    pub fn results_parts(&mut self) -> Result<usize> {
        Ok(self.analysis()?.results_rows().div_ceil(RESULTS_PART_ROWS).max(1))
    }

    /// Part `part` of [`Workspace::results_csv`]'s text, as bytes: the
    /// header with the first part, then [`RESULTS_PART_ROWS`] rows a part;
    /// `None` past the last. A page gathers the parts into one file without
    /// ever holding the text as one string: a browser's strings stop at
    /// about 512 M characters, which a million rows of every method pass.
    pub fn results_csv_part(&mut self, part: usize) -> Result<Option<Vec<u8>>> {
        let analysis = self.analysis()?;
        let start = part.saturating_mul(RESULTS_PART_ROWS);
        if part > 0 && start >= analysis.results_rows() {
            return Ok(None);
        }
        let mut bytes = Vec::new();
        analysis
            .write_results_csv(start..start.saturating_add(RESULTS_PART_ROWS), &mut bytes)
            .map_err(|error| Error::Analysis(format!("the results could not be written: {error}")))?;
        Ok(Some(bytes))
    }

    /// Starts a new live stream (after connecting), with the current sensor
    /// model and corrected axis maps.
    pub fn live_start(&mut self) {
        let settings = LiveSettings {
            sensor: self.settings.corrected.sensor,
            maps: self.settings.corrected.maps,
            method: self.live_method(),
            methods: self.settings.corrected.methods.clone(),
            ..LiveSettings::default()
        };
        self.live = Some(LiveStream::new(settings));
        self.live_role = None;
    }

    /// The live stream, if one was started.
    pub fn live(&self) -> Option<&LiveStream> {
        self.live.as_ref()
    }

    /// Measures the live reference and gyroscope bias again from the next
    /// second of samples (hold the board still).
    pub fn live_rezero(&mut self) -> Result<()> {
        self.live_mut()?.rezero();
        Ok(())
    }

    fn live_mut(&mut self) -> Result<&mut LiveStream> {
        self.live.as_mut().ok_or_else(|| Error::Analysis("no board connected".to_string()))
    }

    /// Feeds bytes from the board received at `now_ms`; returns the index of
    /// a recording that reached its target and was added to the captures.
    pub fn live_feed(&mut self, chunk: &[u8], now_ms: f64) -> Result<Option<usize>> {
        match self.live_mut()?.feed(chunk, now_ms) {
            Some(lines) => self.add_recording(&lines).map(Some),
            None => Ok(None),
        }
    }

    /// Starts recording `target` samples (`None`: until stopped) as a capture of `role`.
    pub fn live_record(&mut self, target: Option<usize>, role: Role) -> Result<()> {
        self.live_mut()?.start_recording(target);
        self.live_role = Some(role);
        Ok(())
    }

    /// Stops recording; adds what was recorded (if anything) and returns its index.
    pub fn live_stop_recording(&mut self) -> Result<Option<usize>> {
        match self.live_mut()?.stop_recording() {
            Some(lines) if !lines.is_empty() => self.add_recording(&lines).map(Some),
            _ => Ok(None),
        }
    }

    /// The board went away or was disconnected: keeps what was recorded.
    pub fn live_disconnect(&mut self) -> Result<Option<usize>> {
        if self.live.is_none() {
            return Ok(None);
        }
        self.live_stop_recording()
    }

    fn add_recording(&mut self, lines: &[String]) -> Result<usize> {
        let role = self.live_role.unwrap_or(Role::Motion);
        // Never a name a capture here has (one read back from a file: a
        // saved workspace, or the page's workspace made again after a trap).
        let name = loop {
            self.recordings += 1;
            let name = format!("live_{}_{}.csv", role.key(), self.recordings);
            if !self.captures.iter().any(|loaded| loaded.capture.name == name) {
                break name;
            }
        };
        let capture = self.live_mut()?.to_capture(&name, lines)?;
        let index = self.add(capture);
        self.set_role(index, role)?;
        Ok(index)
    }
}

/// `word` as a POSIX shell reads it back: as it is when it has only
/// characters no shell treats specially, else in single quotes.
pub(crate) fn shell_word(word: &str) -> String {
    let plain = !word.is_empty() && word.chars().all(|c| c.is_ascii_alphanumeric() || "._-/+,=:@%".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::shell_word;

    #[test]
    fn a_word_a_shell_would_split_or_expand_is_quoted() {
        assert_eq!(shell_word("sim_motion.csv"), "sim_motion.csv");
        assert_eq!(shell_word("accelerometer-map=x,-y,-z"), "accelerometer-map=x,-y,-z");
        assert_eq!(shell_word("my run (2).csv"), "'my run (2).csv'");
        assert_eq!(shell_word("it's.csv"), "'it'\\''s.csv'");
        assert_eq!(shell_word("$HOME*.csv"), "'$HOME*.csv'");
        assert_eq!(shell_word(""), "''");
    }
}
