//! Mutations of seed inputs: deletions, tokens of every format, numbers at
//! and past every limit, repeats, truncations and changed bytes.

use proptest::prelude::*;
use std::sync::OnceLock;

/// Numbers at and past every limit, and things that are almost numbers.
#[rustfmt::skip]
pub const NUMBERS: &[&str] = &[
    "0", "-1", "1", "2", "3", "4", "9", "15", "16", "255", "256", "-0", "0.5", "1.5", "-2.5",
    "1e6", "1e7", "1e300", "1e308", "1e309", "-1e309", "1e-320", "NaN", "inf", "-inf", "nan",
    "2147483647", "2147483648", "4294967295", "4294967296", "9007199254740993",
    "9223372036854775807", "9223372036854775808", "18446744073709551615",
    "18446744073709551616", "1000000", "1000001", "10000000", "10000001", "999999999999",
    "1099511627776", "1e400", "00", "01", "1_000", "0x10", "+1", "true", "\"1\"", "[]", "{}",
    "131072", "131073", "8192", "73728", "1179648", "1179649",
];

/// [`NUMBERS`] but the whole numbers from 17 to the limits of work (10
/// million steps or episodes): inputs that run commands take these, so that
/// every run is short or refused (a valid run at a limit takes minutes, as
/// it should).
pub fn cheap_numbers() -> &'static [&'static str] {
    static CHEAP: OnceLock<Vec<&'static str>> = OnceLock::new();
    CHEAP.get_or_init(|| {
        NUMBERS
            .iter()
            .copied()
            .filter(|n| {
                !n.parse::<u64>()
                    .is_ok_and(|v| (17..=10_000_000).contains(&v))
            })
            .collect()
    })
}

/// Pieces of every format srmr reads.
#[rustfmt::skip]
const TOKENS: &[&str] = &[
    "#", ".", "\n", "\r\n", " ", "\t", "[", "]", "{", "}", "\"", ",", ":", "=", "->", "//", "@",
    "?", "null", "true", "false", "é", "\u{feff}", "\0", "[[conditions]]", "[base]", "[quick]",
    "[[tests]]", "[alpha]", "[test]", "[[compare]]", "modules", "episodes", "steps", "trials",
    "runs", "policies", "theta", "config", "key", "\"Learn\"", "\"Controller\"", "-> NE", "-> NOP",
    "-> X", "# # #", "? @ ?", "\"kind\":\"log-linear\"", "\"masks\":[]", "mode = \"distributed\"",
    "learner = \"llgaps\"", "incremental = \"by-side\"", "observation = \"extended\"",
    "support = \"multi-hop\"", "prescreen = true", "partial_policy = true",
    "controller = \"hand\"", "view = \"rules\"", "curves = true", "keep_policies = true",
    "#####################", "\n\n\n",
];

#[derive(Clone, Debug)]
pub enum Edit {
    Delete { at: usize, len: usize },
    Insert { at: usize, token: usize },
    Number { nth: usize, number: usize },
    Repeat { at: usize, len: usize, times: usize },
    Truncate { at: usize },
    Byte { at: usize, value: u8 },
}

pub fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1usize..24).prop_map(|(at, len)| Edit::Delete { at, len }),
        (any::<usize>(), any::<usize>()).prop_map(|(at, token)| Edit::Insert { at, token }),
        (any::<usize>(), any::<usize>()).prop_map(|(nth, number)| Edit::Number { nth, number }),
        (any::<usize>(), 1usize..64, 1usize..40).prop_map(|(at, len, times)| Edit::Repeat {
            at,
            len,
            times
        }),
        any::<usize>().prop_map(|at| Edit::Truncate { at }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, value)| Edit::Byte { at, value }),
    ]
}

/// Where numbers start and end in `text`.
fn number_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        if text[i].is_ascii_digit() {
            let start = if i > 0 && text[i - 1] == b'-' {
                i - 1
            } else {
                i
            };
            let mut end = i;
            while end < text.len()
                && (text[end].is_ascii_alphanumeric() || b".+-_".contains(&text[end]))
            {
                end += 1;
            }
            spans.push((start, end));
            i = end;
        } else {
            i += 1;
        }
    }
    spans
}

pub fn mutate(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    mutate_with(seed, edits, NUMBERS)
}

pub fn mutate_with(seed: &[u8], edits: &[Edit], numbers: &[&str]) -> Vec<u8> {
    let mut t = seed.to_vec();
    for e in edits {
        let at = |p: usize, t: &Vec<u8>| p % (t.len() + 1);
        match *e {
            Edit::Delete { at: p, len } => {
                let a = at(p, &t);
                let b = (a + len).min(t.len());
                t.drain(a..b);
            }
            Edit::Insert { at: p, token } => {
                let a = at(p, &t);
                let tok = TOKENS[token % TOKENS.len()].as_bytes();
                t.splice(a..a, tok.iter().copied());
            }
            Edit::Number { nth, number } => {
                let spans = number_spans(&t);
                if !spans.is_empty() {
                    let (a, b) = spans[nth % spans.len()];
                    t.splice(a..b, numbers[number % numbers.len()].bytes());
                }
            }
            Edit::Repeat { at: p, len, times } => {
                let a = at(p, &t);
                let b = (a + len).min(t.len());
                let piece = t[a..b].to_vec();
                for _ in 0..times {
                    t.splice(b..b, piece.iter().copied());
                }
            }
            Edit::Truncate { at: p } => {
                let a = at(p, &t);
                t.truncate(a);
            }
            Edit::Byte { at: p, value } => {
                if !t.is_empty() {
                    let a = p % t.len();
                    t[a] = value;
                }
            }
        }
    }
    t
}

/// A seed from `seeds` with up to five edits.
pub fn mutated(seeds: &'static [Vec<u8>]) -> impl Strategy<Value = Vec<u8>> {
    (0..seeds.len(), prop::collection::vec(edit(), 0..6))
        .prop_map(move |(k, edits)| mutate(&seeds[k], &edits))
}

pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}
