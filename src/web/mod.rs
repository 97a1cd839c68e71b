//! The browser's door into the core (wasm32 only). Every export is thin:
//! check the arguments, call the core, turn errors into `JsError`.
//!
//! The page holds no analysis state: it hands bytes and settings to one
//! [`Session`] and asks it to draw chart N onto canvas M or for tables as
//! plain data.

mod convert;
mod offscreen;

use plotters::prelude::IntoDrawingArea;
use wasm_bindgen::prelude::*;
use web_sys::OffscreenCanvas;

use crate::capture::{parse, to_lab_format, ParseOptions};
use crate::estimators::{handoff, Method};
use crate::plot::ChartStyle;
use crate::simulate::{simulate, Scenario, SimulatorSettings};
use crate::workspace::{Added, CalibrationChoice, Chart, Effect, IncomingFile, Role, Workspace};
use convert::{array, object};

fn js_error(error: crate::Error) -> JsError {
    JsError::new(&error.to_string())
}

type Area = plotters::prelude::DrawingArea<offscreen::OffscreenBackend, plotters::coord::Shift>;

/// Draws on `canvas` at `scale` device pixels per CSS pixel.
fn draw_on<T>(canvas: &OffscreenCanvas, scale: f64, draw: impl FnOnce(&Area, &ChartStyle) -> crate::Result<T>) -> Result<T, JsError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(JsError::new(&format!("scale must be a positive number, found {scale}")));
    }
    let backend = offscreen::OffscreenBackend::new(canvas).ok_or_else(|| JsError::new("the canvas has no 2D context"))?;
    let area = backend.into_drawing_area();
    let drawn = draw(&area, &ChartStyle { scale, ..ChartStyle::default() }).map_err(js_error)?;
    area.present().map_err(|e| JsError::new(&e.to_string()))?;
    Ok(drawn)
}

/// Where a chart's panels lie: `[{left, right, top, bottom, start, end}]`.
fn frames_array(frames: &[crate::plot::PanelFrame]) -> js_sys::Array {
    array(frames.iter().map(|f| {
        object(&[
            ("left", f.left.into()),
            ("right", f.right.into()),
            ("top", f.top.into()),
            ("bottom", f.bottom.into()),
            ("start", f.start_s.into()),
            ("end", f.end_s.into()),
        ])
    }))
}

/// Whether `hand_off` (the page's, if it gave one) took `job`, handed to it as a JS byte array.
fn offered(hand_off: Option<&js_sys::Function>, job: &[u8]) -> bool {
    let Some(hand_off) = hand_off else { return false };
    hand_off.call1(&JsValue::NULL, &js_sys::Uint8Array::from(job)).is_ok_and(|taken| taken.is_truthy())
}

/// The share's `estimates` as one JS byte array (see
/// [`crate::presets::shared::write_estimates`]), written into it a block at
/// a time rather than built whole in this module's memory first; none when
/// there are none.
fn estimates_array(estimates: &[(Method, &crate::estimators::Estimate)]) -> Option<js_sys::Uint8Array> {
    if estimates.is_empty() {
        return None;
    }
    let length = crate::presets::shared::estimates_length(estimates);
    let array = js_sys::Uint8Array::new_with_length(u32::try_from(length).ok()?);
    let mut at = 0u32;
    crate::presets::shared::write_estimates(estimates, &mut |block| {
        // Each block is at most about 64 KiB, and the whole fits in u32.
        let end = at + block.len() as u32;
        array.subarray(at, end).copy_from(block);
        at = end;
    });
    Some(array)
}

/// The share's `estimates` handed to `share` (the page's, if it gave one)
/// as one JS byte array.
fn shared(share: Option<&js_sys::Function>, estimates: &[(Method, &crate::estimators::Estimate)]) {
    if let (Some(share), Some(estimates)) = (share, estimates_array(estimates)) {
        // The page failing to send them costs only their running again there.
        let _ = share.call1(&JsValue::NULL, &estimates);
    }
}

/// What a file added became, for the page: `{kind: "capture" | "truth" | "workspace", index}`.
fn added(added: Added) -> JsValue {
    let (kind, index) = match added {
        Added::Capture(index) => ("capture", index),
        Added::Truth(index) => ("truth", index),
        Added::Workspace => ("workspace", 0),
    };
    object(&[("kind", kind.into()), ("index", index.into())])
}

/// `progress(stage, fraction)` as the core's progress callback.
fn reporter(progress: &js_sys::Function) -> impl FnMut(&str, f64) + '_ {
    |stage: &str, fraction: f64| {
        // The page's progress display failing must not stop the analysis.
        let _ = progress.call2(&JsValue::NULL, &JsValue::from_str(stage), &JsValue::from_f64(fraction));
    }
}

/// A JS byte array read from the start, copied into wasm memory only as
/// far as each read asks.
struct JsBytes {
    bytes: js_sys::Uint8Array,
    at: u32,
}

impl std::io::Read for JsBytes {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        let count = (self.bytes.length() - self.at).min(u32::try_from(buffer.len()).unwrap_or(u32::MAX));
        self.bytes.subarray(self.at, self.at + count).copy_to(&mut buffer[..count as usize]);
        self.at += count;
        Ok(count as usize)
    }
}

/// `work` given the bytes of `message` (if any) to read a block at a time,
/// as the reader asks (64 KB for the per-sample parts), rather than copied
/// whole into this module's memory first.
fn with_message<T>(message: Option<js_sys::Uint8Array>, work: impl FnOnce(Option<handoff::Message>) -> T) -> T {
    let mut source = message.map(|bytes| (bytes.length() as usize, JsBytes { bytes, at: 0 }));
    work(source.as_mut().map(|(length, source)| handoff::Message { source, length: *length }))
}

/// The most memory an analysis may take in the page, in bytes: a wasm32
/// module's memory ends at 4 GiB, and the captures, the files being read
/// and the allocator's slack need the rest.
const PAGE_MEMORY_BUDGET: usize = 3 << 30;

/// The most memory the page's captures and their truths may hold together, in bytes (about
/// 35 million samples of integer counts): a file that would take more is
/// refused as it is read, before the memory runs out (which would lose
/// every capture the page holds). With it, an analysis within
/// [`PAGE_MEMORY_BUDGET`] still fits.
const PAGE_CAPTURES_BUDGET: usize = 1 << 30;

