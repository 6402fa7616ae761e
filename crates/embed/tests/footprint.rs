//! The flash and RAM figures srmr-embed computes from its tables, against
//! `size` (binutils) of the objects `cc -Os -c` makes.

mod common;

use srmr_embed::export;
use srmr_learn::{initial_policy, LearnConfig, Mode, PolicyFile, SupportKind};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// Bytes per section of an object, from `size -A`.
fn sections(object: &Path) -> BTreeMap<String, usize> {
    let out = Command::new("size").arg("-A").arg(object).output();
    let out = out.unwrap_or_else(|e| {
        panic!("these tests measure the exported C with `size` (binutils, in build-essential): {e}")
    });
    assert!(out.status.success(), "size -A {}", object.display());
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|line| {
            let mut words = line.split_whitespace();
            let (name, bytes) = (words.next()?, words.next()?.parse().ok()?);
            name.starts_with('.').then(|| (name.to_string(), bytes))
        })
        .collect()
}

fn starting(sections: &BTreeMap<String, usize>, prefix: &str) -> usize {
    sections
        .iter()
        .filter(|(name, _)| name.starts_with(prefix))
        .map(|(_, bytes)| bytes)
        .sum()
}

fn measured(config: LearnConfig) {
    let config = LearnConfig {
        mode: Mode::Distributed,
        modules: 3,
        ..config
    }
    .resolve()
    .unwrap();
    let mut rng = srmr_lattice::stream(1, 0);
    let policies = (0..3).map(|_| initial_policy(&config, &mut rng)).collect();
    let exported = export(&PolicyFile::new(config, 1, policies), 1, "size.json").unwrap();
    let dir = common::folder();
    common::write(dir.path(), &exported);
    let mut flags: Vec<&str> = common::STRICT.to_vec();
    flags.retain(|&f| f != "-O2");
    flags.extend(["-Os", "-c", "srmr_gaps.c", "example.c"]);
    common::compile(dir.path(), &flags);
    let (gaps, example) = (
        sections(&dir.path().join("srmr_gaps.o")),
        sections(&dir.path().join("example.o")),
    );
    let figures = exported.footprint;
    let learner = figures.learner.unwrap();
    // The example keeps its learner in .bss: exactly sizeof(srmr_gaps).
    assert_eq!(starting(&example, ".bss"), learner.ram(), "RAM");
    // Its read-only data are the policy tables and its format strings.
    let tables = starting(&example, ".rodata");
    assert!(
        (figures.policy_flash..figures.policy_flash + 512).contains(&tables),
        "policy tables: computed {}, .rodata {tables}",
        figures.policy_flash
    );
    // The learner's: its tables and a few floating-point constants.
    let rodata = starting(&gaps, ".rodata");
    assert!(
        (learner.flash()..learner.flash() + 256).contains(&rodata),
        "learner tables: computed {}, .rodata {rodata}",
        learner.flash()
    );
    let code = starting(&gaps, ".text");
    assert!(code < 2048, "learner code: {code} bytes");
    assert_eq!(starting(&gaps, ".data") + starting(&gaps, ".bss"), 0);
    println!(
        "{} observations: policy tables {} B (.rodata {tables}); learner flash {} B \
         (.rodata {rodata}) + code {code} B; RAM {} B (.bss {})",
        figures.observations,
        figures.policy_flash,
        learner.flash(),
        learner.ram(),
        starting(&example, ".bss"),
    );
}

#[test]
fn moore() {
    measured(LearnConfig::default());
}

#[test]
fn pre_screened_with_the_support_bit() {
    measured(LearnConfig {
        prescreen: true,
        support: SupportKind::OneHop,
        ..LearnConfig::default()
    });
}
