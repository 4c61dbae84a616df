//! Forward occupancy and collision constraints: sampled plans, times and
//! tracking errors; every point of every collision box at the sampled
//! configuration lies in its occupancy zonotope, and a constraint that says
//! "free" is never contradicted by an exact box–box separating-axis test.

mod common;

use common::{ball, rng, Tally};
use rand::Rng;
use waitr::constraints::{BoxObstacle, CollisionConstraint};
use waitr::control::{Gains, TrackingBounds};
use waitr::model::{builtin, Model};
use waitr::reach::{reach_iteration, ReachSet, ReachSettings};
use waitr::spatial::{mat_vec, Mat3, Vec3};
use waitr::trajectory::{DesiredState, Plan};

/// Float pose (p, R) of every body frame and the object, by name.
fn poses(model: &Model, q: &[f64]) -> Vec<(String, Vec3, Mat3)> {
    waitr::dynamics::frame_poses(model, q).into_iter().map(|f| (f.link, f.p, f.r)).collect()
}

fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Do two oriented boxes (centre, axes scaled by half-extents) intersect?
/// Separating-axis test over the 15 candidate axes.
fn boxes_intersect(ca: &Vec3, ga: &[Vec3; 3], cb: &Vec3, gb: &[Vec3; 3]) -> bool {
    let d = [cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]];
    let mut axes: Vec<Vec3> = ga.iter().chain(gb.iter()).copied().collect();
    for a in ga {
        for b in gb {
            axes.push(cross(a, b));
        }
    }
    for ax in axes {
        if dot(&ax, &ax) < 1e-24 {
            continue;
        }
        let ra: f64 = ga.iter().map(|g| dot(&ax, g).abs()).sum();
        let rb: f64 = gb.iter().map(|g| dot(&ax, g).abs()).sum();
        if dot(&ax, &d).abs() > (ra + rb) * (1.0 + 1e-12) + 1e-12 {
            return false;
        }
    }
    true
}

/// Tracking bounds of the built-in model's certified eigenvalue bounds
/// (rounded outward), for tests that do not certify them again.
fn builtin_bounds() -> TrackingBounds {
    TrackingBounds::new(Gains::default(), 8.03, 19.76).unwrap()
}

/// One iteration's reachable sets with occupancy and without the input
/// sets, over `n_t` intervals from `start`.
fn swept_sets(model: &Model, tb: &TrackingBounds, start: &DesiredState, n_t: usize) -> ReachSet {
    swept_sets_grouped(model, tb, start, n_t, ReachSettings::for_model(model).occupancy_split)
}

/// [`swept_sets`] with the occupancy per group of `occupancy_split` intervals.
fn swept_sets_grouped(model: &Model, tb: &TrackingBounds, start: &DesiredState, n_t: usize, occupancy_split: usize) -> ReachSet {
    let mut s = ReachSettings::for_model(model);
    s.plan.n_t = n_t;
    s.input = false;
    s.occupancy_split = occupancy_split;
    reach_iteration(model, start, &s, tb).unwrap()
}

/// A configuration the executed motion can take in interval `t_range`:
/// plan `k` from `start` at a time drawn in it, minus a tracking error
/// drawn in the `ε_p` ball.
fn executed_configuration(start: &DesiredState, k: &[f64], t_range: waitr::interval::Interval, s: &ReachSettings, tb: &TrackingBounds, r: &mut impl Rng) -> Vec<f64> {
    let t = (t_range.lo() + r.gen_range(0.0..=1.0) * (t_range.hi() - t_range.lo())).clamp(0.0, s.plan.t_f);
    let (qd_, _, _) = Plan::new(start.clone(), k.to_vec(), &s.plan).eval(t);
    let e = ball(r, qd_.len(), tb.eps_p, false);
    qd_.iter().zip(&e).map(|(a, b)| a - b).collect()
}

/// A random moving start of the built-in arm, within reach of the usual poses.
fn random_moving_start(r: &mut impl Rng) -> DesiredState {
    DesiredState {
        q: vec![r.gen_range(-1.0..1.0), r.gen_range(-1.0..0.5), r.gen_range(-1.0..1.0), r.gen_range(-2.0..-1.0), r.gen_range(-1.0..1.0), r.gen_range(-0.5..1.5), r.gen_range(-1.0..1.0)],
        qd: (0..7).map(|_| r.gen_range(-0.3..0.3)).collect(),
        qdd: (0..7).map(|_| r.gen_range(-0.5..0.5)).collect(),
    }
}

