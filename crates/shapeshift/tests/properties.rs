//! Property tests: on random solvable worlds the default planner's records pass the auditor,
//! keep their step budget and are the same for the same seed; the geometry kernels agree
//! with the `geo` crate on random segments and polygons.

use geo::{Contains, Distance, Euclidean, Intersects};
use proptest::prelude::*;
use shapeshift::baselines::randworld::{generate, RandomSpec};
use shapeshift::geometry::{
    distance_point_segment, point_in_polygon, polygon_self_intersection, segments_intersect, Vec2,
};
use shapeshift::run::oracle::{run, RunOptions};
use shapeshift::run::verify::verify;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(config(6))]

    #[test]
    fn random_worlds_plan_clean_within_budget_and_deterministically(
        seed in 0u64..1_000_000,
        density in 0.0f64..0.15,
        configs in prop::sample::select(vec!["T,d,L", "T,d", "T", "d,L"]),
    ) {
        let spec = RandomSpec {
            width: 24.0,
            height: 12.0,
            density,
            configurations: configs.split(',').map(String::from).collect(),
            barriers: 1,
            ..RandomSpec::default()
        };
        let Ok(w) = generate(&spec, seed, "prop") else { return Ok(()) };
        let sc = &w.scenario;
        let opts = RunOptions { seed, ..RunOptions::default() };
        let rec = run(sc, &opts);
        let v = verify(sc, &rec);
        prop_assert!(v.is_empty(), "seed {seed} {configs} density {density}: {v:?}");
        // the budget: a transformation and a move per control step, and the final step
        prop_assert!(rec.steps.len() <= sc.params.max_steps + 3, "{} steps", rec.steps.len());
        let again = run(sc, &opts);
        prop_assert_eq!(rec.to_json(), again.to_json());
    }
}

fn pt() -> impl Strategy<Value = (f64, f64)> {
    (-10.0f64..10.0, -10.0f64..10.0)
}

fn v((x, y): (f64, f64)) -> Vec2 {
    Vec2::new(x, y)
}

fn line(a: (f64, f64), b: (f64, f64)) -> geo::Line<f64> {
    geo::Line::new(geo::coord! { x: a.0, y: a.1 }, geo::coord! { x: b.0, y: b.1 })
}

/// A star-shaped (so simple) polygon about a random centre: random radii.
fn star() -> impl Strategy<Value = Vec<(f64, f64)>> {
    // one spoke in each of n equal sectors: every angle between spokes is below pi
    (pt(), prop::collection::vec((0.05f64..0.95, 0.5f64..6.0), 3..12)).prop_map(|(c, spokes)| {
        let n = spokes.len() as f64;
        spokes
            .iter()
            .enumerate()
            .map(|(i, &(t, r))| {
                let a = (i as f64 + t) / n * std::f64::consts::TAU;
                (c.0 + r * a.cos(), c.1 + r * a.sin())
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn point_segment_distance_agrees_with_geo(p in pt(), a in pt(), b in pt()) {
        let ours = distance_point_segment(v(p), v(a), v(b));
        let theirs = Euclidean.distance(&geo::Point::new(p.0, p.1), &line(a, b));
        prop_assert!((ours - theirs).abs() <= 1e-9 * (1.0 + theirs), "{ours} vs {theirs}");
    }

    #[test]
    fn segment_intersection_agrees_with_geo(a in pt(), b in pt(), c in pt(), d in pt()) {
        let ours = segments_intersect(v(a), v(b), v(c), v(d));
        let (la, lb) = (line(a, b), line(c, d));
        let theirs = la.intersects(&lb);
        // only a near-touch may go either way
        if ours != theirs {
            let gap = Euclidean.distance(&la, &lb);
            prop_assert!(gap < 1e-9, "ours {ours}, geo {theirs}, gap {gap}");
        }
    }

    #[test]
    fn touching_segments_intersect(a in pt(), b in pt(), c in pt()) {
        // sharing an end point
        prop_assert!(segments_intersect(v(a), v(b), v(b), v(c)));
        prop_assert!(line(a, b).intersects(&line(b, c)));
    }
}

proptest! {
    #![proptest_config(config(500))]

    #[test]
    fn point_in_polygon_agrees_with_geo(poly in star(), p in pt()) {
        prop_assume!(poly.len() >= 3);
        let ring: Vec<geo::Coord<f64>> = poly.iter().map(|&(x, y)| geo::coord! { x: x, y: y }).collect();
        let gp = geo::Polygon::new(geo::LineString::new(ring), vec![]);
        let q = geo::Point::new(p.0, p.1);
        prop_assume!(Euclidean.distance(&q, gp.exterior()) > 1e-9);
        let pts: Vec<Vec2> = poly.iter().map(|&q| v(q)).collect();
        prop_assert_eq!(point_in_polygon(v(p), &pts), gp.contains(&q));
    }

    #[test]
    fn star_polygons_are_simple(poly in star()) {
        prop_assume!(poly.len() >= 3);
        let pts: Vec<Vec2> = poly.iter().map(|&q| v(q)).collect();
        prop_assert_eq!(polygon_self_intersection(&pts), None);
    }

    #[test]
    fn self_intersection_agrees_with_geo_on_random_polygons(
        poly in prop::collection::vec(pt(), 3..9),
    ) {
        let n = poly.len();
        let pts: Vec<Vec2> = poly.iter().map(|&q| v(q)).collect();
        let edge = |i: usize| line(poly[i], poly[(i + 1) % n]);
        // geo's predicate on every pair of non-adjacent edges (random points: adjacent
        // edges do not fold back)
        let mut theirs = None;
        'outer: for i in 0..n {
            for j in i + 2..n {
                if i == 0 && j == n - 1 {
                    continue;
                }
                if edge(i).intersects(&edge(j)) {
                    theirs = Some((i, j));
                    break 'outer;
                }
            }
        }
        let ours = polygon_self_intersection(&pts);
        if ours != theirs {
            // a near-touch may go either way
            let (i, j) = ours.or(theirs).unwrap();
            let gap = Euclidean.distance(&edge(i), &edge(j));
            prop_assert!(gap < 1e-9, "ours {ours:?}, geo {theirs:?}");
        }
    }
}
