//! A guard for the scalar closed loop on x86-64: it clears the upper
//! halves of the vector registers before every block of samples.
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
//! benchmark machine of BENCHMARKS.md), for as long as the state stays
//! dirty: seconds to minutes. `vzeroupper`, an AVX instruction, clears
//! the state; issued before every block of 64 samples, it costs a few
//! cycles per block and bounds the slow stretch to one block, whoever
//! dirtied the state and whenever.
//!
//! What it cannot do: `vzeroupper` leaves the registers 16-31 of AVX-512
//! as they are. A 512-bit value left in one of them slowed the same loop
//! too (71 to 95 ns per step), in the SSE and the VEX encodings alike, and
//! safe code cannot name a register to clear it (BENCHMARKS.md, "Session
//! 8").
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
