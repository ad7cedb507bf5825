//! What the firmware measures about its own sample step: time from the SysTick counter and
//! stack depth from a painted stack.
//!
//! Under QEMU with `-icount shift=0` the emulated clock advances exactly 1 ns per executed
//! instruction, so SysTick (clocked by the board's 25 MHz system clock) counts one tick per
//! 40 instructions: a tick count is an instruction count, to 40 instructions for one sample
//! and far better averaged over a stream. [`instructions_per_tick`] measures the ratio with a
//! loop of known length rather than assume it. On a real part the same counter gives cycles.

use core::arch::asm;

/// SysTick's registers (Armv7-M ARM B3.3).
const SYST_CSR: *mut u32 = 0xE000_E010 as *mut u32;
const SYST_RVR: *mut u32 = 0xE000_E014 as *mut u32;
const SYST_CVR: *mut u32 = 0xE000_E018 as *mut u32;
/// SysTick counts down over 24 bits.
const SYST_MASK: u32 = 0x00FF_FFFF;

/// Starts SysTick free-running on the processor clock, no interrupt.
pub fn start_counter() {
    // Safety: the SysTick registers exist on every Armv7-M core; nothing else uses SysTick.
    unsafe {
        SYST_RVR.write_volatile(SYST_MASK);
        SYST_CVR.write_volatile(0);
        // ENABLE | CLKSOURCE (processor clock), TICKINT clear.
        SYST_CSR.write_volatile(0b101);
    }
}

/// The counter now (it counts down).
#[inline(always)]
pub fn now() -> u32 {
    // Safety: a read of SysTick's current value register.
    unsafe { SYST_CVR.read_volatile() }
}

/// Ticks from `earlier` to `later` (`now()` readings less than 2^24 ticks apart).
#[inline(always)]
pub fn elapsed(earlier: u32, later: u32) -> u32 {
    earlier.wrapping_sub(later) & SYST_MASK
}

/// Instructions per SysTick tick, measured on a loop of 2 instructions per turn: `(ticks
/// for 2 n instructions, n)`, for the caller to divide.
pub fn instructions_per_tick() -> (u32, u32) {
    const TURNS: u32 = 1 << 20;
    let t0 = now();
    // Safety: a counted loop on a scratch register.
    unsafe {
        asm!("1:", "subs {n}, {n}, #1", "bne 1b", n = inout(reg) TURNS => _, options(nomem, nostack));
    }
    let t1 = now();
    (elapsed(t0, t1), 2 * TURNS)
}

/// The word painted below the stack pointer.
const PAINT: u32 = 0xCCCC_CCCC;
/// How far below the caller's stack pointer [`paint_stack`] paints \[bytes\].
pub const PAINT_DEPTH_BYTES: usize = 8 * 1024;

/// The stack pointer.
#[inline(always)]
pub fn stack_pointer() -> usize {
    let sp: usize;
    // Safety: reads SP.
    unsafe { asm!("mov {}, sp", out(reg) sp, options(nomem, nostack, preserves_flags)) };
    sp
}

/// Paints [`PAINT_DEPTH_BYTES`] below this function's own frame with [`PAINT`]; returns the
/// lowest painted address. A call made afterwards from the caller dirties the paint as deep
/// as it goes.
#[inline(never)]
pub fn paint_stack() -> usize {
    let top = (stack_pointer() - 64) & !3;
    let bottom = top - PAINT_DEPTH_BYTES;
    let mut p = bottom;
    while p < top {
        // Safety: the region lies in RAM below the live stack (the stack has 4 MiB on the
        // board model; memory.x) and nothing lives there.
        unsafe { (p as *mut u32).write_volatile(PAINT) };
        p += 4;
    }
    bottom
}

/// The lowest address above `bottom` whose paint was overwritten since [`paint_stack`]
/// (scanning up from `bottom`); `None` if the paint is intact.
pub fn lowest_dirty(bottom: usize) -> Option<usize> {
    let mut p = bottom;
    while p < bottom + PAINT_DEPTH_BYTES - 64 {
        // Safety: the region painted by paint_stack.
        if unsafe { (p as *const u32).read_volatile() } != PAINT {
            return Some(p);
        }
        p += 4;
    }
    None
}
