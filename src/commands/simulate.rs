//! `fishturn simulate`: the time-domain model behind the averages, from rest or
//! from a steady turn, with the cycle means next to the averaged root.

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use fishturn::simulate::{self, Body, Drag, Options, Sideslip, Simulation, DEFAULT_TOLERANCE};

use super::{gait_point, output, usage, PointArgs};

/// The drag law of `--drag`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum DragArg {
    /// ½·Cd·ρ·S·v·|v|: opposes the motion either way.
    Abs,
    /// ½·Cd·ρ·S·v², the averaged model's drag (differs from abs only for v < 0).
    Square,
}

/// The free fin's loads of `--fin-loads`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FinLoadsArg {
    /// The strip's normal reactive load and drag, as `fishturn fin` loads the held fin.
    Strip,
    /// Lighthill's force as the body feels it (its tangential part and the trailing edge's
    /// force), the drag kept.
    Lighthill,
}

impl From<FinLoadsArg> for fishturn::fin_swim::FinLoads {
    fn from(l: FinLoadsArg) -> Self {
        match l {
            FinLoadsArg::Strip => fishturn::fin_swim::FinLoads::Strip,
            FinLoadsArg::Lighthill => fishturn::fin_swim::FinLoads::Lighthill,
        }
    }
}

impl From<DragArg> for Drag {
    fn from(d: DragArg) -> Drag {
        match d {
            DragArg::Abs => Drag::Abs,
            DragArg::Square => Drag::Square,
        }
    }
}

/// Arguments of `simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Body mass M in kg (positive); with --body planar the body's M (`--set M=...`).
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// Yaw moment of inertia J about O′ in kg·m² (positive); with --body planar the body's J.
    #[arg(long, value_name = "KGM2", allow_hyphen_values = true)]
    pub inertia: Option<f64>,
    /// Initial state: `v=V,omega1=W` (m/s, rad/s; a key left out is 0; with --sideslip also
    /// `u=U`, the lateral velocity), or `root=N` to start on the N-th steady turn of the averaged
    /// model, counting from 0 in the order `roots` lists them.
    #[arg(long, value_name = "STATE", default_value = "v=0,omega1=0")]
    pub initial: String,
    /// Let the paper's body slip sideways against the lateral drag ½·ρ·S_lat·C_lat·u·|u| alone
    /// (S_lat in m², both positive): the minimal planar body (no added masses, lift or quadratic
    /// damping). `--body planar` simulates the whole planar body instead.
    #[arg(long, value_name = "S_lat=A,C_lat=C")]
    pub sideslip: Option<String>,
    /// Simulated time in seconds [default: 400 tail beats].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Interval of the trajectory's samples in seconds [default: 1/8 of a beat].
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    pub sample: Option<f64>,
    /// Drag law of the body.
    #[arg(long, value_enum, default_value = "abs")]
    pub drag: DragArg,
    /// Relative tolerance of the integrator (Dormand–Prince 5(4)). The default gives cycle means
    /// within ~5e-9 relative of those at a tolerance 100 times tighter (measured on the presets).
    #[arg(long, value_name = "RTOL", default_value_t = DEFAULT_TOLERANCE, allow_hyphen_values = true)]
    pub tolerance: f64,
    /// Write the trajectory (t,x,z,heading,v,omega1; with --sideslip also u) to FILE.csv or
    /// FILE.jsonl (atomically).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Draw the path with the averaged circle, and v(t), omega1(t), to FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Change gait parameters during the run: FILE.csv with a column `t` (s, increasing) and one
    /// column per gait parameter (each row's values hold from its time on; an empty field keeps
    /// the value). A change takes effect at the next beat boundary.
    #[arg(long, value_name = "FILE.csv")]
    pub schedule: Option<PathBuf>,
    /// A change of gait parameters at time T seconds (repeatable; with --schedule, merged into its
    /// rows): `T:KEY=VALUE[,KEY=VALUE...]`, for example `--step 20:theta_b=-10deg`. Takes effect at
    /// the next beat boundary.
    #[arg(long, value_name = "T:KEY=VALUE", allow_hyphen_values = true)]
    pub step: Vec<String>,
    #[command(flatten)]
    pub fin: FinArgs,
    /// Print the summary as one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The fin's flags of `simulate` and `follow`.
