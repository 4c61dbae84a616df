//! Collision constraints (MATH §7): a link's occupancy zonotope
//! `P(k) + G y` misses a box obstacle `O = c_O + G_O y'` iff
//! `P(k) ∉ Z = (c_O, [G_O, G])`. For any direction `n`,
//! `Z ⊆ {x : |n·(x − c_O)| ≤ Σ_l |n·g_l|}`, so `|n·(P(k) − c_O)| > Σ_l |n·g_l|`
//! for one `n` proves the miss; the facet normals of `Z` (normalised cross
//! products of generator pairs) make the test exact. The constraint is
//! `h(k) = −max_n (|n·(P(k) − c_O)| − d_n) < 0`, with its subgradient.
//! Proof: `proofs/collision_constraints.md`.

use crate::constraints::{BasisBuilder, BasisPolys, BasisPolysList, MonomialBasis, UninternedPolys};
use crate::interval::round::{add_up, add_up_nonneg, mul_up_nonneg, sub_down};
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
        self.scaled_axes().to_vec()
    }

    /// [`BoxObstacle::generators`] without allocating.
    fn scaled_axes(&self) -> [Vec3; 3] {
        std::array::from_fn(|c| std::array::from_fn(|r| self.rotation[r][c] * self.half_extents[c]))
    }

    /// The axis-aligned box the obstacle lies in, per axis: the centre ±
    /// the generators' summed absolute components (rounded outward).
    pub fn bounding_box(&self) -> [Interval; 3] {
        let g = self.scaled_axes();
        std::array::from_fn(|c| Interval::centered(self.center[c], g.iter().fold(0.0, |acc, v| add_up_nonneg(acc, v[c].abs()))))
    }
}

/// Obstacles that intersect a collision box of the model at configuration
/// `q` (a planning error: no plan from there can be proved safe).
pub fn obstacles_overlapping(model: &crate::model::Model, q: &[f64], obstacles: &[BoxObstacle]) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    overlaps(model, q, obstacles, |link, i| {
        out.push((link.to_string(), i));
        false
    });
    out
}

/// Whether any collision box of the model at `q` intersects any obstacle
/// (the same test as [`obstacles_overlapping`], stopping at the first hit).
pub fn any_obstacle_overlapping(model: &crate::model::Model, q: &[f64], obstacles: &[BoxObstacle]) -> bool {
    let mut hit = false;
    overlaps(model, q, obstacles, |_, _| {
        hit = true;
        true
    });
    hit
}

/// Calls `found(link, obstacle)` for every intersecting pair, in box then
/// obstacle order, until it returns `true`.
fn overlaps(model: &crate::model::Model, q: &[f64], obstacles: &[BoxObstacle], mut found: impl FnMut(&str, usize) -> bool) {
    use crate::spatial::mat_vec;
    if obstacles.is_empty() {
        return;
    }
    let frames = crate::dynamics::frame_poses(model, q);
    // Each box's and obstacle's axis lengths once, not once per pair.
    let obstacle_boxes: Vec<ScaledBox> = obstacles.iter().map(|ob| ScaledBox::new(ob.center, std::array::from_fn(|c| std::array::from_fn(|r| ob.rotation[r][c] * ob.half_extents[c])))).collect();
    for b in &model.collision_boxes {
        let Some(crate::dynamics::FramePose { p, r, .. }) = frames.iter().find(|f| f.link == b.link) else { continue };
        let wc = mat_vec(r, &b.center);
        let ca = [p[0] + wc[0], p[1] + wc[1], p[2] + wc[2]];
        let link_box = ScaledBox::new(ca, std::array::from_fn(|c| std::array::from_fn(|row| r[row][c] * b.half_extents[c])));
        for (i, ob) in obstacle_boxes.iter().enumerate() {
            if boxes_may_intersect(&link_box, ob) && found(&b.link, i) {
                return;
            }
        }
    }
}

/// A box as its centre and scaled axes, with the axes' lengths.
struct ScaledBox {
    centre: Vec3,
    axes: [Vec3; 3],
    lengths: [f64; 3],
}

impl ScaledBox {
    fn new(centre: Vec3, axes: [Vec3; 3]) -> Self {
        let lengths = axes.map(|g| (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt());
        ScaledBox { centre, axes, lengths }
    }
}

/// Separating-axis test of two boxes (centre, scaled axes); `true` unless a
/// separating axis is found (touching counts as intersecting). The first
/// box's axes must be orthogonal (a rotation's columns, scaled).
///
/// Pairs far apart are decided before the 15 axes: with `R = Σ‖g‖` per box,
/// if `‖d‖ > √3 (R_a + R_b)(1 + 10⁻⁶)` then one of the first box's unit axes
/// `u` has `|u·d| ≥ ‖d‖/√3 > R_a + R_b ≥` the two boxes' radii along `u`,
/// by a relative margin far above rounding, so the axis test below would
/// report that axis separating: the answer is the same, only sooner. (Only
/// when every axis of the first box is longer than 10⁻⁶, so that it is tested.)
/// (The lengths `‖g‖` are each box's own, computed once per box.)
fn boxes_may_intersect(a: &ScaledBox, b: &ScaledBox) -> bool {
    let (ca, ga, na, cb, gb, nb) = (&a.centre, &a.axes, &a.lengths, &b.centre, &b.axes, &b.lengths);
    let dot = |a: &Vec3, b: &Vec3| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let d = [cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]];
    if na.iter().all(|&x| x > 1e-6) && dot(&d, &d).sqrt() > 1.7321 * (na.iter().sum::<f64>() + nb.iter().sum::<f64>()) * (1.0 + 1e-6) {
        return false;
    }
    separating_axis_test(&d, ga, gb)
}

/// The 15 candidate axes of two boxes (`d` from the first centre to the second).
fn separating_axis_test(d: &Vec3, ga: &[Vec3; 3], gb: &[Vec3; 3]) -> bool {
    let dot = |a: &Vec3, b: &Vec3| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut axes = [[0.0; 3]; 15];
    axes[..3].copy_from_slice(ga);
    axes[3..6].copy_from_slice(gb);
    for (i, a) in ga.iter().enumerate() {
        for (j, b) in gb.iter().enumerate() {
            axes[6 + 3 * i + j] = cross(a, b);
        }
    }
    !axes.iter().filter(|ax| dot(ax, ax) > 1e-24).any(|ax| {
        let ra: f64 = ga.iter().map(|g| dot(ax, g).abs()).sum();
        let rb: f64 = gb.iter().map(|g| dot(ax, g).abs()).sum();
        dot(ax, d).abs() > ra + rb
    })
}

/// A swept box's centre polynomials, held once by its [`CollisionGroup`]
/// and each of its constraints.
pub type SharedCentre = std::sync::Arc<[crate::constraints::KPoly; 3]>;

/// One link × obstacle × interval constraint.
#[derive(Clone, Debug)]
pub struct CollisionConstraint {
    pub link: String,
    pub interval: usize,
    /// The swept box's centre, shared with its [`CollisionGroup`] and the
    /// box's other constraints.
    pub occupancy_center: SharedCentre,
    pub obstacle_center: Vec3,
    /// Facet normals `n` and `d_n ≥ Σ_l |n·g_l|` (rounded up). A normal
    /// equal to an earlier one, or to its negative, is not stored: its facet
    /// inequality is the same (`|−n·x| = |n·x|`, and `d_{−n} = d_n` since
    /// outward rounding is symmetric), and the first of equal maxima is the
    /// active facet either way.
    facets: Facets,
    /// `d_n` of the facets whose normals are the coordinate axes
    /// (`±e_x, ±e_y, ±e_z`, always stored), per axis: their excesses
    /// `|rel_c| − d` are the box-to-box gaps, which bound `h` from above
    /// ([`AxisScreen`]).
    axis_offsets: [f64; 3],
}

/// Facets stored column by column (`n_x`, `n_y`, `n_z`, `d`, each
/// `len` long), so that the optimiser's scan over them runs in vector lanes.
/// Their `Debug` shows the contents, not the identity.
#[derive(Clone, Default)]
struct Facets {
    /// Unique to this set of facets (clones share it): what a
    /// [`FacetWindow`] filled from them is keyed by.
    id: u64,
    len: usize,
    columns: Vec<f64>,
    /// `≥ ‖n‖₂` of every normal, and `≥ |d_n|` of every finite offset
    /// (the facet windows' bounds).
    normal_bound: f64,
    offset_bound: f64,
}

impl std::fmt::Debug for Facets {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Facets").field("len", &self.len).field("columns", &self.columns).field("normal_bound", &self.normal_bound).field("offset_bound", &self.offset_bound).finish()
    }
}

impl Facets {
    #[cfg(test)]
    fn from_rows(rows: &[(Vec3, f64)]) -> Self {
        let normals: Vec<Vec3> = rows.iter().map(|r| r.0).collect();
        let mut columns = Self::normal_columns(&normals);
        columns.extend(rows.iter().map(|r| r.1));
        Self::from_columns(columns)
    }

    /// The normals' `x`, `y` and `z` columns, one after the other, with room
    /// for the offsets' column.
    fn normal_columns(normals: &[Vec3]) -> Vec<f64> {
        let mut columns = Vec::with_capacity(4 * normals.len());
        for c in 0..3 {
            columns.extend(normals.iter().map(|n| n[c]));
        }
        columns
    }

    /// The facets of the normals with their offsets `d_n ≥ Σ_g |n·g|` for
    /// the generators ([`facet_offsets_into`]).
    fn new(normals: &[Vec3], gens: &[Vec3]) -> Self {
        let len = normals.len();
        let mut columns = Self::normal_columns(normals);
        columns.resize(4 * len, 0.0);
        let (xyz, d) = columns.split_at_mut(3 * len);
        let (x, yz) = xyz.split_at(len);
        let (y, z) = yz.split_at(len);
        facet_offsets_into(x, y, z, gens, d);
        Self::from_columns(columns)
    }

    /// The facets whose `n_x`, `n_y`, `n_z` and `d` columns these are.
    fn from_columns(columns: Vec<f64>) -> Self {
        assert_eq!(columns.len() % 4, 0, "Facets: four columns");
        let len = columns.len() / 4;
        let (x, rest) = columns.split_at(len);
        let (y, rest) = rest.split_at(len);
        let (z, offsets) = rest.split_at(len);
        let offset_bound = offsets.iter().filter(|d| d.is_finite()).fold(0.0, |m: f64, d| m.max(d.abs()));
        let normal_bound = Self::normal_bound(x, y, z);
        Self::with_bounds(columns, normal_bound, offset_bound)
    }

