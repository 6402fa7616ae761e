//! `srmr_gaps.h` and `srmr_gaps.c`: one module's tabular GAPS learner,
//! seeded from the learned parameters.

use crate::c::{self, hex};
use crate::export::Provenance;
use crate::footprint::LearnerFootprint;
use crate::observation;
use crate::template::fill;
use srmr_lattice::TurnOrder;
use srmr_learn::{LearnConfig, Policy, Schedule};

const HEADER: &str = include_str!("../c/srmr_gaps.h");
const SOURCE: &str = include_str!("../c/srmr_gaps.c");

// The constants of srmr's `exp`, so that C and Rust give the same bits.
use srmr_learn::exp::{INV_FACTORIAL, LN2_HI, LN2_LO, LOG2_E, MIN, SHIFT};

/// The most turns one module takes in an episode of `config`.
fn turns(config: &LearnConfig) -> u64 {
    let steps = config.steps as u64;
    match config.order {
        // n draws with replacement a step: one module may take them all.
        TurnOrder::Random => steps.saturating_mul(config.modules as u64),
        TurnOrder::Shuffled | TurnOrder::Fixed => steps,
    }
}

/// How the learner takes memory: counts as `uint16_t` when an episode of
/// the file cannot overflow them.
pub fn footprint(policy: &Policy, config: &LearnConfig) -> LearnerFootprint {
    let count_bytes = if turns(config) <= u16::MAX as u64 {
        2
    } else {
        4
    };
    LearnerFootprint::new(policy.space.size(), policy.space.prescreen, count_bytes)
}

/// `(srmr_gaps.h, srmr_gaps.c)`.
pub fn files(
    policy: &Policy,
    config: &LearnConfig,
    module: usize,
    from: &Provenance,
) -> (String, String) {
    let size = policy.space.size();
    let memory = footprint(policy, config);
    let (count_t, count_max) = if memory.count_bytes == 2 {
        ("uint16_t", "65535")
    } else {
        ("uint32_t", "4294967295")
    };
    let header = fill(
        HEADER,
        &[
            ("SOURCE", &from.source),
            ("VERSION", from.version),
            ("RAM", &c::grouped(memory.ram())),
            ("OBSERVATIONS", &size.to_string()),
            ("FINAL_BETA", &hex(policy.beta)),
            ("TRAINED", &config.total_episodes().to_string()),
            ("COUNT_MAX", count_max),
            ("TURNS", &turns(config).to_string()),
            ("COUNT_T", count_t),
            ("MODULE", &module.to_string()),
        ],
    );
    let support_bit = match policy.space.support {
        Some(_) => observation::base_bits(&policy.space).to_string(),
        None => "-1".into(),
    };
    let mut theta0 = String::new();
    let rows: Vec<&[f64]> = policy.theta.chunks(9).collect();
    c::rows(&mut theta0, &rows, |row| {
        row.iter().map(|&v| hex(v)).collect()
    });
    let source = fill(
        SOURCE,
        &[
            ("SOURCE", &from.source),
            ("VERSION", from.version),
            ("SUPPORT_BIT", &support_bit),
            ("PRESCREEN", if policy.space.prescreen { "1" } else { "0" }),
            ("ALPHA", &schedule(&config.alpha())),
            ("BETA", &schedule(&config.beta())),
            ("PRESCREEN_TABLE", &prescreen_table(policy)),
            ("THETA0", &theta0),
            ("EXP_CONSTANTS", &exp_constants()),
        ],
    );
    (header, source)
}

fn schedule(s: &Schedule) -> String {
    format!("{}, {}, {}ull", hex(s.start), hex(s.end), s.episodes)
}

/// `srmr_prescreened[m]`: the allowed actions (bit `a` for action `a`) of
/// Moore bits `m`, when the space pre-screens.
fn prescreen_table(policy: &Policy) -> String {
    if !policy.space.prescreen {
        return String::new();
    }
    // Below 256 the support bit (8 or more) is clear.
    let sets: Vec<String> = (0..256)
        .map(|m| format!("{:#05x}", policy.space.allowed(m).bits()))
        .collect();
    let mut out = String::from(
        "/* The pre-screened actions of the Moore bits, bit a for action a. */\n\
         static const uint16_t srmr_prescreened[256] = {\n",
    );
    c::list(&mut out, &sets, 16);
    out + "};\n"
}

fn exp_constants() -> String {
    let named = [
        ("SRMR_LOG2_E", LOG2_E),
        ("SRMR_LN2_HI", LN2_HI),
        ("SRMR_LN2_LO", LN2_LO),
        ("SRMR_SHIFT", SHIFT),
        ("SRMR_EXP_MIN", MIN),
    ];
    let mut out = String::from(
        "/* srmr's constants, bit for bit: log2(e); ln 2 split so that k ln2_hi is\n \
         * exact for |k| < 2^11; 1.5 * 2^52, which rounds to an integer when\n \
         * added; below -708, e^x is taken as zero; 1/n! for n = 0..13. */\n",
    );
    for (name, value) in named {
        out += &format!("#define {name} ({})\n", hex(value));
    }
    let coefficients: Vec<String> = INV_FACTORIAL.iter().map(|&v| hex(v)).collect();
    out += "static const double srmr_inv_factorial[14] = {\n";
    c::list(&mut out, &coefficients, 3);
    out + "};\n"
}