#[test]
fn occupancy_contains_every_box_point_and_free_is_never_wrong() {
    let model = builtin();
    let (eig, _) = waitr::dynamics::eigen_bounds_cached(&model, None, &Default::default()).unwrap();
    let tb = TrackingBounds::new(Gains::default(), eig.sigma_m, eig.sigma_max).unwrap();
    let points = Tally::new("occupancy");
    let frees = Tally::new("collision_free");
    let frees_for_all_k = Tally::new("collision_free_for_all_k");
    let mut r = rng(61);
    let (mut free_claims, mut near_for_all_k) = (0, 0);
    // The default grouping (4), per interval, and a larger group.
    for split in [4, 1, 8] {
        let start = random_moving_start(&mut r);
        let reach = swept_sets_grouped(&model, &tb, &start, 16, split);
        let s = &reach.settings;
        // Obstacles scattered around the arm's reach.
        let mut obstacles: Vec<BoxObstacle> = (0..12)
            .map(|_| BoxObstacle::axis_aligned([r.gen_range(-0.8..0.8), r.gen_range(-0.8..0.8), r.gen_range(0.0..1.3)], [r.gen_range(0.01..0.15), r.gen_range(0.01..0.15), r.gen_range(0.01..0.15)]))
            .collect();
        // And some on the boxes' paths, so that claims near the arm are tested.
        obstacles.extend(obstacles_on_and_around(&model, &reach, &tb, &mut r));
        let cons: Vec<Vec<CollisionConstraint>> = reach.intervals.iter().map(|iv| iv.occupancy.iter().flat_map(|o| obstacles.iter().map(move |ob| CollisionConstraint::new(o, ob))).collect()).collect();
        for _ in 0..200 {
            let k: Vec<f64> = (0..7).map(|_| if r.gen_bool(0.25) { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..1.0) }).collect();
            let i = r.gen_range(0..s.plan.n_t);
            let iv = &reach.intervals[i];
            let q = executed_configuration(&start, &k, iv.t, s, &tb, &mut r);
            let ps = poses(&model, &q);
            // Occupancies follow the model's box order (a link may carry
            // several boxes: those of fixed links merged into it).
            assert_eq!(iv.occupancy.len(), model.collision_boxes.len());
            for (oi, occ) in iv.occupancy.iter().enumerate() {
                let b = &model.collision_boxes[oi];
                let (_, p, rot) = ps.iter().find(|(n, _, _)| *n == occ.link).unwrap();
                let c = occ.center_at(&k);
                // Necessary condition of membership in c + G y along directions:
                // generator-pair normals and random ones.
                let mut dirs: Vec<Vec3> = (0..20).map(|_| [r.gen_range(-1.0..1.0), r.gen_range(-1.0..1.0), r.gen_range(-1.0..1.0)]).collect();
                dirs.extend([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
                for a in 0..occ.generators.len().min(6) {
                    for bb in a + 1..occ.generators.len().min(6) {
                        dirs.push(cross(&occ.generators[a], &occ.generators[bb]));
                    }
                }
                for _ in 0..6 {
                    let y: Vec3 = std::array::from_fn(|_| if r.gen_bool(0.5) { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..1.0) });
                    let local: Vec3 = std::array::from_fn(|c| b.center[c] + b.half_extents[c] * y[c]);
                    let w = mat_vec(rot, &local);
                    let x = [p[0] + w[0], p[1] + w[1], p[2] + w[2]];
                    let inside = dirs.iter().all(|n| {
                        let reach: f64 = occ.generators.iter().map(|g| dot(n, g).abs()).sum();
                        dot(n, &[x[0] - c[0], x[1] - c[1], x[2] - c[2]]).abs() <= reach * (1.0 + 1e-9) + 1e-9
                    });
                    assert!(points.check(inside), "a point of {}'s box escaped its occupancy in interval {i}", occ.link);
                }
            }
            for (ci, con) in cons[i].iter().enumerate() {
                // The bound over every `k` (which hides rows from the
                // optimiser): where it says free, the true box misses the
                // obstacle at this `k` too.
                let free_for_all = con.upper_over_all_k() < 0.0;
                if free_for_all || con.proves_free(&k) {
                    free_claims += 1;
                    let b = &model.collision_boxes[ci / obstacles.len()];
                    let (_, p, rot) = ps.iter().find(|(n, _, _)| *n == con.link).unwrap();
                    let wc = mat_vec(rot, &b.center);
                    let ca = [p[0] + wc[0], p[1] + wc[1], p[2] + wc[2]];
                    let ga: [Vec3; 3] = std::array::from_fn(|c| std::array::from_fn(|rr| rot[rr][c] * b.half_extents[c]));
                    let ob = obstacles.iter().find(|o| o.center == con.obstacle_center).unwrap();
                    let gb: [Vec3; 3] = ob.generators().try_into().unwrap();
                    let misses = !boxes_intersect(&ca, &ga, &ob.center, &gb);
                    if con.proves_free(&k) {
                        assert!(frees.check(misses), "{} said free but intersects an obstacle", con.link);
                    }
                    if free_for_all {
                        assert!(frees_for_all_k.check(misses), "{} said free for every k but intersects an obstacle", con.link);
                        let gap: f64 = (0..3).map(|c| (ca[c] - ob.center[c]).powi(2)).sum::<f64>().sqrt();
                        near_for_all_k += usize::from(gap < 0.15);
                    }
                }
            }
        }
    }
    points.finish(10_000);
    frees.finish(10_000);
    frees_for_all_k.finish(5_000);
    eprintln!("{near_for_all_k} claims free for every k with the obstacle's centre within 0.15 m of the box's");
    assert!(free_claims > 0 && near_for_all_k > 100);
}

