//! Grid to polygons: every occupied cell covered, no free cell centre covered (tolerance
//! below half a cell), every polygon simple, on the shared maps and on random grids.

mod common;

use common::shared;
use proptest::prelude::*;
use shapeshift::geometry::{point_in_polygon, polygon_self_intersection, signed_area2, Vec2};
use shapeshift::world::maps::{load_map, polygons, MapOptions, OccupancyGrid};

/// Points of a cell: its centre and four points just inside its corners.
fn cell_points(g: &OccupancyGrid, c: usize, r: usize) -> [Vec2; 5] {
    let p = g.centre(c, r);
    let d = 0.49 * g.cell;
    [p, p + Vec2::new(-d, -d), p + Vec2::new(d, -d), p + Vec2::new(d, d), p + Vec2::new(-d, d)]
}

/// Checks the polygons of `g` traced with `tol`; returns a description of the first fault.
fn check(g: &OccupancyGrid, tol: f64) -> Result<(), String> {
    let polys = polygons(g, tol);
    let bounds = g.bounds();
    for (k, p) in polys.iter().enumerate() {
        if p.len() < 3 || signed_area2(p) <= 0.0 {
            return Err(format!("polygon {k} is degenerate or clockwise: {p:?}"));
        }
        if let Some(e) = polygon_self_intersection(p) {
            return Err(format!("polygon {k} crosses itself at edges {e:?}: {p:?}"));
        }
        if p.iter().any(|q| !bounds.contains(*q)) {
            return Err(format!("polygon {k} leaves the map"));
        }
    }
    let boxes: Vec<_> = polys.iter().map(|p| shapeshift::geometry::Aabb::of_points(p)).collect();
    let covered = |q: Vec2| (0..polys.len()).any(|k| boxes[k].contains(q) && point_in_polygon(q, &polys[k]));
    for r in 0..g.height {
        for c in 0..g.width {
            if g.is_occupied(c, r) {
                if let Some(q) = cell_points(g, c, r).into_iter().find(|&q| !covered(q)) {
                    return Err(format!("occupied cell ({c}, {r}) is not covered at {q:?}"));
                }
            } else if tol < 0.5 && covered(g.centre(c, r)) {
                return Err(format!("free cell ({c}, {r}) has its centre covered"));
            }
        }
    }
    Ok(())
}

#[test]
fn shared_maps_are_covered_exactly_by_simple_polygons() {
    for (rel, cell) in
        [("movingai/arena.map", None), ("movingai/64room_000.map", Some(2.0)), ("ros/turtlebot3_world/map.yaml", None)]
    {
        let m =
            load_map(&shared(&format!("data/{rel}")), &MapOptions { cell_size: cell, ..Default::default() }).unwrap();
        for tol in [0.0, 0.2, 1.0] {
            check(&m.grid, tol).unwrap_or_else(|e| panic!("{rel}, tolerance {tol}: {e}"));
        }
    }
}

fn grid_of(w: usize, h: usize, cells: &[bool], cell: f64) -> OccupancyGrid {
    let mut g = OccupancyGrid::new(w, h, cell, Vec2::new(-3.0, 2.0), "random").unwrap();
    g.occupied.copy_from_slice(&cells[..w * h]);
    g
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn random_grids_are_covered_by_simple_polygons(
        w in 1usize..20,
        h in 1usize..20,
        cells in proptest::collection::vec(any::<bool>(), 400),
        tol in prop_oneof![Just(0.0), Just(0.2), 0.0f64..3.0],
        cell in prop_oneof![Just(1.0), Just(0.05), 0.1f64..3.0],
    ) {
        let g = grid_of(w, h, &cells, cell);
        prop_assert!(check(&g, tol).is_ok(), "{:?}", check(&g, tol));
    }

    #[test]
    fn sparse_and_dense_grids_too(
        w in 1usize..30,
        h in 1usize..30,
        seeds in proptest::collection::vec(0u8..10, 900),
        dense in any::<bool>(),
        tol in 0.0f64..2.0,
    ) {
        let cells: Vec<bool> = seeds.iter().map(|&s| if dense { s < 8 } else { s < 2 }).collect();
        let g = grid_of(w, h, &cells, 1.0);
        prop_assert!(check(&g, tol).is_ok(), "{:?}", check(&g, tol));
    }
}
