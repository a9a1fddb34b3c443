//! The cost of the anchored-fin assumption (docs/fin.md, "The free-swimming fin"):
//! at the settings of Figs. 11 and 12, the periodic turn of the tan2010-exp robot's
//! free planar body with the film fin integrated as a dynamic body of its own
//! (`fishturn::fin_swim`, Newton on the beat map), beside the same body's periodic
//! turn with the fin's shape prescribed from the held body (the gait `fin`, as the
//! averaging study has it) and with the rigid foil; and the free fin's periodic
//! turn with Lighthill's loads on the fin ([`fin_swim::FinLoads`]), the
//! convective terms' cost. Written by
//! `fishturn paper --free-fin --out DIR`: each point is a few seconds, so the
//! study is its own (docs/figures/regenerate.sh; checked in the exhaustive tier).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use fishturn::fin_swim::{self, FreeTurn};
use fishturn::gait;
use fishturn::periodic::{Exact, Options, Setup};
use fishturn::plot::{Curve, Panel, Panels};
use fishturn::simulate::{self, Body, Drag, Sideslip};
use fishturn::Model;
use rayon::prelude::*;

use super::{output, write_csv, DEG};

const PRESET: &str = "tan2010-exp";

/// A turn's (R, T1).
type Pair = Option<(f64, f64)>;

/// One point of a setting: the rigid foil's and the anchored film's periodic
/// turns, the free film's periodic turn, and the free film's with Lighthill's
/// loads on the fin ([`fin_swim::FinLoads::Lighthill`]).
struct Point {
    x: f64,
    rigid: Pair,
    anchored: Pair,
    free: Result<FreeTurn, String>,
    lighthill: Result<FreeTurn, String>,
}

/// The gait's planar-body values at the preset with `set` changed.
fn values(model: &Model, set: &[(&str, f64)]) -> anyhow::Result<Vec<f64>> {
    let mut v = model.point(PRESET, None)?;
    for (k, x) in set {
        v[model.gait.index(k).with_context(|| format!("{}: no {k}", model.gait.name))?] = *x;
    }
    model.check_shape(&v).map_err(|e| anyhow::anyhow!("{set:?}: {e}"))?;
    Ok(v)
}

/// The periodic turn of the averaged root the body settles into (its root too).
fn periodic(model: &Model, v: &[f64]) -> anyhow::Result<(Pair, Option<fishturn::turns::Turn>)> {
    let report = model.turns(v)?;
    let Some(i) = report.roots.iter().position(|t| t.settles()) else { return Ok((None, None)) };
    let root = report.roots[i];
    let exact = Exact::new(model, v, &Setup::new(None))?;
    let pair = exact
        .turn(&root, i, &Options::default())
        .ok()
        .map(|p| p.as_turn(&root))
        .and_then(|t| t.settles().then(|| t.radius.zip(t.period)).flatten());
    Ok((pair, Some(root)))
}

fn point(rigid: &Model, film: &Model, set: &[(&str, f64)], x: f64) -> anyhow::Result<Point> {
    let (rigid_pair, _) = periodic(rigid, &values(rigid, set)?)?;
    let v = values(film, set)?;
    let (anchored, root) = periodic(film, &v)?;
    let body = film.body_of(&v).context("the planar body")?;
    let opts = simulate::Options {
        body: Body { mass: body.mass, inertia: body.inertia },
        initial: (0.0, 0.0),
        duration: 1.0,
        sample: 1.0,
        drag: Drag::Abs,
        tolerance: simulate::DEFAULT_TOLERANCE,
        sideslip: Some(Sideslip::of(&body, 0.0)),
    };
    let Some(r) = root else {
        let none = || Err("no averaged root to start from".to_string());
        return Ok(Point { x, rigid: rigid_pair, anchored, free: none(), lighthill: none() });
    };
    let model = fin_swim::FreeFin::new(film.gait_values(&v), &opts).map_err(|e| anyhow::anyhow!("{set:?}: {e}"))?;
    let steps = fin_swim::DEFAULT_STEPS_PER_BEAT;
    let start = (r.v, r.omega1, r.planar.map_or(0.0, |p| p.u));
    let free = fin_swim::periodic_turn_of(model.clone(), start, steps).map_err(|e| e.to_string());
    // Lighthill's loads on the fin, from the strip-loaded free turn where there is one
    let from = free.as_ref().map_or(start, |t| (t.v, t.omega1, t.u.unwrap_or(0.0)));
    let lighthill = fin_swim::periodic_turn_of(model.with_loads(fin_swim::FinLoads::Lighthill), from, steps)
        .map_err(|e| e.to_string());
    Ok(Point { x, rigid: rigid_pair, anchored, free, lighthill })
}

