//! The entry points the fuzz targets (`fuzz/`) and the stable smoke test
//! (`tests/fuzz_smoke.rs`) feed with arbitrary bytes: each reads its input as the tool
//! does and returns an error for a bad one. None may panic, whatever the bytes.

use crate::world::maps;

/// One entry point: a name (the fuzz target's) and the function.
pub type Entry = (&'static str, fn(&[u8]) -> Result<(), String>);

/// Every entry point.
pub const ENTRY_POINTS: &[Entry] = &[
    ("scenario_toml", scenario_toml),
    ("record_json", record_json),
    ("sonar_toml", sonar_toml),
    ("movingai_map", movingai_map),
    ("movingai_scen", movingai_scen),
    ("pgm", pgm),
    ("png", png),
    ("map_yaml", map_yaml),
];

fn text(bytes: &[u8]) -> Result<&str, String> {
    std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8 text: {e}"))
}

/// A scenario file: loaded, and when valid written back and loaded again.
pub fn scenario_toml(bytes: &[u8]) -> Result<(), String> {
    let sc = crate::scenario::Scenario::from_toml(text(bytes)?, "fuzz.toml").map_err(|e| e.to_string())?;
    let again = crate::scenario::Scenario::from_toml(&sc.to_toml(), "again.toml");
    assert!(again.is_ok(), "a valid scenario written back does not load: {}", again.unwrap_err());
    Ok(())
}

/// A run record, audited as `verify` does: against the built-in scenario it names (else
/// `paper-fig5`) with the configurations it claims, with both body models.
pub fn record_json(bytes: &[u8]) -> Result<(), String> {
    let rec = crate::record::RunRecord::from_json(text(bytes)?).map_err(|e| e.to_string())?;
    let sc = crate::scenario::builtin::get(&rec.scenario)
        .or_else(|| crate::scenario::builtin::get("paper-fig5"))
        .ok_or("no scenario")?;
    let sc = sc.with_configurations(&rec.configurations)?;
    crate::run::verify::verify_with(&sc, &rec, crate::run::verify::BodyModel::Rectangle);
    crate::run::verify::verify_with(&sc, &rec, crate::run::verify::BodyModel::Disc);
    Ok(())
}

/// A sonar options file.
pub fn sonar_toml(bytes: &[u8]) -> Result<(), String> {
    crate::run::sonar::SonarOptions::from_toml(text(bytes)?, "fuzz.toml").map_err(|e| e.to_string())?;
    Ok(())
}

/// A MovingAI `.map`, traced into polygons.
pub fn movingai_map(bytes: &[u8]) -> Result<(), String> {
    let grid = maps::parse_map(text(bytes)?, 1.0, "fuzz.map").map_err(|e| e.to_string())?;
    maps::polygons(&grid, maps::DEFAULT_TOLERANCE_MOVINGAI);
    Ok(())
}

/// A MovingAI `.scen`.
pub fn movingai_scen(bytes: &[u8]) -> Result<(), String> {
    maps::parse_scen(text(bytes)?, "fuzz.scen").map_err(|e| e.to_string())?;
    Ok(())
}

/// A PGM image.
pub fn pgm(bytes: &[u8]) -> Result<(), String> {
    maps::decode_pgm(bytes, "fuzz.pgm").map_err(|e| e.to_string())?;
    Ok(())
}

/// A PNG image.
pub fn png(bytes: &[u8]) -> Result<(), String> {
    maps::decode_png(bytes, "fuzz.png").map_err(|e| e.to_string())?;
    Ok(())
}

/// A ROS map YAML (its image not read).
pub fn map_yaml(bytes: &[u8]) -> Result<(), String> {
    maps::parse_yaml(text(bytes)?, "fuzz.yaml", std::path::Path::new("")).map_err(|e| e.to_string())?;
    Ok(())
}
