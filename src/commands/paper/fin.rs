//! The flexible-fin experiment of section IV, predicted from the fin's stiffness
//! (docs/fin.md): the settings of Figs. 11 and 12 (the turn of the film fin and of
//! the rigid foil against the servo's amplitude and frequency), of Fig. 13 (the
//! film's largest curvature against frequency, and its resonance), and the map of
//! the film's advantage over thickness and frequency — on the paper's body (the
//! averaged balances) and on the free planar body of the tan2010-exp robot (its
//! exact periodic turn, since that body is light). Nothing is tuned to the paper's
//! plots: the film's values are the `film` preset's estimates.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use fishturn::fin::{self, FinAccuracy};
use fishturn::gait;
use fishturn::periodic::{Exact, Options, Setup};
use fishturn::plot::{self, Curve, Panel, Panels};
use fishturn::Model;
use rayon::prelude::*;

use super::{output, write_csv, DEG};

const PRESET: &str = "tan2010-exp";

/// A turn's (R, T1), if the fish settles into one.
type Pair = Option<(f64, f64)>;

/// One tail's turns at a point: on the paper's body (averaged), on the planar body
/// (averaged) and the planar body's periodic turn.
#[derive(Debug, Clone, Copy, Default)]
struct Turns {
    paper: Pair,
    planar: Pair,
    periodic: Pair,
}

/// A tail as the studies use it: its gait on both bodies with the preset's values.
struct Tail {
    paper: Model,
    planar: Model,
    paper_values: Vec<f64>,
    planar_values: Vec<f64>,
}

impl Tail {
    fn new(name: &str) -> anyhow::Result<Tail> {
        let g = gait::find(name)?;
        let (paper, planar) = (Model::paper(g), Model::planar(g));
        let paper_values = paper.point(PRESET, None)?;
        let planar_values = planar.point(PRESET, None)?;
        Ok(Tail { paper, planar, paper_values, planar_values })
    }

    /// `base` with the gait parameters `set` (name, SI value) changed, its shape checked.
    fn with(&self, base: &[f64], set: &[(&str, f64)]) -> anyhow::Result<Vec<f64>> {
        let mut v = base.to_vec();
        for (k, x) in set {
            v[self.paper.gait.index(k).with_context(|| format!("{}: no {k}", self.paper.gait.name))?] = *x;
        }
        self.paper.check_shape(&v).map_err(|e| anyhow::anyhow!("{set:?}: {e}"))?;
        Ok(v)
    }

    /// The turns with the gait parameters `set` (name, SI value) changed.
    fn turns(&self, set: &[(&str, f64)]) -> anyhow::Result<Turns> {
        let pair = |t: &fishturn::turns::Turn| t.radius.zip(t.period);
        let paper = self.paper.turns(&self.with(&self.paper_values, set)?)?;
        let v = self.with(&self.planar_values, set)?;
        let planar = self.planar.turns(&v)?;
        let settled = planar.roots.iter().position(|t| t.settles());
        let periodic = settled.and_then(|i| {
            let root = &planar.roots[i];
            let exact = Exact::new(&self.planar, &v, &Setup::new(None)).ok()?;
            let p = exact.turn(root, i, &Options::default()).ok()?;
            let t = p.as_turn(root);
            t.settles().then(|| pair(&t)).flatten()
        });
        Ok(Turns {
            paper: paper.roots.iter().find(|t| t.settles()).and_then(pair),
            planar: settled.and_then(|i| pair(&planar.roots[i])),
            periodic,
        })
    }
}

/// The rigid foil's and the film's turns along one setting.
struct Setting {
    /// The swept values (SI).
    x: Vec<f64>,
    rigid: Vec<Turns>,
    film: Vec<Turns>,
}

fn setting(rigid: &Tail, film: &Tail, key: &str, x: Vec<f64>) -> anyhow::Result<Setting> {
    let both = |tail: &Tail| -> anyhow::Result<Vec<Turns>> { x.par_iter().map(|&v| tail.turns(&[(key, v)])).collect() };
    Ok(Setting { rigid: both(rigid)?, film: both(film)?, x })
}

fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x:e}"))
}

fn pair_cells(p: Pair) -> String {
    format!("{},{}", num(p.map(|p| p.0)), num(p.map(|p| p.1)))
}

