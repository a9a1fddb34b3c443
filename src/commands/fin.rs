//! `fishturn fin`: the passive flexible fin's periodic response on the servo
//! shaft (the body held), one point or a frequency response (`--vary`).

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use fishturn::fin::{
    natural_frequencies, periodic_response_from, response_curve, FinAccuracy, FinParams, FinResponse, FinSummary,
    Tolerance, FIN_PARAMETERS, FIN_PRESETS,
};
use fishturn::plot::{self, Curve, Panel, Panels};

use super::{fmt_num, output, usage};

/// Arguments of `fin`.
#[derive(Args, Debug)]
pub struct FinArgs {
    /// The fin (`film`: 3M transparency film; `carbon`: the carbon-fibre foil; values are estimates, docs/fin.md).
    #[arg(long, default_value = "film")]
    pub preset: String,
    /// Override a parameter: KEY=VALUE in SI units (theta_b, theta_0, f, L, b, E, thickness, rho_fin, C_D,
    /// eta, shaft, rho); angles may carry a `deg` suffix.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// A frequency response (or any parameter's): KEY=START:STOP:STEP, each point continued from the previous.
    #[arg(long, value_name = "KEY=START:STOP:STEP")]
    pub vary: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write a CSV: the shape over one beat (t, s, x, z, alpha), or with --vary the response per point.
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Draw a figure (.svg or .png): snapshots of the fin over a beat, or with --vary the curvature's
    /// amplitude and phase against the varied parameter.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Legendre modes of the curvature along the fin.
    #[arg(long, default_value_t = FinAccuracy::default().modes)]
    pub modes: usize,
    /// Gauss nodes along the fin.
    #[arg(long, default_value_t = FinAccuracy::default().arc_nodes)]
    pub arc_nodes: usize,
    /// Collocation phases per beat (even).
    #[arg(long, default_value_t = FinAccuracy::default().time_nodes)]
    pub time_nodes: usize,
}

/// A parsed `--vary`.
struct Vary {
    index: usize,
    values: Vec<f64>,
}

fn parse_vary(text: &str, base: &FinParams) -> anyhow::Result<Vary> {
    let bad = |m: String| usage(format!("--vary {text}: {m}"));
    let (key, range) =
        text.split_once('=').ok_or_else(|| bad("expected KEY=START:STOP:STEP, e.g. f=0.2:4:0.05".into()))?;
    let index = FinParams::index(key.trim()).map_err(|e| bad(e.to_string()))?;
    let (start, step, count) = fishturn::sweep::parse_range(range, 10_000).map_err(bad)?;
    let values: Vec<f64> = (0..count).map(|k| start + step * k as f64).collect();
    for &x in [values[0], values[values.len() - 1]].iter() {
        let mut p = *base;
        p.set_value(index, x).map_err(|e| bad(e.to_string()))?;
    }
    Ok(Vary { index, values })
}

