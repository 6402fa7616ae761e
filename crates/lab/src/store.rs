//! The results directory: a manifest and one file per finished trial,
//! each written atomically (temporary file, then rename) so that a killed
//! sweep leaves only whole files behind.

use crate::catalogue::{Experiment, Scale, Subject};
use serde::{Deserialize, Serialize};
use srmr_lattice::limits::{MAX_JSON_BYTES, MAX_TEXT_BYTES};
use srmr_lattice::InputError;
use srmr_learn::{CubeFilm, PolicyFile, TestRun, MAX_EPISODES};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

pub use crate::files::write_atomic;

pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[derive(Debug, Error)]
pub enum StoreError {
    #[error("{0}: {1}")]
    Io(PathBuf, std::io::Error),
    #[error("{0}: {1}")]
    Refused(PathBuf, String),
    #[error("{0}")]
    Input(#[from] InputError),
}

/// What a results directory was made by.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub srmr_version: String,
    pub scale: String,
    /// Experiment id → digest of its checked definition.
    pub experiments: BTreeMap<String, String>,
}

/// One finished trial (or one controller test).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialRecord {
    pub srmr_version: String,
    pub key: String,
    pub trial: u64,
    pub seed: u64,
    /// What was run: the resolved learning config or the controller.
    /// Written with its keys in alphabetical order.
    #[serde(serialize_with = "sorted_keys")]
    pub subject: Subject,
    /// Episodes per value of `curve`.
    pub curve_block: usize,
    /// Mean learning reward of each block of `curve_block` episodes.
    #[serde(deserialize_with = "bounded_curve")]
    pub curve: Vec<f64>,
    /// Test runs per test protocol key.
    pub tests: BTreeMap<String, Vec<TestRun>>,
    pub policy: Option<PolicyFile>,
    /// An adaptation arm's measures at the first change (`docs/adapt.md`
    /// A6); empty for other trials.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub measures: BTreeMap<String, f64>,
    /// A 3D trial's test runs drawn, per test protocol key: its first stuck
    /// run and its best other one (`srmr_learn::cube_films`), for the
    /// report's pictures, as 3D trials keep no policy. Empty (and not
    /// written) for 2D trials, whose files stay as they were.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub films: BTreeMap<String, Vec<CubeFilm>>,
    /// Not part of the results: differs between runs.
    pub wall_seconds: f64,
}

fn sorted_keys<S: serde::Serializer>(subject: &Subject, s: S) -> Result<S::Ok, S::Error> {
    serde_json::to_value(subject)
        .map_err(serde::ser::Error::custom)?
        .serialize(s)
}

fn bounded_curve<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    srmr_lattice::limits::bounded_list(d, MAX_EPISODES as usize, "curve values")
}

pub fn trial_path(dir: &Path, key: &str, trial: u64) -> PathBuf {
    dir.join("trials").join(format!("{key}-{trial:03}.json"))
}

/// Why a trial file does not count.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TrialProblem {
    /// Not there (not yet run, or run on another shard).
    Missing,
    /// There, but unreadable or not the trial it should be; it is run again.
    Invalid(String),
}

/// A trial file as it was written, or why it cannot be read.
pub fn read_trial(path: &Path) -> Result<TrialRecord, TrialProblem> {
    if !path.exists() {
        return Err(TrialProblem::Missing);
    }
    let text =
        InputError::read(path, MAX_JSON_BYTES).map_err(|e| TrialProblem::Invalid(e.problem))?;
    serde_json::from_str(&text)
        .map_err(|e| TrialProblem::Invalid(format!("line {}: not a trial file: {e}", e.line())))
}

/// Digest of an experiment's checked definition at a scale: its
/// conditions, tests and kept policies. Sweeps and tunings are left out, so
/// adding one keeps a results directory usable (every trial file is checked
/// against its own trial anyway).
pub fn digest(experiment: &Experiment) -> String {
    let json = serde_json::to_string(&(
        &experiment.conditions,
        &experiment.tests,
        &experiment.keep_policies,
    ))
    .expect("serializes");
    format!("{:016x}", fnv1a(json.as_bytes()))
}

pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}

/// Reads a results directory's manifest.
pub fn read_manifest(path: &Path) -> Result<Manifest, StoreError> {
    let text = InputError::read(path, MAX_TEXT_BYTES)?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| {
        InputError::new(
            path.display().to_string(),
            e.line(),
            format!("not an srmr manifest: {e}"),
        )
    })?;
    Ok(manifest)
}

/// Opens (or starts) a results directory for these experiments, refusing
/// one made by another version, scale, or definition of an experiment.
pub fn open(dir: &Path, scale: Scale, experiments: &[Experiment]) -> Result<Manifest, StoreError> {
    let (manifest, changed) = check(dir, scale, experiments)?;
    if changed {
        write_atomic(
            &dir.join("manifest.json"),
            (serde_json::to_string_pretty(&manifest).expect("serializes") + "\n").as_bytes(),
        )?;
    }
    Ok(manifest)
}

/// What [`open`] would refuse, without writing anything: the manifest
/// the directory would have, and whether that differs from the one there.
pub fn check(
    dir: &Path,
    scale: Scale,
    experiments: &[Experiment],
) -> Result<(Manifest, bool), StoreError> {
    let path = dir.join("manifest.json");
    let mut manifest = match path.exists() {
        true => {
            let m = read_manifest(&path)?;
            if m.srmr_version != VERSION {
                return Err(StoreError::Refused(
                    dir.to_path_buf(),
                    format!(
                        "made by srmr {}, this is {VERSION}; use another --out",
                        m.srmr_version
                    ),
                ));
            }
            if m.scale != scale.to_string() {
                return Err(StoreError::Refused(
                    dir.to_path_buf(),
                    format!("made at scale {}, not {scale}; use another --out", m.scale),
                ));
            }
            m
        }
        false => Manifest {
            srmr_version: VERSION.into(),
            scale: scale.to_string(),
            experiments: BTreeMap::new(),
        },
    };
    let mut changed = false;
    for e in experiments {
        let d = digest(e);
        match manifest.experiments.get(&e.id) {
            Some(old) if *old != d => {
                return Err(StoreError::Refused(
                    dir.to_path_buf(),
                    format!(
                        "experiment `{}` was run here with another definition; use another --out",
                        e.id
                    ),
                ))
            }
            Some(_) => {}
            None => {
                manifest.experiments.insert(e.id.clone(), d);
                changed = true;
            }
        }
    }
    Ok((manifest, changed))
}
