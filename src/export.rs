//! `srmr export`: a learned policy (and one module's GAPS learner) as C99
//! files for the robot (`docs/embedded.md`).

use crate::cli::ExportArgs;
use anyhow::{anyhow, bail, Context, Result};
use srmr_lab::files::{check_distinct, commit_all, Output};
use srmr_learn::PolicyFile;
use std::io::Write;
use std::path::{Path, PathBuf};

pub fn run(args: &ExportArgs, out: &mut dyn Write) -> Result<()> {
    let file = PolicyFile::read(&args.policy)?;
    let name = args.policy.display().to_string();
    let exported =
        srmr_embed::export(&file, args.module, &name).map_err(|e| anyhow!("{name}: {e}"))?;
    let dir = &args.dir;
    if dir.exists() && !dir.is_dir() {
        bail!("{}: exists and is not a folder", dir.display());
    }
    let made = make_folder(dir)?;
    let written = write_all(dir, &exported);
    if written.is_err() {
        // A failed run leaves no folder behind either.
        for d in &made {
            let _ = std::fs::remove_dir(d);
        }
    }
    let written = written?;
    writeln!(
        out,
        "wrote {}: module {}'s policy of {name}",
        written.join(", "),
        exported.module
    )?;
    writeln!(out, "{}", exported.footprint)?;
    match &exported.no_learner {
        None => writeln!(
            out,
            "build: cc -std=c99 -O2 -ffp-contract=off example.c srmr_gaps.c (in {})",
            dir.display()
        )?,
        Some(why) => {
            writeln!(out, "no learner: {why}")?;
            for stale in ["srmr_gaps.h", "srmr_gaps.c"] {
                if dir.join(stale).exists() {
                    writeln!(
                        out,
                        "note: {} is an earlier export's, left as it was",
                        dir.join(stale).display()
                    )?;
                }
            }
        }
    }
    Ok(())
}

/// Makes `dir` and its missing parents; the folders it made, deepest first.
fn make_folder(dir: &Path) -> Result<Vec<PathBuf>> {
    let missing: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
        .map(Path::to_path_buf)
        .collect();
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot make the folder", dir.display()))?;
    Ok(missing)
}

/// Writes every file atomically, all or none; their paths.
fn write_all(dir: &Path, exported: &srmr_embed::CExport) -> Result<Vec<String>> {
    let paths: Vec<PathBuf> = exported.files.iter().map(|f| dir.join(f.name)).collect();
    let labelled: Vec<(&str, &Path)> = exported
        .files
        .iter()
        .zip(&paths)
        .map(|(f, p)| (f.name, p.as_path()))
        .collect();
    check_distinct(&labelled)?;
    // Every file is checked and opened before any is written.
    let mut outputs = paths
        .iter()
        .map(|p| Output::create(p))
        .collect::<Result<Vec<_>, _>>()?;
    for (output, f) in outputs.iter_mut().zip(&exported.files) {
        output.write(f.text.as_bytes())?;
    }
    commit_all(outputs)?;
    Ok(paths.iter().map(|p| p.display().to_string()).collect())
}
