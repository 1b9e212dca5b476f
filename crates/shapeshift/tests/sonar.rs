//! Sonar perception: the built-in scenarios in sonar mode with the realistic sensor noise,
//! 20 seeds each, every run audited on its true poses (as discs: the sonar robot plans as
//! the paper's discs); the paper's ordering of path lengths; the control modules talking
//! over the bus; transformation time.

mod common;

use common::{builtin_with, median, one_gap, GapWall};
use shapeshift::baselines::reference::{plan_reference, ReferenceOptions};
use shapeshift::record::{Outcome, RunRecord};
use shapeshift::run::oracle::RunOptions;
use shapeshift::run::sonar::{run_sonar, run_sonar_with, SonarHeuristics, SonarOptions};
use shapeshift::run::verify::{verify_with, BodyModel, Violation};
use shapeshift::scenario::builtin;
use shapeshift::scenario::Scenario;
use shapeshift::sensing::can::{decode, Message};
use shapeshift::sensing::drive::TransformTimes;
use shapeshift::sensing::sensors::SensorNoise;

/// The auditor as the sonar robot plans: it moves the paper's discs
/// (`SonarOptions::bodies` is off by default, see docs/experiments.md), so its runs are
/// audited as discs, on the true pose at every control tick.
fn verify(sc: &Scenario, rec: &RunRecord) -> Vec<Violation> {
    verify_with(sc, rec, BodyModel::Disc)
}

const SEEDS: u64 = 20;

/// Every seed in sonar mode with the realistic preset, audited: (seed, record).
fn sonar_runs(name: &str, seeds: std::ops::Range<u64>, max_steps: Option<usize>) -> Vec<(u64, RunRecord)> {
    let sc = builtin::get(name).unwrap();
    seeds
        .map(|seed| {
            let rec = run_sonar(&sc, &RunOptions { seed, max_steps, ..Default::default() }, &SensorNoise::realistic());
            let v = verify(&sc, &rec);
            assert!(v.is_empty(), "{name} seed {seed}: the auditor found {} violations, first: {}", v.len(), v[0]);
            (seed, rec)
        })
        .collect()
}

/// All 20 seeds reach the target, none touches anything.
fn all_reach(name: &str) -> Vec<RunRecord> {
    let runs = sonar_runs(name, 0..SEEDS, None);
    let failed: Vec<String> = runs
        .iter()
        .filter(|(_, r)| r.outcome != Outcome::Reached)
        .map(|(s, r)| format!("seed {s}: {}", r.outcome.as_str()))
        .collect();
    assert!(failed.is_empty(), "{name}: {failed:?}");
    runs.into_iter().map(|(_, r)| r).collect()
}

/// The scenarios whose 20 seeds all arrive: every built-in one.
const ARRIVE: [&str; 14] = [
    "paper-fig2",
    "paper-complex",
    "paper-fig3",
    "paper-fig4",
    "paper-fig5",
    "trap-cup",
    "trap-bay-wall",
    "trap-dead-end",
    "trap-maze",
    "trap-close-pair",
    "gap-ladder",
    "clutter",
    "two-gaps",
    "slalom",
];

#[test]
fn every_builtin_scenario_has_a_sonar_test() {
    let mut covered: Vec<&str> = ARRIVE.to_vec();
    covered.sort();
    covered.dedup();
    let mut names = builtin::names();
    names.sort();
    assert_eq!(covered, names, "a built-in scenario without a sonar test");
}

#[test]
fn sonar_paper_fig2() {
    all_reach("paper-fig2");
}

#[test]
fn sonar_paper_complex() {
    all_reach("paper-complex");
}

fn paper_medians() -> (f64, f64, f64) {
    let med = |n: &str| median(all_reach(n).iter().map(|r| r.path_length).collect());
    let (f3, f4, f5) = (med("paper-fig3"), med("paper-fig4"), med("paper-fig5"));
    eprintln!("sonar median path lengths: fig3 {f3:.2} m, fig4 {f4:.2} m, fig5 {f5:.2} m");
    (f3, f4, f5)
}

