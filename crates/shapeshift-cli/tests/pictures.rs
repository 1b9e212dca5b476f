//! CLI tests of the pictures: `plan --png`, `render`, `figures` and `replay` (the real
//! binary). PNGs are decoded, SVGs parsed, the replay page checked self-contained.

mod common;

use common::{run, text, tmp};
use std::path::Path;

/// Width and height of a PNG, and whether it has more than one colour.
fn png_info(path: &Path) -> (u32, u32, bool) {
    let dec = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = info.color_type.samples() * info.bit_depth as usize / 8;
    let data = &buf[..info.buffer_size()];
    let first = &data[..px];
    let varied = data.chunks(px).any(|p| p != first);
    (info.width, info.height, varied)
}

/// The SVG parsed (panics when it is not XML), with its width and height.
fn svg_size(text: &str) -> (f64, f64) {
    let doc = roxmltree::Document::parse(text).expect("the SVG parses");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    (root.attribute("width").unwrap().parse().unwrap(), root.attribute("height").unwrap().parse().unwrap())
}

#[test]
fn plan_writes_the_same_picture_as_svg_and_png() {
    let (svg, png) = (tmp("pics-plan", "run.svg"), tmp("pics-plan", "run.png"));
    let o = run(&["plan", "paper-fig5", "--svg", svg.to_str().unwrap(), "--png", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let s = std::fs::read_to_string(&svg).unwrap();
    let (w, h) = svg_size(&s);
    let (pw, ph, varied) = png_info(&png);
    assert_eq!((f64::from(pw), f64::from(ph)), (w.round(), h.round()));
    assert!(varied);
    // footprints at the start and at every transformation, the legend's sizes, a scale bar
    assert!(s.matches(r#"class="footprint""#).count() >= 6, "{s}");
    assert!(s.contains("L 0.18 × 0.8 m"), "the legend gives L's half-width and half-length");
    assert!(s.contains(r#"class="scale-bar""#));
    // fixed colours by name: T blue, d red, L green
    assert!(s.contains(r##"data-config="L" points"##) && s.contains("#2ca02c"));
}

#[test]
fn render_draws_a_saved_record_and_names_a_bad_one() {
    let (json, png) = (tmp("pics-render", "run.json"), tmp("pics-render", "run.png"));
    let svg = tmp("pics-render", "run.svg");
    // the paper's method as published, which escapes the cup (the default body route needs
    // no escape)
    let o = run(&["plan", "trap-cup", "--route", "local", "--out", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let o = run(&[
        "render",
        "trap-cup",
        json.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--width",
        "600",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(png_info(&png).0, 600);
    let s = std::fs::read_to_string(&svg).unwrap();
    svg_size(&s);
    assert!(s.contains(r#"class="via-point""#), "the escape's via-points are drawn");
    // a bad record: exit 2, the file named, the old picture kept
    let bad = tmp("pics-render", "bad.json");
    std::fs::write(&bad, "{ not json").unwrap();
    let before = std::fs::read(&png).unwrap();
    let o = run(&["render", "trap-cup", bad.to_str().unwrap(), "--png", png.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("bad.json"), "{}", text(&o));
    assert_eq!(std::fs::read(&png).unwrap(), before);
    let o = run(&["render", "trap-cup", json.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "no output asked for: {}", text(&o));
}

#[test]
fn figures_writes_every_figure_and_the_table() {
    let dir = tmp("pics-figures", "out");
    let o = run(&["figures", "--out", dir.to_str().unwrap(), "--width", "500"]);
    assert!(o.status.success(), "{}", text(&o));
    for stem in ["fig2", "fig3", "fig4", "fig5", "fig3-5", "trap-cup", "trap-dead-end"] {
        let (w, _, varied) = png_info(&dir.join(format!("{stem}.png")));
        let s = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        let (sw, _) = svg_size(&s);
        assert_eq!(f64::from(w), sw.round(), "{stem}");
        assert!(varied, "{stem}");
        assert!(s.contains(r#"class="footprint""#), "{stem}: footprints");
    }
    // three panels side by side
    assert_eq!(png_info(&dir.join("fig2.png")).0, 3 * 300);
    for trap in ["trap-cup", "trap-dead-end"] {
        let s = std::fs::read_to_string(dir.join(format!("{trap}.svg"))).unwrap();
        assert!(s.contains(r#"class="escape""#) && s.contains(r#"class="via-point""#), "{trap}: escape drawn");
    }
    let table = std::fs::read_to_string(dir.join("table.md")).unwrap();
    assert_eq!(table.lines().filter(|l| l.starts_with("| paper-") || l.starts_with("| trap-")).count(), 8, "{table}");
    assert!(table.contains("reference optimum"));
}

/// Whether a page refers to anything outside itself.
fn external_references(page: &str) -> Vec<String> {
    let mut bad = Vec::new();
    let lower = page.to_ascii_lowercase();
    for needle in ["http://", "https://", "@import", "url(", "//cdn", "<link"] {
        if lower.contains(needle) {
            bad.push(needle.to_string());
        }
    }
    for (i, _) in lower.match_indices("src=") {
        let rest = lower[i + 4..].trim_start_matches(['"', '\'']);
        if !rest.starts_with("data:") {
            bad.push(lower[i..(i + 40).min(lower.len())].to_string());
        }
    }
    bad
}

#[test]
fn replay_of_a_sonar_run_is_self_contained_and_has_its_rays() {
    let (json, html) = (tmp("pics-replay", "run.json"), tmp("pics-replay", "run.html"));
    let o = run(&["plan", "two-gaps", "--perception", "sonar", "--record-sensors", "--out", json.to_str().unwrap()]);
    assert!(o.status.code().is_some_and(|c| c < 2), "{}", text(&o));
    // the scenario from the record's name (a built-in)
    let o = run(&["replay", json.to_str().unwrap(), "--html", html.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let page = std::fs::read_to_string(&html).unwrap();
    assert_eq!(external_references(&page), Vec::<String>::new());
    // the embedded data: every step, the sonar rays
    let start = page.find("const DATA = ").unwrap() + "const DATA = ".len();
    let end = start + page[start..].find(";\n").unwrap();
    let data: serde_json::Value = serde_json::from_str(&page[start..end]).unwrap();
    let rec: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(data["steps"]["x"].as_array().unwrap().len(), rec["steps"].as_array().unwrap().len());
    assert!(data["sonar"]["rays"].as_array().unwrap().len() > 100);
    assert!(page.contains("so.rays[k]"), "the page draws the rays");
    for id in ["play", "slider", "speed", "step", "time", "legend"] {
        assert!(page.contains(&format!(r#"id="{id}""#)), "{id}");
    }
}

#[test]
fn replay_names_a_scenario_it_cannot_guess() {
    let (json, html) = (tmp("pics-replay2", "run.json"), tmp("pics-replay2", "run.html"));
    let o = run(&["plan", "two-gaps", "--out", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let mut rec: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    rec["scenario"] = "my-own-world".into();
    std::fs::write(&json, rec.to_string()).unwrap();
    let o = run(&["replay", json.to_str().unwrap(), "--html", html.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--scenario"), "{}", text(&o));
    assert!(!html.exists());
    let o = run(&["replay", json.to_str().unwrap(), "--scenario", "two-gaps", "--html", html.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(external_references(&std::fs::read_to_string(&html).unwrap()).is_empty());
}
