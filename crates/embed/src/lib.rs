//! Learned srmr policies, and one module's GAPS learner, as dependency-free
//! C99 for a module's microcontroller (the paper's section 5: GAPS "is
//! simple enough to run on a microcontroller"; `docs/embedded.md`).
//!
//! - [`export`]: a [`PolicyFile`](srmr_learn::PolicyFile)'s policy (one
//!   module's, for a distributed file) to a [`CExport`]: the [`CFile`]s
//!   `srmr_policy.h` (greedy action and integer sampling thresholds per
//!   observation, `const` tables for flash), `srmr_gaps.h` and
//!   `srmr_gaps.c` (the learner, seeded from the learned parameters: it
//!   samples and updates exactly as srmr's distributed GAPS, bit for bit),
//!   and `example.c`; and its [`Footprint`] in flash and RAM.
//! - [`PolicyTables`] and [`thresholds`]: the tables, computed in Rust;
//!   [`DRAWS`], the range of the 32-bit number that samples them.
//! - [`ExportError`]: a file or module that cannot be exported.
//!
//! ```
//! use srmr_learn::{initial_policy, LearnConfig, Mode, PolicyFile};
//!
//! let config = LearnConfig { mode: Mode::Distributed, modules: 4, ..LearnConfig::default() }
//!     .resolve()
//!     .unwrap();
//! let mut rng = srmr_lattice::stream(7, 0);
//! let policies = (0..4).map(|_| initial_policy(&config, &mut rng)).collect();
//! let file = PolicyFile::new(config, 7, policies);
//! let exported = srmr_embed::export(&file, 2, "policy.json").unwrap();
//! let names: Vec<&str> = exported.files.iter().map(|f| f.name).collect();
//! assert_eq!(names, ["srmr_policy.h", "srmr_gaps.h", "srmr_gaps.c", "example.c"]);
//! assert_eq!(exported.footprint.policy_flash, 256 * 33);
//! assert_eq!(exported.footprint.learner.unwrap().ram(), 23_048);
//! assert!(srmr_embed::export(&file, 4, "policy.json").is_err());
//! ```

mod c;
mod error;
mod example;
mod export;
mod footprint;
mod learner;
mod observation;
mod policy_header;
mod tables;
mod template;

pub use error::ExportError;
pub use export::{export, CExport, CFile};
pub use footprint::{Footprint, LearnerFootprint};
pub use tables::{thresholds, PolicyTables, DRAWS};
