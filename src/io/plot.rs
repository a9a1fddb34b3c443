//! Figures (plotters): sweeps — |R| and T1 against the swept parameter, every
//! branch in the legend with its class (forward thick, backward thin; stable solid,
//! saddle dashed, unstable dotted; faster than the beat pale), folds marked, a
//! branch cut where it passes through infinity —, trajectories, and stacked panels
//! of model comparisons.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::sweep::{Fold, Row};

/// DejaVu Sans (see `assets/DejaVuSans-LICENSE.txt`), embedded so figures need no system fonts.
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn register_font() -> Result<(), String> {
    static ONCE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "cannot load the embedded font".to_string())
    })
    .clone()
}

/// Draw with `render` on an SVG or PNG backend of `size`, chosen by the file's extension.
macro_rules! draw_to_file {
    ($path:expr, $size:expr, $render:ident, $fig:expr) => {{
        register_font()?;
        let path: &Path = $path;
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        match ext.as_str() {
            "svg" => {
                let root = SVGBackend::new(path, $size).into_drawing_area();
                $render($fig, &root).and_then(|_| root.present().map_err(|e| e.to_string()))
            }
            "png" => {
                // drawn into an RGB buffer, encoded by the `png` crate (plotters' own
                // encoder pulls in the whole `image` crate)
                let (w, h): (u32, u32) = $size;
                let mut buf = vec![0u8; 3 * w as usize * h as usize];
                {
                    let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                    $render($fig, &root).and_then(|_| root.present().map_err(|e| e.to_string()))?;
                }
                write_png(path, w, h, &buf)
            }
            other => Err(format!("cannot draw `.{other}` files: use .svg or .png")),
        }
    }};
}

/// Encode an RGB8 buffer as a PNG file.
fn write_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| format!("{}: {e}", path.display()))?;
    writer.write_image_data(rgb).map_err(|e| format!("{}: {e}", path.display()))?;
    writer.finish().map_err(|e| format!("{}: {e}", path.display()))
}

/// What to draw.
pub struct Figure<'a> {
    /// Title.
    pub title: String,
    /// Label of the x axis, with unit.
    pub x_label: String,
    /// Factor from SI to the displayed unit of x (e.g. 180/π for degrees).
    pub x_scale: f64,
    /// Rows of a 1-D sweep.
    pub rows: &'a [Row],
    /// Folds.
    pub folds: &'a [Fold],
    /// Legend labels of branches (default: "branch N (forward)").
    pub labels: BTreeMap<usize, String>,
    /// 95 % bands of the rows' R and T1, `[R_lo, R_hi, T1_lo, T1_hi]`, one per row
    /// (empty: no bands), drawn shaded along each forward branch.
    pub bands: &'a [Option<[f64; 4]>],
}

/// Draw the figure to an `.svg` or `.png` file.
pub fn draw(fig: &Figure<'_>, path: &Path) -> Result<(), String> {
    draw_to_file!(path, (1000, 800), render, fig)
}

/// What a curve segment of a branch is: forward or not, its stability, valid
/// (at most one turn per tail beat) or not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Class {
    forward: bool,
    stability: &'static str,
    valid: bool,
}

impl Class {
    fn of(r: &Row) -> Class {
        Class { forward: r.turn.physical, stability: r.turn.stability.as_str(), valid: r.turn.valid != Some(false) }
    }

    fn describe(self) -> String {
        let line = match self.stability {
            "stable" => "solid",
            "saddle" => "dashed",
            _ => "dotted",
        };
        format!(
            "{}, {}{} ({line})",
            if self.forward { "forward" } else { "backward" },
            self.stability.replace('_', " "),
            if self.valid { "" } else { ", faster than the beat" }
        )
    }
}

/// A run of points `(x, |R|, T1)` of one branch in one class, with each point's
/// band `[|R| lo, |R| hi, T1 lo, T1 hi]` where the figure has bands.
struct Segment {
    branch: usize,
    class: Class,
    points: Vec<(f64, f64, f64)>,
    bands: Vec<Option<[f64; 4]>>,
}

