//! `fishturn design`: every gait that gives a wanted turn.

use std::fmt::Write as _;
use std::io::Write;

use clap::Args;
use fishturn::design::{self, Design, Free, Objective, Target};
use fishturn::Model;

use super::{gait_point, usage, PointArgs};

/// Arguments of `design`.
#[derive(Args, Debug)]
pub struct DesignArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// The wanted turn: `R=VALUE` (signed radius in m, its sign the turn's side as `roots` prints
    /// it), `|R|=VALUE` (either side), `T1=VALUE` (period in s); repeat or comma-separate for two.
    #[arg(
        long = "target",
        value_name = "QTY=VALUE",
        required_unless_present = "minimise",
        conflicts_with = "minimise",
        allow_hyphen_values = true
    )]
    pub target: Vec<String>,
    /// Instead of a target, the best gait in one free parameter: `T1` (the fastest turn) or `|R|`
    /// (the tightest) among the turns a fish settles into (forward, stable, valid), within the
    /// --limit bounds.
    #[arg(long, visible_alias = "minimize", value_name = "T1|'|R|'")]
    pub minimise: Option<String>,
    /// A bound on one of the gait's outputs, `NAME=MAX` (the gait `fin`: `shaft_torque_max`,
    /// `shaft_torque`, `power`, `curvature_max`, in SI units; `fishturn gaits` lists them): designs
    /// over it are set aside; repeat or comma-separate for several.
    #[arg(long = "limit", value_name = "NAME=MAX", allow_hyphen_values = true)]
    pub limit: Vec<String>,
    /// The parameter(s) to design, comma-separated, each optionally with the part of its declared
    /// range to search: `theta_b` or `theta_b=5deg:40deg,f=0.5:3`.
    #[arg(long, value_name = "P[=LO:HI],...")]
    pub free: String,
    /// Scan points along each free parameter (the second one gets a quarter as many lines).
    #[arg(long, value_name = "N", default_value_t = 801)]
    pub points: usize,
    /// A calibration (`fit --json` output): its estimates replace the fitted parameters' values,
    /// and each design gets the probability that its true turn meets the target within
    /// --tolerance, from the calibration's covariance (docs/campaigns.md).
    #[arg(long, value_name = "FIT.json")]
    pub uncertainty: Option<std::path::PathBuf>,
    /// With --uncertainty: how close to the target counts as meeting it, `5%` (of the target) or
    /// an absolute value in the target's unit (m, s); one, or one per target comma-separated
    /// [default: 5%].
    #[arg(long, value_name = "TOL[,TOL]", allow_hyphen_values = true, requires = "uncertainty")]
    pub tolerance: Option<String>,
    #[command(flatten)]
    pub periodic: super::PeriodicArgs,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn parse_targets(args: &[String]) -> anyhow::Result<Vec<Target>> {
    let mut out = Vec::new();
    for text in args.iter().flat_map(|a| a.split(',')) {
        let bad = |why: String| usage(format!("--target {text}: {why}"));
        let (k, v) = text.split_once('=').ok_or_else(|| bad("expected R=VALUE, |R|=VALUE or T1=VALUE".into()))?;
        let x: f64 = v.trim().parse().map_err(|_| bad(format!("`{}` is not a number", v.trim())))?;
        let t = match k.trim() {
            "R" => Target::R(x),
            "|R|" | "absR" => Target::AbsR(x),
            "T1" => Target::T1(x),
            other => return Err(bad(format!("unknown quantity `{other}` (expected R, |R| or T1)"))),
        };
        out.push(t);
    }
    Ok(out)
}

fn parse_limits(g: &Model, args: &[String]) -> anyhow::Result<Vec<design::Limit>> {
    let mut out = Vec::new();
    for text in args.iter().flat_map(|a| a.split(',')) {
        let bad = |why: String| usage(format!("--limit {text}: {why}"));
        let (k, v) = text.split_once('=').ok_or_else(|| bad("expected NAME=MAX".into()))?;
        let max: f64 = v.trim().parse().map_err(|_| bad(format!("`{}` is not a number", v.trim())))?;
        let limit = design::Limit { name: k.trim().to_string(), max };
        limit.output(g).map_err(|e| bad(e.to_string()))?;
        out.push(limit);
    }
    Ok(out)
}