    /// `≥ ‖n‖₂` of every normal of these columns: `fl(x² + y² + z²)` and
    /// its square root are within `5u` of the exact values (and of `1e-300`
    /// for underflow), which the factor covers.
    fn normal_bound(x: &[f64], y: &[f64], z: &[f64]) -> f64 {
        let squares = (0..x.len()).fold(0.0, |m: f64, i| m.max(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]));
        squares.sqrt() * (1.0 + 1e-13) + 1e-300
    }

    /// The facets of these columns with their bounds already known.
    fn with_bounds(columns: Vec<f64>, normal_bound: f64, offset_bound: f64) -> Self {
        assert_eq!(columns.len() % 4, 0, "Facets: four columns");
        let len = columns.len() / 4;
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let id = NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Facets { id, len, columns, normal_bound, offset_bound }
    }

    fn columns(&self) -> (&[f64], &[f64], &[f64], &[f64]) {
        let (x, rest) = self.columns.split_at(self.len);
        let (y, rest) = rest.split_at(self.len);
        let (z, d) = rest.split_at(self.len);
        (x, y, z, d)
    }

    fn get(&self, i: usize) -> (Vec3, f64) {
        let (x, y, z, d) = self.columns();
        ([x[i], y[i], z[i]], d[i])
    }

    /// `n·rel` and `|n·rel| − d_n` of facet `i`.
    #[inline]
    fn dot_and_excess(&self, i: usize, rel: &Vec3) -> (f64, f64) {
        let (x, y, z, d) = self.columns();
        let dot = x[i] * rel[0] + y[i] * rel[1] + z[i] * rel[2];
        (dot, dot.abs() - d[i])
    }
}

/// What [`CollisionConstraint::active_facet_windowed`] remembers of its
/// last full scan: the constraint and point, and the facets that can hold
/// the maximum at any point within `radius / normal_bound` of it. A window
/// passed another constraint's facets starts afresh.
#[derive(Clone, Debug)]
pub struct FacetWindow {
    /// How far (m) a facet's excess may move, `‖n‖` times the distance from
    /// the point of the last full scan: the kept facets are those within
    /// twice this (and the rounding slack) of the maximum there.
    radius: f64,
    /// The [`Facets::id`] it was filled from (0: none).
    owner: u64,
    reference: Option<Vec3>,
    kept: Vec<u32>,
    /// The kept facets' `(n_x, n_y, n_z, d)`, next to each other.
    rows: Vec<[f64; 4]>,
    /// Scratch of a full scan: the facets it kept so far, with their excesses.
    seen: Vec<(u32, f64)>,
}

impl FacetWindow {
    /// An empty window of the given radius (the first scan fills it).
    pub fn new(radius: f64) -> Self {
        FacetWindow { radius, owner: 0, reference: None, kept: Vec::new(), rows: Vec::new(), seen: Vec::new() }
    }

    /// Facets the last full scan kept (all facets can hold the maximum
    /// only when this is the facet count).
    pub fn kept(&self) -> usize {
        self.kept.len()
    }
}

/// Relative bound on one facet excess's rounding error at a point
/// (`≥ 5u`, with room for the underflow of its three products; proof
/// `collision_constraints.md`, "Facet windows").
const WINDOW_SLACK: f64 = 1e-12;

/// `‖a − b‖₂` in floats: within `5u` of the exact value (and `1e-300`
/// of underflow), which the window test's factor covers.
fn distance(a: &Vec3, b: &Vec3) -> f64 {
    let (x, y, z) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    (x * x + y * y + z * z).sqrt()
}

/// The axis-aligned hull of a swept box over every `k`: per axis, the
/// range of the centre polynomial plus the generators' absolute sum
/// (rounded up).
fn occupancy_hull(occ: &Occupancy) -> [Interval; 3] {
    std::array::from_fn(|c| {
        let occ_r = occ.generators.iter().fold(0.0, |acc, g| add_up(acc, g[c].abs()));
        occ.center[c].range() + Interval::centered(0.0, occ_r)
    })
}

/// Whether two axis-aligned boxes share a point (touching counts).
fn hulls_meet(a: &[Interval; 3], b: &[Interval; 3]) -> bool {
    (0..3).all(|c| a[c].intersection(b[c]).is_some())
}

/// `d_n ≥ Σ_g |n·g|` for every normal: the float dot products' magnitudes
/// summed with upward rounding, plus one bound on all their rounding errors.
/// Each `fl(n₀g₀ + n₁g₁ + n₂g₂)` (left to right, three operations deep)
/// differs from `n·g` by at most `γ₃ Σ_i |n_i g_i|` and twice the underflow
/// of its three products, and `Σ_g Σ_i |n_i g_i| ≤ max_i |n_i| · Σ_g ‖g‖₁`;
/// so [`dot_error_up`] of that product over all `3·|gens|` products covers
/// the sum of the errors (proof `collision_constraints.md`, "Facet offsets").
/// The inner loop is plain float arithmetic and an upward step, the same for
/// every normal, so it is computed generator by generator over all normals,
/// which are given column by column (`x`, `y`, `z`) so that it runs in
/// vector lanes; the offsets are written into `d`.
///
/// # Panics
/// If a normal or a generator is not finite, or the columns and `d` differ
/// in length.
#[track_caller]
fn facet_offsets_into(x: &[f64], y: &[f64], z: &[f64], gens: &[Vec3], d: &mut [f64]) {
    use crate::interval::round::DotError;
    let l1 = gens.iter().flatten().fold(0.0, |acc, v| add_up_nonneg(acc, v.abs()));
    d.fill(0.0);
    add_abs_dots_into(x, y, z, gens, d);
    let error = DotError::new(3, 3 * gens.len());
    for i in 0..d.len() {
        let n_max = x[i].abs().max(y[i].abs()).max(z[i].abs());
        d[i] = add_up_nonneg(d[i], error.of(mul_up_nonneg(n_max, l1)));
    }
}

/// The loop of [`facet_offsets_into`]: each `|fl(n·g)|` added to `d`
/// (rounded up), generator by generator over all normals.
///
/// # Panics
/// As [`facet_offsets_into`].
#[track_caller]
fn add_abs_dots_into(x: &[f64], y: &[f64], z: &[f64], gens: &[Vec3], d: &mut [f64]) {
    let len = d.len();
    assert!(x.len() == len && y.len() == len && z.len() == len, "collision facets: columns of unequal length");
    assert!(x.iter().chain(y).chain(z).chain(gens.iter().flatten()).all(|v| v.is_finite()), "collision facets: a non-finite normal or generator");
    for g in gens {
        // Along an axis (the merged generators come first) the float dot
        // product is one product plus two signed zeros: `|fl(n_c a)|`,
        // which is `fl(|n_c| a)` (rounding to nearest is symmetric).
        let zeros = g.map(|v| v == 0.0);
        let axis = match zeros {
            [false, true, true] => Some((x, g[0])),
            [true, false, true] => Some((y, g[1])),
            [true, true, false] => Some((z, g[2])),
            _ => None,
        };
        if let Some((column, a)) = axis {
            for i in 0..len {
                d[i] = add_up_nonneg(d[i], column[i].abs() * a.abs());
            }
            continue;
        }
        for i in 0..len {
            d[i] = add_up_nonneg(d[i], (x[i] * g[0] + y[i] * g[1] + z[i] * g[2]).abs());
        }
    }
}

/// The unit normals of the generator pairs' cross products (those not
/// nearly parallel), and the coordinate axes, written into `normals`
/// without a normal equal to an earlier one up to sign and signed zeros;
/// returns where each axis is stored.
fn facet_normals_into(gens: &[Vec3], normals: &mut Vec<Vec3>, seen: &mut crate::constraints::word_hash::KeySet3) -> [usize; 3] {
    normals.clear();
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
    seen.clear(normals.len());
    normals.retain(|n| {
        // `+ 0.0` maps −0 to +0, so n and −n share one key up to the sign.
        let sign = if n.iter().find(|x| **x != 0.0).is_some_and(|x| *x < 0.0) { -1.0 } else { 1.0 };
        seen.insert(n.map(|x| (sign * x + 0.0).to_bits()))
    });
    // The axes were appended, so each is stored, or an earlier normal
    // equal to it up to sign and signed zeros is.
    std::array::from_fn(|c| {
        let is_axis = |n: &Vec3| n[c].abs() == 1.0 && n[(c + 1) % 3] == 0.0 && n[(c + 2) % 3] == 0.0;
        normals.iter().position(is_axis).expect("every axis is a stored normal")
    })
}

/// Per coordinate axis, the upward sum of `|a|` over the generators
/// `a e_c` along it (in their order; zero generators add nothing), with
/// every other generator, in order, given to `off_axis`.
fn axis_sums<'a>(gens: impl IntoIterator<Item = &'a Vec3>, mut off_axis: impl FnMut(&'a Vec3)) -> [f64; 3] {
    let mut lengths = [0.0f64; 3];
    for g in gens {
        match on_axis(g) {
            Some(Some(c)) => lengths[c] = add_up_nonneg(lengths[c], g[c].abs()),
            Some(None) => {}
            None => off_axis(g),
        }
    }
    lengths
}

/// [`axis_sums`] of generators that all lie on the axes, or `None` if one
/// has two non-zero entries or a non-finite one.
fn axis_lengths<'a>(gens: impl IntoIterator<Item = &'a Vec3>) -> Option<[f64; 3]> {
    let mut all_on_axes = true;
    let lengths = axis_sums(gens, |_| all_on_axes = false);
    all_on_axes.then_some(lengths)
}

/// The axis a generator lies on, `Some(None)` for a zero one, `None` for
/// any other (a non-finite entry is kept as it is, and refused later).
fn on_axis(g: &Vec3) -> Option<Option<usize>> {
    match g.iter().filter(|&&x| x != 0.0).count() {
        0 => Some(None),
        1 if g.iter().all(|x| x.is_finite()) => Some(g.iter().position(|&x| x != 0.0)),
        _ => None,
    }
}

