//! Shared by the robustness and fuzzing tests: srmr run in process, an
//! allocator that refuses to let the process hold more than 1 GiB, and a
//! watchdog for runs that take too long.

#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering::SeqCst};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Temporary directories in memory (`/dev/shm`) where the machine has one
/// that takes them: thousands of fuzzing cases each make and remove a
/// directory tree, which costs a disk file system as much as the case.
pub fn scratch_in_memory() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let shm = Path::new("/dev/shm");
        if tempfile::Builder::new().tempdir_in(shm).is_ok() {
            let _ = tempfile::env::override_temp_dir(shm);
        }
    });
}

/// The most the test process may hold: the issue's "no input makes srmr
/// allocate more than 1 GiB before it refuses it".
pub const CAP: usize = 1 << 30;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

/// Counts the bytes the process holds; an allocation that would take it
/// past [`CAP`] is refused (the process then aborts), after saying which
/// case asked for it.
pub struct Counting;

fn take(size: usize) -> bool {
    let now = CURRENT.fetch_add(size, SeqCst) + size;
    if now > CAP {
        CURRENT.fetch_sub(size, SeqCst);
        refused(size);
        return false;
    }
    PEAK.fetch_max(now, SeqCst);
    true
}

fn refused(size: usize) {
    use std::io::Write;
    // No allocation here: a fixed buffer, and the case only if its lock is free.
    let mut buf = [0u8; 64];
    let mut w = &mut buf[..];
    let _ = write!(w, "{size}");
    let n = 64 - w.len();
    let mut err = std::io::stderr();
    let _ = err.write_all(b"\nallocation refused: ");
    let _ = err.write_all(&buf[..n]);
    let _ = err.write_all(b" bytes would take the process past 1 GiB; case: ");
    if let Ok(case) = CASE.try_lock() {
        let _ = err.write_all(case.as_bytes());
    }
    let _ = err.write_all(b"\n");
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !take(layout.size()) {
            return std::ptr::null_mut();
        }
        let p = System.alloc(layout);
        if p.is_null() {
            CURRENT.fetch_sub(layout.size(), SeqCst);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !take(layout.size()) {
            return std::ptr::null_mut();
        }
        let p = System.alloc_zeroed(layout);
        if p.is_null() {
            CURRENT.fetch_sub(layout.size(), SeqCst);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        CURRENT.fetch_sub(layout.size(), SeqCst);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !take(new_size - old) {
            return std::ptr::null_mut();
        }
        let p = System.realloc(ptr, layout, new_size);
        if p.is_null() {
            if new_size > old {
                CURRENT.fetch_sub(new_size - old, SeqCst);
            }
        } else if new_size < old {
            CURRENT.fetch_sub(old - new_size, SeqCst);
        }
        p
    }
}

/// Held by each test of a binary whose tests measure the process's memory:
/// they then run one at a time, so that a measurement counts its own
/// test's allocations only.
pub fn alone() -> std::sync::MutexGuard<'static, ()> {
    static ALONE: Mutex<()> = Mutex::new(());
    ALONE.lock().unwrap_or_else(|p| p.into_inner())
}

/// The most the process held while `f` ran, above what it held before
/// (other tests running at the same time count too, so this is an upper
/// bound).
pub fn peak_during<T>(f: impl FnOnce() -> T) -> (T, usize) {
    // The counter is the process's: two measurements at once would count
    // each other's allocations, so they take turns.
    static MEASURING: Mutex<()> = Mutex::new(());
    let _turn = MEASURING.lock().unwrap_or_else(|p| p.into_inner());
    let before = CURRENT.load(SeqCst);
    PEAK.store(before, SeqCst);
    let out = f();
    (out, PEAK.load(SeqCst).saturating_sub(before))
}

/// What the case being run is, for the allocator's and the watchdog's
/// messages.
static CASE: Mutex<String> = Mutex::new(String::new());
/// When each running case started, by thread.
static RUNNING: Mutex<Vec<(std::thread::ThreadId, Instant, String)>> = Mutex::new(Vec::new());

/// How long one input may take before the run counts as a hang.
pub const HANG: Duration = Duration::from_secs(10);

/// Runs `f` as the case `what`: a watchdog aborts the process, naming the
/// case, if it runs past [`HANG`].
pub fn case<T>(what: &str, f: impl FnOnce() -> T) -> T {
    static WATCHDOG: std::sync::Once = std::sync::Once::new();
    WATCHDOG.call_once(|| {
        std::thread::spawn(|| loop {
            std::thread::sleep(Duration::from_millis(250));
            let running = RUNNING.lock().unwrap_or_else(|p| p.into_inner());
            if let Some((_, _, what)) = running.iter().find(|(_, t, _)| t.elapsed() > HANG) {
                eprintln!("\nhang: this case ran for more than {HANG:?}:\n{what}");
                std::process::abort();
            }
        });
    });
    *CASE.lock().unwrap_or_else(|p| p.into_inner()) = what.to_string();
    let me = std::thread::current().id();
    RUNNING
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .push((me, Instant::now(), what.to_string()));
    let out = f();
    RUNNING
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .retain(|(id, _, _)| *id != me);
    out
}

/// What a run of srmr did.
pub struct Ran {
    pub status: u8,
    pub out: String,
    pub err: String,
}

/// Runs srmr in process with `args` (without the program name).
pub fn srmr<S: AsRef<str>>(args: &[S]) -> Ran {
    let argv: Vec<String> = std::iter::once("srmr".to_string())
        .chain(args.iter().map(|a| a.as_ref().to_string()))
        .collect();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let status = srmr::run(argv, &mut out, &mut err);
    Ran {
        status,
        out: String::from_utf8_lossy(&out).into_owned(),
        err: String::from_utf8_lossy(&err).into_owned(),
    }
}

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// A catalogue in `dir/catalogue` of one experiment (`text`) and the
/// paper's numbers.
pub fn catalogue_of(dir: &Path, text: &str) -> PathBuf {
    let catalogue = dir.join("catalogue");
    std::fs::create_dir_all(&catalogue).unwrap();
    std::fs::copy(
        root().join("experiments/paper-results.toml"),
        catalogue.join("paper-results.toml"),
    )
    .unwrap();
    std::fs::write(catalogue.join("mini.toml"), text).unwrap();
    catalogue
}

/// `srmr reproduce` of `catalogue` at the tiny scale into `out`.
pub fn reproduce_tiny(catalogue: &Path, out: &Path) -> Ran {
    srmr(&[
        "reproduce",
        "--quiet",
        "--scale",
        "tiny",
        "--catalogue",
        &catalogue.display().to_string(),
        "--out",
        &out.display().to_string(),
    ])
}

/// Every file in `dir` (recursively) with its bytes.
pub fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.push((p.clone(), std::fs::read(&p).unwrap_or_default()));
            }
        }
    }
    files.sort();
    files
}

/// Files an interrupted or failed write could leave behind.
pub fn leftovers(dir: &Path) -> Vec<PathBuf> {
    snapshot(dir)
        .into_iter()
        .map(|(p, _)| p)
        .filter(|p| {
            let name = p.file_name().unwrap_or_default().to_string_lossy();
            name.starts_with(".tmp") || name.contains(".part.")
        })
        .collect()
}
