//! The graph high-level planner: a roadmap over level-tray configurations
//! (the same construction as a world's start and goal), each node joined to
//! its nearest neighbours in the joint-space ∞-norm by straight edges that
//! stay level at sampled intermediate configurations. The roadmap depends on
//! the model only, so it is built once and cached on disk; per world, nodes
//! in collision with the (inflated) obstacles are removed, edges are checked
//! lazily when a shortest path (Dijkstra) uses them, and the waypoint is the
//! point a fixed distance ahead along the path.
//!
//! A few thousand nodes leave a 7-dimensional roadmap sparse: measured on the
//! experiment's first 20 worlds, its shortest paths were 1–6× the direct
//! distance, and every world whose path exceeded 3.3 rad ended at the
//! iteration cap. So each search also samples level configurations near the
//! straight segment from the robot to the goal and joins them to their
//! nearest neighbours (those edges checked lazily, like the roadmap's), and
//! the path found is shortened greedily by straight level, free segments.

use super::level::{joint_diff, joint_distance, static_contact_ratio, above_floor, LevelSampler, LevelSettings};
use super::{HighLevelPlanner, StraightLine};
use crate::constraints::{any_obstacle_overlapping, BoxObstacle};
use crate::error::{Error, ErrorKind, Result};
use crate::model::Model;
use rand_chacha::rand_core::SeedableRng;
use rayon::prelude::*;
use std::collections::{BinaryHeap, HashMap};
use std::path::Path;
use std::sync::Arc;

/// How the roadmap is built and used.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraphSettings {
    pub nodes: usize,
    /// Each node is joined to up to this many nearest neighbours.
    pub neighbours: usize,
    /// Longest edge, joint-space ∞-norm (rad).
    pub max_edge: f64,
    /// What a node must satisfy (the same test as a world's start and goal).
    pub level: LevelSettings,
    /// Intermediate configurations of an edge must satisfy the static contact
    /// conditions (nominal parameters) with this factor.
    pub edge_contact_factor: f64,
    /// Spacing of the level checks along an edge (rad, ∞-norm).
    pub edge_resolution: f64,
    /// Spacing of the collision checks along an edge (rad, ∞-norm).
    pub collision_resolution: f64,
    /// Obstacles are inflated by this much (m) for the graph's collision checks.
    pub clearance: f64,
    /// The waypoint lies this far ahead along the path (rad, ∞-norm).
    pub lookahead: f64,
    /// Level configurations sampled per search near the straight segment
    /// from the robot to the goal (0: the roadmap alone).
    #[serde(default = "default_local_nodes")]
    pub local_nodes: usize,
    /// How far (rad, each joint) a local sample may lie from the segment.
    #[serde(default = "default_local_radius")]
    pub local_radius: f64,
    pub seed: u64,
}

fn default_local_nodes() -> usize {
    GraphSettings::default().local_nodes
}

fn default_local_radius() -> f64 {
    GraphSettings::default().local_radius
}

impl Default for GraphSettings {
    fn default() -> Self {
        GraphSettings {
            nodes: 4000,
            neighbours: 12,
            max_edge: 1.2,
            level: LevelSettings::default(),
            edge_contact_factor: 0.9,
            edge_resolution: 0.05,
            collision_resolution: 0.02,
            clearance: 0.02,
            lookahead: std::f64::consts::PI / 72.0,
            local_nodes: 400,
            local_radius: 0.5,
            seed: 0,
        }
    }
}

/// Nodes and edges without obstacles (what the cache holds).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Roadmap {
    pub format: String,
    pub model_digest: String,
    pub settings: GraphSettings,
    pub nodes: Vec<Vec<f64>>,
    pub edges: Vec<(u32, u32)>,
    /// Wall time of the build (s).
    pub build_seconds: f64,
}

pub const ROADMAP_FORMAT: &str = "waitr-roadmap/1";

/// Facts about a roadmap and how it was obtained.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraphStats {
    pub nodes: usize,
    pub edges: usize,
    /// Nodes in the largest connected component.
    pub largest_component: usize,
    /// Wall time of the roadmap's build (s), also when it came from the cache.
    pub build_seconds: f64,
    pub from_cache: bool,
}

