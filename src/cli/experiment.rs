//! `waitr experiment`: until the planner exists, report what the toolkit has.

use std::process::ExitCode;

/// What is implemented so far, one line each.
pub const CAPABILITIES: &[(&str, &str)] = &[
    ("interval", "outward-rounded intervals, rigorous sin/cos/sqrt, interval 3-vectors and 3x3 matrices"),
    ("pz", "sparse polynomial zonotopes: sum, products, cross/dot, transpose, slice, bounds, reduction, sin/cos Taylor enclosures, joint rotations"),
    ("model", "URDF serial chains with the object on its contact joint; built-in Kinova Gen3 + tray + cube; interval inertial parameters"),
    ("dynamics", "one RNEA for floats, intervals and PZs; CRBA; forward dynamics; certified mass-matrix eigenvalue bounds (waitr certify-model)"),
    ("control", "Bernstein plans and their enclosures; robust passivity-based controller; tracking, input and acceleration bounds; closed-loop simulation"),
    ("reach", "contact-wrench reachable sets and the separation/slip/tip constraints (waitr reach)"),
];

pub fn run(json: bool) -> ExitCode {
    if json {
        let caps: Vec<_> = CAPABILITIES.iter().map(|(n, d)| serde_json::json!({"module": n, "provides": d})).collect();
        let doc = serde_json::json!({"experiment": "not yet available", "capabilities": caps});
        println!("{doc}");
    } else {
        println!("The WAITR experiment (Table II) is not built yet. The toolkit has:");
        for (name, what) in CAPABILITIES {
            println!("  {name:10} {what}");
        }
    }
    ExitCode::SUCCESS
}
