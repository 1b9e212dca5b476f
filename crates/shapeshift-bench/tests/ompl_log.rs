//! The OMPL benchmark logs against the grammar of OMPL's benchmark documentation ("The
//! benchmark logfile format", EBNF), with a parser written here from that grammar alone:
//!
//! ```text
//! logfile      ::= preamble planners_data;
//! preamble     ::= [version] experiment [exp_property_count exp_properties] hostname date setup
//!                  [cpuinfo] random_seed time_limit memory_limit [num_runs] total_time
//!                  [num_enums enums] num_planners;
//! planner_data ::= planner_name EOL int " common properties" EOL planner_properties
//!                  int " properties for each run" EOL run_properties int " runs" EOL
//!                  run_measurements [int "progress properties for each run" EOL
//!                  progress_properties int " runs" EOL progress_measurements] "." EOL;
//! run_measurement ::= data "; " | data "; " run_measurement;
//! data         ::= num | "inf" | "nan" | "";
//! ```
//!
//! (The rest as documented: `multi_line_string ::= "<<<|" EOL strings "|>>>" EOL`,
//! `property ::= property_name " " property_type EOL`, types BOOLEAN, INTEGER, REAL; names
//! other than property names carry no whitespace.) The real `ompl_benchmark_statistics`
//! (Debian's ompl-demos) is not needed here; it was run once by hand (see docs/formats.md).

use shapeshift_bench::bench::{self, LogMeta, PlannerKind, Suite, OMPL_PROPERTIES};

#[derive(Debug, Default)]
struct Log {
    version: Option<(String, String)>,
    experiment: String,
    exp_properties: Vec<(String, String, String)>,
    host: String,
    setup: Vec<String>,
    cpuinfo: Option<Vec<String>>,
    seed: i64,
    runs_per_planner: Option<u64>,
    enums: Vec<Vec<String>>,
    planners: Vec<Planner>,
}

/// (name, type) of a property.
type Property = (String, String);

#[derive(Debug, Default)]
struct Planner {
    name: String,
    common: Vec<(String, String)>,
    properties: Vec<Property>,
    runs: Vec<Vec<String>>,
    progress: Option<(Vec<Property>, Vec<String>)>,
}

fn is_int(s: &str) -> bool {
    let d = s.strip_prefix('-').unwrap_or(s);
    !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit())
}

/// int, or float with optional fraction and exponent (`1`, `-2.5`, `3e-7`, `0.25E+2`).
fn is_num(s: &str) -> bool {
    let (mant, exp) = match s.find(['e', 'E']) {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (s, None),
    };
    let m = mant.strip_prefix('-').unwrap_or(mant);
    let ok_mant = match m.split_once('.') {
        Some((a, b)) => !(a.is_empty() && b.is_empty()) && (a.bytes().chain(b.bytes())).all(|c| c.is_ascii_digit()),
        None => !m.is_empty() && m.bytes().all(|c| c.is_ascii_digit()),
    };
    ok_mant && exp.is_none_or(|e| is_int(e.strip_prefix('+').unwrap_or(e)))
}

fn no_ws(s: &str) -> bool {
    !s.is_empty() && !s.chars().any(char::is_whitespace)
}

struct Lines<'a> {
    lines: Vec<&'a str>,
    i: usize,
}

impl<'a> Lines<'a> {
    fn peek(&self) -> Option<&'a str> {
        self.lines.get(self.i).copied()
    }
    fn next(&mut self, what: &str) -> Result<&'a str, String> {
        let l = self.peek().ok_or_else(|| format!("end of file, expected {what}"))?;
        self.i += 1;
        Ok(l)
    }
    fn err(&self, msg: &str) -> String {
        format!("line {}: {msg}: {:?}", self.i, self.lines.get(self.i.saturating_sub(1)))
    }
    /// `<value><suffix>`, the value checked by `ok`.
    fn suffixed(&mut self, suffix: &str, ok: fn(&str) -> bool) -> Result<&'a str, String> {
        let l = self.next(suffix)?;
        match l.strip_suffix(suffix) {
            Some(v) if ok(v) => Ok(v),
            _ => Err(self.err(&format!("expected <value>{suffix}"))),
        }
    }
    fn optional_suffixed(&mut self, suffix: &str, ok: fn(&str) -> bool) -> Option<&'a str> {
        let v = self.peek()?.strip_suffix(suffix).filter(|v| ok(v))?;
        self.i += 1;
        Some(v)
    }
    fn multi_line(&mut self) -> Result<Vec<String>, String> {
        if self.next("<<<|")? != "<<<|" {
            return Err(self.err("expected <<<|"));
        }
        let mut out = Vec::new();
        loop {
            let l = self.next("|>>>")?;
            if l == "|>>>" {
                break;
            }
            out.push(l.to_string());
        }
        if out.is_empty() {
            return Err(self.err("a multi-line string has at least one line"));
        }
        Ok(out)
    }
    fn properties(&mut self, n: usize) -> Result<Vec<Property>, String> {
        let mut out = Vec::new();
        for _ in 0..n {
            let l = self.next("a property")?;
            let (name, ty) = l.rsplit_once(' ').ok_or_else(|| self.err("expected 'name TYPE'"))?;
            if !["BOOLEAN", "INTEGER", "REAL"].contains(&ty) || name.trim().is_empty() {
                return Err(self.err("expected a property name and BOOLEAN, INTEGER or REAL"));
            }
            out.push((name.to_string(), ty.to_string()));
        }
        Ok(out)
    }
}

