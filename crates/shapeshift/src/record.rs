//! The run record: what a planner did, step by step, as JSON.

use crate::geometry::Vec2;
use serde::{Deserialize, Serialize};

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// The robot is within the goal tolerance of the target.
    Reached,
    /// The planner gave up: no progress and no way out it could find.
    Stuck,
    /// The step budget ran out.
    Timeout,
    /// (Reference planner) no allowed configuration can reach the target.
    Unreachable,
}

impl Outcome {
    /// The name used in the record.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::Stuck => "stuck",
            Outcome::Timeout => "timeout",
            Outcome::Unreachable => "unreachable",
        }
    }
}

/// One pose of the run. The segment from this step to the next is travelled in this
/// step's configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// Time since the start, seconds.
    pub t: f64,
    /// Position x, metres.
    pub x: f64,
    /// Position y, metres.
    pub y: f64,
    /// Heading, radians counter-clockwise from +x.
    pub heading: f64,
    /// The configuration in use from this pose on.
    pub configuration: String,
}

impl Step {
    /// The position.
    pub fn pos(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
}

/// A change of configuration, made standing at pose `step`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Transformation {
    /// Index of the step (pose) where the robot changed.
    pub step: usize,
    /// Configuration before.
    pub from: String,
    /// Configuration after.
    pub to: String,
}

/// One escape from a local minimum.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Escape {
    /// Index of the step where the trap was detected.
    pub step: usize,
    /// Why the planner judged it trapped.
    pub reason: String,
    /// Generations the GA ran.
    pub generations: usize,
    /// Fitness evaluations the GA made.
    pub evaluations: usize,
    /// The via-points chosen, in order; the last is the sub-goal.
    pub via_points: Vec<[f64; 2]>,
    /// The best fitness after each generation.
    pub best_fitness: Vec<f64>,
}

/// A whole run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Scenario name.
    pub scenario: String,
    /// Which planner made it (`paper`, `fixed`, `classic`, `reference`).
    pub planner: String,
    /// The allowed configurations, the first the initial one.
    pub configurations: Vec<String>,
    /// The seed of the run's random choices.
    pub seed: u64,
    /// How it ended.
    pub outcome: Outcome,
    /// Sum of the step segments, metres.
    pub path_length: f64,
    /// Time of the last step, seconds.
    pub travel_time: f64,
    /// The poses, `steps[0]` the start.
    pub steps: Vec<Step>,
    /// Every change of configuration between consecutive steps.
    pub transformations: Vec<Transformation>,
    /// Every local-minimum escape.
    pub escapes: Vec<Escape>,
    /// How the robot perceived the world, when not the default (`"sonar"`; absent: the
    /// world's polygons inside the visibility field, "oracle").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perception: Option<String>,
    /// Per-step sensor readings and pose estimates (sonar runs with `--record-sensors`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<Sensing>,
    /// Why the run ended as it did, when the planner says (an `unreachable` run: what
    /// proved the target out of reach).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// One sonar return, where the ranger really was.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SonarRay {
    /// Firing time, seconds.
    pub t: f64,
    /// Which ranger (index into [`crate::sensing::sensors::SONAR_NAMES`]).
    pub sensor: u8,
    /// The ranger's true position, metres.
    pub x: f64,
    /// The ranger's true position, metres.
    pub y: f64,
    /// The ranger's true facing, radians.
    pub heading: f64,
    /// The range read, metres; `None`: no echo.
    pub range: Option<f64>,
}

/// What the robot sensed and believed from one step to the next.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensedStep {
    /// The main control module's pose estimate at this step: x, y (metres), heading (radians).
    pub estimate: [f64; 3],
    /// The sonar returns from this step to the next.
    pub sonar: Vec<SonarRay>,
}

/// Sensor readings and estimates of a run, parallel to its steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensing {
    /// The noise preset (`ideal`, `realistic` or `custom`).
    pub noise: String,
    /// One entry per step (`steps[i]` goes with the record's `steps[i]`).
    pub steps: Vec<SensedStep>,
}

