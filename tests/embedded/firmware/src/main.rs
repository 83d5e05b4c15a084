//! Cortex-M4F firmware for QEMU's `mps2-an386`: runs every loop-core case,
//! prints its `RESULT` line (compared bit for bit with the host by
//! `run.sh`) and a `FOOT` line with footprint measurements, over
//! semihosting, then exits through semihosting (0 on success, 1 on panic).
//!
//! Measurements per case:
//! - `step_fn`: address of the `#[inline(never)]` function
//!   [`step_of::<C>`], which contains the controller's `step` (inlined into
//!   it or called from it); `run.sh` reads its size from the ELF symbol
//!   table and adds the functions it calls.
//! - `struct_bytes`/`state_bytes`: `size_of` from [`loop_core::Case`].
//! - `stack_bytes`: high-water mark of the stack below the caller's stack
//!   pointer over all 5000 steps of the closed loop, by stack painting.
//! - `ticks`: SysTick (core clock) ticks spent in the steps, which are
//!   instruction counts only when QEMU runs with `-icount` (then virtual
//!   time advances a fixed amount per instruction); the `CALIB` line gives
//!   the ticks of a loop of known instruction count to convert them.

#![no_std]
#![no_main]

use core::mem::size_of;

use cortex_m::peripheral::{SCB, SYST, scb::FpuAccessMode, syst::SystClkSource};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use loop_core::{
    Case, STEPS, Supervision, Visit, VisitRetune, for_each_case, for_each_retune_case, result_line,
    run, run_retuned,
};
use smc_core::{Controller, Measurement, Output, Reference};

/// Every controller's step, behind a call boundary of its own so that its
/// code size can be read from the symbol table and its calls counted.
#[inline(never)]
fn step_of<C: Controller<f32>>(c: &mut C, r: &Reference<f32>, m: &Measurement<f32>) -> Output<f32> {
    c.step(r, m)
}

/// A live re-tune (`retune(c, i)`), behind a call boundary of its own as
/// [`step_of`] is: its size with the functions it calls is the re-tune's
/// code, its ticks the re-tune's instructions.
#[inline(never)]
fn retune_of<C, F: Fn(&mut C, usize) -> bool>(c: &mut C, i: usize, retune: &F) -> bool {
    retune(c, i)
}

/// SysTick is a 24-bit down counter.
const SYST_MASK: u32 = 0x00ff_ffff;

#[inline(always)]
fn ticks_between(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & SYST_MASK
}

/// `reset`, `dt` and `u_max` of a measuring wrapper: those of its
/// `inner` controller.
macro_rules! forward_to_inner {
    () => {
        fn reset(&mut self) {
            self.inner.reset()
        }
        fn dt(&self) -> f32 {
            self.inner.dt()
        }
        fn u_max(&self) -> f32 {
            self.inner.u_max()
        }
    };
}

/// Times each step with SysTick. The counter wraps every 2^24 ticks; one
/// step is far shorter, so the difference of two reads is exact.
struct Timed<C> {
    inner: C,
    ticks: u64,
    min: u32,
    max: u32,
}

impl<C: Controller<f32>> Controller<f32> for Timed<C> {
    // Not inlined into the loop, so that the compiler cannot schedule plant
    // arithmetic between the two timer reads.
    #[inline(never)]
    fn step(&mut self, r: &Reference<f32>, m: &Measurement<f32>) -> Output<f32> {
        let t0 = SYST::get_current();
        let out = step_of(&mut self.inner, r, m);
        let t1 = SYST::get_current();
        let dt = ticks_between(t0, t1);
        self.ticks += u64::from(dt);
        self.min = self.min.min(dt);
        self.max = self.max.max(dt);
        out
    }
    forward_to_inner!();
}

impl<C: Supervision> Supervision for Timed<C> {
    fn supervision(&self) -> Option<(Option<smc_core::SensorFault>, u32)> {
        self.inner.supervision()
    }
}

