//! `shapeshift convert`: a map's traced polygons as a scenario file.

use super::map_args::{self, MapArgs};
use std::process::ExitCode;

/// Arguments of `convert`.
#[derive(clap::Args)]
pub struct Args {
    /// The map: a ROS map YAML (.yaml) or a MovingAI map (.map).
    map: std::path::PathBuf,
    /// Write the scenario (TOML) here.
    #[arg(long)]
    out: std::path::PathBuf,
    /// The map's flags; without --start/--goal or --scen/--query, the free cell centres
    /// nearest the lower-left and upper-right corners clear for the robot are used.
    #[command(flatten)]
    map_args: MapArgs,
}

/// Runs `convert`: exit 0 once the scenario is written.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        shapeshift::world::maps::is_map_path(&a.map).is_some(),
        "{}: not a map: expected a ROS map YAML (.yaml) or a MovingAI .map",
        a.map.display()
    );
    let map = map_args::load_map(&a.map, &a.map_args)?;
    let mut sc = match map_args::map_scenario(&map, &a.map_args)? {
        Some(sc) => sc,
        None => {
            let robot = a.map_args.robot()?;
            let (s, g) = map.free_points(&robot).ok_or_else(|| {
                anyhow::anyhow!("{}: no two free points clear enough for the robot: give --start and --goal", map.file)
            })?;
            map.scenario(&map.name, s, g, robot)?
        }
    };
    // a file the scenario loader would refuse is not written
    let (most_obstacles, most_vertices) = (shapeshift::scenario::MAX_OBSTACLES, shapeshift::scenario::MAX_VERTICES);
    let vertices: usize = sc.world.obstacles.iter().map(|o| o.points.len()).sum();
    anyhow::ensure!(
        sc.world.obstacles.len() <= most_obstacles && vertices <= most_vertices,
        "{}: traces into {} polygons of {vertices} vertices, more than a scenario file may hold \
         ({most_obstacles} obstacles, {most_vertices} vertices): plan on the map itself",
        map.file,
        sc.world.obstacles.len()
    );
    let g = &map.grid;
    sc.description = format!(
        "traced from {}: {} x {} cells of {} m, {} obstacle cells, {} polygons",
        map.file,
        g.width,
        g.height,
        g.cell,
        g.occupied_count(),
        sc.world.obstacles.len()
    );
    super::write_atomic(&a.out, sc.to_toml().as_bytes())?;
    outln!(
        "{}: wrote {}: {} polygons, start ({}, {}), goal ({}, {})",
        map.file,
        a.out.display(),
        sc.world.obstacles.len(),
        sc.start.x,
        sc.start.y,
        sc.goal.x,
        sc.goal.y
    );
    Ok(ExitCode::SUCCESS)
}
