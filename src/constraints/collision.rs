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

/// Obstacles that intersect a collision box of the model at configuration
/// `q` (a planning error: no plan from there can be proved safe).
pub fn obstacles_overlapping(model: &crate::model::Model, q: &[f64], obstacles: &[BoxObstacle]) -> Vec<(String, usize)> {
    use crate::spatial::mat_vec;
    let frames = crate::dynamics::frame_poses(model, q);
    let mut out = Vec::new();
    for b in &model.collision_boxes {
        let Some(crate::dynamics::FramePose { p, r, .. }) = frames.iter().find(|f| f.link == b.link) else { continue };
        let wc = mat_vec(r, &b.center);
        let ca = [p[0] + wc[0], p[1] + wc[1], p[2] + wc[2]];
        let ga: Vec<Vec3> = (0..3).map(|c| std::array::from_fn(|row| r[row][c] * b.half_extents[c])).collect();
        for (i, ob) in obstacles.iter().enumerate() {
            if boxes_may_intersect(&ca, &ga, &ob.center, &ob.generators()) {
                out.push((b.link.clone(), i));
            }
        }
    }
    out
}

/// Separating-axis test of two boxes (centre, scaled axes); `true` unless a
/// separating axis is found (touching counts as intersecting).
fn boxes_may_intersect(ca: &Vec3, ga: &[Vec3], cb: &Vec3, gb: &[Vec3]) -> bool {
    let dot = |a: &Vec3, b: &Vec3| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let d = [cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]];
    let mut axes: Vec<Vec3> = ga.iter().chain(gb.iter()).copied().collect();
    for a in ga {
        for b in gb {
            axes.push(cross(a, b));
        }
    }
    !axes.iter().filter(|ax| dot(ax, ax) > 1e-24).any(|ax| {
        let ra: f64 = ga.iter().map(|g| dot(ax, g).abs()).sum();
        let rb: f64 = gb.iter().map(|g| dot(ax, g).abs()).sum();
        dot(ax, &d).abs() > ra + rb
    })
}

/// One link × obstacle × interval constraint.
#[derive(Clone, Debug)]
pub struct CollisionConstraint {
    pub link: String,
    pub interval: usize,
    pub occupancy_center: [crate::constraints::KPoly; 3],
    pub obstacle_center: Vec3,
    /// Facet normals `n` and `d_n ≥ Σ_l |n·g_l|` (rounded up). A normal
    /// equal to an earlier one, or to its negative, is not stored: its facet
    /// inequality is the same (`|−n·x| = |n·x|`, and `d_{−n} = d_n` since
    /// outward rounding is symmetric), and the first of equal maxima is the
    /// active facet either way.
    facets: Vec<(Vec3, f64)>,
}

fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl CollisionConstraint {
    /// Number of facet normals tested.
    pub fn facet_count(&self) -> usize {
        self.facets.len()
    }

    /// The facets as (unit normal, `d_n`).
    pub fn facets(&self) -> impl Iterator<Item = (Vec3, f64)> + '_ {
        self.facets.iter().copied()
    }

    /// `max_n (|n·rel| − d_n)` over the facets, with the active facet's
    /// (the first that attains the maximum) normal signed toward `rel`
    /// (floating point, for the optimiser).
    pub fn active_facet(&self, rel: &Vec3) -> (f64, Vec3) {
        let (mut best, mut dir) = (f64::NEG_INFINITY, [0.0; 3]);
        for (n, d) in &self.facets {
            let dot = n[0] * rel[0] + n[1] * rel[1] + n[2] * rel[2];
            if dot.abs() - d > best {
                best = dot.abs() - d;
                dir = n.map(|x| x * dot.signum());
            }
        }
        (best, dir)
    }

    /// `max_n (|n·rel| − d_n)`, or a value `≥ stop` as soon as one facet
    /// reaches `stop` (then the constraint value `−max` is `≤ −stop`).
    fn max_excess(&self, rel: &Vec3, stop: f64) -> f64 {
        let mut best = f64::NEG_INFINITY;
        for (n, d) in &self.facets {
            let v = (n[0] * rel[0] + n[1] * rel[1] + n[2] * rel[2]).abs() - d;
            if v > best {
                best = v;
                if best >= stop {
                    break;
                }
            }
        }
        best
    }

    /// The constraint, or `None` when the occupancy's bounding box over all
    /// `k` already misses the obstacle's (then every plan is free of it).
    pub fn relevant(occ: &Occupancy, obstacle: &BoxObstacle) -> Option<Self> {
        let og = obstacle.generators();
        for c in 0..3 {
            let occ_r = occ.generators.iter().fold(0.0, |acc, g| add_up(acc, g[c].abs()));
            let occ_iv = occ.center[c].range() + Interval::centered(0.0, occ_r);
            let ob_r = og.iter().fold(0.0, |acc, g| add_up(acc, g[c].abs()));
            let ob_iv = Interval::centered(obstacle.center[c], ob_r);
            if occ_iv.intersection(ob_iv).is_none() {
                return None;
            }
        }
        Some(Self::new(occ, obstacle))
    }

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
        let mut seen: std::collections::HashSet<[u64; 3]> = std::collections::HashSet::with_capacity(normals.len());
        for n in normals {
            // `+ 0.0` maps −0 to +0, so n and −n share one key up to the sign.
            let sign = if n.iter().find(|x| **x != 0.0).is_some_and(|x| *x < 0.0) { -1.0 } else { 1.0 };
            if !seen.insert(n.map(|x| (sign * x + 0.0).to_bits())) {
                continue;
            }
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
        let p: Vec3 = std::array::from_fn(|c| self.occupancy_center[c].eval(k));
        let rel: Vec3 = std::array::from_fn(|c| p[c] - self.obstacle_center[c]);
        let (best, dir) = self.active_facet(&rel);
        // Subgradient of −|n·(P(k) − c)| at the active facet.
        grad.iter_mut().for_each(|g| *g = 0.0);
        for c in 0..3 {
            self.occupancy_center[c].add_grad(k, -dir[c], grad);
        }
        -best
    }

    /// Rigorous upper bound of `h(k)`: `−max_n (mig(n·(P(k) − c_O)) − d_n)`
    /// rounded up; `< 0` proves the miss (as [`CollisionConstraint::proves_free`]).
    pub fn sound_upper(&self, k: &[f64]) -> f64 {
        let p: [Interval; 3] = std::array::from_fn(|c| self.occupancy_center[c].eval_interval(k));
        let rel: [Interval; 3] = std::array::from_fn(|c| p[c] - Interval::point(self.obstacle_center[c]));
        let best = self.facets().fold(f64::NEG_INFINITY, |m, (n, d)| {
            let dot = Interval::point(n[0]) * rel[0] + Interval::point(n[1]) * rel[1] + Interval::point(n[2]) * rel[2];
            m.max(crate::interval::round::sub_down(dot.mig(), d))
        });
        -best
    }

    /// Does the swept link certainly miss the obstacle for this `k`?
    /// (`P(k)` in interval arithmetic, every facet inequality rounded outward.)
    pub fn proves_free(&self, k: &[f64]) -> bool {
        let p: [Interval; 3] = std::array::from_fn(|c| self.occupancy_center[c].eval_interval(k));
        let rel: [Interval; 3] = std::array::from_fn(|c| p[c] - Interval::point(self.obstacle_center[c]));
        self.facets().any(|(n, d)| {
            let dot = Interval::point(n[0]) * rel[0] + Interval::point(n[1]) * rel[1] + Interval::point(n[2]) * rel[2];
            dot.mig() > d
        })
    }
}

/// All collision constraints of one planning iteration, grouped by swept box so
/// that each box's centre polynomial is evaluated once per `k`.
#[derive(Clone, Debug, Default)]
pub struct CollisionSet {
    /// Per swept box: its centre polynomials and the constraints against it.
    pub groups: Vec<([crate::constraints::KPoly; 3], Vec<CollisionConstraint>)>,
}

impl CollisionSet {
    /// Constraints of every occupancy against every obstacle that its
    /// bounding box can reach.
    pub fn new<'a>(occupancies: impl IntoIterator<Item = &'a Occupancy>, obstacles: &[BoxObstacle]) -> Self {
        use rayon::prelude::*;
        let occ: Vec<&Occupancy> = occupancies.into_iter().collect();
        let groups = occ
            .par_iter()
            .filter_map(|o| {
                let cs: Vec<CollisionConstraint> = obstacles.iter().filter_map(|ob| CollisionConstraint::relevant(o, ob)).collect();
                (!cs.is_empty()).then(|| (o.center.clone(), cs))
            })
            .collect();
        CollisionSet { groups }
    }

    pub fn len(&self) -> usize {
        self.groups.iter().map(|g| g.1.len()).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The largest `h(k)` over all constraints and its subgradient
    /// (floating point; `< 0` means every swept box misses every obstacle).
    pub fn eval_max(&self, k: &[f64], grad: &mut [f64]) -> f64 {
        let pw = crate::constraints::PowTable::new(k);
        let mut best = f64::NEG_INFINITY;
        let mut arg: Option<(usize, usize, Vec3)> = None;
        for (gi, (centre, cons)) in self.groups.iter().enumerate() {
            let p: Vec3 = std::array::from_fn(|c| centre[c].eval_pw(&pw));
            for (ci, con) in cons.iter().enumerate() {
                let rel: Vec3 = std::array::from_fn(|c| p[c] - con.obstacle_center[c]);
                // h = −max_n (|n·rel| − d): the constraint value of this pair;
                // once one facet reaches −best, h ≤ best and the pair cannot win.
                let m = con.max_excess(&rel, -best);
                if -m > best {
                    best = -m;
                    arg = Some((gi, ci, rel));
                }
            }
        }
        grad.iter_mut().for_each(|g| *g = 0.0);
        if let Some((gi, ci, rel)) = arg {
            let (centre, cons) = &self.groups[gi];
            let dir = cons[ci].active_facet(&rel).1;
            for c in 0..3 {
                centre[c].add_grad_pw(&pw, -dir[c], grad);
            }
        }
        best
    }
}
