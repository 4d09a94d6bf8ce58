//! `attitude`: the precision study, replay of recordings, calibration and the BROAD metric.
//! `attitude --help` and `attitude SUBCOMMAND --help` describe every option.

use attitude_cli::calibrate::{self, References, Solver};
use attitude_cli::replay::{self, Frame, Options, Preset, ScalarKind};
use attitude_cli::study::{self, PrecisionOptions, StudyOptions};
use attitude_cli::{estimators, eval, recording};
use clap::{Args, Parser, Subcommand};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// IMU attitude estimation: the precision study, replay of recordings, calibration and the BROAD
/// metric.
#[derive(Parser)]
#[command(name = "attitude", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The precision study on built-in simulated data (every integrator × scalar type ×
    /// open/closed loop), and Ahrs per scalar type on it and on the shipped BROAD trials.
    Study(StudyArgs),
    /// Runs an estimator over a recording (CSV or .csv.gz), or over every recording of a
    /// folder, and writes the estimates.
    Replay(ReplayArgs),
    /// Sensor calibration from a file of readings.
    Calibrate(CalibrateArgs),
    /// The BROAD metric of an estimate file against a recording with ground truth.
    Eval(EvalArgs),
}

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
struct StudyArgs {
    #[command(subcommand)]
    mode: Option<StudyMode>,
    /// Run the noise-free data set only.
    #[arg(long, conflicts_with = "noisy")]
    noise_free: bool,
    /// Run the noisy data set only.
    #[arg(long)]
    noisy: bool,
    /// Seed of the course trajectory.
    #[arg(long, default_value_t = 167)]
    seed: u64,
    /// Length of the run in seconds (repeats the 66.6 s cycle; a progress bar for long runs).
    #[arg(long, value_parser = positive_seconds)]
    duration: Option<f64>,
    /// Statistics over t >= this many seconds.
    #[arg(long, default_value_t = 15.0, value_parser = finite_number)]
    from: f64,
    /// JSON instead of tables.
    #[arg(long)]
    json: bool,
    /// Folder of the SVG plots.
    #[arg(long, default_value = "target/study", conflicts_with = "no_plots")]
    plots: PathBuf,
    /// No plots.
    #[arg(long)]
    no_plots: bool,
    /// Folder of BROAD recordings (*.csv.gz) for the Ahrs table [default: the repository's
    /// tests/data/broad].
    #[arg(long)]
    broad: Option<PathBuf>,
}

#[derive(Subcommand)]
enum StudyMode {
    /// The drift table: orthonormality and attitude error at 10², 10³, … steps for every type ×
    /// integrator × renormalisation × input.
    Precision(PrecisionArgs),
}

#[derive(Args)]
struct PrecisionArgs {
    /// The largest step count (10⁶ takes a few minutes).
    #[arg(long, default_value_t = 100_000, value_parser = clap::value_parser!(u64).range(100..))]
    max_steps: u64,
    /// Seed of the random and course inputs.
    #[arg(long, default_value_t = 167)]
    seed: u64,
    /// JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Folder of the SVG plot.
    #[arg(long, default_value = "target/study", conflicts_with = "no_plots")]
    plots: PathBuf,
    /// No plot.
    #[arg(long)]
    no_plots: bool,
}

/// What `replay` tells after its options.
const REPLAY_NOTES: &str = "Input: CSV with a header, BROAD column names (t, gyr_x..z rad/s, \
acc_x..z, mag_x..z, optional ground truth qw,qx,qy,qz,movement; extra columns ignored; course \
files with gyro_x..z_counts are converted); .csv.gz accepted. Samples the estimator rejects are \
counted on stderr and keep the current estimate (exit 0); a malformed file is an error naming \
its line and column (exit 1). With ground truth, the BROAD metrics are reported on stderr (a \
folder: a summary table on stdout).";

