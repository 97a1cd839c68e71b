//! Method settings by name: one path for the CLI (`--set`) and the page.
//!
//! Each estimator's settings are a plain struct with a documented
//! `Default`; [`Tunable`] lists its fields as [`Setting`]s (name, unit,
//! range, how to read and write it), so the table can describe them and
//! apply the values a user changed ([`MethodSettings`]) without knowing the
//! struct.

use std::collections::BTreeMap;

use crate::error::{Error, Result};

/// One setting of a settings struct `S`.
pub struct Setting<S> {
    /// Name in `<method>.<name>` (snake case, with the unit as suffix).
    pub name: &'static str,
    /// What it does, with its unit.
    pub doc: &'static str,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// Reads the value.
    pub get: fn(&S) -> f64,
    /// Writes the value.
    pub set: fn(&mut S, f64),
}

/// A settings struct whose fields can be listed and set by name.
pub trait Tunable: Default + Clone + 'static {
    /// Every setting, in display order.
    const SETTINGS: &'static [Setting<Self>];

    /// The defaults with the user's changes for `method` applied.
    fn with_changes(method: &str, changes: &MethodSettings) -> Self {
        let mut settings = Self::default();
        for setting in Self::SETTINGS {
            if let Some(value) = changes.get(method, setting.name) {
                (setting.set)(&mut settings, value);
            }
        }
        settings
    }

    /// The settings described for the page and the CLI, with their defaults.
    fn describe() -> Vec<SettingInfo> {
        let defaults = Self::default();
        Self::SETTINGS
            .iter()
            .map(|s| SettingInfo { name: s.name, doc: s.doc, min: s.min, max: s.max, default: (s.get)(&defaults) })
            .collect()
    }
}

/// A setting as the page and the CLI see it.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingInfo {
    /// Name within its method.
    pub name: &'static str,
    /// What it does, with its unit.
    pub doc: &'static str,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// The documented default.
    pub default: f64,
}

/// The method settings a user changed, by `(method key, setting name)`;
/// everything else keeps its default.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MethodSettings {
    changed: BTreeMap<(String, String), f64>,
}

impl MethodSettings {
    /// The changed value of `method.name`, if any.
    pub fn get(&self, method: &str, name: &str) -> Option<f64> {
        self.changed.get(&(method.to_string(), name.to_string())).copied()
    }

    /// Sets `method.name` to `value` after checking the method, the setting
    /// and its range (from `settings`, the method's description).
    pub fn set(&mut self, method: &str, settings: &[SettingInfo], name: &str, value: f64) -> Result<()> {
        let full = format!("{method}.{name}");
        let info = settings.iter().find(|s| s.name == name).ok_or_else(|| {
            let names: Vec<&str> = settings.iter().map(|s| s.name).collect();
            let known = if names.is_empty() { "it has no settings".to_string() } else { format!("expected one of {}", names.join(", ")) };
            Error::setting(full.clone(), format!("no such setting of `{method}`: {known}"))
        })?;
        if !(value.is_finite() && value >= info.min && value <= info.max) {
            return Err(Error::setting(full, format!("expected a number from {} to {}, found {value}", info.min, info.max)));
        }
        if value == info.default {
            self.changed.remove(&(method.to_string(), name.to_string()));
        } else {
            self.changed.insert((method.to_string(), name.to_string()), value);
        }
        Ok(())
    }

    /// Every changed setting as `(method, name, value)`.
    pub fn changes(&self) -> impl Iterator<Item = (&str, &str, f64)> {
        self.changed.iter().map(|((m, n), v)| (m.as_str(), n.as_str(), *v))
    }
}
