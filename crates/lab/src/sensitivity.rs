//! Sensitivity sweeps: a condition run again with one config key (or a
//! grid of keys) set to each of a list of values.
//!
//! In an experiment file:
//!
//! ```toml
//! [[sweep]]
//! key = "alpha.start"            # a config key, or a list set to the same value
//! values = [0.003, 0.01, 0.03]
//! conditions = ["GAPS", "LLGAPS"] # default: every learning condition
//! trials = 3                      # per point (quick and tiny: at most 2)
//! ```
//!
//! `grid = [{ key = "...", values = [...] }, ...]` instead of `key` and
//! `values` sweeps the product of several axes; the first is the x axis of
//! the plot. A point whose config equals its condition's shares that
//! condition's trials.

use crate::catalogue::{Condition, Scale, Subject};
use serde::{Deserialize, Serialize};
use srmr_learn::LearnConfig;
use toml::Value;

/// Points of one sweep, over all its lines (10,000): each is a condition
/// of the experiment, planned and reported.
pub const MAX_POINTS: usize = 10_000;

/// The number of points of `axes` over `lines` lines, refused past [`MAX_POINTS`].
pub(crate) fn count_points(axes: &[Axis], lines: usize) -> Result<usize, String> {
    axes.iter()
        .try_fold(lines.max(1), |n, a| n.checked_mul(a.values.len()))
        .filter(|&n| n <= MAX_POINTS)
        .ok_or_else(|| format!("more than {MAX_POINTS} sweep points (values multiplied over the axes and conditions)"))
}

/// A `[[sweep]]` table as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SweepFile {
    #[serde(default)]
    key: Option<Keys>,
    #[serde(default)]
    values: Vec<Value>,
    #[serde(default)]
    grid: Vec<AxisFile>,
    #[serde(default)]
    conditions: Vec<String>,
    #[serde(default = "default_trials")]
    trials: u64,
}

fn default_trials() -> u64 {
    3
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    key: Keys,
    values: Vec<Value>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
enum Keys {
    One(String),
    Many(Vec<String>),
}

/// One axis of a sweep: keys set together to each value.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Axis {
    pub keys: Vec<String>,
    pub values: Vec<Value>,
}

impl Axis {
    pub fn new(keys: Vec<String>, values: Vec<Value>) -> Result<Axis, String> {
        if keys.is_empty() || keys.iter().any(|k| k.trim().is_empty()) {
            return Err("a sweep needs a config key".into());
        }
        let name = keys.join(", ");
        if values.is_empty() {
            return Err(format!("`{name}`: a sweep needs at least one value"));
        }
        Ok(Axis { keys, values })
    }

    /// Value `i` as TOML text.
    pub fn label(&self, i: usize) -> String {
        value_text(&self.values[i])
    }

    /// Every value as TOML text.
    pub fn labels(&self) -> Vec<String> {
        self.values.iter().map(value_text).collect()
    }

    pub fn name(&self) -> String {
        self.keys.join(" = ")
    }

    /// Numbers to plot the values at: the values when they are all numbers
    /// (their base-10 logarithms when positive and spread over a factor of
    /// 10 or more), else their positions.
    pub fn positions(&self) -> (Vec<f64>, String) {
        let numbers: Option<Vec<f64>> = self
            .values
            .iter()
            .map(|v| match v {
                Value::Integer(i) => Some(*i as f64),
                Value::Float(f) => Some(*f),
                _ => None,
            })
            .collect();
        match numbers {
            Some(n)
                if n.iter().all(|&v| v > 0.0) && {
                    let (lo, hi) = n
                        .iter()
                        .fold((f64::MAX, 0f64), |(l, h), &v| (l.min(v), h.max(v)));
                    hi / lo >= 10.0
                } =>
            {
                (
                    n.iter().map(|v| v.log10()).collect(),
                    format!("log10 {}", self.name()),
                )
            }
            Some(n) => (n, self.name()),
            None => (
                (0..self.values.len()).map(|i| i as f64).collect(),
                format!("{} (values in the table)", self.name()),
            ),
        }
    }
}

/// A TOML value as it would be written (`0.003`, `"one-hop"`, `{ start = 0.003 }`).
pub fn value_text(v: &Value) -> String {
    match v {
        Value::Table(t) => {
            let inner: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{k} = {}", value_text(v)))
                .collect();
            format!("{{ {} }}", inner.join(", "))
        }
        other => other.to_string(),
    }
}

