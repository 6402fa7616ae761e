//! Rule sets: readable local controllers over the 3×3 neighbourhood.
//!
//! A rule is a 3×3 pattern, North row on top, with the action after `->` on
//! its middle line:
//!
//! ```text
//! // climb the rear face
//! ? . #
//! . @ #  -> N
//! ? ? ?
//! ```
//!
//! `#` is a module, `.` an empty cell, `?` either, and `@` the module itself
//! (the centre). Spaces between cells are optional; `//` starts a comment;
//! blank lines separate rules. Rules are tried from the top: the first whose
//! pattern matches the module's Moore observation decides. When none
//! matches, the module does NOP.
//!
//! A pattern is matched against the observation, in which a corner reads
//! as empty when both face cells beside it are empty; a rule that asks for
//! such a corner to be occupied could never match and is refused.

use rand::Rng;
use srmr_lattice::{Action, Controller, InputError, Neighbourhood, Observation, Turn};
use std::fmt::Write as _;
use std::path::Path;

/// One cell of a pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellPattern {
    Occupied,
    Empty,
    Any,
}

/// A 3×3 pattern and the action it calls for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rule {
    /// Cell patterns for positions 1..=8 (N, NE, E, SE, S, SW, W, NW).
    pub cells: [CellPattern; 8],
    pub action: Action,
    /// Line of the rule's first pattern row in its file.
    pub line: usize,
    /// The comment just above the rule, if any.
    pub comment: Option<String>,
}

impl Rule {
    /// Bits that must be set, and bits that must be clear.
    fn masks(&self) -> (u8, u8) {
        self.cells
            .iter()
            .enumerate()
            .fold((0, 0), |(set, clear), (k, c)| match c {
                CellPattern::Occupied => (set | 1 << k, clear),
                CellPattern::Empty => (set, clear | 1 << k),
                CellPattern::Any => (set, clear),
            })
    }

    pub fn matches(&self, obs: Observation) -> bool {
        let (set, clear) = self.masks();
        obs.bits() & set == set && obs.bits() & clear == 0
    }
}

/// An ordered list of rules, compiled to a table over the 256 observations.
#[derive(Clone, Debug)]
pub struct RuleSet {
    rules: Vec<Rule>,
    table: [Action; 256],
}

/// Pattern rows, top first, as (row, column) → position 1..=8 (0 = centre).
const LAYOUT: [[usize; 3]; 3] = [[8, 1, 2], [7, 0, 3], [6, 5, 4]];

impl RuleSet {
    pub fn new(rules: Vec<Rule>) -> RuleSet {
        let mut table = [Action::Nop; 256];
        for (bits, slot) in table.iter_mut().enumerate() {
            let obs = Observation::from_bits(bits as u8);
            if let Some(rule) = rules.iter().find(|r| r.matches(obs)) {
                *slot = rule.action;
            }
        }
        RuleSet { rules, table }
    }

    /// Reads a rule file.
    pub fn read(path: &Path) -> Result<RuleSet, InputError> {
        RuleSet::parse(
            &InputError::read(path, srmr_lattice::limits::MAX_TEXT_BYTES)?,
            &path.display().to_string(),
        )
    }

    /// Parses rule text; `file` names the source in errors.
    pub fn parse(text: &str, file: &str) -> Result<RuleSet, InputError> {
        let err = |line: usize, problem: String| InputError::new(file, line, problem);
        let mut rules = Vec::new();
        let mut rows: Vec<(usize, String)> = Vec::new();
        let mut action: Option<Action> = None;
        let mut comment: Option<String> = None;
        let mut pending_comment: Option<String> = None;
        let lines: Vec<&str> = text.lines().collect();
        for (i, raw) in lines
            .iter()
            .enumerate()
            .chain(std::iter::once((lines.len(), &"")))
        {
            let number = i + 1;
            // A blank line after the last one closes a rule left open.
            let (body, note) = match raw.find("//") {
                Some(at) => (&raw[..at], Some(raw[at + 2..].trim().to_string())),
                None => (&raw[..], None),
            };
            if body.trim().is_empty() {
                if !rows.is_empty() {
                    return Err(err(
                        rows[0].0,
                        format!("this rule has {} pattern rows; it needs 3", rows.len()),
                    ));
                }
                if let Some(note) = note.filter(|n| !n.is_empty()) {
                    pending_comment = Some(note);
                }
                continue;
            }
            let (pattern, arrow) = match body.split_once("->") {
                Some((p, a)) => (p, Some(a.trim())),
                None => (body, None),
            };
            let pattern: String = pattern.chars().filter(|c| !c.is_whitespace()).collect();
            if pattern.chars().count() != 3 {
                return Err(err(
                    number,
                    format!(
                        "a pattern row has 3 cells, this one has {}: `{}`",
                        pattern.chars().count(),
                        pattern
                    ),
                ));
            }
            if let Some(bad) = pattern.chars().find(|c| !"#.?@".contains(*c)) {
                return Err(err(number, format!("unexpected character {bad:?} (use `#` module, `.` empty, `?` either, `@` the module)")));
            }
            if rows.is_empty() {
                comment = pending_comment.take();
            }
            if let Some(name) = arrow {
                if rows.len() != 1 {
                    return Err(err(
                        number,
                        "the action `-> NAME` goes on the middle row of the pattern".into(),
                    ));
                }
                action = Some(Action::from_name(name).ok_or_else(|| {
                    err(
                        number,
                        format!(
                            "unknown action `{name}` (expected NOP, N, NE, E, SE, S, SW, W or NW)"
                        ),
                    )
                })?);
            }
            rows.push((number, pattern));
            if rows.len() == 3 {
                let action = action.take().ok_or_else(|| {
                    err(rows[1].0, "missing `-> ACTION` on the middle row".into())
                })?;
                rules.push(build_rule(&rows, action, comment.take(), file)?);
                rows.clear();
            }
        }
        Ok(RuleSet::new(rules))
    }

