//! `srmr_policy.h`: the greedy action and sampling thresholds of every
//! observation, as `const` tables.

use crate::c;
use crate::export::Provenance;
use crate::observation;
use crate::tables::PolicyTables;
use crate::template::fill;
use srmr_learn::Policy;

const TEMPLATE: &str = include_str!("../c/srmr_policy.h");

pub fn header(policy: &Policy, tables: &PolicyTables, from: &Provenance) -> String {
    let greedy: Vec<String> = tables.greedy.iter().map(u8::to_string).collect();
    let (mut greedy_rows, mut threshold_rows) = (String::new(), String::new());
    c::list(&mut greedy_rows, &greedy, 32);
    c::rows(&mut threshold_rows, &tables.thresholds, |t| {
        t.iter().map(|v| format!("{v}u")).collect()
    });
    let size = policy.space.size();
    fill(
        TEMPLATE,
        &[
            ("SOURCE", &from.source),
            ("VERSION", from.version),
            ("DESCRIPTION", &from.description),
            ("FLASH", &c::grouped(size * 33)),
            ("BITS", &observation::bit_order(&policy.space)),
            ("OBSERVATIONS", &size.to_string()),
            ("DEFINES", &observation::defines(&policy.space)),
            ("GREEDY", &greedy_rows),
            ("THRESHOLDS", &threshold_rows),
        ],
    )
}
