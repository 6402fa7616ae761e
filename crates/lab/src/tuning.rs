//! Step sizes the paper does not give, chosen by a pilot written down
//! before the reported trials are looked at (`experiments/tuning.toml`).
//!
//! ```toml
//! [[tuned]]
//! name = "llgaps"
//! what = "LLGAPS over the Moore features: the paper gives no step size"
//! match = { learner = "llgaps", observation = "moore" }  # which conditions
//! grid = [{ key = "alpha", values = [{ start = 0.003, end = 0.0003 }, { start = 0.01, end = 0.001 }] }]
//! chosen = [{ start = 0.003, end = 0.0003 }]  # one value per axis: what the paper-scale pilot chose
//! trials = 3                                  # pilot trials per grid point (quick, tiny: 2)
//! pilot = { learner = "llgaps", modules = 15 } # the pilot's config, over the defaults
//! ```
//!
//! The pilot's trials have seeds of their own (their key starts `pilot-`),
//! so no pilot trial is a reported trial. The rule: the grid point with the
//! highest mean learning reward over the pilot trials' last 1,000 episodes
//! (the first in grid order on a tie); never a verdict.

use crate::catalogue::{Condition, Scale, Subject};
use crate::sensitivity::{combinations, derive, describe, Axis};
use serde::{Deserialize, Serialize};
use srmr_lattice::InputError;
use srmr_learn::LearnConfig;
use toml::{Table, Value};

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TuningFile {
    #[serde(default)]
    tuned: Vec<TunedFile>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TunedFile {
    name: String,
    what: String,
    #[serde(rename = "match")]
    matches: Table,
    grid: Vec<AxisFile>,
    chosen: Vec<Value>,
    #[serde(default = "default_trials")]
    trials: u64,
    #[serde(default)]
    pilot: Table,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    key: String,
    values: Vec<Value>,
}

fn default_trials() -> u64 {
    3
}

/// One tuned setting with its pilot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tuning {
    pub name: String,
    pub what: String,
    /// Config keys and values a condition must have to be tuned.
    #[serde(skip)]
    pub matches: Table,
    pub axes: Vec<Axis>,
    /// The chosen value's index on each axis.
    pub chosen: Vec<usize>,
    /// The pilot's conditions, one per grid point, in grid order.
    pub pilot: Vec<Condition>,
    /// Each pilot condition's value index on each axis.
    pub points: Vec<Vec<usize>>,
}

impl Tuning {
    /// Whether `config` has every key of `match`. The pilots are 2D: a 3D
    /// config (`docs/cubes.md`) states its own step sizes.
    pub fn applies(&self, config: &LearnConfig) -> bool {
        if config.dimensions == 3 {
            return false;
        }
        let Ok(table) = Table::try_from(config) else {
            return false;
        };
        self.matches.iter().all(|(k, v)| table.get(k) == Some(v))
    }

    /// `config` with the chosen values.
    pub fn apply(&self, config: &LearnConfig) -> LearnConfig {
        let settings: Vec<(&Axis, usize)> =
            self.axes.iter().zip(self.chosen.iter().copied()).collect();
        derive(config, &settings).unwrap_or_else(|_| config.clone())
    }

    /// The chosen values as `key=value, ...`.
    pub fn chosen_text(&self) -> String {
        let settings: Vec<(&Axis, usize)> =
            self.axes.iter().zip(self.chosen.iter().copied()).collect();
        describe(&settings)
    }
}

/// Reads `tuning.toml` (none: no tuning).
pub fn read(path: &std::path::Path, scale: Scale) -> Result<Vec<Tuning>, InputError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = InputError::read(path, srmr_lattice::limits::MAX_TEXT_BYTES)?;
    parse(&text, &path.display().to_string(), scale)
}