#[test]
fn collision_bounds_never_clear_an_obstacle_that_some_plan_touches() {
    // An obstacle placed on a point of a collision box at a sampled plan
    // `k*` (a vertex of the box half the time), time and tracking error:
    // the constraint's bound at `k*` and its bound over every `k` (which
    // hides rows from the optimiser) must both stay `≥ 0`.
    let model = builtin();
    let tb = builtin_bounds();
    let at_k = Tally::new("collision_bound_at_touching_k");
    let over_all = Tally::new("collision_bound_over_all_k_touching");
    let mut r = rng(67);
    for split in [4, 1, 4, 8] {
        let start = random_moving_start(&mut r);
        let reach = swept_sets_grouped(&model, &tb, &start, 16, split);
        let s = &reach.settings;
        for _ in 0..300 {
            let vertex = r.gen_bool(0.5);
            let k: Vec<f64> = (0..7).map(|_| if vertex { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..1.0) }).collect();
            let i = r.gen_range(0..s.plan.n_t);
            let iv = &reach.intervals[i];
            let q = executed_configuration(&start, &k, iv.t, s, &tb, &mut r);
            let oi = r.gen_range(0..model.collision_boxes.len());
            let (b, occ) = (&model.collision_boxes[oi], &iv.occupancy[oi]);
            let (_, p, rot) = poses(&model, &q).into_iter().find(|(n, _, _)| *n == occ.link).unwrap();
            let y: Vec3 = std::array::from_fn(|_| if r.gen_bool(0.5) { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..1.0) });
            let local: Vec3 = std::array::from_fn(|c| b.center[c] + b.half_extents[c] * y[c]);
            let w = mat_vec(&rot, &local);
            let ob = BoxObstacle::axis_aligned(std::array::from_fn(|c| p[c] + w[c]), [r.gen_range(0.002..0.02); 3]);
            let con = CollisionConstraint::new(occ, &ob);
            assert!(at_k.check(con.sound_upper(&k) >= 0.0 && !con.proves_free(&k)), "{} cleared at the k that touches the obstacle", occ.link);
            assert!(over_all.check(con.upper_over_all_k() >= 0.0), "{} cleared for every k, yet k = {k:?} touches the obstacle", occ.link);
        }
    }
    at_k.finish(1_000);
    over_all.finish(1_000);
}

#[test]
fn collision_gradient_matches_finite_differences_where_smooth() {
    let model = builtin();
    let reach = swept_sets(&model, &builtin_bounds(), &DesiredState::at_rest(vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]), 4);
    let ob = BoxObstacle::axis_aligned([0.3, 0.2, 0.6], [0.05, 0.05, 0.05]);
    let mut r = rng(3);
    let mut checked = 0;
    for iv in &reach.intervals {
        for occ in &iv.occupancy {
            let c = CollisionConstraint::new(occ, &ob);
            let k: Vec<f64> = (0..7).map(|_| r.gen_range(-0.9..0.9)).collect();
            let mut g = vec![0.0; 7];
            let v = c.eval(&k, &mut g);
            for j in 0..7 {
                let h = 1e-7;
                let (mut kp, mut km) = (k.clone(), k.clone());
                kp[j] += h;
                km[j] -= h;
                let mut tmp = vec![0.0; 7];
                let (vp, vm) = (c.eval(&kp, &mut tmp), c.eval(&km, &mut tmp));
                // The max switches facets at kinks; check only where smooth.
                if ((vp - v) - (v - vm)).abs() < 1e-9 {
                    assert!(((vp - vm) / (2.0 * h) - g[j]).abs() < 1e-5, "collision gradient");
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 100, "checked {checked}");
}

#[test]
fn collision_pruning_and_start_overlap() {
    let model = builtin();
    let q0 = vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0];
    let reach = swept_sets(&model, &builtin_bounds(), &DesiredState::at_rest(q0.clone()), 8);
    // A far obstacle is pruned; one at the object's position is kept, and
    // overlapping the start is reported.
    let far = BoxObstacle::axis_aligned([5.0, 5.0, 5.0], [0.1, 0.1, 0.1]);
    let ps = poses(&model, &q0);
    let (_, obj, _) = ps.iter().find(|(n, _, _)| *n == "object_link").unwrap();
    let near = BoxObstacle::axis_aligned(*obj, [0.02, 0.02, 0.02]);
    let mut kept = 0;
    for iv in &reach.intervals {
        for occ in &iv.occupancy {
            assert!(CollisionConstraint::relevant(occ, &far).is_none(), "far obstacle not pruned");
            if occ.link == "object_link" {
                let c = CollisionConstraint::relevant(occ, &near).expect("near obstacle kept");
                assert!(!c.proves_free(&[0.0; 7]), "an obstacle inside the object cannot be free");
                kept += 1;
            }
        }
    }
    assert_eq!(kept, 8);
    let overlaps = waitr::constraints::obstacles_overlapping(&model, &q0, &[far, near]);
    assert!(overlaps.iter().any(|(l, i)| l == "object_link" && *i == 1));
    assert!(!overlaps.iter().any(|(_, i)| *i == 0));
}

/// The collision set of an 8-interval rest iteration against one box per
/// collision box, placed at `offset` from that box's swept centre.
fn collision_set_beside_the_arm(offset: Vec3, half_extents: Vec3) -> waitr::constraints::CollisionSet {
    collision_set_beside_the_arm_over(8, offset, half_extents)
}

/// [`collision_set_beside_the_arm`] over `n_t` intervals.
fn collision_set_beside_the_arm_over(n_t: usize, offset: Vec3, half_extents: Vec3) -> waitr::constraints::CollisionSet {
    let model = builtin();
    let reach = swept_sets(&model, &builtin_bounds(), &DesiredState::at_rest(vec![0.0, -0.5, 0.0, -1.5, 0.0, 0.5, 0.0]), n_t);
    let centres: Vec<Vec3> = reach.intervals[n_t / 2].occupancy.iter().map(|o| o.center_at(&[0.0; 7])).collect();
    let obstacles: Vec<BoxObstacle> = centres.iter().map(|c| BoxObstacle::axis_aligned([c[0] + offset[0], c[1] + offset[1], c[2] + offset[2]], half_extents)).collect();
    waitr::constraints::CollisionSet::new(reach.intervals.iter().flat_map(|iv| iv.occupancy.iter()), &obstacles)
}

#[test]
fn collision_set_max_agrees_with_individual_constraints() {
    // Obstacles beside the swept boxes (every plan free), and on them (some
    // collide), over 8 intervals (one part of the parallel scan) and over 32
    // (three parts, combined).
    let sets = [
        (8, collision_set_beside_the_arm([0.12, 0.0, 0.0], [0.03, 0.03, 0.03])),
        (8, collision_set_beside_the_arm([0.0, 0.02, 0.0], [0.02, 0.02, 0.02])),
        (32, collision_set_beside_the_arm_over(32, [0.05, -0.04, 0.03], [0.03, 0.02, 0.04])),
    ];
    let mut r = rng(8);
    let (mut checked, mut bounded_out, mut colliding, mut summed, mut groups) = (0usize, 0usize, 0usize, 0usize, 0usize);
    for (n_t, set) in &sets {
        assert!(!set.is_empty());
        if *n_t == 32 {
            assert!(set.groups().len() > 256, "{} swept boxes: the scan must have three parts", set.groups().len());
        }
        for _ in 0..40 {
            let k: Vec<f64> = (0..7).map(|_| r.gen_range(-1.0..1.0)).collect();
            let mut g = vec![0.0; 7];
            let (m, work) = set.eval_max_counted(&k, &mut g);
            let scanned = work.scanned;
            assert!(work.centres >= 1 && work.centres <= set.groups().len() + 8, "{work:?}");
            summed += work.centres;
            // The same float as the first largest constraint evaluated alone,
            // and its subgradient, bit for bit (the basis, the axis bounds and
            // the early exits of the facet scan change no value).
            let (mut best, mut best_grad) = (f64::NEG_INFINITY, vec![0.0; 7]);
            for c in set.groups().iter().flat_map(|g| g.constraints.iter()) {
                let mut cg = vec![0.0; 7];
                let v = c.eval(&k, &mut cg);
                if v > best {
                    (best, best_grad) = (v, cg);
                }
            }
            assert_eq!(m.to_bits(), best.to_bits(), "{m} vs {best}");
            assert_eq!(g.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), best_grad.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), "subgradient at the maximum");
            assert!(scanned >= 1 && scanned <= set.len());
            checked += 1;
            bounded_out += set.len() - scanned;
            colliding += usize::from(m > 0.0);
            groups += set.groups().len();
        }
    }
    assert_eq!(checked, 120);
    // The bound did its work, and some samples had the maximum in collision.
    assert!(bounded_out > 0 && colliding > 0, "bounded out {bounded_out}, colliding {colliding}");
    // And most centres were bounded from their linear terms, never summed.
    assert!(summed < groups / 2, "{summed} of {groups} centres summed");
}

