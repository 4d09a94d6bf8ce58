//! NUCLEO-F411RE + BNO055: the complementary filter in `f32` at a fixed rate, yaw/pitch/roll over
//! USART2 (the ST-Link virtual COM port, 115 200 baud).
//!
//! Wiring (Arduino header of the Nucleo): BNO055 SCL → D15 (PB8), SDA → D14 (PB9), VIN → 3V3,
//! GND → GND, ADR low (I2C address 0x28). The BNO055 runs in AMG mode: raw accelerometer,
//! magnetometer and gyroscope, its own fusion off; every sample goes through the calibration and
//! misalignment constants of `board_config` and then through the library's filter.
//!
//! Build: `cargo build --release --target thumbv7em-none-eabihf --features board --bin board`;
//! flash: `probe-rs run --chip STM32F411RETx target/thumbv7em-none-eabihf/release/board`.
#![no_std]
#![no_main]

#[path = "../board_config.rs"]
mod board_config;

use attitude::filter::Config;
use attitude::so3::Euler;
use attitude_firmware::filter::Filter;
use bno055::{BNO055OperationMode, Bno055};
use board_config as cfg;
use core::fmt::Write;
use core::panic::PanicInfo;
use cortex_m_rt::entry;
use stm32f4xx_hal::{i2c::I2c, pac, prelude::*, rcc};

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
    while imu.init(&mut delay).is_err() {
        let _ = writeln!(tx, "# BNO055 not found at 0x28, retrying\r");
        delay.delay_ms(500);
        imu = Bno055::new(imu.destroy());
    }
    // Raw accelerometer, magnetometer and gyroscope; the chip's own fusion stays off.
    imu.set_mode(BNO055OperationMode::AMG, &mut delay).unwrap();
    let _ = writeln!(
        tx,
        "# attitude board: BNO055 AMG mode, {} Hz, f32\r",
        cfg::LOOP_HZ
    );
    let _ = writeln!(tx, "# yaw_deg,pitch_deg,roll_deg\r");

    let config = Config::<f32> {
        misalignment: cfg::misalignment(),
        ..Config::default()
    };
    let mut filter = Filter::new(config).unwrap();
    let dt = 1.0 / cfg::LOOP_HZ as f32;
    let mut timer = dp.TIM2.counter_hz(&mut rcc);
    timer.start(cfg::LOOP_HZ.Hz()).unwrap();
    let mut errors = 0u32;
    loop {
        // Fixed rate: wait for the next period.
        while timer.wait().is_err() {}
        let (Ok(a), Ok(m), Ok(g)) = (imu.accel_data(), imu.mag_data(), imu.gyro_data()) else {
            errors += 1;
            continue;
        };
        let acc = cfg::calibrate(&cfg::ACC_CAL, v3(a));
        let mag = cfg::calibrate(&cfg::MAG_CAL, v3(m));
        let gyr = v3(g).map(|x| x.to_radians());
        let gyr = cfg::to_body(&[
            gyr[0] - cfg::GYRO_BIAS[0],
            gyr[1] - cfg::GYRO_BIAS[1],
            gyr[2] - cfg::GYRO_BIAS[2],
        ]);
        let (acc, mag) = (cfg::to_body(&acc), cfg::to_body(&mag));
        if filter.update(gyr, acc, Some(mag), dt).is_err() {
            errors += 1;
        }
        if let Ok(e) = Euler::from_dcm(filter.dcm()) {
            let _ = writeln!(
                tx,
                "{:.2},{:.2},{:.2}\r",
                e.yaw.to_degrees(),
                e.pitch.to_degrees(),
                e.roll.to_degrees()
            );
        }
        if errors > 0 && errors % 100 == 0 {
            let _ = writeln!(tx, "# {errors} rejected samples\r");
        }
    }
}