/// A swept box's facet normals and the part of their offsets that its own
/// generators off the axes give, formed once for all its obstacles whose
/// generators lie on the coordinate axes (every axis-aligned box): the
/// buffered zonotope of such an obstacle differs from another's only in
/// the lengths of its three axis generators, and the normals are formed
/// with unit axes, so they are the same for each (proof
/// `collision_constraints.md`, "Normals shared by a swept box's obstacles").
struct BoxFacets {
    /// The normals' `x`, `y` and `z` columns ([`Facets::normal_columns`]).
    columns: Vec<f64>,
    len: usize,
    /// Where each coordinate axis is among the normals.
    axes: [usize; 3],
    /// `Σ |fl(n·g)|` (rounded up) over the box's generators off the axes.
    partial: Vec<f64>,
    /// The box's own axis generators' lengths (summed per axis, rounded up).
    own_axis: [f64; 3],
    /// `≥ Σ_g ‖g‖₁` over the generators off the axes, and their count.
    off_l1: f64,
    off_count: usize,
    /// The largest `|n_i|` of every normal, and `≥ ‖n‖₂` of every normal
    /// ([`Facets::normal_bound`]).
    n_max: f64,
    normal_bound: f64,
}

impl BoxFacets {
    fn new(occ: &Occupancy, scratch: &mut FacetScratch) -> Self {
        let FacetScratch { gens, normals, seen } = scratch;
        gens.clear();
        gens.extend([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        let own_axis = axis_sums(&occ.generators, |g| gens.push(*g));
        let axes = facet_normals_into(gens, normals, seen);
        let off = &gens[3..];
        let len = normals.len();
        let columns = Facets::normal_columns(normals);
        let (x, yz) = columns.split_at(len);
        let (y, z) = yz.split_at(len);
        let mut partial = vec![0.0; len];
        add_abs_dots_into(x, y, z, off, &mut partial);
        let off_l1 = off.iter().flatten().fold(0.0, |acc, v| add_up_nonneg(acc, v.abs()));
        let n_max = x.iter().chain(y).chain(z).fold(0.0f64, |m, v| m.max(v.abs()));
        let normal_bound = Facets::normal_bound(x, y, z);
        BoxFacets { columns, len, axes, partial, own_axis, off_l1, off_count: off.len(), n_max, normal_bound }
    }

    /// The facets against an obstacle whose generators, summed per axis,
    /// have the lengths `obstacle_axis`. The merged axis generators
    /// `(A_c + a_c) e_c` are added to the partial offsets, then one error
    /// term for all the generators, with the largest `|n_i|` over every
    /// normal in place of each normal's own (a bound on each); one pass per
    /// facet.
    fn facets(&self, obstacle_axis: &[f64; 3]) -> Facets {
        use crate::interval::round::DotError;
        let len = self.len;
        let axis_len: [f64; 3] = std::array::from_fn(|c| add_up_nonneg(self.own_axis[c], obstacle_axis[c]));
        assert!(axis_len.iter().all(|a| a.is_finite()), "collision facets: a non-finite generator");
        let l1 = axis_len.iter().fold(self.off_l1, |acc, a| add_up_nonneg(acc, *a));
        let count = self.off_count + axis_len.iter().filter(|&&a| a > 0.0).count();
        let error = DotError::new(3, 3 * count).of(mul_up_nonneg(self.n_max, l1));
        let mut columns = Vec::with_capacity(4 * len);
        columns.extend_from_slice(&self.columns);
        columns.extend_from_slice(&self.partial);
        let (xyz, d) = columns.split_at_mut(3 * len);
        let (x, yz) = xyz.split_at(len);
        let (y, z) = yz.split_at(len);
        let [ax, ay, az] = axis_len;
        let mut offset_bound = 0.0f64;
        for i in 0..len {
            // `|fl(n·a e_c)| = fl(|n_c|·a)` ([`add_abs_dots_into`]); a zero
            // length is no generator.
            let mut di = d[i];
            if ax > 0.0 {
                di = add_up_nonneg(di, x[i].abs() * ax);
            }
            if ay > 0.0 {
                di = add_up_nonneg(di, y[i].abs() * ay);
            }
            if az > 0.0 {
                di = add_up_nonneg(di, z[i].abs() * az);
            }
            di = add_up_nonneg(di, error);
            if di.is_finite() {
                offset_bound = offset_bound.max(di);
            }
            d[i] = di;
        }
        Facets::with_bounds(columns, self.normal_bound, offset_bound)
    }
}

/// The generators of the buffered zonotope, zero ones left out and every
/// generator along one coordinate axis summed into one per axis (its length
/// rounded up), placed first: `Σ β_i a_i e_c` over `β ∈ [−1, 1]` is the
/// segment `[−Σ|a_i|, Σ|a_i|] e_c`, so the zonotope is the same (or, by the
/// rounding, larger), with fewer generators and no facet normals that differ
/// from another only by rounding (proof `collision_constraints.md`,
/// "Parallel axis generators"). Written into `out` (cleared first).
fn merged_generators_into<'a>(gens: impl Iterator<Item = &'a Vec3> + Clone, out: &mut Vec<Vec3>) {
    let axis_len = axis_sums(gens.clone(), |_| {});
    out.clear();
    out.extend((0..3).filter(|&c| axis_len[c] > 0.0).map(|c| {
        let mut e = [0.0; 3];
        e[c] = axis_len[c];
        e
    }));
    out.extend(gens.filter(|g| on_axis(g).is_none()).copied());
}

/// What building one constraint's facets needs beside its inputs, kept
/// between constraints so that a set of them allocates it once per thread.
#[derive(Default)]
struct FacetScratch {
    gens: Vec<Vec3>,
    normals: Vec<Vec3>,
    seen: crate::constraints::word_hash::KeySet3,
}

fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl CollisionConstraint {
    /// Number of facet normals tested.
    pub fn facet_count(&self) -> usize {
        self.facets.len
    }

    /// The facets as (unit normal, `d_n`).
    pub fn facets(&self) -> impl Iterator<Item = (Vec3, f64)> + '_ {
        (0..self.facets.len).map(|i| self.facets.get(i))
    }

    /// `max_n (|n·rel| − d_n)` over the facets, with the active facet's
    /// (the first that attains the maximum) normal signed toward `rel`
    /// (floating point, for the optimiser).
    ///
    /// One pass in four independent lanes, each keeping its first largest
    /// excess and where it was; the first facet of the whole scan that
    /// attains the maximum is then the earliest of the lanes' that attain
    /// it (the maximum of non-NaN values does not depend on the order they
    /// are visited in). That is the facet a single pass keeping the first
    /// strict improvement selects (test `active_facet_equals_the_single_pass`).
    pub fn active_facet(&self, rel: &Vec3) -> (f64, Vec3) {
        let (x, y, z, d) = self.facets.columns();
        let mut lanes = [f64::NEG_INFINITY; 4];
        let mut at = [usize::MAX; 4];
        let ((xs, _), (ys, _), (zs, _), (ds, _)) = (x.as_chunks::<4>(), y.as_chunks::<4>(), z.as_chunks::<4>(), d.as_chunks::<4>());
        for (chunk, (((xs, ys), zs), ds)) in xs.iter().zip(ys).zip(zs).zip(ds).enumerate() {
            for l in 0..4 {
                let v = (xs[l] * rel[0] + ys[l] * rel[1] + zs[l] * rel[2]).abs() - ds[l];
                if v > lanes[l] {
                    lanes[l] = v;
                    at[l] = 4 * chunk + l;
                }
            }
        }
        let mut best = lanes.into_iter().fold(f64::NEG_INFINITY, |m, v| if v > m { v } else { m });
        let mut first = (0..4).filter(|&l| lanes[l] == best).map(|l| at[l]).min().unwrap_or(usize::MAX);
        // The tail comes after every lane's facets: only a strict
        // improvement moves the first maximum there.
        for i in xs.len() * 4..self.facets.len {
            let v = self.facets.dot_and_excess(i, rel).1;
            if v > best {
                best = v;
                first = i;
            }
        }
        // No facet improves on −∞ when all are NaN or have an infinite `d_n`.
        self.facet_result(best, first, rel)
    }

    /// [`CollisionConstraint::active_facet`], bit for bit, scanning only the
    /// facets `window` keeps: those that can hold the maximum anywhere within
    /// its radius of the point it was last filled at. A point outside it (or
    /// the first call) gets the full scan, which refills the window there.
    ///
    /// Every facet's excess moves by at most `‖n‖·‖rel − ref‖` between the
    /// two points; a facet more than twice the radius (plus four rounding
    /// slacks) below the reference maximum therefore stays strictly below
    /// the reference maximiser's float value, so the first float maximum is
    /// among the kept facets, which are scanned in their stored order
    /// (proof `collision_constraints.md`, "Facet windows"; test
    /// `windowed_scan_equals_the_full_scan`).
    pub fn active_facet_windowed(&self, rel: &Vec3, window: &mut FacetWindow) -> (f64, Vec3) {
        if !ordinary(rel) {
            return self.active_facet(rel);
        }
        if window.owner != self.facets.id {
            window.owner = self.facets.id;
            window.reference = None;
        }
        if let Some(reference) = window.reference.filter(|r| self.facets.normal_bound * distance(rel, r) * (1.0 + 1e-13) + 1e-300 <= window.radius) {
            debug_assert!(ordinary(&reference));
            let mut best = f64::NEG_INFINITY;
            let mut first = usize::MAX;
            for (&i, row) in window.kept.iter().zip(&window.rows) {
                let v = (row[0] * rel[0] + row[1] * rel[1] + row[2] * rel[2]).abs() - row[3];
                if v > best {
                    best = v;
                    first = i as usize;
                }
            }
            return self.facet_result(best, first, rel);
        }
        self.refill(rel, window)
    }

    /// The full scan at `rel` (an [`ordinary`] point), keeping in `window`
    /// (in order, with copies of their rows) the facets within
    /// `2·radius + 4·slack` of the maximum. One pass: a facet below the
    /// running maximum less that margin is below the final one's.
    fn refill(&self, rel: &Vec3, window: &mut FacetWindow) -> (f64, Vec3) {
        let l1 = rel.iter().fold(0.0, |acc, c| add_up_nonneg(acc, c.abs()));
        let radius = window.radius;
        let slack = mul_up_nonneg(WINDOW_SLACK, add_up_nonneg(add_up_nonneg(add_up_nonneg(1.0, mul_up_nonneg(self.facets.normal_bound, l1)), mul_up_nonneg(2.0, radius)), self.facets.offset_bound));
        let margin = add_up_nonneg(mul_up_nonneg(2.0, radius), mul_up_nonneg(4.0, slack));
        let mut best = f64::NEG_INFINITY;
        let mut first = usize::MAX;
        let mut floor = f64::NEG_INFINITY;
        window.seen.clear();
        for i in 0..self.facets.len {
            let v = self.facets.dot_and_excess(i, rel).1;
            if v > best {
                best = v;
                first = i;
                floor = sub_down(best, margin);
            }
            if v >= floor {
                window.seen.push((i as u32, v));
            }
        }
        window.seen.retain(|&(_, v)| v >= floor);
        window.kept.clear();
        window.kept.extend(window.seen.iter().map(|&(i, _)| i));
        window.rows.clear();
        window.rows.extend(window.kept.iter().map(|&i| {
            let (n, d) = self.facets.get(i as usize);
            [n[0], n[1], n[2], d]
        }));
        window.reference = Some(*rel);
        self.facet_result(best, first, rel)
    }

