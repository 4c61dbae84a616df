//! Table II of the paper next to this run's counts.

use crate::experiment::Results;

/// The paper's Table II: (method, goals, safe stops, violations) per 100 trials.
pub const PAPER_TABLE_II: [(&str, usize, usize, usize); 3] = [("waitr-sl", 44, 56, 0), ("waitr-gb", 91, 9, 0), ("armour-gb", 64, 30, 6)];

fn label(method: &str) -> &str {
    match method {
        "waitr-sl" => "WAITR + SL-HLP",
        "waitr-gb" => "WAITR + GB-HLP",
        "armour-gb" => "ARMOUR + GB-HLP",
        "armour-sl" => "ARMOUR + SL-HLP",
        other => other,
    }
}

/// Markdown: outcomes per method beside the paper's, violations by kind,
/// planning times.
pub fn table_markdown(r: &Results) -> String {
    let mut s = String::new();
    s.push_str("# Table II: outcomes of random trials\n\n");
    // A resumed run's own time covers only the trials it ran: say so, and
    // give the trials' own times, which do not depend on how the run was split.
    let trial_time = r.trials.iter().fold(0.0, |acc, t| acc + t.wall_time);
    let kept = r.trials.len().saturating_sub(r.jobs_run);
    s.push_str(&format!(
        "Seed {}, {} trials in all. Their own wall-clock times add up to {:.0} s (trials run in parallel, one per core). The invocation(s) that wrote this table ran {} of them in {:.0} s of wall clock{}.\n\n",
        r.seed,
        r.trials.len(),
        trial_time,
        r.jobs_run,
        r.wall_time,
        if kept > 0 { format!("; the other {kept} were kept from earlier invocations (`--resume`)") } else { String::new() }
    ));
    s.push_str("| method | trials | goals | safe stops | violations | paper (per 100): goals / safe stops / violations |\n|---|---|---|---|---|---|\n");
    for m in &r.summary {
        let paper = PAPER_TABLE_II.iter().find(|p| p.0 == m.method).map_or("—".to_string(), |p| format!("{} / {} / {}", p.1, p.2, p.3));
        s.push_str(&format!("| {} | {} | {} | {} | {} | {} |\n", label(&m.method), m.trials, m.goals, m.safe_stops, m.violations, paper));
    }
    s.push_str("\n## Violations by kind\n\n| method | kinds |\n|---|---|\n");
    for m in &r.summary {
        let kinds = if m.violation_kinds.is_empty() { "none".to_string() } else { m.violation_kinds.iter().map(|(k, n)| format!("{k}: {n}")).collect::<Vec<_>>().join(", ") };
        s.push_str(&format!("| {} | {} |\n", label(&m.method), kinds));
    }
    s.push_str("\n## Planning time per iteration (s)\n\n| method | iterations | median | 95th percentile | max | over t_p | worst tracking |e|/ε_p |\n|---|---|---|---|---|---|---|\n");
    for m in &r.summary {
        let t = m.planning_time;
        s.push_str(&format!("| {} | {} | {:.3} | {:.3} | {:.3} | {} | {:.3} |\n", label(&m.method), m.iterations, t.median, t.p95, t.max, m.overruns, m.worst_tracking_ratio));
    }
    // Where each method's trials spent their own wall-clock time (core
    // seconds: each trial runs on one core at a time).
    if r.trials.iter().any(|t| t.simulation_time > 0.0) {
        s.push_str("\n## Where the trials' time went (s, summed over trials)\n\n| method | trials' wall clock | planning | simulation | other (high-level planner, certificates, files) |\n|---|---|---|---|---|\n");
        for m in &r.summary {
            let rows: Vec<_> = r.trials.iter().filter(|t| t.method == m.method).collect();
            let wall: f64 = rows.iter().map(|t| t.wall_time).sum();
            let planning: f64 = rows.iter().map(|t| t.planning_time.mean * t.iterations as f64).sum();
            let simulation: f64 = rows.iter().map(|t| t.simulation_time).sum();
            s.push_str(&format!("| {} | {:.1} | {:.1} | {:.1} | {:.1} |\n", label(&m.method), wall, planning, simulation, wall - planning - simulation));
        }
    }
    if let Some(g) = &r.graph {
        s.push_str(&format!("\nRoadmap of the graph planner: {} nodes, {} edges ({}).\n", g.nodes, g.edges, if g.from_cache { format!("loaded from cache; built in {:.1} s", g.build_seconds) } else { format!("built in {:.1} s", g.build_seconds) }));
    }
    s
}
