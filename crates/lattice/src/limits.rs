//! The sizes srmr accepts. Every reader checks its input against these
//! before it builds anything, so that no input makes srmr allocate more
//! than about 1 GiB, or run for ever, before it is refused.

/// Modules in a robot. A million-module robot takes about 50 MB and a
/// second or so per time step; beyond that a run is no longer interactive.
pub const MAX_MODULES: usize = 1_000_000;

/// Cells of the dense occupancy grid (one byte each, 256 MiB): the robot's
/// bounding box with its margins. A connected robot of `n` modules spans
/// at most `n + 1` rows plus columns, so robots up to about 32,000 modules
/// always fit, and larger ones fit unless they sprawl diagonally. A move
/// that would need a larger grid fails, and [`Robot::outgrown`] says so:
/// srmr's world is bounded there.
///
/// [`Robot::outgrown`]: crate::Robot::outgrown
pub const MAX_GRID_CELLS: usize = if cfg!(test) {
    // Small in this crate's own unit tests, so that they can reach it.
    1 << 16
} else {
    1 << 28
};

/// Time steps of one run (10 million): a test run keeps the centre of mass
/// after every step (80 MB at this length), and at 15 modules it already
/// takes about five seconds.
pub const MAX_STEPS: usize = 10_000_000;

/// Obstacle cells of a world (a million): terrain generators and shape
/// files are refused beyond it, before the cells are stored.
pub const MAX_OBSTACLES: usize = 1_000_000;

/// Bytes of a shape file: 16 MiB, a million-module block many times over.
pub const MAX_SHAPE_BYTES: u64 = 16 << 20;

/// Bytes of a file people write by hand, or srmr writes small: rule sets,
/// TOML configs and catalogue files, manifests (1 MiB). Parsed TOML takes
/// tens of bytes per value, so this keeps the parse within tens of MB.
pub const MAX_TEXT_BYTES: u64 = 1 << 20;

/// Bytes of a policy or trial file (JSON): 96 MiB. Parsed, a parameter
/// takes 8 bytes for the 2 or more it takes in the file, so a file this
/// large needs at most about 500 MB. A distributed policy of 15 modules
/// with the extended observation and the support bit, the largest in the
/// paper's catalogue, is about 22 MB.
pub const MAX_JSON_BYTES: u64 = 96 << 20;

/// Deserializes a list of at most `max` elements, refused as soon as it is
/// longer (before it takes the memory). For `deserialize_with` wrappers:
///
/// ```
/// fn small<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
///     srmr_lattice::limits::bounded_list(d, 3, "values")
/// }
/// ```
pub fn bounded_list<'de, D, T>(d: D, max: usize, what: &'static str) -> Result<Vec<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    struct Bounded<T> {
        max: usize,
        what: &'static str,
        element: std::marker::PhantomData<T>,
    }
    impl<'de, T: serde::Deserialize<'de>> serde::de::Visitor<'de> for Bounded<T> {
        type Value = Vec<T>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "a list of at most {} {}", self.max, self.what)
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
            let mut list = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(self.max).min(4096));
            while let Some(v) = seq.next_element()? {
                if list.len() == self.max {
                    return Err(serde::de::Error::custom(format!(
                        "more than {} {}, srmr's limit",
                        self.max, self.what
                    )));
                }
                list.push(v);
            }
            Ok(list)
        }
    }
    d.deserialize_seq(Bounded {
        max,
        what,
        element: std::marker::PhantomData,
    })
}