pub fn parse(text: &str, file: &str, scale: Scale) -> Result<Vec<Tuning>, InputError> {
    let raw: TuningFile = toml::from_str(text).map_err(|e| {
        let line = e.span().map_or(1, |s| {
            text[..s.start.min(text.len())].matches('\n').count() + 1
        });
        InputError::new(file, line, e.message().trim().to_string())
    })?;
    let mut out = Vec::new();
    for t in raw.tuned {
        let at = |problem: String| {
            let line = text
                .lines()
                .position(|l| l.contains(&format!("\"{}\"", t.name)))
                .map_or(1, |i| i + 1);
            InputError::new(file, line, format!("tuned `{}`: {problem}", t.name))
        };
        let axes: Vec<Axis> = t
            .grid
            .iter()
            .map(|a| Axis::new(vec![a.key.clone()], a.values.clone()))
            .collect::<Result<_, _>>()
            .map_err(at)?;
        crate::sensitivity::count_points(&axes, 1).map_err(at)?;
        if axes.is_empty() || t.chosen.len() != axes.len() {
            return Err(at(
                "a `grid` of one axis or more, and one `chosen` value per axis".into(),
            ));
        }
        let chosen: Vec<usize> = axes
            .iter()
            .zip(&t.grid)
            .zip(&t.chosen)
            .map(|((a, g), c)| {
                g.values.iter().position(|v| v == c).ok_or_else(|| {
                    at(format!(
                        "the chosen value of `{}` is not in its grid",
                        a.name()
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        if !(1..=crate::catalogue::MAX_TRIALS).contains(&t.trials) {
            return Err(at(format!(
                "`trials` must be from 1 to {}",
                crate::catalogue::MAX_TRIALS
            )));
        }
        let mut pilot_table = t.pilot.clone();
        srmr_learn::complete_schedules(&mut pilot_table);
        let mut base: LearnConfig = Value::Table(pilot_table)
            .try_into()
            .map_err(|e: toml::de::Error| at(format!("pilot: {}", e.message().trim())))?;
        let mut trials = t.trials;
        // The catalogue's own cut, as for an experiment's `[quick]` of 3,000 episodes and 2 trials.
        let cut = crate::catalogue::QuickCut {
            episodes: Some(3000),
            trials: Some(2),
        };
        crate::catalogue::apply_scale(&mut base, &mut trials, cut, scale);
        let base = base.resolve().map_err(|e| at(format!("pilot: {e}")))?;
        let points = combinations(&axes);
        let mut pilot = Vec::new();
        for p in &points {
            let settings: Vec<(&Axis, usize)> = axes.iter().zip(p.iter().copied()).collect();
            let config = derive(&base, &settings).map_err(at)?;
            pilot.push(Condition {
                name: format!("pilot {} [{}]", t.name, describe(&settings)),
                panel: String::new(),
                trials,
                subject: Subject::Learn(config),
                paper: Vec::new(),
                derived: true,
            });
        }
        out.push(Tuning {
            name: t.name,
            what: t.what,
            matches: t.matches,
            axes,
            chosen,
            pilot,
            points,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: &str = r#"
[[tuned]]
name = "t"
what = "w"
match = { learner = "llgaps" }
grid = [{ key = "alpha", values = [{ start = 0.001, end = 0.0001 }, { start = 0.01, end = 0.001 }] }]
chosen = [{ start = 0.001, end = 0.0001 }]
pilot = { learner = "llgaps", modules = 6 }
"#;

    #[test]
    fn a_tuning_matches_its_learner_and_sets_the_chosen_value() {
        let t = &parse(ONE, "tuning.toml", Scale::Paper).unwrap()[0];
        assert_eq!((t.pilot.len(), t.chosen.clone()), (2, vec![0]));
        assert!(t.pilot.iter().all(|c| c.trials == 3 && c.derived));
        let llgaps = LearnConfig {
            learner: srmr_learn::Learner::Llgaps,
            ..LearnConfig::default()
        }
        .resolve()
        .unwrap();
        assert!(t.applies(&llgaps) && !t.applies(&LearnConfig::default().resolve().unwrap()));
        let tuned = t.apply(&llgaps);
        assert_eq!(
            tuned.alpha,
            Some(srmr_learn::Schedule::new(0.001, 0.0001, 1_500))
        );
        assert_eq!(tuned.beta, llgaps.beta);
    }

    #[test]
    fn a_chosen_value_outside_the_grid_is_refused() {
        let bad = ONE.replace("chosen = [{ start = 0.001,", "chosen = [{ start = 0.002,");
        let err = parse(&bad, "tuning.toml", Scale::Paper).unwrap_err();
        assert!(err.problem.contains("not in its grid"), "{err}");
        assert_eq!(err.line, 3);
        let bad = ONE.replace("modules = 6", "modules = 0");
        assert!(parse(&bad, "tuning.toml", Scale::Paper)
            .unwrap_err()
            .problem
            .contains("modules"));
    }
}
