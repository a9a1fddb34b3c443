//! `fishturn track`: the steady turn of measured trajectories, one row per file.

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use fishturn::data::Table;
use fishturn::track::{self, HeadingZero, Loss, Trajectory};

use super::usage;

/// The loss of `--loss`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LossArg {
    /// Plain least squares.
    Linear,
    /// Huber's loss: robust to a few outliers.
    Huber,
    /// Cauchy's loss: robust to many outliers.
    Cauchy,
}

/// The zero of `--heading-zero`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeadingZeroArg {
    /// Heading 0 along +y (simulate's heading).
    Y,
    /// Heading 0 along +x.
    X,
}

/// Arguments of `track`.
#[derive(Args, Debug)]
pub struct TrackArgs {
    /// Trajectory file(s): CSV with a header line; several files give one row each.
    #[arg(long = "data", value_name = "FILE.csv", required = true, num_args = 1..)]
    pub data: Vec<PathBuf>,
    /// Names of the time, x and y columns, and optionally of a heading column (rad or deg,
    /// counter-clockwise positive): `t,x,y` or `t,x,y,heading`.
    #[arg(long, value_name = "T,X,Y[,HEADING]", default_value = "t,x,y")]
    pub columns: String,
    /// Drop the first SECONDS of each trajectory (the start-up transient).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0, allow_hyphen_values = true)]
    pub skip: f64,
    /// Loss of the geometric circle fit.
    #[arg(long, value_enum, default_value = "linear")]
    pub loss: LossArg,
    /// Where a heading of zero points: `y` (as `simulate` writes its heading ψ: the body's axis
    /// along (−sin ψ, cos ψ)) or `x` (a tracker's angle from the x-axis). With a heading column
    /// the drift angle β = atan2(u, v) is reported.
    #[arg(long, value_enum, default_value = "y")]
    pub heading_zero: HeadingZeroArg,
    /// Print one JSON object (`{"tracks": [...]}`) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Run `track`.
pub fn run(args: &TrackArgs) -> anyhow::Result<()> {
    let cols: Vec<&str> = args.columns.split(',').map(str::trim).collect();
    if !(cols.len() == 3 || cols.len() == 4) || cols.iter().any(|c| c.is_empty()) {
        return Err(usage(format!(
            "--columns {}: expected three or four comma-separated column names (t,x,y or t,x,y,heading)",
            args.columns
        )));
    }
    if !(args.skip.is_finite() && args.skip >= 0.0) {
        return Err(usage(format!("--skip: expected a non-negative number of seconds, got {}", args.skip)));
    }
    // every file is read and checked before any fit
    let mut trajectories = Vec::new();
    for path in &args.data {
        let table = Table::read(path).map_err(|e| usage(e.to_string()))?;
        let traj = Trajectory::from_table(&table, [cols[0], cols[1], cols[2]], cols.get(3).copied())
            .map_err(|e| usage(e.to_string()))?;
        trajectories.push(traj);
    }
    let opts = track::Options {
        skip: args.skip,
        loss: match args.loss {
            LossArg::Linear => Loss::Linear,
            LossArg::Huber => Loss::Huber,
            LossArg::Cauchy => Loss::Cauchy,
        },
        heading_zero: match args.heading_zero {
            HeadingZeroArg::Y => HeadingZero::Y,
            HeadingZeroArg::X => HeadingZero::X,
        },
    };
    let mut reports = Vec::new();
    for (path, traj) in args.data.iter().zip(&trajectories) {
        let r = track::track(traj, &opts).map_err(|e| usage(format!("{}: {e}", path.display())))?;
        reports.push(r);
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        let tracks: Vec<serde_json::Value> = args
            .data
            .iter()
            .zip(&reports)
            .map(|(p, r)| {
                let mut v = serde_json::to_value(r).unwrap_or_default();
                v["file"] = p.display().to_string().into();
                v
            })
            .collect();
        writeln!(out, "{}", serde_json::json!({ "tracks": tracks }))?;
        return Ok(());
    }
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{:<24} {:>6} {:>24} {:>22} {:>22} {:>10} {:>10} {:>7}",
        "file", "points", "R ± se [m]", "T1 ± se [s]", "omega1 ± se [rad/s]", "v [m/s]", "rms [m]", "arc"
    );
    for (p, r) in args.data.iter().zip(&reports) {
        let pm = |x: Option<f64>, se: Option<f64>| match (x, se) {
            (Some(x), Some(se)) => format!("{x:.5e} ± {se:.1e}"),
            _ => "straight".to_string(),
        };
        let _ = writeln!(
            t,
            "{:<24} {:>6} {:>24} {:>22} {:>22} {:>10.4e} {:>10.2e} {:>6.0}°",
            p.display().to_string(),
            r.points,
            pm(r.radius, r.se_radius),
            pm(r.period, r.se_period),
            format!("{:.5e} ± {:.1e}", r.omega1, r.se_omega1),
            r.speed,
            r.residual_rms,
            r.arc.to_degrees()
        );
        if r.straight {
            let _ = writeln!(
                t,
                "  {}: straight swimming within the noise (curvature {:.1}σ, below 3σ)",
                p.display(),
                r.curvature_sigma
            );
        }
        if let Some(d) = r.drift {
            let side = match d.into_turn {
                Some(true) => ": the body points into the turn (its velocity turned outwards from the heading)",
                Some(false) => ": the body points out of the turn",
                None => "",
            };
            let _ = writeln!(
                t,
                "  {}: drift angle beta = {:.3}° ± {:.3}° (from the heading; {} batches){side}",
                p.display(),
                d.mean.to_degrees(),
                d.se.to_degrees(),
                d.batches
            );
        }
        if r.outliers > 0 {
            let _ = writeln!(t, "  {}: {} point(s) down-weighted as outliers", p.display(), r.outliers);
        }
    }
    write!(out, "{t}")?;
    Ok(())
}
