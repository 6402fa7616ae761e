//! Policy files: the learned parameters with everything needed to redo them.

use crate::config::{LearnConfig, Learner, Mode, MAX_MAGNITUDE};
use crate::policy::{Policy, Representation};
use serde::{Deserialize, Serialize};
use srmr_lattice::InputError;
use std::path::Path;

/// A learned policy as JSON: parameters, the full resolved config, the seed
/// and the srmr version that made it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyFile {
    pub srmr_version: String,
    pub seed: u64,
    pub config: LearnConfig,
    /// One policy (centralized) or one per module (distributed).
    pub policies: Vec<Policy>,
}

impl PolicyFile {
    pub fn new(config: LearnConfig, seed: u64, policies: Vec<Policy>) -> PolicyFile {
        PolicyFile {
            srmr_version: env!("CARGO_PKG_VERSION").to_string(),
            seed,
            config,
            policies,
        }
    }

    /// Reads and checks a policy file (at most [`MAX_JSON_BYTES`]).
    ///
    /// [`MAX_JSON_BYTES`]: srmr_lattice::limits::MAX_JSON_BYTES
    pub fn read(path: &Path) -> Result<PolicyFile, InputError> {
        let text = InputError::read(path, srmr_lattice::limits::MAX_JSON_BYTES)?;
        PolicyFile::parse(&text, &path.display().to_string())
    }

    /// Parses and checks policy-file text; `file` names the source in errors.
    pub fn parse(text: &str, file: &str) -> Result<PolicyFile, InputError> {
        let parsed: PolicyFile = serde_json::from_str(text).map_err(|e| {
            let three = serde_json::from_str::<serde_json::Value>(text)
                .is_ok_and(|v| v["config"]["dimensions"] == 3);
            let problem = if three {
                "a 3D policy (docs/cubes.md): `srmr eval` and `srmr play --svg` take it; the other commands read 2D policies only so far".to_string()
            } else {
                format!("not a policy file: {e}")
            };
            InputError::new(file, e.line(), problem)
        })?;
        parsed
            .check()
            .map_err(|problem| InputError::new(file, 1, problem))?;
        Ok(parsed)
    }

    /// Whether the file is whole and consistent: a valid config, one policy
    /// (centralized) or one per module (distributed), each over the
    /// config's observation space, with the parameters its representation
    /// needs and a finite beta.
    pub fn check(&self) -> Result<(), String> {
        let resolved = self
            .config
            .clone()
            .resolve()
            .map_err(|e| format!("config: {e}"))?;
        if resolved != self.config {
            return Err("config: the schedules `alpha` and `beta` are missing".into());
        }
        let expected = match self.config.mode {
            Mode::Distributed => self.config.modules,
            Mode::Centralized => 1,
        };
        if self.policies.len() != expected {
            return Err(format!(
                "{} policies, but a {} config of {} modules has {expected}",
                self.policies.len(),
                name(&self.config.mode),
                self.config.modules
            ));
        }
        let space = self.config.space();
        let loglinear = self.config.learner == Learner::Llgaps;
        for (k, p) in self.policies.iter().enumerate() {
            if p.space != space {
                return Err(format!(
                    "policy {k}: its observation space is not the config's ({})",
                    serde_json::to_string(&space).unwrap_or_default()
                ));
            }
            if loglinear != matches!(p.representation, Representation::LogLinear { .. }) {
                return Err(format!(
                    "policy {k}: a {} representation for learner {}",
                    if loglinear { "tabular" } else { "log-linear" },
                    name(&self.config.learner)
                ));
            }
            let needed = match &p.representation {
                Representation::Tabular => p.space.size(),
                Representation::LogLinear { masks } => masks.len(),
            }
            .saturating_mul(9);
            if p.theta.len() != needed {
                return Err(format!(
                    "policy {k} has {} parameters, its representation needs {needed}",
                    p.theta.len()
                ));
            }
            if !(p.beta.is_finite() && (0.0..=MAX_MAGNITUDE).contains(&p.beta)) {
                return Err(format!(
                    "policy {k}: beta must be a number from 0 to 1e6, not {}",
                    crate::config::short(p.beta)
                ));
            }
        }
        Ok(())
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("policies serialize") + "\n"
    }
}

/// A config value's name as the files spell it (`distributed`, `q-learning`).
fn name<T: Serialize>(value: &T) -> String {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}