fn parse_objective(text: &str) -> anyhow::Result<Objective> {
    match text.trim() {
        "T1" => Ok(Objective::T1),
        "|R|" | "absR" => Ok(Objective::AbsR),
        other => Err(usage(format!("--minimise {other}: expected T1 (the fastest turn) or |R| (the tightest)"))),
    }
}

fn parse_free(g: &Model, text: &str) -> anyhow::Result<Vec<Free>> {
    let mut out = Vec::new();
    for part in text.split(',').map(str::trim) {
        let bad = |why: String| usage(format!("--free {text}: {why}"));
        let (name, range) = match part.split_once('=') {
            Some((n, r)) => (n.trim(), Some(r)),
            None => (part, None),
        };
        let i = g.require(name).map_err(|e| bad(e.to_string()))?;
        let p = &g.parameters[i];
        let (lo, hi) = match range {
            None => (p.min, p.max),
            Some(r) => {
                let (a, b) = r.split_once(':').ok_or_else(|| bad(format!("`{r}`: expected LO:HI")))?;
                let parse = |s: &str| fishturn::units::parse_value(s).map_err(&bad);
                let (a, b) = (parse(a)?, parse(b)?);
                for x in [a, b] {
                    g.check(i, x).map_err(|e| bad(e.to_string()))?;
                }
                if a >= b {
                    return Err(bad(format!("`{r}`: expected LO < HI")));
                }
                (a, b)
            }
        };
        if out.iter().any(|f: &Free| f.index == i) {
            return Err(bad(format!("`{name}` is listed twice")));
        }
        out.push(Free { index: i, lo, hi });
    }
    Ok(out)
}