/// The CSV and SVG of a setting.
fn write_setting(
    dir: &Path,
    file: &str,
    title: &str,
    key: &str,
    label: &str,
    scale: f64,
    s: &Setting,
) -> anyhow::Result<()> {
    let header = format!(
        "{key},R_rigid,T1_rigid,R_film,T1_film,R_rigid_planar,T1_rigid_planar,R_film_planar,T1_film_planar,\
         R_rigid_periodic,T1_rigid_periodic,R_film_periodic,T1_film_periodic"
    );
    let lines = s.x.iter().zip(s.rigid.iter().zip(&s.film)).map(|(x, (r, f))| {
        format!(
            "{x:e},{},{},{},{},{},{}",
            pair_cells(r.paper),
            pair_cells(f.paper),
            pair_cells(r.planar),
            pair_cells(f.planar),
            pair_cells(r.periodic),
            pair_cells(f.periodic)
        )
    });
    write_csv(&dir.join(format!("{file}.csv")), &header, lines)?;
    let panels = [(0, "|R| [m]"), (1, "T1 [s]")]
        .into_iter()
        .map(|(q, y_label)| Panel { y_label: y_label.into(), log: false, curves: four_curves(s, scale, q) })
        .collect();
    let fig = Panels { title: title.into(), x_label: label.into(), x_log: false, markers: Vec::new(), panels };
    draw(dir, &format!("{file}.svg"), &fig)
}

/// The four curves of a setting's |R| (`q` = 0) or T1 (`q` = 1) panel: the rigid
/// foil and the film, averaged on the paper's body and periodic on the planar body,
/// the swept values times `scale`.
fn four_curves(s: &Setting, scale: f64, q: usize) -> Vec<Curve> {
    let curve = |label: &str, colour: usize, turns: &[Turns], pick: fn(&Turns) -> Pair| Curve {
        label: label.into(),
        colour,
        points: s
            .x
            .iter()
            .zip(turns)
            .map(|(x, t)| (x * scale, pick(t).map_or(f64::NAN, |p| if q == 0 { p.0.abs() } else { p.1 })))
            .collect(),
    };
    vec![
        curve("rigid foil, paper's body (averaged)", 0, &s.rigid, |t| t.paper),
        curve("film fin, paper's body (averaged)", 1, &s.film, |t| t.paper),
        curve("rigid foil, planar body (periodic)", 2, &s.rigid, |t| t.periodic),
        curve("film fin, planar body (periodic)", 3, &s.film, |t| t.periodic),
    ]
}

/// The first frequency of `fs` at which the film's relative T1 difference `rel(j)`
/// turns from negative (faster than the rigid foil) to non-negative, interpolated
/// linearly between the grid points: the crossover.
fn first_crossing(fs: &[f64], rel: impl Fn(usize) -> Option<f64>) -> Option<f64> {
    (0..fs.len().saturating_sub(1)).find_map(|j| {
        let (a, b) = (rel(j)?, rel(j + 1)?);
        (a < 0.0 && b >= 0.0).then(|| fs[j] + (fs[j + 1] - fs[j]) * a / (a - b))
    })
}

/// A stacked-panel figure written to `dir/file` (atomically).
pub(super) fn draw(dir: &Path, file: &str, fig: &Panels) -> anyhow::Result<()> {
    output::write_atomically(&dir.join(file), |tmp| plot::draw_panels(fig, tmp).map_err(|e| anyhow::anyhow!(e)))
}

/// The film's curve of `ys` against the frequencies `fs`.
fn film_curve(label: &str, fs: &[f64], ys: &[f64]) -> Curve {
    Curve { label: label.into(), colour: 1, points: fs.iter().copied().zip(ys.iter().copied()).collect() }
}

/// `start, start + step, …` up to `stop` (within rounding).
fn steps(start: f64, stop: f64, step: f64) -> Vec<f64> {
    let (start, step, count) = super::steps(start, stop, step);
    (0..count).map(|k| start + step * k as f64).collect()
}

impl Tail {
    /// The turn on the paper's body alone (the averaged balances).
    fn paper_turn(&self, set: &[(&str, f64)]) -> anyhow::Result<Pair> {
        let v = self.with(&self.paper_values, set)?;
        Ok(self.paper.turns(&v)?.roots.iter().find(|t| t.settles()).and_then(|t| t.radius.zip(t.period)))
    }
}

/// Whether `film` turns faster (smaller T1) and on a smaller circle than `rigid`.
fn faster_and_tighter(rigid: Pair, film: Pair) -> Option<bool> {
    let ((rr, tr), (rf, tf)) = (rigid?, film?);
    Some(tf < tr && rf.abs() < rr.abs())
}

fn pct(film: f64, rigid: f64) -> String {
    format!("{:+.0} %", 100.0 * (film - rigid) / rigid)
}