/// Run `fin`.
pub fn run(args: &FinArgs) -> anyhow::Result<()> {
    let mut p = FinParams::preset(&args.preset).map_err(|e| usage(format!("--preset: {e}")))?;
    for s in &args.set {
        p.set(s).map_err(|e| usage(format!("--set {s}: {e}")))?;
    }
    let acc = FinAccuracy { modes: args.modes, arc_nodes: args.arc_nodes, time_nodes: args.time_nodes };
    acc.check().map_err(|e| usage(format!("--modes/--arc-nodes/--time-nodes: {e}")))?;
    let vary = args.vary.as_deref().map(|v| parse_vary(v, &p)).transpose()?;
    if let Some(out) = &args.out {
        output::check_path("--out", out, &["csv"])?;
    }
    if let Some(fig) = &args.plot {
        output::check_figure_path("--plot", fig)?;
    }
    let natural = natural_frequencies(&p, &acc, 2).map_err(|e| anyhow::anyhow!(e))?;
    match vary {
        None => {
            let r = periodic_response_from(&p, &acc, None, Tolerance::default()).map_err(|e| usage(e.to_string()))?;
            if let Some(path) = &args.out {
                output::write_atomically(path, |tmp| write_shape(&r, tmp))?;
            }
            if let Some(path) = &args.plot {
                output::write_atomically(path, |tmp| draw_snapshots(&r, &args.preset, tmp))?;
            }
            let mut out = std::io::stdout().lock();
            if args.json {
                writeln!(out, "{}", serde_json::to_value(r.summary(&natural))?)?;
            } else {
                write!(out, "{}", response_table(&r.summary(&natural), &args.preset))?;
            }
        }
        Some(v) => {
            let curve = response_curve(&p, &acc, v.index, &v.values).map_err(|e| usage(e.to_string()))?;
            let key = FIN_PARAMETERS[v.index].name;
            let summaries: Vec<FinSummary> = curve
                .iter()
                .map(|r| natural_frequencies(&r.params, &acc, 2).map(|n| r.summary(&n)))
                .collect::<Result<_, _>>()
                .map_err(|e| anyhow::anyhow!(e))?;
            if let Some(path) = &args.out {
                output::write_atomically(path, |tmp| write_curve(key, &v.values, &summaries, tmp))?;
            }
            if let Some(path) = &args.plot {
                output::write_atomically(path, |tmp| draw_curve(key, &args.preset, &v.values, &summaries, tmp))?;
            }
            let mut out = std::io::stdout().lock();
            if args.json {
                let mut points = Vec::with_capacity(summaries.len());
                for (x, s) in v.values.iter().zip(&summaries) {
                    let mut j = serde_json::to_value(s)?;
                    j["value"] = serde_json::json!(x);
                    points.push(j);
                }
                writeln!(out, "{}", serde_json::json!({ "vary": key, "points": points }))?;
            } else {
                writeln!(
                    out,
                    "fin {}: {key} from {} to {} ({} points)\n",
                    args.preset,
                    fmt_num(v.values[0]),
                    fmt_num(v.values[v.values.len() - 1]),
                    v.values.len()
                )?;
                writeln!(
                    out,
                    "{:>12} {:>14} {:>11} {:>14} {:>12} {:>14} {:>14}",
                    key, "amplitude 1/m", "phase deg", "max |κ̄| 1/m", "tip x ±m", "torque N·m", "power W"
                )?;
                for (x, s) in v.values.iter().zip(&summaries) {
                    writeln!(
                        out,
                        "{:>12.6} {:>14.6} {:>11.3} {:>14.6} {:>12.6} {:>14.6e} {:>14.6e}",
                        x,
                        s.curvature.amplitude,
                        s.curvature.phase.to_degrees(),
                        s.curvature.max,
                        s.tip.excursion,
                        s.shaft_torque,
                        s.power
                    )?;
                }
            }
        }
    }
    Ok(())
}

fn response_table(s: &FinSummary, preset: &str) -> String {
    let p = &s.params;
    let mut t = format!("fin {preset}:");
    for (q, v) in FIN_PARAMETERS.iter().zip(p.values()) {
        t.push_str(&format!(" {}={}", q.name, fmt_num(v)));
    }
    let c = &s.curvature;
    t.push_str(&format!(
        "\n\nEI = {:.6e} N·m², fin mass μ = {:.6e} kg/m, virtual mass m = {:.6e} kg/m\n\
         natural frequencies in still water (shaft held): {:.6} Hz, {:.6} Hz\n\n\
         the periodic response at {} Hz (the body held):\n\
         mean curvature κ̄ = α(L)/L     bias {:+.6} 1/m, amplitude {:.6} 1/m, phase {:+.3}° to θ, max |κ̄| {:.6} 1/m\n\
         tip, lateral                 from {:+.6} to {:+.6} m (excursion ±{:.6} m)\n\
         shaft torque                 amplitude {:.6e} N·m, max |T| {:.6e} N·m\n\
         mean power                   {:.6e} W in at the shaft, {:.6e} W out to drag and damping\n",
        s.ei,
        s.mu,
        s.m,
        s.natural_hz[0],
        s.natural_hz[1],
        fmt_num(p.f),
        c.bias,
        c.amplitude,
        c.phase.to_degrees(),
        c.max,
        s.tip.x_min,
        s.tip.x_max,
        s.tip.excursion,
        s.shaft_torque,
        s.shaft_torque_max,
        s.power,
        s.dissipation
    ));
    t
}