/// The segments of every branch: a new one where the class changes (sharing the
/// point where it does, so the curve stays connected) and a cut where the branch
/// passes through infinity (ω1 changes sign between two points both turning faster
/// than the branch's median: T1 → 0 there, not a turn).
fn segments(fig: &Figure<'_>) -> Vec<Segment> {
    type Banded<'r> = (&'r Row, Option<[f64; 4]>);
    let mut by: BTreeMap<usize, Vec<Banded>> = BTreeMap::new();
    for (k, r) in fig.rows.iter().enumerate() {
        // |R|'s band: R's, reflected where R < 0
        let band = fig.bands.get(k).copied().flatten().map(|[lo, hi, t0, t1]| {
            if r.turn.radius.is_some_and(|x| x < 0.0) {
                [-hi, -lo, t0, t1]
            } else {
                [lo, hi, t0, t1]
            }
        });
        by.entry(r.branch).or_default().push((r, band));
    }
    let mut out = Vec::new();
    for (branch, mut rows) in by {
        rows.sort_by(|a, b| a.0.x.total_cmp(&b.0.x));
        let mut rates: Vec<f64> = rows.iter().map(|r| r.0.turn.omega1.abs()).filter(|w| w.is_finite()).collect();
        rates.sort_by(f64::total_cmp);
        let median = rates.get(rates.len() / 2).copied().unwrap_or(0.0);
        let mut current: Option<Segment> = None;
        let mut last: Option<&Row> = None;
        for (r, band) in rows {
            let point = match (r.turn.radius, r.turn.period) {
                (Some(rad), Some(t1)) => Some((r.x * fig.x_scale, rad.abs(), t1)),
                _ => None,
            };
            let through_infinity = last.is_some_and(|p| {
                p.turn.omega1 * r.turn.omega1 < 0.0 && p.turn.omega1.abs() > median && r.turn.omega1.abs() > median
            });
            let class = Class::of(r);
            match (point, current.as_mut()) {
                (None, _) => {
                    out.extend(current.take());
                }
                (Some(p), Some(seg)) if !through_infinity => {
                    seg.points.push(p);
                    seg.bands.push(band);
                    if seg.class != class {
                        let (points, bands) = (vec![p], vec![band]);
                        out.extend(current.replace(Segment { branch, class, points, bands }));
                    }
                }
                (Some(p), _) => {
                    out.extend(current.replace(Segment { branch, class, points: vec![p], bands: vec![band] }));
                }
            }
            last = Some(r);
        }
        out.extend(current);
    }
    out
}

