//! SVG pictures of a scenario and a run.
//!
//! One drawing, made of small layers: the arena and its obstacles, the visibility field
//! at a few poses, the sonar rays (records with sensing), the path coloured by
//! configuration, the escapes (a dashed line through the GA's via-points, a cross at
//! each), the robot's footprint (its oriented rectangle in the configuration's size) at
//! the start, at every transformation and every [`SvgOptions::footprint_every_m`] metres
//! of path, the start and the target, a legend and a scale bar in metres. The CLI
//! rasterises the same SVG to PNG.

use crate::geometry::{body_rect, OrientedRect, Pose, Vec2};
use crate::planning::params::PlannerParams;
use crate::planning::planner::field_rect;
use crate::record::{RunRecord, Step};
use crate::scenario::Scenario;
use std::fmt::Write as _;

/// Length a no-echo sonar ray is drawn to when the picture is not told the range the run
/// used ([`SvgOptions::sonar_max_range`] is `None`, as for a saved record, which does not
/// carry it): 1 m, faint, so that it shows the ranger's facing without claiming a range.
pub const NO_ECHO_RAY_M: f64 = 1.0;

/// Options of a picture.
#[derive(Clone, Debug, PartialEq)]
pub struct SvgOptions {
    /// Width of the picture in pixels. Default 900.
    pub width_px: f64,
    /// How many visibility fields to draw along the path. Default 4.
    pub fields: usize,
    /// A footprint every this many metres of path (besides the start and every
    /// transformation); 0 or less: none between. Default 3.
    pub footprint_every_m: f64,
    /// The sonar's maximum range in the run (no-echo rays are drawn to it); `None`: to
    /// [`NO_ECHO_RAY_M`]. Default `None`.
    pub sonar_max_range: Option<f64>,
    /// A title drawn in the legend instead of the scenario's name. Default `None`.
    pub title: Option<String>,
}

impl Default for SvgOptions {
    fn default() -> Self {
        SvgOptions { width_px: 900.0, fields: 4, footprint_every_m: 3.0, sonar_max_range: None, title: None }
    }
}

/// Colour of a configuration by its position in the robot's list, from the palette that
/// [`colour_of`] falls back on; the pictures use [`colour_of`], a fixed colour per name,
/// so that a configuration keeps its colour whatever the robot's list.
pub fn config_colour(i: usize) -> &'static str {
    PALETTE[i % PALETTE.len()]
}

const PALETTE: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"];

/// The fixed colour of a configuration name, the same in every picture and replay: T
/// blue, d red, L green, R purple; any other name one of [`config_colour`]'s palette by a
/// stable hash (FNV-1a) of the name.
pub fn colour_of(name: &str) -> &'static str {
    match name {
        "T" => "#1f77b4",
        "d" => "#d62728",
        "L" => "#2ca02c",
        "R" => "#9467bd",
        _ => {
            let mut h: u32 = 0x811c_9dc5;
            for b in name.bytes() {
                h = (h ^ u32::from(b)).wrapping_mul(0x0100_0193);
            }
            // the other four entries of the palette: never one of the fixed names' colours
            PALETTE[4 + (h % 4) as usize]
        }
    }
}

/// World to picture coordinates.
struct Frame {
    min_x: f64,
    max_y: f64,
    k: f64,
    margin: f64,
}

impl Frame {
    fn x(&self, v: f64) -> f64 {
        self.margin + (v - self.min_x) * self.k
    }
    fn y(&self, v: f64) -> f64 {
        self.margin + (self.max_y - v) * self.k
    }
    fn pt(&self, p: Vec2) -> String {
        format!("{:.2},{:.2}", self.x(p.x), self.y(p.y))
    }
    fn poly(&self, pts: &[Vec2]) -> String {
        pts.iter().map(|p| self.pt(*p)).collect::<Vec<_>>().join(" ")
    }
}

