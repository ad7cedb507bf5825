//! The smallest firmware that runs a controller: what a bench firmware links for it.
//!
//! The same settings and step as the test image, with nothing else: the sample is read from a
//! block of RAM (where a DMA from the ADCs would put it) and the commands are written to one
//! word (where a GPIO port would be), in a loop. With the feature `iterative` or `on-demand`
//! it holds that controller alone (its concrete type); with neither, both behind
//! [`AnyController`], as the C interface and the test image hold them. Built only to measure
//! what the controller costs in flash and RAM (`firmware/measure`); it never ends, so it is
//! not run.
#![no_std]
#![no_main]

#[path = "controller.rs"]
#[allow(dead_code)] // the command-line settings, which this image does not take
mod controller;

use core::ptr::{addr_of, addr_of_mut};

use cortex_m_rt::entry;
#[allow(unused_imports)]
use flpec_control::{
    AnyController, Commands, Controller, ControllerKind, IterativeController, PulsePauseController,
    Sample, Settings,
};

#[cfg(all(feature = "iterative", feature = "on-demand"))]
compile_error!("one controller per minimal image: the `iterative` or the `on-demand` feature");

#[cfg(feature = "iterative")]
type Held = IterativeController;
#[cfg(feature = "on-demand")]
type Held = PulsePauseController;
#[cfg(not(any(feature = "iterative", feature = "on-demand")))]
type Held = AnyController;

/// The controller with its built-in scenario's settings.
fn build() -> Option<Held> {
    #[cfg(feature = "iterative")]
    return match controller::defaults(ControllerKind::Iterative) {
        Settings::Iterative {
            config,
            supply_pressure_source,
        } => IterativeController::new(config)
            .ok()
            .map(|c| c.with_supply_pressure_source(supply_pressure_source)),
        Settings::OnDemand(_) => None,
    };
    #[cfg(feature = "on-demand")]
    return match controller::defaults(ControllerKind::OnDemand) {
        Settings::OnDemand(config) => PulsePauseController::new(config).ok(),
        Settings::Iterative { .. } => None,
    };
    #[cfg(not(any(feature = "iterative", feature = "on-demand")))]
    return controller::defaults(ControllerKind::Iterative)
        .controller()
        .ok();
}

/// The sample as the ADCs leave it: `t_s, pc_pa, pe_pa, pp_pa, ps_pa`.
static mut ADC: [f64; 5] = [0.0; 5];
/// The actuator outputs: bit 0 injector, bit 1 exhaust, bit 2 spark.
static mut OUTPUTS: u32 = 0;

/// As in the test image (main.rs).
#[no_mangle]
#[inline(never)]
pub fn flpec_firmware_step(controller: &mut Held, sample: &Sample) -> Commands {
    let commands = controller.on_sample(sample).commands;
    while controller.take_completed_cycle().is_some() {}
    commands
}

#[entry]
fn main() -> ! {
    let Some(mut controller) = build() else {
        loop {
            cortex_m::asm::wfi();
        }
    };
    loop {
        // Safety: single-threaded; volatile so that the loop is not optimised away.
        let v = unsafe { addr_of!(ADC).read_volatile() };
        let sample = Sample {
            t_s: v[0],
            pc_pa: v[1],
            pe_pa: v[2],
            pp_pa: v[3],
            ps_pa: v[4],
        };
        let c = flpec_firmware_step(&mut controller, &sample);
        let bits =
            u32::from(c.injector_open) | u32::from(c.exhaust_open) << 1 | u32::from(c.spark) << 2;
        // Safety: as above.
        unsafe { addr_of_mut!(OUTPUTS).write_volatile(bits) };
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