fn render<DB: DrawingBackend>(fig: &Figure<'_>, root: &DrawingArea<DB, Shift>) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let segs = segments(fig);
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in fig.rows {
        x0 = x0.min(r.x * fig.x_scale);
        x1 = x1.max(r.x * fig.x_scale);
    }
    if !x0.is_finite() || x0 == x1 {
        x0 -= 1.0;
        x1 += 1.0;
    }
    let positive = |v: &f64| *v > 0.0 && v.is_finite();
    let range = |values: Vec<f64>| {
        let (lo, hi) =
            values.into_iter().filter(positive).fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if lo.is_finite() && hi > lo {
            (lo / 1.5, hi * 1.5)
        } else if lo.is_finite() {
            (lo / 10.0, lo * 10.0)
        } else {
            (0.1, 10.0)
        }
    };
    let all = || segs.iter().flat_map(|s| s.points.iter().map(move |p| (s.class, *p)));
    let (r0, r1) = range(all().map(|(_, p)| p.1).collect());
    // the period's axis spans the valid turns (at most one turn per beat): a branch
    // faster than that runs off its bottom instead of squashing the rest
    let valid_t1: Vec<f64> = all().filter(|(c, _)| c.valid).map(|(_, p)| p.2).collect();
    let (t0, t1) = range(if valid_t1.is_empty() { all().map(|(_, p)| p.2).collect() } else { valid_t1 });
    // one colour per branch, in order of the branch ids
    let mut colour: BTreeMap<usize, usize> = BTreeMap::new();
    for s in &segs {
        let n = colour.len();
        colour.entry(s.branch).or_insert(n);
    }
    // the legend: every (branch, class) once, and the folds; in a strip below the panels
    let mut entries: Vec<(String, ShapeStyle, &'static str)> = Vec::new();
    let (w, h) = root.dim_in_pixel();
    let rows_needed = (segs.len() + usize::from(fig.bands.iter().any(Option::is_some))).div_ceil(2) + 1;
    let strip = (22 * rows_needed as u32 + 16).min(h / 3);
    let (charts, legend_area) = root.split_vertically(h - strip);
    let (top, bottom) = charts.split_vertically((h - strip) / 2);
    let panels =
        [(&top, "turning radius |R| [m]", (r0, r1), 1usize), (&bottom, "turning period T1 [s]", (t0, t1), 2usize)];
    let mut band_labelled = false;
    for (area, ylabel, (lo, hi), col) in panels {
        let mut chart = ChartBuilder::on(area)
            .caption(if col == 1 { fig.title.as_str() } else { "" }, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, (lo..hi).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(fig.x_label.as_str())
            .y_desc(ylabel)
            .axis_desc_style(("sans-serif", 17))
            .label_style(("sans-serif", 14))
            .x_label_formatter(&|x| tick(*x))
            .y_label_formatter(&|y| tick(*y))
            .draw()
            .map_err(err)?;
        // the 95 % bands, shaded under the curves: forward branches only
        for s in segs.iter().filter(|s| s.class.forward) {
            let base = PALETTE[colour[&s.branch] % PALETTE.len()];
            let (a, b) = if col == 1 { (0, 1) } else { (2, 3) };
            let clamp = |y: f64| y.clamp(lo, hi);
            // runs of points that have a band
            let mut run: Vec<(f64, f64, f64)> = Vec::new();
            let mut runs = Vec::new();
            for (p, band) in s.points.iter().zip(&s.bands) {
                let centre = if col == 1 { p.1 } else { p.2 };
                match band {
                    Some(bd) if bd[a].is_finite() && bd[b].is_finite() && centre >= lo && centre <= hi => {
                        run.push((p.0, clamp(bd[a].max(lo)), clamp(bd[b])))
                    }
                    _ => runs.push(std::mem::take(&mut run)),
                }
            }
            runs.push(run);
            for run in runs.into_iter().filter(|r| r.len() >= 2) {
                let mut poly: Vec<(f64, f64)> = run.iter().map(|p| (p.0, p.2)).collect();
                poly.extend(run.iter().rev().map(|p| (p.0, p.1)));
                chart.draw_series(std::iter::once(Polygon::new(poly, base.mix(0.3).filled()))).map_err(err)?;
                // the band's edges, thin, so that a narrow band still shows
                let edge = ShapeStyle::from(&base.mix(0.7)).stroke_width(1);
                for k in [1, 2] {
                    let line: Vec<(f64, f64)> = run.iter().map(|p| (p.0, if k == 1 { p.1 } else { p.2 })).collect();
                    chart.draw_series(LineSeries::new(line, edge)).map_err(err)?;
                }
                if col == 1 && !band_labelled {
                    band_labelled = true;
                }
            }
        }
        for s in &segs {
            let base = PALETTE[colour[&s.branch] % PALETTE.len()];
            let pale = |c: u8| (f64::from(c) + 0.65 * (255.0 - f64::from(c))) as u8;
            let shade = if s.class.valid { base } else { RGBColor(pale(base.0), pale(base.1), pale(base.2)) };
            let style = ShapeStyle::from(&shade).stroke_width(if s.class.forward { 3 } else { 1 });
            // points outside the axis break the curve (plotters would pin them to its edge)
            let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for p in &s.points {
                let y = if col == 1 { p.1 } else { p.2 };
                if y >= lo && y <= hi {
                    pieces.last_mut().expect("a piece").push((p.0, y));
                } else if !pieces.last().expect("a piece").is_empty() {
                    pieces.push(Vec::new());
                }
            }
            for data in pieces.into_iter().filter(|d| !d.is_empty()) {
                if s.class.stability == "stable" {
                    chart.draw_series(LineSeries::new(data, style)).map_err(err)?;
                } else {
                    let (dash, gap) = if s.class.stability == "saddle" { (9, 5) } else { (2, 4) };
                    chart.draw_series(DashedLineSeries::new(data, dash, gap, style)).map_err(err)?;
                }
            }
            if col == 1 {
                let label = match fig.labels.get(&s.branch) {
                    Some(l) => l.clone(),
                    None => format!("branch {}: {}", s.branch, s.class.describe()),
                };
                if !entries.iter().any(|e| e.0 == label) {
                    entries.push((label, style, s.class.stability));
                }
            }
        }
        // folds: a red cross at the last point of a vanishing / first point of an appearing branch
        let red = ShapeStyle::from(&RED).stroke_width(2);
        let mut fold_labelled = false;
        for f in fig.folds {
            let branch: Vec<&Segment> = segs.iter().filter(|s| s.branch == f.branch).collect();
            let at = if f.kind == "appears" {
                branch.first().and_then(|s| s.points.first())
            } else {
                branch.last().and_then(|s| s.points.last())
            };
            if let Some(p) = at {
                let yv = if col == 1 { p.1 } else { p.2 };
                if yv >= lo && yv <= hi {
                    chart.draw_series(std::iter::once(Cross::new((p.0, yv), 7, red))).map_err(err)?;
                }
                if col == 1 && !fold_labelled {
                    fold_labelled = true;
                    entries.push(("fold: a pair of roots appears or vanishes".into(), red, "fold"));
                }
            }
        }
    }
    if band_labelled {
        let grey = ShapeStyle::from(&RGBColor(120, 120, 120).mix(0.35)).filled();
        entries.push(("95 % band from the calibration's covariance (delta method)".into(), grey, "band"));
    }
    // the legend strip: two columns of a line sample (its dash as drawn) and a label
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    for (k, (label, style, kind)) in entries.iter().enumerate() {
        let (cx, cy) = (if k % 2 == 0 { 20 } else { w as i32 / 2 + 10 }, 12 + 22 * (k / 2) as i32);
        let sample: Vec<(i32, i32)> = vec![(cx, cy + 7), (cx + 34, cy + 7)];
        match *kind {
            "fold" => legend_area.draw(&Cross::new((cx + 17, cy + 7), 6, *style)).map_err(err)?,
            "band" => legend_area.draw(&Rectangle::new([(cx, cy + 1), (cx + 34, cy + 13)], *style)).map_err(err)?,
            "stable" => legend_area.draw(&PathElement::new(sample, *style)).map_err(err)?,
            "saddle" => legend_area.draw(&DashedPathElement::new(sample, 9, 5, *style)).map_err(err)?,
            _ => legend_area.draw(&DashedPathElement::new(sample, 2, 4, *style)).map_err(err)?,
        }
        legend_area.draw(&Text::new(label.clone(), (cx + 44, cy), font.clone())).map_err(err)?;
    }
    Ok(())
}

/// A simulated trajectory to draw.
pub struct TrajectoryFigure<'a> {
    /// Title.
    pub title: String,
    /// The trajectory's samples.
    pub samples: &'a [crate::simulate::Sample],
    /// The averaged model's circle for comparison: `(centre x, centre z, radius)`.
    pub circle: Option<(f64, f64, f64)>,
    /// The means of every beat, drawn over the samples.
    pub beats: &'a [crate::simulate::BeatMean],
    /// The averaged model's steady `(v, ω1)`, drawn as horizontal lines.
    pub steady: Option<(f64, f64)>,
}

/// Draw a trajectory — the path (x, z) with the averaged circle, and v(t), ω1(t)
/// against time — to an `.svg` or `.png` file.
pub fn draw_trajectory(fig: &TrajectoryFigure<'_>, path: &Path) -> Result<(), String> {
    draw_to_file!(path, (900, 1000), render_trajectory, fig)
}

fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        (-1.0, 1.0)
    } else if hi - lo <= 1e-12 * (1.0 + lo.abs()) {
        (lo - 0.5 * (1.0 + lo.abs()) * 1e-3, hi + 0.5 * (1.0 + hi.abs()) * 1e-3)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

/// The centres and half-widths of x and z ranges around `xs`, `zs` with equal
/// scales on both axes: the ranges in the proportion of a plotting area of
/// `(w, h)` pixels (its axes' labels take 94 of each).
fn equal_scales(xs: Vec<f64>, zs: Vec<f64>, (w, h): (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (x0, x1) = span(xs.into_iter());
    let (z0, z1) = span(zs.into_iter());
    let (pw, ph) = ((w as f64 - 94.0).max(1.0), (h as f64 - 94.0).max(1.0));
    let per_pixel = ((x1 - x0) / pw).max((z1 - z0) / ph);
    ((0.5 * (x0 + x1), 0.5 * per_pixel * pw), (0.5 * (z0 + z1), 0.5 * per_pixel * ph))
}

fn render_trajectory<DB: DrawingBackend>(
    fig: &TrajectoryFigure<'_>,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (top, bottom) = root.split_vertically(560);
    let (middle, lowest) = bottom.split_vertically(220);
    // the path, with equal scales: a square box around path and circle
    let mut xs: Vec<f64> = fig.samples.iter().map(|s| s.x).collect();
    let mut zs: Vec<f64> = fig.samples.iter().map(|s| s.z).collect();
    if let Some((cx, cz, r)) = fig.circle {
        xs.extend([cx - r, cx + r]);
        zs.extend([cz - r, cz + r]);
    }
    let ((xc, hx), (zc, hz)) = equal_scales(xs, zs, top.dim_in_pixel());
    let mut chart = ChartBuilder::on(&top)
        .caption(fig.title.as_str(), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((xc - hx)..(xc + hx), (zc - hz)..(zc + hz))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("z [m]")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .draw()
        .map_err(err)?;
    let blue = ShapeStyle::from(&BLUE).stroke_width(2);
    chart
        .draw_series(LineSeries::new(fig.samples.iter().map(|s| (s.x, s.z)), blue))
        .map_err(err)?
        .label("simulated path of O′")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue));
    if let Some((cx, cz, r)) = fig.circle {
        let red = ShapeStyle::from(&RED).stroke_width(1);
        let circle: Vec<(f64, f64)> = (0..=360)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 360.0;
                (cx + r * a.cos(), cz + r * a.sin())
            })
            .collect();
        chart
            .draw_series(LineSeries::new(circle, red))
            .map_err(err)?
            .label("averaged model's circle")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    let t_end = fig.samples.last().map_or(1.0, |s| s.t).max(1e-9);
    type Panel<'p, DB> = (
        &'p DrawingArea<DB, Shift>,
        &'p str,
        fn(&crate::simulate::Sample) -> f64,
        fn(&crate::simulate::BeatMean) -> f64,
        Option<f64>,
        // a second quantity drawn in the panel, where the run has it (u with sideslip)
        fn(&crate::simulate::Sample) -> Option<f64>,
    );
    let v_label = if fig.samples.iter().any(|s| s.u.is_some()) { "v, u [m/s]" } else { "v [m/s]" };
    let panels: [Panel<'_, DB>; 2] = [
        (&middle, v_label, |s| s.v, |b| b.v, fig.steady.map(|s| s.0), |s| s.u),
        (&lowest, "ω1 [rad/s]", |s| s.omega1, |b| b.omega1, fig.steady.map(|s| s.1), |_| None),
    ];
    let faint = ShapeStyle::from(&RGBColor(150, 170, 230)).stroke_width(1);
    for (area, label, get, mean, steady, extra) in panels {
        let has_extra = fig.samples.iter().any(|s| extra(s).is_some());
        let (lo, hi) = span(fig.samples.iter().map(get).chain(steady).chain(fig.samples.iter().filter_map(extra)));
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_end, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(label)
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 13))
            .x_label_formatter(&|x| tick(*x))
            .y_label_formatter(&|y| tick(*y))
            .draw()
            .map_err(err)?;
        if has_extra {
            let green = ShapeStyle::from(&RGBColor(40, 150, 60)).stroke_width(1);
            chart
                .draw_series(LineSeries::new(fig.samples.iter().filter_map(|s| Some((s.t, extra(s)?))), green))
                .map_err(err)?
                .label("lateral velocity u (sideslip)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], green));
        }
        chart
            .draw_series(LineSeries::new(fig.samples.iter().map(|s| (s.t, get(s))), faint))
            .map_err(err)?
            .label("samples (within the beat)")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], faint));
        chart
            .draw_series(LineSeries::new(fig.beats.iter().map(|b| (b.t, mean(b))), blue))
            .map_err(err)?
            .label("mean of each beat")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue));
        if let Some(y) = steady {
            let red = ShapeStyle::from(&RED).stroke_width(1);
            chart
                .draw_series(LineSeries::new([(0.0, y), (t_end, y)], red))
                .map_err(err)?
                .label("averaged model")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// A measured experiment in a calibration figure: `(x, R, σ_R, T1, σ_T1)` (x in SI).
pub type Measured = (f64, Option<f64>, Option<f64>, Option<f64>, Option<f64>);

/// One series of a calibration figure: experiments that differ only in the
/// varied parameter.
pub struct FitGroup {
    /// Legend label (the fixed values of the other data columns).
    pub label: String,
    /// Measured `(x, R, σ_R, T1, σ_T1)` (x in SI).
    pub measured: Vec<Measured>,
    /// The fitted model over x: `(x, R, se_R, T1, se_T1)` (the band is ±1 se).
    pub curve: Vec<(f64, f64, f64, f64, f64)>,
}

/// A calibration figure: measured and fitted R and T1 against the varied parameter.
pub struct FitFigure {
    /// Title.
    pub title: String,
    /// Label of the x axis, with unit.
    pub x_label: String,
    /// Factor from SI to the displayed unit of x.
    pub x_scale: f64,
    /// The series.
    pub groups: Vec<FitGroup>,
}

/// Draw a calibration figure to an `.svg` or `.png` file.
pub fn draw_fit(fig: &FitFigure, path: &Path) -> Result<(), String> {
    draw_to_file!(path, (900, 800), render_fit, fig)
}

fn render_fit<DB: DrawingBackend>(fig: &FitFigure, root: &DrawingArea<DB, Shift>) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (top, bottom) = root.split_vertically(400);
    let xs = fig.groups.iter().flat_map(|g| g.measured.iter().map(|m| m.0).chain(g.curve.iter().map(|c| c.0)));
    let (x0, x1) = span(xs.map(|x| x * fig.x_scale));
    let colours = [BLUE, RED, RGBColor(0, 140, 0), MAGENTA, RGBColor(200, 120, 0), CYAN];
    type Get = fn(&Measured) -> (Option<f64>, Option<f64>);
    type GetC = fn(&(f64, f64, f64, f64, f64)) -> (f64, f64);
    let panels: [(&DrawingArea<DB, Shift>, &str, Get, GetC); 2] = [
        (&top, "turning radius R [m]", |m| (m.1, m.2), |c| (c.1, c.2)),
        (&bottom, "turning period T1 [s]", |m| (m.3, m.4), |c| (c.3, c.4)),
    ];
    for (pi, (area, label, get, getc)) in panels.into_iter().enumerate() {
        let ys = fig.groups.iter().flat_map(|g| {
            g.measured
                .iter()
                .filter_map(move |m| {
                    let (y, s) = get(m);
                    y.map(|y| [y - s.unwrap_or(0.0), y + s.unwrap_or(0.0)])
                })
                .flatten()
                .chain(g.curve.iter().flat_map(move |c| {
                    let (y, s) = getc(c);
                    [y - s, y + s]
                }))
        });
        let (y0, y1) = span(ys);
        let mut chart = ChartBuilder::on(area)
            .caption(if pi == 0 { fig.title.as_str() } else { "" }, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(fig.x_label.as_str())
            .y_desc(label)
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 13))
            .x_label_formatter(&|x| tick(*x))
            .y_label_formatter(&|y| tick(*y))
            .draw()
            .map_err(err)?;
        for (gi, g) in fig.groups.iter().enumerate() {
            let col = colours[gi % colours.len()];
            let band: Vec<(f64, f64)> = g
                .curve
                .iter()
                .map(|c| (c.0 * fig.x_scale, getc(c).0 + getc(c).1))
                .chain(g.curve.iter().rev().map(|c| (c.0 * fig.x_scale, getc(c).0 - getc(c).1)))
                .collect();
            if band.len() > 2 {
                chart.draw_series(std::iter::once(Polygon::new(band, col.mix(0.2).filled()))).map_err(err)?;
            }
            let line = ShapeStyle::from(&col).stroke_width(2);
            let s = chart
                .draw_series(LineSeries::new(g.curve.iter().map(|c| (c.0 * fig.x_scale, getc(c).0)), line))
                .map_err(err)?;
            if pi == 0 {
                s.label(format!("fitted ± 1 se, {}", g.label))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], line));
            }
            for m in &g.measured {
                let (Some(y), s) = get(m) else { continue };
                let x = m.0 * fig.x_scale;
                if let Some(s) = s {
                    chart
                        .draw_series(std::iter::once(PathElement::new(vec![(x, y - s), (x, y + s)], line)))
                        .map_err(err)?;
                }
                chart.draw_series(std::iter::once(Circle::new((x, y), 4, col.filled()))).map_err(err)?;
            }
        }
        if pi == 0 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(err)?;
        }
    }
    Ok(())
}