#[derive(Args, Debug, Default)]
pub struct FinArgs {
    /// With --gait fin: prescribe the fin's periodic shape on the held body (the gait's
    /// steady-turn assumption, as every other gait's shape is prescribed) instead of integrating
    /// the fin's own dynamics with the free body.
    #[arg(long)]
    pub anchored_fin: bool,
    /// With --gait fin: equal Radau IIA steps per beat of the free fin (16 to 8192; docs/fin.md's
    /// table of their convergence).
    #[arg(long, value_name = "N")]
    pub fin_steps: Option<usize>,
    /// With --gait fin: how the free fin is loaded (docs/fin.md, "Lighthill's loads on the free
    /// fin"); default strip.
    #[arg(long, value_enum, value_name = "LOADS")]
    pub fin_loads: Option<FinLoadsArg>,
}

impl FinArgs {
    /// With the gait `fin` and without `--anchored-fin`, the free fin's Radau IIA
    /// steps per beat and its loads; the flags checked together
    /// ([`fishturn::fin_swim::free_fin_options`]).
    pub fn free_fin(
        &self,
        g: &fishturn::gait::GaitSpec,
    ) -> anyhow::Result<Option<(usize, fishturn::fin_swim::FinLoads)>> {
        use fishturn::fin_swim::{free_fin_options, FinOption, FinOptionError, STEPS_PER_BEAT};
        let flag = |o: FinOption| match o {
            FinOption::Anchored => "--anchored-fin",
            FinOption::Steps => "--fin-steps",
            FinOption::Loads => "--fin-loads",
        };
        match free_fin_options(g.name, self.anchored_fin, self.fin_steps, self.fin_loads) {
            Ok(free) => {
                Ok(free.map(|(steps, loads)| (steps, loads.map_or(fishturn::fin_swim::FinLoads::Strip, Into::into))))
            }
            Err(FinOptionError::NotTheFin(o)) => {
                Err(usage(format!("{}: only with --gait fin (this run's gait is {})", flag(o), g.name)))
            }
            Err(FinOptionError::Anchored(o)) => Err(usage(format!(
                "{}: the anchored fin has no dynamics of its own to integrate (drop --anchored-fin)",
                flag(o)
            ))),
            Err(FinOptionError::Steps(n)) => Err(usage(format!(
                "--fin-steps {n}: expected {} to {} steps per beat",
                STEPS_PER_BEAT.0, STEPS_PER_BEAT.1
            ))),
        }
    }

    /// How the plant's fin is described in a run's table: empty for another gait.
    pub fn describe(&self, gait: &str) -> String {
        if gait != fishturn::fin_gait::SPEC.name {
            String::new()
        } else if self.anchored_fin {
            ", the fin's shape on the held body".to_string()
        } else {
            let steps = self.fin_steps.unwrap_or(fishturn::fin_swim::DEFAULT_STEPS_PER_BEAT);
            let loads = if self.fin_loads == Some(FinLoadsArg::Lighthill) { ", Lighthill's loads" } else { "" };
            format!(", the fin free ({steps} Radau IIA steps per beat{loads})")
        }
    }
}

