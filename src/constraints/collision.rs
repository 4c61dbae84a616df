//! Collision constraints (MATH §7): a link's occupancy zonotope
//! `P(k) + G y` misses a box obstacle `O = c_O + G_O y'` iff
//! `P(k) ∉ Z = (c_O, [G_O, G])`. For any direction `n`,
//! `Z ⊆ {x : |n·(x − c_O)| ≤ Σ_l |n·g_l|}`, so `|n·(P(k) − c_O)| > Σ_l |n·g_l|`
//! for one `n` proves the miss; the facet normals of `Z` (normalised cross
//! products of generator pairs) make the test exact. The constraint is
//! `h(k) = −max_n (|n·(P(k) − c_O)| − d_n) < 0`, with its subgradient.
//! Proof: `proofs/collision_constraints.md`.

use crate::interval::round::add_up;
use crate::interval::Interval;
use crate::reach::Occupancy;
use crate::spatial::Vec3;

/// An obstacle box: centre, half-extents, and orientation (columns = box axes).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BoxObstacle {
    pub center: Vec3,
    pub half_extents: Vec3,
    #[serde(default = "identity")]
    pub rotation: [[f64; 3]; 3],
}

fn identity() -> [[f64; 3]; 3] {
    crate::spatial::IDENTITY
}

impl BoxObstacle {
    pub fn axis_aligned(center: Vec3, half_extents: Vec3) -> Self {
        BoxObstacle { center, half_extents, rotation: identity() }
    }

    /// Generators: the box axes scaled by the half-extents.
    pub fn generators(&self) -> Vec<Vec3> {
        (0..3).map(|c| std::array::from_fn(|r| self.rotation[r][c] * self.half_extents[c])).collect()
    }
}

/// One link × obstacle × interval constraint.
#[derive(Clone, Debug)]
pub struct CollisionConstraint {
    pub link: String,
    pub interval: usize,
    pub occupancy_center: [crate::constraints::KPoly; 3],
    pub obstacle_center: Vec3,
    /// Facet normals `n` and `d_n ≥ Σ_l |n·g_l|` (rounded up).
    pub facets: Vec<(Vec3, f64)>,
}

fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl CollisionConstraint {
    pub fn new(occ: &Occupancy, obstacle: &BoxObstacle) -> Self {
        let mut gens = obstacle.generators();
        gens.extend(occ.generators.iter().copied());
        gens.retain(|g| g.iter().any(|&x| x != 0.0));
        let mut facets = Vec::new();
        let mut normals: Vec<Vec3> = Vec::new();
        for i in 0..gens.len() {
            for j in i + 1..gens.len() {
                let c = cross(&gens[i], &gens[j]);
                let norm = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                if norm > 1e-12 * (1.0 + gens[i].iter().chain(&gens[j]).fold(0.0f64, |m, x| m.max(x.abs()))) {
                    normals.push(c.map(|x| x / norm));
                }
            }
        }
        // Axis directions too (exact for degenerate generator sets).
        normals.extend([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        for n in normals {
            // d_n = Σ |n·g| in interval arithmetic, upper end.
            let d = gens.iter().fold(0.0, |acc, g| {
                let dot = Interval::point(n[0]) * Interval::point(g[0]) + Interval::point(n[1]) * Interval::point(g[1]) + Interval::point(n[2]) * Interval::point(g[2]);
                add_up(acc, dot.mag())
            });
            facets.push((n, d));
        }
        CollisionConstraint { link: occ.link.clone(), interval: occ.interval, occupancy_center: occ.center.clone(), obstacle_center: obstacle.center, facets }
    }

    /// `h(k)` and a subgradient (floating point, for the optimiser): negative
    /// means the swept link misses the obstacle.
    pub fn eval(&self, k: &[f64], grad: &mut [f64]) -> f64 {
        let n = k.len();
        let mut gp = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let p: Vec3 = std::array::from_fn(|c| self.occupancy_center[c].eval_grad(k, &mut gp[c]));
        let rel: Vec3 = std::array::from_fn(|c| p[c] - self.obstacle_center[c]);
        let (mut best, mut arg) = (f64::NEG_INFINITY, 0);
        for (i, (nrm, d)) in self.facets.iter().enumerate() {
            let v = (nrm[0] * rel[0] + nrm[1] * rel[1] + nrm[2] * rel[2]).abs() - d;
            if v > best {
                best = v;
                arg = i;
            }
        }
        let nrm = self.facets[arg].0;
        let s = (nrm[0] * rel[0] + nrm[1] * rel[1] + nrm[2] * rel[2]).signum();
        for j in 0..n {
            grad[j] = -s * (nrm[0] * gp[0][j] + nrm[1] * gp[1][j] + nrm[2] * gp[2][j]);
        }
        -best
    }

    /// Does the swept link certainly miss the obstacle for this `k`?
    /// (`P(k)` in interval arithmetic, every facet inequality rounded outward.)
    pub fn proves_free(&self, k: &[f64]) -> bool {
        let p: [Interval; 3] = std::array::from_fn(|c| self.occupancy_center[c].eval_interval(k));
        let rel: [Interval; 3] = std::array::from_fn(|c| p[c] - Interval::point(self.obstacle_center[c]));
        self.facets.iter().any(|(n, d)| {
            let dot = Interval::point(n[0]) * rel[0] + Interval::point(n[1]) * rel[1] + Interval::point(n[2]) * rel[2];
            dot.mig() > *d
        })
    }
}
