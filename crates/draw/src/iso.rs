//! The isometric view of sliding cubes, as geometry only: which faces show
//! and in what order they are painted. Lattice corner `(x, y, z)` lands at
//! `((x + y)·cos 30°, (x − y)·sin 30° − z)` cell sides right and down of the
//! origin: East (`+x`) runs to the lower right, `+y` (back) to the upper
//! right, up is up. The eye sits along `(1, −1, 1)`, so of each cube only
//! its top, its East face and its front (`−y`) face can be seen.

use plotters::style::RGBColor;
use std::collections::HashSet;

const COS30: f64 = 0.866_025_403_784_438_6;

/// The three faces a viewer can see.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    Top,
    East,
    Front,
}

/// One face to paint: its four lattice corners and its cube's colour.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Face {
    pub corners: [[i64; 3]; 4],
    pub side: Side,
    pub colour: RGBColor,
}

/// Screen offset of lattice corner `c` in cell sides (right, down).
pub(crate) fn project(c: [i64; 3]) -> (f64, f64) {
    let [x, y, z] = c.map(|v| v as f64);
    ((x + y) * COS30, (x - y) * 0.5 - z)
}

/// Every visible face of `cubes` (cell, colour), back to front. A face
/// whose neighbouring cell holds a cube is never seen and is left out.
/// Painting by growing `x − y + z` (the depth towards the eye) is exact on
/// the lattice: cubes of equal depth tile the picture as hexagons without
/// overlapping, and a nearer cube is always painted after a farther one.
pub(crate) fn faces(cubes: &[([i32; 3], RGBColor)]) -> Vec<Face> {
    let solid: HashSet<[i64; 3]> = cubes.iter().map(|(c, _)| c.map(i64::from)).collect();
    let mut order: Vec<([i64; 3], RGBColor)> =
        cubes.iter().map(|(c, k)| (c.map(i64::from), *k)).collect();
    // Ties (and a cell given twice) in a fixed order, so output is stable.
    order.sort_by_key(|&([x, y, z], _)| (x - y + z, x, y, z));
    let mut out = Vec::with_capacity(order.len() * 3);
    for ([x, y, z], colour) in order {
        let seen = |n: [i64; 3]| !solid.contains(&n);
        if seen([x, y, z + 1]) {
            let t = z + 1;
            out.push(Face {
                corners: [[x, y, t], [x + 1, y, t], [x + 1, y + 1, t], [x, y + 1, t]],
                side: Side::Top,
                colour,
            });
        }
        if seen([x + 1, y, z]) {
            let e = x + 1;
            out.push(Face {
                corners: [[e, y, z], [e, y + 1, z], [e, y + 1, z + 1], [e, y, z + 1]],
                side: Side::East,
                colour,
            });
        }
        if seen([x, y - 1, z]) {
            out.push(Face {
                corners: [[x, y, z], [x + 1, y, z], [x + 1, y, z + 1], [x, y, z + 1]],
                side: Side::Front,
                colour,
            });
        }
    }
    out
}

/// The lattice box a picture shows, cells inclusive: every cube of every
/// frame, with one cell of ground around them West, East, front and back,
/// from the ground (`z = 0`) up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Box3 {
    pub lo: [i64; 3],
    pub hi: [i64; 3],
}

impl Box3 {
    /// The box around `cells` (at least one).
    pub fn around<'a>(cells: impl Iterator<Item = &'a [i32; 3]>) -> Option<Box3> {
        let mut b: Option<Box3> = None;
        for c in cells {
            let c = c.map(i64::from);
            let b = b.get_or_insert(Box3 { lo: c, hi: c });
            for k in 0..3 {
                b.lo[k] = b.lo[k].min(c[k]);
                b.hi[k] = b.hi[k].max(c[k]);
            }
        }
        b.map(|b| Box3 {
            lo: [b.lo[0] - 1, b.lo[1] - 1, 0],
            hi: [b.hi[0] + 1, b.hi[1] + 1, b.hi[2].max(0)],
        })
    }

    /// The eight lattice corners of the box.
    fn corners(&self) -> impl Iterator<Item = [i64; 3]> + '_ {
        (0..8).map(move |k| {
            let pick = |i: usize| {
                if k >> i & 1 == 0 {
                    self.lo[i]
                } else {
                    self.hi[i] + 1
                }
            };
            [pick(0), pick(1), pick(2)]
        })
    }

    /// The screen rectangle of the box in cell sides: (left, top, width, height).
    pub fn extent(&self) -> (f64, f64, f64, f64) {
        let (mut l, mut t, mut r, mut b) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for c in self.corners() {
            let (x, y) = project(c);
            (l, t, r, b) = (l.min(x), t.min(y), r.max(x), b.max(y));
        }
        (l, t, r - l, b - t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RED: RGBColor = RGBColor(255, 0, 0);

    fn count(faces: &[Face], side: Side) -> usize {
        faces.iter().filter(|f| f.side == side).count()
    }

    #[test]
    fn a_block_of_eight_shows_twelve_faces() {
        let block: Vec<_> = (0..8)
            .map(|i| ([i & 1, i >> 1 & 1, i >> 2 & 1], RED))
            .collect();
        let f = faces(&block);
        assert_eq!(f.len(), 12);
        for side in [Side::Top, Side::East, Side::Front] {
            assert_eq!(count(&f, side), 4, "{side:?}");
        }
        // Only the top layer's tops, the East column's East faces, the front row's fronts.
        assert!(f.iter().all(|f| match f.side {
            Side::Top => f.corners[0][2] == 2,
            Side::East => f.corners[0][0] == 2,
            Side::Front => f.corners[0][1] == 0,
        }));
    }

    #[test]
    fn nearer_cubes_are_painted_later() {
        // (1, 0, 0) is East of and so nearer than (0, 0, 0); (0, 1, 0) is behind.
        let cubes = [
            ([1, 0, 0], RGBColor(1, 0, 0)),
            ([0, 1, 0], RGBColor(2, 0, 0)),
            ([0, 0, 0], RGBColor(3, 0, 0)),
        ];
        let order: Vec<u8> = faces(&cubes).iter().map(|f| f.colour.0).collect();
        let first = |c: u8| order.iter().position(|&k| k == c).unwrap();
        assert!(first(2) < first(3) && first(3) < first(1), "{order:?}");
    }

    #[test]
    fn the_box_takes_in_the_ground_around() {
        let b = Box3::around([[2, 0, 1], [4, 1, 0]].iter()).unwrap();
        assert_eq!(
            b,
            Box3 {
                lo: [1, -1, 0],
                hi: [5, 2, 1]
            }
        );
        let (_, _, w, h) = b.extent();
        // x + y spans 0..=9 over the corners; (x − y) / 2 spans 4.5, z adds 2.
        assert!((w - 9.0 * COS30).abs() < 1e-9, "{w}");
        assert!((h - (4.5 + 2.0)).abs() < 1e-9, "{h}");
        assert_eq!(Box3::around([].iter()), None);
    }
}
