//! Random worlds (MATH §9): a start and a goal at which the object rests on
//! a nearly level tray, and axis-aligned box obstacles clear of both.
//! Schema: `schemas/world.schema.json`.

use crate::constraints::{any_obstacle_overlapping, obstacles_overlapping, BoxObstacle};
use crate::control::{resting_input_ratio, MismatchBound, TrackingBounds};
use crate::dynamics::frame_poses;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::planner::hlp::level::{in_ranges, joint_diff, joint_distance, joint_ranges, LevelSampler, LevelSettings};
use rand::Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub const WORLD_FORMAT: &str = "waitr-world/1";

/// One trial's world.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// `waitr-world/1`.
    pub format: String,
    /// The seed it was generated from.
    pub seed: u64,
    pub start: Vec<f64>,
    pub goal: Vec<f64>,
    pub obstacles: Vec<BoxObstacle>,
}

/// How worlds are drawn.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WorldSettings {
    pub obstacles: usize,
    /// Obstacle side lengths uniform in `[side_min, side_max]` (m).
    pub side_min: f64,
    pub side_max: f64,
    /// Start and goal: in the limits shrunk by this margin, level with the
    /// contact factor at the parameter samples, above the floor.
    pub level: LevelSettings,
    /// `‖goal − start‖∞` (continuous joints wrapped) within these bounds (rad).
    pub min_distance: f64,
    pub max_distance: f64,
    /// Obstacles inflated by this much (m) when checked against the start and goal.
    pub clearance: f64,
    /// Start and goal: the robust controller holding either pose needs at
    /// most this share of every torque limit (`control::resting_input_bound`,
    /// over the tracking-error box and the parameter box). A pose over 1
    /// cannot start a certified plan; the rest leaves room to accelerate.
    /// `+∞` skips the test (and the tracking bounds it needs).
    pub hold_factor: f64,
    /// Share of obstacles placed near the arm along the start–goal segment.
    pub near_path_fraction: f64,
    /// Offset of those obstacles from a link origin (m).
    pub offset_min: f64,
    pub offset_max: f64,
    /// The others: centres in a ball of this radius around the shoulder (m), above the floor.
    pub reach: f64,
    /// Attempts per start/goal pair and per obstacle before giving up.
    pub max_attempts: usize,
}

impl Default for WorldSettings {
    fn default() -> Self {
        WorldSettings {
            obstacles: 10,
            side_min: 0.01,
            side_max: 0.05,
            level: LevelSettings::default(),
            min_distance: 0.5,
            max_distance: 1.5,
            clearance: 0.02,
            hold_factor: 0.9,
            near_path_fraction: 0.5,
            offset_min: 0.05,
            offset_max: 0.2,
            reach: 1.0,
            max_attempts: 20_000,
        }
    }
}

impl WorldSettings {
    /// # Errors
    /// `Input` naming the setting that is out of range.
    pub fn check(&self) -> Result<()> {
        let bad = |what: &str, why: &str| Err(Error::input(format!("world settings: {what}: {why}")));
        if self.obstacles > 10_000 {
            return bad("obstacles", "at most 10000");
        }
        if !(self.side_min.is_finite() && self.side_max.is_finite() && self.side_min > 0.0 && self.side_min <= self.side_max) {
            return bad("side_min/side_max", "need 0 < side_min <= side_max (m)");
        }
        if self.side_max > 1.0 {
            return bad("side_max", "at most 1 m");
        }
        if !(self.min_distance >= 0.0 && self.min_distance <= self.max_distance && self.max_distance.is_finite()) {
            return bad("min_distance/max_distance", "need 0 <= min_distance <= max_distance");
        }
        if !(self.hold_factor > 0.0) {
            return bad("hold_factor", "must be positive (inf skips the test)");
        }
        if !(self.clearance >= 0.0 && self.offset_min >= 0.0 && self.offset_min <= self.offset_max && self.reach > 0.0) {
            return bad("clearance/offset/reach", "must be non-negative and ordered");
        }
        Ok(())
    }
}

fn random_unit(r: &mut impl Rng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = std::array::from_fn(|_| r.gen_range(-1.0..1.0));
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 1e-3 && n <= 1.0 {
            return v.map(|x| x / n);
        }
    }
}

fn inflate(o: &BoxObstacle, c: f64) -> BoxObstacle {
    BoxObstacle { half_extents: o.half_extents.map(|h| h + c), ..o.clone() }
}

/// The start and goal test of [`WorldSettings::hold_factor`], counting the
/// level poses it turns away so that a failed search can say why.
struct HoldTest {
    test: Option<(TrackingBounds, MismatchBound, f64)>,
    rejected: std::cell::Cell<usize>,
    smallest: std::cell::Cell<f64>,
}

