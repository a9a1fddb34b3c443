//! The `fishturn` command line.

use std::io::Write;
use std::process::ExitCode;

mod output;
mod paper;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use fishturn::coefficients::{coefficients, Coefficients};
use fishturn::gait::{self, GaitSpec};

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
    #[command(
        after_help = "Examples:\n  fishturn roots\n  fishturn roots --gait curvature --json\n  fishturn roots --set theta_b=40deg --set f=2"
    )]
    Roots(GaitArgs),
    /// Sweep one or two parameters, enumerating every steady turn at each point and tracking branches.
    #[command(
        after_help = "Examples:\n  fishturn sweep --vary theta_b=0deg:40deg:1deg\n  fishturn sweep --gait curvature --vary kappa_b=0:17.5:0.25 --out fig5.csv --plot fig5.svg\n  fishturn sweep --preset tan2010-exp --vary f=0.5:3:0.1 --format jsonl\n  fishturn sweep --vary theta_b=0deg:40deg:2deg --vary f=0.5:3:0.5 --out grid.csv"
    )]
    Sweep(SweepArgs),
    /// Reproduce the paper's studies (Figs. 4, 5, 8, 9 and the rigid-vs-curvature comparison) into a directory.
    #[command(after_help = "Example:\n  fishturn paper --out paper/")]
    Paper(PaperArgs),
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

#[derive(Args, Debug)]
struct PointArgs {
    /// Gait name (see `fishturn gaits`).
    #[arg(long, default_value = "rigid")]
    gait: String,
    /// Preset of parameter values (see `fishturn presets`).
    #[arg(long, default_value = "tan2010-sim")]
    preset: String,
    /// Override a parameter: KEY=VALUE in SI units; angles may carry a `deg` or `rad` suffix.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(Args, Debug)]
struct GaitArgs {
    #[command(flatten)]
    point: PointArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq)]
enum Format {
    /// Comma-separated values with a header line.
    Csv,
    /// One JSON object per line.
    Jsonl,
}

#[derive(Args, Debug)]
struct SweepArgs {
    #[command(flatten)]
    point: PointArgs,
    /// KEY=START:STOP:STEP (units as for --set); give it twice for a 2-D grid (branches follow the first; ids carry over from line to line).
    #[arg(long = "vary", value_name = "KEY=START:STOP:STEP", required = true)]
    vary: Vec<String>,
    /// Write the table to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<std::path::PathBuf>,
    /// Output format (default: from the --out extension, else csv).
    #[arg(long, value_enum)]
    format: Option<Format>,
    /// Draw |R| and T1 against the swept parameter to FILE.svg or FILE.png (1-D sweeps).
    #[arg(long, value_name = "FILE")]
    plot: Option<std::path::PathBuf>,
    /// Worker threads (default: all cores); the output is the same for any number.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args, Debug)]
struct PaperArgs {
    /// Directory for the figures, tables and summary (created if missing).
    #[arg(long, value_name = "DIR")]
    out: std::path::PathBuf,
}

#[derive(Args, Debug)]
struct SolveArgs {
    /// Force-balance coefficients a0,a1,a2,a3,a4,a5 (monomials 1, ω1, ω1², v, ω1·v, v²).
    #[arg(long = "a", value_name = "a0,...,a5", allow_hyphen_values = true)]
    a: String,
    /// Moment-balance coefficients A0,...,A5.
    #[arg(long = "A", value_name = "A0,...,A5", allow_hyphen_values = true)]
    big_a: String,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// An error in what the user asked for: exit code 2.
#[derive(Debug)]
struct UsageError(String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg.into()))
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
    let mut out = std::io::stdout().lock();
    match cli.command {
        Command::Coeffs(args) => {
            let (g, values) = gait_point(&args.point)?;
            let c = coefficients(g, &values);
            if args.json {
                let v = serde_json::json!({ "gait": g.name, "a": c.a, "A": c.big_a });
                writeln!(out, "{v}")?;
            } else {
                write!(out, "{}", coefficient_table(g, &values, &c))?;
            }
        }
        Command::Sweep(args) => {
            // the sweep writes from a worker thread: release this thread's stdout lock
            drop(out);
            return sweep_cmd(&args);
        }
        Command::Paper(args) => {
            drop(out);
            return paper::run(&args.out);
        }
        Command::Roots(args) => {
            let (g, values) = gait_point(&args.point)?;
            let c = coefficients(g, &values);
            let report = fishturn::turns::steady_turns(&c, fishturn::sweep::bias_sign(g, &values))
                .map_err(|e| usage(e.to_string()))?;
            print_turns(&mut out, &report, args.json)?;
        }
        Command::Solve(args) => {
            let a = parse_six("--a", &args.a)?;
            let big_a = parse_six("--A", &args.big_a)?;
            let c = Coefficients { a, big_a };
            let report = fishturn::turns::steady_turns(&c, 0.0).map_err(|e| usage(e.to_string()))?;
            print_turns(&mut out, &report, args.json)?;
        }
        Command::Gaits => {
            for g in gait::gaits() {
                writeln!(out, "{} — {}", g.name, g.description)?;
                writeln!(out, "  {:<10} {:<8} {:>14} {:>30}  description", "parameter", "unit", "default", "range")?;
                for p in g.parameters {
                    writeln!(
                        out,
                        "  {:<10} {:<8} {:>14} {:>30}  {}",
                        p.name,
                        p.unit,
                        fmt_num(p.default),
                        format!("[{}, {}]", fmt_num(p.min), fmt_num(p.max)),
                        p.description
                    )?;
                }
                writeln!(out)?;
            }
        }
        Command::Presets => {
            for g in gait::gaits() {
                for p in g.presets {
                    let vals: Vec<String> =
                        g.parameters.iter().zip(p.values).map(|(q, v)| format!("{}={}", q.name, fmt_num(*v))).collect();
                    writeln!(out, "{:<10} {:<12} {}", g.name, p.name, p.description)?;
                    writeln!(out, "{:<23} {}", "", vals.join(" "))?;
                }
            }
        }
    }
    Ok(())
}