/// One curve of a [`Panels`] figure.
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// Colour index (0 blue, 1 orange, 2 green, 3 red, 4 purple, …).
    pub colour: usize,
    /// Points `(x, y)` in display units; a break in the curve where `y` is NaN.
    pub points: Vec<(f64, f64)>,
}

/// One panel of a [`Panels`] figure: a y axis and its curves.
pub struct Panel {
    /// Label of the y axis, with unit.
    pub y_label: String,
    /// Logarithmic y axis (only positive values are drawn).
    pub log: bool,
    /// The curves.
    pub curves: Vec<Curve>,
}

/// Panels stacked over one x axis, each with its curves and the legend in the
/// first: for studies that compare models point by point.
pub struct Panels {
    /// Title.
    pub title: String,
    /// Label of the shared x axis, with unit.
    pub x_label: String,
    /// Logarithmic x axis (only positive values are drawn).
    pub x_log: bool,
    /// Vertical dashed lines across every panel at `x`, each with its label.
    pub markers: Vec<(f64, String)>,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Draw stacked panels to an `.svg` or `.png` file.
pub fn draw_panels(fig: &Panels, path: &Path) -> Result<(), String> {
    let height = 60 + 300 * fig.panels.len().max(1) as u32;
    draw_to_file!(path, (900, height), render_panels, fig)
}

/// The contiguous runs of finite points of a curve.
fn pieces(points: &[(f64, f64)], log: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() && (!log || y > 0.0) {
            out.last_mut().expect("one piece at least").push((x, y));
        } else if !out.last().expect("one piece at least").is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|p| !p.is_empty());
    out
}

