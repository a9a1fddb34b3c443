//! The commands of the `fishturn` command line, one module each; what they share
//! (the gait point, usage errors, the root table) is here. The library knows
//! nothing of these modules.

pub mod coeffs;
pub mod design;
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

/// Arguments of `roots`.
#[derive(Args, Debug)]
pub struct RootsArgs {
    #[command(flatten)]
    pub gait: GaitArgs,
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
