//! A policy file to C: which policy, which files, and what they take.

use crate::error::ExportError;
use crate::footprint::Footprint;
use crate::tables::PolicyTables;
use crate::{c, example, learner, observation, policy_header};
use srmr_learn::{Learner, Mode, PolicyFile, Representation};

/// One C file to write.
#[derive(Clone, Debug, PartialEq)]
pub struct CFile {
    /// A file name, without folders (`srmr_policy.h`).
    pub name: &'static str,
    pub text: String,
}

/// What [`export`] makes of one policy of a file.
#[derive(Clone, Debug, PartialEq)]
pub struct CExport {
    /// Which policy: the module's own (distributed) or the shared one (0).
    pub module: usize,
    /// `srmr_policy.h`, then `srmr_gaps.h` and `srmr_gaps.c` when the
    /// learner is exported, then `example.c`.
    pub files: Vec<CFile>,
    /// Flash and RAM, from the table sizes.
    pub footprint: Footprint,
    /// Why the learner was not written, when it was not.
    pub no_learner: Option<String>,
}

/// Where the C came from, for its comments.
pub(crate) struct Provenance {
    /// `from policy.json (module 3)`.
    pub source: String,
    pub version: &'static str,
    /// The policy and its config, as lines of a C comment.
    pub description: String,
}

/// Exports `module`'s policy of `file` (0 for a centralized file; it
/// names `source`, the file's name, in the comments): always the policy
/// tables; the GAPS learner too when the policy is a tabular one learned by
/// GAPS. A log-linear (LLGAPS) policy's tables are its probabilities per
/// observation, but its learner would update features, not a table, and a
/// Q-learning or Sarsa table is not a GAPS policy: then the learner is left
/// out and [`CExport::no_learner`] says why.
pub fn export(file: &PolicyFile, module: usize, source: &str) -> Result<CExport, ExportError> {
    file.check().map_err(ExportError::Invalid)?;
    let policies = file.policies.len();
    if module >= policies {
        return Err(match file.config.mode {
            Mode::Centralized => ExportError::Centralized { module },
            Mode::Distributed => ExportError::NoSuchModule { module, policies },
        });
    }
    let policy = &file.policies[module];
    if !(policy.beta.is_finite() && policy.theta.iter().all(|t| t.is_finite())) {
        return Err(ExportError::NotFinite { module });
    }
    let config = &file.config;
    let from = Provenance {
        source: format!("from {} (module {module})", comment_safe(source)),
        version: env!("CARGO_PKG_VERSION"),
        description: c::comment_lines(&format!(
            "{}, of a {} {} file ({} modules, seed {}); observation: {}; beta {}.",
            if policies == 1 {
                "The policy all modules share".to_string()
            } else {
                format!("Module {module}'s own policy")
            },
            mode_name(config.mode),
            learner_name(config.learner),
            config.modules,
            file.seed,
            observation::name(&policy.space),
            policy.beta
        )),
    };
    let no_learner = match (&policy.representation, config.learner) {
        (Representation::LogLinear { .. }, _) => Some(
            "the policy is log-linear (LLGAPS): its tables are exported, but the C \
             learner is tabular GAPS, which would not learn what LLGAPS does"
                .to_string(),
        ),
        (Representation::Tabular, Learner::Gaps) => None,
        (Representation::Tabular, other) => Some(format!(
            "the policy was learned by {}, not GAPS: its tables are exported, but \
             a GAPS learner would not go on learning what it did",
            learner_name(other)
        )),
    };
    let tables = PolicyTables::new(policy);
    let mut files = vec![CFile {
        name: "srmr_policy.h",
        text: policy_header::header(policy, &tables, &from),
    }];
    let learner_footprint = if no_learner.is_none() {
        let (h, c) = learner::files(policy, config, module, &from);
        files.push(CFile {
            name: "srmr_gaps.h",
            text: h,
        });
        files.push(CFile {
            name: "srmr_gaps.c",
            text: c,
        });
        Some(learner::footprint(policy, config))
    } else {
        None
    };
    files.push(CFile {
        name: "example.c",
        text: example::source(no_learner.is_none(), &from),
    });
    Ok(CExport {
        module,
        files,
        footprint: Footprint::new(policy.space.size(), learner_footprint),
        no_learner,
    })
}

/// A file name fit for a C comment: printable ASCII, and no `*` (which
/// could end the comment, or open one inside it).
fn comment_safe(name: &str) -> String {
    name.chars()
        .map(|c| match c {
            '*' => '?',
            c if c.is_ascii_graphic() || c == ' ' => c,
            _ => '?',
        })
        .collect()
}

fn learner_name(learner: Learner) -> &'static str {
    match learner {
        Learner::Gaps => "gaps",
        Learner::Llgaps => "llgaps",
        Learner::QLearning => "q-learning",
        Learner::Sarsa => "sarsa",
    }
}

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Centralized => "centralized",
        Mode::Distributed => "distributed",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_fit_in_comments() {
        assert_eq!(comment_safe("a*/b/*\n.json"), "a?/b/??.json");
    }
}
