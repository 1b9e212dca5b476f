//! Scenarios on a loaded map: a start and a goal (or a MovingAI query) for a robot.

use crate::geometry::Vec2;
use crate::scenario::Scenario;
use crate::world::maps::{Map, MapError, ScenQuery};
use crate::world::robot::Robot;

impl Map {
    /// The scenario of a run from `start` to `goal` (metres, the map's frame) for `robot`,
    /// named `name`; the problems of the start and goal (off the map, in an occupied cell,
    /// too close to an obstacle for the robot) are errors naming the map.
    pub fn scenario(&self, name: &str, start: Vec2, goal: Vec2, robot: Robot) -> Result<Scenario, MapError> {
        self.check_point("start", start)?;
        self.check_point("goal", goal)?;
        Scenario::from_world(name, self.world.clone(), start, goal, robot)
            .map_err(|p| MapError::invalid(&self.file, p.join("; ")))
    }

    /// The scenario of MovingAI query `q` (number `index` in its file): start and goal at
    /// their cells' centres; named `MAP-qINDEX`.
    pub fn query_scenario(&self, q: &ScenQuery, index: usize, robot: Robot) -> Result<Scenario, MapError> {
        for (which, (c, r)) in [("start", q.start), ("goal", q.goal)] {
            if c >= self.grid.width || r >= self.grid.height {
                return Err(MapError::invalid(
                    &self.file,
                    format!(
                        "query {index}: {which} cell ({c}, {r}) is off the {} x {} map",
                        self.grid.width, self.grid.height
                    ),
                ));
            }
        }
        let (s, g) = (self.grid.centre(q.start.0, q.start.1), self.grid.centre(q.goal.0, q.goal.1));
        self.scenario(&format!("{}-q{index}", self.name), s, g, robot)
    }
}
