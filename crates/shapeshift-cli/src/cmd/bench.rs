//! `shapeshift bench`: every (world, configuration set, planner, seed) of the chosen suites,
//! in parallel; writes results.csv, summary.md and OMPL benchmark logs.

use anyhow::Context;
use rayon::prelude::*;
use shapeshift_bench::bench::{self, Instance, PlannerKind, Row, Suite};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Default number of seeds.
pub const DEFAULT_SEEDS: u64 = 20;

/// Arguments of `bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Which suite: paper, traps, random, clutter or all (default all; not with --scen).
    #[arg(long)]
    suite: Option<String>,
    /// Seeds 0..N per world (the random suite draws one world per seed; default 20, with
    /// --scen 1).
    #[arg(long)]
    seeds: Option<u64>,
    /// Benchmark the queries of this MovingAI .scen file on its map (FILE without .scen,
    /// or the map it names, in the same folder; or --map) instead of the suites.
    #[arg(long, value_name = "FILE.map.scen")]
    scen: Option<PathBuf>,
    /// With --scen: the map (default: found from the .scen file's name).
    #[arg(long, value_name = "FILE.map")]
    map: Option<PathBuf>,
    /// With --scen: how many queries, from the first (default all).
    #[arg(long, value_name = "N")]
    queries: Option<usize>,
    /// With --scen: the side of a cell, metres (default 1).
    #[arg(long, value_name = "S")]
    cell_size: Option<f64>,
    /// With --scen: the robot, from a TOML file with a [robot] table (default robot).
    #[arg(long, value_name = "FILE")]
    robot: Option<PathBuf>,
    /// With --scen: how far the traced outlines may be straightened, cells (default 0.2).
    #[arg(long, value_name = "CELLS")]
    simplify: Option<f64>,
    /// The planners, comma-separated, in the order of the tables: body (the navigator's
    /// default route: the real bodies' shortest path over what was sensed, replanned),
    /// paper and fixed (the paper's method as published, its local route), classic,
    /// reference, reference-body (the body-aware reference: a lattice search, not in the
    /// default), paper-sonar (the paper's method on its own sonar memory, realistic
    /// noise) and body-sonar (the body route on the sonar memory; these two are slow, so
    /// not in the default).
    #[arg(long, default_value = "body,paper,fixed,classic,reference")]
    planners: String,
    /// A configuration set (e.g. T,d,L) to use on every world instead of the suite's own;
    /// repeat the flag for several sets.
    #[arg(long = "configs", value_name = "SET")]
    configs: Vec<String>,
    /// Output directory.
    #[arg(long, default_value = "bench-out")]
    out: PathBuf,
    /// Worker threads (default: the number of cores). The results do not depend on it.
    #[arg(long)]
    jobs: Option<usize>,
    /// No progress bar (there is none anyway when stderr is not a terminal).
    #[arg(long)]
    quiet: bool,
    /// A wall-clock bound on each paper, fixed and body-sonar run, seconds: a run cut by it ends
    /// `timeout` (the results then depend on the machine).
    #[arg(long, value_name = "SECONDS")]
    time_limit: Option<f64>,
}

fn hostname() -> String {
    for f in ["/proc/sys/kernel/hostname", "/etc/hostname"] {
        if let Ok(s) = std::fs::read_to_string(f) {
            if !s.trim().is_empty() {
                return s.trim().to_string();
            }
        }
    }
    std::env::var("HOSTNAME").unwrap_or_else(|_| "unknown".into())
}

fn cpuinfo() -> String {
    let Ok(text) = std::fs::read_to_string("/proc/cpuinfo") else { return String::new() };
    let model = text.lines().find(|l| l.starts_with("model name")).and_then(|l| l.split(':').nth(1)).map(str::trim);
    let n = text.lines().filter(|l| l.starts_with("processor")).count();
    let mem = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines().find(|l| l.starts_with("MemTotal")).map(|l| l.split_whitespace().nth(1).unwrap_or("").to_string())
    });
    let mut s = format!("{} x {n}", model.unwrap_or("unknown CPU"));
    if let Some(kb) = mem.and_then(|k| k.parse::<f64>().ok()) {
        s += &format!(", {:.1} GiB memory", kb / 1024.0 / 1024.0);
    }
    s
}

/// A file name from an experiment name.
fn file_name(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '.' { c } else { '-' }).collect()
}

