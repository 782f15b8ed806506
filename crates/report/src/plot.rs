//! Drawing a chart to PNG (plotters' bitmap backend, encoded with `png`) and SVG: lines over
//! a numeric x axis, and optionally single marks and vertical intervals over a categorical one
//! (the summary figure).
//!
//! What the SVG holds, for readers that parse it: every **series** (a [`Line`] of width 2,
//! e.g. a method's median curve) is exactly one `<polyline stroke-width="2" points="x,y …">`
//! with one vertex per data point (curves that may coincide are [`nested`]: the tuning
//! progress's best-so-far curves are 2 px wide for the last tune drawn and 2 px wider for each
//! one before it); nothing else is drawn 2 px wide (axes and ticks are
//! 1 px `<polyline>`s, grid lines `<line>`s, a band is one `<polygon>`, legend swatches are
//! `<rect>`s, line markers filled `<circle>`s, labels `<text>`). The horizontal reference
//! line is one 1 px `<polyline>` of stroke `#5A5A5A` ([`GREY`]) with two vertices at the same
//! y: the pixel row of the reference value.
//!
//! **Marks** ([`Marks`]; give a chart with marks no line markers, filled circles too): every
//! [`Mark`] is one element centred on its point — a [`MarkKind::Dot`] one filled
//! `<circle r="4">` ([`DOT_RADIUS`]), a [`MarkKind::Ring`] one hollow `<circle r="6"
//! fill="none" stroke-width="2">` ([`RING_RADIUS`]), a [`MarkKind::Diamond`] one filled
//! 4-vertex `<polygon>` ([`DIAMOND_HALF`]); every [`Whisker`] is one
//! `<polyline stroke-width="3">` ([`WHISKER_WIDTH`]) of two vertices at the same x. So a
//! reader counts points by tag and radius, and reads a mark's y from `cy` (a diamond's from
//! the mean of its vertices). The legend, right of the plot (x ≥ 720), draws its mark
//! samples in [`GREY`]: the only grey marks and whiskers. On a categorical x axis
//! ([`Marks::categories`]) there are no numeric x ticks; each category's label is one
//! `<text>` centred under its x, and groups are parted by 1 px vertical `<polyline>`s of
//! stroke `#C8C8C8`.
//!
//! **Log axes** ([`Scale::Log`], either axis): a value maps to its pixel linearly in
//! `log10(value)` over the axis's range; the axis's tick labels are `<text>`s at
//! [`log_ticks`]'s values written by [`compact`] (`500`, `1k`, `20k`, `1M`), each centred
//! on its tick (x) or level with it (y), so a reader recovers the mapping from two labels.
//! A [`MarkKind::Up`] is one filled 3-vertex `<polygon>` whose vertices' mean is its point
//! (an estimate beyond the chart's data: ∞); a [`Level`] is one 1 px `<polyline>` of stroke
//! `#5A5A5A` with two vertices at the same y (a slot's budget on the summary).

use std::path::{Path, PathBuf};
use std::sync::Once;

use gadrl_core::write_atomic;
use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::ReportError;

/// The stroke width of a series: what a reader of the SVG counts.
pub const SERIES_WIDTH: u32 = 2;

/// Stroke width and marker radius of the `i`-th of `n` series drawn in order that may lie on
/// each other (tunes of one task whose best so far is equal): each one drawn earlier is 2 px
/// wider and its markers 2 px larger than the next, so equal curves show as stripes and
/// rings inside each other and none hides another. The last drawn gets `width` and `marker`.
pub fn nested(i: usize, n: usize, width: u32, marker: u32) -> (u32, u32) {
    let outside = n.saturating_sub(i + 1) as u32;
    (width + 2 * outside, marker + 2 * outside)
}

/// The radius (px) of a [`MarkKind::Dot`].
pub const DOT_RADIUS: u32 = 4;

/// The radius (px) of a [`MarkKind::Ring`].
pub const RING_RADIUS: u32 = 6;