/// The most a live sample takes while it is recorded and made a capture,
/// in bytes: its line kept as text (some 40 bytes, in a string of its own:
/// 24 more and the allocator's rounding), the file's text made of the lines
/// at Stop, and the capture read from that. A recording stops once its
/// samples would take the page's room for captures at this rate (some 6.7
/// million samples, 62 hours at 30 Hz, with no capture loaded).
const RECORDED_SAMPLE_BYTES: usize = 160;

/// The captures loaded in the page, their roles, the settings and the analysis.
#[wasm_bindgen]
pub struct Session {
    workspace: Workspace,
    /// A file begun with `beginFile` and not ended yet.
    incoming: Option<IncomingFile>,
}

/// The most bytes one file made here may take: a wasm32 string or vector
/// ends at 2 GiB (`isize::MAX`), less room to spare.
const LARGEST_FILE_BYTES: u64 = (1 << 31) - (64 << 20);

/// Refuses to make `what` into one file of about `bytes` when no string
/// here could hold it (which would end the module, and every capture with it).
fn fits_one_file(bytes: u64, what: &str) -> Result<(), JsError> {
    if bytes > LARGEST_FILE_BYTES {
        return Err(JsError::new(&format!(
            "{what} would take about {} MB as one file, more than the {} MB a page can make: nothing was written, and nothing is lost",
            bytes >> 20,
            LARGEST_FILE_BYTES >> 20
        )));
    }
    Ok(())
}

impl Session {
    /// The memory the page's captures (and their truths) may still take, in
    /// bytes (see [`PAGE_CAPTURES_BUDGET`]).
    fn captures_room(&self) -> usize {
        let held: usize = self.workspace.captures().iter().map(crate::workspace::LoadedCapture::held_bytes).sum();
        PAGE_CAPTURES_BUDGET.saturating_sub(held)
    }
}

impl Default for Session {
    fn default() -> Self {
        Session::new()
    }
}

#[wasm_bindgen]
impl Session {
    /// An empty session with default settings.
    ///
    /// ```js
    /// const session = new Session();
    /// ```
    #[wasm_bindgen(constructor)]
    pub fn new() -> Session {
        let mut workspace = Workspace::new();
        workspace.set_memory_budget(Some(PAGE_MEMORY_BUDGET));
        Session { workspace, incoming: None }
    }

    /// Adds the simulator's four lab captures (rest, phone, clap, motion) for
    /// `seed` as the sample (its rest capture calibrates only its own, see
    /// [`crate::workspace::Workspace::load_sample`]); returns the index of
    /// the first.
    ///
    /// ```js
    /// const first = session.loadSample(1);
    /// ```
    #[wasm_bindgen(js_name = loadSample)]
    pub fn load_sample(&mut self, seed: u32) -> usize {
        self.workspace.load_sample(u64::from(seed))
    }

    /// Reads a simulated capture of `rows` rows as a dropped file is read
    /// and shown (its timing, the raw sensors chart's lines, the analysis
    /// with TRIAD's chart first, the tables and every time chart's lines),
    /// in a workspace of its own, and forgets it. The offline method's job
    /// is offered to `handOff` as an analysis offers it (to the page's
    /// second worker), and run here as well: its answer is not awaited. A
    /// browser compiles a wasm function fully only after it has run a
    /// while, and a long pass called once runs on its first, slower code
    /// throughout; a page that calls this while it waits for a file reads,
    /// analyses and shows the first big one at full speed.
    ///
    /// The estimates of its share of the reading go to `share`, as an
    /// analysis sends them (see [`Session::analyse`]).
    ///
    /// ```js
    /// session.warmUp(20000, (job) => { handed = runElsewhere(job); return true; }, (estimates) => handed.share(estimates));
    /// ```
    #[wasm_bindgen(js_name = warmUp)]
    pub fn warm_up(&self, rows: usize, hand_off: Option<js_sys::Function>, share: Option<js_sys::Function>) -> Result<(), JsError> {
        let settings = SimulatorSettings { samples: rows, ..SimulatorSettings::default() };
        let text = simulate(Scenario::Motion, 1, &settings).lab_format();
        let mut scratch = Workspace::new();
        scratch.add_file("warm-up.csv", text.as_bytes(), ParseOptions::default()).map_err(js_error)?;
        for loaded in scratch.captures() {
            let _ = loaded.timing();
        }
        scratch.panels(Chart::Sensors, None).map(drop).map_err(js_error)?;
        let mut offer = |_: Method, job: Vec<u8>| offered(hand_off.as_ref(), &job);
        scratch.begin_analysis(&mut offer, &mut |_, _| {}).map(drop).map_err(js_error)?;
        scratch.panels(Chart::Method(Method::triad()), None).map(drop).map_err(js_error)?;
        scratch.start_analysis(&mut offer, &mut |estimates| shared(share.as_ref(), estimates), &mut |_, _| {}).map_err(js_error)?;
        // The rest, the method handed off run here too.
        scratch.analysis().map(drop).map_err(js_error)?;
        scratch.tables().map(drop).map_err(js_error)?;
        for chart in scratch.charts().into_iter().filter(|chart| chart.is_time()) {
            scratch.panels(chart, None).map(drop).map_err(js_error)?;
        }
        Ok(())
    }

    /// Parses a capture file and adds it; returns its index. A file that does
    /// not parse is refused with an error naming its line and field, and the
    /// captures already loaded stay as they were.
    ///
    /// ```js
    /// const index = session.addCapture(file.name, new Uint8Array(await file.arrayBuffer()));
    /// ```
    #[wasm_bindgen(js_name = addCapture)]
    pub fn add_capture(&mut self, name: &str, bytes: &[u8]) -> Result<usize, JsError> {
        let capture = parse(name, bytes, ParseOptions::default()).map_err(js_error)?;
        self.workspace.try_add(capture).map_err(js_error)
    }

    /// Adds a file as the core decides: a truth file (header with
    /// `qw,qx,qy,qz`) is attached to the capture it is named after, or to
    /// the analysed one; anything else is parsed as a capture. Returns
    /// `{kind: "capture" | "truth" | "workspace", index}` (a saved workspace
    /// replaces everything; a bad one changes nothing).
    ///
    /// ```js
    /// const { kind, index } = session.addFile(file.name, bytes);
    /// ```
    #[wasm_bindgen(js_name = addFile)]
    pub fn add_file(&mut self, name: &str, bytes: &[u8]) -> Result<JsValue, JsError> {
        self.workspace.add_file(name, bytes, ParseOptions::default()).map(added).map_err(js_error)
    }

