//! A seeded simulator of the lab's four captures, with ground truth.
//!
//! The board (SparkFun 9DOF Sensor Stick) is modelled from the datasheets and
//! from what the lab's real captures show: offsets, noise, scale
//! errors, integer counts, a magnetometer slower than the loop (so rows repeat
//! its previous triple), and loop intervals jittering around 33 ms. Each chip
//! writes its own raw axes as mounted: the default corrected axis maps turn
//! them into the body frame.
//!
//! Truth is the attitude body → NED (x north, y east, z down) at each sample.
//! The board rests level with its y axis (the magnetometer's x) to the north,
//! as in the lab.

mod board;
mod motion;

pub use board::{BoardErrors, MagneticField};
pub use motion::Scenario;

use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

use crate::attitude::{EulerAngles, EulerSequence};
use crate::capture::{to_lab_format, Capture, RawSample, Samples, TimeColumn};
use crate::sensor::{AxisMaps, SensorModel};

/// Settings of the simulator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulatorSettings {
    /// Samples per capture. Default 1000, as in the lab.
    pub samples: usize,
    /// Mean loop interval in ms. Default 33 (about 30 Hz).
    pub interval_ms: f64,
    /// Standard deviation of the loop interval in ms (rounded to whole ms). Default 1.2.
    pub interval_jitter_ms: f64,
    /// The first row's interval in ms. Default 5, as in the lab's files.
    pub first_interval_ms: f64,
    /// The magnetometer's output rate in Hz; rows in between repeat its last
    /// reading. Default 17 (about 43 % repeated rows at 30 Hz, as measured);
    /// `f64::INFINITY` gives a fresh reading every row.
    pub magnetometer_rate_hz: f64,
    /// The Earth's field at the bench. Default [`MagneticField::default`].
    pub field: MagneticField,
    /// The board's sensor errors. Default [`BoardErrors::default`].
    pub errors: BoardErrors,
    /// Whether counts are rounded to integers as the chips do. Default true.
    pub quantise: bool,
    /// Scale factors. Default [`SensorModel::default`].
    pub sensor: SensorModel,
    /// How the chips are mounted: the inverse of these maps turns body axes
    /// into each chip's raw axes. Default [`AxisMaps::default`].
    pub mounting: AxisMaps,
}

impl Default for SimulatorSettings {
    fn default() -> Self {
        SimulatorSettings {
            samples: 1000,
            interval_ms: 33.0,
            interval_jitter_ms: 1.2,
            first_interval_ms: 5.0,
            magnetometer_rate_hz: 17.0,
            field: MagneticField::default(),
            errors: BoardErrors::default(),
            quantise: true,
            sensor: SensorModel::default(),
            mounting: AxisMaps::default(),
        }
    }
}

impl SimulatorSettings {
    /// A perfect board: no offsets, noise, scale errors or rounding, a fresh
    /// magnetometer reading every row. For checking methods exactly.
    pub fn ideal() -> Self {
        SimulatorSettings {
            errors: BoardErrors::none(),
            quantise: false,
            magnetometer_rate_hz: f64::INFINITY,
            interval_jitter_ms: 0.0,
            ..SimulatorSettings::default()
        }
    }
}

/// What the sensors would read with no errors, in the body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdealMeasurement {
    /// Specific force in g.
    pub specific_force: Vector3<f64>,
    /// Magnetic field in gauss (disturbances included).
    pub field: Vector3<f64>,
    /// Angular rate in rad/s.
    pub rate: Vector3<f64>,
}

/// One simulated capture with its truth.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedCapture {
    /// Which capture of the lab this is.
    pub scenario: Scenario,
    /// The capture, as parsing its lab-format text would give it.
    pub capture: Capture,
    /// True attitude body → NED at each sample.
    pub truth: Vec<UnitQuaternion<f64>>,
    /// Error-free body-frame measurements at each sample.
    pub ideal: Vec<IdealMeasurement>,
}

impl SimulatedCapture {
    /// The capture in the lab's file format.
    pub fn lab_format(&self) -> String {
        to_lab_format(&self.capture)
    }

