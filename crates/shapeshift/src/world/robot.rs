//! The shape-shifting robot: named configurations with their sizes and speeds.

use serde::{Deserialize, Serialize};

/// One configuration (shape) of the robot.
///
/// For collision the robot in a configuration is a disc of radius `half_width` about its
/// centre: every pose and every step keeps at least that clearance from obstacles and walls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Configuration {
    /// Name, e.g. `"T"`.
    pub name: String,
    /// Half of the width, metres: `s_T`, `s_d`, `s_L` of Table 1.
    pub half_width: f64,
    /// Half of the length, metres (drawn; collision uses the half-width).
    pub half_length: f64,
    /// Travel speed, metres per second.
    pub speed: f64,
}

impl Configuration {
    /// A configuration from its numbers.
    pub fn new(name: &str, half_width: f64, half_length: f64, speed: f64) -> Self {
        Configuration { name: name.to_string(), half_width, half_length, speed }
    }
}

/// A robot: its list of configurations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Robot {
    /// The configurations the robot can take.
    pub configurations: Vec<Configuration>,
}

impl Default for Robot {
    /// The default robot. **All numbers are placeholders**: the paper gives no dimensions.
    ///
    /// | name | half-width | half-length | speed |
    /// |---|---|---|---|
    /// | R | 0.60 m | 0.30 m | 0.4 m/s |
    /// | T | 0.45 m | 0.40 m | 0.6 m/s |
    /// | d | 0.30 m | 0.55 m | 0.5 m/s |
    /// | L | 0.18 m | 0.80 m | 0.4 m/s |
    ///
    /// R is modelled but only used when a scenario names it; the default list of a
    /// scenario is T, d, L.
    fn default() -> Self {
        Robot {
            configurations: vec![
                Configuration::new("R", 0.60, 0.30, 0.4),
                Configuration::new("T", 0.45, 0.40, 0.6),
                Configuration::new("d", 0.30, 0.55, 0.5),
                Configuration::new("L", 0.18, 0.80, 0.4),
            ],
        }
    }
}

impl Robot {
    /// The configuration named `name`.
    pub fn get(&self, name: &str) -> Option<&Configuration> {
        self.configurations.iter().find(|c| c.name == name)
    }
    /// Whether this is the default robot (then R is used only when named).
    pub fn is_default(&self) -> bool {
        *self == Robot::default()
    }
    /// The configurations used when a scenario names none: all of them, except that the
    /// default robot's R is left out.
    pub fn default_selection(&self) -> Vec<String> {
        let default = self.is_default();
        self.configurations.iter().filter(|c| !(default && c.name == "R")).map(|c| c.name.clone()).collect()
    }
}
