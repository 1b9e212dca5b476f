//! Loads maps and prints how their grids trace: cells, polygons, vertices, time.
//!
//! `cargo run --release --example map_stats -- MAP [CELL_SIZE]`

use shapeshift::world::maps::{load_map, MapOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: map_stats MAP [CELL_SIZE]");
        std::process::exit(2);
    };
    let opts = MapOptions { cell_size: args.get(1).and_then(|s| s.parse().ok()), ..Default::default() };
    let t0 = std::time::Instant::now();
    let map = match load_map(std::path::Path::new(path), &opts) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let dt = t0.elapsed();
    let t1 = std::time::Instant::now();
    let polys = shapeshift::world::maps::polygons(&map.grid, 0.2);
    let dt_trace = t1.elapsed();
    let verts: usize = map.world.obstacles.iter().map(|o| o.points.len()).sum();
    println!(
        "{}: {} x {} cells ({} occupied), {} polygons, {} vertices; load and trace {:.1} ms, trace alone {:.1} ms ({} polygons)",
        map.file,
        map.grid.width,
        map.grid.height,
        map.grid.occupied_count(),
        map.world.obstacles.len(),
        verts,
        dt.as_secs_f64() * 1e3,
        dt_trace.as_secs_f64() * 1e3,
        polys.len()
    );
}
