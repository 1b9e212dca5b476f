//! SVG pictures of a scenario and a run.

use crate::params::PlannerParams;
use crate::planner::{field_rect, Pose};
use crate::record::RunRecord;
use crate::scenario::Scenario;
use std::fmt::Write as _;

/// Options of a picture.
#[derive(Clone, Debug, PartialEq)]
pub struct SvgOptions {
    /// Width of the picture in pixels. Default 900.
    pub width_px: f64,
    /// How many visibility fields to draw along the path. Default 4.
    pub fields: usize,
}

impl Default for SvgOptions {
    fn default() -> Self {
        SvgOptions { width_px: 900.0, fields: 4 }
    }
}

/// Colour of a configuration by its position in the robot's list.
pub fn config_colour(i: usize) -> &'static str {
    const C: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"];
    C[i % C.len()]
}

/// The scenario with the run drawn on it (or the scenario alone when `run` is `None`).
pub fn svg(scenario: &Scenario, run: Option<&RunRecord>, params: &PlannerParams, opts: &SvgOptions) -> String {
    let b = scenario.world.bounds;
    let (w, h) = (b.max.x - b.min.x, b.max.y - b.min.y);
    let margin = 10.0;
    let legend_h = 28.0;
    let k = (opts.width_px - 2.0 * margin) / w;
    let (pw, ph) = (opts.width_px, h * k + 2.0 * margin + legend_h);
    let x = |v: f64| margin + (v - b.min.x) * k;
    let y = |v: f64| margin + (b.max.y - v) * k;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw:.0}" height="{ph:.0}" viewBox="0 0 {pw:.1} {ph:.1}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r##"<rect x="0" y="0" width="{pw:.1}" height="{ph:.1}" fill="#ffffff"/>"##);
    let _ = writeln!(
        s,
        r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="#fbfbf8" stroke="#222" stroke-width="2"/>"##,
        x(b.min.x),
        y(b.max.y),
        w * k,
        h * k
    );
    for o in &scenario.world.obstacles {
        let pts: Vec<String> = o.points.iter().map(|p| format!("{:.2},{:.2}", x(p.x), y(p.y))).collect();
        let _ = writeln!(s, r##"<polygon points="{}" fill="#9a9a9a" stroke="#444" stroke-width="1"/>"##, pts.join(" "));
    }
    let names: Vec<&str> = scenario.robot.configurations.iter().map(|c| c.name.as_str()).collect();
    let colour_of = |n: &str| config_colour(names.iter().position(|m| *m == n).unwrap_or(0));
    if let Some(r) = run {
        // visibility fields at a few poses
        let n = r.steps.len();
        if opts.fields > 0 && n > 1 {
            for f in 0..opts.fields {
                let i = (f * (n - 1)) / opts.fields.max(1);
                let st = &r.steps[i];
                let rect = field_rect(&Pose { pos: st.pos(), heading: st.heading }, params);
                let pts: Vec<String> = rect.corners().iter().map(|p| format!("{:.2},{:.2}", x(p.x), y(p.y))).collect();
                let _ = writeln!(
                    s,
                    r##"<polygon points="{}" fill="#f2c14e" fill-opacity="0.12" stroke="#d4a017" stroke-dasharray="4 3" stroke-width="1"/>"##,
                    pts.join(" ")
                );
            }
        }
        // sonar returns (records made with --record-sensors): a ray to each echo, faint
        // to the full range when no echo came back; at most about 2000 rays
        if let Some(sensing) = &r.sensing {
            let total: usize = sensing.steps.iter().map(|s| s.sonar.len()).sum();
            let every = total.div_ceil(2000).max(1);
            let max_range = crate::sensors::SonarParams::default().max_range;
            for ray in sensing.steps.iter().flat_map(|s| s.sonar.iter()).step_by(every) {
                let (len, style) = match ray.range {
                    Some(d) => (d, r##"stroke="#2a9d8f" stroke-opacity="0.35""##),
                    None => (max_range, r##"stroke="#2a9d8f" stroke-opacity="0.08""##),
                };
                let (ex, ey) = (ray.x + len * ray.heading.cos(), ray.y + len * ray.heading.sin());
                let _ = writeln!(
                    s,
                    r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" {style} stroke-width="0.6"/>"#,
                    x(ray.x),
                    y(ray.y),
                    x(ex),
                    y(ey)
                );
                if ray.range.is_some() {
                    let _ = writeln!(s, r##"<circle cx="{:.2}" cy="{:.2}" r="1.3" fill="#e76f51"/>"##, x(ex), y(ey));
                }
            }
        }
        // the path, one polyline per run of a configuration
        let mut i = 0;
        while i + 1 < n {
            let c = &r.steps[i].configuration;
            let mut j = i;
            let mut pts = vec![format!("{:.2},{:.2}", x(r.steps[i].x), y(r.steps[i].y))];
            while j + 1 < n && r.steps[j].configuration == *c {
                j += 1;
                pts.push(format!("{:.2},{:.2}", x(r.steps[j].x), y(r.steps[j].y)));
            }
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="3" stroke-linejoin="round"/>"#,
                pts.join(" "),
                colour_of(c)
            );
            i = j.max(i + 1);
        }
        for t in &r.transformations {
            if let Some(st) = r.steps.get(t.step) {
                let _ = writeln!(
                    s,
                    r##"<g><circle cx="{:.2}" cy="{:.2}" r="5" fill="#fff" stroke="#000" stroke-width="1.5"/><text x="{:.2}" y="{:.2}" font-size="11">{}→{}</text></g>"##,
                    x(st.x),
                    y(st.y),
                    x(st.x) + 7.0,
                    y(st.y) - 7.0,
                    esc(&t.from),
                    esc(&t.to)
                );
            }
        }
    }
    let (sx, sy) = (x(scenario.start.x), y(scenario.start.y));
    let _ = writeln!(s, r##"<rect x="{:.2}" y="{:.2}" width="12" height="12" fill="#e00000"/>"##, sx - 6.0, sy - 6.0);
    let _ = writeln!(
        s,
        r##"<circle cx="{:.2}" cy="{:.2}" r="7" fill="none" stroke="#e00000" stroke-width="3"/>"##,
        x(scenario.goal.x),
        y(scenario.goal.y)
    );
    // legend
    let ly = ph - legend_h / 2.0 + 4.0;
    let mut lx = margin;
    let _ = writeln!(s, r##"<text x="{lx:.1}" y="{ly:.1}" fill="#000">{}</text>"##, esc(&scenario.name));
    lx += 12.0 + 7.0 * scenario.name.len() as f64;
    for (i, c) in scenario.robot.configurations.iter().enumerate() {
        if !scenario.configurations.contains(&c.name) {
            continue;
        }
        let _ = writeln!(
            s,
            r#"<line x1="{lx:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="4"/><text x="{:.1}" y="{ly:.1}">{} (half-width {} m)</text>"#,
            ly - 4.0,
            lx + 22.0,
            ly - 4.0,
            config_colour(i),
            lx + 27.0,
            esc(&c.name),
            c.half_width
        );
        lx += 160.0;
    }
    if let Some(r) = run {
        let _ = writeln!(
            s,
            r##"<text x="{lx:.1}" y="{ly:.1}" fill="#333">{}: {:.2} m, {} transformation(s)</text>"##,
            r.outcome.as_str(),
            r.path_length,
            r.transformations.len()
        );
    }
    s.push_str("</svg>\n");
    s
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}