/// `--step T:KEY=VALUE[,KEY=VALUE...]`: a change of gait parameters.
fn parse_step(g: &fishturn::gait::GaitSpec, text: &str) -> anyhow::Result<simulate::Change> {
    let bad = |why: String| usage(format!("--step {text}: {why}"));
    let Some((t, rest)) = text.split_once(':') else {
        return Err(bad("expected T:KEY=VALUE[,KEY=VALUE...] (T in seconds)".into()));
    };
    let t = fishturn::units::parse_value(t.trim()).map_err(|e| bad(format!("the time: {e}")))?;
    if t < 0.0 {
        return Err(bad(format!("the time {t} s is negative")));
    }
    let mut set: Vec<(usize, f64)> = Vec::new();
    for part in rest.split(',') {
        let Some((key, value)) = part.split_once('=') else {
            return Err(bad(format!("expected KEY=VALUE, got `{part}`")));
        };
        let key = key.trim();
        let Some(k) = g.index(key) else {
            return Err(bad(format!(
                "`{key}` is not a parameter of the {} gait (a step changes gait parameters: {})",
                g.name,
                g.parameters.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
            )));
        };
        let x = fishturn::units::parse_value(value.trim()).map_err(|e| bad(format!("`{key}`: {e}")))?;
        g.check(k, x).map_err(|e| bad(e.to_string()))?;
        if set.iter().any(|(j, _)| *j == k) {
            return Err(bad(format!("`{key}` is given twice")));
        }
        set.push((k, x));
    }
    Ok(simulate::Change { t, set })
}

/// The changes of `--schedule` and `--step`, in time order (a time given twice is refused).
fn changes(g: &fishturn::gait::GaitSpec, args: &SimulateArgs) -> anyhow::Result<Vec<simulate::Change>> {
    let mut all = match &args.schedule {
        Some(p) => {
            output::check_path("--schedule", p, &["csv"])?;
            let table = fishturn::data::Table::read(p).map_err(|e| usage(format!("--schedule: {e}")))?;
            table.schedule(g).map_err(|e| usage(format!("--schedule: {e}")))?
        }
        None => Vec::new(),
    };
    for text in &args.step {
        let c = parse_step(g, text)?;
        if all.iter().any(|d| d.t == c.t) {
            return Err(usage(format!("--step {text}: another change is already at {} s", c.t)));
        }
        all.push(c);
    }
    all.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok(all)
}

/// Where the run starts.
enum Initial {
    /// `(v, ω1, u)`
    State(f64, f64, f64),
    Root(usize),
}

/// `KEY=VALUE,...` pairs of finite numbers, each key one of `keys`.
pub(super) fn parse_pairs(flag: &str, text: &str, keys: &[&str]) -> anyhow::Result<Vec<(usize, f64)>> {
    let bad = |why: String| usage(format!("{flag} {text}: {why}"));
    let mut out = Vec::new();
    for part in text.split(',') {
        let Some((key, value)) = part.split_once('=') else {
            return Err(bad(format!("expected KEY=VALUE pairs ({}), got `{part}`", keys.join(", "))));
        };
        let x: f64 = value.trim().parse().map_err(|_| bad(format!("`{}` is not a number", value.trim())))?;
        if !x.is_finite() {
            return Err(bad(format!("`{}` is not finite", value.trim())));
        }
        let Some(k) = keys.iter().position(|k| *k == key.trim()) else {
            return Err(bad(format!("unknown key `{}` (expected {})", key.trim(), keys.join(", "))));
        };
        if out.iter().any(|(j, _)| *j == k) {
            return Err(bad(format!("`{}` is given twice", key.trim())));
        }
        out.push((k, x));
    }
    Ok(out)
}

pub(super) fn parse_sideslip(text: &str) -> anyhow::Result<(f64, f64)> {
    let pairs = parse_pairs("--sideslip", text, &["S_lat", "C_lat"])?;
    let get = |k: usize, name: &str| {
        let x = pairs.iter().find(|(j, _)| *j == k).map(|(_, x)| *x);
        match x {
            Some(x) if x > 0.0 => Ok(x),
            Some(x) => Err(usage(format!("--sideslip {text}: {name} must be positive, got {x}"))),
            None => Err(usage(format!("--sideslip {text}: {name} is missing (expected S_lat=A,C_lat=C)"))),
        }
    };
    Ok((get(0, "S_lat")?, get(1, "C_lat")?))
}