/// The paper's headline in sonar mode: every seed arrives, and the more configurations,
/// the shorter the path (medians over the seeds; single runs vary). The margins are small,
/// under 2 m in 40: the medians are decided by how many runs detour at a narrow gap, which
/// the sonar robot must see through first (`SonarHeuristics::probe_range` looks at suspected
/// gaps so that it does).
#[test]
fn sonar_paper_figs_3_4_5_arrive_in_the_papers_order() {
    let (f3, f4, f5) = paper_medians();
    assert!(f3 > f4 && f4 > f5, "medians fig3 {f3} fig4 {f4} fig5 {f5}");
}

#[test]
fn sonar_trap_maze() {
    all_reach("trap-maze");
}

#[test]
fn sonar_clutter() {
    all_reach("clutter");
}

#[test]
fn sonar_two_gaps() {
    all_reach("two-gaps");
}

#[test]
fn sonar_slalom() {
    all_reach("slalom");
}

#[test]
fn sonar_trap_bay_wall() {
    all_reach("trap-bay-wall");
}

#[test]
fn sonar_trap_cup() {
    all_reach("trap-cup");
}

/// A corridor the robot drove into and must back out of: the escape drops what the robot's
/// body went through at each trail point's own half-width, so phantom arcs beside the
/// trail (within a wide configuration's body but outside the narrowest one's) do not seal
/// the corridor for the escape.
#[test]
fn sonar_trap_dead_end() {
    all_reach("trap-dead-end");
}

/// A V the robot may escape many times: the escape recalls the memory's walls long after
/// they were seen (`MemoryParams::recall_lifetime`), so a later escape does not plan
/// through an arm seen long before.
#[test]
fn sonar_trap_close_pair() {
    all_reach("trap-close-pair");
}

/// Its 0.65 m gap (L, 0.145 m to spare a side) is the hardest thing the sonar robot does:
/// a front cone sees through it only from within about 1.2 m and facing it, the two front
/// rangers cannot see the middle ahead of the robot, the memory's wall is in fragments
/// whose holes look like gaps, and the memory's opening there is at most about 0.55 m
/// where Table 1 wants 0.56 m for L. The gap allowance (`SonarHeuristics::gap_allowance`)
/// keeps such a gap open for routing; with it, backing off along the robot's own steps and
/// readings without echo keeping surfaces just seen, every run gets through
/// (docs/experiments.md, "How the defaults were reached").
#[test]
fn sonar_gap_ladder() {
    all_reach("gap-ladder");
}

/// The main control module plans only from the frames it receives and acts only through
/// the frames it sends: the bus log holds every kind of message of the table, every frame
/// decodes, and the commands are there.
#[test]
fn the_modules_talk_only_through_bus_messages() {
    let sc = builtin::get("paper-fig5").unwrap();
    let so = SonarOptions { log_frames: true, ..SonarOptions::with_noise(SensorNoise::realistic()) };
    let run = run_sonar_with(&sc, &RunOptions::default(), &so);
    assert_eq!(run.record.outcome, Outcome::Reached);
    assert_eq!(run.frames.len() as u64, run.frame_count);
    let msgs: Vec<Message> = run.frames.iter().map(|(_, f)| decode(f).expect("every frame decodes")).collect();
    let has = |p: &dyn Fn(&Message) -> bool| msgs.iter().any(p);
    assert!(has(&|m| matches!(m, Message::WheelSpeedCommand { left_mm_s, .. } if *left_mm_s != 0)));
    assert!(has(&|m| matches!(m, Message::ConfigurationCommand { .. })));
    assert!(has(&|m| matches!(m, Message::WheelOdometry { .. })));
    assert!(has(&|m| matches!(m, Message::ConfigurationStatus { busy: true, .. })));
    for s in 0..6u8 {
        assert!(has(&|m| matches!(m, Message::SonarReading { sensor, valid: true, .. } if *sensor == s)), "ranger {s}");
    }
    assert!(has(&|m| matches!(m, Message::CompassHeading { .. })));
    assert!(has(&|m| matches!(m, Message::GpsFix { .. })));
    assert!(has(&|m| matches!(m, Message::Inclination { .. })));
    for node in 0..4u8 {
        assert!(has(&|m| matches!(m, Message::Heartbeat { node: n, .. } if *n == node)), "node {node}");
    }
    // frames in sending order, at most a few percent of the bus
    assert!(run.frames.windows(2).all(|w| w[0].0 <= w[1].0));
    assert!(run.bus_load > 0.0 && run.bus_load < 0.05, "load {}", run.bus_load);
    // one configuration command per transformation
    let commands = msgs.iter().filter(|m| matches!(m, Message::ConfigurationCommand { .. })).count();
    assert_eq!(commands, run.record.transformations.len());
}

