//! PNG plots of a run, drawn with plotters.

use std::path::Path;

use plotters::prelude::*;

use crate::experiments::window_avg;

/// Width and height of every plot, in pixels.
const SIZE: (u32, u32) = (900, 540);

type PlotResult = Result<(), Box<dyn std::error::Error>>;

fn bounds(series: &[&[f64]], extra: Option<f64>) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in series {
        for &v in s.iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if let Some(e) = extra {
        lo = lo.min(e);
        hi = hi.max(e);
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        return (lo - 1.0, hi + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

type Chart<'b, 'a> = ChartContext<
    'b,
    BitMapBackend<'a>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A white chart of `SIZE` with the caption, axes and mesh every plot
/// shares.
fn chart<'b, 'a>(
    root: &'b DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>,
    title: &str,
    (x, y): (std::ops::Range<f64>, std::ops::Range<f64>),
    (x_desc, y_desc): (&str, &str),
    y_label_area: u32,
) -> Result<Chart<'b, 'a>, Box<dyn std::error::Error>> {
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(y_label_area)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()?;
    Ok(chart)
}

/// The solve threshold as a red line from 0 to `x_end`, with a legend
/// entry.
fn threshold_line<'b, 'a: 'b>(
    chart: &mut Chart<'b, 'a>,
    threshold: Option<f64>,
    x_end: f64,
) -> PlotResult {
    if let Some(t) = threshold {
        chart
            .draw_series(LineSeries::new([(0.0, t), (x_end, t)], RED.stroke_width(2)))?
            .label("solved")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED));
    }
    Ok(())
}

/// Draws the legend.
fn legend<'b, 'a: 'b>(chart: &mut Chart<'b, 'a>) -> PlotResult {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Reward per episode, its 100-episode windowed average (the seed's
/// `window_avg`), the random agent's rewards, and the solve threshold.
pub fn rewards(
    path: &Path,
    title: &str,
    rewards: &[f64],
    random: Option<&[f64]>,
    threshold: Option<f64>,
) -> PlotResult {
    let avg = window_avg(rewards, 100);
    let mut all: Vec<&[f64]> = vec![rewards, &avg];
    if let Some(r) = random {
        all.push(r);
    }
    let (lo, hi) = bounds(&all, threshold);
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    let episodes = rewards.len().max(random.map_or(0, <[f64]>::len)).max(1) as f64;
    let mut chart = chart(
        &root,
        title,
        (0.0..episodes, lo..hi),
        ("episode", "reward"),
        60,
    )?;
    if let Some(r) = random {
        chart
            .draw_series(LineSeries::new(
                r.iter().enumerate().map(|(i, &v)| (i as f64, v)),
                RGBColor(150, 150, 150).mix(0.8),
            ))?
            .label("random agent")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RGBColor(150, 150, 150)));
    }
    chart
        .draw_series(LineSeries::new(
            rewards.iter().enumerate().map(|(i, &v)| (i as f64, v)),
            BLUE.mix(0.5),
        ))?
        .label("agent")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE));
    chart
        .draw_series(LineSeries::new(
            avg.iter().enumerate().map(|(i, &v)| (i as f64, v)),
            BLUE.stroke_width(3),
        ))?
        .label("100-episode average")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE.stroke_width(3)));
    threshold_line(&mut chart, threshold, episodes)?;
    legend(&mut chart)?;
    root.present()?;
    Ok(())
}

/// The periodic evaluations' mean greedy return against training steps,
/// with a band of one standard deviation and the solve threshold.
pub fn evaluations(
    path: &Path,
    title: &str,
    evals: &[crate::experiments::EvalRecord],
    threshold: Option<f64>,
) -> PlotResult {
    let lower: Vec<f64> = evals.iter().map(|e| e.mean - e.std).collect();
    let upper: Vec<f64> = evals.iter().map(|e| e.mean + e.std).collect();
    let (lo, hi) = bounds(&[&lower, &upper], threshold);
    let last = evals.last().map_or(1, |e| e.steps.max(1)) as f64;
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    let axes = ("environment steps", "greedy return");
    let mut chart = chart(&root, title, (0.0..last, lo..hi), axes, 60)?;
    let band: Vec<(f64, f64)> = evals
        .iter()
        .map(|e| (e.steps as f64, e.mean + e.std))
        .chain(evals.iter().rev().map(|e| (e.steps as f64, e.mean - e.std)))
        .collect();
    chart.draw_series(std::iter::once(Polygon::new(band, BLUE.mix(0.15))))?;
    chart
        .draw_series(LineSeries::new(
            evals.iter().map(|e| (e.steps as f64, e.mean)),
            BLUE.stroke_width(2),
        ))?
        .label("mean ± std of the greedy episodes")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE));
    threshold_line(&mut chart, threshold, last)?;
    legend(&mut chart)?;
    root.present()?;
    Ok(())
}

/// One series per episode (steps, loss).
pub fn series(path: &Path, title: &str, y_label: &str, values: &[f64]) -> PlotResult {
    let (lo, hi) = bounds(&[values], None);
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    let x = 0.0..values.len().max(1) as f64;
    let mut chart = chart(&root, title, (x, lo..hi), ("episode", y_label), 60)?;
    chart.draw_series(LineSeries::new(
        values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(|(i, &v)| (i as f64, v)),
        BLUE,
    ))?;
    root.present()?;
    Ok(())
}

/// A surface `z(x, y)` over a grid, drawn as a heat map (the seed's Figure
/// 2b: MountainCar's cost-to-go `−maxₐ q̂(s, a)`).
pub fn heat_map(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    x_range: (f64, f64),
    y_range: (f64, f64),
    values: &[Vec<f64>],
) -> PlotResult {
    let rows = values.len();
    let cols = values.first().map_or(0, Vec::len);
    let flat: Vec<f64> = values.iter().flatten().copied().collect();
    let (lo, hi) = bounds(&[&flat], None);
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    let ranges = (x_range.0..x_range.1, y_range.0..y_range.1);
    let mut chart = chart(&root, title, ranges, axes, 70)?;
    let dx = (x_range.1 - x_range.0) / cols.max(1) as f64;
    let dy = (y_range.1 - y_range.0) / rows.max(1) as f64;
    chart.draw_series(values.iter().enumerate().flat_map(|(j, row)| {
        row.iter().enumerate().map(move |(i, &v)| {
            let t = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
            let x = x_range.0 + i as f64 * dx;
            let y = y_range.0 + j as f64 * dy;
            Rectangle::new(
                [(x, y), (x + dx, y + dy)],
                ViridisRGB::get_color(t).filled(),
            )
        })
    }))?;
    root.present()?;
    Ok(())
}