#[derive(Args)]
#[command(after_help = REPLAY_NOTES)]
struct ReplayArgs {
    /// A recording (`-` for standard input), or a folder of them (needs --out DIR).
    input: PathBuf,
    /// Scalar type.
    #[arg(long, value_enum, default_value_t = ScalarKind::F64, ignore_case = true)]
    scalar: ScalarKind,
    /// Estimator: Ahrs, the complementary filter with its real-IMU defaults, or the UCSC ECE 167
    /// lab configuration.
    #[arg(long, value_enum, default_value_t = Preset::Ahrs)]
    preset: Preset,
    /// 6D: ignore the magnetometer.
    #[arg(long)]
    no_mag: bool,
    /// Write t,yaw_deg,pitch_deg,roll_deg of R before each update (the course's indexing)
    /// instead of t,qw,qx,qy,qz after each update.
    #[arg(long)]
    euler: bool,
    /// Quaternion frame: body -> NED, or sensor -> ENU (BROAD's q_ES).
    #[arg(long, value_enum, default_value_t = Frame::Ned)]
    frame: Frame,
    /// Longest accepted time step in seconds [default: 1].
    #[arg(long, value_parser = positive_seconds)]
    max_gap: Option<f64>,
    /// Output file (default: standard output); for a folder input, the output folder.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Ahrs magnetometer calibration: a known one (the JSON of `attitude calibrate ellipsoid`
    /// or `gyro-aided`, x^ = A x + B), or the online calibration `on` or `off` [default: on;
    /// AhrsConfig's default is off, for the microcontrollers' instruction budgets]. The online
    /// one changes nothing until it is determined (a calibrated magnetometer's estimates are
    /// byte-identical with it off), and the learnt estimate is printed at the end.
    #[arg(long, value_name = "FILE.json|on|off")]
    mag_cal: Option<String>,
    /// With the online calibration (`--mag-cal on`, the default) and one recording: write the
    /// calibration learnt by its end to FILE.json (the form `--mag-cal FILE.json` loads, as a
    /// device saves it at power-off); fails, writing nothing, if it was not applied by then.
    #[arg(long, value_name = "FILE.json")]
    save_mag_cal: Option<PathBuf>,
    /// Ahrs gyroscope calibration: a known one (JSON `{"a": [[..]; 3], "b": [..]}`, the rate
    /// corrected as w^ = A w + B, rad/s), or the online scale-factor and misalignment
    /// estimation `on` or `off` [default: off, AhrsConfig's default]. The learnt estimate is
    /// printed at the end.
    #[arg(long, value_name = "FILE.json|on|off")]
    gyro_cal: Option<String>,
}

#[derive(Args)]
#[command(
    after_help = "FILE holds one reading per line, whitespace- or comma-separated \
(plain or gzip); an optional header line, blank lines and `#` comments are skipped."
)]
struct CalibrateArgs {
    #[command(subcommand)]
    method: CalibrationMethod,
}

/// The calibration methods.
#[derive(Subcommand)]
enum CalibrationMethod {
    /// Ellipsoid calibration (Dorveaux) of one 3-axis sensor (the first three columns):
    /// x^ = A x + B.
    Ellipsoid {
        /// The readings.
        file: PathBuf,
        /// Iterations K.
        #[arg(long)]
        iterations: Option<usize>,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
    /// Magnetometer-only online calibration of a stream without a gyroscope (the first three
    /// columns, in order): the recursive field-norm (ellipsoid) fit with its gates, x^ = A x +
    /// B, the hard iron and its uncertainty. The JSON loads into `attitude replay --mag-cal`.
    FieldNorm {
        /// The readings.
        file: PathBuf,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
    /// Misalignment of the secondary sensor (columns 4-6) against the primary (columns 1-3).
    Misalignment(MisalignmentArgs),
    /// Gyro-aided magnetometer calibration (hard and soft iron) of a recording with a
    /// gyroscope, in the replay's layouts (CSV or .csv.gz): x^ = A x + B, the hard iron and its
    /// uncertainty. The JSON loads into `attitude replay --mag-cal`.
    GyroAided {
        /// The recording.
        file: PathBuf,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Args)]
#[command(group(clap::ArgGroup::new("references").required(true).args(["dip", "primary_ref"])))]
struct MisalignmentArgs {
    /// The readings.
    file: PathBuf,
    /// Dip angle in degrees: primary reference [0, 0, 1] (gravity direction, down), secondary
    /// [cos dip, 0, sin dip].
    #[arg(long, value_parser = calibrate::parse_dip, allow_hyphen_values = true)]
    dip: Option<f64>,
    /// Primary inertial reference X,Y,Z (an accelerometer reading specific force needs 0,0,-1).
    #[arg(long, value_parser = calibrate::parse_vector, requires = "secondary_ref", allow_hyphen_values = true)]
    primary_ref: Option<attitude::so3::Vector3<f64>>,
    /// Secondary inertial reference X,Y,Z.
    #[arg(long, value_parser = calibrate::parse_vector, requires = "primary_ref", allow_hyphen_values = true)]
    secondary_ref: Option<attitude::so3::Vector3<f64>>,
    /// Iteration cap.
    #[arg(long)]
    iterations: Option<usize>,
    /// Solver.
    #[arg(long, value_enum, default_value_t = Solver::Iterated)]
    solver: Solver,
    /// JSON output.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct EvalArgs {
    /// The recording with ground truth (qw,qx,qy,qz,movement).
    recording: PathBuf,
    /// The estimates, t,qw,qx,qy,qz (what `attitude replay` writes).
    estimates: PathBuf,
    /// Frame of the estimates: body -> NED (replay's default) or sensor -> ENU (`--frame enu`).
    #[arg(long, value_enum, default_value_t = Frame::Ned)]
    frame: Frame,
    /// JSON output.
    #[arg(long)]
    json: bool,
}

fn positive_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!("expected a positive number of seconds, got '{s}'")),
    }
}

