//! The solver's and the condensing's loops compiled for AVX2 when the processor has it.
//!
//! Their time is in level-1 loops over 25–100 entries (dot products, axpys, the reflections
//! of J's columns, the scan for a violated row) that the compiler vectorises. The portable
//! build targets SSE2, two lanes of f64; with AVX2 the same code runs with four. The
//! arithmetic is the same in both (Rust does not contract a·b + c into fused multiply-adds),
//! so the answers are identical and only the time differs. The feature test is a cached load.

/// `twin!(pub fn name(arg: Ty, …) -> Ret = portable);` defines `name`, which calls `portable`
/// (to be `#[inline(always)]`, with everything it calls in its loops) inside a copy compiled
/// for AVX2 when the processor has it, and directly otherwise.
macro_rules! twin {
    ($(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty = $portable:ident;) => {
        $(#[$meta])*
        $vis fn $name($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[allow(clippy::too_many_arguments)]
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) -> $ret {
                    $portable($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the processor has AVX2
                    return unsafe { avx2($($arg),*) };
                }
            }
            $portable($($arg),*)
        }
    };
}

pub(super) use twin;