/// Run `design`.
pub fn run(args: &DesignArgs) -> anyhow::Result<()> {
    let (model, mut base) = gait_point(&args.point)?;
    let g = &model;
    let free = parse_free(g, &args.free)?;
    if args.points < 16 || args.points > 1_000_000 {
        return Err(usage(format!("--points {}: expected 16 to 1000000", args.points)));
    }
    let limits = parse_limits(g, &args.limit)?;
    if let Some(text) = &args.minimise {
        return minimise(args, g, &base, &free, parse_objective(text)?, &limits);
    }
    let targets = parse_targets(&args.target)?;
    design::check_targets(&targets).map_err(|e| usage(format!("--target: {e}")))?;
    let text = args.tolerance.as_deref().unwrap_or("5%");
    let tolerance =
        fishturn::uncertainty::tolerances(text, &targets).map_err(|e| usage(format!("--tolerance {text}: {e}")))?;
    let p = &args.periodic;
    if p.periodic && args.uncertainty.is_some() {
        return Err(usage(
            "--periodic: not with --uncertainty (the delta method's probabilities are the averaged roots')",
        ));
    }
    let setup = super::periodic_only(p, g, &base, "designing on the exact steady turns")?;
    let bound = match &args.uncertainty {
        Some(path) => {
            let designed = free.iter().map(|f| f.index).collect();
            Some(super::calibration(path, &args.point, g, &mut base, &[("--free", designed)])?)
        }
        None => None,
    };
    let rep = design::design_with(g, &base, &free, &targets, args.points, setup.as_ref())
        .and_then(|rep| design::apply_limits(g, &base, &free, rep, &limits))
        .map_err(|e| usage(e.to_string()))?;
    // each design's (and curve point's) probability of meeting the targets within the tolerance
    let chances = bound
        .as_ref()
        .map(|b| fishturn::uncertainty::DesignChances::of(g, &base, &free, &rep, &targets, &tolerance, b));
    let names: Vec<&str> = free.iter().map(|f| g.parameters[f.index].name).collect();
    let mut out = std::io::stdout().lock();
    if args.json {
        let mut v = serde_json::json!({
            "gait": g.gait.name,
            "free": names,
            "targets": targets,
            "report": rep,
        });
        if let (Some(s), Some(obj)) = (&setup, v.as_object_mut()) {
            let body = super::roots::planar_body(g, &base);
            obj.insert("periodic_setup".into(), fishturn::periodic::setup_json(s, body));
        }
        if let (Some(b), Some(c), Some(path), Some(obj)) = (&bound, &chances, &args.uncertainty, v.as_object_mut()) {
            obj.insert("uncertainty".into(), c.json(b, &path.display().to_string(), &tolerance));
        }
        writeln!(out, "{v}")?;
        return Ok(());
    }
    let fmt_val = |k: usize, x: f64| fmt_value(g, &free[k], x);
    let line = |t: &mut String, d: &Design| t.push_str(&design_line(g, &free, d));
    let want: Vec<String> = targets.iter().map(|t| format!("{} = {}", t.name(), t.value())).collect();
    let ranges: Vec<String> = free
        .iter()
        .enumerate()
        .map(|(k, f)| {
            format!(
                "{} in [{}, {}]",
                names[k],
                fmt_val(k, f.lo).split('=').nth(1).unwrap_or(""),
                fmt_val(k, f.hi).split('=').nth(1).unwrap_or("")
            )
        })
        .collect();
    let mut t = String::new();
    let _ = writeln!(
        t,
        "design {} for {} over {} ({} gait points scanned){}:",
        g.gait.name,
        want.join(", "),
        ranges.join(", "),
        rep.scanned,
        setup.as_ref().map_or(String::new(), |s| format!(
            ", on the periodic turns of the time-domain model ({})",
            fishturn::periodic::body_line(s, super::roots::planar_body(g, &base))
        ))
    );
    if !rep.designs.is_empty() {
        for (k, d) in rep.designs.iter().enumerate() {
            line(&mut t, d);
            if bound.is_some() {
                let within: Vec<String> =
                    targets.iter().zip(&tolerance).map(|(q, e)| format!("{} within ±{e:.3e}", q.name())).collect();
                let _ = match chances.as_ref().and_then(|c| c.designs.get(k)).and_then(Option::as_ref) {
                    Some((p, _)) => writeln!(t, "      P({}) = {p:.4}", within.join(" and ")),
                    None => writeln!(t, "      P({}): no band at a fold", within.join(" and ")),
                };
            }
        }
    } else if !rep.curves.is_empty() && targets.len() == 1 {
        for (i, c) in rep.curves.iter().enumerate() {
            let _ = writeln!(t, "curve {} ({} points, branch {}):", i + 1, c.len(), c[0].branch);
            for (k, d) in c.iter().enumerate() {
                line(&mut t, d);
                if let Some(p) = chances.as_ref().and_then(|c| c.curves.get(i)?.get(k).copied().flatten()) {
                    let _ = writeln!(t, "      P({} within ±{:.3e}) = {p:.4}", targets[0].name(), tolerance[0]);
                }
            }
        }
    } else {
        let reach = rep.reachable.map_or("no forward-swimming turn at all in the range".to_string(), |(a, b)| {
            format!("the forward-swimming turns there have {} from {a:.6e} to {b:.6e}", targets[0].name())
        });
        let _ = writeln!(t, "  no forward-swimming turn in the range gives {}: {reach}", want.join(" and "));
    }
    if !rep.excluded.is_empty() {
        let bounds: Vec<String> = limits.iter().map(|l| format!("{} <= {}", l.name, l.max)).collect();
        let _ = writeln!(t, "set aside, over the limits ({}):", bounds.join(", "));
        for d in &rep.excluded {
            line(&mut t, d);
        }
    }
    if let (Some(b), Some(path)) = (&bound, &args.uncertainty) {
        let fitted: Vec<String> = b.names.iter().map(|n| n.to_string()).collect();
        let _ = writeln!(
            t,
            "probabilities from the covariance of {} ({}) by the delta method (normal approximation)",
            path.display(),
            fitted.join(", ")
        );
    }
    write!(out, "{t}")?;
    Ok(())
}

/// A free parameter's value as the tables print it (angles in degrees).
fn fmt_value(g: &Model, f: &Free, x: f64) -> String {
    let p = &g.parameters[f.index];
    if p.unit == "rad" {
        format!("{}={:.6}deg", p.name, x.to_degrees())
    } else {
        format!("{}={x:.6e}", p.name)
    }
}

