//! Baseline: Khatib's classic artificial potential field (`--planner classic`).
//!
//! O. Khatib, "Real-time obstacle avoidance for manipulators and mobile robots" (1986):
//!
//! - attraction `U_att = ½ k_att |x − x_goal|²` (quadratic);
//! - repulsion of each obstacle (and each wall) `U_rep = ½ η (1/ρ − 1/ρ0)²` while its
//!   distance `ρ ≤ ρ0` (the influence distance), zero beyond; `ρ` is measured from the
//!   robot's disc (its centre's distance minus the half-width) to the obstacle's nearest
//!   point;
//! - the robot descends the gradient: each step moves `speed × dt` (at most `max_step`)
//!   along `−∇(U_att + ΣU_rep)`.
//!
//! Unlike the paper's planner it sees the whole world (no visibility field), never changes
//! configuration (it stays in the first allowed one), closes no gaps and has no escape from
//! local minima. To keep the comparison about path quality, not crashes, every move gets
//! the same hard check the paper's planner makes: the swept disc of the step must clear
//! every obstacle and wall by the half-width plus `safety_margin`; a blocked step is
//! halved up to [`ClassicParams::halvings`] times, then the run ends `stuck`. The run also
//! ends `stuck` when the best distance to the target has not improved by 5 cm over
//! `stuck_window` steps (a local minimum or an oscillation), and `timeout` after
//! `max_steps`.

use crate::geometry::{closest_point_segment, distance2_segment_segment, point_in_polygon, Aabb, Vec2};
use crate::record::{Outcome, RunRecord, Step};
use crate::scenario::Scenario;
use crate::world::{Stamp, World};

/// Coefficients of the classic field. The defaults are ours (the paper under comparison
/// gives none for this baseline); they make the repulsion matter only within about a metre.
#[derive(Clone, Debug, PartialEq)]
pub struct ClassicParams {
    /// Attraction gain `k_att`, per second squared (units cancel: only the direction of the
    /// gradient is used). Default 1.0.
    pub k_att: f64,
    /// Repulsion gain `η`, cubic metres. Default 1.0.
    pub eta: f64,
    /// Influence distance `ρ0`, metres. Default 1.0.
    pub rho0: f64,
    /// How many times a blocked step is halved before the run is declared stuck. Default 4.
    pub halvings: usize,
}

impl Default for ClassicParams {
    fn default() -> Self {
        ClassicParams { k_att: 1.0, eta: 1.0, rho0: 1.0, halvings: 4 }
    }
}

/// Whether the disc of radius `r` swept from `a` to `b` stays clear of every obstacle and
/// wall of `world` (by at least `r`). Exact: segment-to-segment distances against every
/// obstacle whose box comes near the step.
fn step_clear(world: &World, a: Vec2, b: Vec2, r: f64, stamp: &mut Stamp) -> bool {
    let inner = world.bounds.inflated(-r);
    if !inner.contains(a) || !inner.contains(b) {
        return false;
    }
    let region =
        Aabb { min: Vec2::new(a.x.min(b.x), a.y.min(b.y)), max: Vec2::new(a.x.max(b.x), a.y.max(b.y)) }.inflated(r);
    let r2 = r * r;
    let mut clear = true;
    world.for_each_obstacle_in(&region, stamp, |i| {
        if !clear {
            return;
        }
        let o = &world.obstacles[i];
        if point_in_polygon(a, &o.points) || o.edges().any(|(p, q)| distance2_segment_segment(a, b, p, q) < r2) {
            clear = false;
        }
    });
    clear
}

/// `−∇U` at `x` for a disc of radius `r`.
fn descent(world: &World, goal: Vec2, x: Vec2, r: f64, p: &ClassicParams, stamp: &mut Stamp) -> Vec2 {
    let mut f = (goal - x) * p.k_att;
    let rho_min = 1e-3;
    let mut push = |nearest: Vec2| {
        let d = x - nearest;
        let dist = d.norm();
        if dist < 1e-12 {
            return;
        }
        let rho = (dist - r).max(rho_min);
        if rho <= p.rho0 {
            let mag = p.eta * (1.0 / rho - 1.0 / p.rho0) / (rho * rho);
            f += d * (mag / dist);
        }
    };
    // the walls: the nearest point of each
    let b = world.bounds;
    for w in [Vec2::new(b.min.x, x.y), Vec2::new(b.max.x, x.y), Vec2::new(x.x, b.min.y), Vec2::new(x.x, b.max.y)] {
        push(w);
    }
    let reach = p.rho0 + r;
    let region = Aabb { min: x, max: x }.inflated(reach);
    let mut nearest_points = Vec::new();
    world.for_each_obstacle_in(&region, stamp, |i| {
        let o = &world.obstacles[i];
        let mut best = (f64::INFINITY, x);
        for (a, b) in o.edges() {
            let c = closest_point_segment(x, a, b);
            let d2 = c.dist(x).powi(2);
            if d2 < best.0 {
                best = (d2, c);
            }
        }
        nearest_points.push((i, best.1));
    });
    // a fixed order, whatever the grid's
    nearest_points.sort_by_key(|&(i, _)| i);
    for (_, c) in nearest_points {
        push(c);
    }
    f
}

