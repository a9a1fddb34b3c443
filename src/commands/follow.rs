//! `fishturn follow`: closed-loop runs of the time-domain model, a controller
//! setting one gait parameter at every beat boundary (docs/control.md).

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use fishturn::follow::{self as fl, FollowOptions, Gains, SpeedHold, Task};
use fishturn::simulate::{Body, Drag, Options, Sideslip, DEFAULT_TOLERANCE};

use super::simulate::{body_of_flags, parse_pairs, parse_sideslip, DragArg, FinArgs};
use super::{gait_point, output, usage, PointArgs};

/// Arguments of `follow`.
#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("task").required(true).args(["heading", "turn_rate", "circle", "waypoints"])))]
pub struct FollowArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Task: turn to and hold the heading DEG (degrees, or with a `rad` suffix; the start heads
    /// along +z at 0; the turn goes the shorter way).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub heading: Option<String>,
    /// Task: hold the turn rate W in rad/s (signed: positive counter-clockwise).
    #[arg(long, value_name = "W", allow_hyphen_values = true)]
    pub turn_rate: Option<f64>,
    /// Task: orbit at the signed radius R in metres (the sign of the turn rate, as `roots` prints
    /// R) about --centre, by integral line-of-sight guidance.
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    pub circle: Option<f64>,
    /// The circle's centre `X,Z` in metres [default: the centre of the circle tangent to the start].
    #[arg(long, value_name = "X,Z", allow_hyphen_values = true, requires = "circle")]
    pub centre: Option<String>,
    /// Task: follow the legs from the start through the waypoints of FILE.csv (columns `x`, `z` in
    /// metres, in order), by integral line-of-sight guidance, switching within --acceptance.
    #[arg(long, value_name = "FILE.csv")]
    pub waypoints: Option<PathBuf>,
    /// The gait parameter the controller sets once per beat.
    #[arg(long, value_name = "NAME", default_value = "theta_b")]
    pub actuate: String,
    /// The range it may set: `LO:HI` (SI, angles may carry `deg`) [default: its declared range].
    #[arg(long, value_name = "LO:HI", allow_hyphen_values = true)]
    pub limits: Option<String>,
    /// Feedback alone (about straight swimming), without the steady-turn map's feedforward.
    #[arg(long)]
    pub no_feedforward: bool,
    /// Feedback gains instead of the designed ones: `kp=..,ki=..,kd=..` (turn-rate units: 1/s, 1/s²,
    /// 1; a key left out keeps its designed value).
    #[arg(long, value_name = "kp=..,ki=..,kd=..")]
    pub gains: Option<String>,
    /// The model the controller's maps are built from: `paper` (the paper's balance) or `planar`
    /// (the free planar body's steady turns, sideslip included; needs --body planar). The paper's is
    /// the default: at the planar presets it is the better feedforward (docs/control.md).
    #[arg(long, value_name = "paper|planar")]
    pub map: Option<String>,
    /// Build the controller's map and gains with this parameter changed (repeatable): a wrong model
    /// of the fish, for example `--map-set Cd=0.065`.
    #[arg(long, value_name = "KEY=VALUE")]
    pub map_set: Vec<String>,
    /// Look-ahead distance of the line-of-sight guidance in metres [default: max(4 U/λ, 2 R_min)].
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub lookahead: Option<f64>,
    /// Acceptance radius of a waypoint in metres [default: half the look-ahead].
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub acceptance: Option<f64>,
    /// Also hold the forward speed V in m/s with the beat frequency (a second loop: feedforward
    /// from the straight speed's map over f, PI from the linearised surge), while --actuate steers.
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// The frequencies the speed loop may set: `LO:HI` in Hz [default: half to twice the gait's f,
    /// within f's range].
    #[arg(long, value_name = "LO:HI", allow_hyphen_values = true, requires = "speed")]
    pub frequency_limits: Option<String>,
    /// Half-width of the settling band of the heading task, in degrees.
    #[arg(long, value_name = "DEG", default_value_t = 2.0, allow_hyphen_values = true)]
    pub band: f64,
    /// Body mass M in kg (positive); with --body planar the body's M is used.
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// Yaw moment of inertia J about O′ in kg·m² (positive); with --body planar the body's J.
    #[arg(long, value_name = "KGM2", allow_hyphen_values = true)]
    pub inertia: Option<f64>,
    /// Let the paper's body slip sideways against the lateral drag ½·ρ·S_lat·C_lat·u·|u| (the
    /// controller still steers by the paper's map).
    #[arg(long, value_name = "S_lat=A,C_lat=C")]
    pub sideslip: Option<String>,
    /// Initial state `v=V,omega1=W` (m/s, rad/s; with sideslip also `u=U`) [default: straight
    /// swimming at the map's speed].
    #[arg(long, value_name = "STATE")]
    pub initial: Option<String>,
    /// Simulated time in seconds [default: heading and turn rate 200 beats; circle five orbits;
    /// waypoints three times the path at the straight speed, plus 200 beats].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Interval of the trajectory's samples in seconds [default: 1/8 of a beat].
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    pub sample: Option<f64>,
    /// Drag law of the body.
    #[arg(long, value_enum, default_value = "abs")]
    pub drag: DragArg,
    /// Relative tolerance of the integrator.
    #[arg(long, value_name = "RTOL", default_value_t = DEFAULT_TOLERANCE, allow_hyphen_values = true)]
    pub tolerance: f64,
    /// Write the trajectory (t,x,z,heading,v,omega1[,u],<parameter>,reference[,cross_track]) to
    /// FILE.csv or FILE.jsonl (atomically).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Draw the path with the path asked for, the heading with its reference and the commanded
    /// parameter against time, to FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub fin: FinArgs,
    /// Print the summary as one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The waypoints of a CSV file with columns `x`, `z`.
/// Waypoints, the table they came from and its `x` column (for errors naming a row).
type Waypoints = (Vec<(f64, f64)>, fishturn::data::Table, usize);

fn read_waypoints(p: &std::path::Path) -> anyhow::Result<Waypoints> {
    output::check_path("--waypoints", p, &["csv"])?;
    let t = fishturn::data::Table::read(p).map_err(|e| usage(format!("--waypoints: {e}")))?;
    let (cx, cz) = (
        t.column("x").map_err(|e| usage(format!("--waypoints: {e}")))?,
        t.column("z").map_err(|e| usage(format!("--waypoints: {e}")))?,
    );
    let (x, z) = (
        t.numbers(cx).map_err(|e| usage(format!("--waypoints: {e}")))?,
        t.numbers(cz).map_err(|e| usage(format!("--waypoints: {e}")))?,
    );
    if x.is_empty() {
        return Err(usage(format!("--waypoints {}: no rows (expected columns x, z in metres)", p.display())));
    }
    Ok((x.into_iter().zip(z).collect(), t, cx))
}

/// Run `follow`.
pub fn run(args: &FollowArgs) -> anyhow::Result<()> {
    let (model, all_values) = gait_point(&args.point)?;
    let g = model.gait;
    let values = model.gait_values(&all_values).to_vec();
    let planar = model.body_of(&all_values);
    let fi = g.index("f").expect("a common parameter");
    let beat = 1.0 / values[fi];
    // everything that can be checked is checked before any work
    let free_fin = args.fin.free_fin(g)?;
    let (mass, inertia) = body_of_flags(planar, args.mass, args.inertia, args.sideslip.is_some(), args.tolerance)?;
    let actuate = g.index(&args.actuate).ok_or_else(|| {
        usage(format!(
            "--actuate {}: not a parameter of the {} gait (one of {})",
            args.actuate,
            g.name,
            g.parameters.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
        ))
    })?;
    let spec = &g.parameters[actuate];
    let limits = match &args.limits {
        None => (spec.min, spec.max),
        Some(text) => {
            let bad = |why: String| usage(format!("--limits {text}: {why}"));
            let (a, b) = text.split_once(':').ok_or_else(|| bad("expected LO:HI".into()))?;
            let a = fishturn::units::parse_value(a).map_err(&bad)?;
            let b = fishturn::units::parse_value(b).map_err(&bad)?;
            for x in [a, b] {
                g.check(actuate, x).map_err(|e| bad(e.to_string()))?;
            }
            if a >= b || a.is_nan() || b.is_nan() {
                return Err(bad(format!("LO ({a}) must be below HI ({b})")));
            }
            (a, b)
        }
    };
    let heading = match &args.heading {
        None => None,
        Some(text) => {
            let t = text.trim();
            let x = if t.ends_with("deg") || t.ends_with("rad") {
                fishturn::units::parse_value(t)
            } else {
                t.parse::<f64>().map(f64::to_radians).map_err(|_| format!("`{t}` is not a number"))
            }
            .map_err(|e| usage(format!("--heading {text}: {e}")))?;
            if !x.is_finite() {
                return Err(usage(format!("--heading {text}: expected a finite angle in degrees")));
            }
            Some(x)
        }
    };
    let mut waypoint_rows = None;
    let task = if let Some(h) = heading {
        Task::Heading(h)
    } else if let Some(w) = args.turn_rate {
        if !w.is_finite() {
            return Err(usage(format!("--turn-rate: expected a finite turn rate in rad/s, got {w}")));
        }
        Task::TurnRate(w)
    } else if let Some(r) = args.circle {
        if !(r.is_finite() && r != 0.0) {
            return Err(usage(format!("--circle: expected a finite non-zero radius in metres, got {r}")));
        }
        let centre = match &args.centre {
            None => None,
            Some(text) => {
                let bad = || usage(format!("--centre {text}: expected X,Z (two finite numbers, metres)"));
                let (a, b) = text.split_once(',').ok_or_else(bad)?;
                let (a, b): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
                if !(a.is_finite() && b.is_finite()) {
                    return Err(bad());
                }
                Some((a, b))
            }
        };
        Task::Circle { radius: r, centre }
    } else {
        let p = args.waypoints.as_ref().expect("clap requires one task");
        let (points, table, cx) = read_waypoints(p)?;
        waypoint_rows = Some((table, cx));
        Task::Waypoints(points)
    };
    let gains_pairs = args.gains.as_deref().map(|t| parse_pairs("--gains", t, &["kp", "ki", "kd"])).transpose()?;
    if let Some(pairs) = &gains_pairs {
        for &(_, x) in pairs {
            if x < 0.0 {
                return Err(usage(format!(
                    "--gains {}: gains must be non-negative",
                    args.gains.as_deref().unwrap_or("")
                )));
            }
        }
    }
    let map_values = if args.map_set.is_empty() {
        None
    } else {
        let mut mv = values.clone();
        for s in &args.map_set {
            g.set(&mut mv, s).map_err(|e| usage(format!("--map-set {s}: {e}")))?;
        }
        Some(mv)
    };
    for (flag, x) in [("--lookahead", args.lookahead), ("--acceptance", args.acceptance)] {
        if let Some(x) = x {
            if !(x.is_finite() && x > 0.0) {
                return Err(usage(format!("{flag}: expected a positive distance in metres, got {x}")));
            }
        }
    }
    if !(args.band.is_finite() && args.band > 0.0) {
        return Err(usage(format!("--band: expected a positive angle in degrees, got {}", args.band)));
    }
    let speed = match args.speed {
        None => None,
        Some(v) => {
            if !(v.is_finite() && v > 0.0) {
                return Err(usage(format!("--speed: expected a positive forward speed in m/s, got {v}")));
            }
            if actuate == fi {
                return Err(usage("--speed: the frequency cannot both steer (--actuate f) and hold the speed"));
            }
            let fspec = &g.parameters[fi];
            let limits = match &args.frequency_limits {
                None => ((0.5 * values[fi]).max(fspec.min), (2.0 * values[fi]).min(fspec.max)),
                Some(text) => {
                    let bad = |why: String| usage(format!("--frequency-limits {text}: {why}"));
                    let (a, b) = text.split_once(':').ok_or_else(|| bad("expected LO:HI in Hz".into()))?;
                    let a: f64 = a.trim().parse().map_err(|_| bad(format!("`{a}` is not a number")))?;
                    let b: f64 = b.trim().parse().map_err(|_| bad(format!("`{b}` is not a number")))?;
                    for x in [a, b] {
                        g.check(fi, x).map_err(|e| bad(e.to_string()))?;
                    }
                    if a >= b || a.is_nan() || b.is_nan() {
                        return Err(bad(format!("LO ({a}) must be below HI ({b})")));
                    }
                    (a, b)
                }
            };
            Some(SpeedHold { target: v, limits })
        }
    };
    let map_body =
        match args.map.as_deref() {
            None | Some("paper") => None,
            Some("planar") => Some(planar.ok_or_else(|| {
                usage("--map planar: the planar map needs the planar body's values: add --body planar")
            })?),
            Some(other) => return Err(usage(format!("--map {other}: expected `paper` or `planar`"))),
        };
    let sample = args.sample.unwrap_or(beat / 8.0);
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(usage(format!("--duration: expected a positive finite number of seconds, got {d}")));
        }
    }
    if !(sample.is_finite() && sample > 0.0) {
        return Err(usage(format!("--sample: expected a positive finite number of seconds, got {sample}")));
    }
    if let Some(p) = &args.out {
        output::check_path("--out", p, &["csv", "jsonl"])?;
    }
    if let Some(p) = &args.plot {
        output::check_figure_path("--plot", p)?;
    }
    let lateral = args.sideslip.as_deref().map(parse_sideslip).transpose()?;
    let mut opts = FollowOptions {
        task,
        actuate,
        limits,
        feedforward: !args.no_feedforward,
        gains: None,
        map_values,
        lookahead: args.lookahead,
        acceptance: args.acceptance,
        band: args.band.to_radians(),
        speed,
        map_body,
    };
    let mut plant = Options {
        body: Body { mass, inertia },
        initial: (0.0, 0.0),
        duration: args.duration.unwrap_or(200.0 * beat),
        sample,
        drag: match args.drag {
            DragArg::Abs => Drag::Abs,
            DragArg::Square => Drag::Square,
        },
        tolerance: args.tolerance,
        sideslip: None,
    };
    // the controller first: its map gives the default start and duration
    let d = fl::design(g, &values, &plant, &opts).map_err(|e| usage(e.to_string()))?;
    if let Some(pairs) = gains_pairs {
        let mut gn = [d.gains.kp, d.gains.ki, d.gains.kd];
        for (k, x) in pairs {
            gn[k] = x;
        }
        opts.gains = Some(Gains { kp: gn[0], ki: gn[1], kd: gn[2] });
    }
    let slip = lateral.is_some() || planar.is_some();
    let (v0, w0, u0) = match &args.initial {
        None => (d.speed, 0.0, 0.0),
        Some(text) => {
            let mut s = [d.speed, 0.0, 0.0];
            for (k, x) in parse_pairs("--initial", text, &["v", "omega1", "u"])? {
                if k == 2 && !slip {
                    return Err(usage(format!("--initial {text}: `u` needs --sideslip or --body planar")));
                }
                s[k] = x;
            }
            (s[0], s[1], s[2])
        }
    };
    plant.initial = (v0, w0);
    plant.sideslip = match planar {
        Some(b) => Some(Sideslip::of(&b, u0)),
        None => lateral.map(|(area, coefficient)| Sideslip { area, coefficient, initial_u: u0, ..Default::default() }),
    };
    if args.duration.is_none() {
        plant.duration = fl::default_duration(&opts.task, &d, beat);
    }
    let mut sink = match &args.out {
        Some(p) => Some(output::Sink::open(Some(p)).map_err(|e| usage(format!("--out {}: {e:#}", p.display())))?),
        None => None,
    };
    let run = match free_fin {
        None => fl::follow(g, &values, &plant, &opts),
        Some((steps, loads)) => fl::follow_free_fin(&values, &plant, &opts, steps, loads),
    };
    let run = run.map_err(|e| match (&e, &waypoint_rows) {
        // a waypoint too close: its file, line and column
        (fl::FollowError::TooClose { index, .. }, Some((table, cx))) => {
            usage(format!("--waypoints: {}", table.error_at(*index, *cx, e.to_string())))
        }
        _ => usage(flag_of(&opts.task, &e)),
    })?;
    let name = g.parameters[actuate].name;
    let angle = spec.unit == "rad";
    if let (Some(sink), Some(p)) = (sink.as_mut(), &args.out) {
        let jsonl = p.extension().and_then(|e| e.to_str()) == Some("jsonl");
        write_trajectory(sink, &run, name, jsonl).context("writing the trajectory")?;
    }
    if let Some(p) = &args.plot {
        let reference_path = match &opts.task {
            Task::Circle { radius, centre } => {
                let (cx, cz) = centre.unwrap_or((-radius, 0.0));
                (0..=360)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / 360.0;
                        (cx + radius.abs() * a.cos(), cz + radius.abs() * a.sin())
                    })
                    .collect()
            }
            Task::Waypoints(p) => std::iter::once((0.0, 0.0)).chain(p.iter().copied()).collect(),
            _ => Vec::new(),
        };
        let scale = if angle { 180.0 / std::f64::consts::PI } else { 1.0 };
        let fig = fishturn::plot::FollowFigure {
            title: format!("{} gait: follow {} ({})", g.name, task_text(&opts.task), plant_text(args, &plant)),
            samples: &run.samples,
            beats: &run.beats,
            reference_path,
            command_label: format!("{name} [{}]", if angle { "deg" } else { spec.unit }),
            command_scale: scale,
            limits: (limits.0 * scale, limits.1 * scale),
        };
        output::write_atomically(p, |tmp| fishturn::plot::draw_follow(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?;
    }
    if let Some(sink) = sink {
        sink.commit()?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        let v = serde_json::json!({
            "gait": g.name,
            "task": task_json(&opts.task),
            "actuate": name,
            "limits": [limits.0, limits.1],
            "initial": { "v": v0, "omega1": w0, "u": slip.then_some(u0) },
            "sideslip": plant.sideslip.is_some(),
            "fin": (g.name == fishturn::fin_gait::SPEC.name)
                .then(|| serde_json::json!({
                    "free": free_fin.is_some(),
                    "steps_per_beat": free_fin.map(|f| f.0),
                    "loads": free_fin.map(|f| f.1),
                })),
            "controller": {
                "feedforward": run.design.feedforward,
                "gains": run.design.gains,
                "designed": run.design.designed,
                "lambda": run.design.lambda,
                "yaw_time_constant": run.design.yaw_time_constant,
                "slope": run.design.slope,
                "neutral": run.design.neutral,
                "speed": run.design.speed,
                "rate_limit": run.design.rate_limit,
                "min_radius": run.design.min_radius,
                "lookahead": run.design.lookahead,
                "acceptance": run.design.acceptance,
                "kappa": run.design.kappa,
                "map_range": [run.design.map.range().0, run.design.map.range().1],
                "map_rates": [run.design.map.rate_range().0, run.design.map.rate_range().1],
                "map_cut": run.design.map.cut,
                "speed_hold": run.design.speed_hold,
            },
            "summary": run.summary,
        });
        writeln!(out, "{v}")?;
    } else {
        write!(out, "{}", summary_table(g.name, args, &opts, &plant, &run, angle))?;
    }
    Ok(())
}