    /// The value and signed direction of facet `first` holding `best`, or
    /// `(−∞, 0)` when no facet exceeds −∞.
    fn facet_result(&self, best: f64, first: usize, rel: &Vec3) -> (f64, Vec3) {
        if best == f64::NEG_INFINITY {
            return (best, [0.0; 3]);
        }
        let (x, y, z, _) = self.facets.columns();
        let (dot, v) = self.facets.dot_and_excess(first, rel);
        (v, [x[first], y[first], z[first]].map(|c| c * dot.signum()))
    }

    /// `max_n (|n·rel| − d_n)`, or a value `≥ stop` as soon as the facets
    /// seen reach `stop` (then the constraint value `−max` is `≤ −stop`).
    /// Four facets at a time, in lanes, with the test after each four: the
    /// maximum of non-NaN values does not depend on the order. A NaN facet
    /// value could hide its lane's neighbours, so a `rel` that is not
    /// [`ordinary`] gets [`CollisionConstraint::active_facet`]'s maximum, in
    /// full (the value [`CollisionConstraint::eval`] gives).
    fn max_excess(&self, rel: &Vec3, stop: f64) -> f64 {
        if !ordinary(rel) {
            return self.active_facet(rel).0;
        }
        let (x, y, z, d) = self.facets.columns();
        let ((xs, _), (ys, _), (zs, _), (ds, _)) = (x.as_chunks::<4>(), y.as_chunks::<4>(), z.as_chunks::<4>(), d.as_chunks::<4>());
        let mut best = f64::NEG_INFINITY;
        for (((xs, ys), zs), ds) in xs.iter().zip(ys).zip(zs).zip(ds) {
            let v: [f64; 4] = std::array::from_fn(|l| (xs[l] * rel[0] + ys[l] * rel[1] + zs[l] * rel[2]).abs() - ds[l]);
            let m01 = if v[1] > v[0] { v[1] } else { v[0] };
            let m23 = if v[3] > v[2] { v[3] } else { v[2] };
            let m = if m23 > m01 { m23 } else { m01 };
            best = if m > best { m } else { best };
            if best >= stop {
                return best;
            }
        }
        for i in xs.len() * 4..self.facets.len {
            let v = self.facets.dot_and_excess(i, rel).1;
            best = if v > best { v } else { best };
        }
        best
    }

    /// The constraint, or `None` when the occupancy's bounding box over all
    /// `k` already misses the obstacle's (then every plan is free of it).
    pub fn relevant(occ: &Occupancy, obstacle: &BoxObstacle) -> Option<Self> {
        hulls_meet(&occupancy_hull(occ), &obstacle.bounding_box()).then(|| Self::new(occ, obstacle))
    }

    pub fn new(occ: &Occupancy, obstacle: &BoxObstacle) -> Self {
        Self::build(occ, std::sync::Arc::new(occ.center.clone()), &obstacle.scaled_axes(), obstacle.center, &mut FacetScratch::default())
    }

    /// [`CollisionConstraint::new`] with the centre already shared and the
    /// obstacle's generators already formed.
    fn build(occ: &Occupancy, occupancy_center: SharedCentre, obstacle_axes: &[Vec3; 3], obstacle_center: Vec3, scratch: &mut FacetScratch) -> Self {
        match axis_lengths(obstacle_axes) {
            Some(lengths) => Self::from_box_facets(occ, occupancy_center, &BoxFacets::new(occ, scratch), &lengths, obstacle_center),
            None => Self::build_oriented(occ, occupancy_center, obstacle_axes, obstacle_center, scratch),
        }
    }

    /// The constraint against an obstacle whose generators lie on the axes
    /// with the lengths `obstacle_axis`, from the box's shared normals.
    fn from_box_facets(occ: &Occupancy, occupancy_center: SharedCentre, shared: &BoxFacets, obstacle_axis: &[f64; 3], obstacle_center: Vec3) -> Self {
        let facets = shared.facets(obstacle_axis);
        let axis_offsets = shared.axes.map(|i| facets.get(i).1);
        CollisionConstraint { link: occ.link.clone(), interval: occ.interval, occupancy_center, obstacle_center, facets, axis_offsets }
    }

    /// The constraint against an obstacle with a generator off the axes:
    /// its normals depend on the obstacle's generators, so they are formed
    /// for it alone.
    fn build_oriented(occ: &Occupancy, occupancy_center: SharedCentre, obstacle_axes: &[Vec3; 3], obstacle_center: Vec3, scratch: &mut FacetScratch) -> Self {
        let FacetScratch { gens, normals, seen } = scratch;
        merged_generators_into(obstacle_axes.iter().chain(&occ.generators), gens);
        let axes = facet_normals_into(gens, normals, seen);
        let facets = Facets::new(normals, gens);
        let axis_offsets = axes.map(|i| facets.get(i).1);
        CollisionConstraint { link: occ.link.clone(), interval: occ.interval, occupancy_center, obstacle_center, facets, axis_offsets }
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
        self.upper_at(std::array::from_fn(|c| self.occupancy_center[c].eval_interval(k)))
    }

    /// Rigorous upper bound of `h(k)` over every `k ∈ [−1, 1]^n` (the centre
    /// polynomials' ranges over the box in place of their values).
    pub fn upper_over_all_k(&self) -> f64 {
        self.upper_at(std::array::from_fn(|c| self.occupancy_center[c].range()))
    }

    /// `−max_n (mig(n·(p − c_O)) − d_n)` rounded up, for a centre enclosure `p`.
    fn upper_at(&self, p: [Interval; 3]) -> f64 {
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
    groups: Vec<CollisionGroup>,
    /// The monomials of every group's centre, each formed once per `k`.
    basis: MonomialBasis,
    /// Built by the first [`CollisionSet::eval_max`] (the planner's
    /// optimiser evaluates rows, never the maximum, so it never pays for it).
    max_index: std::sync::OnceLock<MaxIndex>,
}

/// What [`CollisionSet::eval_max`] reads of every constraint, in group order
/// and in one allocation each.
#[derive(Clone, Debug)]
struct MaxIndex {
    /// The groups' `centre_in_basis`.
    centres: BasisPolysList<3>,
    /// Each constraint's [`AxisScreen`]: group `g`'s at
    /// `screen_ends[g − 1]..screen_ends[g]`.
    screens: Vec<AxisScreen>,
    screen_ends: Vec<u32>,
    /// Each group's centre in brief ([`CentreBriefs`]), or none when some
    /// monomial has a power the table does not hold (its value could then
    /// leave `[−1, 1]`).
    briefs: Option<CentreBriefs>,
}

impl MaxIndex {
    fn new(groups: &[CollisionGroup]) -> Self {
        let mut centres = BasisPolysList::default();
        let (mut screens, mut screen_ends) = (Vec::new(), Vec::with_capacity(groups.len()));
        for g in groups {
            centres.push(&g.centre_in_basis);
            screens.extend(g.constraints.iter().map(|c| AxisScreen { obstacle_center: c.obstacle_center, axis_offsets: c.axis_offsets }));
            screen_ends.push(u32::try_from(screens.len()).expect("CollisionSet: more than 2^32 constraints"));
        }
        let terms = || groups.iter().flat_map(|g| g.centre.iter()).flat_map(|p| p.terms());
        let vars = terms().flat_map(|(f, _)| f.iter()).map(|&(j, _)| j as usize + 1).max().unwrap_or(0);
        let in_table = terms().all(|(f, _)| f.iter().all(|&(_, e)| e as usize <= crate::constraints::PowTable::DEGREE));
        let briefs = in_table.then(|| {
            let mut b = CentreBriefs::new(vars);
            groups.iter().for_each(|g| b.push([&g.centre[0], &g.centre[1], &g.centre[2]]));
            b
        });
        MaxIndex { centres, screens, screen_ends, briefs }
    }

    /// Group `gi`'s screens.
    #[inline]
    fn screens(&self, gi: usize) -> &[AxisScreen] {
        &self.screens[if gi == 0 { 0 } else { self.screen_ends[gi - 1] as usize }..self.screen_ends[gi] as usize]
    }
}

/// Each swept centre's constant and linear terms, and a radius that the
/// float centre of [`BasisPolys::eval`] never leaves around them at any `k`
/// in `[−1, 1]^n`: `|p_fl − p̂_fl| ≤ R` with
/// `R = Σ_{nonlinear} |g| + (γ_{N+1} + γ_{n+1}) (|c| + Σ |g|)` (rounded up),
/// where `p̂_fl` is the float of `c + Σ_j a_j k_j` summed in `j` order and
/// `N` the number of terms. Why: every monomial's float lies in `[−1, 1]`
/// (products of factors in `[−1, 1]`, rounded to nearest), a linear one's
/// is `k_j` exactly; the nonlinear terms add at most their magnitudes; and
/// the two sums' roundings are bounded by Higham's `γ` (Lemma 3.1).
#[derive(Clone, Debug, Default)]
struct CentreBriefs {
    vars: usize,
    /// Per swept box and coordinate, `vars + 2` floats:
    /// `c, a_0, …, a_{n−1}, R`.
    rows: Vec<f64>,
}

impl CentreBriefs {
    fn new(vars: usize) -> Self {
        CentreBriefs { vars, rows: Vec::new() }
    }

    /// Appends the brief of one swept box's centre.
    fn push(&mut self, polys: [&crate::constraints::KPoly; 3]) {
        use crate::interval::round::{gamma_up, mul_up_nonneg};
        let vars = self.vars;
        for p in polys {
            let row = self.rows.len();
            self.rows.push(p.constant);
            self.rows.extend(std::iter::repeat_n(0.0, vars + 1));
            let (mut tail, mut all, mut terms) = (0.0, p.constant.abs(), 0usize);
            let mut seen = vec![false; vars];
            for (factors, g) in p.terms() {
                terms += 1;
                all = add_up_nonneg(all, g.abs());
                match factors {
                    [(j, 1)] if !seen[*j as usize] => {
                        seen[*j as usize] = true;
                        self.rows[row + 1 + *j as usize] = g;
                    }
                    _ => tail = add_up_nonneg(tail, g.abs()),
                }
            }
            let gammas = add_up_nonneg(gamma_up(terms + 1), gamma_up(vars + 1));
            self.rows[row + vars + 1] = add_up_nonneg(tail, mul_up_nonneg(gammas, all));
        }
    }

