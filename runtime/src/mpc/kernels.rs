//! The level-1 kernels of the condensing and of the dual active-set method: dot products and
//! axpys over contiguous slices of 25–100 entries, written so that the compiler vectorises them
//! (four partial sums in the dot products). There is no larger kernel for a BLAS to run at
//! these sizes (docs/performance.md, "faer, measured and not adopted").

/// Σ aᵢbᵢ over two slices of equal length (four partial sums, so the loop vectorises).
#[inline(always)]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ac
        .remainder()
        .iter()
        .zip(bc.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ac.zip(bc) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// (aᵀb, aᵀa) in one pass (four partial sums each).
#[inline(always)]
pub(super) fn dot_and_norm2(a: &[f64], b: &[f64]) -> (f64, f64) {
    let (mut ab, mut aa) = ([0.0; 4], [0.0; 4]);
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let (mut tab, mut taa) = (0.0, 0.0);
    for (x, y) in ac.remainder().iter().zip(bc.remainder()) {
        tab += x * y;
        taa += x * x;
    }
    for (x, y) in ac.zip(bc) {
        for k in 0..4 {
            ab[k] += x[k] * y[k];
            aa[k] += x[k] * x[k];
        }
    }
    (
        (ab[0] + ab[1]) + (ab[2] + ab[3]) + tab,
        (aa[0] + aa[1]) + (aa[2] + aa[3]) + taa,
    )
}

/// y ← y + αx.
#[inline(always)]
pub(super) fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}