/// One line of a sweep: a condition of the experiment and, for each
/// combination of values, the condition with those values set.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepLine {
    /// The base condition's label (`name` or `name @ panel`).
    pub base: String,
    /// Values of the axes after the first, as `key=value` (empty for one axis).
    pub fixed: String,
    /// One per value of the first axis.
    pub points: Vec<Condition>,
}

/// A checked sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sweep {
    pub axes: Vec<Axis>,
    pub lines: Vec<SweepLine>,
}

impl Sweep {
    /// Every derived condition.
    pub fn conditions(&self) -> impl Iterator<Item = &Condition> {
        self.lines.iter().flat_map(|l| &l.points)
    }
}

/// Settings as `key=value, ...`.
pub(crate) fn describe(settings: &[(&Axis, usize)]) -> String {
    settings
        .iter()
        .map(|(a, i)| format!("{}={}", a.name(), a.label(*i)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `config` with every key of every axis set to the point's value.
pub fn derive(config: &LearnConfig, settings: &[(&Axis, usize)]) -> Result<LearnConfig, String> {
    let mut c = config.clone();
    for (axis, i) in settings {
        for key in &axis.keys {
            c = c.with(key, &axis.values[*i]).map_err(|e| e.to_string())?;
        }
    }
    Ok(c)
}

/// Every combination of values of `axes` (the last axis fastest).
pub(crate) fn combinations(axes: &[Axis]) -> Vec<Vec<usize>> {
    axes.iter().fold(vec![Vec::new()], |acc, axis| {
        acc.into_iter()
            .flat_map(|prefix| {
                (0..axis.values.len()).map(move |i| {
                    let mut p = prefix.clone();
                    p.push(i);
                    p
                })
            })
            .collect()
    })
}

/// Checks a `[[sweep]]` table against the experiment's `conditions`.
pub(crate) fn check(
    file: &SweepFile,
    conditions: &[Condition],
    scale: Scale,
) -> Result<Sweep, String> {
    let mut axes = Vec::new();
    if let Some(keys) = &file.key {
        axes.push(Axis::new(keys_of(keys), file.values.clone())?);
    } else if !file.values.is_empty() {
        return Err("`values` without a `key`".into());
    }
    for a in &file.grid {
        axes.push(Axis::new(keys_of(&a.key), a.values.clone())?);
    }
    if axes.is_empty() {
        return Err("a sweep needs `key` and `values`, or a `grid`".into());
    }
    if !(1..=crate::catalogue::MAX_TRIALS).contains(&file.trials) {
        return Err(format!(
            "`trials` must be from 1 to {}",
            crate::catalogue::MAX_TRIALS
        ));
    }
    let trials = match scale {
        Scale::Paper => file.trials,
        Scale::Quick | Scale::Tiny => file.trials.min(2),
    };
    let bases: Vec<&Condition> = if file.conditions.is_empty() {
        conditions
            .iter()
            .filter(|c| matches!(c.subject, Subject::Learn(_)))
            .collect()
    } else {
        file.conditions
            .iter()
            .map(|label| {
                crate::catalogue::find(conditions, label)
                    .ok_or_else(|| format!("the sweep names `{label}`, which is not a condition"))
            })
            .collect::<Result<_, _>>()?
    };
    count_points(&axes, bases.len())?;
    let (first, rest) = axes.split_first().expect("one axis at least");
    let mut lines = Vec::new();
    for base in bases {
        let Subject::Learn(config) = &base.subject else {
            return Err(format!(
                "the sweep names `{}`, a controller: only learning conditions are swept",
                base.name
            ));
        };
        for combo in combinations(rest) {
            let fixed: Vec<(&Axis, usize)> = rest.iter().zip(combo.iter().copied()).collect();
            let mut points = Vec::new();
            for i in 0..first.values.len() {
                let mut settings: Vec<(&Axis, usize)> = vec![(first, i)];
                settings.extend(fixed.iter().copied());
                let derived = derive(config, &settings)?;
                points.push(Condition {
                    name: format!("{} [{}]", base.name, describe(&settings)),
                    panel: base.panel.clone(),
                    trials,
                    subject: Subject::Learn(derived),
                    paper: Vec::new(),
                    derived: true,
                });
            }
            lines.push(SweepLine {
                base: crate::catalogue::label(base),
                fixed: describe(&fixed),
                points,
            });
        }
    }
    Ok(Sweep { axes, lines })
}

fn keys_of(k: &Keys) -> Vec<String> {
    match k {
        Keys::One(s) => vec![s.clone()],
        Keys::Many(v) => v.clone(),
    }
}
