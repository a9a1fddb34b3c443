//! The commands of the `fishturn` command line, one module each; what they share
//! (the gait point, usage errors, the root table) is here. The library knows
//! nothing of these modules.

pub mod coeffs;
pub mod design;
pub mod fin;
pub mod fit;
pub mod follow;
pub mod listing;
pub mod output;
pub mod paper;
pub mod roots;
pub mod simulate;
pub mod sweep;
pub mod track;

use std::io::Write;

use anyhow::Context;
use clap::Args;
use fishturn::gait;
use fishturn::{BodyModel, Model};

/// The gait point every command starts from: `--gait`, `--preset`, `--body`,
/// `--body-preset`, `--set`.
#[derive(Args, Debug)]
pub struct PointArgs {
    /// Gait name (see `fishturn gaits`).
    #[arg(long, default_value = "rigid")]
    pub gait: String,
    /// Preset of parameter values (see `fishturn presets`).
    #[arg(long, default_value = "tan2010-sim")]
    pub preset: String,
    /// The body: `paper` (O' moves along its heading, the paper's model) or `planar`
    /// (the free planar body: sideslip, added masses, cross-flow drag, lift; docs/planar.md).
    #[arg(long, default_value = "paper", value_name = "paper|planar")]
    pub body: String,
    /// Preset of the planar body's values (default: the one named as --preset; see `fishturn presets`).
    #[arg(long, value_name = "NAME")]
    pub body_preset: Option<String>,
    /// Override a parameter: KEY=VALUE in SI units; angles may carry a `deg` or `rad` suffix.
    /// With --body planar also the body's (M, J, m_x, m_z, J_a, S_lat, C_lat, C_L, C_M) and
    /// spheroid=LENGTHxDIAMETER.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Arguments of the commands that take a gait point and print a table or JSON.
#[derive(Args, Debug)]
pub struct GaitArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The exact steady turns (`--periodic`) and the body they need: `roots`,
/// `sweep`, `design`, `fit`.
#[derive(Args, Debug, Default)]
pub struct PeriodicArgs {
    /// Also the exact steady turn of every root: the periodic orbit of the time-domain model
    /// (`simulate`'s) that the averaged root becomes at the body's own inertia, continued from the
    /// heavy-body limit, with its Floquet multipliers (docs/periodic.md). Needs the body's mass.
    #[arg(long)]
    pub periodic: bool,
    /// The paper's body's mass M in kg (positive): for --periodic, and, without it, for the note
    /// under the table when the body's own turn differs. The planar body has its own (--set M=..).
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// The paper's body's yaw moment of inertia J about O' in kg·m² (positive); with --mass.
    #[arg(long, value_name = "KGM2", allow_hyphen_values = true)]
    pub inertia: Option<f64>,
    /// With --periodic: the paper's body's drag law in the time domain. `square` (½·Cd·ρ·S·v², the
    /// averaged model's, so that every root is the heavy-body limit of its orbit) or `abs` (v|v|:
    /// the same for forward turns; a backward root is then no limit and gets no periodic turn).
    #[arg(long, value_enum, value_name = "square|abs")]
    pub drag: Option<simulate::DragArg>,
    /// With --periodic: the accuracy of the beat map at each periodic turn (relative to the state's
    /// scale; its error is checked by integrating once more at a tenth of the tolerance).
    #[arg(long = "periodic-accuracy", value_name = "ACC", allow_hyphen_values = true)]
    pub accuracy: Option<f64>,
}

/// What `--mass`, `--inertia`, `--drag`, `--periodic-accuracy` ask for, checked
/// against the model: `None` when the body's mass is unknown (the paper's body
/// without `--mass`), else the setup of its periodic turns.
pub fn periodic_setup(
    args: &PeriodicArgs,
    model: &Model,
    values: &[f64],
) -> anyhow::Result<Option<fishturn::periodic::Setup>> {
    use fishturn::periodic::{Exact, Setup};
    if !args.periodic {
        for (flag, given) in [("--drag", args.drag.is_some()), ("--periodic-accuracy", args.accuracy.is_some())] {
            if given {
                return Err(usage(format!("{flag}: only with --periodic (the exact steady turns)")));
            }
        }
    }
    let body = match (model.is_planar(), args.mass, args.inertia) {
        (true, None, None) => None,
        (true, _, _) => {
            return Err(usage("--mass/--inertia: with --body planar the body's own M and J are used (--set M=..,J=..)"))
        }
        (false, Some(mass), Some(inertia)) => {
            for (flag, x) in [("--mass", mass), ("--inertia", inertia)] {
                if !(x.is_finite() && x > 0.0) {
                    return Err(usage(format!("{flag}: expected a positive finite number, got {x}")));
                }
            }
            Some(fishturn::simulate::Body { mass, inertia })
        }
        (false, Some(_), None) => return Err(usage("--inertia: the body's yaw inertia in kg*m^2 goes with --mass")),
        (false, None, Some(_)) => return Err(usage("--mass: the body's mass in kg goes with --inertia")),
        (false, None, None) if args.periodic => return Err(usage(
            "--periodic: the paper's body needs its mass and inertia (--mass KG --inertia KGM2), or use --body planar",
        )),
        (false, None, None) => return Ok(None),
    };
    let mut setup = Setup::new(body);
    if let Some(d) = args.drag {
        if model.is_planar() {
            return Err(usage("--drag: the planar body's drag is v|v|, as in its averages"));
        }
        setup.drag = d.into();
    }
    if let Some(a) = args.accuracy {
        setup.options.accuracy = a;
    }
    Exact::new(model, values, &setup).map_err(|e| {
        let flag = if args.accuracy.is_some() { "--periodic-accuracy" } else { "--periodic" };
        usage(format!("{flag}: {e}"))
    })?;
    Ok(Some(setup))
}

/// [`periodic_setup`] for the commands that use the body only with
/// `--periodic` (`sweep`, `design`, `fit`): `None` without it, where `--mass` and
/// `--inertia` are refused; `what` says what `--periodic` does there.
pub fn periodic_only(
    args: &PeriodicArgs,
    model: &Model,
    values: &[f64],
    what: &str,
) -> anyhow::Result<Option<fishturn::periodic::Setup>> {
    if !args.periodic && (args.mass.is_some() || args.inertia.is_some()) {
        return Err(usage(format!("--mass/--inertia: only with --periodic ({what})")));
    }
    let setup = periodic_setup(args, model, values)?;
    Ok(if args.periodic { setup } else { None })
}

/// Arguments of `roots`.
#[derive(Args, Debug)]
pub struct RootsArgs {
    #[command(flatten)]
    pub gait: GaitArgs,
    #[command(flatten)]
    pub periodic: PeriodicArgs,
    /// A calibration (`fit --json` output): its estimates replace the fitted parameters' values,
    /// and each turn gets standard errors and 95 % bands for ω1, v, R, T1 (u, β with the planar
    /// body) from its covariance, by the delta method (docs/campaigns.md).
    #[arg(long, value_name = "FIT.json")]
    pub uncertainty: Option<std::path::PathBuf>,
    /// With --uncertainty: the probability of an event for each turn, `|R|<0.3`, `T1>20` or
    /// `R=-0.35:-0.25` (SI units; repeat for several).
    #[arg(long, value_name = "EVENT", requires = "uncertainty", allow_hyphen_values = true)]
    pub probability: Vec<String>,
}

/// An error in what the user asked for: exit code 2.
#[derive(Debug)]
pub struct UsageError(String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg.into()))
}