    /// Whether a file that starts with `start` (its first few KB) is a
    /// saved workspace, which replaces every capture when added: the page
    /// asks first when that would lose a live recording.
    ///
    /// ```js
    /// const replaces = session.opensWorkspace(new Uint8Array(await file.slice(0, 4096).arrayBuffer()));
    /// ```
    #[wasm_bindgen(js_name = opensWorkspace)]
    pub fn opens_workspace(&self, start: &[u8]) -> bool {
        crate::saved::looks_like_workspace(start)
    }

    /// Begins adding the file `name` of `size` bytes as its bytes come
    /// (`feedFile`, then `endFile`, which answers as `addFile` does): a
    /// capture's lines are read while the next chunk is on its way from
    /// disk. A file begun before and not ended is dropped.
    ///
    /// ```js
    /// session.beginFile(file.name, file.size);
    /// const reader = file.stream().getReader();
    /// for (let read = await reader.read(); !read.done; read = await reader.read()) session.feedFile(read.value);
    /// const { kind, index } = session.endFile();
    /// ```
    #[wasm_bindgen(js_name = beginFile)]
    pub fn begin_file(&mut self, name: &str, size: f64) {
        // A size that is no byte count only loses the room made at once.
        let size = if size.is_finite() && size >= 0.0 { size as u64 } else { 0 };
        let room = self.captures_room();
        self.incoming = Some(IncomingFile::new(name, ParseOptions::default(), size).with_memory_limit(room));
    }

    /// Reads the next chunk of the file begun. A capture's first error
    /// comes with the chunk that holds it; then `dropFile`.
    #[wasm_bindgen(js_name = feedFile)]
    pub fn feed_file(&mut self, chunk: &[u8]) -> Result<(), JsError> {
        let incoming = self.incoming.as_mut().ok_or_else(|| JsError::new("no file begun: call beginFile first"))?;
        incoming.feed(chunk).map_err(js_error)
    }

    /// Adds the file begun, every chunk of it read: `{kind, index}` as
    /// `addFile` answers.
    #[wasm_bindgen(js_name = endFile)]
    pub fn end_file(&mut self) -> Result<JsValue, JsError> {
        let incoming = self.incoming.take().ok_or_else(|| JsError::new("no file begun: call beginFile first"))?;
        self.workspace.add_incoming(incoming).map(added).map_err(js_error)
    }

    /// Drops the file begun, if any (its reading failed): nothing of it is added.
    #[wasm_bindgen(js_name = dropFile)]
    pub fn drop_file(&mut self) {
        self.incoming = None;
    }

    /// Attaches a truth file to capture `index` (one row per capture row).
    ///
    /// ```js
    /// session.attachTruth(3, 'motion.truth.csv', bytes);
    /// ```
    #[wasm_bindgen(js_name = attachTruth)]
    pub fn attach_truth(&mut self, index: usize, name: &str, bytes: &[u8]) -> Result<(), JsError> {
        let room = self.captures_room();
        self.workspace.attach_truth_within(index, name, bytes, Some(room)).map_err(js_error)
    }

    /// Removes the truth attached to capture `index`.
    ///
    /// ```js
    /// session.removeTruth(3);
    /// ```
    #[wasm_bindgen(js_name = removeTruth)]
    pub fn remove_truth(&mut self, index: usize) -> Result<(), JsError> {
        self.workspace.remove_truth(index).map_err(js_error)
    }

    /// The method table as `[{key, label, description, color, online,
    /// settings: [{name, doc, min, max, default, value}]}]`, in the order the
    /// page shows them (the best estimate first); `value` is the setting in
    /// effect.
    ///
    /// ```js
    /// for (const m of session.methods()) addCheckbox(`show-${m.key}`, m.label);
    /// ```
    pub fn methods(&self) -> js_sys::Array {
        let changes = &self.workspace.settings().corrected.methods;
        array(Method::all().iter().map(|method| {
            let info = method.info();
            let (r, g, b) = info.color;
            let settings = array(method.settings().into_iter().map(|s| {
                let value = changes.get(info.key, s.name).unwrap_or(s.default);
                object(&[
                    ("name", s.name.into()),
                    ("doc", s.doc.into()),
                    ("min", s.min.into()),
                    ("max", s.max.into()),
                    ("default", s.default.into()),
                    ("value", value.into()),
                ])
            }));
            object(&[
                ("key", info.key.into()),
                ("label", info.label.into()),
                ("description", info.description.into()),
                ("color", format!("#{r:02x}{g:02x}{b:02x}").into()),
                ("online", method.is_online().into()),
                ("settings", settings.into()),
            ])
        }))
    }

    /// Removes capture `index`.
    ///
    /// ```js
    /// session.removeCapture(2);
    /// ```
    #[wasm_bindgen(js_name = removeCapture)]
    pub fn remove_capture(&mut self, index: usize) -> Result<(), JsError> {
        self.workspace.remove(index).map_err(js_error)
    }

    /// Number of captures loaded.
    ///
    /// ```js
    /// session.captureCount
    /// ```
    #[wasm_bindgen(getter, js_name = captureCount)]
    pub fn capture_count(&self) -> usize {
        self.workspace.captures().len()
    }

    /// The name of capture `index`.
    ///
    /// ```js
    /// session.captureName(0) // "sim_rest.csv"
    /// ```
    #[wasm_bindgen(js_name = captureName)]
    pub fn capture_name(&self, index: usize) -> Result<String, JsError> {
        self.workspace.captures().get(index).map(|c| c.capture.name.clone()).ok_or_else(|| JsError::new(&format!("no capture {index}")))
    }