/// Half the width and height (px) of a [`MarkKind::Diamond`].
pub const DIAMOND_HALF: i32 = 7;

/// The stroke width of a [`Whisker`].
pub const WHISKER_WIDTH: u32 = 3;

/// The grey of the reference line and of the legend's mark samples.
pub const GREY: RGBColor = RGBColor(90, 90, 90);

/// How a single mark is drawn (see the module docs for its SVG element).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkKind {
    /// A small filled circle.
    Dot,
    /// A hollow circle, a little larger.
    Ring,
    /// A filled diamond.
    Diamond,
    /// A filled triangle pointing up: an estimate that is ∞ (beyond the budget it is drawn
    /// at).
    Up,
}

/// One mark at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Where (chart coordinates).
    pub at: (f64, f64),
    /// Its colour.
    pub colour: RGBColor,
    /// Its shape.
    pub kind: MarkKind,
}

/// A vertical segment from `lo` to `hi` at `x` (e.g. an interval).
#[derive(Debug, Clone, PartialEq)]
pub struct Whisker {
    /// Its x.
    pub x: f64,
    /// Its lower end.
    pub lo: f64,
    /// Its upper end.
    pub hi: f64,
    /// Its colour.
    pub colour: RGBColor,
}

/// A horizontal 1 px grey segment from `x0` to `x1` at `y` (e.g. a slot's budget).
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// Its left end.
    pub x0: f64,
    /// Its right end.
    pub x1: f64,
    /// Its height.
    pub y: f64,
}

/// A legend row's sample.
#[derive(Debug, Clone, PartialEq)]
pub enum Sample {
    /// A colour swatch (e.g. a method).
    Colour(RGBColor),
    /// A grey mark of this kind.
    Mark(MarkKind),
    /// A grey mark of this kind on a grey whisker.
    MarkOnWhisker(MarkKind),
    /// A thin grey bar: a [`Level`] or reference line.
    Rule,
}

/// Single marks, intervals and a categorical x axis, drawn over (after) the lines.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Marks {
    /// The marks, drawn after the whiskers (diamonds last, on top).
    pub marks: Vec<Mark>,
    /// The vertical segments.
    pub whiskers: Vec<Whisker>,
    /// Category labels at their x; when there are any, x has no numeric ticks.
    pub categories: Vec<(f64, String)>,
    /// The x of each vertical line parting groups of categories.
    pub separators: Vec<f64>,
    /// Horizontal grey segments, drawn under the whiskers.
    pub levels: Vec<Level>,
    /// Legend rows, before the lines' and the reference's.
    pub legend: Vec<(String, Sample)>,
}

/// One drawn line.
#[derive(Debug, Clone)]
pub struct Line {
    /// Its legend text.
    pub label: String,
    /// Its colour.
    pub colour: RGBColor,
    /// Its points, in x order.
    pub points: Vec<(f64, f64)>,
    /// Stroke width: [`SERIES_WIDTH`] for a series, 1 for a secondary line.
    pub width: u32,
    /// Circle markers at each point (radius in px; 0: none).
    pub marker: u32,
    /// A translucent band around it: (x, low, high) per point.
    pub band: Vec<(f64, f64, f64)>,
}

/// A chart of lines over a numeric x axis, with the legend in a column on its right.
#[derive(Debug, Clone)]
pub struct LineChart {
    /// The caption.
    pub title: String,
    /// The x axis's description.
    pub x_desc: String,
    /// The y axis's description.
    pub y_desc: String,
    /// The x range.
    pub x_range: (f64, f64),
    /// The y range.
    pub y_range: (f64, f64),
    /// Whether x is a count (whole-number tick labels; a linear x only).
    pub integer_x: bool,
    /// How x maps to pixels.
    pub x_scale: Scale,
    /// How y maps to pixels.
    pub y_scale: Scale,
    /// The lines, drawn in order (bands first).
    pub lines: Vec<Line>,
    /// A horizontal reference line and its legend text (e.g. the target success rate).
    pub reference: Option<(f64, String)>,
    /// Single marks, intervals and categories (none on a plain line chart).
    pub marks: Marks,
}

