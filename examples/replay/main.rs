//! Runs the complementary filter over a recording and writes the estimates.
//!
//! ```text
//! cargo run --release --example replay -- [OPTIONS] FILE.csv[.gz]
//!   --scalar f64|f32|i8f24|i16f16|i16f48   scalar type (default f64)
//!   --preset ahrs|complementary|course     estimator: attitude::ahrs::Ahrs (default), the
//!                                          complementary filter with its real-IMU defaults, or
//!                                          the UCSC ECE 167 lab configuration
//!   --no-mag                               6D: ignore the magnetometer
//!   --euler                                write t,yaw_deg,pitch_deg,roll_deg of R before each
//!                                          update (the course's indexing); default t,qw,qx,qy,qz
//!                                          after each update
//!   --frame ned|enu                        quaternion frame: body->NED (default) or sensor->ENU
//!                                          (BROAD's q_ES)
//!   --max-gap SECONDS                      longest accepted time step (default 1 s)
//!   --out FILE                             output file (default stdout)
//! ```
//!
//! Input: CSV with a header; columns by name (`t`, `gyr_x..z` rad/s or the course's
//! `gyro_x..z_counts`, `acc_x..z`, optional `mag_x..z`; others ignored); gzip-compressed input is
//! recognised by its magic bytes. Rejected samples (non-finite, repeating or backwards
//! timestamps, long gaps; zero vectors for the complementary filter, while the default `Ahrs`
//! takes a zero reading as one without a direction) are counted and reported on stderr, their
//! rows get the current estimate, and the exit status is 0. A malformed file is an error naming
//! the line (exit 1); bad usage exits 2. An output closed by its reader (`replay FILE | head`)
//! ends the replay with status 0.

mod replay_core;

use replay_core::{run, Frame, Options, Preset, ScalarKind};
use std::fs::File;
use std::io::{self, BufRead, BufWriter, Read, Write};
use std::process::ExitCode;

const USAGE: &str = "usage: replay [--scalar f64|f32|i8f24|i16f16|i16f48] [--preset ahrs|complementary|course] [--no-mag] [--euler] [--frame ned|enu] [--max-gap S] [--out FILE] FILE.csv[.gz]";

fn parse_args(args: &[String]) -> Result<(Options, String, Option<String>), String> {
    let mut o = Options::default();
    let mut file = None;
    let mut out = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| it.next().cloned().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--scalar" => {
                let v = value("--scalar")?;
                o.scalar = ScalarKind::parse(&v).ok_or(format!("unknown scalar type {v:?}"))?;
            }
            "--preset" => {
                let v = value("--preset")?;
                o.preset = match v.as_str() {
                    "course" => Preset::Course,
                    "ahrs" => Preset::Ahrs,
                    "complementary" => Preset::Complementary,
                    _ => return Err(format!("unknown preset {v:?}")),
                };
            }
            "--frame" => {
                let v = value("--frame")?;
                o.frame = match v.as_str() {
                    "ned" => Frame::Ned,
                    "enu" => Frame::Enu,
                    _ => return Err(format!("unknown frame {v:?}")),
                };
            }
            "--max-gap" => {
                let v = value("--max-gap")?;
                let g: f64 = v
                    .parse()
                    .map_err(|_| format!("--max-gap: not a number: {v:?}"))?;
                if !(g > 0.0 && g.is_finite()) {
                    return Err("--max-gap must be positive".into());
                }
                o.max_gap = Some(g);
            }
            "--no-mag" => o.no_mag = true,
            "--euler" => o.euler = true,
            "--out" => out = Some(value("--out")?),
            "-h" | "--help" => return Err(String::new()),
            s if s.starts_with('-') && s != "-" => return Err(format!("unknown option {s:?}")),
            s => {
                if file.replace(s.to_string()).is_some() {
                    return Err("more than one input file".into());
                }
            }
        }
    }
    let file = file.ok_or("no input file")?;
    Ok((o, file, out))
}

/// Opens a file (or `-` for stdin), decompressing gzip when it starts with the gzip magic.
fn open_input(path: &str) -> io::Result<Box<dyn BufRead>> {
    let raw: Box<dyn Read> = if path == "-" {
        Box::new(io::stdin())
    } else {
        Box::new(File::open(path)?)
    };
    replay_core::open_reader(raw)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (opts, file, out) = match parse_args(&args) {
        Ok(x) => x,
        Err(e) => {
            if !e.is_empty() {
                eprintln!("replay: {e}");
            }
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    let input = match open_input(&file) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("replay: cannot open {file}: {e}");
            return ExitCode::from(1);
        }
    };
    let output: Box<dyn Write> = match &out {
        None => Box::new(BufWriter::new(io::stdout().lock())),
        Some(p) => match File::create(p) {
            Ok(f) => Box::new(BufWriter::new(f)),
            Err(e) => {
                eprintln!("replay: cannot create {p}: {e}");
                return ExitCode::from(1);
            }
        },
    };
    match run(input, output, &opts) {
        Ok(summary) => {
            eprintln!("replay: {file}: {summary}");
            ExitCode::SUCCESS
        }
        // like other Unix filters: a reader that stops early (`| head`) is not an error
        Err(e) if e.closed_output => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("replay: {file}: {e}");
            ExitCode::from(1)
        }
    }
}
