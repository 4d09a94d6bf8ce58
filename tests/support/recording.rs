//! The recordings the tests read, one loader each:
//! - the course reference files copied into `tests/data/course` (CSV, one header line, numbers;
//!   see `tests/data/README.md`);
//! - the BROAD trials in `tests/data/broad` (gzip CSV, BROAD layout, CC BY 4.0);
//! - the BNO055 readings in `../shared/data/bno055`, which carry no license and are not copied:
//!   [`shared_data`] returns `None` where that folder is absent, and the test prints a note.
//!
//! A malformed file is a broken test fixture, so these loaders panic with the file's name and
//! line instead of returning errors.

use attitude::so3::{Euler, Matrix3};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// A path under the crate's `tests/data/`.
pub fn test_data(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(relative)
}

/// A path under `../shared/data/` (beside the repository), or `None` where it does not exist.
pub fn shared_data(relative: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(relative);
    if path.exists() {
        Some(path)
    } else {
        println!("note: {} not found; skipping what needs it", path.display());
        None
    }
}

/// A CSV file with a header line, every field a number.
pub struct Table {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Reads `path` (fields trimmed, blank lines skipped).
    pub fn read(path: &Path) -> Table {
        let text =
            std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = text.lines();
        let names = lines
            .next()
            .unwrap_or_else(|| panic!("{}: empty", path.display()))
            .split(',')
            .map(|n| n.trim().to_string())
            .collect();
        let rows = lines
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, l)| {
                l.split(',')
                    .map(|f| {
                        f.trim()
                            .parse::<f64>()
                            .unwrap_or_else(|e| panic!("{}:{}: {f:?}: {e}", path.display(), i + 2))
                    })
                    .collect()
            })
            .collect();
        Table { names, rows }
    }
    /// A course reference file, `tests/data/course/NAME`.
    pub fn course(name: &str) -> Table {
        Table::read(&test_data(&format!("course/{name}")))
    }
    /// The index of the column `name`.
    pub fn col(&self, name: &str) -> usize {
        self.names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }
    /// Row `row`'s value in column `name`.
    pub fn get(&self, row: usize, name: &str) -> f64 {
        self.rows[row][self.col(name)]
    }
    /// Row `row`'s values in three columns.
    pub fn v3(&self, row: usize, names: [&str; 3]) -> [f64; 3] {
        names.map(|n| self.get(row, n))
    }
}

/// One sample of `C_trajectory_noise*.csv` in f64, gyro converted to rad/s as the course does.
#[derive(Clone, Copy, Debug)]
pub struct CourseSample {
    pub gyro: [f64; 3],
    pub acc: [f64; 3],
    pub mag: [f64; 3],
    /// True yaw, pitch, roll (deg).
    pub truth_deg: [f64; 3],
}

/// The course trajectory `tests/data/course/NAME`.
pub fn course_trajectory(name: &str) -> Vec<CourseSample> {
    let t = Table::course(name);
    (0..t.rows.len())
        .map(|i| CourseSample {
            gyro: t
                .v3(i, ["gyro_x_counts", "gyro_y_counts", "gyro_z_counts"])
                .map(|c| c / 131.068 * std::f64::consts::PI / 180.0),
            acc: t.v3(i, ["acc_x", "acc_y", "acc_z"]),
            mag: t.v3(i, ["mag_x", "mag_y", "mag_z"]),
            truth_deg: t.v3(i, ["yaw_deg", "pitch_deg", "roll_deg"]),
        })
        .collect()
}

/// The true DCM of a trajectory row, from its Euler angles (f64).
pub fn truth_dcm(s: &CourseSample) -> Matrix3<f64> {
    let r = s.truth_deg.map(f64::to_radians);
    Euler::new(r[0], r[1], r[2]).to_dcm()
}

/// The course's Earth field (nT, NED) and its sample step (s).
pub const HE_NT: [f64; 3] = [22770.0, 5329.0, 41510.2];
pub const DT: f64 = 0.02;

/// A BROAD trial: readings, optical truth and the movement flag.
pub struct Broad {
    /// The sample step (s): BROAD records at 286 Hz.
    pub dt: f64,
    /// `[gyr (rad/s), acc (m/s²), mag (µT)]` per sample, sensor frame.
    pub imu: Vec<[f64; 9]>,
    /// The optical reference `q_ES` `[w, x, y, z]` (sensor → ENU).
    pub q: Vec<[f64; 4]>,
    /// Whether the sample belongs to the movement phase.
    pub movement: Vec<bool>,
}

/// The BROAD layout's header.
const BROAD_HEADER: &str =
    "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,qw,qx,qy,qz,movement";

impl Broad {
    /// The shipped trial `tests/data/broad/NAME.csv.gz`.
    pub fn load(name: &str) -> Broad {
        let path = test_data(&format!("broad/{name}.csv.gz"));
        let file = std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut rec = Broad {
            dt: 0.0035,
            imu: vec![],
            q: vec![],
            movement: vec![],
        };
        for (i, line) in BufReader::new(flate2::read::GzDecoder::new(file))
            .lines()
            .enumerate()
        {
            let line = line.unwrap_or_else(|e| panic!("{}:{}: {e}", path.display(), i + 1));
            if i == 0 {
                assert!(line.starts_with(BROAD_HEADER), "{}: header", path.display());
                continue;
            }
            let v: Vec<f64> = line
                .split(',')
                .map(|x| {
                    x.parse()
                        .unwrap_or_else(|e| panic!("{}:{}: {x:?}: {e}", path.display(), i + 1))
                })
                .collect();
            let mut imu = [0.0; 9];
            imu.copy_from_slice(&v[1..10]);
            rec.imu.push(imu);
            rec.q.push([v[10], v[11], v[12], v[13]]);
            rec.movement.push(v[14] == 1.0);
        }
        rec
    }
}
