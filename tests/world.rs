//! Random worlds, `waitr world`, and the high-level planners.

mod common;

use common::{rng, Tally};
use std::process::Command;
use waitr::constraints::{obstacles_overlapping, BoxObstacle};
use waitr::experiment::{random_world, World, WorldSettings};
use waitr::model::builtin;
use waitr::planner::hlp::{joint_diff, joint_distance, GraphPlanner, GraphSettings, HighLevelPlanner, StraightLine};
use waitr::sim::{sample_true_system, true_contact_wrench};

fn inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn worlds_are_deterministic_per_seed() {
    let model = builtin();
    let s = WorldSettings::default();
    let mut distinct = std::collections::HashSet::new();
    for seed in 0..20 {
        let a = random_world(&model, seed, &s).unwrap();
        let b = random_world(&model, seed, &s).unwrap();
        assert_eq!(a, b, "seed {seed}: two draws differ");
        assert_eq!(a.seed, seed);
        distinct.insert(format!("{:?}", a.start));
    }
    assert_eq!(distinct.len(), 20, "different seeds gave equal starts");
}

#[test]
fn worlds_are_valid_level_and_clear_of_obstacles() {
    let model = builtin();
    let s = WorldSettings::default();
    let tally = Tally::new("world_static_contact");
    let mut r = rng(11);
    let zero = vec![0.0; model.dof()];
    let mut dists = Vec::new();
    for seed in 0..60 {
        let w = random_world(&model, seed, &s).unwrap();
        w.validate(&model, "test").unwrap();
        assert_eq!(w.obstacles.len(), 10);
        let d = w.distance(&model);
        assert!(d >= s.min_distance && d <= s.max_distance, "seed {seed}: distance {d}");
        dists.push(d);
        for o in &w.obstacles {
            assert!(o.half_extents.iter().all(|&h| h >= s.side_min / 2.0 && h <= s.side_max / 2.0));
            assert!(o.center[2] - o.half_extents[2] >= 0.0, "obstacle below the floor");
        }
        let fat: Vec<BoxObstacle> = w.obstacles.iter().map(|o| BoxObstacle::axis_aligned(o.center, o.half_extents.map(|h| h + s.clearance - 1e-9))).collect();
        for q in [&w.start, &w.goal] {
            assert!(obstacles_overlapping(&model, q, &fat).is_empty(), "seed {seed}: obstacle within the clearance");
            for k in 0..10 {
                let sys = sample_true_system(&model, &mut r, k % 2 == 0);
                let (f, m) = true_contact_wrench(&model, &sys, q, &zero, &zero);
                // The world promises the conditions with factor 0.5 at the box
                // vertices; a true system anywhere in the box must meet factor 0.5 too
                // (mass and COM enter linearly).
                let ok = f[2] > 0.0 && f[0].hypot(f[1]) <= 0.5 * sys.mu_s * f[2] * (1.0 + 1e-9) && m[0].hypot(m[1]) <= 0.5 * sys.patch_radius * f[2] * (1.0 + 1e-9);
                tally.check(ok);
            }
        }
    }
    dists.sort_by(f64::total_cmp);
    eprintln!("‖goal − start‖∞ over 60 worlds: min {:.3}, median {:.3}, max {:.3} rad", dists[0], dists[30], dists[59]);
    tally.finish(1200);
}