/// Runs the classic potential field on `scenario` (first allowed configuration only).
/// The record's planner is `classic`; `seed` is recorded (the method has no random choice).
pub fn run_classic(scenario: &Scenario, params: &ClassicParams, seed: u64, max_steps: Option<usize>) -> RunRecord {
    let allowed = scenario.allowed();
    let cfg = allowed[0];
    let sp = &scenario.params;
    let r = cfg.half_width + sp.safety_margin;
    let step_len = (cfg.speed * sp.dt).min(sp.max_step);
    let max_steps = max_steps.unwrap_or(sp.max_steps);
    let world = &scenario.world;
    let goal = scenario.goal;
    let mut stamp = Stamp::default();
    let mut pos = scenario.start;
    let mut t = 0.0;
    let step = |t: f64, p: Vec2, heading: f64| Step { t, x: p.x, y: p.y, heading, configuration: cfg.name.clone() };
    let mut steps = vec![step(0.0, pos, scenario.start_heading)];
    let mut best = pos.dist(goal);
    let mut since_best = 0usize;
    let outcome = loop {
        let d = pos.dist(goal);
        if d <= scenario.goal_tolerance {
            // the last short step onto the target, when clear
            if d > 1e-12 && d <= sp.max_step && step_clear(world, pos, goal, r, &mut stamp) {
                t += d / cfg.speed;
                let h = (goal - pos).angle();
                pos = goal;
                steps.push(step(t, pos, h));
            }
            break Outcome::Reached;
        }
        if steps.len() > max_steps {
            break Outcome::Timeout;
        }
        let g = descent(world, goal, pos, cfg.half_width, params, &mut stamp);
        let n = g.norm();
        if !(n.is_finite() && n > 1e-12) {
            break Outcome::Stuck;
        }
        let dir = g * (1.0 / n);
        let mut len = step_len.min(d);
        let mut moved = false;
        for _ in 0..=params.halvings {
            let next = pos + dir * len;
            if step_clear(world, pos, next, r, &mut stamp) {
                t += len / cfg.speed;
                pos = next;
                steps.push(step(t, pos, dir.angle()));
                moved = true;
                break;
            }
            len *= 0.5;
        }
        if !moved {
            break Outcome::Stuck;
        }
        let d = pos.dist(goal);
        if d < best - 0.05 {
            best = d;
            since_best = 0;
        } else {
            since_best += 1;
            if since_best >= sp.stuck_window {
                break Outcome::Stuck;
            }
        }
    };
    RunRecord::from_steps(&scenario.name, "classic", scenario.configurations.clone(), seed, outcome, steps, Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::verify::verify;

    fn scenario(obstacles: &str) -> Scenario {
        let text = format!(
            "name = \"c\"\nbounds = [0.0, 0.0, 20.0, 10.0]\nstart = [2.0, 5.0]\ngoal = [18.0, 5.0]\n{obstacles}"
        );
        Scenario::from_toml(&text, "c.toml").unwrap()
    }

    #[test]
    fn empty_world_goes_straight_and_ends_on_the_target() {
        let sc = scenario("");
        let rec = run_classic(&sc, &ClassicParams::default(), 0, None);
        assert_eq!(rec.outcome, Outcome::Reached);
        assert!(verify(&sc, &rec).is_empty());
        assert!((rec.path_length - 16.0).abs() < 1e-9, "{}", rec.path_length);
        assert_eq!(rec.steps.last().unwrap().pos(), sc.goal);
        assert!(rec.steps.iter().all(|s| s.configuration == "T"));
    }

    #[test]
    fn goes_around_an_offset_box_and_is_trapped_by_a_cup() {
        let sc = scenario("[[obstacles]]\npoints = [[9.0, 5.5], [11.0, 5.5], [11.0, 8.0], [9.0, 8.0]]\n");
        let rec = run_classic(&sc, &ClassicParams::default(), 0, None);
        assert!(verify(&sc, &rec).is_empty());
        assert_eq!(rec.outcome, Outcome::Reached);
        // a cup open towards the start: the classic local minimum
        let cup = scenario(
            "[[obstacles]]\npoints = [[9.0, 2.0], [12.0, 2.0], [12.0, 8.0], [9.0, 8.0], [9.0, 7.5], [11.5, 7.5], [11.5, 2.5], [9.0, 2.5]]\n",
        );
        let rec = run_classic(&cup, &ClassicParams::default(), 0, None);
        assert!(verify(&cup, &rec).is_empty(), "{:?}", verify(&cup, &rec));
        assert_eq!(rec.outcome, Outcome::Stuck);
    }
}