fn render_panels<DB: DrawingBackend>(fig: &Panels, root: &DrawingArea<DB, Shift>) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&fig.title, ("sans-serif", 20)).map_err(err)?;
    let areas = root.split_evenly((fig.panels.len().max(1), 1));
    let all = || fig.panels.iter().flat_map(|p| p.curves.iter().flat_map(|c| c.points.iter()));
    let xs = || all().map(|p| p.0).chain(fig.markers.iter().map(|m| m.0));
    let (x0, x1) = if fig.x_log {
        let (lo, hi) =
            xs().filter(|x| *x > 0.0 && x.is_finite()).fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if lo.is_finite() && hi > lo {
            (lo / 1.1, hi * 1.1)
        } else {
            (0.1, 10.0)
        }
    } else {
        span(xs())
    };
    for (area, panel) in areas.iter().zip(&fig.panels) {
        let ys = || panel.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1));
        let mut builder = ChartBuilder::on(area);
        builder.margin(12).x_label_area_size(45).y_label_area_size(80);
        let style = |c: usize| ShapeStyle::from(&PALETTE[c % PALETTE.len()]).stroke_width(2);
        let (y0, y1) = if panel.log {
            let (lo, hi) = ys()
                .filter(|y| *y > 0.0 && y.is_finite())
                .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
            if lo.is_finite() && hi > lo {
                (lo / 1.3, hi * 1.3)
            } else {
                (0.1, 10.0)
            }
        } else {
            span(ys())
        };
        macro_rules! finish {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(fig.x_label.as_str())
                    .y_desc(panel.y_label.as_str())
                    .x_label_formatter(&|x| tick(*x))
                    .y_label_formatter(&|y| tick(*y))
                    .draw()
                    .map_err(err)?;
                for c in &panel.curves {
                    let s = style(c.colour);
                    let keep = |p: &(f64, f64)| !fig.x_log || p.0 > 0.0;
                    let points: Vec<(f64, f64)> = c.points.iter().copied().filter(keep).collect();
                    for (k, piece) in pieces(&points, panel.log).into_iter().enumerate() {
                        let drawn = chart.draw_series(LineSeries::new(piece, s)).map_err(err)?;
                        if k == 0 {
                            drawn
                                .label(c.label.clone())
                                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], s));
                        }
                    }
                }
                for (x, label) in &fig.markers {
                    let grey = ShapeStyle::from(&RGBColor(90, 90, 90)).stroke_width(1);
                    let (lo, hi) = (y0, y1);
                    let dashes: Vec<Vec<(f64, f64)>> = (0..24)
                        .filter(|k| k % 2 == 0)
                        .map(|k| {
                            let at = |u: f64| if panel.log { lo * (hi / lo).powf(u) } else { lo + (hi - lo) * u };
                            vec![(*x, at(k as f64 / 24.0)), (*x, at((k + 1) as f64 / 24.0))]
                        })
                        .collect();
                    for d in dashes {
                        chart.draw_series(LineSeries::new(d, grey)).map_err(err)?;
                    }
                    let top = if panel.log { lo * (hi / lo).powf(0.93) } else { lo + 0.93 * (hi - lo) };
                    chart
                        .draw_series(std::iter::once(Text::new(label.clone(), (*x, top), ("sans-serif", 13))))
                        .map_err(err)?;
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(err)?;
            }};
        }
        match (fig.x_log, panel.log) {
            (false, false) => finish!(builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?),
            (false, true) => finish!(builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale()).map_err(err)?),
            (true, false) => finish!(builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1).map_err(err)?),
            (true, true) => {
                finish!(builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()).map_err(err)?)
            }
        }
    }
    Ok(())
}

