//! `fishturn roots` (every steady turn of a gait point) and `fishturn solve`
//! (every root for raw coefficients).

use clap::Args;
use fishturn::coefficients::Coefficients;

use super::{gait_point, print_turns, usage, GaitArgs};

/// Run `roots`.
pub fn run(args: &GaitArgs) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    let (model, values) = gait_point(&args.point)?;
    let report = model.turns(&values).map_err(|e| usage(e.to_string()))?;
    print_turns(&mut out, &report, args.json)
}

#[derive(Args, Debug)]
pub struct SolveArgs {
    /// Force-balance coefficients a0,a1,a2,a3,a4,a5 (monomials 1, ω1, ω1², v, ω1·v, v²).
    #[arg(long = "a", value_name = "a0,...,a5", allow_hyphen_values = true)]
    pub a: String,
    /// Moment-balance coefficients A0,...,A5.
    #[arg(long = "A", value_name = "A0,...,A5", allow_hyphen_values = true)]
    pub big_a: String,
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
    let a = parse_six("--a", &args.a)?;
    let big_a = parse_six("--A", &args.big_a)?;
    if let Some(f) = args.f {
        if !(f.is_finite() && f > 0.0) {
            return Err(usage(format!("--f: expected a positive finite frequency in Hz, got {f}")));
        }
    }
    let c = Coefficients { a, big_a };
    let omega0 = args.f.map(|f| std::f64::consts::TAU * f);
    let report = fishturn::turns::steady_turns(&c, 0.0, omega0).map_err(|e| usage(e.to_string()))?;
    print_turns(&mut out, &report, args.json)
}

fn parse_six(flag: &str, text: &str) -> anyhow::Result<[f64; 6]> {
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() != 6 {
        return Err(usage(format!("{flag}: expected six comma-separated numbers, got {}", parts.len())));
    }
    let mut out = [0.0; 6];
    for (i, p) in parts.iter().enumerate() {
        let x: f64 = p.trim().parse().map_err(|_| usage(format!("{flag}: `{p}` (entry {i}) is not a number")))?;
        if !x.is_finite() {
            return Err(usage(format!("{flag}: entry {i} is not finite")));
        }
        out[i] = x;
    }
    Ok(out)
}