fn finite_number(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("expected a finite number, got '{s}'")),
    }
}

/// Writes the report to standard output; a reader that went away (`| head`) is not an error.
fn print(text: &str) -> ExitCode {
    match io::stdout().lock().write_all(text.as_bytes()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => fail(&format!("cannot write the output: {e}")),
    }
}

fn fail(message: &str) -> ExitCode {
    eprintln!("attitude: {message}");
    ExitCode::FAILURE
}

fn report(result: Result<String, String>) -> ExitCode {
    match result {
        Ok(text) => print(&text),
        Err(e) => fail(&e),
    }
}

fn run_study(a: StudyArgs) -> ExitCode {
    if let Some(StudyMode::Precision(p)) = a.mode {
        return report(study::precision(&PrecisionOptions {
            max_steps: p.max_steps,
            seed: p.seed,
            json: p.json,
            plots: (!p.no_plots).then_some(p.plots),
        }));
    }
    let sets = match (a.noise_free, a.noisy) {
        (true, _) => vec![false],
        (_, true) => vec![true],
        _ => vec![false, true],
    };
    report(study::study(&StudyOptions {
        sets,
        seed: a.seed,
        duration: a.duration,
        from: a.from,
        json: a.json,
        plots: (!a.no_plots).then_some(a.plots),
        broad: Some(
            a.broad
                .unwrap_or_else(|| PathBuf::from(study::SHIPPED_BROAD)),
        ),
    }))
}

fn run_replay(a: ReplayArgs) -> ExitCode {
    let mut ahrs = attitude::ahrs::AhrsConfig::default();
    match a.mag_cal.as_deref() {
        None | Some("on") => ahrs.mag_online_calibration = true,
        Some("off") => ahrs.mag_online_calibration = false,
        Some(file) => {
            let known = std::fs::read_to_string(file)
                .map_err(|e| e.to_string())
                .and_then(|text| calibrate::parse_calibration_json(&text));
            match known {
                Ok(k) => ahrs.mag_calibration = Some(k),
                Err(e) => return fail(&format!("--mag-cal {file}: {e}")),
            }
        }
    }
    match a.gyro_cal.as_deref() {
        None => {}
        Some("on") => ahrs.gyro_online_calibration = true,
        Some("off") => ahrs.gyro_online_calibration = false,
        Some(file) => {
            let known = std::fs::read_to_string(file)
                .map_err(|e| e.to_string())
                .and_then(|text| calibrate::parse_calibration_json(&text));
            match known {
                Ok(k) => ahrs.gyro_calibration = Some(k),
                Err(e) => return fail(&format!("--gyro-cal {file}: {e}")),
            }
        }
    }
    let opts = Options {
        ahrs,
        scalar: a.scalar,
        preset: a.preset,
        no_mag: a.no_mag,
        euler: a.euler,
        frame: a.frame,
        max_gap: a.max_gap,
    };
    if a.save_mag_cal.is_some() && !opts.ahrs.mag_online_calibration {
        return fail("--save-mag-cal needs the online calibration (--mag-cal on, the default)");
    }
    if a.save_mag_cal.is_some() && opts.preset != Preset::Ahrs {
        return fail("--save-mag-cal needs the Ahrs estimator (--preset ahrs, the default)");
    }
    if a.input.is_dir() {
        if a.save_mag_cal.is_some() {
            return fail("--save-mag-cal takes one recording, not a folder");
        }
        return replay_folder(&a.input, a.out.as_deref(), &opts);
    }
    let name = a.input.display();
    let input = match recording::open_path(&a.input) {
        Ok(i) => i,
        Err(e) => return fail(&e.to_string()),
    };
    let output: Box<dyn Write> = match &a.out {
        None => Box::new(BufWriter::new(io::stdout().lock())),
        Some(p) => match std::fs::File::create(p) {
            Ok(f) => Box::new(BufWriter::new(f)),
            Err(e) => return fail(&format!("cannot create {}: {e}", p.display())),
        },
    };
    match replay::run(input, output, &opts) {
        Ok(summary) => {
            eprintln!("replay: {name}: {summary}");
            match &a.save_mag_cal {
                None => ExitCode::SUCCESS,
                Some(path) => save_mag_calibration(path, summary.mag_calibration.as_ref()),
            }
        }
        // like other Unix filters: a reader that stops early (`| head`) is not an error
        Err(e) if e.closed_output => ExitCode::SUCCESS,
        Err(e) => fail(&format!("{name}: {e}")),
    }
}