    /// Every capture as `{index, name, rows, durationS, rateHz, timeColumn,
    /// role, sample, analysed, calibration, gaps, truth, warnings}`
    /// (`sample`: one of the simulated sample's; `calibration`: the one
    /// calibrating the analysed capture; `truth`: the attached truth file's
    /// name, or null; `warnings`: what the parser handled, by line, at most
    /// five and a count of the rest).
    ///
    /// ```js
    /// for (const c of session.captures()) console.log(c.name, c.role);
    /// ```
    pub fn captures(&self) -> js_sys::Array {
        let calibration = self.workspace.calibration();
        array(self.workspace.captures().iter().enumerate().map(|(index, loaded)| {
            let capture = &loaded.capture;
            let timing = loaded.timing();
            object(&[
                ("index", index.into()),
                ("name", capture.name.as_str().into()),
                ("rows", capture.len().into()),
                ("durationS", timing.duration_s.into()),
                ("rateHz", timing.mean_rate_hz.into()),
                ("timeColumn", capture.time_column.name().into()),
                ("gaps", timing.gap_count.into()),
                ("role", loaded.role.key().into()),
                ("sample", loaded.is_sample().into()),
                ("analysed", (self.workspace.selected() == Some(index)).into()),
                ("calibration", (calibration == Some(index)).into()),
                ("truth", loaded.truth.as_ref().map_or(JsValue::NULL, |t| t.name.as_str().into())),
                ("warnings", array(capture.warning_lines(5).into_iter().map(JsValue::from)).into()),
            ])
        }))
    }

    /// Sets the role of capture `index`: `rest`, `interference` or `motion`.
    ///
    /// ```js
    /// session.setRole(1, 'interference');
    /// ```
    #[wasm_bindgen(js_name = setRole)]
    pub fn set_role(&mut self, index: usize, role: &str) -> Result<(), JsError> {
        let role: Role = role.parse().map_err(js_error)?;
        self.workspace.set_role(index, role).map_err(js_error)
    }

    /// Chooses the analysed capture.
    ///
    /// ```js
    /// session.select(3);
    /// ```
    pub fn select(&mut self, index: usize) -> Result<(), JsError> {
        self.workspace.select(index).map_err(js_error)
    }

    /// Chooses the calibration capture: `auto` (the first rest capture),
    /// `itself` (the analysed capture, as the report does) or an index.
    ///
    /// ```js
    /// session.setCalibration('0');
    /// ```
    #[wasm_bindgen(js_name = setCalibration)]
    pub fn set_calibration(&mut self, choice: &str) -> Result<(), JsError> {
        let choice = match choice {
            "auto" => CalibrationChoice::Auto,
            "itself" => CalibrationChoice::Itself,
            index => CalibrationChoice::Capture(
                index.parse().map_err(|_| JsError::new(&format!("calibration: expected auto, itself or an index, found `{index}`")))?,
            ),
        };
        self.workspace.set_calibration(choice).map_err(js_error)
    }

    /// The calibration choice: `auto`, `itself` or an index as text.
    ///
    /// ```js
    /// select.value = session.calibrationChoice;
    /// ```
    #[wasm_bindgen(getter, js_name = calibrationChoice)]
    pub fn calibration_choice(&self) -> String {
        match self.workspace.calibration_choice() {
            CalibrationChoice::Auto => "auto".to_string(),
            CalibrationChoice::Itself => "itself".to_string(),
            CalibrationChoice::Capture(index) => index.to_string(),
        }
    }

    /// The settings as `{preset, accelerometerMap, magnetometerMap,
    /// gyroscopeMap, accelerometerScale, magnetometerScale, gyroscopeScale,
    /// euler, shown, liveMethod, board, cursor}` (maps of the current
    /// preset; `board`: the board view's method keys; `cursor`: s or `null`).
    ///
    /// ```js
    /// const { preset, euler } = session.settings();
    /// ```
    pub fn settings(&self) -> JsValue {
        let settings = self.workspace.settings();
        let maps = settings.maps();
        let sensor = settings.corrected.sensor;
        object(&[
            ("preset", settings.preset.name().into()),
            ("accelerometerMap", maps.accelerometer.to_string().into()),
            ("magnetometerMap", maps.magnetometer.to_string().into()),
            ("gyroscopeMap", maps.gyroscope.to_string().into()),
            ("accelerometerScale", sensor.accelerometer_lsb_per_g.into()),
            ("magnetometerScale", sensor.magnetometer_lsb_per_gauss.into()),
            ("gyroscopeScale", sensor.gyroscope_lsb_per_deg_s.into()),
            ("euler", settings.corrected.euler_sequence.name().into()),
            ("shown", array(self.workspace.shown_methods().iter().map(|m| m.key().into())).into()),
            ("liveMethod", self.workspace.live_method().key().into()),
            ("board", array(self.workspace.board_methods().iter().map(|m| m.key().into())).into()),
            ("cursor", self.workspace.cursor().map_or(JsValue::NULL, JsValue::from)),
        ])
    }

    /// Sets one setting from a control's text (see the core's
    /// `Workspace::set_setting` for the names); a refused value changes
    /// nothing. Answers `'display'` when only what the charts show changed
    /// (redraw the charts whose stamps changed), `'angles'` when only the
    /// angles did (another Euler sequence with an analysis at hand: show the
    /// tables again and redraw the charts whose stamps changed), else
    /// `'analysis'`.
    ///
    /// ```js
    /// if (session.setSetting('euler', '1-2-3') === 'analysis') rerunEverything();
    /// ```
    #[wasm_bindgen(js_name = setSetting)]
    pub fn set_setting(&mut self, name: &str, value: &str) -> Result<String, JsError> {
        let effect = self.workspace.set_setting(name, value).map_err(js_error)?;
        Ok(match effect {
            Effect::Display => "display",
            Effect::Angles => "angles",
            Effect::Analysis => "analysis",
        }
        .to_string())
    }

    /// The charts of the current preset as `[{key, title, tall, section,
    /// time}]` (`tall`: several stacked panels; `section`: see `sections()`;
    /// `time`: its x axis is the analysed capture's time, shared with the
    /// other time charts; `cursor`: it shows the instant at the cursor, and
    /// replays the capture).
    ///
    /// ```js
    /// for (const { key, title } of session.charts()) addCanvas(key, title);
    /// ```
    pub fn charts(&self) -> js_sys::Array {
        array(self.workspace.charts().into_iter().map(|chart| {
            object(&[
                ("key", chart.key().into()),
                ("title", chart.title().into()),
                ("tall", chart.tall().into()),
                ("section", chart.section().into()),
                ("time", chart.is_time().into()),
                ("cursor", (chart == Chart::Board).into()),
            ])
        }))
    }

