//! `example.c`: a host program that shows the exported API in use.

use crate::export::Provenance;
use crate::template::fill;

const TEMPLATE: &str = include_str!("../c/example.c");

pub fn source(learner: bool, from: &Provenance) -> String {
    fill(
        TEMPLATE,
        &[
            ("SOURCE", &from.source),
            (
                "AND_LEARNER",
                if learner { " and its GAPS learner" } else { "" },
            ),
            ("GAPS_C", if learner { " srmr_gaps.c" } else { "" }),
            ("LEARNER", if learner { "1" } else { "0" }),
        ],
    )
}
