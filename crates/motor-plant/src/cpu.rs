//! What the scalar closed loop does about the x86-64 processor it runs on:
//! it is compiled a second time for x86-64-v3 and that copy is chosen at
//! run time where the processor has it (see "The VEX encoding"), and a guard
//! clears the upper halves of the vector registers before every block of
//! samples ([`clear_upper_state`]).
//!
//! # The VEX encoding
//!
//! The loop is scalar `f64` arithmetic with more live values than the
//! baseline's 16 vector registers hold. In the SSE encoding of the x86-64
//! baseline an arithmetic instruction overwrites one of its operands, so
//! the compiler copies every value it still needs before using it (`movapd`
//! register to register) and spills more of them to the stack; the VEX
//! encoding of AVX names a separate destination. The same loop compiled
//! with the features of x86-64-v3 (AVX2, FMA, BMI) takes 253 instructions
//! per sample instead of 300 for the PRRL 2-SMC on the nominal plant
//! (callgrind, BENCHMARKS.md, "VEX encoding"). The results are the same, bit
//! for bit: Rust rounds every operation as written whatever the target
//! features (it never fuses a product and a sum into an FMA on its own, and
//! `powf`, `tanh`, `exp_m1` are the same library calls), and
//! `tests/sim_checksum.rs` checks every buffer of a set of scenarios. pulp
//! detects the features at run time (once per process, cached) and its
//! safe `vectorize` compiles the loop for them; a processor without them
//! runs the baseline copy. Only x86-64-v3 is compiled, not v4 (AVX-512):
//! the loop needs the encoding, not wider vectors, and a third copy of
//! every loop would grow the build for a gain (16 more registers) we could
//! not measure here.
//!
//! # The upper halves
//!
//! The loop is scalar `f64` code in the SSE encoding of the x86-64
//! baseline. On the Intel cores we measure on, an SSE instruction that
//! writes a register whose upper half (bits 128 and up) holds a value from
//! earlier 256- or 512-bit code takes a dependency on that old value, so
//! that instructions that are independent in the program wait for each
//! other. Nothing in the loop writes the upper halves, but something else
//! in the process, or the virtual machine's save and restore of the
//! registers, can leave them written, and then nothing clears them: the
//! library functions the loop calls use other registers or VEX
//! instructions that leave the state as it is. The same binary then runs
//! the closed loop 1.6x slower (118.6 against 72.1 ns per step at the
//! designed `alpha = 1/2`, 157 against 95 at `alpha = 0.7`, on the
//! Intel machine of BENCHMARKS.md, "Upper register state"), for as long as the state stays
//! dirty: seconds to minutes. `vzeroupper`, an AVX instruction, clears
//! the state; issued before every block of 64 samples, it costs a few
//! cycles per block and bounds the slow stretch to one block, whoever
//! dirtied the state and whenever.
//!
//! What it cannot do: `vzeroupper` leaves the registers 16-31 of AVX-512
//! as they are. A 512-bit value left in one of them slowed the same loop
//! too (71 to 95 ns per step), in the SSE and the VEX encodings alike, and
//! safe code cannot name a register to clear it (BENCHMARKS.md, "Registers
//! 16-31").
//!
//! Where the processor lacks AVX (or off x86-64) the guard does nothing:
//! such a processor has no upper halves to clear. The guard changes no
//! number, only the timing. It uses pulp's safe wrapper of the instruction,
//! behind its run-time detection of AVX, so that the crate keeps no
//! `unsafe` code of its own.

/// `vzeroupper` where the processor has AVX, else nothing: for a loop of
/// one's own around a controller's step on x86-64 (a benchmark, a
/// hardware-in-the-loop rig), to be called before the loop and every few
/// thousand steps, as [`simulate`](crate::simulate) does before every block
/// of 64 samples. See the module docs.
pub fn clear_upper_state() {
    UpperGuard::new().clear();
}

/// Clears the upper halves of the vector registers where the processor
/// has them; see the module docs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct UpperGuard {
    #[cfg(target_arch = "x86_64")]
    avx: Option<pulp::core_arch::x86::Avx>,
}

impl UpperGuard {
    /// Detects AVX (once per run: the detection is cached by `std`).
    pub(crate) fn new() -> Self {
        Self {
            #[cfg(target_arch = "x86_64")]
            avx: pulp::core_arch::x86::Avx::try_new(),
        }
    }

    /// `vzeroupper` where the processor has AVX, else nothing.
    #[inline(always)]
    pub(crate) fn clear(self) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx) = self.avx {
            avx._mm256_zeroupper();
        }
    }
}

/// Runs `op` as compiled for x86-64-v3 (the VEX encoding, see the module
/// docs) where the processor has those features, else as compiled for the
/// baseline. The results are the same either way; only the instructions
/// differ.
#[inline(always)]
pub(crate) fn host_encoded<Op: pulp::WithSimd>(op: Op) -> Op::Output {
    #[cfg(test)]
    if BASELINE_ONLY.get() {
        return op.with_simd(pulp::Scalar::new());
    }
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return pulp::Simd::vectorize(v3, op);
    }
    op.with_simd(pulp::Scalar::new())
}

#[cfg(test)]
thread_local! {
    /// Tests set it to run the baseline copy on a processor that has the
    /// features of x86-64-v3, to compare the two copies' results.
    pub(crate) static BASELINE_ONLY: core::cell::Cell<bool> = const { core::cell::Cell::new(false) };
}

/// Whether [`host_encoded`] runs the x86-64-v3 copy on this processor.
#[cfg(test)]
pub(crate) fn has_v3() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        pulp::x86::V3::try_new().is_some()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The guard runs on every processor (a no-op without AVX) and leaves
    /// scalar values alone.
    #[test]
    fn clear_is_harmless() {
        let g = UpperGuard::new();
        let x = std::hint::black_box(1.25_f64);
        g.clear();
        clear_upper_state();
        assert_eq!(std::hint::black_box(x) * 2.0, 2.5);
    }
}
