//! Arguments shared by every command that takes a model, and parsing of
//! comma-separated vectors. All failures are `Input` errors naming the flag
//! or file, the field and the reason.

use crate::error::{Error, Result};
use crate::model::{builtin_with, load_urdf, Extras, LoadOptions, Model, BUILTIN_EXTRAS};

#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// `builtin` (Kinova Gen3 + tray + object) or a URDF file.
    #[arg(long, default_value = "builtin")]
    pub model: String,
    /// The object link (default: the child of the joint `contact_joint`).
    #[arg(long = "object-link")]
    pub object_link: Option<String>,
    /// Motor armature per joint, comma-separated (URDF models default to zero).
    #[arg(long, allow_hyphen_values = true)]
    pub armature: Option<String>,
    /// JSON with uncertainty, contact parameters, limits or collision boxes
    /// (fields present override the model's own).
    #[arg(long = "uncertainty-file")]
    pub uncertainty_file: Option<String>,
}

fn read(path: &str) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::input(format!("{path}: cannot read: {e}")))
}

/// Fields set in `over` replace those of `base`.
fn overlay(mut base: Extras, over: Extras) -> Extras {
    macro_rules! take {
        ($($f:ident),*) => {$( if over.$f.is_some() { base.$f = over.$f; } )*};
    }
    take!(object_link, armature, damping, velocity_limits, torque_limits, uncertainty, contact);
    if !over.collision_boxes.is_empty() {
        base.collision_boxes = over.collision_boxes;
    }
    base
}

impl ModelArgs {
    /// # Errors
    /// `Input` for unreadable or invalid files and malformed flags.
    pub fn load(&self) -> Result<Model> {
        let armature = self.armature.as_deref().map(|a| parse_vec("--armature", a, None)).transpose()?;
        let user = match &self.uncertainty_file {
            Some(path) => Some(Extras::from_json(&read(path)?, path)?),
            None => None,
        };
        if self.model == "builtin" {
            if self.object_link.is_none() && user.is_none() {
                return builtin_with(armature);
            }
            let base = Extras::from_json(BUILTIN_EXTRAS, "builtin model extras")?;
            let extras = match user {
                Some(u) => overlay(base, u),
                None => base,
            };
            return load_urdf(crate::model::BUILTIN_URDF, "builtin", &LoadOptions { object_link: self.object_link.clone(), armature, extras });
        }
        let text = read(&self.model)?;
        load_urdf(&text, &self.model, &LoadOptions { object_link: self.object_link.clone(), armature, extras: user.unwrap_or_default() })
    }
}

/// Parse `a,b,c` into floats; `len` if the count is fixed.
///
/// # Errors
/// `Input` naming the flag, the position and the reason.
pub fn parse_vec(flag: &str, text: &str, len: Option<usize>) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    for (i, part) in text.split(',').enumerate() {
        let p = part.trim();
        let x: f64 = p.parse().map_err(|_| Error::input(format!("{flag}: value {} '{p}' is not a number", i + 1)))?;
        if !x.is_finite() {
            return Err(Error::input(format!("{flag}: value {} '{p}' is not a finite number", i + 1)));
        }
        out.push(x);
    }
    if let Some(n) = len {
        if out.len() != n {
            return Err(Error::input(format!("{flag}: {} values given, the model has {n} joints", out.len())));
        }
    }
    Ok(out)
}

/// Print an error as one line and return exit code 2.
pub fn bad_input(e: &Error) -> std::process::ExitCode {
    eprintln!("error: {}", e.message().lines().next().unwrap_or("invalid input"));
    std::process::ExitCode::from(2)
}

/// The CPU model and thread count, for benchmark and campaign reports.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|t| t.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())).unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{cpu}, {cores} threads available")
}

/// Today's date (UTC, `YYYY-MM-DD`), for reports.
pub fn today() -> String {
    std::process::Command::new("date").arg("-u").arg("+%Y-%m-%d").output().ok().and_then(|o| String::from_utf8(o.stdout).ok()).map_or("unknown date".into(), |s| s.trim().to_string())
}
