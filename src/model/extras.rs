//! What URDF cannot say: armature, planning limits, collision boxes,
//! uncertainty, contact parameters. Read from JSON (the built-in model's
//! `kinova_gen3_tray.json`, or a user's `--uncertainty-file`).

use crate::error::{Error, Result};
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Extras {
    #[serde(default)]
    pub format: Option<String>,
    #[serde(default)]
    pub about: Option<String>,
    #[serde(default)]
    pub object_link: Option<String>,
    #[serde(default)]
    pub armature: Option<Vec<f64>>,
    #[serde(default)]
    pub damping: Option<Vec<f64>>,
    #[serde(default)]
    pub velocity_limits: Option<Vec<f64>>,
    #[serde(default)]
    pub torque_limits: Option<Vec<f64>>,
    #[serde(default)]
    pub uncertainty: Option<UncertaintySpec>,
    #[serde(default)]
    pub contact: Option<ContactSpec>,
    #[serde(default)]
    pub collision_boxes: BTreeMap<String, BoxSpec>,
}

/// Relative half-widths of mass and inertia entries, absolute half-width of
/// each COM coordinate (m).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodyUncertainty {
    #[serde(default = "three_percent")]
    pub mass: f64,
    #[serde(default = "three_percent")]
    pub inertia: f64,
    #[serde(default)]
    pub com: f64,
}

fn three_percent() -> f64 {
    0.03
}

impl Default for BodyUncertainty {
    fn default() -> Self {
        BodyUncertainty { mass: 0.03, inertia: 0.03, com: 0.0 }
    }
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintySpec {
    #[serde(default)]
    pub default: Option<BodyUncertainty>,
    /// Per body, by link name (the link that a joint moves, or the object).
    #[serde(default)]
    pub bodies: BTreeMap<String, BodyUncertainty>,
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    pub mu_s: [f64; 2],
    pub patch_radius: [f64; 2],
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub center: [f64; 3],
    pub half_extents: [f64; 3],
}

impl Extras {
    /// # Errors
    /// `Input`, naming `source` and the offending field.
    pub fn from_json(text: &str, source: &str) -> Result<Extras> {
        let e: Extras = crate::model::parse_json(text, source)?;
        let check_all = |name: &str, v: &Option<Vec<f64>>, positive: bool| -> Result<()> {
            if let Some(v) = v {
                if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite() || (positive && **x <= 0.0) || **x < 0.0) {
                    return Err(Error::input(format!("{source}: field '{name}[{i}]': {x} must be a finite {}number", if positive { "positive " } else { "non-negative " })));
                }
            }
            Ok(())
        };
        check_all("armature", &e.armature, false)?;
        check_all("damping", &e.damping, false)?;
        check_all("velocity_limits", &e.velocity_limits, true)?;
        check_all("torque_limits", &e.torque_limits, true)?;
        if let Some(u) = &e.uncertainty {
            for (name, b) in u.default.iter().map(|b| ("default", b)).chain(u.bodies.iter().map(|(n, b)| (n.as_str(), b))) {
                for (field, x) in [("mass", b.mass), ("inertia", b.inertia), ("com", b.com)] {
                    if !x.is_finite() || x < 0.0 || (field != "com" && x >= 1.0) {
                        return Err(Error::input(format!("{source}: field 'uncertainty.{name}.{field}': {x} is not a valid half-width")));
                    }
                }
            }
        }
        if let Some(c) = &e.contact {
            for (field, [lo, hi]) in [("mu_s", c.mu_s), ("patch_radius", c.patch_radius)] {
                if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
                    return Err(Error::input(format!("{source}: field 'contact.{field}': [{lo}, {hi}] must be a positive interval")));
                }
            }
        }
        for (link, b) in &e.collision_boxes {
            if !b.center.iter().chain(&b.half_extents).all(|x| x.is_finite()) || b.half_extents.iter().any(|&h| h < 0.0) {
                return Err(Error::input(format!("{source}: field 'collision_boxes.{link}': non-finite value or negative half-extent")));
            }
        }
        Ok(e)
    }
}