/// "T1 a s vs b s (±c %), |R| …" of the film against the rigid foil.
fn versus(rigid: Pair, film: Pair) -> String {
    match (rigid, film) {
        (Some((rr, tr)), Some((rf, tf))) => format!(
            "T1 {tf:.1} s against {tr:.1} s ({}), |R| {:.3} m against {:.3} m ({})",
            pct(tf, tr),
            rf.abs(),
            rr.abs(),
            pct(rf.abs(), rr.abs())
        ),
        _ => "no turn the fish settles into for one of them".into(),
    }
}

/// Run the fin studies into `dir`, their findings appended to `summary`.
pub(super) fn studies(dir: &Path, summary: &mut String, observations: Option<&Path>) -> anyhow::Result<()> {
    let rigid = Tail::new("rigid")?;
    let film = Tail::new("fin")?;
    let p = fishturn::fin_gait::fin_params(&film.paper_values);
    let _ = writeln!(
        summary,
        "\n## The flexible fin of section IV, predicted (docs/fin.md)\n\nThe film fin (the `film` preset: E = {:.1} GPa, \
         thickness {:.2} mm, ρ = {:.0} kg/m³, C_D = {}; estimates) and the rigid foil of the same size on the {PRESET} \
         robot, θb = 20°; on the paper's body (averaged balances) and on the robot's free planar body (its exact periodic \
         turn). Nothing is tuned to the paper's plots.\n",
        p.young / 1e9,
        p.thickness * 1e3,
        p.rho_fin,
        p.drag
    );
    // Fig. 11: 2 Hz, θ0 from 10° to 50°
    let fig11 = setting(&rigid, &film, "theta_0", steps(10.0 * DEG, 50.0 * DEG, 2.5 * DEG))?;
    write_setting(
        dir,
        "fin_fig11",
        "Fig. 11 setting: film fin vs rigid foil, tan2010-exp, 2 Hz, θb = 20°",
        "theta_0",
        "servo amplitude θ0 [deg]",
        1.0 / DEG,
        &fig11,
    )?;
    // Fig. 12: θ0 = 22.5°, f from 0.5 to 3 Hz
    let fig12 = setting(&rigid, &film, "f", steps(0.5, 3.0, 0.125))?;
    write_setting(
        dir,
        "fin_fig12",
        "Fig. 12 setting: film fin vs rigid foil, tan2010-exp, θb = 20°, θ0 = 22.5°",
        "f",
        "tail beat frequency f [Hz]",
        1.0,
        &fig12,
    )?;
    // Fig. 13: the film's largest curvature against frequency
    let fs = steps(0.5, 3.0, 0.125);
    let acc = FinAccuracy::default();
    let curve = fin::response_curve(&p, &acc, fin::FinParams::index("f")?, &fs)?;
    let natural = fin::natural_frequencies(&p, &acc, 2)?;
    let kappa: Vec<f64> = curve.iter().map(|r| r.max_curvature()).collect();
    let phase: Vec<f64> = curve.iter().map(|r| r.curvature().phase / DEG).collect();
    write_csv(
        &dir.join("fin_fig13.csv"),
        "f,curvature_max,curvature_amplitude,curvature_phase,shaft_torque_max",
        fs.iter().zip(&curve).map(|(f, r)| {
            let c = r.curvature();
            format!("{f:e},{:e},{:e},{:e},{:e}", r.max_curvature(), c.amplitude, c.phase, r.shaft_torque_max())
        }),
    )?;
    let fig = Panels {
        title: format!(
            "Fig. 13 setting: the film's largest mean curvature |α(L)|/L, θb = 20°, θ0 = 22.5° (resonance {:.2} Hz)",
            natural[0]
        ),
        x_label: "tail beat frequency f [Hz]".into(),
        x_log: false,
        markers: vec![(natural[0], format!("first resonance {:.2} Hz", natural[0]))],
        panels: vec![
            Panel { y_label: "max |κ̄| [1/m]".into(), log: false, curves: vec![film_curve("film fin", &fs, &kappa)] },
            Panel {
                y_label: "phase of κ̄ to θ [deg]".into(),
                log: false,
                curves: vec![film_curve("film fin", &fs, &phase)],
            },
        ],
    };
    draw(dir, "fin_fig13.svg", &fig)?;
    // the map: the film's advantage over thickness and frequency (paper's body)
    let hs = steps(0.05e-3, 0.3e-3, 0.025e-3);
    let map_f = steps(0.5, 3.0, 0.25);
    // every map point on both bodies: the averaged turn of the paper's body (the
    // map's first columns) and the exact periodic turn of the planar body
    let rigid_turns: Vec<Turns> = map_f.par_iter().map(|&f| rigid.turns(&[("f", f)])).collect::<anyhow::Result<_>>()?;
    let jobs: Vec<(usize, usize)> = (0..hs.len()).flat_map(|i| (0..map_f.len()).map(move |j| (i, j))).collect();
    let film_turns: Vec<Turns> = jobs
        .par_iter()
        .map(|&(i, j)| film.turns(&[("thickness", hs[i]), ("f", map_f[j])]))
        .collect::<anyhow::Result<_>>()?;
    let rigid_at: Vec<Pair> = rigid_turns.iter().map(|t| t.paper).collect();
    let film_at: Vec<Pair> = film_turns.iter().map(|t| t.paper).collect();
    let relative = |r: Pair, f: Pair, q: usize| -> Option<f64> {
        let (r, f) = (r?, f?);
        Some(if q == 0 { (f.0.abs() - r.0.abs()) / r.0.abs() } else { (f.1 - r.1) / r.1 })
    };
    let rel = |i: usize, j: usize, q: usize| relative(rigid_at[j], film_at[i * map_f.len() + j], q);
    let rel_periodic =
        |i: usize, j: usize, q: usize| relative(rigid_turns[j].periodic, film_turns[i * map_f.len() + j].periodic, q);
    write_csv(
        &dir.join("fin_map.csv"),
        "thickness,f,R_rigid,T1_rigid,R_film,T1_film,rel_R,rel_T1,\
         R_rigid_periodic,T1_rigid_periodic,R_film_periodic,T1_film_periodic,rel_R_periodic,rel_T1_periodic",
        jobs.iter().map(|&(i, j)| {
            format!(
                "{:e},{:e},{},{},{},{},{},{},{},{}",
                hs[i],
                map_f[j],
                pair_cells(rigid_at[j]),
                pair_cells(film_at[i * map_f.len() + j]),
                num(rel(i, j, 0)),
                num(rel(i, j, 1)),
                pair_cells(rigid_turns[j].periodic),
                pair_cells(film_turns[i * map_f.len() + j].periodic),
                num(rel_periodic(i, j, 0)),
                num(rel_periodic(i, j, 1))
            )
        }),
    )?;
    let lines: Vec<usize> = (0..hs.len()).step_by(2).collect();
    let map_figure = |rel: &dyn Fn(usize, usize, usize) -> Option<f64>, title: &str| {
        let panels = [(1, "film − rigid: ΔT1 / T1 [%]"), (0, "film − rigid: Δ|R| / |R| [%]")]
            .into_iter()
            .map(|(q, y_label)| Panel {
                y_label: y_label.into(),
                log: false,
                curves: lines
                    .iter()
                    .enumerate()
                    .map(|(c, &i)| Curve {
                        label: format!("thickness {:.2} mm", hs[i] * 1e3),
                        colour: c,
                        points: map_f
                            .iter()
                            .enumerate()
                            .map(|(j, f)| (*f, rel(i, j, q).map_or(f64::NAN, |x| 100.0 * x)))
                            .collect(),
                    })
                    .collect(),
            })
            .collect();
        Panels {
            title: title.into(),
            x_label: "tail beat frequency f [Hz]".into(),
            x_log: false,
            markers: Vec::new(),
            panels,
        }
    };
    draw(
        dir,
        "fin_map.svg",
        &map_figure(
            &rel,
            "The film's advantage over the rigid foil against thickness and frequency (tan2010-exp, θ0 = 22.5°, paper's body)",
        ),
    )?;
    draw(
        dir,
        "fin_map_periodic.svg",
        &map_figure(
            &rel_periodic,
            "The same map in the exact periodic turn of the planar body (tan2010-exp, θ0 = 22.5°, anchored fin)",
        ),
    )?;

    // the figure of the three observations: T1 and |R| against frequency, and the curvature
    let fig = Panels {
        title:
            "The paper's observations (i)–(iii), predicted: film fin vs rigid foil, tan2010-exp, θb = 20°, θ0 = 22.5°"
                .into(),
        x_label: "tail beat frequency f [Hz]".into(),
        x_log: false,
        markers: vec![(2.0, "(i): 2 Hz".into()), (natural[0], format!("film resonance {:.2} Hz", natural[0]))],
        panels: vec![
            Panel { y_label: "(i), (ii): T1 [s]".into(), log: true, curves: four_curves(&fig12, 1.0, 1) },
            Panel { y_label: "(i): |R| [m]".into(), log: false, curves: four_curves(&fig12, 1.0, 0) },
            Panel {
                y_label: "(iii): film's max |κ̄| [1/m]".into(),
                log: false,
                curves: vec![film_curve("film fin (anchored)", &fs, &kappa)],
            },
        ],
    };
    match observations {
        Some(p) => output::write_atomically(p, |tmp| plot::draw_panels(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?,
        None => draw(dir, "fin_observations.svg", &fig)?,
    }
    output::write_atomically(&dir.join("fin_tables.md"), |tmp| {
        std::fs::write(tmp, tables(&fig11, &fig12, &fs, &curve, natural[0])).context("fin_tables.md")
    })?;
    // the three observations, as the model has them
    let at2 = fig12.x.iter().position(|f| (f - 2.0).abs() < 1e-9).context("2 Hz in the Fig. 12 setting")?;
    let (r2, f2) = (fig12.rigid[at2], fig12.film[at2]);
    let holds = |b: Option<bool>| match b {
        Some(true) => "reproduced",
        Some(false) => "not reproduced",
        None => "undecided (no settling turn)",
    };
    let _ = writeln!(
        summary,
        "- (i) At 2 Hz, θ0 = 22.5° the flexible fin turns faster on a smaller circle: {} on the paper's body ({}); {} on \
         the planar body's periodic turn ({}). Over the Fig. 11 setting (θ0 10°–50°, `fin_fig11.csv`) the film is faster \
         and tighter at {} of {} amplitudes on the paper's body.",
        holds(faster_and_tighter(r2.paper, f2.paper)),
        versus(r2.paper, f2.paper),
        holds(faster_and_tighter(r2.periodic, f2.periodic)),
        versus(r2.periodic, f2.periodic),
        fig11.rigid.iter().zip(&fig11.film).filter(|(r, f)| faster_and_tighter(r.paper, f.paper) == Some(true)).count(),
        fig11.x.len()
    );
    let above: Vec<usize> = (0..fig12.x.len()).filter(|&k| fig12.x[k] > 2.0 + 1e-9).collect();
    let longer = |pick: fn(&Turns) -> Pair| {
        above
            .iter()
            .filter(|&&k| matches!((pick(&fig12.rigid[k]), pick(&fig12.film[k])), (Some(r), Some(f)) if f.1 > r.1))
            .count()
    };
    let (lp, lq) = (longer(|t| t.paper), longer(|t| t.periodic));
    let below = (0..fig12.x.len())
        .filter(|&k| fig12.x[k] <= 2.0 + 1e-9)
        .filter(|&k| matches!((fig12.rigid[k].paper, fig12.film[k].paper), (Some(r), Some(f)) if f.1 > r.1))
        .count();
    let _ = writeln!(
        summary,
        "- (ii) Above 2 Hz the flexible fin's turning period is longer than the rigid foil's: {} on the paper's body (longer \
         at {lp} of the {} frequencies above 2 Hz, `fin_fig12.csv`), {} on the planar body's periodic turn (longer at {lq}). \
         On the paper's body it is also longer at {below} of the {} frequencies from 0.5 to 2 Hz{}.",
        if lp == above.len() { "reproduced" } else { "not reproduced" },
        above.len(),
        if lq == above.len() { "reproduced" } else { "not reproduced" },
        fig12.x.len() - above.len(),
        if below == fig12.x.len() - above.len() {
            ": the film is slower at every frequency, so (ii) holds only because (i) does not"
        } else {
            ""
        }
    );
    let (imax, kmax) = kappa.iter().enumerate().fold((0, f64::MIN), |a, (i, &k)| if k > a.1 { (i, k) } else { a });
    // from the largest, the fall to the next local minimum (or the range's end)
    let imin = (imax..kappa.len()).find(|&i| i + 1 == kappa.len() || kappa[i + 1] > kappa[i]).unwrap_or(imax);
    let last = kappa.len() - 1;
    let verdict = if imax == 0 && imin == last {
        "reproduced over the whole range".to_string()
    } else if imin > imax {
        format!("reproduced from {} to {} Hz only", fs[imax], fs[imin])
    } else {
        "not reproduced".to_string()
    };
    let _ = writeln!(
        summary,
        "- (iii) The maximum curvature falls with frequency: {verdict} — the film's max |κ̄| is {:.2} 1/m at {} Hz, largest \
         ({kmax:.2} 1/m) at {} Hz (its first still-water resonance is {:.2} Hz), {:.2} 1/m at {} Hz ({}){} (`fin_fig13.csv`).",
        kappa[0],
        fs[0],
        fs[imax],
        natural[0],
        kappa[imin],
        fs[imin],
        pct(kappa[imin], kmax),
        if imin < last { format!(", and {:.2} 1/m at {} Hz", kappa[last], fs[last]) } else { String::new() }
    );
    // what would make (i) and (ii) so: per thickness, the frequency above which the film turns slower
    let crossover = |i: usize| first_crossing(&map_f, |j| rel(i, j, 1));
    let with_thickness = |h: f64| {
        let mut q = p;
        q.thickness = h;
        q
    };
    let mut rows = Vec::new();
    for (i, &h) in hs.iter().enumerate() {
        let f1 = fin::natural_frequencies(&with_thickness(h), &acc, 1)?[0];
        rows.push((h, f1, crossover(i)));
    }
    let j2 = map_f.iter().position(|f| (f - 2.0).abs() < 1e-9).context("2 Hz in the map")?;
    // the thickness at which the film's T1 (and |R|) at 2 Hz equals the rigid foil's: bisection
    // from the map's last bracket (slower below it, faster above)
    let rigid2 = rigid_at[j2].context("the rigid foil's turn at 2 Hz")?;
    let equal_at = |q: usize| -> anyhow::Result<Option<f64>> {
        let sign = |h: f64| -> anyhow::Result<Option<f64>> {
            Ok(film.paper_turn(&[("thickness", h), ("f", 2.0)])?.map(|f| {
                if q == 0 {
                    f.0.abs() - rigid2.0.abs()
                } else {
                    f.1 - rigid2.1
                }
            }))
        };
        let Some(i) = (0..hs.len() - 1)
            .rev()
            .find(|&i| matches!((rel(i, j2, q), rel(i + 1, j2, q)), (Some(a), Some(b)) if a > 0.0 && b <= 0.0))
        else {
            return Ok(None);
        };
        let (mut lo, mut hi) = (hs[i], hs[i + 1]);
        for _ in 0..14 {
            let mid = 0.5 * (lo + hi);
            match sign(mid)? {
                Some(d) if d > 0.0 => lo = mid,
                Some(_) => hi = mid,
                None => break,
            }
        }
        Ok(Some(0.5 * (lo + hi)))
    };
    let (h_t, h_r) = rayon::join(|| equal_at(1), || equal_at(0));
    let (h_t, h_r) = (h_t?, h_r?);
    let throughout_in = |rel: &dyn Fn(usize, usize, usize) -> Option<f64>, sign: f64| -> String {
        let v: Vec<String> = (0..hs.len())
            .filter(|&i| (0..map_f.len()).all(|j| rel(i, j, 1).is_some_and(|x| x * sign > 0.0)))
            .map(|i| format!("{:.3}", hs[i] * 1e3))
            .collect();
        if v.is_empty() {
            "none".into()
        } else {
            format!("{} mm", v.join(", "))
        }
    };
    let throughout = |sign: f64| throughout_in(&rel, sign);
    let _ = writeln!(
        summary,
        "- Where the film stops helping (`fin_map.csv`, `fin_map.svg`: film − rigid over thickness 0.05–0.3 mm and \
         0.5–3 Hz, paper's body; `fin_crossover.csv`): the film turns faster than the rigid foil up to a crossover \
         frequency (the first at which its T1 exceeds the rigid foil's), which rises with thickness — {} — at {} times \
         the film's first still-water resonance. Slower at every frequency of the map: {}; faster at every one: {}.",
        rows.iter()
            .filter_map(|(h, _, c)| c.map(|c| format!("{:.3} mm: {c:.2} Hz", h * 1e3)))
            .collect::<Vec<_>>()
            .join(", "),
        {
            let ratios: Vec<f64> = rows.iter().filter_map(|(_, f1, c)| c.map(|c| c / f1)).collect();
            let (lo, hi) = ratios.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| (a.min(*r), b.max(*r)));
            format!("{lo:.2}–{hi:.2}")
        },
        throughout(1.0),
        throughout(-1.0)
    );
    let crossover_periodic = |i: usize| first_crossing(&map_f, |j| rel_periodic(i, j, 1));
    let periodic_rows: Vec<(f64, Option<f64>)> = (0..hs.len()).map(|i| (hs[i], crossover_periodic(i))).collect();
    let _ = writeln!(
        summary,
        "  In the exact periodic turn of the planar body (the map's `_periodic` columns, `fin_map_periodic.svg`; the \
         anchored fin's shape), the crossover frequencies are {}. Slower at every frequency of the map: {}; faster \
         at every one: {}.",
        {
            let v: Vec<String> =
                periodic_rows.iter().filter_map(|(h, c)| c.map(|c| format!("{:.3} mm: {c:.2} Hz", h * 1e3))).collect();
            if v.is_empty() {
                "none within the map".to_string()
            } else {
                v.join(", ")
            }
        },
        throughout_in(&rel_periodic, 1.0),
        throughout_in(&rel_periodic, -1.0)
    );
    let both = match (h_t, h_r) {
        (Some(ht), Some(hr)) => {
            // a film just thicker than both: faster and tighter at 2 Hz; is it slower above?
            let h = 1.02 * ht.max(hr);
            let at2 = film.paper_turn(&[("thickness", h), ("f", 2.0)])?;
            let above: Vec<f64> = map_f.iter().copied().filter(|f| *f > 2.0 + 1e-9).collect();
            let films: Vec<Pair> = above
                .par_iter()
                .map(|f| film.paper_turn(&[("thickness", h), ("f", *f)]))
                .collect::<anyhow::Result<_>>()?;
            let slower: Vec<String> = above
                .iter()
                .enumerate()
                .filter(|&(k, _)| matches!((rigid_at[j2 + 1 + k], films[k]), (Some(r), Some(t)) if t.1 > r.1))
                .map(|(_, f)| format!("{f}"))
                .collect();
            let f1 = fin::natural_frequencies(&with_thickness(h), &acc, 1)?[0];
            let ei = (h / p.thickness).powi(3);
            format!(
                "At 2 Hz the film's T1 equals the rigid foil's at a thickness of {:.4} mm and its |R| at {:.4} mm. A film of \
                 {:.4} mm (2 % thicker than both; EI {ei:.2} times the preset's, first resonance {f1:.2} Hz; the same EI at \
                 the preset's {:.2} mm would need E = {:.1} GPa) at 2 Hz: {}{}; its period is longer than the rigid foil's \
                 at {} of the {} map frequencies above 2 Hz ({} Hz){}.",
                ht * 1e3,
                hr * 1e3,
                h * 1e3,
                p.thickness * 1e3,
                p.young * ei / 1e9,
                versus(rigid_at[j2], at2),
                if faster_and_tighter(rigid_at[j2], at2) == Some(true) { " — (i)" } else { "" },
                slower.len(),
                above.len(),
                if slower.is_empty() { "none".to_string() } else { slower.join(", ") },
                if slower.len() == above.len() && faster_and_tighter(rigid_at[j2], at2) == Some(true) {
                    " — (ii): with this one film the model gives (i) and (ii) together"
                } else {
                    ""
                }
            )
        }
        _ => {
            "At 2 Hz no thickness of the map makes the film both faster and tighter than the rigid foil after a slower \
              thinner film: (i) has no bracket here."
                .to_string()
        }
    };
    let _ = writeln!(summary, "  {both}");
    output::write_atomically(&dir.join("fin_crossover.csv"), |tmp| {
        let mut text = String::from("thickness,resonance_hz,crossover_hz,crossover_hz_periodic\n");
        for ((h, f1, c), (_, cp)) in rows.iter().zip(&periodic_rows) {
            let _ = writeln!(text, "{h:e},{f1:e},{},{}", num(*c), num(*cp));
        }
        std::fs::write(tmp, text).context("fin_crossover.csv")
    })?;
    added_mass(dir, summary, &rigid, &film, &map_f)
}

/// A physics switch, measured: the strip's added mass reduced by a factor `C_A` (a
/// three-dimensional correction for a fin only three spans long) for the film and
/// the rigid foil alike (the rigid tail of span b·√C_A), at the Fig. 12 setting.
fn added_mass(dir: &Path, summary: &mut String, rigid: &Tail, film: &Tail, fs: &[f64]) -> anyhow::Result<()> {
    const FACTORS: [f64; 3] = [1.0, 0.8, 0.6];
    let b = rigid.paper_values[rigid.paper.gait.index("b").context("b")?];
    let jobs: Vec<(usize, usize)> = (0..FACTORS.len()).flat_map(|c| (0..fs.len()).map(move |j| (c, j))).collect();
    let turns: Vec<(Pair, Pair)> = jobs
        .par_iter()
        .map(|&(c, j)| -> anyhow::Result<(Pair, Pair)> {
            let ca = FACTORS[c];
            Ok((
                rigid.paper_turn(&[("f", fs[j]), ("b", b * ca.sqrt())])?,
                film.paper_turn(&[("f", fs[j]), ("C_A", ca)])?,
            ))
        })
        .collect::<anyhow::Result<_>>()?;
    let p = fishturn::fin_gait::fin_params(&film.paper_values);
    let acc = FinAccuracy::default();
    let mut lines = Vec::new();
    let mut said = Vec::new();
    for (c, &ca) in FACTORS.iter().enumerate() {
        let mut q = p;
        q.added_mass_coefficient = ca;
        let f1 = fin::natural_frequencies(&q, &acc, 1)?[0];
        let at = |j: usize| turns[c * fs.len() + j];
        let rel = |j: usize| -> Option<f64> {
            let (r, f) = at(j);
            Some((f?.1 - r?.1) / r?.1)
        };
        let cross = first_crossing(fs, rel);
        for (j, f) in fs.iter().enumerate() {
            let (r, m) = at(j);
            lines.push(format!("{ca:e},{f:e},{},{}", pair_cells(r), pair_cells(m)));
        }
        let j2 = fs.iter().position(|f| (f - 2.0).abs() < 1e-9).context("2 Hz")?;
        let (r2, m2) = at(j2);
        said.push(format!(
            "C_A = {ca}: resonance {f1:.2} Hz, crossover {}, at 2 Hz {} ({})",
            cross.map_or("none in 0.5–3 Hz".to_string(), |c| format!("{c:.2} Hz")),
            versus(r2, m2),
            holds_i(faster_and_tighter(r2, m2))
        ));
    }
    write_csv(&dir.join("fin_added_mass.csv"), "C_A,f,R_rigid,T1_rigid,R_film,T1_film", lines.into_iter())?;
    let _ = writeln!(
        summary,
        "- A physics switch, measured — the strip's added mass times C_A (a three-dimensional correction for a fin about \
         three spans long; the rigid foil's reactive force scaled alike; the preset film, θ0 = 22.5°, paper's body, \
         `fin_added_mass.csv`): {}.",
        said.join("; ")
    );
    Ok(())
}

fn holds_i(b: Option<bool>) -> &'static str {
    match b {
        Some(true) => "(i) holds",
        Some(false) => "(i) does not hold",
        None => "no settling turn",
    }
}

