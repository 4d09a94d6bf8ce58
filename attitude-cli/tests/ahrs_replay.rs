//! `attitude replay`'s BROAD path (`attitude_cli::replay`) on trial 16 of
//! `tests/data/broad`: with the default preset (`Ahrs`) it reports the BROAD metrics of the 9D
//! run and of a 6D run alongside, and its `--frame enu` output scored again by the library metric
//! gives the same figures (1e-6°: the output is written with 9 decimals).

use attitude::broad::BroadAccumulator;
use attitude_cli::recording::open_reader;
use attitude_cli::replay::*;
use std::io::{BufRead, BufReader};

#[test]
fn replay_reports_broad_metrics() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/data/broad/16_undisturbed_fast_translation_B.csv.gz"
    );
    let opts = Options {
        scalar: ScalarKind::F32,
        frame: Frame::Enu,
        ..Options::default()
    };
    assert_eq!(opts.preset, Preset::Ahrs);
    let mut out = Vec::new();
    let input = open_reader(std::fs::File::open(path).unwrap()).unwrap();
    let s = run(input, &mut out, &opts).unwrap();
    let b = s.broad.expect("no BROAD metrics");
    println!("{s}");
    assert_eq!(s.rejected.total(), 0);
    // VQF's figures on this trial (tests/data/broad/peer_results.json): 0.7425 total, 0.5395 incl.
    assert!(
        b.run[0] <= 0.7425 && b.run[2] <= 0.5395 && b.six_d[2] <= 0.5395,
        "{b:?}"
    );

    // score the written estimate again
    let truth = BufReader::new(flate2::read::GzDecoder::new(
        std::fs::File::open(path).unwrap(),
    ));
    let mut acc = BroadAccumulator::default();
    let est = String::from_utf8(out).unwrap();
    for (e, t) in est.lines().skip(1).zip(truth.lines().skip(1)) {
        let e: Vec<f64> = e.split(',').map(|x| x.parse().unwrap()).collect();
        let t: Vec<f64> = t.unwrap().split(',').map(|x| x.parse().unwrap()).collect();
        if t[14] == 1.0 {
            acc.push([e[1], e[2], e[3], e[4]], [t[10], t[11], t[12], t[13]]);
        }
    }
    let r = acc.rmse_deg();
    for (x, y) in [
        (r.total, b.run[0]),
        (r.heading, b.run[1]),
        (r.inclination, b.run[2]),
    ] {
        assert!((x - y).abs() < 1e-6, "{x} vs {y}");
    }
}
