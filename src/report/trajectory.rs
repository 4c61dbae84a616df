//! `trajectory.json`: the executed motion at the simulation rate.

use crate::sim::StepRecord;

/// `{format, t: [...], samples: [{q, qd, qdd, q_des, qd_des, qdd_des, u}]}`.
pub fn trajectory_json(records: &[StepRecord]) -> String {
    let t: Vec<f64> = records.iter().map(|r| r.t).collect();
    let samples: Vec<serde_json::Value> = records
        .iter()
        .map(|r| serde_json::json!({"q": r.q, "qd": r.qd, "qdd": r.qdd, "q_des": r.q_des, "qd_des": r.qd_des, "qdd_des": r.qdd_des, "u": r.u}))
        .collect();
    serde_json::json!({"format": "waitr-trajectory/1", "t": t, "samples": samples}).to_string()
}
