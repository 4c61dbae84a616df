//! `waitr model show`: bodies, masses, limits, uncertainty, object and contact frame.

use super::args::{bad_input, ModelArgs};
use crate::interval::Interval;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct ModelShowArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[arg(long)]
    pub json: bool,
}

fn iv(i: Interval) -> [f64; 2] {
    [i.lo(), i.hi()]
}

pub fn run(a: &ModelShowArgs) -> ExitCode {
    let model = match a.model.load() {
        Ok(m) => m,
        Err(e) => return bad_input(&e),
    };
    let joints: Vec<_> = model
        .joints
        .iter()
        .map(|j| {
            serde_json::json!({
                "name": j.name, "body": j.body_name, "axis": j.axis,
                "position_limit": j.position_limit.map(|(l, h)| [l, h]),
                "velocity_limit": j.velocity_limit, "torque_limit": j.torque_limit,
                "armature": j.armature, "damping": j.damping,
                "mass": j.inertial.mass, "com": j.inertial.com, "inertia": j.inertial.inertia,
                "mass_interval": iv(j.uncertainty.mass),
            })
        })
        .collect();
    let object = model.object.as_ref().map(|o| {
        serde_json::json!({
            "link": o.link_name, "joint": o.joint_name,
            "contact_frame": { "rotation": o.rotation, "translation": o.translation, "in": model.joints.last().map(|j| j.body_name.clone()) },
            "mass": o.inertial.mass, "com": o.inertial.com, "inertia": o.inertial.inertia,
            "mass_interval": iv(o.uncertainty.mass),
        })
    });
    let doc = serde_json::json!({
        "name": model.name, "source": model.source, "base": model.base_link, "dof": model.dof(),
        "joints": joints, "object": object,
        "contact": { "mu_s": iv(model.contact.mu_s), "patch_radius": iv(model.contact.patch_radius) },
        "collision_boxes": model.collision_boxes,
    });
    if a.json {
        println!("{doc}");
        return ExitCode::SUCCESS;
    }
    println!("model {} from {} ({} joints, base {})", model.name, model.source, model.dof(), model.base_link);
    println!("{:<10} {:<24} {:>9} {:>17} {:>8} {:>7} {:>9}", "joint", "body", "mass kg", "position limit", "vel", "torque", "armature");
    for j in &model.joints {
        let lim = j.position_limit.map(|(l, h)| format!("[{l:.3}, {h:.3}]")).unwrap_or_else(|| "continuous".into());
        println!("{:<10} {:<24} {:>9.5} {:>17} {:>8.4} {:>7.2} {:>9.4}", j.name, j.body_name, j.inertial.mass, lim, j.velocity_limit, j.torque_limit, j.armature);
    }
    match &model.object {
        Some(o) => {
            println!("object {} on {}: mass {:.4} kg in [{:.4}, {:.4}], COM {:?} (contact frame)", o.link_name, o.joint_name, o.inertial.mass, o.uncertainty.mass.lo(), o.uncertainty.mass.hi(), o.inertial.com);
            println!("contact frame origin {:?} in the last body's frame", o.translation);
        }
        None => println!("no object"),
    }
    println!("contact: mu_s {}, patch radius {} m", model.contact.mu_s, model.contact.patch_radius);
    println!("collision boxes: {}", model.collision_boxes.len());
    ExitCode::SUCCESS
}
