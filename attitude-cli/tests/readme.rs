//! The README cannot go stale: its accuracy table's "ours" cells are what `attitude study`
//! computes (`Ahrs` in f32 on the shipped BROAD trials), its peer cells are
//! `tests/data/broad/peer_results.json`, and its `Ahrs` example is the code below.

use attitude_cli::study::{ahrs_on_broad, SHIPPED_BROAD};
use std::path::Path;

const README: &str = include_str!("../../README.md");
const THIS_FILE: &str = include_str!("readme.rs");

/// The rows of the README's accuracy table, by trial number: the cells after the trial name.
fn accuracy_table() -> Vec<(String, Vec<String>)> {
    let start = README
        .find("| trial | ours 9D total")
        .expect("the README has the accuracy table");
    README[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cells: Vec<String> = l
                .trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect();
            let trial = cells[0].split(' ').next().unwrap_or_default().to_string();
            (trial, cells[1..].to_vec())
        })
        .collect()
}

#[test]
fn accuracy_table_is_the_study_output() {
    let rows = ahrs_on_broad(Path::new(SHIPPED_BROAD)).unwrap();
    let table = accuracy_table();
    assert_eq!(table.len(), 3);
    for (trial, cells) in &table {
        let ours = rows
            .iter()
            .find(|r| r.scalar == "f32" && r.data.starts_with(trial.as_str()))
            .unwrap_or_else(|| panic!("the study has no f32 row for trial {trial}"));
        let expected = [
            ours.nine_d[0],
            ours.nine_d[1],
            ours.nine_d[2],
            ours.six_d_inclination,
        ]
        .map(|x| format!("{x:.3}"));
        assert_eq!(
            cells[..4],
            expected,
            "README row {trial} vs the study: update the README's accuracy table from `attitude study`"
        );
    }
}

#[test]
fn peer_cells_are_the_peer_results() {
    let path = format!("{SHIPPED_BROAD}/peer_results.json");
    let peers: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let configs = &peers["configs"];
    for (trial, cells) in accuracy_table() {
        let key = configs["VQF 9D"]
            .as_object()
            .unwrap()
            .keys()
            .find(|k| k.starts_with(&trial))
            .unwrap()
            .clone();
        for (cell, config, metric) in [
            (&cells[4], "VQF 9D", "total"),
            (&cells[5], "VQF 6D", "inclination"),
            (&cells[6], "Fusion 9D (README advanced, gain 0.5)", "total"),
            (
                &cells[7],
                "ahrs Madgwick 9D (gain 0.12 = BROAD TAGP)",
                "total",
            ),
        ] {
            let value = configs[config][&key][metric].as_f64().unwrap();
            // the README rounds each cell to the digits it shows
            let decimals = cell.split('.').nth(1).map_or(0, str::len);
            assert_eq!(*cell, format!("{value:.decimals$}"), "{trial} {config}");
        }
    }
}

/// The README's example, run; its lines must appear in this order in this file.
#[test]
fn readme_example_runs() {
    use attitude::ahrs::{Ahrs, AhrsConfig};

    let mut ahrs = Ahrs::<f32>::new(&AhrsConfig::default()).unwrap();
    // level, at rest, facing magnetic north: gyroscope rad/s, accelerometer m/s² (specific
    // force), magnetometer any unit, dt s
    let (gyr, acc, mag) = ([0.0; 3], [0.0, 0.0, -9.81], [20.0, 0.0, 40.0]);
    for _ in 0..500 {
        ahrs.update(gyr, acc, Some(mag), 0.01).unwrap(); // None: no magnetometer (6D)
    }
    let e = ahrs.euler(); // yaw, pitch, roll (rad) of the body (FRD; see AhrsConfig::mounting)
    println!("{:.1?}", e.to_degrees_f64()); // [yaw, pitch, roll] in degrees

    // the oracle: a level sensor facing north is at zero yaw, pitch and roll
    for angle in [e.yaw, e.pitch, e.roll] {
        assert!(angle.abs() < 1e-5, "{angle}");
    }

    let start = README.find("```rust\n").expect("the README has an example") + 8;
    let end = start + README[start..].find("```").unwrap();
    let mut rest = THIS_FILE;
    for line in README[start..end].lines().filter(|l| !l.trim().is_empty()) {
        let at = rest
            .find(line.trim())
            .unwrap_or_else(|| panic!("README example line not in the test: {line}"));
        rest = &rest[at + line.trim().len()..];
    }
}
