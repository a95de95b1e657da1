//! The engine boundary: which rapier2d build steps the model (f64 by default, f32 with the
//! `f32` feature) and the conversions between rapier's scalar and our f64 quantities. Every
//! quantity outside rapier's own types is f64.
#![allow(clippy::unnecessary_cast, clippy::useless_conversion)]

#[cfg(all(feature = "f64", feature = "f32"))]
compile_error!("choose one of the features `f64` (default) and `f32`");
#[cfg(not(any(feature = "f64", feature = "f32")))]
compile_error!("enable one of the features `f64` (default) and `f32`");

#[cfg(feature = "f32")]
pub use rapier2d as rapier;
#[cfg(all(feature = "f64", not(feature = "f32")))]
pub use rapier2d_f64 as rapier;

pub use rapier::math::glamx::DVec2;
pub use rapier::math::{Real, Rotation, Vector};

/// Name of the scalar rapier runs in ("f64" or "f32").
pub const PRECISION: &str = if std::mem::size_of::<Real>() == 8 {
    "f64"
} else {
    "f32"
};

/// An f64 scalar as rapier's scalar.
#[inline]
pub fn real(x: f64) -> Real {
    x as Real
}

/// rapier's scalar as f64.
#[inline]
pub fn float(x: Real) -> f64 {
    x as f64
}

/// A rapier vector from f64 components.
#[inline]
pub fn vec2(x: f64, y: f64) -> Vector {
    Vector::new(x as Real, y as Real)
}

/// A rapier vector as an f64 vector.
#[inline]
pub fn to_d(v: Vector) -> DVec2 {
    DVec2::new(v.x as f64, v.y as f64)
}

/// An f64 vector as a rapier vector.
#[inline]
pub fn from_d(v: DVec2) -> Vector {
    vec2(v.x, v.y)
}

/// Cosine and sine of the angle from rotation `a` to rotation `b` (b - a), in f64.
#[inline]
pub fn relative_cos_sin(a: &Rotation, b: &Rotation) -> (f64, f64) {
    let (ca, sa) = (a.cos() as f64, a.sin() as f64);
    let (cb, sb) = (b.cos() as f64, b.sin() as f64);
    (ca * cb + sa * sb, ca * sb - sa * cb)
}

/// The angle from rotation `a` to rotation `b`, wrapped to (-pi, pi], rad: one `atan2`.
#[inline]
pub fn relative_angle(a: &Rotation, b: &Rotation) -> f64 {
    let (c, s) = relative_cos_sin(a, b);
    s.atan2(c)
}
