//! The passes over all rows (the walk's, and the polar path's residuals), compiled for AVX2
//! when the processor has it.
//!
//! Those passes (the products A·V, the slacks, the blocked tests of the ratio test and of the
//! active rows) are plain loops over blocks of rows that the compiler vectorises. The
//! portable build targets SSE2, two lanes of f64; on a processor with AVX2 the same code runs
//! with four. The arithmetic is the same in both (Rust does not contract a·b + c into fused
//! multiply-adds), so the answers are identical and only the time differs. The feature test
//! is a cached load.

/// `twin!(Owner; fn name(&self, arg: Ty, …) -> Ret = portable);`, inside `impl Owner`, defines
/// `name`, which calls the method `portable` (to be `#[inline(always)]`) inside a copy compiled
/// for AVX2 when the processor has it, and directly otherwise.
macro_rules! twin {
    ($owner:ty; $(#[$meta:meta])* $vis:vis fn $name:ident(&self $(, $arg:ident: $ty:ty)*) -> $ret:ty = $portable:ident;) => {
        $(#[$meta])*
        $vis fn $name(&self $(, $arg: $ty)*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                unsafe fn avx2(rows: &$owner $(, $arg: $ty)*) -> $ret {
                    rows.$portable($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the processor has AVX2
                    return unsafe { avx2(self $(, $arg)*) };
                }
            }
            self.$portable($($arg),*)
        }
    };
}

pub(super) use twin;
