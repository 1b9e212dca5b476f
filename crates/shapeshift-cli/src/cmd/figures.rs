//! `shapeshift figures`: the paper's experiments again, as pictures (PNG and SVG) and a
//! table, every file written atomically together.

use shapeshift::record::RunRecord;
use shapeshift::render::SvgOptions;
use shapeshift::scenario::Scenario;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `figures`.
#[derive(clap::Args)]
pub struct Args {
    /// The folder to write into (made when missing).
    #[arg(long)]
    out: PathBuf,
    /// Width of one panel in pixels (the single figures are this wide, fig2's three
    /// panels three times; 300 to 4000).
    #[arg(long, default_value_t = 900)]
    width: u32,
}

/// One run of a figure.
struct Run {
    scenario: Scenario,
    record: RunRecord,
    label: String,
}

fn run_one(name: &str, configs: Option<&str>, label: &str) -> anyhow::Result<Run> {
    let scenario = super::load_scenario(name, configs)?;
    let record = shapeshift_bench::bench::run_planner(
        shapeshift_bench::bench::PlannerKind::Paper,
        &scenario,
        &shapeshift_bench::bench::PlanOptions::default(),
    );
    Ok(Run { scenario, record, label: label.to_string() })
}

impl Run {
    fn title(&self) -> String {
        format!("{}: {:.2} m", self.label, self.record.path_length)
    }
    fn svg(&self, width: f64) -> String {
        let opts = SvgOptions { width_px: width, title: Some(self.title()), ..Default::default() };
        shapeshift::render::svg(&self.scenario, Some(&self.record), &self.scenario.params, &opts)
    }
}

/// Several SVG pictures side by side (`cols` to a row) in one SVG: each one nested as an
/// `<svg>` at its place.
pub fn combine(panels: &[String], cols: usize) -> String {
    let size = |s: &str| -> (f64, f64) {
        let attr = |name: &str| {
            let key = format!(" {name}=\"");
            s.find(&key).and_then(|i| {
                let rest = &s[i + key.len()..];
                rest[..rest.find('"')?].parse::<f64>().ok()
            })
        };
        (attr("width").unwrap_or(0.0), attr("height").unwrap_or(0.0))
    };
    let cols = cols.max(1);
    let sizes: Vec<(f64, f64)> = panels.iter().map(|p| size(p)).collect();
    let cell_w = sizes.iter().map(|s| s.0).fold(0.0, f64::max);
    let rows: Vec<f64> = sizes.chunks(cols).map(|r| r.iter().map(|s| s.1).fold(0.0, f64::max)).collect();
    let (w, h) = (cell_w * cols.min(panels.len()) as f64, rows.iter().sum::<f64>());
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.1} {h:.1}">"#
    );
    let _ = writeln!(s, r##"<rect x="0" y="0" width="{w:.1}" height="{h:.1}" fill="#ffffff"/>"##);
    let mut y = 0.0;
    for (r, chunk) in panels.chunks(cols).enumerate() {
        for (c, p) in chunk.iter().enumerate() {
            let x = c as f64 * cell_w;
            s.push_str(&p.replacen("<svg ", &format!(r#"<svg x="{x:.1}" y="{y:.1}" "#), 1));
        }
        y += rows[r];
    }
    s.push_str("</svg>\n");
    s
}

/// Runs `figures`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!((300..=4000).contains(&a.width), "--width must be 300 to 4000, got {}", a.width);
    if a.out.exists() {
        anyhow::ensure!(a.out.is_dir(), "{}: not a folder", a.out.display());
    } else {
        std::fs::create_dir_all(&a.out)
            .map_err(|e| anyhow::anyhow!("{}: cannot make the folder: {e}", a.out.display()))?;
    }
    let t0 = std::time::Instant::now();
    let w = f64::from(a.width);
    let fig2: Vec<Run> = [("T", "T: route l3"), ("T,d", "T, d: route l2"), ("T,d,L", "T, d, L: route l1")]
        .iter()
        .map(|(c, l)| run_one("paper-fig2", Some(c), &format!("paper-fig2, {l}")))
        .collect::<anyhow::Result<_>>()?;
    let f345: Vec<Run> = [("paper-fig3", "fig3 (T)"), ("paper-fig4", "fig4 (T, d)"), ("paper-fig5", "fig5 (T, d, L)")]
        .iter()
        .map(|(n, l)| run_one(n, None, &format!("paper-{l}")))
        .collect::<anyhow::Result<_>>()?;
    let traps: Vec<Run> = ["trap-cup", "trap-dead-end"]
        .iter()
        .map(|n| run_one(n, None, &format!("{n}, escaped")))
        .collect::<anyhow::Result<_>>()?;

    // (file stem, svg)
    let mut pics: Vec<(String, String)> = Vec::new();
    let panel_w = (w * 0.6).max(300.0);
    pics.push(("fig2".into(), combine(&fig2.iter().map(|r| r.svg(panel_w)).collect::<Vec<_>>(), 3)));
    for (r, stem) in f345.iter().zip(["fig3", "fig4", "fig5"]) {
        pics.push((stem.into(), r.svg(w)));
    }
    pics.push(("fig3-5".into(), combine(&f345.iter().map(|r| r.svg(panel_w)).collect::<Vec<_>>(), 3)));
    for r in &traps {
        pics.push((r.scenario.name.clone(), r.svg(w)));
    }
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for (stem, svg) in &pics {
        files.push((a.out.join(format!("{stem}.png")), crate::raster::png(svg)?));
        files.push((a.out.join(format!("{stem}.svg")), svg.clone().into_bytes()));
    }
    let all: Vec<&Run> = fig2.iter().chain(&f345).chain(&traps).collect();
    files.push((a.out.join("table.md"), table(&all).into_bytes()));
    let refs: Vec<(&Path, &[u8])> = files.iter().map(|(p, b)| (p.as_path(), b.as_slice())).collect();
    super::write_files_atomic(&refs)?;
    for (p, b) in &files {
        outln!("{}  {} bytes", p.display(), b.len());
    }
    outln!("{} files in {:.2} s", files.len(), t0.elapsed().as_secs_f64());
    Ok(ExitCode::SUCCESS)
}

/// The table of the runs: outcome, path length, travel time, transformations, escapes and
/// the reference planner's optimum (the paper's discs: a lower bound for the bodies).
fn table(runs: &[&Run]) -> String {
    let mut s = String::from(
        "# Figures: the runs\n\nMade by `shapeshift figures` (paper planner, default run options). Reference: the optimal \
         planner's shortest path for the same configurations (discs of the half-width: a lower bound \
         for the real bodies).\n\n\
         | figure | scenario | configurations | outcome | path length | travel time | transformations | escapes | reference optimum | ratio |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in runs {
        let rec = &r.record;
        let tr: Vec<String> = rec.transformations.iter().map(|t| format!("{}→{}", t.from, t.to)).collect();
        let opt = shapeshift::baselines::reference::optimal_length(&r.scenario);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.2} m | {:.1} s | {} | {} | {} | {} |",
            r.label,
            r.scenario.name,
            r.scenario.configurations.join(", "),
            rec.outcome.as_str(),
            rec.path_length,
            rec.travel_time,
            if tr.is_empty() { "none".to_string() } else { tr.join(", ") },
            rec.escapes.len(),
            opt.map_or("-".to_string(), |o| format!("{o:.2} m")),
            opt.map_or("-".to_string(), |o| format!("{:.3}", rec.path_length / o)),
        );
    }
    s
}