/// Writes the learnt magnetometer calibration as JSON (`--save-mag-cal`), if it was applied.
fn save_mag_calibration(path: &Path, cal: Option<&estimators::MagCalibration>) -> ExitCode {
    let name = path.display();
    let Some(cal) = cal.filter(|c| c.0.applied) else {
        return fail(&format!(
            "--save-mag-cal {name}: the online calibration was not applied by the end of the \
             recording (too little rotation, or a disturbed field); nothing written"
        ));
    };
    let text = match attitude_cli::json::to_string(&cal.json()) {
        Ok(t) => t + "\n",
        Err(e) => return fail(&format!("--save-mag-cal {name}: {e}")),
    };
    match std::fs::write(path, text) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&format!("cannot write {name}: {e}")),
    }
}

fn replay_folder(dir: &Path, out: Option<&Path>, opts: &Options) -> ExitCode {
    let Some(out) = out else {
        return fail("a folder input needs --out DIR (the folder of estimates)");
    };
    let files = match replay::recordings_in(dir) {
        Ok(f) if f.is_empty() => {
            return fail(&format!("{}: no *.csv or *.csv.gz files", dir.display()))
        }
        Ok(f) => f,
        Err(e) => return fail(&format!("{}: {e}", dir.display())),
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        return fail(&format!("cannot create {}: {e}", out.display()));
    }
    let progress = indicatif::ProgressBar::new(files.len() as u64);
    let results = replay::replay_files(&files, out, opts, &progress);
    progress.finish_and_clear();
    let failed = results.iter().filter(|r| r.result.is_err()).count();
    let code = print(&replay::summary_table(&results));
    if failed > 0 {
        return fail(&format!("{failed} of {} files failed", results.len()));
    }
    code
}

fn run_calibrate(a: CalibrateArgs) -> ExitCode {
    report(match a.method {
        CalibrationMethod::Ellipsoid {
            file,
            iterations,
            json,
        } => calibrate::ellipsoid(&file, iterations, json),
        CalibrationMethod::Misalignment(m) => {
            let references = match (m.dip, m.primary_ref, m.secondary_ref) {
                (Some(d), None, None) => References::Dip(d),
                (None, Some(p), Some(s)) => References::Vectors(p, s),
                _ => return fail(
                    "misalignment needs either --dip DEG or both --primary-ref and --secondary-ref",
                ),
            };
            calibrate::misalignment(&m.file, references, m.iterations, m.solver, m.json)
        }
        CalibrationMethod::GyroAided { file, json } => calibrate::gyro_aided(&file, json),
        CalibrationMethod::FieldNorm { file, json } => calibrate::field_norm(&file, json),
    })
}

fn run_eval(a: EvalArgs) -> ExitCode {
    report(
        eval::evaluate_files(&a.recording, &a.estimates, a.frame).and_then(|e| {
            if a.json {
                attitude_cli::json::to_string(&e)
                    .map(|j| j + "\n")
                    .map_err(|e| e.to_string())
            } else {
                Ok(eval::report(&a.recording, &a.estimates, &e))
            }
        }),
    )
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Study(a) => run_study(a),
        Command::Replay(a) => run_replay(a),
        Command::Calibrate(a) => run_calibrate(a),
        Command::Eval(a) => run_eval(a),
    }
}