fn count(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
}

fn parse(text: &str) -> Result<Log, String> {
    if !text.ends_with('\n') {
        return Err("the last line has no EOL".into());
    }
    let mut l = Lines { lines: text[..text.len() - 1].split('\n').collect(), i: 0 };
    let mut log = Log::default();
    // [version]
    if let Some(first) = l.peek() {
        let parts: Vec<&str> = first.split(' ').collect();
        if parts.len() == 3 && parts[1] == "version" && no_ws(parts[0]) && no_ws(parts[2]) {
            log.version = Some((parts[0].into(), parts[2].into()));
            l.i += 1;
        }
    }
    let e = l.next("Experiment")?;
    log.experiment = e.strip_prefix("Experiment ").filter(|n| no_ws(n)).ok_or_else(|| l.err("experiment"))?.into();
    if let Some(n) = l.optional_suffixed(" experiment properties", count) {
        for _ in 0..n.parse::<usize>().unwrap() {
            let p = l.next("an experiment property")?;
            let (lhs, value) = p.split_once(" = ").ok_or_else(|| l.err("expected 'name TYPE = num'"))?;
            let (name, ty) = lhs.rsplit_once(' ').ok_or_else(|| l.err("expected 'name TYPE'"))?;
            if !["BOOLEAN", "INTEGER", "REAL"].contains(&ty) || !no_ws(name) || !is_num(value) {
                return Err(l.err("bad experiment property"));
            }
            log.exp_properties.push((name.into(), ty.into(), value.into()));
        }
    }
    let h = l.next("Running on")?;
    log.host = h.strip_prefix("Running on ").filter(|n| no_ws(n)).ok_or_else(|| l.err("hostname"))?.into();
    let d = l.next("Starting at")?;
    d.strip_prefix("Starting at ").filter(|s| !s.trim().is_empty()).ok_or_else(|| l.err("date"))?;
    log.setup = l.multi_line()?;
    if l.peek() == Some("<<<|") {
        log.cpuinfo = Some(l.multi_line()?);
    }
    log.seed = l.suffixed(" is the random seed", is_int)?.parse().unwrap();
    l.suffixed(" seconds per run", is_num)?;
    l.suffixed(" MB per run", is_num)?;
    log.runs_per_planner = l.optional_suffixed(" runs per planner", count).map(|v| v.parse().unwrap());
    l.suffixed(" seconds spent to collect the data", is_num)?;
    if let Some(n) = l.optional_suffixed(" enum type", is_num) {
        let n: usize = n.parse().map_err(|_| l.err("enum count"))?;
        if n == 0 {
            return Err(l.err("enums ::= enum | enum enums: at least one"));
        }
        for _ in 0..n {
            let e: Vec<String> = l.next("an enum")?.split('|').map(String::from).collect();
            // (OMPL's own status enum has values with spaces: allowed in values)
            if e.len() < 2 || !no_ws(&e[0]) || e.iter().any(|x| x.trim().is_empty()) {
                return Err(l.err("expected enum_name|value|..."));
            }
            log.enums.push(e);
        }
    }
    let n: usize = l.suffixed(" planners", count)?.parse().unwrap();
    for _ in 0..n {
        let mut p = Planner { name: l.next("a planner name")?.into(), ..Default::default() };
        if !no_ws(&p.name) {
            return Err(l.err("a planner name has no whitespace"));
        }
        let nc: usize = l.suffixed(" common properties", count)?.parse().unwrap();
        for _ in 0..nc {
            let c = l.next("a common property")?;
            let (k, v) = c.split_once(" = ").ok_or_else(|| l.err("expected 'name = value'"))?;
            if k.trim().is_empty() || !no_ws(v) {
                return Err(l.err("bad planner property"));
            }
            p.common.push((k.into(), v.into()));
        }
        let np: usize = l.suffixed(" properties for each run", count)?.parse().unwrap();
        p.properties = l.properties(np)?;
        let nr: usize = l.suffixed(" runs", count)?.parse().unwrap();
        for _ in 0..nr {
            let m = l.next("a run measurement")?;
            let body = m.strip_suffix("; ").ok_or_else(|| l.err("a run measurement ends with \"; \""))?;
            let vals: Vec<String> = body.split("; ").map(String::from).collect();
            if vals.len() != np {
                return Err(l.err(&format!("{} values for {np} properties", vals.len())));
            }
            for (v, (_, ty)) in vals.iter().zip(&p.properties) {
                let ok = v.is_empty()
                    || v == "inf"
                    || v == "nan"
                    || match ty.as_str() {
                        "BOOLEAN" => v == "0" || v == "1",
                        "INTEGER" => is_int(v),
                        _ => is_num(v),
                    };
                if !ok {
                    return Err(l.err(&format!("'{v}' is not a {ty}")));
                }
            }
            p.runs.push(vals);
        }
        let next = l.next("'.' or progress properties")?;
        if next != "." {
            let k = next
                .strip_suffix("progress properties for each run")
                .map(|s| s.trim_end())
                .filter(|s| count(s))
                .ok_or_else(|| l.err("expected '.' or progress properties"))?;
            let props = l.properties(k.parse().unwrap())?;
            let nr: usize = l.suffixed(" runs", count)?.parse().unwrap();
            let mut series = Vec::new();
            for _ in 0..nr {
                let m = l.next("progress measurements")?;
                for sample in m.strip_suffix(';').unwrap_or(m).split(';') {
                    let body = sample.strip_suffix(',').ok_or_else(|| l.err("prog_run_data ends with ','"))?;
                    if body.split(',').any(|v| !(v.is_empty() || v == "inf" || v == "nan" || is_num(v))) {
                        return Err(l.err("bad progress data"));
                    }
                }
                series.push(m.to_string());
            }
            p.progress = Some((props, series));
            if l.next(".")? != "." {
                return Err(l.err("expected '.'"));
            }
        }
        log.planners.push(p);
    }
    if l.i != l.lines.len() {
        return Err(l.err("text after the last planner"));
    }
    Ok(log)
}

