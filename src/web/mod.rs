//! The browser's door into the core (wasm32 only). Every export is thin:
//! check the arguments, call the core, turn errors into `JsError`.
//!
//! The page holds no analysis state: it hands bytes and settings to one
//! [`Session`] and asks it for summaries, tables and charts.

use wasm_bindgen::prelude::*;

use crate::analysis::{self, Settings};
use crate::capture::{parse, Capture, ParseOptions};
use crate::simulate::{simulate_lab, SimulatorSettings};

fn js_error(error: crate::Error) -> JsError {
    JsError::new(&error.to_string())
}

/// The captures loaded in the page and the settings to analyse them with.
#[wasm_bindgen]
pub struct Session {
    captures: Vec<Capture>,
    settings: Settings,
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
        Session { captures: Vec::new(), settings: Settings::default() }
    }

    /// Adds the simulator's four lab captures (rest, phone, clap, motion) for
    /// `seed`; returns the index of the first.
    ///
    /// ```js
    /// const first = session.loadSample(1);
    /// ```
    #[wasm_bindgen(js_name = loadSample)]
    pub fn load_sample(&mut self, seed: u32) -> usize {
        let first = self.captures.len();
        self.captures.extend(simulate_lab(u64::from(seed), &SimulatorSettings::default()).into_iter().map(|s| s.capture));
        first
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
        self.captures.push(capture);
        Ok(self.captures.len() - 1)
    }

    /// Number of captures loaded.
    ///
    /// ```js
    /// session.captureCount
    /// ```
    #[wasm_bindgen(getter, js_name = captureCount)]
    pub fn capture_count(&self) -> usize {
        self.captures.len()
    }

    /// The name of capture `index`.
    ///
    /// ```js
    /// session.captureName(0) // "sim_rest.csv"
    /// ```
    #[wasm_bindgen(js_name = captureName)]
    pub fn capture_name(&self, index: usize) -> Result<String, JsError> {
        Ok(self.capture(index)?.name.clone())
    }

    /// The text summary of capture `index` analysed by both presets, with
    /// capture `calibration` as the rest capture when given.
    ///
    /// ```js
    /// pre.textContent = session.summary(3, 0);
    /// ```
    pub fn summary(&self, index: usize, calibration: Option<usize>) -> Result<String, JsError> {
        let capture = self.capture(index)?;
        let calibration = calibration.map(|i| self.capture(i)).transpose()?;
        let analysis = analysis::analyze(capture, calibration, &self.settings).map_err(js_error)?;
        Ok(analysis.summary(capture, calibration))
    }
}

impl Session {
    fn capture(&self, index: usize) -> Result<&Capture, JsError> {
        self.captures
            .get(index)
            .ok_or_else(|| JsError::new(&format!("no capture {index}: {} are loaded", self.captures.len())))
    }
}