/// The map's file for a `.scen` file: `--map`, else the `.scen` path without `.scen`, else
/// the map the first query names, in the `.scen` file's folder.
fn map_of_scen(a: &Args, scen: &std::path::Path, queries: &[shapeshift::world::maps::ScenQuery]) -> PathBuf {
    if let Some(m) = &a.map {
        return m.clone();
    }
    let s = scen.to_string_lossy();
    if let Some(stem) = s.strip_suffix(".scen") {
        if std::path::Path::new(stem).exists() {
            return PathBuf::from(stem);
        }
    }
    let named = queries.first().map(|q| q.map.rsplit(['/', '\\']).next().unwrap_or("").to_string()).unwrap_or_default();
    scen.parent().unwrap_or(std::path::Path::new("")).join(named)
}

/// The instances of `bench --scen`: the first `--queries` queries on the map, for each
/// configuration set of `--configs` (or the robot's default selection).
fn map_instances(
    a: &Args,
    scen: &std::path::Path,
    sets: &[Vec<String>],
    seeds: &[u64],
) -> anyhow::Result<Vec<Instance>> {
    let queries = shapeshift::world::maps::load_scen(scen)?;
    let map_path = map_of_scen(a, scen, &queries);
    let margs = super::map_args::MapArgs {
        cell_size: a.cell_size,
        robot: a.robot.clone(),
        simplify: a.simplify,
        ..Default::default()
    };
    anyhow::ensure!(
        shapeshift::world::maps::is_map_path(&map_path) == Some(shapeshift::world::maps::MapKind::MovingAi),
        "{}: the map of {} must be a MovingAI .map",
        map_path.display(),
        scen.display()
    );
    let map = super::map_args::load_map(&map_path, &margs)?;
    let queries = super::map_args::load_queries(scen, &map)?;
    let count = a.queries.unwrap_or(queries.len());
    anyhow::ensure!(
        (1..=queries.len()).contains(&count),
        "--queries {count}: {} has {} queries",
        scen.display(),
        queries.len()
    );
    let robot = margs.robot()?;
    let mut out = Vec::new();
    let default_set = [None];
    let chosen: Vec<Option<&[String]>> =
        if sets.is_empty() { default_set.to_vec() } else { sets.iter().map(|s| Some(&s[..])).collect() };
    for set in chosen {
        out.extend(
            shapeshift_bench::maps::map_instances(&map, &queries, 0, count, &robot, set, seeds)
                .map_err(|e| anyhow::anyhow!(e))?,
        );
    }
    Ok(out)
}