#[test]
fn world_validation_names_file_field_and_reason() {
    let model = builtin();
    let w = random_world(&model, 4, &WorldSettings::default()).unwrap();
    let msg = |w: &World| w.validate(&model, "world.json").unwrap_err().message().to_string();
    let mut bad = w.clone();
    bad.format = "other".into();
    assert!(msg(&bad).starts_with("world.json: format:"), "{}", msg(&bad));
    let mut bad = w.clone();
    bad.start.pop();
    assert!(msg(&bad).starts_with("world.json: start: 6 values"), "{}", msg(&bad));
    let mut bad = w.clone();
    bad.goal[2] = f64::NAN;
    assert!(msg(&bad).starts_with("world.json: goal[2]: not a finite"), "{}", msg(&bad));
    let mut bad = w.clone();
    bad.start[1] = 2.5;
    assert!(msg(&bad).contains("start[1]") && msg(&bad).contains("outside the position limits"), "{}", msg(&bad));
    let mut bad = w.clone();
    bad.obstacles[3].half_extents[1] = 0.0;
    assert!(msg(&bad).starts_with("world.json: obstacles[3].half_extents: must be positive"), "{}", msg(&bad));
    let mut bad = w.clone();
    let tray = waitr::dynamics::frame_poses(&model, &w.start).into_iter().find(|f| f.link == "object_link").unwrap();
    bad.obstacles[3] = BoxObstacle::axis_aligned(tray.p, [0.02; 3]);
    let m = msg(&bad);
    assert!(m.starts_with("world.json: obstacles[3]: overlaps ") && m.ends_with("at the start"), "{m}");
    // Unknown fields and malformed JSON: one line naming the file.
    let text = serde_json::to_string(&w).unwrap().replacen('{', "{\"extra\": 1, ", 1);
    let e = World::from_json(&text, "world.json").unwrap_err();
    assert!(e.message().starts_with("world.json: extra: unknown field `extra`") && !e.message().contains('\n'), "{}", e.message());
    assert!(World::from_json("{", "w.json").unwrap_err().message().starts_with("w.json: "));
    let text = serde_json::to_string(&w).unwrap().replace("\"rotation\"", "\"rotaton\"");
    let e = World::from_json(&text, "world.json").unwrap_err();
    assert!(e.message().starts_with("world.json: obstacles[0]: unknown field `rotaton`"), "{}", e.message());
    // The schema file is valid JSON and names the same top-level fields.
    let schema: serde_json::Value = serde_json::from_str(include_str!("../schemas/world.schema.json")).unwrap();
    let mut req: Vec<&str> = schema["required"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
    req.sort();
    let v = serde_json::to_value(&w).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort();
    assert_eq!(req, keys);
}

#[test]
fn world_files_round_trip() {
    let model = builtin();
    let dir = std::env::temp_dir().join(format!("waitr-world-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("w.json");
    let w = random_world(&model, 9, &WorldSettings::default()).unwrap();
    w.save(&path).unwrap();
    assert_eq!(World::load(&path, &model).unwrap(), w);
    let e = World::load(&dir.join("missing.json"), &model).unwrap_err();
    assert!(e.message().contains("missing.json: cannot read"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn world_command_writes_a_valid_file_and_rejects_bad_input() {
    let model = builtin();
    let dir = std::env::temp_dir().join(format!("waitr-world-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("w.json");
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_waitr")).args(args).output().unwrap();
    let o = run(&["world", "--seed", "5", "--obstacles", "4", "--out", out.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["obstacles"], 4);
    let w = World::load(&out, &model).unwrap();
    assert_eq!(w, random_world(&model, 5, &WorldSettings { obstacles: 4, ..WorldSettings::default() }).unwrap());
    assert!(!dir.join("w.json.tmp").exists());
    for args in [vec!["world", "--seed", "1", "--side-min", "-1", "--out", out.to_str().unwrap()], vec!["world", "--seed", "x", "--out", "a"], vec!["world", "--seed", "1", "--model", "/nonexistent.urdf", "--out", "a"]] {
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.starts_with("error:"), "{err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn straight_line_waypoints_step_along_the_line() {
    let model = builtin();
    let sl = StraightLine::with_default_step(&model);
    let mut r = rng(3);
    let mut checked = 0;
    for seed in 0..30 {
        let w = random_world(&model, seed, &WorldSettings::default()).unwrap();
        let (q, goal) = (&w.start, &w.goal);
        let wp = sl.step_toward(q, goal);
        let step = joint_diff(&model, q, &wp);
        let full = joint_diff(&model, q, goal);
        assert!((inf(&step) - sl.step.min(inf(&full))).abs() < 1e-12);
        // Collinear with the (wrapped) direction to the goal.
        let s = inf(&step) / inf(&full);
        assert!(step.iter().zip(&full).all(|(a, b)| (a - s * b).abs() < 1e-12));
        checked += 1;
        // Close to the goal the waypoint is the goal itself.
        let near: Vec<f64> = goal.iter().map(|g| g + r.gen_range(-0.01..0.01)).collect();
        assert!(joint_distance(&model, &sl.step_toward(&near, goal), goal) < 1e-12);
    }
    // Continuous joints go the short way round; limited ones never wrap.
    let mut q = vec![0.0; 7];
    let mut g = vec![0.0; 7];
    q[0] = 3.0;
    g[0] = -3.0;
    let wp = StraightLine::new(&model, 0.1).step_toward(&q, &g);
    assert!(wp[0] > 3.0 && (wp[0] - 3.1).abs() < 1e-12, "{}", wp[0]);
    q[1] = 2.0;
    g[1] = -2.0;
    g[0] = 3.0;
    let wp = StraightLine::new(&model, 0.1).step_toward(&q, &g);
    assert!((wp[1] - 1.9).abs() < 1e-12);
    let mut hl: Box<dyn HighLevelPlanner> = Box::new(sl);
    assert_eq!(hl.name(), "straight_line");
    assert_eq!(hl.waypoint(&q, &q), q);
    eprintln!("straight line: {checked} worlds checked");
}
use rand::Rng;

fn small_graph() -> GraphSettings {
    GraphSettings { nodes: 1500, ..GraphSettings::default() }
}

#[test]
fn graph_paths_avoid_obstacles_and_reach_the_goal() {
    let model = builtin();
    let settings = small_graph();
    let dir = std::env::temp_dir().join(format!("waitr-graph-{}", std::process::id()));
    let cache = dir.join("roadmap.json");
    let (g, s1) = GraphPlanner::load_or_build(&model, &cache, &settings).unwrap();
    assert!(!s1.from_cache && s1.nodes == settings.nodes && s1.edges > settings.nodes, "{s1:?}");
    let (g2, s2) = GraphPlanner::load_or_build(&model, &cache, &settings).unwrap();
    assert!(s2.from_cache);
    assert_eq!(g2.roadmap().nodes, g.roadmap().nodes);
    // Other settings: rebuilt, not the cached graph.
    let (_, s3) = GraphPlanner::load_or_build(&model, &cache, &GraphSettings { nodes: 200, ..settings.clone() }).unwrap();
    assert!(!s3.from_cache && s3.nodes == 200);
    eprintln!("roadmap {} nodes, {} edges, largest component {}, built in {:.2} s", s1.nodes, s1.edges, s1.largest_component, s1.build_seconds);
    std::fs::remove_dir_all(&dir).ok();

    // An easy world: no obstacles; the path ends at the goal and following
    // the waypoints reaches it.
    let w = random_world(&model, 2, &WorldSettings { obstacles: 0, ..WorldSettings::default() }).unwrap();
    let mut p = g.with_obstacles(&[]);
    let path = p.shortest_path(&w.start, &w.goal).expect("a path in free space");
    assert!(joint_distance(&model, path.last().unwrap(), &w.goal) < 1e-9);
    let mut q = w.start.clone();
    let mut steps = 0;
    while joint_distance(&model, &q, &w.goal) > 1e-9 && steps < 2000 {
        let wp = p.waypoint(&q, &w.goal);
        assert!(joint_distance(&model, &q, &wp) <= settings.lookahead + 1e-9);
        q = wp;
        steps += 1;
    }
    assert!(joint_distance(&model, &q, &w.goal) < 1e-9, "goal not reached after {steps} waypoints");

    // Worlds with obstacles: every path point misses the inflated obstacles,
    // the segments between them (sampled elsewhere than the planner's own
    // checks) the true ones; pruned nodes are the colliding ones.
    let tally = Tally::new("graph_path_free");
    let mut found = 0;
    for seed in 0..15 {
        let w = random_world(&model, seed, &WorldSettings::default()).unwrap();
        let mut p = g.with_obstacles(&w.obstacles);
        let fat: Vec<BoxObstacle> = w.obstacles.iter().map(|o| BoxObstacle::axis_aligned(o.center, o.half_extents.map(|h| h + settings.clearance))).collect();
        for (i, node) in g.roadmap().nodes.iter().enumerate().step_by(37) {
            assert_eq!(p.node_is_free(i), obstacles_overlapping(&model, node, &fat).is_empty());
        }
        let Some(path) = p.shortest_path(&w.start, &w.goal) else { continue };
        found += 1;
        for q in &path[1..path.len() - 1] {
            tally.check(obstacles_overlapping(&model, q, &fat).is_empty());
        }
        for pair in path.windows(2) {
            let d = joint_diff(&model, &pair[0], &pair[1]);
            for s in 0..=20 {
                let q: Vec<f64> = pair[0].iter().zip(&d).map(|(a, x)| a + x * s as f64 / 20.0).collect();
                tally.check(obstacles_overlapping(&model, &q, &w.obstacles).is_empty());
            }
        }
    }
    eprintln!("graph: paths found in {found} of 15 worlds");
    assert!(found >= 8, "paths found in only {found} of 15 worlds");
    tally.finish(500);
}

/// ∞-norm length of a path whose points are unwrapped along it.
fn path_length(path: &[Vec<f64>]) -> f64 {
    path.windows(2).map(|w| w[0].iter().zip(&w[1]).fold(0.0f64, |m, (a, b)| m.max((b - a).abs()))).sum()
}

#[test]
fn local_nodes_and_shortcuts_shorten_graph_paths_and_keep_them_level_and_free() {
    let model = builtin();
    let dense = small_graph();
    let sparse = GraphSettings { local_nodes: 0, ..dense.clone() };
    let (g_dense, _) = GraphPlanner::build(&model, &dense);
    let (g_sparse, _) = GraphPlanner::build(&model, &sparse);
    assert_eq!(g_dense.roadmap().nodes, g_sparse.roadmap().nodes, "local settings must not change the roadmap");
    let nominal = vec![model.nominal_params(&waitr::spatial::Float)];
    let tally = Tally::new("graph_local_path_level_and_free");
    let (mut with, mut without, mut compared) = (0.0, 0.0, 0);
    for seed in 0..12 {
        let w = random_world(&model, 100 + seed, &WorldSettings::default()).unwrap();
        let a = g_dense.with_obstacles(&w.obstacles).shortest_path(&w.start, &w.goal);
        let b = g_sparse.with_obstacles(&w.obstacles).shortest_path(&w.start, &w.goal);
        if let Some(path) = &a {
            assert!(joint_distance(&model, path.last().unwrap(), &w.goal) < 1e-9);
            // Every segment, sampled at other points than the planner's own
            // checks (every 0.02 rad against obstacles inflated by the
            // clearance): clear of the true obstacles, and level. The graph
            // has no safety duty (the planner certifies every plan); this
            // checks that its margin is not eaten by the sampling.
            for pair in path.windows(2) {
                for s in 0..=40 {
                    let q: Vec<f64> = pair[0].iter().zip(&pair[1]).map(|(x, y)| x + (y - x) * s as f64 / 40.0).collect();
                    tally.check(obstacles_overlapping(&model, &q, &w.obstacles).is_empty());
                    tally.check(waitr::planner::hlp::level::static_contact_ratio(&model, &nominal, &q) <= dense.edge_contact_factor * 1.05);
                }
            }
        }
        // The local nodes only add to the graph and a shortcut never
        // lengthens a path, so a roadmap path implies a path no longer.
        if let Some(pb) = &b {
            let pa = a.as_ref().expect("adding nodes cannot lose a path");
            assert!(path_length(pa) <= path_length(pb) + 1e-9, "seed {seed}: {} > {}", path_length(pa), path_length(pb));
            with += path_length(pa);
            without += path_length(pb);
            compared += 1;
        }
    }
    eprintln!("graph paths over {compared} worlds: {with:.2} rad with local nodes and shortcuts, {without:.2} rad on the roadmap alone");
    assert!(compared >= 6, "only {compared} worlds compared");
    assert!(with < 0.8 * without, "local nodes shortened the paths only from {without:.2} to {with:.2} rad");
    tally.finish(2000);
}

/// Worlds keep starts and goals the robust controller can hold within the
/// torque limits (`WorldSettings::hold_factor`): on the built-in arm with
/// the wrist limited to 9 N·m and the other joints to 39 N·m (the limits of
/// Kinova's URDF), which the controller's worst case at rest often exceeds.
/// Without the test some of the same seeds give such a pose; with it none
/// does, and a factor no pose meets ends in an error that says why.
#[test]
fn worlds_keep_poses_the_controller_can_hold_within_the_torque_limits() {
    use waitr::control::{resting_input_ratio, MismatchBound, TrackingBounds};
    use waitr::experiment::random_world_held;
    let builtin_model = builtin();
    let tb = TrackingBounds::certified(&builtin_model).unwrap();
    let mut model = builtin_model.clone();
    let n = model.dof();
    for (j, joint) in model.joints.iter_mut().enumerate() {
        joint.torque_limit = if j + 3 >= n { 9.0 } else { 39.0 };
    }
    let mismatch = MismatchBound::new(&model);
    let held = WorldSettings { obstacles: 0, ..WorldSettings::default() };
    let unheld = WorldSettings { hold_factor: f64::INFINITY, ..held.clone() };
    let (mut checked, mut over_without) = (0, 0);
    let mut worst_with: f64 = 0.0;
    for seed in 0..12 {
        let w = random_world_held(&model, Some(&tb), seed, &held).unwrap();
        for q in [&w.start, &w.goal] {
            let ratio = resting_input_ratio(&model, &tb, &mismatch, q);
            worst_with = worst_with.max(ratio);
            assert!(ratio <= held.hold_factor, "seed {seed}: a pose needs {ratio} of a limit to hold");
            checked += 1;
        }
        let free = random_world_held(&model, Some(&tb), seed, &unheld).unwrap();
        over_without += [&free.start, &free.goal].iter().filter(|q| resting_input_ratio(&model, &tb, &mismatch, q) > held.hold_factor).count();
    }
    eprintln!("hold test: {checked} poses, worst ratio {worst_with:.3}; without it {over_without} of {checked} above {}", held.hold_factor);
    assert_eq!(checked, 24);
    assert!(over_without > 0, "no pose of these seeds needed the test");
    // The built-in limits are far above what holding takes.
    let w = random_world(&builtin_model, 3, &WorldSettings::default()).unwrap();
    assert!(resting_input_ratio(&builtin_model, &tb, &MismatchBound::new(&builtin_model), &w.start) <= 0.9);
    // A factor no level pose meets: the search fails and says why.
    let tiny = WorldSettings { hold_factor: 0.05, max_attempts: 200, ..held };
    let err = random_world_held(&model, Some(&tb), 1, &tiny).unwrap_err().to_string();
    assert!(err.contains("turned away") && err.contains("--hold-factor"), "{err}");
}
