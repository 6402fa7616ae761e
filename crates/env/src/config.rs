//! What an environment is: the world, the episode, what a module observes,
//! how it is rewarded and which actions its mask allows.

use serde::{Deserialize, Serialize};
use srmr_lattice::{KeyError, TurnOrder, World};
use srmr_learn::{LearnConfig, Mode, ObservationSpace};

/// Which actions an observation's `action_mask` marks legal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MaskKind {
    /// NOP and the moves the simulator would execute now (slide or convex
    /// rules, connectivity, grounding). The default.
    #[default]
    Executable,
    /// The actions the observation space allows (all nine; the pre-screened
    /// set with `prescreen`; NOP alone under a set support bit): what the
    /// module can tell from its own observation, as in the paper.
    Allowed,
}

/// When rewards are paid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RewardTiming {
    /// After every time step, the task's reward over that step (the
    /// steps' rewards add up to the episode's). The default.
    #[default]
    Step,
    /// After the last step only, the task's reward over the episode (the
    /// paper's `R`).
    Episode,
}

/// The keys an environment takes from [`LearnConfig`], with its meanings.
pub const LEARN_KEYS: [&str; 9] = [
    "modules",
    "steps",
    "order",
    "mode",
    "observation",
    "prescreen",
    "support",
    "world",
    "task",
];

/// The keys of the environment's own.
pub const ENV_KEYS: [&str; 2] = ["action_mask", "rewards"];

/// A checked environment configuration.
#[derive(Clone, Debug)]
pub struct EnvConfig {
    /// The start robot among its obstacles, and the task.
    pub world: World,
    /// Time steps of an episode, `T` (PettingZoo's `max_cycles`). Default: 50.
    pub steps: usize,
    /// Turn order inside a step. Default: shuffled.
    pub order: TurnOrder,
    /// What a module observes and which actions its policy may take.
    /// Default: Moore, all nine actions.
    pub space: ObservationSpace,
    /// Centralized: every module gets the robot's reward; distributed: its
    /// own. Default: centralized.
    pub mode: Mode,
    /// Default: executable.
    pub mask: MaskKind,
    /// Default: step.
    pub rewards: RewardTiming,
    /// The learning config the environment was read from (its world, task,
    /// observation and mode keys), for policies trained on it.
    pub learn: LearnConfig,
}

/// Takes `action_mask` and `rewards` (both models' keys) out of a table.
pub(crate) fn take_env_keys(table: &mut toml::Table) -> Result<(MaskKind, RewardTiming), KeyError> {
    fn take<T: Default + serde::de::DeserializeOwned>(
        table: &mut toml::Table,
        key: &str,
        expected: &str,
    ) -> Result<T, KeyError> {
        match table.remove(key) {
            Some(v) => v.try_into().map_err(|e: toml::de::Error| KeyError {
                key: key.to_string(),
                problem: format!("{} (expected {expected})", e.message().trim()),
            }),
            None => Ok(T::default()),
        }
    }
    Ok((
        take(table, "action_mask", "executable or allowed")?,
        take(table, "rewards", "step or episode")?,
    ))
}

impl EnvConfig {
    /// Reads a table of the keys in [`LEARN_KEYS`] (as in a `srmr train`
    /// config, `world` and `task` as tables) and [`ENV_KEYS`]; every key is
    /// optional. An unknown key, or a bad value, is an error naming it.
    pub fn from_table(mut table: toml::Table) -> Result<EnvConfig, KeyError> {
        let bad = |key: &str, problem: String| KeyError {
            key: key.to_string(),
            problem,
        };
        if let Some(key) = table
            .keys()
            .find(|k| !LEARN_KEYS.contains(&k.as_str()) && !ENV_KEYS.contains(&k.as_str()))
        {
            return Err(bad(
                key,
                format!(
                    "unknown key (expected one of {}, {})",
                    LEARN_KEYS.join(", "),
                    ENV_KEYS.join(", ")
                ),
            ));
        }
        let (mask, rewards) = take_env_keys(&mut table)?;
        let mut learn = LearnConfig::default();
        for (key, value) in table {
            learn = learn.with(&key, &value)?;
        }
        EnvConfig::new(learn, mask, rewards)
    }

    /// The environment of a (resolved) learning config: its world, steps,
    /// turn order, observation space and mode.
    pub fn new(
        learn: LearnConfig,
        mask: MaskKind,
        rewards: RewardTiming,
    ) -> Result<EnvConfig, KeyError> {
        let learn = learn.resolve()?;
        Ok(EnvConfig {
            world: learn.world(),
            steps: learn.steps,
            order: learn.order,
            space: learn.space(),
            mode: learn.mode,
            mask,
            rewards,
            learn,
        })
    }

    /// Modules of the robot.
    pub fn modules(&self) -> usize {
        self.world.start.len()
    }

    /// Bits of an observation: 8 (Moore), 12 (extended) or 16
    /// (`moore-blocked`), and one more with the support bit.
    pub fn observation_bits(&self) -> usize {
        self.space.size().trailing_zeros() as usize
    }
}

impl Default for EnvConfig {
    /// The paper's: 15 modules on flat ground, East, 50 steps, shuffled,
    /// Moore observations, centralized.
    fn default() -> EnvConfig {
        EnvConfig::new(
            LearnConfig::default(),
            MaskKind::default(),
            RewardTiming::default(),
        )
        .expect("the paper's config")
    }
}
