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

mod fin;
mod free_fin;

/// Arguments of `paper`.
#[derive(Args, Debug)]
pub struct PaperArgs {
    /// Directory for the figures, tables and summary (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: std::path::PathBuf,
    /// Write only the study of the free-swimming fin (the cost of the anchored-fin
    /// assumption at the Fig. 11 and 12 settings; minutes): fin_free.csv, .md, .svg.
    #[arg(long)]
    pub free_fin: bool,
    /// Draw the figure of the paper's observations (i)–(iii) on the flexible fin to
    /// FILE.svg or FILE.png instead of DIR/fin_observations.svg.
    #[arg(long, value_name = "FILE", conflicts_with = "free_fin")]
    pub plot: Option<std::path::PathBuf>,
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
    let varies = vec![Vary { key: s.vary.into(), index, start, step, count, values: None }];
    let mut out = sweep::Collected::default();
    sweep::run(&fishturn::Model::paper(g), &base, &varies, &mut out)?;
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

/// Forward-swimming points of each branch, and the main branch (the one with the
/// most turns a fish can settle into: forward, stable, valid).
fn forward(rows: &[Row]) -> (BTreeMap<usize, Curve>, Option<usize>) {
    let mut by: BTreeMap<usize, Curve> = BTreeMap::new();
    let mut settles: BTreeMap<usize, usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.turn.physical) {
        if let (Some(rad), Some(t1)) = (r.turn.radius, r.turn.period) {
            by.entry(r.branch).or_default().push((r.x, rad.abs(), t1));
            *settles.entry(r.branch).or_default() += usize::from(r.turn.settles());
        }
    }
    let main = by.iter().max_by_key(|(id, v)| (settles[*id], v.len(), std::cmp::Reverse(**id))).map(|(id, _)| *id);
    (by, main)
}