/// Does the straight segment `a → b` keep the tray level (static contact
/// with the nominal parameters within `edge_contact_factor`) and every box
/// above the floor, at the sampled configurations? The test of every edge.
fn segment_level(model: &Model, nominal: &[Vec<crate::model::BodyParams<crate::spatial::Float>>], settings: &GraphSettings, a: &[f64], b: &[f64]) -> bool {
    segment_samples(model, a, b, settings.edge_resolution).all(|q| static_contact_ratio(model, nominal, &q) <= settings.edge_contact_factor && above_floor(model, &q, 0.0))
}

/// Configurations `from → to` at spacing at most `res` (∞-norm), both ends
/// included, continuous joints the short way.
fn segment_samples(model: &Model, from: &[f64], to: &[f64], res: f64) -> impl Iterator<Item = Vec<f64>> {
    let d = joint_diff(model, from, to);
    let len = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let steps = ((len / res).ceil() as usize).max(1);
    let from = from.to_vec();
    (0..=steps).map(move |s| {
        let t = s as f64 / steps as f64;
        from.iter().zip(&d).map(|(a, x)| a + t * x).collect()
    })
}

impl Roadmap {
    /// Build the roadmap for `model` (parallel over nodes and edges).
    pub fn build(model: &Model, settings: &GraphSettings) -> Roadmap {
        let t0 = std::time::Instant::now();
        let sampler = LevelSampler::new(model, &settings.level);
        let chunks = 64usize;
        let per = settings.nodes.div_ceil(chunks);
        let mut nodes: Vec<Vec<f64>> = (0..chunks)
            .into_par_iter()
            .flat_map_iter(|c| {
                let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(settings.seed ^ (0x9e37_79b9_7f4a_7c15u64.wrapping_mul(c as u64 + 1)));
                let mut out = Vec::with_capacity(per);
                let mut tries = 0;
                while out.len() < per && tries < per * 200 {
                    tries += 1;
                    if let Some(q) = sampler.sample(model, &mut r, None) {
                        out.push(q);
                    }
                }
                out
            })
            .collect();
        nodes.truncate(settings.nodes);
        let nominal = &sampler.params[..1];
        let candidates: Vec<(u32, u32)> = (0..nodes.len())
            .into_par_iter()
            .flat_map_iter(|i| {
                let mut near: Vec<(f64, usize)> = (0..nodes.len()).filter(|&j| j != i).map(|j| (joint_distance(model, &nodes[i], &nodes[j]), j)).filter(|(d, _)| *d <= settings.max_edge).collect();
                let k = settings.neighbours.min(near.len());
                if k > 0 && k < near.len() {
                    near.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0));
                }
                near.truncate(k);
                near.into_iter().map(move |(_, j)| (i.min(j) as u32, i.max(j) as u32))
            })
            .collect();
        let mut candidates = candidates;
        candidates.sort_unstable();
        candidates.dedup();
        let edges: Vec<(u32, u32)> = candidates.into_par_iter().filter(|&(a, b)| segment_level(model, nominal, settings, &nodes[a as usize], &nodes[b as usize])).collect();
        Roadmap { format: ROADMAP_FORMAT.into(), model_digest: model.digest(), settings: settings.clone(), nodes, edges, build_seconds: t0.elapsed().as_secs_f64() }
    }

    /// Per node, its neighbours `(node, length, edge)`; `edge` numbers the
    /// node pair (both directions, and a pair listed twice, share one
    /// number), and the count of numbers comes second.
    fn adjacency(&self, model: &Model) -> (Vec<Vec<(u32, f64, u32)>>, usize) {
        let mut adj = vec![Vec::new(); self.nodes.len()];
        let mut ids: HashMap<(u32, u32), u32> = HashMap::with_capacity(self.edges.len());
        for &(a, b) in &self.edges {
            let next = ids.len() as u32;
            let id = *ids.entry((a.min(b), a.max(b))).or_insert(next);
            let w = joint_distance(model, &self.nodes[a as usize], &self.nodes[b as usize]);
            adj[a as usize].push((b, w, id));
            adj[b as usize].push((a, w, id));
        }
        (adj, ids.len())
    }

    /// Size of the largest connected component.
    pub fn largest_component(&self) -> usize {
        let mut parent: Vec<usize> = (0..self.nodes.len()).collect();
        fn find(p: &mut [usize], mut x: usize) -> usize {
            while p[x] != x {
                p[x] = p[p[x]];
                x = p[x];
            }
            x
        }
        for &(a, b) in &self.edges {
            let (ra, rb) = (find(&mut parent, a as usize), find(&mut parent, b as usize));
            parent[ra] = rb;
        }
        let mut count = HashMap::new();
        for i in 0..self.nodes.len() {
            *count.entry(find(&mut parent, i)).or_insert(0usize) += 1;
        }
        count.values().copied().max().unwrap_or(0)
    }
}

