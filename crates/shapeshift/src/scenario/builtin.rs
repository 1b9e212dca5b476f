//! The built-in scenarios, shipped as TOML files of the documented format.

use crate::scenario::{Scenario, ScenarioError};

/// The built-in trap scenarios.
pub const TRAP_SCENARIOS: [&str; 5] = ["trap-cup", "trap-bay-wall", "trap-dead-end", "trap-close-pair", "trap-maze"];

/// (name, TOML text, configurations override)
const BUILTIN: &[(&str, &str, Option<&[&str]>)] = &[
    ("paper-fig2", include_str!("../../scenarios/paper-fig2.toml"), None),
    ("paper-complex", include_str!("../../scenarios/paper-complex.toml"), None),
    ("paper-fig3", include_str!("../../scenarios/paper-complex.toml"), Some(&["T"])),
    ("paper-fig4", include_str!("../../scenarios/paper-complex.toml"), Some(&["T", "d"])),
    ("paper-fig5", include_str!("../../scenarios/paper-complex.toml"), Some(&["T", "d", "L"])),
    ("trap-cup", include_str!("../../scenarios/trap-cup.toml"), None),
    ("trap-bay-wall", include_str!("../../scenarios/trap-bay-wall.toml"), None),
    ("trap-dead-end", include_str!("../../scenarios/trap-dead-end.toml"), None),
    ("trap-close-pair", include_str!("../../scenarios/trap-close-pair.toml"), None),
    ("trap-maze", include_str!("../../scenarios/trap-maze.toml"), None),
    ("gap-ladder", include_str!("../../scenarios/gap-ladder.toml"), None),
    ("clutter", include_str!("../../scenarios/clutter.toml"), None),
    ("two-gaps", include_str!("../../scenarios/two-gaps.toml"), None),
    ("slalom", include_str!("../../scenarios/slalom.toml"), None),
];

/// The names of the built-in scenarios, in listing order.
pub fn names() -> Vec<&'static str> {
    BUILTIN.iter().map(|b| b.0).collect()
}

/// The built-in scenario `name`.
pub fn get(name: &str) -> Option<Scenario> {
    let (n, text, configs) = BUILTIN.iter().find(|b| b.0 == name)?;
    let mut sc = Scenario::from_toml(text, &format!("<built-in {n}>")).expect("built-in scenarios are valid");
    sc.name = n.to_string();
    match configs {
        Some(c) => {
            let names: Vec<String> = c.iter().map(|s| s.to_string()).collect();
            Some(sc.with_configurations(&names).expect("built-in configurations are valid"))
        }
        None => Some(sc),
    }
}

/// A built-in name or a path to a scenario file.
pub fn load(name_or_path: &str) -> Result<Scenario, ScenarioError> {
    let path = std::path::Path::new(name_or_path);
    if path.exists() || name_or_path.ends_with(".toml") {
        return Scenario::from_file(path);
    }
    get(name_or_path).ok_or_else(|| ScenarioError::Unknown(name_or_path.to_string()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_builtin_parses_and_round_trips_through_export() {
        for n in super::names() {
            let sc = super::get(n).unwrap();
            let text = sc.to_toml();
            let back = crate::scenario::Scenario::from_toml(&text, n).unwrap();
            assert_eq!(back.to_toml(), text, "{n}");
            assert_eq!(back.configurations, sc.configurations);
        }
    }
}