/// The scenario with the run drawn on it (or the scenario alone when `run` is `None`).
pub fn svg(scenario: &Scenario, run: Option<&RunRecord>, params: &PlannerParams, opts: &SvgOptions) -> String {
    let b = scenario.world.bounds;
    let (w, h) = (b.max.x - b.min.x, b.max.y - b.min.y);
    let margin = 10.0;
    let k = (opts.width_px - 2.0 * margin) / w;
    let fr = Frame { min_x: b.min.x, max_y: b.max.y, k, margin };
    let rows = legend_rows(scenario, run, opts, opts.width_px - 20.0);
    let arena_h = h * k + 2.0 * margin;
    let (pw, ph) = (opts.width_px, arena_h + legend_height(rows.len()));
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw:.0}" height="{ph:.0}" viewBox="0 0 {pw:.1} {ph:.1}" font-family="DejaVu Sans, sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r##"<rect x="0" y="0" width="{pw:.1}" height="{ph:.1}" fill="#ffffff"/>"##);
    draw_world(&mut s, scenario, &fr);
    if let Some(r) = run {
        draw_fields(&mut s, r, params, opts.fields, &fr);
        draw_sonar(&mut s, r, opts.sonar_max_range, &fr);
        draw_path(&mut s, r, &fr);
        draw_escapes(&mut s, r, &fr);
        draw_footprints(&mut s, scenario, r, opts.footprint_every_m, &fr);
        draw_transformations(&mut s, r, &fr);
    }
    draw_start_goal(&mut s, scenario, &fr);
    draw_legend(&mut s, &rows, arena_h);
    draw_scale_bar(&mut s, &fr, pw, ph, w);
    s.push_str("</svg>\n");
    s
}

fn draw_world(s: &mut String, scenario: &Scenario, fr: &Frame) {
    let b = scenario.world.bounds;
    let _ = writeln!(
        s,
        r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="#fbfbf8" stroke="#222" stroke-width="2"/>"##,
        fr.x(b.min.x),
        fr.y(b.max.y),
        (b.max.x - b.min.x) * fr.k,
        (b.max.y - b.min.y) * fr.k
    );
    for o in &scenario.world.obstacles {
        let _ = writeln!(
            s,
            r##"<polygon points="{}" fill="#9a9a9a" stroke="#444" stroke-width="1"/>"##,
            fr.poly(&o.points)
        );
    }
}

/// The visibility field (field_length along the heading from field_rear behind) at
/// `count` poses spread over the run.
fn draw_fields(s: &mut String, r: &RunRecord, params: &PlannerParams, count: usize, fr: &Frame) {
    let n = r.steps.len();
    if count == 0 || n < 2 {
        return;
    }
    for f in 0..count {
        let st = &r.steps[(f * (n - 1)) / count];
        let rect = field_rect(&Pose { pos: st.pos(), heading: st.heading }, params);
        let _ = writeln!(
            s,
            r##"<polygon class="field" points="{}" fill="#f2c14e" fill-opacity="0.12" stroke="#d4a017" stroke-dasharray="4 3" stroke-width="1"/>"##,
            fr.poly(&rect.corners())
        );
    }
}

