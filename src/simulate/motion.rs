//! What happens to the board in each capture: its attitude, rate, the
//! specific force and the field it feels.

use std::f64::consts::PI;

use nalgebra::{Unit, UnitQuaternion, Vector3};
use rand::Rng;

use super::MagneticField;
use crate::keyed::Keyed;

/// The lab's four captures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scenario {
    /// At rest on the bench.
    Rest,
    /// At rest, a phone brought near: a slowly varying magnetic disturbance.
    Phone,
    /// At rest, hands clapping nearby: short bursts of vibration.
    Clap,
    /// Turned about ±90° about y, then z, then x.
    Motion,
}

impl Keyed for Scenario {
    const ALL: &'static [Scenario] = &Scenario::ALL;
    const SETTING: &'static str = "scenario";

    /// `rest`, `phone`, `clap` or `motion`.
    fn key(self) -> &'static str {
        match self {
            Scenario::Rest => "rest",
            Scenario::Phone => "phone",
            Scenario::Clap => "clap",
            Scenario::Motion => "motion",
        }
    }
}

impl Scenario {
    /// All four, in the lab's order.
    pub const ALL: [Scenario; 4] = [Scenario::Rest, Scenario::Phone, Scenario::Clap, Scenario::Motion];

    /// `rest`, `phone`, `clap` or `motion` (see [`Keyed::key`]).
    pub fn key(self) -> &'static str {
        Keyed::key(self)
    }

    /// The capture's file name, `sim_<key>.csv`.
    pub fn file_name(self) -> &'static str {
        match self {
            Scenario::Rest => "sim_rest.csv",
            Scenario::Phone => "sim_phone.csv",
            Scenario::Clap => "sim_clap.csv",
            Scenario::Motion => "sim_motion.csv",
        }
    }
}

crate::keyed_text!(Scenario, display);

/// The board's attitude at rest: level, y axis north (yaw −90° in NED), as in the lab.
pub fn resting_attitude() -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(0.0, 0.0, -PI / 2.0)
}

/// Random events of one capture (the claps' times and directions).
pub(super) struct Events {
    claps: Vec<(f64, Unit<Vector3<f64>>)>,
}

/// Rest before the first motion, in s.
const LEAD_IN_S: f64 = 2.0;
/// Duration of one quarter of a ±90° cycle (0 → +90°, +90° → 0, …), in s.
const LEG_S: f64 = 2.0;
/// Rest between two axes' cycles, in s.
const PAUSE_S: f64 = 1.0;
/// Peak acceleration of a clap's vibration, in g.
const CLAP_G: f64 = 0.5;
/// How long the bench rings after a clap, in s, and its decay time and frequency.
/// Slow enough (6 Hz, 0.1 s) to show in several samples at 30 Hz.
const CLAP_RING_S: f64 = 0.4;
const CLAP_DECAY_S: f64 = 0.1;
const CLAP_HZ: f64 = 6.0;
/// Peak magnetic disturbance of the phone, in gauss (about a quarter of the
/// Earth's field: a phone's speaker magnet a few cm away).
const PHONE_GAUSS: f64 = 0.08;

impl Events {
    pub(super) fn draw(scenario: Scenario, duration_s: f64, rng: &mut impl Rng) -> Events {
        let claps = if scenario == Scenario::Clap {
            (0..8)
                .map(|_| {
                    let t = rng.random_range(1.0..(duration_s - 1.0).max(1.5));
                    let direction = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                    (t, Unit::try_new(direction, 1e-6).unwrap_or(Vector3::z_axis()))
                })
                .collect()
        } else {
            Vec::new()
        };
        Events { claps }
    }
}

/// The board's state at one instant.
pub(super) struct State {
    pub attitude: UnitQuaternion<f64>,
    pub rate: Vector3<f64>,
    pub specific_force: Vector3<f64>,
    pub field: Vector3<f64>,
}

/// Angle (rad) and rate (rad/s) of one ±90° cycle at time `s` into it:
/// 0 → +90° → 0 → −90° → 0, each leg a half cosine (smooth, peak ≈ 70 °/s).
fn cycle(s: f64) -> (f64, f64) {
    if !(0.0..4.0 * LEG_S).contains(&s) {
        return (0.0, 0.0);
    }
    let leg = (s / LEG_S).floor();
    let u = s / LEG_S - leg;
    let amplitude = PI / 2.0;
    // Legs 0 and 1 swing positive (up then back), 2 and 3 negative.
    let sign = if leg < 2.0 { 1.0 } else { -1.0 };
    let rising = leg as i64 % 2 == 0;
    let shape = if rising { 0.5 * (1.0 - (PI * u).cos()) } else { 0.5 * (1.0 + (PI * u).cos()) };
    let slope = 0.5 * PI * (PI * u).sin() / LEG_S * if rising { 1.0 } else { -1.0 };
    (sign * amplitude * shape, sign * amplitude * slope)
}

pub(super) fn state(scenario: Scenario, events: &Events, field: &MagneticField, t: f64) -> State {
    let rest = resting_attitude();
    let (turn, rate) = if scenario == Scenario::Motion {
        let cycle_s = 4.0 * LEG_S;
        let axes = [Vector3::y_axis(), Vector3::z_axis(), Vector3::x_axis()];
        let mut turn = UnitQuaternion::identity();
        let mut rate = Vector3::zeros();
        for (i, axis) in axes.iter().enumerate() {
            let start = LEAD_IN_S + i as f64 * (cycle_s + PAUSE_S);
            let (angle, angular_rate) = cycle(t - start);
            if angle != 0.0 || angular_rate != 0.0 {
                turn = UnitQuaternion::from_axis_angle(axis, angle);
                rate = axis.into_inner() * angular_rate;
            }
        }
        (turn, rate)
    } else {
        (UnitQuaternion::identity(), Vector3::zeros())
    };
    // Rotations about a body axis from rest: q = q_rest ⊗ exp(axis · angle), ω_body = axis · angle'.
    let attitude = rest * turn;
    let to_body = attitude.inverse();

    // Specific force of a board at rest: 1 g up, i.e. −z in NED.
    let mut specific_force = to_body * Vector3::new(0.0, 0.0, -1.0);
    for (clap_time, direction) in &events.claps {
        let tau = t - clap_time;
        if (0.0..CLAP_RING_S).contains(&tau) {
            specific_force += direction.into_inner() * CLAP_G * (-tau / CLAP_DECAY_S).exp() * (2.0 * PI * CLAP_HZ * tau).cos();
        }
    }

    let mut field_ned = field.ned();
    if scenario == Scenario::Phone {
        // The phone comes near over the middle third and goes away: a smooth bump.
        let bump = ((t - 11.0) / 5.0).powi(2);
        let direction = Vector3::new(0.3, -0.5, 0.8).normalize();
        field_ned += direction * PHONE_GAUSS * (-bump).exp();
    }

    State { attitude, rate, specific_force, field: to_body * field_ned }
}