/// The flag a follow error is about, and the message.
fn flag_of(task: &Task, e: &fl::FollowError) -> String {
    match e {
        fl::FollowError::TooClose { .. } => format!("--waypoints: {e}"),
        fl::FollowError::Options(_) => e.to_string(),
        fl::FollowError::Map(_) => format!("--actuate: {e}"),
        fl::FollowError::Task(_) => format!("--{}: {e}", task.name()),
    }
}

fn task_text(task: &Task) -> String {
    match task {
        Task::Heading(h) => format!("heading {:.4} deg", h.to_degrees()),
        Task::TurnRate(w) => format!("turn rate {w} rad/s"),
        Task::Circle { radius, centre } => {
            let (cx, cz) = centre.unwrap_or((-radius, 0.0));
            format!("circle R = {radius} m about ({cx}, {cz})")
        }
        Task::Waypoints(p) => format!("{} waypoints", p.len()),
    }
}

fn task_json(task: &Task) -> serde_json::Value {
    match task {
        Task::Heading(h) => serde_json::json!({ "heading": h }),
        Task::TurnRate(w) => serde_json::json!({ "turn_rate": w }),
        Task::Circle { radius, centre } => {
            let (cx, cz) = centre.unwrap_or((-radius, 0.0));
            serde_json::json!({ "circle": radius, "centre": [cx, cz] })
        }
        Task::Waypoints(p) => serde_json::json!({ "waypoints": p }),
    }
}