    /// `[lo, hi]` per coordinate, holding swept box `g`'s float centre at
    /// this `k` (`|k_j| ≤ 1`, at least `vars` entries).
    #[inline]
    fn enclosure(&self, g: usize, k: &[f64]) -> [(f64, f64); 3] {
        use crate::interval::round::{add_up, sub_down};
        let width = self.vars + 2;
        std::array::from_fn(|c| {
            let row = &self.rows[(3 * g + c) * width..(3 * g + c + 1) * width];
            let mid = row[1..=self.vars].iter().zip(k).fold(row[0], |acc, (a, x)| acc + a * x);
            (sub_down(mid, row[width - 1]), add_up(mid, row[width - 1]))
        })
    }
}

/// One swept box: its centre polynomials and the constraints against it.
#[derive(Clone, Debug)]
pub struct CollisionGroup {
    /// Shared with its constraints' `occupancy_center`.
    pub centre: SharedCentre,
    /// `centre` over the set's [`MonomialBasis`], for values (the same
    /// floats as `centre[c].eval_pw`).
    pub centre_in_basis: BasisPolys<3>,
    pub constraints: Vec<CollisionConstraint>,
}

/// The obstacle centre and axis offsets of one constraint: at a swept
/// centre `p`, with `rel = p − o`, its excess over the axis facets
/// `max_c (|rel_c| − d_c)` is that of the facet scan (for a normal `±e_c`
/// the scan's `n·rel` is exactly `±rel_c`: one exact product and two signed
/// zeros), so `u = −max_c (|rel_c| − d_c) ≥ h`. That needs `rel` finite
/// (`0 · ∞` is NaN): [`ordinary`] says when it is, and otherwise `u = +∞`.
#[derive(Clone, Copy, Debug)]
struct AxisScreen {
    obstacle_center: Vec3,
    axis_offsets: [f64; 3],
}

impl AxisScreen {
    /// `rel = p − o` and the upper bound `u ≥ h` at the swept centre `p`.
    #[inline]
    fn bound(&self, p: &Vec3) -> (Vec3, f64) {
        let rel: Vec3 = std::array::from_fn(|c| p[c] - self.obstacle_center[c]);
        if !ordinary(&rel) {
            return (rel, f64::INFINITY);
        }
        (rel, -largest_of_axes(|c| rel[c].abs() - self.axis_offsets[c]))
    }

    /// An upper bound of [`AxisScreen::bound`]'s `u` at every centre in the
    /// boxes `[lo_c, hi_c]`: its float steps are monotone, so
    /// `fl(p_c − o_c)` lies between `fl(lo_c − o_c)` and `fl(hi_c − o_c)`,
    /// and `fl(|·| − d)` is at least that of the smallest magnitude there.
    #[inline]
    fn bound_over(&self, boxes: &[(f64, f64); 3]) -> f64 {
        let ends: [Vec3; 2] = [std::array::from_fn(|c| boxes[c].0 - self.obstacle_center[c]), std::array::from_fn(|c| boxes[c].1 - self.obstacle_center[c])];
        if !ordinary(&ends[0]) || !ordinary(&ends[1]) {
            // The centre may not be ordinary (monotonicity gives
            // `|rel_c| ≤ max(|lo|, |hi|)` per coordinate).
            return f64::INFINITY;
        }
        -largest_of_axes(|c| {
            let (lo, hi) = (ends[0][c], ends[1][c]);
            let least = if lo > 0.0 {
                lo
            } else if hi < 0.0 {
                -hi
            } else {
                0.0
            };
            least - self.axis_offsets[c]
        })
    }
}

/// `max_c excess(c)` over the three axes, keeping the first of equal values
/// (as the facet scan compares: a strictly larger value replaces).
#[inline]
fn largest_of_axes(excess: impl Fn(usize) -> f64) -> f64 {
    (0..3).map(excess).fold(f64::NEG_INFINITY, |m, v| if v > m { v } else { m })
}

impl CollisionGroup {
    /// The swept box's centre at `k`, from [`CollisionSet::basis_values`]
    /// at `k`: the floats of `centre[c].eval_pw`.
    #[inline]
    pub fn centre_at(&self, basis_values: &[f64]) -> Vec3 {
        self.centre_in_basis.eval(basis_values)
    }
}

impl CollisionSet {
    /// Constraints of every occupancy against every obstacle that its
    /// bounding box can reach.
    pub fn new<'a>(occupancies: impl IntoIterator<Item = &'a Occupancy>, obstacles: &[BoxObstacle]) -> Self {
        use rayon::prelude::*;
        let occ: Vec<&Occupancy> = occupancies.into_iter().collect();
        // Each obstacle's generators and bounding box once, not per swept box.
        let prepared: Vec<([Vec3; 3], Option<[f64; 3]>, [Interval; 3])> = obstacles
            .iter()
            .map(|ob| {
                let axes = ob.scaled_axes();
                (axes, axis_lengths(&axes), ob.bounding_box())
            })
            .collect();
        let kept: Vec<(SharedCentre, UninternedPolys<3>, Vec<CollisionConstraint>)> = occ
            .par_iter()
            .map_init(FacetScratch::default, |scratch, o| {
                let hull = occupancy_hull(o);
                let mut near = obstacles.iter().zip(&prepared).filter(|(_, (_, _, bbox))| hulls_meet(&hull, bbox)).peekable();
                near.peek()?;
                let centre = std::sync::Arc::new(o.center.clone());
                // The box's normals once for all its axis-aligned obstacles.
                let mut shared: Option<BoxFacets> = None;
                let cs: Vec<CollisionConstraint> = near
                    .map(|(ob, (axes, lengths, _))| match lengths {
                        Some(lengths) => {
                            let shared = shared.get_or_insert_with(|| BoxFacets::new(o, scratch));
                            CollisionConstraint::from_box_facets(o, centre.clone(), shared, lengths, ob.center)
                        }
                        None => CollisionConstraint::build_oriented(o, centre.clone(), axes, ob.center, scratch),
                    })
                    .collect();
                // The centre's basis terms but for their indices, here in
                // parallel rather than in the serial interning below.
                let in_basis = UninternedPolys::new([&o.center[0], &o.center[1], &o.center[2]]);
                Some((centre, in_basis, cs))
            })
            .flatten()
            .collect();
        let mut builder = BasisBuilder::new();
        let groups = kept
            .into_iter()
            .map(|(centre, in_basis, cs)| CollisionGroup { centre, centre_in_basis: builder.intern_all(in_basis), constraints: cs })
            .collect::<Vec<_>>();
        CollisionSet { groups, basis: builder.finish(), max_index: std::sync::OnceLock::new() }
    }

    /// The swept boxes with constraints, each with its constraints (read
    /// only: [`CollisionSet::eval_max`] keeps copies of what it reads).
    pub fn groups(&self) -> &[CollisionGroup] {
        &self.groups
    }

    /// The basis's monomials at the table's `k`, for
    /// [`CollisionGroup::centre_at`].
    pub fn basis_values(&self, pw: &crate::constraints::PowTable) -> Vec<f64> {
        self.basis.values(pw)
    }

