//! Forward occupancy (MATH §7, ARMOUR): every collision box of the arm, the
//! tray and the object, swept over time interval `T_i` for all plans, as a
//! zonotope whose centre is a polynomial in `k` and whose generators do not
//! depend on `k`.
//!
//! Frame poses come from PZ forward kinematics of the joint-state enclosures
//! (tracking error included). A box `c_b + H y` (`y ∈ [−1, 1]³`) in a frame
//! with pose `(p, R)` occupies `p + R c_b + R H y`. The `k`-only part of
//! `p + R c_b` is the centre `P(k)` (but for terms below
//! `CENTRE_FOLD_BELOW` m); each of its other monomials `g x^α`
//! becomes a generator `g` (`|x^α| ≤ 1`, and a monomial mixing `k` with other
//! indeterminates is covered the same way), its remainder three axis
//! generators; each column `R_c h_c y_c` contributes `h_c` times the centre
//! and every coefficient of the column (treating every indeterminate of `R`
//! as free, so the generators are `k`-independent) and its remainder.
//! Finally generators beyond `max_generators` are boxed (sum of absolute
//! values per axis), which only enlarges the set. Proof: `proofs/occupancy.md`.

use crate::constraints::{k_factors_into, KPoly};
use crate::interval::round::{add_up, add_up_nonneg, mul_up_nonneg};
use crate::model::{CollisionBox, Model};
use crate::pz::{product_with_cutoff, MatMat, Pz};
use crate::spatial::{Mat3, Vec3, IDENTITY};

/// The swept volume of one collision box over one interval.
#[derive(Clone, Debug)]
pub struct Occupancy {
    pub link: String,
    pub interval: usize,
    /// Centre as a polynomial in `k`, per coordinate (base frame).
    pub center: [KPoly; 3],
    /// Generators, independent of `k`.
    pub generators: Vec<Vec3>,
}

impl Occupancy {
    /// Centre at `k` (floating point).
    pub fn center_at(&self, k: &[f64]) -> Vec3 {
        std::array::from_fn(|c| self.center[c].eval(k))
    }
}

fn flat(m: &Mat3) -> [f64; 9] {
    std::array::from_fn(|i| m[i / 3][i % 3])
}

/// Split a 3-vector PZ into its `k`-only polynomial centre and `k`-free generators.
fn split(p: &Pz<3>, n_joints: usize, gens: &mut GeneratorBoxing) -> [KPoly; 3] {
    let mut centre: [KPoly; 3] = std::array::from_fn(|c| KPoly::constant(p.center()[c]));
    // Per coordinate, k-terms below `CENTRE_FOLD_BELOW` m are summed into one
    // axis generator: the optimiser evaluates far fewer terms.
    let mut small = [0.0f64; 3];
    let mut m = Vec::new();
    // Most monomials have a factor other than `k`: one mask test per word
    // finds them before the monomial is read factor by factor.
    let k_lanes = p.lanes_where(|v| v.is_k() && (v.index() as usize) < n_joints);
    // The generators are handed over in one batch, in the order they are
    // found: the boxing sees the same sequence as when each was pushed, and
    // its per-call work is done once rather than per generator.
    let mut others: Vec<Vec3> = Vec::with_capacity(p.len());
    for i in 0..p.len() {
        let g = p.coeff(i);
        if p.only_in(i, &k_lanes) && k_factors_into(p, i, n_joints, &mut m) {
            for c in 0..3 {
                if g[c].abs() >= CENTRE_FOLD_BELOW {
                    centre[c].push_term(&m, g[c]);
                } else {
                    small[c] = add_up_nonneg(small[c], g[c].abs());
                }
            }
        } else {
            others.push(g);
        }
    }
    gens.extend(others.iter().copied());
    let r = p.remainder();
    for c in 0..3 {
        let rc = add_up_nonneg(r[c], small[c]);
        if rc > 0.0 {
            let mut e = [0.0; 3];
            e[c] = rc;
            gens.push(e);
        }
    }
    centre
}