fn meta() -> LogMeta {
    LogMeta {
        version: "shapeshift version 0.1.0".into(),
        hostname: "test host".into(),
        date: bench::ompl_date(1_700_000_000),
        cpuinfo: "Some CPU x 2\nsecond line".into(),
        total_seconds: 1.5,
        command: "shapeshift bench --suite paper".into(),
    }
}

fn rows_of(inst: &[bench::Instance], planners: &[PlannerKind]) -> Vec<bench::Row> {
    bench::jobs(inst, planners).iter().map(|j| bench::run_job(inst, j)).collect()
}

#[test]
fn our_log_follows_the_grammar_and_carries_every_run() {
    let specs = bench::instances(Suite::Paper, &[0, 1], None);
    let spec = specs.iter().find(|s| s.world == "paper-fig4").unwrap();
    let inst = vec![bench::build(spec).unwrap()];
    let rows = rows_of(&inst, &PlannerKind::ALL);
    let refs: Vec<&bench::Row> = rows.iter().collect();
    let text = bench::ompl_log(&refs, &meta(), &inst[0]);
    let log = parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(log.version, Some(("shapeshift".into(), "0.1.0".into())));
    assert_eq!(log.experiment, "paper-fig4.T,d");
    assert_eq!(log.host, "test_host");
    assert_eq!(log.exp_properties.len(), 2);
    assert!(log.setup.iter().any(|l| l.contains("paper-fig4")));
    assert_eq!(log.cpuinfo.as_deref(), Some(&["Some CPU x 2".to_string(), "second line".to_string()][..]));
    assert_eq!(log.seed, 0);
    assert_eq!(log.runs_per_planner, Some(2));
    assert_eq!(log.enums, vec![vec!["outcome", "reached", "stuck", "timeout", "unreachable"]]);
    let names: Vec<&str> = log.planners.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "paper",
            "fixed",
            "paper-memory",
            "body",
            "classic",
            "grid",
            "reference",
            "reference-body",
            "paper-sonar",
            "body-sonar"
        ]
    );
    for p in &log.planners {
        let props: Vec<(&str, &str)> = p.properties.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
        assert_eq!(props, OMPL_PROPERTIES.to_vec());
        assert_eq!(p.runs.len(), 2);
        let col = |name: &str| OMPL_PROPERTIES.iter().position(|(n, _)| *n == name).unwrap();
        for (k, run) in p.runs.iter().enumerate() {
            let row = rows.iter().filter(|r| r.planner.name() == p.name).nth(k).unwrap();
            let reached = row.outcome == shapeshift::record::Outcome::Reached;
            assert_eq!(run[col("solved")], if reached { "1" } else { "0" });
            assert_eq!(run[col("seed")], row.seed.to_string());
            assert_eq!(run[col("correct solution")], "1", "{} passes the auditor", p.name);
            let t: f64 = run[col("time")].parse().unwrap();
            assert!((t - row.time_us as f64 * 1e-6).abs() < 1e-6);
            if reached {
                let len: f64 = run[col("solution length")].parse().unwrap();
                assert!((len - row.path_length).abs() < 1e-9);
            } else {
                assert_eq!(run[col("solution length")], "");
            }
        }
    }
    // the reference's ratio is one; the classic field does not arrive here
    let reference = log.planners.iter().find(|p| p.name == "reference").unwrap();
    assert!(reference.runs.iter().all(|r| (r[7].parse::<f64>().unwrap() - 1.0).abs() < 1e-9));
}