/// How an axis maps values to pixels.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Scale {
    /// Linearly, with plotters' own ticks.
    #[default]
    Linear,
    /// Linearly in `log10` (the range must be positive): labelled ticks at [`log_ticks`],
    /// a light grid line at every m × 10^k.
    Log,
}

/// The bold (labelled) and light (grid) ticks of a log axis over `lo..hi` (both > 0): bold
/// at 1, 2 and 5 × 10^k (10^k only over more than 5 decades; every m × 10^k, m = 1..9, when
/// fewer than three of those fall inside), light at every m × 10^k; on a range too narrow
/// for three of those either, both are plotters' linear ticks.
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let at = |mantissas: &[u32]| -> Vec<f64> {
        let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        let mut out = Vec::new();
        for k in k0..=k1 {
            for &m in mantissas {
                // m × 10^k exact for k ≥ 0, and as close as a division gets below.
                let v = if k >= 0 {
                    f64::from(m) * 10f64.powi(k)
                } else {
                    f64::from(m) / 10f64.powi(-k)
                };
                if (lo..=hi).contains(&v) {
                    out.push(v);
                }
            }
        }
        out
    };
    let light = at(&[1, 2, 3, 4, 5, 6, 7, 8, 9]);
    if light.len() < 3 {
        let linear = RangedCoordf64::from(lo..hi).key_points(8usize);
        return (linear.clone(), linear);
    }
    let bold = if (hi / lo).log10() > 5.0 {
        at(&[1])
    } else {
        at(&[1, 2, 5])
    };
    let bold = if bold.len() < 3 { light.clone() } else { bold };
    (bold, light)
}

/// `v` in at most three significant digits, thousands as `k` and millions as `M`: `500`,
/// `1k`, `2.5k`, `20k`, `1M` (a log axis's tick labels).
pub fn compact(v: f64) -> String {
    let (div, suffix) = if v.abs() >= 1e6 {
        (1e6, "M")
    } else if v.abs() >= 1e3 {
        (1e3, "k")
    } else {
        (1.0, "")
    };
    let s = v / div;
    if s == 0.0 || !s.is_finite() {
        return format!("{s}{suffix}");
    }
    let decimals = (2 - s.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{s:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        &text
    };
    format!("{text}{suffix}")
}

/// One axis of the plot: plotters' linear f64 axis, or a log one with [`log_ticks`].
enum Axis {
    /// Linear.
    Linear(RangedCoordf64),
    /// `log10` of the value on a linear axis; the range's ends and the bold and light ticks.
    Log {
        range: (f64, f64),
        log: RangedCoordf64,
        bold: Vec<f64>,
        light: Vec<f64>,
    },
}

impl Axis {
    fn new(scale: Scale, (lo, hi): (f64, f64)) -> Axis {
        match scale {
            Scale::Linear => Axis::Linear(RangedCoordf64::from(lo..hi)),
            Scale::Log => {
                let (bold, light) = log_ticks(lo, hi);
                Axis::Log {
                    range: (lo, hi),
                    log: RangedCoordf64::from(lo.log10()..hi.log10()),
                    bold,
                    light,
                }
            }
        }
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        match self {
            Axis::Linear(c) => c.map(value, limit),
            // A value ≤ 0 has no place on a log axis: it maps far below the range.
            Axis::Log { log, .. } => log.map(&value.max(f64::MIN_POSITIVE).log10(), limit),
        }
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        match self {
            Axis::Linear(c) => c.key_points(hint),
            Axis::Log { .. } if hint.max_num_points() == 0 => Vec::new(),
            Axis::Log { bold, light, .. } => {
                if hint.weight().allow_light_points() {
                    light.clone()
                } else {
                    bold.clone()
                }
            }
        }
    }

    fn range(&self) -> Range<f64> {
        match self {
            Axis::Linear(c) => c.range(),
            Axis::Log { range, .. } => range.0..range.1,
        }
    }
}

/// A legend row's sample, as drawn.
enum Swatch {
    /// A bar of this colour and height (px).
    Bar(RGBColor, u32),
    /// A mark sample.
    Sample(Sample),
}

/// The plot's chart: chart coordinates on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;

/// What drawing on a `DB` backend returns.
type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// The categorical palette (Tableau 10), by method index.
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The font every text uses (registered once, from `epaint_default_fonts`).
const FONT: &str = "sans-serif";
const PLOT: (u32, u32) = (720, 460);
const LEGEND_ROW: i32 = 22;
const LEGEND_FONT: u32 = 14;

static FONT_ONCE: Once = Once::new();

fn register_font() {
    FONT_ONCE.call_once(|| {
        // The font is compiled in and valid; if registration ever failed, drawing text would
        // report it as a drawing error.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::HACK_REGULAR,
        );
    });
}