/// The points along the fin in the shape file and the snapshots.
const SHAPE_POINTS: usize = 41;

fn write_shape(r: &FinResponse, path: &std::path::Path) -> anyhow::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "t,s,x,z,alpha")?;
    for (i, t) in r.time.iter().enumerate() {
        for [s, x, z, a] in r.shape(i, SHAPE_POINTS) {
            writeln!(w, "{t},{s},{x},{z},{a}")?;
        }
    }
    w.flush()?;
    Ok(())
}

fn write_curve(key: &str, values: &[f64], curve: &[FinSummary], path: &std::path::Path) -> anyhow::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        w,
        "{key},curvature_bias,curvature_amplitude,curvature_phase,curvature_max,tip_excursion,shaft_torque,power"
    )?;
    for (x, s) in values.iter().zip(curve) {
        let c = &s.curvature;
        writeln!(
            w,
            "{x},{},{},{},{},{},{},{}",
            c.bias, c.amplitude, c.phase, c.max, s.tip.excursion, s.shaft_torque, s.power
        )?;
    }
    w.flush()?;
    Ok(())
}

fn draw_snapshots(r: &FinResponse, preset: &str, path: &std::path::Path) -> anyhow::Result<()> {
    let m = r.time.len();
    let shots = 8.min(m);
    let curves = (0..shots)
        .map(|k| {
            let i = k * m / shots;
            let pts = r.shape(i, SHAPE_POINTS).iter().map(|[_, x, z, _]| (100.0 * x, 100.0 * z)).collect();
            Curve { label: format!("t = {:.3} T", r.time[i] * r.params.f), colour: k, points: pts }
        })
        .collect();
    let fig = Panels {
        title: format!("fin {preset} at {} Hz over one beat (body held)", fmt_num(r.params.f)),
        x_label: "lateral x [cm]".into(),
        x_log: false,
        markers: vec![],
        panels: vec![Panel { y_label: "along the body z [cm]".into(), log: false, curves }],
    };
    plot::draw_panels(&fig, path).map_err(|e| anyhow::anyhow!(e))
}

fn draw_curve(
    key: &str,
    preset: &str,
    values: &[f64],
    curve: &[FinSummary],
    path: &std::path::Path,
) -> anyhow::Result<()> {
    let pts = |f: &dyn Fn(&FinSummary) -> f64| values.iter().zip(curve).map(|(x, s)| (*x, f(s))).collect::<Vec<_>>();
    let markers =
        if key == "f" { vec![(curve[0].resonance_hz, "first natural frequency".to_string())] } else { vec![] };
    let fig = Panels {
        title: format!("fin {preset}: the mean curvature's response against {key}"),
        x_label: format!("{key} [{}]", FIN_PARAMETERS.iter().find(|p| p.name == key).map_or("", |p| p.unit)),
        x_log: false,
        markers,
        panels: vec![
            Panel {
                y_label: "curvature [1/m]".into(),
                log: false,
                curves: vec![
                    Curve { label: "amplitude".into(), colour: 0, points: pts(&|s| s.curvature.amplitude) },
                    Curve { label: "max |κ̄|".into(), colour: 1, points: pts(&|s| s.curvature.max) },
                ],
            },
            Panel {
                y_label: "phase to θ [deg]".into(),
                log: false,
                curves: vec![Curve {
                    label: "phase".into(),
                    colour: 0,
                    points: pts(&|s| s.curvature.phase.to_degrees()),
                }],
            },
        ],
    };
    plot::draw_panels(&fig, path).map_err(|e| anyhow::anyhow!(e))
}

/// The fin presets, for `fishturn presets`.
pub fn presets(out: &mut impl Write) -> std::io::Result<()> {
    for p in FIN_PRESETS {
        let vals: Vec<String> =
            FIN_PARAMETERS.iter().zip(p.values).map(|(q, v)| format!("{}={}", q.name, fmt_num(v))).collect();
        writeln!(out, "{:<10} {:<12} {}", "fin", p.name, p.description)?;
        writeln!(out, "{:<23} {}", "", vals.join(" "))?;
    }
    Ok(())
}
