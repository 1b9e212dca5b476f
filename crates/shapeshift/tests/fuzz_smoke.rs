//! The fuzz targets' entry points (`shapeshift::fuzz`) on stable: every seed input (with
//! `fuzz/seeds/TARGET/`), every kept regression input and a few thousand mutations of the
//! seeds (byte flips, truncations, insertions, from a seeded RNG) must give `Ok` or `Err`,
//! never a panic, each within a bounded time.
//!
//! `SHAPESHIFT_FUZZ_TARGET=NAME SHAPESHIFT_FUZZ_SECONDS=S cargo test --test fuzz_smoke --
//! --ignored fuzz_for_a_while` mutates for that long (what `fuzz/run.sh` runs without a
//! nightly toolchain) and prints the executions.

mod common;

use rand::{Rng, SeedableRng};
use shapeshift::fuzz::ENTRY_POINTS;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files_in(dir: &Path, ext: &[&str]) -> Vec<Vec<u8>> {
    let Ok(rd) = std::fs::read_dir(dir) else { return vec![] };
    let mut paths: Vec<PathBuf> = rd
        .flatten()
        .map(|e| e.path())
        .filter(|p| ext.is_empty() || p.extension().is_some_and(|x| ext.contains(&x.to_string_lossy().as_ref())))
        .collect();
    paths.sort();
    paths.iter().filter_map(|p| std::fs::read(p).ok()).collect()
}

fn tiny_png(w: u32, h: u32, colour: png::ColorType) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(colour);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().unwrap();
        let n = (w * h) as usize * colour.samples();
        wr.write_image_data(&(0..n).map(|i| (i * 37 % 256) as u8).collect::<Vec<_>>()).unwrap();
    }
    out
}

/// The seed inputs of entry point `name`.
fn seeds(name: &str) -> Vec<Vec<u8>> {
    let shared = common::shared("data");
    let mut out: Vec<Vec<u8>> = match name {
        "scenario_toml" => {
            let mut v = files_in(&manifest().join("scenarios"), &["toml"]);
            v.extend(
                shapeshift::scenario::builtin::names()
                    .iter()
                    .map(|n| shapeshift::scenario::builtin::get(n).unwrap().to_toml().into_bytes()),
            );
            v
        }
        "record_json" => ["paper-fig4", "paper-fig5"]
            .iter()
            .map(|n| {
                let sc = shapeshift::scenario::builtin::get(n).unwrap();
                shapeshift::run::oracle::run(&sc, &Default::default()).to_json().into_bytes()
            })
            .collect(),
        "sonar_toml" => vec![
            shapeshift::run::sonar::SonarOptions::default().to_toml().into_bytes(),
            b"safety_margin = 0.12\n[sensors.sonar]\ncone_angle_deg = 25.0\n[memory]\ncell = 0.07\n".to_vec(),
        ],
        "movingai_map" => {
            let mut v = files_in(&shared.join("movingai"), &["map"]);
            v.push(b"type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n".to_vec());
            v
        }
        "movingai_scen" => {
            let mut v = files_in(&shared.join("movingai"), &["scen"]);
            v.push(b"version 1\n0\tarena.map\t49\t49\t1\t11\t1\t12\t1.00000000\n".to_vec());
            v
        }
        "pgm" => {
            let mut v = files_in(&shared.join("ros/turtlebot3_world"), &["pgm"]);
            v.push(b"P2\n# a comment\n3 2\n255\n0 128 255\n255 0 10\n".to_vec());
            v.push(b"P5\n2 2\n255\n\x00\x80\xff\x10".to_vec());
            v.push(b"P5 2 1 65535\n\x00\x01\xff\xff".to_vec());
            v
        }
        "png" => vec![
            tiny_png(3, 2, png::ColorType::Grayscale),
            tiny_png(2, 2, png::ColorType::Rgba),
            tiny_png(4, 1, png::ColorType::GrayscaleAlpha),
        ],
        "map_yaml" => {
            let mut v = files_in(&shared.join("ros/turtlebot3_world"), &["yaml"]);
            v.push(
                b"image: map.pgm\nresolution: 0.05\norigin: [-10.0, -10.0, 0.0]\nnegate: 0\n\
                  occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n"
                    .to_vec(),
            );
            v
        }
        _ => panic!("no seeds for {name}"),
    };
    // the fuzz crate's hand-made seeds (fuzz/seeds/NAME: palette, 16-bit and interlaced
    // PNGs, CRLF maps, ...) and every input that once crashed a target
    out.extend(files_in(&manifest().join("../../fuzz/seeds").join(name), &[]));
    out.extend(files_in(&manifest().join("tests/fuzz_regressions").join(name), &[]));
    out
}