    pub fn len(&self) -> usize {
        self.groups.iter().map(|g| g.constraints.len()).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The largest `h(k)` over all constraints and its subgradient
    /// (floating point; `< 0` means every swept box misses every obstacle).
    ///
    /// Bound first, then scan. Each constraint gets an upper bound
    /// `u₀ ≥ h`: its axis facets' excess (three facets of its own scan) over
    /// an enclosure of its swept centre from the centre's constant and
    /// linear terms (`CentreBriefs`), so that most centres are never summed
    /// in full. The constraint with the largest `u₀` is scanned in full; its
    /// value `T` is a value the maximum reaches or exceeds. Every constraint
    /// with `u₀ < T`, or below a value already found before it, is not the
    /// first largest and is passed over. For the others the centre is
    /// summed, the axis bound `u` at it is tested the same way, and then the
    /// facets are scanned, each scan stopping as soon as it shows `h < T` or
    /// `h` at most the largest so far. A scan that stopped is never
    /// compared, so every value compared is exact, and the result is the
    /// first largest constraint in group order, the float of
    /// [`CollisionConstraint::eval`] (test
    /// `collision_set_max_agrees_with_individual_constraints`).
    ///
    /// The swept boxes are scanned in parallel. Each part keeps its first
    /// largest value; two parts combine to the larger, the earlier on a tie.
    /// So the value and the constraint chosen do not depend on how the work
    /// is split.
    pub fn eval_max(&self, k: &[f64], grad: &mut [f64]) -> f64 {
        self.eval_max_counted(k, grad).0
    }

    /// [`CollisionSet::eval_max`] and the work it did.
    pub fn eval_max_counted(&self, k: &[f64], grad: &mut [f64]) -> (f64, MaxWork) {
        use rayon::prelude::*;
        let pw = crate::constraints::PowTable::new(k);
        let values = self.basis_values(&pw);
        let earlier_on_ties = |a: PartBest, b: PartBest| if b.0 > a.0 { b } else { a };
        let (best, arg, work) = self
            .groups
            .par_chunks(GROUPS_PER_PART)
            .enumerate()
            .map(|(part, groups)| self.part_max(part * GROUPS_PER_PART, groups.len(), k, &values))
            .reduce(|| (f64::NEG_INFINITY, None, MaxWork::default()), |a, b| {
                let work = MaxWork { centres: a.2.centres + b.2.centres, scanned: a.2.scanned + b.2.scanned };
                let (v, arg, _) = earlier_on_ties(a, b);
                (v, arg, work)
            });
        grad.iter_mut().for_each(|g| *g = 0.0);
        if let Some((gi, ci, rel)) = arg {
            let group = &self.groups[gi];
            let dir = group.constraints[ci].active_facet(&rel).1;
            for c in 0..3 {
                group.centre[c].add_grad_pw(&pw, -dir[c], grad);
            }
        }
        (best, work)
    }

    /// The first largest constraint among the `count` groups from `first`
    /// on, bound first, then scanned, as [`CollisionSet::eval_max`] says;
    /// and the work done.
    fn part_max(&self, first: usize, count: usize, k: &[f64], values: &[f64]) -> PartBest {
        let groups = first..first + count;
        let index = self.max_index.get_or_init(|| MaxIndex::new(&self.groups));
        let screens = |gi: usize| index.screens(gi);
        // The float centre of group `gi` (that of `centre_at`), summed at
        // most once.
        let mut summed: Vec<Option<Vec3>> = vec![None; count];
        let mut centre = |gi: usize| -> Vec3 { *summed[gi - first].get_or_insert_with(|| index.centres.eval(gi, values)) };
        // A bound `u₀ ≥ u ≥ h` per constraint: from each centre's brief when
        // `k` is in the box, else from the centre itself (`u₀ = u`).
        let briefs = index.briefs.as_ref().filter(|b| k.len() >= b.vars && k.iter().all(|x| x.abs() <= 1.0));
        let mut bounded: Vec<(f64, usize, usize)> = Vec::with_capacity(groups.clone().map(|gi| screens(gi).len()).sum());
        for gi in groups.clone() {
            match briefs {
                Some(b) => {
                    let boxes = b.enclosure(gi, k);
                    bounded.extend(screens(gi).iter().enumerate().map(|(ci, s)| (s.bound_over(&boxes), gi, ci)));
                }
                None => {
                    let p = centre(gi);
                    bounded.extend(screens(gi).iter().enumerate().map(|(ci, s)| (s.bound(&p).1, gi, ci)));
                }
            }
        }
        let seed = bounded.iter().fold(None::<&(f64, usize, usize)>, |m, b| if m.is_none_or(|m| b.0 > m.0) { Some(b) } else { m });
        // `T`, the seed's value (−∞ when there is none: then nothing is
        // bounded out; never NaN, but kept out all the same).
        let floor = seed.map_or(f64::NEG_INFINITY, |&(_, gi, ci)| {
            let rel = screens(gi)[ci].bound(&centre(gi)).0;
            -self.groups[gi].constraints[ci].max_excess(&rel, f64::INFINITY)
        });
        let floor = if floor.is_nan() { f64::NEG_INFINITY } else { floor };
        // A scan reaching `cut` has shown `max excess > −T`, i.e. `h < T`.
        let cut = crate::interval::round::up(-floor);
        let (mut best, mut arg, mut work) = (f64::NEG_INFINITY, None, MaxWork::default());
        for &(u0, gi, ci) in &bounded {
            // Below `T`, or below a value already found earlier: not the
            // first largest.
            if u0 < floor || u0 < best {
                continue;
            }
            let (rel, u) = screens(gi)[ci].bound(&centre(gi));
            if u < floor || u < best {
                continue;
            }
            work.scanned += 1;
            // h = −max_n (|n·rel| − d): once one facet reaches −best, h ≤ best
            // and the pair cannot win; once one reaches `cut`, h < T.
            let m = self.groups[gi].constraints[ci].max_excess(&rel, (-best).min(cut));
            if m < cut && -m > best {
                best = -m;
                arg = Some((gi, ci, rel));
            }
        }
        work.centres = summed.iter().flatten().count();
        (best, arg, work)
    }
}

/// Is `rel` small enough that every facet value of the scan,
/// `fl(|n·rel|) − d_n` with `|n_i| ≤ 1` and `d_n` finite or `+∞`, is a
/// number (no `0 · ∞`, and no overflow of `n·rel` to meet `d_n = +∞`)? For
/// such `rel` [`CollisionConstraint::max_excess`]'s lane scan and
/// [`CollisionConstraint::active_facet`] find the same maximum; for any
/// other, `max_excess` takes the value from `active_facet`, as
/// [`CollisionConstraint::eval`] does.
#[inline]
fn ordinary(rel: &Vec3) -> bool {
    rel.iter().all(|x| x.abs() <= 1e300)
}

/// Swept boxes per part of [`CollisionSet::eval_max`]'s parallel scan.
const GROUPS_PER_PART: usize = 128;

/// A part's largest value, where it is, and the work it did.
type PartBest = (f64, Option<(usize, usize, Vec3)>, MaxWork);

/// What one [`CollisionSet::eval_max`] computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MaxWork {
    /// Swept centres summed in full (the rest were bounded from their
    /// constant and linear terms only).
    pub centres: usize,
    /// Constraints whose facets were scanned (the rest were bounded out).
    pub scanned: usize,
}