#[test]
fn a_random_family_log_follows_the_grammar() {
    let specs = bench::instances(Suite::Random, &[0, 1], Some(&[vec!["T".to_string(), "d".to_string()]]));
    let specs: Vec<_> = specs.into_iter().filter(|s| s.experiment == "random-d05").collect();
    assert_eq!(specs.len(), 2);
    let inst: Vec<_> = specs.iter().map(|s| bench::build(s).unwrap()).collect();
    let rows = rows_of(&inst, &[PlannerKind::Reference, PlannerKind::Classic]);
    let refs: Vec<&bench::Row> = rows.iter().collect();
    let log = parse(&bench::ompl_log(&refs, &meta(), &inst[0])).unwrap();
    assert_eq!(log.experiment, "random-d05.T,d");
    assert_eq!(log.planners.len(), 2);
    assert!(log.planners.iter().all(|p| p.runs.len() == 2));
}

/// The parser itself: it takes the grammar's optional parts (as OMPL writes them, with
/// progress properties) and refuses what the grammar does not allow.
#[test]
fn the_parser_follows_the_documented_grammar() {
    let ompl_style = "OMPL version 1.5.2\nExperiment demo\n1 experiment properties\nnum_dofs INTEGER = 6\n\
        Running on host1\nStarting at 2024-Mar-01 10:00:00\n<<<|\nProperties of the state space\n|>>>\n\
        <<<|\nCPU\n|>>>\n42 is the random seed\n5 seconds per run\n100 MB per run\n2 runs per planner\n\
        3.2 seconds spent to collect the data\n1 enum type\nstatus|Unknown status|Exact solution\n\
        1 planners\ngeometric_RRTstar\n1 common properties\nrange = 0.5\n3 properties for each run\n\
        best cost REAL\nsolved BOOLEAN\nstatus INTEGER\n2 runs\n1.5; 1; 1; \n; 0; 0; \n\
        2 progress properties for each run\ntime REAL\nbest cost REAL\n2 runs\n0.1,inf,;0.2,3.5,;\n0.1,nan,;\n.\n";
    let log = parse(ompl_style).unwrap();
    assert_eq!(log.planners[0].runs[1], vec!["", "0", "0"]);
    assert!(log.planners[0].progress.is_some());
    // minimal: no version, no cpuinfo, no run count, no enums
    let minimal = "Experiment x\nRunning on h\nStarting at now\n<<<|\ns\n|>>>\n0 is the random seed\n\
        1 seconds per run\n1 MB per run\n0.5 seconds spent to collect the data\n1 planners\np\n\
        0 common properties\n1 properties for each run\ntime REAL\n1 runs\n0.1; \n.\n";
    parse(minimal).unwrap();
    for (bad, why) in [
        (minimal.replace("0.1; \n", "0.1\n"), "no '; ' after the last value"),
        (minimal.replace("0.1; \n", "0.1; 2; \n"), "more values than properties"),
        (minimal.replace("\np\n", "\nmy planner\n"), "whitespace in a planner name"),
        (minimal.replace("time REAL", "time FLOAT"), "unknown type"),
        (minimal.replace("0.1; \n", "0x1; \n"), "not a number"),
        (minimal.replace("<<<|\ns\n|>>>\n", ""), "no setup"),
        (minimal.replace("\n.\n", "\n"), "no '.'"),
        (minimal.replace("1 planners", "2 planners"), "fewer planners than said"),
        (minimal.replace("Running on h", "Running on a b"), "whitespace in the host name"),
    ] {
        assert!(parse(&bad).is_err(), "accepted {why}");
    }
}