/// One mutation of `input`: flips, truncations, insertions, repeats.
fn mutate(rng: &mut impl Rng, input: &[u8]) -> Vec<u8> {
    let mut v = input.to_vec();
    for _ in 0..rng.gen_range(1..=4) {
        let n = v.len();
        match rng.gen_range(0..6) {
            0 if n > 0 => {
                let i = rng.gen_range(0..n);
                v[i] ^= 1 << rng.gen_range(0..8);
            }
            1 if n > 0 => v.truncate(rng.gen_range(0..n)),
            2 => {
                let i = rng.gen_range(0..=n);
                let interesting: &[&[u8]] =
                    &[b"0", b"-1", b"1e308", b"nan", b"inf", b"[", b"]", b"\"", b"\n", b"99999999999", b"#", b" "];
                let ins = interesting[rng.gen_range(0..interesting.len())];
                v.splice(i..i, ins.iter().copied());
            }
            3 if n > 0 => {
                let i = rng.gen_range(0..n);
                v[i] = rng.gen();
            }
            4 if n > 1 => {
                // repeat a slice
                let a = rng.gen_range(0..n);
                let b = (a + rng.gen_range(1..64)).min(n);
                let piece = v[a..b].to_vec();
                v.splice(b..b, piece);
            }
            _ if n > 0 => {
                let i = rng.gen_range(0..n);
                v.remove(i);
            }
            _ => v.push(rng.gen()),
        }
    }
    v
}

/// Feeds `f` one input; a panic fails with the input shown; returns the time taken.
fn feed(name: &str, f: fn(&[u8]) -> Result<(), String>, input: &[u8]) -> Duration {
    let t0 = Instant::now();
    let r = std::panic::catch_unwind(|| {
        let _ = f(input);
    });
    if r.is_err() {
        let keep = std::env::temp_dir().join(format!("shapeshift-fuzz-crash-{name}"));
        let _ = std::fs::write(&keep, input);
        panic!("{name} panicked on an input of {} bytes (kept in {})", input.len(), keep.display());
    }
    t0.elapsed()
}

/// Mutates the seeds of `name` until `count` inputs or `time` have passed; returns the
/// executions.
fn mutate_loop(name: &str, count: usize, time: Duration, seed: u64) -> usize {
    let f = ENTRY_POINTS.iter().find(|(n, _)| *n == name).unwrap().1;
    let corpus = seeds(name);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let t0 = Instant::now();
    let mut runs = 0;
    while runs < count && t0.elapsed() < time {
        let base = &corpus[rng.gen_range(0..corpus.len())];
        // a large seed is cut to a window first, so that most time goes to small inputs
        let base: &[u8] = if base.len() > 8192 && rng.gen_bool(0.8) { &base[..8192] } else { base };
        let input = mutate(&mut rng, base);
        let dt = feed(name, f, &input);
        assert!(dt < Duration::from_secs(10), "{name}: one input took {dt:?}");
        runs += 1;
    }
    runs
}

#[test]
fn every_seed_and_regression_input_is_read_without_panic() {
    for &(name, f) in ENTRY_POINTS {
        let corpus = seeds(name);
        assert!(!corpus.is_empty(), "{name}");
        for input in &corpus {
            let dt = feed(name, f, input);
            assert!(dt < Duration::from_secs(10), "{name}: a seed took {dt:?}");
        }
    }
    // the seeds that are valid are read as valid
    for name in ["scenario_toml", "record_json", "sonar_toml", "movingai_map", "pgm", "png", "map_yaml"] {
        let f = ENTRY_POINTS.iter().find(|(n, _)| *n == name).unwrap().1;
        assert!(f(&seeds(name)[0]).is_ok(), "{name}: {:?}", f(&seeds(name)[0]));
    }
}

#[test]
fn mutated_inputs_are_read_without_panic() {
    let mut total = 0;
    for (k, &(name, _)) in ENTRY_POINTS.iter().enumerate() {
        total += mutate_loop(name, 2000, Duration::from_secs(3), k as u64);
    }
    assert!(total >= 8000, "{total} executions");
}

#[test]
#[ignore = "a long fuzzing loop: set SHAPESHIFT_FUZZ_TARGET and SHAPESHIFT_FUZZ_SECONDS"]
fn fuzz_for_a_while() {
    let secs: f64 = std::env::var("SHAPESHIFT_FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(10.0);
    let targets: Vec<String> = match std::env::var("SHAPESHIFT_FUZZ_TARGET") {
        Ok(t) if t != "all" => vec![t],
        _ => ENTRY_POINTS.iter().map(|(n, _)| n.to_string()).collect(),
    };
    let seed = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_secs();
    for t in &targets {
        let runs = mutate_loop(t, usize::MAX, Duration::from_secs_f64(secs), seed);
        println!("{t}: {runs} executions in {secs} s (seed {seed}), no panic");
    }
}

#[test]
fn a_palette_not_a_whole_number_of_colours_is_refused_with_an_error() {
    // found by fuzzing png: a PLTE chunk of 28 bytes panicked in the png crate
    let bytes = std::fs::read(manifest().join("tests/fuzz_regressions/png/plte-not-multiple-of-3.png")).unwrap();
    let e = shapeshift::world::maps::decode_png(&bytes, "crash.png").unwrap_err().to_string();
    assert!(e.contains("crash.png") && e.contains("PLTE chunk has 28 bytes"), "{e}");
}
