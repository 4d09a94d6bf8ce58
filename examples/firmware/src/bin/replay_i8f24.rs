//! QEMU replay in I8F24 fixed point (for FPU-less cores).
#![no_std]
#![no_main]

type Scalar = attitude::scalar::I8F24;
include!("../replay_main.rs");