/// Swept centres that are not finite at some `k` (overflow, or a NaN in
/// `k`, which the optimiser may pass): `eval_max` still gives the value and
/// subgradient of the exhaustive loop over `CollisionConstraint::eval`, bit
/// for bit, so a NaN or infinite centre is never reported as free.
#[test]
fn collision_set_max_agrees_with_individual_constraints_at_non_finite_centres() {
    use waitr::constraints::{BoxObstacle, KPoly};
    use waitr::reach::Occupancy;
    let poly = |terms: &[(&[(usize, u8)], f64)], c: f64| {
        let mut p = KPoly::constant(c);
        terms.iter().for_each(|(m, g)| p.push_term(m, *g));
        p
    };
    let occupancy = |i: usize, center: [KPoly; 3]| Occupancy { link: format!("box{i}"), interval: i, center, generators: vec![[0.01, 0.0, 0.0], [0.0, 0.02, 0.01], [0.005, -0.005, 0.02]] };
    let occupancies = vec![
        // Overflows to ±∞ or NaN for large k.
        occupancy(0, [poly(&[(&[(0, 1)], 1e308), (&[(1, 1)], 1e308)], 0.0), poly(&[(&[(0, 2)], 1e308), (&[(1, 2)], -1e308)], 0.1), poly(&[], 0.0)]),
        // Ordinary, near the obstacle and far from it.
        occupancy(1, [poly(&[(&[(0, 1)], 0.05)], 0.02), poly(&[(&[(1, 1)], 0.02)], 0.0), poly(&[(&[(0, 1), (1, 1)], 0.01)], 0.0)]),
        occupancy(2, [poly(&[(&[(2, 1)], 0.1)], 0.6), poly(&[], 0.4), poly(&[], 0.3)]),
    ];
    let obstacles = [BoxObstacle::axis_aligned([0.0, 0.0, 0.0], [0.03, 0.03, 0.03]), BoxObstacle::axis_aligned([0.5, 0.4, 0.3], [0.05, 0.05, 0.05])];
    // Every hull reaches every obstacle (the first one's is infinite).
    let set = waitr::constraints::CollisionSet::new(occupancies.iter(), &obstacles);
    let ks: Vec<Vec<f64>> = vec![
        vec![1.0, 1.0, 0.5],
        vec![f64::NAN, 0.0, 0.0],
        vec![0.0, f64::NAN, 1.0],
        vec![1e200, 1e200, 0.0],
        vec![1.0, -1.0, -1.0],
        vec![0.1, 0.2, 0.3],
        vec![-0.5, 0.4, -0.3],
    ];
    let mut non_finite = 0;
    for k in &ks {
        let mut g = vec![0.0; 3];
        let m = set.eval_max(k, &mut g);
        let (mut best, mut best_grad) = (f64::NEG_INFINITY, vec![0.0; 3]);
        for c in set.groups().iter().flat_map(|g| g.constraints.iter()) {
            let mut cg = vec![0.0; 3];
            let v = c.eval(k, &mut cg);
            if v > best {
                (best, best_grad) = (v, cg);
            }
        }
        assert_eq!(m.to_bits(), best.to_bits(), "at {k:?}: {m} vs {best}");
        assert_eq!(g.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), best_grad.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), "subgradient at {k:?}");
        non_finite += usize::from(set.groups()[0].centre.iter().any(|p| !p.eval(k).is_finite()));
    }
    assert!(set.groups().len() == 3 && non_finite >= 4, "{non_finite} of {} points had a non-finite centre", ks.len());
}

