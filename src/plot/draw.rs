//! Figures rendered with `plotters`: SVG (text as `<text>`, no fonts needed to read it)
//! and PNG (text drawn with the DejaVu Sans the binary carries, so a PNG is the same on
//! every machine, with or without system fonts).

use super::figure::{Figure, Heat, Point, Spread};
use crate::diagnostic::format_number;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::Once;

pub const SIZE: (u32, u32) = (840, 480);
/// The right margin that holds the legend.
const LEGEND_WIDTH: u32 = 170;

/// Line colours, told apart with colour-blindness too (Okabe and Ito's palette).
const COLOURS: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// plotters' text layout measures with a registered font, for SVG as well as PNG.
fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// The figure as SVG text.
pub fn svg(f: &Figure) -> Result<String, String> {
    register_font();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        draw(&root, f).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// The figure as a PNG file at `path`.
pub fn png(f: &Figure, path: &Path) -> Result<(), String> {
    register_font();
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    draw(&root, f).map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &Figure) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    if let Some(heat) = &f.heat {
        return heat_map(root, f, heat);
    }
    let ((x0, x1), (y0, y1)) = f.ranges();
    let mut chart = ChartBuilder::on(root)
        .caption(&f.title, ("sans-serif", 20))
        .margin(12)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(&f.x_label)
        .y_desc(&f.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    let lines = f.lines.len() as f64;
    for (k, line) in f.lines.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()].to_rgba();
        if f.spread == Spread::Band {
            band(&mut chart, &line.points, colour)?;
        }
        // Lines with error bars step aside a little, so that equal values stay visible.
        let dodge = match f.spread {
            Spread::Bars => (k as f64 - (lines - 1.0) / 2.0) * 0.008 * (x1 - x0),
            _ => 0.0,
        };
        let points: Vec<_> = line
            .points
            .iter()
            .map(|(x, y, ci)| (x + dodge, *y, *ci))
            .collect();
        let xy = points.iter().map(|(x, y, _)| (*x, *y));
        chart.draw_series(LineSeries::new(xy, colour.stroke_width(2)))?;
        if f.spread == Spread::Bars {
            bars(&mut chart, &points, colour)?;
        }
    }
    legend(root, f)?;
    Ok(())
}

/// A cell per (x, y) pair, evenly spaced, shaded from white (0) to navy (the largest value,
/// 1 for a share) and labelled with its value.
fn heat_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    f: &Figure,
    heat: &Heat,
) -> DrawResult<DB> {
    let (nx, ny) = (heat.xs.len() as i32, heat.ys.len() as i32);
    let top = if f.unit_interval {
        1.0
    } else {
        heat.values
            .iter()
            .flatten()
            .flatten()
            .fold(0.0f64, |m, v| m.max(*v))
            .max(f64::MIN_POSITIVE)
    };
    let mut chart = ChartBuilder::on(root)
        .caption(&f.title, ("sans-serif", 20))
        .margin(12)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(44)
        .y_label_area_size(64)
        // A segmented range a..b has a segment per value a..=b: one per column and row.
        .build_cartesian_2d((0..nx - 1).into_segmented(), (0..ny - 1).into_segmented())?;
    let label = |values: &[f64], v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(i) => values
            .get(*i as usize)
            .map(|x| format_number(*x))
            .unwrap_or_default(),
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&f.x_label)
        .y_desc(&f.y_label)
        .x_labels(heat.xs.len())
        .y_labels(heat.ys.len())
        .x_label_formatter(&|v| label(&heat.xs, v))
        .y_label_formatter(&|v| label(&heat.ys, v))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()?;
    for (j, row) in heat.values.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            let Some(v) = v else { continue };
            let (i, j) = (i as i32, j as i32);
            let shade = shade(*v / top);
            let cell = [
                (SegmentValue::Exact(i), SegmentValue::Exact(j)),
                (SegmentValue::Exact(i + 1), SegmentValue::Exact(j + 1)),
            ];
            chart.draw_series(std::iter::once(Rectangle::new(cell, shade.filled())))?;
            let ink = if *v / top > 0.55 { WHITE } else { BLACK };
            let style = ("sans-serif", 12)
                .into_font()
                .color(&ink)
                .pos(Pos::new(HPos::Center, VPos::Center));
            let text = Text::new(
                format_number((*v * 100.0).round() / 100.0),
                (SegmentValue::CenterOf(i), SegmentValue::CenterOf(j)),
                style,
            );
            chart.draw_series(std::iter::once(text))?;
        }
    }
    Ok(())
}

/// White at 0 to navy at 1.
fn shade(v: f64) -> RGBColor {
    let v = v.clamp(0.0, 1.0);
    let mix = |lo: f64| (255.0 - v * (255.0 - lo)).round() as u8;
    RGBColor(mix(8.0), mix(48.0), mix(107.0))
}

/// The legend in the right margin, clear of the data: a swatch and the label per line.
fn legend<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &Figure) -> DrawResult<DB> {
    let x = (SIZE.0 - LEGEND_WIDTH + 8) as i32;
    for (k, line) in f.lines.iter().enumerate() {
        let y = 56 + 20 * k as i32;
        let colour = COLOURS[k % COLOURS.len()];
        root.draw(&PathElement::new(
            vec![(x, y), (x + 22, y)],
            colour.stroke_width(3),
        ))?;
        root.draw(&Text::new(
            line.label.clone(),
            (x + 28, y - 7),
            ("sans-serif", 13),
        ))?;
    }
    Ok(())
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The 95 % band: one polygon along the upper ends and back along the lower ones.
fn band<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    points: &[Point],
    colour: RGBAColor,
) -> DrawResult<DB> {
    let with_ci: Vec<(f64, f64, f64)> = points
        .iter()
        .filter_map(|(x, _, ci)| ci.map(|(lo, hi)| (*x, lo, hi)))
        .collect();
    if with_ci.len() < 2 {
        return Ok(());
    }
    let outline: Vec<(f64, f64)> = with_ci
        .iter()
        .map(|(x, _, hi)| (*x, *hi))
        .chain(with_ci.iter().rev().map(|(x, lo, _)| (*x, *lo)))
        .collect();
    chart.draw_series(std::iter::once(Polygon::new(
        outline,
        colour.mix(0.2).filled(),
    )))?;
    Ok(())
}

/// A marker and an error bar over the 95 % interval at every point.
fn bars<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    points: &[Point],
    colour: RGBAColor,
) -> DrawResult<DB> {
    chart.draw_series(points.iter().filter_map(|(x, y, ci)| {
        ci.map(|(lo, hi)| ErrorBar::new_vertical(*x, lo, *y, hi, colour.stroke_width(1), 8))
    }))?;
    chart.draw_series(
        points
            .iter()
            .map(|(x, y, _)| Circle::new((*x, *y), 3, colour.filled())),
    )?;
    Ok(())
}