impl LineChart {
    /// The picture's pixel size: the plot and a legend column wide enough for its labels.
    pub fn size(&self) -> (u32, u32) {
        let longest = self
            .legend()
            .iter()
            .map(|(l, _)| l.chars().count())
            .max()
            .unwrap_or(0) as u32;
        // Hack is monospaced; plotters draws it at about 0.47 em per character.
        let rows = self.legend().len() as u32;
        // No legend, no room for one (a small multiple explained by its grid's caption).
        let legend_w = if rows == 0 {
            0
        } else {
            (56 + longest * LEGEND_FONT / 2).clamp(120, 560)
        };
        let h = PLOT.1.max(60 + rows * LEGEND_ROW as u32);
        (PLOT.0 + legend_w, h)
    }

    /// Legend entries: text and swatch.
    fn legend(&self) -> Vec<(String, Swatch)> {
        let mut out: Vec<_> = self
            .marks
            .legend
            .iter()
            .map(|(l, s)| (l.clone(), Swatch::Sample(s.clone())))
            .collect();
        // A line without a label (one of many alike, e.g. a parallel-coordinate plot's
        // evaluations) has no legend row of its own.
        out.extend(
            self.lines
                .iter()
                .filter(|l| !l.label.is_empty())
                .map(|l| (l.label.clone(), Swatch::Bar(l.colour, 2 * l.width + 2))),
        );
        if let Some((_, label)) = &self.reference {
            out.push((label.clone(), Swatch::Bar(GREY, 2)));
        }
        out
    }

