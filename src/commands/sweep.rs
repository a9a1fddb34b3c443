//! `fishturn sweep`: one or two parameters varied, every steady turn at each
//! point, branches tracked.

use std::io::Write;

use anyhow::Context;
use clap::Args;

use fishturn::periodic_sweep;

use super::{gait_point, output, usage, PointArgs};

/// Where the figure numbers the periodic turns' branches (branch `k`'s periodic
/// turns are branch `PERIODIC_BRANCH + k`).
const PERIODIC_BRANCH: usize = 1_000_000;

/// A periodic turn as a row of the figure: its cycle means in place of the root.
fn periodic_row(r: &fishturn::sweep::Row, p: &fishturn::periodic::PeriodicTurn) -> fishturn::sweep::Row {
    fishturn::sweep::Row { branch: PERIODIC_BRANCH + r.branch, turn: p.as_turn(&r.turn), ..r.clone() }
}

/// `--periodic` and its body, checked: not with `--uncertainty`, the body's mass
/// only with it.
fn periodic_setup(
    args: &SweepArgs,
    model: &fishturn::Model,
    values: &[f64],
) -> anyhow::Result<Option<fishturn::periodic::Setup>> {
    let p = &args.periodic;
    if p.periodic && args.uncertainty.is_some() {
        return Err(usage("--periodic: not with --uncertainty (the delta method's bands are the averaged roots')"));
    }
    super::periodic_only(p, model, values, "the exact steady turns along the branches")
}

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
    /// A calibration (`fit --json` output): its estimates replace the fitted parameters' values,
    /// and every row gets standard errors and 95 % bands of R and T1 (β with the planar body)
    /// from its covariance (columns se_R, R_lo, R_hi, se_T1, T1_lo, T1_hi; drawn in --plot).
    #[arg(long, value_name = "FIT.json")]
    pub uncertainty: Option<std::path::PathBuf>,
    #[command(flatten)]
    pub periodic: super::PeriodicArgs,
}

