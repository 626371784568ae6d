//! Small operations on 2D vectors (`[f64; 2]`), written out so that every caller performs
//! the same floating-point operations in the same order.

#[inline]
pub(crate) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
pub(crate) fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

#[inline]
pub(crate) fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// `f += s v`.
#[inline]
pub(crate) fn add_to(f: &mut [f64; 2], s: f64, v: [f64; 2]) {
    f[0] += s * v[0];
    f[1] += s * v[1];
}
