// Shared body of the replay binaries (`src/bin/replay_*.rs` include it with `include!`, one scalar
// type per binary); not a module of the library.
use attitude_firmware::csv::LineReader;
use attitude_firmware::filter::default_filter;
use attitude_firmware::replay::{run, ReplayError};
use attitude_firmware::host::{eprint, exit, BufWriter, File};

/// Input and output, relative to QEMU's working directory (replay.sh sets it up).
const INPUT: &str = "input.csv";
const OUTPUT: &str = "output.csv";

fn replay() -> bool {
    let Some(inp) = File::open_read(INPUT) else {
        eprint(format_args!("replay: cannot open {INPUT}\n"));
        return false;
    };
    let Some(outf) = File::create(OUTPUT) else {
        eprint(format_args!("replay: cannot create {OUTPUT}\n"));
        return false;
    };
    let mut reader: LineReader<File, 4096> = LineReader::new(inp);
    let mut out: BufWriter<File, 2048> = BufWriter::new(outf);
    let Ok(mut filter) = default_filter::<Scalar>() else {
        eprint(format_args!("replay: invalid filter configuration\n"));
        return false;
    };
    match run::<Scalar, _, _, _, 4096>(&mut reader, &mut filter, &mut out) {
        Ok(s) => {
            if !out.flush() {
                eprint(format_args!("replay: write error\n"));
                return false;
            }
            eprint(format_args!(
                "replay ({}): {} rows, {} updates accepted, {} samples rejected ({}D)\n",
                <Scalar as attitude::Real>::NAME,
                s.rows,
                s.accepted,
                s.rejected,
                if s.used_mag { 9 } else { 6 }
            ));
            true
        }
        Err(ReplayError::Csv(e)) => {
            eprint(format_args!("replay: {e:?}\n"));
            false
        }
        Err(ReplayError::Write) => {
            eprint(format_args!("replay: write error\n"));
            false
        }
    }
}

#[cfg(target_arch = "arm")]
#[cortex_m_rt::entry]
fn main() -> ! {
    exit(replay())
}

/// Entered from the MIPS start-up code (`uhi.rs`).
#[cfg(target_arch = "mips")]
#[no_mangle]
pub extern "C" fn attitude_mips_main() -> ! {
    exit(replay())
}