    /// The analysed capture's time span `[start, end]` in s, or `null`.
    ///
    /// ```js
    /// const [start, end] = session.timeSpan();
    /// ```
    #[wasm_bindgen(js_name = timeSpan)]
    pub fn time_span(&self) -> JsValue {
        self.workspace.time_span().map_or(JsValue::NULL, |(start, end)| array([start.into(), end.into()]).into())
    }

    /// The time charts' span `[start, end]` in s, or `null` for the whole
    /// capture (set it with `setSetting('view', 'start..end')`).
    pub fn view(&self) -> JsValue {
        self.workspace.view().map_or(JsValue::NULL, |(start, end)| array([start.into(), end.into()]).into())
    }

    /// Each series of time chart `key` at `time` s, from the full data:
    /// `[{quantity, series, time, value, unit}]` (the sample nearest `time`).
    ///
    /// ```js
    /// for (const r of session.readout('sensors', 12.5)) show(`${r.quantity} ${r.series}: ${r.value} ${r.unit}`);
    /// ```
    pub fn readout(&mut self, key: &str, time: f64) -> Result<js_sys::Array, JsError> {
        let chart: Chart = key.parse().map_err(js_error)?;
        let readings = self.workspace.readout(chart, time).map_err(js_error)?;
        Ok(array(readings.iter().map(|r| {
            object(&[
                ("quantity", r.quantity.as_str().into()),
                ("series", r.series.as_str().into()),
                ("time", r.time_s.into()),
                ("value", r.value.into()),
                ("unit", r.unit.as_str().into()),
            ])
        })))
    }

    /// What chart `key` shows, as a stamp that changes whenever it would
    /// draw differently at the same size (see the core's
    /// `Workspace::chart_stamp`).
    ///
    /// ```js
    /// if (canvas.dataset.stamp !== session.chartStamp(key)) redraw(key);
    /// ```
    #[wasm_bindgen(js_name = chartStamp)]
    pub fn chart_stamp(&self, key: &str) -> Result<String, JsError> {
        let chart: Chart = key.parse().map_err(js_error)?;
        Ok(self.workspace.chart_stamp(chart))
    }

    /// Every chart's stamp (see `chartStamp`) as `{key: stamp}`, in one call,
    /// its keys in page order (those of `charts()`).
    #[wasm_bindgen(js_name = chartStamps)]
    pub fn chart_stamps(&self) -> JsValue {
        let stamps: Vec<(String, JsValue)> =
            self.workspace.charts().into_iter().map(|chart| (chart.key(), self.workspace.chart_stamp(chart).into())).collect();
        let pairs: Vec<(&str, JsValue)> = stamps.iter().map(|(key, stamp)| (key.as_str(), stamp.clone())).collect();
        object(&pairs)
    }

    /// The sections of the results, in page order, as `[{key, title}]`;
    /// every chart and table names its own.
    ///
    /// ```js
    /// for (const { key, title } of session.sections()) addSection(key, title);
    /// ```
    pub fn sections(&self) -> js_sys::Array {
        array(crate::tables::SECTIONS.iter().map(|&(key, title)| object(&[("key", key.into()), ("title", title.into())])))
    }

    /// Draws chart `key` on an offscreen `canvas` (the worker's), at its
    /// pixel size; `scale` is the page's `devicePixelRatio`, so text and
    /// lines keep their CSS size. Returns where its panels lie, in device
    /// pixels, and the times their x axes span:
    /// `[{left, right, top, bottom, start, end}]`.
    ///
    /// ```js
    /// const canvas = new OffscreenCanvas(width, height);
    /// const frames = session.drawChart('comparison', canvas, devicePixelRatio);
    /// ```
    #[wasm_bindgen(js_name = drawChart)]
    pub fn draw_chart(&mut self, key: &str, canvas: &OffscreenCanvas, scale: f64) -> Result<js_sys::Array, JsError> {
        let chart: Chart = key.parse().map_err(js_error)?;
        let workspace = &mut self.workspace;
        let frames = draw_on(canvas, scale, |area, style| workspace.draw(chart, area, style))?;
        Ok(frames_array(&frames))
    }

    /// Draws chart `key` on `canvas` as [`Session::draw_chart`] would once
    /// the Euler sequence is switched, for the page to draw while idle what
    /// a switch would show (see [`crate::workspace::Workspace::draw_ahead`]):
    /// `{stamp, frames}`, its stamp in that sequence and where its panels
    /// lie, or `null` when there is nothing to draw ahead (the canvas is
    /// then left as it was).
    ///
    /// ```js
    /// const ahead = session.drawAhead('comparison', canvas, devicePixelRatio);
    /// ```
    #[wasm_bindgen(js_name = drawAhead)]
    pub fn draw_ahead(&mut self, key: &str, canvas: &OffscreenCanvas, scale: f64) -> Result<JsValue, JsError> {
        let chart: Chart = key.parse().map_err(js_error)?;
        let workspace = &mut self.workspace;
        let drawn = draw_on(canvas, scale, |area, style| workspace.draw_ahead(chart, area, style))?;
        Ok(drawn.map_or(JsValue::NULL, |(stamp, frames)| object(&[("stamp", stamp.into()), ("frames", frames_array(&frames).into())])))
    }

    /// The stamp [`Session::draw_ahead`] would draw chart `key` with, or
    /// nothing when it would draw nothing: a drawing ahead with that stamp
    /// (at the same size) is still what a switch would show.
    #[wasm_bindgen(js_name = stampAhead)]
    pub fn stamp_ahead(&self, key: &str) -> Result<Option<String>, JsError> {
        let chart: Chart = key.parse().map_err(js_error)?;
        Ok(self.workspace.stamp_ahead(chart))
    }

    /// The wasm module's linear memory, in bytes: what the captures and
    /// their analysis hold at most so far (it grows and never shrinks; freed
    /// memory is reused).
    ///
    /// ```js
    /// const bytes = session.memoryBytes();
    /// ```
    #[wasm_bindgen(js_name = memoryBytes)]
    pub fn memory_bytes(&self) -> f64 {
        (core::arch::wasm32::memory_size(0) * 65536) as f64
    }

