//! Line charts as SVG files (`plotters`, SVG backend).

use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;

/// One line of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend's text.
    pub name: String,
    /// The points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Palette index (default: the series' position).
    pub color: Option<usize>,
    /// Drawn dashed (reference values).
    pub dashed: bool,
}

impl Series {
    /// A solid line in the next palette colour.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            color: None,
            dashed: false,
        }
    }
}

/// Scale of the y axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Logarithmic (non-positive values are left out).
    Log10,
}

const PALETTE: [RGBColor; 10] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x7f, 0x7f, 0x7f),
    RGBColor(0xbc, 0xbd, 0x22),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// Most points a series keeps (uniform stride; first and last kept): more would not show.
const MAX_POINTS: usize = 1500;

fn decimate(p: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    if p.len() <= max {
        return p.to_vec();
    }
    let stride = p.len().div_ceil(max);
    let mut v: Vec<_> = p.iter().step_by(stride).copied().collect();
    if let Some(last) = p.last() {
        v.push(*last);
    }
    v
}

/// Writes a line chart of `series` to `path`.
///
/// # Errors
/// A message when there is nothing to plot or the file cannot be written.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    scale: Scale,
) -> Result<(), String> {
    let usable = |&(x, y): &(f64, f64)| {
        x.is_finite() && y.is_finite() && (scale == Scale::Linear || y > 0.0)
    };
    let series: Vec<Series> = series
        .iter()
        .map(|s| Series {
            points: decimate(
                &s.points.iter().copied().filter(usable).collect::<Vec<_>>(),
                MAX_POINTS,
            ),
            ..s.clone()
        })
        .collect();
    let points = || series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let (mut y0, mut y1) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.1), b.max(p.1))
    });
    if !x0.is_finite() {
        return Err(format!("{}: nothing to plot", path.display()));
    }
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let root = SVGBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75);
    match scale {
        Scale::Linear => {
            if y1 <= y0 {
                (y0, y1) = (y0 - 1.0, y1 + 1.0);
            }
            let pad = 0.05 * (y1 - y0);
            let chart = builder
                .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
                .map_err(|e| fail(&e))?;
            draw(chart, &series, x_label, y_label, false).map_err(|e| fail(&e))?;
        }
        Scale::Log10 => {
            if y1 <= y0 {
                (y0, y1) = (y0 / 10.0, y1 * 10.0);
            }
            let chart = builder
                .build_cartesian_2d(x0..x1, (y0 / 1.5..y1 * 1.5).log_scale())
                .map_err(|e| fail(&e))?;
            draw(chart, &series, x_label, y_label, true).map_err(|e| fail(&e))?;
        }
    }
    root.present().map_err(|e| fail(&e))
}

/// Axes, lines and legend.
fn draw<'a, Y>(
    mut chart: ChartContext<'a, SVGBackend<'a>, Cartesian2d<RangedCoordf64, Y>>,
    series: &[Series],
    x_label: &str,
    y_label: &str,
    log: bool,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let tick = |y: &f64| {
        if log {
            format!("1e{}", y.log10().round())
        } else {
            format!("{y}")
        }
    };
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .y_label_formatter(&tick)
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for (i, s) in series.iter().enumerate() {
        let color = PALETTE[s.color.unwrap_or(i) % PALETTE.len()];
        let style = ShapeStyle::from(&color).stroke_width(1);
        let legend = move |(x, y): (i32, i32)| {
            PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2))
        };
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(s.points.iter().copied(), 6, 4, style))?
                .label(s.name.as_str())
                .legend(legend);
        } else {
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style))?
                .label(s.name.as_str())
                .legend(legend);
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
}
