//! Why a policy file cannot be exported.

use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum ExportError {
    /// The file does not pass [`PolicyFile::check`](srmr_learn::PolicyFile::check).
    #[error("not a whole policy file: {0}")]
    Invalid(String),
    #[error("module {module}: the file has one policy per module, modules 0 to {}", .policies - 1)]
    NoSuchModule { module: usize, policies: usize },
    #[error("module {module}: a centralized policy file has one policy, module 0")]
    Centralized { module: usize },
    /// Only from files built in code: JSON has no infinities.
    #[error("policy {module}: a parameter or beta is not a finite number")]
    NotFinite { module: usize },
}