fn parse_initial(text: &str, sideslip: bool) -> anyhow::Result<Initial> {
    let bad = |why: String| usage(format!("--initial {text}: {why}"));
    if let Some(n) = text.trim().strip_prefix("root=") {
        let n: usize = n.trim().parse().map_err(|_| bad(format!("`{n}` is not a root number (0, 1, ...)")))?;
        return Ok(Initial::Root(n));
    }
    if !text.contains('=') {
        return Err(bad("expected KEY=VALUE pairs (v, omega1; u with --sideslip) or root=N".into()));
    }
    let mut state = [0.0; 3];
    for (k, x) in parse_pairs("--initial", text, &["v", "omega1", "u"])? {
        if k == 2 && !sideslip {
            return Err(bad("the lateral velocity `u` needs --sideslip or --body planar".into()));
        }
        state[k] = x;
    }
    Ok(Initial::State(state[0], state[1], state[2]))
}

/// The body's mass and inertia from `--mass`, `--inertia` or the planar body's own
/// (`simulate` and `follow`), checked with `--sideslip` and `--tolerance`.
pub(super) fn body_of_flags(
    planar: Option<fishturn::body::Body>,
    mass: Option<f64>,
    inertia: Option<f64>,
    sideslip: bool,
    tolerance: f64,
) -> anyhow::Result<(f64, f64)> {
    let (mass, inertia) = match (planar, mass, inertia) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(usage("--mass/--inertia: with --body planar the body's own M and J are used (--set M=..,J=..)"))
        }
        (Some(b), None, None) => (b.mass, b.inertia),
        (None, Some(m), Some(j)) => (m, j),
        (None, None, _) => return Err(usage("--mass: the body's mass in kg is required (or --body planar)")),
        (None, _, None) => {
            return Err(usage("--inertia: the body's yaw inertia in kg*m^2 is required (or --body planar)"))
        }
    };
    if planar.is_some() && sideslip {
        return Err(usage(
            "--sideslip: with --body planar the body's own lateral drag, lift and added masses are used",
        ));
    }
    for (flag, x) in [("--mass", mass), ("--inertia", inertia), ("--tolerance", tolerance)] {
        if !(x.is_finite() && x > 0.0) {
            return Err(usage(format!("{flag}: expected a positive finite number, got {x}")));
        }
    }
    Ok((mass, inertia))
}