/// Sonar returns (records made with `--record-sensors`): a ray to each echo, faint to
/// `max_range` (else [`NO_ECHO_RAY_M`]) when no echo came back; at most about 2000 rays.
fn draw_sonar(s: &mut String, r: &RunRecord, max_range: Option<f64>, fr: &Frame) {
    let Some(sensing) = &r.sensing else { return };
    let total: usize = sensing.steps.iter().map(|s| s.sonar.len()).sum();
    let every = total.div_ceil(2000).max(1);
    let no_echo = max_range.unwrap_or(NO_ECHO_RAY_M);
    for ray in sensing.steps.iter().flat_map(|s| s.sonar.iter()).step_by(every) {
        let (len, style) = match ray.range {
            Some(d) => (d, r##"stroke="#2a9d8f" stroke-opacity="0.35""##),
            None => (no_echo, r##"stroke="#2a9d8f" stroke-opacity="0.08""##),
        };
        let (ex, ey) = (ray.x + len * ray.heading.cos(), ray.y + len * ray.heading.sin());
        let _ = writeln!(
            s,
            r#"<line class="sonar" x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" {style} stroke-width="0.6"/>"#,
            fr.x(ray.x),
            fr.y(ray.y),
            fr.x(ex),
            fr.y(ey)
        );
        if ray.range.is_some() {
            let _ = writeln!(s, r##"<circle cx="{:.2}" cy="{:.2}" r="1.3" fill="#e76f51"/>"##, fr.x(ex), fr.y(ey));
        }
    }
}

/// The path, one polyline per run of a configuration, in its colour.
fn draw_path(s: &mut String, r: &RunRecord, fr: &Frame) {
    let n = r.steps.len();
    let mut i = 0;
    while i + 1 < n {
        let c = &r.steps[i].configuration;
        let mut j = i;
        let mut pts = vec![r.steps[i].pos()];
        while j + 1 < n && r.steps[j].configuration == *c {
            j += 1;
            pts.push(r.steps[j].pos());
        }
        let _ = writeln!(
            s,
            r#"<polyline class="path" points="{}" fill="none" stroke="{}" stroke-width="3" stroke-linejoin="round"/>"#,
            fr.poly(&pts),
            colour_of(c)
        );
        i = j.max(i + 1);
    }
}

/// Each escape: a dashed line from where the trap was detected through its via-points,
/// a small cross at each.
fn draw_escapes(s: &mut String, r: &RunRecord, fr: &Frame) {
    for (e_i, e) in r.escapes.iter().enumerate() {
        let mut pts: Vec<Vec2> = r.steps.get(e.step).map(|st| vec![st.pos()]).unwrap_or_default();
        pts.extend(e.via_points.iter().map(|v| Vec2::new(v[0], v[1])));
        let _ = writeln!(s, r#"<g class="escape" data-escape="{e_i}">"#);
        let _ = writeln!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#6a1b9a" stroke-width="1.5" stroke-dasharray="6 4"/>"##,
            fr.poly(&pts)
        );
        for v in &e.via_points {
            let (cx, cy) = (fr.x(v[0]), fr.y(v[1]));
            let d = 5.0;
            let _ = writeln!(
                s,
                r##"<path class="via-point" d="M{:.2},{:.2}L{:.2},{:.2}M{:.2},{:.2}L{:.2},{:.2}" stroke="#6a1b9a" stroke-width="2"/>"##,
                cx - d,
                cy - d,
                cx + d,
                cy + d,
                cx - d,
                cy + d,
                cx + d,
                cy - d
            );
        }
        if let Some(last) = e.via_points.last() {
            let _ = writeln!(
                s,
                r##"<text x="{:.2}" y="{:.2}" font-size="11" fill="#6a1b9a">escape {}</text>"##,
                fr.x(last[0]) + 7.0,
                fr.y(last[1]) + 12.0,
                e_i + 1
            );
        }
        s.push_str("</g>\n");
    }
}

/// The steps where a footprint is drawn: the start, every transformation, and the first
/// step past every `every_m` metres of path.
pub fn footprint_steps(r: &RunRecord, every_m: f64) -> Vec<usize> {
    let mut out = Vec::new();
    if r.steps.is_empty() {
        return out;
    }
    out.push(0);
    out.extend(r.transformations.iter().map(|t| t.step).filter(|&i| i < r.steps.len()));
    if every_m > 0.0 {
        let (mut run, mut next) = (0.0, every_m);
        for i in 1..r.steps.len() {
            run += r.steps[i - 1].pos().dist(r.steps[i].pos());
            if run >= next {
                out.push(i);
                while next <= run {
                    next += every_m;
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The robot's body at a step: its configuration's rectangle, or `None` for a
/// configuration the robot does not have.
fn body_at(scenario: &Scenario, st: &Step) -> Option<OrientedRect> {
    let c = scenario.robot.get(&st.configuration)?;
    Some(body_rect(st.pos(), st.heading, c.half_length, c.half_width))
}

fn draw_footprints(s: &mut String, scenario: &Scenario, r: &RunRecord, every_m: f64, fr: &Frame) {
    for i in footprint_steps(r, every_m) {
        let st = &r.steps[i];
        let Some(rect) = body_at(scenario, st) else { continue };
        let c = colour_of(&st.configuration);
        let _ = writeln!(
            s,
            r#"<polygon class="footprint" data-step="{i}" data-config="{}" points="{}" fill="{c}" fill-opacity="0.22" stroke="{c}" stroke-width="1.2"/>"#,
            esc(&st.configuration),
            fr.poly(&rect.corners())
        );
        // the heading: a tick from the centre to the front edge
        let front = st.pos() + Vec2::from_angle(st.heading) * rect.half_length;
        let _ = writeln!(
            s,
            r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{c}" stroke-width="1.2"/>"#,
            fr.x(st.x),
            fr.y(st.y),
            fr.x(front.x),
            fr.y(front.y)
        );
    }
}

fn draw_transformations(s: &mut String, r: &RunRecord, fr: &Frame) {
    for (i, t) in r.transformations.iter().enumerate() {
        if let Some(st) = r.steps.get(t.step) {
            // labels of transformations near each other alternate above and below
            let dy = if i % 2 == 0 { -7.0 } else { 16.0 };
            let _ = writeln!(
                s,
                r##"<g class="transformation"><circle cx="{:.2}" cy="{:.2}" r="4" fill="#fff" stroke="#000" stroke-width="1.5"/><text x="{:.2}" y="{:.2}" font-size="11">{}→{}</text></g>"##,
                fr.x(st.x),
                fr.y(st.y),
                fr.x(st.x) + 7.0,
                fr.y(st.y) + dy,
                esc(&t.from),
                esc(&t.to)
            );
        }
    }
}

fn draw_start_goal(s: &mut String, scenario: &Scenario, fr: &Frame) {
    let (sx, sy) = (fr.x(scenario.start.x), fr.y(scenario.start.y));
    let _ = writeln!(s, r##"<rect x="{:.2}" y="{:.2}" width="12" height="12" fill="#e00000"/>"##, sx - 6.0, sy - 6.0);
    let _ = writeln!(
        s,
        r##"<circle cx="{:.2}" cy="{:.2}" r="7" fill="none" stroke="#e00000" stroke-width="3"/>"##,
        fr.x(scenario.goal.x),
        fr.y(scenario.goal.y)
    );
}

/// One entry of the legend.
struct Item {
    text: String,
    swatch: Option<&'static str>,
    bold: bool,
}

impl Item {
    fn text(text: String) -> Self {
        Item { text, swatch: None, bold: false }
    }
    /// Estimated width in pixels at 12 px DejaVu Sans (about 7 px a character).
    fn width(&self) -> f64 {
        7.0 * self.text.chars().count() as f64 + if self.swatch.is_some() { 24.0 } else { 0.0 } + 14.0
    }
}

const ROW_H: f64 = 18.0;
/// Room kept at the right of the last legend row for the scale bar.
const SCALE_ROOM: f64 = 140.0;

/// The legend's rows, filled left to right within `width`: the title, each allowed
/// configuration with its colour, half-width and half-length; the run's outcome, length,
/// time and counts; what the marks mean.
fn legend_rows(scenario: &Scenario, run: Option<&RunRecord>, opts: &SvgOptions, width: f64) -> Vec<Vec<Item>> {
    let title = opts.title.clone().unwrap_or_else(|| scenario.name.clone());
    let mut items =
        vec![Item { text: title, swatch: None, bold: true }, Item::text("half-width × half-length:".into())];
    for c in scenario.allowed() {
        items.push(Item {
            text: format!("{} {} × {} m", c.name, c.half_width, c.half_length),
            swatch: Some(colour_of(&c.name)),
            bold: false,
        });
    }
    if let Some(r) = run {
        items.push(Item::text(format!(
            "{}: {:.2} m, {:.1} s, {} transformation(s), {} escape(s)",
            r.outcome.as_str(),
            r.path_length,
            r.travel_time,
            r.transformations.len(),
            r.escapes.len()
        )));
        items.push(Item::text(format!(
            "boxes: footprints every {} m; dashed: visibility field, escapes (crosses: via-points)",
            opts.footprint_every_m
        )));
    }
    let mut rows: Vec<Vec<Item>> = vec![Vec::new()];
    let mut used = 0.0;
    for it in items {
        let w = it.width();
        if used > 0.0 && used + w > width {
            rows.push(Vec::new());
            used = 0.0;
        }
        used += w;
        rows.last_mut().expect("a row").push(it);
    }
    let last: f64 = rows.last().map_or(0.0, |r| r.iter().map(Item::width).sum());
    if last + SCALE_ROOM > width {
        rows.push(Vec::new());
    }
    rows
}

/// The legend's height for its rows.
fn legend_height(rows: usize) -> f64 {
    rows as f64 * ROW_H + 10.0
}

fn draw_legend(s: &mut String, rows: &[Vec<Item>], top: f64) {
    for (r, row) in rows.iter().enumerate() {
        let y = top + 14.0 + r as f64 * ROW_H;
        let mut x = 10.0;
        for it in row {
            let mut tx = x;
            if let Some(col) = it.swatch {
                let _ = write!(
                    s,
                    r#"<rect class="legend-config" x="{x:.1}" y="{:.1}" width="18" height="10" fill="{col}" fill-opacity="0.35" stroke="{col}" stroke-width="1.5"/>"#,
                    y - 9.0
                );
                tx += 24.0;
            }
            let weight = if it.bold { r#" font-weight="bold""# } else { "" };
            let _ = writeln!(s, r##"<text x="{tx:.1}" y="{y:.1}" fill="#222"{weight}>{}</text>"##, esc(&it.text));
            x += it.width();
        }
    }
}

/// A round length (1, 2 or 5 times a power of ten) near a fifth of the arena's width.
pub fn scale_bar_length(world_width: f64) -> f64 {
    let target = (world_width / 5.0).max(1e-9);
    let p = 10f64.powf(target.log10().floor());
    [5.0, 2.0, 1.0].iter().map(|m| m * p).find(|&l| l <= target).unwrap_or(p)
}

fn draw_scale_bar(s: &mut String, fr: &Frame, pw: f64, ph: f64, world_width: f64) {
    let len = scale_bar_length(world_width);
    let px = len * fr.k;
    let (x1, y) = (pw - 20.0 - px, ph - 14.0);
    let label = if len >= 1.0 { format!("{len:.0} m") } else { format!("{len} m") };
    let _ = writeln!(
        s,
        r##"<g class="scale-bar"><path d="M{x1:.2},{:.2}V{y:.2}H{:.2}V{:.2}" fill="none" stroke="#000" stroke-width="2"/><text x="{:.2}" y="{:.2}" text-anchor="middle">{label}</text></g>"##,
        y - 5.0,
        x1 + px,
        y - 5.0,
        x1 + px / 2.0,
        y - 5.0
    );
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_fixed_per_name() {
        assert_eq!(colour_of("T"), "#1f77b4");
        assert_eq!(colour_of("d"), "#d62728");
        assert_eq!(colour_of("L"), "#2ca02c");
        assert_eq!(colour_of("R"), "#9467bd");
        assert_eq!(colour_of("wide"), colour_of("wide"));
        assert!(!["#1f77b4", "#d62728", "#2ca02c", "#9467bd"].contains(&colour_of("wide")));
    }

    #[test]
    fn scale_bar_is_round() {
        assert_eq!(scale_bar_length(40.0), 5.0);
        assert_eq!(scale_bar_length(100.0), 20.0);
        assert_eq!(scale_bar_length(3.0), 0.5);
    }
}