    /// Runs the analysis of the selected capture, if a change needs it,
    /// calling `progress(stage, fraction)` before each step (fraction from 0
    /// to 1), so that the page can say what is being computed. With
    /// `handOff(job)`, the offline method (the smoother) is offered to it as
    /// bytes for [`HelperJob::answer`] in another worker before the other methods run;
    /// it answers whether it took the job. The estimates of the share of
    /// the reading that worker does once it has answered (the methods its
    /// job names) go to `share(estimates)` as bytes, once they have run, for
    /// [`HelperJob::readings`] there. Answers whether the analysis now
    /// waits for that job's answer, for [`Session::finish_analysis`].
    ///
    /// ```js
    /// const waiting = session.analyse(report, (job) => { handed = runElsewhere(job); return true; }, (estimates) => handed.share(estimates));
    /// ```
    pub fn analyse(
        &mut self,
        progress: &js_sys::Function,
        hand_off: Option<js_sys::Function>,
        share: Option<js_sys::Function>,
    ) -> Result<bool, JsError> {
        let mut report = reporter(progress);
        let Some(hand_off) = hand_off else {
            return self.workspace.analysis_with_progress(&mut report).map(|_| false).map_err(js_error);
        };
        let mut offer = |_: Method, job: Vec<u8>| offered(Some(&hand_off), &job);
        self.workspace.start_analysis(&mut offer, &mut |estimates| shared(share.as_ref(), estimates), &mut report).map_err(js_error)
    }

    /// Begins the analysis, for TRIAD's charts before the rest (see
    /// [`crate::workspace::Workspace::begin_analysis`]): calibration, the
    /// offline method offered to `hand_off` as [`Session::analyse`] offers
    /// it, and TRIAD alone. Answers the keys of the charts that can be
    /// drawn now; [`Session::analyse`] then goes on with the rest.
    ///
    /// ```js
    /// for (const key of session.analyseFirst(report, handOff)) draw(key);
    /// ```
    #[wasm_bindgen(js_name = analyseFirst)]
    pub fn analyse_first(&mut self, progress: &js_sys::Function, hand_off: Option<js_sys::Function>) -> Result<js_sys::Array, JsError> {
        let mut report = reporter(progress);
        let charts = self.workspace.begin_analysis(&mut |_, job| offered(hand_off.as_ref(), &job), &mut report).map_err(js_error)?;
        Ok(array(charts.iter().map(|chart| JsValue::from(chart.key()))))
    }

    /// Finishes the analysis [`Session::analyse`] left waiting, with
    /// `answer` what [`HelperJob::answer`] answered in the other worker, or
    /// nothing when that worker failed (the method then runs here), but for
    /// the share of the angles that worker reads next: answers whether its
    /// readings are awaited, for [`Session::complete_analysis`].
    ///
    /// ```js
    /// if (session.finishAnalysis(answer, report)) session.completeAnalysis(await readings, report);
    /// ```
    #[wasm_bindgen(js_name = finishAnalysis)]
    pub fn finish_analysis(&mut self, answer: Option<js_sys::Uint8Array>, progress: &js_sys::Function) -> Result<bool, JsError> {
        let mut report = reporter(progress);
        with_message(answer, |message| self.workspace.finish_analysis(message, &mut report)).map_err(js_error)
    }

    /// Completes the analysis [`Session::finish_analysis`] left awaiting the
    /// other worker's `readings` ([`HelperJob::readings`]), or nothing when
    /// that worker failed (its share is then read here).
    #[wasm_bindgen(js_name = completeAnalysis)]
    pub fn complete_analysis(&mut self, readings: Option<js_sys::Uint8Array>, progress: &js_sys::Function) -> Result<(), JsError> {
        let mut report = reporter(progress);
        with_message(readings, |message| self.workspace.complete_analysis(message, &mut report)).map_err(js_error)
    }

    /// Reads a little more of the analysis in the other Euler sequence
    /// (one method's angles, up to about 0.2 s for a million rows), for the
    /// page to call while idle; answers whether there is more to read.
    ///
    /// ```js
    /// while (idle() && session.readAhead()) {}
    /// ```
    #[wasm_bindgen(js_name = readAhead)]
    pub fn read_ahead(&mut self) -> bool {
        self.workspace.read_ahead()
    }

    /// Every table as `[{id, title, columns, rows, note, section}]`, cells as text.
    ///
    /// ```js
    /// for (const table of session.tables()) render(table);
    /// ```
    pub fn tables(&mut self) -> Result<js_sys::Array, JsError> {
        let tables = self.workspace.tables().map_err(js_error)?;
        Ok(array(tables.iter().map(convert::table)))
    }

    /// The whole workspace (captures, roles, truth files, calibration, the
    /// capture analysed, every setting) as one text file, UTF-8 bytes;
    /// `addFile` loads it back. Bytes, not a string: they go to a Blob or
    /// another worker as they are (a string of a million rows' workspace
    /// took the page's thread a quarter of a second to encode), and hold
    /// more than a browser's longest string (about 512 MiB).
    ///
    /// ```js
    /// const file = new Blob([session.saveWorkspace()], { type: 'text/plain' });
    /// ```
    #[wasm_bindgen(js_name = saveWorkspace)]
    pub fn save_workspace(&self) -> Result<Vec<u8>, JsError> {
        let bytes = crate::saved::saved_bytes(&self.workspace);
        fits_one_file(bytes, "the workspace")?;
        Ok(crate::saved::save(&self.workspace).into_bytes())
    }

    /// Every setting as `[[name, value]]`, in the order `setSetting` takes
    /// them back (for the page's address).
    ///
    /// ```js
    /// location.hash = new URLSearchParams(session.settingPairs()).toString();
    /// ```
    #[wasm_bindgen(js_name = settingPairs)]
    pub fn setting_pairs(&self) -> js_sys::Array {
        array(self.workspace.setting_pairs().into_iter().map(|(name, value)| array([JsValue::from(name), JsValue::from(value)]).into()))
    }

    /// The lab report as one self-contained HTML file: captures, settings,
    /// the methods with their formulas, and every section's charts and
    /// tables. `keys[i]`'s chart is embedded from `sources[i]`, a PNG data
    /// URL of the page's own canvas.
    ///
    /// ```js
    /// const html = session.reportHtml(['sensors'], [canvasAsDataUrl]);
    /// ```
    #[wasm_bindgen(js_name = reportHtml)]
    pub fn report_html(&mut self, keys: Vec<String>, sources: Vec<String>) -> Result<String, JsError> {
        let images: Vec<(String, String)> = keys.into_iter().zip(sources).collect();
        crate::report::lab_report_html(&mut self.workspace, &images).map_err(js_error)
    }