/// Two back-to-back timer reads: the ticks of the read itself, subtracted
/// from each [`Timed`] interval, which then counts what runs between its
/// reads (the call of `step_of`, its body and its return).
#[inline(never)]
fn empty_interval() -> u32 {
    let t0 = SYST::get_current();
    let t1 = SYST::get_current();
    ticks_between(t0, t1)
}

/// Bytes painted below the stack pointer before each step.
const PAINT_BYTES: usize = 4096;
const PAINT: u32 = 0xa5c3_5a3c;

/// Measures the stack one `step_of` call uses: paints the region below the
/// current stack pointer, steps, and finds the lowest word overwritten.
/// The step runs in that region, as would any call from here.
struct StackProbe<C> {
    inner: C,
    max_used: usize,
}

impl<C: Controller<f32>> Controller<f32> for StackProbe<C> {
    #[inline(never)]
    fn step(&mut self, r: &Reference<f32>, m: &Measurement<f32>) -> Output<f32> {
        let sp = cortex_m::register::msp::read() as usize;
        let bottom = sp - PAINT_BYTES;
        // SAFETY: [bottom, sp) is free stack below this function's frame:
        // nothing lives there (no interrupt is enabled in this firmware,
        // and the only call below is `step_of`, which runs after the
        // painting). 4 KiB stays far above .bss (the stack starts at the top
        // of a 4 MiB RAM). Volatile, so the writes are not elided.
        for a in (bottom..sp).step_by(4) {
            unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        }
        let out = step_of(&mut self.inner, r, m);
        let mut lowest = sp;
        for a in (bottom..sp).step_by(4) {
            // SAFETY: the same words as above, now read back.
            if unsafe { core::ptr::read_volatile(a as *const u32) } != PAINT {
                lowest = a;
                break;
            }
        }
        self.max_used = self.max_used.max(sp - lowest);
        out
    }
    forward_to_inner!();
}

impl<C: Supervision> Supervision for StackProbe<C> {
    fn supervision(&self) -> Option<(Option<smc_core::SensorFault>, u32)> {
        self.inner.supervision()
    }
}

/// Executes exactly `2 n` instructions in its loop (`subs`, `bne`).
#[inline(never)]
fn known_loop(n: u32) {
    // SAFETY: a register-only countdown loop; touches no memory or flags
    // that Rust relies on (flags are declared clobbered by default).
    unsafe {
        core::arch::asm!("1:", "subs {0}, {0}, #1", "bne 1b", inout(reg) n => _, options(nomem, nostack));
    }
}

fn time_known_loop(n: u32) -> u32 {
    let t0 = SYST::get_current();
    known_loop(n);
    ticks_between(t0, SYST::get_current())
}

struct Firmware;

impl Visit for Firmware {
    fn visit<C: Controller<f32> + Supervision>(&mut self, case: &Case, ctrl: C) {
        // Result and timing from one closed-loop run.
        let mut timed = Timed {
            inner: ctrl,
            ticks: 0,
            min: u32::MAX,
            max: 0,
        };
        timed.inner.reset();
        let result = run(&mut timed, case.count_fault);
        hprintln!("{}", result_line(case.name, &result).as_str());

        // Stack from a second, identical run (checked to agree).
        let mut probe = StackProbe {
            inner: timed.inner,
            max_used: 0,
        };
        probe.inner.reset();
        let again = run(&mut probe, case.count_fault);
        if again != result {
            hprintln!(
                "ERROR {} second run differs: {:?} vs {:?}",
                case.name,
                again,
                result
            );
            debug::exit(debug::EXIT_FAILURE);
        }

        let step_fn = step_of::<C> as fn(&mut C, &Reference<f32>, &Measurement<f32>) -> Output<f32>;
        let state = match case.state_bytes {
            Some(b) => b as i64,
            None => -1,
        };
        hprintln!(
            "FOOT {} step_fn={:#010x} struct_bytes={} state_bytes={} stack_bytes={} step_ticks={} min_ticks={} max_ticks={} steps={}",
            case.name,
            step_fn as usize & !1, // clear the Thumb bit: the symbol's address
            case.struct_bytes,
            state,
            probe.max_used,
            timed.ticks,
            timed.min,
            timed.max,
            STEPS
        );
    }
}