    pub fn rules(&self) -> &[Rule] {
        &self.rules
    }

    /// The action for an observation.
    #[inline]
    pub fn action(&self, obs: Observation) -> Action {
        self.table[obs.index()]
    }

    /// The rule file text for these rules (parses back to the same rules).
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        for (k, rule) in self.rules.iter().enumerate() {
            if k > 0 {
                out.push('\n');
            }
            if let Some(c) = &rule.comment {
                let _ = writeln!(out, "// {c}");
            }
            for (r, row) in LAYOUT.iter().enumerate() {
                let cells: Vec<String> = row
                    .iter()
                    .map(|&pos| match pos {
                        0 => "@".to_string(),
                        p => match rule.cells[p - 1] {
                            CellPattern::Occupied => "#".into(),
                            CellPattern::Empty => ".".into(),
                            CellPattern::Any => "?".into(),
                        },
                    })
                    .collect();
                let _ = write!(out, "{}", cells.join(" "));
                if r == 1 {
                    let _ = write!(out, "  -> {}", rule.action);
                }
                out.push('\n');
            }
        }
        out
    }
}

fn build_rule(
    rows: &[(usize, String)],
    action: Action,
    comment: Option<String>,
    file: &str,
) -> Result<Rule, InputError> {
    let mut cells = [CellPattern::Any; 8];
    for (r, (line, text)) in rows.iter().enumerate() {
        for (c, ch) in text.chars().enumerate() {
            let pos = LAYOUT[r][c];
            match (pos, ch) {
                (0, '@') => {}
                (0, other) => {
                    return Err(InputError::new(
                        file,
                        *line,
                        format!("the centre of a pattern is the module itself, `@`, not {other:?}"),
                    ))
                }
                (_, '@') => return Err(InputError::new(file, *line, "`@` marks the centre only")),
                (p, '#') => cells[p - 1] = CellPattern::Occupied,
                (p, '.') => cells[p - 1] = CellPattern::Empty,
                (p, _) => cells[p - 1] = CellPattern::Any,
            }
        }
    }
    let rule = Rule {
        cells,
        action,
        line: rows[0].0,
        comment,
    };
    if !(0..=255u8).any(|b| rule.matches(Observation::from_bits(b))) {
        return Err(InputError::new(
            file,
            rows[0].0,
            "this rule can never match: a module reads a corner as empty when both face cells beside it are empty",
        ));
    }
    Ok(rule)
}

impl Controller for RuleSet {
    #[inline]
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, _rng: &mut R) -> Action {
        self.action(turn.observation())
    }
}

/// The pattern of an observation, for drawing rules people read.
pub fn pattern_of(n: Neighbourhood) -> [CellPattern; 8] {
    std::array::from_fn(|k| {
        if n.0 & (1 << k) != 0 {
            CellPattern::Occupied
        } else {
            CellPattern::Empty
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLIMB: &str = "// climb\n? . #\n. @ #  -> N\n? ? ?\n";

    #[test]
    fn parses_and_matches() {
        let rules = RuleSet::parse(CLIMB, "t").unwrap();
        assert_eq!(rules.rules().len(), 1);
        assert_eq!(rules.rules()[0].comment.as_deref(), Some("climb"));
        let obs = Observation::from_neighbourhood(Neighbourhood::of(&[Action::E, Action::NE]));
        assert_eq!(rules.action(obs), Action::N);
        let obs = Observation::from_neighbourhood(Neighbourhood::of(&[Action::E]));
        assert_eq!(rules.action(obs), Action::Nop);
    }

    #[test]
    fn round_trips_through_text() {
        let rules = RuleSet::parse(CLIMB, "t").unwrap();
        let again = RuleSet::parse(&rules.to_text(), "t").unwrap();
        assert_eq!(rules.rules()[0].cells, again.rules()[0].cells);
        assert_eq!(again.to_text(), rules.to_text());
    }

    #[test]
    fn errors_name_the_line() {
        let e = |t: &str| RuleSet::parse(t, "r.rules").unwrap_err();
        assert_eq!(e("? . #\n. @ #  -> UP\n? ? ?\n").line, 2);
        assert!(e("? . #\n. @ #  -> UP\n? ? ?\n")
            .problem
            .contains("unknown action"));
        assert_eq!(e("? . #\n. @ #\n? ? ?\n").line, 2);
        assert_eq!(e("? . #\n. @ # -> N\n").line, 1);
        assert_eq!(e("? x #\n. @ # -> N\n? ? ?\n").line, 1);
        assert_eq!(e("? . #\n. # # -> N\n? ? ?\n").line, 2);
        assert_eq!(e("? . #\n. @ # # -> N\n? ? ?\n").line, 2);
        assert_eq!(e("# . .\n. @ .  -> N\n? ? ?\n").line, 1);
        assert_eq!(e("? . #\n. @ # -> N\n? ? ?\n? ? ?\n").line, 4);
    }
}
