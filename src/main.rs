//! The `shipevac` command line: run scenarios, verify against IMO, benchmark.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use shipevac::files;
use shipevac::scenario::{RunSummary, run_replications};

#[derive(Parser)]
#[command(
    name = "shipevac",
    version,
    about = "Evacuation of a passenger ship moving in a storm"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file and print the evacuation-time summary.
    Run {
        scenario: PathBuf,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Override the number of replications.
        #[arg(long)]
        replications: Option<u32>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// Write every replication's full outcome (per agent, flows, frames) as JSON.
        #[arg(long)]
        outcomes: Option<PathBuf>,
    },
    /// Run the IMO MSC.1/Circ.1533 verification tests 1–11 and print the table.
    Verify {
        /// Print the table as JSON.
        #[arg(long)]
        json: bool,
        /// Run only these tests (e.g. `--test 1 --test 9`).
        #[arg(long = "test")]
        tests: Vec<u32>,
    },
    /// Measure the speed of the crowd step and of the ship motion.
    Bench {
        /// Simulated seconds of the crowd benchmark.
        #[arg(long, default_value_t = 30.0)]
        seconds: f64,
    },
    /// Simulate the ship's roll, pitch and heave in an irregular sea.
    Motion(MotionArgs),
    /// Run the decision-support HTTP service (API v1, job queue, dashboard).
    Serve(ServeArgs),
}

#[derive(clap::Args)]
struct ServeArgs {
    /// Address to listen on (port 0: any free port; the chosen one is printed).
    #[arg(long, default_value = "127.0.0.1:8080")]
    addr: std::net::SocketAddr,
    /// SQLite database file (created if missing).
    #[arg(long, default_value = "shipevac.db")]
    db: PathBuf,
    /// Worker tasks (default: number of cores).
    #[arg(long)]
    workers: Option<usize>,
    /// File of bearer tokens (one a line); mutating requests then need one.
    #[arg(long)]
    token_file: Option<PathBuf>,
    /// With --token-file: require the token for reads too (not for health / metrics).
    #[arg(long, requires = "token_file")]
    protect_reads: bool,
    /// Log format.
    #[arg(long, value_enum, default_value_t = LogFormat::Human)]
    log_format: LogFormat,
    /// Most jobs waiting in the queue; more submissions get 429.
    #[arg(long, default_value_t = 1000)]
    max_queue: i64,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum LogFormat {
    Human,
    Json,
}

#[derive(clap::Args)]
struct MotionArgs {
    /// Sea state in points (0–9) of the table in docs/sea-and-motion.md.
    #[arg(long, conflicts_with_all = ["hs", "tp"], required_unless_present = "hs")]
    sea_state: Option<u8>,
    /// Significant wave height [m] (with --tp).
    #[arg(long, requires = "tp")]
    hs: Option<f64>,
    /// Peak period [s] (with --hs).
    #[arg(long, requires = "hs")]
    tp: Option<f64>,
    /// Ship speed [kn].
    #[arg(long, default_value_t = 0.0)]
    speed_kn: f64,
    /// Where the waves come from, off the bow [deg]: 0 head, 90 beam (starboard), 180 following.
    #[arg(long, default_value_t = 0.0)]
    heading_deg: f64,
    /// Simulated duration [s].
    #[arg(long, default_value_t = 600.0)]
    duration_s: f64,
    /// Time step [s].
    #[arg(long, default_value_t = 0.05)]
    dt_s: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// Write the time series (θ, ψ, ζ and their rates and accelerations) as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
}

/// Exit status for bad input (a usage or data error), as clap uses.
const BAD_INPUT: u8 = 2;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenario,
            seed,
            replications,
            json,
            outcomes,
        } => run(&scenario, seed, replications, json, outcomes.as_deref()),
        Command::Verify { json, tests } => verify(json, &tests),
        Command::Bench { seconds } => bench(seconds),
        Command::Motion(args) => motion(&args),
        Command::Serve(args) => serve(args),
    }
}

