//! SVG plots of an experiment: outcomes per method, the planning-time
//! distribution, and for one trial the certified contact-constraint bounds
//! over time against the true values (as the paper's Fig. 3).

use crate::certificate::Certificate;
use crate::error::{Error, Result};
use crate::experiment::{Results, TrialSummary};
use crate::model::Model;
use crate::sim::{true_contact_wrench, StepRecord, TrueSystem};
use plotters::prelude::*;
use std::path::Path;

fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io(format!("{}: cannot draw: {e}", path.display()))
}

/// Draw into a string and write it atomically.
fn write_svg(path: &Path, size: (u32, u32), draw: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> std::result::Result<(), String>) -> Result<()> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        draw(&root).map_err(|e| plot_err(path, e))?;
        root.present().map_err(|e| plot_err(path, e))?;
    }
    crate::experiment::write_atomic(path, &buf)
}

const COLOURS: [RGBColor; 3] = [RGBColor(46, 139, 87), RGBColor(70, 110, 200), RGBColor(200, 60, 50)];

/// `outcomes.svg` and `planning_time.svg`.
///
/// # Errors
/// `Io` on write or drawing failures.
pub fn write_plots(dir: &Path, r: &Results, summaries: &[TrialSummary]) -> Result<()> {
    let names: Vec<String> = r.summary.iter().map(|m| m.method.clone()).collect();
    let max = r.summary.iter().map(|m| m.trials).max().unwrap_or(1).max(1);
    write_svg(&dir.join("outcomes.svg"), (720, 420), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption("Outcomes per method (goal / safe stop / violation)", ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0f64..(names.len().max(1) as f64), 0f64..(max as f64 * 1.1))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(names.len().max(1))
            .x_label_formatter(&|x| names.get(x.floor() as usize).cloned().unwrap_or_default())
            .y_desc("trials")
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, m) in r.summary.iter().enumerate() {
            for (j, v) in [m.goals, m.safe_stops, m.violations].into_iter().enumerate() {
                let x0 = i as f64 + 0.15 + 0.23 * j as f64;
                chart.draw_series(std::iter::once(Rectangle::new([(x0, 0.0), (x0 + 0.2, v as f64)], COLOURS[j].filled()))).map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    })?;
    let times: Vec<(String, Vec<f64>)> = names.iter().map(|n| (n.clone(), summaries.iter().filter(|s| &s.method == n).flat_map(|s| s.planning_times.iter().copied()).collect())).collect();
    let t_max = times.iter().flat_map(|(_, t)| t.iter().copied()).fold(0.0f64, f64::max).max(1e-3) * 1.05;
    write_svg(&dir.join("planning_time.svg"), (720, 420), |root| {
        let bins = 40usize;
        let w = t_max / bins as f64;
        let hist: Vec<Vec<usize>> = times.iter().map(|(_, t)| (0..bins).map(|b| t.iter().filter(|&&x| x >= b as f64 * w && x < (b + 1) as f64 * w).count()).collect()).collect();
        let top = hist.iter().flatten().copied().max().unwrap_or(1).max(1);
        let mut chart = ChartBuilder::on(root)
            .caption("Planning time per iteration", ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0f64..t_max, 0f64..(top as f64 * 1.1))
            .map_err(|e| e.to_string())?;
        chart.configure_mesh().x_desc("seconds").y_desc("iterations").draw().map_err(|e| e.to_string())?;
        for (i, (name, _)) in times.iter().enumerate() {
            let c = COLOURS[i % 3];
            let pts: Vec<(f64, f64)> = hist[i].iter().enumerate().flat_map(|(b, &n)| [(b as f64 * w, n as f64), ((b + 1) as f64 * w, n as f64)]).collect();
            chart.draw_series(LineSeries::new(pts, c.stroke_width(2))).map_err(|e| e.to_string())?.label(name.clone()).legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// One contact constraint of one trial over time.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ConstraintSeries {
    pub family: String,
    /// `(t_lo, t_hi, certified upper bound)` per executed time interval (global time).
    pub bounds: Vec<(f64, f64, f64)>,
    /// `(t, true value)` of the same function on the true system.
    pub truth: Vec<(f64, f64)>,
}

/// The certified bounds of the executed plans and the true values of the
/// separation, slip and tip functions (`−f_z + margin`, `f_x² + f_y² − μ² f_z²`,
/// `n_x² + n_y² − ρ² f_z²` with the certificate's μ, ρ) along one trial.
pub fn constraint_series(model: &Model, sys: &TrueSystem, certs: &[Certificate], records: &[StepRecord], every: usize) -> Vec<ConstraintSeries> {
    let plans: Vec<&Certificate> = certs.iter().filter(|c| c.k.is_some()).collect();
    let mut out: Vec<ConstraintSeries> = ["separation", "slip", "tip"].iter().map(|f| ConstraintSeries { family: f.to_string(), bounds: Vec::new(), truth: Vec::new() }).collect();
    let Some(first) = plans.first() else { return out };
    for (i, c) in plans.iter().enumerate() {
        let offset = i as f64 * c.t_p;
        let last = i + 1 == plans.len();
        for ib in &c.intervals {
            if !last && ib.t[1] > c.t_p + 1e-12 {
                continue;
            }
            for (s, b) in out.iter_mut().zip([ib.separation, ib.slip, ib.tip]) {
                if let Some(b) = b {
                    s.bounds.push((offset + ib.t[0], offset + ib.t[1], b.upper));
                }
            }
        }
    }
    let (mu, rho, margin) = (first.contact.mu_s, first.contact.patch_radius, first.contact.normal_margin);
    for r in records.iter().step_by(every.max(1)) {
        let (f, m) = true_contact_wrench(model, sys, &r.q, &r.qd, &r.qdd);
        let vals = [-f[2] + margin, f[0] * f[0] + f[1] * f[1] - mu * mu * f[2] * f[2], m[0] * m[0] + m[1] * m[1] - rho * rho * f[2] * f[2]];
        for (s, v) in out.iter_mut().zip(vals) {
            s.truth.push((r.t, v));
        }
    }
    out
}

/// `constraints_<name>.svg`: the three series, one panel each.
///
/// # Errors
/// `Io` on write or drawing failures.
pub fn write_constraint_plot(path: &Path, title: &str, series: &[ConstraintSeries]) -> Result<()> {
    write_svg(path, (900, 720), |root| {
        let panels = root.split_evenly((series.len().max(1), 1));
        for (panel, s) in panels.iter().zip(series) {
            let t_end = s.bounds.iter().map(|b| b.1).chain(s.truth.iter().map(|t| t.0)).fold(1e-3f64, f64::max);
            let ys = s.bounds.iter().map(|b| b.2).chain(s.truth.iter().map(|t| t.1));
            let (lo, hi) = ys.fold((0.0f64, 0.0f64), |(a, b), y| (a.min(y), b.max(y)));
            let pad = 0.05 * (hi - lo).max(1e-9);
            let mut chart = ChartBuilder::on(panel)
                .caption(format!("{title}: {} (certified bound vs true value; ≤ 0 is safe)", s.family), ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(60)
                .build_cartesian_2d(0f64..t_end, (lo - pad)..(hi + pad))
                .map_err(|e| e.to_string())?;
            chart.configure_mesh().x_desc("t (s)").draw().map_err(|e| e.to_string())?;
            chart.draw_series(LineSeries::new([(0.0, 0.0), (t_end, 0.0)], BLACK.stroke_width(1))).map_err(|e| e.to_string())?;
            let steps: Vec<(f64, f64)> = s.bounds.iter().flat_map(|&(a, b, u)| [(a, u), (b, u)]).collect();
            chart
                .draw_series(LineSeries::new(steps, COLOURS[2].stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label("certified upper bound")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], COLOURS[2]));
            chart
                .draw_series(LineSeries::new(s.truth.iter().copied(), COLOURS[1].stroke_width(1)))
                .map_err(|e| e.to_string())?
                .label("true value")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], COLOURS[1]));
            chart.configure_series_labels().position(SeriesLabelPosition::LowerRight).background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}
