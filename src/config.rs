//! Reading a learning config: the TOML file, then `--set` and flag
//! overrides, each error naming the key (and the line, for the file).

use anyhow::{anyhow, bail, Result};
use srmr_learn::LearnConfig;
use std::path::Path;
use toml::{Table, Value};

/// The config file (if any) with `overrides` (`key=value`, TOML values;
/// a bare word is taken as a string) applied on top.
pub fn load(path: Option<&Path>, overrides: &[(String, String)]) -> Result<LearnConfig> {
    let (name, text) = read(path)?;
    load_text(path, &name, &text, overrides)
}

fn read(path: Option<&Path>) -> Result<(String, String)> {
    Ok(match path {
        Some(p) => (
            p.display().to_string(),
            srmr_lattice::InputError::read(p, srmr_lattice::limits::MAX_TEXT_BYTES)?,
        ),
        None => ("(no config file)".to_string(), String::new()),
    })
}

/// A config file with tables of its own besides the learning config's
/// (`[adapt]`, `[[change]]`): the learning config as [`load`] reads it,
/// and the text of those tables alone, each part keeping the file's line
/// numbers (the other lines blank).
pub fn load_with_sections(
    path: &Path,
    overrides: &[(String, String)],
    sections: &[&str],
) -> Result<(LearnConfig, String)> {
    let (name, text) = read(Some(path))?;
    toml::from_str::<Table>(&text).map_err(|e| located(&name, &text, &e))?;
    let (mut learn, mut own) = (String::new(), String::new());
    let mut inside = false;
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            let header = t
                .trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim();
            inside = sections.contains(&header.split('.').next().unwrap_or(""));
        }
        let (to, blank) = if inside {
            (&mut own, &mut learn)
        } else {
            (&mut learn, &mut own)
        };
        to.push_str(line);
        to.push('\n');
        blank.push('\n');
    }
    let stripped: Table = toml::from_str(&learn).map_err(|e| located(&name, &learn, &e))?;
    if let Some(s) = sections.iter().find(|s| stripped.contains_key(**s)) {
        bail!("{name}: write `{s}` as a table (`[{s}]` or `[[{s}]]` on a line of its own)");
    }
    Ok((load_text(Some(path), &name, &learn, overrides)?, own))
}

fn load_text(
    path: Option<&Path>,
    name: &str,
    text: &str,
    overrides: &[(String, String)],
) -> Result<LearnConfig> {
    let (name, text) = (name.to_string(), text.to_string());
    // The file alone first, so that its errors carry its line numbers.
    let mut table: Table = toml::from_str(&text).map_err(|e| located(&name, &text, &e))?;
    let names_file = |t: &Table, key: &str| t.get(key).and_then(|w| w.get("file")).is_some();
    if !names_file(&table, "world") && !names_file(&table, "task") {
        toml::from_str::<LearnConfig>(&text).map_err(|e| located(&name, &text, &e))?;
    }
    for (key, value) in overrides {
        // Config keys are at most two deep (`test.steps`); a deeper one is
        // unknown, and refused before it nests tables.
        if key.split('.').count() > 2 || key.split('.').any(|k| k.trim().is_empty()) {
            bail!("--set {}: no such config key", brief(key));
        }
        let parsed: Value = toml::from_str::<Table>(&format!("v = {value}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| Value::String(value.clone()));
        set(&mut table, key, parsed);
    }
    let base = path.and_then(Path::parent).unwrap_or(Path::new("."));
    crate::world::inline_files(&mut table, base).map_err(|e| anyhow!("{name}: {e:#}"))?;
    srmr_learn::complete_schedules(&mut table);
    let config: LearnConfig =
        Value::Table(table.clone())
            .try_into()
            .map_err(|e: toml::de::Error| {
                anyhow!(
                    "in the overrides ({}): {}",
                    describe(overrides),
                    e.message()
                )
            })?;
    config.resolve().map_err(|e| {
        let at = line_of(&text, &e.key).filter(|_| !overrides.iter().any(|(k, _)| *k == e.key));
        match at {
            Some(line) => anyhow!("{name}:{line}: {e}"),
            None => anyhow!("{e}"),
        }
    })
}

fn describe(overrides: &[(String, String)]) -> String {
    overrides
        .iter()
        .map(|(k, v)| format!("{}={}", brief(k), brief(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `s`, or its first 40 characters and an ellipsis.
fn brief(s: &str) -> String {
    match s.char_indices().nth(40) {
        Some((at, _)) => format!("{}…", &s[..at]),
        None => s.to_string(),
    }
}

/// Sets a possibly dotted key (`test.steps`).
fn set(table: &mut Table, key: &str, value: Value) {
    match key.split_once('.') {
        Some((head, rest)) => {
            let inner = table
                .entry(head)
                .or_insert_with(|| Value::Table(Table::new()));
            if !inner.is_table() {
                *inner = Value::Table(Table::new());
            }
            set(inner.as_table_mut().expect("a table"), rest, value);
        }
        None => {
            table.insert(key.to_string(), value);
        }
    }
}

/// `--set KEY=VALUE` arguments as (key, value) pairs.
pub fn sets(args: &[String]) -> Result<Vec<(String, String)>> {
    args.iter()
        .map(|s| {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| anyhow!("--set {s}: expected KEY=VALUE"))?;
            Ok((k.trim().to_string(), v.trim().to_string()))
        })
        .collect()
}

/// `file:line: message (key `k`)` for a TOML error with a span.
pub fn located(name: &str, text: &str, e: &toml::de::Error) -> anyhow::Error {
    let line = e.span().map_or(1, |s| {
        text[..s.start.min(text.len())].matches('\n').count() + 1
    });
    let key = text.lines().nth(line - 1).and_then(|l| {
        let l = l.trim();
        match l.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            Some(header) => Some(header.trim().to_string()),
            None => l.split_once('=').map(|(k, _)| k.trim().to_string()),
        }
    });
    let message = e.message().trim_end_matches('\n');
    match key {
        Some(k) if !message.contains(&k) => anyhow!("{name}:{line}: `{k}`: {message}"),
        _ => anyhow!("{name}:{line}: {message}"),
    }
}

/// The line where a (possibly dotted) key is set in TOML text.
fn line_of(text: &str, key: &str) -> Option<usize> {
    let last = key.rsplit('.').next().unwrap_or(key);
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(last)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
                || l.strip_prefix(key)
                    .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}