impl VisitRetune for Firmware {
    /// The closed loop with its re-tunes: the `RESULT` line, and a `FOOT`
    /// line whose function is [`retune_of`] and whose ticks and stack are
    /// those of the re-tune calls (`steps` = the number of re-tunes).
    fn visit_retune<C: Controller<f32>, F: Fn(&mut C, usize) -> bool>(
        &mut self,
        case: &Case,
        mut ctrl: C,
        retune: F,
    ) {
        let (mut ticks, mut min, mut max, mut calls, mut stack) = (0u64, u32::MAX, 0u32, 0u32, 0);
        let result = run_retuned(&mut ctrl, |c, i| {
            let sp = cortex_m::register::msp::read() as usize;
            let bottom = sp - PAINT_BYTES;
            // SAFETY: as in `StackProbe::step`: free stack below this
            // frame, nothing else runs (no interrupt is enabled).
            for a in (bottom..sp).step_by(4) {
                unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
            }
            let t0 = SYST::get_current();
            let ok = retune_of(c, i, &retune);
            let dt = ticks_between(t0, SYST::get_current());
            let mut lowest = sp;
            for a in (bottom..sp).step_by(4) {
                // SAFETY: the same words as above, now read back.
                if unsafe { core::ptr::read_volatile(a as *const u32) } != PAINT {
                    lowest = a;
                    break;
                }
            }
            stack = stack.max(sp - lowest);
            ticks += u64::from(dt);
            min = min.min(dt);
            max = max.max(dt);
            calls += 1;
            ok
        });
        hprintln!("{}", result_line(case.name, &result).as_str());
        let retune_fn = retune_of::<C, F> as fn(&mut C, usize, &F) -> bool;
        hprintln!(
            "FOOT {} step_fn={:#010x} struct_bytes={} state_bytes={} stack_bytes={} step_ticks={} min_ticks={} max_ticks={} steps={}",
            case.name,
            retune_fn as usize & !1,
            case.struct_bytes,
            case.state_bytes.map_or(-1, |b| b as i64),
            stack,
            ticks,
            min,
            max,
            calls
        );
    }
}

#[entry]
fn main() -> ! {
    let mut p = match cortex_m::Peripherals::take() {
        Some(p) => p,
        None => panic!("peripherals taken twice"),
    };

    // cortex-m-rt's reset handler enables CP10/CP11 for -eabihf targets;
    // check it, and that the FPU runs IEEE mode (FZ, DN clear, round to
    // nearest), which the bit-for-bit comparison with the host relies on.
    let fpu = SCB::fpu_access_mode();
    let fpscr = cortex_m::register::fpscr::read().bits();
    hprintln!(
        "INFO fpu={} fpscr={:#010x} flush_to_zero={} default_nan={} rmode={}",
        match fpu {
            FpuAccessMode::Enabled => "enabled",
            FpuAccessMode::Privileged => "privileged",
            FpuAccessMode::Disabled => "disabled",
        },
        fpscr,
        (fpscr >> 24) & 1,
        (fpscr >> 25) & 1,
        (fpscr >> 22) & 3
    );
    if !matches!(fpu, FpuAccessMode::Enabled) {
        panic!("FPU not enabled");
    }

    p.SYST.disable_interrupt();
    p.SYST.set_clock_source(SystClkSource::Core);
    p.SYST.set_reload(SYST_MASK);
    p.SYST.clear_current();
    p.SYST.enable_counter();

    // Calibration: two known loops; their difference is exactly 2 * 200_000
    // instructions, free of call overhead.
    let short = time_known_loop(100_000);
    let long = time_known_loop(300_000);
    let mut empty: u64 = 0;
    for _ in 0..STEPS {
        empty += u64::from(empty_interval());
    }
    hprintln!(
        "CALIB known_insns=400000 known_ticks={} empty_interval_ticks={} intervals={} sizeof_output={}",
        long.wrapping_sub(short),
        empty,
        STEPS,
        size_of::<Output<f32>>()
    );

    for_each_case(&mut Firmware);
    for_each_retune_case(&mut Firmware);

    hprintln!("DONE");
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("PANIC {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
