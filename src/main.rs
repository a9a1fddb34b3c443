//! The `fishturn` command line.

use std::process::ExitCode;

mod commands;

use clap::{Parser, Subcommand};
use commands::{
    design::DesignArgs, fin::FinArgs, fit::FitArgs, follow::FollowArgs, paper::PaperArgs, roots::SolveArgs,
    simulate::SimulateArgs, sweep::SweepArgs, track::TrackArgs, GaitArgs, RootsArgs, UsageError,
};

/// Steady turning of tail-actuated robotic fish (Tan et al.'s model), with
/// coefficients derived symbolically at build time.
#[derive(Parser, Debug)]
#[command(name = "fishturn", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print the 12 balance coefficients a0..a5, A0..A5 of a gait.
    #[command(
        after_help = "Examples:\n  fishturn coeffs\n  fishturn coeffs --gait curvature --set kappa_b=0 --json\n  fishturn coeffs --preset tan2010-exp --set theta_b=30deg"
    )]
    Coeffs(GaitArgs),
    /// Enumerate every real steady turn of a gait (all real roots of the balance equations).
    ///
    /// The turns a fish can settle into (forward, stable, at most one turn per tail beat:
    /// `valid`) come first, then the others, each group from the fastest forward speed down.
    #[command(
        after_help = "Examples:\n  fishturn roots\n  fishturn roots --gait curvature --json\n  fishturn roots --set theta_b=40deg --set f=2\n  fishturn fit --preset tan2010-exp --data runs.csv --free Cd --json > fit.json\n  fishturn roots --preset tan2010-exp --uncertainty fit.json --probability '|R|<0.3'"
    )]
    Roots(RootsArgs),
    /// Sweep one or two parameters, enumerating every steady turn at each point and tracking branches.
    #[command(
        after_help = "Examples:\n  fishturn sweep --vary theta_b=0deg:40deg:1deg\n  fishturn sweep --gait curvature --vary kappa_b=0:17.5:0.25 --out fig5.csv --plot fig5.svg\n  fishturn sweep --preset tan2010-exp --vary f=0.5:3:0.1 --format jsonl\n  fishturn sweep --vary theta_b=0deg:40deg:2deg --vary f=0.5:3:0.5 --out grid.csv\n  fishturn sweep --preset tan2010-exp --uncertainty fit.json --vary theta_b=5deg:40deg:0.25deg --plot bands.svg"
    )]
    Sweep(SweepArgs),
    /// Simulate the fish in time (the instantaneous Lighthill model behind the averages) and compare its cycle means with the averaged steady turn.
    ///
    /// The body moves along its heading (no sideslip) with mass --mass and yaw inertia --inertia; the
    /// tail's force and moment are evaluated at every instant, added mass included. A run that blows
    /// up (away from a stable turn the motion can diverge in finite time) stops and says so.
    /// Model, accuracy and studies: docs/simulation.md.
    #[command(
        after_help = "Examples:\n  fishturn simulate --mass 0.3 --inertia 1e-3\n  fishturn simulate --mass 0.3 --inertia 1e-3 --initial root=0 --duration 60 --out run.csv --plot run.svg\n  fishturn simulate --gait curvature --mass 3 --inertia 1e-2 --drag square --json"
    )]
    Simulate(SimulateArgs),
    /// Steer the simulated fish in closed loop: a controller sets one gait parameter once per beat (and with --speed the frequency) to hold a heading or a turn rate, orbit a circle or follow waypoints.
    ///
    /// Feedforward from the averaged model's steady-turn map (the forward stable branch) plus
    /// feedback on the heading error (PI with rate damping and anti-windup, gains placed on the
    /// linearised yaw model); paths by integral line-of-sight guidance. The plant is `simulate`'s
    /// time-domain model, with or without sideslip. Method and studies: docs/control.md.
    #[command(
        after_help = "Examples:\n  fishturn follow --preset tan2010-exp --mass 0.3 --inertia 1e-3 --heading 90\n  fishturn follow --preset tan2010-exp --mass 0.3 --inertia 1e-3 --circle 0.5 --sideslip S_lat=0.004,C_lat=1.2\n  fishturn follow --preset tan2010-exp --mass 0.3 --inertia 1e-3 --waypoints square.csv --plot square.svg --json"
    )]
    Follow(Box<FollowArgs>),
    /// Estimate the steady turn of measured trajectories (circle fit: centre, R with its standard error, omega1, T1, speed).
    ///
    /// Taubin's algebraic fit refined by geometric least squares (optionally robust); a path whose
    /// curvature is below 3 standard deviations of its noise is reported as straight. The turn rate
    /// comes from the heading column if given, else from the angle swept about the centre.
    #[command(
        after_help = "Examples:\n  fishturn track --data run1.csv --data run2.csv\n  fishturn track --data run.csv --columns time,px,py,yaw --skip 5 --loss huber --json\n  fishturn simulate --mass 0.3 --inertia 1e-3 --out sim.csv && fishturn track --data sim.csv --columns t,x,z --skip 200"
    )]
    Track(TrackArgs),
    /// Calibrate gait parameters on measured turns (weighted nonlinear least squares, several starts).
    ///
    /// Each data row is one experiment: columns named after gait parameters set it, `R` and/or `T1`
    /// are measured (optionally `sigma_R`, `sigma_T1`). The model's value is the forward-swimming turn
    /// nearest to each measurement. Reports estimates, standard errors, correlations, chi2/dof and
    /// per-row residuals.
    #[command(
        after_help = "Examples:\n  fishturn fit --preset tan2010-exp --data turns.csv --free Cd,gamma\n  fishturn fit --preset tan2010-exp --data turns.csv --free Cd,gamma,c --plot fit.svg --json"
    )]
    Fit(FitArgs),
    /// Find every gait that gives a wanted turn: values of one free parameter, curves of two, or points
    /// of two with two targets, on forward-swimming branches, with their stability.
    ///
    /// Scans the free parameters' ranges with branch tracking, brackets every crossing of the target
    /// along each forward branch and refines it by bisection on that branch.
    #[command(
        after_help = "Examples:\n  fishturn design --preset tan2010-exp --target R=-0.3 --free theta_b\n  fishturn design --preset tan2010-exp --target '|R|=0.3' --free theta_b=5deg:40deg,f=0.5:3\n  fishturn design --preset tan2010-exp --target R=-0.3,T1=30 --free theta_b,f --json\n  fishturn design --preset tan2010-exp --target R=-0.3 --free theta_b --uncertainty fit.json --tolerance 2%"
    )]
    Design(DesignArgs),
    /// Reproduce the paper's studies (Figs. 4, 5, 8, 9, the rigid-vs-curvature comparison, the averaging and periodic studies, the planar body, and the flexible fin of Figs. 11-13) into a directory.
    #[command(after_help = "Example:\n  fishturn paper --out paper/")]
    Paper(PaperArgs),
    /// The passive flexible fin on the servo shaft: its periodic shape from its material, thickness and
    /// size (the body held), the curvature it reaches, its resonance, the shaft torque and power.
    ///
    /// An elastic strip clamped on the shaft, loaded by strip theory's added mass and drag, large
    /// rotations exact; the periodic state is found directly (Galerkin along the fin, Fourier
    /// collocation over the beat, Newton). Model, discretisation and checks: docs/fin.md.
    #[command(
        after_help = "Examples:\n  fishturn fin\n  fishturn fin --set thickness=0.15e-3 --set f=1 --json\n  fishturn fin --out shape.csv --plot fin.svg\n  fishturn fin --vary f=0.2:4:0.05 --plot response.svg"
    )]
    Fin(FinArgs),
    /// Enumerate every real root for raw coefficients.
    #[command(
        after_help = "Example:\n  fishturn solve --a 0.0036,0,0.0066,0,-0.0425,-0.68 --A -9.2e-5,-0.0028,8.9e-4,0,-0.038,-0.094"
    )]
    Solve(SolveArgs),
    /// List the built-in gaits with their parameters, units, defaults and ranges.
    #[command(after_help = "Example:\n  fishturn gaits")]
    Gaits,
    /// List the presets of every gait.
    #[command(after_help = "Example:\n  fishturn presets\n  fishturn roots --preset tan2010-exp")]
    Presets,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) => {
            ExitCode::SUCCESS
        }
        Err(e) => {
            let code = if e.downcast_ref::<UsageError>().is_some() { 2 } else { 1 };
            eprintln!("error: {e:#}");
            ExitCode::from(code)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Coeffs(args) => commands::coeffs::run(&args),
        Command::Roots(args) => commands::roots::run(&args),
        Command::Solve(args) => commands::roots::solve(&args),
        Command::Sweep(args) => commands::sweep::run(&args),
        Command::Simulate(args) => commands::simulate::run(&args),
        Command::Follow(args) => commands::follow::run(&args),
        Command::Track(args) => commands::track::run(&args),
        Command::Fit(args) => commands::fit::run(&args),
        Command::Design(args) => commands::design::run(&args),
        Command::Paper(args) => commands::paper::run(&args),
        Command::Fin(args) => commands::fin::run(&args),
        Command::Gaits => commands::listing::gaits(),
        Command::Presets => commands::listing::presets(),
    }
}