impl HoldTest {
    fn new(model: &Model, bounds: Option<&TrackingBounds>, factor: f64) -> Result<Self> {
        let test = match (factor.is_finite(), bounds) {
            (false, _) => None,
            (true, Some(b)) => Some((*b, MismatchBound::new(model), factor)),
            (true, None) => {
                let bounds = TrackingBounds::certified(model).map_err(|e| Error::new(e.kind(), format!("{}; the world's hold test needs these bounds (--hold-factor inf draws worlds without it)", e.message())))?;
                Some((bounds, MismatchBound::new(model), factor))
            }
        };
        Ok(HoldTest { test, rejected: std::cell::Cell::new(0), smallest: std::cell::Cell::new(f64::INFINITY) })
    }

    fn holds(&self, model: &Model, q: &[f64]) -> bool {
        let Some((bounds, mismatch, factor)) = &self.test else { return true };
        let ratio = resting_input_ratio(model, bounds, mismatch, q);
        let ok = ratio <= *factor;
        if !ok {
            self.rejected.set(self.rejected.get() + 1);
            self.smallest.set(self.smallest.get().min(ratio));
        }
        ok
    }

    fn explain(&self) -> String {
        match (&self.test, self.rejected.get()) {
            (Some((_, _, factor)), n) if n > 0 => format!(
                "; {n} level poses were turned away because the robust controller may need more than {factor} of a torque limit to hold them (the least of them {:.3}); raise the torque limits, lower the armature or the uncertainty, or allow more with --hold-factor",
                self.smallest.get()
            ),
            _ => String::new(),
        }
    }
}

/// A random world for `model`, deterministic for `seed` (ChaCha8).
///
/// # Errors
/// `Input` for bad settings or a model without an object; `Domain` if no
/// start/goal pair or obstacle is found within the attempt budget; those of
/// `TrackingBounds::certified` when `hold_factor` is finite.
pub fn random_world(model: &Model, seed: u64, settings: &WorldSettings) -> Result<World> {
    random_world_held(model, None, seed, settings)
}

/// [`random_world`] with the tracking bounds the hold test uses given
/// (`None`: the model's certified bounds), e.g. those a trial plans with.
///
/// # Errors
/// As [`random_world`].
pub fn random_world_held(model: &Model, bounds: Option<&TrackingBounds>, seed: u64, settings: &WorldSettings) -> Result<World> {
    settings.check()?;
    if !model.has_object() || model.dof() < 3 {
        return Err(Error::input(format!("{}: random worlds need a model with an object and at least 3 joints", model.source)));
    }
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let sampler = LevelSampler::new(model, &settings.level);
    let hold = HoldTest::new(model, bounds, settings.hold_factor)?;
    let (start, goal) = 'pair: {
        for _ in 0..settings.max_attempts {
            let Some(start) = sampler.sample(model, &mut r, None) else { continue };
            if !hold.holds(model, &start) {
                continue;
            }
            for _ in 0..8 {
                // A distance scale uniform in the bounds, then every joint within it.
                let scale = r.gen_range(settings.min_distance..=settings.max_distance);
                let Some(goal) = sampler.sample(model, &mut r, Some((&start, scale))) else { continue };
                let d = joint_distance(model, &start, &goal);
                if d >= settings.min_distance && d <= settings.max_distance && hold.holds(model, &goal) {
                    break 'pair (start, goal);
                }
            }
        }
        return Err(Error::domain(format!("no start/goal pair found in {} attempts (seed {seed}){}", settings.max_attempts, hold.explain())));
    };
    let diff = joint_diff(model, &start, &goal);
    let links: Vec<&str> = model.collision_boxes.iter().map(|b| b.link.as_str()).filter(|l| *l != model.base_link).collect();
    let shoulder = model.joints.first().map(|j| j.origin_translation).unwrap_or([0.0; 3]);
    let near = (settings.obstacles as f64 * settings.near_path_fraction).round() as usize;
    let mut obstacles: Vec<BoxObstacle> = Vec::with_capacity(settings.obstacles);
    for i in 0..settings.obstacles {
        let mut placed = false;
        for _ in 0..settings.max_attempts {
            let h: [f64; 3] = std::array::from_fn(|_| r.gen_range(settings.side_min..=settings.side_max) / 2.0);
            let centre = if i < near && !links.is_empty() {
                let s: f64 = r.gen_range(0.0..=1.0);
                let q: Vec<f64> = start.iter().zip(&diff).map(|(a, d)| a + s * d).collect();
                let link = links[r.gen_range(0..links.len())];
                let frames = frame_poses(model, &q);
                let Some(f) = frames.iter().find(|f| f.link == link) else { continue };
                let u = random_unit(&mut r);
                let off = r.gen_range(settings.offset_min..=settings.offset_max);
                std::array::from_fn(|c| f.p[c] + off * u[c])
            } else {
                let u = random_unit(&mut r);
                let rad = settings.reach * r.gen_range(0.0..=1.0f64).cbrt();
                std::array::from_fn(|c| shoulder[c] + rad * u[c])
            };
            if centre[2] - h[2] < 0.0 {
                continue;
            }
            let ob = BoxObstacle::axis_aligned(centre, h);
            let fat = [inflate(&ob, settings.clearance)];
            if !any_obstacle_overlapping(model, &start, &fat) && !any_obstacle_overlapping(model, &goal, &fat) {
                obstacles.push(ob);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(Error::domain(format!("obstacle {i}: no free place found in {} attempts (seed {seed})", settings.max_attempts)));
        }
    }
    Ok(World { format: WORLD_FORMAT.into(), seed, start, goal, obstacles })
}