/// The main control module alone: fed frames, it answers with messages (a hardware
/// adapter would do the same).
#[test]
fn the_main_module_drives_from_frames_alone() {
    use shapeshift::run::sonar::MainControl;
    use shapeshift::sensing::can::encode;
    let sc = builtin::get("two-gaps").unwrap();
    let (opts, so) = (RunOptions::default(), SonarOptions::default());
    let mut main = MainControl::new(&sc, &opts, &so);
    let mut commanded = Vec::new();
    for k in 0..40 {
        let t = k as f64 * 0.05;
        let frames = [
            encode(&Message::odometry(0.0, 0.0)),
            encode(&Message::ConfigurationStatus { current: 0, target: 0, busy: false }),
            encode(&Message::compass(sc.start_heading)),
            encode(&Message::sonar(0, None)),
        ];
        let timed: Vec<_> = frames.iter().map(|f| (t, *f)).collect();
        for m in main.tick(t + 0.002, &timed) {
            if let Message::WheelSpeedCommand { left_mm_s, right_mm_s } = m {
                commanded.push((left_mm_s, right_mm_s));
            }
        }
    }
    assert_eq!(commanded.len(), 40, "a track speed command every tick");
    assert!(commanded.iter().any(|&(l, r)| l > 0 && r > 0), "it sets off toward the target");
}

/// A change of configuration: the robot stands still and the record's time jumps by the
/// change's duration.
#[test]
fn transformations_take_their_time_standing_still() {
    let sc = builtin::get("paper-fig5").unwrap();
    let rec = run_sonar(&sc, &RunOptions::default(), &SensorNoise::realistic());
    assert!(!rec.transformations.is_empty());
    let times = TransformTimes::default();
    for tr in &rec.transformations {
        let (a, b) = (&rec.steps[tr.step - 1], &rec.steps[tr.step]);
        assert!(a.pos().dist(b.pos()) < 1e-9, "stands still at step {}", tr.step);
        let dt = b.t - a.t;
        let want = times.duration(&tr.from, &tr.to);
        assert!(dt >= want - 1e-9 && dt < want + 0.5, "{}->{}: {dt} s, duration {want} s", tr.from, tr.to);
    }
}

/// With `record_sensors` the record carries the estimate and the sonar returns of every
/// step; without, neither (and an oracle record has no perception field at all).
#[test]
fn sensor_records_only_when_asked() {
    let sc = builtin::get("two-gaps").unwrap();
    let so = SonarOptions { record_sensors: true, ..SonarOptions::with_noise(SensorNoise::ideal()) };
    let run = run_sonar_with(&sc, &RunOptions::default(), &so);
    let s = run.record.sensing.as_ref().expect("sensing recorded");
    assert_eq!(s.noise, "ideal");
    assert_eq!(s.steps.len(), run.record.steps.len());
    assert!(s.steps.iter().map(|x| x.sonar.len()).sum::<usize>() > 100);
    // ideal sensors: the estimate is the truth, within the odometry's 1 mm steps
    for (st, se) in run.record.steps.iter().zip(&s.steps) {
        assert!(st.pos().dist(shapeshift::geometry::Vec2::new(se.estimate[0], se.estimate[1])) < 0.02);
    }
    let json = run.record.to_json();
    // reads back (serde_json's default float parsing may differ in the last bit)
    let back: RunRecord = serde_json::from_str(&json).unwrap();
    assert_eq!(back.steps.len(), run.record.steps.len());
    assert_eq!(back.sensing.as_ref().map(|s| s.steps.len()), Some(run.record.steps.len()));
    let plain = run_sonar(&sc, &RunOptions::default(), &SensorNoise::ideal()).to_json();
    assert!(!plain.contains("\"sensing\"") && plain.contains("\"perception\": \"sonar\""));
    let oracle = shapeshift::run::oracle::run(&sc, &RunOptions::default()).to_json();
    assert!(!oracle.contains("\"perception\"") && !oracle.contains("\"sensing\""));
}

