//! Resolving `--controller NAME` / `--rules FILE` / `--policy FILE` to a controller.

use crate::cli::ControllerArgs;
use anyhow::{bail, Result};
use srmr_control::{builtin, RuleSet, Uniform, BUILTIN_RULES};
pub use srmr_learn::AnyController;
use srmr_learn::{PolicyController, PolicyFile};

/// A controller and, for a policy, the file it came from.
pub struct Chosen {
    pub controller: AnyController,
    pub file: Option<(std::path::PathBuf, PolicyFile)>,
}

impl Chosen {
    pub fn from_args(args: &ControllerArgs) -> Result<Chosen> {
        if let Some(path) = &args.policy {
            let file = PolicyFile::read(path)?;
            let controller =
                AnyController::Policy(PolicyController::new(file.policies.clone(), false));
            return Ok(Chosen {
                controller,
                file: Some((path.clone(), file)),
            });
        }
        let controller = if let Some(path) = &args.rules {
            AnyController::Rules(RuleSet::read(path)?)
        } else if args.controller == "random" {
            AnyController::Random(Uniform)
        } else if let Some(rules) = builtin(&args.controller) {
            AnyController::Rules(rules)
        } else {
            let names: Vec<&str> = BUILTIN_RULES.iter().map(|(n, _)| *n).collect();
            bail!(
                "unknown controller `{}` (expected random, {})",
                args.controller,
                names.join(", ")
            )
        };
        Ok(Chosen {
            controller,
            file: None,
        })
    }
}

/// A 3D policy file (docs/cubes.md), read and checked, when `path` holds
/// one (its config has `dimensions = 3`).
pub fn cube_policy(path: &std::path::Path) -> Option<anyhow::Result<srmr_learn::CubePolicyFile>> {
    let text = std::fs::read_to_string(path).ok()?;
    let value: serde_json::Value = serde_json::from_str(&text).ok()?;
    (value["config"]["dimensions"] == 3)
        .then(|| srmr_learn::CubePolicyFile::read(path).map_err(Into::into))
}