/// Centre terms below this (m) become part of an axis generator; measured on
/// a planning iteration: 4.6× fewer terms, at most 0.2 mm wider.
pub const CENTRE_FOLD_BELOW: f64 = 1e-5;

/// A key whose ascending order is the descending order of `f64::total_cmp`.
fn descending_key(x: f64) -> u64 {
    let b = x.to_bits();
    // total_cmp's order on the bits: flip all bits of negatives, the sign bit of the rest.
    let ascending = if b >> 63 == 1 { !b } else { b | (1 << 63) };
    !ascending
}

/// The pose-chain frame of every collision box that is wanted (`needed`
/// flags it, or `needed` is `None`): 0 is the base, `j + 1` body `j`, `n + 1`
/// the object. A box's link is a body frame, or a fixed child merged into
/// one: only body frames are supported (the built-in model's boxes are);
/// others get `None` and are skipped.
fn box_frames(model: &Model, needed: Option<&[bool]>) -> Vec<Option<usize>> {
    let n = model.dof();
    let frame_of = |link: &str| {
        if link == model.base_link {
            Some(0)
        } else if let Some(j) = model.joints.iter().position(|j| j.body_name == link) {
            Some(j + 1)
        } else {
            model.object.as_ref().filter(|o| o.link_name == link).map(|_| n + 1)
        }
    };
    model.collision_boxes.iter().enumerate().map(|(bi, b)| if needed.is_none_or(|f| f[bi]) { frame_of(&b.link) } else { None }).collect()
}

/// How many joint rotations (the first ones) [`occupancy`] uses for the
/// boxes `needed` flags: none when no box is wanted, all when the object is.
pub fn rotations_used(model: &Model, needed: Option<&[bool]>) -> usize {
    box_frames(model, needed).iter().flatten().max().map_or(0, |&last| last.min(model.dof()))
}

/// Occupancy of the collision boxes over one interval, from the joint
/// rotations `Rot_j(q_j)` of its joint-state enclosures (tracking error
/// included), as the PZ-RNEA of the same interval computes them
/// ([`crate::dynamics::object_wrench_and_rotations`]).
///
/// With `needed` (one flag per collision box), only the flagged boxes are
/// computed, and the pose chain stops at the last frame they use; the poses
/// it does compute are the same floats as the full chain's. `rotations`
/// needs only the first `rotations_used` joints' (more are ignored).
///
/// # Panics
/// If `rotations` has fewer entries than `rotations_used`, or `needed`
/// does not have one flag per box.
#[track_caller]
pub fn occupancy(model: &Model, alg: &crate::spatial::Pzs, rotations: &[Pz<9>], interval: usize, max_generators: usize, needed: Option<&[bool]>) -> Vec<Occupancy> {
    assert!(needed.is_none_or(|f| f.len() == model.collision_boxes.len()), "occupancy: one flag per collision box");
    let frames = box_frames(model, needed);
    let Some(last) = frames.iter().flatten().max().copied() else { return Vec::new() };
    let poses = pose_chain(model, alg, rotations, last);
    swept_boxes(model, &poses, &frames, interval, max_generators)
}

/// One member of [`occupancy_of_group`]: an interval, the range of the
/// group's time indeterminate that covers it, and the boxes it needs.
pub struct GroupMember<'a> {
    pub interval: usize,
    pub lo: f64,
    pub hi: f64,
    pub needed: Option<&'a [bool]>,
}

