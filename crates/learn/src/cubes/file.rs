//! A learned 3D policy as a file (`docs/cubes.md` K10): the resolved
//! config (with `dimensions = 3`), the seed, the srmr version, and per
//! policy its beta and its tabular rows or LLGAPS weights.

use super::masks::cube_masks;
use super::policy::{CubePolicy, Features, A};
use crate::config::{LearnConfig, Learner, Mode, MAX_MAGNITUDE};
use serde::{Deserialize, Serialize};
use srmr_lattice::InputError;
use std::path::Path;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubePolicyFile {
    pub srmr_version: String,
    pub seed: u64,
    pub config: LearnConfig,
    /// One policy (centralized) or one per module (distributed).
    pub policies: Vec<CubePolicyRecord>,
}

/// One policy's beta and its rows `(observation, 19 parameters)` or, for
/// LLGAPS, its 19 weights per mask (`docs/cubes.md` K12's order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubePolicyRecord {
    pub beta: f64,
    pub rows: Vec<(u32, Vec<f64>)>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub weights: Vec<Vec<f64>>,
}

/// Observations of a 3D policy: 18 cell bits and the support bit.
const OBSERVATIONS: u32 = 1 << 19;

impl CubePolicyFile {
    pub fn new(config: LearnConfig, seed: u64, policies: &[CubePolicy]) -> CubePolicyFile {
        CubePolicyFile {
            srmr_version: env!("CARGO_PKG_VERSION").to_string(),
            seed,
            config,
            policies: policies
                .iter()
                .map(|p| match &p.features {
                    None => CubePolicyRecord {
                        beta: p.beta,
                        rows: p.rows().map(|(o, t)| (o, t.to_vec())).collect(),
                        weights: Vec::new(),
                    },
                    Some(f) => CubePolicyRecord {
                        beta: p.beta,
                        rows: Vec::new(),
                        weights: f.weights.iter().map(|w| w.to_vec()).collect(),
                    },
                })
                .collect(),
        }
    }

    /// Reads and checks a 3D policy file.
    pub fn read(path: &Path) -> Result<CubePolicyFile, InputError> {
        let text = InputError::read(path, srmr_lattice::limits::MAX_JSON_BYTES)?;
        CubePolicyFile::parse(&text, &path.display().to_string())
    }

    /// Parses and checks a 3D policy file's text (`file` names it in errors).
    pub fn parse(text: &str, file: &str) -> Result<CubePolicyFile, InputError> {
        let parsed: CubePolicyFile = serde_json::from_str(text)
            .map_err(|e| InputError::new(file, e.line(), format!("not a 3D policy file: {e}")))?;
        parsed.check().map_err(|p| InputError::new(file, 1, p))?;
        Ok(parsed)
    }

    /// A valid 3D config, one policy (centralized) or one per module, rows
    /// of 19 finite parameters over 3D observations, each once (or, for
    /// LLGAPS, 19 finite weights per mask and no rows).
    pub fn check(&self) -> Result<(), String> {
        let resolved = self
            .config
            .clone()
            .resolve()
            .map_err(|e| format!("config: {e}"))?;
        if resolved != self.config || self.config.dimensions != 3 {
            return Err("config: not the resolved config of a 3D trial".into());
        }
        let expected = if self.config.mode == Mode::Distributed {
            self.config.modules
        } else {
            1
        };
        if self.policies.len() != expected {
            return Err(format!(
                "{} policies, the config has {expected}",
                self.policies.len()
            ));
        }
        let finite =
            |v: &[f64]| v.len() == A && v.iter().all(|t| t.is_finite() && t.abs() <= MAX_MAGNITUDE);
        let llgaps = self.config.learner == Learner::Llgaps;
        let masks = cube_masks().len();
        for (k, p) in self.policies.iter().enumerate() {
            if !(p.beta.is_finite() && (0.0..=MAX_MAGNITUDE).contains(&p.beta)) {
                return Err(format!("policy {k}: beta must be from 0 to 1e6"));
            }
            if llgaps && (!p.rows.is_empty() || p.weights.len() != masks) {
                return Err(format!("policy {k}: an LLGAPS policy has {masks} weight rows (one per mask) and no rows"));
            }
            if !llgaps && !p.weights.is_empty() {
                return Err(format!("policy {k}: weights are for LLGAPS policies"));
            }
            if let Some(m) = p.weights.iter().position(|w| !finite(w)) {
                return Err(format!(
                    "policy {k}, mask {m}: 19 finite weights of at most 1e6"
                ));
            }
            let mut seen = std::collections::HashSet::new();
            for (o, theta) in &p.rows {
                if *o >= OBSERVATIONS || !seen.insert(*o) {
                    return Err(format!(
                        "policy {k}: observation {o} is not a 3D observation (18 bits and the support bit) listed once"
                    ));
                }
                if !finite(theta) {
                    return Err(format!(
                        "policy {k}, observation {o}: 19 finite parameters of at most 1e6"
                    ));
                }
            }
        }
        Ok(())
    }

    /// The policies, ready to act.
    pub fn policies(&self) -> Vec<CubePolicy> {
        self.policies
            .iter()
            .map(|r| {
                let mut p = CubePolicy {
                    mirror: self.config.mirror,
                    space: super::policy::CubeSpace::of(&self.config),
                    features: (!r.weights.is_empty()).then(|| Features {
                        masks: cube_masks(),
                        weights: r
                            .weights
                            .iter()
                            .map(|w| w.as_slice().try_into().expect("checked: 19"))
                            .collect(),
                    }),
                    ..CubePolicy::new(r.beta)
                };
                for (o, theta) in &r.rows {
                    p.set_row(*o, theta);
                }
                p
            })
            .collect()
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("policies serialize") + "\n"
    }
}
