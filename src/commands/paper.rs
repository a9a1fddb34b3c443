//! `fishturn paper`: the studies of Tan et al. as figures, tables and a summary.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use anyhow::Context;
use clap::Args;
use fishturn::gait::{self, GaitSpec};
use fishturn::plot::{self, Figure};
use fishturn::sweep::{self, Row, Vary};

use super::output;

/// Arguments of `paper`.
#[derive(Args, Debug)]
pub struct PaperArgs {
    /// Directory for the figures, tables and summary (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: std::path::PathBuf,
}

const DEG: f64 = std::f64::consts::PI / 180.0;

struct Study {
    file: &'static str,
    title: &'static str,
    gait: &'static str,
    preset: &'static str,
    set: Vec<(&'static str, f64)>,
    vary: &'static str,
    /// (start, step, count)
    values: (f64, f64, usize),
    x_label: &'static str,
    x_scale: f64,
}

fn steps(start: f64, stop: f64, step: f64) -> (f64, f64, usize) {
    (start, step, ((stop - start) / step + 1e-9).floor() as usize + 1)
}

fn point(g: &GaitSpec, preset: &str, set: &[(&str, f64)]) -> anyhow::Result<Vec<f64>> {
    let mut v = g.preset(preset)?;
    for (k, x) in set {
        v[g.index(k).with_context(|| format!("gait {} has no parameter {k}", g.name))?] = *x;
    }
    Ok(v)
}

fn run_study(s: &Study) -> anyhow::Result<(Vec<Vary>, sweep::Collected)> {
    let g = gait::find(s.gait)?;
    let base = point(g, s.preset, &s.set)?;
    let index = g.index(s.vary).context("swept parameter")?;
    let (start, step, count) = s.values;
    let varies = vec![Vary { key: s.vary.into(), index, start, step, count }];
    let mut out = sweep::Collected::default();
    sweep::run(g, &base, &varies, &mut out)?;
    Ok((varies, out))
}

fn write_csv(path: &Path, header: &str, lines: impl Iterator<Item = String>) -> anyhow::Result<()> {
    let mut sink = output::Sink::open(Some(path))?;
    writeln!(sink, "{header}")?;
    for l in lines {
        writeln!(sink, "{l}")?;
    }
    sink.commit()
}

/// Points `(x, |R|, T1)` of a branch.
type Curve = Vec<(f64, f64, f64)>;

/// Forward-swimming points of each branch, and the main branch (the longest).
fn forward(rows: &[Row]) -> (BTreeMap<usize, Curve>, Option<usize>) {
    let mut by: BTreeMap<usize, Curve> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.turn.physical) {
        if let (Some(rad), Some(t1)) = (r.turn.radius, r.turn.period) {
            by.entry(r.branch).or_default().push((r.x, rad.abs(), t1));
        }
    }
    let main = by.iter().max_by_key(|(id, v)| (v.len(), std::cmp::Reverse(**id))).map(|(id, _)| *id);
    (by, main)
}

fn describe(out: &mut String, name: &str, x_label: &str, x_scale: f64, fw: &[(f64, f64, f64)]) {
    if fw.is_empty() {
        let _ = writeln!(out, "- {name}: no forward-swimming turn in the range.");
        return;
    }
    let decreasing_r = fw.windows(2).all(|w| w[1].1 < w[0].1);
    let (imin, tmin) = fw.iter().enumerate().min_by(|a, b| a.1 .2.total_cmp(&b.1 .2)).map(|(i, p)| (i, p.2)).unwrap();
    let (first, last) = (fw[0], fw[fw.len() - 1]);
    let _ = writeln!(
        out,
        "- {name}: |R| goes from {:.3} m to {:.3} m ({}) and T1 from {:.2} s to {:.2} s over {x_label} = {:.3}…{:.3}; \
         T1 is smallest ({:.2} s) at {x_label} = {:.3}{}.",
        first.1,
        last.1,
        if decreasing_r { "decreasing throughout" } else { "not monotonic" },
        first.2,
        last.2,
        first.0 * x_scale,
        last.0 * x_scale,
        tmin,
        fw[imin].0 * x_scale,
        if imin == fw.len() - 1 || imin == 0 {
            ", the end of the range: no interior optimum"
        } else {
            ", inside the range"
        }
    );
}