/// One design as a table line (and, with limits, a line of its limited outputs).
fn design_line(g: &Model, free: &[Free], d: &Design) -> String {
    let vals: Vec<String> = d.values.iter().zip(free).map(|(x, f)| fmt_value(g, f, *x)).collect();
    let mut t = format!(
        "  {:<40} R = {:+.6e} m  T1 = {:.6e} s  omega1 = {:+.4e} rad/s  v = {:.4e} m/s  {}{}  (branch {})\n",
        vals.join(" "),
        d.turn.radius.unwrap_or(f64::NAN),
        d.turn.period.unwrap_or(f64::NAN),
        d.turn.omega1,
        d.turn.v,
        d.turn.stability.as_str(),
        if d.turn.valid == Some(false) { ", NOT valid (faster than the beat)" } else { "" },
        d.branch
    );
    if !d.outputs.is_empty() {
        let outs: Vec<String> = d
            .outputs
            .iter()
            .map(|(k, v)| {
                format!("{k} = {v:.6e}{}", g.gait.output(k).map_or(String::new(), |o| format!(" {}", o.unit)))
            })
            .collect();
        let _ = writeln!(t, "      {}", outs.join("  "));
    }
    t
}

/// `design --minimise`: the best value of one free parameter.
fn minimise(
    args: &DesignArgs,
    g: &Model,
    base: &[f64],
    free: &[Free],
    objective: Objective,
    limits: &[design::Limit],
) -> anyhow::Result<()> {
    let [free] = free else {
        return Err(usage(format!("--free {}: --minimise takes one free parameter", args.free)));
    };
    if args.uncertainty.is_some() {
        return Err(usage("--minimise: not with --uncertainty"));
    }
    let setup = super::periodic_only(&args.periodic, g, base, "optimising on the exact steady turns")?;
    let rep = design::optimise(g, base, *free, objective, limits, args.points, setup.as_ref())
        .map_err(|e| usage(e.to_string()))?;
    let mut out = std::io::stdout().lock();
    let name = g.parameters[free.index].name;
    if args.json {
        let mut v = serde_json::json!({ "gait": g.gait.name, "free": [name], "limits": limits, "report": rep });
        if let (Some(s), Some(obj)) = (&setup, v.as_object_mut()) {
            obj.insert("periodic_setup".into(), fishturn::periodic::setup_json(s, super::roots::planar_body(g, base)));
        }
        writeln!(out, "{v}")?;
        return Ok(());
    }
    let range = |x: f64| fmt_value(g, free, x).split('=').nth(1).unwrap_or("").to_string();
    let bounds: Vec<String> = limits.iter().map(|l| format!("{} <= {}", l.name, l.max)).collect();
    let mut t = String::new();
    let _ = writeln!(
        t,
        "minimise {} of {} over {name} in [{}, {}]{} ({} gait points scanned){}:",
        objective.name(),
        g.gait.name,
        range(free.lo),
        range(free.hi),
        if bounds.is_empty() { String::new() } else { format!(" with {}", bounds.join(", ")) },
        rep.scanned,
        setup.as_ref().map_or(String::new(), |s| format!(
            ", on the periodic turns of the time-domain model ({})",
            fishturn::periodic::body_line(s, super::roots::planar_body(g, base))
        ))
    );
    if rep.candidates.is_empty() {
        let _ = writeln!(t, "  no turn a fish settles into (forward, stable, valid) in the range within the limits");
    }
    for (k, c) in rep.candidates.iter().enumerate() {
        let at = match &c.at {
            design::Where::Minimum => "a minimum along the branch".to_string(),
            design::Where::Limit(n) => format!("the limit on {n}"),
            design::Where::RangeEnd => "the end of the range".to_string(),
            design::Where::BranchEnd => "the last settling point of the branch".to_string(),
        };
        let _ =
            writeln!(t, "{} {} = {:.9e} at {at}:", if k == 0 { "best" } else { "also" }, objective.name(), c.objective);
        t.push_str(&design_line(g, std::slice::from_ref(free), &c.design));
    }
    if rep.over_limit > 0 {
        let _ = writeln!(t, "{} scan points settle but are over a limit", rep.over_limit);
    }
    write!(out, "{t}")?;
    Ok(())
}