pub fn fmt_num(x: f64) -> String {
    format!("{x}")
}

/// The model (gait and body) and parameter vector from `--gait`, `--preset`,
/// `--body`, `--body-preset` and `--set`.
pub fn gait_point(args: &PointArgs) -> anyhow::Result<(Model, Vec<f64>)> {
    let g = gait::find(&args.gait).map_err(|e| usage(format!("--gait: {e}")))?;
    let body = BodyModel::parse(&args.body).map_err(|e| usage(format!("--body: {e}")))?;
    if args.body_preset.is_some() && body != BodyModel::Planar {
        return Err(usage("--body-preset: the paper's body has no body preset; add --body planar"));
    }
    let model = Model::new(g, body);
    g.preset(&args.preset).map_err(|e| usage(format!("--preset: {e}")))?;
    let mut values = model.point(&args.preset, args.body_preset.as_deref()).map_err(|e| {
        let flag = if args.body_preset.is_some() { "--body-preset" } else { "--preset (its planar body)" };
        usage(format!("{flag}: {e}"))
    })?;
    for s in &args.set {
        model.set(&mut values, s).map_err(|e| usage(format!("--set {s}: {e}")))?;
    }
    model.check_shape(&values).map_err(|e| usage(format!("--gait {} at these parameters: {e}", g.name)))?;
    Ok((model, values))
}

/// `--uncertainty FIT.json`: the calibration of `fit --json`, checked against the
/// command's model and preset and bound to it, its estimates put into `values`.
/// A fitted parameter may not also be set (`--set`) or varied (`others`: the
/// flag and the parameter indices it varies or frees).
pub fn calibration(
    path: &std::path::Path,
    point: &PointArgs,
    model: &Model,
    values: &mut [f64],
    others: &[(&str, Vec<usize>)],
) -> anyhow::Result<fishturn::uncertainty::Bound> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| usage(format!("--uncertainty {}: cannot read it: {e}", path.display())))?;
    let source = path.display().to_string();
    let cal = fishturn::uncertainty::Calibration::from_json(&text, &source)
        .map_err(|e| usage(format!("--uncertainty {e}")))?;
    let bound = cal
        .bind(model, &point.preset, point.body_preset.as_deref())
        .map_err(|e| usage(format!("--uncertainty {e}")))?;
    for s in &point.set {
        let key = s.split_once('=').map_or(s.as_str(), |(k, _)| k.trim());
        if model.index(key).is_some_and(|i| bound.fits(i)) {
            return Err(usage(format!(
                "--set {s}: `{key}` is estimated in {source}; its value and uncertainty come from the fit"
            )));
        }
    }
    for (flag, indices) in others {
        if let Some(&i) = indices.iter().find(|&&i| bound.fits(i)) {
            return Err(usage(format!(
                "{flag}: `{}` is estimated in {source}; a fitted parameter cannot also be {}",
                model.parameters[i].name,
                if flag.starts_with("--vary") { "swept" } else { "designed" }
            )));
        }
    }
    bound.apply(values);
    Ok(bound)
}

pub fn print_turns(out: &mut impl Write, report: &fishturn::turns::Report, json: bool) -> anyhow::Result<()> {
    if json {
        let v = serde_json::to_string(report).context("serialising the roots")?;
        writeln!(out, "{v}")?;
    } else {
        write!(out, "{}", report.table())?;
    }
    Ok(())
}
