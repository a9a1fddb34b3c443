//! Figures of sweeps (plotters): |R| and T1 against the swept parameter, one
//! curve per branch, forward-swimming branches emphasised, folds marked.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::sweep::{Fold, Row};

/// DejaVu Sans (see `assets/DejaVuSans-LICENSE.txt`), embedded so figures need no system fonts.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_font() -> Result<(), String> {
    static ONCE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "cannot load the embedded font".to_string())
    })
    .clone()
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
}

/// Draw the figure to an `.svg` or `.png` file.
pub fn draw(fig: &Figure<'_>, path: &Path) -> Result<(), String> {
    register_font()?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let size = (900, 700);
    let res = match ext.as_str() {
        "svg" => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            render(fig, &root).and_then(|_| root.present().map_err(|e| e.to_string()))
        }
        "png" => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            render(fig, &root).and_then(|_| root.present().map_err(|e| e.to_string()))
        }
        other => return Err(format!("cannot draw `.{other}` files: use .svg or .png")),
    };
    res
}

type Series = BTreeMap<usize, (bool, Vec<(f64, f64, f64)>)>;

fn render<DB: DrawingBackend>(fig: &Figure<'_>, root: &DrawingArea<DB, Shift>) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    // branch -> (physical?, [(x, |R|, T1)])
    let mut series: Series = BTreeMap::new();
    for r in fig.rows {
        let e = series.entry(r.branch).or_insert((r.turn.physical, Vec::new()));
        e.0 &= r.turn.physical;
        if let (Some(rad), Some(t1)) = (r.turn.radius, r.turn.period) {
            e.1.push((r.x * fig.x_scale, rad.abs(), t1));
        }
    }
    let pts = || series.values().flat_map(|(_, v)| v.iter());
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in fig.rows {
        x0 = x0.min(r.x * fig.x_scale);
        x1 = x1.max(r.x * fig.x_scale);
    }
    if !x0.is_finite() || x0 == x1 {
        x0 -= 1.0;
        x1 += 1.0;
    }
    let range = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let (lo, hi) = pts()
            .map(f)
            .filter(|v| *v > 0.0 && v.is_finite())
            .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if lo.is_finite() && hi > lo {
            (lo / 1.5, hi * 1.5)
        } else {
            (0.1, 10.0)
        }
    };
    let (r0, r1) = range(&|p| p.1);
    let (t0, t1) = range(&|p| p.2);
    let (top, bottom) = root.split_vertically(350);
    let panels =
        [(&top, "turning radius |R| [m]", (r0, r1), 1usize), (&bottom, "turning period T1 [s]", (t0, t1), 2usize)];
    for (area, ylabel, (lo, hi), col) in panels {
        let mut chart = ChartBuilder::on(area)
            .caption(if col == 1 { fig.title.as_str() } else { "" }, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, (lo..hi).log_scale())
            .map_err(err)?;
        chart.configure_mesh().x_desc(fig.x_label.as_str()).y_desc(ylabel).draw().map_err(err)?;
        for (id, (physical, pts)) in &series {
            let style = if *physical {
                ShapeStyle::from(&BLUE).stroke_width(3)
            } else {
                ShapeStyle::from(&RGBColor(160, 160, 160)).stroke_width(1)
            };
            let data: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, if col == 1 { p.1 } else { p.2 })).collect();
            let s = chart.draw_series(LineSeries::new(data, style)).map_err(err)?;
            if *physical {
                s.label(fig.labels.get(id).cloned().unwrap_or_else(|| format!("branch {id} (forward)")))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
        }
        // folds: a red cross at the last point of a vanishing / first point of an appearing branch
        for f in fig.folds {
            if let Some((_, pts)) = series.get(&f.branch) {
                let at = if f.kind == "appears" { pts.first() } else { pts.last() };
                if let Some(p) = at {
                    let yv = if col == 1 { p.1 } else { p.2 };
                    chart
                        .draw_series(std::iter::once(Cross::new((p.0, yv), 6, ShapeStyle::from(&RED).stroke_width(2))))
                        .map_err(err)?;
                }
            }
        }
        if col == 1 && series.values().any(|s| s.0) {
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
