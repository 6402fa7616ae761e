//! Errors in files people write (shapes, rule sets, configs): where, and what.

use std::fmt;
use std::path::Path;

/// A problem at a line of an input file, shown as `file:line: problem`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    pub file: String,
    /// 1-based line number.
    pub line: usize,
    pub problem: String,
}

impl InputError {
    pub fn new(file: impl Into<String>, line: usize, problem: impl Into<String>) -> InputError {
        InputError {
            file: file.into(),
            line,
            problem: problem.into(),
        }
    }

    /// Reads a whole text file of at most `limit` bytes (one of the
    /// [`limits`](crate::limits)), or says why it cannot be read. A larger
    /// file is refused before it is read, and a stream that turns out
    /// larger (a pipe, a device) as soon as it passes the limit.
    pub fn read(path: &Path, limit: u64) -> Result<String, InputError> {
        use std::io::Read;
        let error = |problem: String| InputError::new(path.display().to_string(), 1, problem);
        let too_large = || {
            error(format!(
                "the file is larger than {} ({limit} bytes), the most srmr reads of this kind",
                human_bytes(limit)
            ))
        };
        let cannot = |e: std::io::Error| error(format!("cannot read the file: {e}"));
        let file = std::fs::File::open(path).map_err(cannot)?;
        let meta = file.metadata().map_err(cannot)?;
        if meta.is_dir() {
            return Err(error("is a directory, not a file".into()));
        }
        if meta.len() > limit {
            return Err(too_large());
        }
        let mut bytes = Vec::with_capacity(meta.len() as usize);
        file.take(limit + 1)
            .read_to_end(&mut bytes)
            .map_err(cannot)?;
        if bytes.len() as u64 > limit {
            return Err(too_large());
        }
        String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
            InputError::new(
                path.display().to_string(),
                line,
                "not UTF-8 text (a byte that is not part of a UTF-8 character)",
            )
        })
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.file, self.line, self.problem)
    }
}

impl std::error::Error for InputError {}

/// `1 MiB`, `96 MiB`, ... for a limit in bytes.
fn human_bytes(bytes: u64) -> String {
    if bytes >= 1 << 20 && bytes.is_multiple_of(1 << 20) {
        format!("{} MiB", bytes >> 20)
    } else {
        format!("{bytes} bytes")
    }
}