/// Why a free film's point has no forward turn a fish settles into: the turn
/// Newton found instead, or the error.
fn no_turn(t: &Result<FreeTurn, String>) -> String {
    match t {
        Ok(t) => format!(
            "a periodic turn with mean v = {:+.2e} m/s, u = {:+.2e} m/s, ω1 = {:+.4} rad/s ({}): not a forward turn \
             a fish settles into",
            t.v,
            t.u.unwrap_or(0.0),
            t.omega1,
            if t.stable { "stable" } else { "unstable" }
        ),
        Err(e) => e.clone(),
    }
}

fn cell(p: Pair, k: usize) -> String {
    p.map_or(String::new(), |p| format!("{:e}", if k == 0 { p.0 } else { p.1 }))
}

/// The free fin's (R, T1) where it swims forward on a stable periodic turn.
fn free_pair(t: &Result<FreeTurn, String>) -> Pair {
    t.as_ref().ok().filter(|t| t.stable && t.v > 0.0).and_then(|t| t.radius.zip(t.period))
}

/// The free fin's (R, T1) whatever its direction and stability.
fn any_pair(t: &Result<FreeTurn, String>) -> Pair {
    t.as_ref().ok().and_then(|t| t.radius.zip(t.period))
}

fn pct(a: Option<f64>, b: Option<f64>) -> String {
    a.zip(b).map_or("—".to_string(), |(a, b)| format!("{:+.1} %", 100.0 * (a - b) / b))
}