#[test]
fn collision_active_facet_is_the_first_maximum_and_normals_are_distinct() {
    // The optimiser's facet search against the plain first-maximum loop over
    // the stored facets, bit for bit; and no stored normal repeats another,
    // or its negative, exactly.
    let set = collision_set_beside_the_arm([0.1, -0.05, 0.0], [0.03, 0.02, 0.04]);
    let mut r = rng(9);
    let (mut checked, mut facets) = (0usize, 0usize);
    for cons in set.groups().iter().map(|g| &g.constraints) {
        for c in cons {
            let normals: Vec<[f64; 3]> = c.facets().map(|(n, _)| n).collect();
            facets += normals.len();
            for (i, a) in normals.iter().enumerate() {
                for b in &normals[..i] {
                    assert!(a != b && a.map(|x| -x) != *b, "repeated normal {a:?}");
                }
            }
            for _ in 0..5 {
                let rel: Vec3 = std::array::from_fn(|_| r.gen_range(-0.3..0.3));
                let (mut best, mut dir) = (f64::NEG_INFINITY, [0.0; 3]);
                for (n, d) in c.facets() {
                    let dot = n[0] * rel[0] + n[1] * rel[1] + n[2] * rel[2];
                    if dot.abs() - d > best {
                        best = dot.abs() - d;
                        dir = n.map(|x| x * dot.signum());
                    }
                }
                let (b, dd) = c.active_facet(&rel);
                assert!(b == best && dd == dir, "active facet {b} {dd:?} vs {best} {dir:?}");
                checked += 1;
            }
        }
    }
    eprintln!("active facet: {checked} points over {facets} facets");
    assert!(checked >= 100, "too few constraints: {checked}");
}

