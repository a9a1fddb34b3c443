//! `fishturn roots` (every steady turn of a gait point) and `fishturn solve`
//! (every root for raw coefficients).

use clap::Args;
use fishturn::coefficients::Coefficients;
use fishturn::gait::{self, PLANAR_TERMS};
use fishturn::planar::{self, Balance, Common, TailAverages};
use fishturn::{BodyModel, Model};

use fishturn::periodic::{self, Exact};

use super::{calibration, gait_point, periodic_setup, print_turns, usage, RootsArgs};

/// Run `roots`.
pub fn run(args: &RootsArgs) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let (model, mut values) = gait_point(&args.gait.point)?;
    if args.periodic.periodic && args.uncertainty.is_some() {
        return Err(usage(
            "--periodic: not with --uncertainty (the delta method's bands are the averaged roots'); run them apart",
        ));
    }
    let setup = periodic_setup(&args.periodic, &model, &values)?;
    let Some(path) = &args.uncertainty else {
        let report = model.turns(&values).map_err(|e| usage(e.to_string()))?;
        if let (true, Some(setup)) = (args.periodic.periodic, &setup) {
            let exact = Exact::new(&model, &values, setup).map_err(|e| usage(format!("--periodic: {e}")))?;
            let outcomes = exact.turns(&report, &setup.options);
            let body = planar_body(&model, &values);
            if args.gait.json {
                writeln!(out, "{}", periodic::annotate(&report, &outcomes, periodic::setup_json(setup, body)))?;
            } else {
                write!(out, "{}", report.table())?;
                write!(out, "{}", periodic::table(&report, &outcomes, &periodic::body_line(setup, body)))?;
            }
            return Ok(());
        }
        print_turns(&mut out, &report, args.gait.json)?;
        if !args.gait.json {
            write!(out, "{}", note(&model, &values, setup.as_ref(), &report))?;
        }
        return Ok(());
    };
    let events = args
        .probability
        .iter()
        .map(|e| fishturn::uncertainty::Event::parse(e).map_err(|m| usage(format!("--probability {m}"))))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let bound = calibration(path, &args.gait.point, &model, &mut values, &[])?;
    let report = model.turns(&values).map_err(|e| usage(e.to_string()))?;
    let bands = fishturn::uncertainty::report_uncertainty(&model, &values, &bound, &report);
    let source = path.display().to_string();
    if args.gait.json {
        writeln!(out, "{}", fishturn::uncertainty::annotate(&report, &bands, &bound, &source, &events))?;
    } else {
        write!(out, "{}", report.table())?;
        write!(out, "{}", note(&model, &values, setup.as_ref(), &report))?;
        write!(out, "{}", fishturn::uncertainty::table(&report, &bands, &bound, &source, &events))?;
    }
    Ok(())
}

/// The planar body's own mass and inertia (`None` for the paper's body).
pub fn planar_body(model: &Model, values: &[f64]) -> Option<fishturn::simulate::Body> {
    model.body_of(values).map(|b| fishturn::simulate::Body { mass: b.mass, inertia: b.inertia })
}

/// The note under a table of averaged roots when the body's mass is known: the
/// periodic turns of the roots a fish settles into, where they differ by more than
/// 1 % (empty otherwise).
fn note(model: &Model, values: &[f64], setup: Option<&periodic::Setup>, report: &fishturn::turns::Report) -> String {
    let setup: periodic::Setup = match setup {
        Some(s) => *s,
        None if model.is_planar() => periodic::Setup::new(None),
        None => return String::new(),
    };
    let setup = &setup;
    let Ok(exact) = Exact::new(model, values, setup) else { return String::new() };
    let outcomes: Vec<(usize, periodic::Outcome)> = report
        .roots
        .iter()
        .enumerate()
        .filter(|(_, t)| t.settles())
        .map(|(i, t)| (i, exact.turn(t, i, &setup.options)))
        .collect();
    periodic::settling_note(report, &outcomes, &periodic::body_line(setup, planar_body(model, values)))
        .unwrap_or_default()
}

