//! The replay page in a real browser: headless Chromium loads it with `#autoplay`, plays
//! for a few seconds of virtual time, and the test reads the step counter and the error
//! box from the page's DOM, then takes a screenshot and checks that it is not blank.
//! Skipped (passes with a note) when `chromium` is not installed; `.ci/run` installs it.

mod common;

use common::{run, text, tmp};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The browser, when installed.
fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).flat_map(|d| ["chromium", "chromium-browser"].map(|n| d.join(n))).find(|p| p.is_file())
}

/// Chromium with the flags of a quiet, fresh, sandbox-free headless run.
fn browser(bin: &Path, profile: &Path) -> Command {
    let mut c = Command::new(bin);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
        "--hide-scrollbars",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    c
}

/// The text of the element `id="{id}"` in a dumped DOM.
fn element_text<'a>(dom: &'a str, id: &str) -> Option<&'a str> {
    let key = format!(r#"id="{id}""#);
    let at = dom.find(&key)?;
    let open_end = at + dom[at..].find('>')? + 1;
    let close = open_end + dom[open_end..].find('<')?;
    Some(&dom[open_end..close])
}

#[test]
fn replay_plays_in_headless_chromium() {
    let Some(bin) = chromium() else {
        println!("note: chromium is not installed: the browser test is skipped (.ci/run installs it)");
        return;
    };
    let (json, html) = (tmp("browser", "run.json"), tmp("browser", "replay.html"));
    let o = run(&["plan", "two-gaps", "--perception", "sonar", "--record-sensors", "--out", json.to_str().unwrap()]);
    assert!(o.status.code().is_some_and(|c| c < 2), "{}", text(&o));
    let o = run(&["replay", json.to_str().unwrap(), "--html", html.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let url = format!("file://{}#autoplay", html.canonicalize().unwrap().display());

    // play: the counter advanced, no error reached the page's error box
    let profile = tmp("browser", "profile-dom");
    let o = browser(&bin, &profile)
        .args(["--virtual-time-budget=3000", "--dump-dom", &url])
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "chromium failed: {}", String::from_utf8_lossy(&o.stderr));
    let step: usize = element_text(&dom, "step")
        .unwrap_or_else(|| panic!("no step counter in the page: {dom}"))
        .trim()
        .parse()
        .expect("the step counter is a number");
    assert!(step > 0, "the step counter did not advance");
    let errors = element_text(&dom, "errors").unwrap_or("");
    assert!(errors.trim().is_empty(), "the page reported errors: {errors}");
    assert!(dom.contains(r#"data-count="0""#), "the page counted errors");
    let time: f64 = element_text(&dom, "time").unwrap().trim().parse().unwrap();
    assert!(time > 0.0, "the time did not advance");

    // a screenshot that is not one colour
    let shot = tmp("browser", "shot.png");
    let _ = std::fs::remove_file(&shot);
    let profile = tmp("browser", "profile-shot");
    let o = browser(&bin, &profile)
        .args(["--virtual-time-budget=2000", "--window-size=1200,800"])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .output()
        .expect("chromium runs");
    assert!(o.status.success(), "chromium failed: {}", String::from_utf8_lossy(&o.stderr));
    let dec = png::Decoder::new(std::fs::File::open(&shot).expect("a screenshot"));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1200, 800));
    let px = info.color_type.samples() * info.bit_depth as usize / 8;
    let data = &buf[..info.buffer_size()];
    let colours: std::collections::HashSet<&[u8]> = data.chunks(px).step_by(7).collect();
    assert!(colours.len() > 8, "the screenshot is blank ({} colours)", colours.len());
}