/// Run `sweep`.
pub fn run(args: &SweepArgs) -> anyhow::Result<()> {
    use fishturn::sweep;
    let (model, mut values) = gait_point(&args.point)?;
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
    let setup = periodic_setup(args, g, &values)?;
    let bound = match &args.uncertainty {
        Some(path) => {
            let swept = varies.iter().map(|v| v.index).collect();
            Some(super::calibration(path, &args.point, g, &mut values, &[("--vary", swept)])?)
        }
        None => None,
    };
    let format = args.format.unwrap_or(match args.out.as_ref().and_then(|p| p.extension()).and_then(|e| e.to_str()) {
        Some("jsonl") | Some("json") => Format::Jsonl,
        _ => Format::Csv,
    });
    let total = varies.iter().map(|v| v.count as u64).product::<u64>();
    let mut sink = output::Sink::open(args.out.as_deref())?;
    if format == Format::Csv {
        let extra = if bound.is_some() {
            fishturn::uncertainty::csv_header(g.is_planar())
        } else if setup.is_some() {
            periodic_sweep::csv_header(g.is_planar())
        } else {
            ""
        };
        writeln!(sink, "{}{extra}", sweep::csv_header(&varies, g.is_planar()))?;
    }
    /// Writes rows as they come, keeps them for the figure, and collects folds
    /// and uncertified points for stderr.
    struct Writer<'a> {
        sink: &'a mut output::Sink,
        format: Format,
        varies: &'a [sweep::Vary],
        pending: sweep::CsvRows,
        kept: Option<Vec<sweep::Row>>,
        /// With `--uncertainty`: each row's band, and the kept rows' bands for the figure.
        bands: Option<fishturn::uncertainty::RowBands<'a>>,
        kept_bands: Vec<Option<[f64; 4]>>,
        /// With `--periodic`: each kept row's periodic turn as a row of its own branch.
        kept_periodic: Vec<Option<sweep::Row>>,
        planar: bool,
        folds: Vec<sweep::Fold>,
        uncertified: Vec<(f64, Option<f64>)>,
        bar: Option<indicatif::ProgressBar>,
    }
    impl sweep::Observer for Writer<'_> {
        fn row(&mut self, r: &sweep::Row) -> std::io::Result<()> {
            if let Some(bands) = &mut self.bands {
                let u = bands.of(r);
                match self.format {
                    Format::Csv => writeln!(
                        self.sink,
                        "{}{}",
                        sweep::csv_line(r),
                        fishturn::uncertainty::csv_fields(u.as_ref(), self.planar)
                    )?,
                    Format::Jsonl => {
                        let mut v: serde_json::Value =
                            serde_json::from_str(&sweep::json_line(r, self.varies)).map_err(std::io::Error::other)?;
                        if let Some(obj) = v.as_object_mut() {
                            obj.insert("uncertainty".into(), serde_json::to_value(&u).map_err(std::io::Error::other)?);
                        }
                        writeln!(self.sink, "{v}")?;
                    }
                }
                if let Some(kept) = &mut self.kept {
                    kept.push(r.clone());
                    let band = u.and_then(|u| u.radius.zip(u.period)).map(|(a, b)| [a.lo, a.hi, b.lo, b.hi]);
                    self.kept_bands.push(band);
                }
                return Ok(());
            }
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
    impl periodic_sweep::PeriodicObserver for Writer<'_> {
        fn row(&mut self, r: &sweep::Row, o: &fishturn::periodic::Outcome) -> std::io::Result<()> {
            match self.format {
                Format::Csv => {
                    writeln!(self.sink, "{}{}", sweep::csv_line(r), periodic_sweep::csv_fields(o, self.planar))?
                }
                Format::Jsonl => {
                    let mut v: serde_json::Value =
                        serde_json::from_str(&sweep::json_line(r, self.varies)).map_err(std::io::Error::other)?;
                    if let Some(obj) = v.as_object_mut() {
                        fishturn::periodic::insert(obj, o);
                    }
                    writeln!(self.sink, "{v}")?;
                }
            }
            if let Some(kept) = &mut self.kept {
                kept.push(r.clone());
                self.kept_periodic.push(o.as_ref().ok().map(|p| periodic_row(r, p)));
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
        pending: sweep::CsvRows::default(),
        kept: args.plot.is_some().then(Vec::new),
        bands: bound.as_ref().map(|b| fishturn::uncertainty::RowBands::new(g, &values, &varies, b)),
        kept_bands: Vec::new(),
        kept_periodic: Vec::new(),
        planar: g.is_planar(),
        folds: Vec::new(),
        uncertified: Vec::new(),
        bar: output::progress(total),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("starting worker threads")?;
    pool.install(|| match &setup {
        Some(setup) => periodic_sweep::run(g, &values, &varies, setup, &mut writer),
        None => sweep::run(g, &values, &varies, &mut writer).and_then(|()| writer.flush_pending()),
    })
    .context("writing the sweep")?;
    let Writer { mut kept, mut kept_bands, kept_periodic, folds, uncertified, bar, .. } = writer;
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
    // the periodic turns drawn as branches of their own, after the averaged ones
    let mut labels = std::collections::BTreeMap::new();
    if let Some(kept) = &mut kept {
        for r in kept_periodic.into_iter().flatten() {
            labels.insert(r.branch, format!("branch {} periodic (time domain)", r.branch - PERIODIC_BRANCH));
            kept.push(r);
            kept_bands.push(None);
        }
    }
    let kept = kept.unwrap_or_default();
    if let Some(p) = &args.plot {
        let spec = &g.parameters[varies[0].index];
        let (scale, unit) = if spec.unit == "rad" { (180.0 / std::f64::consts::PI, "deg") } else { (1.0, spec.unit) };
        let fig = fishturn::plot::Figure {
            title: match &args.uncertainty {
                Some(p) => format!(
                    "{} gait: steady turns against {}, 95 % bands from {}",
                    g.gait.name,
                    spec.name,
                    p.file_name().map_or(String::new(), |f| f.to_string_lossy().into_owned())
                ),
                None if setup.is_some() => {
                    format!("{} gait: steady turns against {}, averaged and periodic", g.gait.name, spec.name)
                }
                None => format!("{} gait: steady turns against {}", g.gait.name, spec.name),
            },
            x_label: format!("{} [{unit}]", spec.name),
            x_scale: scale,
            rows: &kept,
            folds: &folds,
            labels,
            bands: &kept_bands,
        };
        output::write_atomically(p, |tmp| fishturn::plot::draw(&fig, tmp).map_err(|e| anyhow::anyhow!(e)))?;
    }
    sink.commit()?;
    Ok(())
}