fn serve(a: ServeArgs) -> ExitCode {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| EnvFilter::new("info,sqlx=warn,tower_http=info"));
    let sub = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    match a.log_format {
        LogFormat::Human => sub.init(),
        LogFormat::Json => sub.json().init(),
    }
    let mut config = shipevac::service::Config::new(a.addr, a.db);
    if let Some(n) = a.workers {
        config.workers = n;
    }
    config.max_queue = a.max_queue;
    config.protect_reads = a.protect_reads;
    if let Some(f) = &a.token_file {
        match shipevac::service::read_tokens(f) {
            Ok(t) => config.tokens = Some(t),
            Err(e) => return bad_input(&e),
        }
    }
    let rt = match tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("error: tokio runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    let outcome: Result<(), String> = rt.block_on(async move {
        let runner = shipevac::service::jobs::evaluate_runner();
        let state = shipevac::service::state(config, runner).await?;
        let server = shipevac::service::start(state, true).await?;
        // A line scripts (and the restart test) can wait for.
        println!("shipevac: listening on http://{}", server.addr);
        tracing::info!(addr = %server.addr, "listening");
        server.wait().await
    });
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(
    path: &Path,
    seed: Option<u64>,
    replications: Option<u32>,
    json: bool,
    dump: Option<&Path>,
) -> ExitCode {
    let (mut sc, ship) = match files::load_scenario(path) {
        Ok(x) => x,
        Err(e) => return bad_input(&e),
    };
    if let Some(s) = seed {
        sc.seed = s;
    }
    if let Some(r) = replications {
        sc.replications = r;
    }
    let world = match sc.world(ship) {
        Ok(w) => w,
        Err(e) => return bad_input(&e),
    };
    let outcomes = run_replications(&world, sc.seed, sc.replications);
    if let Some(p) = dump {
        let text = serde_json::to_string(&outcomes).expect("outcomes serialise");
        if let Err(e) = std::fs::write(p, text) {
            eprintln!("error: {}: {e}", p.display());
            return ExitCode::FAILURE;
        }
    }
    let name = if sc.name.is_empty() {
        path.display().to_string()
    } else {
        sc.name.clone()
    };
    let summary = RunSummary::new(&name, &outcomes);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).expect("summary serialises")
        );
    } else {
        print_summary(&summary);
    }
    ExitCode::SUCCESS
}

fn print_summary(s: &RunSummary) {
    println!(
        "{}: {} people, {} replications",
        s.scenario, s.agents, s.replications
    );
    match &s.evacuation_time_s {
        Some(t) => println!(
            "evacuation time [s]: min {:.1}  mean {:.1}  p50 {:.1}  p95 {:.1}  max {:.1}",
            t.min, t.mean, t.p50, t.p95, t.max
        ),
        None => println!("nobody reached safety"),
    }
    println!(
        "evacuated {:.1}, failed {:.1} per run",
        s.evacuated, s.failed
    );
}

fn bad_input(msg: &str) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(BAD_INPUT)
}