#[test]
fn shared_monomial_values_equal_each_polynomial_bit_for_bit() {
    // The optimiser evaluates a swept box's three centre polynomials, and an
    // interval's five wrench polynomials, over their shared monomials: each
    // value must be the very float of the polynomial evaluated alone.
    use waitr::constraints::{ContactConstraint, PowTable};
    let model = builtin();
    let start = DesiredState { q: vec![0.3, -0.5, 0.2, -1.5, 0.1, 0.5, -0.2], qd: vec![0.2, -0.1, 0.15, 0.1, -0.2, 0.1, 0.05], qdd: vec![0.3; 7] };
    let reach = swept_sets(&model, &builtin_bounds(), &start, 16);
    let mut r = rng(12);
    let (mut values, mut shared_terms, mut padded, mut padded_contact, mut row_gradients) = (0usize, 0usize, 0usize, 0usize, 0usize);
    // Every swept box's centre over one monomial basis, as the collision set
    // evaluates them.
    let mut builder = waitr::constraints::BasisBuilder::new();
    let in_basis: Vec<Vec<_>> = reach.intervals.iter().map(|iv| iv.occupancy.iter().map(|o| builder.rebase([&o.center[0], &o.center[1], &o.center[2]])).collect()).collect();
    let basis = builder.finish();
    // And all of them back to back, as `CollisionSet::eval_max` reads them.
    let mut list = waitr::constraints::BasisPolysList::default();
    in_basis.iter().flatten().for_each(|b| list.push(b));
    assert_eq!(list.len(), in_basis.iter().map(Vec::len).sum::<usize>());
    let distinct: std::collections::HashSet<Vec<(u16, u8)>> = reach.intervals.iter().flat_map(|iv| iv.occupancy.iter()).flat_map(|o| o.center.iter()).flat_map(|p| p.terms().map(|(m, _)| m.to_vec())).collect();
    assert_eq!(basis.len(), distinct.len(), "one basis monomial per distinct monomial");
    for _ in 0..20 {
        let k: Vec<f64> = (0..7).map(|_| if r.gen_bool(0.2) { if r.gen_bool(0.5) { 1.0 } else { -1.0 } } else { r.gen_range(-1.0..1.0) }).collect();
        let pw = PowTable::new(&k);
        let basis_values = basis.values(&pw);
        let mut entry = 0;
        for (iv, in_basis) in reach.intervals.iter().zip(&in_basis) {
            for (o, b) in iv.occupancy.iter().zip(in_basis) {
                let over_basis = b.eval(&basis_values);
                let from_list = list.eval(entry, &basis_values);
                entry += 1;
                for c in 0..3 {
                    assert_eq!(over_basis[c].to_bits(), o.center[c].eval_pw(&pw).to_bits(), "{} interval {} coordinate {c}, over the basis", o.link, o.interval);
                    assert_eq!(from_list[c].to_bits(), over_basis[c].to_bits(), "{} interval {} coordinate {c}, from the list", o.link, o.interval);
                    values += 1;
                }
                shared_terms += b.len();
            }
            let cc = ContactConstraint::new(iv, 7, 0.6, 0.04, 1e-3);
            // Gradients of only some rows: those rows are the floats of all
            // rows' gradients (every mask of separation, slip, tip).
            let mut all: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; 7]);
            let v_all = cc.eval_pw(&pw, Some(&mut all));
            for mask in 1..8u8 {
                let want: [bool; 3] = std::array::from_fn(|row| mask >> row & 1 == 1);
                let mut some: [Vec<f64>; 3] = std::array::from_fn(|_| vec![f64::NAN; 7]);
                let v = cc.eval_pw_rows(&pw, Some(&mut some), want);
                assert_eq!([v.sep, v.slip, v.tip].map(f64::to_bits), [v_all.sep, v_all.slip, v_all.tip].map(f64::to_bits), "interval {} values, rows {want:?}", iv.index);
                for row in (0..3).filter(|&row| want[row]) {
                    assert_eq!(some[row].iter().map(|x| x.to_bits()).collect::<Vec<_>>(), all[row].iter().map(|x| x.to_bits()).collect::<Vec<_>>(), "interval {} row {row} of {want:?}", iv.index);
                    row_gradients += 1;
                }
            }
            let shared = cc.component_values(&pw);
            padded_contact += cc.is_padded(7) as usize;
            for (c, comp) in [&cc.fx, &cc.fy, &cc.fz, &cc.nx, &cc.ny].into_iter().enumerate() {
                assert_eq!(shared[c].to_bits(), comp.poly.eval_pw(&pw).to_bits(), "interval {} wrench component {c}", iv.index);
                values += 1;
            }
            // The force's three polynomials gathered again: the padded loop
            // and the general one give each polynomial's own floats.
            let force = waitr::constraints::KPolys::gather(&iv.wrench().force, 7, [&cc.fx.poly, &cc.fy.poly, &cc.fz.poly]);
            let (fast, general) = (force.eval_pw(&pw), force.unpadded().eval_pw(&pw));
            padded += force.is_padded(7) as usize;
            for (c, comp) in [&cc.fx, &cc.fy, &cc.fz].into_iter().enumerate() {
                assert_eq!(fast[c].to_bits(), comp.poly.eval_pw(&pw).to_bits(), "interval {} force {c}, padded", iv.index);
                assert_eq!(general[c].to_bits(), comp.poly.eval_pw(&pw).to_bits(), "interval {} force {c}, term by term", iv.index);
                values += 1;
            }
        }
    }
    // The allocation-free decoding of monomials agrees with `k_factors`.
    let (mut k_only, mut other) = (0usize, 0usize);
    let mut factors = Vec::new();
    for iv in &reach.intervals {
        let force = &iv.wrench().force;
        for i in 0..force.len() {
            let mut visited = Vec::new();
            assert!(force.all_factors(i, |v, e| {
                visited.push((v, e));
                true
            }));
            let lanes: Vec<_> = (0..force.vars().len()).filter(|&l| force.exponent(i, l) != 0).map(|l| (force.vars()[l], force.exponent(i, l))).collect();
            assert_eq!(visited, lanes, "interval {} monomial {i}: all_factors", iv.index);
            assert_eq!(force.monomial(i), lanes, "interval {} monomial {i}: monomial", iv.index);
            let want = waitr::constraints::k_factors(&force.monomial(i), 7);
            let got = waitr::constraints::k_factors_into(force, i, 7, &mut factors);
            assert_eq!(got, want.is_some(), "interval {} monomial {i}", iv.index);
            if let Some(w) = want {
                assert_eq!(factors, w, "interval {} monomial {i}", iv.index);
                k_only += 1;
            } else {
                other += 1;
            }
        }
    }
    assert!(k_only > 100 && other > 100, "{k_only} k-only and {other} other monomials");
    let boxes: usize = reach.intervals.iter().map(|iv| iv.occupancy.len()).sum();
    // Both loops of `KPolys::eval_pw` are compared: the padded one (terms of
    // at most four factors, which is every term here) and the general one.
    assert!(padded > 0 && padded_contact > 0, "{padded} of {} forces and {padded_contact} of {} wrenches padded", 20 * 16, 20 * 16);
    assert_eq!(row_gradients, 20 * 16 * 12, "each of 3 rows in 4 of the 7 masks");
    assert!(boxes >= 16 * 10 && values == 20 * (3 * boxes + 8 * 16) && shared_terms > 20 * boxes, "{values} values, {boxes} boxes, {shared_terms} centre terms");
}

