//! Trial files of a results directory, for the tests that kill and resume
//! sweeps (`#[path]`-included: no allocator cap, unlike `common`).

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::Path;

/// Names of the whole trial files in `dir/trials` (not the temporary files
/// of trials being written).
fn whole(dir: &Path) -> Vec<std::path::PathBuf> {
    std::fs::read_dir(dir.join("trials")).map_or(Vec::new(), |d| {
        d.map(|e| e.unwrap().path())
            .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with(".tmp"))
            .collect()
    })
}

/// Every whole trial file's results, without the wall time (which differs between runs).
pub fn results(dir: &Path) -> BTreeMap<String, serde_json::Value> {
    whole(dir)
        .into_iter()
        .map(|path| {
            let mut v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            v.as_object_mut().unwrap().remove("wall_seconds");
            (path.file_name().unwrap().to_string_lossy().into_owned(), v)
        })
        .collect()
}

/// Waits (a minute at most) until `n` whole trial files are in `dir`; how many there are.
pub fn wait_for_trials(dir: &Path, n: usize) -> usize {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while whole(dir).len() < n && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    whole(dir).len()
}