impl RunRecord {
    /// A record from its steps: computes `path_length`, `travel_time` and `transformations`.
    pub fn from_steps(
        scenario: &str,
        planner: &str,
        configurations: Vec<String>,
        seed: u64,
        outcome: Outcome,
        steps: Vec<Step>,
        escapes: Vec<Escape>,
    ) -> RunRecord {
        let mut path_length = 0.0;
        let mut transformations = Vec::new();
        for i in 1..steps.len() {
            path_length += steps[i - 1].pos().dist(steps[i].pos());
            if steps[i].configuration != steps[i - 1].configuration {
                transformations.push(Transformation {
                    step: i,
                    from: steps[i - 1].configuration.clone(),
                    to: steps[i].configuration.clone(),
                });
            }
        }
        let travel_time = steps.last().map(|s| s.t).unwrap_or(0.0);
        RunRecord {
            scenario: scenario.to_string(),
            planner: planner.to_string(),
            configurations,
            seed,
            outcome,
            path_length,
            travel_time,
            steps,
            transformations,
            escapes,
            perception: None,
            sensing: None,
            reason: None,
        }
    }

    /// The record as pretty JSON (deterministic: the same record gives the same bytes).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a run record always serialises");
        s.push('\n');
        s
    }

    /// Reads a record from its JSON text (as [`RunRecord::to_json`] writes it, or any
    /// JSON of the same fields).
    pub fn from_json(text: &str) -> Result<RunRecord, serde_json::Error> {
        serde_json::from_str(text)
    }

    /// The configurations used, in order of first use.
    pub fn configurations_used(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for s in &self.steps {
            if !out.contains(&s.configuration) {
                out.push(s.configuration.clone());
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(t: f64, x: f64, y: f64, configuration: &str) -> Step {
        Step { t, x, y, heading: 0.0, configuration: configuration.into() }
    }

    /// Three moves of 3, 4 and 0 m and back 5 m (a 3-4-5 triangle with a change of
    /// configuration standing at its far corner), and the change back.
    fn triangle() -> RunRecord {
        let steps = vec![
            step(0.0, 0.0, 0.0, "T"),
            step(1.0, 3.0, 0.0, "T"),
            step(2.0, 3.0, 4.0, "T"),
            step(3.0, 3.0, 4.0, "L"),
            step(4.5, 0.0, 0.0, "T"),
        ];
        RunRecord::from_steps("tri", "paper", vec!["T".into(), "L".into()], 7, Outcome::Reached, steps, vec![])
    }

    #[test]
    fn from_steps_sums_the_segments_and_lists_the_changes() {
        let rec = triangle();
        assert!((rec.path_length - 12.0).abs() < 1e-12, "{}", rec.path_length);
        assert_eq!(rec.travel_time, 4.5);
        let changes: Vec<(usize, &str, &str)> =
            rec.transformations.iter().map(|t| (t.step, t.from.as_str(), t.to.as_str())).collect();
        assert_eq!(changes, [(3, "T", "L"), (4, "L", "T")]);
        assert_eq!(rec.configurations_used(), ["T", "L"]);
        // one pose: no path, no time, no change
        let one =
            RunRecord::from_steps("p", "paper", vec![], 0, Outcome::Stuck, vec![step(0.0, 1.0, 1.0, "d")], vec![]);
        assert_eq!((one.path_length, one.travel_time, one.transformations.len()), (0.0, 0.0, 0));
    }

    #[test]
    fn json_reads_back_to_the_same_record() {
        let mut rec = triangle();
        let text = rec.to_json();
        assert!(text.contains("\"outcome\": \"reached\"") && text.ends_with('\n'), "{text}");
        // absent optional parts are left out
        assert!(!text.contains("perception") && !text.contains("sensing") && !text.contains("reason"));
        assert_eq!(RunRecord::from_json(&text).unwrap(), rec);
        // every part filled in
        rec.escapes.push(Escape {
            step: 2,
            reason: "no progress".into(),
            generations: 3,
            evaluations: 60,
            via_points: vec![[1.5, 2.25], [3.0, -0.1]],
            best_fitness: vec![9.5, 4.0, 3.75],
        });
        rec.perception = Some("sonar".into());
        rec.reason = Some("why".into());
        let ray = SonarRay { t: 0.1, sensor: 3, x: 0.5, y: 0.25, heading: -1.0, range: Some(2.5) };
        let silent = SonarRay { range: None, ..ray.clone() };
        rec.sensing = Some(Sensing {
            noise: "realistic".into(),
            steps: vec![SensedStep { estimate: [0.1, 0.2, 0.3], sonar: vec![ray, silent] }],
        });
        let text = rec.to_json();
        let back = RunRecord::from_json(&text).unwrap();
        assert_eq!(back, rec);
        assert_eq!(back.to_json(), text, "the same record gives the same bytes");
        assert!(RunRecord::from_json("{\"scenario\": \"x\"}").is_err(), "a record lacking its fields");
    }
}
