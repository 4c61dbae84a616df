//! `waitr experiment`: until the planner exists, report what the toolkit has.

use std::process::ExitCode;

/// What is implemented so far, one line each.
pub const CAPABILITIES: &[(&str, &str)] = &[
    ("interval", "outward-rounded intervals, rigorous sin/cos/sqrt, interval 3-vectors and 3x3 matrices"),
    ("pz", "sparse polynomial zonotopes: sum, products, cross/dot, transpose, slice, bounds, reduction, sin/cos Taylor enclosures, joint rotations"),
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