/// Runs `bench`: exit 0, or 1 when a run failed the auditor.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let on_map = a.scen.is_some();
    if !on_map
        && (a.map.is_some()
            || a.queries.is_some()
            || a.cell_size.is_some()
            || a.robot.is_some()
            || a.simplify.is_some())
    {
        anyhow::bail!("--map, --queries, --cell-size, --robot and --simplify apply to bench --scen only");
    }
    if on_map && a.suite.is_some() {
        anyhow::bail!("--suite and --scen exclude each other: --scen benchmarks the map's queries");
    }
    let suites: Vec<Suite> =
        match a.suite.as_deref().unwrap_or("all") {
            _ if on_map => Vec::new(),
            "all" => Suite::ALL.to_vec(),
            s => vec![Suite::parse(s)
                .with_context(|| format!("--suite {s}: expected paper, traps, random, clutter or all"))?],
        };
    let n_seeds = a.seeds.unwrap_or(if on_map { 1 } else { DEFAULT_SEEDS });
    if n_seeds == 0 || n_seeds > 100_000 {
        anyhow::bail!("--seeds must be 1 to 100000");
    }
    let mut planners = Vec::new();
    for p in a.planners.split(',') {
        let k = PlannerKind::parse(p).with_context(|| {
            let known: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.name()).collect();
            format!("--planners: unknown planner '{p}' ({})", known.join(", "))
        })?;
        if !planners.contains(&k) {
            planners.push(k);
        }
    }
    let sets: Vec<Vec<String>> =
        a.configs.iter().map(|s| s.split(',').map(|c| c.trim().to_string()).collect()).collect();
    let jobs_n = a.jobs.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    if jobs_n == 0 || jobs_n > 1024 {
        anyhow::bail!("--jobs must be 1 to 1024");
    }
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(jobs_n).build().context("cannot start the worker threads")?;
    let seeds: Vec<u64> = (0..n_seeds).collect();
    let specs: Vec<_> =
        suites.iter().flat_map(|&s| bench::instances(s, &seeds, (!sets.is_empty()).then_some(&sets[..]))).collect();

    let t0 = std::time::Instant::now();
    let started = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let show = !a.quiet && std::io::stderr().is_terminal();
    let bar = |len: usize, what: &str| {
        if !show {
            return indicatif::ProgressBar::hidden();
        }
        let pb = indicatif::ProgressBar::new(len as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template("{prefix:>8} [{bar:40}] {pos}/{len} {elapsed} (eta {eta})")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        pb.set_prefix(what.to_string());
        pb
    };
    let pb = bar(specs.len(), "worlds");
    let built: Vec<Result<Instance, String>> = pool.install(|| {
        specs
            .par_iter()
            .map(|s| {
                let r = bench::build(s);
                pb.inc(1);
                r
            })
            .collect()
    });
    pb.finish_and_clear();
    let mut instances = Vec::new();
    for b in built {
        instances.push(b.map_err(|e| anyhow::anyhow!(e))?);
    }
    if let Some(scen) = &a.scen {
        instances.extend(map_instances(&a, scen, &sets, &seeds)?);
    }
    let jobs = bench::jobs(&instances, &planners);
    let time_limit = super::time_limit(a.time_limit)?;
    let pb = bar(jobs.len(), "runs");
    let mut rows: Vec<Row> = pool.install(|| {
        jobs.par_iter()
            .map(|j| {
                let r = bench::run_job_with(&instances, j, time_limit);
                pb.inc(1);
                r
            })
            .collect()
    });
    pb.finish_and_clear();
    bench::fill_body_ratios(&mut rows);
    let total = t0.elapsed().as_secs_f64();

    // outputs
    std::fs::create_dir_all(&a.out).with_context(|| format!("{}: cannot create", a.out.display()))?;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let command = format!("shapeshift {}", args.join(" "));
    super::write_atomic(&a.out.join("results.csv"), bench::results_csv(&rows).as_bytes())?;
    let summary = bench::summary_md(&rows, &command);
    super::write_atomic(&a.out.join("summary.md"), summary.as_bytes())?;
    let ompl_dir = a.out.join("ompl");
    std::fs::create_dir_all(&ompl_dir).with_context(|| format!("{}: cannot create", ompl_dir.display()))?;
    let meta = bench::LogMeta {
        version: format!("shapeshift version {}", env!("CARGO_PKG_VERSION")),
        hostname: hostname(),
        date: bench::ompl_date(started),
        cpuinfo: cpuinfo(),
        total_seconds: (total * 1000.0).round() / 1000.0,
        command: command.clone(),
    };
    let mut logs = 0;
    let mut seen: Vec<(String, String)> = Vec::new();
    for inst in &instances {
        let key = (inst.spec.experiment.clone(), inst.configs.clone());
        if seen.contains(&key) {
            continue;
        }
        let group: Vec<&Row> = rows.iter().filter(|r| r.experiment == key.0 && r.configs == key.1).collect();
        let name = bench::experiment_name(&key.0, &key.1);
        super::write_atomic(
            &ompl_dir.join(format!("{}.log", file_name(&name))),
            bench::ompl_log(&group, &meta, inst).as_bytes(),
        )?;
        seen.push(key);
        logs += 1;
    }
    if a.scen.is_some() {
        // one world for every query: the map's polygons, once
        if let Some(first) = instances.first() {
            let dir = a.out.join("worlds");
            std::fs::create_dir_all(&dir).with_context(|| format!("{}: cannot create", dir.display()))?;
            let name = format!("{}.{}.toml", first.spec.experiment, file_name(&first.configs));
            super::write_atomic(&dir.join(name), first.scenario.to_toml().as_bytes())?;
        }
    }
    let random: Vec<&Instance> =
        instances.iter().filter(|i| matches!(i.spec.source, bench::Source::Random(..))).collect();
    if !random.is_empty() {
        let dir = a.out.join("worlds");
        std::fs::create_dir_all(&dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        for i in random {
            let name = format!("{}.{}.toml", i.spec.world, file_name(&i.configs));
            super::write_atomic(&dir.join(name), i.scenario.to_toml().as_bytes())?;
        }
    }
    // the per-suite table on stdout
    let head: String = summary
        .lines()
        .skip_while(|l| !l.starts_with("## Per suite"))
        .take_while(|l| !l.starts_with("## Per world"))
        .collect::<Vec<_>>()
        .join("\n");
    outln!("{}", head.trim_end());
    let unclean = rows.iter().filter(|r| r.violations > 0).count();
    outln!(
        "\n{} runs on {} worlds in {:.1} s with {} threads; wrote {}/results.csv, summary.md, ompl/ ({} logs)",
        rows.len(),
        instances.len(),
        total,
        jobs_n,
        a.out.display(),
        logs
    );
    if unclean > 0 {
        outln!("{unclean} run(s) failed the auditor: see the violations column of results.csv");
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}