fn plant_text(args: &FollowArgs, plant: &Options) -> String {
    let fin = args.fin.describe(&args.point.gait);
    format!(
        "M = {} kg, J = {} kg·m²{}{fin}",
        plant.body.mass,
        plant.body.inertia,
        if args.point.body == "planar" {
            ", planar body".to_string()
        } else {
            args.sideslip.as_deref().map_or(String::new(), |t| format!(", sideslip {t}"))
        }
    )
}

fn write_trajectory(sink: &mut output::Sink, run: &fl::Follow, name: &str, jsonl: bool) -> anyhow::Result<()> {
    let slip = run.samples.first().is_some_and(|s| s.u.is_some());
    let path = run.samples.first().is_some_and(|s| s.cross_track.is_some());
    let holding = run.samples.first().is_some_and(|s| s.frequency.is_some());
    if !jsonl {
        writeln!(
            sink,
            "t,x,z,heading,v,omega1{}{}{}",
            if slip { ",u" } else { "" },
            format_args!(",{name}{}", if holding { ",f" } else { "" }),
            format_args!(",reference{}", if path { ",cross_track" } else { "" })
        )?;
    }
    let mut line = String::new();
    for s in &run.samples {
        line.clear();
        if jsonl {
            let mut v = serde_json::to_value(s)?;
            if let Some(obj) = v.as_object_mut() {
                let c = obj.remove("command").unwrap_or_default();
                obj.insert(name.to_string(), c);
                if let Some(f) = obj.remove("frequency") {
                    obj.insert("f".into(), f);
                }
            }
            line = v.to_string();
        } else {
            let _ = write!(line, "{:e},{:e},{:e},{:e},{:e},{:e}", s.t, s.x, s.z, s.heading, s.v, s.omega1);
            if let Some(u) = s.u {
                let _ = write!(line, ",{u:e}");
            }
            let _ = write!(line, ",{:e}", s.command);
            if let Some(f) = s.frequency {
                let _ = write!(line, ",{f:e}");
            }
            let _ = write!(line, ",{:e}", s.reference);
            if let Some(c) = s.cross_track {
                let _ = write!(line, ",{c:e}");
            }
        }
        writeln!(sink, "{line}")?;
    }
    Ok(())
}

