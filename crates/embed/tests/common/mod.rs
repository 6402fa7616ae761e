//! Compiling the exported C and loading it: the system C compiler, the
//! strict flags, and the learner's functions behind safe calls.

#![allow(dead_code)]

use libloading::Library;
use std::ffi::{c_int, c_uint, c_ulonglong, c_void};
use std::path::Path;
use std::process::Command;

/// What the exported C must compile under without a warning.
pub const STRICT: [&str; 7] = [
    "-std=c99",
    "-O2",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
    "-ffp-contract=off",
];

/// The C compiler: `$CC`, or `cc`. These tests are the only check that
/// the C agrees with Rust, so a missing compiler fails them, loudly.
pub fn cc() -> String {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let found = Command::new(&cc).arg("--version").output();
    assert!(
        found.is_ok_and(|o| o.status.success()),
        "the srmr-embed tests compile the exported C, but there is no C compiler `{cc}` \
         on the PATH: install one (Debian: build-essential) or set CC"
    );
    cc
}

/// Writes the exported files into `dir`.
pub fn write(dir: &Path, export: &srmr_embed::CExport) {
    for f in &export.files {
        std::fs::write(dir.join(f.name), &f.text).unwrap();
    }
}

/// Runs the compiler in `dir` with `args`; panics with its messages.
pub fn compile(dir: &Path, args: &[&str]) {
    let out = Command::new(cc())
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cc {}:\n{}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `sources` in `dir` built with [`STRICT`] into a shared library.
pub fn shared_library(dir: &Path, sources: &[&str]) -> Library {
    let lib = dir.join("libexport.so");
    let mut args: Vec<&str> = STRICT.to_vec();
    args.extend(["-shared", "-fPIC", "-o", lib.to_str().unwrap()]);
    args.extend(sources);
    compile(dir, &args);
    // SAFETY: a library just built from the exported C, whose
    // initialisers run nothing.
    unsafe { Library::new(&lib) }.unwrap()
}

/// Functions of a loaded library: `name` as a C function of type `T`.
///
/// # Safety
///
/// `T` must be the function's C type.
unsafe fn function<T: Copy>(lib: &Library, name: &str) -> T {
    let symbol = format!("{name}\0");
    *lib.get::<T>(symbol.as_bytes())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The probe of `srmr_policy.h`'s static tables and inline functions.
pub const PROBE: &str = "#include \"srmr_policy.h\"
int probe_greedy(uint32_t o) { return srmr_policy_greedy(o); }
int probe_sample(uint32_t o, uint32_t r) { return srmr_policy_sample(o, r); }
uint32_t probe_threshold(uint32_t o, int k) { return srmr_thresholds[o][k]; }
uint32_t probe_moore(uint32_t cells) { return srmr_moore(cells); }
unsigned probe_observations(void) { return SRMR_OBSERVATIONS; }
";

/// `srmr_policy.h`, through [`PROBE`].
pub struct PolicyTables {
    _lib: std::rc::Rc<Library>,
    pub greedy: unsafe extern "C" fn(u32) -> c_int,
    pub sample: unsafe extern "C" fn(u32, u32) -> c_int,
    pub threshold: unsafe extern "C" fn(u32, c_int) -> u32,
    pub moore: unsafe extern "C" fn(u32) -> u32,
    pub observations: unsafe extern "C" fn() -> c_uint,
}

impl PolicyTables {
    pub fn new(lib: std::rc::Rc<Library>) -> PolicyTables {
        // SAFETY: the types of PROBE's functions.
        unsafe {
            PolicyTables {
                greedy: function(&lib, "probe_greedy"),
                sample: function(&lib, "probe_sample"),
                threshold: function(&lib, "probe_threshold"),
                moore: function(&lib, "probe_moore"),
                observations: function(&lib, "probe_observations"),
                _lib: lib,
            }
        }
    }

    pub fn thresholds(&self, o: usize) -> [u32; 8] {
        // SAFETY: o is an observation of the space, k < 8.
        std::array::from_fn(|k| unsafe { (self.threshold)(o as u32, k as c_int) })
    }
}

/// `srmr_gaps.h`'s functions.
#[derive(Clone)]
pub struct GapsLibrary {
    lib: std::rc::Rc<Library>,
    size: usize,
    init: unsafe extern "C" fn(*mut c_void),
    init_from: unsafe extern "C" fn(*mut c_void, *const f64, f64),
    begin_episode: unsafe extern "C" fn(*mut c_void, f64),
    act: unsafe extern "C" fn(*mut c_void, u32, f64) -> c_int,
    end_episode: unsafe extern "C" fn(*mut c_void, f64, f64),
    probabilities: unsafe extern "C" fn(*const c_void, u32, *mut f64),
    greedy: unsafe extern "C" fn(*const c_void, u32) -> c_int,
    allowed: unsafe extern "C" fn(u32) -> c_uint,
    theta: unsafe extern "C" fn(*const c_void) -> *const f64,
    schedule_at: unsafe extern "C" fn(*const c_void, c_ulonglong) -> f64,
}

impl GapsLibrary {
    pub fn new(lib: std::rc::Rc<Library>) -> GapsLibrary {
        // SAFETY: the types srmr_gaps.h declares.
        unsafe {
            let size: unsafe extern "C" fn() -> usize = function(&lib, "srmr_gaps_size");
            GapsLibrary {
                size: size(),
                init: function(&lib, "srmr_gaps_init"),
                init_from: function(&lib, "srmr_gaps_init_from"),
                begin_episode: function(&lib, "srmr_gaps_begin_episode"),
                act: function(&lib, "srmr_gaps_act"),
                end_episode: function(&lib, "srmr_gaps_end_episode"),
                probabilities: function(&lib, "srmr_gaps_probabilities"),
                greedy: function(&lib, "srmr_gaps_greedy"),
                allowed: function(&lib, "srmr_gaps_allowed"),
                theta: function(&lib, "srmr_gaps_theta"),
                schedule_at: function(&lib, "srmr_schedule_at"),
                lib,
            }
        }
    }

    pub fn size(&self) -> usize {
        self.size
    }

    /// A learner seeded with `theta` (the space's parameters) at `beta`.
    pub fn learner(&self, theta: &[f64], beta: f64) -> CLearner {
        let mut memory = vec![0u64; self.size.div_ceil(8)];
        assert!(theta.len() * 8 < self.size, "theta fits in a srmr_gaps");
        // SAFETY: memory holds a srmr_gaps, suitably aligned; theta holds
        // the SRMR_GAPS_PARAMETERS values init_from reads.
        unsafe { (self.init_from)(memory.as_mut_ptr().cast(), theta.as_ptr(), beta) };
        CLearner {
            lib: self.clone(),
            memory,
            parameters: theta.len(),
        }
    }

    /// A learner as `srmr_gaps_init` starts it: the exported parameters
    /// (`parameters` of them).
    pub fn exported_learner(&self, parameters: usize) -> CLearner {
        assert!(parameters * 8 < self.size, "theta fits in a srmr_gaps");
        let mut memory = vec![0u64; self.size.div_ceil(8)];
        // SAFETY: memory holds a srmr_gaps, suitably aligned.
        unsafe { (self.init)(memory.as_mut_ptr().cast()) };
        CLearner {
            lib: self.clone(),
            memory,
            parameters,
        }
    }

    pub fn allowed(&self, o: usize) -> u16 {
        // SAFETY: a plain function of an integer.
        unsafe { (self.allowed)(o as u32) as u16 }
    }

    /// `srmr_schedule_at` of the exported `srmr_alpha_schedule` or
    /// `srmr_beta_schedule`.
    pub fn schedule_at(&self, name: &str, e: u64) -> f64 {
        let symbol = format!("{name}\0");
        // SAFETY: the schedule is a const srmr_schedule of the library.
        unsafe {
            let s = self.lib.get::<*const c_void>(symbol.as_bytes()).unwrap();
            (self.schedule_at)(*s, e)
        }
    }
}

/// One `srmr_gaps`, in memory Rust owns.
pub struct CLearner {
    lib: GapsLibrary,
    memory: Vec<u64>,
    parameters: usize,
}

impl CLearner {
    fn ptr(&mut self) -> *mut c_void {
        self.memory.as_mut_ptr().cast()
    }

    pub fn begin_episode(&mut self, beta: f64) {
        // SAFETY: a learner made by `GapsLibrary::learner`.
        unsafe { (self.lib.begin_episode)(self.ptr(), beta) }
    }

    pub fn act(&mut self, o: usize, u: f64) -> usize {
        // SAFETY: as above.
        unsafe { (self.lib.act)(self.ptr(), o as u32, u) as usize }
    }

    pub fn end_episode(&mut self, reward: f64, alpha: f64) {
        // SAFETY: as above.
        unsafe { (self.lib.end_episode)(self.ptr(), reward, alpha) }
    }

    pub fn probabilities(&self, o: usize) -> [f64; 9] {
        let mut p = [0.0; 9];
        // SAFETY: as above; p holds 9 doubles.
        unsafe { (self.lib.probabilities)(self.memory.as_ptr().cast(), o as u32, p.as_mut_ptr()) };
        p
    }

    pub fn greedy(&self, o: usize) -> usize {
        // SAFETY: as above.
        unsafe { (self.lib.greedy)(self.memory.as_ptr().cast(), o as u32) as usize }
    }

    pub fn theta(&self) -> &[f64] {
        // SAFETY: theta is the first member of the srmr_gaps in `memory`,
        // which lives as long as the borrow.
        unsafe {
            std::slice::from_raw_parts(
                (self.lib.theta)(self.memory.as_ptr().cast()),
                self.parameters,
            )
        }
    }
}

/// A fresh folder for one export.
pub fn folder() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}
