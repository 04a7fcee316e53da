//! Which vector paths run: AVX2 where the CPU has it, unless the build asks for the scalar
//! references alone (`RUSTFLAGS="--cfg omniservo_scalar"`, how CI runs the suite as a CPU without AVX2 would; a cfg, not a feature: `--all-features` must not turn the AVX2 paths off).

/// Whether the AVX2 paths run (each has a scalar twin with the same operations in order).
#[inline]
pub fn avx2() -> bool {
    #[cfg(all(target_arch = "x86_64", not(omniservo_scalar)))]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(all(target_arch = "x86_64", not(omniservo_scalar))))]
    {
        false
    }
}

/// For a test whose lane comparison needs AVX2: `true`, or a note that it is skipped.
#[cfg(test)]
pub(crate) fn lanes_or_note(test: &str) -> bool {
    let on = avx2();
    if !on {
        eprintln!("note: {test}: no AVX2 paths in this run (CPU or cfg `omniservo_scalar`): the lane comparison is skipped, the scalar reference alone is checked");
    }
    on
}