fn fmt_num(x: f64) -> String {
    format!("{x}")
}

/// The gait and parameter vector from `--gait`, `--preset` and `--set`.
fn gait_point(args: &PointArgs) -> anyhow::Result<(&'static GaitSpec, Vec<f64>)> {
    let g = gait::find(&args.gait).map_err(|e| usage(format!("--gait: {e}")))?;
    let mut values = g.preset(&args.preset).map_err(|e| usage(format!("--preset: {e}")))?;
    for s in &args.set {
        g.set(&mut values, s).map_err(|e| usage(format!("--set {s}: {e}")))?;
    }
    Ok((g, values))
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

fn coefficient_table(g: &GaitSpec, values: &[f64], c: &Coefficients) -> String {
    let mut s = format!("gait {}:", g.name);
    for (p, v) in g.parameters.iter().zip(values) {
        s.push_str(&format!(" {}={}", p.name, fmt_num(*v)));
    }
    s.push_str("\n\n");
    let mono = ["1", "ω1", "ω1²", "v", "ω1·v", "v²"];
    s.push_str(&format!("{:<6} {:>24}   {:<3} {:>24}\n", "", "force (eq. 11)", "", "moment (eq. 14)"));
    for (k, m) in mono.iter().enumerate() {
        s.push_str(&format!("{m:<6} a{k} = {:>+22.15e}   A{k} = {:>+22.15e}\n", c.a[k], c.big_a[k]));
    }
    s
}

fn print_turns(out: &mut impl Write, report: &fishturn::turns::Report, json: bool) -> anyhow::Result<()> {
    if json {
        let v = serde_json::to_string(report).context("serialising the roots")?;
        writeln!(out, "{v}")?;
    } else {
        write!(out, "{}", report.table())?;
    }
    Ok(())
}

fn sweep_cmd(args: &SweepArgs) -> anyhow::Result<()> {
    use fishturn::sweep;
    let (g, values) = gait_point(&args.point)?;
    if args.vary.len() > 2 {
        return Err(usage("--vary: at most two parameters can be swept (a 2-D grid)"));
    }
    let mut varies = Vec::new();
    for v in &args.vary {
        varies.push(sweep::parse_vary(g, v).map_err(|e| usage(format!("--vary {v}: {e}")))?);
    }
    if varies.len() == 2 && varies[0].index == varies[1].index {
        return Err(usage("--vary: the two swept parameters must differ"));
    }
    if args.plot.is_some() && varies.len() != 1 {
        return Err(usage("--plot: figures are drawn for 1-D sweeps (one --vary)"));
    }
    if let Some(p) = &args.plot {
        let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !matches!(ext, "svg" | "png") {
            return Err(usage(format!("--plot {}: expected a .svg or .png file name", p.display())));
        }
    }
    if args.threads == Some(0) {
        return Err(usage("--threads: expected at least 1"));
    }
    let format = args.format.unwrap_or(match args.out.as_ref().and_then(|p| p.extension()).and_then(|e| e.to_str()) {
        Some("jsonl") | Some("json") => Format::Jsonl,
        _ => Format::Csv,
    });
    let total = varies.iter().map(|v| v.count as u64).product::<u64>();
    let mut sink = output::Sink::open(args.out.as_deref())?;
    if format == Format::Csv {
        writeln!(sink, "{}", sweep::csv_header(&varies))?;
    }
    /// Writes rows as they come, keeps them for the figure, and collects folds
    /// and uncertified points for stderr.
    struct Writer<'a> {
        sink: &'a mut output::Sink,
        format: Format,
        varies: &'a [sweep::Vary],
        line: String,
        kept: Option<Vec<sweep::Row>>,
        folds: Vec<sweep::Fold>,
        uncertified: Vec<(f64, Option<f64>)>,
        bar: Option<indicatif::ProgressBar>,
    }
    impl sweep::Observer for Writer<'_> {
        fn row(&mut self, r: &sweep::Row) -> std::io::Result<()> {
            match self.format {
                Format::Csv => {
                    self.line.clear();
                    sweep::push_csv_line(&mut self.line, r);
                    self.line.push('\n');
                    self.sink.write_all(self.line.as_bytes())?;
                }
                Format::Jsonl => writeln!(self.sink, "{}", sweep::json_line(r, self.varies))?,
            }
            if let Some(kept) = &mut self.kept {
                kept.push(r.clone());
            }
            Ok(())
        }
        fn fold(&mut self, f: &sweep::Fold) {
            self.folds.push(f.clone());
        }
        fn uncertified(&mut self, x: f64, y: Option<f64>) {
            self.uncertified.push((x, y));
        }
        fn progress(&mut self, done: u64) -> std::io::Result<()> {
            if let Some(b) = &self.bar {
                b.set_position(done);
            }
            Ok(())
        }
    }
    let mut writer = Writer {
        sink: &mut sink,
        format,
        varies: &varies,
        line: String::new(),
        kept: args.plot.is_some().then(Vec::new),
        folds: Vec::new(),
        uncertified: Vec::new(),
        bar: output::progress(total),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("starting worker threads")?;
    pool.install(|| sweep::run(g, &values, &varies, &mut writer)).context("writing the sweep")?;
    let Writer { kept, folds, uncertified, bar, .. } = writer;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    for f in &folds {
        eprintln!("fold: branch {} {} near {}={}", f.branch, f.kind, varies[0].key, f.at);
    }
    if let Some(&(x, y)) = uncertified.first() {
        let at = match (y, varies.get(1)) {
            (Some(y), Some(v)) => format!("{}={x}, {}={y}", varies[0].key, v.key),
            _ => format!("{}={x}", varies[0].key),
        };
        eprintln!(
            "warning: the roots at {} point(s) are not certified complete (column `certified`; the first at {at}): \
             every root listed is verified, but one may be missing",
            uncertified.len()
        );
    }
    let kept = kept.unwrap_or_default();
    if let Some(p) = &args.plot {
        let spec = &g.parameters[varies[0].index];
        let (scale, unit) = if spec.unit == "rad" { (180.0 / std::f64::consts::PI, "deg") } else { (1.0, spec.unit) };
        let fig = fishturn::plot::Figure {
            title: format!("{} gait: steady turns against {}", g.name, spec.name),
            x_label: format!("{} [{unit}]", spec.name),
            x_scale: scale,
            rows: &kept,
            folds: &folds,
            labels: Default::default(),
        };
        output::write_atomically(p, |tmp| fishturn::plot::draw(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?;
    }
    sink.commit()?;
    Ok(())
}