    /// A file name for the analysed capture's per-sample results of the
    /// current preset (see `resultsCsvPart`).
    ///
    /// ```js
    /// const name = session.resultsName();
    /// ```
    #[wasm_bindgen(js_name = resultsName)]
    pub fn results_name(&self) -> Result<String, JsError> {
        self.workspace.results_name().map_err(js_error)
    }

    /// The command line that writes the file `resultsName` names from the
    /// capture files, with this page's calibration capture, preset and
    /// changed settings (for a file too big for the browser to keep).
    ///
    /// ```js
    /// const command = session.resultsCommand();
    /// ```
    #[wasm_bindgen(js_name = resultsCommand)]
    pub fn results_command(&self) -> Result<String, JsError> {
        self.workspace.results_command().map_err(js_error)
    }

    /// How many parts `resultsCsvPart` gives.
    ///
    /// ```js
    /// const total = session.resultsParts();
    /// ```
    #[wasm_bindgen(js_name = resultsParts)]
    pub fn results_parts(&mut self) -> Result<usize, JsError> {
        self.workspace.results_parts().map_err(js_error)
    }

    /// Part `part` (from 0) of the analysed capture's per-sample results for
    /// the current preset, CSV bytes with units in the header; `null` past
    /// the last. The parts in order are the file: a million rows are more
    /// text than one browser string holds.
    ///
    /// ```js
    /// const parts = [];
    /// for (let part; (part = session.resultsCsvPart(parts.length)); ) parts.push(part);
    /// const file = new Blob(parts, { type: 'text/csv' });
    /// ```
    #[wasm_bindgen(js_name = resultsCsvPart)]
    pub fn results_csv_part(&mut self, part: usize) -> Result<Option<js_sys::Uint8Array>, JsError> {
        Ok(self.workspace.results_csv_part(part).map_err(js_error)?.map(|bytes| js_sys::Uint8Array::from(&bytes[..])))
    }

    /// Capture `index` in the lab's file format, UTF-8 bytes (see
    /// `saveWorkspace` for why not a string).
    ///
    /// ```js
    /// const file = new Blob([session.captureCsv(0)], { type: 'text/csv' });
    /// ```
    #[wasm_bindgen(js_name = captureCsv)]
    pub fn capture_csv(&self, index: usize) -> Result<Vec<u8>, JsError> {
        self.workspace.captures().get(index).ok_or_else(|| JsError::new(&format!("no capture {index}"))).and_then(|c| {
            fits_one_file(crate::capture::lab_format_bytes(&c.capture), &c.capture.name)?;
            Ok(to_lab_format(&c.capture).into_bytes())
        })
    }

    /// Starts a live stream (call after the port opened); resets counters and plots.
    ///
    /// ```js
    /// session.liveStart();
    /// ```
    #[wasm_bindgen(js_name = liveStart)]
    pub fn live_start(&mut self) {
        self.workspace.live_start();
    }

    /// Feeds bytes read from the port at `nowMs` (`performance.now()`);
    /// returns the index of a recording that finished and was added, or
    /// `undefined`. Bad lines are counted, never thrown.
    ///
    /// ```js
    /// const added = session.liveFeed(value, performance.now());
    /// ```
    #[wasm_bindgen(js_name = liveFeed)]
    pub fn live_feed(&mut self, bytes: &[u8], now_ms: f64) -> Result<Option<usize>, JsError> {
        self.workspace.live_feed(bytes, now_ms).map_err(js_error)
    }

    /// The live counters at `nowMs` (the clock given to `liveFeed`):
    /// `{bytes, lines, samples, comments, invalid, overlong, linesPerSecond,
    /// sampleRateHz, timeColumn, header, recorded, recordTarget, settled,
    /// lastInvalid, segments, stalledS}`, or `null` before a stream.
    /// `timeColumn` is how the last column is read, `interval` or
    /// `timestamp`, once the first samples have told (else `null`). `segments` counts
    /// board resets plus one; `stalledS` is how long no bytes came, once that
    /// is 3 s or more, else `null`.
    ///
    /// ```js
    /// const { linesPerSecond, invalid } = session.liveStatus(performance.now());
    /// ```
    #[wasm_bindgen(js_name = liveStatus)]
    pub fn live_status(&self, now_ms: f64) -> JsValue {
        let Some(live) = self.workspace.live() else { return JsValue::NULL };
        let status = live.status();
        let stalled = live.stalled_for_s(now_ms).map_or(JsValue::NULL, JsValue::from);
        let optional = |value: Option<usize>| value.map_or(JsValue::NULL, |v| JsValue::from(v as f64));
        object(&[
            ("bytes", (status.counts.bytes as f64).into()),
            ("lines", (status.counts.lines as f64).into()),
            ("samples", (status.counts.samples as f64).into()),
            ("comments", (status.counts.comments as f64).into()),
            ("invalid", (status.counts.invalid as f64).into()),
            ("overlong", (status.counts.overlong as f64).into()),
            ("linesPerSecond", status.lines_per_second.into()),
            ("sampleRateHz", status.sample_rate_hz.into()),
            ("timeColumn", status.time_column.map_or(JsValue::NULL, |kind| JsValue::from_str(kind.name()))),
            ("header", status.header.map_or(JsValue::NULL, |h| JsValue::from_str(&h))),
            ("recorded", optional(status.recorded)),
            ("recordTarget", optional(status.record_target)),
            ("settled", status.settled.into()),
            ("lastInvalid", status.last_invalid.map_or(JsValue::NULL, |h| JsValue::from_str(&h))),
            ("segments", (status.segments as f64).into()),
            ("stalledS", stalled),
        ])
    }

    /// Restarts the live attitude from the next second of samples (hold the board still).
    ///
    /// ```js
    /// session.liveRezero();
    /// ```
    #[wasm_bindgen(js_name = liveRezero)]
    pub fn live_rezero(&mut self) -> Result<(), JsError> {
        self.workspace.live_rezero().map_err(js_error)
    }