#[derive(Clone, Debug)]
struct PathState {
    /// Path points, each continuous joint unwrapped relative to its predecessor.
    points: Vec<Vec<f64>>,
    goal: Vec<f64>,
    /// Index of the segment the robot was last projected onto.
    segment: usize,
}

/// The graph planner for one world (after [`GraphPlanner::with_obstacles`])
/// or for free space (as built or loaded).
#[derive(Clone, Debug)]
pub struct GraphPlanner {
    roadmap: Arc<Roadmap>,
    model: Arc<Model>,
    adjacency: Arc<Vec<Vec<(u32, f64, u32)>>>,
    /// The world's obstacles, inflated by the clearance.
    obstacles: Vec<BoxObstacle>,
    node_free: Vec<bool>,
    /// Per roadmap edge (the numbers of the adjacency): not checked yet,
    /// free, or blocked by an inflated obstacle.
    edge_state: Vec<EdgeState>,
    path: Option<PathState>,
    /// Where (and toward which goal) the last search found no path: no new
    /// search until the robot has moved `lookahead` × 4 away from there.
    failed_at: Option<(Vec<f64>, Vec<f64>)>,
    fallback: StraightLine,
    /// The level test of nodes and local samples; its first parameter set
    /// is the nominal one that edges are tested with. Built once.
    sampler: Arc<LevelSampler>,
    /// How many times a path was computed, and how many found none.
    pub searches: usize,
    pub failed_searches: usize,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum EdgeState {
    Unchecked,
    Free,
    Blocked,
}

#[derive(PartialEq)]
struct Entry(f64, usize);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

impl GraphPlanner {
    fn from_roadmap(model: &Model, roadmap: Roadmap) -> Self {
        let (adjacency, edge_count) = roadmap.adjacency(model);
        let adjacency = Arc::new(adjacency);
        let node_free = vec![true; roadmap.nodes.len()];
        let lookahead = roadmap.settings.lookahead;
        let sampler = Arc::new(LevelSampler::new(model, &roadmap.settings.level));
        GraphPlanner {
            roadmap: Arc::new(roadmap),
            model: Arc::new(model.clone()),
            adjacency,
            obstacles: Vec::new(),
            node_free,
            edge_state: vec![EdgeState::Unchecked; edge_count],
            path: None,
            failed_at: None,
            fallback: StraightLine::new(model, lookahead),
            sampler,
            searches: 0,
            failed_searches: 0,
        }
    }

    /// Build the roadmap now (no cache).
    pub fn build(model: &Model, settings: &GraphSettings) -> (Self, GraphStats) {
        let roadmap = Roadmap::build(model, settings);
        let g = Self::from_roadmap(model, roadmap);
        let s = g.stats(false);
        (g, s)
    }

