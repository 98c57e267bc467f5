//! What several modules' unit tests share.

/// A seeded stream of uniform numbers in `[0, 1)` from a 64-bit linear congruential
/// generator (Knuth's MMIX constants): random test scenes that repeat exactly, whatever
/// version of a random-number crate is about.
pub(crate) fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}
