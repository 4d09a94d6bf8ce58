//! NUCLEO-F411RE + BNO055: the library's `Ahrs` in `f32` at a fixed rate, yaw/pitch/roll over
//! USART2 (the ST-Link virtual COM port, 115 200 baud).
//!
//! Wiring (Arduino header of the Nucleo): BNO055 SCL → D15 (PB8), SDA → D14 (PB9), VIN → 3V3,
//! GND → GND, ADR low (I2C address 0x28). The BNO055 runs in AMG mode: raw accelerometer,
//! magnetometer and gyroscope, its own fusion off. `Ahrs` takes the readings raw: its
//! configuration holds the known calibrations of `board_config` (applied in the sensor frame),
//! the mounting rotation into the board's FRD axes, and the online magnetometer calibration
//! (hard and soft iron learnt while the board turns; the raw BNO055 magnetometer needs it).
//!
//! I2C errors do not halt the board: a failed read skips the sample (the next accepted sample
//! integrates the whole time since the last one, up to `max_dt`), and after
//! `REINIT_AFTER_ERRORS` consecutive failures the BNO055 is initialised again.
//!
//! Build: `cargo build --release --target thumbv7em-none-eabihf --features board --bin board`;
//! flash: `probe-rs run --chip STM32F411RETx target/thumbv7em-none-eabihf/release/board`.
#![no_std]
#![no_main]

#[path = "../board_config.rs"]
mod board_config;

use attitude::ahrs::{Ahrs, AhrsConfig};
use bno055::{BNO055OperationMode, Bno055};
use board_config as cfg;
use core::fmt::Write;
use core::panic::PanicInfo;
use cortex_m_rt::entry;
use stm32f4xx_hal::{i2c::I2c, pac, prelude::*, rcc};

/// Initialises the BNO055 and puts it in AMG mode (raw accelerometer, magnetometer, gyroscope),
/// retrying every 500 ms until both succeed (a macro: the HAL's I2C and delay types are long).
macro_rules! start_sensor {
    ($imu:expr, $delay:expr, $tx:expr) => {
        loop {
            if $imu.init(&mut $delay).is_ok()
                && $imu.set_mode(BNO055OperationMode::AMG, &mut $delay).is_ok()
            {
                break;
            }
            let _ = writeln!(
                $tx,
                "# BNO055 not found at 0x28 or not answering, retrying\r"
            );
            $delay.delay_ms(500);
        }
    };
}

#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    // No debugger attached: stop here (a watchdog could reset instead).
    loop {
        cortex_m::asm::wfi();
    }
}

fn v3(v: mint::Vector3<f32>) -> [f32; 3] {
    [v.x, v.y, v.z]
}

#[entry]
fn main() -> ! {
    let dp = pac::Peripherals::take().unwrap();
    // 16 MHz internal oscillator, PLL to 100 MHz (the F411's maximum).
    let mut rcc = dp.RCC.freeze(rcc::Config::hsi().sysclk(100.MHz()));
    let gpioa = dp.GPIOA.split(&mut rcc);
    let gpiob = dp.GPIOB.split(&mut rcc);

    let mut tx = dp.USART2.tx(gpioa.pa2, 115_200.bps(), &mut rcc).unwrap();
    let i2c = I2c::new(
        dp.I2C1,
        (gpiob.pb8, gpiob.pb9),
        stm32f4xx_hal::i2c::Mode::standard(400.kHz()),
        &mut rcc,
    );
    let mut delay = dp.TIM5.delay_us(&mut rcc);

    let mut imu = Bno055::new(i2c);
    start_sensor!(imu, delay, tx);
    let _ = writeln!(
        tx,
        "# attitude board: BNO055 AMG mode, {} Hz, Ahrs f32\r",
        cfg::LOOP_HZ
    );
    let _ = writeln!(tx, "# yaw_deg,pitch_deg,roll_deg\r");

    let mut config = AhrsConfig::default();
    config.gravity = 9.81; // the BNO055's accelerometer reads m/s²
    config.mounting = Some(cfg::BODY_FROM_SENSOR.map(|r| r.map(f64::from)));
    // the known calibrations (R_mis folded into the magnetometer's), and the online one for
    // the hard and soft iron the known one does not hold
    config.acc_calibration = Some(cfg::known_calibration(&cfg::ACC_CAL, &cfg::IDENTITY));
    config.mag_calibration = Some(cfg::known_calibration(&cfg::MAG_CAL, &cfg::MISALIGNMENT));
    config.mag_online_calibration = true;
    // `AhrsConfig::default()` is valid for f32 (tested on the host)
    let Ok(mut ahrs) = Ahrs::<f32>::new(&config) else {
        let _ = writeln!(tx, "# invalid filter configuration\r");
        loop {
            cortex_m::asm::wfi();
        }
    };
    let period = 1.0 / cfg::LOOP_HZ as f32;
    let mut timer = dp.TIM2.counter_hz(&mut rcc);
    let _ = timer.start(cfg::LOOP_HZ.Hz());
    let mut errors = 0u32;
    let mut consecutive = 0u32;
    // time since the last sample the filter accepted
    let mut dt = 0.0f32;
    loop {
        // Fixed rate: wait for the next period.
        while timer.wait().is_err() {}
        dt += period;
        let (Ok(a), Ok(m), Ok(g)) = (imu.accel_data(), imu.mag_data(), imu.gyro_data()) else {
            errors += 1;
            consecutive += 1;
            if consecutive >= REINIT_AFTER_ERRORS {
                let _ = writeln!(tx, "# {consecutive} failed reads: restarting the BNO055\r");
                imu = Bno055::new(imu.destroy());
                start_sensor!(imu, delay, tx);
                consecutive = 0;
            }
            continue;
        };
        consecutive = 0;
        let (acc, mag) = (v3(a), v3(m));
        let gyr = v3(g).map(|x| x.to_radians());
        let gyr = [
            gyr[0] - cfg::GYRO_BIAS[0],
            gyr[1] - cfg::GYRO_BIAS[1],
            gyr[2] - cfg::GYRO_BIAS[2],
        ];
        match ahrs.update(gyr, acc, Some(mag), dt) {
            Ok(_) => dt = 0.0,
            Err(_) => {
                errors += 1;
                // a gap beyond max_dt cannot be integrated: start counting afresh
                if dt > config.max_dt as f32 {
                    dt = 0.0;
                }
            }
        }
        let e = ahrs.euler();
        let _ = writeln!(
            tx,
            "{:.2},{:.2},{:.2}\r",
            e.yaw.to_degrees(),
            e.pitch.to_degrees(),
            e.roll.to_degrees()
        );
        if errors > 0 && errors % 100 == 0 {
            let _ = writeln!(tx, "# {errors} failed reads or rejected samples\r");
        }
    }
}

/// Consecutive failed reads after which the BNO055 is initialised again.
const REINIT_AFTER_ERRORS: u32 = 10;