/// Run `simulate`.
pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let (model, all_values) = gait_point(&args.point)?;
    let g = model.gait;
    let values = model.gait_values(&all_values).to_vec();
    let planar = model.body_of(&all_values);
    let f = values[g.index("f").expect("a common parameter")];
    let beat = 1.0 / f;
    // everything that can be checked is checked before any work
    let (mass, inertia) = body_of_flags(planar, args.mass, args.inertia, args.sideslip.is_some(), args.tolerance)?;
    let duration = args.duration.unwrap_or(400.0 * beat);
    let sample = args.sample.unwrap_or(beat / 8.0);
    for (flag, x) in [("--duration", duration), ("--sample", sample)] {
        if !(x.is_finite() && x > 0.0) {
            return Err(usage(format!("{flag}: expected a positive finite number of seconds, got {x}")));
        }
    }
    if let Some(p) = &args.out {
        output::check_path("--out", p, &["csv", "jsonl"])?;
    }
    if let Some(p) = &args.plot {
        output::check_figure_path("--plot", p)?;
    }
    let lateral = args.sideslip.as_deref().map(parse_sideslip).transpose()?;
    let (initial, u0) = match parse_initial(&args.initial, lateral.is_some() || planar.is_some())? {
        Initial::State(v, w1, u) => ((v, w1), u),
        Initial::Root(n) => {
            let report = model.turns(&all_values).map_err(|e| usage(format!("--initial root={n}: {e}")))?;
            let Some(r) = report.roots.get(n) else {
                return Err(usage(format!(
                    "--initial root={n}: the averaged model has {} steady turn(s) here{} (see `fishturn roots`)",
                    report.roots.len(),
                    if report.roots.is_empty() {
                        String::new()
                    } else {
                        format!(", numbered 0 to {}", report.roots.len() - 1)
                    }
                )));
            };
            ((r.v, r.omega1), r.planar.map_or(0.0, |p| p.u))
        }
    };
    let opts = Options {
        body: Body { mass, inertia },
        initial,
        duration,
        sample,
        drag: match args.drag {
            DragArg::Abs => Drag::Abs,
            DragArg::Square => Drag::Square,
        },
        tolerance: args.tolerance,
        sideslip: match planar {
            Some(b) => Some(Sideslip::of(&b, u0)),
            None => {
                lateral.map(|(area, coefficient)| Sideslip { area, coefficient, initial_u: u0, ..Default::default() })
            }
        },
    };
    opts.check(f).map_err(|e| usage(e.to_string()))?;
    let free_fin = args.fin.free_fin(g)?;
    let changes = changes(g, args)?;
    let segs = simulate::segments(g, &values, &changes, duration).map_err(|e| usage(e.to_string()))?;
    let scheduled = simulate::scheduled_parameters(&changes);
    // open the output before the work, so that an unwritable place fails first
    let mut sink = match &args.out {
        Some(p) => Some(output::Sink::open(Some(p)).map_err(|e| usage(format!("--out {}: {e:#}", p.display())))?),
        None => None,
    };
    let (sim, fin) = if let Some((fin_steps, loads)) = free_fin {
        let run =
            fishturn::fin_swim::simulate_segments(&segs, &opts, fin_steps, loads).map_err(|e| usage(e.to_string()))?;
        (run.simulation, Some(run.fin))
    } else {
        (simulate::simulate_segments(g, &segs, &opts).map_err(|e| usage(e.to_string()))?, None)
    };
    // the periodic turn of the nearest averaged root, with this body and drag
    let last_values = &segs.last().expect("at least one stretch").values;
    let periodic = fishturn::periodic::of_simulation(g, last_values, &opts, &sim.summary);
    let columns: Vec<(&str, usize)> = scheduled.iter().map(|&k| (g.parameters[k].name, k)).collect();
    if let (Some(sink), Some(p)) = (sink.as_mut(), &args.out) {
        let jsonl = p.extension().and_then(|e| e.to_str()) == Some("jsonl");
        write_trajectory(sink, &sim, fin.as_ref(), &columns, jsonl).context("writing the trajectory")?;
    }
    if let Some(p) = &args.plot {
        let circle = sim.summary.nearest.and_then(|n| {
            let r = n.root.radius?;
            let last = sim.samples.last()?;
            // the averaged model's circle through the final position, tangent to the final heading
            Some((last.x - r * last.heading.cos(), last.z - r * last.heading.sin(), r.abs()))
        });
        let fig = fishturn::plot::TrajectoryFigure {
            title: format!(
                "{} gait: simulated from {} (M = {} kg, J = {} kg·m²{})",
                g.name,
                args.initial,
                opts.body.mass,
                opts.body.inertia,
                if planar.is_some() {
                    ", planar body".to_string()
                } else {
                    args.sideslip.as_deref().map_or(String::new(), |t| format!(", sideslip {t}"))
                }
            ),
            samples: &sim.samples,
            beats: &sim.beats,
            circle,
            steady: sim.summary.nearest.map(|n| (n.root.v, n.root.omega1)),
        };
        output::write_atomically(p, |tmp| fishturn::plot::draw_trajectory(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?;
    }
    if let Some(sink) = sink {
        sink.commit()?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        let mut v = serde_json::json!({
            "gait": g.name,
            "mass": args.mass,
            "inertia": args.inertia,
            "initial": if lateral.is_some() {
                serde_json::json!({ "v": initial.0, "omega1": initial.1, "u": u0 })
            } else {
                serde_json::json!({ "v": initial.0, "omega1": initial.1 })
            },
            "tolerance": args.tolerance,
            "summary": sim.summary,
            "schedule": schedule_json(&columns, &sim),
        });
        if let Some(obj) = v.get_mut("summary").and_then(|s| s.as_object_mut()) {
            if g.name == fishturn::fin_gait::SPEC.name {
                obj.insert("fin".into(), fin_json(fin.as_ref()));
            }
            match &periodic {
                Some(o) => fishturn::periodic::insert(obj, o),
                None => {
                    obj.insert("periodic".into(), serde_json::Value::Null);
                    obj.insert("periodic_reason".into(), serde_json::json!("no averaged root"));
                }
            }
        }
        writeln!(out, "{v}")?;
    } else {
        write!(out, "{}", summary_table(g.name, args, opts.body, initial, &sim, periodic.as_ref()))?;
        if let Some(fin) = &fin {
            write!(out, "{}", fin_table(fin))?;
        }
        if !columns.is_empty() {
            write!(out, "{}", schedule_table(&columns, &sim))?;
        }
    }
    Ok(())
}

/// The free fin's part of the summary (`null` with `--anchored-fin`).
fn fin_json(fin: Option<&fishturn::fin_swim::FinMotion>) -> serde_json::Value {
    match fin {
        Some(f) => serde_json::json!({
            "free": true,
            "steps_per_beat": f.steps_per_beat,
            "loads": f.loads,
            "modes": f.modes,
            "curvature": f.curvature,
            "held_curvature": f.held_curvature,
        }),
        None => serde_json::json!({ "free": false }),
    }
}

/// The free fin's lines of the table.
fn fin_table(f: &fishturn::fin_swim::FinMotion) -> String {
    let (a, b) = (&f.curvature, &f.held_curvature);
    format!(
        "free fin ({} modes, {} Radau IIA steps per beat{}): mean curvature over the last beat amplitude {:.6e} 1/m, \
         phase {:+.4} deg, bias {:+.4e} 1/m, max {:.6e} 1/m; on the held body (the gait's shape, `fishturn fin`) \
         {:.6e} 1/m, {:+.4} deg, {:+.4e} 1/m, {:.6e} 1/m\n",
        f.modes,
        f.steps_per_beat,
        if f.loads == fishturn::fin_swim::FinLoads::Lighthill { ", Lighthill's loads" } else { "" },
        a.amplitude,
        a.phase.to_degrees(),
        a.bias,
        a.max.max(-a.min),
        b.amplitude,
        b.phase.to_degrees(),
        b.bias,
        b.max.max(-b.min)
    )
}

/// The trajectory, with the scheduled gait parameters in effect at each sample
/// as columns of their own (and the free fin's mean curvature).
fn write_trajectory(
    sink: &mut output::Sink,
    sim: &Simulation,
    fin: Option<&fishturn::fin_swim::FinMotion>,
    columns: &[(&str, usize)],
    jsonl: bool,
) -> anyhow::Result<()> {
    let mut line = String::new();
    let slip = sim.summary.sideslip.is_some();
    if !jsonl {
        let mut header = format!(
            "t,x,z,heading,v,omega1{}{}",
            if slip { ",u" } else { "" },
            if fin.is_some() { ",curvature" } else { "" }
        );
        for (name, _) in columns {
            let _ = write!(header, ",{name}");
        }
        writeln!(sink, "{header}")?;
    }
    for (i, s) in sim.samples.iter().enumerate() {
        line.clear();
        let curvature = fin.and_then(|f| f.samples.get(i).copied());
        if jsonl && columns.is_empty() && curvature.is_none() {
            line = serde_json::to_string(s)?;
        } else if jsonl {
            // the sample's fields and the scheduled parameters (in serde_json's key order)
            let mut v = serde_json::to_value(s)?;
            if let Some(obj) = v.as_object_mut() {
                if let Some(k) = curvature {
                    obj.insert("curvature".into(), serde_json::json!(k));
                }
                let values = sim.values_at(s.t);
                for &(name, k) in columns {
                    obj.insert(name.to_string(), serde_json::json!(values[k]));
                }
            }
            line = v.to_string();
        } else {
            let _ = write!(line, "{:e},{:e},{:e},{:e},{:e},{:e}", s.t, s.x, s.z, s.heading, s.v, s.omega1);
            if let Some(u) = s.u {
                let _ = write!(line, ",{u:e}");
            }
            if let Some(k) = curvature {
                let _ = write!(line, ",{k:e}");
            }
            let values = sim.values_at(s.t);
            for &(_, k) in columns {
                let _ = write!(line, ",{:e}", values[k]);
            }
        }
        writeln!(sink, "{line}")?;
    }
    Ok(())
}

/// `null` without a schedule, else each stretch's start, beats and scheduled values.
fn schedule_json(columns: &[(&str, usize)], sim: &Simulation) -> serde_json::Value {
    if columns.is_empty() {
        return serde_json::Value::Null;
    }
    let stretches: Vec<serde_json::Value> = sim
        .segments
        .iter()
        .map(|seg| {
            let mut o = serde_json::Map::new();
            o.insert("start".into(), serde_json::json!(seg.start));
            o.insert("beats".into(), serde_json::json!(seg.beats));
            for &(name, k) in columns {
                o.insert(name.into(), serde_json::json!(seg.values[k]));
            }
            serde_json::Value::Object(o)
        })
        .collect();
    serde_json::Value::Array(stretches)
}

/// The schedule as it took effect: each stretch's start and scheduled values.
fn schedule_table(columns: &[(&str, usize)], sim: &Simulation) -> String {
    let mut t = format!(
        "schedule ({} stretch{}; a change takes effect at the next beat boundary; the means above are the last \
         stretch's):\n",
        sim.segments.len(),
        if sim.segments.len() == 1 { "" } else { "es" }
    );
    for seg in &sim.segments {
        let values: Vec<String> = columns.iter().map(|&(name, k)| format!("{name} = {}", seg.values[k])).collect();
        let beats = seg.beats.map_or("to the end".to_string(), |b| format!("{b} beats"));
        let _ = writeln!(t, "  from {:>10.4} s ({beats}): {}", seg.start, values.join(", "));
    }
    t
}

fn pct(x: f64) -> String {
    format!("{:+.3} %", 100.0 * x)
}

fn summary_table(
    gait: &str,
    args: &SimulateArgs,
    body: Body,
    initial: (f64, f64),
    sim: &Simulation,
    periodic: Option<&fishturn::periodic::Outcome>,
) -> String {
    let s = &sim.summary;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "simulate {gait} ({}): M = {} kg, J = {} kg·m², drag {}, from v = {:e} m/s, omega1 = {:e} rad/s",
        args.point.preset,
        body.mass,
        body.inertia,
        match s.drag {
            Drag::Abs => "v|v|",
            Drag::Square => "v² (as the averaged model)",
        },
        initial.0,
        initial.1
    );
    let over = if s.beats_averaged == 0 {
        "means over the time reached".to_string()
    } else {
        format!("cycle means over the last {}", s.beats_averaged)
    };
    let _ = writeln!(
        t,
        "{} s = {} whole beats{}; {over}:",
        s.duration,
        s.beats,
        if s.blew_up { " (then blew up)" } else { "" },
    );
    let near = s.nearest;
    let root_label =
        near.map_or("averaged model: no steady turn".to_string(), |n| format!("averaged root #{}", n.index));
    let exact = periodic.and_then(|o| o.as_ref().ok());
    let _ = writeln!(
        t,
        "  {:<10} {:>16}   {:>16}   {:>10}   {:>16}   difference",
        "",
        "simulated",
        root_label,
        "difference",
        if exact.is_some() { "periodic turn" } else { "" }
    );
    let row = |t: &mut String, name: &str, unit: &str, sim: Option<f64>, root: Option<f64>, exact: Option<f64>| {
        let f = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:+.6e}"));
        let rel = |a: Option<f64>, b: Option<f64>| a.zip(b).map_or(String::new(), |(a, b)| pct((a - b) / b));
        let periodic = match exact {
            Some(_) => format!("   {:>16}   {:>10}", f(exact), rel(sim, exact)),
            None => String::new(),
        };
        let _ =
            writeln!(t, "  {:<10} {:>16}   {:>16}   {:>10}{periodic}  [{unit}]", name, f(sim), f(root), rel(sim, root));
    };
    row(&mut t, "omega1", "rad/s", Some(s.mean_omega1), near.map(|n| n.root.omega1), exact.map(|p| p.omega1));
    row(&mut t, "v", "m/s", Some(s.mean_v), near.map(|n| n.root.v), exact.map(|p| p.v));
    row(&mut t, "R", "m", s.radius, near.and_then(|n| n.root.radius), exact.and_then(|p| p.radius));
    row(&mut t, "T1", "s", s.period, near.and_then(|n| n.root.period), exact.and_then(|p| p.period));
    let _ = writeln!(
        t,
        "within the last beat{}: omega1 peak-to-peak {:.4e} rad/s, v peak-to-peak {:.4e} m/s",
        if s.beats == 0 { " (or the time reached)" } else { "" },
        s.pp_omega1,
        s.pp_v
    );
    if let Some(slip) = &s.sideslip {
        let root_u = near.and_then(|n| n.root.planar).map(|p| p.u);
        let _ = writeln!(
            t,
            "sideslip (S_lat = {} m², C_lat = {}): mean u {:+.6e} m/s{}{}, peak-to-peak {:.4e} m/s, drift angle {:+.4} \
             deg (R: the path's speed over the turn rate)",
            slip.area,
            slip.coefficient,
            slip.mean_u,
            root_u.map_or(String::new(), |u| format!(" (averaged root {u:+.6e})")),
            exact.and_then(|p| p.u).map_or(String::new(), |u| format!(" (periodic turn {u:+.6e})")),
            slip.pp_u,
            slip.drift_angle.to_degrees()
        );
    }
    if let (Some(n), Some(b)) = (near, s.body_stability) {
        let _ = writeln!(
            t,
            "averaged root #{}: {} for this body (with the tail's added mass); {} from the balance alone",
            n.index,
            b.as_str(),
            n.root.stability.as_str()
        );
    }
    match periodic {
        Some(Ok(p)) => {
            let mu = p.multipliers.first().map_or(f64::NAN, |m| m[0].hypot(m[1]));
            let _ = writeln!(
                t,
                "periodic turn of root #{} (the time-domain model's steady turn, docs/periodic.md): {}, largest \
                 Floquet multiplier {mu:.6}; R there is the circle through the beat-start positions",
                p.root,
                p.stability.as_str()
            );
        }
        Some(Err(f)) => {
            let _ = writeln!(t, "periodic turn of the nearest root: none ({f})");
        }
        None => {}
    }
    if s.blew_up {
        let _ = writeln!(
            t,
            "BLEW UP at t = {:.6e} s: v and omega1 grew without bound (the balance is quadratic: away from a \
             stable turn the motion can leave every bounded state in finite time); the means above are over \
             the beats reached",
            s.duration
        );
    } else if s.settled {
        let _ = writeln!(t, "settled: yes (the last two beats' means differ by {:.1e})", s.last_change);
    } else {
        let _ = writeln!(
            t,
            "settled: NO (the last two beats' means differ by {:.1e}, above 1e-6): simulate longer with --duration",
            s.last_change
        );
    }
    let _ = writeln!(
        t,
        "integration: {} steps ({} rejected), {} evaluations; tail forcing tabulated at {} phases",
        s.counts.steps, s.counts.rejected, s.counts.evaluations, s.forcing_nodes
    );
    t
}