/// Same seed, same sonar record, byte for byte; another seed, another run.
#[test]
fn sonar_runs_are_reproducible() {
    let sc = builtin::get("two-gaps").unwrap();
    let a = run_sonar(&sc, &RunOptions { seed: 5, ..Default::default() }, &SensorNoise::realistic()).to_json();
    let b = run_sonar(&sc, &RunOptions { seed: 5, ..Default::default() }, &SensorNoise::realistic()).to_json();
    assert_eq!(a, b);
    let c = run_sonar(&sc, &RunOptions { seed: 6, ..Default::default() }, &SensorNoise::realistic()).to_json();
    assert_ne!(a, c);
}

/// The scan option (off by default): the robot does scan (turns in place to point its
/// front rangers at what blocks its way), and its runs still reach and never collide.
#[test]
fn scans_when_asked_and_stays_safe() {
    use shapeshift::run::sonar::SonarSim;
    let sc = builtin::get("two-gaps").unwrap();
    let heuristics = SonarHeuristics { scan_range: Some(1.6), probe_range: None, ..SonarHeuristics::default() };
    let so = SonarOptions { heuristics, ..SonarOptions::default() };
    for seed in 0..3 {
        let opts = RunOptions { seed, ..Default::default() };
        let mut sim = SonarSim::new(&sc, &opts, &so);
        while sim.tick().is_none() {}
        let scans = sim.main().scans();
        let run = sim.finish();
        let v = verify(&sc, &run.record);
        assert!(v.is_empty(), "seed {seed}: {}", v[0]);
        assert_eq!(run.record.outcome, Outcome::Reached, "seed {seed}");
        assert!(scans > 0, "seed {seed}: no scan");
    }
    // off by default
    let (opts, so) = (RunOptions::default(), SonarOptions::default());
    let mut sim = SonarSim::new(&sc, &opts, &so);
    while sim.tick().is_none() {}
    assert_eq!(sim.main().scans(), 0);
}

/// The looks at suspected gaps (on by default): paper-fig2's robot looks at its gaps, and
/// with the option off it never does.
#[test]
fn looks_at_suspected_gaps() {
    use shapeshift::run::sonar::SonarSim;
    let sc = builtin::get("paper-fig2").unwrap();
    let opts = RunOptions::default();
    let looks = |so: &SonarOptions| {
        let mut sim = SonarSim::new(&sc, &opts, so);
        while sim.tick().is_none() {}
        let n = sim.main().probes();
        let run = sim.finish();
        let v = verify(&sc, &run.record);
        assert!(v.is_empty(), "{}", v[0]);
        assert_eq!(run.record.outcome, Outcome::Reached);
        n
    };
    assert!(looks(&SonarOptions::default()) > 0);
    let heuristics = SonarHeuristics { probe_range: None, ..SonarHeuristics::default() };
    assert_eq!(looks(&SonarOptions { heuristics, ..SonarOptions::default() }), 0);
}

/// Safety beyond the runs above: five other seeds of every built-in scenario, each cut
/// at 2000 steps, never touch anything (the auditor on the true poses). Each of them
/// arrives or is cut by the step budget, never giving up, and drives a path the robot
/// could: when it arrives, no shorter than the reference planner's shortest path of the
/// same discs (a lower bound), and never faster than its fastest configuration.
#[test]
fn sonar_other_seeds_never_collide() {
    for n in builtin::names() {
        let sc = builtin::get(n).unwrap();
        let shortest = plan_reference(&sc, &ReferenceOptions::default()).path_length;
        let fastest = sc.allowed().iter().map(|c| c.speed).fold(0.0, f64::max);
        for (seed, rec) in sonar_runs(n, 20..25, Some(2000)) {
            let what = format!(
                "{n} seed {seed}: {}, {:.2} m in {:.1} s",
                rec.outcome.as_str(),
                rec.path_length,
                rec.travel_time
            );
            assert!(matches!(rec.outcome, Outcome::Reached | Outcome::Timeout), "{what}");
            if rec.outcome == Outcome::Reached {
                assert!(rec.path_length >= shortest - sc.goal_tolerance, "{what}, the shortest is {shortest:.2} m");
            }
            assert!(rec.path_length > 0.0, "{what}");
            assert!(rec.path_length <= fastest * rec.travel_time + 1e-9, "{what}, at most {fastest} m/s");
        }
    }
}