/// The study: `fin_free.csv`, `fin_free.md`, `fin_free.svg` in `dir`.
pub fn run(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("--out {}: cannot create the directory", dir.display()))?;
    let (rigid, film) = (Model::planar(gait::find("rigid")?), Model::planar(gait::find("fin")?));
    let base = [("theta_b", 20.0 * DEG)];
    let fig11: Vec<f64> = (0..5).map(|k| (10.0 + 10.0 * k as f64) * DEG).collect();
    let fig12: Vec<f64> = (1..=6).map(|k| 0.5 * k as f64).collect();
    let jobs: Vec<(&str, f64)> = fig11.iter().map(|&x| ("theta_0", x)).chain(fig12.iter().map(|&x| ("f", x))).collect();
    let points: Vec<Point> = jobs
        .par_iter()
        .map(|&(key, x)| {
            let mut set = base.to_vec();
            if key == "theta_0" {
                set.push(("f", 2.0));
            } else {
                set.push(("theta_0", 22.5 * DEG));
            }
            set.push((key, x));
            point(&rigid, &film, &set, x)
        })
        .collect::<anyhow::Result<_>>()?;
    let (p11, p12) = points.split_at(fig11.len());
    write_csv(
        &dir.join("fin_free.csv"),
        "setting,x,R_rigid_periodic,T1_rigid_periodic,R_film_anchored,T1_film_anchored,R_film_free,T1_film_free,\
         free_v,free_u,free_stable,free_multiplier,free_residual,curvature_bias_free,curvature_amplitude_free,\
         curvature_amplitude_held,free_reason,R_film_free_lighthill,T1_film_free_lighthill,lighthill_v,lighthill_u,\
         lighthill_stable,lighthill_multiplier,curvature_bias_lighthill,curvature_amplitude_lighthill,lighthill_reason",
        [("fig11_theta_0_deg", p11, 1.0 / DEG), ("fig12_f_hz", p12, 1.0)].into_iter().flat_map(|(name, ps, scale)| {
            ps.iter().map(move |p| {
                let (fr, ft) = (any_pair(&p.free).map(|x| x.0), any_pair(&p.free).map(|x| x.1));
                let t = p.free.as_ref().ok();
                let l = p.lighthill.as_ref().ok();
                let opt = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x:e}"));
                format!(
                    "{name},{:e},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    p.x * scale,
                    cell(p.rigid, 0),
                    cell(p.rigid, 1),
                    cell(p.anchored, 0),
                    cell(p.anchored, 1),
                    fr.map_or(String::new(), |x| format!("{x:e}")),
                    ft.map_or(String::new(), |x| format!("{x:e}")),
                    t.map_or(String::new(), |t| format!("{:e}", t.v)),
                    t.and_then(|t| t.u).map_or(String::new(), |u| format!("{u:e}")),
                    t.map_or(String::new(), |t| t.stable.to_string()),
                    t.and_then(|t| t.multipliers.first()).map_or(String::new(), |m| format!("{:e}", m[0].hypot(m[1]))),
                    t.map_or(String::new(), |t| format!("{:e}", t.residual[0])),
                    t.map_or(String::new(), |t| format!("{:e}", t.curvature.bias)),
                    t.map_or(String::new(), |t| format!("{:e}", t.curvature.amplitude)),
                    t.map_or(String::new(), |t| format!("{:e}", t.held_curvature.amplitude)),
                    p.free.as_ref().err().map_or(String::new(), |e| e.replace(',', ";")),
                    opt(any_pair(&p.lighthill).map(|x| x.0)),
                    opt(any_pair(&p.lighthill).map(|x| x.1)),
                    opt(l.map(|t| t.v)),
                    opt(l.and_then(|t| t.u)),
                    l.map_or(String::new(), |t| t.stable.to_string()),
                    opt(l.and_then(|t| t.multipliers.first()).map(|m| m[0].hypot(m[1]))),
                    opt(l.map(|t| t.curvature.bias)),
                    opt(l.map(|t| t.curvature.amplitude)),
                    p.lighthill.as_ref().err().map_or(String::new(), |e| e.replace(',', ";")),
                )
            })
        }),
    )?;
    // the table and what it says
    let mut md = String::from(
        "# The cost of the anchored-fin assumption\n\nThe tan2010-exp robot's free planar body with the film fin \
         (the `film` preset's estimated values), θb = 20°: its exact periodic turn with the fin's shape prescribed \
         from the held body (the gait `fin`, anchored) and with the fin integrated as a body of its own \
         (free, `fishturn::fin_swim`), beside the rigid foil's periodic turn. Written by `fishturn paper --free-fin`; \
         docs/fin.md.\n\n",
    );
    for (title, head, ps, scale) in
        [("Fig. 11 setting (2 Hz)", "θ0 [deg]", p11, 1.0 / DEG), ("Fig. 12 setting (θ0 = 22.5°)", "f [Hz]", p12, 1.0)]
    {
        let _ = writeln!(
            md,
            "## {title}\n\n| {head} | rigid T1 [s] | anchored film T1 [s] | free film T1 [s] | free vs anchored T1 | \
             rigid R [m] | anchored film R [m] | free film R [m] | free vs anchored R | free film's curvature bias \
             [1/m] |\n|---|---|---|---|---|---|---|---|---|---|"
        );
        for p in ps {
            let free = free_pair(&p.free);
            let f = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:.4}"));
            let _ = writeln!(
                md,
                "| {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                p.x * scale,
                f(p.rigid.map(|x| x.1)),
                f(p.anchored.map(|x| x.1)),
                f(free.map(|x| x.1)),
                pct(free.map(|x| x.1), p.anchored.map(|x| x.1)),
                f(p.rigid.map(|x| x.0)),
                f(p.anchored.map(|x| x.0)),
                f(free.map(|x| x.0)),
                pct(free.map(|x| x.0.abs()), p.anchored.map(|x| x.0.abs())),
                p.free.as_ref().ok().map_or("—".to_string(), |t| format!("{:+.3}", t.curvature.bias)),
            );
        }
        for p in ps.iter().filter(|p| free_pair(&p.free).is_none()) {
            let _ = writeln!(
                md,
                "\nAt {head} = {:.4} the free film has {} (`fin_free.csv`).",
                p.x * scale,
                no_turn(&p.free)
            );
        }
        md.push('\n');
    }
    let _ = writeln!(
        md,
        "## Lighthill's loads on the free fin\n\nThe free fin above is loaded as `fishturn fin` loads the held one: the \
         strip's normal reactive load `−m·∂ₜw·n` and its drag. The body feels Lighthill's force from the same motion \
         (the paper's eqs. 1–2): `−m·d/dt(w n)` whole, with its tangential part `m·w·(φ̇ + ω1)·τ`, and the trailing \
         edge's concentrated force. Here the fin is loaded by Lighthill's force too (drag kept), everything else \
         unchanged: the difference is what the loads' convective terms do to the free-swimming fin.\n"
    );
    for (title, head, ps, scale) in
        [("Fig. 11 setting (2 Hz)", "θ0 [deg]", p11, 1.0 / DEG), ("Fig. 12 setting (θ0 = 22.5°)", "f [Hz]", p12, 1.0)]
    {
        let _ = writeln!(
            md,
            "### {title}\n\n| {head} | rigid T1 [s] | free film T1 [s], strip loads | free film T1 [s], Lighthill's \
             loads | Lighthill vs strip T1 | free film R [m], strip | free film R [m], Lighthill | Lighthill vs strip \
             R | curvature bias [1/m], strip | curvature bias [1/m], Lighthill |\n|---|---|---|---|---|---|---|---|---|---|"
        );
        for p in ps {
            let (free, light) = (free_pair(&p.free), free_pair(&p.lighthill));
            let f = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:.4}"));
            let bias = |t: &Result<FreeTurn, String>| {
                t.as_ref().ok().map_or("—".to_string(), |t| format!("{:+.3}", t.curvature.bias))
            };
            let _ = writeln!(
                md,
                "| {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                p.x * scale,
                f(p.rigid.map(|x| x.1)),
                f(free.map(|x| x.1)),
                f(light.map(|x| x.1)),
                pct(light.map(|x| x.1), free.map(|x| x.1)),
                f(free.map(|x| x.0)),
                f(light.map(|x| x.0)),
                pct(light.map(|x| x.0.abs()), free.map(|x| x.0.abs())),
                bias(&p.free),
                bias(&p.lighthill),
            );
        }
        for p in ps.iter().filter(|p| free_pair(&p.lighthill).is_none()) {
            let _ = writeln!(
                md,
                "\nAt {head} = {:.4} the free film with Lighthill's loads has {} (`fin_free.csv`).",
                p.x * scale,
                no_turn(&p.lighthill)
            );
        }
        md.push('\n');
    }
    let two_hz = &p11[1];
    let (r, a, fr) = (two_hz.rigid, two_hz.anchored, free_pair(&two_hz.free));
    let faster = |film: Pair| -> Option<bool> {
        let ((rr, tr), (rf, tf)) = (r?, film?);
        Some(tf < tr && rf.abs() < rr.abs())
    };
    let word = |b: Option<bool>| match b {
        Some(true) => "holds",
        Some(false) => "does not hold",
        None => "cannot be judged",
    };
    let _ = writeln!(
        md,
        "At 2 Hz, θ0 = 20°, the free fin's T1 differs by {} from the anchored fin's ({} against {} s) and its |R| by {}; observation \
         (i) — the film faster on a smaller circle than the rigid foil (T1 {} s) — {} with the anchored fin and {} \
         with the free one.\n",
        pct(fr.map(|x| x.1), a.map(|x| x.1)),
        fr.map_or("—".into(), |x| format!("{:.2}", x.1)),
        a.map_or("—".into(), |x| format!("{:.2}", x.1)),
        pct(fr.map(|x| x.0.abs()), a.map(|x| x.0.abs())),
        r.map_or("—".into(), |x| format!("{:.2}", x.1)),
        word(faster(a)),
        word(faster(fr)),
    );
    let light = free_pair(&two_hz.lighthill);
    let _ = writeln!(
        md,
        "At 2 Hz, θ0 = 20°, with Lighthill's loads on the fin the free fin's T1 differs by {} from the strip-loaded \
         free fin's ({} against {} s) and its |R| by {}; observation (i) {} with them.",
        pct(light.map(|x| x.1), fr.map(|x| x.1)),
        light.map_or("—".into(), |x| format!("{:.2}", x.1)),
        fr.map_or("—".into(), |x| format!("{:.2}", x.1)),
        pct(light.map(|x| x.0.abs()), fr.map(|x| x.0.abs())),
        word(faster(light)),
    );
    let mut sink = output::Sink::open(Some(&dir.join("fin_free.md")))?;
    use std::io::Write as _;
    write!(sink, "{md}")?;
    sink.commit()?;
    // the figure: T1 against θ0 and against f
    let curves = |ps: &[Point], scale: f64| -> Vec<Curve> {
        let c = |label: &str, colour: usize, pick: &dyn Fn(&Point) -> Pair| Curve {
            label: label.into(),
            colour,
            points: ps.iter().map(|p| (p.x * scale, pick(p).map_or(f64::NAN, |x| x.1))).collect(),
        };
        vec![
            c("rigid foil (periodic)", 2, &|p| p.rigid),
            c("film fin, anchored (periodic)", 3, &|p| p.anchored),
            c("film fin, free (periodic)", 4, &|p| free_pair(&p.free)),
            c("film fin, free, Lighthill's loads (periodic)", 5, &|p| free_pair(&p.lighthill)),
        ]
    };
    for (file, title, x_label, ps, scale) in [
        (
            "fin_free_fig11.svg",
            "Fig. 11 setting: 2 Hz, θb = 20°; free planar body",
            "amplitude θ0 [deg]",
            p11,
            1.0 / DEG,
        ),
        ("fin_free_fig12.svg", "Fig. 12 setting: θb = 20°, θ0 = 22.5°; free planar body", "frequency f [Hz]", p12, 1.0),
    ] {
        let fig = Panels {
            title: title.into(),
            x_label: x_label.into(),
            x_log: false,
            markers: vec![],
            panels: vec![Panel { y_label: "T1 [s]".into(), log: false, curves: curves(ps, scale) }],
        };
        super::fin::draw(dir, file, &fig)?;
    }
    Ok(())
}
