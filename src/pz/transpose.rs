//! Transpose of a 3×3-matrix PZ (exact: a permutation of entries).

use super::Pz;

const T: [usize; 9] = [0, 3, 6, 1, 4, 7, 2, 5, 8];

impl Pz<9> {
    pub fn transpose(&self) -> Pz<9> {
        let perm = |m: &[f64; 9]| -> [f64; 9] { std::array::from_fn(|k| m[T[k]]) };
        Pz {
            vars: self.vars.clone(),
            center: perm(&self.center),
            rows: self.rows.clone(),
            coeffs: self.coeffs.iter().map(perm).collect(),
            rem: perm(&self.rem),
        }
    }
}