/// One line per branch with forward turns faster than the beat (outside the
/// averaged model): where, how fast, and its stability.
fn outside(out: &mut String, rows: &[Row], x_label: &str, x_scale: f64) {
    let mut by: BTreeMap<usize, (f64, f64, f64, Vec<&'static str>)> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.turn.physical && r.turn.valid == Some(false)) {
        let e = by.entry(r.branch).or_insert((f64::INFINITY, f64::NEG_INFINITY, 0.0, Vec::new()));
        e.0 = e.0.min(r.x);
        e.1 = e.1.max(r.x);
        e.2 = r.turn.beat_ratio.map_or(e.2, |b| e.2.max(b));
        let st = r.turn.stability.as_str();
        if !e.3.contains(&st) {
            e.3.push(st);
        }
    }
    for (id, (lo, hi, ratio, st)) in by {
        let _ = writeln!(
            out,
            "  Outside the averaged model: forward branch {id} ({}) turns faster than the tail beats (|ω1|/ω0 up to \
             {ratio:.1} > {}) for {x_label} = {:.3}…{:.3}; not a turn a fish settles into.",
            st.join(", "),
            fishturn::turns::MAX_BEAT_RATIO,
            lo * x_scale,
            hi * x_scale
        );
    }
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
pub fn run(args: &PaperArgs) -> anyhow::Result<()> {
    let dir = args.out.as_path();
    if args.free_fin {
        return free_fin::run(dir);
    }
    if let Some(p) = &args.plot {
        output::check_figure_path("--plot", p)?;
    }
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
        write_csv(
            &dir.join(format!("{}.csv", s.file)),
            &sweep::csv_header(&varies, false),
            rows.iter().map(sweep::csv_line),
        )?;
        let fig = Figure {
            title: s.title.into(),
            x_label: s.x_label.into(),
            x_scale: s.x_scale,
            rows: &rows,
            folds: &folds,
            labels: BTreeMap::new(),
            bands: &[],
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
        outside(&mut summary, &rows, s.x_label, s.x_scale);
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
        bands: &[],
    };
    output::write_atomically(&dir.join("comparison.svg"), |tmp| plot::draw(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?;
    let _ = writeln!(
        summary,
        "- Rigid vs curvature (section III, comparable bias κb L/2 = θb, amplitudes 10° and κ0 L/2 = 10°): the curvature tail \
         turns with the smaller radius at {smaller_r} of {n} bias values and with the shorter period at {smaller_t} of {n}."
    );
    averaging_study(dir, &mut summary)?;
    periodic_study(dir, &mut summary)?;
    for (file, preset, fig) in [("planar_fig4", "tan2010-sim", "Fig. 4"), ("planar_fig8", "tan2010-exp", "Fig. 8")] {
        planar_study(dir, file, preset, fig, &mut summary)?;
    }
    fin::studies(dir, &mut summary, args.plot.as_deref())?;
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

/// The body of the averaging study: the paper gives none; a robot of the
/// tan2010-sim tail's size (body 0.2 m long, 0.3 kg).
const STUDY_BODY: fishturn::simulate::Body = fishturn::simulate::Body { mass: 0.3, inertia: 1e-3 };

/// Simulated cycle means against the averaged roots, over the bias of Fig. 4.
fn averaging_study(dir: &Path, summary: &mut String) -> anyhow::Result<()> {
    use fishturn::simulate::{simulate, Drag, Options};
    use rayon::prelude::*;
    let g = gait::find("rigid")?;
    let base = point(g, "tan2010-sim", &[])?;
    let (ib, f) = (g.index("theta_b").context("theta_b")?, base[g.index("f").context("f")?]);
    let thetas: Vec<f64> = (1..=20).map(|k| 2.0 * k as f64 * DEG).collect();
    let results: Vec<anyhow::Result<(f64, fishturn::turns::Turn, fishturn::simulate::Summary)>> = thetas
        .par_iter()
        .map(|&theta| {
            let mut v = base.clone();
            v[ib] = theta;
            let report = fishturn::turns::gait_turns(g, &v)?;
            let root = *report.roots.first().filter(|r| r.settles()).context("no stable forward turn")?;
            // from the steady turn, long enough to settle (the body relaxes in ~100 beats)
            let opts = Options {
                body: STUDY_BODY,
                initial: (root.v, root.omega1),
                duration: 600.0 / f,
                sample: 600.0 / f,
                drag: Drag::Abs,
                tolerance: fishturn::simulate::DEFAULT_TOLERANCE,
                sideslip: None,
            };
            let sim = simulate(g, &v, &opts).map_err(|e| anyhow::anyhow!(e))?;
            Ok((theta, root, sim.summary))
        })
        .collect();
    let mut lines = Vec::new();
    let mut rows = Vec::new();
    let (mut worst_r, mut worst_t) = ((0.0f64, 0.0), (0.0f64, 0.0));
    let mut unsettled = 0;
    for r in results {
        let (theta, root, s) = r?;
        let (Some(r_avg), Some(t_avg), Some(r_sim), Some(t_sim)) = (root.radius, root.period, s.radius, s.period)
        else {
            continue;
        };
        let (dr, dt) = ((r_sim - r_avg) / r_avg, (t_sim - t_avg) / t_avg);
        if dr.abs() > worst_r.0.abs() {
            worst_r = (dr, theta);
        }
        if dt.abs() > worst_t.0.abs() {
            worst_t = (dt, theta);
        }
        unsettled += usize::from(!s.settled);
        lines.push(format!(
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{}",
            theta, r_avg, t_avg, r_sim, t_sim, dr, dt, s.pp_omega1, s.pp_v, s.settled
        ));
        rows.push(comparison_row(theta, 0, r_avg.abs(), t_avg));
        rows.push(comparison_row(theta, 1, r_sim.abs(), t_sim));
    }
    write_csv(
        &dir.join("averaging.csv"),
        "theta_b,R_averaged,T1_averaged,R_simulated,T1_simulated,rel_R,rel_T1,pp_omega1,pp_v,settled",
        lines.into_iter(),
    )?;
    let labels = BTreeMap::from([
        (0, "averaged model (steady root)".to_string()),
        (1, format!("simulated cycle means (M = {} kg, J = {} kg·m²)", STUDY_BODY.mass, STUDY_BODY.inertia)),
    ]);
    let fig = Figure {
        title: "Averaging study: rigid tail (tan2010-sim), averaged root vs time-domain simulation".into(),
        x_label: "bias θb [deg]".into(),
        x_scale: 1.0 / DEG,
        rows: &rows,
        folds: &[],
        labels,
        bands: &[],
    };
    output::write_atomically(&dir.join("averaging.svg"), |tmp| plot::draw(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?;
    let _ = writeln!(
        summary,
        "- Averaging study (rigid tail, tan2010-sim, body M = {} kg, J = {} kg·m², simulated 600 beats from each steady \
         turn, `fishturn simulate`): the simulated cycle-mean turn differs from the averaged root by up to {:+.2} % in R \
         (at θb = {:.0}°) and {:+.2} % in T1 (at θb = {:.0}°); {}. The difference is the averaging alone (same forces, \
         same body model) and shrinks in proportion to 1/M (docs/simulation.md).",
        STUDY_BODY.mass,
        STUDY_BODY.inertia,
        100.0 * worst_r.0,
        worst_r.1 / DEG,
        100.0 * worst_t.0,
        worst_t.1 / DEG,
        if unsettled == 0 {
            "every run settled (cycle means changing by < 1e-6 per beat)".to_string()
        } else {
            format!("{unsettled} runs had not settled to 1e-6 per beat")
        }
    );
    Ok(())
}

/// Mass ratios of the periodic study: the body's surge mass over the tail's
/// virtual mass `m·L`, from 0.5 to 1000, logarithmically (33 per 10³: ten a decade).
fn mass_ratios() -> Vec<f64> {
    (0..=33).map(|k| 0.5 * 2000f64.powf(k as f64 / 33.0)).collect()
}

/// Beat frequencies of the periodic study (Hz).
const STUDY_FREQUENCIES: [f64; 6] = [0.5, 1.0, 1.5, 2.0, 3.0, 4.0];

/// Where the paper's model holds: the averaging error of the forward stable turn —
/// the periodic turn of the time-domain model against the averaged root — over the
/// body's mass ratio to the tail's virtual mass and the beat frequency, for the
/// paper's body and the free planar body of the tan2010-exp robot. The body's mass
/// matrix is scaled as a whole (the continuation's λ): J/M is the reference body's.
fn periodic_study(dir: &Path, summary: &mut String) -> anyhow::Result<()> {
    use fishturn::periodic::{Exact, Options, Setup};
    use fishturn::plot::{Curve, Panel, Panels};
    use rayon::prelude::*;
    let g = gait::find("rigid")?;
    let preset = "tan2010-exp";
    let planar = fishturn::Model::planar(g);
    let planar_values = planar.point(preset, None)?;
    let n = g.parameters.len();
    let spheroid = planar.body_of(&planar_values).context("a planar body")?;
    let p = |k: &str| planar_values[g.index(k).expect("a parameter")];
    let tail_mass = std::f64::consts::PI * p("rho") * p("b") * p("b") / 4.0 * p("L");
    // (body, its reference surge mass, the reference setup)
    struct Case {
        name: &'static str,
        model: fishturn::Model,
        values: Vec<f64>,
        setup: Setup,
        reference: f64,
        markers: Vec<(f64, String)>,
    }
    let paper_body = STUDY_BODY;
    let cases = [
        Case {
            name: "paper",
            model: fishturn::Model::paper(g),
            values: planar_values[..n].to_vec(),
            setup: Setup::new(Some(paper_body)),
            reference: paper_body.mass,
            markers: vec![
                (paper_body.mass / tail_mass, format!("paper body {} kg", paper_body.mass)),
                (spheroid.mass / tail_mass, format!("paper body {:.3} kg (the spheroid's)", spheroid.mass)),
            ],
        },
        Case {
            name: "planar",
            model: planar,
            values: planar_values.clone(),
            setup: Setup::new(None),
            reference: spheroid.mass + spheroid.m_z,
            markers: vec![((spheroid.mass + spheroid.m_z) / tail_mass, "planar body preset".into())],
        },
    ];
    let ratios = mass_ratios();
    let fi = g.index("f").context("f")?;
    /// (mass ratio, λ, f, the periodic turn's (ω1, T1, stability), why none)
    type Point = (f64, f64, f64, Option<(f64, f64, &'static str)>, Option<String>);
    /// (case, f, the averaged root, the points along its branch)
    type Line = (usize, f64, fishturn::turns::Turn, Vec<Point>);
    let jobs: Vec<(usize, f64)> = (0..cases.len()).flat_map(|c| STUDY_FREQUENCIES.map(|f| (c, f))).collect();
    let results: Vec<anyhow::Result<Line>> = jobs
        .par_iter()
        .map(|&(c, f)| {
            let case = &cases[c];
            let mut v = case.values.clone();
            v[fi] = f;
            let report = case.model.turns(&v)?;
            let root = *report.roots.first().filter(|r| r.settles()).context("no stable forward turn")?;
            let exact = Exact::new(&case.model, &v, &case.setup)?;
            // λ = reference mass ratio / mass ratio, increasing: the lightest body last
            let reference = case.reference / tail_mass;
            let lambdas: Vec<f64> = ratios.iter().rev().map(|mu| reference / mu).collect();
            let (turns, failure) = exact.along(&root, 0, &lambdas, &Options::default());
            let points = lambdas
                .iter()
                .enumerate()
                .map(|(k, &l)| {
                    let mu = reference / l;
                    let got = turns.get(k).map(|t| (t.omega1, t.period.unwrap_or(f64::NAN), t.stability.as_str()));
                    let reason = if got.is_none() { failure.map(|e| e.to_string()) } else { None };
                    (mu, l, f, got, reason)
                })
                .collect();
            Ok((c, f, root, points))
        })
        .collect();
    let mut lines = Vec::new();
    let mut curves: Vec<[Vec<(f64, f64)>; 2]> = vec![Default::default(); cases.len() * STUDY_FREQUENCIES.len()];
    // per body: the largest mass ratio at which some frequency's error exceeds 1 %
    // (or has no periodic turn), and the branches that end before the lightest body
    let mut above: Vec<f64> = vec![0.0; cases.len()];
    let mut ends: Vec<Vec<String>> = vec![Vec::new(); cases.len()];
    // per body, at the preset's own frequency: (mass ratio, Δω1, ΔT1) along the branch
    let f_preset = planar_values[fi];
    let mut at_preset: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(); cases.len()];
    for r in results {
        let (c, f, root, points) = r?;
        let k = c * STUDY_FREQUENCIES.len() + STUDY_FREQUENCIES.iter().position(|x| *x == f).unwrap_or(0);
        let t_avg = root.period.unwrap_or(f64::NAN);
        for (mu, l, _, got, reason) in &points {
            let (dw, dt) =
                got.map_or((f64::NAN, f64::NAN), |(w, t, _)| ((w - root.omega1) / root.omega1, (t - t_avg) / t_avg));
            let num = |x: f64| if x.is_finite() { format!("{x:e}") } else { String::new() };
            lines.push(format!(
                "{},{f:e},{mu:e},{l:e},{:e},{:e},{},{},{},{},{},{}",
                cases[c].name,
                root.omega1,
                t_avg,
                num(got.map_or(f64::NAN, |g| g.0)),
                num(got.map_or(f64::NAN, |g| g.1)),
                num(dw),
                num(dt),
                got.map_or("", |g| g.2),
                reason.clone().unwrap_or_default(),
            ));
            curves[k][0].push((*mu, 100.0 * dw.abs()));
            curves[k][1].push((*mu, 100.0 * dt.abs()));
            if !(dt.abs() <= 0.01 && dw.abs() <= 0.01) {
                above[c] = above[c].max(*mu);
            }
            if f == f_preset {
                at_preset[c].push((*mu, dw, dt));
            }
        }
        if let Some((mu, _, _, _, Some(why))) = points.iter().find(|p| p.3.is_none()) {
            ends[c].push(format!("at {f} Hz below a mass ratio of {mu:.2} ({why})"));
        }
    }
    // the error at a marked body, interpolated in log mass ratio along the preset frequency's branch
    let at = |c: usize, mu: f64| -> Option<(f64, f64)> {
        let pts = &at_preset[c];
        let w = pts.windows(2).find(|w| (w[0].0 - mu) * (w[1].0 - mu) <= 0.0)?;
        let s = (mu.ln() - w[0].0.ln()) / (w[1].0.ln() - w[0].0.ln());
        Some((w[0].1 + s * (w[1].1 - w[0].1), w[0].2 + s * (w[1].2 - w[0].2)))
    };
    let pct = |x: f64| format!("{:+.1} %", 100.0 * x);
    let marked = |c: usize| -> String {
        cases[c]
            .markers
            .iter()
            .filter_map(|(mu, name)| {
                at(c, *mu).map(|(dw, dt)| format!("{name} (mass ratio {mu:.1}): ω1 {}, T1 {}", pct(dw), pct(dt)))
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    write_csv(
        &dir.join("periodic.csv"),
        "body,f,mass_ratio,lambda,omega1_averaged,T1_averaged,omega1_periodic,T1_periodic,rel_omega1,rel_T1,stability,reason",
        lines.into_iter(),
    )?;
    let mut panels = Vec::new();
    for (c, case) in cases.iter().enumerate() {
        for (q, name) in [(1usize, "T1"), (0, "ω1")] {
            let curves = STUDY_FREQUENCIES
                .iter()
                .enumerate()
                .map(|(i, f)| {
                    let mut pts = curves[c * STUDY_FREQUENCIES.len() + i][q].clone();
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    Curve { label: format!("{f} Hz"), colour: i, points: pts }
                })
                .collect();
            panels.push(Panel { y_label: format!("{} body: |Δ{name}| [%]", case.name), log: true, curves });
        }
    }
    let markers: Vec<(f64, String)> = cases.iter().flat_map(|c| c.markers.clone()).collect();
    let fig = Panels {
        title: format!(
            "Where the averages hold: periodic vs averaged forward turn, rigid tail ({preset}), against the body's mass"
        ),
        x_label: "mass ratio: body surge mass / tail's virtual mass m·L".into(),
        x_log: true,
        markers,
        panels,
    };
    output::write_atomically(&dir.join("periodic.svg"), |tmp| {
        plot::draw_panels(&fig, tmp).map_err(|e| anyhow::anyhow!(e))
    })?;
    let _ = writeln!(
        summary,
        "- Where the averages hold (rigid tail, {preset}; the forward stable turn's periodic turn against its averaged \
         root, `roots --periodic`; mass ratio = the body's surge mass over the tail's virtual mass m·L = {:.4} kg, the \
         body's mass matrix scaled as a whole; `periodic.csv`, `periodic.svg`, docs/periodic.md). The error falls like \
         1/mass ratio. The paper's body (J/M = {:.2e} m²): within 1 % in ω1 and T1 at every frequency from 0.5 to 4 Hz \
         above a mass ratio of {:.0}; at {f_preset} Hz: {}. The planar body (its preset's J/M and added masses): within 1 % \
         above {:.0}; at {f_preset} Hz: {}.{}",
        tail_mass,
        paper_body.inertia / paper_body.mass,
        above[0],
        marked(0),
        above[1],
        marked(1),
        if ends.iter().all(Vec::is_empty) {
            String::new()
        } else {
            format!(
                " Branches that end before the lightest body: {}.",
                ends.iter()
                    .zip(&cases)
                    .filter(|(e, _)| !e.is_empty())
                    .map(|(e, c)| format!("{} body {}", c.name, e.join(", ")))
                    .collect::<Vec<_>>()
                    .join("; ")
            )
        }
    );
    Ok(())
}

/// The turn a fish settles into (forward, stable, valid), if any.
fn settling(report: &fishturn::turns::Report) -> Option<fishturn::turns::Turn> {
    report.roots.iter().find(|t| t.settles()).copied()
}

/// The study of `fig` (rigid tail at `preset`, bias 0.5°–40°) with the free
/// planar body of the preset's body beside the paper's: R, T1 and the drift
/// angle β of the turn each settles into.
fn planar_study(dir: &Path, file: &str, preset: &str, fig: &str, summary: &mut String) -> anyhow::Result<()> {
    use fishturn::plot::{Curve, Panel, Panels};
    use rayon::prelude::*;
    let g = gait::find("rigid")?;
    let (paper, planar) = (fishturn::Model::paper(g), fishturn::Model::planar(g));
    let values = planar.point(preset, None)?;
    let ib = g.index("theta_b").context("theta_b")?;
    let thetas: Vec<f64> = (1..=80).map(|k| 0.5 * k as f64 * DEG).collect();
    type Pair = (f64, Option<fishturn::turns::Turn>, Option<fishturn::turns::Turn>);
    let results: Vec<anyhow::Result<Pair>> = thetas
        .par_iter()
        .map(|&theta| {
            let mut v = values.clone();
            v[ib] = theta;
            let a = paper.turns(planar.gait_values(&v))?;
            let b = planar.turns(&v)?;
            anyhow::ensure!(a.certified && b.certified, "θb = {:.1}°: roots not certified", theta / DEG);
            Ok((theta, settling(&a), settling(&b)))
        })
        .collect();
    let pairs: Vec<Pair> = results.into_iter().collect::<anyhow::Result<_>>()?;
    let num = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x:e}"));
    let lines = pairs.iter().map(|(theta, a, b)| {
        let p = b.and_then(|t| t.planar);
        format!(
            "{theta:e},{},{},{},{},{},{},{}",
            num(a.and_then(|t| t.radius)),
            num(a.and_then(|t| t.period)),
            num(b.and_then(|t| t.radius)),
            num(b.and_then(|t| t.period)),
            num(p.map(|p| p.u)),
            num(p.map(|p| p.beta)),
            num(b.map(|t| t.v)),
        )
    });
    write_csv(
        &dir.join(format!("{file}.csv")),
        "theta_b,R_paper,T1_paper,R_planar,T1_planar,u_planar,beta_planar,v_planar",
        lines,
    )?;
    let body = planar.body_of(&values).context("a planar body")?;
    let body_text = format!(
        "body preset {preset}: M = {:.4} kg, m_x = {:.4} kg, m_z = {:.4} kg, S_lat = {:.2e} m², C_lat = {}, C_L = {:.3}",
        body.mass, body.m_x, body.m_z, body.s_lat, body.c_lat, body.c_l
    );
    let curve = |label: &str, colour: usize, f: &dyn Fn(&Pair) -> Option<f64>| Curve {
        label: label.into(),
        colour,
        points: pairs.iter().map(|p| (p.0 / DEG, f(p).unwrap_or(f64::NAN))).collect(),
    };
    let figure = Panels {
        title: format!("{fig} with the free planar body: rigid tail, {preset}"),
        x_label: "bias θb [deg]".into(),
        x_log: false,
        markers: Vec::new(),
        panels: vec![
            Panel {
                y_label: "turning radius |R| [m]".into(),
                log: true,
                curves: vec![
                    curve("paper's model (no sideslip)", 0, &|p| p.1.and_then(|t| t.radius).map(f64::abs)),
                    curve("free planar body", 1, &|p| p.2.and_then(|t| t.radius).map(f64::abs)),
                ],
            },
            Panel {
                y_label: "turning period T1 [s]".into(),
                log: true,
                curves: vec![
                    curve("paper's model (no sideslip)", 0, &|p| p.1.and_then(|t| t.period)),
                    curve("free planar body", 1, &|p| p.2.and_then(|t| t.period)),
                ],
            },
            Panel {
                y_label: "drift angle β [deg]".into(),
                log: false,
                curves: vec![curve("free planar body", 1, &|p| p.2.and_then(|t| t.planar).map(|q| q.beta / DEG))],
            },
        ],
    };
    let svg = dir.join(format!("{file}.svg"));
    output::write_atomically(&svg, |tmp| plot::draw_panels(&figure, tmp).map_err(|e| anyhow::anyhow!(e)))?;
    let _ = writeln!(
        summary,
        "- {fig} with the free planar body ({body_text}; every body value an estimate, `fishturn presets`): the turn each \
         settles into, paper's model vs planar body:"
    );
    for deg in [10.0, 20.0, 30.0, 40.0] {
        let Some((_, a, b)) = pairs.iter().find(|p| (p.0 / DEG - deg).abs() < 1e-9) else { continue };
        let show = |t: &Option<fishturn::turns::Turn>| {
            t.and_then(|t| Some((t.radius?, t.period?)))
                .map_or("no settling turn".to_string(), |(r, t1)| format!("R = {r:.3} m, T1 = {t1:.1} s"))
        };
        let beta = b.and_then(|t| t.planar).map_or(String::new(), |p| format!(", β = {:.1}°", p.beta / DEG));
        let _ = writeln!(summary, "  θb = {deg:.0}°: paper {}; planar {}{beta}.", show(a), show(b));
    }
    let missing = pairs.iter().filter(|p| p.1.is_some() && p.2.is_none()).count();
    if missing > 0 {
        let _ = writeln!(
            summary,
            "  At {missing} of {} bias values the paper's model settles into a turn and the planar body into none.",
            pairs.len()
        );
    }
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
            beat_ratio: None,
            valid: None,
            cluster: None,
            planar: None,
        },
        event: None,
        certified: true,
    }
}
