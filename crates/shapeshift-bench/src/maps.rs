//! Benchmark instances from a MovingAI `.scen` file: one per query, sharing the map's world
//! and one reference graph.

use crate::bench::{Instance, InstanceSpec, Source, Suite};
use shapeshift::baselines::reference::{PreparedReference, ReferenceOptions};
use shapeshift::world::maps::{Map, ScenQuery};
use shapeshift::world::robot::Robot;
use std::sync::Arc;

/// The instances of queries `first..first + count` of `queries` (a `.scen` file already
/// checked against `map`) for `robot`, with `configs` replacing the robot's default
/// selection when given; seeds `seeds` each. The reference planner's graph is built once
/// and shared; each instance's optimal length is the reference's, its `.scen` optimum the
/// query's length times the cell size. An error names the map and the query.
pub fn map_instances(
    map: &Map,
    queries: &[ScenQuery],
    first: usize,
    count: usize,
    robot: &Robot,
    configs: Option<&[String]>,
    seeds: &[u64],
) -> Result<Vec<Instance>, String> {
    let end = first.saturating_add(count).min(queries.len());
    let mut out = Vec::with_capacity(end.saturating_sub(first));
    let mut prepared: Option<Arc<PreparedReference>> = None;
    for (k, q) in queries.iter().enumerate().take(end).skip(first) {
        let mut sc = map.query_scenario(q, k, robot.clone()).map_err(|e| e.to_string())?;
        if let Some(c) = configs {
            sc = sc.with_configurations(c).map_err(|e| format!("{}: query {k}: {e}", map.file))?;
        }
        let reference = match &prepared {
            Some(r) => r.clone(),
            None => {
                // the options `run_planner` gives the reference: only the step budget differs
                let opts = ReferenceOptions { max_steps: Some(sc.params.max_steps), ..ReferenceOptions::default() };
                let r = PreparedReference::new(&sc, &opts).ok_or_else(|| {
                    format!("{}: no reference graph for configurations {:?}", map.file, sc.configurations)
                })?;
                prepared.insert(Arc::new(r)).clone()
            }
        };
        let optimal_length = reference.shortest_path(&sc).map(|p| p.length);
        let spec = InstanceSpec {
            suite: Suite::Map,
            world: sc.name.clone(),
            experiment: map.name.clone(),
            seeds: seeds.to_vec(),
            source: Source::Map { map: map.file.clone(), query: k },
        };
        out.push(Instance {
            spec,
            configs: sc.configurations.join(","),
            scenario: sc,
            optimal_length,
            scen_optimum: Some(map.optimal_metres(q)),
            reference: Some(reference),
        });
    }
    Ok(out)
}
