//! The map formats: PGM (P5, P2, comments, 16 bits), PNG (grey, colour, alpha), the ROS
//! YAML and its modes, MovingAI maps and queries; and their errors.

use shapeshift::world::maps::{decode_image, load_map, load_ros, parse_map, parse_scen, MapError, MapOptions};
use std::path::PathBuf;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shapeshift-maps-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn png_bytes(w: u32, h: u32, color: png::ColorType, depth: png::BitDepth, data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut e = png::Encoder::new(&mut out, w, h);
    e.set_color(color);
    e.set_depth(depth);
    e.write_header().unwrap().write_image_data(data).unwrap();
    out
}

#[test]
fn pgm_binary_plain_comments_and_16_bits() {
    let p5 = b"P5\n# a comment\n3 2 # another\n255\n\x00\x80\xff\x10\x20\x30";
    let img = decode_image(p5, "a.pgm").unwrap();
    assert_eq!((img.width, img.height), (3, 2));
    assert_eq!(img.grey, vec![0, 128, 255, 16, 32, 48]);
    let p2 = b"P2\n# plain\n2 2\n# max\n15\n0 15\n# mid\n5 10\n";
    assert_eq!(decode_image(p2, "b.pgm").unwrap().grey, vec![0, 255, 85, 170]);
    let p5_16 = b"P5 2 1 65535\n\xff\xff\x80\x00";
    assert_eq!(decode_image(p5_16, "c.pgm").unwrap().grey, vec![255, 128]);
    let msg = |b: &[u8]| decode_image(b, "x.pgm").unwrap_err().to_string();
    assert!(msg(b"P5\n3 2\n255\n\x00\x00").contains("truncated pixel data"), "{}", msg(b"P5\n3 2\n255\n\x00"));
    assert!(msg(b"P2\n2 2\n255\n1 2 3").contains("truncated pixel data"));
    assert!(msg(b"P5\nthree 2\n255\n").contains("bad PGM header"));
    assert!(msg(b"P5\n3 2\n0\n").contains("maximum grey value 0"));
    assert!(msg(b"P2\n1 1\n10\n11").contains("above the maximum"));
    assert!(msg(b"GIF89a").contains("not a PGM"));
    assert!(msg(b"P5\n100000 100000\n255\n").contains("more than the"));
}

#[test]
fn png_grey_colour_palette_alpha() {
    let g = png_bytes(2, 1, png::ColorType::Grayscale, png::BitDepth::Eight, &[0, 200]);
    assert_eq!(decode_image(&g, "g.png").unwrap().grey, vec![0, 200]);
    let rgb = png_bytes(1, 1, png::ColorType::Rgb, png::BitDepth::Eight, &[30, 60, 90]);
    assert_eq!(decode_image(&rgb, "c.png").unwrap().grey, vec![60]);
    let rgba = png_bytes(2, 1, png::ColorType::Rgba, png::BitDepth::Eight, &[255, 255, 255, 0, 0, 0, 0, 255]);
    let i = decode_image(&rgba, "a.png").unwrap();
    assert_eq!((i.grey.clone(), i.alpha.clone()), (vec![255, 0], Some(vec![0, 255])));
    let g16 = png_bytes(1, 1, png::ColorType::Grayscale, png::BitDepth::Sixteen, &[0x80, 0x00]);
    assert_eq!(decode_image(&g16, "d.png").unwrap().grey, vec![128]);
    let cut = &g[..g.len() - 20];
    assert!(decode_image(cut, "t.png").unwrap_err().to_string().starts_with("t.png: bad PNG"));
}

/// A ROS map of one row of grey levels `levels` with `yaml` (its `image:` line added).
fn ros(name: &str, levels: &[u8], yaml: &str, unknown_free: bool) -> Result<Vec<bool>, MapError> {
    let d = dir(name);
    let mut pgm = format!("P5\n{} 1\n255\n", levels.len()).into_bytes();
    pgm.extend_from_slice(levels);
    std::fs::write(d.join("m.pgm"), pgm).unwrap();
    std::fs::write(d.join("m.yaml"), format!("image: m.pgm\n{yaml}")).unwrap();
    load_ros(&d.join("m.yaml"), unknown_free).map(|g| g.occupied)
}

const BASE: &str = "resolution: 0.1\norigin: [1.0, -2.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