    /// The truth relative to the first sample (`q₀⁻¹ ⊗ q`): the attitude in
    /// the frame the corrected preset measures (the board at the start).
    pub fn truth_from_start(&self) -> Vec<UnitQuaternion<f64>> {
        let start = self.truth.first().copied().unwrap_or_else(UnitQuaternion::identity).inverse();
        self.truth.iter().map(|q| start * q).collect()
    }

    /// The truth as CSV: `t_s,qw,qx,qy,qz,roll_deg,pitch_deg,yaw_deg`
    /// (body → NED; Euler 3-2-1).
    pub fn truth_csv(&self) -> String {
        let mut text = String::from("t_s,qw,qx,qy,qz,roll_deg,pitch_deg,yaw_deg\n");
        for (t, q) in self.capture.time_s.iter().zip(&self.truth) {
            let [roll, pitch, yaw] = EulerAngles::from_quaternion(q, EulerSequence::ZyxYawPitchRoll).degrees();
            text.push_str(&format!("{t:.3},{:.9},{:.9},{:.9},{:.9},{roll:.6},{pitch:.6},{yaw:.6}\n", q.w, q.i, q.j, q.k));
        }
        text
    }
}

/// Simulates one of the lab's captures. The same seed gives the same capture.
pub fn simulate(scenario: Scenario, seed: u64, settings: &SimulatorSettings) -> SimulatedCapture {
    // One stream per scenario, so the four captures of one seed differ.
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed ^ (scenario as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let n = settings.samples;

    let mut intervals_ms = Vec::with_capacity(n);
    let mut time_s = Vec::with_capacity(n);
    let mut elapsed_ms = 0.0;
    for k in 0..n {
        let interval = if k == 0 {
            settings.first_interval_ms
        } else {
            (settings.interval_ms + settings.interval_jitter_ms * Distribution::<f64>::sample(&StandardNormal, &mut rng))
                .round()
                .clamp(settings.interval_ms - 4.0, settings.interval_ms + 4.0)
        };
        elapsed_ms += interval;
        intervals_ms.push(interval);
        time_s.push(elapsed_ms / 1000.0);
    }

    let events = motion::Events::draw(scenario, time_s.last().copied().unwrap_or(0.0), &mut rng);
    let state = |t: f64| motion::state(scenario, &events, &settings.field, t);

    let mut truth = Vec::with_capacity(n);
    let mut ideal = Vec::with_capacity(n);
    let mut samples = Samples::with_capacity(n);
    let mut held_magnetometer: Option<(i64, Vector3<f64>)> = None;
    for k in 0..n {
        let t = time_s[k];
        let now = state(t);
        // The magnetometer's latest reading: taken at the last tick of its own clock.
        let tick = if settings.magnetometer_rate_hz.is_finite() { (t * settings.magnetometer_rate_hz).floor() as i64 } else { k as i64 };
        let magnetometer = match held_magnetometer {
            Some((held_tick, counts)) if held_tick == tick => counts,
            _ => {
                let tick_time = if settings.magnetometer_rate_hz.is_finite() { tick as f64 / settings.magnetometer_rate_hz } else { t };
                let field = state(tick_time.min(t)).field;
                let counts = board::magnetometer_counts(&field, settings, &mut rng);
                held_magnetometer = Some((tick, counts));
                counts
            }
        };
        samples.push(RawSample {
            accelerometer: board::accelerometer_counts(&now.specific_force, settings, &mut rng),
            magnetometer,
            gyroscope: board::gyroscope_counts(&now.rate, settings, &mut rng),
            time_value: intervals_ms[k],
        });
        truth.push(now.attitude);
        ideal.push(IdealMeasurement { specific_force: now.specific_force, field: now.field, rate: now.rate });
    }

    let capture = Capture {
        name: scenario.file_name().to_string(),
        samples,
        time_s: time_s.into(),
        time_column: TimeColumn::Interval,
        lines: (1..=n as u64).collect(),
        header: None,
        comments: crate::capture::Comments::new(),
        warnings: Vec::new(),
        warnings_not_kept: 0,
    };
    SimulatedCapture { scenario, capture, truth, ideal }
}

/// The lab's four captures for one seed: rest, phone, clap, motion.
pub fn simulate_lab(seed: u64, settings: &SimulatorSettings) -> Vec<SimulatedCapture> {
    Scenario::ALL.iter().map(|&scenario| simulate(scenario, seed, settings)).collect()
}
