//! `fishturn fit`: calibrate gait parameters on measured turns.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use fishturn::data::Table;
use fishturn::fit::{experiments_from_table, Experiment, FitReport, Problem};
use fishturn::Model;

use super::{gait_point, output, usage, PointArgs};

/// Arguments of `fit`.
#[derive(Args, Debug)]
pub struct FitArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Measured turns: CSV with a header; columns named after gait parameters (the experiment's
    /// settings) and `R` and/or `T1` (measured), optionally `sigma_R`, `sigma_T1`.
    #[arg(long, value_name = "FILE.csv")]
    pub data: PathBuf,
    /// The parameters to fit, comma-separated (e.g. `Cd,gamma`); `--gait`, `--preset`, `--set` fix
    /// the rest and give the first start.
    #[arg(long, value_name = "P1,P2,...")]
    pub free: String,
    /// Number of starts: the preset's values, then points spread over the declared ranges.
    #[arg(long, value_name = "N", default_value_t = 8)]
    pub starts: usize,
    /// Draw measured and fitted R and T1 against the varied data column to FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub periodic: super::PeriodicArgs,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Run `fit`.
pub fn run(args: &FitArgs) -> anyhow::Result<()> {
    let (model, base) = gait_point(&args.point)?;
    let g = &model;
    let mut free = Vec::new();
    for name in args.free.split(',').map(str::trim) {
        let i = g.require(name).map_err(|e| usage(format!("--free {}: {e}", args.free)))?;
        if free.contains(&i) {
            return Err(usage(format!("--free {}: `{name}` is listed twice", args.free)));
        }
        free.push(i);
    }
    if args.starts == 0 {
        return Err(usage("--starts: expected at least 1"));
    }
    if let Some(p) = &args.plot {
        output::check_figure_path("--plot", p)?;
    }
    let setup = super::periodic_only(&args.periodic, g, &base, "calibrating on the exact steady turns")?;
    let table = Table::read(&args.data).map_err(|e| usage(e.to_string()))?;
    let rows = experiments_from_table(g, &table).map_err(|e| usage(e.to_string()))?;
    let problem = Problem { gait: g, base, free, rows, starts: args.starts, periodic: setup };
    let report = problem.fit().map_err(|e| usage(format!("{}: {e}", args.data.display())))?;
    if let Some(p) = &args.plot {
        let fig = figure(g, &problem, &report, &args.data);
        output::write_atomically(p, |tmp| fishturn::plot::draw_fit(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        // the model and point it was fitted on: `--uncertainty` checks them
        let mut v = serde_json::json!({
            "gait": g.gait.name,
            "body": g.body.as_str(),
            "preset": args.point.preset,
            "body_preset": g.is_planar().then(|| args.point.body_preset.clone().unwrap_or(args.point.preset.clone())),
            "set": args.point.set,
            "data": args.data.display().to_string(),
            "fit": report,
        });
        if let (Some(s), Some(obj)) = (&problem.periodic, v.as_object_mut()) {
            let body = super::roots::planar_body(g, &problem.base);
            obj.insert("periodic_setup".into(), fishturn::periodic::setup_json(s, body));
        }
        writeln!(out, "{v}")?;
    } else {
        write!(out, "{}", table_text(g, &problem, &report, &args.data))?;
    }
    Ok(())
}

fn table_text(g: &Model, problem: &Problem, rep: &FitReport, path: &std::path::Path) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "fit {} on {}: {} experiments, {} measured values, {} free; {}",
        g.gait.name,
        path.display(),
        problem.rows.len(),
        problem.data_count(),
        rep.estimates.len(),
        if rep.sigmas_given {
            "residuals by the stated sigmas"
        } else {
            "relative residuals (no sigmas stated: the noise is estimated from the scatter)"
        }
    );
    if let Some(s) = &problem.periodic {
        let _ = writeln!(
            t,
            "  the model: the periodic turns of the time-domain model ({}), nearest to each measurement",
            fishturn::periodic::body_line(s, super::roots::planar_body(g, &problem.base))
        );
    }
    let _ = writeln!(t, "  {:<10} {:>16} {:>12} {:>10}", "parameter", "estimate", "std. error", "unit");
    for (e, &i) in rep.estimates.iter().zip(&problem.free) {
        let _ = writeln!(
            t,
            "  {:<10} {:>16.9e} {:>12} {:>10}",
            e.name,
            e.value,
            e.se.map_or("—".to_string(), |s| format!("{s:.3e}")),
            g.parameters[i].unit
        );
    }
    if rep.estimates.len() > 1 {
        let _ = writeln!(t, "correlation:");
        let _ = write!(t, "  {:<10}", "");
        for e in &rep.estimates {
            let _ = write!(t, " {:>9}", e.name);
        }
        t.push('\n');
        for (a, row) in rep.correlation.iter().enumerate() {
            let _ = write!(t, "  {:<10}", rep.estimates[a].name);
            for c in row {
                let _ = write!(t, " {c:>9.4}");
            }
            t.push('\n');
        }
    }
    let _ = writeln!(
        t,
        "chi2 = {:.4e}, dof = {}, chi2/dof = {}; {} of {} starts reached the best fit",
        rep.chi2,
        rep.dof,
        rep.chi2_dof.map_or("—".to_string(), |c| format!("{c:.4}")),
        rep.agreeing_starts,
        rep.starts
    );
    let _ = writeln!(
        t,
        "  {:>5} {:>14} {:>14} {:>8} {:>12} {:>12} {:>8}  stability",
        "line", "R measured", "R fitted", "resid", "T1 measured", "T1 fitted", "resid"
    );
    for r in &rep.rows {
        let f = |x: Option<[f64; 3]>, i: usize| x.map_or("—".to_string(), |v| format!("{:.5e}", v[i]));
        let res = |x: Option<[f64; 3]>| x.map_or("—".to_string(), |v| format!("{:+.3}", v[2]));
        let _ = writeln!(
            t,
            "  {:>5} {:>14} {:>14} {:>8} {:>12} {:>12} {:>8}  {}",
            r.line,
            f(r.radius, 0),
            f(r.radius, 1),
            res(r.radius),
            f(r.period, 0),
            f(r.period, 1),
            res(r.period),
            r.turn.map_or("—", |t| t.stability.as_str())
        );
    }
    t
}

/// The varied data column (most distinct values) and the groups of rows that
/// share the other columns' values.
fn groups(problem: &Problem) -> (Option<usize>, BTreeMap<Vec<u64>, Vec<usize>>) {
    let mut distinct: BTreeMap<usize, std::collections::BTreeSet<u64>> = BTreeMap::new();
    for r in &problem.rows {
        for &(i, x) in &r.set {
            distinct.entry(i).or_default().insert(x.to_bits());
        }
    }
    let varied = distinct.iter().max_by_key(|(i, s)| (s.len(), std::cmp::Reverse(**i))).map(|(i, _)| *i);
    let mut by: BTreeMap<Vec<u64>, Vec<usize>> = BTreeMap::new();
    for (k, r) in problem.rows.iter().enumerate() {
        let key: Vec<u64> = r.set.iter().filter(|(i, _)| Some(*i) != varied).map(|(_, x)| x.to_bits()).collect();
        by.entry(key).or_default().push(k);
    }
    (varied, by)
}

fn figure(g: &Model, problem: &Problem, rep: &FitReport, path: &std::path::Path) -> fishturn::plot::FitFigure {
    let (varied, by) = groups(problem);
    let angle = varied.is_some_and(|i| g.parameters[i].unit == "rad");
    let x_of = |r: &Experiment| varied.and_then(|i| r.set.iter().find(|(j, _)| *j == i).map(|(_, x)| *x));
    let mut out = Vec::new();
    for (gi, rows) in by.values().enumerate() {
        let first = &problem.rows[rows[0]];
        let label = first
            .set
            .iter()
            .filter(|(i, _)| Some(*i) != varied)
            .map(|(i, x)| format!("{} = {}", g.parameters[*i].name, fishturn_num(*x, g.parameters[*i].unit)))
            .collect::<Vec<_>>()
            .join(", ");
        let measured = rows
            .iter()
            .map(|&k| {
                let r = &problem.rows[k];
                (x_of(r).unwrap_or(k as f64), r.radius, r.sigma_radius, r.period, r.sigma_period)
            })
            .collect();
        // the fitted model with its ±1 se band, over the group's range of the varied column
        let xs: Vec<f64> = rows.iter().filter_map(|&k| x_of(&problem.rows[k])).collect();
        let mut curve = Vec::new();
        if let (Some(i), Some(lo), Some(hi)) =
            (varied, xs.iter().cloned().reduce(f64::min), xs.iter().cloned().reduce(f64::max))
        {
            for s in 0..=60 {
                let x = lo + (hi - lo) * s as f64 / 60.0;
                let mut e = first.clone();
                for p in e.set.iter_mut() {
                    if p.0 == i {
                        p.1 = x;
                    }
                }
                if let Some(p) = problem.predict_with_error(rep, &e) {
                    curve.push((x, p.0, p.1, p.2, p.3));
                }
            }
        }
        out.push(fishturn::plot::FitGroup {
            label: if label.is_empty() { format!("series {}", gi + 1) } else { label },
            measured,
            curve,
        });
    }
    fishturn::plot::FitFigure {
        title: format!(
            "fit of {} ({} gait) on {}",
            rep.estimates.iter().map(|e| e.name.as_str()).collect::<Vec<_>>().join(", "),
            g.gait.name,
            path.file_name().map_or(String::new(), |f| f.to_string_lossy().into_owned())
        ),
        x_label: varied.map_or("experiment".to_string(), |i| {
            let p = &g.parameters[i];
            if angle {
                format!("{} [deg]", p.name)
            } else {
                format!("{} [{}]", p.name, p.unit)
            }
        }),
        x_scale: if angle { 180.0 / std::f64::consts::PI } else { 1.0 },
        groups: out,
    }
}

fn fishturn_num(x: f64, unit: &str) -> String {
    if unit == "rad" {
        format!("{:.4}°", x.to_degrees())
    } else {
        format!("{x} {unit}")
    }
}