    /// Draws the whole picture on `root`: the plot (axes, categories, bands, the reference
    /// line, the lines, whiskers and marks, in that order) and the legend right of it.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        // A panel of a grid may be drawn smaller than a lone chart.
        let (plot, legend) = root.split_horizontally(PLOT.0.min(root.dim_in_pixel().0));
        let mut chart = self.draw_axes(&plot).map_err(e)?;
        self.draw_categories(&plot, &mut chart).map_err(e)?;
        self.draw_bands(&mut chart).map_err(e)?;
        self.draw_reference(&mut chart).map_err(e)?;
        self.draw_lines(&mut chart).map_err(e)?;
        self.draw_marks(&mut chart).map_err(e)?;
        self.draw_legend(&legend).map_err(e)?;
        Ok(())
    }

    /// The chart on `plot`: its caption, axes, ticks and grid (no numeric x ticks on a
    /// categorical axis).
    fn draw_axes<'a, DB: DrawingBackend>(
        &self,
        plot: &'a DrawingArea<DB, Shift>,
    ) -> Result<Chart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let mut chart = ChartBuilder::on(plot)
            .caption(&self.title, (FONT, 18))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(
                Axis::new(self.x_scale, self.x_range),
                Axis::new(self.y_scale, self.y_range),
            )?;
        let integer_x = self.integer_x;
        let (x_log, y_log) = (self.x_scale == Scale::Log, self.y_scale == Scale::Log);
        // Enough decimals to tell about six ticks apart, the same on every tick.
        let y_decimals = (-((y1 - y0) / 6.0).log10()).ceil().clamp(0.0, 6.0) as usize;
        let x_decimals = (-((x1 - x0) / 10.0).log10()).ceil().clamp(0.0, 6.0) as usize + 1;
        let span = (x1 - x0).floor().max(1.0) as usize;
        let x_labels = if integer_x { span.clamp(1, 12) } else { 10 };
        let categorical = !self.marks.categories.is_empty();
        chart
            .configure_mesh()
            .x_desc(&self.x_desc)
            .y_desc(&self.y_desc)
            .x_labels(if categorical { 0 } else { x_labels })
            .y_labels(6)
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(215, 215, 215))
            .x_label_formatter(&|x| {
                if x_log {
                    compact(*x)
                } else if integer_x {
                    format!("{x:.0}")
                } else {
                    // Enough decimals for the ticks' spacing, trailing zeros dropped: no
                    // `0.15000000000000002` from a float step.
                    let fixed = format!("{x:.x_decimals$}");
                    if fixed.contains('.') {
                        fixed
                            .trim_end_matches('0')
                            .trim_end_matches('.')
                            .to_string()
                    } else {
                        fixed
                    }
                }
            })
            .y_label_formatter(&|y| {
                if y_log {
                    compact(*y)
                } else {
                    format!("{y:.y_decimals$}")
                }
            })
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .draw()?;
        Ok(chart)
    }

    /// The lines parting groups of categories, and each category's label under its x.
    fn draw_categories<DB: DrawingBackend>(
        &self,
        plot: &DrawingArea<DB, Shift>,
        chart: &mut Chart<'_, DB>,
    ) -> DrawResult<DB> {
        let (y0, y1) = self.y_range;
        for x in &self.marks.separators {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(*x, y0), (*x, y1)],
                RGBColor(200, 200, 200).stroke_width(1),
            )))?;
        }
        if !self.marks.categories.is_empty() {
            let style =
                TextStyle::from((FONT, 14).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
            for (x, label) in &self.marks.categories {
                let (px, py) = chart.backend_coord(&(*x, y0));
                plot.draw(&Text::new(label.clone(), (px, py + 6), style.clone()))?;
            }
        }
        Ok(())
    }

    /// Each line's translucent band, one polygon each.
    fn draw_bands<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>) -> DrawResult<DB> {
        for line in self.lines.iter().filter(|l| l.band.len() > 1) {
            let mut outline: Vec<(f64, f64)> =
                line.band.iter().map(|(x, _, hi)| (*x, *hi)).collect();
            outline.extend(line.band.iter().rev().map(|(x, lo, _)| (*x, *lo)));
            chart.draw_series(std::iter::once(Polygon::new(
                outline,
                line.colour.mix(0.18).filled(),
            )))?;
        }
        Ok(())
    }

    /// The horizontal reference line, if any, across the whole x range.
    fn draw_reference<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>) -> DrawResult<DB> {
        if let Some((y, _)) = &self.reference {
            let (x0, x1) = self.x_range;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x0, *y), (x1, *y)],
                GREY.stroke_width(1),
            )))?;
        }
        Ok(())
    }

    /// Each line, then its markers if it has any.
    fn draw_lines<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>) -> DrawResult<DB> {
        for line in &self.lines {
            let style = line.colour.stroke_width(line.width);
            chart.draw_series(LineSeries::new(line.points.iter().copied(), style))?;
            if line.marker > 0 {
                chart.draw_series(
                    line.points
                        .iter()
                        .map(|p| Circle::new(*p, line.marker, line.colour.filled())),
                )?;
            }
        }
        Ok(())
    }

    /// The levels, the whiskers, then the marks (diamonds and triangles last).
    fn draw_marks<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>) -> DrawResult<DB> {
        for l in &self.marks.levels {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(l.x0, l.y), (l.x1, l.y)],
                GREY.stroke_width(1),
            )))?;
        }
        for w in &self.marks.whiskers {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(w.x, w.lo), (w.x, w.hi)],
                w.colour.stroke_width(WHISKER_WIDTH),
            )))?;
        }
        let area = chart.plotting_area();
        // Estimates last: they stay visible over the points around them.
        let (diamonds, others): (Vec<&Mark>, Vec<&Mark>) = self
            .marks
            .marks
            .iter()
            .partition(|m| matches!(m.kind, MarkKind::Diamond | MarkKind::Up));
        for m in others.into_iter().chain(diamonds) {
            draw_mark(area, m.at, m.kind, m.colour)?;
        }
        Ok(())
    }

    /// The legend on `area`: a sample and the text of each row.
    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let top = 44;
        for (i, (label, swatch)) in self.legend().iter().enumerate() {
            let y = top + i as i32 * LEGEND_ROW;
            match swatch {
                Swatch::Bar(colour, h) => {
                    let half = (*h as i32).max(2) / 2;
                    area.draw(&Rectangle::new(
                        [(4, y - half), (28, y + half)],
                        colour.filled(),
                    ))?;
                }
                Swatch::Sample(Sample::Colour(colour)) => {
                    area.draw(&Rectangle::new([(4, y - 6), (28, y + 6)], colour.filled()))?;
                }
                Swatch::Sample(Sample::Mark(kind)) => draw_mark(area, (16, y), *kind, GREY)?,
                Swatch::Sample(Sample::Rule) => {
                    area.draw(&Rectangle::new([(4, y - 1), (28, y + 1)], GREY.filled()))?;
                }
                Swatch::Sample(Sample::MarkOnWhisker(kind)) => {
                    area.draw(&PathElement::new(
                        vec![(16, y - 9), (16, y + 9)],
                        GREY.stroke_width(WHISKER_WIDTH),
                    ))?;
                    draw_mark(area, (16, y), *kind, GREY)?;
                }
            }
            area.draw(&Text::new(
                label.clone(),
                (36, y - LEGEND_FONT as i32 / 2 - 1),
                (FONT, LEGEND_FONT),
            ))?;
        }
        Ok(())
    }

    /// The chart as SVG text (what [`LineChart::save`] writes to `<stem>.svg`): for a page
    /// that draws its charts on request (`gadrl serve`).
    pub fn svg(&self) -> Result<String, String> {
        svg_text(self)
    }

    /// Writes `<dir>/<stem>.svg` only (atomically), for figures of many points whose PNG
    /// would be large; returns its path.
    pub fn save_svg(&self, dir: &Path, stem: &str) -> Result<PathBuf, ReportError> {
        save_svg_text(dir, stem, self.svg())
    }

    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg` (each atomically); returns both
    /// paths.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<[PathBuf; 2], ReportError> {
        save_png_and_svg(self, dir, stem)
    }
}

/// Charts side by side under one caption (small multiples: a tune's slice plots, one panel
/// per parameter), `columns` to a row; each panel is drawn as its own [`LineChart`] would be.
#[derive(Debug, Clone)]
pub struct ChartGrid {
    /// The caption over all panels.
    pub title: String,
    /// The panels, row by row.
    pub charts: Vec<LineChart>,
    /// Panels per row (at least 1).
    pub columns: usize,
    /// Each panel's size in pixels, smaller than a lone chart's so that its text reads at
    /// the grid's scale; `None`: the largest panel's own size.
    pub panel: Option<(u32, u32)>,
}

impl ChartGrid {
    /// The caption's height (px).
    const TITLE_H: u32 = 36;

    /// The picture's pixel size: the largest panel's, times the columns and rows.
    pub fn size(&self) -> (u32, u32) {
        let (w, h) = self.cell();
        let (cols, rows) = self.shape();
        (w * cols as u32, Self::TITLE_H + h * rows as u32)
    }

    fn cell(&self) -> (u32, u32) {
        if let Some(panel) = self.panel {
            return panel;
        }
        self.charts
            .iter()
            .map(LineChart::size)
            .fold((PLOT.0, PLOT.1), |(w, h), (cw, ch)| (w.max(cw), h.max(ch)))
    }

    fn shape(&self) -> (usize, usize) {
        let cols = self.columns.clamp(1, self.charts.len().max(1));
        (cols, self.charts.len().div_ceil(cols).max(1))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (title, body) = root.split_vertically(Self::TITLE_H);
        let style = TextStyle::from((FONT, 18).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
        title
            .draw(&Text::new(self.title.clone(), (12, 10), style))
            .map_err(e)?;
        let (w, h) = self.cell();
        let (cols, _) = self.shape();
        for (i, chart) in self.charts.iter().enumerate() {
            let (x, y) = ((i % cols) as u32 * w, (i / cols) as u32 * h);
            let (cw, ch) = chart.size();
            let area = body.clone().shrink((x, y), (cw.min(w), ch.min(h)));
            chart.draw(&area)?;
        }
        Ok(())
    }

    /// The grid as SVG text.
    pub fn svg(&self) -> Result<String, String> {
        svg_text(self)
    }

    /// Writes `<dir>/<stem>.svg` (atomically; a grid is SVG only, as its PNG would be large);
    /// returns its path.
    pub fn save_svg(&self, dir: &Path, stem: &str) -> Result<PathBuf, ReportError> {
        save_svg_text(dir, stem, self.svg())
    }
}

/// A picture either chart type draws: its size and how it draws itself on any backend.
trait Picture {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

impl Picture for LineChart {
    fn size(&self) -> (u32, u32) {
        LineChart::size(self)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        LineChart::draw(self, root)
    }
}

impl Picture for ChartGrid {
    fn size(&self) -> (u32, u32) {
        ChartGrid::size(self)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        ChartGrid::draw(self, root)
    }
}

fn svg_text(picture: &impl Picture) -> Result<String, String> {
    register_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, picture.size()).into_drawing_area();
        picture.draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

fn save_png_and_svg(
    picture: &impl Picture,
    dir: &Path,
    stem: &str,
) -> Result<[PathBuf; 2], ReportError> {
    register_font();
    let (w, h) = picture.size();
    let png_path = dir.join(format!("{stem}.png"));
    let draw_err = |message: String| ReportError::Draw {
        path: png_path.clone(),
        message,
    };
    let mut pixels = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        picture.draw(&root).map_err(draw_err)?;
        root.present().map_err(|e| draw_err(e.to_string()))?;
    }
    let png = encode_png(&pixels, w, h).map_err(draw_err)?;
    write_atomic(&png_path, &png).map_err(|source| ReportError::Io {
        path: png_path.clone(),
        source,
    })?;
    let svg_path = save_svg_text(dir, stem, svg_text(picture))?;
    Ok([png_path, svg_path])
}

fn save_svg_text(
    dir: &Path,
    stem: &str,
    svg: Result<String, String>,
) -> Result<PathBuf, ReportError> {
    let path = dir.join(format!("{stem}.svg"));
    let svg = svg.map_err(|message| ReportError::Draw {
        path: path.clone(),
        message,
    })?;
    write_atomic(&path, svg.as_bytes()).map_err(|source| ReportError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}

/// Draws one mark centred on `at` (see the module docs for its SVG element).
fn draw_mark<DB: DrawingBackend, CT: CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    at: CT::From,
    kind: MarkKind,
    colour: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    CT::From: Clone + 'static,
{
    match kind {
        MarkKind::Dot => area.draw(&Circle::new(at, DOT_RADIUS, colour.mix(0.85).filled())),
        MarkKind::Ring => area.draw(&Circle::new(at, RING_RADIUS, colour.stroke_width(2))),
        MarkKind::Diamond => {
            let h = DIAMOND_HALF;
            area.draw(
                &(EmptyElement::at(at)
                    + Polygon::new(vec![(0, -h), (h, 0), (0, h), (-h, 0)], colour.filled())),
            )
        }
        MarkKind::Up => {
            // Vertices' mean at the point: apex 8 px above it, base 4 px below.
            let h = DIAMOND_HALF;
            area.draw(
                &(EmptyElement::at(at)
                    + Polygon::new(vec![(0, -8), (h, 4), (-h, 4)], colour.filled())),
            )
        }
    }
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    }
    Ok(bytes)
}

/// A range around `values` with 5 % padding, at least a tenth of their magnitude wide
/// (±0.5 around zero) so that nearly equal values do not fill the plot with noise; 0..1
/// when there are none.
pub fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let magnitude = lo.abs().max(hi.abs());
    let min_span = if magnitude > 0.0 {
        0.1 * magnitude
    } else {
        1.0
    };
    if hi - lo < min_span {
        let mid = (lo + hi) / 2.0;
        (mid - min_span / 2.0, mid + min_span / 2.0)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_series_narrow_in_drawing_order_down_to_the_given_size() {
        let four: Vec<(u32, u32)> = (0..4).map(|i| nested(i, 4, SERIES_WIDTH, 3)).collect();
        assert_eq!(four, vec![(8, 9), (6, 7), (4, 5), (2, 3)]);
        assert_eq!(nested(0, 1, SERIES_WIDTH, 3), (SERIES_WIDTH, 3));
    }

    #[test]
    fn log_ticks_are_one_two_five_per_decade_and_labels_compact() {
        let (bold, light) = log_ticks(900.0, 1.2e6);
        assert_eq!(bold, vec![1e3, 2e3, 5e3, 1e4, 2e4, 5e4, 1e5, 2e5, 5e5, 1e6]);
        // 900, then 1k–9k, 10k–90k, 100k–900k, 1M.
        assert_eq!(light.len(), 1 + 9 * 3 + 1);
        assert!(light.contains(&3e3) && light.contains(&9e5));
        // Over more than 5 decades: powers of ten only.
        assert_eq!(
            log_ticks(0.5, 2e6).0,
            vec![1.0, 10.0, 100.0, 1e3, 1e4, 1e5, 1e6]
        );
        // Too narrow for three of 1, 2, 5: every m × 10^k.
        assert_eq!(
            log_ticks(2500.0, 9500.0).0,
            vec![3e3, 4e3, 5e3, 6e3, 7e3, 8e3, 9e3]
        );
        // Too narrow for three of those: plotters' linear ticks, inside the range.
        let (bold, _) = log_ticks(9100.0, 10_900.0);
        assert!(bold.len() >= 3 && bold.iter().all(|v| (9100.0..=10_900.0).contains(v)));
        let labels: Vec<String> = [500.0, 1e3, 2500.0, 2e4, 1e6, 1.5e6, 0.05, 0.0]
            .map(compact)
            .to_vec();
        assert_eq!(
            labels,
            ["500", "1k", "2.5k", "20k", "1M", "1.5M", "0.05", "0"]
        );
    }

    #[test]
    fn ranges_pad_and_widen_nearly_equal_values() {
        let (lo, hi) = padded_range([0.0, 10.0].into_iter());
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
        let (lo, hi) = padded_range([0.2, 0.200001, f64::NEG_INFINITY].into_iter());
        assert!((hi - lo - 0.0200001).abs() < 1e-9 && lo < 0.2 && hi > 0.200001);
        assert_eq!(padded_range([0.0].into_iter()), (-0.5, 0.5));
        assert_eq!(padded_range(std::iter::empty()), (0.0, 1.0));
    }
}