impl World {
    /// `‖goal − start‖∞` with continuous joints wrapped.
    pub fn distance(&self, model: &Model) -> f64 {
        joint_distance(model, &self.start, &self.goal)
    }

    /// Check the world against `model`; `source` names the file in messages.
    ///
    /// # Errors
    /// `Input` naming the file, the field and the reason.
    pub fn validate(&self, model: &Model, source: &str) -> Result<()> {
        let bad = |field: String, why: String| Err(Error::input(format!("{source}: {field}: {why}")));
        if self.format != WORLD_FORMAT {
            return bad("format".into(), format!("'{}' is not {WORLD_FORMAT}", self.format));
        }
        let n = model.dof();
        let limits = joint_ranges(model, 0.0);
        for (name, q) in [("start", &self.start), ("goal", &self.goal)] {
            if q.len() != n {
                return bad(name.into(), format!("{} values, the model has {n} joints", q.len()));
            }
            if let Some(j) = q.iter().position(|x| !x.is_finite()) {
                return bad(format!("{name}[{j}]"), "not a finite number".into());
            }
            if !in_ranges(model, q, &limits) {
                let j = (0..n).find(|&j| model.joints[j].position_limit.is_some() && !(limits[j].0..=limits[j].1).contains(&q[j])).unwrap_or(0);
                return bad(format!("{name}[{j}]"), format!("{} is outside the position limits [{}, {}] of {}", q[j], limits[j].0, limits[j].1, model.joints[j].name));
            }
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            if !o.center.iter().chain(&o.half_extents).chain(o.rotation.iter().flatten()).all(|x| x.is_finite()) {
                return bad(format!("obstacles[{i}]"), "not all numbers are finite".into());
            }
            if o.half_extents.iter().any(|&h| h <= 0.0) {
                return bad(format!("obstacles[{i}].half_extents"), "must be positive".into());
            }
            let r = &o.rotation;
            let orth = (0..3).all(|a| (0..3).all(|b| ((0..3).map(|k| r[k][a] * r[k][b]).sum::<f64>() - if a == b { 1.0 } else { 0.0 }).abs() < 1e-9));
            let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
            if !orth || det <= 0.0 {
                return bad(format!("obstacles[{i}].rotation"), "not a rotation matrix".into());
            }
        }
        for (name, q) in [("start", &self.start), ("goal", &self.goal)] {
            if let Some((link, i)) = obstacles_overlapping(model, q, &self.obstacles).into_iter().next() {
                return bad(format!("obstacles[{i}]"), format!("overlaps {link} at the {name}"));
            }
        }
        Ok(())
    }

    /// Parse a world from JSON text; `source` names it in messages.
    ///
    /// # Errors
    /// `Input`: one line naming the source, the position and the reason.
    pub fn from_json(text: &str, source: &str) -> Result<World> {
        let value: serde_json::Value = crate::model::parse_json(text, source)?;
        // `BoxObstacle` accepts unknown fields; a world file does not (a
        // misspelt `rotation` would silently become the identity).
        if let Some(obs) = value.get("obstacles").and_then(|o| o.as_array()) {
            for (i, o) in obs.iter().enumerate() {
                if let Some(key) = o.as_object().and_then(|m| m.keys().find(|k| !["center", "half_extents", "rotation"].contains(&k.as_str()))) {
                    return Err(Error::input(format!("{source}: obstacles[{i}]: unknown field `{key}`, expected center, half_extents or rotation")));
                }
            }
        }
        crate::model::parse_json(text, source)
    }

    /// Read, parse and validate a world file.
    ///
    /// # Errors
    /// `Input` if the file cannot be read, is not a world, or does not fit the model.
    pub fn load(path: &std::path::Path, model: &Model) -> Result<World> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::input(format!("{source}: cannot read: {e}")))?;
        let w = Self::from_json(&text, &source)?;
        w.validate(model, &source)?;
        Ok(w)
    }

    /// Write the world as pretty JSON, atomically (`FILE.tmp`, then rename).
    ///
    /// # Errors
    /// `Io` if the file cannot be written.
    pub fn save(&self, path: &std::path::Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(|e| Error::new(crate::ErrorKind::Io, format!("{}: {e}", path.display())))? + "\n";
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        std::fs::write(&tmp, text).and_then(|_| std::fs::rename(&tmp, path)).map_err(|e| Error::new(crate::ErrorKind::Io, format!("{}: cannot write: {e}", path.display())))
    }
}