/// Obstacles for one start: half scattered around the arm, half on the
/// collision boxes at sampled configurations of the iteration (so that
/// overlaps occur).
fn obstacles_on_and_around(model: &Model, reach: &ReachSet, tb: &TrackingBounds, r: &mut impl Rng) -> Vec<BoxObstacle> {
    let s = &reach.settings;
    let mut obstacles: Vec<BoxObstacle> = (0..6).map(|_| BoxObstacle::axis_aligned([r.gen_range(-0.8..0.8), r.gen_range(-0.8..0.8), r.gen_range(0.0..1.3)], [r.gen_range(0.01..0.05); 3])).collect();
    for _ in 0..6 {
        let k: Vec<f64> = (0..model.dof()).map(|_| r.gen_range(-1.0..1.0)).collect();
        let (qd_, _, _) = Plan::new(reach.start.clone(), k, &s.plan).eval(r.gen_range(0.0..s.plan.t_f));
        let e = ball(r, model.dof(), tb.eps_p, false);
        let q: Vec<f64> = qd_.iter().zip(&e).map(|(a, b)| a - b).collect();
        let b = &model.collision_boxes[r.gen_range(0..model.collision_boxes.len())];
        let (_, p, rot) = poses(model, &q).into_iter().find(|(n, _, _)| *n == b.link).unwrap();
        let w = mat_vec(&rot, &b.center);
        let jitter: Vec3 = std::array::from_fn(|_| r.gen_range(-0.05..0.05));
        obstacles.push(BoxObstacle::axis_aligned(std::array::from_fn(|c| p[c] + w[c] + jitter[c]), [r.gen_range(0.01..0.05), r.gen_range(0.01..0.05), r.gen_range(0.01..0.05)]));
    }
    obstacles
}

#[test]
fn occupancy_screen_never_clears_a_box_that_meets_an_obstacle() {
    // Sampled plans, times and tracking errors: every (box, obstacle) pair
    // that the exact separating-axis test finds intersecting must be on a box
    // the screen kept for that interval.
    use waitr::reach::boxes_near_obstacles;
    let model = builtin();
    let tb = builtin_bounds();
    let meets = Tally::new("occupancy_screen");
    let mut r = rng(71);
    let (mut cleared, mut boxes) = (0usize, 0usize);
    for _ in 0..4 {
        let start = random_moving_start(&mut r);
        let reach = swept_sets(&model, &tb, &start, 16);
        let obstacles = obstacles_on_and_around(&model, &reach, &tb, &mut r);
        let s = &reach.settings;
        let near: Vec<Vec<bool>> = reach.intervals.iter().map(|iv| boxes_near_obstacles(&model, &iv.q.iter().map(|p| p.to_interval()).collect::<Vec<_>>(), &obstacles)).collect();
        cleared += near.iter().flatten().filter(|n| !**n).count();
        boxes += near.iter().flatten().count();
        for _ in 0..3000 {
            let k: Vec<f64> = (0..7).map(|_| if r.gen_bool(0.25) { [-1.0, 1.0][r.gen_range(0..2)] } else { r.gen_range(-1.0..1.0) }).collect();
            let i = r.gen_range(0..s.plan.n_t);
            let q = executed_configuration(&start, &k, reach.intervals[i].t, s, &tb, &mut r);
            for (link, o) in waitr::constraints::obstacles_overlapping(&model, &q, &obstacles) {
                // Every box on that link (fixed links merged into it carry several).
                let on_link: Vec<usize> = model.collision_boxes.iter().enumerate().filter(|(_, b)| b.link == link).map(|(bi, _)| bi).collect();
                assert!(meets.check(on_link.iter().any(|&bi| near[i][bi])), "the screen cleared {link} in interval {i}, which meets obstacle {o}");
            }
        }
    }
    meets.finish(500);
    // The screen must also clear boxes (half the obstacles sit on the arm
    // here, so most swept boxes are near one), or it proves nothing.
    assert!(cleared * 8 > boxes, "the screen cleared only {cleared} of {boxes} swept boxes");
}

#[test]
fn reach_among_obstacles_keeps_the_full_sets_of_the_boxes_it_computes() {
    // The occupancy of a kept box, and every other set, are the full
    // computation's floats; the boxes left out are the ones the screen
    // cleared. Also counts the pairs the polynomial-zonotope bounding-box
    // test would have kept but the screen cleared (where the two pruned
    // constraint sets differ).
    use waitr::reach::{boxes_near_obstacles, reach_iteration_among};
    let model = builtin();
    let tb = builtin_bounds();
    let mut r = rng(72);
    let start = DesiredState { q: vec![0.3, -0.5, 0.2, -1.5, 0.1, 0.5, -0.2], qd: vec![0.2, -0.1, 0.15, 0.1, -0.2, 0.1, 0.05], qdd: vec![0.3; 7] };
    let full = swept_sets(&model, &tb, &start, 16);
    let obstacles = obstacles_on_and_around(&model, &full, &tb, &mut r);
    let among = reach_iteration_among(&model, &start, &full.settings, &tb, &obstacles).unwrap();
    let (mut kept, mut cleared, mut pz_kept_cleared) = (0usize, 0usize, 0usize);
    for (a, f) in among.intervals.iter().zip(&full.intervals) {
        assert_eq!(format!("{:?}", (&a.wrench().force, &a.wrench().moment, &a.q, &a.qd)), format!("{:?}", (&f.wrench().force, &f.wrench().moment, &f.q, &f.qd)), "interval {}", f.index);
        let near = boxes_near_obstacles(&model, &f.q.iter().map(|p| p.to_interval()).collect::<Vec<_>>(), &obstacles);
        let wanted: Vec<&waitr::reach::Occupancy> = f.occupancy.iter().zip(&near).filter(|(_, n)| **n).map(|(o, _)| o).collect();
        assert_eq!(a.occupancy.len(), wanted.len(), "interval {}", f.index);
        for (x, y) in a.occupancy.iter().zip(&wanted) {
            assert_eq!(format!("{x:?}"), format!("{y:?}"), "interval {} box on {}", f.index, y.link);
        }
        kept += wanted.len();
        for (o, n) in f.occupancy.iter().zip(&near) {
            if !n {
                cleared += 1;
                pz_kept_cleared += obstacles.iter().filter(|ob| CollisionConstraint::relevant(o, ob).is_some()).count();
            }
        }
    }
    eprintln!("screen: {kept} swept boxes kept, {cleared} cleared; {pz_kept_cleared} (box, obstacle) pairs cleared that the PZ bounding box kept");
    assert!(kept > 0 && cleared > 0, "{kept} kept, {cleared} cleared");
    // Without obstacles, nothing needs an occupancy.
    let bare = reach_iteration_among(&model, &start, &full.settings, &tb, &[]).unwrap();
    assert!(bare.intervals.iter().all(|iv| iv.occupancy.is_empty()));
}