    /// Starts recording `count` samples (0: until `liveStopRecording`, or
    /// until the page's room for captures is full, which `liveStatus`'s
    /// `recordTarget` then says) as a capture of `role`. More samples than
    /// that room holds are refused.
    ///
    /// ```js
    /// session.liveRecord(1000, 'motion');
    /// ```
    #[wasm_bindgen(js_name = liveRecord)]
    pub fn live_record(&mut self, count: usize, role: &str) -> Result<(), JsError> {
        let role: Role = role.parse().map_err(js_error)?;
        let most = self.captures_room() / RECORDED_SAMPLE_BYTES;
        if count > most || most == 0 {
            return Err(JsError::new(&format!(
                "the page has room for {most} more recorded samples (its captures may hold {} MB together): record fewer, or remove a capture first",
                PAGE_CAPTURES_BUDGET >> 20
            )));
        }
        let target = if count == 0 { most } else { count };
        self.workspace.live_record(Some(target), role).map_err(js_error)
    }

    /// Stops recording; returns the index of the capture added, if any samples came.
    ///
    /// ```js
    /// const index = session.liveStopRecording();
    /// ```
    #[wasm_bindgen(js_name = liveStopRecording)]
    pub fn live_stop_recording(&mut self) -> Result<Option<usize>, JsError> {
        self.workspace.live_stop_recording().map_err(js_error)
    }

    /// The board went away: keeps what was recorded; returns its index.
    ///
    /// ```js
    /// const kept = session.liveDisconnect();
    /// ```
    #[wasm_bindgen(js_name = liveDisconnect)]
    pub fn live_disconnect(&mut self) -> Result<Option<usize>, JsError> {
        self.workspace.live_disconnect().map_err(js_error)
    }

    /// Draws a live chart, `live-sensors`, `live-attitude` or `live-board`, on `canvas`.
    ///
    /// ```js
    /// session.liveDraw('live-attitude', new OffscreenCanvas(width, height), devicePixelRatio);
    /// ```
    #[wasm_bindgen(js_name = liveDraw)]
    pub fn live_draw(&self, key: &str, canvas: &OffscreenCanvas, scale: f64) -> Result<(), JsError> {
        let live = self.workspace.live().ok_or_else(|| JsError::new("no board connected"))?;
        let draw: fn(&Area, &crate::live::LiveStream, &ChartStyle) -> crate::Result<()> = match key {
            "live-sensors" => crate::plot::draw_live_sensors,
            "live-attitude" => crate::plot::draw_live_attitude,
            "live-board" => crate::plot::draw_live_board,
            other => return Err(JsError::new(&format!("no live chart `{other}`"))),
        };
        draw_on(canvas, scale, |area, style| draw(area, live, style))
    }

    /// The analysed capture's text summary (both presets), as the CLI prints it.
    ///
    /// ```js
    /// pre.textContent = session.summary();
    /// ```
    pub fn summary(&mut self) -> Result<String, JsError> {
        self.workspace.summary().map_err(js_error)
    }
}

/// A method job that [`Session::analyse`] handed off, in another worker:
/// its estimate first, for [`Session::finish_analysis`], then the readings
/// of the share of the angles it names, for [`Session::complete_analysis`],
/// from the share's estimates that [`Session::analyse`] sent.
///
/// ```js
/// const job = new HelperJob(bytes);
/// reply({ answer: job.answer() });
/// reply({ readings: job.readings(job.readsShare ? await estimates : undefined) });
/// job.free();
/// ```
#[wasm_bindgen]
pub struct HelperJob {
    job: handoff::Job,
    estimate: Option<crate::estimators::Estimate>,
}

#[wasm_bindgen]
impl HelperJob {
    /// Reads the job, checking each part.
    #[wasm_bindgen(constructor)]
    pub fn new(bytes: &[u8]) -> Result<HelperJob, JsError> {
        Ok(HelperJob { job: handoff::Job::read(bytes).map_err(js_error)?, estimate: None })
    }

    /// Runs its method and answers the estimate as bytes.
    pub fn answer(&mut self) -> Vec<u8> {
        let estimate = self.job.run();
        let bytes = handoff::estimate_bytes(&estimate);
        self.estimate = Some(estimate);
        bytes
    }

    /// Whether its job names a share of the reading (then the analysis
    /// sends the share's estimates, for [`HelperJob::readings`]).
    #[wasm_bindgen(getter, js_name = readsShare)]
    pub fn reads_share(&self) -> bool {
        self.job.share.is_some()
    }

    /// The readings of its share, against the estimate [`HelperJob::answer`]
    /// gave (run now if it has not been), as bytes: of the share's
    /// `estimates` as [`Session::analyse`] sent them, or of the share's
    /// methods run here when there are none or they cannot be read.
    pub fn readings(&mut self, estimates: Option<js_sys::Uint8Array>) -> Vec<u8> {
        let estimate = self.estimate.get_or_insert_with(|| self.job.run());
        with_message(estimates, |given| crate::presets::shared::read_share(&self.job, estimate, given))
    }
}

/// The most [`reserve_memory`] writes in one call, in bytes.
const LARGEST_RESERVATION: usize = 1 << 30;

/// Bytes in a page of the memory the browser maps for this module.
const SYSTEM_PAGE_BYTES: usize = 4096;

/// Has this worker's memory hold `bytes` (up to 1 GiB) that the allocator
/// can hand out, each page of them written once, so that what is allocated
/// there next is written at full speed. A wasm memory only grows, and a
/// page of it first written costs a fault (the system maps and clears it):
/// under Node the first analysis of a million rows after the page's
/// warm-up took 3.97–4.33 s, and 3.73–3.85 s with 300 MB written first
/// (which took 0.15–0.19 s). The page calls this when files are dropped,
/// in time its workers would otherwise wait (see `www/worker.js`). A hint:
/// when the memory cannot grow that far, nothing happens.
///
/// ```js
/// reserveMemory(2 * file.size);
/// ```
#[wasm_bindgen(js_name = reserveMemory)]
pub fn reserve_memory(bytes: f64) {
    let bytes = bytes.clamp(0.0, LARGEST_RESERVATION as f64) as usize;
    let mut block: Vec<u8> = Vec::new();
    if block.try_reserve_exact(bytes).is_err() {
        return;
    }
    for page in block.spare_capacity_mut().chunks_mut(SYSTEM_PAGE_BYTES) {
        page[0].write(0);
    }
    // The writes are the point: kept, though nothing reads them.
    std::hint::black_box(&mut block);
}