fn verify(json: bool, tests: &[u32]) -> ExitCode {
    let ids: Vec<u32> = if tests.is_empty() {
        (1..=11).collect()
    } else {
        tests.to_vec()
    };
    let checks: Vec<_> = ids
        .iter()
        .map(|&n| shipevac::verification::run_test(n))
        .collect();
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&checks).expect("checks serialise")
        );
    } else {
        println!(
            "{:<5} {:<40} {:<48} {:<52} result",
            "test", "set-up", "expected", "measured"
        );
        for c in &checks {
            println!(
                "{:<5} {:<40} {:<48} {:<52} {}",
                c.test,
                c.name.split(": ").nth(1).unwrap_or(&c.name),
                c.expectation,
                c.result,
                if c.pass { "pass" } else { "FAIL" }
            );
        }
        let passed = checks.iter().filter(|c| c.pass).count();
        println!("{passed} passed, {} failed", checks.len() - passed);
    }
    if checks.iter().all(|c| c.pass) {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

fn bench(seconds: f64) -> ExitCode {
    use std::time::Instant;
    // Crowd: the IMO-9 room, 1000 people, one thread.
    let (mut sc, ship) = shipevac::verification::scenario(9);
    sc.sim.max_time_s = seconds;
    let world = match sc.world(ship.clone()) {
        Ok(w) => w,
        Err(e) => return bad_input(&e),
    };
    let start = Instant::now();
    let o = world.run(1);
    let wall = start.elapsed().as_secs_f64();
    println!(
        "crowd (IMO-9 room, 1000 people, dt {} s, {} simulated s): {:.3e} agent-steps/s on one thread, {:.3} wall s per simulated s",
        sc.sim.dt,
        o.sim_time_s,
        o.agent_steps as f64 / wall,
        wall / o.sim_time_s
    );
    // Time-step convergence on test 9: default dt against half of it, 3 seeds.
    let mean_time = |dt: f64| {
        let mut s = sc.clone();
        s.sim.dt = dt;
        s.sim.max_time_s = 3600.0;
        let w = s.world(ship.clone()).expect("valid");
        let outs = run_replications(&w, 7, 3);
        outs.iter().filter_map(|o| o.evacuation_time_s).sum::<f64>() / outs.len() as f64
    };
    let (t1, t2) = (mean_time(sc.sim.dt), mean_time(sc.sim.dt / 2.0));
    println!(
        "dt convergence (IMO test 9, 3 seeds): {:.1} s at dt {} s, {:.1} s at dt {} s: {:+.2} %",
        t1,
        sc.sim.dt,
        t2,
        sc.sim.dt / 2.0,
        (t1 - t2) / t2 * 100.0
    );
    // Motion: one hour at dt 0.05 s with the default field.
    let sea = shipevac::sea::SeaSpec::from_points(7).expect("table row");
    let start = Instant::now();
    let series = shipevac::sea::simulate(
        &shipevac::sea::Hull::default(),
        &sea,
        15.0 * shipevac::sea::KNOT_M_S,
        30f64.to_radians(),
        3600.0,
        0.05,
        1,
    );
    let wall = start.elapsed().as_secs_f64();
    match series {
        Ok(s) => println!(
            "motion (1 h at dt 0.05 s, 280 harmonics, 7 points, 15 kn, 30°): {wall:.3} s, {} samples",
            s.samples.len()
        ),
        Err(e) => return bad_input(&e.to_string()),
    }
    ExitCode::SUCCESS
}

fn motion(a: &MotionArgs) -> ExitCode {
    use shipevac::sea::{FieldConfig, Hull, KNOT_M_S, SeaSpec, simulate_run};
    let sea = match (a.sea_state, a.hs, a.tp) {
        (Some(p), _, _) => SeaSpec::from_points(p),
        (None, Some(hs), Some(tp)) => SeaSpec::jonswap(hs, tp),
        _ => return bad_input("give --sea-state P, or --hs M with --tp S"),
    };
    let sea = match sea {
        Ok(s) => s,
        Err(e) => return bad_input(&e.to_string()),
    };
    if !a.speed_kn.is_finite() || !(0.0..=40.0).contains(&a.speed_kn) {
        return bad_input(&format!(
            "speed_kn: must be between 0 and 40 kn, got {}",
            a.speed_kn
        ));
    }
    if !a.heading_deg.is_finite() {
        return bad_input(&format!(
            "heading_deg: must be a finite angle, got {}",
            a.heading_deg
        ));
    }
    let run = simulate_run(
        &Hull::default(),
        &sea,
        &FieldConfig::default(),
        a.speed_kn * KNOT_M_S,
        a.heading_deg.to_radians(),
        a.duration_s,
        a.dt_s,
        a.seed,
    );
    let run = match run {
        Ok(r) => r,
        Err(e) => return bad_input(&e.to_string()),
    };
    if let Some(path) = &a.csv {
        let written = std::fs::File::create(path)
            .and_then(|f| run.series.write_csv(std::io::BufWriter::new(f)));
        if let Err(e) = written {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    let r = &run.report;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(r).expect("report serialises")
        );
    } else {
        println!(
            "Hs {:.2} m (measured at the ship {:.2} m), Tp {:.1} s, encounter period {:.1} s",
            r.hs_m, r.hs_measured_m, r.tp_s, r.encounter_period_s
        );
        println!(
            "roll  rms {:.2}° max {:.2}°",
            r.roll_deg.rms, r.roll_deg.max
        );
        println!(
            "pitch rms {:.2}° max {:.2}°",
            r.pitch_deg.rms, r.pitch_deg.max
        );
        println!(
            "heave rms {:.2} m max {:.2} m",
            r.heave_m.rms, r.heave_m.max
        );
    }
    ExitCode::SUCCESS
}
