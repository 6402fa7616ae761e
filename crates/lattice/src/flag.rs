//! The command-line form of terrains and tasks: `NAME[:ITEM,...]`, each
//! item `KEY=VALUE` or a bare word (`step:height=2`, `shape:t.shape,absolute`).

use std::collections::BTreeMap;

pub(crate) struct Flag<'a> {
    pub name: &'a str,
    /// `KEY=VALUE` items, trimmed; a repeated key keeps its last value.
    pub pairs: BTreeMap<&'a str, &'a str>,
    /// Bare items, in order.
    pub words: Vec<&'a str>,
}

impl<'a> Flag<'a> {
    pub fn parse(text: &'a str) -> Flag<'a> {
        let (name, items) = text.split_once(':').unwrap_or((text, ""));
        let mut flag = Flag {
            name: name.trim(),
            pairs: BTreeMap::new(),
            words: Vec::new(),
        };
        for item in items.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            match item.split_once('=') {
                Some((k, v)) => {
                    flag.pairs.insert(k.trim(), v.trim());
                }
                None => flag.words.push(item),
            }
        }
        flag
    }
}