/// A tick label: at most four significant digits, no trailing zeros.
pub fn tick(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() < 1e-12 {
        // a tick at zero (rounding may have made it -1e-17)
        return "0".to_string();
    }
    let e = x.abs().log10().floor() as i32;
    if !(-3..5).contains(&e) {
        let s = format!("{x:.2e}");
        return s.replace(".00e", "e").replace("0e", "e");
    }
    let decimals = (3 - e).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A closed-loop run to draw ([`crate::control::follow`]).
pub struct FollowFigure<'a> {
    /// Title.
    pub title: String,
    /// The trajectory.
    pub samples: &'a [crate::control::follow::Sample],
    /// The beats as the controller saw them.
    pub beats: &'a [crate::control::follow::Beat],
    /// The path asked for, `(x, z)` polyline (a circle as many points), if any.
    pub reference_path: Vec<(f64, f64)>,
    /// Label of the commanded parameter's axis, with unit.
    pub command_label: String,
    /// Display factor of the commanded parameter (180/π for an angle shown in degrees).
    pub command_scale: f64,
    /// The command's limits (display units).
    pub limits: (f64, f64),
}

/// Draw a closed-loop run — the path with the path asked for, the heading with
/// its reference, and the commanded parameter against time — to `.svg` or `.png`.
pub fn draw_follow(fig: &FollowFigure<'_>, path: &Path) -> Result<(), String> {
    draw_to_file!(path, (900, 1000), render_follow, fig)
}

