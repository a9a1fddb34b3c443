//! `fishturn sweep`: one or two parameters varied, every steady turn at each
//! point, branches tracked.

use std::io::Write;

use anyhow::Context;
use clap::Args;

use super::{gait_point, output, usage, PointArgs};

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum Format {
    /// Comma-separated values with a header line.
    Csv,
    /// One JSON object per line.
    Jsonl,
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub point: PointArgs,
    /// KEY=START:STOP:STEP (units as for --set); give it twice for a 2-D grid (branches follow the first; ids carry over from line to line).
    #[arg(long = "vary", value_name = "KEY=START:STOP:STEP", required = true)]
    pub vary: Vec<String>,
    /// Write the table to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
    /// Output format (default: from the --out extension, else csv).
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Draw |R| and T1 against the swept parameter to FILE.svg or FILE.png (1-D sweeps).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<std::path::PathBuf>,
    /// Worker threads (default: all cores); the output is the same for any number.
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Run `sweep`.
pub fn run(args: &SweepArgs) -> anyhow::Result<()> {
    use fishturn::sweep;
    let (model, values) = gait_point(&args.point)?;
    let g = &model;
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
        output::check_figure_path("--plot", p)?;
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
        writeln!(sink, "{}", sweep::csv_header(&varies, g.is_planar()))?;
    }
    /// Writes rows as they come, keeps them for the figure, and collects folds
    /// and uncertified points for stderr.
    struct Writer<'a> {
        sink: &'a mut output::Sink,
        format: Format,
        varies: &'a [sweep::Vary],
        pending: sweep::CsvRows,
        kept: Option<Vec<sweep::Row>>,
        folds: Vec<sweep::Fold>,
        uncertified: Vec<(f64, Option<f64>)>,
        bar: Option<indicatif::ProgressBar>,
    }
    impl sweep::Observer for Writer<'_> {
        fn row(&mut self, r: &sweep::Row) -> std::io::Result<()> {
            match self.format {
                // formatted in parallel when the chunk is done (`progress`)
                Format::Csv => self.pending.push(r),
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
            self.flush_pending()?;
            if let Some(b) = &self.bar {
                b.set_position(done);
            }
            Ok(())
        }
    }
    impl Writer<'_> {
        fn flush_pending(&mut self) -> std::io::Result<()> {
            self.pending.flush(self.sink)
        }
    }
    let mut writer = Writer {
        sink: &mut sink,
        format,
        varies: &varies,
        pending: sweep::CsvRows::default(),
        kept: args.plot.is_some().then(Vec::new),
        folds: Vec::new(),
        uncertified: Vec::new(),
        bar: output::progress(total),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("starting worker threads")?;
    pool.install(|| sweep::run(g, &values, &varies, &mut writer).and_then(|()| writer.flush_pending()))
        .context("writing the sweep")?;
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
            title: format!("{} gait: steady turns against {}", g.gait.name, spec.name),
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