/// Exact dyadic arithmetic for the unit tests (the soundness suites' helper).
#[cfg(test)]
#[path = "../../tests/common/exact.rs"]
mod exact;

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn random_rotation(r: &mut impl Rng) -> [[f64; 3]; 3] {
        // Unit quaternion → rotation matrix.
        let mut q: [f64; 4] = std::array::from_fn(|_| r.gen_range(-1.0..1.0));
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        q.iter_mut().for_each(|x| *x /= n);
        let [w, x, y, z] = q;
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    }

    /// The single pass that `active_facet` replaced: the first strict
    /// improvement on −∞ wins.
    fn single_pass(rows: &[(Vec3, f64)], rel: &Vec3) -> (f64, Vec3) {
        let (mut best, mut dir) = (f64::NEG_INFINITY, [0.0; 3]);
        for (n, d) in rows {
            let dot = n[0] * rel[0] + n[1] * rel[1] + n[2] * rel[2];
            if dot.abs() - d > best {
                best = dot.abs() - d;
                dir = n.map(|x| x * dot.signum());
            }
        }
        (best, dir)
    }

    /// The two-pass scan gives the single pass's value and direction bit for
    /// bit: random facet sets of every length mod 4, with repeated offsets
    /// and normals (exact ties), signed zeros, NaN and infinite points and
    /// offsets.
    #[test]
    fn active_facet_equals_the_single_pass() {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut checked, mut ties) = (0usize, 0usize);
        let special = [0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        for _ in 0..20_000 {
            let len = r.gen_range(0..40);
            let mut rows: Vec<(Vec3, f64)> = Vec::with_capacity(len);
            for _ in 0..len {
                let row = if !rows.is_empty() && r.gen_bool(0.2) {
                    // A repeat of an earlier facet, possibly negated.
                    let (n, d) = rows[r.gen_range(0..rows.len())];
                    (if r.gen_bool(0.5) { n.map(|x| -x) } else { n }, d)
                } else {
                    let n: Vec3 = std::array::from_fn(|_| if r.gen_bool(0.1) { 0.0 } else { r.gen_range(-1.0..1.0) });
                    let d = if r.gen_bool(0.05) { f64::INFINITY } else if r.gen_bool(0.2) { 0.0 } else { r.gen_range(0.0..0.5) };
                    (n, d)
                };
                rows.push(row);
            }
            let rel: Vec3 = std::array::from_fn(|_| if r.gen_bool(0.03) { special[r.gen_range(0..special.len())] } else if r.gen_bool(0.1) { 0.0 } else { r.gen_range(-1.0..1.0) });
            let con = CollisionConstraint { link: String::new(), interval: 0, occupancy_center: std::sync::Arc::new(std::array::from_fn(|_| crate::constraints::KPoly::constant(0.0))), obstacle_center: [0.0; 3], facets: Facets::from_rows(&rows), axis_offsets: [0.0; 3] };
            let (want, got) = (single_pass(&rows, &rel), con.active_facet(&rel));
            assert_eq!(got.0.to_bits(), want.0.to_bits(), "value, {rows:?} at {rel:?}");
            assert_eq!(got.1.map(f64::to_bits), want.1.map(f64::to_bits), "direction, {rows:?} at {rel:?}");
            let excess: Vec<f64> = rows.iter().map(|(n, d)| (n[0] * rel[0] + n[1] * rel[1] + n[2] * rel[2]).abs() - d).collect();
            ties += (excess.iter().filter(|&&v| v == want.0).count() > 1) as usize;
            checked += 1;
        }
        assert!(checked == 20_000 && ties > 1_000, "{ties} of {checked} facet sets had tied maxima");
    }

    /// The windowed scan gives the full scan's value and direction bit for
    /// bit along random walks whose steps are far below, near and above the
    /// window's radius: random unit normals with repeated rows (exact ties)
    /// and offsets, infinite offsets, points on the axes, NaN and infinite
    /// points, radii from 0 to ∞, and windows moved between constraints.
    #[test]
    fn windowed_scan_equals_the_full_scan() {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(77);
        let (mut checked, mut windowed, mut refilled, mut ties) = (0usize, 0usize, 0usize, 0usize);
        let mut shared = FacetWindow::new(0.01);
        for case in 0..400 {
            let len = r.gen_range(0..60);
            let mut rows: Vec<(Vec3, f64)> = Vec::with_capacity(len);
            for _ in 0..len {
                if !rows.is_empty() && r.gen_bool(0.15) {
                    let (n, d) = rows[r.gen_range(0..rows.len())];
                    rows.push((if r.gen_bool(0.5) { n.map(|x| -x) } else { n }, d));
                    continue;
                }
                let mut n: Vec3 = std::array::from_fn(|_| if r.gen_bool(0.1) { 0.0 } else { r.gen_range(-1.0..1.0) });
                let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                n = if norm > 1e-6 { n.map(|x| x / norm) } else { [0.0, 0.0, 1.0] };
                let d = if r.gen_bool(0.03) { f64::INFINITY } else if r.gen_bool(0.1) && !rows.is_empty() { rows[0].1 } else { r.gen_range(0.0..0.1) };
                rows.push((n, d));
            }
            let con = CollisionConstraint { link: String::new(), interval: 0, occupancy_center: std::sync::Arc::new(std::array::from_fn(|_| crate::constraints::KPoly::constant(0.0))), obstacle_center: [0.0; 3], facets: Facets::from_rows(&rows), axis_offsets: [0.0; 3] };
            let radius = [0.0, 1e-9, 1e-3, 0.01, 0.1, f64::INFINITY][case % 6];
            let mut own = FacetWindow::new(radius);
            // Every fourth case uses one window across constraints.
            let window = if case % 4 == 0 { &mut shared } else { &mut own };
            let mut p: Vec3 = std::array::from_fn(|_| r.gen_range(-0.2..0.2));
            for step in 0..80 {
                let scale = 10f64.powf(r.gen_range(-6.0..0.0)) * 0.1;
                p = match step % 20 {
                    7 => p.map(|x| if r.gen_bool(0.5) { 0.0 } else { x }),
                    13 => p,
                    19 if r.gen_bool(0.2) => [[f64::NAN, f64::INFINITY, -f64::INFINITY][r.gen_range(0..3)], p[1], p[2]],
                    _ => std::array::from_fn(|c| if p[c].is_finite() { p[c] + r.gen_range(-scale..scale) } else { r.gen_range(-0.2..0.2) }),
                };
                let before = window.reference;
                let got = con.active_facet_windowed(&p, window);
                let want = con.active_facet(&p);
                assert_eq!(got.0.to_bits(), want.0.to_bits(), "value at {p:?}, radius {radius}, case {case}");
                assert_eq!(got.1.map(f64::to_bits), want.1.map(f64::to_bits), "direction at {p:?}, radius {radius}, case {case}");
                if ordinary(&p) {
                    if window.reference == Some(p) && before != Some(p) {
                        refilled += 1;
                    } else {
                        windowed += 1;
                    }
                }
                let excess: Vec<f64> = rows.iter().map(|(n, d)| (n[0] * p[0] + n[1] * p[1] + n[2] * p[2]).abs() - d).collect();
                ties += (excess.iter().filter(|&&v| v == want.0).count() > 1) as usize;
                checked += 1;
            }
        }
        eprintln!("windowed scan: {checked} points, {windowed} from a window, {refilled} refills, {ties} tied maxima");
        assert!(checked == 32_000 && windowed > 10_000 && refilled > 3_000 && ties > 1_000, "{windowed} windowed, {refilled} refills, {ties} ties of {checked}");
    }

    /// The axis screen's bound is the scan's own excess over the stored
    /// axis facets, bit for bit, so it is never below the constraint's value:
    /// random swept boxes (some generators on an axis, so an axis normal may
    /// come first as a cross product, with signed zeros) against axis-aligned
    /// and rotated obstacles.
    #[test]
    fn axis_screen_is_the_scan_over_the_axis_facets() {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let (mut checked, mut binding) = (0usize, 0usize);
        for _ in 0..300 {
            let gens: Vec<Vec3> = (0..r.gen_range(0..8))
                .map(|_| {
                    let mut g: Vec3 = std::array::from_fn(|_| r.gen_range(-0.05..0.05));
                    if r.gen_bool(0.3) {
                        let keep = r.gen_range(0..3);
                        (0..3).filter(|&c| c != keep).for_each(|c| g[c] = if r.gen_bool(0.5) { 0.0 } else { -0.0 });
                    }
                    g
                })
                .collect();
            let occ = Occupancy { link: String::new(), interval: 0, center: std::array::from_fn(|_| crate::constraints::KPoly::constant(0.0)), generators: gens };
            let half = std::array::from_fn(|_| r.gen_range(0.005..0.05));
            let mut obstacle = BoxObstacle::axis_aligned(std::array::from_fn(|_| r.gen_range(-0.2..0.2)), half);
            if r.gen_bool(0.5) {
                obstacle.rotation = random_rotation(&mut r);
            }
            let con = CollisionConstraint::new(&occ, &obstacle);
            let screen = AxisScreen { obstacle_center: con.obstacle_center, axis_offsets: con.axis_offsets };
            for _ in 0..10 {
                let p: Vec3 = std::array::from_fn(|_| if r.gen_bool(0.05) { 0.0 } else { r.gen_range(-0.3..0.3) });
                let (rel, u) = screen.bound(&p);
                let scan_over_axes = con
                    .facets()
                    .filter(|(n, _)| (0..3).any(|c| n[c].abs() == 1.0 && n[(c + 1) % 3] == 0.0 && n[(c + 2) % 3] == 0.0))
                    .map(|(n, d)| (n[0] * rel[0] + n[1] * rel[1] + n[2] * rel[2]).abs() - d)
                    .fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(u.to_bits(), (-scan_over_axes).to_bits(), "{rel:?}");
                let h = -con.max_excess(&rel, f64::INFINITY);
                assert!(u >= h, "bound {u} below the value {h}");
                binding += usize::from(u == h);
                checked += 1;
            }
        }
        // Often an axis facet is the active one (the bound is then exact).
        assert!(checked == 3_000 && binding > 300, "{binding} of {checked}");
    }

    /// The brief's enclosure holds the float centre that `eval_max` computes,
    /// at random `k` in the box and on its vertices, for random polynomials
    /// (linear, repeated and high-degree terms, large and tiny coefficients),
    /// and the screen's bound over it is never below the bound at the centre.
    #[test]
    fn centre_brief_encloses_the_float_centre() {
        use crate::constraints::{BasisBuilder, KPoly, PowTable};
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(41);
        let (mut checked, mut screens) = (0usize, 0usize);
        for _ in 0..200 {
            let polys: [KPoly; 3] = std::array::from_fn(|_| {
                let scale = if r.gen_bool(0.2) { 1e6 } else { 1.0 };
                let mut p = KPoly::constant(r.gen_range(-1.0..1.0) * scale);
                for _ in 0..r.gen_range(0..40) {
                    let factors: Vec<(usize, u8)> = match r.gen_range(0..4) {
                        0 | 1 => vec![(r.gen_range(0..7), 1)],
                        2 => vec![(r.gen_range(0..7), r.gen_range(1..=12))],
                        _ => vec![(r.gen_range(0..3), r.gen_range(1..4)), (r.gen_range(3..7), r.gen_range(1..4))],
                    };
                    p.push_term(&factors, r.gen_range(-1.0..1.0) * scale * if r.gen_bool(0.1) { 1e-12 } else { 1.0 });
                }
                p
            });
            let mut brief = CentreBriefs::new(7);
            brief.push([&polys[0], &polys[1], &polys[2]]);
            let mut builder = BasisBuilder::new();
            let in_basis = builder.rebase([&polys[0], &polys[1], &polys[2]]);
            let basis = builder.finish();
            for _ in 0..20 {
                let k: Vec<f64> = (0..7).map(|_| if r.gen_bool(0.3) { if r.gen_bool(0.5) { 1.0 } else { -1.0 } } else { r.gen_range(-1.0..1.0) }).collect();
                let p = in_basis.eval(&basis.values(&PowTable::new(&k)));
                let boxes = brief.enclosure(0, &k);
                for c in 0..3 {
                    assert!(boxes[c].0 <= p[c] && p[c] <= boxes[c].1, "coordinate {c}: {} outside [{}, {}]", p[c], boxes[c].0, boxes[c].1);
                    checked += 1;
                }
                let screen = AxisScreen { obstacle_center: std::array::from_fn(|c| p[c] + r.gen_range(-0.1..0.1)), axis_offsets: std::array::from_fn(|_| r.gen_range(0.0..0.05)) };
                assert!(screen.bound_over(&boxes) >= screen.bound(&p).1);
                screens += 1;
            }
        }
        assert!(checked == 12_000 && screens == 4_000);
    }

    /// The merged generators span the same zonotope, up to the rounding up
    /// of the summed axis lengths: along random directions (and the axes)
    /// the exact support `Σ_g |n·g|` of the merged set is at least the
    /// original's and at most a hair above it; no generator is zero and
    /// at most one lies on each axis.
    #[test]
    fn merged_generators_keep_the_zonotope() {
        use super::exact::Dy;
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut directions, mut merged_away) = (0usize, 0usize);
        for _ in 0..2_000 {
            let gens: Vec<Vec3> = (0..r.gen_range(0..16))
                .map(|_| {
                    let mut g: Vec3 = std::array::from_fn(|_| r.gen_range(-1.0..1.0));
                    match r.gen_range(0..4) {
                        0 => {
                            let c = r.gen_range(0..3);
                            g = std::array::from_fn(|i| if i == c { g[i] } else { 0.0 });
                        }
                        1 if r.gen_bool(0.2) => g = [0.0, -0.0, 0.0],
                        _ => {}
                    }
                    g
                })
                .collect();
            let mut merged = Vec::new();
            merged_generators_into(gens.iter(), &mut merged);
            merged_away += gens.len() - merged.len();
            assert!(merged.iter().all(|g| g.iter().any(|&x| x != 0.0)), "a zero generator kept: {merged:?}");
            for c in 0..3 {
                let on_axis = merged.iter().filter(|g| g[c] != 0.0 && g.iter().filter(|&&x| x != 0.0).count() == 1).count();
                assert!(on_axis <= 1, "axis {c} twice: {merged:?}");
            }
            let support = |set: &[Vec3], n: &Vec3| set.iter().fold(Dy::zero(), |acc, g| acc.add(&(0..3).fold(Dy::zero(), |dot, i| dot.add(&Dy::from_f64(n[i]).mul(&Dy::from_f64(g[i])))).abs()));
            let mut normals: Vec<Vec3> = (0..8).map(|_| std::array::from_fn(|_| r.gen_range(-1.0..1.0))).collect();
            normals.extend([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
            for n in &normals {
                let (before, after) = (support(&gens, n), support(&merged, n));
                assert!(before.le(&after), "support along {n:?} shrank: {gens:?} -> {merged:?}");
                assert!(after.approx() <= before.approx() * (1.0 + 1e-14) + 1e-300, "support along {n:?} grew: {} -> {}", before.approx(), after.approx());
                directions += 1;
            }
        }
        assert!(directions == 22_000 && merged_away > 1_000, "{directions}, {merged_away}");
    }

    /// The offsets are those of the plain loop (every generator's full dot
    /// product, summed upward), bit for bit, though generators along an axis
    /// take one product: random normals, axis generators of both signs with
    /// zeros of both signs beside them, and others, subnormals included.
    #[test]
    fn facet_offsets_of_axis_generators_are_the_plain_dot_products() {
        use crate::interval::round::{dot_error_up, mul_up_nonneg};
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let (mut compared, mut on_axis) = (0usize, 0usize);
        for _ in 0..2_000 {
            let pick = |r: &mut rand_chacha::ChaCha8Rng| match r.gen_range(0..8) {
                0 => 5e-324,
                1 => r.gen_range(-1e-300..1e-300),
                _ => r.gen_range(-1.0..1.0),
            };
            let normals: Vec<Vec3> = (0..r.gen_range(1..40)).map(|_| std::array::from_fn(|_| pick(&mut r))).collect();
            let gens: Vec<Vec3> = (0..r.gen_range(0..14))
                .map(|_| {
                    let mut g: Vec3 = std::array::from_fn(|_| pick(&mut r));
                    if r.gen_bool(0.5) {
                        let c = r.gen_range(0..3);
                        g = std::array::from_fn(|i| if i == c { g[i] } else if r.gen_bool(0.5) { 0.0 } else { -0.0 });
                    }
                    g
                })
                .collect();
            on_axis += gens.iter().filter(|g| g.iter().filter(|&&v| v == 0.0).count() == 2).count();
            let columns = Facets::normal_columns(&normals);
            let (x, yz) = columns.split_at(normals.len());
            let (y, z) = yz.split_at(normals.len());
            let mut d = vec![f64::NAN; normals.len()];
            facet_offsets_into(x, y, z, &gens, &mut d);
            let l1 = gens.iter().flatten().fold(0.0, |acc, v| add_up_nonneg(acc, v.abs()));
            for (n, got) in normals.iter().zip(&d) {
                let plain = gens.iter().fold(0.0, |acc, g| add_up_nonneg(acc, (n[0] * g[0] + n[1] * g[1] + n[2] * g[2]).abs()));
                let n_max = n[0].abs().max(n[1].abs()).max(n[2].abs());
                let want = add_up_nonneg(plain, dot_error_up(mul_up_nonneg(n_max, l1), 3, 3 * gens.len()));
                assert_eq!(got.to_bits(), want.to_bits(), "normal {n:?}, generators {gens:?}");
                compared += 1;
            }
        }
        assert!(compared > 30_000 && on_axis > 5_000, "{compared}, {on_axis}");
    }

    /// Every offset is at least the exact `Σ_g |n·g|` (dyadic arithmetic),
    /// and at most a hair above it: random normals and generators with
    /// zeros, subnormals and tiny values, and generators nearly orthogonal
    /// to the normal, where the float dot product is mostly rounding.
    #[test]
    fn facet_offsets_bound_the_exact_sums() {
        use super::exact::Dy;
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (mut compared, mut orthogonal) = (0usize, 0usize);
        for _ in 0..2_000 {
            let pick = |r: &mut rand_chacha::ChaCha8Rng| match r.gen_range(0..10) {
                0 => 0.0,
                1 => -0.0,
                2 => 5e-324,
                3 => r.gen_range(-1e-300..1e-300),
                _ => r.gen_range(-1.0..1.0),
            };
            let normals: Vec<Vec3> = (0..r.gen_range(0..30)).map(|_| std::array::from_fn(|_| pick(&mut r))).collect();
            let mut gens: Vec<Vec3> = (0..r.gen_range(0..20)).map(|_| std::array::from_fn(|_| pick(&mut r))).collect();
            if let Some(n) = normals.first() {
                let w: Vec3 = std::array::from_fn(|_| r.gen_range(-1.0..1.0));
                gens.push(cross(n, &w));
                orthogonal += 1;
            }
            let columns = Facets::normal_columns(&normals);
            let (x, yz) = columns.split_at(normals.len());
            let (y, z) = yz.split_at(normals.len());
            let mut d = vec![f64::NAN; normals.len()];
            facet_offsets_into(x, y, z, &gens, &mut d);
            for (n, got) in normals.iter().zip(&d) {
                let exact = gens.iter().fold(Dy::zero(), |acc, g| acc.add(&(0..3).fold(Dy::zero(), |dot, c| dot.add(&Dy::from_f64(n[c]).mul(&Dy::from_f64(g[c])))).abs()));
                assert!(exact.le(&Dy::from_f64(*got)), "normal {n:?}, generators {gens:?}: {got} below the exact sum {}", exact.approx());
                let l1: f64 = gens.iter().flatten().map(|x| x.abs()).sum();
                assert!(*got <= exact.approx() * (1.0 + 1e-13) + 1e-15 * l1 + 1e-300, "normal {n:?}: {got} far above {}", exact.approx());
                compared += 1;
            }
        }
        assert!(compared > 20_000 && orthogonal > 1_500, "{compared}, {orthogonal}");
    }

    /// The normals a swept box shares among its axis-aligned obstacles: for
    /// each obstacle every `d_n` is at least the exact dyadic `Σ |n·g|` over
    /// the true buffered generators (the obstacle's and the box's, before
    /// any merge) and within a hair of it; every facet normal of the true
    /// buffered zonotope is among the shared normals (up to sign and
    /// rounding), so the test is as tight as the per-obstacle build's; and
    /// the largest excess at random points is never below that build's.
    #[test]
    fn shared_box_facets_bound_each_obstacles_exact_sums() {
        use super::exact::Dy;
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(51);
        let (mut compared, mut normals_found, mut points, mut tighter) = (0usize, 0usize, 0usize, 0usize);
        let mut scratch = FacetScratch::default();
        for _ in 0..300 {
            let gens: Vec<Vec3> = (0..r.gen_range(0..9))
                .map(|_| {
                    let mut g: Vec3 = std::array::from_fn(|_| if r.gen_bool(0.05) { r.gen_range(-1e-300..1e-300) } else { r.gen_range(-0.05..0.05) });
                    if r.gen_bool(0.4) {
                        let keep = r.gen_range(0..3);
                        (0..3).filter(|&c| c != keep).for_each(|c| g[c] = if r.gen_bool(0.5) { 0.0 } else { -0.0 });
                    }
                    g
                })
                .collect();
            let occ = Occupancy { link: String::new(), interval: 0, center: std::array::from_fn(|_| crate::constraints::KPoly::constant(0.0)), generators: gens };
            let shared = BoxFacets::new(&occ, &mut scratch);
            for _ in 0..4 {
                let half: Vec3 = std::array::from_fn(|_| match r.gen_range(0..10) {
                    0 => 0.0,
                    1 => 5e-324,
                    _ => r.gen_range(0.005..0.3),
                });
                let obstacle = BoxObstacle::axis_aligned(std::array::from_fn(|_| r.gen_range(-0.2..0.2)), half);
                let axes = obstacle.scaled_axes();
                let lengths = axis_lengths(&axes).expect("an axis-aligned obstacle");
                let con = CollisionConstraint::from_box_facets(&occ, std::sync::Arc::new(occ.center.clone()), &shared, &lengths, obstacle.center);
                let truth: Vec<Vec3> = axes.iter().chain(&occ.generators).copied().collect();
                let l1: f64 = truth.iter().flatten().map(|x| x.abs()).sum();
                let facets: Vec<(Vec3, f64)> = con.facets().collect();
                for (n, d) in &facets {
                    let exact = truth.iter().fold(Dy::zero(), |acc, g| acc.add(&(0..3).fold(Dy::zero(), |dot, c| dot.add(&Dy::from_f64(n[c]).mul(&Dy::from_f64(g[c])))).abs()));
                    assert!(exact.le(&Dy::from_f64(*d)), "normal {n:?}: {d} below the exact sum {}", exact.approx());
                    assert!(*d <= exact.approx() * (1.0 + 1e-13) + 1e-15 * l1 + 1e-300, "normal {n:?}: {d} far above {}", exact.approx());
                    compared += 1;
                }
                for (c, &i) in shared.axes.iter().enumerate() {
                    let (n, d) = facets[i];
                    assert!(n[c].abs() == 1.0 && n[(c + 1) % 3] == 0.0 && n[(c + 2) % 3] == 0.0 && d == con.axis_offsets[c]);
                }
                // The true zonotope's facet normals (pairs not nearly parallel).
                let big: Vec<&Vec3> = truth.iter().filter(|g| g.iter().any(|x| x.abs() > 1e-6)).collect();
                for (i, a) in big.iter().enumerate() {
                    for b in &big[i + 1..] {
                        let m = cross(a, b);
                        let norm = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
                        if norm < 1e-6 {
                            continue;
                        }
                        let m = m.map(|x| x / norm);
                        let close = facets.iter().any(|(n, _)| (n[0] * m[0] + n[1] * m[1] + n[2] * m[2]).abs() > 1.0 - 1e-9);
                        assert!(close, "facet normal {m:?} of the buffered zonotope is not shared");
                        normals_found += 1;
                    }
                }
                let alone = {
                    let mut own = FacetScratch::default();
                    CollisionConstraint::build_oriented(&occ, std::sync::Arc::new(occ.center.clone()), &axes, obstacle.center, &mut own)
                };
                for _ in 0..20 {
                    let rel: Vec3 = std::array::from_fn(|_| r.gen_range(-0.5..0.5));
                    let (a, b) = (con.max_excess(&rel, f64::INFINITY), alone.max_excess(&rel, f64::INFINITY));
                    // The shared normals hold the per-obstacle build's (up to
                    // rounding) and, where an axis has no generator, more.
                    assert!(a >= b - 1e-12, "shared {a} below alone {b} at {rel:?}");
                    points += 1;
                    tighter += usize::from(a > b + 1e-12);
                }
            }
        }
        assert!(compared > 12_000 && normals_found > 15_000 && points == 24_000, "{compared}, {normals_found}, {points}");
        println!("shared box facets: {compared} offsets, {normals_found} zonotope normals, {points} points ({tighter} tighter than the per-obstacle build)");
    }

    /// The far-pair shortcut never changes the answer of the 15-axis test:
    /// random oriented boxes with centres spread around the shortcut's
    /// threshold (and far inside and outside it), thin boxes included.
    #[test]
    fn box_pair_shortcut_agrees_with_the_axis_test() {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut shortcut, mut checked) = (0usize, 0usize);
        for _ in 0..200_000 {
            let (ra, rb) = (random_rotation(&mut r), random_rotation(&mut r));
            let ha: [f64; 3] = std::array::from_fn(|_| if r.gen_bool(0.05) { r.gen_range(0.0..2e-6) } else { r.gen_range(0.001..0.3) });
            let hb: [f64; 3] = std::array::from_fn(|_| if r.gen_bool(0.05) { 0.0 } else { r.gen_range(0.001..0.3) });
            let ga: [Vec3; 3] = std::array::from_fn(|c| std::array::from_fn(|row| ra[row][c] * ha[c]));
            let gb: [Vec3; 3] = std::array::from_fn(|c| std::array::from_fn(|row| rb[row][c] * hb[c]));
            let reach = 1.7321 * (ha.iter().sum::<f64>() + hb.iter().sum::<f64>());
            let dir: Vec3 = std::array::from_fn(|_| r.gen_range(-1.0..1.0));
            let dn = dir.iter().map(|x| x * x).sum::<f64>().sqrt();
            let dist = reach * r.gen_range(0.2..2.0) * if r.gen_bool(0.3) { 1.0 + r.gen_range(-1e-5..1e-5) } else { 1.0 };
            let ca: Vec3 = std::array::from_fn(|_| r.gen_range(-1.0..1.0));
            let cb: Vec3 = std::array::from_fn(|i| ca[i] + dir[i] / dn * dist);
            let d = [cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]];
            let full = separating_axis_test(&d, &ga, &gb);
            assert_eq!(boxes_may_intersect(&ScaledBox::new(ca, ga), &ScaledBox::new(cb, gb)), full, "boxes {ha:?} {hb:?} at distance {dist} (shortcut reach {reach})");
            shortcut += (!full && dist > reach * (1.0 + 1e-6)) as usize;
            checked += 1;
        }
        assert!(checked == 200_000 && shortcut > 50_000, "{shortcut} of {checked} pairs took the shortcut");
    }
}