/// Run every study into `dir`.
pub fn run(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("--out {}: cannot create the directory", dir.display()))?;
    let bias = steps(0.0, 40.0 * DEG, 0.5 * DEG);
    let l = 0.08;
    let studies = vec![
        Study {
            file: "fig4",
            title: "Fig. 4: rigid tail, 1 Hz, amplitude 10°",
            gait: "rigid",
            preset: "tan2010-sim",
            set: vec![],
            vary: "theta_b",
            values: bias,
            x_label: "bias θb [deg]",
            x_scale: 1.0 / DEG,
        },
        Study {
            file: "fig5",
            title: "Fig. 5: uniform curvature, 1 Hz, κ0 = 4.36 1/m",
            gait: "curvature",
            preset: "tan2010-sim",
            set: vec![],
            vary: "kappa_b",
            values: (2.0 * bias.0 / l, 2.0 * bias.1 / l, bias.2),
            x_label: "bias curvature κb [1/m]",
            x_scale: 1.0,
        },
        Study {
            file: "fig8",
            title: "Fig. 8: robot (tan2010-exp), 2 Hz, amplitude 22.5°",
            gait: "rigid",
            preset: "tan2010-exp",
            set: vec![],
            vary: "theta_b",
            values: bias,
            x_label: "bias θb [deg]",
            x_scale: 1.0 / DEG,
        },
        Study {
            file: "fig9",
            title: "Fig. 9: robot (tan2010-exp), bias 20°, amplitude 22.5°",
            gait: "rigid",
            preset: "tan2010-exp",
            set: vec![],
            vary: "f",
            values: steps(0.5, 3.0, 0.05),
            x_label: "tail beat frequency f [Hz]",
            x_scale: 1.0,
        },
    ];
    let mut summary = String::from(
        "# fishturn paper: the studies of Tan et al.\n\nGenerated by `fishturn paper`. Each study has a CSV (every real root at every point, with \
         branch ids) and an SVG (|R| and T1 against the swept parameter; forward-swimming branches in blue, folds as red crosses).\n\n## Findings\n\n",
    );
    let mut forwards = BTreeMap::new();
    for s in &studies {
        let (varies, sweep::Collected { rows, folds, uncertified }) = run_study(s)?;
        write_csv(&dir.join(format!("{}.csv", s.file)), &sweep::csv_header(&varies), rows.iter().map(sweep::csv_line))?;
        let fig = Figure {
            title: s.title.into(),
            x_label: s.x_label.into(),
            x_scale: s.x_scale,
            rows: &rows,
            folds: &folds,
            labels: BTreeMap::new(),
        };
        let svg = dir.join(format!("{}.svg", s.file));
        output::write_atomically(&svg, |tmp| plot::draw(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?;
        let (branches, main) = forward(&rows);
        let empty = Vec::new();
        let fw = main.map_or(&empty, |m| &branches[&m]).clone();
        describe(&mut summary, s.title, s.x_label, s.x_scale, &fw);
        for (id, pts) in &branches {
            if Some(*id) != main && pts.len() >= 2 {
                let _ = writeln!(
                    summary,
                    "  A second forward-swimming branch ({id}) exists for {} = {:.3}…{:.3}: |R| {:.3}…{:.3} m, T1 {:.3}…{:.3} s.",
                    s.x_label,
                    pts[0].0 * s.x_scale,
                    pts[pts.len() - 1].0 * s.x_scale,
                    pts[0].1,
                    pts[pts.len() - 1].1,
                    pts[0].2,
                    pts[pts.len() - 1].2
                );
            }
        }
        if !folds.is_empty() {
            let _ = writeln!(
                summary,
                "  Folds (a pair of roots appears or vanishes): {}.",
                folds
                    .iter()
                    .map(|f| format!("branch {} {} near {:.3}", f.branch, f.kind, f.at * s.x_scale))
                    .collect::<Vec<_>>()
                    .join("; ")
            );
        }
        let _ = match uncertified.as_slice() {
            [] => writeln!(summary, "  Every point's roots are certified complete."),
            [(x, _), ..] => writeln!(
                summary,
                "  The roots of {} points are not certified complete (every root listed is verified; one may be \
                 missing), the first at {} = {:.3}.",
                uncertified.len(),
                s.x_label,
                x * s.x_scale
            ),
        };
        forwards.insert(s.file, fw);
    }
    // section III comparison: rigid θb against curvature with chord angle κb L/2 = θb
    let (rig, cur) = (&forwards["fig4"], &forwards["fig5"]);
    let mut lines = Vec::new();
    let mut rows = Vec::new();
    let (mut smaller_r, mut smaller_t, mut n) = (0, 0, 0);
    for (a, b) in rig.iter().zip(cur.iter()) {
        let theta = a.0;
        lines.push(format!("{:e},{:e},{:e},{:e},{:e}", theta, a.1, a.2, b.1, b.2));
        n += 1;
        smaller_r += usize::from(b.1 < a.1);
        smaller_t += usize::from(b.2 < a.2);
        for (id, p) in [(0usize, a), (1usize, b)] {
            rows.push(comparison_row(theta, id, p.1, p.2));
        }
    }
    write_csv(&dir.join("comparison.csv"), "theta_b,R_rigid,T1_rigid,R_curvature,T1_curvature", lines.into_iter())?;
    let labels =
        BTreeMap::from([(0, "rigid tail, bias θb".to_string()), (1, "uniform curvature, κb L/2 = θb".to_string())]);
    let fig = Figure {
        title: "Section III: rigid vs uniform-curvature tail at comparable bias".into(),
        x_label: "bias θb (rigid) = κb L/2 (curvature) [deg]".into(),
        x_scale: 1.0 / DEG,
        rows: &rows,
        folds: &[],
        labels,
    };
    output::write_atomically(&dir.join("comparison.svg"), |tmp| plot::draw(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?;
    let _ = writeln!(
        summary,
        "- Rigid vs curvature (section III, comparable bias κb L/2 = θb, amplitudes 10° and κ0 L/2 = 10°): the curvature tail \
         turns with the smaller radius at {smaller_r} of {n} bias values and with the shorter period at {smaller_t} of {n}."
    );
    summary.push_str(
        "\n## Where this differs from the paper\n\nThe paper reports (section III) that the turning period has a minimum at an \
         intermediate bias for both tails. The lines above say where the period computed from the derived coefficients is \
         smallest within 0–40°; an optimum at the end of the range means the model, with the corrected coefficients (see the \
         README's errata), does not show the interior optimum in this range. The paper's curves came from `fsolve` on the \
         printed coefficients, four of which are wrong.\n",
    );
    output::write_atomically(&dir.join("summary.md"), |tmp| std::fs::write(tmp, &summary).context("summary"))?;
    print!("{summary}");
    Ok(())
}

fn comparison_row(theta: f64, id: usize, r: f64, t1: f64) -> Row {
    let omega1 = std::f64::consts::TAU / t1;
    Row {
        x: theta,
        y: None,
        branch: id,
        turn: fishturn::turns::Turn {
            omega1,
            v: omega1 * r,
            radius: Some(r),
            period: Some(t1),
            physical: true,
            direction: fishturn::turns::Direction::TowardBias,
            stability: fishturn::turns::Stability::Stable,
            residual: 0.0,
            crossing: 1.0,
        },
        event: None,
        certified: true,
    }
}