fn render_follow<DB: DrawingBackend>(fig: &FollowFigure<'_>, root: &DrawingArea<DB, Shift>) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (top, bottom) = root.split_vertically(560);
    let (middle, lowest) = bottom.split_vertically(220);
    let mut xs: Vec<f64> = fig.samples.iter().map(|s| s.x).collect();
    let mut zs: Vec<f64> = fig.samples.iter().map(|s| s.z).collect();
    xs.extend(fig.reference_path.iter().map(|p| p.0));
    zs.extend(fig.reference_path.iter().map(|p| p.1));
    let ((xc, hx), (zc, hz)) = equal_scales(xs, zs, top.dim_in_pixel());
    let mut chart = ChartBuilder::on(&top)
        .caption(fig.title.as_str(), ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((xc - hx)..(xc + hx), (zc - hz)..(zc + hz))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("z [m]")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .draw()
        .map_err(err)?;
    let blue = ShapeStyle::from(&BLUE).stroke_width(2);
    let red = ShapeStyle::from(&RED).stroke_width(1);
    if !fig.reference_path.is_empty() {
        chart
            .draw_series(LineSeries::new(fig.reference_path.iter().copied(), red))
            .map_err(err)?
            .label("path asked for")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red));
    }
    chart
        .draw_series(LineSeries::new(fig.samples.iter().map(|s| (s.x, s.z)), blue))
        .map_err(err)?
        .label("path of O′ in closed loop")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    let t_end = fig.samples.last().map_or(1.0, |s| s.t).max(1e-9);
    let deg = 180.0 / std::f64::consts::PI;
    // the heading and its reference
    let (lo, hi) = span(fig.samples.iter().map(|s| s.heading * deg).chain(fig.beats.iter().map(|b| b.reference * deg)));
    let mut chart = ChartBuilder::on(&middle)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("heading ψ [deg]")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(fig.beats.iter().map(|b| (b.t, b.reference * deg)), red))
        .map_err(err)?
        .label("reference (heading tasks) / line-of-sight heading (paths), at each beat")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red));
    chart
        .draw_series(LineSeries::new(fig.samples.iter().map(|s| (s.t, s.heading * deg)), blue))
        .map_err(err)?
        .label("heading")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(err)?;
    // the command, a step per beat, with its limits and the feedforward
    let k = fig.command_scale;
    let (lo, hi) =
        span(fig.beats.iter().flat_map(|b| [b.command * k, b.feedforward * k]).chain([fig.limits.0, fig.limits.1]));
    let mut chart = ChartBuilder::on(&lowest)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(fig.command_label.as_str())
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .draw()
        .map_err(err)?;
    let steps = |get: fn(&crate::control::follow::Beat) -> f64| {
        let mut pts = Vec::with_capacity(2 * fig.beats.len());
        for (i, b) in fig.beats.iter().enumerate() {
            let end = fig.beats.get(i + 1).map_or(t_end, |n| n.t);
            pts.push((b.t, get(b) * k));
            pts.push((end, get(b) * k));
        }
        pts
    };
    let grey = ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(1);
    for y in [fig.limits.0, fig.limits.1] {
        chart.draw_series(DashedLineSeries::new([(0.0, y), (t_end, y)], 6, 4, grey)).map_err(err)?;
    }
    let green = ShapeStyle::from(&RGBColor(40, 150, 60)).stroke_width(1);
    chart
        .draw_series(LineSeries::new(steps(|b| b.feedforward), green))
        .map_err(err)?
        .label("feedforward (the steady-turn map)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], green));
    chart
        .draw_series(LineSeries::new(steps(|b| b.command), blue))
        .map_err(err)?
        .label("commanded, held for a beat (dashed: limits)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(err)?;
    Ok(())
}