/// [`occupancy`] of several intervals from one pose chain: `rotations` are
/// those of the joint-state enclosure over their union (time indeterminate
/// `time`), the chain is formed once for every box some member needs, and
/// so is each such box's centre `p + R c_b`. Each member's centre and `R`
/// are those restricted in `time` to the member's range ([`Pz::restrict`]),
/// before they become its swept box. Sound as `occupancy` is: a restricted
/// PZ encloses the group's at the member's times (proof
/// `proofs/occupancy.md`, "Per group of intervals").
///
/// # Panics
/// As [`occupancy`], for every member's flags; or if a member's range is
/// not a sub-range of `[-1, 1]`.
#[track_caller]
pub fn occupancy_of_group(model: &Model, alg: &crate::spatial::Pzs, rotations: &[Pz<9>], time: crate::pz::IndetId, members: &[GroupMember<'_>], max_generators: usize) -> Vec<Vec<Occupancy>> {
    assert!(members.iter().all(|m| m.needed.is_none_or(|f| f.len() == model.collision_boxes.len())), "occupancy: one flag per collision box");
    let frames: Vec<Vec<Option<usize>>> = members.iter().map(|m| box_frames(model, m.needed)).collect();
    let Some(last) = frames.iter().flatten().flatten().max().copied() else { return members.iter().map(|_| Vec::new()).collect() };
    let poses = pose_chain(model, alg, rotations, last);
    let range = "occupancy_of_group: a member's range must lie in [-1, 1]";
    // Per frame, its `R` restricted to the ranges of the members with a box
    // in it (`Pz::restrict_many`: the same floats as one restriction each),
    // formed when its first box comes.
    let mut rotations_of: Vec<Option<(Vec<usize>, Vec<Pz<9>>)>> = (0..poses.len()).map(|_| None).collect();
    let mut out: Vec<Vec<Occupancy>> = members.iter().map(|_| Vec::new()).collect();
    for (bi, b) in model.collision_boxes.iter().enumerate() {
        let users: Vec<usize> = (0..members.len()).filter(|&m| frames[m][bi].is_some()).collect();
        let Some(f) = users.first().and_then(|&m| frames[m][bi]) else { continue };
        let (frame_users, rs) = rotations_of[f].get_or_insert_with(|| {
            let frame_users: Vec<usize> = (0..members.len()).filter(|&m| frames[m].contains(&Some(f))).collect();
            let ranges: Vec<(f64, f64)> = frame_users.iter().map(|&m| (members[m].lo, members[m].hi)).collect();
            let rs = poses[f].1.restrict_many(time, &ranges).expect(range);
            (frame_users, rs)
        });
        // The box's centre `p + R c_b` over the whole group, restricted to
        // each member's range: one sum and product per group, not per member.
        let ranges: Vec<(f64, f64)> = users.iter().map(|&m| (members[m].lo, members[m].hi)).collect();
        let centres = box_centre(&poses[f], b).restrict_many(time, &ranges).expect(range);
        for (&m, centre) in users.iter().zip(&centres) {
            let r = &rs[frame_users.iter().position(|&u| u == m).expect("a member with a box in a frame uses the frame")];
            out[m].push(swept_box(model, b, centre, r, members[m].interval, max_generators));
        }
    }
    out
}

/// Poses `(p, R)` of the base and of each body's frame (and the object's),
/// in frame order, up to frame `last`.
fn pose_chain(model: &Model, alg: &crate::spatial::Pzs, rotations: &[Pz<9>], last: usize) -> Vec<(Pz<3>, Pz<9>)> {
    let n = model.dof();
    assert!(rotations.len() >= last.min(n), "occupancy: {} rotations for a chain of {} joints", rotations.len(), last.min(n));
    let mut poses: Vec<(Pz<3>, Pz<9>)> = vec![(Pz::constant([0.0; 3]), Pz::constant(flat(&IDENTITY)))];
    for (j, joint) in model.joints.iter().enumerate().take(last.min(n)) {
        let (p, r) = poses.last().expect("the base pose comes first");
        let mut p = p.add(&r.mul_vec(&Pz::constant(joint.origin_translation)));
        // The algebra's cutoff, as in the RNEA's products: pairs below it go
        // to the remainder (about a fifth of the occupancy's work, for
        // 0.07 mm more generators per box; reports/bench/reach.md).
        let fixed = r.mul_mat(&Pz::constant(flat(&joint.origin_rotation)));
        let mut r = product_with_cutoff::<9, 9, 9, MatMat>(&fixed, &rotations[j], alg.cutoff);
        if let Some(o) = &alg.reduce {
            p = p.reduce_into(o);
            r = r.reduce_into(o);
        }
        poses.push((p, r));
    }
    if let Some(o) = model.object.as_ref().filter(|_| last == n + 1) {
        let (p, r) = poses.last().expect("the base pose comes first");
        let object = (p.add(&r.mul_vec(&Pz::constant(o.translation))), r.mul_mat(&Pz::constant(flat(&o.rotation))));
        poses.push(object);
    }
    poses
}

/// The swept box of every collision box with a frame in `frames`, from the
/// poses of those frames.
fn swept_boxes(model: &Model, poses: &[(Pz<3>, Pz<9>)], frames: &[Option<usize>], interval: usize, max_generators: usize) -> Vec<Occupancy> {
    model.collision_boxes.iter().zip(frames).filter_map(|(b, f)| f.map(|f| swept_box(model, b, &box_centre(&poses[f], b), &poses[f].1, interval, max_generators))).collect()
}

/// `p + R c_b`: the centre of box `b` in the frame with pose `(p, R)`.
fn box_centre(pose: &(Pz<3>, Pz<9>), b: &CollisionBox) -> Pz<3> {
    pose.0.add(&pose.1.mul_vec(&Pz::constant(b.center)))
}

/// The swept box of `b` from its centre `p + R c_b` and its frame's `R`.
fn swept_box(model: &Model, b: &CollisionBox, centre_pz: &Pz<3>, rb: &Pz<9>, interval: usize, max_generators: usize) -> Occupancy {
    let mut gens = GeneratorBoxing::new(max_generators);
    let centre = split(centre_pz, model.dof(), &mut gens);
    for c in 0..3 {
        let h = b.half_extents[c];
        if h == 0.0 {
            continue;
        }
        // Column c of R: entries (0,c), (1,c), (2,c).
        let col_c = [rb.center()[c], rb.center()[3 + c], rb.center()[6 + c]];
        gens.push(col_c.map(|x| h * x));
        gens.extend(rb.coeffs.iter().map(|g| [h * g[c], h * g[3 + c], h * g[6 + c]]));
        let rem = rb.remainder();
        for (row, rr) in [rem[c], rem[3 + c], rem[6 + c]].iter().enumerate() {
            if *rr > 0.0 {
                let mut e = [0.0; 3];
                e[row] = h * rr;
                gens.push(e);
            }
        }
    }
    Occupancy { link: b.link.clone(), interval, center: centre, generators: gens.finish() }
}

/// [`GeneratorBoxing`] of `gens` in order.
#[cfg(test)]
fn with_rounding_boxed(gens: &[Vec3], max: usize) -> Vec<Vec3> {
    let mut boxing = GeneratorBoxing::new(max);
    gens.iter().for_each(|&g| boxing.push(g));
    boxing.finish()
}

/// A swept box's generators as they are formed, at most `max` kept.
///
/// The products `h·x` that formed them were rounded (error at most
/// `2u|fl(h x)|` per entry, or `2^-1075` where the product underflows): an
/// axis box of the summed errors covers them (a perturbed generator alone
/// would not contain the exact one). The sums of `|g_c|` per axis are plain
/// floats in arrival order, bounded by [`nonneg_sum_up`]. With no more than
/// `max` generators the errors are three generators of their own; otherwise
/// the `max − 3` largest by `|g|₁` are kept (ties in arrival order, as a
/// stable sort by decreasing size orders them) and the rest are boxed: three
/// axis generators of half-width `Σ_rest |g_c|`, bounded as the total less
/// a lower bound of the kept ones' sum, plus the errors.
///
/// A swept box forms hundreds of generators and keeps a dozen, so none is
/// stored but the first `max` and the largest so far, in a short sorted list
/// that rejects most with one comparison; the sums run in the same pass,
/// where their dependency chains overlap with the rest of the work.
///
/// [`nonneg_sum_up`]: crate::interval::round::nonneg_sum_up
struct GeneratorBoxing {
    max: usize,
    keep: usize,
    count: usize,
    sums: [f64; 3],
    /// The first `max` generators: all of them when no more come.
    first: Vec<Vec3>,
    /// The `keep` largest so far as (size key, arrival index, generator),
    /// ascending by key and index: the (key, index) pairs are distinct and
    /// ordered as the stable sort by decreasing size orders them.
    top: Vec<(u64, u32, Vec3)>,
}

impl GeneratorBoxing {
    fn new(max: usize) -> Self {
        // When generators are boxed there are more than `max − 3` of them,
        // so `max − 3` are kept.
        let keep = max.saturating_sub(3);
        GeneratorBoxing { max, keep, count: 0, sums: [0.0; 3], first: Vec::with_capacity(max.min(64)), top: Vec::with_capacity(keep.min(64) + 1) }
    }

    #[inline]
    fn push(&mut self, g: Vec3) {
        self.extend(std::iter::once(g));
    }

    /// [`GeneratorBoxing::push`] of each, in two passes over `gens`: the
    /// sums alone (a loop without calls keeps them in registers, where their
    /// dependency chains are shortest), then the count and the list. The
    /// arrival index only grows, so a full list rejects a generator exactly
    /// when its key is no smaller than the last entry's.
    #[inline]
    fn extend(&mut self, gens: impl Iterator<Item = Vec3> + Clone) {
        let mut sums = self.sums;
        for g in gens.clone() {
            for c in 0..3 {
                sums[c] += g[c].abs();
            }
        }
        self.sums = sums;
        let worst = |top: &[(u64, u32, Vec3)], keep: usize| if top.len() < keep { u64::MAX } else { top.last().map_or(0, |t| t.0) };
        let mut bar = worst(&self.top, self.keep);
        let mut count = self.count;
        for g in gens {
            if count < self.max {
                self.first.push(g);
            }
            // A sum of magnitudes is never negative, so its key is below
            // `u64::MAX`: a list that is not full takes every generator.
            let key = descending_key(g[0].abs() + g[1].abs() + g[2].abs());
            if key < bar {
                if self.top.len() == self.keep {
                    self.top.pop();
                }
                let at = self.top.partition_point(|q| q.0 <= key);
                self.top.insert(at, (key, count as u32, g));
                bar = worst(&self.top, self.keep);
            }
            count += 1;
        }
        self.count = count;
    }

    fn finish(self) -> Vec<Vec3> {
        use crate::interval::round::{add_down, nonneg_sum_up, sub_up, underflow_up, UNIT_ROUNDOFF};
        let n = self.count;
        let total = self.sums.map(|s| nonneg_sum_up(s, n));
        let under = underflow_up(3 * n);
        let error: [f64; 3] = std::array::from_fn(|c| if n == 0 { 0.0 } else { add_up(mul_up_nonneg(2.0 * UNIT_ROUNDOFF, total[c]), under) });
        let axis = |c: usize, x: f64| {
            let mut e = [0.0; 3];
            e[c] = x;
            e
        };
        if n + error.iter().filter(|&&e| e > 0.0).count() <= self.max {
            let mut out = self.first;
            out.extend((0..3).filter(|&c| error[c] > 0.0).map(|c| axis(c, error[c])));
            return out;
        }
        let mut out: Vec<Vec3> = self.top.into_iter().map(|(_, _, g)| g).collect();
        for c in 0..3 {
            let kept_down = out.iter().fold(0.0, |acc, g| add_down(acc, g[c].abs()));
            // An infinite total (an overflowed generator) boxes to the whole
            // axis; `∞ − ∞` would be NaN.
            let rest = if total[c].is_finite() { sub_up(total[c], kept_down) } else { f64::INFINITY };
            out.push(axis(c, add_up_nonneg(rest, error[c])));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn descending_key_orders_as_reversed_total_cmp() {
        let xs = [0.0, -0.0, 1.0, -1.0, f64::MIN_POSITIVE, 5e-324, -5e-324, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN, 1e300, -1e-300, 0.5];
        let mut pairs = 0;
        for a in xs {
            for b in xs {
                assert_eq!(descending_key(a).cmp(&descending_key(b)), b.total_cmp(&a), "{a} vs {b}");
                pairs += 1;
            }
        }
        assert_eq!(pairs, xs.len() * xs.len());
    }

    /// The generators `with_rounding_boxed` keeps, in its order, are those of
    /// a stable sort by decreasing size (ties and all); the boxed sums cover
    /// the rest's and the rounding errors, and are not much more (every entry
    /// a multiple of 0.25, so the plain sums are exact).
    #[test]
    fn boxing_keeps_the_stable_sort_order_and_covers_the_rest() {
        use crate::interval::round::UNIT_ROUNDOFF;
        let mut next = crate::test_rng::xorshift64(11);
        let (mut ties, mut boxed_cases) = (0, 0);
        for trial in 0..200 {
            let n = 1 + trial % 60;
            // Few distinct magnitudes, so that many sizes tie.
            let gens: Vec<Vec3> = (0..n).map(|_| std::array::from_fn(|_| ((next() % 4) as f64 - 1.5) * 0.25)).collect();
            let size: Vec<f64> = gens.iter().map(|g| g[0].abs() + g[1].abs() + g[2].abs()).collect();
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&a, &b| size[b].total_cmp(&size[a]));
            ties += order.windows(2).filter(|w| size[w[0]] == size[w[1]]).count();
            let max = 3 + trial % 10;
            let got = with_rounding_boxed(&gens, max);
            let total: [f64; 3] = std::array::from_fn(|c| gens.iter().map(|g| g[c].abs()).sum());
            if n + 3 <= max {
                // All kept, then one error generator per axis: 2u of the total at least.
                assert_eq!(&got[..n], &gens[..], "trial {trial}");
                for c in 0..3 {
                    assert!(got[n + c][c] >= 2.0 * UNIT_ROUNDOFF * total[c], "trial {trial}: error generator {c}");
                }
                continue;
            }
            boxed_cases += 1;
            let keep = (max - 3).min(n);
            let want: Vec<Vec3> = order[..keep].iter().map(|&i| gens[i]).collect();
            assert_eq!(got.len(), keep + 3, "trial {trial}");
            assert_eq!(got[..keep].iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>(), want.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>(), "trial {trial}: kept generators");
            for c in 0..3 {
                let rest: f64 = order[keep..].iter().map(|&i| gens[i][c].abs()).sum();
                let boxed = got[keep + c][c];
                assert!(got[keep + c].iter().enumerate().all(|(r, x)| r == c || *x == 0.0), "trial {trial}: boxed generator {c} not on its axis");
                // At least the rest plus the 2u-of-total error; at most that
                // plus a few n·u of the total (the a-priori sum bound).
                let least = rest + 2.0 * UNIT_ROUNDOFF * total[c];
                assert!(boxed >= least, "trial {trial}, axis {c}: boxed {boxed} below {least}");
                assert!(boxed <= least + 8.0 * n as f64 * UNIT_ROUNDOFF * total[c] + 1e-300, "trial {trial}, axis {c}: boxed {boxed} for {least}");
            }
        }
        assert!(ties > 1000, "the cases must exercise ties ({ties})");
        assert!(boxed_cases > 150, "the cases must box ({boxed_cases})");
    }

    /// An overflowed generator, kept or boxed, boxes its axes to `+∞`, never
    /// to NaN.
    #[test]
    fn boxing_an_infinite_generator_gives_infinite_not_nan_half_widths() {
        for at in [0usize, 5, 19] {
            let mut gens: Vec<Vec3> = (0..20).map(|i| [0.1 * i as f64, 0.01, -0.2]).collect();
            gens[at] = [f64::INFINITY, 0.5, 0.0];
            let got = with_rounding_boxed(&gens, 12);
            assert_eq!(got.len(), 12, "kept {at}");
            assert!(got.iter().flatten().all(|x| !x.is_nan()), "NaN with the infinite generator at {at}: {got:?}");
            assert_eq!(got[9][0], f64::INFINITY, "the boxed x half-width with the infinite generator at {at}");
        }
    }
}