#[derive(Args, Debug)]
pub struct SolveArgs {
    /// Force-balance coefficients a0,a1,a2,a3,a4,a5 (monomials 1, ω1, ω1², v, ω1·v, v²).
    #[arg(long = "a", value_name = "a0,...,a5", allow_hyphen_values = true)]
    pub a: Option<String>,
    /// Moment-balance coefficients A0,...,A5.
    #[arg(long = "A", value_name = "A0,...,A5", allow_hyphen_values = true)]
    pub big_a: Option<String>,
    /// The body: `paper` (--a, --A) or `planar` (--F, --G, --L and the body).
    #[arg(long, default_value = "paper", value_name = "paper|planar")]
    pub body: String,
    /// Planar body: the tail's mean surge force F0,...,F9 (×2/m; monomials 1, ω1, ω1², v,
    /// ω1·v, v², u, ω1·u, v·u, u²), as `coeffs --body planar` prints them.
    #[arg(long = "F", value_name = "F0,...,F9", allow_hyphen_values = true)]
    pub surge: Option<String>,
    /// Planar body: the tail's mean moment G0,...,G9.
    #[arg(long = "G", value_name = "G0,...,G9", allow_hyphen_values = true)]
    pub yaw: Option<String>,
    /// Planar body: the tail's mean lateral force L0,...,L9.
    #[arg(long = "L", value_name = "L0,...,L9", allow_hyphen_values = true)]
    pub sway: Option<String>,
    /// Planar body: the tail's mean added mass Fu,Fv,Fw,Gu,Gv,Gw,Lu,Lv,Lw (×2/m; for the
    /// stability only; default none).
    #[arg(long = "added", value_name = "Fu,...,Lw", allow_hyphen_values = true)]
    pub added: Option<String>,
    /// Planar body: the preset of the water and body constants b, c, Cd, rho, S, gamma (and of
    /// the body, unless --body-preset).
    #[arg(long, default_value = "tan2010-sim")]
    pub preset: String,
    /// Planar body: the preset of the body's values (default: the one named as --preset).
    #[arg(long, value_name = "NAME")]
    pub body_preset: Option<String>,
    /// Planar body: override b, c, Cd, rho, S, gamma or a body parameter (KEY=VALUE, SI units).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Tail beat frequency in Hz, when known: gives each root its |ω1|/ω0 and `valid` flag.
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub f: Option<f64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Run `solve`.
pub fn solve(args: &SolveArgs) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    if let Some(f) = args.f {
        if !(f.is_finite() && f > 0.0) {
            return Err(usage(format!("--f: expected a positive finite frequency in Hz, got {f}")));
        }
    }
    let omega0 = args.f.map(|f| std::f64::consts::TAU * f);
    let body = BodyModel::parse(&args.body).map_err(|e| usage(format!("--body: {e}")))?;
    let report = match body {
        BodyModel::Paper => {
            for (flag, given) in [
                ("--F", args.surge.is_some()),
                ("--G", args.yaw.is_some()),
                ("--L", args.sway.is_some()),
                ("--added", args.added.is_some()),
                ("--set", !args.set.is_empty()),
                ("--body-preset", args.body_preset.is_some()),
            ] {
                if given {
                    return Err(usage(format!("{flag}: only with --body planar (the paper's body takes --a and --A)")));
                }
            }
            let need = |flag: &str, v: &Option<String>| {
                v.clone().ok_or_else(|| usage(format!("{flag}: the six coefficients are required")))
            };
            let a = parse_n::<6>("--a", &need("--a", &args.a)?)?;
            let big_a = parse_n::<6>("--A", &need("--A", &args.big_a)?)?;
            fishturn::turns::steady_turns(&Coefficients { a, big_a }, 0.0, omega0)
        }
        BodyModel::Planar => {
            for (flag, given) in [("--a", args.a.is_some()), ("--A", args.big_a.is_some())] {
                if given {
                    return Err(usage(format!("{flag}: the planar body takes --F, --G and --L instead")));
                }
            }
            let need = |flag: &str, v: &Option<String>| {
                v.clone().ok_or_else(|| usage(format!("{flag}: the ten coefficients are required with --body planar")))
            };
            let surge = parse_n::<PLANAR_TERMS>("--F", &need("--F", &args.surge)?)?;
            let yaw = parse_n::<PLANAR_TERMS>("--G", &need("--G", &args.yaw)?)?;
            let sway = parse_n::<PLANAR_TERMS>("--L", &need("--L", &args.sway)?)?;
            let added = match &args.added {
                Some(text) => parse_n::<9>("--added", text)?,
                None => [0.0; 9],
            };
            let added_mass = [0, 1, 2].map(|r| [added[3 * r], added[3 * r + 1], added[3 * r + 2]]);
            let (common, b) = solve_constants(args)?;
            let balance = Balance { tail: TailAverages { surge, yaw, sway, added_mass }, common, body: b };
            planar::steady_turns(&balance, 0.0, omega0)
        }
    };
    print_turns(&mut out, &report.map_err(|e| usage(e.to_string()))?, args.json)
}

/// The water, the paper's body constants and the planar body of `solve --body
/// planar`: the preset's, with `--set` (gait parameters other than the common
/// six are refused: the tail is given by its coefficients).
fn solve_constants(args: &SolveArgs) -> anyhow::Result<(Common, fishturn::body::Body)> {
    // every gait has the common six first; the rigid gait carries them here
    let g = gait::find("rigid").expect("the rigid gait");
    let model = Model::planar(g);
    let mut values = model.point(&args.preset, args.body_preset.as_deref()).map_err(|e| {
        let flag = if args.body_preset.is_some() { "--body-preset" } else { "--preset" };
        usage(format!("{flag}: {e}"))
    })?;
    let common: Vec<&str> = g.parameters[..6].iter().map(|p| p.name).collect();
    for s in &args.set {
        let key = s.split_once('=').map_or(s.as_str(), |(k, _)| k.trim());
        if g.index(key).is_some_and(|i| i >= 6) {
            return Err(usage(format!(
                "--set {s}: `{key}` is a tail parameter; solve takes the tail's coefficients (--F, --G, --L); it sets {} and the body's parameters",
                common.join(", ")
            )));
        }
        model.set(&mut values, s).map_err(|e| usage(format!("--set {s}: {e}")))?;
    }
    let body = model.body_of(&values).expect("a planar model");
    Ok((Common::of(g, &values), body))
}

fn parse_n<const N: usize>(flag: &str, text: &str) -> anyhow::Result<[f64; N]> {
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() != N {
        let count = match N {
            6 => "six".to_string(),
            9 => "nine".to_string(),
            10 => "ten".to_string(),
            n => n.to_string(),
        };
        return Err(usage(format!("{flag}: expected {count} comma-separated numbers, got {}", parts.len())));
    }
    let mut out = [0.0; N];
    for (i, p) in parts.iter().enumerate() {
        let x: f64 = p.trim().parse().map_err(|_| usage(format!("{flag}: `{p}` (entry {i}) is not a number")))?;
        if !x.is_finite() {
            return Err(usage(format!("{flag}: entry {i} is not finite")));
        }
        out[i] = x;
    }
    Ok(out)
}