/// Worlds nobody drew: seeded random worlds (`randworld`: two barriers whose gaps are sized
/// for T, d or L, down to 0.57 m, and clutter) in sonar mode with the realistic preset.
/// Every run is audited clean, and all but one of ten may arrive: a barrier whose only
/// gaps are barely wider than L's 0.563 m is the usual failure, as the memory measures
/// such a gap narrower than it is (see docs/experiments.md).
#[test]
fn sonar_random_worlds_arrive_and_never_collide() {
    let arrived = (0..10).filter(|&seed| random_world_run(seed).outcome == Outcome::Reached).count();
    assert!(arrived >= 9, "{arrived} of 10 random worlds arrive");
}

/// Random world `seed` in sonar mode with the realistic preset (the run's seed too),
/// audited.
fn random_world_run(seed: u64) -> RunRecord {
    let sc = shapeshift::baselines::randworld::generate(&Default::default(), seed, "random").unwrap().scenario;
    let rec = run_sonar(&sc, &RunOptions { seed, ..Default::default() }, &SensorNoise::realistic());
    let v = verify(&sc, &rec);
    assert!(v.is_empty(), "random seed {seed}: {} violations, first: {}", v.len(), v[0]);
    rec
}

/// A random world that puts the robot, in L, at a narrow gap where the planner wants d and
/// a step of 1 cm. The robot keeps L (it widens only some way on from a change); tracked,
/// so short a step would be a turn toward an arbitrary heading, and the robot would plan
/// again on the spot, twice a tick, out of the trap detector's sight, until the step
/// budget ran out. A step under 3 cm is no move, and the run arrives.
#[test]
fn a_step_on_the_spot_is_no_move() {
    let rec = random_world_run(80);
    assert_eq!(rec.outcome, Outcome::Reached);
    // planning on the spot would run on to the step budget's time
    assert!(rec.travel_time < 600.0, "{} s, {} steps", rec.travel_time, rec.steps.len());
}

/// How narrow a gap the sonar robot finds (docs/experiments.md, "How narrow a gap"): a gap 0.39 m
/// wider than L (0.75 m), on the line or 2.5 m off it, and one d fits with 0.3 m to spare
/// (0.9 m, off the line) are found on every run, without touching the wall. Narrower ones
/// are found on some runs only: the memory's arcs spill into a gap from both edges.
#[test]
fn sonar_finds_a_gap_0_4_m_wider_than_its_narrowest_shape() {
    for (width, offset) in [(0.75, 0.0), (0.75, 2.5), (0.9, 2.5)] {
        let sc = one_gap(width, offset, &GapWall::ACROSS);
        for seed in 0..8 {
            let rec = run_sonar(&sc, &RunOptions { seed, ..Default::default() }, &SensorNoise::realistic());
            let v = verify(&sc, &rec);
            assert!(v.is_empty(), "gap {width} off {offset} seed {seed}: {}", v[0]);
            assert_eq!(rec.outcome, Outcome::Reached, "gap {width} off {offset} seed {seed}");
        }
    }
}

/// paper-fig2 with T only (route l3; the built-in runs T,d,L) passes close by obstacle 2's
/// convex corner: the returns through the corner's tip are explained by the walls beside
/// it, and they must still refresh and confirm the tip's tentative hit
/// (`MemoryParams::explained_by`), or the tip is forgotten and the robot grazes it.
#[test]
fn sonar_paper_fig2_with_t_only_never_collides() {
    let sc = builtin_with("paper-fig2", &["T"]);
    let hit: Vec<u64> = (0..SEEDS)
        .filter(|&seed| {
            let rec = run_sonar(&sc, &RunOptions { seed, ..Default::default() }, &SensorNoise::realistic());
            !verify(&sc, &rec).is_empty()
        })
        .collect();
    assert!(hit.is_empty(), "seeds that touch an obstacle: {hit:?}");
}