    /// Load the roadmap from `path` if it was built for this model (digest)
    /// and these settings; otherwise build it and write it there (atomically).
    ///
    /// # Errors
    /// `Io` if the cache cannot be written.
    pub fn load_or_build(model: &Model, path: &Path, settings: &GraphSettings) -> Result<(Self, GraphStats)> {
        let digest = model.digest();
        let cached = std::fs::read_to_string(path)
            .ok()
            .and_then(|t| serde_json::from_str::<Roadmap>(&t).ok())
            .filter(|r| r.format == ROADMAP_FORMAT && r.model_digest == digest && r.settings == *settings && r.nodes.iter().all(|q| q.len() == model.dof()) && r.edges.iter().all(|&(a, b)| (a.max(b) as usize) < r.nodes.len()));
        if let Some(r) = cached {
            let g = Self::from_roadmap(model, r);
            let s = g.stats(true);
            return Ok((g, s));
        }
        let (g, s) = Self::build(model, settings);
        let text = serde_json::to_string(&*g.roadmap).map_err(|e| Error::new(ErrorKind::Io, format!("{}: cannot encode the roadmap: {e}", path.display())))?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::new(ErrorKind::Io, format!("{}: cannot create: {e}", dir.display())))?;
        }
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        std::fs::write(&tmp, text).and_then(|_| std::fs::rename(&tmp, path)).map_err(|e| Error::new(ErrorKind::Io, format!("{}: cannot write the roadmap: {e}", path.display())))?;
        Ok((g, s))
    }

    fn stats(&self, from_cache: bool) -> GraphStats {
        GraphStats { nodes: self.roadmap.nodes.len(), edges: self.roadmap.edges.len(), largest_component: self.roadmap.largest_component(), build_seconds: self.roadmap.build_seconds, from_cache }
    }

    pub fn roadmap(&self) -> &Roadmap {
        &self.roadmap
    }

    pub fn settings(&self) -> &GraphSettings {
        &self.roadmap.settings
    }

    /// A planner for one world: the same roadmap, nodes whose configuration
    /// touches an obstacle inflated by the clearance removed (in parallel),
    /// no path yet.
    pub fn with_obstacles(&self, obstacles: &[BoxObstacle]) -> GraphPlanner {
        let c = self.roadmap.settings.clearance;
        let inflated: Vec<BoxObstacle> = obstacles.iter().map(|o| BoxObstacle { half_extents: o.half_extents.map(|h| h + c), ..o.clone() }).collect();
        let node_free = self.roadmap.nodes.par_iter().map(|q| !any_obstacle_overlapping(&self.model, q, &inflated)).collect();
        let edge_state = vec![EdgeState::Unchecked; self.edge_state.len()];
        GraphPlanner { obstacles: inflated, node_free, edge_state, path: None, failed_at: None, searches: 0, failed_searches: 0, ..self.clone() }
    }

    /// Nodes left after the obstacle pruning.
    pub fn free_nodes(&self) -> usize {
        self.node_free.iter().filter(|&&f| f).count()
    }

    /// Whether node `i` survived the pruning.
    pub fn node_is_free(&self, i: usize) -> bool {
        self.node_free[i]
    }

    /// `true` if `q` misses every inflated obstacle.
    pub fn configuration_free(&self, q: &[f64]) -> bool {
        !any_obstacle_overlapping(&self.model, q, &self.obstacles)
    }

    fn segment_free(&self, a: &[f64], b: &[f64]) -> bool {
        segment_samples(&self.model, a, b, self.roadmap.settings.collision_resolution).all(|q| self.configuration_free(&q))
    }

    fn segment_level(&self, a: &[f64], b: &[f64]) -> bool {
        segment_level(&self.model, &self.sampler.params[..1], &self.roadmap.settings, a, b)
    }

    /// Shorten a path greedily: from each kept point jump to the farthest
    /// later point that a straight segment reaches while staying level,
    /// above the floor and clear of the inflated obstacles (the tests of an
    /// edge). A roadmap of a few thousand nodes in 7 dimensions zigzags; the
    /// shortcut path is what the robot, moving at most `η` per joint and
    /// iteration, can follow in fewer iterations. Only segments along which
    /// no continuous joint turns more than half a turn are tried, so the
    /// straight line in the unwrapped coordinates the path follows is the
    /// segment that was checked.
    fn shortcut(&self, points: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        let mut out = vec![points[0].clone()];
        let mut i = 0;
        while i + 1 < points.len() {
            let straight = |j: usize| joint_diff(&self.model, &points[i], &points[j]).iter().zip(points[j].iter().zip(&points[i])).all(|(d, (b, a))| (d - (b - a)).abs() < 1e-9);
            let next = (i + 2..points.len()).rev().find(|&j| straight(j) && self.segment_level(&points[i], &points[j]) && self.segment_free(&points[i], &points[j])).unwrap_or(i + 1);
            out.push(points[next].clone());
            i = next;
        }
        out
    }

    /// The `limit` nearest free roadmap nodes and, separately, the `limit`
    /// nearest `local` nodes (numbered after the roadmap) within `max_edge`
    /// of `q`: taking both keeps a dense local cluster joined to the roadmap.
    fn nearest_free(&self, q: &[f64], local: &[Vec<f64>], limit: usize) -> Vec<(usize, f64)> {
        let s = &self.roadmap.settings;
        let nearest = |pool: &mut dyn Iterator<Item = (usize, &Vec<f64>)>| {
            let mut near: Vec<(usize, f64)> = pool.map(|(i, x)| (i, joint_distance(&self.model, q, x))).filter(|(_, d)| *d <= s.max_edge && *d > 0.0).collect();
            near.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            near.truncate(limit);
            near
        };
        let mut out = nearest(&mut self.roadmap.nodes.iter().enumerate().filter(|(i, _)| self.node_free[*i]));
        out.extend(nearest(&mut local.iter().enumerate().map(|(i, x)| (self.roadmap.nodes.len() + i, x))));
        out
    }

    /// Level, free configurations near the segment `from → goal`, sampled
    /// with a generator seeded by the query (so a trial stays deterministic).
    fn local_nodes(&self, from: &[f64], goal: &[f64]) -> Vec<Vec<f64>> {
        let s = &self.roadmap.settings;
        if s.local_nodes == 0 {
            return Vec::new();
        }
        let key = from.iter().chain(goal).fold(s.seed ^ 0x6c6f_6361_6c00, |h, x| (h ^ x.to_bits()).wrapping_mul(0x100_0000_01b3));
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(key);
        let sampler = &self.sampler;
        let d = joint_diff(&self.model, from, goal);
        let mut out = Vec::with_capacity(s.local_nodes);
        for _ in 0..4 * s.local_nodes {
            if out.len() == s.local_nodes {
                break;
            }
            let t: f64 = rand::Rng::gen_range(&mut r, 0.0..=1.0);
            let centre: Vec<f64> = from.iter().zip(&d).map(|(a, x)| a + t * x).collect();
            if let Some(q) = sampler.sample(&self.model, &mut r, Some((&centre, s.local_radius))) {
                if self.configuration_free(&q) {
                    out.push(q);
                }
            }
        }
        out
    }

    /// The shortest collision-free path `from → goal` through the roadmap
    /// (configurations, `from` first and `goal` last, continuous joints
    /// unwrapped along the path), or `None`. Edges are collision-checked
    /// lazily: a blocked edge found on a candidate path is removed and the
    /// search repeated, which gives the shortest path of the fully pruned graph.
    pub fn shortest_path(&mut self, from: &[f64], goal: &[f64]) -> Option<Vec<Vec<f64>>> {
        self.searches += 1;
        let n = self.roadmap.nodes.len();
        let local = self.local_nodes(from, goal);
        let nl = local.len();
        let (src, dst) = (n + nl, n + nl + 1);
        let node = |i: usize| -> &[f64] { if i < n { &self.roadmap.nodes[i] } else { &local[i - n] } };
        let k = self.roadmap.settings.neighbours;
        // Edges of the local nodes (both directions), checked lazily.
        // Each node pair gets one number (a pair found from both ends too).
        let mut local_adj: Vec<Vec<(usize, f64, usize)>> = vec![Vec::new(); n + nl];
        let mut local_ids: HashMap<(usize, usize), usize> = HashMap::new();
        for (li, q) in local.iter().enumerate() {
            for (j, w) in self.nearest_free(q, &local, k) {
                let next = local_ids.len();
                let id = *local_ids.entry(((n + li).min(j), (n + li).max(j))).or_insert(next);
                local_adj[n + li].push((j, w, id));
                local_adj[j].push((n + li, w, id));
            }
        }
        let mut local_state = vec![EdgeState::Unchecked; local_ids.len()];
        // Connections of the two virtual nodes (level and collision-checked now).
        let mut extra: Vec<Vec<(usize, f64)>> = vec![Vec::new(), Vec::new()];
        for (side, q) in [(0usize, from), (1, goal)] {
            for (i, d) in self.nearest_free(q, &local, 3 * k) {
                if self.segment_level(q, node(i)) && self.segment_free(q, node(i)) {
                    extra[side].push((i, d));
                }
            }
        }
        // The goal's connection from each node, if any (each node is listed
        // at most once).
        let mut to_goal = vec![f64::NAN; n + nl];
        for &(i, d) in &extra[1] {
            to_goal[i] = d;
        }
        let direct = joint_distance(&self.model, from, goal);
        let direct_ok = direct <= self.roadmap.settings.max_edge && self.segment_level(from, goal) && self.segment_free(from, goal);
        loop {
            let mut dist = vec![f64::INFINITY; n + nl + 2];
            let mut prev = vec![usize::MAX; n + nl + 2];
            let mut heap = BinaryHeap::new();
            dist[src] = 0.0;
            heap.push(Entry(0.0, src));
            while let Some(Entry(d, u)) = heap.pop() {
                if d > dist[u] || u == dst {
                    if u == dst {
                        break;
                    }
                    continue;
                }
                let mut relax = |v: usize, w: f64, heap: &mut BinaryHeap<Entry>| {
                    if d + w < dist[v] {
                        dist[v] = d + w;
                        prev[v] = u;
                        heap.push(Entry(d + w, v));
                    }
                };
                if u == src {
                    for &(v, w) in &extra[0] {
                        relax(v, w, &mut heap);
                    }
                    if direct_ok {
                        relax(dst, direct, &mut heap);
                    }
                    continue;
                }
                if u < n {
                    for &(v, w, e) in &self.adjacency[u] {
                        let v = v as usize;
                        if self.node_free[v] && self.edge_state[e as usize] != EdgeState::Blocked {
                            relax(v, w, &mut heap);
                        }
                    }
                }
                for &(v, w, e) in &local_adj[u] {
                    if local_state[e] != EdgeState::Blocked {
                        relax(v, w, &mut heap);
                    }
                }
                if !to_goal[u].is_nan() {
                    relax(dst, to_goal[u], &mut heap);
                }
            }
            if !dist[dst].is_finite() {
                self.failed_searches += 1;
                return None;
            }
            let mut idx = vec![dst];
            while *idx.last().unwrap() != src {
                idx.push(prev[*idx.last().unwrap()]);
            }
            idx.reverse();
            // Check the edges on this path; retry without blocked ones. A
            // roadmap edge was tested level when the roadmap was built; an
            // edge to a local node is tested level and free now.
            let mut blocked = false;
            for w in idx.windows(2) {
                let (a, b) = (w[0], w[1]);
                if a >= src || b >= src {
                    continue;
                }
                if a < n && b < n {
                    let e = self.adjacency[a].iter().find(|x| x.0 as usize == b).expect("a path edge is a roadmap edge").2 as usize;
                    if self.edge_state[e] == EdgeState::Unchecked {
                        self.edge_state[e] = if self.segment_free(node(a), node(b)) { EdgeState::Free } else { EdgeState::Blocked };
                    }
                    blocked |= self.edge_state[e] == EdgeState::Blocked;
                } else {
                    let e = local_adj[a].iter().find(|x| x.0 == b).expect("a path edge to a local node is a local edge").2;
                    if local_state[e] == EdgeState::Unchecked {
                        local_state[e] = if self.segment_level(node(a), node(b)) && self.segment_free(node(a), node(b)) { EdgeState::Free } else { EdgeState::Blocked };
                    }
                    blocked |= local_state[e] == EdgeState::Blocked;
                }
            }
            if blocked {
                continue;
            }
            let mut points: Vec<Vec<f64>> = vec![from.to_vec()];
            for &i in &idx[1..] {
                let target = if i == dst { goal } else { node(i) };
                let last = points.last().unwrap();
                let d = joint_diff(&self.model, last, target);
                points.push(last.iter().zip(&d).map(|(a, x)| a + x).collect());
            }
            return Some(self.shortcut(points));
        }
    }

    /// The point `lookahead` ahead of the projection of `q` onto the current
    /// path, expressed near `q`.
    fn along_path(&mut self, q: &[f64]) -> Option<Vec<f64>> {
        let lookahead = self.roadmap.settings.lookahead;
        let model = self.model.clone();
        let p = self.path.as_mut()?;
        // Project q onto segments segment..segment+3 (Euclidean in joint space).
        let mut best = (f64::INFINITY, p.segment, 0.0);
        for s in p.segment..(p.segment + 4).min(p.points.len() - 1) {
            let (a, b) = (&p.points[s], &p.points[s + 1]);
            let qa: Vec<f64> = a.iter().zip(joint_diff(&model, a, q)).map(|(x, d)| x + d).collect();
            let ab: Vec<f64> = b.iter().zip(a).map(|(x, y)| x - y).collect();
            let l2: f64 = ab.iter().map(|x| x * x).sum();
            let t = if l2 > 0.0 { (qa.iter().zip(a).zip(&ab).map(|((x, y), z)| (x - y) * z).sum::<f64>() / l2).clamp(0.0, 1.0) } else { 0.0 };
            let dev = qa.iter().zip(a).zip(&ab).fold(0.0f64, |m, ((x, y), z)| m.max((x - y - t * z).abs()));
            if dev < best.0 {
                best = (dev, s, t);
            }
        }
        if best.0 > 3.0 * lookahead {
            return None;
        }
        p.segment = best.1;
        let (mut s, mut t) = (best.1, best.2);
        let mut left = lookahead;
        let target = loop {
            let (a, b) = (&p.points[s], &p.points[s + 1]);
            let len = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((y - x).abs()));
            let rest = (1.0 - t) * len;
            if rest >= left && len > 0.0 {
                let t2 = t + left / len;
                break a.iter().zip(b).map(|(x, y)| x + t2 * (y - x)).collect::<Vec<f64>>();
            }
            left -= rest;
            if s + 2 >= p.points.len() {
                break b.clone();
            }
            s += 1;
            t = 0.0;
        };
        Some(q.iter().zip(joint_diff(&model, q, &target)).map(|(x, d)| x + d).collect())
    }
}

impl HighLevelPlanner for GraphPlanner {
    fn waypoint(&mut self, q_current: &[f64], goal: &[f64]) -> Vec<f64> {
        let same_goal = self.path.as_ref().is_some_and(|p| joint_distance(&self.model, &p.goal, goal) < 1e-9);
        if same_goal {
            if let Some(w) = self.along_path(q_current) {
                return w;
            }
        }
        // (Re)plan from here; on failure steer straight toward the goal.
        let lookahead = self.roadmap.settings.lookahead;
        if let Some((q, g)) = &self.failed_at {
            if joint_distance(&self.model, g, goal) < 1e-9 && joint_distance(&self.model, q, q_current) < 4.0 * lookahead {
                return self.fallback.step_toward(q_current, goal);
            }
        }
        self.path = self.shortest_path(q_current, goal).map(|points| PathState { points, goal: goal.to_vec(), segment: 0 });
        self.failed_at = if self.path.is_none() { Some((q_current.to_vec(), goal.to_vec())) } else { None };
        match self.along_path(q_current) {
            Some(w) => w,
            None => self.fallback.step_toward(q_current, goal),
        }
    }

    fn name(&self) -> &'static str {
        "graph"
    }
}