/// The Markdown tables of the Fig. 11–13 settings (`fin_tables.md`).
fn tables(fig11: &Setting, fig12: &Setting, fs: &[f64], curve: &[fin::FinResponse], resonance: f64) -> String {
    let cell = |p: Pair| match p {
        Some((r, t)) => format!("{r:+.4} | {t:.2}"),
        None => "— | —".into(),
    };
    let setting = |out: &mut String, s: &Setting, head: &str, scale: f64| {
        let _ = writeln!(
            out,
            "| {head} | rigid R [m] | rigid T1 [s] | film R [m] | film T1 [s] | rigid R, periodic [m] | rigid T1, periodic [s] \
             | film R, periodic [m] | film T1, periodic [s] |\n|---|---|---|---|---|---|---|---|---|"
        );
        for (x, (r, f)) in s.x.iter().zip(s.rigid.iter().zip(&s.film)) {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} |",
                super::super::fmt_num((x * scale * 1e9).round() / 1e9),
                cell(r.paper),
                cell(f.paper),
                cell(r.periodic),
                cell(f.periodic)
            );
        }
    };
    let mut out = String::from(
        "# The flexible fin of section IV: the tables\n\nGenerated by `fishturn paper` (the same numbers as `fin_fig11.csv`, \
         `fin_fig12.csv`, `fin_fig13.csv`). The turn a fish settles into (forward, stable, valid): the averaged balances on \
         the paper's body, and the exact periodic turn of the tan2010-exp robot's free planar body; R signed as `roots` \
         prints it; — where there is none. The film is the `film` preset (estimates), the rigid foil the `rigid` gait of \
         the same size.\n\n## Fig. 11 setting: 2 Hz, θb = 20°\n\n",
    );
    setting(&mut out, fig11, "θ0 [deg]", 1.0 / DEG);
    out.push_str("\n## Fig. 12 setting: θb = 20°, θ0 = 22.5°\n\n");
    setting(&mut out, fig12, "f [Hz]", 1.0);
    let _ = writeln!(
        out,
        "\n## Fig. 13 setting: the film's curvature, θb = 20°, θ0 = 22.5° (first still-water resonance {resonance:.3} Hz)\n\n\
         | f [Hz] | max \\|κ̄\\| [1/m] | amplitude [1/m] | phase to θ [deg] | max shaft torque [N·m] |\n|---|---|---|---|---|"
    );
    for (f, r) in fs.iter().zip(curve) {
        let c = r.curvature();
        let _ = writeln!(
            out,
            "| {} | {:.3} | {:.3} | {:+.1} | {:.3e} |",
            super::super::fmt_num(*f),
            r.max_curvature(),
            c.amplitude,
            c.phase / DEG,
            r.shaft_torque_max()
        );
    }
    out
}