#[test]
fn reach_without_the_wrench_keeps_every_other_set_float_for_float() {
    // The ARMOUR baseline skips the wrench; the rotations it forms on their
    // own must give the occupancy the sets with the wrench have, and the input
    // and joint-state sets must not move either (a moving start, so that the
    // sets depend on k, the tracking errors and time).
    let model = builtin();
    let tb = builtin_bounds();
    let mut r = rng(73);
    let mut compared = 0usize;
    for _ in 0..3 {
        let start = random_moving_start(&mut r);
        let mut s = ReachSettings::for_model(&model);
        s.plan.n_t = 12;
        let with = reach_iteration(&model, &start, &s, &tb).unwrap();
        s.wrench = false;
        let without = reach_iteration(&model, &start, &s, &tb).unwrap();
        for (a, b) in without.intervals.iter().zip(&with.intervals) {
            assert!(a.wrench.is_none() && b.wrench.is_some(), "interval {}", b.index);
            let rest = |x: &waitr::reach::IntervalReach| format!("{:?}", (&x.occupancy, &x.input, x.input_radius, x.rho_norm, x.c_norm, &x.q, &x.qd, x.t));
            assert_eq!(rest(a), rest(b), "interval {}", b.index);
            // The acceleration bound is the wrench's: with the wrench computed
            // per pair of intervals it is the pair's, at least the interval's own.
            assert!(b.accel_dev >= a.accel_dev, "interval {}: {} < {}", b.index, b.accel_dev, a.accel_dev);
            assert!(!a.occupancy.is_empty() && a.input.is_some(), "interval {}: nothing to compare", b.index);
            compared += a.occupancy.len();
        }
    }
    assert!(compared >= 3 * 12 * 11, "compared only {compared} swept boxes");
}

/// `forward_occupancy` is the reach iteration's occupancy, float for float,
/// per group and per interval, with and without obstacles (whose screen
/// clears some boxes), and with the wrench on or off.
#[test]
fn forward_occupancy_is_the_reach_iterations_occupancy_float_for_float() {
    use waitr::reach::{forward_occupancy, reach_iteration_among, Occupancy};
    let model = builtin();
    let tb = TrackingBounds::new(Gains::default(), 8.03, 19.76).unwrap();
    let mut r = rng(62);
    let bits = |o: &Occupancy| (o.link.clone(), o.interval, o.generators.iter().flatten().map(|x| x.to_bits()).collect::<Vec<u64>>(), format!("{:?}", o.center));
    let (mut boxes, mut cleared) = (0, 0);
    for (split, wrench) in [(4, false), (1, false), (1, true), (8, true)] {
        let start = random_moving_start(&mut r);
        let mut s = ReachSettings::for_model(&model);
        s.plan.n_t = 16;
        s.input = false;
        s.wrench = wrench;
        s.occupancy_split = split;
        let obstacles: Vec<BoxObstacle> = (0..6).map(|_| BoxObstacle::axis_aligned([r.gen_range(-0.6..0.6), r.gen_range(-0.6..0.6), r.gen_range(0.0..1.0)], [0.1, 0.1, 0.1])).collect();
        for among in [None, Some(&obstacles[..])] {
            let reach = match among {
                Some(o) => reach_iteration_among(&model, &start, &s, &tb, o).unwrap(),
                None => reach_iteration(&model, &start, &s, &tb).unwrap(),
            };
            let alone = forward_occupancy(&model, &start, &s, &tb, among).unwrap();
            assert_eq!(alone.len(), reach.intervals.len(), "split {split}: one list per interval");
            for (iv, occ) in reach.intervals.iter().zip(&alone) {
                assert_eq!(iv.occupancy.iter().map(bits).collect::<Vec<_>>(), occ.iter().map(bits).collect::<Vec<_>>(), "split {split}, wrench {wrench}, interval {}", iv.index);
                boxes += occ.len();
                cleared += model.collision_boxes.len() - occ.len();
            }
        }
    }
    assert!(boxes > 500 && cleared > 20, "{boxes} swept boxes compared, {cleared} cleared by the screen");
}