#[test]
fn ros_modes_negate_and_unknown() {
    // p = (255 - v) / 255: 0 -> 1 occupied, 255 -> 0 free, 205 -> 0.196.. unknown, 100 -> 0.61 unknown
    let levels = [0, 255, 205, 100];
    assert_eq!(ros("tri", &levels, BASE, false).unwrap(), vec![true, false, true, true]);
    assert_eq!(ros("tri-free", &levels, BASE, true).unwrap(), vec![true, false, false, false]);
    let neg = format!("{BASE}negate: 1\n");
    // negate: p = v / 255, so 205 -> 0.80 occupied, 100 -> 0.39 unknown
    assert_eq!(ros("neg", &levels, &neg, true).unwrap(), vec![false, true, true, false]);
    // scale: in between is a probability, an obstacle from 50 % on
    let scale = format!("{BASE}mode: scale\n");
    assert_eq!(ros("scale", &[0, 255, 200, 100], &scale, true).unwrap(), vec![true, false, false, true]);
    // raw: the level is the occupancy in per cent, above 100 unknown
    let raw = format!("{BASE}mode: raw\n");
    assert_eq!(ros("raw", &[0, 100, 50, 255], &raw, true).unwrap(), vec![false, true, false, false]);
    assert_eq!(ros("raw2", &[0, 100, 50, 255], &raw, false).unwrap(), vec![false, true, true, true]);
    // the frame: metres, the origin the YAML's
    let d = dir("frame");
    std::fs::write(d.join("m.pgm"), b"P5\n4 2\n255\n\xff\xff\xff\x00\xff\xff\xff\xff").unwrap();
    std::fs::write(d.join("m.yaml"), format!("image: \"m.pgm\"  # quoted\n{BASE}")).unwrap();
    let m = load_map(&d.join("m.yaml"), &MapOptions::default()).unwrap();
    let b = m.world.bounds;
    assert!((b.min.x - 1.0).abs() < 1e-12 && (b.min.y + 2.0).abs() < 1e-12);
    assert!((b.max.x - 1.4).abs() < 1e-12 && (b.max.y + 1.8).abs() < 1e-12);
    assert_eq!(m.world.obstacles.len(), 1);
    // the occupied pixel is the top row's last: x 1.3..1.4, y -1.9..-1.8
    let a = m.world.obstacles[0].aabb;
    assert!((a.min.x - 1.3).abs() < 1e-9 && (a.min.y + 1.9).abs() < 1e-9, "{a:?}");
}

#[test]
fn ros_yaml_errors_name_the_file_line_and_problem() {
    let e = |name: &str, yaml: &str| ros(name, &[0], yaml, false).unwrap_err().to_string();
    assert!(e("y1", "resolution: 0.1\n").contains("origin is missing"));
    assert!(e("y2", &BASE.replace("0.65", "1.5")).contains("m.yaml:4: occupied_thresh must be between 0 and 1"));
    let reversed = "resolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 0.1\nfree_thresh: 0.5\n";
    assert!(e("y3", reversed).contains("must be below occupied_thresh"));
    assert!(e("y4", &format!("{BASE}mode: fancy\n")).contains("m.yaml:6: unknown mode \"fancy\""));
    assert!(e("y5", &BASE.replace("0.0]", "0.5]")).contains("rotated maps are not supported"));
    assert!(e("y6", &format!("{BASE}colour: red\n")).contains("unknown key"));
    assert!(e("y7", &BASE.replace("0.1\n", "fine\n")).contains("m.yaml:2: resolution must be a finite number"));
    assert!(e("y8", &format!("{BASE}negate: 2\n")).contains("negate must be 0 or 1"));
    let d = dir("noimg");
    std::fs::write(d.join("m.yaml"), format!("image: gone.pgm\n{BASE}")).unwrap();
    let msg = load_ros(&d.join("m.yaml"), false).unwrap_err().to_string();
    assert!(msg.contains("gone.pgm: cannot read"), "{msg}");
}

#[test]
fn movingai_map_and_scen() {
    let g = parse_map("type octile\nheight 2\nwidth 3\nmap\n.@T\nGSW\n", 2.0, "t.map").unwrap();
    assert_eq!(g.occupied, vec![false, true, true, false, true, true]);
    // row 0 is the top: cell (0, 0)'s centre is (1, 3) with 2 m cells
    assert_eq!(g.centre(0, 0), shapeshift::geometry::Vec2::new(1.0, 3.0));
    assert_eq!(g.cell_of(shapeshift::geometry::Vec2::new(1.0, 3.0)), Some((0, 0)));
    let e = |t: &str| parse_map(t, 1.0, "t.map").unwrap_err().to_string();
    assert!(e("type octile\nheight 2\nwidth 3\nmap\n...\n").contains("t.map:6: truncated map: 1 of 2 rows"));
    assert!(e("type octile\nheight 1\nwidth 3\nmap\n..\n").contains("t.map:5: row 0 has 2 cells"));
    assert!(e("type octile\nheight 1\nwidth 3\nmap\n..x\n").contains("unknown terrain \"x\" at column 2"));
    assert!(e("type hex\n").contains("t.map:1: bad header"));
    assert!(e("type octile\nheight 1\nwidth 1\nmap\n.\n.\n").contains("more rows"));
    let q = parse_scen("version 1\n0\tmaps/t.map\t3\t2\t0\t0\t2\t1\t2.41421\n", "t.map.scen").unwrap();
    assert_eq!((q[0].start, q[0].goal, q[0].optimal, q[0].line), ((0, 0), (2, 1), 2.41421, 2));
    let bad = parse_scen("version 1\n0\tt.map\t3\t2\tx\t0\t2\t1\t2\n", "s").unwrap_err().to_string();
    assert!(bad.contains("s:2: start x \"x\" is not a whole number"), "{bad}");
}