fn summary_table(
    gait: &str,
    args: &FollowArgs,
    opts: &FollowOptions,
    plant: &Options,
    run: &fl::Follow,
    angle: bool,
) -> String {
    let d = &run.design;
    let s = &run.summary;
    let name = d.map.name;
    // (a rounding-sized neutral prints as 0, not -0.0000)
    let show = |x: f64| {
        let x = if x.abs() < 1e-12 { 0.0 } else { x };
        if angle {
            format!("{:.4} deg", x.to_degrees())
        } else {
            format!("{x:.6}")
        }
    };
    let mut t = String::new();
    let _ = writeln!(
        t,
        "follow {gait} ({}): {}; {} in [{}, {}]; {}",
        args.point.preset,
        task_text(&opts.task),
        name,
        show(opts.limits.0),
        show(opts.limits.1),
        plant_text(args, plant)
    );
    let (lo, hi) = d.map.range();
    let (wl, wh) = d.map.rate_range();
    let _ = writeln!(
        t,
        "steady-turn map ({}{}): {name} from {} to {}{}, turn rates {wl:+.6} to {wh:+.6} rad/s; straight at {name} = \
         {}, speed {:.6} m/s, slope K = {:+.6} rad/s per {}",
        if opts.map_body.is_some() { "the planar body's steady turns" } else { "the paper's model" },
        if opts.map_values.is_some() { ", built with --map-set" } else { "" },
        show(lo),
        show(hi),
        if d.map.cut { " (the forward stable branch ends inside the limits)" } else { "" },
        show(d.neutral),
        d.speed,
        d.slope,
        if angle { "rad" } else { "unit" }
    );
    let _ = writeln!(
        t,
        "controller: feedforward {}; gains kp = {:.6} 1/s, ki = {:.6} 1/s², kd = {:.6} ({}); yaw time constant T = \
         {:.6} s, λ = {:.6} 1/s",
        if d.feedforward { "from the map" } else { "off (--no-feedforward)" },
        d.gains.kp,
        d.gains.ki,
        d.gains.kd,
        if d.designed { "designed: the poles of the linearised yaw loop at -λ" } else { "given" },
        d.yaw_time_constant,
        d.lambda
    );
    if matches!(opts.task, Task::Circle { .. } | Task::Waypoints(_)) {
        let _ = writeln!(
            t,
            "guidance: integral line-of-sight, look-ahead {:.6} m, integral gain κ = {:.6} m/s{}",
            d.lookahead,
            d.kappa,
            if matches!(opts.task, Task::Waypoints(_)) {
                format!(", acceptance radius {:.6} m", d.acceptance)
            } else {
                String::new()
            }
        );
    }
    let _ = writeln!(
        t,
        "run: {:.6} s, {} beats{}; command from {} to {}, held at a limit in {} beat(s)",
        s.duration,
        s.beats,
        if s.blew_up { " (then BLEW UP)" } else { "" },
        show(s.command_range.0),
        show(s.command_range.1),
        s.saturated_beats
    );
    if let Some(why) = &s.infeasible {
        let _ = writeln!(t, "SATURATED: {why}; the fish does the nearest it can");
    }
    let deg = |x: f64| x.to_degrees();
    match &opts.task {
        Task::Heading(_) => {
            let _ = match (s.settling_time, s.settling_beats) {
                (Some(ts), Some(b)) => writeln!(
                    t,
                    "heading: within ±{} deg of the target from {ts:.4} s on ({b} beats)",
                    opts.band.to_degrees()
                ),
                _ => writeln!(t, "heading: NOT settled within ±{} deg by the end of the run", opts.band.to_degrees()),
            };
            let _ = writeln!(
                t,
                "  (on each beat's mean heading) overshoot {:.4} %, final error {:+.4e} deg; the head's wobble within \
                 the last beat {:.4} deg peak-to-peak\n  error from the reference: RMS {:.4} deg, largest {:.4} deg",
                100.0 * s.overshoot.unwrap_or(0.0),
                deg(s.final_error.unwrap_or(0.0)),
                deg(s.wobble.unwrap_or(0.0)),
                deg(s.rms_error.unwrap_or(0.0)),
                deg(s.max_error.unwrap_or(0.0))
            );
        }
        Task::TurnRate(w) => {
            let _ = writeln!(
                t,
                "turn rate: mean over the last 10 beats {} rad/s ({} from the command {w}); every beat within 2 % {}",
                s.mean_rate.map_or("—".into(), |m| format!("{m:+.6e}")),
                s.rate_error.map_or("—".into(), |e| format!("{:+.3e} %", 100.0 * e)),
                s.rate_settling_time.map_or("NOT reached".into(), |ts| format!("from {ts:.4} s on"))
            );
            let _ = writeln!(
                t,
                "  heading error from the reference: RMS {:.4} deg, largest {:.4} deg",
                deg(s.rms_error.unwrap_or(0.0)),
                deg(s.max_error.unwrap_or(0.0))
            );
        }
        Task::Circle { radius, .. } => {
            let _ = writeln!(
                t,
                "circle (second half of the run): fitted radius {} m ({} from |R| = {}); cross-track RMS {} m, largest {} m",
                s.measured_radius.map_or("—".into(), |r| format!("{r:.6}")),
                s.radius_error.map_or("—".into(), |e| format!("{:+.4} %", 100.0 * e)),
                radius.abs(),
                s.rms_cross_track.map_or("—".into(), |x| format!("{x:.4e}")),
                s.max_cross_track.map_or("—".into(), |x| format!("{x:.4e}"))
            );
        }
        Task::Waypoints(_) => {
            let reached = s.waypoints.iter().filter(|w| w.reached.is_some()).count();
            let missed = s.waypoints.iter().filter(|w| w.missed).count();
            let _ = writeln!(
                t,
                "waypoints: {reached} of {} reached, {missed} missed{}; cross-track RMS {} m, largest {} m",
                s.waypoints.len(),
                if reached + missed < s.waypoints.len() { " (the run ended first)" } else { "" },
                s.rms_cross_track.map_or("—".into(), |x| format!("{x:.4e}")),
                s.max_cross_track.map_or("—".into(), |x| format!("{x:.4e}"))
            );
            for (i, w) in s.waypoints.iter().enumerate() {
                let _ = writeln!(
                    t,
                    "  {i}: ({}, {}) {}",
                    w.at.0,
                    w.at.1,
                    match (w.reached, w.missed) {
                        (Some(ts), _) => format!("reached at {ts:.4} s"),
                        (None, true) => "MISSED".into(),
                        _ => "not reached".into(),
                    }
                );
            }
        }
    }
    if let (Some(sd), Some(hold)) = (&d.speed_hold, opts.speed) {
        let _ = writeln!(
            t,
            "speed held by f in [{}, {}] Hz: feedforward {:.6} Hz ({}), K_v = {:.6} m, T_v = {:.6} s, kp = {:.6}, ki = \
             {:.6} 1/s; mean over the last 10 beats {} m/s ({} from {}), every beat within 2 % {}; f from {} to {} Hz, \
             held at a limit in {} beat(s)",
            hold.limits.0,
            hold.limits.1,
            sd.frequency,
            if opts.feedforward { "used" } else { "not used" },
            sd.slope,
            sd.time_constant,
            sd.kp,
            sd.ki,
            s.mean_speed.map_or("—".into(), |m| format!("{m:.6}")),
            s.speed_error.map_or("—".into(), |e| format!("{:+.3e} %", 100.0 * e)),
            hold.target,
            s.speed_settling_time.map_or("NOT reached".into(), |ts| format!("from {ts:.4} s on")),
            s.frequency_range.map_or("—".into(), |r| format!("{:.6}", r.0)),
            s.frequency_range.map_or("—".into(), |r| format!("{:.6}", r.1)),
            s.frequency_saturated_beats
        );
    }
    let _ = writeln!(
        t,
        "integration: {} steps ({} rejected), {} evaluations",
        s.counts.steps, s.counts.rejected, s.counts.evaluations
    );
    t
}
