//! LLGAPS's feature masks in 3D (`docs/cubes.md` K12), the 2D masks of
//! section 4.2.3 read in the cube's 18 cells: each **edge** triple (two
//! faces at right angles and the edge cell between them, 2D's 3-cell
//! corners), each **plane** (a face and the four edge cells around it,
//! 2D's 3-cell sides) and each **face**, all full and all empty: 24 + 12 +
//! 12 = 48 masks, 912 features.

use crate::features::{full_and_empty, Mask};
use srmr_cubes::{Action, EDGES, FACES};

/// The observation bit of action `k`'s cell (K4).
fn cell(k: usize) -> u32 {
    1 << (k - 1)
}

/// The 48 masks, in the order above, full before empty.
pub fn cube_masks() -> Vec<Mask> {
    let name = |k: usize| Action::from_index(k).expect("a move").name();
    let mut groups: Vec<(String, u32)> = Vec::new();
    for (j, &(d, e)) in EDGES.iter().enumerate() {
        let edge = Action::edge(j).index();
        let bits = cell(edge) | cell(Action::face(d).index()) | cell(Action::face(e).index());
        groups.push((format!("{} edge", name(edge)), bits));
    }
    for (k, d) in FACES.iter().enumerate() {
        let face = Action::face(k).index();
        let bits = EDGES
            .iter()
            .enumerate()
            .filter(|(_, &(a, b))| FACES[a] == *d || FACES[b] == *d)
            .fold(cell(face), |m, (j, _)| m | cell(Action::edge(j).index()));
        groups.push((format!("{} plane", name(face)), bits));
    }
    for k in 0..FACES.len() {
        let face = Action::face(k).index();
        groups.push((format!("{} face", name(face)), cell(face)));
    }
    full_and_empty(groups)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_planes_and_faces() {
        let masks = cube_masks();
        assert_eq!(masks.len(), 48);
        let sizes: Vec<u32> = masks
            .iter()
            .step_by(2)
            .map(|m| m.set.count_ones())
            .collect();
        assert_eq!(sizes, [[3; 12].as_slice(), &[5; 6], &[1; 6]].concat());
        assert!(masks.iter().all(|m| (m.set | m.clear) < 1 << 18));
        // The East plane: E and the four edges EN, ES, EU, ED.
        let east = masks.iter().find(|m| m.name == "E plane full").unwrap();
        assert_eq!(east.set, 1 | 1 << 6 | 1 << 7 | 1 << 10 | 1 << 11);
    }
}
