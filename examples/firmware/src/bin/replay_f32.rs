//! QEMU replay in `f32` (hard float on Cortex-M4F, soft float on M0/M3).
#![no_std]
#![no_main]

type Scalar = f32;
include!("../replay_main.rs");
