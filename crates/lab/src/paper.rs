//! The paper's own numbers (`experiments/paper-results.toml`), looked up by
//! references such as `table2.rows.gaps.0`.

use toml::Value;

/// A number the paper reports: a mean with a standard error or deviation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reported {
    pub mean: f64,
    /// Standard error (tables) or standard deviation (section 4.2.2).
    pub spread: f64,
}

pub struct PaperResults(Value);

impl PaperResults {
    /// No numbers (a sweep of one's own).
    pub fn none() -> PaperResults {
        PaperResults(Value::Table(toml::Table::new()))
    }

    pub fn parse(text: &str) -> Result<PaperResults, String> {
        toml::from_str(text)
            .map(PaperResults)
            .map_err(|e| e.to_string())
    }

    /// The value at a dotted reference; `None` where the paper has no number.
    pub fn get(&self, reference: &str) -> Option<Reported> {
        let mut v = &self.0;
        for part in reference.split('.') {
            v = match part.parse::<usize>() {
                Ok(i) => v.as_array()?.get(i)?,
                Err(_) => v.get(part)?,
            };
        }
        let num = |v: &Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
        match v {
            Value::Array(a) if a.len() == 2 => Some(Reported {
                mean: num(&a[0])?,
                spread: num(&a[1])?,
            }),
            Value::Table(t) => Some(Reported {
                mean: num(t.get("mean")?)?,
                spread: num(t.get("sd")?)?,
            }),
            _ => None,
        }
    }
}
